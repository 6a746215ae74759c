"""Matrix exponentials exp(A t) in double precision without overflow on the way: the one way
the library takes them over long steps (closed-loop responses, transition matrices).

scipy's ``expm`` scales and squares the matrix; for a stable matrix over a long step its powers
overflow though the result is near zero, and beside a fast mode it loses a slow one.
:func:`matrix_exponential` uses ``expm`` as it is where matrix norm times step is at most
:data:`DIRECT_NORM`, and beyond it the eigenvectors or a Schur form split into fast and slow
blocks.

Over many times at once, :func:`matrix_exponentials` and :func:`propagated` take evenly spaced
times as products of exponentials over the step's powers of two, and other times in one
vectorised computation where the eigenvectors are well conditioned (V exp(L t) V^-1); the rest
get :func:`matrix_exponential` each.

Examples
--------
>>> import numpy as np
>>> slow = np.array([[0.0, 1.0], [-2.0, -3.0]])                   # roots -1 and -2
>>> matrix_exponential(slow, 1e300).tolist()
[[0.0, 0.0], [0.0, 0.0]]
>>> matrix_exponentials(slow, np.array([0.0, 1e300])).tolist()
[[[1.0, 0.0], [0.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]]]
"""

from __future__ import annotations

import math

import numpy as np
from scipy import linalg

#: Up to this 1-norm of matrix * step, scipy's expm is used as it is; beyond it (where its own
#: powers of the matrix may overflow, and scaling and squaring loses a slow mode beside a fast
#: one) the exponential is taken from the eigenvectors when they are well conditioned.
DIRECT_NORM = 2.0 ** 30

#: The largest condition number of the eigenvectors for which exp(matrix step) is taken from them.
_EIGENVECTOR_CONDITION = 1e8


def matrix_exponential(matrix: np.ndarray, step: float) -> np.ndarray:
    """exp(matrix step), with no overflow on the way where the result is within range (a stable
    matrix over a long step, a stiff one over a short step); entries beyond the range are
    infinite or NaN, without numpy's warnings.

    Over a long step the exponential is taken from the eigenvectors when they are well
    conditioned, and otherwise from a Schur form whose fast and slow eigenvalues are separated
    into blocks (:func:`_separated_exponential`): scaling and squaring the whole matrix would
    lose a slow mode, nearly repeated, beside a fast one.

    Examples
    --------
    >>> slow = np.array([[0.0, 1.0], [-2.0, -3.0]])                   # roots -1 and -2
    >>> matrix_exponential(slow, 1e300).tolist()
    [[0.0, 0.0], [0.0, 0.0]]
    >>> bool(np.isfinite(matrix_exponential(-slow, 1e300)).any())
    False
    """
    norm = one_norm(matrix)
    if norm == 0.0 or step == 0.0:
        return np.eye(matrix.shape[0])
    with np.errstate(over="ignore", invalid="ignore"):
        if norm * step <= DIRECT_NORM:
            return linalg.expm(matrix * step)
        values, vectors = np.linalg.eig(matrix)
        if np.linalg.cond(vectors) <= _EIGENVECTOR_CONDITION:
            return (vectors * exponentials(values, step) @ np.linalg.inv(vectors)).real
        return _separated_exponential(matrix.astype(complex), step).real


#: The smallest ratio of two neighbouring eigenvalue magnitudes (each times the step, at least
#: 1) at which the Schur form is split into a fast and a slow block.
_SEPARATION = 8.0


def _separated_exponential(matrix: np.ndarray, step: float) -> np.ndarray:
    """exp(matrix step) of a complex matrix whose eigenvectors are ill conditioned.

    The eigenvalues' magnitudes times the step (at least 1) are split at their widest gap, when
    it is at least :data:`_SEPARATION`: the Schur form Q T Q^H puts the fast ones in T11 and the
    slow ones in T22; the Sylvester equation T11 X - X T22 = -T12, well conditioned for blocks
    apart, decouples them, and exp(T step) = [[E1, X E2 - E1 X], [0, E2]] with E1, E2 the
    exponentials of the blocks (each taken the same way). A matrix without such a gap (its
    eigenvalues alike in size) is scaled to a 1-norm below 1 and squared back.
    """
    size = matrix.shape[0]
    if size == 1:
        return exponentials(matrix[0], step)[:, None]
    norm = one_norm(matrix)
    if norm * step <= DIRECT_NORM:
        return linalg.expm(matrix * step)
    sizes = np.sort(np.maximum(np.abs(np.linalg.eigvals(matrix)) * step, 1.0))
    ratios = sizes[1:] / sizes[:-1]
    widest = int(np.argmax(ratios))
    if ratios[widest] >= _SEPARATION:
        boundary = math.sqrt(sizes[widest] * sizes[widest + 1]) / step
        upper, unitary, fast = linalg.schur(matrix, output="complex",
                                            sort=lambda value: abs(value) > boundary)
        if 0 < fast < size:
            t11, t12, t22 = upper[:fast, :fast], upper[:fast, fast:], upper[fast:, fast:]
            coupling = linalg.solve_sylvester(t11, -t22, -t12)
            e1, e2 = _separated_exponential(t11, step), _separated_exponential(t22, step)
            block = np.zeros_like(upper)
            block[:fast, :fast], block[fast:, fast:] = e1, e2
            block[:fast, fast:] = coupling @ e2 - e1 @ coupling
            return unitary @ block @ unitary.conj().T
    norm_exponent, step_exponent = int(np.frexp(norm)[1]), int(np.frexp(step)[1])
    scaled = matrix * np.ldexp(1.0, -norm_exponent)        # a power of two: exact, complex too
    result = linalg.expm(scaled * np.ldexp(step, -step_exponent))
    for _ in range(norm_exponent + step_exponent):        # squared back to the whole step
        result = result @ result
        if not np.all(np.isfinite(result)):
            break
    return result


def one_norm(matrix: np.ndarray) -> float:
    """The 1-norm of a finite matrix: infinity where it passes the largest double (entries near
    1e308), without numpy's overflow warning.

    >>> one_norm(np.array([[1e308, 1e308], [1e308, 1e308]]))
    inf
    """
    with np.errstate(over="ignore"):
        return float(np.linalg.norm(matrix, 1))


def exponentials(values: np.ndarray, step: float | np.ndarray) -> np.ndarray:
    """exp(value step) for complex values: zero where the modulus underflows, whatever the phase
    (whose product with a long step may overflow), infinite where it overflows. ``step`` may be
    an array that broadcasts against ``values`` (a column of times gives one row per time)."""
    with np.errstate(over="ignore", invalid="ignore"):
        modulus = np.exp(values.real * step)
        phase = np.remainder(values.imag * step, 2 * np.pi)
        return np.where(modulus == 0.0, 0.0, modulus * np.exp(1j * np.nan_to_num(phase)))


#: The largest condition number of the eigenvectors for which exp(matrix t) over a short step
#: (1-norm times step at most :data:`DIRECT_NORM`) is taken from them rather than from scipy's
#: expm: V exp(L t) V^-1 then agrees with expm to about this number times the rounding unit.
_SHORT_STEP_CONDITION = 1e3

#: The times taken at once in one vectorised computation (bounding its temporary arrays).
_CHUNK = 2 ** 15

#: Evenly spaced times lie within this many rounding units of start + k step.
_GRID_ULPS = 8.0

#: Fewer times than this are not worth the exponentials over a step's powers of two.
_FEW_TIMES = 16


def matrix_exponentials(matrix: np.ndarray, times: np.ndarray) -> np.ndarray:
    """exp(matrix t) at each of ``times`` (any finite reals), shape (len(times), n, n), as
    :func:`matrix_exponential` gives it at each time, without a Python loop over the times.

    For times start + k step evenly spaced, products of exp(matrix start) and
    exp(matrix 2^j step) over the binary digits of each k; for other times, where the
    eigenvectors V are well conditioned, V exp(L t) V^-1 for all of them at once
    (I + V (exp(L t) - 1) V^-1 where |L t| <= 1, which keeps exp(matrix t) - I accurate at short
    times); other times one by one. Long steps (1-norm times step beyond :data:`DIRECT_NORM`)
    are taken from the eigenvectors as :func:`matrix_exponential` takes them.
    Entries beyond the range are infinite or NaN, without numpy's warnings.

    Examples
    --------
    >>> rotation = np.array([[0.0, 1.0], [-1.0, 0.0]])
    >>> matrix_exponentials(rotation, np.array([0.0, np.pi])).round(12).tolist()
    [[[1.0, 0.0], [0.0, 1.0]], [[-1.0, 0.0], [0.0, -1.0]]]
    """
    return _exponential_actions(matrix, times, None)


def propagated(matrix: np.ndarray, start: np.ndarray, times: np.ndarray) -> np.ndarray:
    """exp(matrix t) start at each of ``times``, shape (len(times), n): the routes of
    :func:`matrix_exponentials`, with the eigenvector route acting on ``start`` alone.

    Examples
    --------
    >>> decay = np.array([[-1.0, 0.0], [0.0, -2.0]])
    >>> propagated(decay, np.array([1.0, 1.0]), np.array([0.0, np.log(2.0)])).tolist()
    [[1.0, 1.0], [0.5, 0.25]]
    """
    return _exponential_actions(matrix, times, start)


def _exponential_actions(matrix: np.ndarray, times: np.ndarray, start: np.ndarray | None
                         ) -> np.ndarray:
    """exp(matrix t) (``start`` None) or exp(matrix t) start at each time, by route."""
    size = matrix.shape[0]
    shape = (times.size, size, size) if start is None else (times.size, size)
    result = np.empty(shape)
    norm = one_norm(matrix)
    with np.errstate(all="ignore"):     # entries near 1e308: infinite results, checked by callers
        modal = _modal_times(matrix, times, norm)
        if modal is not None:
            values, vectors, inverse, chosen = modal
            for begin in range(0, int(chosen.size), _CHUNK):
                picked = chosen[begin:begin + _CHUNK]
                result[picked] = _modal_actions(values, vectors, inverse, times[picked], start)
            rest = np.setdiff1d(np.arange(times.size), chosen, assume_unique=True)
        else:
            rest = np.arange(times.size)
        if rest.size:
            result[rest] = _other_actions(matrix, times[rest], start)
    return result


def _modal_times(matrix: np.ndarray, times: np.ndarray, norm: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """The eigenvalues, eigenvectors, their inverse and the indices of the times at which
    exp(matrix t) is taken from them: every time when they are conditioned within
    :data:`_SHORT_STEP_CONDITION` and the times are not evenly spaced (the powers of two of an
    even step keep expm's accuracy beside a fast mode), the long steps alone (as
    :func:`matrix_exponential` takes them) within :data:`_EIGENVECTOR_CONDITION`; None when no
    time is."""
    try:
        values, vectors = np.linalg.eig(matrix)
    except np.linalg.LinAlgError:
        return None
    if not (np.all(np.isfinite(values)) and np.all(np.isfinite(vectors))):
        return None
    condition = float(np.linalg.cond(vectors))
    if condition <= _SHORT_STEP_CONDITION and _even_grid(times) is None:
        chosen = np.arange(times.size)
    elif condition <= _EIGENVECTOR_CONDITION:
        with np.errstate(over="ignore"):
            chosen = np.flatnonzero(np.abs(times) * norm > DIRECT_NORM)
    else:
        return None
    if chosen.size == 0:
        return None
    return values, vectors, np.linalg.inv(vectors), chosen


def _modal_actions(values: np.ndarray, vectors: np.ndarray, inverse: np.ndarray,
                   times: np.ndarray, start: np.ndarray | None) -> np.ndarray:
    """V exp(L t) V^-1 (times ``start``) at each time; I + V (exp(L t) - 1) V^-1 where every
    |value t| is at most 1, so that the part beside the identity keeps its relative accuracy."""
    column = times[:, None]
    near = np.abs(values).max(initial=0.0) * np.abs(times) <= 1.0
    powers = np.where(near[:, None], np.expm1(values * np.where(near, times, 0.0)[:, None]),
                      exponentials(values, column))
    if start is None:
        actions = (vectors[None, :, :] * powers[:, None, :]) @ inverse
        actions[near] += np.eye(values.size)
    else:
        actions = (powers * (inverse @ start)) @ vectors.T
        actions[near] += start
    return actions.real


def _other_actions(matrix: np.ndarray, times: np.ndarray, start: np.ndarray | None
                   ) -> np.ndarray:
    """exp(matrix t) (times ``start``) where the eigenvectors are ill conditioned: over the
    powers of two of the step of evenly spaced times; else, from ``start`` over increasing
    times, step by step (a stiff matrix keeps its slow mode over short steps better than over
    the whole time); else by :func:`matrix_exponential` at each time."""
    grid = _even_grid(times)
    if grid is None and start is not None and np.all(np.diff(times) > 0):
        return _stepped(matrix, start, times)
    if grid is None:
        exponential = np.array([matrix_exponential(matrix, float(time)) for time in times])
        return exponential if start is None else exponential @ start
    first, step, counts = grid
    initial = matrix_exponential(matrix, first)
    if start is None:
        actions = np.broadcast_to(initial, (times.size, *matrix.shape)).copy()
    else:
        actions = np.broadcast_to(initial @ start, (times.size, start.size)).copy()
    for digit in range(int(counts.max()).bit_length()):
        factor = matrix_exponential(matrix, math.ldexp(step, digit))
        taken = np.flatnonzero((counts >> digit) & 1)
        actions[taken] = actions[taken] @ (factor if start is None else factor.T)
    return actions


def _stepped(matrix: np.ndarray, start: np.ndarray, times: np.ndarray) -> np.ndarray:
    """exp(matrix t) start at increasing times, one exponential per step between them."""
    states = np.empty((times.size, start.size))
    state = matrix_exponential(matrix, float(times[0])) @ start if times[0] != 0 else start
    states[0] = state
    for index, step in enumerate(np.diff(times), start=1):
        state = matrix_exponential(matrix, float(step)) @ state
        states[index] = state
    return states


def _even_grid(times: np.ndarray) -> tuple[float, float, np.ndarray] | None:
    """The first time, the step and the whole numbers k >= 0 with times = first + k step, to
    within :data:`_GRID_ULPS` rounding units, for at least :data:`_FEW_TIMES` times; else None."""
    if times.size < _FEW_TIMES:
        return None
    first, last = float(times[0]), float(times.max())
    step = (last - first) / (times.size - 1) if last > first else 0.0
    if not step > 0.0:
        return None
    counts = np.rint((times - first) / step)
    if counts.min() < 0 or not np.all(np.isfinite(counts)):
        return None
    residual = np.abs(times - (first + counts * step))
    tolerance = _GRID_ULPS * np.finfo(float).eps * np.maximum(np.abs(times), abs(first))
    if np.any(residual > tolerance):
        return None
    return first, step, counts.astype(np.int64)


__all__ = ["DIRECT_NORM", "exponentials", "matrix_exponential", "matrix_exponentials",
           "one_norm", "propagated"]
