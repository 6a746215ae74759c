"""Loops whose roots lie at scales far apart: their roots keep their digits (each group found at
its own scale), and their time responses are right or refused by name, never silently wrong."""

from __future__ import annotations

import math
import random

import mpmath
import numpy as np
import pytest

from rootlocus import OpenLoop, doubles
from rootlocus.closedloop import closed_loop_responses
from rootlocus.errors import LocusRangeError
from rootlocus.partialfractions import group_fractions
from rootlocus.rootscales import graded_roots, newton_polygon, root_groups

from tests.lib.response_oracle import exact_roots, natural_size, response

# ------------------------------------------------------------- roots at their own scales


def graded_polynomial(rng: random.Random) -> tuple[np.ndarray, list]:
    """A monic polynomial of degree 2 to 7 with real roots and conjugate pairs whose sizes
    spread over up to 300 decades, as doubles, and its roots from mpmath."""
    degree, spread = rng.randint(2, 7), rng.choice([10, 30, 100, 300])
    roots: list = []
    while len(roots) < degree:
        size = 10 ** rng.uniform(-spread / 2, spread / 2)
        if rng.random() < 0.5 and len(roots) <= degree - 2:
            angle = rng.uniform(0.05, 3.1)
            pair = mpmath.mpc(size * math.cos(angle), size * math.sin(angle))
            roots += [pair, mpmath.conj(pair)]
        else:
            roots.append(mpmath.mpf(rng.choice([-1, 1]) * size))
    coefficients = [mpmath.mpf(1)]
    for root in roots:
        coefficients = [a - root * b for a, b in zip(coefficients + [0], [0] + coefficients)]
    return np.array([float(mpmath.re(c)) for c in coefficients]), roots


def seeded_graded_polynomials(count: int) -> list[np.ndarray]:
    rng, found = random.Random(20261218), []
    while len(found) < count:
        coefficients, _ = graded_polynomial(rng)
        if np.all(np.isfinite(coefficients)) and np.all(coefficients != 0) and (
                np.abs(coefficients).max() < 1e300):
            found.append(coefficients)
    return found


@pytest.mark.parametrize("coefficients", seeded_graded_polynomials(60), ids=lambda c: f"deg{c.size - 1}")
def test_every_root_of_a_graded_polynomial_keeps_its_digits(coefficients):
    with mpmath.workdps(700):
        truth = exact_roots([mpmath.mpf(c) for c in coefficients])
    if truth is None:
        pytest.skip("roots too close for the oracle to tell apart")
    found = doubles.roots(coefficients, "p(s)")
    for root in truth:
        nearest = min(abs(mpmath.mpc(complex(f)) - root) for f in found)
        assert nearest <= 1e-9 * abs(root)


def test_the_small_roots_beside_a_huge_one_are_not_zero():
    assert np.roots([1.0, 1e290, 0.0, 3e284])[1:].tolist() == [0.0, 0.0]   # numpy: no digit
    small = sorted(doubles.roots(np.array([1.0, 1e290, 0.0, 3e284]), "d(s)"), key=abs)[:2]
    assert [complex(r) for r in small] == pytest.approx([-1j * math.sqrt(3e-6), 1j * math.sqrt(3e-6)],
                                                        rel=1e-14)


def test_the_newton_polygon_gives_the_sizes_and_counts_of_the_roots():
    sizes = newton_polygon(np.poly([-1.0, -1e10, -1e20]))
    assert [count for _, count in sizes] == [1, 1, 1]
    assert [math.exp(size) for size, _ in sizes] == pytest.approx([1.0, 1e10, 1e20], rel=1e-9)
    assert [count for _, count in root_groups(np.array([1.0, 3.0, 2.0]))] == [2]    # one group


def test_a_polynomial_of_one_group_gets_numpys_roots_unchanged():
    coefficients = np.array([1.0, 2.57, 9.68, 0.202, 0.145])          # the lecture's quartic
    assert graded_roots(coefficients).tolist() == np.roots(coefficients).tolist()


def test_group_fractions_sum_to_the_transfer_function():
    roots = np.array([-1.0, -1.0 + 1e-9, -2e100, -1e100])                # a near-double slow pair
    numerator = np.concatenate([[0.0], np.poly([-3.0, -1e99, 5e99]).real])
    groups = root_groups(np.poly(roots).real / 1e200)
    fractions = group_fractions(numerator, roots, groups)
    with mpmath.workdps(60):
        for point in (0.3 + 0.7j, -7.0, 2e99j):
            whole = (mpmath.polyval([mpmath.mpf(c) for c in numerator], point)
                     / mpmath.fprod(point - mpmath.mpf(r) for r in roots))
            parts = sum(f.sign * mpmath.e ** f.log_gain
                        * mpmath.polyval([mpmath.mpf(c) for c in f.numerator], point / mpmath.e ** f.log_scale)
                        / mpmath.polyval([mpmath.mpf(c) for c in f.denominator], point / mpmath.e ** f.log_scale)
                        for f in fractions)
            assert abs(parts - whole) <= 1e-9 * abs(whole)


# ------------------------------------------------------------- responses of stiff loops


def test_step_response_beside_a_root_of_1e308_is_the_ramp_it_is():
    loop = OpenLoop.from_coeffs(num=[1e308], den=[1.0, 1e308, 1e308])   # k = -1: s**2 + 1e308 s
    times = np.linspace(0.0, 2.0, 5)
    outputs = closed_loop_responses(loop, [-1.0], times, kind="step").outputs[0]
    assert outputs == pytest.approx(-times, abs=1e-12)


def test_free_response_keeps_a_slow_oscillation_beside_a_mode_of_1e290():
    loop = OpenLoop.from_coeffs(num=[1.0], den=[1.0, 1.2e290, 0.0, 3.3e284])   # k = 0 closes it
    times = np.linspace(0.0, 161.0, 3)
    outputs = closed_loop_responses(loop, [0.0], times).outputs[0]
    omega = math.sqrt(3.3e284 / 1.2e290)
    assert outputs == pytest.approx(np.cos(omega * times), abs=1e-9)


def test_step_response_of_a_near_double_slow_root_beside_a_fast_one():
    slow = np.polymul([1.0, 1.0], [1.0, 1.0 + 1e-9])
    den = np.polymul(slow, [1.0, 1e200])
    loop = OpenLoop.from_coeffs(num=[1e200], den=den - [0, 0, 0, 1e200])       # k = 1 closes it
    times = np.linspace(0.0, 8.0, 9)
    outputs = closed_loop_responses(loop, [1.0], times, kind="step").outputs[0]
    truth = [1 - (1 + t) * math.exp(-t) for t in times]   # the step of 1/(s + 1)**2, its limit
    assert outputs == pytest.approx(truth, abs=1e-7)


def test_a_stiff_loop_with_a_mode_at_the_end_of_the_doubles_is_refused_by_name():
    # d + k n = s**3 - 7.6e215 s + 4.3e-102: roots +-8.7e107 and 5.6e-318 (a subnormal)
    loop = OpenLoop.from_coeffs(num=[8.811740867384311e207, -4.953429710004978e-110],
                                den=[1.0, 0.0, 5.25745881523287e-206, -5.25745881523287e-206])
    with pytest.raises(LocusRangeError, match="stiff .* below the normal doubles"):
        closed_loop_responses(loop, [-86415586.63521266], np.linspace(0.0, 4.1e-4, 3), kind="step")


def test_a_near_double_slow_root_a_direct_term_and_a_fast_root_are_right_or_refused():
    slow = np.polymul([1.0, 1.0], [1.0, 1.0 + 1e-6])
    den = np.polymul(slow, [1.0, 1e30])
    loop = OpenLoop.from_coeffs(num=den + [0.0, 0.0, 1.0, 0.0], den=den)   # n and d of one degree
    times = np.linspace(0.0, 5.0, 6)
    try:
        got = closed_loop_responses(loop, [1.0], times, kind="step").outputs[0]
    except LocusRangeError as error:
        assert "cannot be computed within double precision" in str(error)
        return
    want = response(list(den), list(den + [0.0, 0.0, 1.0, 0.0]), 1.0, times, "step")
    assert want is not None
    assert max(abs(mpmath.mpf(float(g)) - w) for g, w in zip(got, want)) <= 1e-6


def random_loop(rng: random.Random):
    degree = rng.randint(1, 4)
    base, spread = 10.0 ** rng.uniform(-300, 300), rng.choice([0, 5, 50, 300])
    den = [1.0] + [rng.choice([1, -1, 1, 1]) * base * 10 ** rng.uniform(-spread, spread)
                   if rng.random() > 0.15 else 0.0 for _ in range(degree)]
    num = [rng.choice([1, -1]) * 10.0 ** rng.uniform(-300, 300) for _ in range(rng.randint(1, degree + 1))]
    gain = rng.choice([1, -1]) * 10.0 ** rng.uniform(-10, 10)
    times = np.linspace(0.0, 10.0 ** rng.uniform(-6, 3), rng.choice([3, 7]))
    return den, num, gain, times, rng.choice(["initial", "step"])


def seeded_loops(count: int) -> list:
    rng = random.Random(181226)
    return [random_loop(rng) for _ in range(count)]


@pytest.mark.parametrize("case", seeded_loops(80), ids=lambda c: f"{c[4]}-deg{len(c[0]) - 1}")
def test_responses_of_loops_at_every_scale_are_right_or_refused(case):
    den, num, gain, times, kind = case
    if not all(math.isfinite(c) for c in den + num):
        pytest.skip("a coefficient overflowed when drawn")
    try:
        got = closed_loop_responses(OpenLoop.from_coeffs(num=num, den=den), [gain], times,
                                    kind=kind).outputs[0]
    except LocusRangeError:
        return                                       # refused by name: allowed
    closed = np.polyadd(den, gain * np.asarray(num))
    roots = graded_roots(closed / np.abs(closed).max())
    if np.abs(roots.imag).max() * times[-1] > 1e8:
        pytest.skip("an oscillation whose phase at these times no double resolves")
    want = response(den, num, gain, times, kind)
    if want is None:
        pytest.skip("roots too close for the oracle")
    size = natural_size(den, num, gain, want, kind)
    if size > 1e300:
        pytest.skip("the response leaves the doubles (the library names it when it does)")
    error = max(abs(mpmath.mpf(float(g)) - w) for g, w in zip(got, want))
    assert error <= 1e-6 * size or error < 1e-300
