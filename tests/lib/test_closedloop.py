"""Tests of the closed-loop responses and the root sensitivity without scipy.signal: the numpy
realisation is the one scipy.signal.tf2ss builds, the responses match scipy.signal and
python-control, and neither module imports scipy.signal (its import costs a student seconds)."""

from __future__ import annotations

import subprocess
import sys

import control
import numpy as np
import pytest
from scipy import signal

from rootlocus import OpenLoop, s
from rootlocus.closedloop import _controllable_realisation, closed_loop_responses

SYSTEMS = [
    ([1.0], [1.0, 2.0]),
    ([1.0, 3.0], [1.0, 6.0, 5.0, 0.0]),
    ([2.0, -1.0, 4.0], [1.0, 0.5, 3.0]),                 # proper: D != 0
    ([-12.55, -6.7], [1.0, 2.42, 9.4]),                  # the pitch-rate loop's shape
    ([0.0, 0.0, 1.0, 0.0], [1.0, 11.0, 12.5, 21.7, 9.4]),
]


@pytest.mark.parametrize(("num", "den"), SYSTEMS)
def test_the_realisation_is_scipys_tf2ss(num: list[float], den: list[float]) -> None:
    den_array = np.asarray(den) / den[0]
    numerator = np.concatenate([np.zeros(den_array.size - len(num)), num])
    a, b, c, d = _controllable_realisation(numerator, den_array)
    a_ref, b_ref, c_ref, d_ref = signal.tf2ss(np.trim_zeros(numerator, "f") if np.any(numerator)
                                              else numerator[-1:], den_array)
    np.testing.assert_array_equal(a, a_ref)
    np.testing.assert_array_equal(b, b_ref)
    np.testing.assert_array_equal(c, c_ref[0])
    assert d == d_ref[0, 0]


@pytest.mark.parametrize("gain", [-2.0, -0.3, 0.7, 5.0])
def test_step_responses_match_python_control(gain: float) -> None:
    loop = OpenLoop(num=(s + 1) * (s + 3), den=s * (s + 2) * (s + 7))
    times = np.linspace(0.0, 5.0, 501)
    ours = closed_loop_responses(loop, [gain], times, kind="step").outputs[0]
    closed = control.feedback(gain * control.tf(loop.num_array, loop.den_array), 1)
    theirs = control.step_response(closed, T=times).outputs
    np.testing.assert_allclose(ours, theirs, atol=1e-9)


def test_a_proper_loop_steps_at_once_to_its_direct_term() -> None:
    loop = OpenLoop(num=(s + 1) * (s + 3), den=s * (s + 2))      # deg n = deg d: D = k/(1 + k)
    responses = closed_loop_responses(loop, [4.0], np.linspace(0.0, 3.0, 31), kind="step")
    assert responses.outputs[0][0] == pytest.approx(4.0 / 5.0)
    _, y = signal.step((4.0 * loop.num_array, np.polyadd(loop.den_array, 4.0 * loop.num_array)),
                       T=np.linspace(0.0, 3.0, 31))
    np.testing.assert_allclose(responses.outputs[0], y, atol=1e-6)


def test_responses_and_sensitivity_do_not_import_scipy_signal() -> None:
    code = ("import sys, numpy as np\n"
            "from rootlocus import OpenLoop, s\n"
            "from rootlocus.closedloop import closed_loop_responses\n"
            "from rootlocus.sensitivity import root_sensitivity\n"
            "loop = OpenLoop(num=s + 1, den=s * (s + 2))\n"
            "closed_loop_responses(loop, [1.0], np.linspace(0, 1, 11), kind='step')\n"
            "root_sensitivity(loop, 0.5)\n"
            "print('scipy.signal' in sys.modules)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "False"
