"""``roots``: the same multiset of roots, in any order.

The roots are matched by an optimal assignment; credit is the share of the reference's roots
matched. A set of the wrong size gets no credit (matches that happen to be in it are
coincidental, and the message says only how many were given); feedback never lists more of
the student's values than the reference has roots.

Examples
--------
>>> check = same_roots(rtol=1e-2)
>>> reference = [-0.0084 + 0.124j, -0.0084 - 0.124j, -1.27 + 2.82j, -1.27 - 2.82j]
>>> check([-0.0084 + 0.124j, -0.0084 - 0.124j, -1.27 + 2.82j], reference).message
'you gave 3 roots; the answer has 4 (no credit for a set of the wrong size)'
>>> check([-1.27 - 2.82j, -1.27 + 2.82j, -0.0084 - 0.124j, -0.0084 + 0.124j], reference).status
'passed'
>>> check([-1.27 - 2.82j, -1.27 + 2.82j, -0.0084 - 0.124j, 5], reference).message
'3 of 4 roots match; missing: a complex root in the left half-plane; not matching: your 5'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from rootlocus_grader.judge.base import Check, Problem, RelativeAbsoluteCheck
from rootlocus_grader.judge.match import listed, match
from rootlocus_grader.judge.read import plain_number, vector
from rootlocus_grader.judge.result import CheckResult
from rootlocus_grader.judge.text import number_text, where_text

ROOT_SCALE_FLOOR = 1e-3
"""A reference root r is matched within ``atol + rtol * max(|r|, ROOT_SCALE_FLOOR * max|roots|)``,
so that a root at the origin, computed in floating point, still matches (when every reference
root is 0, ``max|roots|`` is taken as 1)."""


@dataclass(frozen=True, repr=False)
class _SameRoots(RelativeAbsoluteCheck):
    factory: ClassVar[str] = "same_roots"
    kind: ClassVar[str] = "roots"

    def read_answer(self, answer: Any, want: Any) -> np.ndarray:
        if plain_number(answer) is not None:
            raise Problem("the answer is a single number; give all the roots in a list")
        return vector(answer, "a list of roots")

    def compare(self, got: np.ndarray, want: np.ndarray, *, reveal: bool) -> CheckResult:
        if not np.all(np.isfinite(got)):
            return CheckResult.failed("some of the roots given are not finite (nan or inf)")
        if len(got) == 0:
            return CheckResult.failed("the answer is an empty list; give the roots")
        if len(got) != len(want):
            return CheckResult.failed(f"you gave {len(got)} root{'' if len(got) == 1 else 's'}; "
                                      f"the answer has {len(want)} (no credit for a set of the "
                                      "wrong size)")
        scale = float(np.max(np.abs(want))) if len(want) else 0.0
        scale = scale if scale > 0 else 1.0
        allowed = self.atol + self.rtol * np.maximum(np.abs(want), ROOT_SCALE_FLOOR * scale)
        with np.errstate(invalid="ignore", over="ignore"):
            distance = np.abs(got[:, None] - want[None, :])
        extra, missing, matched = match(distance, allowed)
        if matched == len(want):
            return CheckResult.scored(1.0, f"all {matched} roots match")
        parts = [f"{matched} of {len(want)} roots match"]
        if missing:
            places = [number_text(want[j]) if reveal else where_text(complex(want[j]), scale)
                      for j in missing]
            parts.append(f"missing: {'; '.join(places)}")
        if extra:
            parts.append("not matching: your "
                         + listed([number_text(got[i]) for i in extra], len(want)))
        return CheckResult.scored(matched / len(want), "; ".join(parts))

    def read_reference(self, reference: Any) -> np.ndarray:
        want = vector(reference, "a list of roots")
        if not np.all(np.isfinite(want)):
            raise Problem("some reference roots are not finite")
        return want

    def form_of(self, want: np.ndarray) -> dict[str, Any]:
        return {"kind": "roots", "count": len(want), "complex": bool(np.any(want.imag != 0))}


def same_roots(rtol: float = 1e-3, atol: float = 0) -> Check:
    """The same multiset of roots, in any order; partial credit for the share matched.

    Items may be Python, numpy or sympy numbers (see :mod:`rootlocus_grader.judge.read`). See
    :data:`ROOT_SCALE_FLOOR`.
    """
    return _SameRoots(rtol=rtol, atol=atol)


__all__ = ["ROOT_SCALE_FLOOR", "same_roots"]
