"""Benchmark: rootlocus.root_locus_map (both signs) against python-control's default map (k > 0).

Run with ``python bench/locus.py`` (or ``python3 kit.py bench``). For each system it prints the
number of points, the largest relative step along a branch (the metric of rootlocus.locus:
|s_(i+1) - s_i| / max(min(|s_i|, |s_(i+1)|), s_ref), steps beyond 10x the largest pole or zero
magnitude at both ends not counted, for both methods alike), the reach (largest finite |s| over
the largest pole or zero magnitude), the median time in milliseconds, and the ratio of our time
for both signs to python-control's time for its one call. All timings come from the same
process, interleaved, and include Evans' event gains and the poles and zeros (computed afresh
in every timed call; the two signs of one call share them).
The open loops have floating-point coefficients, as a numeric study would build them.
Then the same comparison on 20 random systems (seed 14: 1 to 5 poles and fewer zeros, real or in
complex pairs, magnitudes 0.1 to 10), with the ratio of each, their median and their worst.
"""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable

import control
import numpy as np

from rootlocus import OpenLoop, root_locus_map
from rootlocus.evans import clear_rules_cache
from rootlocus.locus import REACH_FACTOR, clear_cache, relative_steps

REPETITIONS = 21
RANDOM_SYSTEMS = 20
RANDOM_REPETITIONS = 7
SEED = 14

SYSTEMS: dict[str, tuple[list[float], list[float]]] = {
    "lecture k = a0: 1/(s^4 + 2.57 s^3 + 9.68 s^2 + 0.202 s)":
        ([1.0], [1.0, 2.57, 9.68, 0.202, 0.0]),
    "lecture k = a1: s/(s^4 + 2.57 s^3 + 9.68 s^2 + 0.145)":
        ([1.0, 0.0], [1.0, 2.57, 9.68, 0.0, 0.145]),
    "textbook type-1 third order: 1/(s (s+1) (s+2))": ([1.0], [1.0, 3.0, 2.0, 0.0]),
    "textbook lead zero: (s+3)/(s (s+1))": ([1.0, 3.0], [1.0, 1.0, 0.0]),
}


def median_ms(function: Callable[[], object], times: list[float]) -> None:
    clear_cache()  # every timed call computes its event gains, poles and zeros afresh,
    clear_rules_cache()  # and Evans' rules behind the gains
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


def random_systems(rng: np.random.Generator) -> list[tuple[list[float], list[float]]]:
    """Loops with 1-5 poles and 0 to (poles - 1) zeros, real or in conjugate pairs."""

    def roots(count: int) -> list[complex]:
        out: list[complex] = []
        while len(out) < count:
            magnitude = 10.0 ** rng.uniform(-1, 1)
            if count - len(out) >= 2 and rng.random() < 0.5:
                angle = rng.uniform(0.2, np.pi - 0.2) * rng.choice([-1, 1]) / 2 + np.pi / 2
                pair = magnitude * np.exp(1j * (np.pi - angle)) if rng.random() < 0.8 else \
                    magnitude * np.exp(1j * angle / 3)
                out += [pair, np.conj(pair)]
            else:
                out.append(magnitude * rng.choice([-1.0, -1.0, 1.0]))
        return out

    systems = []
    while len(systems) < RANDOM_SYSTEMS:
        poles = roots(int(rng.integers(1, 6)))
        zeros = roots(int(rng.integers(0, len(poles))))
        den = [float(c) for c in np.real(np.poly(poles))]
        num = [float(c) for c in float(rng.choice([1.0, 2.5, 0.4])) * np.atleast_1d(np.real(np.poly(zeros)))]
        systems.append((num, den))
    return systems


def compare_random() -> None:
    print()
    print(f"{RANDOM_SYSTEMS} random systems (seed {SEED}), median of {RANDOM_REPETITIONS} "
          "interleaved runs each")
    print(f"  {'#':>2s} {'poles':>5s} {'zeros':>5s} {'ours ms':>8s} {'control ms':>10s} {'ratio':>6s} "
          f"{'our max step':>12s} {'reach':>6s}")
    ratios = []
    for index, (num, den) in enumerate(random_systems(np.random.default_rng(SEED))):
        loop = OpenLoop.from_coeffs(num=num, den=den)
        system = control.tf(num, den)
        positive, negative = root_locus_map(loop, +1), root_locus_map(loop, -1)
        control.root_locus_map(system)
        ours: list[float] = []
        theirs: list[float] = []
        for _ in range(RANDOM_REPETITIONS):
            median_ms(lambda: (root_locus_map(loop, +1), root_locus_map(loop, -1)), ours)
            median_ms(lambda: control.root_locus_map(system), theirs)
        ratio = statistics.median(ours) / statistics.median(theirs)
        ratios.append(ratio)
        print(f"  {index:2d} {len(den) - 1:5d} {len(num) - 1:5d} {statistics.median(ours):8.2f} "
              f"{statistics.median(theirs):10.2f} {ratio:6.2f} "
              f"{max(positive.max_step, negative.max_step):12.4f} "
              f"{min(positive.reach, negative.reach):6.1f}")
    print(f"  ratio ours(both signs) / python-control(one call): median {statistics.median(ratios):.2f}, "
          f"worst {max(ratios):.2f}")


def load() -> str:
    """The 1, 5 and 15 minute load averages, printed with the figures they affect."""
    return "load average %.1f %.1f %.1f" % os.getloadavg()


if __name__ == "__main__":
    print(f"start: {load()}")
    main()
    compare_random()
    print(f"end: {load()}")
