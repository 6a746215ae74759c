"""``expression``: a sympy expression equal to the reference, symbols matched by name.

First an exact test (the expanded difference is 0); failing that, both are evaluated at
:data:`EXPRESSION_SAMPLES` random complex points (fixed seed) and must agree within ``rtol``.
It runs in the limited check server, killed after ``timeout`` seconds; then the result is
``failed`` with a message saying it could not be decided.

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

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

from rootlocus_grader.judge.base import Check, Problem, symbol_names, tolerance
from rootlocus_grader.judge.limited import run_limited
from rootlocus_grader.judge.read import real_of_int, wrong_type
from rootlocus_grader.judge.result import CheckResult

EXPRESSION_SAMPLES = 8
"""Random points at which two expressions are compared when the exact test does not decide."""


def equivalence_task(answer: Any, reference: Any, rtol: float) -> list[str]:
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
        if not abs(va - vr) <= rtol * max(abs(va), abs(vr), 1e-12):
            return ["failed", "not equivalent to the expected expression (the two differ at "
                              "sample values of the symbols)"]
        agree += 1
        if agree == EXPRESSION_SAMPLES:
            break
    if agree < 3:
        return ["failed", "could not decide: the expressions could not be evaluated at enough "
                          "sample points"]
    return ["passed", f"correct (equal to the expected expression at {agree} sample points)"]


def _expression(value: Any) -> Any:
    import numpy as np
    import sympy

    if isinstance(value, sympy.Poly):
        return value.as_expr()
    if isinstance(value, sympy.Expr):
        return value
    if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iufc":
        value = value.item()
    if isinstance(value, int) and not isinstance(value, bool):
        return sympy.Float(real_of_int(value)) if abs(value) >= 2**1023 else sympy.Integer(value)
    if isinstance(value, float):
        return sympy.Float(value)
    if isinstance(value, complex):
        return sympy.Float(value.real) + sympy.I * sympy.Float(value.imag)
    if isinstance(value, str):
        raise Problem("the answer is a string; give a sympy expression (strings are never "
                      "parsed)")
    raise wrong_type(value, "a sympy expression")


@dataclass(frozen=True, repr=False)
class _EquivalentExpression(Check):
    factory: ClassVar[str] = "equivalent_expression"
    kind: ClassVar[str] = "expression"
    symbols: tuple[str, ...] | None = None
    rtol: float = 1e-6
    timeout: float = 5.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "symbols", symbol_names(self.symbols))
        tolerance("rtol", self.rtol)
        tolerance("timeout", self.timeout, positive=True)

    def read_answer(self, answer: Any, want: Any) -> Any:
        got = _expression(answer)
        if want is not None:
            allowed = frozenset(self.symbols) if self.symbols is not None else \
                frozenset(str(x) for x in want.free_symbols)
            unknown = sorted({str(x) for x in got.free_symbols} - allowed)
            if unknown:
                shown = ", ".join(unknown[:5]) + (" ..." if len(unknown) > 5 else "")
                raise Problem(f"the answer uses {shown}, which the expected expression does "
                              "not; check the symbol names")
        return got

    def compare(self, got: Any, want: Any, *, reveal: bool) -> CheckResult:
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

    def form_of(self, want: Any) -> dict[str, Any]:
        form: dict[str, Any] = {"kind": "expression"}
        if self.symbols is not None:
            form["symbols"] = list(self.symbols)
        return form


def equivalent_expression(symbols: Sequence[str] | None = None, rtol: float = 1e-6,
                          timeout: float = 5.0) -> Check:
    """A sympy expression equal to the reference, symbols matched by name; ``symbols`` lists
    the names an answer may use (default: those of the reference)."""
    return _EquivalentExpression(symbols=tuple(symbols) if isinstance(symbols, list) else symbols,
                                 rtol=rtol, timeout=timeout)


__all__ = ["EXPRESSION_SAMPLES", "equivalence_task", "equivalent_expression"]
