"""Tests of rootlocus.locus: the adaptive numeric root locus.

Oracles: the characteristic equation itself (every point must solve it), Evans' event gains
(every one must be sampled), the lecture's j-omega crossing from the Routh criterion, and
python-control's root_locus_map at our gains as an independent cross-check.
"""

from __future__ import annotations

import re

import control
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from rootlocus import OpenLoop, root_locus_map, s
from rootlocus.errors import DegenerateLocusError, InvalidGainsError, LocusSignError
from rootlocus.evans import evans_rules
from rootlocus.locus import (
    MAX_GAINS,
    REACH_FACTOR,
    S_REF_FACTOR,
    STEP_BOUND,
    LocusData,
    _trace,
    relative_steps,
)

# Lecture: Delta_Lon(s) = s^4 + 2.57 s^3 + 9.68 s^2 + 0.202 s + 0.145, split for k = a0 and a1.
A3, A2, A1, A0 = 2.57, 9.68, 0.202, 0.145
LECTURE_A0 = OpenLoop.from_coeffs(num=[1.0], den=[1.0, A3, A2, A1, 0.0])
LECTURE_A1 = OpenLoop.from_coeffs(num=[1.0, 0.0], den=[1.0, A3, A2, 0.0, A0])

SYSTEMS = {
    "lecture k=a0": LECTURE_A0,
    "lecture k=a1": LECTURE_A1,
    "1/(s(s+1)(s+2))": OpenLoop(num=1, den=s * (s + 1) * (s + 2)),
    "(s+3)/(s(s+1))": OpenLoop(num=s + 3, den=s * (s + 1)),
    "q = n: (s+1)(s+3)/(s(s+2))": OpenLoop(num=(s + 1) * (s + 3), den=s * (s + 2)),
    "zero at origin: s/(s^2+2s+5)": OpenLoop(num=s, den=s**2 + 2 * s + 5),
    "fixed root: (s+1)/((s+1)(s+2)(s+4))": OpenLoop(num=s + 1, den=(s + 1) * (s + 2) * (s + 4)),
    "double pole at origin: 1/(s^2(s+1))": OpenLoop(num=1, den=s**2 * (s + 1)),
}
CASES = [(name, sign) for name in SYSTEMS for sign in (+1, -1)]


@pytest.fixture(scope="module")
def loci() -> dict[tuple[str, int], LocusData]:
    return {(name, sign): root_locus_map(SYSTEMS[name], sign) for name, sign in CASES}


def relative_residuals(data: LocusData) -> np.ndarray:
    """|d(s) + K n(s)| / sum_i |c_i| |s|^i at every finite root."""
    den = data.openloop.den_array
    num = np.zeros_like(den)
    num[den.size - data.openloop.num_array.size:] = data.openloop.num_array
    out = []
    for gain, row in zip(data.gains, data.roots):
        coeffs = den + gain * num
        finite = row[np.isfinite(row)]
        value = np.abs(np.polyval(coeffs, finite))
        size = np.polyval(np.abs(coeffs), np.abs(finite))
        out.append(value / np.maximum(size, np.finfo(float).tiny))
    return np.concatenate(out)


def largest_magnitude(loop: OpenLoop) -> float:
    magnitudes = np.abs(np.concatenate([np.roots(loop.den_array), np.roots(loop.num_array)]))
    return float(magnitudes.max())


def smallest_nonzero_magnitude(loop: OpenLoop) -> float:
    magnitudes = np.abs(np.concatenate([np.roots(loop.den_array), np.roots(loop.num_array)]))
    return float(magnitudes[magnitudes > 1e-12].min())


def check_locus(data: LocusData, loop: OpenLoop, sign: int) -> None:
    """Every property root_locus_map promises for adaptively chosen gains."""
    gains, roots = data.gains, data.roots
    assert gains[0] == 0.0 and np.all(sign * gains >= 0)
    assert np.all(np.diff(np.abs(gains)) > 0)
    assert 2 <= gains.size <= MAX_GAINS
    assert roots.shape == (gains.size, loop.order)
    # every point solves d(s) + K n(s) = 0
    assert relative_residuals(data).max() < 1e-9
    # every event gain of this sign is sampled exactly
    # (exact loops are traced with the event gains of their float coefficients, which agree
    # with the exact ones to double precision)
    events = evans_rules(loop).event_gains(sign)
    assert set(data.event_gains) <= set(gains.tolist())
    assert len(events) == len(data.event_gains)
    assert np.allclose(sorted(events), sorted(data.event_gains), rtol=1e-12, atol=0)
    # 5 % relative steps along every branch (steps beyond the reach radius at both ends, which
    # only occur next to an escape to infinity, are out of view and not counted)
    scale = largest_magnitude(loop)
    s_ref = S_REF_FACTOR * smallest_nonzero_magnitude(loop)
    assert data.s_ref == pytest.approx(s_ref)
    steps = relative_steps(roots, s_ref)
    far = REACH_FACTOR * scale
    beyond = (np.abs(roots[:-1]) >= far) & (np.abs(roots[1:]) >= far)
    counted = np.where(beyond, 0.0, np.nan_to_num(steps, nan=0.0))
    assert counted.max() <= STEP_BOUND
    assert data.resolved and data.max_step == pytest.approx(counted.max())
    # the branches that go to infinity reach 10 x the largest pole or zero magnitude
    to_infinity = loop.relative_degree
    with np.errstate(invalid="ignore"):
        reach = np.nanmax(np.where(np.isfinite(roots), np.abs(roots), np.nan), axis=0)
    escapes = np.isinf(roots).any(axis=0)
    assert np.sum((reach >= far) | escapes) >= to_infinity
    # branch continuity: keeping the columns is an optimal assignment from row to row
    for before, after in zip(roots[:-1], roots[1:]):
        if not (np.isfinite(before).all() and np.isfinite(after).all()):
            continue
        cost = np.abs(before[:, None] - after[None, :]) ** 2
        rows, cols = linear_sum_assignment(cost)
        assert np.trace(cost) <= cost[rows, cols].sum() * (1 + 1e-9) + 1e-300


@pytest.mark.parametrize(("name", "sign"), CASES)
def test_locus_properties(loci: dict[tuple[str, int], LocusData], name: str, sign: int) -> None:
    check_locus(loci[name, sign], SYSTEMS[name], sign)


@pytest.mark.parametrize(("name", "sign"), CASES)
def test_python_control_agrees_at_our_gains(loci: dict[tuple[str, int], LocusData], name: str,
                                            sign: int) -> None:
    data = loci[name, sign]
    finite_rows = np.isfinite(data.roots).all(axis=1)
    gains = data.gains[finite_rows][::7]
    theirs = control.root_locus_map(SYSTEMS[name].to_control(), gains=gains).loci
    ours = data.roots[finite_rows][::7]
    for mine, other in zip(ours, theirs):
        cost = np.abs(mine[:, None] - other[None, :])
        rows, cols = linear_sum_assignment(cost)
        tolerance = 1e-6 * np.maximum(np.abs(mine[rows]), data.s_ref) + 1e-7
        assert np.all(cost[rows, cols] <= tolerance)


def test_lecture_a0_crossing_is_sampled_at_the_routh_frequency() -> None:
    # Routh on s^4 + a3 s^3 + a2 s^2 + a1 s + K: the roots reach the j-omega axis at
    # omega^2 = a1/a3, K = omega^2 (a2 - omega^2).
    omega = np.sqrt(A1 / A3)
    gain = omega**2 * (A2 - omega**2)
    data = root_locus_map(LECTURE_A0)
    crossing = data.gains[np.argmin(np.abs(data.gains - gain))]
    assert crossing == pytest.approx(gain, rel=1e-9)
    row = data.roots[data.gains == crossing][0]
    on_axis = row[np.abs(row.real) < 1e-9 * omega]
    assert np.sort(on_axis.imag) == pytest.approx([-omega, omega], rel=1e-7)
    assert omega == pytest.approx(0.28, abs=0.005) and gain == pytest.approx(0.755, abs=0.001)


def test_lecture_loci_resolve_both_scales() -> None:
    # the phugoid arcs (|s| ~ 0.1) are resolved as finely as the short period (|s| ~ 3)
    data = root_locus_map(LECTURE_A0)
    near = np.abs(data.roots) < 0.3
    steps = relative_steps(data.roots, data.s_ref)
    small = near[:-1] & near[1:]
    assert small.sum() > 100
    assert np.nanmax(np.where(small, steps, np.nan)) <= STEP_BOUND
    # python-control's default map leaves the phugoid at chords far coarser than that
    theirs = control.root_locus_map(LECTURE_A0.to_control())
    their_steps = relative_steps(theirs.loci, data.s_ref)
    assert np.nanmax(their_steps) > 10 * STEP_BOUND


def test_escape_to_infinity_when_degrees_are_equal() -> None:
    loop = SYSTEMS["q = n: (s+1)(s+3)/(s(s+2))"]
    data = root_locus_map(loop, sign=-1)
    escape = -loop.den_array[0] / loop.num_array[0]
    row = np.flatnonzero(data.gains == escape)
    assert row.size == 1
    at_escape = data.roots[row[0]]
    assert np.isinf(at_escape).sum() == 1
    # the finite root solves the reduced (degree-dropped) polynomial d + K n = -2 s - 3
    assert at_escape[np.isfinite(at_escape)] == pytest.approx([-1.5])
    column = np.flatnonzero(np.isinf(at_escape))[0]
    far = REACH_FACTOR * largest_magnitude(loop)
    neighbours = data.roots[[row[0] - 1, row[0] + 1], column]
    assert np.all(np.abs(neighbours) >= far)
    # and the positive locus of the same loop has no escape
    assert np.isfinite(root_locus_map(loop, sign=+1).roots).all()


def test_hand_made_events_are_sampled_exactly() -> None:
    events = (0.0123456789, 0.5, 7.25)
    data = _trace(SYSTEMS["1/(s(s+1)(s+2))"], +1, events)
    assert set(events) <= set(data.gains.tolist())
    negative = _trace(SYSTEMS["1/(s(s+1)(s+2))"], -1, (-0.3, 0.5))
    assert -0.3 in negative.gains.tolist() and 0.5 not in negative.gains.tolist()
    assert negative.event_gains == (-0.3,)


def test_budget_shortfall_is_reported() -> None:
    data = _trace(LECTURE_A0, +1, evans_rules(LECTURE_A0).event_gains(+1), max_gains=60)
    assert data.gains.size <= 60
    assert not data.resolved and data.max_step > STEP_BOUND


def test_explicit_gains_are_used_exactly() -> None:
    gains = [0.0, 0.1, 0.7546, 3.0, 40.0]
    data = root_locus_map(LECTURE_A0, gains=gains)
    assert data.gains.tolist() == gains
    assert relative_residuals(data).max() < 1e-9
    negative = root_locus_map(LECTURE_A1, sign=-1, gains=np.array([-0.5, -2.0]))
    assert negative.gains.tolist() == [-0.5, -2.0] and negative.sign == -1
    assert not data.gains.flags.writeable and not data.roots.flags.writeable


@pytest.mark.parametrize(("gains", "sign", "words"), [
    ([0.0, -1.0], +1, "sign=-1"),
    ([0.0, 1.0], -1, "sign=+1"),
    ([0.0, np.inf], +1, "finite"),
    ([0.0, np.nan], +1, "finite"),
    ([], +1, "at least 1"),
    ([[0.0, 1.0]], +1, "one flat list"),
    ([[0.0, 1.0], [2.0]], +1, "one flat list"),
    (2.0, +1, "a list or 1-D array"),
    ([2.0, 1.0], +1, "ordered"),
    (["a"], +1, "strings are never parsed"),
    ([0.0, "1"], +1, "the string '1'"),
    ([False, True], +1, "booleans"),
    ([0.0, 1j], +1, "not real"),
])
def test_bad_gains_are_refused(gains: list, sign: int, words: str) -> None:
    with pytest.raises(InvalidGainsError, match=re.escape(words)):
        root_locus_map(LECTURE_A0, sign=sign, gains=gains)


@pytest.mark.parametrize("sign", [0, 2, True, 1.5])
def test_bad_sign_is_refused(sign: object) -> None:
    with pytest.raises(LocusSignError, match="sign"):
        root_locus_map(LECTURE_A0, sign=sign)  # type: ignore[arg-type]


def test_proportional_numerator_and_denominator_are_refused() -> None:
    with pytest.raises(DegenerateLocusError, match="constant multiple"):
        root_locus_map(OpenLoop(num=s + 1, den=2 * s + 2))


def test_negative_gains_are_all_nonpositive() -> None:
    data = root_locus_map(LECTURE_A1, sign=-1)
    assert data.sign == -1 and np.all(data.gains <= 0) and data.gains[0] == 0.0


def test_inputs_are_not_mutated() -> None:
    gains = np.array([0.0, 1.0, 2.0])
    root_locus_map(LECTURE_A0, gains=gains)
    assert gains.tolist() == [0.0, 1.0, 2.0] and gains.flags.writeable


# --- random systems ---------------------------------------------------------------------

magnitude = st.floats(min_value=0.05, max_value=5.0)
angle = st.floats(min_value=0.2, max_value=2.9)


@st.composite
def root_sets(draw: st.DrawFn, max_size: int) -> list[complex]:
    roots: list[complex] = []
    while len(roots) < max_size and draw(st.booleans()):
        r, side = draw(magnitude), draw(st.sampled_from([-1.0, 1.0, -1.0]))
        if len(roots) + 2 <= max_size and draw(st.booleans()):
            theta = draw(angle)
            pair = side * r * np.exp(1j * theta / 2) if side > 0 else -r * np.exp(1j * (theta / 2))
            roots += [complex(pair), complex(pair).conjugate()]
        else:
            roots.append(side * r)
    return roots


@st.composite
def open_loops(draw: st.DrawFn) -> OpenLoop:
    poles = draw(root_sets(5))
    if not poles:
        poles = [draw(magnitude) * draw(st.sampled_from([-1.0, 1.0]))]
    zeros = draw(root_sets(len(poles)))
    gain = draw(st.sampled_from([1.0, 2.5, -0.7]))
    den = np.real(np.poly(poles)) if poles else np.array([1.0])
    num = gain * (np.real(np.poly(zeros)) if zeros else np.array([1.0]))
    # d(s) a constant multiple of n(s) has no locus (refused, tested above)
    assume(not (num.size == den.size and np.allclose(den, num / gain, rtol=1e-12, atol=0)))
    return OpenLoop.from_coeffs(num=list(num), den=list(den))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(loop=open_loops(), sign=st.sampled_from([+1, -1]))
def test_random_systems(loop: OpenLoop, sign: int) -> None:
    check_locus(root_locus_map(loop, sign), loop, sign)


def test_both_signs_share_read_only_poles_and_clear_cache_forgets_them() -> None:
    from rootlocus.locus import clear_cache

    loop = OpenLoop.from_coeffs(num=[1.0, 0.0], den=[1.0, 2.57, 9.68, 0.0, 0.145])
    positive, negative = root_locus_map(loop, +1), root_locus_map(loop, -1)
    assert positive.poles is negative.poles and not positive.poles.flags.writeable
    clear_cache()
    assert root_locus_map(loop, +1).poles is not positive.poles


def test_an_escape_gain_reported_by_the_rules_is_sampled_once() -> None:
    # Evans' rules give this loop's escape gain 1/0.7 one rounding away from den[0]/num[0]
    loop = OpenLoop.from_coeffs(num=[-0.7, -0.9770330030079205, -0.39375000000000004],
                                den=[1.0, 1.316373842835596, 0.5625])
    data = root_locus_map(loop, +1)
    near_escape = [k for k in data.event_gains if abs(k - 1 / 0.7) < 1e-9]
    assert len(near_escape) == 1
    check_locus(data, loop, +1)
