"""Responses over many times at once: exp(F t) for every time in one computation agrees with
mpmath (30 digits) and scipy's expm on random, defective, nearly defective and stiff matrices,
over short, long, evenly and unevenly spaced times; closed-loop responses over 1e5 times agree
with mpmath and python-control; the range errors stay."""

from __future__ import annotations

import control as ct
import mpmath
import numpy as np
import pytest
import scipy.linalg
import sympy

import rootlocus
from rootlocus import OpenLoop, s
from rootlocus.closedloop import closed_loop_coefficients
from rootlocus.errors import LocusRangeError
from rootlocus.expm import matrix_exponentials, propagated

mpmath.mp.dps = 30
RNG = np.random.default_rng(14)


def _similar(matrix: np.ndarray) -> np.ndarray:
    change = RNG.normal(size=matrix.shape)
    return change @ matrix @ np.linalg.inv(change)


MATRICES = {
    "random 2": RNG.normal(size=(2, 2)),
    "random 4": RNG.normal(size=(4, 4)),
    "random 6": RNG.normal(size=(6, 6)),
    "jordan block": np.array([[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0], [0.0, 0.0, -1.0]]),
    "jordan block at 0": np.array([[0.0, 1.0], [0.0, 0.0]]),
    "nearly defective": np.array([[-1.0, 1.0], [1e-14, -1.0]]),
    "nearly defective, similar": _similar(np.array([[-1.0, 1.0], [0.0, -1.0 - 1e-9]])),
    "stiff pair": np.array([[-1.0, 1e4], [0.0, -1e5]]),
    "stiff companion": np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1e6, -1.01e6, -1e4 - 1.01]]),
    "rotation": np.array([[0.0, 1.0], [-1.0, 0.0]]),
}

GRIDS = {
    "short": np.linspace(0.0, 1e-8, 1001),
    "unit": np.linspace(0.0, 5.0, 4001),
    "offset": np.linspace(0.25, 3.0, 4001),
    "uneven": np.sort(RNG.uniform(0.0, 5.0, 300)),
}


def _mpmath_exponential(matrix: np.ndarray, time: float) -> np.ndarray:
    exact = mpmath.expm(mpmath.matrix(matrix.tolist()) * mpmath.mpf(float(time)))
    return np.array(exact.tolist(), dtype=float)


def _relative_error(value: np.ndarray, reference: np.ndarray) -> float:
    return float(np.abs(value - reference).sum(axis=-2).max()
                 / np.abs(reference).sum(axis=-2).max())


@pytest.mark.parametrize("grid", GRIDS.values(), ids=GRIDS.keys())
@pytest.mark.parametrize("matrix", MATRICES.values(), ids=MATRICES.keys())
def test_transition_matrices_agree_with_mpmath(matrix: np.ndarray, grid: np.ndarray) -> None:
    phi = rootlocus.transition_matrix_numeric(matrix, grid)
    assert phi.shape == (grid.size, *matrix.shape)
    for index in np.linspace(0, grid.size - 1, 3).astype(int):
        reference = _mpmath_exponential(matrix, grid[index])
        peer = _relative_error(scipy.linalg.expm(matrix * grid[index]), reference)
        assert _relative_error(phi[index], reference) <= max(2e-12, 8 * peer)


@pytest.mark.parametrize("size", [1, 2, 3, 5, 8])
def test_transition_matrices_agree_with_scipy_expm_at_every_time(size: int) -> None:
    matrix = RNG.normal(size=(size, size))
    times = np.concatenate([np.linspace(-2.0, 4.0, 200), RNG.uniform(0.0, 4.0, 50), [0.0, 1e-12]])
    phi = matrix_exponentials(matrix, times)
    for time, value in zip(times, phi):
        assert _relative_error(value, scipy.linalg.expm(matrix * time)) <= 1e-12


@pytest.mark.parametrize("matrix", MATRICES.values(), ids=MATRICES.keys())
def test_propagated_states_are_the_exponentials_applied_to_the_start(matrix: np.ndarray) -> None:
    times = GRIDS["unit"][::40]
    start = RNG.normal(size=matrix.shape[0])
    states = propagated(matrix, start, times)
    expected = matrix_exponentials(matrix, times) @ start
    scale = np.abs(expected).max(axis=1)
    assert np.all(np.abs(states - expected).max(axis=1) <= 1e-12 * np.maximum(scale, 1e-300))


def test_long_times_of_a_stable_matrix_give_zero_without_overflow() -> None:
    slow = np.array([[0.0, 1.0], [-2.0, -3.0]])
    phi = matrix_exponentials(slow, np.linspace(0.0, 1e300, 64))
    assert phi[0].tolist() == np.eye(2).tolist()
    assert not np.any(phi[1:])


LOOPS = {
    "third order": (OpenLoop(num=s + 3, den=s * (s + 1) * (s + 2)), [0.0, 1.0, 5.0, 30.0]),
    "fifth order": (OpenLoop(num=(s + 2) * (s + 5), den=s * (s + 1) * (s + 3) * (s**2 + 2 * s + 10)),
                    [0.0, 10.0, 40.0]),
    "lightly damped": (OpenLoop(num=1, den=s**2 + s / 5 + 4), [0.5, 3.0]),
}


def _mpmath_output(loop: OpenLoop, gain: float, time: float, kind: str) -> float:
    """y(t) of the closed loop from mpmath's exponential of its state matrix."""
    closed, scale = closed_loop_coefficients(loop, gain)
    num = np.concatenate([np.zeros(closed.size - loop.num_array.size), loop.num_array])
    leading = closed[0]
    system = ct.tf((gain / scale) * num / leading if kind == "step" else
                   np.concatenate([[0.0], closed[:-1] / leading]), closed / leading)
    realised = ct.ss(system)
    order = realised.A.shape[0]
    if kind == "step":
        augmented = np.zeros((order + 1, order + 1))
        augmented[:order, :order], augmented[:order, order:] = realised.A, realised.B
        start = np.zeros(order + 1)
        start[order] = 1.0
        output = np.concatenate([np.ravel(realised.C), np.ravel(realised.D)])
    else:
        augmented, start = realised.A, np.ravel(realised.B)
        output = np.ravel(realised.C)
    state = _mpmath_exponential(augmented, time) @ start
    return float(output @ state)


@pytest.mark.parametrize("kind", ["initial", "step"])
@pytest.mark.parametrize("loop, gains", LOOPS.values(), ids=LOOPS.keys())
def test_closed_loop_responses_over_many_times_agree_with_mpmath(loop: OpenLoop, gains: list,
                                                                  kind: str) -> None:
    times = np.linspace(0.0, 20.0, 100001)
    outputs = rootlocus.closed_loop_responses(loop, gains, times, kind=kind).outputs
    for row, gain in enumerate(gains):
        scale = np.abs(outputs[row]).max()
        for index in np.linspace(1, times.size - 1, 3).astype(int):
            expected = _mpmath_output(loop, gain, times[index], kind)
            assert abs(outputs[row, index] - expected) <= 1e-13 * scale


@pytest.mark.parametrize("kind", ["initial", "step"])
@pytest.mark.parametrize("loop, gains", LOOPS.values(), ids=LOOPS.keys())
def test_closed_loop_responses_agree_with_python_control(loop: OpenLoop, gains: list,
                                                         kind: str) -> None:
    times = np.linspace(0.0, 20.0, 2001)
    outputs = rootlocus.closed_loop_responses(loop, gains, times, kind=kind).outputs
    for row, gain in enumerate(gains):
        closed, scale = closed_loop_coefficients(loop, gain)
        num = np.concatenate([np.zeros(closed.size - loop.num_array.size), loop.num_array])
        if kind == "step":
            peer = ct.step_response(ct.tf((gain / scale) * num, closed), times).outputs
        else:
            free = ct.tf(np.concatenate([[0.0], closed[:-1]]), closed)
            peer = ct.impulse_response(free, times).outputs
        assert np.abs(outputs[row] - peer).max() <= 1e-10 * np.abs(peer).max()


def test_stiff_loop_keeps_its_slow_mode_over_many_uneven_times() -> None:
    loop = OpenLoop(num=1, den=(s + sympy.Rational(1, 8))**2 * (s + 2**20))
    times = np.concatenate([[0.0], np.geomspace(1e-6, 20.0, 300)])
    free = rootlocus.closed_loop_responses(loop, [0.0], times).outputs[0]
    for index in np.searchsorted(times, [0.5, 10.0, 20.0]):
        expected = _mpmath_output(loop, 0.0, times[index], "initial")
        assert abs(free[index] - expected) <= 1e-9 * abs(expected)


UNSTABLE = {
    "diagonalisable": np.array([[1.0, 0.0], [0.0, -2.0]]),
    "jordan block": np.array([[1.0, 1.0], [0.0, 1.0]]),
}


@pytest.mark.parametrize("matrix", UNSTABLE.values(), ids=UNSTABLE.keys())
def test_transition_matrices_beyond_the_range_are_refused_with_the_time(matrix) -> None:
    with pytest.raises(LocusRangeError, match=r"Phi\(t\) = e\^\(F t\) leaves .* at t = 7"):
        rootlocus.transition_matrix_numeric(matrix, np.linspace(0.0, 1000.0, 100001))


@pytest.mark.parametrize("kind", ["initial", "step"])
@pytest.mark.parametrize("den", [s - 1, (s - 1)**2, s**2 - 1], ids=["s - 1", "(s - 1)^2", "s^2 - 1"])
def test_unstable_closed_loops_over_many_times_are_refused(den, kind: str) -> None:
    loop = OpenLoop(num=1, den=den)
    times = np.linspace(0.0, 1000.0, 100001)
    with pytest.raises(LocusRangeError, match="passes 1e\\+308"):
        rootlocus.closed_loop_responses(loop, [0.0], times, kind=kind)
    responses, leaves = rootlocus.closedloop.responses_within_range(loop, 0.0, times, kind=kind)
    assert 690.0 < leaves < 710.0
    assert responses.times[-1] <= leaves
    assert np.all(np.isfinite(responses.outputs))
    assert np.all(np.abs(responses.outputs) <= rootlocus.closedloop.LIMIT)
