"""Tests of rootlocus.split: Delta(s) = d(s) + k n(s) for the lecture's parameters."""

from __future__ import annotations

import importlib
import random

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from outcomes import outcome
from rootlocus import OpenLoop, s
from rootlocus.aircraft import (
    characteristic_polynomial,
    longitudinal_matrix,
    phugoid_polynomial,
    short_period_polynomial,
)
from rootlocus.errors import (
    ImproperSystemError,
    InvalidParameterError,
    NonlinearParameterError,
    NotPolynomialError,
    ParameterNotFoundError,
)
from rootlocus.split import split

D_V, D_alpha, L_V, L_alpha, M_V, M_alpha, M_q, g, V_N = sympy.symbols(
    "D_V D_alpha L_V L_alpha M_V M_alpha M_q g V_N")
a = sympy.symbols("a_0:4")
GENERIC_QUARTIC = s**4 + a[3] * s**3 + a[2] * s**2 + a[1] * s + a[0]
DELTA_LON = characteristic_polynomial(longitudinal_matrix())


def assert_recombines(poly: sympy.Poly | sympy.Expr, k: sympy.Expr, d: sympy.Poly, n: sympy.Poly) -> None:
    original = poly.as_expr() if isinstance(poly, sympy.Poly) else poly
    assert sympy.expand(d.as_expr() + k * n.as_expr() - original) == 0
    assert d.gens == (s,) and n.gens == (s,)


def same(p: sympy.Poly | sympy.Expr, q: sympy.Expr) -> bool:
    left = p.as_expr() if isinstance(p, sympy.Poly) else p
    return sympy.expand(left - q) == 0


@pytest.mark.parametrize("i", range(4))
def test_every_coefficient_of_the_generic_quartic(i: int) -> None:
    d, n = split(GENERIC_QUARTIC, a[i])
    assert_recombines(GENERIC_QUARTIC, a[i], d, n)
    assert same(n, s**i)
    assert same(d, GENERIC_QUARTIC.subs(a[i], 0))


@pytest.mark.parametrize("k", [M_q, M_alpha, D_V], ids=str)
def test_symbols_of_delta_lon(k: sympy.Symbol) -> None:
    d, n = split(DELTA_LON, k)
    assert_recombines(DELTA_LON, k, d, n)
    assert k not in d.free_symbols | n.free_symbols
    # Independent oracle: d is Delta at k = 0 and n is dDelta/dk.
    assert same(d, DELTA_LON.as_expr().subs(k, 0))
    assert same(n, sympy.diff(DELTA_LON.as_expr(), k))


def test_m_alpha_moves_the_roots_towards_the_phugoid_approximation() -> None:
    """n(s) for k = M_alpha is minus the phugoid polynomial: its zeros are the phugoid approximation."""
    _, n = split(DELTA_LON, M_alpha)
    assert same(n, -phugoid_polynomial().as_expr())


def test_d_v_zeros_are_the_short_period_approximation_and_the_origin() -> None:
    _, n = split(DELTA_LON, D_V)
    assert same(n, s * short_period_polynomial().as_expr())


def test_m_q_has_a_zero_at_the_origin() -> None:
    _, n = split(DELTA_LON, M_q)
    assert n.eval(0) == 0 and n.degree() == 3 and n.LC() == -1


def test_ratio_l_alpha_over_v_n_on_delta_lon() -> None:
    k = L_alpha / V_N
    d, n = split(DELTA_LON, k)
    assert_recombines(DELTA_LON, k, d, n)
    assert L_alpha not in d.free_symbols | n.free_symbols
    # L_alpha enters Delta_Lon only as L_alpha/V_N, so n = V_N dDelta/dL_alpha.
    assert same(n, sympy.cancel(V_N * sympy.diff(DELTA_LON.as_expr(), L_alpha)))


def test_ratio_one_over_v_n_is_affine() -> None:
    k = 1 / V_N
    d, n = split(DELTA_LON, k)
    assert_recombines(DELTA_LON, k, d, n)
    assert V_N not in d.free_symbols | n.free_symbols


def test_product_g_l_v_over_v_n_with_each_choice_of_symbol() -> None:
    k = g * L_V / V_N
    d, n = split(DELTA_LON, k)
    assert_recombines(DELTA_LON, k, d, n)
    assert L_V not in d.free_symbols | n.free_symbols
    d_g, n_g = split(DELTA_LON, k, solve_for=g)
    assert_recombines(DELTA_LON, k, d_g, n_g)
    assert g not in d_g.free_symbols | n_g.free_symbols
    with pytest.raises(InvalidParameterError, match="solve_for=M_q"):
        split(DELTA_LON, k, solve_for=M_q)


def test_phugoid_splits_of_slides_33_and_34() -> None:
    """k = g L_V/V_N: d = s (s + D_V), n = 1; k = D_V: d = (s + j w)(s - j w), w^2 = g L_V/V_N, n = s."""
    d, n = split(phugoid_polynomial(), g * L_V / V_N)
    assert same(d, s * (s + D_V)) and same(n, 1)
    d, n = split(phugoid_polynomial(), D_V)
    w = sympy.sqrt(g * L_V / V_N)
    assert same(d, (s + sympy.I * w) * (s - sympy.I * w)) and same(n, s)


def test_short_period_m_alpha_split_of_slide_36() -> None:
    """Slide 36 writes Delta = (s + L_alpha/V_N)(s - M_q) - k: so n(s) = -1, not +1.

    An increase of M_alpha (k > 0) therefore follows the negative-gain locus of 1/d(s).
    """
    d, n = split(short_period_polynomial(), M_alpha)
    assert same(d, (s + L_alpha / V_N) * (s - M_q))
    assert same(n, -1)


def test_short_period_m_q_split_and_the_misprint_of_slide_37() -> None:
    """k = M_q: d = s^2 + (L_alpha/V_N) s - M_alpha and n = -(s + L_alpha/V_N).

    Slide 37 factors d as {s - [L_alpha/(2 V_N) + r]}{s - [L_alpha/(2 V_N) - r]} with
    r = sqrt((L_alpha/(2 V_N))^2 + M_alpha); that product has -(L_alpha/V_N) s. The roots of d are
    -L_alpha/(2 V_N) +- r: the printed sign of L_alpha/(2 V_N) is a misprint.
    """
    d, n = split(short_period_polynomial(), M_q)
    assert same(d, s**2 + L_alpha / V_N * s - M_alpha)
    assert same(n, -(s + L_alpha / V_N))
    half = L_alpha / (2 * V_N)
    r = sympy.sqrt(half**2 + M_alpha)
    printed = (s - (half + r)) * (s - (half - r))
    assert not same(d, printed)
    assert same(d, (s - (-half + r)) * (s - (-half - r)))


def test_short_period_l_alpha_split_and_the_misprint_of_slide_38() -> None:
    """k = L_alpha/V_N: d = s^2 - M_q s - M_alpha and n = s - M_q.

    Slide 38 factors d as {s + [M_q/2 - r]}{s + [M_q/2 + r]} with r = sqrt((M_q/2)^2 + M_alpha),
    which expands to s^2 + M_q s - M_alpha; the roots of d are M_q/2 +- r, so the printed sign of
    M_q/2 is a misprint.
    """
    d, n = split(short_period_polynomial(), L_alpha / V_N)
    assert same(d, s**2 - M_q * s - M_alpha)
    assert same(n, s - M_q)
    r = sympy.sqrt((M_q / 2) ** 2 + M_alpha)
    assert not same(d, (s + (M_q / 2 - r)) * (s + (M_q / 2 + r)))
    assert same(d, (s - (M_q / 2 - r)) * (s - (M_q / 2 + r)))


def test_airspeed_does_not_enter_affinely() -> None:
    with pytest.raises(NonlinearParameterError, match=r"V_N does not enter.*appears in a denominator"):
        split(DELTA_LON, V_N)


def test_a_quadratic_parameter_is_reported_with_its_degree() -> None:
    with pytest.raises(NonlinearParameterError, match=r"M_q does not enter.*degree 2"):
        split(s**2 - M_q**2 * s + M_alpha, M_q)
    with pytest.raises(NonlinearParameterError, match=r"\(L_alpha/V_N\) does not enter.*degree 2"):
        split(s**2 + (L_alpha / V_N) ** 2 * s + 1, L_alpha / V_N)


def test_a_parameter_inside_a_function_is_not_affine() -> None:
    gamma_N = sympy.Symbol("gamma_N")
    F = longitudinal_matrix(flight_path_angle=True)
    with pytest.raises(NonlinearParameterError, match="gamma_N does not enter.*not linear"):
        split(characteristic_polynomial(F), gamma_N)


def test_a_parameter_that_scales_the_leading_coefficient() -> None:
    """k multiplying s^n leaves deg n(s) > deg d(s): a valid split but an improper open loop.

    The locus of such a k is studied through 1/k (swap the roles of d and n).
    """
    m, c, stiffness = sympy.symbols("m c k_s")
    d, n = split(m * s**2 + c * s + stiffness, m)
    assert same(d, c * s + stiffness) and same(n, s**2)
    with pytest.raises(ImproperSystemError):
        OpenLoop(num=n, den=d)
    a4 = sympy.Symbol("a_4")
    d, n = split(a4 * s**4 + GENERIC_QUARTIC - s**4, a4)
    assert same(n, s**4) and d.degree() == 3


def test_missing_and_invalid_parameters() -> None:
    with pytest.raises(ParameterNotFoundError, match="M_V does not occur"):
        split(short_period_polynomial(), M_V)
    with pytest.raises(ParameterNotFoundError, match="D_V does not occur"):
        split(short_period_polynomial(), D_V * M_q)
    with pytest.raises(InvalidParameterError, match="single product/ratio"):
        split(DELTA_LON, M_q + M_alpha)
    with pytest.raises(InvalidParameterError, match="strings are never parsed"):
        split(DELTA_LON, "M_q")
    with pytest.raises(InvalidParameterError, match="number"):
        split(DELTA_LON, sympy.Integer(3))
    with pytest.raises(InvalidParameterError, match="contains s"):
        split(DELTA_LON, M_q * s)
    with pytest.raises(InvalidParameterError, match="power 1 or -1"):
        split(DELTA_LON, M_q**2)
    with pytest.raises(InvalidParameterError, match="solve_for"):
        split(DELTA_LON, M_q, solve_for=M_alpha)
    with pytest.raises(NotPolynomialError):
        split(1 / s + M_q, M_q)


small_polys = st.lists(st.integers(-5, 5), min_size=1, max_size=4).map(
    lambda cs: sum((c * s**i for i, c in enumerate(cs)), sympy.Integer(0)))


@settings(max_examples=40, deadline=None)
@given(small_polys, small_polys)
def test_split_recovers_any_affine_construction(d0: sympy.Expr, n0: sympy.Expr) -> None:
    if n0 == 0:
        with pytest.raises(ParameterNotFoundError):
            split(s**5 + d0 + M_q * n0, M_q)
        return
    d, n = split(s**5 + d0 + M_q * n0, M_q)
    assert same(d, s**5 + d0) and same(n, n0)
    k = L_alpha / V_N
    d, n = split(s**5 + d0 + k * n0 + V_N * s, k)
    assert same(d, s**5 + d0 + V_N * s) and same(n, n0)


def _both_ways(expr: sympy.Expr, k: sympy.Symbol) -> tuple[tuple[sympy.Poly, sympy.Poly],
                                                            tuple[sympy.Poly, sympy.Poly]]:
    """(d, n) read off the polynomial in s and k, and (d, n) by cancelling each coefficient."""
    from rootlocus.split import _affine_terms_by_cancel, _affine_terms_by_polynomial

    read = _affine_terms_by_polynomial(expr, k)
    assert read is not None
    cancelled = _affine_terms_by_cancel(expr, k, k)
    as_polys = [tuple(sympy.Poly(sympy.Add(*terms), s) for terms in pair) for pair in (read, cancelled)]
    return as_polys[0], as_polys[1]


LECTURE_POLYNOMIALS = {"Delta_Lon": DELTA_LON, "short period": short_period_polynomial(),
                       "phugoid": phugoid_polynomial()}


@pytest.mark.parametrize("name", LECTURE_POLYNOMIALS)
def test_the_polynomial_reading_gives_the_cancelled_split_on_every_lecture_symbol(name: str) -> None:
    poly = LECTURE_POLYNOMIALS[name]
    for k in sorted(poly.free_symbols - {s, V_N}, key=str):     # V_N: in a denominator, below
        fast, slow = _both_ways(poly.as_expr(), k)
        assert fast == slow
        assert all(p.domain == q.domain for p, q in zip(fast, slow))


def test_the_polynomial_reading_gives_the_cancelled_split_of_a_ratio() -> None:
    """L_alpha = k V_N in Delta_Lon, the substitution split() makes for k = L_alpha/V_N."""
    k = sympy.Dummy("k")
    expr = sympy.expand(DELTA_LON.as_expr().subs(L_alpha, k * V_N))
    fast, slow = _both_ways(expr, k)
    assert fast == slow
    assert split(DELTA_LON, L_alpha / V_N) == fast


@pytest.mark.parametrize("expr", [
    s**2 + sympy.Float(0.5) * M_q * s + 1,      # floats: no canonical form to trust
    s**2 + s / M_q + 1,                          # k in a denominator
    s**2 + sympy.exp(M_q) * s + M_q,             # k inside a function
    s**2 + M_q**2 * s + 1,                       # degree 2 in k
    s**2 + sympy.sqrt(M_q) * s + 1,
], ids=["float", "denominator", "function", "quadratic", "root"])
def test_the_polynomial_reading_declines_what_it_cannot_decide(expr: sympy.Expr) -> None:
    from rootlocus.split import _affine_terms_by_polynomial

    assert _affine_terms_by_polynomial(expr, M_q) is None


def test_the_polynomial_reading_declines_the_airspeed_of_delta_lon() -> None:
    from rootlocus.split import _affine_terms_by_polynomial

    assert _affine_terms_by_polynomial(DELTA_LON.as_expr(), V_N) is None


def test_a_float_coefficient_still_splits_by_cancelling() -> None:
    d, n = split(s**2 + sympy.Float(0.5) * M_q * s + M_alpha, M_q)
    assert same(d, s**2 + M_alpha) and same(n, sympy.Float(0.5) * s)


def test_a_cancelling_denominator_is_still_affine() -> None:
    """(M_q^2 - 1)/(M_q - 1) = M_q + 1: not a polynomial as written, affine once cancelled."""
    d, n = split(s**2 + (M_q**2 - 1) / (M_q - 1) * s + 1, M_q)
    assert same(d, s**2 + s + 1) and same(n, s)


def _random_polynomial(rng: random.Random, symbols: tuple[sympy.Symbol, ...]) -> sympy.Poly:
    """A polynomial in s whose coefficients are polynomials or ratios of polynomials in a few of
    ``symbols``, with integer or rational coefficients: the domains sympy builds for them."""
    terms = []
    for power in range(rng.randint(1, 4) + 1):
        chosen = rng.sample(symbols, rng.randint(0, 3))
        coefficient = sympy.Rational(rng.randint(-6, 6), rng.choice((1, 1, 2, 3)))
        for x in chosen:
            coefficient += rng.randint(-3, 3) * x ** rng.choice((1, 1, 1, 2)) * rng.choice(chosen)
        if chosen and rng.random() < 0.3:
            coefficient /= rng.choice(chosen) + rng.choice((0, 1, 2))
        terms.append(coefficient * s**power)
    return sympy.Poly(sympy.Add(*terms) + s ** 5, s)


def test_reading_the_split_off_the_domain_gives_the_general_split(monkeypatch: pytest.MonkeyPatch) -> None:
    """Symbols and products/ratios of the lecture's polynomials, and 120 random polynomials in
    few symbols: split() reading the coefficients' domain gives exactly what the general path
    (through expressions) gives, Poly for Poly (srepr, domain, coefficients) and refusal for
    refusal."""
    module = importlib.import_module("rootlocus.split")    # the name rootlocus.split is the function
    rng = random.Random(5)
    x, y, z = sympy.symbols("x y z")
    cases: list[tuple[sympy.Poly | sympy.Expr, sympy.Expr]] = []
    for poly in (DELTA_LON, characteristic_polynomial(longitudinal_matrix(pitch_rate_derivatives=True)),
                 short_period_polynomial(), phugoid_polynomial(), sympy.Poly(GENERIC_QUARTIC, s)):
        present = sorted(poly.free_symbols - {s}, key=str)
        cases += [(poly, k) for k in present]
        cases += [(poly, rng.choice(present) * rng.choice(present) ** rng.choice((-1, 1)))
                  for _ in range(8)]
    cases += [(DELTA_LON, L_alpha / V_N), (DELTA_LON, 2 * M_alpha), (DELTA_LON, M_q / 3),
              (phugoid_polynomial(), g * L_V / V_N), (DELTA_LON, M_q * V_N), (DELTA_LON, 1 / V_N)]
    for _ in range(120):
        poly = _random_polynomial(rng, (x, y, z))
        present = sorted(poly.free_symbols - {s}, key=str) or [x]
        k = rng.choice(present)
        if rng.random() < 0.4:
            k = k * rng.choice(present) ** rng.choice((-1, 1)) * rng.choice((1, 1, 2, sympy.Rational(1, 3)))
        cases.append((poly, k))
    reading, read_off = module._split_in_domain, []

    def counted(*args):
        result = reading(*args)
        read_off.append(result is not None)
        return result

    monkeypatch.setattr(module, "_split_in_domain", counted)
    fast = [outcome(lambda: split(poly, k)) for poly, k in cases]
    monkeypatch.setattr(module, "_split_in_domain", lambda *args: None)
    general = [outcome(lambda: split(poly, k)) for poly, k in cases]
    assert fast == general
    built = sum(outcome[0] == "built" for outcome in fast)
    assert sum(read_off) > built / 2 > 40 and len(cases) - built > 20     # both paths, both outcomes
