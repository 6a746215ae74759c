"""The shorter computations of lessons 4-6 give what the longer ones gave, for several airplanes.

Lessons 4, 5 and 6 substitute the airplane's numbers before building a characteristic polynomial or
a transfer function (instead of deriving it symbolically and substituting after), find the roots of
quadratic and linear equations with ``sympy.roots`` (lesson 4's linear one as -c0/c1) instead of
``sympy.solve``, and trace floating-point copies of exact loops. Each pair is checked here on the
nominal airplane and on two students' variants: the same exact polynomials, the same roots (exactly,
or to the last bits for floating-point coefficients), the same breakaway gains.
"""

from __future__ import annotations

from pathlib import Path

import nbformat
import numpy as np
import pytest
import sympy as sp

import rootlocus as rl
from rootlocus import OpenLoop, s
from rootlocus.aircraft import L_alpha, L_dE, M_alpha, M_dE, M_q, V_N, g
from rootlocus.feedback import pitch_rate_loop, siso_transfer_function
from rootlocus.variants import variant_for

SECRET = "the lessons' test secret, not a course's"
CONDITIONS = [rl.example_flight_condition()] + [variant_for(student, SECRET).condition()
                                                for student in ("lesson-test-1", "lesson-test-2")]


@pytest.fixture(params=range(len(CONDITIONS)), ids=["nominal", "variant-1", "variant-2"])
def condition(request):
    return CONDITIONS[request.param]


def test_lesson_5_full_transfer_function_at_the_airplane_is_the_symbolic_one_substituted(condition):
    F, b = rl.longitudinal_matrix(), sp.Matrix([0, L_dE / V_N, M_dE, -L_dE / V_N])
    symbolic = siso_transfer_function(F, b, [0, 0, 1, 0]).subs(condition)
    direct = siso_transfer_function(F.subs(condition), b.subs(condition), [0, 0, 1, 0])
    assert sp.expand(symbolic.num.as_expr() - direct.num.as_expr()) == 0
    assert sp.expand(symbolic.den.as_expr() - direct.den.as_expr()) == 0


def test_lesson_6_split_at_the_airplane_is_the_symbolic_split_substituted(condition):
    rest = {k: v for k, v in condition.items() if k != M_alpha}
    d_sym, n_sym = rl.split(rl.characteristic_polynomial(rl.longitudinal_matrix()), M_alpha)
    d_num, n_num = rl.split(rl.characteristic_polynomial(rl.longitudinal_matrix().subs(rest)), M_alpha)
    assert sp.expand(d_sym.as_expr().subs(rest) - d_num.as_expr()) == 0
    assert sp.expand(n_sym.as_expr().subs(rest) - n_num.as_expr()) == 0


def test_lesson_4_exact_roots_are_the_solvers(condition):
    # section 5's poles (symbolic), q3's airspeed and q5's M_alpha
    short = rl.short_period_polynomial()
    for k in (M_q, L_alpha / V_N):
        d, _ = rl.split(short, k)
        ours = [sp.together(p) for p in sp.roots(d.as_expr(), s, multiple=True)]
        theirs = sp.solve(d.as_expr(), s)
        assert len(ours) == len(theirs) == 2
        assert {sp.simplify(p) for p in ours} == {sp.simplify(p) for p in theirs}
    speed, E = sp.Symbol("speed", positive=True), sp.Symbol("E", positive=True)
    omega_est, _ = rl.aircraft.phugoid_approximate_parameters(E)
    period = 2 * sp.pi / omega_est.subs({V_N: speed, g: sp.Rational(981, 100)})
    c1, c0 = sp.Poly(period - 60, speed).all_coeffs()
    assert [-c0 / c1] == sp.solve(sp.Eq(period, 60), speed)
    omega_sp, _ = rl.second_order_parameters(short)
    squared = omega_sp.subs({M_q: condition[M_q], L_alpha: condition[L_alpha], V_N: condition[V_N]}) ** 2
    assert sp.roots(sp.Poly(squared - 16, M_alpha), multiple=True) == sp.solve(sp.Eq(squared, 16), M_alpha)


def test_lessons_5_and_6_damping_quadratics_have_the_solvers_roots(condition):
    K, zeta, ma = sp.symbols("K zeta ma")
    exact = pitch_rate_loop().subs(condition)
    for loop in (exact, OpenLoop.from_coeffs(num=exact.num_array, den=exact.den_array)):
        _, b1, b0 = loop.closed_loop_polynomial(K).all_coeffs()
        for target in (0.35, 0.7, 1.30):
            quadratic = b1**2 - 4 * target**2 * b0
            ours = np.sort_complex([complex(r) for r in sp.roots(sp.Poly(quadratic, K), multiple=True)])
            theirs = np.sort_complex([complex(r) for r in sp.solve(quadratic, K)])
            assert ours.size == theirs.size == 2
            np.testing.assert_allclose(ours, theirs, rtol=1e-13)
    _, c1, c0 = rl.short_period_polynomial().all_coeffs()
    (ours,) = sp.roots(sp.Poly(c1**2 - 4 * zeta**2 * c0.subs(M_alpha, ma), ma), multiple=True)
    (theirs,) = sp.solve(sp.Eq(c1**2, 4 * zeta**2 * c0.subs(M_alpha, ma)), ma)
    assert sp.simplify(ours - theirs) == 0


def test_lesson_4_section_2_curves_are_the_library_estimates_bit_for_bit():
    (path,) = (Path(__file__).resolve().parents[2] / "lessons").glob("04_*.ipynb")
    (source,) = [cell.source for cell in nbformat.read(path, as_version=4).cells if cell.get("id") == "l04-18"]
    arrays = source[:source.index("fig, ")]            # the sweeps and their three curves, before the figure
    g_value = float(rl.example_flight_condition()[g])
    namespace = {"np": np, "g_value": g_value}
    exec(compile(arrays, "<l04-18>", "exec"), namespace)  # noqa: S102 - the kit's own lesson
    assert len(namespace["speeds"]) == len(namespace["ratios"]) == 200
    for speed, omega_n, period in zip(namespace["speeds"], namespace["omega_curve"], namespace["period_curve"]):
        row = rl.phugoid_airspeed_approximation(speed, 10.0, g=g_value)
        assert (omega_n, period) == (row.natural_frequency, row.period)
    for ratio, zeta in zip(namespace["ratios"], namespace["zeta_curve"]):
        assert zeta == rl.phugoid_airspeed_approximation(100.0, ratio, g=g_value).damping_ratio


def test_lesson_4_breakaway_gains_of_the_float_loops_are_the_exact_ones(condition):
    short = rl.short_period_polynomial()
    for k in (M_alpha, M_q):
        d, n = rl.split(short, k)
        exact = OpenLoop(num=n.as_expr().subs(condition), den=d.as_expr().subs(condition))
        numeric = OpenLoop.from_coeffs(num=exact.num_array, den=exact.den_array)
        gains = [sorted(float(p.gain) for p in rl.evans_rules(loop).breakaway_points)
                 for loop in (exact, numeric)]
        np.testing.assert_allclose(gains[1], gains[0], rtol=1e-9, atol=1e-12)
