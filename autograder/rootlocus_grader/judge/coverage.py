"""``coverage``: how much of a root locus a student's points draw, wherever they were placed.

The true locus is sampled once per question (:func:`branch_samples`): points evenly spaced by
relative arc length ``|ds| / max(|s|, s_floor)`` along each branch, each with its branch, its
position along it, the gain there (as ``log10 |k|``) and the straight run it belongs to
(:func:`straight_runs`). A student's points that lie on the locus then *mark* the samples
near them, and the stretch of a branch between two marks is drawn when the marks are close
along it, in length or in gain, or when a step of the student's line joins them along a
straight run (:func:`covered`).

Only the marks and the steps between marked points count, never where the points sit
between samples: adding a point on the locus adds marks and splits gaps into shorter ones,
so the covered set can only grow. That holds for any two samplings one of which holds the
other's points, and makes the measure depend on how densely a locus is sampled, not on where
the samples fall.

Examples
--------
>>> import numpy as np
>>> line = np.linspace(-3.0, -1.0, 201) + 0j                 # one straight branch, |s| from 1 to 3
>>> gains = np.linspace(0.0, 2.0, 201)
>>> samples = branch_samples([line], gains, 0.02, 0.1, 3.0, 100)
>>> int(np.sum(samples.inside)), bool(np.all(samples.run == samples.run[0]))
(100, True)
>>> ends = np.array([-3.0 + 0j, -1.0 + 0j])                  # its two ends, as dots: a gap
>>> float(np.mean(covered(samples, ends, ends[:0], ends[:0], 0.04, 0.1)))
0.08
>>> float(np.mean(covered(samples, ends, ends[:1], ends[1:], 0.04, 0.1)))   # one step: drawn
1.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LOCUS_GAP = 0.5
"""Two marks on one branch at most this far apart along it, in relative arc length (the
length of the branch between them measured relative to |s|), draw the branch between them:
an honest sampling steps a few percent of |s| at a time, a sampling that leaves out a loop or
a stretch leaves a gap of about |s| or more."""

LOCUS_GAIN_GAP = 0.2
"""Two marks on one branch whose gains differ by at most this many decades (a factor of
1.58) draw the branch between them, whatever its length: where the roots move fastest, next
to a point where branches meet, any sampling of the gain leaves long steps, and a sampling
uniform in log |k| at ten or more gains per decade (each gain moved by up to a third of a
step, even) never leaves a wider one. The gain of a mark is the gain of the true locus where
it lies (a figure carries no gains), so this, too, is independent of placement. A stretch
of the locus passed in less than this factor of gain but missing from a drawing (a loop
left out between two points on either side of it) is taken as drawn."""

LOCUS_RUN_TOLERANCE = 0.25
"""A straight run is a stretch of a branch lying within this share of the tolerance of the
chord between its ends (relative to |s|): a step of a student's line between two points on
the locus in one run lies on the locus, within 1.25 tolerances at most."""

LOCUS_BEYOND = 8.0
"""The samples go on past the reach R out to this many times it (they are not counted in the
share covered), so that a step of a student's line from inside the reach to beyond it is
joined as the steps inside it are."""


def threshold(points: np.ndarray, tolerance: float, s_floor: float) -> np.ndarray:
    """The distance allowed at each point: ``tolerance * max(|p|, s_floor)``."""
    return tolerance * np.maximum(np.abs(points), s_floor)


FAR = 1e100
"""Points beyond this magnitude are pulled in to it before any distance is taken (their
squares would overflow)."""


def pulled(points: np.ndarray) -> np.ndarray:
    """Points with magnitudes beyond :data:`FAR` pulled in to it (a k-d tree of values near the
    float maximum would overflow its distances)."""
    with np.errstate(invalid="ignore", over="ignore"):
        size = np.abs(points)
        scale = np.where(size > FAR, FAR / np.maximum(size, FAR), 1.0)
    return points * scale


def plane(points: np.ndarray) -> np.ndarray:
    """Complex points as (x, y) rows."""
    return np.column_stack([points.real, points.imag])


class Targets:
    """A set of points (deduplicated, pulled in from the float maximum) and a k-d tree of
    them, asked for the distance from other points to the nearest of them.

    Building costs O(m log m) for m targets, each query O(log m) a distinct point.
    """

    def __init__(self, targets: np.ndarray) -> None:
        from scipy.spatial import cKDTree

        distinct = np.unique(pulled(targets))
        self._tree = cKDTree(plane(distinct)) if len(distinct) else None

    def distance(self, points: np.ndarray) -> np.ndarray:
        """For each point, the distance to the nearest target (inf when there is none);
        duplicates among ``points`` are queried once."""
        if self._tree is None:
            return np.full(len(points), np.inf)
        distinct, inverse = np.unique(pulled(points), return_inverse=True)
        distance, _ = self._tree.query(plane(distinct))
        return distance[np.ravel(inverse)] if len(points) else distance


@dataclass(frozen=True, eq=False)
class Samples:
    """A true locus sampled for coverage: read-only arrays, one entry per sample, branch by
    branch and in order along each branch.

    Attributes
    ----------
    points
        The samples, complex.
    branch
        The branch each lies on (0 to n - 1, n the number of open-loop poles).
    position
        Its relative arc length along its branch, from the branch's first sample.
    decade
        ``log10 |k|`` of the gain at it (``-inf`` at k = 0).
    run
        The straight run it belongs to (an id shared by no other branch).
    inside
        Whether it lies within the reach (only those count in a share covered).
    """

    points: np.ndarray
    branch: np.ndarray
    position: np.ndarray
    decade: np.ndarray
    run: np.ndarray
    inside: np.ndarray


def branch_samples(branches: list[np.ndarray], gains: np.ndarray, tolerance: float,
                   s_floor: float, reach: float, count: int) -> Samples:
    """``count`` samples evenly spaced by relative arc length along the branches within
    |s| <= ``reach``, and more at the same spacing out to :data:`LOCUS_BEYOND` times it.

    ``branches[j][i]`` is the root of branch j at gain ``gains[i]`` (gains in order of |k|).
    The relative length of a step from a to b is ``|b - a| / max(|m|, s_floor)``, m its
    middle (the steps are a small fraction of ``|m|``). A step longer than the allowed
    distance ``tolerance * max(|m|, s_floor)`` is not a piece of the locus (roots missing
    between the two rows) and is left out.
    """
    rows = []
    magnitudes = np.abs(np.asarray(gains, dtype=float))
    for index, branch in enumerate(branches):
        a, b = branch[:-1], branch[1:]
        ka, kb = magnitudes[:-1], magnitudes[1:]
        with np.errstate(invalid="ignore", over="ignore"):
            middle = (a + b) / 2
            good = (np.isfinite(a) & np.isfinite(b)
                    & (np.abs(middle) <= LOCUS_BEYOND * reach)
                    & (np.abs(b - a) <= threshold(middle, tolerance, s_floor)))
        a, b, ka, kb, middle = a[good], b[good], ka[good], kb[good], middle[good]
        length = np.abs(b - a) / np.maximum(np.abs(middle), s_floor)
        before = np.concatenate([[0.0], np.cumsum(length)[:-1]])
        rows.append((a, b - a, ka, kb - ka, length, before, np.abs(middle) <= reach,
                     np.full(len(a), index)))
    start, step, k_start, k_step, length, before, inside, label = (
        np.concatenate(column) for column in zip(*rows))
    spacing = float(np.sum(length[inside])) / count
    if spacing == 0:
        empty = np.array([], dtype=float)
        return Samples(points=empty.astype(complex), branch=empty.astype(int),
                       position=empty, decade=empty, run=empty.astype(int),
                       inside=empty.astype(bool))
    parts = []
    for part, total in ((inside, count), (~inside, None)):
        ends = np.cumsum(length[part])
        if len(ends) == 0:
            continue
        taken = total if total is not None else int(ends[-1] // spacing)
        positions = (np.arange(taken) + 0.5) * spacing
        index = np.minimum(np.searchsorted(ends, positions, side="right"), len(ends) - 1)
        into = np.clip((positions - (ends[index] - length[part][index]))
                       / np.maximum(length[part][index], 1e-300), 0.0, 1.0)
        parts.append((start[part][index] + into * step[part][index],
                      label[part][index],
                      before[part][index] + into * length[part][index],
                      k_start[part][index] + into * k_step[part][index],
                      np.full(taken, total is not None)))
    points, branch, position, gain, within = (np.concatenate(column) for column in zip(*parts))
    order = np.lexsort((position, branch))
    points, branch, position, within = points[order], branch[order], position[order], \
        within[order]
    with np.errstate(divide="ignore"):
        decade = np.log10(gain[order])
    run = straight_runs(points, branch, tolerance, s_floor)
    for array in (points, branch, position, decade, run, within):
        array.setflags(write=False)
    return Samples(points=points, branch=branch, position=position, decade=decade, run=run,
                   inside=within)


def _straight(points: np.ndarray, scale: np.ndarray, first: int, last: int,
              allowed: float) -> bool:
    """Whether the samples ``first..last`` lie within ``allowed * scale`` of the chord between
    the two (all of them at once)."""
    a, b = points[first], points[last]
    inner = points[first + 1:last]
    chord = b - a
    size = abs(chord) ** 2
    t = np.clip(np.real((inner - a) * np.conj(chord)) / size, 0.0, 1.0) if size > 0 else 0.0
    return bool(np.all(np.abs(inner - (a + t * chord)) <= allowed * scale[first + 1:last]))


def straight_runs(points: np.ndarray, branch: np.ndarray, tolerance: float,
                  s_floor: float) -> np.ndarray:
    """The straight run of every sample: each branch cut, from its start, into maximal
    stretches whose samples lie within :data:`LOCUS_RUN_TOLERANCE` of the tolerance (relative
    to ``max(|s|, s_floor)``) of the chord between the stretch's ends.

    Each run is found by doubling, then halving, its length, at a cost of O(L log L) for a
    run of L samples. A real-axis segment, a straight line, an asymptote far out are one run
    each; a curved stretch is cut into runs a fraction of |s| long.
    """
    run = np.empty(len(points), dtype=int)
    scale = np.maximum(np.abs(points), s_floor)
    allowed = LOCUS_RUN_TOLERANCE * tolerance
    label = 0
    for j in np.unique(branch):
        where = np.flatnonzero(branch == j)
        mine, mine_scale = points[where], scale[where]
        first = 0
        while first < len(mine):
            good, stride, bad = first, 1, None
            while bad is None:
                nxt = min(good + stride, len(mine) - 1)
                if nxt == good:
                    break
                if _straight(mine, mine_scale, first, nxt, allowed):
                    good, stride = nxt, stride * 2
                else:
                    bad = nxt
            while bad is not None and bad - good > 1:
                middle = (good + bad) // 2
                if _straight(mine, mine_scale, first, middle, allowed):
                    good = middle
                else:
                    bad = middle
            run[where[first:good + 1]] = label
            label += 1
            first = good + 1
    return run


def covered(samples: Samples, marks: np.ndarray, step_from: np.ndarray, step_to: np.ndarray,
            near: float, s_floor: float) -> np.ndarray:
    """Which samples a student's locus draws.

    A sample is *marked* when one of ``marks`` (the student's points that lie on the locus)
    lies within ``near * max(|s|, s_floor)`` of it. The stretch of a branch between two marks
    that follow each other along it is drawn when they are at most :data:`LOCUS_GAP` apart
    along it (relative arc length) or their gains at most :data:`LOCUS_GAIN_GAP` decades
    apart; and the stretch between the samples nearest the two ends of a step of a student's
    line (``step_from[i]`` to ``step_to[i]``, both ends on the locus and within ``near`` of
    a sample) is drawn when those samples lie in one straight run of one branch. Everything
    else is a gap.

    Adding a mark adds its samples and splits a gap between two marks into shorter ones, so
    more points on the locus never draw less. Cost: O((n + m) log(n + m)) for n marks and
    steps and m samples.
    """
    count = len(samples.points)
    drawn = np.zeros(count, dtype=bool)
    if count == 0 or len(marks) == 0:
        return drawn
    drawn = Targets(marks).distance(samples.points) <= threshold(samples.points, near, s_floor)
    change = np.zeros(count + 1, dtype=int)
    marked = np.flatnonzero(drawn)
    a, b = marked[:-1], marked[1:]
    with np.errstate(invalid="ignore"):
        close = (samples.branch[a] == samples.branch[b]) & (
            (samples.position[b] - samples.position[a] <= LOCUS_GAP)
            | (samples.decade[b] - samples.decade[a] <= LOCUS_GAIN_GAP))
    np.add.at(change, a[close], 1)
    np.add.at(change, b[close] + 1, -1)
    if len(step_from):
        from scipy.spatial import cKDTree

        tree = cKDTree(plane(samples.points))
        ends = pulled(np.concatenate([step_from, step_to]))
        distance, index = tree.query(plane(ends))
        near_enough = distance <= threshold(ends, near, s_floor)
        half = len(step_from)
        i, j = index[:half], index[half:]
        joined = near_enough[:half] & near_enough[half:] & (samples.run[i] == samples.run[j])
        low, high = np.minimum(i, j)[joined], np.maximum(i, j)[joined]
        np.add.at(change, low, 1)
        np.add.at(change, high + 1, -1)
    return drawn | (np.cumsum(change)[:-1] > 0)


__all__ = ["LOCUS_BEYOND", "LOCUS_GAIN_GAP", "LOCUS_GAP", "LOCUS_RUN_TOLERANCE", "Samples",
           "Targets", "branch_samples", "covered", "straight_runs", "threshold"]
