"""Tests of rootlocus.aircraft: the longitudinal model against the lecture's formulas."""

from __future__ import annotations

import math
from fractions import Fraction
from decimal import ROUND_HALF_UP, Decimal

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from rootlocus import s
from rootlocus.aircraft import (
    STABILITY_DERIVATIVES,
    characteristic_polynomial,
    example_quartic,
    longitudinal_matrix,
    phugoid_airspeed_approximation,
    phugoid_approximate_parameters,
    phugoid_matrix,
    phugoid_polynomial,
    phugoid_table,
    second_order_parameters,
    short_period_matrix,
    short_period_polynomial,
)
from rootlocus.errors import (
    FlightConditionError,
    MatrixShapeError,
    NotPolynomialError,
    PolynomialDegreeError,
)

# Symbols made by name, as a student would type them: they must be the library's symbols.
D_V, D_alpha, L_V, L_alpha, M_V, M_alpha, M_q, g, V_N = sympy.symbols(
    "D_V D_alpha L_V L_alpha M_V M_alpha M_q g V_N")
L_q, D_q, gamma_N = sympy.symbols("L_q D_q gamma_N")


def lecture_delta_lon(s2_sign: int) -> list[sympy.Expr]:
    """Coefficients (s^4 ... s^0) of the lecture's Delta_Lon, with the given sign on M_alpha in s^2."""
    return [
        sympy.Integer(1),
        D_V + L_alpha / V_N - M_q,
        (g - D_alpha) * L_V / V_N + D_V * (L_alpha / V_N - M_q) - M_q * L_alpha / V_N
        + s2_sign * M_alpha,
        M_q * ((D_alpha - g) * L_V / V_N - D_V * L_alpha / V_N) + D_alpha * M_V - D_V * M_alpha,
        g * (M_V * L_alpha / V_N - M_alpha * L_V / V_N),
    ]


def test_symbols_are_plain_and_ordered() -> None:
    assert tuple(str(x) for x in STABILITY_DERIVATIVES) == (
        "D_V", "D_alpha", "L_V", "L_alpha", "M_V", "M_alpha", "M_q", "g", "V_N")
    assert STABILITY_DERIVATIVES == (D_V, D_alpha, L_V, L_alpha, M_V, M_alpha, M_q, g, V_N)
    assert longitudinal_matrix().free_symbols == set(STABILITY_DERIVATIVES)
    options = longitudinal_matrix(pitch_rate_derivatives=True, flight_path_angle=True)
    assert options.free_symbols == set(STABILITY_DERIVATIVES) | {L_q, D_q, gamma_N}


def test_characteristic_polynomial_is_the_lectures_second_printing() -> None:
    """det(sI - F) equals slide 10's Delta_Lon coefficient by coefficient (-M_alpha in s^2)."""
    poly = characteristic_polynomial(longitudinal_matrix())
    assert poly.gens == (s,)
    assert poly.degree() == 4
    for ours, lecture in zip(poly.all_coeffs(), lecture_delta_lon(-1), strict=True):
        assert sympy.cancel(ours - lecture) == 0


def test_first_printing_is_a_misprint() -> None:
    """Slide 9 prints +M_alpha in the s^2 coefficient of Delta_Lon; det(sI - F) has -M_alpha.

    The two printings differ only there, by 2 M_alpha, so slide 9's is the misprint (a statically
    stable airplane, M_alpha < 0, must add -M_alpha > 0 to the short-period stiffness).
    """
    ours = characteristic_polynomial(longitudinal_matrix()).all_coeffs()
    differences = [sympy.cancel(a - b) for a, b in zip(lecture_delta_lon(+1), ours, strict=True)]
    assert differences == [0, 0, 2 * M_alpha, 0, 0]


def test_characteristic_polynomial_matches_numpy_on_the_numeric_model() -> None:
    values = {D_V: 0.0185, D_alpha: 4.55, L_V: 0.1, L_alpha: 180.0, M_V: 0.0012,
              M_alpha: -9.4, M_q: -1.1, g: 9.80665, V_N: 200.0}
    numeric = np.array(longitudinal_matrix().subs(values).tolist(), dtype=float)
    ours = [float(c.subs(values)) for c in characteristic_polynomial(longitudinal_matrix()).all_coeffs()]
    np.testing.assert_allclose(ours, np.poly(numeric), rtol=1e-10, atol=1e-14)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(-9, 9), min_size=9, max_size=9))
def test_characteristic_polynomial_of_integer_matrices(entries: list[int]) -> None:
    matrix = np.array(entries, dtype=float).reshape(3, 3)
    poly = characteristic_polynomial(sympy.Matrix(3, 3, entries))
    assert poly.LC() == 1
    np.testing.assert_allclose([float(c) for c in poly.all_coeffs()], np.poly(matrix), atol=1e-8)


def test_characteristic_polynomial_rejects_bad_matrices() -> None:
    with pytest.raises(MatrixShapeError, match="2x3"):
        characteristic_polynomial([[1, 2, 3], [4, 5, 6]])
    with pytest.raises(MatrixShapeError, match="square"):
        characteristic_polynomial(sympy.zeros(0, 0))
    with pytest.raises(NotPolynomialError, match="contains the Laplace variable"):
        characteristic_polynomial([[s, 0], [0, 1]])


def test_options_reduce_to_level_flight_and_keep_the_alpha_kinematics() -> None:
    full = longitudinal_matrix(pitch_rate_derivatives=True, flight_path_angle=True)
    assert full.subs({L_q: 0, D_q: 0, gamma_N: 0}) == longitudinal_matrix()
    for F in (longitudinal_matrix(), longitudinal_matrix(pitch_rate_derivatives=True),
              longitudinal_matrix(flight_path_angle=True), full):
        # d(alpha)/dt = q - d(gamma)/dt
        assert (F[3, :] - (sympy.Matrix([[0, 0, 1, 0]]) - F[1, :])).applyfunc(sympy.simplify) \
            == sympy.zeros(1, 4)
    assert full[0, 1] == -g * sympy.cos(gamma_N) and full[0, 2] == -D_q


def test_example_quartic_is_exact() -> None:
    quartic = example_quartic()
    assert quartic.all_coeffs() == [sympy.Rational(x) for x in ("1", "2.57", "9.68", "0.202", "0.145")]
    assert all(isinstance(c, sympy.Rational) for c in quartic.all_coeffs())


def test_second_order_blocks_are_the_lectures_matrices() -> None:
    """Slides 30 and 35 print the phugoid and short-period matrices; they are blocks of F."""
    assert phugoid_matrix() == sympy.Matrix([[-D_V, -g], [L_V / V_N, 0]])
    assert short_period_matrix() == sympy.Matrix([[M_q, M_alpha], [1, -L_alpha / V_N]])


def test_phugoid_polynomial_and_parameters_match_slide_30() -> None:
    poly = phugoid_polynomial()
    assert sympy.expand(poly.as_expr() - (s**2 + D_V * s + g * L_V / V_N)) == 0
    omega_n, zeta = second_order_parameters(poly)
    assert sympy.simplify(omega_n - sympy.sqrt(g * L_V / V_N)) == 0
    assert sympy.simplify(zeta - D_V / (2 * sympy.sqrt(g * L_V / V_N))) == 0


def test_short_period_polynomial_and_parameters_match_slide_35() -> None:
    poly = short_period_polynomial()
    lecture = s**2 + (L_alpha / V_N - M_q) * s - (M_alpha + M_q * L_alpha / V_N)
    assert sympy.expand(poly.as_expr() - lecture) == 0
    omega_n, zeta = second_order_parameters(poly)
    stiffness = -(M_alpha + M_q * L_alpha / V_N)
    assert sympy.simplify(omega_n - sympy.sqrt(stiffness)) == 0
    assert sympy.simplify(zeta - (L_alpha / V_N - M_q) / (2 * sympy.sqrt(stiffness))) == 0


@settings(max_examples=30, deadline=None)
@given(st.fractions(min_value=0.01, max_value=50), st.fractions(min_value=-0.99, max_value=0.99))
def test_second_order_parameters_invert_the_standard_form(omega: Fraction, zeta: Fraction) -> None:
    w, z = sympy.Rational(omega.numerator, omega.denominator), sympy.Rational(zeta.numerator, zeta.denominator)
    assert second_order_parameters(s**2 + 2 * z * w * s + w**2) == (w, z)


def test_second_order_parameters_needs_a_monic_quadratic() -> None:
    with pytest.raises(PolynomialDegreeError, match="degree 3"):
        second_order_parameters(s**3 + 1)
    with pytest.raises(PolynomialDegreeError, match="monic"):
        second_order_parameters(2 * s**2 + s + 1)


#: The lecture's table of phugoid estimates (slide 32), as printed.
LECTURE_TABLE = (
    # V_N m/s, omega_n rad/s, period s, L/D, zeta
    ("50", "0.28", "23", "5", "0.14"),
    ("100", "0.14", "45", "10", "0.07"),
    ("200", "0.07", "90", "20", "0.035"),
    ("400", "0.035", "180", "40", "0.018"),
)


def _round_like(value: float, printed: str) -> Decimal:
    """``value`` rounded half-up to as many decimals as ``printed`` shows."""
    return Decimal(repr(value)).quantize(Decimal(printed), rounding=ROUND_HALF_UP)


def _two_figures(value: Decimal) -> Decimal:
    return value.quantize(Decimal(1).scaleb(value.adjusted() - 1), rounding=ROUND_HALF_UP)


def test_phugoid_table_reproduces_the_lecture() -> None:
    """Frequencies and damping ratios agree with slide 32 to the printed rounding.

    The printed periods are the 0.45 V_N rule rounded to two figures: the exact
    sqrt(2) pi V_N / g is 22.65, 45.3, 90.6 and 181 s, so 90.6 s prints as 90 rather than 91.
    """
    rows = phugoid_table()
    assert [(row.airspeed, row.lift_to_drag) for row in rows] == [(50, 5), (100, 10), (200, 20), (400, 40)]
    for row, (speed, omega, period, ratio, zeta) in zip(rows, LECTURE_TABLE, strict=True):
        assert (row.airspeed, row.lift_to_drag) == (float(speed), float(ratio))
        assert _round_like(row.natural_frequency, omega) == Decimal(omega)
        assert _round_like(row.damping_ratio, zeta) == Decimal(zeta)
        assert _two_figures(Decimal("0.45") * Decimal(speed)) == Decimal(period)
        assert row.period == pytest.approx(float(period), rel=0.02)


def test_airspeed_rules_of_thumb() -> None:
    """omega_n ~ 13.87 / V_N rad/s and period ~ 0.45 V_N s (slide 31), with g = 9.80665 m/s^2."""
    for row in phugoid_table():
        assert round(row.natural_frequency * row.airspeed, 2) == 13.87
        assert round(row.period / row.airspeed, 2) == 0.45
        assert row.period == pytest.approx(2 * math.pi / row.natural_frequency)


def test_phugoid_estimates_follow_from_the_phugoid_polynomial() -> None:
    E = sympy.Symbol("E")
    omega_n, zeta = phugoid_approximate_parameters(E)
    assert sympy.simplify(omega_n - sympy.sqrt(2) * g / V_N) == 0
    assert sympy.simplify(zeta - 1 / (sympy.sqrt(2) * E)) == 0
    row = phugoid_airspeed_approximation(250.0, 17.0, g=9.81)
    values = {g: 9.81, V_N: 250.0, E: 17.0}
    assert row.natural_frequency == pytest.approx(float(omega_n.subs(values)), rel=1e-14)
    assert row.damping_ratio == pytest.approx(float(zeta.subs(values)), rel=1e-14)


def _simplified_positive(expr: sympy.Expr) -> sympy.Expr:
    # sympy's simplify with every symbol taken as positive: the form the estimates must have
    positive = {x: sympy.Dummy(x.name, positive=True) for x in expr.free_symbols}
    return sympy.simplify(expr.subs(positive)).subs({d: x for x, d in positive.items()})


@pytest.mark.parametrize("lift_to_drag", [
    sympy.Symbol("E"), sympy.Symbol("E", positive=True), sympy.Symbol("LD"), 10, sympy.Rational(21, 2),
    sympy.Float(10.0), 2 * sympy.Symbol("x"), sympy.Symbol("x") ** 2, sympy.sqrt(sympy.Symbol("x") ** 2),
    sympy.Symbol("a") / sympy.Symbol("b")], ids=str)
def test_phugoid_estimates_are_in_simplest_form_without_simplify(lift_to_drag) -> None:
    """The same expressions, node for node, as simplify gives the substituted second-order parameters."""
    substitution = {D_V: 2 * g / (V_N * lift_to_drag), L_V: 2 * g / V_N}
    omega_n, zeta = second_order_parameters(phugoid_polynomial())
    ours = phugoid_approximate_parameters(lift_to_drag)
    simplified = (_simplified_positive(omega_n.subs(substitution)), _simplified_positive(zeta.subs(substitution)))
    assert [sympy.srepr(e) for e in ours] == [sympy.srepr(e) for e in simplified]
    assert ours[0] == sympy.sqrt(2) * g / V_N


def test_phugoid_estimates_keep_a_lift_to_drag_expression_as_given() -> None:
    x = sympy.Symbol("x")
    ratio = (x**2 - 1) / (x - 1)
    _, zeta = phugoid_approximate_parameters(ratio)
    assert zeta == sympy.sqrt(2) / (2 * ratio)
    assert sympy.simplify(zeta - sympy.sqrt(2) / (2 * (x + 1))) == 0


def test_phugoid_table_rejects_bad_flight_conditions() -> None:
    with pytest.raises(FlightConditionError, match="3 airspeeds but 2"):
        phugoid_table(airspeeds=(50, 100, 200), lift_to_drag=(5, 10))
    with pytest.raises(FlightConditionError, match="airspeed"):
        phugoid_airspeed_approximation(-50, 5)
    with pytest.raises(FlightConditionError, match="lift_to_drag"):
        phugoid_airspeed_approximation(50, float("inf"))
    with pytest.raises(FlightConditionError, match="g is"):
        phugoid_airspeed_approximation(50, 5, g="9.8")


def test_example_flight_condition_solves_the_lecture_quartic_to_four_figures():
    """D_V, L_V, M_q, M_alpha are the coefficient-matching solution, rounded to 4 significant figures.

    With the hand-set V_N, g, L_alpha, D_alpha and M_V, solving "coefficients of det(sI - F) =
    coefficients of the lecture's quartic" for the other four must land on the stored values.
    """
    from rootlocus.aircraft import example_flight_condition

    condition = example_flight_condition()
    chosen = {x: condition[x] for x in (V_N, g, L_alpha, D_alpha, M_V)}
    unknowns = (D_V, L_V, M_q, M_alpha)
    quartic = characteristic_polynomial(longitudinal_matrix().subs(chosen))
    equations = [c - target for c, target in
                 zip(quartic.all_coeffs()[1:], example_quartic().all_coeffs()[1:])]
    solution = sympy.nsolve(equations, unknowns, [float(condition[x]) for x in unknowns])
    for symbol, value in zip(unknowns, solution):
        assert float(condition[symbol]) == pytest.approx(float(value), rel=5e-4), symbol
    fitted = characteristic_polynomial(longitudinal_matrix().subs(condition))
    printed = [1, 2.57, 9.68, 0.202, 0.145]
    assert [float(f"{float(c):.3g}") for c in fitted.all_coeffs()] == printed
