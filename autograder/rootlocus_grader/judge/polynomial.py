"""``polynomial``: the same polynomial, up to a constant factor chosen by the spec's ``scale``.

``scale = "common"`` (the default) allows one nonzero factor common to all the polynomials of a
question (d and n of a split, num and den of a closed loop): a numerator that lost the gain, or
n(s) = -s where the answer is s (which swaps the loci of k > 0 and k < 0), does not pass. The
factor is the one (read off a leading coefficient) that passes the most of them; of equals,
the one nearest 1.
``"each"`` allows a factor per polynomial, ``"none"`` no factor at all. An answer equal to the
reference is said to be equal.

Examples
--------
>>> import sympy
>>> s = sympy.Symbol("s")
>>> reference = [1, 2.57, 9.68, 0.202, 0.145]
>>> same_polynomial()(2 * s**4 + 5.14 * s**3 + 19.36 * s**2 + 0.404 * s + 0.29, reference).message
'correct (equal up to a constant factor)'
>>> same_polynomial()([1, 2.57, 9.68, 0.202, 0.145], reference).message
'correct (equal)'
>>> same_polynomial()([1, 2.57, 9.68, 0.3, 0.145], reference).message
'after scaling to the same leading coefficient, the coefficients of s differ'
>>> check = same_polynomial()
>>> d, n = check.read_reference([1, 3, 2]), check.read_reference([1, 0])
>>> [r.message for r in check.judge_group([[2, 6, 4], [-2, 0]], [d, n])]
["correct (equal up to a constant factor common to this question's polynomials)", 'the coefficients match the expected ones up to a constant factor, but not up to the factor the other polynomials of this question share: scale them all alike']
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np

from rootlocus_grader.errors import SpecError
from rootlocus_grader.judge.base import Check, Problem, tolerance
from rootlocus_grader.judge.limited import run_limited
from rootlocus_grader.judge.read import SYMPY_TIMEOUT, vector, wrong_type
from rootlocus_grader.judge.result import CheckResult

POLY_SCALE_FLOOR = 1e-6
"""After scaling, coefficient c_i of the reference is matched within
``rtol * max(|c_i|, POLY_SCALE_FLOOR * max|c|)``."""

SCALES = ("common", "each", "none")
"""The values of the ``scale`` parameter."""

Scale = Literal["common", "each", "none"]


@dataclass(frozen=True)
class Coefficients:
    """A polynomial read for comparison: coefficients highest power first (leading zeros
    trimmed) and its variable's name (None for a coefficient list)."""

    values: np.ndarray
    variable: str | None


def coefficients_task(expr: Any, variable: str | None) -> list[list[float]]:
    """Task ``coefficients`` (runs in a limited child): the coefficients of ``expr`` as a
    polynomial in the symbol named ``variable`` (highest power first; ``expr`` itself when
    ``variable`` is None), each as ``[re, im]``."""
    import sympy

    from rootlocus_grader.judge.read import numbers_task

    if variable is None:
        return numbers_task([expr])
    symbol = sympy.Symbol(variable)
    if not expr.is_polynomial(symbol):
        raise ValueError(f"it is not a polynomial in {symbol}")
    return numbers_task(sympy.Poly(expr, symbol).all_coeffs())


def _trimmed(values: np.ndarray) -> np.ndarray:
    nonzero = np.flatnonzero(values != 0)
    return values[nonzero[0]:] if len(nonzero) else values[:0]


def read_coefficients(value: Any) -> Coefficients:
    """Coefficients (highest power first) of a list, array, Poly or expression in one variable."""
    import sympy

    wanted = "a polynomial (coefficients highest power first, a sympy Poly or an expression in s)"
    if isinstance(value, (list, np.ndarray)):
        return Coefficients(_trimmed(vector(value, wanted)), None)
    if isinstance(value, bool) or not isinstance(value, sympy.Basic):
        raise wrong_type(value, wanted)
    if isinstance(value, sympy.Poly):
        if len(value.gens) != 1:
            raise Problem("the answer is a Poly in several variables; use one, s")
        names = sorted(value.free_symbols, key=str)
        if len(names) > 1:
            raise Problem("the answer is a Poly with symbols in its coefficients; a polynomial "
                          "here has numbers for coefficients")
        variable: str | None = str(value.gens[0])
        expr = value.as_expr()
    else:
        names = sorted(value.free_symbols, key=str)
        if len(names) > 1:
            shown = ", ".join(map(str, names[:5])) + (" ..." if len(names) > 5 else "")
            raise Problem(f"the answer has the symbols {shown}; a polynomial here has numbers "
                          "for coefficients and one variable, s")
        variable = str(names[0]) if names else None
        expr = value
    outcome, result = run_limited("coefficients", (expr, variable), SYMPY_TIMEOUT)
    if outcome == "timeout":
        raise Problem(f"the answer's coefficients could not be worked out within "
                      f"{SYMPY_TIMEOUT:g} s")
    if outcome == "error":
        raise Problem(f"the answer's coefficients could not be worked out ({result})")
    return Coefficients(_trimmed(np.array([complex(re, im) for re, im in result])), variable)


def _lead_ratio(got: np.ndarray, want: np.ndarray) -> complex | None:
    """The factor ``got / want`` read off the leading coefficients, when finite and nonzero."""
    with np.errstate(all="ignore"):
        factor = complex(got[0] / want[0])
    if not (np.isfinite(factor.real) and np.isfinite(factor.imag)) or factor == 0:
        return None
    return factor


@dataclass(frozen=True, repr=False)
class _SamePolynomial(Check):
    factory: ClassVar[str] = "same_polynomial"
    kind: ClassVar[str] = "polynomial"
    rtol: float = 1e-3
    scale: Scale = "common"

    def __post_init__(self) -> None:
        tolerance("rtol", self.rtol)
        if self.scale not in SCALES:
            raise SpecError(f"parameter 'scale' must be one of {', '.join(SCALES)}, not "
                            f"{self.scale!r}")

    def read_answer(self, answer: Any, want: Any) -> Coefficients:
        return read_coefficients(answer)

    def read_reference(self, reference: Any) -> Coefficients:
        want = read_coefficients(reference)
        if len(want.values) == 0 or not np.all(np.isfinite(want.values)):
            raise Problem("the reference polynomial is zero or not finite")
        return want

    def _problem(self, got: Coefficients, want: Coefficients) -> str | None:
        if want.variable and got.variable and want.variable != got.variable:
            return f"the answer is a polynomial in {got.variable}; write it in {want.variable}"
        if not np.all(np.isfinite(got.values)):
            return "some coefficients of the answer are not finite"
        if len(got.values) == 0:
            return "the answer is the zero polynomial"
        if len(got.values) != len(want.values):
            return (f"the answer has degree {len(got.values) - 1}, but the expected polynomial "
                    f"has degree {len(want.values) - 1}")
        return None

    def _bad(self, got: np.ndarray, want: np.ndarray, factor: complex) -> np.ndarray:
        """Which coefficients of ``got / factor`` miss those of ``want`` (NaN misses)."""
        with np.errstate(all="ignore"):
            scaled = got / factor
            floor = POLY_SCALE_FLOOR * float(np.max(np.abs(want)))
            allowed = self.rtol * np.maximum(np.abs(want), floor)
            good = np.isfinite(scaled) & (np.abs(scaled - want) <= allowed)
        return ~good

    def _verdict(self, got: Coefficients, want: Coefficients, factor: complex | None,
                 shared: bool, reveal: bool) -> CheckResult:
        problem = self._problem(got, want)
        if problem:
            return CheckResult.failed(problem)
        if factor is None:
            factor = 1.0 if self.scale == "none" else _lead_ratio(got.values, want.values)
        if factor is None:
            return CheckResult.failed("the leading coefficient of the answer cannot be compared")
        bad = self._bad(got.values, want.values, factor)
        if not np.any(bad):
            if not np.any(self._bad(got.values, want.values, 1.0)):
                return CheckResult.scored(1.0, "correct (equal)")
            common = " common to this question's polynomials" if shared else ""
            return CheckResult.scored(1.0, f"correct (equal up to a constant factor{common})")
        own = _lead_ratio(got.values, want.values)
        if shared and own is not None and not np.any(self._bad(got.values, want.values, own)):
            return CheckResult.failed("the coefficients match the expected ones up to a constant "
                                      "factor, but not up to the factor the other polynomials of "
                                      "this question share: scale them all alike")
        degree = len(want.values) - 1
        powers = [f"s^{degree - i}" if degree - i > 1 else ("s" if degree - i == 1 else "1")
                  for i in np.flatnonzero(bad)]
        if reveal:
            shown = np.round((want.values / want.values[0]).real, 6).tolist()
            detail = f"; expected (scaled to leading coefficient 1) {shown}"
        else:
            detail = ""
        how = "as given" if self.scale == "none" else "after scaling to the same leading coefficient"
        return CheckResult.failed(f"{how}, the coefficients of {', '.join(powers)} differ{detail}")

    def compare(self, got: Coefficients, want: Coefficients, *, reveal: bool) -> CheckResult:
        return self._verdict(got, want, None, False, reveal)

    def judge_group(self, answers: Sequence[Any], wants: Sequence[Any], *,
                    reveal: bool = False) -> list[CheckResult]:
        if self.scale != "common" or len(answers) < 2:
            return super().judge_group(answers, wants, reveal=reveal)
        read: list[Coefficients | CheckResult] = []
        for answer in answers:
            try:
                read.append(self.read_answer(answer, None))
            except Problem as problem:
                read.append(CheckResult.failed(str(problem)))
        candidates = []
        for got, want in zip(read, wants):
            if isinstance(got, Coefficients) and self._problem(got, want) is None:
                factor = _lead_ratio(got.values, want.values)
                if factor is not None:
                    candidates.append(factor)
        best: list[CheckResult] | None = None
        # the most credit; of equals, the factor nearest 1 (as written beats rescaled)
        candidates.sort(key=lambda factor: abs(factor - 1))
        for factor in candidates or [None]:
            results = [got if isinstance(got, CheckResult)
                       else self._verdict(got, want, factor, True, reveal)
                       for got, want in zip(read, wants)]
            if best is None or sum(r.fraction for r in results) > sum(r.fraction for r in best):
                best = results
        assert best is not None
        return best

    def form_of(self, want: Coefficients) -> dict[str, Any]:
        return {"kind": "polynomial", "degree": len(want.values) - 1}


def same_polynomial(rtol: float = 1e-3, scale: Scale = "common") -> Check:
    """The same polynomial up to a constant factor (see ``scale`` above and
    :data:`POLY_SCALE_FLOOR`).

    Accepts coefficient lists or arrays (highest power first; items of any number form), a
    sympy Poly, or a sympy expression in one variable (which must be the reference's variable,
    if it has one). Non-finite coefficients, or a scaling that overflows, never pass.
    """
    return _SamePolynomial(rtol=rtol, scale=scale)


__all__ = ["POLY_SCALE_FLOOR", "SCALES", "Coefficients", "coefficients_task",
           "read_coefficients", "same_polynomial"]
