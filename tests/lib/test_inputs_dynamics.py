"""Inputs of the dynamics: the Routh array of float polynomials, closed-loop responses and
polynomials at gains where they leave double precision or vanish, and systems the library
cannot read as continuous-time SISO loops."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import sympy

import rootlocus as rl
from rootlocus import OpenLoop, s


@pytest.fixture(autouse=True)
def warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# --- the Routh array of float polynomials whose rows or first entries vanish ---

ZERO_ROW_OR_ENTRY = [                       # s**(n-1) is missing: row 1 vanishes or starts at 0
    s**2 + 1,
    s**3 + 1,
    s**3 + sympy.Integer(10)**100,
    s**3 + s + 1,
    s**3 - s + 1,
    s**4 - 1,
    (s**2 + 1) * (s**2 + 4),
    s**5 + s**3 + 2*s**2 + 1,
]


def as_floats(exact: sympy.Expr) -> sympy.Poly:
    return sympy.Poly([sympy.Float(c) for c in sympy.Poly(exact, s).all_coeffs()], s)


@pytest.mark.parametrize("exact", ZERO_ROW_OR_ENTRY, ids=str)
def test_float_routh_array_counts_as_the_exact_one(exact):
    exact_array, float_array = rl.routh_array(exact), rl.routh_array(as_floats(exact))
    assert float_array.first_column_signs == exact_array.first_column_signs
    assert float_array.right_half_plane_roots == exact_array.right_half_plane_roots
    assert float_array.is_hurwitz == exact_array.is_hurwitz
    assert float_array.epsilon_rows == exact_array.epsilon_rows
    assert float_array.auxiliary_rows == exact_array.auxiliary_rows


def test_float_routh_array_of_s2_plus_1_has_its_auxiliary_row():
    array = rl.routh_array(s**2 + 1.0)
    assert array.rows == ((1.0, 1.0), (2.0,), (1.0,))
    assert array.right_half_plane_roots == 0


def test_routh_array_of_a_float_loop_denominator():
    array = rl.routh_array(OpenLoop.from_coeffs([1], [1.0, 0.0, 1.0]).den)
    assert array.auxiliary_rows == (1,) and array.right_half_plane_roots == 0


# --- closed-loop responses: finite where the loop is stable, refused by name where not ---

L3 = OpenLoop(num=1, den=s * (s + 1) * (s + 3))
L1 = OpenLoop(num=1, den=s + 1)
LC = rl.pitch_rate_loop().subs(rl.example_flight_condition())


@pytest.mark.parametrize("loop, gain, times, kind, expected", [
    (L3, 1.0, [0, 1e300], "initial", [1.0, 0.0]),
    (L3, 1.0, [0, 1e300], "step", [0.0, 1.0]),
    (L3, 2.0, [0, 1e200, 2e200], "initial", [1.0, 0.0, 0.0]),
    (LC, -1e200, [0, 1], "initial", [1.0, 0.336136]),
    (LC, -1e200, [0, 1], "step", [0.0, 1.0]),
], ids=str)
def test_stable_responses_are_finite_over_long_times_and_stiff_loops(loop, gain, times, kind,
                                                                      expected):
    outputs = rl.closed_loop_responses(loop, [gain], times, kind=kind).outputs[0]
    assert outputs.round(6).tolist() == expected


@pytest.mark.parametrize("loop, gain, times, kind", [
    (L3, 100.0, [0, 1000], "initial"),
    (L3, 100.0, [0, 500, 1000], "step"),
    (L1, -1e6, [0, 1], "step"),
    (L1, -1e6, [0, 1], "initial"),
    (LC, 176.0, [0, 1, 2, 3], "initial"),
], ids=str)
def test_responses_leaving_the_doubles_name_the_gain_and_time(loop, gain, times, kind):
    with pytest.raises(rl.errors.LocusRangeError, match=r"at k = .* passes 1e\+308.*about t ="):
        rl.closed_loop_responses(loop, [gain], times, kind=kind)


def test_a_gain_whose_closed_loop_overflows_is_refused_by_name():
    with pytest.raises(rl.errors.LocusRangeError, match="beyond the range of double precision"):
        rl.closed_loop_responses(LC, [1e308], [0, 1])


def test_slider_at_an_unstable_gain_draws_the_response_while_in_range():
    slider = rl.gain_slider(LC, static=True)
    state = slider.set_gain(slider.gains[1])
    assert state.leaves_range_at is not None and 0 < state.leaves_range_at < slider.times[-1]
    assert state.times.size == state.response.size and abs(state.response).max() <= 1e308
    bottom, top = slider._drawing.response_axes.get_ylim()
    assert max(abs(bottom), abs(top)) < 1.8e308
    assert "passes 1e308" in slider._drawing.response_axes.get_title()


# --- root sensitivity at gains where a root leaves or the coefficients overflow ---

@pytest.mark.parametrize("loop, gain", [(OpenLoop(num=s, den=s + 2), -1),
                                        (OpenLoop(num=2 * s**2 + 1, den=s**2 + s), -0.5),
                                        (OpenLoop(num=-s + 3, den=s + 1), 1)], ids=str)
def test_root_sensitivity_refuses_a_gain_that_drops_the_degree(loop, gain):
    with pytest.raises(rl.errors.InvalidGainsError, match="leading coefficient"):
        rl.root_sensitivity(loop, gain)
    with pytest.raises(rl.errors.InvalidGainsError, match="leading coefficient"):
        rl.closed_loop_responses(loop, [gain], [0, 1])


def test_root_sensitivity_names_double_precision_where_the_coefficients_overflow():
    with pytest.raises(rl.errors.LocusRangeError, match="beyond the range of double precision"):
        rl.root_sensitivity(LC, 1e308)


# --- gains at which d + k n vanishes, and gains written with s inside ---

LK = OpenLoop(num=1, den=1)
VANISHING = [(LK, -1), (OpenLoop(num=2.0 * s + 2, den=2 * s + 2.0), -1.0),
             (OpenLoop(num=s + 1, den=3 * s + 3), -3)]


@pytest.mark.parametrize("loop, gain", VANISHING, ids=str)
def test_a_vanishing_closed_loop_polynomial_is_refused(loop, gain):
    with pytest.raises(rl.errors.DegenerateLocusError, match="vanishes identically"):
        loop.closed_loop_polynomial(gain)
    with pytest.raises(rl.errors.DegenerateLocusError, match="vanishes identically"):
        rl.closed_loop_transfer_function(gain, loop)


@pytest.mark.parametrize("gain", [sympy.CRootOf(s**5 - s - 1, 0),
                                  sympy.Integral(s, (s, 0, 1))], ids=str)
def test_a_gain_written_with_s_inside_is_refused_by_name(gain):
    with pytest.raises(rl.errors.NotPolynomialError, match=r"^K is .*written with s"):
        rl.closed_loop_transfer_function(gain, LK)
    with pytest.raises(rl.errors.NotPolynomialError, match=r"^k is .*written with s"):
        L1.closed_loop_polynomial(gain)


# --- python-control systems that are not continuous-time ---

@pytest.mark.parametrize("dt", [0.1, 1, True], ids=str)
def test_from_control_refuses_a_discrete_time_system(dt):
    control = pytest.importorskip("control")
    with pytest.raises(rl.errors.NotSISOError, match="continuous-time systems only"):
        OpenLoop.from_control(control.tf([1], [1, -0.5], dt=dt))


# --- a state-space model whose output does not see its input ---

@pytest.mark.parametrize("F, b, c", [
    (np.eye(2), [[0], [1]], [[1, 0]]),
    ([[-1, 0], [0, -2]], [1, 0], [0, 1]),
    ([[0, 1], [-2, -3]], [0, 0], [1, 0]),
], ids=str)
def test_siso_transfer_function_says_the_output_does_not_see_the_input(F, b, c):
    with pytest.raises(rl.errors.ZeroDenominatorError, match=r"c \(sI - F\)\^-1 b is identically zero"):
        rl.feedback.siso_transfer_function(F, b, c)
