"""Closed-loop roots of d(s) + K n(s) for many gains at once, and branches through them.

The one implementation of this geometry in the kit: :func:`rootlocus.locus.root_locus_map`
traces with it, and the grader's locus check builds its reference loci with it.
Coefficient arrays are highest power first, n(s) padded to the length of d(s).

Examples
--------
>>> import numpy as np
>>> den, num = np.array([1.0, 3.0, 2.0]), np.array([0.0, 0.0, 1.0])     # s^2 + 3 s + 2, n = 1
>>> roots = closed_loop_roots(num, den, np.array([0.0, 2.0]))
>>> np.sort_complex(np.round(roots[0], 12)).tolist()
[(-2+0j), (-1+0j)]
>>> np.sort_complex(np.round(roots[1], 12)).tolist()                       # s^2 + 3 s + 4
[(-1.5-1.322876j), (-1.5+1.322876j)]
>>> follow_branches(roots, pair_permutations(roots[:-1], roots[1:])).shape
(2, 2)
"""

from __future__ import annotations

import numpy as np

from .assignment import optimal_assignment
from .doubles import RESCALE
from .errors import DegenerateLocusError, LocusRangeError

#: A leading coefficient of d + K n this small relative to |d_j| + |K n_j| is taken as zero.
DEGREE_DROP: float = 16 * np.finfo(float).eps


def closed_loop_roots(num: np.ndarray, den: np.ndarray, gains: np.ndarray,
                      near: np.ndarray | None = None) -> np.ndarray:
    """Roots of d(s) + K n(s) for every K, shape (m, n), in no particular order.

    A batch of companion matrices goes to numpy.linalg.eigvals at once. Where leading
    coefficients vanish (the escape gain of a system with deg n = deg d), the degree drops and
    the missing roots are ``inf``.

    Parameters
    ----------
    num, den
        Coefficients of n(s) and d(s), highest power first, n padded to the length of d.
    gains
        Shape (m,), the gains K.
    near
        Optional estimates of the roots, shape (m, n), for example interpolated between the
        roots at neighbouring gains. Rows with finite estimates are polished by Newton's method
        (:data:`NEWTON_STEPS` steps, all rows and roots at once) and kept only if the monic
        polynomial with the polished roots has the coefficients of d + K n to within
        :data:`BACKWARD_TOLERANCE` (componentwise, on the scale of the elementary symmetric
        functions of the root magnitudes): then they are the roots of that polynomial, each
        once, as eigenvalues would give them. Every other row is computed from eigenvalues.

    Examples
    --------
    >>> import numpy as np
    >>> den, num = np.array([1.0, 3.0, 2.0]), np.array([0.0, 0.0, 1.0])
    >>> gains = np.array([1.0, 2.0])
    >>> estimates = np.array([[-1.4 - 0.6j, -1.4 + 0.6j], [-1.6 + 1.2j, -1.6 - 1.2j]])
    >>> np.allclose(np.sort_complex(closed_loop_roots(num, den, gains, near=estimates)),
    ...             np.sort_complex(closed_loop_roots(num, den, gains)), rtol=1e-14, atol=0)
    True
    """
    order = den.size - 1
    with np.errstate(over="ignore"):   # beyond the doubles: the eigenvalues then name the range
        coeffs = den[None, :] + gains[:, None] * num[None, :]
    full_degree = np.abs(coeffs[:, 0]) > DEGREE_DROP * (abs(den[0]) + np.abs(gains) * abs(num[0]))
    if near is None or order == 0 or gains.size < POLISH_MIN_ROWS:
        return _eigen_roots(coeffs, gains, num, den, full_degree)
    candidates = np.flatnonzero(full_degree & np.isfinite(near).all(axis=1))
    polished, accepted = _polished(coeffs[candidates], near[candidates])
    roots = np.empty((gains.size, order), dtype=complex)
    done = np.zeros(gains.size, dtype=bool)
    done[candidates[accepted]] = True
    roots[done] = polished[accepted]
    if not done.all():
        rest = ~done
        roots[rest] = _eigen_roots(coeffs[rest], gains[rest], num, den, full_degree[rest])
    return roots


#: Batches smaller than this go to eigenvalues even with estimates (polishing costs a few
#: dozen array operations whatever the batch size; eigenvalues cost per row).
POLISH_MIN_ROWS: int = 64
#: Newton steps that polish estimated roots in :func:`closed_loop_roots`.
NEWTON_STEPS: int = 3
#: Largest componentwise backward error accepted for polished roots (see closed_loop_roots).
BACKWARD_TOLERANCE: float = 1e-10


def _polished(coeffs: np.ndarray, estimates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Newton-polished roots of the rows of ``coeffs``, and which rows pass the backward check."""
    # Roots and coefficients are held transposed, one row per root or power, so that every
    # operation runs over contiguous rows of all polynomials at once.
    monic = (coeffs / coeffs[:, :1]).T.astype(complex, order="C")
    order = estimates.shape[1]
    roots = estimates.T.astype(complex, order="C")
    with np.errstate(all="ignore"):
        for _ in range(NEWTON_STEPS):
            # Horner's scheme for the monic polynomial and its derivative, in place
            value, slope = roots + monic[1], np.ones_like(roots)
            for j in range(2, order + 1):
                slope *= roots
                slope += value
                value *= roots
                value += monic[j]
            roots = roots - value / slope
        # prod (s - r_i), and the same product of the magnitudes |r_i| as the error scale
        product = np.zeros((order + 1, roots.shape[1]), dtype=complex)
        scale = np.zeros((order + 1, roots.shape[1]))
        product[0], scale[0] = 1.0, 1.0
        magnitudes = np.abs(roots)
        for i in range(order):
            product[1:i + 2] -= roots[i] * product[:i + 1]
            scale[1:i + 2] += magnitudes[i] * scale[:i + 1]
        accepted = (np.abs(product - monic) <= BACKWARD_TOLERANCE * scale).all(axis=0)
    # Real coefficients: each root is paired with the nearest conjugate of a root (itself for a
    # real one) and both are made exact conjugates (a real root exactly real), as eigenvalues
    # come; a row whose pairing is not mutual goes to eigenvalues.
    partner = np.abs(roots[:, None, :] - roots.conj()[None, :, :]).argmin(axis=1)
    accepted &= (np.take_along_axis(partner, partner, axis=0)
                 == np.arange(order)[:, None]).all(axis=0)
    roots = (roots + np.take_along_axis(roots, partner, axis=0).conj()) / 2
    return roots.T, accepted


def _eigen_roots(coeffs: np.ndarray, gains: np.ndarray, num: np.ndarray, den: np.ndarray,
                 full_degree: np.ndarray) -> np.ndarray:
    """Roots of the rows of ``coeffs`` from eigenvalues, ``inf`` where the degree drops."""
    if full_degree.all():
        return _finite_eigvals(companion_matrices(coeffs))
    order = den.size - 1
    size = np.abs(den)[None, :] + np.abs(gains)[:, None] * np.abs(num)[None, :]
    vanishing = np.abs(coeffs) <= DEGREE_DROP * size
    leading = np.cumprod(vanishing, axis=1).sum(axis=1)
    roots = np.full((gains.size, order), np.inf, dtype=complex)
    for drop in np.unique(leading):
        rows = np.flatnonzero(leading == drop)
        degree = order - int(drop)
        if degree < 0:
            raise DegenerateLocusError(
                f"d(s) + K n(s) vanishes identically at K = {gains[rows[0]]:g}; d(s) is a "
                "multiple of n(s) there, so the locus is not defined: cancel the common factor")
        if degree == 0:
            continue
        roots[rows, :degree] = _finite_eigvals(companion_matrices(coeffs[rows, int(drop):]))
    return roots


def _finite_eigvals(matrices: np.ndarray) -> np.ndarray:
    """The eigenvalues of a stack of companion matrices, or :class:`LocusRangeError` when one
    holds an infinity or a NaN (a coefficient of d(s) + K n(s) over the leading one passed
    double precision's range at that gain; numpy raised ``LinAlgError``)."""
    if not np.isfinite(matrices).all():
        raise LocusRangeError(
            "at a gain of the trace a root of d(s) + K n(s) lies beyond the range of double "
            f"precision (a coefficient over the leading one passes 1e308); {RESCALE}")
    return np.linalg.eigvals(matrices)


def companion_matrices(coeffs: np.ndarray) -> np.ndarray:
    """Companion matrices, shape (m, r, r), of the rows of ``coeffs`` (m, r + 1)."""
    rows, degree = coeffs.shape[0], coeffs.shape[1] - 1
    companion = np.zeros((rows, degree * degree))
    companion[:, :degree] = coeffs[:, 1:] / -coeffs[:, :1]
    companion[:, degree::degree + 1] = 1.0  # the subdiagonal
    return companion.reshape(rows, degree, degree)


_SQUARE_LIMIT = 1e150   # distances below this square well within the doubles, n at a time


def _squared(distance: np.ndarray) -> np.ndarray:
    """The squares of ``distance``, divided by the square of its largest entry where they would
    overflow (the same assignment minimises both totals)."""
    largest = float(distance.max(initial=0.0))
    if largest < _SQUARE_LIMIT:
        return distance ** 2
    return (distance / largest) ** 2


def pair_permutations(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """For each row pair, the optimal assignment of the roots of ``after`` to those of ``before``.

    Entry [i, j] is the index in after[i] of the root that continues root before[i, j], chosen
    to minimise the total squared displacement (:func:`rootlocus.assignment.optimal_assignment`,
    which chooses as scipy.optimize.linear_sum_assignment does, ties included). Where
    every root's nearest successor is distinct, that choice attains the lower bound of the
    total and is therefore the optimal assignment already; only the other pairs (where the
    nearest-neighbour match is ambiguous) go to the solver.

    Examples
    --------
    >>> import numpy as np
    >>> pair_permutations(np.array([[1.0 + 0j, 2.0]]), np.array([[2.1 + 0j, 0.9]])).tolist()
    [[1, 0]]
    """
    order = before.shape[1]
    if np.isfinite(before).all() and np.isfinite(after).all():
        distance = np.abs(after[:, None, :] - before[:, :, None])
        choice = distance.argmin(axis=2)
        for i in _not_permutations(choice):
            choice[i] = optimal_assignment(_squared(distance[i]))
        return choice
    finite_before, finite_after = np.isfinite(before)[:, :, None], np.isfinite(after)[:, None, :]
    both = finite_before & finite_after
    with np.errstate(invalid="ignore"):
        delta = np.where(both, after[:, None, :] - before[:, :, None], 0)
    squared = delta.real ** 2 + delta.imag ** 2
    # Finite costs scaled into [0, 1] per pair, so that one finite-to-inf match (cost
    # order + 1) outweighs any sum of them without swamping their differences.
    squared = squared / np.maximum(squared.max(axis=(1, 2), keepdims=True), np.finfo(float).tiny)
    cost = np.where(both, squared, np.where(finite_before | finite_after, order + 1.0, 0.0))
    choice = np.argmin(cost, axis=2)
    for i in _not_permutations(choice):
        choice[i] = optimal_assignment(cost[i])
    return choice


def _not_permutations(choice: np.ndarray) -> np.ndarray:
    """Indices of the rows of ``choice`` (m, n) that are not permutations of range(n)."""
    order = choice.shape[1]
    if order >= 63:
        return np.flatnonzero((np.sort(choice, axis=1) != np.arange(order)).any(axis=1))
    # A row is a permutation when its entries, as bits, fill the lowest ``order`` bits: the
    # columns are added one by one (no reduction along the short rows).
    bits = np.zeros(choice.shape[0], dtype=np.int64)
    for column in choice.T:
        bits |= np.left_shift(1, column)
    return np.flatnonzero(bits != (1 << order) - 1)


#: Up to this many matchings other than the identity, :func:`follow_branches` composes them
#: one by one; more are composed by doubling.
FEW_REORDERINGS: int = 32


def follow_branches(roots: np.ndarray, permutations: np.ndarray) -> np.ndarray:
    """Reorder each row so that column j follows one branch (composing the pair matchings).

    Row 0 is sorted by real, then imaginary part; row i + 1 takes, for each branch, the root
    that ``permutations[i]`` pairs with it. A locus' matchings are mostly the identity: the
    others (at most :data:`FEW_REORDERINGS` of them) are composed one by one and each
    composition holds until the next; more are composed by doubling (log2 m vectorised steps).

    Examples
    --------
    >>> import numpy as np
    >>> roots = np.array([[2.0 + 0j, 1.0], [1.1, 2.1], [2.2, 1.2]])
    >>> pair_permutations(roots[:-1], roots[1:]).tolist()
    [[1, 0], [1, 0]]
    >>> follow_branches(roots, np.array([[1, 0], [1, 0]])).real.tolist()
    [[1.0, 2.0], [1.1, 2.1], [1.2, 2.2]]
    """
    rows, order = roots.shape
    first = np.lexsort((roots[0].imag, roots[0].real))
    reordering = np.flatnonzero((permutations != np.arange(order)).any(axis=1))
    if reordering.size <= FEW_REORDERINGS:
        # index[i] = permutations[i - 1][index[i - 1]] changes only after a reordering row
        states = [first]
        for row in reordering:
            states.append(permutations[row][states[-1]])
        changes = np.zeros(rows, dtype=np.intp)
        changes[reordering + 1] = 1
        index = np.array(states)[np.cumsum(changes)]
        return np.take(roots.ravel(), index + (order * np.arange(rows))[:, None])
    index = np.empty((rows, order), dtype=np.intp)
    index[0] = first
    index[1:] = permutations
    span = 1
    while span < rows:
        # index[i] becomes index[i] composed with index[i - span], for every i >= span at once
        offsets = (order * np.arange(rows - span))[:, None]
        index[span:] = np.take(index[span:].ravel(), index[:-span] + offsets)
        span *= 2
    return np.take(roots.ravel(), index + (order * np.arange(rows))[:, None])

