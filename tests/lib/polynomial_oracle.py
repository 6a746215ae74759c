"""How ``rootlocus.openloop`` turned values into polynomials before it reused canonical Polys and
read the domain to skip checks: every value rebuilt as ``sympy.Poly(expression, s)``, every
coefficient put through sympy's assumptions. Kept here only as the oracle the library must still
agree with, result for result and refusal for refusal (see test_polynomial_corpus.py)."""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import numpy as np
import sympy

from rootlocus.errors import (
    ImproperSystemError,
    NonFiniteCoefficientError,
    NotPolynomialError,
    ZeroDenominatorError,
)
from rootlocus.scalars import not_a_number
from rootlocus.symbols import s


def as_coefficient(value: Any, where: str) -> sympy.Expr:
    if value is None:
        raise NotPolynomialError(f"{where} is None; pass a number or a sympy expression")
    if not_a_number(value) is not None:
        raise NotPolynomialError(f"{where} is {value!r}, {not_a_number(value)}; pass a number or "
                                 "a sympy expression")
    if isinstance(value, str):
        raise NotPolynomialError(
            f"{where} is the string {value!r}; strings are never parsed, pass a number or a "
            "sympy expression such as sympy.Rational(1, 3)"
        )
    if isinstance(value, sympy.Basic):
        expr = value
    elif isinstance(value, Fraction):
        expr = sympy.Rational(value.numerator, value.denominator)
    elif isinstance(value, numbers.Integral):
        expr = sympy.Integer(int(value))
    elif isinstance(value, numbers.Real):
        expr = sympy.Float(float(value))
    else:
        raise NotPolynomialError(
            f"{where} is {value!r} of type {type(value).__name__}; coefficients must be real "
            "numbers or sympy expressions"
        )
    if not isinstance(expr, sympy.Expr) or s in expr.free_symbols:
        raise NotPolynomialError(f"{where} is {expr!r}; a coefficient must not contain s")
    check_real_and_finite(expr, where)
    return expr


def check_real_and_finite(expr: sympy.Expr, where: str) -> None:
    if expr.has(sympy.nan, sympy.oo, -sympy.oo, sympy.zoo):   # a sympy Float is finite
        raise NonFiniteCoefficientError(
            f"{where} is {expr}; coefficients must be finite numbers (NaN and infinity have no "
            "root locus), check how they were computed")
    if expr.is_real is False:
        raise NotPolynomialError(
            f"{where} is {expr}, which is not real; coefficients of a root locus must be real "
            "(declare symbols with real=True, or leave them without assumptions)")


def as_polynomial(value: Any, where: str) -> sympy.Poly:
    """The old conversion; its refusal of a sequence always named OpenLoop."""
    if isinstance(value, sympy.Poly):
        if value.gens != (s,):
            value = sympy.Poly(value.as_expr(), s)
        expr = value.as_expr()
    elif isinstance(value, (str, bytes)):
        expr = as_coefficient(value, where)
    elif isinstance(value, (Sequence, np.ndarray)):
        raise NotPolynomialError(
            f"{where} is a sequence; OpenLoop(num=..., den=...) takes polynomials in s, use "
            "OpenLoop.from_coeffs(num=[...], den=[...]) for coefficient lists (highest power first)"
        )
    elif isinstance(value, sympy.Basic):
        expr = value
    else:
        expr = as_coefficient(value, where)
    if not isinstance(expr, sympy.Expr) or not expr.is_polynomial(s):
        raise NotPolynomialError(f"{where} is {value}, which is not a polynomial in s")
    poly = sympy.Poly(expr, s)
    coefficients = poly.all_coeffs()
    for power, coefficient in zip(range(len(coefficients) - 1, -1, -1), coefficients):
        check_real_and_finite(coefficient, f"the coefficient of s**{power} in {where}")
    return poly


def open_loop(num: Any, den: Any) -> tuple[sympy.Poly, sympy.Poly]:
    """(num, den) as the old ``OpenLoop(num=..., den=...)`` held them, or its refusal."""
    num_poly = as_polynomial(num, "num")
    den_poly = as_polynomial(den, "den")
    if den_poly.is_zero:
        raise ZeroDenominatorError("den is identically zero; d(s) must be a nonzero polynomial")
    if num_poly.is_zero:
        raise ZeroDenominatorError(
            "num is identically zero; then k does not move any root, so there is no locus"
        )
    if num_poly.degree() > den_poly.degree():
        raise ImproperSystemError(
            f"deg n(s) = {num_poly.degree()} exceeds deg d(s) = {den_poly.degree()}: k n(s)/d(s) "
            "is improper; a root locus needs deg n <= deg d (swap num and den to study 1/k)"
        )
    return num_poly, den_poly


def from_coeffs(num: Sequence[Any], den: Sequence[Any]) -> tuple[sympy.Poly, sympy.Poly]:
    """(num, den) as the old ``OpenLoop.from_coeffs`` held them, or its refusal."""
    return open_loop(_from_sequence(num, "num"), _from_sequence(den, "den"))


def _from_sequence(coefficients: Sequence[Any], where: str) -> sympy.Expr:
    if isinstance(coefficients, (str, bytes)) or not isinstance(coefficients, (Sequence, np.ndarray)):
        raise NotPolynomialError(
            f"{where} must be a sequence of coefficients, highest power first, not {coefficients!r}"
        )
    if isinstance(coefficients, np.ndarray) and coefficients.ndim != 1:
        raise NotPolynomialError(
            f"{where} is an array of shape {coefficients.shape}; give a 1-D sequence of "
            "coefficients, highest power first (one polynomial, not a table)")
    values = list(coefficients)
    if not values:
        raise NotPolynomialError(f"{where} is an empty sequence; give at least one coefficient")
    degree = len(values) - 1
    return sum((as_coefficient(c, f"{where}[{i}]") * s ** (degree - i) for i, c in enumerate(values)),
               sympy.Integer(0))
