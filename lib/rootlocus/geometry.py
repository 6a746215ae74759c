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
from scipy.optimize import linear_sum_assignment

from .errors import DegenerateLocusError

#: A leading coefficient of d + K n this small relative to |d_j| + |K n_j| is taken as zero.
DEGREE_DROP: float = 16 * np.finfo(float).eps


def closed_loop_roots(num: np.ndarray, den: np.ndarray, gains: np.ndarray) -> np.ndarray:
    """Roots of d(s) + K n(s) for every K, shape (m, n), in no particular order.

    A batch of companion matrices goes to numpy.linalg.eigvals at once. Where leading
    coefficients vanish (the escape gain of a system with deg n = deg d), the degree drops and
    the missing roots are ``inf``.
    """
    order = den.size - 1
    coeffs = den[None, :] + gains[:, None] * num[None, :]
    size = np.abs(den)[None, :] + np.abs(gains)[:, None] * np.abs(num)[None, :]
    vanishing = np.abs(coeffs) <= DEGREE_DROP * size
    leading = np.cumprod(vanishing, axis=1).sum(axis=1)
    if not leading.any():
        return np.linalg.eigvals(companion_matrices(coeffs))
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
        roots[rows, :degree] = np.linalg.eigvals(companion_matrices(coeffs[rows, int(drop):]))
    return roots


def companion_matrices(coeffs: np.ndarray) -> np.ndarray:
    """Companion matrices, shape (m, r, r), of the rows of ``coeffs`` (m, r + 1)."""
    degree = coeffs.shape[1] - 1
    companion = np.zeros((coeffs.shape[0], degree, degree))
    companion[:, 0, :] = -coeffs[:, 1:] / coeffs[:, :1]
    companion[:, np.arange(1, degree), np.arange(degree - 1)] = 1.0
    return companion


def pair_permutations(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """For each row pair, the optimal assignment of the roots of ``after`` to those of ``before``.

    Entry [i, j] is the index in after[i] of the root that continues root before[i, j], chosen
    to minimise the total squared displacement (scipy.optimize.linear_sum_assignment). Where
    every root's nearest successor is distinct, that choice attains the lower bound of the
    total and is therefore the optimal assignment already; only the other pairs go to the
    solver.
    """
    order = before.shape[1]
    finite = bool(np.isfinite(before).all() and np.isfinite(after).all())
    before = before[:, :, None]
    after = after[:, None, :]
    if finite:
        delta = after - before
        cost = delta.real ** 2 + delta.imag ** 2
    else:
        finite_before, finite_after = np.isfinite(before), np.isfinite(after)
        both = finite_before & finite_after
        with np.errstate(invalid="ignore"):
            delta = np.where(both, after - before, 0)
        squared = delta.real ** 2 + delta.imag ** 2
        # Finite costs scaled into [0, 1] per pair, so that one finite-to-inf match (cost
        # order + 1) outweighs any sum of them without swamping their differences.
        squared = squared / np.maximum(squared.max(axis=(1, 2), keepdims=True),
                                       np.finfo(float).tiny)
        cost = np.where(both, squared, np.where(finite_before | finite_after, order + 1.0, 0.0))
    choice = np.argmin(cost, axis=2)
    distinct = (np.sort(choice, axis=1) == np.arange(order)).all(axis=1)
    for i in np.flatnonzero(~distinct):
        choice[i] = linear_sum_assignment(cost[i])[1]
    return choice


def follow_branches(roots: np.ndarray, permutations: np.ndarray) -> np.ndarray:
    """Reorder each row so that column j follows one branch (composing the pair matchings)."""
    first = np.lexsort((roots[0].imag, roots[0].real))
    index = np.vstack([first[None, :], permutations])
    span = 1
    while span < index.shape[0]:
        index = np.vstack([index[:span], np.take_along_axis(index[span:], index[:-span], axis=1)])
        span *= 2
    return np.take_along_axis(roots, index, axis=1)
