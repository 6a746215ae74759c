"""Benchmark: Evans' rules of exact (rational) loops against the same loops in floating point.

Run with ``.venv/bin/python bench/evans.py``. It builds a fixed set of random loops (seed 14,
degrees 2 to 6 of d(s), small integer coefficients, deg n < deg d), and for each loop times
every rule that needs roots (poles, zeros, breakaway points, imaginary-axis crossings,
departure and arrival angles, event gains of both signs) and the conversion of every root and
gain to a number, on the exact loop and on the same loop with float coefficients, seven runs
each way; the best run counts, both ways alike (with three, the ratio of one loop moved by half
from run to run). sympy's cache and the caches of isolated and
remembered roots (:func:`rootlocus.exactroots.clear_cache`) are cleared before each exact run, and the rules
that :func:`rootlocus.evans.evans_rules` remembers before every run, so no run profits from an
earlier one. Times are the CPU time of this process (``time.process_time``), so that other work
on a shared machine does not count, with the garbage collector off while timing, as ``timeit``
does.
It prints, per degree, the median and the worst ratio exact/float, and the loop that was worst.
It measures, it asserts nothing.
"""

from __future__ import annotations

import gc
import random
import statistics
import time

import flint
import sympy
from sympy.core.cache import clear_cache

import rootlocus
from rootlocus import OpenLoop
from rootlocus.approx import numeric
from rootlocus.evans import clear_rules_cache, evans_rules
from rootlocus.exactroots import clear_cache as clear_root_cache

SEED = 14
LOOPS_PER_DEGREE = 24
RUNS = 7  # each loop is timed this many times, exact and float alike; the best run counts
DEGREES = range(2, 7)


def random_loops(degree: int, rng: random.Random) -> list[tuple[list[int], list[int]]]:
    """Loops with integer coefficients in [-9, 9], monic d of ``degree``, 0 <= deg n < degree."""
    loops = []
    while len(loops) < LOOPS_PER_DEGREE:
        den = [1] + [rng.randint(-9, 9) for _ in range(degree)]
        zeros = rng.randint(0, degree - 1)
        num = [rng.choice([1, 2, 3, -1])] + [rng.randint(-9, 9) for _ in range(zeros)]
        try:
            OpenLoop.from_coeffs(num=num, den=den)
        except rootlocus.errors.RootLocusError:
            continue
        loops.append((num, den))
    return loops


def work(loop: OpenLoop) -> None:
    """Everything that needs roots, as a lesson would ask for it."""
    rules = evans_rules(loop)
    roots = rules.poles + rules.zeros + rules.fixed_roots
    roots += tuple(p.s for p in rules.breakaway_points)
    [numeric(r) for r in roots]
    [numeric(p.gain) for p in rules.breakaway_points]
    [(numeric(c.omega), numeric(c.gain)) for c in rules.imaginary_axis_crossings]
    for sign in (+1, -1):
        rules.real_axis_segments(sign)
        rules.departure_angles(sign)
        rules.arrival_angles(sign)
        rules.event_gains(sign)


def seconds(loop: OpenLoop, exact: bool) -> float:
    clear_rules_cache()  # evans_rules remembers loops: every run computes the rules afresh
    if exact:
        clear_cache()
        clear_root_cache()
    gc.disable()  # as timeit does: a collection triggered by earlier garbage is not this loop's
    try:
        start = time.process_time()
        work(loop)
        return time.process_time() - start
    finally:
        gc.enable()


def main() -> None:
    rng = random.Random(SEED)
    print(f"Evans' rules, exact / float, {LOOPS_PER_DEGREE} random loops per degree (seed {SEED}), "
          f"sympy {sympy.__version__}, python-flint {flint.__version__}, caches cleared before "
          f"every exact run, best of {RUNS} runs each way, CPU time")
    print(f"{'deg d':>5} {'exact median ms':>16} {'float median ms':>16} {'median ratio':>13} "
          f"{'worst ratio':>12} {'worst exact ms':>15}  worst loop")
    for degree in DEGREES:
        ratios, exact_ms, float_ms = [], [], []
        worst = (0.0, None, 0.0)
        for num, den in random_loops(degree, rng):
            exact_loop = OpenLoop.from_coeffs(num=num, den=den)
            float_loop = OpenLoop.from_coeffs(num=[float(c) for c in num],
                                              den=[float(c) for c in den])
            seconds(float_loop, exact=False)  # warm numpy's first call for this shape
            exact_s = min(seconds(exact_loop, exact=True) for _ in range(RUNS))
            float_s = min(seconds(float_loop, exact=False) for _ in range(RUNS))
            ratio = exact_s / float_s
            ratios.append(ratio)
            exact_ms.append(1e3 * exact_s)
            float_ms.append(1e3 * float_s)
            if ratio > worst[0]:
                worst = (ratio, (num, den), 1e3 * exact_s)
        print(f"{degree:5d} {statistics.median(exact_ms):16.1f} {statistics.median(float_ms):16.1f} "
              f"{statistics.median(ratios):13.2f} {worst[0]:12.2f} {worst[2]:15.1f}  "
              f"num={worst[1][0]} den={worst[1][1]}")


if __name__ == "__main__":
    main()
