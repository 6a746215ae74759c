"""Benchmark: responses over many times against their peers, measured in the same run.

Run with ``.venv/bin/python bench/responses.py``. On 1e3, 1e5 and 1e6 evenly spaced times
(numpy.linspace from 0 to 10) it times :func:`rootlocus.transition_matrix_numeric` of a 3x3
companion matrix (roots -1, -2, -3) and of a Jordan block (the route for ill-conditioned
eigenvectors) against scipy.linalg.expm called at each time (at most 1e4 times; beyond, its
time per call is scaled), and on 1e3 and 1e5 times :func:`rootlocus.closed_loop_responses`
(step and free response of (s + 3)/(s (s + 1) (s + 2)) at k = 5) against scipy.signal.lsim and
python-control's ``step_response`` and ``impulse_response`` of the same closed loop (the free
response is the impulse response of (s^2 + p_1 s + p_2)/p(s), see rootlocus.closedloop), whose
outputs are checked to agree. Times are the best of three runs of ``time.perf_counter``. It
prints times and ratios peer/rootlocus; it measures, it asserts nothing.
"""

from __future__ import annotations

import time

import control as ct
import numpy as np
import scipy.linalg
import scipy.signal

import rootlocus
from rootlocus import OpenLoop, s

RUNS = 3
COMPANION = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-6.0, -11.0, -6.0]])
JORDAN = np.array([[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0], [0.0, 0.0, -1.0]])
LOOP = OpenLoop(num=s + 3, den=s * (s + 1) * (s + 2))
GAIN = 5.0
PER_TIME_LIMIT = 10_000


def best(function, *args) -> float:
    times = []
    for _ in range(RUNS):
        start = time.perf_counter()
        function(*args)
        times.append(time.perf_counter() - start)
    return min(times)


def expm_per_time(matrix: np.ndarray, grid: np.ndarray) -> float:
    """Seconds scipy's expm takes over ``grid``, one call per time (scaled beyond the limit)."""
    taken = grid[:PER_TIME_LIMIT]
    seconds = best(lambda: [scipy.linalg.expm(matrix * t) for t in taken])
    return seconds * grid.size / taken.size


def transition_matrices() -> None:
    print("transition_matrix_numeric      times   rootlocus s   expm per time s   ratio")
    for name, matrix in (("companion", COMPANION), ("jordan", JORDAN)):
        for count in (1_000, 100_000, 1_000_000):
            grid = np.linspace(0.0, 10.0, count)
            ours = best(rootlocus.transition_matrix_numeric, matrix, grid)
            peer = expm_per_time(matrix, grid)
            print(f"  {name:10s} {count:>18,d} {ours:13.4f} {peer:17.4f} {peer / ours:7.1f}")


def closed_loop() -> None:
    closed = np.polyadd(LOOP.den_array, GAIN * np.concatenate([[0.0], LOOP.num_array]))
    step_system = ct.tf(GAIN * LOOP.num_array, closed)
    free_system = ct.tf(np.concatenate([[0.0], closed[:-1]]), closed)
    print("closed_loop_responses  kind     times   rootlocus s   lsim s  ratio   "
          "control s  ratio   agree")
    for count in (1_000, 100_000):
        grid = np.linspace(0.0, 10.0, count)
        for kind, system in (("step", step_system), ("initial", free_system)):
            ours = best(lambda: rootlocus.closed_loop_responses(LOOP, [GAIN], grid, kind=kind))
            outputs = rootlocus.closed_loop_responses(LOOP, [GAIN], grid, kind=kind).outputs[0]
            signal = scipy.signal.lti(system.num[0][0], system.den[0][0])
            if kind == "step":
                lsim = best(scipy.signal.lsim, signal, np.ones_like(grid), grid)
                control = best(ct.step_response, system, grid)
                peer = ct.step_response(system, grid).outputs
            else:
                lsim = best(scipy.signal.impulse, signal, None, grid)
                control = best(ct.impulse_response, system, grid)
                peer = ct.impulse_response(system, grid).outputs
            agree = float(np.abs(outputs - peer).max() / np.abs(peer).max())
            print(f"  {kind:20s} {count:>9,d} {ours:13.4f} {lsim:8.4f} {lsim / ours:6.1f} "
                  f"{control:10.4f} {control / ours:6.1f} {agree:8.1e}")


if __name__ == "__main__":
    transition_matrices()
    closed_loop()
