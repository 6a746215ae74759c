"""Bad arguments to the plots and the gain slider get a narrow error naming the argument; the
ranges and figures the library builds itself stay usable."""

from __future__ import annotations

import warnings
from fractions import Fraction

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import sympy  # noqa: E402

import rootlocus as rl  # noqa: E402
from rootlocus import OpenLoop, s  # noqa: E402
from rootlocus.errors import InvalidGainsError  # noqa: E402

L3 = OpenLoop(num=1, den=s * (s + 1) * (s + 3))
TIMES = np.linspace(0.0, 2.0, 21)


@pytest.fixture(autouse=True)
def _warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# gain_slider: its own default range, the initial gain and the range it is given

@pytest.mark.parametrize("openloop, options", [
    (OpenLoop.from_coeffs(num=[1e-200], den=[1.0, 3.0, 2.0]), {}),
    (OpenLoop.from_coeffs(num=[1e200], den=[1.0, 3.0, 2.0]), {}),
    (OpenLoop.from_coeffs(num=[1.0], den=[1.0, 1e300]), {"sign": -1}),
    (L3, {"gains": (1e200, 1e300)}),
    (L3, {"gains": (1e-200, 1e-300)}),
    (L3, {"gains": (-1e-320, -1.0)}),
])
def test_gain_slider_starts_at_the_middle_of_any_range_of_doubles(openloop, options) -> None:
    slider = rl.gain_slider(openloop, static=True, times=TIMES, **options)
    low, high = sorted(abs(g) for g in slider.gains)
    middle = np.exp((np.log(low) + np.log(high)) / 2)
    assert slider.state.gain == pytest.approx(np.copysign(middle, slider.gains[0]), rel=1e-9)


@pytest.mark.parametrize("gain", [np.int64(2), np.float32(2.0), Fraction(2), sympy.Integer(2),
                                  sympy.Float(2.0), 2, 2.0])
def test_gain_slider_takes_any_real_number_as_a_gain(gain) -> None:
    slider = rl.gain_slider(L3, gains=(0.01, 100), value=gain, static=True, times=TIMES)
    assert slider.state.gain == 2.0 and type(slider.state.gain) is float
    assert slider.set_gain(gain).gain == 2.0


@pytest.mark.parametrize("gain, message", [
    ("2", "string"), (True, "string"), (np.bool_(True), "string"), (2 + 1j, "not real"),
    (float("nan"), "not finite"), ([2.0], "real number"), (200.0, "outside"), (-2.0, "outside"),
    (0.0, "outside"),
])
def test_gain_slider_refuses_what_is_not_a_gain_within_its_range(gain, message) -> None:
    with pytest.raises(InvalidGainsError, match="value") as caught:
        rl.gain_slider(L3, gains=(0.01, 100), value=gain, static=True, times=TIMES)
    assert message in str(caught.value)
    slider = rl.gain_slider(L3, gains=(0.01, 100), static=True, times=TIMES)
    with pytest.raises(InvalidGainsError, match="the gain"):
        slider.set_gain(gain)


@pytest.mark.parametrize("gains", [("0.1", "10"), (b"1", b"10"), np.array([True, True]),
                                   (0.1, np.complex64(10 + 5j)), (0.1, 1.0, 10.0), (0.1,), 5,
                                   "0.1 10", {0.1, 10.0}])
def test_gain_slider_refuses_gains_that_are_not_two_real_numbers(gains) -> None:
    with pytest.raises(InvalidGainsError, match="gains"):
        rl.gain_slider(L3, gains=gains, static=True, times=TIMES)
