"""Inputs at the library's edges: factors of modes beyond double precision, numpy scalars
that are not numbers among coefficients, gains below the smallest double, complex
coefficients of a characteristic polynomial, and the wording of messages about lists."""

from __future__ import annotations

import decimal
import math
import re
import warnings
from fractions import Fraction

import numpy as np
import pytest
import sympy

import rootlocus
from rootlocus import OpenLoop, doubles, s
from rootlocus.aircraft import M_q, as_matrix
from rootlocus.approx import numeric
from rootlocus.closedloop import closed_loop_coefficients
from rootlocus.errors import (DefectiveMatrixError, InvalidRootError, LocusRangeError, NotPolynomialError,
                              VariantError)
from rootlocus.evans import evans_rules
from rootlocus.feedback import closed_loop_transfer_function
from rootlocus.variants import ParameterRange, VariantFamily, decimal_text, default_family

# ------------------------------------------------------------- factors of modes


FAR_PAIRS = [
    pytest.param((1e308 + 1e308j, 1e308 - 1e308j), 1, id="a1-and-a0-overflow"),
    pytest.param((-1e200 + 1e200j, -1e200 - 1e200j), 0, id="a0-overflows"),
    pytest.param((2e154j, -2e154j), 0, id="undamped-a0-overflows"),
]


@pytest.mark.parametrize("pair, power", FAR_PAIRS)
def test_the_quadratic_factor_of_a_far_pair_is_a_range_error(pair, power):
    (mode,) = rootlocus.modes(list(pair))
    assert math.isfinite(mode.natural_frequency) and -1 < mode.damping_ratio < 1
    pattern = (rf"^the coefficient of s\*\*{power} of the quadratic factor of the roots "
               r".* and .*, about -?\d\.\d{3}e\+\d+, lies beyond the range of double precision")
    with pytest.raises(LocusRangeError, match=pattern):
        mode.quadratic
    with pytest.raises(LocusRangeError, match=pattern):
        rootlocus.real_factors(list(pair))


# ------------------------------------------------------------- numpy scalars that are not numbers


TIMES = [np.timedelta64(1), np.timedelta64(2, "s"), np.datetime64(1, "D"),
         np.array(np.timedelta64(1))]
BOOLEANS = [np.bool_(True), np.array(False)]

a, b = sympy.symbols("a b")

COEFFICIENT_READERS = {
    "from_coeffs": lambda value: OpenLoop.from_coeffs(num=[value], den=[1, 2]),
    "from_coeffs den": lambda value: OpenLoop.from_coeffs(num=[1], den=[1, value]),
    "OpenLoop": lambda value: OpenLoop(num=value, den=s + 2),
    "closed_loop_polynomial": lambda value: OpenLoop(num=1, den=s + 2).closed_loop_polynomial(value),
    "subs": lambda value: OpenLoop(num=1, den=s + a).subs({a: value}),
    "root_contour fixed": lambda value: rootlocus.root_contour(s**2 + a * s + b + M_q, a, b, [1, 2],
                                                               fixed={M_q: value}),
    "closed_loop_transfer_function": lambda value: closed_loop_transfer_function(
        value, OpenLoop(num=1, den=s + 1)),
}


@pytest.mark.parametrize("reader, value", [
    pytest.param(reader, value, id=f"{name}-{value!r}")
    for name, reader in COEFFICIENT_READERS.items() for value in TIMES + BOOLEANS
    if not (name == "OpenLoop" and isinstance(value, np.ndarray))])   # an array is a sequence there
def test_a_coefficient_is_not_a_time_or_a_boolean(reader, value):
    expected = "a time, not a number" if any(value is time for time in TIMES) else "a boolean"
    with pytest.raises(NotPolynomialError, match=rf", {expected}; pass a number or a sympy"):
        reader(value)


@pytest.mark.parametrize("value", TIMES, ids=repr)
def test_other_readers_of_one_number_refuse_numpy_times(value):
    with pytest.raises(InvalidRootError, match=r"is a time, not a number; numeric\(\) takes"):
        numeric(value)
    with pytest.raises(NotPolynomialError, match=r"^F\[0, 0\] is .*, not a number"):
        as_matrix([[value]], "F")
    with pytest.raises(VariantError, match=r"a time, not a number"):
        ParameterRange(M_q, "-1.6", "-1.0", "0.1").value(value)
    with pytest.raises(VariantError, match=r"^max_tries is .*, a time, not a number"):
        VariantFamily(ranges=default_family().ranges, max_tries=value)
    with pytest.raises(VariantError, match=r"is not a finite rational number"):
        decimal_text(value)


# ------------------------------------------------------------- gains below the smallest double

TINY_GAIN_POINTS = [
    pytest.param(OpenLoop(num=1, den=s**2 * (s + 1.0)), -1e-200, id="float-loop-real-point"),
    pytest.param(OpenLoop(num=1, den=s**2 * (s + 1.0)), 1e-200j, id="float-loop-imaginary-point"),
    pytest.param(OpenLoop(num=1, den=s**2 * (s + 1)), -1e-200, id="exact-loop-float-point"),
    pytest.param(OpenLoop(num=1e300, den=s * (s + 1.0)), 1e-30 + 1e-30j, id="large-numerator"),
]


@pytest.mark.parametrize("loop, point", TINY_GAIN_POINTS)
def test_a_nonzero_gain_below_the_doubles_is_a_range_error(loop, point):
    with pytest.raises(LocusRangeError, match=r"^the size of the gain at s0 = .*, about 1\.000e-\d{3}, "
                                              r"lies beyond the range of double precision"):
        evans_rules(loop).gain_at(point)


@pytest.mark.parametrize("point", [sympy.Rational(-1, 10**400), Fraction(1, 10**400),
                                   sympy.I / 10**400, sympy.exp(-1000)],
                         ids=["Rational", "Fraction", "imaginary", "exp"])
@pytest.mark.parametrize("ask", [lambda rules, p: rules.gain_at(p),
                                 lambda rules, p: rules.phase_error(p, 1)],
                         ids=["gain_at", "phase_error"])
def test_an_exact_point_below_the_doubles_is_a_range_error(point, ask):
    rules = evans_rules(OpenLoop(num=1, den=s * (s + 1.0)))
    with pytest.raises(LocusRangeError, match=r"^s0, about .*[eE]-\d+.*, lies beyond the range"):
        ask(rules, point)


@pytest.mark.parametrize("numerator", [1e-320, 1e-300])
def test_a_root_sensitivity_below_the_doubles_is_a_range_error(numerator):
    loop = OpenLoop(num=numerator, den=s**2 + 1e30 * s + 1.0)
    with pytest.raises(LocusRangeError, match=r"^the root sensitivity dlambda/dk at the root "
                                              r".*, of size about 1\.000e-3\d\d, lies beyond"):
        rootlocus.root_sensitivity(loop, 1.0)


# ------------------------------------------------------------- complex coefficients of d + k n

X, Y = sympy.Symbol("X"), sympy.Symbol("Y", imaginary=True)
P, Q = sympy.symbols("P Q")

COMPLEX_SPLITS = [
    pytest.param(s**2 + X * sympy.I, X, "n", 0, id="I-times-k"),
    pytest.param(s**2 + sympy.sqrt(-2) * X * s + 1, X, "n", 1, id="sqrt(-2)-times-k"),
    pytest.param(s**2 + (1 + sympy.I) * X + sympy.I * X, X, "n", 0, id="complex-sum"),
    pytest.param(s**2 + X + Y, X, "d", 0, id="imaginary-symbol-in-d"),
    pytest.param(s**2 + X * Y, X, "n", 0, id="imaginary-symbol-in-n"),
    pytest.param(s**2 + P * Q * sympy.I * s + 1, P * Q, "n", 1, id="product-parameter"),
]


@pytest.mark.parametrize("poly, k, part, power", COMPLEX_SPLITS)
def test_split_refuses_coefficients_that_are_not_real(poly, k, part, power):
    pattern = (rf"^the coefficient of s\*\*{power} in {part}\(s\) of poly = d\(s\) \+ .* n\(s\) "
               r"is .*, which is not real; coefficients of a root locus must be real")
    with pytest.raises(NotPolynomialError, match=pattern):
        rootlocus.split(poly, k)


# ------------------------------------------------------------- messages built from argument names


@pytest.mark.parametrize("call, argument", [(rootlocus.modes, "poly_or_roots"),
                                            (rootlocus.real_factors, "poly")],
                         ids=["modes", "real_factors"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf], ids=str)
def test_a_message_about_an_array_of_roots_names_its_argument(call, argument, bad):
    with pytest.raises(InvalidRootError, match=rf"^{argument} holds -?(nan|inf), which is not "
                                               "finite; pass finite numbers$"):
        call(np.array([1.0, bad]))


@pytest.mark.parametrize(("value", "text"), [
    (Fraction(999, 10**403), "9.990e-401"),       # just under a power of ten: not "1e-401"
    (-7 * 10**400, "-7.000e+400"),
    (Fraction(-3, 4) * 2**1065, "-2.965e+320"),
    (sympy.Rational(10**500, 3), "3.333e+499"),
])
def test_a_number_beyond_the_doubles_is_written_to_four_digits_from_its_exact_value(value, text) -> None:
    """Every message writes such a number by doubles.exact_text, to four significant digits of
    its exact value (the texts above are checked against Python's decimal arithmetic at 50
    digits, which shares nothing with sympy's evaluation)."""
    exact = Fraction(value.p, value.q) if isinstance(value, sympy.Rational) else Fraction(value)
    with decimal.localcontext() as context:
        context.prec = 50
        assert f"{decimal.Decimal(exact.numerator) / decimal.Decimal(exact.denominator):.3e}" == text
    assert doubles.exact_text(value) == text
    with pytest.raises(LocusRangeError, match=rf"^x, about {re.escape(text)}, lies beyond"):
        doubles.double(value, "x")


# ------------------------------------------------- state matrices near the top of the doubles

NEAR_TOP = np.array([[1e308, 1e308], [1e308, 1e308]])


@pytest.mark.parametrize("times", [[0.0, 1.0], [0.0, 1e-300], [0.0, 0.5, 1.0]])
def test_a_transition_matrix_whose_norm_passes_the_doubles_is_a_range_error(times) -> None:
    """The 1-norm of F (2e308) overflowed with numpy's warning on the way to the range error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(LocusRangeError, match=r"^Phi\(t\) = e\^\(F t\) leaves the range"):
            rootlocus.transition_matrix_numeric(NEAR_TOP, times)


def test_a_defective_matrix_near_the_top_of_the_doubles_is_named_without_overflow() -> None:
    """The message rounded the eigenvalues with numpy (which multiplies by 1e6: overflow)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DefectiveMatrixError, match=r"eigenvalues -1e\+308, -1e\+308 without"):
            rootlocus.initial_condition_response(np.array([[-1e308, 1e308], [0.0, -1e308]]),
                                                 [1.0, 1.0], np.linspace(0.0, 1.0, 20))


@pytest.mark.parametrize("gain", [1.0, 0.5, 1e-300, -0.75])
def test_closed_loop_coefficients_that_pass_the_doubles_at_small_gains_are_scaled(gain) -> None:
    """d + k n = s**2 + 1e308 s + (1 + k) 1e308 passes 1.8e308 for k > 0.8, where dividing by
    |k| <= 1 does not help; the coefficients are divided by 2 max(1, |k|) instead (the same
    roots), and closed_loop_responses then names the root beyond the doubles."""
    loop = OpenLoop.from_coeffs(num=[1e308], den=[1.0, 1e308, 1e308])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        closed, scale = closed_loop_coefficients(loop, gain)
        assert np.all(np.isfinite(closed))
        exact = [Fraction(1), Fraction(10**308), Fraction(10**308) * (1 + Fraction(gain))]
        for got, want in zip((Fraction(c) * Fraction(scale) for c in closed), exact):
            assert abs(got - want) <= Fraction(1, 10**15) * abs(want)
        if exact[2] > Fraction(float(np.finfo(float).max)):
            with pytest.raises(LocusRangeError, match=r"^a root of d\(s\) \+ k n\(s\)"):
                rootlocus.closed_loop_responses(loop, [gain], np.linspace(0.0, 1.0, 20))
