"""``number``: a real number within ``atol + rtol * |reference|`` of the reference.

Examples
--------
>>> close_to(rtol=1e-2)(3.13, 3.1)
CheckResult(fraction=1.0, status='passed', message='correct')
>>> close_to()(3.2, 3.1).message
'3.2 is not within the tolerance (rtol=0.001, atol=0) of the expected value'
>>> close_to()(3.2, 3.1, reveal=True).message
'3.2 is not within the tolerance (rtol=0.001, atol=0) of the expected value; the expected value is 3.1'
>>> close_to()([0.124], 0.124).message
'the answer is a list of 1 item, but this question wants a single real number'
>>> close_to(singleton=True)([0.124], 0.124).message
'correct'
>>> close_to()(float("nan"), 0.124).message
'the answer is not a finite number (it is nan or infinite, or beyond the range of a float)'
>>> close_to()(10**400, 1e300).status
'failed'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

from rootlocus_grader.judge.base import Check, RelativeAbsoluteCheck, flag, within
from rootlocus_grader.judge.read import is_sympy_number, scalar, unwrapped
from rootlocus_grader.judge.result import CheckResult
from rootlocus_grader.judge.text import limits_text, number_text


@dataclass(frozen=True)
class _Read:
    value: complex
    symbolic: bool


@dataclass(frozen=True, repr=False)
class _CloseTo(RelativeAbsoluteCheck):
    factory: ClassVar[str] = "close_to"
    kind: ClassVar[str] = "number"
    singleton: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        flag("singleton", self.singleton)

    def read_answer(self, answer: Any, want: Any) -> _Read:
        if self.singleton:
            answer = unwrapped(answer)
        return _Read(scalar(answer, "a single real number"), is_sympy_number(answer))

    def compare(self, got: _Read, want: _Read, *, reveal: bool) -> CheckResult:
        value, target = got.value, want.value.real
        if not (math.isfinite(value.real) and math.isfinite(value.imag)):
            return CheckResult.failed("the answer is not a finite number (it is nan or infinite, "
                                      "or beyond the range of a float)")
        note = ""
        if value.imag != 0:
            if not within(abs(value.imag), self.atol + self.rtol * abs(value.real)):
                return CheckResult.failed(f"the answer {number_text(value)} is complex, but this "
                                          "question wants a real number")
            note = " (its tiny imaginary part was ignored)"
        if got.symbolic:
            note += " (the symbolic answer was evaluated to a number)"
        if within(abs(value.real - target), self.atol + self.rtol * abs(target)):
            return CheckResult.scored(1.0, "correct" + note)
        detail = f"; the expected value is {target:.6g}" if reveal else ""
        return CheckResult.failed(f"{value.real:.6g} is not within the tolerance "
                                  f"({limits_text(self.rtol, self.atol)}) of the expected "
                                  f"value{detail}{note}")

    def form_of(self, want: _Read) -> dict[str, Any]:
        return {"kind": "number", "singleton": True} if self.singleton else {"kind": "number"}


def close_to(rtol: float = 1e-3, atol: float = 0, singleton: bool = False) -> Check:
    """A real number within ``atol + rtol * |reference|`` of the reference.

    Python numbers, numpy 0-d arrays and scalars, and sympy numbers (evaluated, under a time
    limit) are read alike. A complex answer passes only if its imaginary part is within the
    same tolerance of 0. NaN, infinities and integers beyond the float range never pass. A
    single number has no scale to borrow: for a reference of exactly 0 only ``atol`` gives
    room, so set ``atol`` in the spec wherever the reference may be 0.

    A one-element list or 1-d array is a list, not a number, unless ``singleton`` is true
    (for a question whose text allows it, such as the one root ``numpy.roots`` leaves of a
    linear polynomial): then its element is read as the answer.
    """
    return _CloseTo(rtol=rtol, atol=atol, singleton=singleton)


__all__ = ["close_to"]
