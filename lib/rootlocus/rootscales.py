"""Roots of a float polynomial whose roots lie at scales far apart, each found at its own scale.

numpy takes the roots of a polynomial as the eigenvalues of its companion matrix, which have
errors of about the machine epsilon times the largest root. A root 1e20 times smaller than the
largest then has no correct digit: ``np.roots([1, 1e290, 0, 3e284])`` gives 0 for the two roots
near +-1.7e-3j. The sizes of the roots can be read off the coefficients before any root is
found: they are the exponentials of minus the slopes of the polynomial's Newton polygon, the
upper convex hull of the points (j, log|c_j|) for the coefficients c_j of s**j (the tropical
roots; each segment holds as many roots as its width). Where two consecutive sizes are more than
:data:`SEPARATION` apart, the roots fall into groups; each group's roots are found as those of
the polynomial in x = s / tau with tau the group's size, scaled so that its largest coefficient
is 1 (in logarithms, so that no scaled coefficient overflows), where they are of size about 1
and the eigenvalue solver gives them to a few units of the machine epsilon relative to their
size. A polynomial whose roots form one group is left to numpy as it is.

Examples
--------
>>> import numpy as np
>>> np.roots([1.0, 1e290, 0.0, 3e284])[1:].tolist()
[0.0, 0.0]
>>> found = graded_roots(np.array([1.0, 1e290, 0.0, 3e284]))
>>> small = sorted(found, key=abs)[:2]                 # +-j sqrt(3e-6), to 1e-14 of their size
>>> bool(np.allclose(small, [-1j * np.sqrt(3e-6), 1j * np.sqrt(3e-6)], rtol=1e-14, atol=0))
True
"""

from __future__ import annotations

import math

import numpy as np
from scipy import linalg

#: Ratio of two consecutive root sizes of the Newton polygon beyond which their roots are found
#: apart (at each one's own scale); within it the companion matrix's errors, about the machine
#: epsilon times the ratio relative to the smaller root, stay below 1e-10.
SEPARATION = 1e2


def newton_polygon(coefficients: np.ndarray) -> list[tuple[float, int]]:
    """The root sizes the Newton polygon of ``coefficients`` (highest power first, nonzero
    first and last) gives: ``(log|r|, count)`` for each segment, smallest size first.

    Examples
    --------
    >>> polygon = newton_polygon(np.array([1.0, 3.0, 2.0]))       # roots -1 and -2
    >>> [(round(math.exp(size), 6), count) for size, count in polygon]
    [(0.666667, 1), (3.0, 1)]
    >>> [(round(math.exp(size), 6), count) for size, count in newton_polygon(np.array([1.0, 0.0, 2.0]))]
    [(1.414214, 2)]
    >>> [(round(size / math.log(10), 3), count)
    ...  for size, count in newton_polygon(np.array([1.0, 1e290, 0.0, 3e284]))]
    [(-2.761, 2), (290.0, 1)]
    """
    degree = coefficients.size - 1
    points = [(degree - index, math.log(abs(float(c))))
              for index, c in enumerate(coefficients) if c != 0]
    points.sort()                                        # by power, lowest first
    hull: list[tuple[int, float]] = []
    for point in points:                                 # upper hull, left to right
        while len(hull) >= 2 and _not_above(hull[-2], hull[-1], point):
            hull.pop()
        hull.append(point)
    return [(-(right[1] - left[1]) / (right[0] - left[0]), right[0] - left[0])
            for left, right in zip(hull, hull[1:])]


def _not_above(first: tuple[int, float], middle: tuple[int, float], last: tuple[int, float]
               ) -> bool:
    """Whether ``middle`` lies on or below the line from ``first`` to ``last``."""
    cross = ((middle[0] - first[0]) * (last[1] - first[1])
             - (middle[1] - first[1]) * (last[0] - first[0]))
    return cross >= 0


def root_groups(coefficients: np.ndarray) -> list[tuple[float, int]]:
    """The groups of the roots: ``(log tau, count)`` with tau the geometric mean of the sizes
    the group's segments give (weighted by their counts), smallest first; consecutive sizes
    within :data:`SEPARATION` of each other are one group.

    Examples
    --------
    >>> [(round(math.exp(size), 6), count) for size, count in root_groups(np.array([1.0, 3.0, 2.0]))]
    [(1.414214, 2)]
    >>> [count for _, count in root_groups(np.array([1.0, 1e290, 0.0, 3e284]))]
    [2, 1]
    """
    groups: list[list[tuple[float, int]]] = []
    for size, count in newton_polygon(coefficients):
        if groups and size - groups[-1][-1][0] <= math.log(SEPARATION):
            groups[-1].append((size, count))
        else:
            groups.append([(size, count)])
    return [(sum(size * count for size, count in group) / sum(count for _, count in group),
             sum(count for _, count in group)) for group in groups]


def graded_roots(coefficients: np.ndarray) -> np.ndarray:
    """The roots of the polynomial ``coefficients`` (highest power first, finite, leading one
    nonzero), each group at its own scale; the roots at 0 (trailing zero coefficients) are
    exact. One group: ``np.roots`` as it is.

    At a group's scale tau the polynomial's coefficients c_j tau**j are divided by the largest
    (in logarithms); those of the groups beyond it may underflow to 0, which is why the roots
    are the generalised eigenvalues of the companion pencil (the leading coefficient stays in
    the pencil instead of dividing the others), those beyond the group infinite or large.

    Examples
    --------
    >>> graded_roots(np.array([1.0, 3.0, 2.0])).tolist()
    [-2.0, -1.0]
    >>> graded_roots(np.array([1.0, 1e200 + 1.0, 1e200])).tolist()
    [-1.0, -1e+200]
    """
    nonzero = np.flatnonzero(coefficients)
    at_zero = coefficients.size - 1 - int(nonzero[-1])
    trimmed = coefficients[:int(nonzero[-1]) + 1]
    groups = root_groups(trimmed) if trimmed.size > 2 else []
    if len(groups) <= 1:
        return np.roots(coefficients)
    found = [np.zeros(at_zero, dtype=complex)]
    below = 0
    for scale, count in groups:
        roots = _pencil_roots(scaled_to(trimmed, scale)[0])
        roots = roots[np.argsort(np.abs(roots), kind="stable")]
        found.append(roots[below:below + count] * math.exp(scale))
        below += count
    roots = np.concatenate(found)
    return roots if np.any(roots.imag) else roots.real      # real when all are, as numpy's


def scaled_to(coefficients: np.ndarray, log_scale: float) -> tuple[np.ndarray, float]:
    """The polynomial in x = s / tau (tau = exp(log_scale)), its coefficients c_j tau**j
    divided by the largest of them, and the log of that largest: computed in logarithms, so
    that none overflows (those far below the largest underflow to 0).

    Examples
    --------
    >>> scaled, log_top = scaled_to(np.array([1.0, 1e200, 1e300]), math.log(1e100))
    >>> scaled.tolist(), round(log_top / math.log(10), 9)        # 1e200 x**2 + 1e300 x + 1e300
    ([0.01, 1.0, 1.0], 300.0)
    """
    powers = np.arange(coefficients.size - 1, -1, -1)
    with np.errstate(divide="ignore"):
        logs = np.log(np.abs(coefficients)) + powers * log_scale
    top = float(logs.max())
    with np.errstate(under="ignore"):
        return np.sign(coefficients) * np.exp(logs - top), top


def _pencil_roots(coefficients: np.ndarray) -> np.ndarray:
    """The roots of ``coefficients`` as the generalised eigenvalues of the companion pencil
    lambda B - A (B = diag(c_n, 1, ..., 1)); a leading coefficient of 0 gives an infinite one.

    Examples
    --------
    >>> sorted(_pencil_roots(np.array([0.0, 1.0, -2.0])).tolist(), key=abs)
    [(2+0j), (inf+0j)]
    """
    degree = coefficients.size - 1
    companion = np.zeros((degree, degree))
    companion[0] = -coefficients[1:]
    companion[np.arange(1, degree), np.arange(degree - 1)] = 1.0
    leading = np.eye(degree)
    leading[0, 0] = coefficients[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return linalg.eigvals(companion, leading, check_finite=False).astype(complex)


__all__ = ["SEPARATION", "graded_roots", "newton_polygon", "root_groups", "scaled_to"]
