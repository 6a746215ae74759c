"""``angles``: the same set of angles in degrees, modulo 360, within ``tol_deg``.

A single angle may be given bare, as any number (Python, numpy 0-d, sympy). A set of the wrong
size gets no credit (coincidental matches in it count for nothing; the message says whether
the angles look like radians).

Examples
--------
>>> same_angles()([60, -60, 180], [60.0, 180.0, 300.0]).status
'passed'
>>> same_angles()([1.0472, 3.14159, 5.23599], [60.0, 180.0, 300.0]).message
'0 of 3 angles match (modulo 360 degrees); your angles look like radians; give them in degrees; not matching: your 1.0472, 3.14159, 5.23599'
>>> same_angles()([60, 180], [60.0, 180.0, 300.0]).message
'you gave 2 angles; the answer has 3 (no credit for a set of the wrong size)'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from rootlocus_grader.judge.base import Check, Problem, tolerance
from rootlocus_grader.judge.match import listed, match
from rootlocus_grader.judge.read import is_scalar, real_vector
from rootlocus_grader.judge.result import CheckResult


def _angle_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", over="ignore"):
        return np.abs((a[:, None] - b[None, :] + 180.0) % 360.0 - 180.0)


def _angles(value: Any) -> np.ndarray:
    return real_vector([value] if is_scalar(value) else value, "a list of angles in degrees")


@dataclass(frozen=True, repr=False)
class _SameAngles(Check):
    factory: ClassVar[str] = "same_angles"
    kind: ClassVar[str] = "angles"
    tol_deg: float = 0.5

    def __post_init__(self) -> None:
        tolerance("tol_deg", self.tol_deg)

    def read_answer(self, answer: Any, want: Any) -> np.ndarray:
        return _angles(answer)

    def read_reference(self, reference: Any) -> np.ndarray:
        want = _angles(reference)
        if not np.all(np.isfinite(want)):
            raise Problem("some reference angles are not finite")
        return want

    def compare(self, got: np.ndarray, want: np.ndarray, *, reveal: bool) -> CheckResult:
        if not np.all(np.isfinite(got)):
            return CheckResult.failed("some of the angles given are not finite")
        if len(got) != len(want):
            return CheckResult.failed(f"you gave {len(got)} angle{'' if len(got) == 1 else 's'}; "
                                      f"the answer has {len(want)} (no credit for a set of the "
                                      "wrong size)")
        allowed = np.full(len(want), float(self.tol_deg))
        extra, missing, matched = match(_angle_distance(got, want), allowed)
        if matched == len(want):
            return CheckResult.scored(1.0, f"all {matched} angles match (modulo 360 degrees)")
        parts = [f"{matched} of {len(want)} angles match (modulo 360 degrees)"]
        with np.errstate(over="ignore", invalid="ignore"):
            degrees = np.degrees(got)
        if np.all(np.abs(got) <= 2 * math.pi + 1e-9) and \
                match(_angle_distance(degrees, want), allowed)[2] > matched:
            parts.append("your angles look like radians; give them in degrees")
        if reveal and missing:
            parts.append(f"missing: {', '.join(f'{want[j]:.6g}' for j in missing)}")
        if extra:
            parts.append("not matching: your " + listed([f"{got[i]:.6g}" for i in extra],
                                                        len(want)))
        return CheckResult.scored(matched / len(want), "; ".join(parts))

    def form_of(self, want: np.ndarray) -> dict[str, Any]:
        return {"kind": "angles", "count": len(want)}


def same_angles(tol_deg: float = 0.5) -> Check:
    """The same set of angles in degrees, modulo 360, within ``tol_deg``; partial credit for the
    share matched in a set of the right size."""
    return _SameAngles(tol_deg=tol_deg)


__all__ = ["same_angles"]
