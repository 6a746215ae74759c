"""``complex``: a complex (or real) number within ``atol + rtol * |reference|`` of the reference.

Examples
--------
>>> complex_close_to()(-1.2739 + 2.8j, -1.274 + 2.8j).status
'passed'
>>> complex_close_to()(-1.274 - 2.8j, -1.274 + 2.8j).message
'-1.274-2.8j is not within the tolerance (rtol=0.001, atol=0) of the expected value (check the sign of the imaginary part)'
>>> complex_close_to()(complex(1e308, 1e308), -1.274 + 2.8j).status
'failed'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

from rootlocus_grader.judge.base import Check, RelativeAbsoluteCheck, flag, within
from rootlocus_grader.judge.read import scalar, unwrapped
from rootlocus_grader.judge.result import CheckResult
from rootlocus_grader.judge.text import limits_text, number_text


def _distance(a: complex, b: complex) -> float:
    """|a - b| without overflow to NaN (inf when it is beyond the float range)."""
    re, im = a.real - b.real, a.imag - b.imag
    return math.hypot(re, im) if math.isfinite(re) and math.isfinite(im) else math.inf


@dataclass(frozen=True, repr=False)
class _ComplexCloseTo(RelativeAbsoluteCheck):
    factory: ClassVar[str] = "complex_close_to"
    kind: ClassVar[str] = "complex"
    singleton: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        flag("singleton", self.singleton)

    def read_answer(self, answer: Any, want: Any) -> complex:
        return scalar(unwrapped(answer) if self.singleton else answer, "a single complex number")

    def compare(self, got: complex, want: complex, *, reveal: bool) -> CheckResult:
        if not (math.isfinite(got.real) and math.isfinite(got.imag)):
            return CheckResult.failed(f"the answer {number_text(got)} is not finite")
        allowed = self.atol + self.rtol * math.hypot(want.real, want.imag)
        if within(_distance(got, want), allowed):
            return CheckResult.scored(1.0, "correct")
        detail = f"; the expected value is {number_text(want)}" if reveal else ""
        hint = ""
        if within(_distance(got.conjugate(), want), allowed):
            hint = " (check the sign of the imaginary part)"
        return CheckResult.failed(f"{number_text(got)} is not within the tolerance "
                                  f"({limits_text(self.rtol, self.atol)}) of the expected "
                                  f"value{hint}{detail}")

    def form_of(self, want: complex) -> dict[str, Any]:
        return {"kind": "complex", "singleton": True} if self.singleton else {"kind": "complex"}


def complex_close_to(rtol: float = 1e-3, atol: float = 0, singleton: bool = False) -> Check:
    """A complex number within ``atol + rtol * |reference|`` of the reference (a real one is fine).

    Read like :func:`rootlocus_grader.judge.number.close_to`'s answers; non-finite parts never
    pass, and distances that overflow count as infinite. ``singleton`` as for ``close_to``.
    """
    return _ComplexCloseTo(rtol=rtol, atol=atol, singleton=singleton)


__all__ = ["complex_close_to"]
