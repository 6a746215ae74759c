"""The base of every comparator: it reads the reference, then the answer, once each, then compares.

A comparator is a frozen dataclass whose fields are its parameters. Calling it judges one answer
against one reference::

    check(answer, reference, reveal=False) -> CheckResult

in three steps that subclasses fill in: :meth:`Check.read_reference` (the trusted value from the
solution notebook, read once and reusable: :meth:`Check.judge` takes it already read),
:meth:`Check.read_answer` (the student's value, type-strict: a value of the wrong form raises
:class:`Problem`, whose text becomes the failed result's message) and :meth:`Check.compare`.
:meth:`Check.judge_group` judges the several answers of one question together (the polynomial
comparator compares a pair up to one factor common to both); by default each on its own.

Examples
--------
>>> from rootlocus_grader.judge.registry import build
>>> check = build("number", {"rtol": 1e-3})
>>> want = check.read_reference(0.124)
>>> check.judge(0.1241, want).status, check.judge("x", want).status
('passed', 'failed')
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any, ClassVar

from rootlocus_grader.codec.schema import SYMBOL_NAME
from rootlocus_grader.errors import ReferenceValueError, SpecError
from rootlocus_grader.judge.result import CheckResult


class Problem(Exception):
    """An answer (or reference) is not of the wanted form; the text says why, for the student."""


class Check:
    """Base of every comparator: a frozen callable ``check(answer, reference, *, reveal=False)``.

    Subclasses are frozen dataclasses whose fields are the parameters; ``factory`` is the name
    of the public factory that builds them (and heads their repr), ``kind`` the spec's name.
    """

    factory: ClassVar[str]
    kind: ClassVar[str]

    def read_reference(self, reference: Any) -> Any:
        """The reference read into the form :meth:`compare` takes (by default as an answer is).

        Raises
        ------
        Problem
            When it does not fit this check.
        """
        return self.read_answer(reference, None)

    def read_answer(self, answer: Any, want: Any) -> Any:
        """The answer read into the form :meth:`compare` takes; ``want`` is the read reference
        (None while reading the reference itself).

        Raises
        ------
        Problem
            When it is not of the wanted form.
        """
        raise NotImplementedError  # pragma: no cover

    def compare(self, got: Any, want: Any, *, reveal: bool) -> CheckResult:
        """The verdict on a read answer against the read reference."""
        raise NotImplementedError  # pragma: no cover

    def judge(self, answer: Any, want: Any, *, reveal: bool = False) -> CheckResult:
        """Read ``answer`` and compare it with the already read reference ``want``."""
        try:
            got = self.read_answer(answer, want)
        except Problem as problem:
            return CheckResult.failed(str(problem))
        return self.compare(got, want, reveal=reveal)

    def judge_group(self, answers: Sequence[Any], wants: Sequence[Any], *,
                    reveal: bool = False) -> list[CheckResult]:
        """Judge the answers of one question against their read references (each on its own
        unless a comparator knows better)."""
        return [self.judge(answer, want, reveal=reveal) for answer, want in zip(answers, wants)]

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        try:
            want = self.read_reference(reference)
        except Problem as problem:
            return CheckResult.failed(f"the reference value is unusable: {problem}")
        return self.judge(answer, want, reveal=reveal)

    def form(self, reference: Any) -> dict[str, Any]:
        """What an answer must look like (kind, count, degree), never its value.

        Raises
        ------
        ReferenceValueError
            When ``reference`` does not fit this check.
        """
        try:
            return self.form_of(self.read_reference(reference))
        except Problem as problem:
            raise ReferenceValueError(f"the reference value does not fit {self!r}: {problem}") \
                from None

    def form_of(self, want: Any) -> dict[str, Any]:
        """The form hint of a read reference."""
        raise NotImplementedError  # pragma: no cover

    def __repr__(self) -> str:
        values = ", ".join(f"{f.name}={getattr(self, f.name)!r}" for f in fields(self))  # type: ignore[arg-type]
        return f"{self.factory}({values})"


def tolerance(name: str, value: Any, *, positive: bool = False) -> float:
    """Validate a tolerance parameter of a spec (a finite non-negative number).

    Raises
    ------
    SpecError
        Naming the parameter and what it must be.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(f"parameter {name!r} must be a finite number, not {value!r}")
    if value < 0 or (positive and value == 0):
        raise SpecError(f"parameter {name!r} must be {'positive' if positive else 'non-negative'}, "
                        f"not {value!r}")
    return value


def flag(name: str, value: Any) -> bool:
    """Validate a true/false parameter of a spec.

    Raises
    ------
    SpecError
        Naming the parameter, for anything but a bool.
    """
    if type(value) is not bool:
        raise SpecError(f"parameter {name!r} must be true or false, not {value!r}")
    return value


def symbol_names(value: Any) -> tuple[str, ...] | None:
    """Validate the ``symbols`` parameter (None or a list of symbol names).

    Raises
    ------
    SpecError
        For anything but a list of valid symbol names.
    """
    if value is None:
        return None
    if isinstance(value, str) or not isinstance(value, (list, tuple)):
        raise SpecError(f"parameter 'symbols' must be a list of symbol names, not {value!r}")
    for name in value:
        if not isinstance(name, str) or not SYMBOL_NAME.fullmatch(name):
            raise SpecError(f"parameter 'symbols' holds {name!r}, which is not a symbol name")
    return tuple(value)


@dataclass(frozen=True, repr=False)
class RelativeAbsoluteCheck(Check):
    """A check with a relative tolerance ``rtol`` and an absolute one ``atol``, both validated."""

    rtol: float = 1e-3
    atol: float = 0

    def __post_init__(self) -> None:
        tolerance("rtol", self.rtol)
        tolerance("atol", self.atol)


def within(distance: float, allowed: float) -> bool:
    """True when ``distance <= allowed``; NaN on either side is never within.

    Examples
    --------
    >>> within(0.1, 0.2), within(float("nan"), 0.2), within(float("inf"), float("inf"))
    (True, False, False)
    """
    return math.isfinite(distance) and distance <= allowed


__all__ = ["Check", "Problem", "RelativeAbsoluteCheck", "flag", "symbol_names", "tolerance",
           "within"]
