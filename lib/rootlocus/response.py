"""Initial-condition responses: the state transition matrix and modal superposition.

The response of dx/dt = F x to x(0) is x(t) = Phi(t) x(0) with Phi(t) = e^(F t), and the Laplace
transform of Phi(t) is (sI - F)^-1, so Phi(t) is the inverse Laplace transform of (sI - F)^-1.

For a 2x2 matrix this is done in closed form. With sigma = tr(F)/2, A = F - sigma I and
D = sigma^2 - det(F), the adjugate of sI - F is (s - sigma) I + A and det(sI - F) =
(s - sigma)^2 - D, so partial fractions give

    Phi(t) = e^(sigma t) [cosh(sqrt(D) t) I + A sinh(sqrt(D) t) / sqrt(D)],

which is cos / sin of sqrt(-D) t for an oscillatory matrix (D < 0) and e^(sigma t) (I + A t)
when D = 0.

For an n x n numeric matrix, :func:`initial_condition_response` superposes the modes: with
eigenvectors v_i and left eigenvectors w_i (rows of V^-1), x(t) = sum_i v_i e^(lambda_i t) w_i x(0);
each complex pair is combined into one real contribution.

Examples
--------
>>> import sympy
>>> t = sympy.Symbol("t")
>>> state_transition_matrix(sympy.Matrix([[0, 1], [-1, 0]]), t)
Matrix([
[ cos(t), sin(t)],
[-sin(t), cos(t)]])
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import sympy

from . import doubles
from .aircraft import as_square_matrix
from .errors import (DefectiveMatrixError, InvalidTimesError, LocusRangeError, MatrixShapeError,
                     SymbolicCoefficientsError)
from .expm import matrix_exponentials
from .modes import Mode, modes
from .scalars import finite_real, finite_reals
from .symbols import s

#: Largest condition number of the eigenvector matrix accepted for a modal superposition.
_MAX_EIGENVECTOR_CONDITION = 1e10


def state_transition_matrix(F: Any, t: sympy.Expr) -> sympy.Matrix:
    """Phi(t) = inverse Laplace transform of (sI - F)^-1 for a 2x2 matrix, exactly.

    Parameters
    ----------
    F
        A 2x2 matrix, numeric or symbolic (sympy Matrix, nested list or array).
    t
        The time: a sympy symbol (or any sympy expression free of ``s``), or a finite real number.

    Returns
    -------
    sympy.Matrix
        Phi(t), equal to ``sympy.exp(F*t)``.

    Raises
    ------
    MatrixShapeError
        If F is not 2x2 (use :func:`transition_matrix_numeric` for larger numeric matrices).
    InvalidTimesError
        If ``t`` is neither a sympy expression free of ``s`` nor a finite real number (strings
        are never parsed; NaN, infinities, booleans, sequences and complex numbers are refused).
    NotPolynomialError, NonFiniteCoefficientError
        If an entry of F is not a number or a sympy expression (a string, ``None``, a boolean)
        or is not finite.

    Examples
    --------
    >>> import sympy
    >>> t = sympy.Symbol("t")
    >>> state_transition_matrix([[-1, 1], [0, -1]], t)
    Matrix([
    [exp(-t), t*exp(-t)],
    [      0,   exp(-t)]])
    """
    matrix = as_square_matrix(F, "F")
    if matrix.shape != (2, 2):
        raise MatrixShapeError(
            f"F is {matrix.shape[0]}x{matrix.shape[1]}; the closed-form Phi(t) is for 2x2 matrices, "
            "use transition_matrix_numeric for a larger numeric one")
    time = _time(t)
    sigma = sympy.cancel(matrix.trace() / 2)
    A = matrix - sigma * sympy.eye(2)
    D = sympy.cancel(sigma**2 - matrix.det())
    growth = sympy.exp(sigma * time)
    # Phi(t) = even(t) I + odd(t) A:
    # e^(sigma t) [cos I + A sin / w], [cosh I + A sinh / r] or [I + A t]
    if D == 0:
        even, odd = growth, growth * time
    elif D.is_number and D.is_negative:
        w = sympy.sqrt(-D)
        even, odd, A = growth * sympy.cos(w * time), growth * sympy.sin(w * time), A / w
    else:
        r = sympy.sqrt(D)
        even, odd, A = growth * sympy.cosh(r * time), growth * sympy.sinh(r * time), A / r
    phi = sympy.Matrix(2, 2, lambda i, j: (even if i == j else 0) + A[i, j] * odd)
    if time.is_Symbol and all(entry.is_Rational for entry in matrix):
        # every term is already a number times functions of a number times t: nothing to expand
        return phi
    return phi.applyfunc(sympy.expand)


def transition_matrix_numeric(F: Any, times: Sequence[float] | np.ndarray) -> np.ndarray:
    """Phi(t) = e^(F t) at each time, for a numeric n x n matrix.

    All the times are taken at once (see :func:`rootlocus.expm.matrix_exponentials`): from the
    eigenvectors where they are well conditioned, over powers of two of the step for evenly
    spaced times otherwise, without overflow on the way over long times.

    Returns
    -------
    numpy.ndarray
        Shape (len(times), n, n).

    Raises
    ------
    MatrixShapeError
        If F is not square.
    InvalidTimesError
        If ``times`` is not one flat list of finite real numbers.
    NotPolynomialError, NonFiniteCoefficientError
        If an entry of F is not a real number (a string, ``None``, a boolean) or is not finite.
    LocusRangeError
        If an entry of F lies beyond double precision's range.
    SymbolicCoefficientsError
        If F holds symbols.
    LocusRangeError
        If an entry of Phi(t) lies beyond double precision's range at one of the times (e^(F t)
        grows past 1.8e308).

    Examples
    --------
    >>> phi = transition_matrix_numeric([[0.0, 1.0], [-1.0, 0.0]], [0.0, np.pi / 2, np.pi])
    >>> phi.shape
    (3, 2, 2)
    >>> np.allclose(phi[1], [[0.0, 1.0], [-1.0, 0.0]]), np.allclose(phi[2], -np.eye(2))
    (True, True)
    """
    matrix = _numeric_matrix(F)
    grid = _times(times)
    phi = matrix_exponentials(matrix, grid)
    _check_within_range(phi, grid, "Phi(t) = e^(F t)")
    return phi


@dataclass(frozen=True, eq=False)
class InitialConditionResponse:
    """x(t) = Phi(t) x(0) sampled at ``times``, with the contribution of each mode.

    Attributes
    ----------
    times : numpy.ndarray
        Shape (T,).
    states : numpy.ndarray
        Shape (T, n): the state at each time.
    modes : tuple of Mode
        The modes of F, by increasing natural frequency (see :func:`rootlocus.modes.modes`).
    modal_contributions : numpy.ndarray
        Shape (len(modes), T, n), real: ``modal_contributions[i]`` is the part of the response
        carried by ``modes[i]``; they sum to ``states``.

    The arrays are read-only.
    """

    times: np.ndarray
    states: np.ndarray
    modes: tuple[Mode, ...]
    modal_contributions: np.ndarray


def initial_condition_response(F: Any, x0: Sequence[float] | np.ndarray,
                               times: Sequence[float] | np.ndarray) -> InitialConditionResponse:
    """The response of dx/dt = F x to x(0) = x0, by modal superposition.

    Parameters
    ----------
    F
        A numeric n x n matrix with a full set of eigenvectors.
    x0
        The initial state, n numbers.
    times
        One-dimensional sequence of times.

    Returns
    -------
    InitialConditionResponse

    Raises
    ------
    MatrixShapeError
        If the shapes do not agree.
    InvalidTimesError
        If ``times`` is not one flat list of finite real numbers.
    NotPolynomialError, NonFiniteCoefficientError
        If an entry of F is not a real number (a string, ``None``, a boolean) or is not finite.
    DefectiveMatrixError
        If F lacks a full set of independent eigenvectors (a repeated eigenvalue with a single
        eigenvector), where the modes cannot be separated; use :func:`transition_matrix_numeric`.
    SymbolicCoefficientsError
        If F holds symbols.
    LocusRangeError
        If an eigenvalue of F, or the response at one of the times, lies beyond double
        precision's range.

    Examples
    --------
    >>> response = initial_condition_response([[-1.0, 0.0], [0.0, -3.0]], [1.0, 1.0], [0.0, 1.0])
    >>> [m.roots[0].real for m in response.modes]
    [-1.0, -3.0]
    >>> response.modal_contributions[:, 1, :].round(4)
    array([[0.3679, 0.    ],
           [0.    , 0.0498]])
    """
    matrix = _numeric_matrix(F)
    size = matrix.shape[0]
    initial = finite_reals(x0, "x0", MatrixShapeError)
    if initial.size != size:
        raise MatrixShapeError(f"x0 has {initial.size} entries; F is {size}x{size}, give {size} "
                               "finite numbers")
    grid = _times(times)
    eigenvalues, vectors = np.linalg.eig(matrix)
    if not np.all(np.isfinite(eigenvalues)) or not np.all(np.isfinite(vectors)):
        raise LocusRangeError(
            f"an eigenvalue of F lies beyond {doubles.RANGE}: F's entries are too large for "
            "its eigenvalues to be computed in floats; rescale the model (change the units of "
            "time) and try again")
    if np.linalg.cond(vectors) > _MAX_EIGENVECTOR_CONDITION:
        raise DefectiveMatrixError(
            f"F has the eigenvalues {', '.join(map(_shown, eigenvalues))} without a full set of "
            "independent eigenvectors, so its modes cannot be superposed; use "
            "transition_matrix_numeric for its response")
    weights = np.linalg.solve(vectors, initial.astype(complex))
    found = modes(list(eigenvalues))
    unused = list(range(size))
    contributions = np.zeros((len(found), grid.size, size))
    for index, mode in enumerate(found):
        for root in mode.roots:
            nearest = min(unused, key=lambda i: abs(eigenvalues[i] - root))
            unused.remove(nearest)
            shape = vectors[:, nearest] * weights[nearest]
            if not np.any(shape):
                continue                        # x0 does not excite this mode: it adds zero
            with np.errstate(all="ignore"):
                term = np.exp(np.outer(grid, eigenvalues[nearest])) * shape
                contributions[index] += term.real
    with np.errstate(all="ignore"):
        states = contributions.sum(axis=0)
    _check_within_range(contributions, grid, "the response x(t)", axis=1)
    _check_within_range(states, grid, "the response x(t)")
    for array in (grid, states, contributions):
        array.setflags(write=False)
    return InitialConditionResponse(times=grid, states=states, modes=found,
                                    modal_contributions=contributions)


def _numeric_matrix(F: Any) -> np.ndarray:
    if isinstance(F, np.ndarray) and F.dtype.kind in "iuf":
        if F.ndim != 2 or F.shape[0] != F.shape[1] or F.shape[0] == 0:
            raise MatrixShapeError(f"F has shape {F.shape}; give a non-empty square matrix")
        if np.all(np.isfinite(F)):
            return F.astype(float)
    matrix = as_square_matrix(F, "F")
    symbols = sorted(str(x) for x in matrix.free_symbols)
    if symbols:
        raise SymbolicCoefficientsError(
            f"F holds the symbols {', '.join(symbols)}; substitute numbers first, e.g. F.subs({{...}})")
    values = np.array(matrix.evalf().tolist(), dtype=complex)
    if np.any(values.imag != 0):
        raise MatrixShapeError("F holds complex entries; give finite real numbers")
    if not np.all(np.isfinite(values)):
        i, j = np.argwhere(~np.isfinite(values))[0]
        doubles.double(matrix[i, j], f"F[{i}, {j}]")     # raises LocusRangeError, naming it
        raise LocusRangeError(f"F[{i}, {j}] has no value within {doubles.RANGE}; "
                              f"{doubles.RESCALE}")
    return values.real.astype(float)


def _times(times: Sequence[float] | np.ndarray) -> np.ndarray:
    return finite_reals(times, "times", InvalidTimesError)


def _time(t: Any) -> sympy.Expr:
    """The time of a closed-form Phi(t): a sympy expression free of ``s``, or a finite real
    number (kept exact when it is an integer or a fraction)."""
    if isinstance(t, sympy.Basic):
        if not isinstance(t, sympy.Expr) or t.has(sympy.nan, sympy.oo, -sympy.oo, sympy.zoo) \
                or s in t.free_symbols or t.is_real is False:
            raise InvalidTimesError(
                f"t is {t}; pass a real time: a sympy symbol such as sympy.Symbol('t') (not s, "
                "the Laplace variable) or a finite real number")
        return t
    number = finite_real(t, "t", InvalidTimesError)
    if isinstance(t, numbers.Integral):
        return sympy.Integer(int(t))
    if isinstance(t, Fraction):
        return sympy.Rational(t.numerator, t.denominator)
    return sympy.Float(number)


def _check_within_range(values: np.ndarray, grid: np.ndarray, what: str, axis: int = 0) -> None:
    """LocusRangeError naming the first time at which ``values`` (time along ``axis``) leave
    double precision's range, if they do."""
    finite = np.isfinite(values)
    if np.all(finite):
        return
    moved = np.moveaxis(finite, axis, 0).reshape(grid.size, -1)
    first = grid[np.flatnonzero(~moved.all(axis=1))[0]]
    raise LocusRangeError(
        f"{what} leaves {doubles.RANGE} at t = {first:g}; take times closer to 0 or rescale the "
        "model (change the units of time) and try again")


def _shown(value: complex) -> str:
    """An eigenvalue to six significant digits, real when its imaginary part is 0 (no rounding
    arithmetic, which overflows near 1e308)."""
    return f"{value.real:.6g}" if value.imag == 0 else f"{complex(value):.6g}"


__all__ = ["state_transition_matrix", "transition_matrix_numeric", "InitialConditionResponse",
           "initial_condition_response"]
