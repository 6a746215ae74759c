"""``locus``: a sampled root locus that lies on the true locus and covers it, on every scale.

The credit rule, in two tests (:func:`on_locus` gives the details):

* precision: at least :data:`LOCUS_SHARE` (95 %) of the points drawn lie on the locus asked
  for, else no credit at all (a few points, a figure cluttered with guides, the other sign's
  locus);
* coverage, branch by branch: each of the n branches of the locus (one per open-loop pole)
  earns 1/n of the credit when the student's locus starts at its pole and covers 95 % of its
  length within the reach R, measured relative to |s| so that the slow roots near the origin
  count as much as the fast ones. Half the branches drawn earn half the credit; every branch
  of both modes, out to the reach, full credit.

Coverage depends on how densely the locus is drawn, not on where the points fall
(:mod:`rootlocus_grader.judge.coverage`): the student's points that lie on the locus mark the
reference samples near them, and a stretch between two marks is drawn when they are close
along the branch (in length relative to |s|, or in gain), or when a step of the student's
line joins them along a straight piece of the locus. More points on the locus can only add
marks and split gaps, so they never draw less.

The closed-loop roots and the branch matching come from the course library
(:mod:`rootlocus.geometry`), the one implementation the tracer uses too. A figure is judged for
the sign of k its question asks for: points that lie on the locus of the other sign are off
the locus, and a figure that draws both loci earns nothing for the one that was not asked.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from rootlocus_grader.codec.schema import FigureData
from rootlocus_grader.judge.base import Check, Problem
from rootlocus_grader.judge.base import tolerance as check_tolerance
from rootlocus_grader.judge.coverage import (FAR, Samples, Targets, branch_samples, covered,
                                             threshold)
from rootlocus_grader.judge.match import assign
from rootlocus_grader.judge.polynomial import read_coefficients
from rootlocus_grader.judge.read import marker_problem, real_vector, vector, wrong_type
from rootlocus_grader.judge.result import CheckResult

LOCUS_SHARE = 0.95
"""Share of points that must pass each of the locus tests (on the locus; covering it)."""

LOCUS_S_FLOOR = 0.1
"""Every distance of the locus check is relative: the distance from a point p to the other set
divided by ``max(|p|, s_floor)``, with ``s_floor`` this factor times the smallest nonzero pole
or zero magnitude of the open loop (times the reach R when every pole and zero is at the
origin); below it, next to the origin, distances are absolute. It plays the part of ``s_ref``
in the step metric of :func:`rootlocus.root_locus_map`, but larger: measured relative to |s|, a
branch that leaves or ends at the origin (or passes through it) has a length growing like
``log(1 / LOCUS_S_FLOOR)`` there, and that approach, below a tenth of the slowest pole or
zero, must not outweigh the slow mode itself."""

LOCUS_COVER_SAMPLES = 2000
"""Points along the true locus within the reach at which coverage is measured, evenly spaced by
relative arc length (``|ds| / max(|s|, s_floor)``, a length in the log-polar plane): the share
of them near the student's locus is the share of the locus covered, and a stretch of the slow
roots near the origin weighs as much as a stretch of the fast ones that is as many times
longer as it lies farther out."""

LOCUS_COVER_FACTOR = 2.0
"""A sample of the true locus is marked when a point of the student's that lies on the locus
is within ``LOCUS_COVER_FACTOR * tolerance`` of it, relative to its ``max(|s|, s_floor)``
(a point on the locus at the tolerance's edge still marks the samples beside it); whether
the points are in the right place is the on-locus test, at ``tolerance`` itself."""

LOCUS_MAX_GAINS = 40_000
"""Refining the reference locus stops once it has this many gains."""

def _system(reference: Any) -> tuple[np.ndarray, np.ndarray, int]:
    if not isinstance(reference, Mapping) or set(reference) != {"num", "den", "sign"}:
        raise Problem("a locus reference must be {'num': [...], 'den': [...], 'sign': 1 or -1}")
    sign = reference["sign"]
    if sign not in (1, -1) or isinstance(sign, bool):
        raise Problem(f"the sign of a locus must be 1 or -1, not {sign!r}")
    num = read_coefficients(reference["num"]).values
    den = read_coefficients(reference["den"]).values
    if np.any(np.abs(num.imag) > 0) or np.any(np.abs(den.imag) > 0) or not (
            np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise Problem("the open loop must have finite real coefficients")
    if len(num) == 0 or len(den) < 2 or len(num) > len(den):
        raise Problem("the open loop needs d(s) of degree >= 1 and a nonzero n(s) of degree "
                      "<= deg d(s)")
    return num.real, den.real, int(sign)


def _closed_loop_roots(num: np.ndarray, den: np.ndarray, gains: np.ndarray) -> np.ndarray:
    """Roots of d + k n for each k (:func:`rootlocus.geometry.closed_loop_roots`), shape
    (len(gains), deg d); a root lost where the degree drops is inf, and a row whose
    coefficients are not finite doubles (an overflowing gain) is all NaN."""
    from rootlocus.errors import DegenerateLocusError
    from rootlocus.geometry import closed_loop_roots

    padded = np.concatenate([np.zeros(len(den) - len(num)), num])
    with np.errstate(over="ignore", invalid="ignore"):
        usable = np.isfinite(gains) & np.all(np.isfinite(den[None, :] + gains[:, None]
                                                         * padded[None, :]), axis=1)
    roots = np.full((len(gains), len(den) - 1), np.nan + 0j)
    if np.any(usable):
        try:
            roots[usable] = closed_loop_roots(padded, den, gains[usable])
        except DegenerateLocusError as error:
            raise Problem(f"the open loop is degenerate: {error}") from None
    return roots


def _followed(rows: np.ndarray) -> np.ndarray:
    """Reorder each row of roots so that column j follows one branch from row to row
    (:func:`rootlocus.geometry.pair_permutations` and ``follow_branches``)."""
    from rootlocus.geometry import follow_branches, pair_permutations

    if len(rows) < 2:
        return rows.copy()
    with np.errstate(invalid="ignore"):
        clean = np.where(np.isfinite(rows) & (np.abs(rows) < FAR), rows, np.inf)
    return follow_branches(clean, pair_permutations(clean[:-1], clean[1:]))


def _poles_and_zeros(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.roots(den), np.roots(num) if len(num) > 1 else np.array([], dtype=complex)


def _reach(num: np.ndarray, den: np.ndarray) -> float:
    poles, zeros = _poles_and_zeros(num, den)
    sizes = [np.max(np.abs(poles)) if len(poles) else 0.0,
             np.max(np.abs(zeros)) if len(zeros) else 0.0]
    if len(poles) > len(zeros):
        sizes.append(abs((poles.sum() - zeros.sum()) / (len(poles) - len(zeros))))
    reach = 2.0 * max(sizes)
    return reach if reach > 0 else 1.0


def _s_floor(num: np.ndarray, den: np.ndarray, reach: float) -> float:
    """``LOCUS_S_FLOOR`` times the smallest nonzero pole or zero magnitude (see there).

    Examples
    --------
    >>> num, den = np.array([1.0, 0.0]), np.array([1.0, 2.57, 9.68, 0.0, 0.145])
    >>> round(_s_floor(num, den, _reach(num, den)), 6)    # the phugoid poles: |s| = 0.12242
    0.012242
    """
    poles, zeros = _poles_and_zeros(num, den)
    sizes = np.abs(np.concatenate([poles, zeros]))
    nonzero = sizes[sizes > 1e-12 * max(float(np.max(sizes, initial=0.0)), 1e-300)]
    return LOCUS_S_FLOOR * (float(np.min(nonzero)) if len(nonzero) else reach)


@dataclass(frozen=True, eq=False)
class _TrueLocus:
    """The true locus sampled for judging: read-only arrays, shared between calls.

    ``points`` are the vertices of every branch (any ``|s|``), spaced at most about a third
    of the allowed distance at them, and the zeros: the on-locus test of plotted points measures
    distances to them. ``samples`` (:class:`~rootlocus_grader.judge.coverage.Samples`) are
    evenly spaced by relative arc length along every branch, :data:`LOCUS_COVER_SAMPLES` of
    them within the reach (``cover``, on the branches ``branch``) and more beyond it: the
    share of those within the reach that a student's locus draws is the share of the locus
    it covers, branch by branch. ``starts`` are the open-loop poles, one per branch, where
    each branch starts at k = 0. ``s_floor`` is the floor of every relative distance (see
    :data:`LOCUS_S_FLOOR`).
    """

    points: np.ndarray
    samples: Samples
    starts: np.ndarray
    s_floor: float

    @property
    def cover(self) -> np.ndarray:
        """The samples within the reach."""
        return self.samples.points[self.samples.inside]

    @property
    def branch(self) -> np.ndarray:
        """The branch of each sample within the reach."""
        return self.samples.branch[self.samples.inside]


def _refined_roots(num: np.ndarray, den: np.ndarray, sign: int, tolerance: float,
                   s_floor: float) -> tuple[np.ndarray, np.ndarray]:
    """Gains in order of |k|, and the closed-loop roots, one row per gain, refined root by root.

    An interval of gains is halved while some root moves farther across it than a third of
    the distance allowed at that root (a relative step: a root far out moves on its own,
    larger scale, a slow root near the origin on its small one; a root sitting still near a
    zero never asks for more rows).
    """
    k_char = float(np.max(np.abs(den)) / np.max(np.abs(num)))
    gains = np.concatenate([[0.0], sign * k_char * np.logspace(-8, 8, 801)])
    roots = _closed_loop_roots(num, den, gains)
    for _ in range(16):
        a, b = roots[:-1], roots[1:]
        gap = np.abs(a[:, :, None] - b[:, None, :])
        gap = np.where(np.isnan(gap), np.inf, gap)
        forward = np.min(gap, axis=2)               # each root of a row to the next row
        backward = np.min(gap, axis=1)              # each root of the next row to this one
        with np.errstate(invalid="ignore"):
            coarse_a = forward > threshold(a, tolerance, s_floor) / 3
            coarse_b = backward > threshold(b, tolerance, s_floor) / 3
        usable = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
        coarse = np.flatnonzero(usable & (np.any(coarse_a, axis=1) | np.any(coarse_b, axis=1)))
        if len(coarse) == 0 or len(gains) > LOCUS_MAX_GAINS:
            break
        middle = (gains[coarse] + gains[coarse + 1]) / 2
        gains = np.concatenate([gains, middle])
        gains = gains[np.argsort(np.abs(gains), kind="stable")]
        roots = _closed_loop_roots(num, den, gains)
    return gains, roots


def _thinned(branch: np.ndarray, tolerance: float, s_floor: float) -> np.ndarray:
    """The vertices of one branch, keeping one about every third of the allowed distance."""
    branch = branch[np.isfinite(branch)]
    if len(branch) < 3:
        return branch
    steps = np.abs(np.diff(branch)) / (threshold(branch[:-1], tolerance, s_floor) / 3)
    units = np.floor(np.concatenate([[0.0], np.cumsum(steps)]))
    keep = np.concatenate([[True], units[1:] != units[:-1]])
    keep[-1] = True
    return branch[keep]


@functools.lru_cache(maxsize=64)
def _reference_locus(num: tuple[float, ...], den: tuple[float, ...], sign: int,
                     tolerance: float, reach: float) -> _TrueLocus:
    """The true locus of d + k n for gains of ``sign``, computed once per grader process."""
    num_array, den_array = np.array(num), np.array(den)
    s_floor = _s_floor(num_array, den_array, reach)
    gains, roots = _refined_roots(num_array, den_array, sign, tolerance, s_floor)
    tracked = _followed(roots)
    branches = [tracked[:, j] for j in range(tracked.shape[1])]
    _, zeros = _poles_and_zeros(num_array, den_array)
    points = np.concatenate([_thinned(b, tolerance, s_floor) for b in branches]
                            + [zeros.astype(complex)])
    samples = branch_samples(branches, gains, tolerance, s_floor, reach, LOCUS_COVER_SAMPLES)
    starts = tracked[0].copy()
    for array in (points, starts):
        array.setflags(write=False)
    return _TrueLocus(points=points, samples=samples, starts=starts, s_floor=s_floor)


def _true_locus(num: np.ndarray, den: np.ndarray, sign: int, tolerance: float,
                reach: float) -> _TrueLocus:
    """:func:`_reference_locus` for coefficient arrays (made hashable for its cache)."""
    return _reference_locus(tuple(float(c) for c in num), tuple(float(c) for c in den),
                            int(sign), float(tolerance), float(reach))


def _nearest(points: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """For each point, the distance to the nearest target (targets deduplicated first)."""
    return Targets(targets).distance(points)


def _far(points: np.ndarray) -> np.ndarray:
    """Which points lie beyond :data:`FAR` (or have no finite magnitude): never on a locus."""
    with np.errstate(over="ignore", invalid="ignore"):
        return ~(np.abs(points) <= FAR)


def _percent(share: float) -> str:
    """A share in whole percent, rounded down (so 94.9 % reads 94 %, short of a 95 % bar)."""
    return f"{math.floor(share * 100 + 1e-9)}%"


@dataclass(frozen=True)
class _Coverage:
    """How a student's locus covers the true one: the share of all of it, and per branch
    whether it starts at its pole and whether it is drawn (started, and covered to
    :data:`LOCUS_SHARE` of its length)."""

    share: float
    started: np.ndarray
    drawn: np.ndarray


def _coverage(drawn: _Drawn, on_true: Callable[[np.ndarray], np.ndarray], true: _TrueLocus,
              near: float) -> _Coverage:
    """How ``drawn`` covers ``true``: the points of its lines or branches that lie on the locus
    (``on_true``) mark the samples within ``near`` of them, relative to ``max(|s|, s_floor)``,
    and the steps of its lines between two such points may join them
    (:func:`rootlocus_grader.judge.coverage.covered`)."""
    marks, froms, tos = [], [], []
    for line in drawn.branches:
        line = line[np.isfinite(line)]
        on = on_true(line)
        marks.append(line[on])
        both = on[:-1] & on[1:]
        froms.append(line[:-1][both])
        tos.append(line[1:][both])
    empty = np.array([], dtype=complex)
    marks_at = np.concatenate(marks) if marks else empty
    step_from = np.concatenate(froms) if froms else empty
    step_to = np.concatenate(tos) if tos else empty
    hit = covered(true.samples, marks_at, step_from, step_to, near, true.s_floor)
    inside = true.samples.inside
    hit, branch = hit[inside], true.samples.branch[inside]
    started = Targets(marks_at).distance(true.starts) <= threshold(true.starts, near, true.s_floor)
    drawn_branch = np.zeros(len(true.starts), dtype=bool)
    for j in range(len(true.starts)):
        mine = branch == j
        share = float(np.mean(hit[mine])) if np.any(mine) else 1.0
        drawn_branch[j] = bool(started[j]) and share >= LOCUS_SHARE
    return _Coverage(share=float(np.mean(hit)) if len(hit) else 1.0, started=started,
                     drawn=drawn_branch)


@dataclass(frozen=True, eq=False)
class LocusReference:
    """A locus question's reference, read once: the open loop, the sign asked, and the true loci
    of both signs sampled for judging (the other sign's to tell a figure that draws it)."""

    num: np.ndarray
    den: np.ndarray
    sign: int
    reach: float
    poles: np.ndarray
    true: _TrueLocus
    other: _TrueLocus


@dataclass(frozen=True, eq=False)
class _Drawn:
    """A student's locus, read: its finite points, per-point flags when the gains are known
    (on the asked locus at their gain; on the other sign's), its branches or lines, a note."""

    points: np.ndarray
    on: np.ndarray | None
    on_other: np.ndarray | None
    branches: list[np.ndarray]
    note: str
    figure: bool


def _sign_words(sign: int) -> str:
    return "k > 0" if sign > 0 else "k < 0"


@dataclass(frozen=True, repr=False)
class _OnLocus(Check):
    factory: ClassVar[str] = "on_locus"
    kind: ClassVar[str] = "locus"
    tolerance: float = 0.02

    def __post_init__(self) -> None:
        check_tolerance("tolerance", self.tolerance, positive=True)

    def read_reference(self, reference: Any) -> LocusReference:
        num, den, sign = _system(reference)
        reach = _reach(num, den)
        poles, _ = _poles_and_zeros(num, den)
        return LocusReference(num=num, den=den, sign=sign, reach=reach, poles=poles,
                              true=_true_locus(num, den, sign, self.tolerance, reach),
                              other=_true_locus(num, den, -sign, self.tolerance, reach))

    def _gains_and_roots(self, answer: Mapping[str, Any], want: LocusReference) -> _Drawn:
        gains = real_vector(answer["gains"], "a list or 1-d array of gains")
        if len(gains) == 0 or not np.all(np.isfinite(gains)):
            raise Problem("the gains must be a non-empty list or 1-d array of finite real numbers")
        roots = answer["roots"]
        order = len(want.den) - 1
        if isinstance(roots, list):
            rows = [vector(row, "rows of roots") for row in roots] \
                if all(isinstance(r, (list, np.ndarray)) for r in roots) else None
            if rows is not None and len({len(r) for r in rows}) > 1:
                raise Problem("the rows of roots have different lengths")
            roots = np.array(rows) if rows is not None else vector(roots, "rows of roots")
        if not isinstance(roots, np.ndarray) or roots.dtype.kind not in "iufc":
            raise wrong_type(roots, f"an array of roots of shape ({len(gains)}, {order})")
        note = ""
        if roots.ndim == 1 and order == 1:
            roots = roots[:, None]
        if roots.shape == (order, len(gains)) and order != len(gains):
            roots, note = roots.T, " (your roots array was transposed: one row per gain)"
        if roots.shape != (len(gains), order):
            raise Problem(f"the roots must have shape ({len(gains)}, {order}): one row of "
                          f"{order} roots per gain; got shape {roots.shape}")
        roots = roots.astype(complex)
        sign = want.sign
        if sign < 0 and np.all(gains >= 0):
            gains, note = -gains, note + " (your gains were read as magnitudes of negative gains)"
        true = _closed_loop_roots(want.num, want.den, gains)
        s_floor = want.true.s_floor
        on_any = np.zeros(roots.shape, dtype=bool)
        for i in range(len(gains)):
            with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
                relative = (np.abs(roots[i][:, None] - true[i][None, :])
                            / np.maximum(np.abs(roots[i]), s_floor)[:, None])
            relative = np.where(np.isfinite(relative), relative, 1e300)
            rows, cols = assign(relative)
            on_any[i, rows] = relative[rows, cols] <= self.tolerance
        right_sign = np.repeat((sign * gains >= 0)[:, None], order, axis=1)
        order_by_gain = np.argsort(gains, kind="stable")
        followed = _followed(roots[order_by_gain])
        branches = [followed[:, j] for j in range(followed.shape[1])]
        finite = np.isfinite(roots.ravel())
        return _Drawn(points=roots.ravel()[finite], on=(on_any & right_sign).ravel()[finite],
                      on_other=(on_any & ~right_sign).ravel()[finite], branches=branches,
                      note=note, figure=False)

    def read_answer(self, answer: Any, want: Any) -> _Drawn:
        if isinstance(answer, FigureData):
            lines = [np.asarray(line.x, dtype=float) + 1j * np.asarray(line.y, dtype=float)
                     for ax in answer.axes for line in ax.lines]
            points = np.concatenate(lines) if lines else np.array([], dtype=complex)
            points = points[np.isfinite(points)]
            if len(points) == 0:
                raise Problem("the figure has no plotted points")
            return _Drawn(points=points, on=None, on_other=None, branches=lines, note="",
                          figure=True)
        if isinstance(answer, Mapping) and set(answer) == {"gains", "roots"}:
            problem = marker_problem(answer["gains"]) or marker_problem(answer["roots"])
            if problem:
                raise Problem(problem)
            return self._gains_and_roots(answer, want)
        raise wrong_type(answer, "a root locus: gains with their roots, or a figure")

    def compare(self, got: _Drawn, want: LocusReference, *, reveal: bool) -> CheckResult:
        s_floor, reach, points = want.true.s_floor, want.reach, got.points
        true_points = Targets(want.true.points)

        def on_true(p: np.ndarray) -> np.ndarray:
            with np.errstate(over="ignore", invalid="ignore"):
                return ~_far(p) & (true_points.distance(p)
                                   <= threshold(p, self.tolerance, s_floor))

        if got.on is None or got.on_other is None:
            on = on_true(points)
            on_other = np.zeros(len(points), dtype=bool)
            off = np.flatnonzero(~_far(points) & ~on)
            on_other[off] = (_nearest(points[off], want.other.points)
                             <= threshold(points[off], self.tolerance, s_floor))
        else:
            on, on_other = got.on, got.on_other
        share_on = float(np.mean(on)) if len(on) else 0.0
        share_other = float(np.mean(on_other)) if len(on_other) else 0.0
        cover = _coverage(got, on_true, want.true, LOCUS_COVER_FACTOR * self.tolerance)
        count = len(cover.drawn)
        drawn = int(np.sum(cover.drawn))
        good_on = share_on >= LOCUS_SHARE
        text = (f"{_percent(share_on)} of your {on.size} points lie on the root locus"
                f"{' at their gains' if not got.figure else ''}; they draw {drawn} of its "
                f"{count} branches (a branch is drawn when it starts at its open-loop pole and "
                f"{LOCUS_SHARE:.0%} of its length within |s| <= {reach:.3g} is covered, the "
                f"length measured relative to |s|, so that the slow roots near the origin count "
                f"as much as the fast ones) and cover {_percent(cover.share)} of the locus")
        if good_on and drawn == count:
            return CheckResult.scored(1.0, "correct: " + text + got.note)
        if not good_on and share_other > 1 - LOCUS_SHARE and share_other >= (1 - share_on) / 2:
            return CheckResult.failed(
                f"{text}; {_percent(share_other)} of your points lie on the locus for "
                f"{_sign_words(-want.sign)}, but this question asks for the locus for "
                f"{_sign_words(want.sign)} only: draw that one alone{got.note}")
        wrong = []
        if not good_on:
            wrong.append(f"need {LOCUS_SHARE:.0%} of the points on the locus for any credit")
        if drawn < count:
            wrong.append(f"each branch drawn earns 1/{count} of the credit, and part of the "
                         "locus is missing or too sparsely sampled (use more gains, spaced "
                         "logarithmically, so that the roots near the origin are resolved as "
                         "well as the far ones)")
        if not np.all(cover.started):
            wrong.append("the locus must start at every open-loop pole (include the gain 0, "
                         "and check the open loop d(s) you used)")
        return CheckResult.scored(drawn / count if good_on else 0.0,
                                  text + "; " + "; ".join(wrong) + got.note)

    def form_of(self, want: LocusReference) -> dict[str, Any]:
        return {"kind": "locus", "order": len(want.den) - 1}


def on_locus(tolerance: float = 0.02) -> Check:
    """A sampled root locus that lies on the true locus and covers it, on every scale.

    The answer is ``{"gains": k, "roots": r}`` (``r[i]`` the roots at gain ``k[i]``, shape
    ``(len(k), n)``; a transposed array is accepted) or a :class:`~rootlocus_grader.codec.FigureData`
    of the plotted locus (every line and scatter of every axes counts). The reference is
    ``{"num": n, "den": d, "sign": +1 | -1}``: coefficient lists, highest power first, of
    d(s) + k n(s) = 0, for k >= 0 (sign +1) or k <= 0 (sign -1; positive student gains are
    then read as magnitudes).

    Every distance is relative, as in the step metric of :func:`rootlocus.root_locus_map`: the
    distance from a point p to the other set divided by ``max(|p|, s_floor)``, with s_floor =
    :data:`LOCUS_S_FLOOR` times the smallest nonzero pole or zero magnitude; ``tolerance`` is
    the largest relative distance allowed. So the slow roots near the origin (the phugoid,
    |s| ~ 0.1) are judged as strictly as the fast ones (the short period, |s| ~ 3). With
    R = 2 max(|poles|, |zeros|, |centroid of the asymptotes|) the reach of the locus:

    a. precision: at least 95 % of the student's points lie on the true locus, within
       ``tolerance``, or the answer earns nothing. For gains and roots each row is matched
       (optimal assignment, by relative distance) to the roots of d + k n at the student's own
       gain (a gain of the wrong sign puts its row off the locus); for a figure each point's
       distance to a dense sampling of the true locus is used.
    b. coverage, branch by branch: the true locus within |s| <= R is sampled at
       :data:`LOCUS_COVER_SAMPLES` points evenly spaced by its length relative to |s|
       (``|ds| / max(|s|, s_floor)``, the length in the log-polar plane, so that the small
       loop of the slow roots weighs as much as the large one of the fast roots), each sample
       belonging to one branch (a branch starts at an open-loop pole at k = 0); the samples
       go on beyond R, uncounted, so that steps leaving the reach are judged alike. A sample
       is marked when a student's point that lies on the locus (as in a., for a figure) is
       within ``LOCUS_COVER_FACTOR * tolerance`` of it. The stretch of a branch between two
       marks that follow each other along it is covered when they are at most
       :data:`~rootlocus_grader.judge.coverage.LOCUS_GAP` (half of |s|) apart along it, or
       their gains at most :data:`~rootlocus_grader.judge.coverage.LOCUS_GAIN_GAP` decades
       apart (the gain of the true locus where they lie); and a step of a student's line (or
       of the branches followed through the student's roots) between two points on the
       locus covers the stretch between them when both lie on one straight run of one branch
       (a real-axis segment, a straight line, an asymptote far out: see
       :func:`~rootlocus_grader.judge.coverage.straight_runs`). Anything else is a gap: a
       loop left out, a chord across a corner, a jump between branches. A branch is drawn
       when the student's locus passes as near its open-loop pole and covers at least 95 %
       of its samples. A locus that steps over the slow loop, or one of another open loop
       that shares its fast part, does not draw the slow branches.

       Only marks and steps between points on the locus count, never where a point falls
       between samples: a point added on the locus adds marks and splits a gap into shorter
       ones, so more points on the locus never cover less, and credit follows the density
       of a sampling, not its placement.

    Cost: O((n + m) log(n + m)) for n points drawn and m reference samples and vertices
    (a few thousand per question; the reference is built once per batch), bounded by the
    codec's limit on n.

    With the precision met, the credit is the share of the n branches drawn (1/n each): all
    of them give full credit, half of them half. The message says how many are drawn and what
    share of the whole locus is covered.

    The sampled true locus is cached per system, sign, tolerance and reach (one grader
    process computes it once for a whole batch).

    Examples
    --------
    >>> import numpy as np
    >>> num, den = [1.0], [1.0, 3.0, 0.0]          # k / (s (s + 3))
    >>> gains = np.concatenate([[0.0], np.logspace(-3, 3, 400)])
    >>> roots = np.array([np.roots([1.0, 3.0, k]) for k in gains])
    >>> reference = {"num": num, "den": den, "sign": 1}
    >>> on_locus()({"gains": gains, "roots": roots}, reference).status
    'passed'
    >>> on_locus()({"gains": gains[::80], "roots": roots[::80]}, reference).fraction   # 6 gains
    0.0
    >>> from rootlocus_grader.codec import AxesData, FigureData, LineData
    >>> upper = roots[roots.imag >= 0]             # the branch that leaves upwards, not the other
    >>> line = LineData(x=upper.real, y=upper.imag, label="")
    >>> on_locus()(FigureData(axes=(AxesData(lines=(line,), xlabel="", ylabel=""),)),
    ...            reference).fraction
    0.5
    """
    return _OnLocus(tolerance=tolerance)


__all__ = ["LOCUS_COVER_FACTOR", "LOCUS_COVER_SAMPLES", "LOCUS_MAX_GAINS", "LOCUS_SHARE",
           "LOCUS_S_FLOOR", "LocusReference", "on_locus"]
