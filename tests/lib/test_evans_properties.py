"""Property tests of Evans' rules on random loops, and python-control as an independent check."""

from __future__ import annotations

import control
import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from rootlocus.approx import numeric
from rootlocus.evans import evans_rules
from rootlocus.openloop import OpenLoop

quarter = st.integers(-16, 16).map(lambda i: i / 4)
positive_quarter = st.integers(1, 12).map(lambda i: i / 4)
root_group = st.one_of(
    quarter.map(lambda r: [complex(r)]),
    st.tuples(quarter, positive_quarter).map(lambda ab: [complex(*ab), complex(ab[0], -ab[1])]),
)


@st.composite
def float_loops(draw: st.DrawFn) -> OpenLoop:
    poles: list[complex] = sum(draw(st.lists(root_group, min_size=1, max_size=3)), [])
    zeros: list[complex] = []
    for group in draw(st.lists(root_group, max_size=2)):
        if len(zeros) + len(group) <= len(poles):
            zeros += group
    gain = draw(st.sampled_from([1.0, 2.5, -0.5, -3.0]))
    den = np.real(np.poly(poles)) if poles else np.array([1.0])
    num = gain * (np.real(np.poly(zeros)) if zeros else np.array([1.0]))
    # d(s) a constant multiple of n(s) has no locus (refused, tested in test_edges)
    assume(not (num.size == den.size and np.allclose(den, num / gain, rtol=1e-12, atol=0)))
    return OpenLoop.from_coeffs(num=list(num), den=list(den))


def closed_loop(loop: OpenLoop, gain: float) -> np.ndarray:
    return np.polyadd(loop.den_array, gain * loop.num_array)


def near_any(point: complex, others: np.ndarray, tol: float) -> bool:
    return bool(others.size) and bool(np.min(np.abs(others - point)) < tol)


def polish(polynomial: np.ndarray, root: complex) -> complex:
    """A few Newton steps: numpy's roots of clustered roots are only good to eps**(1/m)."""
    derivative = np.polyder(polynomial)
    for _ in range(3):
        slope = np.polyval(derivative, root)
        if slope == 0:
            break
        root = root - np.polyval(polynomial, root) / slope
    return complex(root)


fast = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@fast
@given(float_loops())
def test_breakaway_points_are_multiple_roots(loop: OpenLoop) -> None:
    for point in evans_rules(loop).breakaway_points:
        polynomial = closed_loop(loop, point.gain)
        assert point.multiplicity >= 2
        for order in range(point.multiplicity):
            derivative = np.polyder(polynomial, order) if order else polynomial
            scale = np.polyval(np.abs(derivative), abs(point.s)) + 1.0
            assert abs(np.polyval(derivative, point.s)) <= 1e-6 * scale


@fast
@given(float_loops())
def test_crossings_are_roots_on_the_imaginary_axis(loop: OpenLoop) -> None:
    for crossing in evans_rules(loop).imaginary_axis_crossings:
        assert crossing.omega >= 0 and crossing.gain != 0
        roots = np.roots(closed_loop(loop, crossing.gain))
        assert np.min(np.abs(roots - 1j * crossing.omega)) < 1e-5 * (1 + crossing.omega)


@fast
@given(float_loops())
def test_centroid_is_the_mean_of_poles_minus_zeros(loop: OpenLoop) -> None:
    rules = evans_rules(loop)
    if rules.branches_to_infinity == 0:
        assert rules.asymptotes(+1).centroid is None
        return
    poles, zeros = np.roots(loop.den_array), np.roots(loop.num_array)
    expected = (np.sum(poles) - np.sum(zeros)).real / rules.branches_to_infinity
    assert float(rules.asymptotes(-1).centroid) == pytest.approx(expected, abs=1e-9)


@fast
@given(float_loops(), st.floats(0.01, 100.0), st.sampled_from([1, -1]))
def test_gain_and_angle_at_closed_loop_roots(loop: OpenLoop, magnitude: float, sign: int) -> None:
    rules = evans_rules(loop)
    gain = sign * magnitude
    poles, zeros = np.roots(loop.den_array), np.roots(loop.num_array)
    polynomial = closed_loop(loop, gain)
    for root in np.roots(polynomial):
        if near_any(root, zeros, 1e-3) or near_any(root, poles, 1e-3):
            continue  # fixed roots and roots about to reach a zero
        root = polish(polynomial, root)
        assert rules.gain_at(root) == pytest.approx(gain, rel=1e-6)
        if abs(root.imag) > 1e-3:
            assert rules.angle_criterion(root, sign, tol=1e-5)
            assert not rules.angle_criterion(root, -sign, tol=1e-5)


@fast
@given(float_loops())
def test_event_gains_are_sorted_of_one_sign_and_explained(loop: OpenLoop) -> None:
    rules = evans_rules(loop)
    explained = [p.gain for p in rules.breakaway_points] + \
        [c.gain for c in rules.imaginary_axis_crossings]
    if rules.escape_gain is not None:
        explained.append(rules.escape_gain)
    for sign in (1, -1):
        gains = rules.event_gains(sign)
        assert list(gains) == sorted(gains)
        assert all(np.isfinite(g) and g * sign > 0 for g in gains)
        for gain in gains:
            assert min(abs(gain - e) for e in explained) <= 1e-9 * abs(gain)


@st.composite
def exact_loops(draw: st.DrawFn) -> tuple[list[int], list[int]]:
    den = [1] + draw(st.lists(st.integers(-6, 6), min_size=1, max_size=4))
    num = draw(st.lists(st.integers(-4, 4), min_size=1, max_size=len(den)))
    if all(c == 0 for c in num):
        num = [1]
    # d(s) a constant multiple of n(s) has no locus (refused, tested in test_edges)
    loop = OpenLoop.from_coeffs(num=num, den=den)
    assume(loop.num.degree() < loop.den.degree() or not loop.den.rem(loop.num).is_zero)
    return num, den


@settings(max_examples=20, deadline=None)
@given(exact_loops())
def test_exact_and_float_backends_agree(coefficients: tuple[list[int], list[int]]) -> None:
    num, den = coefficients
    exact = evans_rules(OpenLoop.from_coeffs(num=num, den=den))
    floating = evans_rules(OpenLoop.from_coeffs(num=[float(c) for c in num],
                                                den=[float(c) for c in den]))
    assert exact.kind == "exact" and floating.kind == "float"
    for sign in (1, -1):
        assert floating.event_gains(sign) == pytest.approx(exact.event_gains(sign), rel=1e-6,
                                                           abs=1e-9)
        assert _same_segments(floating.real_axis_segments(sign), exact.real_axis_segments(sign))
    # the exact roots, breakaway points and crossings have the float path's values
    for ours, theirs in ((exact.poles, floating.poles), (exact.zeros, floating.zeros)):
        assert _same_roots([complex(numeric(r)) for r in ours], [complex(r) for r in theirs])
    pairs = [(complex(numeric(p.s)), numeric(p.gain)) for p in exact.breakaway_points]
    if all(p.multiplicity == 2 for p in exact.breakaway_points):
        assert len(pairs) == len(floating.breakaway_points)
        for (point, gain), other in zip(pairs, floating.breakaway_points):
            assert gain == pytest.approx(other.gain, rel=1e-6, abs=1e-9)
            assert point == pytest.approx(complex(other.s), rel=1e-5, abs=1e-6)
    if exact.fixed_roots:  # the float path finds common roots to a tolerance only
        return
    crossings = [value for c in exact.imaginary_axis_crossings
                 for value in (numeric(c.omega), numeric(c.gain))]
    assert crossings == pytest.approx([value for c in floating.imaginary_axis_crossings
                                       for value in (c.omega, c.gain)], rel=1e-6, abs=1e-9)


def _same_roots(a: list[complex], b: list[complex], tol: float = 1e-5) -> bool:
    """The same multiset of roots to within ``tol`` (each root of a matched to its own of b).

    Sorting both would not do: roots with equal real parts, exact in one list and a few ulps
    off in the other, sort in different orders.
    """
    rest = list(b)
    for root in a:
        if not rest:
            return False
        nearest = min(range(len(rest)), key=lambda i: abs(rest[i] - root))
        if abs(rest[nearest] - root) > tol * max(1.0, abs(root)):
            return False
        rest.pop(nearest)
    return not rest


def test_same_roots_matches_multisets_not_orders() -> None:
    assert _same_roots([-0.5 - 1j, -0.5 + 0.3j], [-0.4999999999999997 + 0.3j, -0.5 - 1j])
    assert not _same_roots([1j, 1j], [1j, -1j])
    assert not _same_roots([1j], [1j, 2j])


def _same_segments(a: tuple[sympy.Interval, ...], b: tuple[sympy.Interval, ...]) -> bool:
    return len(a) == len(b) and all(
        abs(float(x.start) - float(y.start)) < 1e-6 if x.start.is_finite else x.start == y.start
        for x, y in zip(a, b)) and all(
        abs(float(x.end) - float(y.end)) < 1e-6 if x.end.is_finite else x.end == y.end
        for x, y in zip(a, b))


# ---------------------------------------------------------------------------- python-control
@settings(max_examples=30, deadline=None)
@given(float_loops())
def test_poles_and_zeros_match_python_control(loop: OpenLoop) -> None:
    rules = evans_rules(loop)
    system = loop.to_control()
    for ours, theirs in ((rules.poles, system.poles()), (rules.zeros, system.zeros())):
        ours_sorted = np.sort_complex(np.array(ours, dtype=complex))
        theirs_sorted = np.sort_complex(np.asarray(theirs, dtype=complex))
        assert ours_sorted.shape == theirs_sorted.shape
        # repeated roots are only known to about eps**(1/m); compare as multisets
        for value in ours_sorted:
            assert np.min(np.abs(theirs_sorted - value)) < 1e-3 * (1 + abs(value))


@settings(max_examples=30, deadline=None)
@given(float_loops())
def test_python_control_locus_points_satisfy_our_angle_criterion(loop: OpenLoop) -> None:
    rules = evans_rules(loop)
    gains = np.array([0.3, 1.7, 12.0, -0.4, -2.2])
    if rules.escape_gain is not None:  # there d + k n drops a degree and python-control raises
        gains = gains[np.abs(gains - rules.escape_gain) > 1e-6]
    data = control.root_locus_map(loop.to_control(), gains)
    poles, zeros = np.roots(loop.den_array), np.roots(loop.num_array)
    for gain, roots in zip(data.gains, data.loci):
        for root in roots:
            if abs(root.imag) < 1e-3 or near_any(root, poles, 1e-3) or near_any(root, zeros, 1e-3):
                continue
            assert rules.angle_criterion(root, int(np.sign(gain)), tol=1e-5)
