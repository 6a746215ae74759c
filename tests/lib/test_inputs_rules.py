"""Reading the inputs of Evans' rules, the locus map, the angle construction and the root
contour: the sign of a locus, numbers that are booleans or times, tolerances, test points,
extreme finite values and the fixed values of a contour."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import cmath  # noqa: E402
import warnings  # noqa: E402
from decimal import Decimal  # noqa: E402
from fractions import Fraction  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import sympy  # noqa: E402

import rootlocus as rl  # noqa: E402
from rootlocus import OpenLoop, s  # noqa: E402
from rootlocus.errors import (  # noqa: E402
    InvalidParameterError, InvalidRootError, InvalidToleranceError,
    LocusRangeError, LocusSignError, RootLocusError,
)
from rootlocus.scalars import finite_complex, finite_complexes, finite_real, finite_reals  # noqa: E402

L3 = OpenLoop(num=1, den=s * (s + 1) * (s + 3))
A, B = sympy.symbols("a b")


@pytest.fixture(autouse=True)
def warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield
    plt.close("all")


# ---------------------------------------------------------------------------- the sign of a locus
SIGN_TAKERS = {
    "asymptotes": lambda sign: rl.evans_rules(L3).asymptotes(sign),
    "real_axis_segments": lambda sign: rl.evans_rules(L3).real_axis_segments(sign),
    "departure_angles": lambda sign: rl.evans_rules(L3).departure_angles(sign),
    "phase_error": lambda sign: rl.evans_rules(L3).phase_error(-2 + 1j, sign),
    "angle_criterion": lambda sign: rl.evans_rules(L3).angle_criterion(-2 + 1j, sign),
    "event_gains": lambda sign: rl.evans_rules(L3).event_gains(sign),
    "root_locus_map": lambda sign: rl.root_locus_map(L3, sign),
    "angle_construction": lambda sign: rl.angle_construction(L3, -0.5 + 1j, sign),
    "gain_slider": lambda sign: rl.gain_slider(L3, sign=sign, static=True),
    "gain_slider with gains": lambda sign: rl.gain_slider(L3, sign=sign, gains=(0.1, 10.0),
                                                          static=True),
    "root_locus_plot": lambda sign: rl.root_locus_plot(L3, sign=sign),
    "root_contour": lambda sign: rl.root_contour(s**2 + B * s + A, A, B, [1.0], sign=sign),
}

NOT_SIGNS = {
    "complex 1+0j": 1 + 0j,
    "numpy complex64": np.complex64(1),
    "numpy bool": np.bool_(True),
    "bool": True,
    "one-element array": np.array([1]),
    "two-element array": np.array([1, -1]),
    "list": [1],
    "string": "1",
    "timedelta64": np.timedelta64(1),
    "two": 2,
    "a half": 0.5,
    "nan": float("nan"),
    "Decimal nan": Decimal("nan"),
    "symbol": sympy.Symbol("x"),
    "huge int": 10**400,
}

SIGNS = {"int": 1, "float -1.0": -1.0, "numpy int8": np.int8(-1), "numpy float32": np.float32(1),
         "sympy Integer": sympy.Integer(-1), "Fraction": Fraction(1), "Decimal": Decimal(-1),
         "0-d array": np.array(1)}


@pytest.mark.parametrize("taker", SIGN_TAKERS.values(), ids=SIGN_TAKERS.keys())
@pytest.mark.parametrize("sign", NOT_SIGNS.values(), ids=NOT_SIGNS.keys())
def test_what_is_not_a_sign_is_refused_by_name(taker, sign):
    with pytest.raises(LocusSignError, match="sign is"):
        taker(sign)


@pytest.mark.parametrize("taker", SIGN_TAKERS.values(), ids=SIGN_TAKERS.keys())
@pytest.mark.parametrize("sign", SIGNS.values(), ids=SIGNS.keys())
def test_a_real_unit_is_a_sign_and_acts_as_the_int(taker, sign):
    as_int = 1 if sign > 0 else -1
    result, expected = taker(sign), taker(as_int)
    if hasattr(expected, "sign"):
        assert type(result.sign) is int and result.sign == expected.sign
    if isinstance(expected, (float, tuple)):
        assert result == expected


def test_a_sign_contradicting_the_locus_data_is_named_for_any_real_unit():
    with pytest.raises(LocusSignError, match="sign=-1 contradicts"):
        rl.root_locus_plot(rl.root_locus_map(L3), sign=-1.0)


# ------------------------------------------------------------- booleans and times among numbers

LIST_TAKERS = {
    "finite_reals": lambda values: finite_reals(values, "values", RootLocusError),
    "finite_complexes": lambda values: finite_complexes(values, "values", RootLocusError),
    "root_locus_map gains": lambda values: rl.root_locus_map(L3, gains=values),
    "closed_loop_responses gains": lambda values: rl.closed_loop_responses(L3, values, [0, 1]),
    "closed_loop_responses times": lambda values: rl.closed_loop_responses(L3, [1], values),
    "real_axis_gain sigma": lambda values: rl.real_axis_gain(L3, values),
    "root_contour values": lambda values: rl.root_contour(s**2 + B * s + A, A, B, values),
    "root_locus_plot include": lambda values: rl.root_locus_plot(L3, include=values),
    "tick_marks x": lambda values: rl.tick_marks(plt.figure().add_subplot(), x=values),
}

HIDDEN_NON_NUMBERS = {
    "True among ints": [True, 2],
    "numpy False among floats": [1.0, np.bool_(False), 3.0],
    "0-d bool array among ints": (1, np.array(True)),
    "a timedelta64 among ints": [1, np.timedelta64(2)],
    "a timedelta64 array": np.array([1, 2], dtype="m8[s]"),
    "a datetime64 array": np.array(["2020-01-01", "2020-01-02"], dtype="M8[D]"),
}


@pytest.mark.parametrize("taker", LIST_TAKERS.values(), ids=LIST_TAKERS.keys())
@pytest.mark.parametrize("values", HIDDEN_NON_NUMBERS.values(), ids=HIDDEN_NON_NUMBERS.keys())
def test_a_boolean_or_time_among_numbers_is_refused(taker, values):
    with pytest.raises(RootLocusError, match=r"boolean|a time|times \("):
        taker(values)


@pytest.mark.parametrize("reader", [finite_real, finite_complex], ids=["real", "complex"])
@pytest.mark.parametrize("value", [np.timedelta64(1), np.datetime64("2020-01-01"),
                                   np.array(True), np.array(np.timedelta64(3))],
                         ids=["timedelta64", "datetime64", "0-d bool", "0-d timedelta"])
def test_a_time_or_boolean_is_not_a_number(reader, value):
    with pytest.raises(RootLocusError, match=r"boolean|a time|times \("):
        reader(value, "the value", RootLocusError)


@pytest.mark.parametrize("values", [[1, 2.5], (np.int64(1), np.float32(2)), np.arange(3),
                                    [np.array(1.0), 2]], ids=["list", "numpy scalars", "array",
                                                               "0-d array among floats"])
def test_numbers_in_a_sequence_still_read(values):
    assert finite_reals(values, "values", RootLocusError).tolist() == \
        np.asarray(values, dtype=float).tolist()


# ------------------------------------------------------------------ the angle criterion's tol

NOT_TOLERANCES = {"nan": float("nan"), "inf": float("inf"), "negative": -1e-3, "bool": True,
                  "array": np.array([1.0]), "symbol": sympy.Symbol("x"), "complex": 2j,
                  "Decimal nan": Decimal("nan"), "sympy nan": sympy.nan, "string": "0.1"}


@pytest.mark.parametrize("tol", NOT_TOLERANCES.values(), ids=NOT_TOLERANCES.keys())
def test_angle_criterion_refuses_a_tolerance_that_is_not_a_finite_angle(tol):
    with pytest.raises(InvalidToleranceError, match="tol is"):
        rl.evans_rules(L3).angle_criterion(-2 + 1j, +1, tol)


@pytest.mark.parametrize("tol", [0, 4, np.float32(4.0), sympy.Rational(1, 10), Fraction(4)])
def test_angle_criterion_reads_a_real_tolerance(tol):
    rules = rl.evans_rules(L3)
    assert rules.angle_criterion(-2 + 1j, +1, tol) is (abs(rules.phase_error(-2 + 1j, 1)) <=
                                                       float(tol))


# ------------------------------------------------------------------------------ the test point


FLOAT_LOOP = OpenLoop.from_coeffs([1], [1, 2.57, 9.68, 0.202, 0])
X = sympy.Symbol("x")


@pytest.mark.parametrize("point", [10**400, -(10**400), Fraction(10**401, 7)],
                         ids=["int", "negative int", "Fraction"])
def test_a_huge_exact_point_gives_the_exact_gain_as_sympy_would(point):
    rules = rl.evans_rules(L3)
    assert rules.gain_at(point) == rules.gain_at(sympy.nsimplify(point))


POINT_USERS = {
    "gain_at of a float loop": lambda point: rl.evans_rules(FLOAT_LOOP).gain_at(point),
    "phase_error": lambda point: rl.evans_rules(L3).phase_error(point, 1),
    "angle_criterion": lambda point: rl.evans_rules(L3).angle_criterion(point, -1),
    "angle_construction": lambda point: rl.angle_construction(L3, point),
}


@pytest.mark.parametrize("user", POINT_USERS.values(), ids=POINT_USERS.keys())
@pytest.mark.parametrize("point", [X, X + 1j, np.timedelta64(1), np.datetime64("2020-01-01")],
                         ids=["symbol", "symbol plus j", "timedelta64", "datetime64"])
def test_a_point_that_is_no_number_is_refused_by_name(user, point):
    with pytest.raises(InvalidRootError):
        user(point)


@pytest.mark.parametrize("user", POINT_USERS.values(), ids=POINT_USERS.keys())
@pytest.mark.parametrize("point", [10**400, sympy.Integer(-(10**400)), sympy.I * 10**400],
                         ids=["int", "sympy Integer", "imaginary sympy"])
def test_a_point_beyond_the_doubles_is_named(user, point):
    with pytest.raises((LocusRangeError, InvalidRootError), match="range of double precision"):
        user(point)


# ------------------------------------------------------------------------- far and near points
@pytest.mark.parametrize("scale", [1e150, 1e200, 1e300])
@pytest.mark.parametrize("direction", [1, -1, 1j, -1 + 1j, 0.3 - 2j])
@pytest.mark.parametrize("sign", [1, -1])
def test_phase_error_far_away_is_the_phase_of_the_leading_terms(scale, direction, sign):
    expected = cmath.phase(-sign / complex(direction) ** 3)
    got = rl.evans_rules(L3).phase_error(direction * scale, sign)
    assert abs(cmath.exp(1j * got) - cmath.exp(1j * expected)) < 1e-12


@pytest.mark.parametrize("point", [1e-320, -1e-310, 1e-315j])
def test_phase_error_next_to_a_pole_is_that_of_the_nearest_term(point):
    # d(s) = 3 s near s = 0, so -n/d = -1/(3 s)
    assert rl.evans_rules(L3).phase_error(point, 1) == pytest.approx(
        cmath.phase(-1 / (3 * complex(point) * 1e300)), abs=1e-12)


@pytest.mark.parametrize("rules_of", [lambda: rl.evans_rules(L3),
                                      lambda: rl.evans_rules(FLOAT_LOOP)], ids=["exact", "float"])
@pytest.mark.parametrize("point", [1e150, 1e200, -1e300, 1e150j])
def test_a_gain_beyond_the_doubles_is_named(rules_of, point):
    with pytest.raises(LocusRangeError, match="the gain at s0"):
        rules_of().gain_at(point)


@pytest.mark.parametrize("point", [1e200, 1e300, -1e250 + 1e250j])
def test_angle_construction_far_away_names_its_gain_beyond_the_doubles(point):
    with pytest.raises(LocusRangeError, match="the gain at s0"):
        rl.angle_construction(L3, point)


def test_a_gain_within_the_doubles_at_a_far_point_is_computed_exactly():
    loop = OpenLoop(num=(s + 2) * (s + 5), den=s**3 * (s + 1) * (s + 3))
    gain = rl.evans_rules(OpenLoop.from_coeffs(loop.num_array, loop.den_array)).gain_at(1e100)
    assert gain == pytest.approx(complex(rl.evans_rules(loop).gain_at(sympy.Integer(10**100))),
                                 rel=1e-12)
    assert rl.angle_construction(loop, 1e100).gain == pytest.approx(gain, rel=1e-12)


# --------------------------------------------------------- extreme finite values, no overflow
LC = rl.pitch_rate_loop().subs(rl.example_flight_condition())


@pytest.mark.parametrize("low", [1e-320, 1e-310, 5e-324])
def test_a_subnormal_coefficient_names_the_gain_beyond_the_doubles(low):
    loop = OpenLoop.from_coeffs([1.0, low], [1.0, 2.0, 3.0])
    for compute in (lambda: rl.evans_rules(loop).summary(), lambda: rl.root_locus_map(loop)):
        with pytest.raises(LocusRangeError, match="a gain of this loop, about -"):
            compute()


def test_a_zero_near_the_origin_within_the_doubles_gives_its_crossing_gain():
    crossings = rl.evans_rules(OpenLoop.from_coeffs([1.0, 1e-300], [1.0, 2.0, 3.0])
                               ).imaginary_axis_crossings
    assert crossings[0].gain == pytest.approx(-3e300)


@pytest.mark.parametrize("far", [1e160, 1e200, 1e300])
def test_gains_far_apart_are_traced_without_overflow(far):
    roots = rl.root_locus_map(LC, gains=[0, far]).roots
    assert np.isfinite(roots).all() and np.abs(roots[-1]).max() == pytest.approx(
        far / abs(LC.den_array[0] / LC.num_array[np.flatnonzero(LC.num_array)[0]]), rel=1e-6)


@pytest.mark.parametrize("gain", [1.7e308, -1.7e308])
def test_a_gain_whose_polynomial_leaves_the_doubles_is_named(gain):
    with pytest.raises(LocusRangeError, match="range of double precision"):
        rl.root_locus_map(LC, 1 if gain > 0 else -1, gains=[gain])


@pytest.mark.parametrize("sigma", [[-1e308, 1e308], [-1.7e308, 1.7e308]])
def test_real_axis_gain_over_the_whole_range(sigma):
    gain = rl.real_axis_gain(L3, sigma).gain
    assert np.isinf(gain[0]) and np.isinf(gain[-1])


@pytest.mark.parametrize("reader", [finite_reals, finite_complexes], ids=["real", "complex"])
def test_a_long_double_beyond_the_doubles_is_named(reader):
    with pytest.raises(RootLocusError, match="beyond the range of double precision"):
        reader(np.array([1, np.longdouble("1e400")]), "sigma", RootLocusError)


# ------------------------------------------------------------------------ root_contour's fixed

C = sympy.Symbol("c")


@pytest.mark.parametrize("fixed", [[1], (C, 1), "c=1", {"c": 1}, {1: 2}, {(C,): 1}],
                         ids=["list", "tuple", "string", "string key", "int key", "tuple key"])
def test_root_contour_refuses_fixed_values_not_keyed_by_symbols(fixed):
    with pytest.raises(InvalidParameterError, match="fixed"):
        rl.root_contour(s**2 + B * s + A + C, A, B, [1.0], fixed=fixed)


def test_root_contour_takes_fixed_values_keyed_by_symbols():
    contour = rl.root_contour(s**2 + B * s + A + C, A, B, [1.0], fixed={C: 2})
    assert np.allclose(np.sort_complex(contour.loci[0].poles), np.sort_complex(np.roots([1, 1, 2])))
