"""``intervals``: the same real-axis segments, in any order, after merging overlapping ones.

Each segment is ``[lo, hi]`` (either order; ``-inf``/``inf`` allowed) whose ends may be any real
number: Python, numpy (a complex with a zero imaginary part, as ``numpy.roots`` gives for a
real pole, included) or sympy (``-oo`` and ``oo`` included); a single pair may be given bare,
and a (k, 2) array is read row by row. A set of the wrong size gets no credit.

Examples
--------
>>> import math
>>> reference = [[-math.inf, -2.55], [-0.21, 0.0]]
>>> same_intervals()([[0, -0.21], [-2.55, -math.inf]], reference).status
'passed'
>>> same_intervals()([[-0.21, 0], [-1, -0.5], [-0.6, -0.3]], reference).message
'1 of 2 segments match (after merging overlapping ones); not matching: your [-1, -0.3]'
>>> same_intervals()([[-0.21, 0]], reference).message
'you gave 1 segment (after merging overlapping ones); the answer has 2'
>>> same_intervals()([[-math.inf, -2.55], [-0.21, 1e-17]], reference).status
'passed'
>>> same_intervals()([[-math.inf, -2.55 + 0j], [-0.21, 0]], reference).status
'passed'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from rootlocus_grader.judge.base import Check, Problem, RelativeAbsoluteCheck
from rootlocus_grader.judge.match import listed, match
from rootlocus_grader.judge.read import describe, is_scalar, vector, wrong_type
from rootlocus_grader.judge.result import CheckResult

INTERVAL_SCALE_FLOOR = 1e-3
"""A finite segment end e of the reference is matched within
``atol + rtol * max(|e|, INTERVAL_SCALE_FLOOR * max|finite ends|)``, so that an end at 0 (a pole
or zero at the origin), computed in floating point, still matches (when every finite end of
the reference is 0, ``max|finite ends|`` is taken as 1)."""

_PAIR = "each segment must be a pair [lo, hi] of real numbers (-inf and inf allowed)"


def _pairs(value: Any) -> list[Any]:
    """The segments of an answer as a flat list of 2k ends (not yet read)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "iufc" or not (value.shape == (2,) or
                                                  (value.ndim == 2 and value.shape[1] == 2)):
            raise wrong_type(value, "real-axis segments as a list of [lo, hi] pairs")
        return list(value.reshape(-1))
    if not isinstance(value, list):
        raise wrong_type(value, "real-axis segments as a list of [lo, hi] pairs")
    if len(value) == 2 and all(is_scalar(x) for x in value):
        return list(value)
    ends: list[Any] = []
    for i, pair in enumerate(value):
        if isinstance(pair, np.ndarray) and pair.shape == (2,) and pair.dtype.kind in "iufc":
            ends.extend(pair.tolist())
        elif isinstance(pair, list) and len(pair) == 2 and all(is_scalar(x) for x in pair):
            ends.extend(pair)
        else:
            raise Problem(f"item {i} of the answer is {describe(pair)}; {_PAIR}")
    return ends


def _intervals(value: Any) -> np.ndarray:
    """Segments as a (k, 2) float array, sorted and merged."""
    ends = vector(_pairs(value), "segment ends")
    if np.any(np.isnan(ends)):
        raise Problem("a segment end is not a number (nan, or an integer beyond the range of "
                      "floats); write an unbounded end as -oo or oo")
    with np.errstate(invalid="ignore"):
        real = np.abs(ends.imag) <= 1e-12 * np.maximum(np.abs(ends.real), 1.0)
    if not np.all(real):
        raise Problem(f"a segment end is complex; {_PAIR}")
    pairs = np.sort(ends.real.reshape(-1, 2), axis=1)
    pairs = pairs[np.argsort(pairs[:, 0], kind="stable")]
    merged: list[list[float]] = []
    for lo, hi in pairs.tolist():
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    return np.array(merged, dtype=float).reshape(-1, 2)


def _segment_text(pair: np.ndarray) -> str:
    return f"[{pair[0]:.6g}, {pair[1]:.6g}]"


@dataclass(frozen=True, repr=False)
class _SameIntervals(RelativeAbsoluteCheck):
    factory: ClassVar[str] = "same_intervals"
    kind: ClassVar[str] = "intervals"

    def read_answer(self, answer: Any, want: Any) -> np.ndarray:
        return _intervals(answer)

    def _end_distance(self, a: np.ndarray, b: np.ndarray, size: float) -> np.ndarray:
        same_inf = np.isinf(a[:, None]) & (a[:, None] == b[None, :])
        with np.errstate(invalid="ignore", over="ignore"):
            gap = np.abs(a[:, None] - b[None, :])
        scale = self.atol + self.rtol * np.where(np.isinf(b), 0.0, np.maximum(
            np.abs(b), INTERVAL_SCALE_FLOOR * size))[None, :]
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            ratio = gap / np.maximum(scale, 1e-300)
        return np.where(same_inf, 0.0, np.where(np.isfinite(gap), ratio, np.inf))

    def compare(self, got: np.ndarray, want: np.ndarray, *, reveal: bool) -> CheckResult:
        if len(want) == 0 and len(got) == 0:
            return CheckResult.scored(1.0, "correct (no segments)")
        if len(got) != len(want):
            return CheckResult.failed(f"you gave {len(got)} segment{'' if len(got) == 1 else 's'}"
                                      f" (after merging overlapping ones); the answer has "
                                      f"{len(want)}")
        finite = np.abs(want[np.isfinite(want)])
        size = float(np.max(finite)) if len(finite) and np.max(finite) > 0 else 1.0
        distance = np.maximum(self._end_distance(got[:, 0], want[:, 0], size),
                              self._end_distance(got[:, 1], want[:, 1], size))
        extra, missing, matched = match(distance, np.ones(len(want)))
        if matched == len(want):
            return CheckResult.scored(1.0, f"all {matched} segments match")
        parts = [f"{matched} of {len(want)} segments match (after merging overlapping ones)"]
        if reveal and missing:
            parts.append("missing: " + ", ".join(_segment_text(want[j]) for j in missing))
        if extra:
            parts.append("not matching: your " + listed([_segment_text(got[i]) for i in extra],
                                                        len(want)))
        return CheckResult.scored(matched / len(want), "; ".join(parts))

    def form_of(self, want: np.ndarray) -> dict[str, Any]:
        return {"kind": "intervals", "count": len(want)}


def same_intervals(rtol: float = 1e-3, atol: float = 0) -> Check:
    """The same real-axis segments, in any order, after merging overlapping ones.

    Each finite end e of the reference must be met within
    ``atol + rtol * max(|e|, INTERVAL_SCALE_FLOOR * max|finite ends|)`` (see
    :data:`INTERVAL_SCALE_FLOOR`); an infinite end only by the same infinity. Partial credit per
    segment, in a set of the right size.
    """
    return _SameIntervals(rtol=rtol, atol=atol)


__all__ = ["INTERVAL_SCALE_FLOOR", "same_intervals"]
