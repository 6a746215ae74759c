"""Inputs of the model functions (state matrices, times, flight conditions, requirements,
variants): every bad input gets a narrow error of :mod:`rootlocus.errors` naming it, and every
valid one the answer it always had."""

from __future__ import annotations

import math
import warnings
from decimal import Decimal
from fractions import Fraction
from typing import Any, Callable

import numpy as np
import pytest
import scipy.linalg
import sympy

import rootlocus as rl
from rootlocus import s
from rootlocus.aircraft import M_q
from rootlocus.errors import MatrixShapeError, NonFiniteCoefficientError, NotPolynomialError
from rootlocus.feedback import siso_transfer_function

t = sympy.Symbol("t")

# --- state matrices and their vectors ---

#: Every function that reads a state matrix F, called with a bad F.
_MATRIX_TAKERS: list[Callable[[Any], Any]] = [
    rl.characteristic_polynomial,
    lambda F: rl.state_transition_matrix(F, t),
    lambda F: rl.transition_matrix_numeric(F, [0.0, 1.0]),
    lambda F: rl.initial_condition_response(F, [1.0, 0.0], [0.0, 1.0]),
    lambda F: siso_transfer_function(F, [0, 1], [1, 0]),
]

#: Every vector read beside F, called with a bad vector.
_VECTOR_TAKERS: list[Callable[[Any], Any]] = [
    lambda b: siso_transfer_function([[0, 1], [-2, -3]], b, [1, 0]),
    lambda c: siso_transfer_function([[0, 1], [-2, -3]], [0, 1], c),
]


@pytest.mark.parametrize(("entry", "error", "words"), [
    ("4", NotPolynomialError, r"F\[1, 1\] is the string '4'; entries are never parsed"),
    ("x", NotPolynomialError, "the string 'x'"),
    (b"4", NotPolynomialError, "the string b'4'"),
    (np.str_("4"), NotPolynomialError, "the string"),
    (None, NotPolynomialError, r"F\[1, 1\] is None, not a number"),
    (True, NotPolynomialError, "is True, not a number"),
    (np.bool_(False), NotPolynomialError, "not a number"),
    (object(), NotPolynomialError, "not a number"),
    (sympy.true, NotPolynomialError, "not a number"),
    (float("nan"), NonFiniteCoefficientError, r"F\[1, 1\] is nan"),
    (float("-inf"), NonFiniteCoefficientError, "is -oo"),
    (np.float64("inf"), NonFiniteCoefficientError, "is oo"),
    (Decimal("nan"), NonFiniteCoefficientError, "is nan"),
    (sympy.zoo, NonFiniteCoefficientError, "is zoo"),
    (sympy.nan, NonFiniteCoefficientError, "is nan"),
    (M_q * sympy.oo, NonFiniteCoefficientError, "oo"),
    (2j, NotPolynomialError, "not real"),
    (sympy.I, NotPolynomialError, "not real"),
])
@pytest.mark.parametrize("call", _MATRIX_TAKERS)
def test_a_bad_entry_of_F_is_named(call: Callable[[Any], Any], entry: Any, error: type,
                                   words: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(error, match=words):
            call([[0, 1], [-2, entry]])


@pytest.mark.parametrize(("F", "words"), [
    (np.zeros((2, 2, 2)), r"shape \(2, 2, 2\)"),
    (np.array(5.0), r"shape \(\)"),
    ([[[1]]], "more than two dimensions"),
    ([[[1, 2], [3, 4]], [[1, 2], [3, 4]]], "more than two dimensions"),
    ([[1, 2], [3]], "rows of different lengths"),
    ([[1, 2], 3], "mixes rows and single entries"),
    (5, "F is 5, not a matrix"),
])
@pytest.mark.parametrize("call", _MATRIX_TAKERS)
def test_F_that_is_not_a_square_matrix_is_a_shape_error(call: Callable[[Any], Any], F: Any,
                                                         words: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(MatrixShapeError, match=words):
            call(F)


@pytest.mark.parametrize(("vector", "error", "words"), [
    ([0, "1"], NotPolynomialError, r"\[1\] is the string '1'"),
    ([[0], ["1"]], NotPolynomialError, r"\[1, 0\] is the string '1'"),
    ([0, None], NotPolynomialError, r"\[1\] is None"),
    ([0, True], NotPolynomialError, "True, not a number"),
    ([0, float("nan")], NonFiniteCoefficientError, r"\[1\] is nan"),
    (np.array([0.0, np.inf]), NonFiniteCoefficientError, "oo"),
    (np.zeros((2, 1, 1)), MatrixShapeError, "shape"),
    ([[[0], [1]]], MatrixShapeError, "more than two dimensions"),
    (1, MatrixShapeError, "not a matrix"),
    ("01", MatrixShapeError, "not a matrix"),
    ([[0, 1], [1, 0]], MatrixShapeError, "shape 2x2"),
])
@pytest.mark.parametrize("call", _VECTOR_TAKERS)
def test_a_bad_input_or_output_vector_is_named(call: Callable[[Any], Any], vector: Any,
                                               error: type, words: str) -> None:
    with pytest.raises(error, match=words):
        call(vector)


@pytest.mark.parametrize("F", [
    [[0, 1], [-2, -3]],
    ((0, 1), (-2, -3)),
    np.array([[0, 1], [-2, -3]]),
    np.array([[0.0, 1.0], [-2.0, -3.5]]),
    np.array([[0, 1], [-2, -3]], dtype=object),
    [np.array([0, 1]), np.array([-2, -3])],
    sympy.Matrix([[0, 1], [-2, -3]]),
    sympy.ImmutableMatrix([[0, 1], [-2, -3]]),
    [sympy.Matrix([[0, 1]]), sympy.Matrix([[-2, -3]])],
    [[Fraction(1, 3), Decimal("1.5")], [np.float32(0.5), np.int8(-3)]],
    [[0, 1], [-2, 3 + 0j]],
    [[M_q, 1], [sympy.Rational(-2, 3), sympy.sqrt(2)]],
    [[10**400, 0], [0, 1]],
])
def test_valid_matrices_give_the_characteristic_polynomial_they_gave(F: Any) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        expected = sympy.Poly(sympy.Matrix(F).charpoly(s).as_expr(), s)
    assert rl.characteristic_polynomial(F) == expected


def test_valid_vectors_give_the_transfer_function_they_gave() -> None:
    F = [[0, 1], [-2, -3]]
    for b in ([0, 1], [[0], [1]], [[0, 1]], np.array([0, 1]), np.array([[0], [1]]),
              sympy.Matrix([0, 1]), (0, Fraction(1))):
        loop = siso_transfer_function(F, b, [1, 0])
        assert (loop.num.as_expr(), loop.den.as_expr()) == (1, s**2 + 3 * s + 2)


def test_an_entry_beyond_double_precision_is_named_by_the_numeric_responses() -> None:
    from rootlocus.errors import LocusRangeError
    with pytest.raises(LocusRangeError, match=r"F\[0, 0\], about 1\.000e\+400"):
        rl.transition_matrix_numeric([[10**400, 0], [0, 1]], [0.0, 1.0])


# --- times ---


@pytest.mark.parametrize(("time", "words"), [
    ("abc", "the string|strings are never parsed"),
    (b"1", "strings are never parsed"),
    (float("nan"), "not finite"),
    (float("inf"), "not finite"),
    (sympy.zoo, "pass a real time"),
    (sympy.oo, "pass a real time"),
    (sympy.nan, "pass a real time"),
    (s, "not s, the Laplace variable"),
    (s * t, "not s"),
    (sympy.I, "pass a real time"),
    (2j, "not real"),
    ([1], "pass a real number"),
    (np.array([1.0, 2.0]), "array of shape"),
    (object(), "pass a real number"),
    (sympy.Matrix([1]), "pass a real number"),
    (True, "pass a real number"),
    (None, "pass a real number"),
])
def test_state_transition_matrix_refuses_a_time_that_is_not_a_real_time(time: Any,
                                                                        words: str) -> None:
    from rootlocus.errors import InvalidTimesError
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidTimesError, match=rf"^t is .*({words})"):
            rl.state_transition_matrix([[0, 1], [-2, -3]], time)


@pytest.mark.parametrize("time", [t, 2 * t, sympy.Symbol("tau", positive=True), 1, 0.5, -2,
                                  sympy.Rational(1, 3), sympy.sqrt(2), np.float64(0.25)])
def test_state_transition_matrix_takes_a_symbol_or_a_real_number_as_before(time: Any) -> None:
    F = [[0, 1], [-2, -3]]
    phi = rl.state_transition_matrix(F, time)
    at = {x: 0.3 for x in phi.free_symbols}
    expected = scipy.linalg.expm(np.array(F, dtype=float) * float(sympy.sympify(time).subs(at)))
    assert np.allclose(np.array(phi.subs(at).evalf(), dtype=float), expected, rtol=1e-12)


@pytest.mark.parametrize("call", [
    lambda times: rl.transition_matrix_numeric([[0.0, 1.0], [-1.0, 0.0]], times),
    lambda times: rl.initial_condition_response([[0.0, 1.0], [-1.0, -1.0]], [1.0, 0.0], times),
])
@pytest.mark.parametrize("times", [["0"], [[0.0, 1.0]], [0.0, float("nan")], [], 1.0])
def test_bad_times_of_the_numeric_responses_are_times_errors(call: Callable[[Any], Any],
                                                            times: Any) -> None:
    from rootlocus.errors import InvalidTimesError
    with pytest.raises(InvalidTimesError, match="times"):
        call(times)


@pytest.mark.parametrize(("call", "when"), [
    (lambda: rl.transition_matrix_numeric([[1e5, 0], [0, -1e5]], [0, 1]), "t = 1"),
    (lambda: rl.transition_matrix_numeric([[0, 1], [-2, -3]], [-800, 0]), "t = -800"),
    (lambda: rl.transition_matrix_numeric([[800, 0], [0, 1]], [0, 0.5, 1, 2]), "t = 1"),
    (lambda: rl.initial_condition_response([[1e5, 0], [0, -1e5]], [1, 0], [0, 1]), "t = 1"),
    (lambda: rl.initial_condition_response([[0, 1], [-2, -3]], [1, 0], [0, -400]), "t = -400"),
])
def test_a_response_beyond_double_precision_names_the_time(call: Callable[[], Any],
                                                          when: str) -> None:
    from rootlocus.errors import LocusRangeError
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(LocusRangeError, match=rf"leaves the range of double precision .* at {when};"):
            call()


def test_a_mode_that_x0_leaves_unexcited_adds_zero_however_fast_it_grows() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        response = rl.initial_condition_response([[1e5, 0], [0, -1e5]], [0, 1], [0, 1])
    assert response.states.tolist() == [[0.0, 1.0], [0.0, 0.0]]


def test_an_eigenvalue_of_F_beyond_double_precision_is_named_as_one() -> None:
    from rootlocus.errors import LocusRangeError
    with pytest.raises(LocusRangeError, match="an eigenvalue of F lies beyond"):
        rl.initial_condition_response([[1e308, 1e308], [1e308, 1e308]], [1, 0], [0, 1])


# --- handling-qualities requirements ---


@pytest.mark.parametrize(("zeta", "words"), [
    (float("nan"), "not finite"), (sympy.nan, "not finite"), (Decimal("nan"), "not finite"),
    (float("inf"), "not finite"), (True, "pass a real number"), (np.bool_(False), "pass a real"),
    (np.array([0.1, 0.5]), "array of shape"), ([0.5], "pass a real number"),
    ("0.5", "strings are never parsed"), (2j, "not real"), (None, "pass a real number"),
])
def test_damping_band_contains_refuses_what_is_not_one_damping_ratio(zeta: Any,
                                                                     words: str) -> None:
    from rootlocus.errors import RequirementError
    band = rl.short_period_damping(1, "A")
    with pytest.raises(RequirementError, match=rf"^zeta is .*{words}"):
        band.contains(zeta)


@pytest.mark.parametrize(("zeta", "inside"), [
    (0.5, True), (np.float32(0.4), True), (Fraction(1, 2), True), (sympy.Rational(1, 3), False),
    (np.array(0.5), True), (5, False), (0.35, True), (1.3, True), (1.3 + 0j, True)])
def test_damping_band_contains_reads_every_real_number(zeta: Any, inside: bool) -> None:
    assert rl.short_period_damping(1, "A").contains(zeta) is inside


@pytest.mark.parametrize(("bounds", "words"), [
    ((True, 2), "zeta_min is True"),
    ((np.array([0]), 1), "zeta_min is an array"),
    (("0", "1"), "zeta_min is '0'.*strings are never parsed"),
    ((0.2, "1"), "zeta_max is '1'"),
    ((0.2, 0.3 + 1j), "zeta_max is .* not real"),
    ((0.2, float("nan")), "zeta_max is nan"),
    ((0.2, sympy.nan), "zeta_max is nan"),
    ((float("inf"), float("inf")), "zeta_min is inf"),
    ((0.2, -math.inf), "zeta_max is -inf"),
    ((0.2, None), "zeta_max is None"),
])
def test_damping_band_refuses_bounds_that_are_not_real_numbers(bounds: tuple[Any, Any],
                                                               words: str) -> None:
    from rootlocus.errors import RequirementError
    from rootlocus.handling import DampingBand
    with pytest.raises(RequirementError, match=words):
        DampingBand(*bounds, "x")


@pytest.mark.parametrize(("bounds", "stored"), [
    ((Fraction(1, 4), Fraction(1, 2)), (0.25, 0.5)),
    ((0, sympy.oo), (0.0, math.inf)),
    ((0, Decimal("Infinity")), (0.0, math.inf)),
    ((sympy.Rational(1, 5), 0.3 + 0j), (0.2, 0.3)),
    ((np.float32(0.25), np.int64(2)), (0.25, 2.0)),
])
def test_damping_band_stores_its_bounds_as_floats(bounds: tuple[Any, Any],
                                                  stored: tuple[float, float]) -> None:
    from rootlocus.handling import DampingBand
    band = DampingBand(*bounds, "x")
    assert (band.zeta_min, band.zeta_max) == stored
    assert all(type(bound) is float for bound in (band.zeta_min, band.zeta_max))


def test_damping_band_refuses_a_label_that_is_not_a_string() -> None:
    from rootlocus.errors import RequirementError
    from rootlocus.handling import DampingBand
    with pytest.raises(RequirementError, match="label"):
        DampingBand(0.1, 0.5, 5)


@pytest.mark.parametrize("level", [np.bool_(True), np.bool_(False), np.timedelta64(1), np.timedelta64(2)])
def test_short_period_damping_refuses_a_level_that_is_not_1_2_or_3(level: Any) -> None:
    from rootlocus.errors import RequirementError
    with pytest.raises(RequirementError, match="no short-period damping requirement for level"):
        rl.short_period_damping(level, "A")


# --- the phugoid estimates ---


@pytest.mark.parametrize(("args", "words"), [
    ((10**400, 10), r"airspeed is 1000.*characters\), beyond the range of double precision"),
    ((100, -(10**400)), "lift_to_drag is -1000.*beyond the range"),
    ((1e-320, 10), "give a natural frequency beyond the range of double precision"),
    ((1e300, 10, 1e-300), "give a natural frequency beyond"),
    ((100, 10, 1e-320), "give a period beyond"),
    ((100, 1e-320), "give a damping ratio beyond"),
])
def test_phugoid_estimates_beyond_double_precision_are_named(args: tuple[Any, ...],
                                                             words: str) -> None:
    from rootlocus.errors import FlightConditionError
    with pytest.raises(FlightConditionError, match=words):
        rl.phugoid_airspeed_approximation(*args)


@pytest.mark.parametrize(("airspeeds", "ratios", "words"), [
    (5, 5, "airspeeds is 5; pass a list"),
    (None, None, "airspeeds is None"),
    ({100: 1}, {10: 1}, "airspeeds is"),
    ({100}, {10}, "airspeeds is"),
    ([], [], "airspeeds holds 0 values"),
    ([[100]], [[10]], "airspeeds has shape"),
])
def test_phugoid_table_takes_two_lists_of_numbers(airspeeds: Any, ratios: Any, words: str) -> None:
    from rootlocus.errors import FlightConditionError
    with pytest.raises(FlightConditionError, match=words):
        rl.phugoid_table(airspeeds, ratios)


def test_phugoid_table_rows_are_as_before() -> None:
    rows = rl.phugoid_table((100, np.float32(200)), np.array([10, 20]))
    assert [(row.airspeed, row.lift_to_drag) for row in rows] == [(100.0, 10.0), (200.0, 20.0)]
    assert rows[0] == rl.phugoid_airspeed_approximation(100, 10)


_LIFT_TO_DRAG_TAKERS = ["phugoid_airspeed_substitution", "phugoid_approximate_parameters"]


@pytest.mark.parametrize("value", ["abc", "10", b"10", 0, -1, float("nan"), float("inf"),
                                   sympy.nan, sympy.zoo, sympy.oo, sympy.Integer(0),
                                   -sympy.Symbol("E", positive=True), s, [], [10], object(),
                                   True, np.array([1, 2]), np.array(10.0), None, 2j])
@pytest.mark.parametrize("name", _LIFT_TO_DRAG_TAKERS)
def test_a_lift_to_drag_ratio_is_a_positive_number_or_an_expression(name: str,
                                                                    value: Any) -> None:
    from rootlocus import aircraft
    from rootlocus.errors import FlightConditionError
    with pytest.raises(FlightConditionError, match="^lift_to_drag is"):
        getattr(aircraft, name)(value)


@pytest.mark.parametrize("value", [sympy.Symbol("E"), 10, 10.5, Fraction(21, 2),
                                   sympy.Rational(21, 2), np.int64(10), np.float64(10.5),
                                   sympy.Symbol("E") + 1])
def test_lift_to_drag_ratios_give_the_substitution_they_gave(value: Any) -> None:
    from rootlocus.aircraft import D_V, L_V, V_N, g, phugoid_airspeed_substitution
    assert phugoid_airspeed_substitution(value) == {
        D_V: 2 * g / (V_N * sympy.sympify(value)), L_V: 2 * g / V_N}


# --- modes and numeric values beyond double precision ---


@pytest.mark.parametrize(("roots", "words"), [
    ([1e-320], "the time constant of the mode of"),
    ([-5e-324], "the time constant"),
    ([1e-320 + 1j, 1e-320 - 1j], "the time constant"),
    ([1.5e308 + 1.5e308j, 1.5e308 - 1.5e308j], r"magnitude \|lambda\|"),
])
def test_a_mode_whose_numbers_leave_double_precision_is_named(roots: list[complex],
                                                              words: str) -> None:
    from rootlocus.errors import LocusRangeError
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(LocusRangeError, match=words):
            rl.modes(roots)


def test_a_pair_near_the_top_of_double_precision_has_its_right_numbers() -> None:
    pair, = rl.modes([1e308 + 1e308j, 1e308 - 1e308j])
    assert pair.roots == (1e308 + 1e308j, 1e308 - 1e308j)
    assert pair.damping_ratio == pytest.approx(-math.sqrt(0.5))
    assert pair.natural_frequency == pytest.approx(math.sqrt(2) * 1e308)
    assert pair.time_constant == pytest.approx(-1e-308)


@pytest.mark.parametrize("value", [sympy.exp(-1000), sympy.I * sympy.exp(-1000),
                                   sympy.Float("1e-400"), sympy.exp(-800) * sympy.sqrt(2)])
def test_numeric_names_a_nonzero_exact_number_below_double_precision(value: sympy.Expr) -> None:
    from rootlocus.errors import LocusRangeError
    with pytest.raises(LocusRangeError, match="is not zero but lies below the range"):
        rl.numeric(value)


@pytest.mark.parametrize(("value", "expected"), [
    (sympy.Integer(0), 0.0), (sympy.sqrt(2) - sympy.sqrt(2), 0.0), (0.0, 0.0),
    (sympy.exp(-700), math.exp(-700))])
def test_numeric_of_zero_and_small_numbers_is_as_before(value: Any, expected: float) -> None:
    assert rl.numeric(value) == pytest.approx(expected, rel=1e-15)


# --- variants ---


@pytest.mark.parametrize(("value", "words"), [
    (float("nan"), "nan, which is not finite"), ("1", "strings are never parsed"),
    (b"1", "strings are never parsed"), (True, "True"), (None, "None"),
    (2j, "not real"), (10**400, "beyond the range of double precision"),
    ("abc", "strings are never parsed"),
    (sympy.nan, "not finite"), (sympy.zoo, "zoo"),
])
def test_numeric_coefficients_refuses_a_value_that_is_not_a_finite_real(value: Any,
                                                                         words: str) -> None:
    from rootlocus import variants
    from rootlocus.aircraft import D_V, phugoid_polynomial
    from rootlocus.errors import VariantError
    condition = dict(rl.example_flight_condition())
    condition[D_V] = value
    with pytest.raises(VariantError, match=f"^the flight condition.s D_V is .*{words}"):
        variants.numeric_coefficients(phugoid_polynomial(), condition)


@pytest.mark.parametrize(("changes", "words"), [
    ({"V_N": 0}, "no finite coefficients"),
    ({"V_N": 1e-320}, "beyond the range of double precision"),
])
def test_numeric_coefficients_refuses_a_condition_without_finite_coefficients(
        changes: dict[str, Any], words: str) -> None:
    from rootlocus import variants
    from rootlocus.aircraft import phugoid_polynomial
    from rootlocus.errors import VariantError
    condition = {x: changes.get(x.name, v) for x, v in rl.example_flight_condition().items()}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(VariantError, match=words):
            variants.numeric_coefficients(phugoid_polynomial(), condition)


@pytest.mark.parametrize("value", [float("inf"), float("nan"), sympy.oo, sympy.nan, 2j, "0.5",
                                   True, None, Decimal("nan")])
def test_decimal_text_refuses_what_is_not_a_finite_rational(value: Any) -> None:
    from rootlocus.errors import VariantError
    from rootlocus.variants import decimal_text
    with pytest.raises(VariantError, match="not a finite rational number"):
        decimal_text(value)


@pytest.mark.parametrize(("value", "text"), [
    (0.5, "0.5"), (Fraction(1, 4), "0.25"), (sympy.Rational(-1301, 1000), "-1.301"), (3, "3"),
    (np.int64(7), "7"), (sympy.Float(0.25), "0.25"), (Decimal("0.1"), "0.1")])
def test_decimal_text_writes_finite_rationals_exactly(value: Any, text: str) -> None:
    from rootlocus.variants import decimal_text
    assert decimal_text(value) == text


@pytest.mark.parametrize("times", [[0.0, 1e300], [1e12, 1e300], [0.0, 1.0, 1e9]])
def test_the_transition_matrix_of_a_stable_system_over_long_times_is_zero_not_refused(times):
    # scipy's expm squares e^(F t / 2^j) back to t and overflows for t = 1e300 though the result
    # is zero; long steps are taken by rootlocus.expm, as the closed-loop responses take them
    phi = rl.transition_matrix_numeric([[0, 1], [-2, -3]], times)
    assert np.all(np.isfinite(phi)) and np.abs(phi[-1]).max() < 1e-300
    short = rl.transition_matrix_numeric([[0, 1], [-2, -3]], [0.0, 1.0])
    assert np.allclose(short[1], [[0.600424, 0.232544], [-0.465088, -0.097209]], atol=1e-6)
