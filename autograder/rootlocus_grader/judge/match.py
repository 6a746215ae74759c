"""Matching two sets of values by an optimal assignment, NaN-safe.

Examples
--------
>>> import numpy as np
>>> got, want = np.array([2.0, 1.0]), np.array([1.0, 2.0, 3.0])
>>> distance = np.abs(got[:, None] - want[None, :])
>>> match(distance, np.full(3, 0.1))
([], [2], 2)
"""

from __future__ import annotations

import numpy as np


def assign(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Optimal assignment (rows to columns) minimising the total cost (finite costs only)."""
    from scipy.optimize import linear_sum_assignment

    if cost.size == 0:
        return np.array([], dtype=int), np.array([], dtype=int)
    return linear_sum_assignment(cost)


def match(distance: np.ndarray, tolerance: np.ndarray) -> tuple[list[int], list[int], int]:
    """Match as many answer items (rows) to reference items (columns) within tolerance as possible.

    ``distance[i, j]`` is between answer i and reference j, ``tolerance[j]`` the allowed
    distance to reference j; a NaN distance never matches. Returns (unmatched answer
    indices, unmatched reference indices, number of matches).
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        inside = np.isfinite(distance) & (distance <= tolerance[None, :])
        ratio = np.where(inside, distance / np.maximum(tolerance[None, :], 1e-300), 0.0)
    cost = np.where(inside, np.minimum(ratio, 1.0), 2.0)
    rows, cols = assign(cost)
    good = {(int(r), int(c)) for r, c in zip(rows, cols) if inside[r, c]}
    extra = sorted(set(range(distance.shape[0])) - {r for r, _ in good})
    missing = sorted(set(range(distance.shape[1])) - {c for _, c in good})
    return extra, missing, len(good)


def listed(texts: list[str], limit: int) -> str:
    """At most ``limit`` of ``texts`` joined by commas, then how many more (feedback never lists
    more of a student's non-matching values than the reference has values).

    Examples
    --------
    >>> listed(["1", "2", "3"], 2)
    '1, 2 and 1 more'
    """
    shown = ", ".join(texts[:max(limit, 0)])
    rest = len(texts) - max(limit, 0)
    if rest <= 0:
        return shown
    return f"{shown} and {rest} more" if shown else f"{rest} values"


__all__ = ["assign", "listed", "match"]
