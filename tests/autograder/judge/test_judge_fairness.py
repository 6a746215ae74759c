"""Fairness of each comparator: correct answers in every honest form pass, common wrong answers
earn exactly what they deserve (each case asserts its exact credit)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy

from rootlocus_grader.codec import decode
from rootlocus_grader.judge.question import judge_encoded
from rootlocus_grader.judge.registry import build
from rootlocus_grader.kernel.encode import encode

s, x = sympy.symbols("s x")
DELTA_LON = [1.0, 2.57, 9.68, 0.202, 0.145]          # the lecture's longitudinal quartic
LECTURE_ROOTS = np.roots(DELTA_LON)


def _through_the_wire(value):
    """The value as the judge sees it: encoded in the kernel, decoded in the grader."""
    return decode(encode(value))


def _credit(kind, params, answer, reference):
    return build(kind, params)(_through_the_wire(answer), reference).fraction


# -- number ----------------------------------------------------------------------------------

@pytest.mark.parametrize("answer", [
    0.12425, 0.1242, np.float64(0.1242), np.array(0.1242), np.float32(0.1242),
    sympy.Float(0.1242), sympy.Rational(1242, 10000), sympy.sqrt(sympy.Rational(1542, 100000)),
    complex(0.1242, 0.0),
])
def test_a_number_in_any_honest_form_passes(answer):
    assert _credit("number", {"rtol": 1e-3}, answer, 0.1242) == 1.0


@pytest.mark.parametrize("answer", [
    -0.1242, 1.242, 0.1242j, [0.1242], math.nan, math.inf, 10**400, True, "0.1242",
    sympy.Symbol("omega"),
])
def test_common_wrong_numbers_earn_nothing(answer):
    assert _credit("number", {"rtol": 1e-3}, answer, 0.1242) == 0.0


def test_the_library_breakaway_point_is_read_as_a_number():
    root = sympy.CRootOf(s**3 + 2 * s**2 + 3 * s + 1, 0)       # an exact real root
    assert _credit("number", {"rtol": 1e-9}, root, float(sympy.N(root, 30))) == 1.0


# -- complex ---------------------------------------------------------------------------------

@pytest.mark.parametrize("answer, credit", [
    (-1.2765 + 2.8270j, 1.0), (np.complex128(-1.2765 + 2.8270j), 1.0),
    (-sympy.Rational(12765, 10000) + sympy.Rational(2827, 1000) * sympy.I, 1.0),
    (-1.2765 - 2.8270j, 0.0), (complex(1e308, 1e308), 0.0), (complex(math.nan, 0), 0.0),
])
def test_complex_numbers(answer, credit):
    assert _credit("complex", {}, answer, -1.2765 + 2.8270j) == credit


# -- roots -----------------------------------------------------------------------------------

def test_roots_in_any_order_and_form_pass():
    exact = sympy.Poly(s**4 + sympy.Rational(257, 100) * s**3 + sympy.Rational(968, 100) * s**2
                       + sympy.Rational(202, 1000) * s + sympy.Rational(145, 1000), s)
    for answer in (list(LECTURE_ROOTS[::-1]), np.roots(DELTA_LON), tuple(LECTURE_ROOTS),
                   [sympy.CRootOf(exact, i) for i in range(4)],
                   np.linalg.eigvals(np.diag(LECTURE_ROOTS))):
        assert _credit("roots", {"rtol": 1e-4}, answer, list(LECTURE_ROOTS)) == 1.0


@pytest.mark.parametrize("answer, credit", [
    (list(LECTURE_ROOTS[:3]) + [5.0], 0.75),           # one root wrong
    (list(LECTURE_ROOTS[:3]), 0.0),                     # one missing: wrong count
    (list(LECTURE_ROOTS) + [1.0], 0.0),                 # one too many: wrong count
    (list(np.conj(LECTURE_ROOTS[:2])) + list(LECTURE_ROOTS[2:]), 1.0),  # conjugates: same set
    (list(-LECTURE_ROOTS), 0.0),                        # signs flipped
    ([complex(math.nan, 0)] * 4, 0.0),
])
def test_roots_partial_credit_is_exact(answer, credit):
    assert _credit("roots", {"rtol": 1e-4}, answer, list(LECTURE_ROOTS)) == pytest.approx(credit)


def test_feedback_never_lists_more_of_the_students_values_than_the_reference_has():
    reference = [-1.0, -2.0]
    answer = [-1.0, 7.0]
    message = build("roots", {})(answer, reference).message
    assert message.count("your") == 1 and "7" in message
    many = list(np.linspace(-50, 50, 100))
    assert "you gave 100 roots" in build("roots", {})(many, reference).message
    assert "-2" not in build("roots", {})(many, reference).message


# -- polynomial ------------------------------------------------------------------------------

@pytest.mark.parametrize("answer, message", [
    (DELTA_LON, "correct (equal)"),
    (np.array(DELTA_LON), "correct (equal)"),
    (sympy.Poly(DELTA_LON, s), "correct (equal)"),
    (sum(c * s**(4 - i) for i, c in enumerate(DELTA_LON)), "correct (equal)"),
    ([2 * c for c in DELTA_LON], "correct (equal up to a constant factor)"),
    ([0.0, 0.0] + DELTA_LON, "correct (equal)"),
])
def test_a_polynomial_in_any_honest_form_passes(answer, message):
    result = build("polynomial", {"rtol": 1e-6})(_through_the_wire(answer), DELTA_LON)
    assert (result.fraction, result.message) == (1.0, message)


@pytest.mark.parametrize("answer", [
    DELTA_LON[:-1], [1.0, 2.57, 9.68, 0.3, 0.145], [1e308 + 1e308j] * 5,
    [math.nan] * 5, [1.0, 2.57, 9.68, 0.202, 10**400],
])
def test_common_wrong_polynomials_earn_nothing(answer):
    assert _credit("polynomial", {"rtol": 1e-6}, answer, DELTA_LON) == 0.0


def _pair(answers, references, scale="common"):
    check = build("polynomial", {"scale": scale})
    wants = [check.read_reference(r) for r in references]
    return [r.fraction for r in check.judge_group([_through_the_wire(a) for a in answers], wants)]


def test_a_pair_is_compared_up_to_one_common_factor():
    d, n = [1.0, 3.0, 2.0], [1.0, 0.0]
    assert _pair([[2, 6, 4], [2, 0]], [d, n]) == [1.0, 1.0]
    assert _pair([d, [-1, 0]], [d, n]) == [1.0, 0.0]           # n = -s swaps the two loci
    assert _pair([[-1, -3, -2], [1, 0]], [d, n]) == [0.0, 1.0]
    assert _pair([d, [1, 0]], [d, n], "none") == [1.0, 1.0]
    assert _pair([[2, 6, 4], [1, 0]], [d, n], "none") == [0.0, 1.0]
    assert _pair([d, [-1, 0]], [d, n], "each") == [1.0, 1.0]


def test_a_closed_loop_numerator_without_the_gain_fails():
    K = 2.5
    num, den = [K, K * 3.0], [1.0, 2.0, K * 1.0 + 4.0]
    assert _pair([[1.0, 3.0], den], [num, den]) == [0.0, 1.0]


# -- expression ------------------------------------------------------------------------------

def test_expressions():
    M_q, V_N = sympy.symbols("M_q V_N")
    reference = (s + 1 / V_N) * (s - M_q)
    check = build("expression", {})
    assert check(_through_the_wire(sympy.expand(reference)), reference).fraction == 1.0
    assert check(_through_the_wire(s**2), reference).fraction == 0.0
    assert check(_through_the_wire(sympy.Poly(s**2 + 1, s)), s**2 + 1).fraction == 1.0


# -- angles ----------------------------------------------------------------------------------

@pytest.mark.parametrize("answer", [
    -180.0, 180, np.float64(180.0), np.array(180.0), np.array([180.0]), [540.0],
    sympy.Integer(180), sympy.Float(179.9), sympy.pi * 180 / sympy.pi,
])
def test_a_single_angle_in_any_form_passes(answer):
    assert _credit("angles", {"tol_deg": 0.5}, answer, [180.0]) == 1.0


@pytest.mark.parametrize("answer, credit", [
    ([45.0, 135.0, 225.0, 315.0], 1.0),
    ([45.0, 135.0, 225.0], 0.0),                              # n - q off by one
    ([60.0, 180.0, 300.0], 0.0),                              # n - q off by one, coincidences
    (list(np.radians([45.0, 135.0, 225.0, 315.0])), 0.0),     # radians
    ([45.0, 135.0, 225.0, 0.0], 0.75),
])
def test_angle_sets(answer, credit):
    assert _credit("angles", {}, answer, [45.0, 135.0, 225.0, 315.0]) == credit


# -- intervals -------------------------------------------------------------------------------

REFERENCE_SEGMENTS = [[-math.inf, -2.55], [-0.21, 0.0]]


@pytest.mark.parametrize("answer", [
    [[-math.inf, -2.55], [-0.21, 0.0]],
    [[0.0, -0.21], [-2.55, -math.inf]],
    np.array([[-np.inf, -2.55], [-0.21, 0.0]]),
    [np.array([-np.inf, -2.55]), np.array([-0.21, 0.0])],
    [[-math.inf, np.roots([1.0, 2.55])[0]], [-0.21 + 0j, 0.0]],          # numpy.roots output
    [[-sympy.oo, -sympy.Rational(255, 100)], [-sympy.Rational(21, 100), sympy.Integer(0)]],
    sympy.Union(sympy.Interval(-sympy.oo, -sympy.Rational(255, 100)),
                sympy.Interval(-sympy.Rational(21, 100), 0)),
])
def test_segments_in_any_honest_form_pass(answer):
    assert _credit("intervals", {}, answer, REFERENCE_SEGMENTS) == 1.0


@pytest.mark.parametrize("answer, credit", [
    ([[-math.inf, -2.55]], 0.0),                               # a segment missing
    ([[-math.inf, -2.55], [-0.21, 0.0], [1.0, 2.0]], 0.0),     # one too many
    ([[-math.inf, -2.55], [-0.3, 0.0]], 0.5),
    ([[-10**400, -2.55], [-0.21, 0.0]], 0.0),                  # a huge int is no infinity
    ([[-math.inf, -2.55 + 1j], [-0.21, 0.0]], 0.0),
])
def test_wrong_segments(answer, credit):
    assert _credit("intervals", {}, answer, REFERENCE_SEGMENTS) == credit


# -- locus -----------------------------------------------------------------------------------

SYSTEM = {"num": [1.0], "den": [1.0, 3.0, 0.0], "sign": 1}      # k / (s (s + 3))


def _locus_lines(sign):
    gains = sign * np.concatenate([[0.0], np.logspace(-3, 3, 400)])
    roots = np.array([np.roots([1.0, 3.0, k]) for k in gains])
    return gains, roots


def _figure(*signs):
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots()
    for sign in signs:
        _, roots = _locus_lines(sign)
        for j in range(roots.shape[1]):
            axes.plot(roots[:, j].real, roots[:, j].imag, ".")
    plt.close(figure)
    return figure


def test_a_locus_figure_is_judged_for_the_sign_asked():
    check = build("locus", {})
    assert check(_through_the_wire(_figure(1)), SYSTEM).fraction == 1.0
    assert check(_through_the_wire(_figure(-1)), SYSTEM).fraction == 0.0
    both = check(_through_the_wire(_figure(1, -1)), SYSTEM)
    assert both.fraction == 0.0 and "asks for the locus for k > 0 only" in both.message


def test_gains_and_roots_of_both_signs_earn_nothing_extra():
    gains = np.concatenate([_locus_lines(1)[0], _locus_lines(-1)[0]])
    roots = np.concatenate([_locus_lines(1)[1], _locus_lines(-1)[1]])
    encoded = [encode(gains), encode(roots)]
    check = build("locus", {})
    result = judge_encoded(check, True, ("k", "r"), encoded, [check.read_reference(SYSTEM)],
                           False, False)
    assert result["results"][0][0] == 0.0


def test_a_locus_with_points_at_the_float_limits_earns_nothing():
    check = build("locus", {})
    gains = np.array([0.0, 1e308, -1e308, 1.0])
    roots = np.full((4, 2), 1.7e308 + 1.7e308j)
    assert check({"gains": gains, "roots": roots}, SYSTEM).fraction == 0.0
