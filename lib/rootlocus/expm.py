"""Matrix exponentials exp(A t) in double precision without overflow on the way: the one way
the library takes them over long steps (closed-loop responses, transition matrices).

scipy's ``expm`` scales and squares the matrix; for a stable matrix over a long step its powers
overflow though the result is near zero, and beside a fast mode it loses a slow one.
:func:`matrix_exponential` uses ``expm`` as it is where matrix norm times step is at most
:data:`DIRECT_NORM`, and beyond it the eigenvectors or a Schur form split into fast and slow
blocks.

Examples
--------
>>> import numpy as np
>>> slow = np.array([[0.0, 1.0], [-2.0, -3.0]])                   # roots -1 and -2
>>> matrix_exponential(slow, 1e300).tolist()
[[0.0, 0.0], [0.0, 0.0]]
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
    norm = float(np.linalg.norm(matrix, 1))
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
    norm = float(np.linalg.norm(matrix, 1))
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


def exponentials(values: np.ndarray, step: float) -> np.ndarray:
    """exp(value step) for complex values: zero where the modulus underflows, whatever the phase
    (whose product with a long step may overflow), infinite where it overflows."""
    with np.errstate(over="ignore", invalid="ignore"):
        modulus = np.exp(values.real * step)
        phase = np.remainder(values.imag * step, 2 * np.pi)
        return np.where(modulus == 0.0, 0.0, modulus * np.exp(1j * np.nan_to_num(phase)))


__all__ = ["DIRECT_NORM", "exponentials", "matrix_exponential"]
