"""Evans' rules: lecture and textbook oracles, awkward cases, symbolic loops."""

from __future__ import annotations

import numpy as np
import pytest
import sympy

from rootlocus.errors import LocusSignError, SymbolicCoefficientsError, UndefinedGainError
from rootlocus.evans import evans_rules, omega
from rootlocus.openloop import OpenLoop
from rootlocus.symbols import s

R = sympy.Rational
LECTURE_QUARTIC = s**4 + R(257, 100) * s**3 + R(968, 100) * s**2 + R(202, 1000) * s + R(145, 1000)


def a0_loop() -> OpenLoop:
    """k = a0: d = the quartic without its constant term, n = 1."""
    return OpenLoop(num=1, den=LECTURE_QUARTIC - R(145, 1000))


def a1_loop() -> OpenLoop:
    """k = a1: d = the quartic without its s term, n = s."""
    return OpenLoop(num=s, den=LECTURE_QUARTIC - R(202, 1000) * s)


def closed_loop_roots(loop: OpenLoop, gain: float) -> np.ndarray:
    return np.roots(np.polyadd(loop.den_array, gain * loop.num_array))


def wrapped_degrees(angles: tuple[sympy.Expr, ...]) -> set[float]:
    """Angles (degrees) mapped into (-180, 180], to compare with the lecture's +-45 style."""
    return {float(a) - 360 if float(a) > 180 else float(a) for a in angles}


# ---------------------------------------------------------------------------- lecture oracles
def test_a0_asymptotes_and_centroid() -> None:
    rules = evans_rules(a0_loop())
    positive, negative = rules.asymptotes(+1), rules.asymptotes(-1)
    assert positive.count == negative.count == 4
    assert wrapped_degrees(positive.degrees) == {45.0, 135.0, -45.0, -135.0}
    assert wrapped_degrees(negative.degrees) == {0.0, 90.0, 180.0, -90.0}
    assert positive.centroid == negative.centroid == R(-257, 100) / 4
    assert positive.angles == tuple(sorted(positive.angles))
    assert all(0 <= a < 2 * sympy.pi for a in positive.angles + negative.angles)


def test_a1_asymptotes_and_centroid() -> None:
    rules = evans_rules(a1_loop())
    assert wrapped_degrees(rules.asymptotes(+1).degrees) == {60.0, -60.0, 180.0}
    assert wrapped_degrees(rules.asymptotes(-1).degrees) == {0.0, 120.0, -120.0}
    assert rules.asymptotes(+1).centroid == R(-257, 100) / 3


def test_a0_imaginary_axis_crossing_near_lecture_values() -> None:
    loop = a0_loop()
    crossings = [c for c in evans_rules(loop).imaginary_axis_crossings if c.gain > 0]
    assert len(crossings) == 1
    frequency, gain = float(crossings[0].omega), float(crossings[0].gain)
    assert frequency == pytest.approx(0.28, abs=0.005)
    assert gain == pytest.approx(0.755, abs=0.002)
    roots = closed_loop_roots(loop, gain)
    assert np.min(np.abs(roots - 1j * frequency)) < 1e-9
    assert np.min(np.abs(roots + 1j * frequency)) < 1e-9


def test_a0_event_gains_float_and_exact_agree() -> None:
    exact = evans_rules(a0_loop())
    floating = evans_rules(OpenLoop.from_coeffs(num=[1], den=[1, 2.57, 9.68, 0.202, 0]))
    assert floating.kind == "float" and exact.kind == "exact"
    for sign in (+1, -1):
        assert floating.event_gains(sign) == pytest.approx(exact.event_gains(sign), rel=1e-9)


@pytest.mark.parametrize("zeta, natural, zero", [(0.5, 2.0, 1.5), (R(3, 10), 3, 4)])
def test_pitch_rate_loop(zeta: float, natural: float, zero: float) -> None:
    loop = OpenLoop(num=s + zero, den=s**2 + 2 * zeta * natural * s + natural**2)
    rules = evans_rules(loop)
    assert rules.branches == 2 and rules.branches_to_infinity == 1 and len(rules.zeros) == 1
    assert rules.asymptotes(+1).degrees == (180,)
    assert rules.asymptotes(-1).degrees == (0,)
    assert rules.real_axis_segments(+1) == (sympy.Interval(-sympy.oo, -zero),)
    assert rules.real_axis_segments(-1) == (sympy.Interval(-zero, sympy.oo),)


def test_summary_of_the_lecture_loops_names_both_signs() -> None:
    for loop in (a0_loop(), a1_loop()):
        text = evans_rules(loop).summary()
        assert "k > 0:" in text and "k < 0:" in text
        assert str(loop.den.as_expr()) in text


# ---------------------------------------------------------------------------- textbook oracles
def test_triple_pole_textbook_values() -> None:
    rules = evans_rules(OpenLoop(num=1, den=s * (s + 1) * (s + 2)))
    positive = [p for p in rules.breakaway_points if p.gain > 0]
    assert [p.s for p in positive] == [-1 + 1 / sympy.sqrt(3)]
    assert positive[0].multiplicity == 2
    assert sympy.simplify(positive[0].gain - rules.gain_at(positive[0].s)) == 0
    crossings = [c for c in rules.imaginary_axis_crossings if c.gain > 0]
    assert [(c.omega, c.gain) for c in crossings] == [(sympy.sqrt(2), 6)]


def test_circle_about_the_zero() -> None:
    loop = OpenLoop(num=s + 3, den=s * (s + 1))
    rules = evans_rules(loop)
    points = {p.s for p in rules.breakaway_points}
    assert points == {-3 + sympy.sqrt(6), -3 - sympy.sqrt(6)}
    low, high = sorted(float(p.gain) for p in rules.breakaway_points)
    for gain in np.linspace(low, high, 7)[1:-1]:
        roots = closed_loop_roots(loop, gain)
        assert np.allclose(np.abs(roots + 3), np.sqrt(6))


def test_complex_breakaway_points() -> None:
    den = s * (s + 4) * (s**2 + 4 * s + 20)
    loop = OpenLoop(num=1, den=den)
    rules = evans_rules(loop)
    complex_points = [p for p in rules.breakaway_points if not p.s.is_real]
    assert {p.s for p in complex_points} == {-2 + sympy.sqrt(6) * sympy.I, -2 - sympy.sqrt(6) * sympy.I}
    for point in complex_points:
        assert point.gain == sympy.simplify(-den.subs(s, point.s))
        roots = closed_loop_roots(loop, float(point.gain))
        assert np.sum(np.abs(roots - complex(point.s)) < 1e-6) == point.multiplicity == 2


def test_departure_angles_from_a_complex_pair() -> None:
    # 1/(s (s^2 + 2 s + 2)): textbook angle -45 deg from -1 + j for k > 0
    rules = evans_rules(OpenLoop(num=1, den=s * (s**2 + 2 * s + 2)))
    pole = -1 + sympy.I
    assert rules.departure_angles(+1)[pole] == pytest.approx((-45.0,))
    assert rules.departure_angles(-1)[pole] == pytest.approx((135.0,))


def test_departure_angles_match_a_small_gain_step() -> None:
    loop = OpenLoop(num=s + 2, den=(s + 1)**3 * (s**2 + s + 4))
    rules = evans_rules(loop)
    for sign in (+1, -1):
        for pole, angles in rules.departure_angles(sign).items():
            roots = closed_loop_roots(loop, sign * 1e-9)
            near = roots[np.abs(roots - complex(pole)) < 0.05]
            measured = sorted(np.degrees(np.angle(near - complex(pole))))
            assert len(near) == len(angles)
            assert measured == pytest.approx(sorted(angles), abs=0.5)


def test_arrival_angles_match_a_large_gain() -> None:
    loop = OpenLoop(num=s**2 + 2 * s + 5, den=s * (s + 3) * (s + 4))
    rules = evans_rules(loop)
    for sign in (+1, -1):
        for zero, angles in rules.arrival_angles(sign).items():
            roots = closed_loop_roots(loop, sign * 1e7)
            near = roots[np.abs(roots - complex(zero)) < 0.05]
            measured = np.degrees(np.angle(near - complex(zero)))
            assert measured == pytest.approx(list(angles), abs=0.5)


# ---------------------------------------------------------------------------- awkward cases
def test_equal_degrees_root_escapes_at_finite_gain() -> None:
    loop = OpenLoop(num=s**2 + 1, den=s**2 + 3 * s + 2)
    rules = evans_rules(loop)
    escape = -loop.den.LC() / loop.num.LC()
    assert rules.escape_gain == escape
    assert rules.asymptotes(+1).count == 0 and rules.asymptotes(+1).centroid is None
    assert float(escape) in rules.event_gains(-1)
    for offset in (1e-6, -1e-6):
        assert np.max(np.abs(closed_loop_roots(loop, float(escape) + offset))) > 1e5


def test_parameter_scaling_the_leading_coefficient() -> None:
    # Delta(s) = (1 + k) s^2 + (3 + k) s + 2: both d and n of degree 2
    k = sympy.Symbol("k")
    delta = sympy.Poly((1 + k) * s**2 + (3 + k) * s + 2, s)
    den = delta.as_expr().subs(k, 0)
    num = sympy.expand(delta.as_expr().diff(k))
    rules = evans_rules(OpenLoop(num=num, den=den))
    assert rules.escape_gain == -1
    negative = rules.event_gains(-1)
    assert -1.0 in negative
    # the segments of k < 0 cover the axis beyond the escape, on both sides of the plane
    segments = rules.real_axis_segments(-1)
    assert segments[0].start == -sympy.oo and segments[-1].end == sympy.oo
    for gain in negative:
        assert gain < 0


def test_common_factor_is_a_fixed_root() -> None:
    loop = OpenLoop(num=s + 1, den=(s + 1) * (s + 2) * (s + 3))
    rules = evans_rules(loop)
    assert rules.fixed_roots == (-1,)
    assert [(p.s, p.gain) for p in rules.breakaway_points] == [(R(-5, 2), R(1, 4))]
    for gain in (0.3, 5.0, -3.0):
        assert np.min(np.abs(closed_loop_roots(loop, gain) + 1)) < 1e-9
    assert rules.real_axis_segments(+1) == (sympy.Interval(-3, -2),)
    assert set(rules.departure_angles(+1)) == {-3, -2}
    with pytest.raises(UndefinedGainError, match="zero of n"):
        rules.gain_at(-1)


def test_common_factor_in_floats_matches_exact() -> None:
    exact = evans_rules(OpenLoop(num=s + 1, den=(s + 1) * (s + 2) * (s + 3)))
    floating = evans_rules(OpenLoop.from_coeffs(num=[1.0, 1.0], den=[1.0, 6.0, 11.0, 6.0]))
    assert floating.fixed_roots == pytest.approx([-1.0])
    for sign in (+1, -1):
        assert floating.event_gains(sign) == pytest.approx(exact.event_gains(sign))


def test_zero_at_the_origin() -> None:
    loop = OpenLoop(num=s, den=s**2 + 2 * s + 5)
    rules = evans_rules(loop)
    assert rules.zeros == (0,)
    # no crossing at omega = 0: n(0) = 0 means the root only reaches the origin as |k| -> oo
    assert all(c.omega != 0 for c in rules.imaginary_axis_crossings)
    points = {p.s: p.gain for p in rules.breakaway_points}
    assert set(points) == {-sympy.sqrt(5), sympy.sqrt(5)}
    assert points[-sympy.sqrt(5)] > 0 > points[sympy.sqrt(5)]
    assert rules.real_axis_segments(+1) == (sympy.Interval(-sympy.oo, 0),)
    assert rules.arrival_angles(+1) == {0: (180.0,)}


def test_pole_at_the_origin_is_not_a_crossing() -> None:
    rules = evans_rules(OpenLoop(num=s + 1, den=s * (s - 1)))
    crossings = rules.imaginary_axis_crossings
    assert all(c.gain != 0 for c in crossings)
    assert [(c.omega, c.gain) for c in crossings] == [(1, 1)]


def test_omega_zero_crossing_when_a_real_root_passes_the_origin() -> None:
    loop = OpenLoop(num=s - 1, den=s**2 + 3 * s + 2)
    crossing = evans_rules(loop).imaginary_axis_crossings[0]
    assert crossing.omega == 0
    assert np.min(np.abs(closed_loop_roots(loop, float(crossing.gain)))) < 1e-12


def test_repeated_pole_departures_and_no_breakaway_at_the_pole() -> None:
    rules = evans_rules(OpenLoop(num=1, den=(s + 1)**2 * (s + 4)))
    assert rules.poles == (-4, -1, -1)
    assert rules.departure_angles(+1)[-1] == pytest.approx((-90.0, 90.0))
    assert all(p.gain != 0 for p in rules.breakaway_points)


def test_triple_meeting_has_multiplicity_three() -> None:
    # s^2 (s + 3) + K (3 s + 1) = (s + 1)^3 at K = 1: three branches meet at s = -1
    loop = OpenLoop(num=3 * s + 1, den=s**2 * (s + 3))
    triple = [p for p in evans_rules(loop).breakaway_points if p.multiplicity == 3]
    assert [(p.s, p.gain) for p in triple] == [(-1, 1)]
    closed = sympy.Poly(loop.den.as_expr() + triple[0].gain * loop.num.as_expr(), s)
    assert sympy.roots(closed)[triple[0].s] == 3
    floating = evans_rules(OpenLoop.from_coeffs(num=[3.0, 1.0], den=[1.0, 3.0, 0.0, 0.0]))
    assert [p.multiplicity for p in floating.breakaway_points if abs(p.gain - 1) < 1e-6] == [3]
    # a triple pole is where branches start, not a breakaway point
    assert evans_rules(OpenLoop(num=1, den=s**3)).breakaway_points == ()


def test_real_axis_segments_with_negative_leading_ratio() -> None:
    # n with a negative leading coefficient swaps the odd/even rule
    loop = OpenLoop(num=-(s + 1), den=s * (s + 3))
    rules = evans_rules(loop)
    for sign in (+1, -1):
        for segment in rules.real_axis_segments(sign):
            left = float(segment.start) if segment.start.is_finite else float(segment.end) - 5
            right = float(segment.end) if segment.end.is_finite else float(segment.start) + 5
            point = (left + right) / 2
            assert float(sympy.re(rules.gain_at(sympy.nsimplify(point)))) * sign > 0
    assert rules.asymptotes(+1).degrees == (0,)


def test_sign_must_be_plus_or_minus_one() -> None:
    rules = evans_rules(OpenLoop(num=1, den=s + 1))
    with pytest.raises(LocusSignError, match="pass \\+1"):
        rules.asymptotes(0)
    with pytest.raises(LocusSignError):
        rules.event_gains(True)


# ---------------------------------------------------------------------------- symbolic loops
def test_symbolic_loop_gives_structure_without_roots() -> None:
    M_q, M_alpha, Z_alpha = sympy.symbols("M_q M_alpha Z_alpha")
    den = s**3 + (Z_alpha - M_q) * s**2 - (M_alpha + M_q * Z_alpha) * s
    loop = OpenLoop(num=s + Z_alpha, den=den)
    rules = evans_rules(loop)
    assert rules.kind == "symbolic"
    asymptotes = rules.asymptotes(+1)
    assert asymptotes.degrees == (90, 270)
    pole_sum, zero_sum = M_q - Z_alpha, -Z_alpha  # Vieta on d and n
    assert sympy.simplify(asymptotes.centroid - (pole_sum - zero_sum) / 2) == 0
    numbers = {M_q: -2, M_alpha: -5, Z_alpha: 1}
    numeric = evans_rules(loop.subs(numbers))
    assert rules.breakaway_polynomial.as_expr().subs(numbers) == \
        numeric.breakaway_polynomial.as_expr()
    assert sympy.expand(rules.jw_crossing_polynomial.as_expr().subs(numbers)
                        - numeric.jw_crossing_polynomial.as_expr()) == 0
    for part in ("poles", "breakaway_points", "imaginary_axis_crossings"):
        with pytest.raises(SymbolicCoefficientsError, match="M_alpha, M_q, Z_alpha"):
            getattr(rules, part)
    with pytest.raises(SymbolicCoefficientsError, match="substitute"):
        rules.event_gains(+1)


def test_symbolic_leading_coefficient_of_unknown_sign() -> None:
    gain = sympy.Symbol("k_q")
    rules = evans_rules(OpenLoop(num=gain * (s + 1), den=s**2 + s + 4))
    with pytest.raises(SymbolicCoefficientsError, match="lc\\(n\\)/lc\\(d\\)"):
        rules.asymptotes(+1)
    negative = evans_rules(OpenLoop(num=sympy.Symbol("k_q", negative=True) * (s + 1),
                                    den=s**2 + s + 4))
    assert negative.asymptotes(+1).degrees == (0,)


def test_crossing_polynomial_vanishes_at_every_crossing() -> None:
    rules = evans_rules(a1_loop())
    for crossing in rules.imaginary_axis_crossings:
        assert abs(float(rules.jw_crossing_polynomial.as_expr().subs(omega, crossing.omega))) < 1e-9


def test_gain_at_and_angle_criterion_errors() -> None:
    rules = evans_rules(OpenLoop(num=s + 2, den=s * (s + 1)))
    with pytest.raises(UndefinedGainError, match="zero of n"):
        rules.gain_at(-2.0)
    with pytest.raises(UndefinedGainError, match="root of d"):
        rules.angle_criterion(0.0, +1)


def test_rules_of_an_equal_loop_are_remembered_and_forgotten_on_request() -> None:
    from rootlocus.evans import clear_rules_cache

    exact = evans_rules(OpenLoop.from_coeffs(num=[1], den=[1, 3, 2, 0]))
    assert evans_rules(OpenLoop.from_coeffs(num=[1], den=[1, 3, 2, 0])) is exact
    floating = evans_rules(OpenLoop.from_coeffs(num=[1.0], den=[1.0, 3.0, 2.0, 0.0]))
    assert floating is not exact and (floating.kind, exact.kind) == ("float", "exact")
    clear_rules_cache()
    assert evans_rules(OpenLoop.from_coeffs(num=[1], den=[1, 3, 2, 0])) is not exact


def _sympys_square_root(root):
    """sqrt of the real quadratic root ``p + q sqrt(d)`` as sympy evaluates it, and whether
    p and q are integers (then sympy takes the square root of the expression itself)."""
    import math

    from rootlocus.evans import _quadratic_parts
    from rootlocus.exactroots import radical

    p, q, d = _quadratic_parts(root)
    common = math.lcm(p.denominator, q.denominator)
    if common > 1:
        return sympy.sqrt(common) * sympy.sqrt(radical(p * common, q * common, d)) / common, False
    return sympy.sqrt(root.expr), True


def test_square_roots_of_quadratic_crossings_are_sympys_own() -> None:
    """omega = sqrt(x) for a quadratic irrational x > 0 is built as sympy evaluates it."""
    import random

    from rootlocus.evans import _exact_sqrt
    from rootlocus.exactroots import polynomial_roots

    rng = random.Random(4)
    checked = 0
    for _ in range(400):
        for root in polynomial_roots([rng.randint(1, 40), rng.randint(-60, 60), rng.randint(-60, 60)]):
            if root.degree != 2 or not root.is_real or root.value.real <= 0:
                continue
            theirs, _ = _sympys_square_root(root)
            ours = _exact_sqrt(root)
            assert ours == theirs and ours.args == theirs.args
            checked += 1
    assert checked > 100


def test_square_roots_of_scaled_quadratic_crossings_are_sympys_own() -> None:
    """Quadratics that sympy scales (x = b y), many with integer p, q in p + q sqrt(d), likewise."""
    import random

    from rootlocus.evans import _exact_sqrt
    from rootlocus.exactroots import polynomial_roots

    rng = random.Random(5)
    integral = 0
    for _ in range(600):
        scale = rng.choice([2, 3, 4, 5, 6, 10])
        coefficients = [rng.choice([1, 2, 3]), rng.randint(-9, 9) * scale,
                        rng.randint(-9, 9) * scale**2]
        for root in polynomial_roots(coefficients):
            if root.degree != 2 or not root.is_real or root.value.real <= 0 or root.scale == 1:
                continue
            theirs, integral_parts = _sympys_square_root(root)
            integral += integral_parts
            ours = _exact_sqrt(root)
            assert ours == theirs and sympy.srepr(ours) == sympy.srepr(theirs)
    assert integral > 100


def test_a_quadratic_breakaway_with_a_huge_prime_in_its_discriminant_is_exact_and_quick() -> None:
    """s/(s^2 + s + 5 P^2), P = 2**61 - 1 prime: the breakaway points are s = +-P sqrt(5); the
    square-free part of their discriminant 20 P^2 is not found by trial division up to P."""
    prime = 2**61 - 1
    rules = evans_rules(OpenLoop.from_coeffs(num=[1, 0], den=[1, 1, 5 * prime**2]))
    points = sorted(rules.breakaway_points, key=lambda b: float(b.s))
    assert [sympy.simplify(b.s - sign * prime * sympy.sqrt(5)) for b, sign in
            zip(points, (-1, 1))] == [0, 0]
    for point in points:                        # k = -d(s)/n(s) at the point, exactly
        s = point.s
        assert sympy.expand(point.gain + (s**2 + s + 5 * prime**2) / s) == 0


def _random_exact_loops(seed: int, count: int) -> list[OpenLoop]:
    import random

    from rootlocus.errors import RootLocusError

    rng = random.Random(seed)
    loops: list[OpenLoop] = []
    while len(loops) < count:
        degree = rng.randint(3, 6)
        den = [rng.choice([1, 2, 3])] + [rng.randint(-9, 9) for _ in range(degree)]
        num = [rng.choice([1, 2, 3, -1])] + [rng.randint(-9, 9)
                                             for _ in range(rng.randint(0, degree - 1))]
        try:
            loops.append(OpenLoop.from_coeffs(num=num, den=den))
        except RootLocusError:
            continue
    return loops


def _exact_gains(loop: OpenLoop) -> tuple[list[sympy.Expr], list[float]]:
    from rootlocus.evans import _ExactLoop

    exact = _ExactLoop.build(loop.den, loop.num)
    gains = [p.gain for p in exact.breakaway_points] + [c.gain for c in exact.crossings]
    return gains, list(exact.breakaway_gains + exact.crossing_gains)


def test_gains_ranked_from_balls_are_the_nearest_roots_of_their_minimal_polynomials(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A gain at a root of degree >= 3, read by its rank, is the one the isolated minimal
    polynomial's roots give (the path taken where ranking cannot decide)."""
    from rootlocus.evans import _GainField
    from rootlocus.exactroots import clear_cache

    loops = _random_exact_loops(seed=7, count=60)
    clear_cache()
    ranked = [_exact_gains(loop) for loop in loops]
    assert sum(isinstance(g, sympy.CRootOf) or g.has(sympy.CRootOf)
               for gains, _ in ranked for g in gains) > 40
    monkeypatch.setattr(_GainField, "gains_at_real_roots", property(lambda self: None))
    clear_cache()
    isolated = [_exact_gains(loop) for loop in loops]
    assert ranked == isolated


def test_numeric_gains_from_the_rules_equal_those_of_isolated_roots() -> None:
    """The double values the rules remember for algebraic gains are those isolation gives."""
    from rootlocus.approx import numeric
    from rootlocus.exactroots import clear_cache

    for loop in _random_exact_loops(seed=8, count=40):
        clear_cache()
        gains, _ = _exact_gains(loop)
        remembered = [numeric(g) for g in gains]
        clear_cache()
        assert [numeric(g) for g in gains] == remembered
