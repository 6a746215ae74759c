"""Benchmark: rootlocus.root_locus_map (both signs) against python-control's default map (k > 0).

Run with ``python bench/locus.py`` (or ``python3 kit.py bench``). For each system it prints the
number of points, the largest relative step along a branch (the metric of rootlocus.locus:
|s_(i+1) - s_i| / max(min(|s_i|, |s_(i+1)|), s_ref), steps beyond 10x the largest pole or zero
magnitude at both ends not counted, for both methods alike), the reach (largest finite |s| over
the largest pole or zero magnitude), the median time in milliseconds, and the ratio of our time
for both signs to python-control's time for its one call. All timings come from the same
process, interleaved, and include Evans' event gains (computed afresh in every call).
The open loops have floating-point coefficients, as a numeric study would build them.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import control
import numpy as np

from rootlocus import OpenLoop, root_locus_map
from rootlocus.locus import REACH_FACTOR, relative_steps

REPETITIONS = 21

SYSTEMS: dict[str, tuple[list[float], list[float]]] = {
    "lecture k = a0: 1/(s^4 + 2.57 s^3 + 9.68 s^2 + 0.202 s)":
        ([1.0], [1.0, 2.57, 9.68, 0.202, 0.0]),
    "lecture k = a1: s/(s^4 + 2.57 s^3 + 9.68 s^2 + 0.145)":
        ([1.0, 0.0], [1.0, 2.57, 9.68, 0.0, 0.145]),
    "textbook type-1 third order: 1/(s (s+1) (s+2))": ([1.0], [1.0, 3.0, 2.0, 0.0]),
    "textbook lead zero: (s+3)/(s (s+1))": ([1.0, 3.0], [1.0, 1.0, 0.0]),
}


def median_ms(function: Callable[[], object], times: list[float]) -> None:
    start = time.perf_counter()
    function()
    times.append(1e3 * (time.perf_counter() - start))


def measures(roots: np.ndarray, s_ref: float, scale: float) -> tuple[float, float]:
    """(largest counted relative step, reach) of a locus array (rows = gains)."""
    far = REACH_FACTOR * scale
    steps = relative_steps(roots, s_ref)
    with np.errstate(invalid="ignore"):
        beyond = (np.abs(roots[:-1]) >= far) & (np.abs(roots[1:]) >= far)
    steps = np.where(beyond, np.nan, steps)
    finite = np.abs(roots[np.isfinite(roots)])
    return float(np.nanmax(steps)), float(finite.max()) / scale


def main() -> None:
    print(f"root_locus_map: rootlocus (k > 0 and k < 0) vs python-control {control.__version__} "
          f"default (k > 0 only); median of {REPETITIONS} interleaved runs")
    for name, (num, den) in SYSTEMS.items():
        loop = OpenLoop.from_coeffs(num=num, den=den)
        system = control.tf(num, den)
        positive = root_locus_map(loop, +1)
        negative = root_locus_map(loop, -1)
        theirs = control.root_locus_map(system)
        times: dict[str, list[float]] = {"k>0": [], "k<0": [], "both": [], "control": []}
        for _ in range(REPETITIONS):
            median_ms(lambda: root_locus_map(loop, +1), times["k>0"])
            median_ms(lambda: root_locus_map(loop, -1), times["k<0"])
            median_ms(lambda: (root_locus_map(loop, +1), root_locus_map(loop, -1)), times["both"])
            median_ms(lambda: control.root_locus_map(system), times["control"])
        ms = {key: statistics.median(value) for key, value in times.items()}
        s_ref, scale = positive.s_ref, positive.scale
        rows = [
            ("rootlocus k > 0", positive.gains.size, *measures(positive.roots, s_ref, scale),
             ms["k>0"]),
            ("rootlocus k < 0", negative.gains.size, *measures(negative.roots, s_ref, scale),
             ms["k<0"]),
            ("rootlocus both signs", positive.gains.size + negative.gains.size,
             max(positive.max_step, negative.max_step), max(positive.reach, negative.reach),
             ms["both"]),
            ("python-control k > 0", theirs.gains.size, *measures(theirs.loci, s_ref, scale),
             ms["control"]),
        ]
        print()
        print(name)
        print(f"  {'method':22s} {'points':>7s} {'max rel step':>13s} {'reach':>8s} {'ms':>8s}")
        for label, points, step, reach, elapsed in rows:
            print(f"  {label:22s} {points:7d} {step:13.4g} {reach:8.1f} {elapsed:8.2f}")
        finer = rows[3][2] / rows[2][2]
        print(f"  ratio ours(both signs) / python-control(one call) = "
              f"{ms['both'] / ms['control']:.2f}; ours is {finer:.0f}x finer in max relative step")


if __name__ == "__main__":
    main()
