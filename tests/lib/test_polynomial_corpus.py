"""The library's polynomials are the oracle's, result for result and refusal for refusal.

``as_polynomial`` reuses a Poly in s whose domain is the one sympy picks, reads the domain to skip
coefficient checks that cannot fail, and ``OpenLoop.from_coeffs`` builds the Poly of number
coefficients directly; ``polynomial_oracle`` rebuilds and checks everything as before. On the
lessons' polynomials and a few hundred random values (Polys with explicit, unified and odd
domains, symbols with assumptions, non-real and non-finite numbers, bad types), both give the same
Poly (srepr, domain, representation), the same OpenLoop, the same split, or the same error type
and message.
"""

from __future__ import annotations

import importlib
import math
import random
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
import sympy

import polynomial_oracle as oracle
from outcomes import described, outcome
from rootlocus import OpenLoop, s
from rootlocus.aircraft import (
    D_V,
    L_V,
    M_alpha,
    M_q,
    V_N,
    characteristic_polynomial,
    example_flight_condition,
    example_quartic,
    g,
    longitudinal_matrix,
    phugoid_polynomial,
    short_period_polynomial,
)
from rootlocus.aircraft import L_alpha
from rootlocus import openloop
from rootlocus.openloop import as_polynomial
from rootlocus.split import split
from rootlocus.sympyversions import is_tested_sympy

I = sympy.I
PLAIN = sympy.symbols("a b")
ASSUMED = (sympy.Symbol("r", real=True), sympy.Symbol("p", positive=True),
           sympy.Symbol("n", negative=True, integer=True), sympy.Symbol("x", extended_real=True),
           sympy.Symbol("y", nonzero=True), sympy.Symbol("c", complex=True),
           sympy.Symbol("j", imaginary=True), sympy.Symbol("q", real=False),
           sympy.Symbol("z", zero=True), sympy.Symbol("w", infinite=True),
           sympy.Symbol("u", extended_positive=True), sympy.Symbol("f", finite=True))
SYMBOLS = PLAIN + ASSUMED
ODD_NUMBERS = (I, sympy.sqrt(-1), sympy.exp(I * sympy.pi / 3), sympy.sqrt(2), sympy.pi,
               sympy.Abs(PLAIN[0]) + I, I * PLAIN[0], I * PLAIN[0] * PLAIN[1], PLAIN[0] * ASSUMED[6],
               ASSUMED[6] ** 2, ASSUMED[6] * ASSUMED[7], 1 / ASSUMED[8], sympy.nan, sympy.oo,
               -sympy.oo, sympy.zoo, sympy.Float(10) ** 400, sympy.Float("1.5", 40),
               sympy.Rational(1, 3) + I, sympy.exp(PLAIN[0]), sympy.sin(PLAIN[1]) + 1)


def lesson_polynomials() -> list[Any]:
    """The polynomials the lessons build and hand to the library, by the lessons' own calls."""
    condition = example_flight_condition()
    delta = characteristic_polynomial(longitudinal_matrix())
    full = characteristic_polynomial(longitudinal_matrix(pitch_rate_derivatives=True))
    a = sympy.symbols("a_0:4")
    generic = s**4 + a[3] * s**3 + a[2] * s**2 + a[1] * s + a[0]
    values = [delta, full, phugoid_polynomial(), short_period_polynomial(), example_quartic(),
              generic, sympy.Poly(generic, s), characteristic_polynomial(longitudinal_matrix().subs(condition)),
              sympy.Poly(delta.as_expr().subs(condition), s), s + 2, s * (s + 1) * (s + 4) * (s + 6),
              4 * (s + 3), s**2 + 2 * s + 5, 10, s * (s + 2), sympy.Integer(1), -1, 2.5,
              sympy.Poly(s**2 + 0.202 * s + 9.68, s)]
    for poly, parameters in ((delta, (D_V, M_q, M_alpha, L_alpha / V_N)),
                             (phugoid_polynomial(), (D_V, g * L_V / V_N)),
                             (short_period_polynomial(), (M_q, M_alpha, L_alpha / V_N)),
                             (generic, a)):
        for k in parameters:
            d, n = split(poly, k)
            values += [d, n, d.as_expr().subs(condition), n.as_expr().subs(condition)]
    return values


def random_coefficient(rng: random.Random) -> Any:
    roll = rng.random()
    if roll < 0.25:
        return sympy.Integer(rng.randint(-9, 9))
    if roll < 0.4:
        return sympy.Rational(rng.randint(-9, 9), rng.randint(1, 5))
    if roll < 0.55:
        return sympy.Float(rng.uniform(-10, 10))
    if roll < 0.6:
        return rng.choice(ODD_NUMBERS)
    # a polynomial or a ratio of polynomials in a few symbols, with rational coefficients
    chosen = rng.sample(SYMBOLS, rng.randint(1, 3))
    numerator = sum(rng.randint(-3, 3) * x ** rng.randint(0, 2) for x in chosen) + rng.randint(-2, 2)
    if rng.random() < 0.4:
        numerator /= (rng.choice(chosen) + rng.randint(0, 2)) * rng.choice((1, 2, sympy.Rational(1, 3)))
    return numerator


def random_polynomial(rng: random.Random) -> Any:
    """A random value for as_polynomial: mostly Polys in s, built the many ways sympy allows."""
    degree = rng.randint(0, 4)
    expr = sum((random_coefficient(rng) * s**k for k in range(degree + 1)), sympy.Integer(0))
    expr += s ** (degree + 1) if rng.random() < 0.7 else 0
    other = rng.choice(SYMBOLS)
    how = rng.randrange(9)
    try:
        if how == 0:
            return expr
        if how == 1:
            return sympy.Poly(expr, s)
        if how == 2:
            return sympy.Poly(expr, s, domain=rng.choice(("QQ", "RR", "EX", "ZZ[a,b]", "QQ[a,b]",
                                                           "ZZ(a,b)", "QQ(a)", "RR[a]")))
        if how == 3:
            return sympy.Poly(expr, s, other) if rng.random() < 0.5 else sympy.Poly(expr, other, s)
        if how == 4:
            return sympy.Poly(expr, s) * sympy.Poly(s + rng.choice(SYMBOLS) + rng.randint(-2, 2), s)
        if how == 5:
            return sympy.Poly(expr, s, domain=sympy.RealField(prec=rng.choice((30, 53, 100))))
        if how == 6:
            return sympy.Poly(expr, s) + sympy.Poly(rng.choice(SYMBOLS), s)
        if how == 7:
            return sympy.Poly(sympy.expand(expr * rng.choice((1, s, 1 / s, s**2))), s)
        return rng.choice((expr, 1 / (s + 1), sympy.sin(s), "s + 1", b"1", [1, 2, 3], (1.0, 2.0),
                           np.array([1.0, 2.0]), None, True, 1 + 2j, math.nan, math.inf, Fraction(1, 3),
                           np.float64(2.5), np.int64(3), sympy.Matrix([1, 2]), sympy.Eq(s, 1)))
    except (sympy.PolynomialError, sympy.polys.polyerrors.OptionError, sympy.CoercionFailed,
            sympy.GeneratorsNeeded, ValueError, TypeError):
        return expr


def corpus(count: int) -> list[Any]:
    rng = random.Random(20261218)
    return lesson_polynomials() + [random_polynomial(rng) for _ in range(count)]


CORPUS = corpus(300)


@pytest.fixture(scope="module")
def expected() -> list[tuple]:
    """The oracle's outcome for each value of the corpus, in order."""
    return [outcome(lambda: oracle.as_polynomial(value, "den")) for value in CORPUS]


def test_the_corpus_holds_what_it_is_meant_to_cover(expected: list[tuple]) -> None:
    outcomes = expected
    built = [o for o in outcomes if o[0] == "built"]
    refusals = {o[1].__name__ for o in outcomes if o[0] == "refused"}
    assert len(built) > 150 and {"NotPolynomialError", "NonFiniteCoefficientError"} <= refusals
    domains = {str(o[1][2]).split("[")[0].split("(")[0] for o in built}
    assert {"ZZ", "QQ", "RR", "EX"} <= domains
    assert sum(isinstance(v, sympy.Poly) for v in CORPUS) > 200


def test_as_polynomial_gives_what_the_oracle_gives(expected: list[tuple]) -> None:
    for value, old in zip(CORPUS, expected):
        new = outcome(lambda: as_polynomial(value, "den", "OpenLoop(num=..., den=...)",
                                            instead="OpenLoop.from_coeffs(num=[...], den=[...])"))
        assert new == old, value


def test_a_canonical_poly_comes_back_as_the_same_object(expected: list[tuple]) -> None:
    reused = 0
    for value, old in zip(CORPUS, expected):
        if isinstance(value, sympy.Poly) and value.gens == (s,) and old[0] == "built":
            result = as_polynomial(value, "den", "routh_array(poly)")
            reused += result is value
            if result is value:
                assert described(sympy.Poly(value.as_expr(), s)) == described(value)
    assert reused > 50


def test_open_loops_are_the_oracles() -> None:
    rng = random.Random(7)
    pairs = [(CORPUS[i], CORPUS[j]) for i, j in ((rng.randrange(len(CORPUS)), rng.randrange(len(CORPUS)))
                                                 for _ in range(200))]
    values = lesson_polynomials()
    pairs += list(zip(values[1::2], values[::2])) + list(zip(values[::2], values[1::2]))
    for num, den in pairs:
        assert outcome(lambda: OpenLoop(num=num, den=den)) == outcome(
            lambda: oracle.open_loop(num, den)), (num, den)


def random_coefficient_list(rng: random.Random) -> list[Any]:
    pick = (lambda: rng.randint(-9, 9), lambda: rng.uniform(-10, 10), lambda: 0.0, lambda: -0.0,
            lambda: 0, lambda: Fraction(rng.randint(-9, 9), rng.randint(1, 4)),
            lambda: np.float64(rng.uniform(-5, 5)), lambda: np.int32(rng.randint(-5, 5)),
            lambda: sympy.Rational(rng.randint(-9, 9), 7), lambda: sympy.Float(rng.random(), 40),
            lambda: rng.choice(SYMBOLS), lambda: rng.choice(ODD_NUMBERS),
            lambda: rng.choice((math.nan, math.inf, "1", None, True, 1j, [1.0])), lambda: 1e-200,
            lambda: 1e200)
    weights = (6, 6, 2, 1, 2, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1)
    return [rng.choices(pick, weights)[0]() for _ in range(rng.randint(0, 6))]


def test_from_coeffs_gives_what_the_oracle_gives() -> None:
    rng = random.Random(11)
    cases = [([1], [1, 2.57, 9.68, 0.202, 0]), ([1.0, 0.0], [1.0, 2.57, 9.68, 0.0, 0.145]),
             ([-5.0, -5.4512], [1.0, 2.551, 9.61425]), ([1], [1, 3, 2, 0]), ([0.0], [1.0, 2.0]),
             ([1.0], [0.0, 0.0]), ([0, 1], [0.0, 1.0, 2.0]), (np.array([1.0, 2.0]), np.array([1.0, 3.0, 2.0])),
             ([1e-200], [1.0, 3.0, 2.0]), ([1], np.array([[1.0, 2.0], [3.0, 4.0]])), ([1], "1 2")]
    loop = OpenLoop(num=s + 2, den=s**3 + 3 * s + sympy.Rational(1, 2))
    cases.append((list(loop.num_array), list(loop.den_array)))
    cases += [(random_coefficient_list(rng), random_coefficient_list(rng)) for _ in range(300)]
    for num, den in cases:
        assert outcome(lambda: OpenLoop.from_coeffs(num=num, den=den)) == outcome(
            lambda: oracle.from_coeffs(num, den)), (num, den)


@pytest.mark.parametrize("poly, parameters", [
    (characteristic_polynomial(longitudinal_matrix()), (D_V, M_q, M_alpha, L_alpha / V_N)),
    (phugoid_polynomial(), (D_V, g * L_V / V_N)),
    (short_period_polynomial(), (M_q, M_alpha, L_alpha / V_N)),
    (characteristic_polynomial(longitudinal_matrix()).as_expr(), (M_q,)),
    (sympy.Poly(s**2 + PLAIN[0] * s + PLAIN[1], s, domain="QQ[a,b]"), PLAIN),
    (sympy.Poly(s**2 + PLAIN[0] * s, s, domain="ZZ[a,b]"), (PLAIN[0],)),
])
def test_splits_are_the_oracles(poly: Any, parameters: tuple[sympy.Expr, ...],
                                monkeypatch: pytest.MonkeyPatch) -> None:
    for k in parameters:
        new = outcome(lambda: split(poly, k))
        with monkeypatch.context() as patched:
            patched.setattr(importlib.import_module("rootlocus.split"), "as_polynomial",
                            lambda value, where, caller: oracle.as_polynomial(value, where))
            old = outcome(lambda: split(poly, k))
        assert new == old and new[0] == "built", k


def test_without_the_shortcuts_every_value_is_built_as_by_the_oracle(
        expected: list[tuple], monkeypatch: pytest.MonkeyPatch) -> None:
    """What a sympy outside the tested versions gets: sympy's own construction, same results."""
    monkeypatch.setattr(openloop, "SYMPY_SHORTCUTS", False)
    for value, old in zip(CORPUS, expected):
        assert outcome(lambda: as_polynomial(value, "den", "OpenLoop(num=..., den=...)",
                                             instead="OpenLoop.from_coeffs(num=[...], den=[...])")
                       ) == old, value
    assert all(outcome(lambda: OpenLoop.from_coeffs(num=num, den=den))
               == outcome(lambda: oracle.from_coeffs(num, den))
               for num, den in [([1], [1, 2.57, 9.68, 0.202, 0]), ([0.0, 1], [1.0, 0.0, 2]),
                                ([sympy.Float(0.5, 40)], [1, Fraction(1, 3)])])


def test_the_shortcuts_are_taken_with_a_tested_sympy() -> None:
    assert openloop.SYMPY_SHORTCUTS == is_tested_sympy(sympy.__version__)
