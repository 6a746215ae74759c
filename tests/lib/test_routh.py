"""Routh array and stable gain range: textbook cases, numpy roots and Evans' crossings as checks."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from rootlocus.errors import NotPolynomialError, SymbolicCoefficientsError
from rootlocus.evans import evans_rules
from rootlocus.openloop import OpenLoop
from rootlocus.exactroots import sign_at
from rootlocus.routh import _isolating_intervals, epsilon, routh_array, stable_gain_range
from rootlocus.symbols import s

R = sympy.Rational


def numpy_rhp(poly: sympy.Expr) -> int:
    roots = np.roots([float(c) for c in sympy.Poly(poly, s).all_coeffs()])
    return int(np.sum(roots.real > 1e-9))


@settings(max_examples=80, deadline=None)
@given(st.lists(st.integers(-9, 9), min_size=2, max_size=7).filter(lambda c: c[0] != 0))
def test_right_half_plane_count_matches_numpy(coefficients: list[int]) -> None:
    poly = sum(c * s**(len(coefficients) - 1 - i) for i, c in enumerate(coefficients))
    roots = np.roots(coefficients)
    if np.any(np.abs(roots.real) < 1e-6):
        return  # roots on (or numerically at) the axis: the count of strict RHP roots is fragile
    array = routh_array(poly)
    assert array.right_half_plane_roots == numpy_rhp(poly)
    assert array.is_hurwitz == bool(np.all(roots.real < 0))


def test_epsilon_method() -> None:
    poly = s**5 + 2 * s**4 + 2 * s**3 + 4 * s**2 + 11 * s + 10  # textbook: zero in row s^3
    array = routh_array(poly)
    assert array.epsilon_rows == (2,)
    assert array.rows[2][0] == epsilon
    assert array.right_half_plane_roots == numpy_rhp(poly) == 2
    assert not array.is_hurwitz


def test_all_zero_row_uses_the_auxiliary_polynomial() -> None:
    poly = (s**2 + 4) * (s + 1) * (s + 3)
    array = routh_array(sympy.expand(poly))
    assert len(array.auxiliary_rows) == 1
    (auxiliary,) = array.auxiliary_polynomials
    assert sympy.rem(sympy.expand(poly), auxiliary.as_expr(), s) == 0
    assert array.right_half_plane_roots == 0
    assert not array.is_hurwitz


def test_symbolic_gain_first_column() -> None:
    k = sympy.Symbol("k")
    column = routh_array(s**3 + 3 * s**2 + 2 * s + k).first_column
    assert column[0] == 1 and column[1] == 3
    assert sympy.solve(column[2], k) == [6]
    with pytest.raises(SymbolicCoefficientsError, match="k"):
        routh_array(s**3 + 3 * s**2 + 2 * s + k).sign_changes


def test_stable_gain_range_of_the_textbook_loop() -> None:
    loop = OpenLoop(num=1, den=s * (s + 1) * (s + 2))
    assert stable_gain_range(loop) == sympy.Interval.open(0, 6)


def test_stable_gain_range_ends_at_crossings_of_the_lecture_quartic() -> None:
    den = s**4 + R(257, 100) * s**3 + R(968, 100) * s**2 + R(202, 1000) * s
    loop = OpenLoop(num=1, den=den)
    stable = stable_gain_range(loop)
    crossing = next(c for c in evans_rules(loop).imaginary_axis_crossings if c.gain > 0)
    assert stable == sympy.Interval.open(0, crossing.gain)


@pytest.mark.parametrize("num, den", [
    (s, s**4 + R(257, 100) * s**3 + R(968, 100) * s**2 + R(145, 1000)),
    (s - 1, s**2 + 3 * s + 2),
    (s**2 + 1, s**2 + 3 * s + 2),
    (s + 3, s * (s - 1)),
    ((s + 1) * (s + 5), s**2 * (s + 2) * (s + 8)),
])
def test_stable_gain_range_agrees_with_evans_and_numpy(num: sympy.Expr, den: sympy.Expr) -> None:
    loop = OpenLoop(num=num, den=den)
    rules = evans_rules(loop)
    stable = stable_gain_range(loop)
    events = [0.0] + [float(c.gain) for c in rules.imaginary_axis_crossings]  # k = 0: d itself
    if rules.escape_gain is not None:
        events.append(float(rules.escape_gain))
    for end in (e for e in stable.boundary if e.is_finite):
        assert min(abs(float(end) - e) for e in events) < 1e-9
    for gain in np.linspace(-40, 40, 321):
        if min((abs(gain - e) for e in events), default=1.0) < 1e-6:
            continue
        roots = np.roots(np.polyadd(loop.den_array, gain * loop.num_array))
        hurwitz = len(roots) == loop.order and bool(np.all(roots.real < 0))
        assert (sympy.Float(gain) in stable) == hurwitz


def test_a_rational_end_next_to_an_irrational_one_splits_no_gap_wrongly() -> None:
    # d + k n = (-5 - 6k) s**2 - k s + (8k - 5): Hurwitz when all three are negative, 0 < k < 5/8;
    # the roots -5/6, 0, 5/8 sit where naive isolating intervals touch
    loop = OpenLoop(num=-6 * s**2 - s + 8, den=-5 * s**2 - 5)
    assert stable_gain_range(loop) == sympy.Interval.open(0, R(5, 8))


def test_irrational_ends_are_exact() -> None:
    stable = stable_gain_range(OpenLoop(num=s, den=s**4 + s**3 + 3 * s**2 + 1))
    assert stable == sympy.Interval.open(R(3, 2) - sympy.sqrt(5) / 2, R(3, 2) + sympy.sqrt(5) / 2)
    quintic = OpenLoop(num=s**2 + 2 * s + 3, den=s**5 + 2 * s**4 + 3 * s**3 + 4 * s**2 + s)
    (crossing,) = evans_rules(quintic).imaginary_axis_crossings    # its gain is a cubic's CRootOf
    assert isinstance(crossing.gain, sympy.CRootOf)
    assert stable_gain_range(quintic) == sympy.Interval.open(0, crossing.gain)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(-9, 9), min_size=1, max_size=4).filter(lambda c: c[0] != 0),
       st.lists(st.integers(-9, 9), min_size=2, max_size=7).filter(lambda c: c[0] != 0))
def test_stable_gain_range_is_where_numpy_finds_every_root_in_the_left_half_plane(
        num: list[int], den: list[int]) -> None:
    if len(num) > len(den):
        num, den = den, num
    loop = OpenLoop(num=sum(c * s**(len(num) - 1 - i) for i, c in enumerate(num)),
                    den=sum(c * s**(len(den) - 1 - i) for i, c in enumerate(den)))
    if loop.den.degree() == 0 or (loop.num.degree() == loop.den.degree()
                                  and (loop.num * loop.den.LC() - loop.den * loop.num.LC()).is_zero):
        return  # degenerate: refused, tested in test_edges.py
    stable = stable_gain_range(loop)
    pieces = [] if stable is sympy.S.EmptySet else \
        [stable] if isinstance(stable, sympy.Interval) else list(stable.args)
    assert all(isinstance(piece, sympy.Interval) and piece.left_open and piece.right_open
               for piece in pieces)
    ends = [float(end) for piece in pieces for end in (piece.start, piece.end) if end.is_finite]
    for gain in np.concatenate([np.linspace(-30, 30, 241), [e + d for e in ends for d in (-1e-4, 1e-4)]]):
        roots = np.roots(np.polyadd(loop.den_array, gain * loop.num_array))
        if np.any(np.abs(roots.real) < 1e-6) or min((abs(gain - e) for e in ends), default=1.0) < 1e-6:
            continue  # on the axis or at an end: numpy cannot decide
        hurwitz = len(roots) == loop.order and bool(np.all(roots.real < 0))
        assert any(float(p.start) < gain < float(p.end) for p in pieces) == hurwitz, gain


def _decimal(value: float) -> sympy.Rational:
    return sympy.nsimplify(value, rational=True)


def _pieces(stable: sympy.Set) -> list[sympy.Interval]:
    return [] if stable is sympy.S.EmptySet else \
        [stable] if isinstance(stable, sympy.Interval) else list(stable.args)


@pytest.mark.parametrize("num, den", [
    # coefficients from 5e-324 to 1e200: sympy's refinement of every isolating interval to the
    # narrowest one's width took 16 to 28 s on the first, 22 s on the second
    ([1e200, 5e-324, 1, 5e-324], [-1e-310, 1e-100, 1e-200, -1e-310, 1e-310]),
    ([1e-310, 1e100, 1e-200, 1.0], [-1e-20, 1e20, 1e-310, -1e-310, -1e-310]),
])
def test_stable_gain_range_of_coefficients_across_the_double_range(num: list[float],
                                                                     den: list[float]) -> None:
    # checked against the Routh array of d + q n at rational gains q: powers of ten from 1e-330
    # to 1e330 of both signs and a point inside each piece of the answer
    n = sum(_decimal(c) * s**(len(num) - 1 - i) for i, c in enumerate(num))
    d = sum(_decimal(c) * s**(len(den) - 1 - i) for i, c in enumerate(den))
    stable = stable_gain_range(OpenLoop.from_coeffs(num=num, den=den))
    gains = [R(0)] + [sign * R(10)**j for j in range(-330, 331, 15) for sign in (1, -1)]
    for piece in _pieces(stable):
        low, high = (R(end.evalf(3000)) if end.is_finite else None for end in (piece.start, piece.end))
        gains.append(high - abs(high) - 1 if low is None else
                     low + abs(low) + 1 if high is None else (low + high) / 2)
    checked = 0
    for gain in gains:
        poly = sympy.Poly(d + gain * n, s)
        if poly.degree() == len(den) - 1:              # (a gain that drops the degree is never in)
            assert bool(stable.contains(gain)) == routh_array(poly).is_hurwitz, gain
            checked += 1
    assert checked >= len(gains) - 1


def test_isolating_intervals_part_close_roots_of_different_factors_and_rationals() -> None:
    x = sympy.Symbol("x")
    factors = [sympy.Poly(x**2 - 2, x),
               sympy.Poly(10**60 * x**2 - 2 * 10**60 - 1, x),   # a root sqrt(2) + 3.5e-61
               sympy.Poly(x**3 - 2, x),
               sympy.Poly(x**4 - R(1, 10**200) * x - 1, x)]  # roots 1 + 2.5e-201, -1 + 2.5e-201
    avoid = {Fraction(665857, 470832), Fraction(1), Fraction(-1), Fraction(0), Fraction(5, 4)}
    found = _isolating_intervals(factors, avoid)
    assert all(low < high for low, high, _ in found)
    assert all(left[1] < right[0] for left, right in zip(found, found[1:]))
    assert not any(low <= q <= high for low, high, _ in found for q in avoid)
    for owner, factor in enumerate(factors):
        mine = [(low, high) for low, high, who in found if who == owner]
        roots = factor.real_roots()
        assert len(mine) == len(roots)
        for (low, high), root in zip(mine, roots):
            value = R(root.evalf(400))
            assert R(low.numerator, low.denominator) < value < R(high.numerator, high.denominator)
    for low, high, owner in found:
        for other, factor in enumerate(factors):
            integers = [int(c) for c in factor.clear_denoms()[1].all_coeffs()]
            changes = sign_at(integers, low) != sign_at(integers, high)
            assert changes == (other == owner)


def test_float_loop_is_read_as_decimals() -> None:
    loop = OpenLoop.from_coeffs(num=[1.0], den=[1.0, 3.0, 2.0, 0.0])
    assert stable_gain_range(loop) == sympy.Interval.open(0, 6)


def test_errors() -> None:
    with pytest.raises(NotPolynomialError, match="identically zero"):
        routh_array(sympy.Integer(0))
    M_q = sympy.Symbol("M_q")
    with pytest.raises(SymbolicCoefficientsError, match="M_q"):
        stable_gain_range(OpenLoop(num=1, den=s**2 - M_q * s + 1))
