"""The comparators that judge a decoded answer against a reference, and their registry.

A check spec names a comparator kind and its parameters (``check = "roots"``, ``rtol = 1e-3``);
:func:`build` looks the kind up in :data:`REGISTRY` and calls its factory, which returns a
small frozen callable with a readable repr. Calling it with a decoded answer and the
reference gives a :class:`CheckResult`:

=============  ======================================  ==========================================
kind           factory                                 answer
=============  ======================================  ==========================================
number         ``close_to(rtol, atol)``                a real number
complex        ``complex_close_to(rtol, atol)``        a complex (or real) number
roots          ``same_roots(rtol, atol)``              a list/array of roots, order-free
polynomial     ``same_polynomial(rtol)``               coefficients (highest first), Poly or expr
expression     ``equivalent_expression(symbols, ...)`` a sympy expression
angles         ``same_angles(tol_deg)``                a list of angles in degrees, modulo 360
intervals      ``same_intervals(rtol, atol)``          real-axis segments ``[[lo, hi], ...]``
locus          ``on_locus(tolerance)``                 ``{"gains", "roots"}`` or a figure
=============  ======================================  ==========================================

Checks are type-strict and never raise on a student's answer: a missing, unreadable or
wrongly typed answer gives a failed result whose message says what was wrong. Messages
never show reference values unless the caller passes ``reveal=True``.

Work on sympy values (evaluating a symbolic number, expanding a polynomial, deciding
whether two expressions are equal) runs in a child process killed after its time limit and
capped in memory: sympy cannot be interrupted, and an answer may be built to be slow. The
work is one of the module-level functions of :data:`LIMITED_TASKS`, run by
:func:`rootlocus_grader.judge.limited.run_limited` in a child of a single-threaded server (never in
a fork of the grader, whose other threads may hold locks the child would need).

Examples
--------
>>> check = build("number", {"rtol": 1e-3})
>>> check
close_to(rtol=0.001, atol=0)
>>> check(0.1241, 0.124)
CheckResult(fraction=1.0, status='passed', message='correct')
>>> check([0.124], 0.124).message
'the answer is a list of 1 item, but this question wants a single real number'
>>> build("roots", {})([-1, -2 + 1j, -2 - 1j], [-2 - 1j, -1, -2 + 1j]).status
'passed'
"""

from __future__ import annotations

import functools
import math
import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Any, ClassVar, Literal

import numpy as np

from rootlocus_grader.codec import SYMBOL_NAME, FigureData, Missing, TooLarge, Unsupported
from rootlocus_grader.errors import ReferenceValueError, SpecError
from rootlocus_grader.judge.limited import run_limited

Status = Literal["passed", "partial", "failed"]


@dataclass(frozen=True)
class CheckResult:
    """The verdict of one check on one answer.

    Parameters
    ----------
    fraction
        Credit in [0, 1].
    status
        ``"passed"`` (fraction 1), ``"partial"`` (strictly between) or ``"failed"`` (0).
    message
        What was right or wrong, in words a student understands.

    Examples
    --------
    >>> CheckResult.scored(0.75, "3 of 4 roots match")
    CheckResult(fraction=0.75, status='partial', message='3 of 4 roots match')
    """

    fraction: float
    status: Status
    message: str

    def __post_init__(self) -> None:
        if not 0.0 <= self.fraction <= 1.0:
            raise ValueError(f"fraction must be in [0, 1], not {self.fraction}")
        expected = "passed" if self.fraction == 1.0 else "failed" if self.fraction == 0 else "partial"
        if self.status != expected:
            raise ValueError(f"status {self.status!r} does not fit fraction {self.fraction}")

    @classmethod
    def scored(cls, fraction: float, message: str) -> CheckResult:
        """The result for ``fraction`` with the status that fits it."""
        fraction = float(min(max(fraction, 0.0), 1.0))
        status: Status = "passed" if fraction == 1.0 else "failed" if fraction == 0 else "partial"
        return cls(fraction, status, message)

    @classmethod
    def failed(cls, message: str) -> CheckResult:
        """A result with no credit."""
        return cls(0.0, "failed", message)


class Check:
    """Base of every comparator: a frozen callable ``check(answer, reference, *, reveal=False)``.

    Subclasses are frozen dataclasses whose fields are the parameters; ``factory`` is the
    name of the public factory that builds them (and heads their repr).
    """

    factory: ClassVar[str]
    kind: ClassVar[str]

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        raise NotImplementedError  # pragma: no cover

    def form(self, reference: Any) -> dict[str, Any]:
        """What an answer must look like (kind, count, degree), never its value.

        Raises
        ------
        ReferenceValueError
            When ``reference`` does not fit this check.
        """
        try:
            return self._form(reference)
        except _Problem as problem:
            raise ReferenceValueError(f"the reference value does not fit {self!r}: {problem}") \
                from None

    def _form(self, reference: Any) -> dict[str, Any]:
        raise NotImplementedError  # pragma: no cover

    def __repr__(self) -> str:
        values = ", ".join(f"{f.name}={getattr(self, f.name)!r}" for f in fields(self))  # type: ignore[arg-type]
        return f"{self.factory}({values})"


# ----------------------------------------------------------------------------------------
# parameter validation
# ----------------------------------------------------------------------------------------

def _tolerance(name: str, value: Any, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SpecError(f"parameter {name!r} must be a finite number, not {value!r}")
    if value < 0 or (positive and value == 0):
        raise SpecError(f"parameter {name!r} must be {'positive' if positive else 'non-negative'}, "
                        f"not {value!r}")
    return value


def _symbol_names(value: Any) -> tuple[str, ...] | None:
    if value is None:
        return None
    if isinstance(value, str) or not isinstance(value, (list, tuple)):
        raise SpecError(f"parameter 'symbols' must be a list of symbol names, not {value!r}")
    for name in value:
        if not isinstance(name, str) or not SYMBOL_NAME.fullmatch(name):
            raise SpecError(f"parameter 'symbols' holds {name!r}, which is not a symbol name")
    return tuple(value)


# ----------------------------------------------------------------------------------------
# reading answers (type-strict; a problem is a message, never an exception)
# ----------------------------------------------------------------------------------------

class _Problem(Exception):
    """Internal: the answer is not of the wanted form; the text says why."""


def _marker_problem(value: Any) -> str | None:
    if isinstance(value, Missing):
        return "no answer was given (the variable is missing or still `...`)"
    if isinstance(value, Unsupported):
        return f"the answer is a {value.type_name}, which the grader cannot read"
    if isinstance(value, TooLarge):
        return f"the answer is too large to grade ({value.what})"
    return None


def _describe(value: Any) -> str:
    """A short phrase for the type (and size) of a decoded value."""
    import sympy

    if isinstance(value, bool):
        return f"the boolean {value}"
    if isinstance(value, (int, float)):
        return "a real number"
    if isinstance(value, complex):
        return "a complex number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return f"a list of {len(value)} item{'' if len(value) == 1 else 's'}"
    if isinstance(value, dict):
        return "a dict"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    if isinstance(value, sympy.Poly):
        return "a sympy Poly"
    if isinstance(value, sympy.Basic):
        return "a sympy expression"
    if isinstance(value, FigureData):
        return "a figure"
    return f"a value of type {type(value).__name__}"


def _wrong_type(value: Any, wanted: str) -> _Problem:
    return _Problem(_marker_problem(value) or f"the answer is {_describe(value)}, but this "
                    f"question wants {wanted}")


def _scalar(value: Any, wanted: str, timeout: float) -> complex:
    """One number (int, float, complex, 0-d array, symbolic number) as a complex."""
    import sympy

    if isinstance(value, bool):
        raise _wrong_type(value, wanted)
    if isinstance(value, (int, float, complex)):
        return complex(value)
    if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iufc":
        return complex(value.item())
    if isinstance(value, sympy.Expr) and not isinstance(value, sympy.Poly):
        return _sympy_numbers([value], wanted, timeout)[0]
    raise _wrong_type(value, wanted)


def _numbers(values: Sequence[Any]) -> list[list[float]]:
    """Task ``numbers`` (runs in a limited child): each sympy number as ``[re, im]``."""
    out = []
    for value in values:
        number = complex(value.evalf(30))
        out.append([number.real, number.imag])
    return out


def _sympy_numbers(values: Sequence[Any], wanted: str, timeout: float) -> list[complex]:
    """Evaluate sympy numbers (no free symbols) in a time-limited child process."""
    for value in values:
        names = sorted(str(x) for x in value.free_symbols)
        if names:
            raise _Problem(f"the answer is a sympy expression in {', '.join(names)}, but this "
                           f"question wants {wanted}; substitute numbers for the symbols")
    outcome, result = run_limited("numbers", (list(values),), timeout)
    if outcome == "timeout":
        raise _Problem(f"the answer's symbolic value could not be evaluated within {timeout:g} s")
    if outcome == "error":
        raise _Problem(f"the answer's symbolic value could not be evaluated to a number ({result})")
    return [complex(re, im) for re, im in result]


def _vector(value: Any, wanted: str, timeout: float) -> np.ndarray:
    """A list, tuple or 1-d array of numbers as a complex array."""
    import sympy

    if isinstance(value, np.ndarray):
        if value.ndim != 1 or value.dtype.kind not in "iufc":
            raise _wrong_type(value, wanted)
        return value.astype(complex)
    if not isinstance(value, list):
        raise _wrong_type(value, wanted)
    symbolic = [i for i, item in enumerate(value) if isinstance(item, sympy.Expr)
                and not isinstance(item, sympy.Poly)]
    out = np.empty(len(value), dtype=complex)
    for i, item in enumerate(value):
        if i in symbolic:
            continue
        if isinstance(item, bool) or not isinstance(item, (int, float, complex)):
            raise _Problem(_marker_problem(item) or f"item {i} of the answer is "
                           f"{_describe(item)}; this question wants {wanted}")
        out[i] = complex(item)
    if symbolic:
        out[symbolic] = _sympy_numbers([value[i] for i in symbolic], wanted, timeout)
    return out


def _real_vector(value: Any, wanted: str, timeout: float) -> np.ndarray:
    values = _vector(value, wanted, timeout)
    if np.any(np.abs(values.imag) > 1e-12 * np.maximum(np.abs(values.real), 1.0)):
        raise _Problem(f"the answer has complex items; this question wants {wanted}")
    return values.real


def _assign(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Optimal assignment (rows to columns) minimising the total cost."""
    from scipy.optimize import linear_sum_assignment

    if cost.size == 0:
        return np.array([], dtype=int), np.array([], dtype=int)
    return linear_sum_assignment(cost)


def _match(answer: np.ndarray, reference: np.ndarray, distance: np.ndarray,
           tolerance: np.ndarray) -> tuple[list[int], list[int], int]:
    """Match as many answer items to reference items within tolerance as possible.

    ``distance[i, j]`` is between answer i and reference j, ``tolerance[j]`` the allowed
    distance to reference j. Returns (unmatched answer indices, unmatched reference
    indices, number of matches).
    """
    within = distance <= tolerance[None, :]
    cost = np.where(within, distance / np.maximum(tolerance[None, :], 1e-300), 1e6)
    rows, cols = _assign(np.nan_to_num(cost, nan=1e6, posinf=1e6))
    good = {(int(r), int(c)) for r, c in zip(rows, cols) if within[r, c]}
    extra = sorted(set(range(len(answer))) - {r for r, _ in good})
    missing = sorted(set(range(len(reference))) - {c for _, c in good})
    return extra, missing, len(good)


def _where(z: complex, scale: float) -> str:
    """Words for where a root lies, without its value."""
    tiny = 1e-6 * max(scale, 1e-300)
    if abs(z) <= 1e-3 * scale:
        return "a root at or very near the origin"
    kind = "a real root" if abs(z.imag) <= tiny else "a complex root"
    if abs(z.real) <= 1e-3 * scale:
        return f"{kind} on or near the imaginary axis"
    half = "left" if z.real < 0 else "right"
    return f"{kind} in the {half} half-plane"


def _number_text(z: complex) -> str:
    if z.imag == 0:
        return f"{z.real:.6g}"
    return f"{z.real:.6g}{z.imag:+.6g}j"


def _limits_text(rtol: float, atol: float) -> str:
    return f"rtol={rtol!r}, atol={atol!r}"


SYMPY_TIMEOUT = 5.0
"""Seconds allowed for evaluating a symbolic number inside the number/roots/... checks."""


# ----------------------------------------------------------------------------------------
# number and complex
# ----------------------------------------------------------------------------------------

@dataclass(frozen=True, repr=False)
class _RelativeAbsoluteCheck(Check):
    """A check with a relative tolerance ``rtol`` and an absolute one ``atol``, both validated."""

    rtol: float = 1e-3
    atol: float = 0

    def __post_init__(self) -> None:
        _tolerance("rtol", self.rtol)
        _tolerance("atol", self.atol)


def _scalar_pair(answer: Any, reference: Any, what: str) -> tuple[complex, complex] | CheckResult:
    """(answer, reference) as complex numbers, or the failed result that says why they are not."""
    try:
        want = _scalar(reference, what, SYMPY_TIMEOUT)
    except _Problem as problem:
        return CheckResult.failed(f"the reference value is unusable: {problem}")
    try:
        return _scalar(answer, what, SYMPY_TIMEOUT), want
    except _Problem as problem:
        return CheckResult.failed(str(problem))


@dataclass(frozen=True, repr=False)
class _CloseTo(_RelativeAbsoluteCheck):
    factory: ClassVar[str] = "close_to"
    kind: ClassVar[str] = "number"

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        pair = _scalar_pair(answer, reference, "a single real number")
        if isinstance(pair, CheckResult):
            return pair
        got, want = pair
        note = ""
        if got.imag != 0:
            if abs(got.imag) > self.atol + self.rtol * abs(got.real):
                return CheckResult.failed(f"the answer {_number_text(got)} is complex, but this "
                                          "question wants a real number")
            note = " (its tiny imaginary part was ignored)"
        if not math.isfinite(got.real):
            return CheckResult.failed(f"the answer is {got.real}, not a finite number")
        if not isinstance(answer, (int, float, complex, np.ndarray)):
            note += " (the symbolic answer was evaluated to a number)"
        if abs(got.real - want.real) <= self.atol + self.rtol * abs(want.real):
            return CheckResult.scored(1.0, "correct" + note)
        detail = f"; the expected value is {want.real:.6g}" if reveal else ""
        return CheckResult.failed(f"{got.real:.6g} is not within the tolerance "
                                  f"({_limits_text(self.rtol, self.atol)}) of the expected "
                                  f"value{detail}{note}")

    def _form(self, reference: Any) -> dict[str, Any]:
        return {"kind": "number"}


@dataclass(frozen=True, repr=False)
class _ComplexCloseTo(_RelativeAbsoluteCheck):
    factory: ClassVar[str] = "complex_close_to"
    kind: ClassVar[str] = "complex"

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        pair = _scalar_pair(answer, reference, "a single complex number")
        if isinstance(pair, CheckResult):
            return pair
        got, want = pair
        if not (math.isfinite(got.real) and math.isfinite(got.imag)):
            return CheckResult.failed(f"the answer {_number_text(got)} is not finite")
        if abs(got - want) <= self.atol + self.rtol * abs(want):
            return CheckResult.scored(1.0, "correct")
        detail = f"; the expected value is {_number_text(want)}" if reveal else ""
        hint = ""
        if abs(got.conjugate() - want) <= self.atol + self.rtol * abs(want):
            hint = " (check the sign of the imaginary part)"
        return CheckResult.failed(f"{_number_text(got)} is not within the tolerance "
                                  f"({_limits_text(self.rtol, self.atol)}) of the expected "
                                  f"value{hint}{detail}")

    def _form(self, reference: Any) -> dict[str, Any]:
        return {"kind": "complex"}


def close_to(rtol: float = 1e-3, atol: float = 0) -> Check:
    """A real number within ``atol + rtol * |reference|`` of the reference.

    A complex answer passes only if its imaginary part is within the same tolerance of 0;
    a sympy answer only if it is a number (it is evaluated, under a time limit). A single
    number has no scale to borrow: for a reference of exactly 0 only ``atol`` gives room, so
    set ``atol`` in the spec wherever the reference may be 0.

    Examples
    --------
    >>> close_to(rtol=1e-2)(3.13, 3.1)
    CheckResult(fraction=1.0, status='passed', message='correct')
    >>> close_to()(3.2, 3.1).message
    '3.2 is not within the tolerance (rtol=0.001, atol=0) of the expected value'
    >>> close_to()(3.2, 3.1, reveal=True).message
    '3.2 is not within the tolerance (rtol=0.001, atol=0) of the expected value; the expected value is 3.1'
    """
    return _CloseTo(rtol=rtol, atol=atol)


def complex_close_to(rtol: float = 1e-3, atol: float = 0) -> Check:
    """A complex number within ``atol + rtol * |reference|`` of the reference (a real one is fine).

    Examples
    --------
    >>> complex_close_to()(-1.2739 + 2.8j, -1.274 + 2.8j).status
    'passed'
    >>> complex_close_to()(-1.274 - 2.8j, -1.274 + 2.8j).message
    '-1.274-2.8j is not within the tolerance (rtol=0.001, atol=0) of the expected value (check the sign of the imaginary part)'
    """
    return _ComplexCloseTo(rtol=rtol, atol=atol)


# ----------------------------------------------------------------------------------------
# roots
# ----------------------------------------------------------------------------------------

ROOT_SCALE_FLOOR = 1e-3
"""A reference root r is matched within ``atol + rtol * max(|r|, ROOT_SCALE_FLOOR * max|roots|)``,
so that a root at the origin, computed in floating point, still matches (when every reference
root is 0, ``max|roots|`` is taken as 1)."""


@dataclass(frozen=True, repr=False)
class _SameRoots(_RelativeAbsoluteCheck):
    factory: ClassVar[str] = "same_roots"
    kind: ClassVar[str] = "roots"

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        wanted = "a list of roots"
        try:
            want = _vector(reference, wanted, SYMPY_TIMEOUT)
        except _Problem as problem:
            return CheckResult.failed(f"the reference value is unusable: {problem}")
        try:
            if isinstance(answer, (int, float, complex)) and not isinstance(answer, bool):
                raise _Problem("the answer is a single number; give all the roots in a list")
            got = _vector(answer, wanted, SYMPY_TIMEOUT)
        except _Problem as problem:
            return CheckResult.failed(str(problem))
        if not np.all(np.isfinite(got)):
            return CheckResult.failed("some of the roots given are not finite (nan or inf)")
        if len(got) == 0:
            return CheckResult.failed("the answer is an empty list; give the roots")
        scale = float(np.max(np.abs(want))) if len(want) else 0.0
        scale = scale if scale > 0 else 1.0
        tolerance = self.atol + self.rtol * np.maximum(np.abs(want), ROOT_SCALE_FLOOR * scale)
        distance = np.abs(got[:, None] - want[None, :])
        extra, missing, matched = _match(got, want, distance, tolerance)
        total = max(len(want), len(got))
        if matched == total:
            return CheckResult.scored(1.0, f"all {matched} roots match")
        parts = [f"{matched} of {len(want)} roots match"]
        if len(got) != len(want):
            parts.append(f"you gave {len(got)} roots, the answer has {len(want)}")
        if missing:
            where = [_number_text(want[j]) if reveal else _where(complex(want[j]), scale)
                     for j in missing]
            parts.append(f"missing: {'; '.join(where)}")
        if extra:
            parts.append(f"not matching: your {', '.join(_number_text(got[i]) for i in extra)}")
        return CheckResult.scored(matched / total, "; ".join(parts))

    def _form(self, reference: Any) -> dict[str, Any]:
        roots = _vector(reference, "a list of roots", SYMPY_TIMEOUT)
        return {"kind": "roots", "count": len(roots),
                "complex": bool(np.any(np.abs(roots.imag) > 0))}


def same_roots(rtol: float = 1e-3, atol: float = 0) -> Check:
    """The same multiset of roots, in any order; partial credit for the share matched.

    The roots are matched by an optimal assignment; credit is the number matched over the
    larger of the two counts (so extra roots cost credit too). See :data:`ROOT_SCALE_FLOOR`.

    Examples
    --------
    >>> check = same_roots(rtol=1e-2)
    >>> reference = [-0.0084 + 0.124j, -0.0084 - 0.124j, -1.27 + 2.82j, -1.27 - 2.82j]
    >>> check([-0.0084 + 0.124j, -0.0084 - 0.124j, -1.27 + 2.82j], reference).message
    '3 of 4 roots match; you gave 3 roots, the answer has 4; missing: a complex root in the left half-plane'
    >>> check([-1.27 - 2.82j, -1.27 + 2.82j, -0.0084 - 0.124j, -0.0084 + 0.124j], reference).status
    'passed'
    """
    return _SameRoots(rtol=rtol, atol=atol)


# ----------------------------------------------------------------------------------------
# polynomial
# ----------------------------------------------------------------------------------------

POLY_SCALE_FLOOR = 1e-6
"""After scaling both polynomials to a leading coefficient of 1, coefficient c_i of the
reference is matched within ``rtol * max(|c_i|, POLY_SCALE_FLOOR * max|c|)``."""


def _coefficients(value: Any, timeout: float) -> tuple[np.ndarray, str | None]:
    """Coefficients (highest power first) of a list, array, Poly or expression; and the variable."""
    import sympy

    wanted = "a polynomial (coefficients highest power first, a sympy Poly or an expression in s)"
    if isinstance(value, (list, np.ndarray)):
        return _vector(value, wanted, timeout), None
    if isinstance(value, bool) or not isinstance(value, sympy.Basic):
        raise _wrong_type(value, wanted)
    if isinstance(value, sympy.Poly):
        if len(value.gens) != 1:
            raise _Problem("the answer is a Poly in several variables; use one, s")
        variable = str(value.gens[0])
        expr = value.as_expr()
    else:
        names = sorted(value.free_symbols, key=str)
        if len(names) > 1:
            raise _Problem(f"the answer has the symbols {', '.join(map(str, names))}; a "
                           "polynomial here has numbers for coefficients and one variable, s")
        variable = str(names[0]) if names else None
        expr = value
    outcome, result = run_limited("coefficients", (expr, variable), timeout)
    if outcome == "timeout":
        raise _Problem(f"the answer's coefficients could not be worked out within {timeout:g} s")
    if outcome == "error":
        raise _Problem(f"the answer's coefficients could not be worked out ({result})")
    return np.array([complex(re, im) for re, im in result]), variable


def _polynomial_coefficients(expr: Any, variable: str | None) -> list[list[float]]:
    """Task ``coefficients`` (runs in a limited child): the coefficients of ``expr`` as a
    polynomial in the symbol named ``variable`` (highest power first; ``expr`` itself when
    ``variable`` is None), each as ``[re, im]``."""
    import sympy

    if variable is None:
        out = [complex(expr.evalf(30))]
    else:
        symbol = sympy.Symbol(variable)
        if not expr.is_polynomial(symbol):
            raise ValueError(f"it is not a polynomial in {symbol}")
        out = [complex(c.evalf(30)) for c in sympy.Poly(expr, symbol).all_coeffs()]
    return [[c.real, c.imag] for c in out]


def _trimmed(coefficients: np.ndarray) -> np.ndarray:
    nonzero = np.flatnonzero(coefficients != 0)
    return coefficients[nonzero[0]:] if len(nonzero) else coefficients[:0]


@dataclass(frozen=True, repr=False)
class _SamePolynomial(Check):
    factory: ClassVar[str] = "same_polynomial"
    kind: ClassVar[str] = "polynomial"
    rtol: float = 1e-3

    def __post_init__(self) -> None:
        _tolerance("rtol", self.rtol)

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        try:
            want, want_var = _coefficients(reference, SYMPY_TIMEOUT)
        except _Problem as problem:
            return CheckResult.failed(f"the reference value is unusable: {problem}")
        try:
            got, got_var = _coefficients(answer, SYMPY_TIMEOUT)
        except _Problem as problem:
            return CheckResult.failed(str(problem))
        if want_var and got_var and want_var != got_var:
            return CheckResult.failed(f"the answer is a polynomial in {got_var}; write it in "
                                      f"{want_var}")
        if not np.all(np.isfinite(got)):
            return CheckResult.failed("some coefficients of the answer are not finite")
        want, got = _trimmed(want), _trimmed(got)
        if len(got) == 0:
            return CheckResult.failed("the answer is the zero polynomial")
        if len(got) != len(want):
            return CheckResult.failed(f"the answer has degree {len(got) - 1}, but the expected "
                                      f"polynomial has degree {len(want) - 1}")
        want, got = want / want[0], got / got[0]
        floor = POLY_SCALE_FLOOR * float(np.max(np.abs(want)))
        bad = np.abs(got - want) > self.rtol * np.maximum(np.abs(want), floor)
        if not np.any(bad):
            return CheckResult.scored(1.0, "correct (equal up to a constant factor)")
        degree = len(want) - 1
        powers = [f"s^{degree - i}" if degree - i > 1 else ("s" if degree - i == 1 else "1")
                  for i in np.flatnonzero(bad)]
        detail = f"; expected (scaled to leading coefficient 1) {np.round(want.real, 6).tolist()}" \
            if reveal else ""
        return CheckResult.failed(f"after scaling to the same leading coefficient, the "
                                  f"coefficients of {', '.join(powers)} differ{detail}")

    def _form(self, reference: Any) -> dict[str, Any]:
        coefficients, _ = _coefficients(reference, SYMPY_TIMEOUT)
        return {"kind": "polynomial", "degree": len(_trimmed(coefficients)) - 1}


def same_polynomial(rtol: float = 1e-3) -> Check:
    """The same polynomial up to a nonzero constant factor (see :data:`POLY_SCALE_FLOOR`).

    Accepts coefficient lists or arrays (highest power first), a sympy Poly, or a sympy
    expression in one variable (which must be the reference's variable, if it has one).

    Examples
    --------
    >>> import sympy
    >>> s = sympy.Symbol("s")
    >>> reference = [1, 2.57, 9.68, 0.202, 0.145]
    >>> same_polynomial()(2 * s**4 + 5.14 * s**3 + 19.36 * s**2 + 0.404 * s + 0.29, reference).status
    'passed'
    >>> same_polynomial()([1, 2.57, 9.68, 0.3, 0.145], reference).message
    'after scaling to the same leading coefficient, the coefficients of s differ'
    """
    return _SamePolynomial(rtol=rtol)


# ----------------------------------------------------------------------------------------
# expression
# ----------------------------------------------------------------------------------------

EXPRESSION_SAMPLES = 8
"""Random points at which two expressions are compared when the exact test does not decide."""


def _equivalence(answer: Any, reference: Any, rtol: float) -> list[str]:
    """Task ``equivalence`` (runs in a limited child): ``["passed" | "failed", message]``."""
    import sympy

    def plain(expr: Any) -> Any:
        return expr.xreplace({x: sympy.Symbol(x.name) for x in expr.free_symbols
                              if isinstance(x, sympy.Symbol)})

    a, r = plain(answer), plain(reference)
    difference = a - r
    if difference == 0 or sympy.expand(difference) == 0:
        return ["passed", "correct (equivalent to the expected expression)"]
    names = sorted({x.name for x in (a.free_symbols | r.free_symbols)})
    symbols = [sympy.Symbol(name) for name in names]
    generator = random.Random(20240611)
    agree = 0
    for _ in range(4 * EXPRESSION_SAMPLES):
        point = {x: complex(generator.uniform(0.3, 2.0), generator.uniform(-0.6, 0.6))
                 for x in symbols}
        try:
            va = complex(a.evalf(30, subs=point))
            vr = complex(r.evalf(30, subs=point))
        except (TypeError, ValueError, ZeroDivisionError, OverflowError):
            continue
        if not all(math.isfinite(v) for v in (va.real, va.imag, vr.real, vr.imag)):
            continue
        if abs(va - vr) > rtol * max(abs(va), abs(vr), 1e-12):
            return ["failed", "not equivalent to the expected expression (the two differ at "
                              "sample values of the symbols)"]
        agree += 1
        if agree == EXPRESSION_SAMPLES:
            break
    if agree < 3:
        return ["failed", "could not decide: the expressions could not be evaluated at enough "
                          "sample points"]
    return ["passed", f"correct (equal to the expected expression at {agree} sample points)"]


@dataclass(frozen=True, repr=False)
class _EquivalentExpression(Check):
    factory: ClassVar[str] = "equivalent_expression"
    kind: ClassVar[str] = "expression"
    symbols: tuple[str, ...] | None = None
    rtol: float = 1e-6
    timeout: float = 5.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "symbols", _symbol_names(self.symbols))
        _tolerance("rtol", self.rtol)
        _tolerance("timeout", self.timeout, positive=True)

    @staticmethod
    def _expression(value: Any) -> Any:
        import sympy

        if isinstance(value, sympy.Poly):
            return value.as_expr()
        if isinstance(value, sympy.Expr):
            return value
        if isinstance(value, int) and not isinstance(value, bool):
            return sympy.Integer(value)
        if isinstance(value, float):
            return sympy.Float(value)
        if isinstance(value, complex):
            return sympy.Float(value.real) + sympy.I * sympy.Float(value.imag)
        if isinstance(value, str):
            raise _Problem("the answer is a string; give a sympy expression (strings are never "
                           "parsed)")
        raise _wrong_type(value, "a sympy expression")

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        try:
            want = self._expression(reference)
        except _Problem as problem:
            return CheckResult.failed(f"the reference value is unusable: {problem}")
        try:
            got = self._expression(answer)
        except _Problem as problem:
            return CheckResult.failed(str(problem))
        allowed = frozenset(self.symbols) if self.symbols is not None else \
            frozenset(str(x) for x in want.free_symbols)
        unknown = sorted({str(x) for x in got.free_symbols} - allowed)
        if unknown:
            return CheckResult.failed(f"the answer uses {', '.join(unknown)}, which the expected "
                                      "expression does not; check the symbol names")
        outcome, result = run_limited("equivalence", (got, want, self.rtol), self.timeout)
        if outcome == "timeout":
            return CheckResult.failed(f"could not decide within {self.timeout:g} s whether the "
                                      "answer equals the expected expression; simplify it")
        if outcome == "error":
            return CheckResult.failed(f"could not compare the expressions ({result})")
        status, message = result
        if status == "passed":
            return CheckResult.scored(1.0, message)
        return CheckResult.failed(message + (f"; expected {want}" if reveal else ""))

    def _form(self, reference: Any) -> dict[str, Any]:
        form: dict[str, Any] = {"kind": "expression"}
        if self.symbols is not None:
            form["symbols"] = list(self.symbols)
        return form


def equivalent_expression(symbols: Sequence[str] | None = None, rtol: float = 1e-6,
                          timeout: float = 5.0) -> Check:
    """A sympy expression equal to the reference, symbols matched by name.

    First an exact test (the expanded difference is 0); failing that, both are evaluated at
    :data:`EXPRESSION_SAMPLES` random complex points (fixed seed) and must agree within
    ``rtol``. All of it runs in a child process killed after ``timeout`` seconds; then the
    result is ``failed`` with a message saying it could not be decided. ``symbols`` lists
    the names an answer may use (default: those of the reference).

    Examples
    --------
    >>> import sympy
    >>> L_alpha, V_N, M_q, s = sympy.symbols("L_alpha V_N M_q s")
    >>> reference = (s + L_alpha / V_N) * (s - M_q)
    >>> check = equivalent_expression()
    >>> check(s**2 + (L_alpha / V_N - M_q) * s - M_q * L_alpha / V_N, reference).status
    'passed'
    >>> check(s**2 + (L_alpha / V_N + M_q) * s, reference).message
    'not equivalent to the expected expression (the two differ at sample values of the symbols)'
    >>> check(s**2 + sympy.Symbol("Mq") * s, reference).message
    'the answer uses Mq, which the expected expression does not; check the symbol names'
    """
    return _EquivalentExpression(symbols=tuple(symbols) if isinstance(symbols, list) else symbols,
                                 rtol=rtol, timeout=timeout)


# ----------------------------------------------------------------------------------------
# angles
# ----------------------------------------------------------------------------------------

def _angle_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs((a[:, None] - b[None, :] + 180.0) % 360.0 - 180.0)


@dataclass(frozen=True, repr=False)
class _SameAngles(Check):
    factory: ClassVar[str] = "same_angles"
    kind: ClassVar[str] = "angles"
    tol_deg: float = 0.5

    def __post_init__(self) -> None:
        _tolerance("tol_deg", self.tol_deg)

    @staticmethod
    def _angles(value: Any) -> np.ndarray:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = [value]
        return _real_vector(value, "a list of angles in degrees", SYMPY_TIMEOUT)

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        try:
            want = self._angles(reference)
        except _Problem as problem:
            return CheckResult.failed(f"the reference value is unusable: {problem}")
        try:
            got = self._angles(answer)
        except _Problem as problem:
            return CheckResult.failed(str(problem))
        if not np.all(np.isfinite(got)):
            return CheckResult.failed("some of the angles given are not finite")
        tolerance = np.full(len(want), float(self.tol_deg))
        extra, missing, matched = _match(got, want, _angle_distance(got, want), tolerance)
        total = max(len(got), len(want))
        if matched == total:
            return CheckResult.scored(1.0, f"all {matched} angles match (modulo 360 degrees)")
        parts = [f"{matched} of {len(want)} angles match (modulo 360 degrees)"]
        if len(got) != len(want):
            parts.append(f"you gave {len(got)} angles, the answer has {len(want)}")
        degrees = np.degrees(got)
        if len(got) and np.all(np.abs(got) <= 2 * math.pi + 1e-9) and \
                _match(degrees, want, _angle_distance(degrees, want), tolerance)[2] > matched:
            parts.append("your angles look like radians; give them in degrees")
        if reveal and missing:
            parts.append(f"missing: {', '.join(f'{want[j]:.6g}' for j in missing)}")
        if extra:
            parts.append(f"not matching: your {', '.join(f'{got[i]:.6g}' for i in extra)}")
        return CheckResult.scored(matched / total, "; ".join(parts))

    def _form(self, reference: Any) -> dict[str, Any]:
        return {"kind": "angles", "count": len(self._angles(reference))}


def same_angles(tol_deg: float = 0.5) -> Check:
    """The same set of angles in degrees, modulo 360, within ``tol_deg``; partial credit.

    A single number is taken as a set of one angle.

    Examples
    --------
    >>> same_angles()([60, -60, 180], [60.0, 180.0, 300.0]).status
    'passed'
    >>> same_angles()([1.0472, 3.14159, 5.23599], [60.0, 180.0, 300.0]).message
    '0 of 3 angles match (modulo 360 degrees); your angles look like radians; give them in degrees; not matching: your 1.0472, 3.14159, 5.23599'
    """
    return _SameAngles(tol_deg=tol_deg)


# ----------------------------------------------------------------------------------------
# intervals
# ----------------------------------------------------------------------------------------

INTERVAL_SCALE_FLOOR = 1e-3
"""A finite segment end e of the reference is matched within
``atol + rtol * max(|e|, INTERVAL_SCALE_FLOOR * max|finite ends|)``, so that an end at 0 (a pole
or zero at the origin), computed in floating point, still matches (when every finite end of
the reference is 0, ``max|finite ends|`` is taken as 1)."""


def _intervals(value: Any) -> np.ndarray:
    """Segments as an (k, 2) float array, sorted and merged."""
    wanted = "real-axis segments as a list of [lo, hi] pairs"
    if isinstance(value, np.ndarray):
        if value.ndim == 1 and value.shape == (2,):
            value = value[None, :]
        if value.ndim != 2 or value.shape[1] != 2 or value.dtype.kind not in "iuf":
            raise _wrong_type(value, wanted)
        pairs = value.astype(float)
    elif isinstance(value, list):
        if len(value) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                   for x in value):
            value = [value]
        pairs = np.empty((len(value), 2))
        for i, pair in enumerate(value):
            if isinstance(pair, np.ndarray):
                pair = pair.tolist()
            if not isinstance(pair, list) or len(pair) != 2 or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in pair):
                raise _Problem(f"item {i} of the answer is {_describe(pair)}; each segment must be "
                               "a pair [lo, hi] of real numbers (-inf and inf allowed)")
            pairs[i] = pair
    else:
        raise _wrong_type(value, wanted)
    if np.any(np.isnan(pairs)):
        raise _Problem("a segment has a nan end")
    pairs = np.sort(pairs, axis=1)
    pairs = pairs[np.argsort(pairs[:, 0], kind="stable")]
    merged: list[list[float]] = []
    for lo, hi in pairs.tolist():
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    return np.array(merged, dtype=float).reshape(-1, 2)


@dataclass(frozen=True, repr=False)
class _SameIntervals(_RelativeAbsoluteCheck):
    factory: ClassVar[str] = "same_intervals"
    kind: ClassVar[str] = "intervals"

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        try:
            want = _intervals(reference)
        except _Problem as problem:
            return CheckResult.failed(f"the reference value is unusable: {problem}")
        try:
            got = _intervals(answer)
        except _Problem as problem:
            return CheckResult.failed(str(problem))
        if len(want) == 0 and len(got) == 0:
            return CheckResult.scored(1.0, "correct (no segments)")
        finite = np.abs(want[np.isfinite(want)])
        size = float(np.max(finite)) if len(finite) and np.max(finite) > 0 else 1.0

        def end_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            same_inf = np.isinf(a[:, None]) & (a[:, None] == b[None, :])
            with np.errstate(invalid="ignore"):
                gap = np.abs(a[:, None] - b[None, :])
            scale = self.atol + self.rtol * np.where(np.isinf(b), 0.0, np.maximum(
                np.abs(b), INTERVAL_SCALE_FLOOR * size))[None, :]
            return np.where(same_inf, 0.0, np.where(np.isfinite(gap), gap / np.maximum(
                scale, 1e-300), np.inf))

        distance = np.maximum(end_distance(got[:, 0], want[:, 0]),
                              end_distance(got[:, 1], want[:, 1]))
        extra, missing, matched = _match(got, want, distance, np.ones(len(want)))
        total = max(len(got), len(want))
        if matched == total:
            return CheckResult.scored(1.0, f"all {matched} segments match")
        parts = [f"{matched} of {len(want)} segments match (after merging overlapping ones)"]
        if len(got) != len(want):
            parts.append(f"you gave {len(got)} segments, the answer has {len(want)}")
        if reveal and missing:
            parts.append("missing: " + ", ".join(f"[{lo:.6g}, {hi:.6g}]" for lo, hi in want[missing]))
        if extra:
            parts.append("not matching: your " + ", ".join(
                f"[{lo:.6g}, {hi:.6g}]" for lo, hi in got[extra]))
        return CheckResult.scored(matched / total, "; ".join(parts))

    def _form(self, reference: Any) -> dict[str, Any]:
        return {"kind": "intervals", "count": len(_intervals(reference))}


def same_intervals(rtol: float = 1e-3, atol: float = 0) -> Check:
    """The same real-axis segments, in any order, after merging overlapping ones.

    Each segment is ``[lo, hi]`` (either order; ``-inf``/``inf`` allowed); a single pair may be
    given bare. Each finite end e of the reference must be met within
    ``atol + rtol * max(|e|, INTERVAL_SCALE_FLOOR * max|finite ends|)`` (see
    :data:`INTERVAL_SCALE_FLOOR`: an end at 0 gets a tolerance relative to the other ends, so
    ``1e-17`` for 0 passes without ``atol``); an infinite end only by the same infinity.
    Partial credit per segment.

    Examples
    --------
    >>> reference = [[-math.inf, -2.55], [-0.21, 0.0]]
    >>> same_intervals()([[0, -0.21], [-2.55, -math.inf]], reference).status
    'passed'
    >>> same_intervals()([[-0.21, 0], [-1, -0.5], [-0.6, -0.3]], reference).message
    '1 of 2 segments match (after merging overlapping ones); not matching: your [-1, -0.3]'
    >>> same_intervals()([[-math.inf, -2.55], [-0.21, 1e-17]], reference).status
    'passed'
    """
    return _SameIntervals(rtol=rtol, atol=atol)


# ----------------------------------------------------------------------------------------
# locus
# ----------------------------------------------------------------------------------------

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

LOCUS_GAP = 3.0
"""For coverage, consecutive points of a student's line or branch are joined by the segment
between them unless it is longer than ``LOCUS_GAP`` times the spacing of the points at both
its ends (the distance from a point to the nearest other point of the same line): such a step
is a gap, so a scatter whose consecutive points hop between branches covers only its points."""

LOCUS_COVER_SAMPLES = 2000
"""Points along the true locus within the reach at which coverage is measured, evenly spaced by
relative arc length (``|ds| / max(|s|, s_floor)``, a length in the log-polar plane): the share
of them near the student's locus is the share of the locus covered, and a stretch of the slow
roots near the origin weighs as much as a stretch of the fast ones that is as many times
longer as it lies farther out."""

LOCUS_COVER_FACTOR = 2.0
"""A point of the true locus is covered when the student's locus passes within
``LOCUS_COVER_FACTOR * tolerance`` of it, relative to its ``max(|s|, s_floor)``: coverage asks
whether every part of the locus is drawn (a scatter whose points are up to four tolerances
apart, relative to |s|, still draws it); whether it is drawn in the right place is the on-locus
test, at ``tolerance`` itself."""

LOCUS_MAX_GAINS = 40_000
"""Refining the reference locus stops once it has this many gains."""

LOCUS_MAX_FILL = 2_000_000
"""Filling in a student's lines for the coverage test stops once they hold this many points
(the steps still too long then count only by their ends)."""


def _system(reference: Any) -> tuple[np.ndarray, np.ndarray, int]:
    if not isinstance(reference, Mapping) or set(reference) != {"num", "den", "sign"}:
        raise _Problem("a locus reference must be {'num': [...], 'den': [...], 'sign': 1 or -1}")
    sign = reference["sign"]
    if sign not in (1, -1) or isinstance(sign, bool):
        raise _Problem(f"the sign of a locus must be 1 or -1, not {sign!r}")
    num, _ = _coefficients(reference["num"], SYMPY_TIMEOUT)
    den, _ = _coefficients(reference["den"], SYMPY_TIMEOUT)
    num, den = _trimmed(num), _trimmed(den)
    if np.any(np.abs(num.imag) > 0) or np.any(np.abs(den.imag) > 0) or not (
            np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise _Problem("the open loop must have finite real coefficients")
    if len(num) == 0 or len(den) < 2 or len(num) > len(den):
        raise _Problem("the open loop needs d(s) of degree >= 1 and a nonzero n(s) of degree "
                       "<= deg d(s)")
    return num.real, den.real, int(sign)


def _closed_loop_roots(num: np.ndarray, den: np.ndarray, gains: np.ndarray) -> np.ndarray:
    """Roots of d + k n for each k: shape (len(gains), deg d); rows whose degree drops are nan."""
    order = len(den) - 1
    padded = np.concatenate([np.zeros(order + 1 - len(num)), num])
    coefficients = den[None, :] + gains[:, None] * padded[None, :]
    lead = coefficients[:, 0]
    good = np.abs(lead) > 1e-12 * np.max(np.abs(coefficients), axis=1)
    roots = np.full((len(gains), order), np.nan + 0j)
    if np.any(good):
        monic = coefficients[good, 1:] / lead[good, None]
        companion = np.zeros((int(good.sum()), order, order))
        companion[:, 0, :] = -monic
        if order > 1:
            companion[:, np.arange(1, order), np.arange(order - 1)] = 1.0
        roots[good] = np.linalg.eigvals(companion)
    return roots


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


def _threshold(points: np.ndarray, tolerance: float, s_floor: float) -> np.ndarray:
    """The distance allowed at each point: ``tolerance * max(|p|, s_floor)``."""
    return tolerance * np.maximum(np.abs(points), s_floor)


@dataclass(frozen=True, eq=False)
class _TrueLocus:
    """The true locus sampled for judging: read-only arrays, shared between calls.

    ``points`` are the vertices of every branch (any ``|s|``), spaced at most about a third
    of the allowed distance at them, and the zeros: the on-locus test of plotted points measures
    distances to them. ``cover`` holds :data:`LOCUS_COVER_SAMPLES` points evenly spaced by
    relative arc length along the locus within the reach: the share of them near the student's
    curve is the share of the locus it covers. ``s_floor`` is the floor of every relative
    distance (see :data:`LOCUS_S_FLOOR`).
    """

    points: np.ndarray
    cover: np.ndarray
    s_floor: float


def _refined_roots(num: np.ndarray, den: np.ndarray, sign: int, tolerance: float,
                   s_floor: float) -> np.ndarray:
    """Closed-loop roots, one row per gain (in order of |k|), refined root by root.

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
            coarse_a = forward > _threshold(a, tolerance, s_floor) / 3
            coarse_b = backward > _threshold(b, tolerance, s_floor) / 3
        usable = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
        coarse = np.flatnonzero(usable & (np.any(coarse_a, axis=1) | np.any(coarse_b, axis=1)))
        if len(coarse) == 0 or len(gains) > LOCUS_MAX_GAINS:
            break
        middle = (gains[coarse] + gains[coarse + 1]) / 2
        gains = np.concatenate([gains, middle])
        gains = gains[np.argsort(np.abs(gains), kind="stable")]
        roots = _closed_loop_roots(num, den, gains)
    return roots


def _tracked(roots: np.ndarray) -> np.ndarray:
    """Reorder each row of roots so that column j follows one branch from row to row."""
    tracked = roots.copy()
    order = tracked.shape[1]
    previous = None
    for i in range(len(tracked)):
        row = tracked[i]
        if not np.all(np.isfinite(row)):
            previous = None
            continue
        if previous is not None and order > 1:
            distance = np.abs(previous[:, None] - row[None, :])
            nearest = np.argmin(distance, axis=1)
            if len(np.unique(nearest)) < order:
                _, nearest = _assign(distance)
            tracked[i] = row = row[nearest]
        previous = row
    return tracked


def _thinned(branch: np.ndarray, tolerance: float, s_floor: float) -> np.ndarray:
    """The vertices of one branch, keeping one about every third of the allowed distance."""
    branch = branch[np.isfinite(branch)]
    if len(branch) < 3:
        return branch
    steps = np.abs(np.diff(branch)) / (_threshold(branch[:-1], tolerance, s_floor) / 3)
    units = np.floor(np.concatenate([[0.0], np.cumsum(steps)]))
    keep = np.concatenate([[True], units[1:] != units[:-1]])
    keep[-1] = True
    return branch[keep]


def _even_samples(branches: list[np.ndarray], tolerance: float, s_floor: float, reach: float,
                  count: int) -> np.ndarray:
    """``count`` points evenly spaced by relative arc length along the branches, |s| <= reach.

    The relative length of a step from a to b is ``|b - a| / max(|m|, s_floor)``, m its
    middle (the steps are a small fraction of ``|m|``). A step longer than the allowed distance
    is not a piece of the locus (a row of roots missing between them) and is left out.
    """
    starts, steps, weights = [], [], []
    for branch in branches:
        a, b = branch[:-1], branch[1:]
        good = np.isfinite(a) & np.isfinite(b)
        a, b = a[good], b[good]
        middle = (a + b) / 2
        keep = (np.abs(middle) <= reach) & (np.abs(b - a) <= _threshold(middle, tolerance,
                                                                        s_floor))
        starts.append(a[keep])
        steps.append(b[keep] - a[keep])
        weights.append(np.maximum(np.abs(middle[keep]), s_floor))
    start, step = np.concatenate(starts), np.concatenate(steps)
    length = np.abs(step) / np.concatenate(weights)
    total = float(np.sum(length))
    if total == 0:
        return np.array([], dtype=complex)
    ends = np.cumsum(length)
    positions = (np.arange(count) + 0.5) * (total / count)
    index = np.minimum(np.searchsorted(ends, positions, side="right"), len(ends) - 1)
    into = (positions - (ends[index] - length[index])) / np.maximum(length[index], 1e-300)
    return start[index] + np.clip(into, 0.0, 1.0) * step[index]


@functools.lru_cache(maxsize=64)
def _reference_locus(num: tuple[float, ...], den: tuple[float, ...], sign: int,
                     tolerance: float, reach: float) -> _TrueLocus:
    """The true locus of d + k n for gains of ``sign``, computed once per grader process."""
    num_array, den_array = np.array(num), np.array(den)
    s_floor = _s_floor(num_array, den_array, reach)
    tracked = _tracked(_refined_roots(num_array, den_array, sign, tolerance, s_floor))
    branches = [tracked[:, j] for j in range(tracked.shape[1])]
    _, zeros = _poles_and_zeros(num_array, den_array)
    points = np.concatenate([_thinned(b, tolerance, s_floor) for b in branches]
                            + [zeros.astype(complex)])
    cover = _even_samples(branches, tolerance, s_floor, reach, LOCUS_COVER_SAMPLES)
    points.setflags(write=False)
    cover.setflags(write=False)
    return _TrueLocus(points=points, cover=cover, s_floor=s_floor)


def _true_locus(num: np.ndarray, den: np.ndarray, sign: int, tolerance: float,
                reach: float) -> _TrueLocus:
    """:func:`_reference_locus` for coefficient arrays (made hashable for its cache)."""
    return _reference_locus(tuple(float(c) for c in num), tuple(float(c) for c in den),
                            int(sign), float(tolerance), float(reach))


def _spacing(points: np.ndarray) -> np.ndarray:
    """For each point, the distance to the nearest other (distinct) point of the same set."""
    from scipy.spatial import cKDTree

    if len(points) < 2:
        return np.full(len(points), np.inf)
    plane = np.column_stack([points.real, points.imag])
    count = min(len(points), 4)
    distance, _ = cKDTree(plane).query(plane, k=count)
    distance = np.where(distance[:, 1:] > 0, distance[:, 1:], np.inf)
    return np.min(distance, axis=1)


def _closest_to_origin(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest ``|s|`` on each segment from ``a`` to ``b``."""
    step = b - a
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.clip(-np.real(np.conj(a) * step) / np.abs(step) ** 2, 0.0, 1.0)
    return np.abs(a + np.nan_to_num(t) * step)


def _densify(branches: list[np.ndarray], tolerance: float, s_floor: float,
             reach: float) -> np.ndarray:
    """The student's locus as points: each branch or line, its steps filled in but for gaps.

    A step between consecutive points is a gap (see :data:`LOCUS_GAP`) or is halved until
    its pieces are at most half the allowed distance ``tolerance * max(|s|, s_floor)`` long
    at their point nearest the origin; steps wholly beyond the reach (where no coverage is
    measured) are not filled in, and filling stops at :data:`LOCUS_MAX_FILL` points.
    """
    pieces, starts, ends = [], [], []
    for branch in branches:
        branch = branch[np.isfinite(branch)]
        pieces.append(branch)
        if len(branch) < 2:
            continue
        spacing = _spacing(branch)
        a, b = branch[:-1], branch[1:]
        joined = np.abs(b - a) <= LOCUS_GAP * np.maximum(spacing[:-1], spacing[1:])
        joined &= _closest_to_origin(a, b) <= reach * (1 + tolerance)
        starts.append(a[joined])
        ends.append(b[joined])
    count = sum(len(p) for p in pieces)
    a = np.concatenate(starts) if starts else np.array([], dtype=complex)
    b = np.concatenate(ends) if ends else np.array([], dtype=complex)
    for _ in range(64):
        allowed = _threshold(_closest_to_origin(a, b), tolerance, s_floor) / 2
        long = np.abs(b - a) > allowed
        if not np.any(long) or count + int(np.sum(long)) > LOCUS_MAX_FILL:
            break
        middle = (a[long] + b[long]) / 2
        pieces.append(middle)
        count += len(middle)
        a = np.concatenate([a[long], middle])
        b = np.concatenate([middle, b[long]])
    return np.concatenate(pieces) if pieces else np.array([], dtype=complex)


def _nearest(points: np.ndarray, targets: np.ndarray) -> np.ndarray:
    from scipy.spatial import cKDTree

    tree = cKDTree(np.column_stack([targets.real, targets.imag]))
    distance, _ = tree.query(np.column_stack([points.real, points.imag]))
    return distance


def _percent(share: float) -> str:
    """A share in whole percent, rounded down (so 94.9 % reads 94 %, short of a 95 % bar)."""
    return f"{math.floor(share * 100 + 1e-9)}%"


@dataclass(frozen=True, repr=False)
class _OnLocus(Check):
    factory: ClassVar[str] = "on_locus"
    kind: ClassVar[str] = "locus"
    tolerance: float = 0.02

    def __post_init__(self) -> None:
        _tolerance("tolerance", self.tolerance, positive=True)

    def _gains_and_roots(self, answer: Mapping[str, Any], num: np.ndarray, den: np.ndarray,
                         sign: int, s_floor: float) -> tuple[np.ndarray, list[np.ndarray], str]:
        """Share-on-locus inputs for gains + roots: (on flags, branches, note)."""
        gains = _real_vector(answer["gains"], "a list or 1-d array of gains", SYMPY_TIMEOUT)
        if len(gains) == 0 or not np.all(np.isfinite(gains)):
            raise _Problem("the gains must be a non-empty list or 1-d array of real numbers")
        roots = answer["roots"]
        order = len(den) - 1
        if isinstance(roots, list):
            try:
                roots = np.array([_vector(row, "rows of roots", SYMPY_TIMEOUT) for row in roots]
                                 if all(isinstance(r, (list, np.ndarray)) for r in roots)
                                 else _vector(roots, "rows of roots", SYMPY_TIMEOUT))
            except ValueError:
                raise _Problem("the rows of roots have different lengths") from None
        if not isinstance(roots, np.ndarray) or roots.dtype.kind not in "iufc":
            raise _wrong_type(roots, f"an array of roots of shape ({len(gains)}, {order})")
        note = ""
        if roots.ndim == 1 and order == 1:
            roots = roots[:, None]
        if roots.shape == (order, len(gains)) and order != len(gains):
            roots, note = roots.T, " (your roots array was transposed: one row per gain)"
        if roots.shape != (len(gains), order):
            raise _Problem(f"the roots must have shape ({len(gains)}, {order}): one row of "
                           f"{order} roots per gain; got shape {roots.shape}")
        roots = roots.astype(complex)
        if sign < 0 and np.all(gains >= 0):
            gains, note = -gains, note + " (your gains were read as magnitudes of negative gains)"
        true = _closed_loop_roots(num, den, gains)
        on = np.zeros(roots.shape, dtype=bool)
        for i in range(len(gains)):
            if not np.all(np.isfinite(true[i])):
                on[i] = np.isfinite(roots[i])  # a root at infinity: nothing to judge
                continue
            with np.errstate(invalid="ignore"):
                relative = (np.abs(roots[i][:, None] - true[i][None, :])
                            / np.maximum(np.abs(roots[i]), s_floor)[:, None])
            relative = np.nan_to_num(relative, nan=1e300, posinf=1e300)
            rows, cols = _assign(relative)
            on[i, rows] = (relative[rows, cols] <= self.tolerance) & (sign * gains[i] >= 0)
        order_by_gain = np.argsort(gains, kind="stable")
        sorted_roots = roots[order_by_gain]
        branches = self._branches(sorted_roots)
        return on.ravel(), branches, note

    @staticmethod
    def _branches(rows: np.ndarray) -> list[np.ndarray]:
        """Split rows of roots into branches by matching each row to the one before."""
        tracked = rows.copy()
        for i in range(1, len(tracked)):
            if not (np.all(np.isfinite(tracked[i - 1])) and np.all(np.isfinite(tracked[i]))):
                continue
            distance = np.abs(tracked[i - 1][:, None] - tracked[i][None, :])
            _, cols = _assign(distance)
            tracked[i] = tracked[i][cols]
        return [tracked[:, j] for j in range(tracked.shape[1])]

    def __call__(self, answer: Any, reference: Any, *, reveal: bool = False) -> CheckResult:
        try:
            num, den, sign = _system(reference)
        except _Problem as problem:
            return CheckResult.failed(f"the reference system is unusable: {problem}")
        reach = _reach(num, den)
        true = _true_locus(num, den, sign, self.tolerance, reach)
        s_floor = true.s_floor
        try:
            if isinstance(answer, FigureData):
                lines = [line.x + 1j * line.y for ax in answer.axes for line in ax.lines]
                points = np.concatenate(lines) if lines else np.array([], dtype=complex)
                points = points[np.isfinite(points)]
                if len(points) == 0:
                    raise _Problem("the figure has no plotted points")
                branches, note = lines, ""
                on = None
            elif isinstance(answer, Mapping) and set(answer) == {"gains", "roots"}:
                problem = _marker_problem(answer["gains"]) or _marker_problem(answer["roots"])
                if problem:
                    raise _Problem(problem)
                on, branches, note = self._gains_and_roots(answer, num, den, sign, s_floor)
                points = np.concatenate([b for b in branches])
                points = points[np.isfinite(points)]
            else:
                raise _wrong_type(answer, "a root locus: gains with their roots, or a figure")
        except _Problem as problem:
            return CheckResult.failed(str(problem))
        if on is None:  # figure: relative distance of each plotted point to the true locus
            on = _nearest(points, true.points) <= _threshold(points, self.tolerance, s_floor)
        share_on = float(np.mean(on)) if len(on) else 0.0
        inside = true.cover
        covering = _densify(branches, self.tolerance, s_floor, reach)
        poles, _ = _poles_and_zeros(num, den)
        near = LOCUS_COVER_FACTOR * self.tolerance
        if len(covering) == 0:
            share_cover, started = (0.0 if len(inside) else 1.0), 0
        else:
            share_cover = (float(np.mean(_nearest(inside, covering)
                                         <= _threshold(inside, near, s_floor)))
                           if len(inside) else 1.0)
            started = int(np.sum(_nearest(poles, covering) <= _threshold(poles, near, s_floor)))
        good_on = share_on >= LOCUS_SHARE
        good_cover = share_cover >= LOCUS_SHARE and started == len(poles)
        text = (f"{_percent(share_on)} of your {on.size} points lie on the root locus"
                f"{' at their gains' if not isinstance(answer, FigureData) else ''}; they cover "
                f"{_percent(share_cover)} of the locus within |s| <= {reach:.3g}, its length "
                f"measured relative to |s| (so the slow roots near the origin count as much as "
                f"the fast ones), and {started} of the {len(poles)} open-loop poles where it "
                f"starts")
        if good_on and good_cover:
            return CheckResult.scored(1.0, "correct: " + text + note)
        wrong = [] if good_on else [f"need {LOCUS_SHARE:.0%} of the points on the locus"]
        if share_cover < LOCUS_SHARE:
            wrong.append("part of the locus is missing or too sparsely sampled (use more gains, "
                         "spaced logarithmically, so that the roots near the origin are resolved "
                         "as well as the far ones)")
        if started < len(poles):
            wrong.append("the locus must start at every open-loop pole (include the gain 0, "
                         "and check the open loop d(s) you used)")
        return CheckResult.scored(0.5 if (good_on or good_cover) else 0.0,
                                  text + "; " + "; ".join(wrong) + note)

    def _form(self, reference: Any) -> dict[str, Any]:
        _, den, _ = _system(reference)
        return {"kind": "locus", "order": len(den) - 1}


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

    a. on the locus: at least 95 % of the student's points lie on the true locus, within
       ``tolerance``. For gains and roots each row is matched (optimal assignment, by relative
       distance) to the roots of d + k n at the student's own gain (a gain of the wrong sign
       puts its row off the locus); for a figure each point's distance to a dense sampling of
       the true locus is used.
    b. coverage: the student's locus passes within ``LOCUS_COVER_FACTOR * tolerance`` (see
       :data:`LOCUS_COVER_FACTOR`) of every open-loop pole, where the locus starts at k = 0,
       and of at least 95 % of the true locus within |s| <= R, its length measured relative to
       |s| (``|ds| / max(|s|, s_floor)``, the length in the log-polar plane, so that the small
       loop of the slow roots weighs as much as the large one of the fast roots). The locus is
       sampled at :data:`LOCUS_COVER_SAMPLES` points evenly spaced by that length, branch by
       branch, and each counts when it is near the student's points joined branch by branch
       (or the plotted lines); a step much longer than the spacing of the student's points
       there is a gap, not joined (see :data:`LOCUS_GAP`). A locus that steps over the slow
       loop, or one of another open loop that shares its fast part, fails this test.

    The sampled true locus is cached per system, sign, tolerance and reach (one grader
    process computes it once for a whole batch).

    Both give full credit, one of them half, none zero.

    Examples
    --------
    >>> import numpy as np
    >>> num, den = [1.0], [1.0, 3.0, 0.0]          # k / (s (s + 3))
    >>> gains = np.concatenate([[0.0], np.logspace(-3, 3, 400)])
    >>> roots = np.array([np.roots([1.0, 3.0, k]) for k in gains])
    >>> reference = {"num": num, "den": den, "sign": 1}
    >>> on_locus()({"gains": gains, "roots": roots}, reference).status
    'passed'
    >>> on_locus()({"gains": gains[:100], "roots": roots[:100]}, reference).status
    'partial'
    """
    return _OnLocus(tolerance=tolerance)


# ----------------------------------------------------------------------------------------
# registries
# ----------------------------------------------------------------------------------------

LIMITED_TASKS: Mapping[str, Callable[..., Any]] = MappingProxyType({
    "numbers": _numbers,
    "coefficients": _polynomial_coefficients,
    "equivalence": _equivalence,
})
"""Task name -> the module-level function that :func:`rootlocus_grader.judge.limited.run_limited`
runs for it in a time- and memory-limited child; the check server runs no other."""


def warm_up_limited_tasks() -> None:
    """Run each task of :data:`LIMITED_TASKS` once on small fixed values.

    The check server calls it once before it forks any child, so that sympy's first-use costs
    (lazy imports, the caches of evalf and of the trigonometric functions) are paid there
    rather than in every child: the first equivalence of a trigonometric identity in a fresh
    child takes tens of milliseconds, in a child of a warmed-up server a few.

    Examples
    --------
    >>> warm_up_limited_tasks()
    """
    import sympy

    x = sympy.Symbol("x")
    LIMITED_TASKS["numbers"]([sympy.sqrt(3) + sympy.E * sympy.I])
    LIMITED_TASKS["coefficients"](5 * x**3 + x / 7 + 2.5, "x")
    LIMITED_TASKS["equivalence"]((x + 2)**2, x**2 + 4 * x + 4, 1e-6)
    LIMITED_TASKS["equivalence"](sympy.sin(x)**2 + sympy.cos(x)**2 + sympy.exp(x),
                                 sympy.exp(x) + 1, 1e-6)


REGISTRY: Mapping[str, Callable[..., Check]] = MappingProxyType({
    "number": close_to,
    "complex": complex_close_to,
    "roots": same_roots,
    "polynomial": same_polynomial,
    "expression": equivalent_expression,
    "angles": same_angles,
    "intervals": same_intervals,
    "locus": on_locus,
})
"""Comparator kind (the ``check`` key of a check spec) -> factory."""


def build(kind: str, params: Mapping[str, Any]) -> Check:
    """Build the comparator ``kind`` with ``params`` (the other keys of a spec's question).

    Raises
    ------
    SpecError
        For an unknown kind, an unknown parameter or an invalid value, naming it.

    Examples
    --------
    >>> build("angles", {"tol_deg": 1})
    same_angles(tol_deg=1)
    >>> build("expression", {"symbols": ["s", "M_q"]})
    equivalent_expression(symbols=('s', 'M_q'), rtol=1e-06, timeout=5.0)
    >>> build("numbr", {})
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.SpecError: unknown check kind 'numbr'; use one of: number, complex, roots, polynomial, expression, angles, intervals, locus
    >>> build("number", {"rtl": 1e-3})
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.SpecError: check 'number' has no parameter 'rtl'; its parameters are: rtol, atol
    """
    import inspect

    factory = REGISTRY.get(kind) if isinstance(kind, str) else None
    if factory is None:
        raise SpecError(f"unknown check kind {kind!r}; use one of: {', '.join(REGISTRY)}")
    names = list(inspect.signature(factory).parameters)
    for key in params:
        if key not in names:
            raise SpecError(f"check {kind!r} has no parameter {key!r}; its parameters are: "
                            f"{', '.join(names)}")
    try:
        return factory(**params)
    except SpecError as error:
        raise SpecError(f"check {kind!r}: {error}") from None


__all__ = [
    "EXPRESSION_SAMPLES", "INTERVAL_SCALE_FLOOR", "LOCUS_COVER_SAMPLES", "LOCUS_GAP",
    "LOCUS_COVER_FACTOR", "LOCUS_MAX_FILL", "LOCUS_MAX_GAINS", "LOCUS_SHARE", "LOCUS_S_FLOOR", "POLY_SCALE_FLOOR",
    "LIMITED_TASKS", "REGISTRY", "ROOT_SCALE_FLOOR", "SYMPY_TIMEOUT", "Check", "CheckResult",
    "build", "close_to",
    "complex_close_to", "equivalent_expression", "on_locus", "same_angles", "same_intervals",
    "same_polynomial", "same_roots", "warm_up_limited_tasks",
]
