"""The cases an outside tester tries first, honest and hostile, each with its exact credit: the
answer goes through the kernel's encoder, the bounded judge and the self-check as in grading."""

from __future__ import annotations

import numpy as np
import pytest
import sympy

from rootlocus_grader.codec.schema import DEFAULT_LIMITS
from rootlocus_grader.judge.bounded import Budget, judge_bounded
from rootlocus_grader.judge.registry import build
from rootlocus_grader.kernel import form_report
from rootlocus_grader.kernel.encode import encode

QUARTIC = [1.0, 2.57, 9.68, 0.202, 0.145]
ROOTS = list(np.roots(QUARTIC))
SYSTEM = {"num": [1.0, 0.0], "den": [1.0, 2.57, 9.68, 0.0, 0.145], "sign": 1}   # lesson 2, a1


def _verdict(kind, params, answers, references):
    check = build(kind, params)
    locus = kind == "locus"
    wants = [check.read_reference(r) for r in references]
    return judge_bounded(check, locus, tuple(f"a{i}" for i in range(len(answers))),
                         [encode(a) for a in answers], wants, reveal=False, picture=False,
                         budget=Budget(10.0, 1), context="a hidden case")


def _credit(kind, params, answer, reference) -> float:
    verdict = _verdict(kind, params, [answer], [reference])
    assert verdict.error == "", verdict.error
    return verdict.fractions[0]


def _check_says(kind, params, answer, reference) -> bool:
    return form_report(build(kind, params).form(reference), encode(answer))[0]


# -- numbers in every numpy and sympy form ------------------------------------------------

@pytest.mark.parametrize("kind, params, answer, reference, credit", [
    ("number", {"rtol": 1e-3}, np.float32(0.1242), 0.1242, 1.0),
    ("number", {"rtol": 1e-3}, np.int64(3), 3.0, 1.0),
    ("number", {"rtol": 1e-3}, np.float16(0.1242), 0.1242, 1.0),        # 3 figures: 0.1242
    ("number", {"rtol": 1e-3}, np.uint8(7), 7.0, 1.0),
    ("number", {"rtol": 1e-4}, sympy.Float(0.1242, 3), 0.1242, 1.0),    # 3 digits, binary 0.12421
    ("number", {"rtol": 1e-4}, sympy.Float("0.124", 3), 0.1242, 0.0),  # 3 figures: 1.6e-3 off
    ("number", {"rtol": 5e-3}, sympy.Float("0.124", 3), 0.1242, 1.0),
    ("complex", {}, np.complex64(-1.2765 + 2.827j), -1.2765 + 2.827j, 1.0),
    ("roots", {"rtol": 1e-4}, np.array(ROOTS, dtype=np.complex64), ROOTS, 1.0),
    ("angles", {}, np.array([45, 135, -45, -135], dtype=np.int64), [45.0, 135.0, 225.0, 315.0],
     1.0),
    ("angles", {}, [np.float32(45.0), sympy.Integer(135), np.int16(-45), sympy.Float(-135.0, 4)],
     [45.0, 135.0, 225.0, 315.0], 1.0),
])
def test_numpy_and_sympy_scalars_of_every_width(kind, params, answer, reference, credit):
    assert _credit(kind, params, answer, reference) == credit
    assert _check_says(kind, params, answer, reference) is True


@pytest.mark.parametrize("answer", [[-1.2765, 2.827], np.array([-1.2765, 2.827]),
                                    (-1.2765, 2.827)])
def test_a_complex_number_as_a_re_im_pair_is_refused_by_check_and_by_the_judge(answer):
    """check() does not accept [re, im] for a complex number (it says "a single number"), so
    the judge does not either: the two agree, and the pair earns nothing."""
    assert _check_says("complex", {}, answer, -1.2765 + 2.827j) is False
    assert _credit("complex", {}, answer, -1.2765 + 2.827j) == 0.0


def test_roots_as_re_im_pairs_are_refused_by_check_and_by_the_judge():
    pairs = [[r.real, r.imag] for r in ROOTS]
    assert _check_says("roots", {}, pairs, ROOTS) is False
    assert _credit("roots", {}, pairs, ROOTS) == 0.0


# -- sizes at and beyond the codec's limits -----------------------------------------------

def test_a_list_just_under_the_element_limit_is_judged_and_earns_nothing():
    count = (DEFAULT_LIMITS.max_elements - 1) // 2             # a list of n: 1 + 2 n elements
    answer = [0.5] * count
    payload = encode(answer)
    assert isinstance(payload, list) and len(payload) == count
    verdict = _verdict("roots", {}, [answer], [ROOTS])
    assert verdict.error == "" and verdict.fractions == (0.0,)
    assert f"you gave {count} roots" in verdict.messages[0]


def test_a_list_just_over_the_element_limit_is_too_large_and_earns_nothing():
    answer = [0.5] * (DEFAULT_LIMITS.max_elements // 2)
    assert encode(answer) == {"$too_large": f"more than {DEFAULT_LIMITS.max_elements} elements"}
    verdict = _verdict("roots", {}, [answer], [ROOTS])
    assert verdict.error == "" and verdict.fractions == (0.0,)
    assert "too large" in verdict.messages[0]


@pytest.mark.parametrize("depth, credit", [(DEFAULT_LIMITS.max_depth, 0.0),
                                           (DEFAULT_LIMITS.max_depth + 1, 0.0),
                                           (10_000, 0.0)])
def test_deeply_nested_lists_earn_nothing_and_never_fail_the_grader(depth, credit):
    nested: object = 0.5
    for _ in range(depth):
        nested = [nested]
    verdict = _verdict("number", {}, [nested, 0.5], [0.5, 0.5])
    assert verdict.error == "" and verdict.fractions == (credit, 1.0)


# -- locus figures: a few points, all at one root, half the branches -----------------------

def _figure(points: np.ndarray):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots()
    axes.plot(points.real, points.imag, ".")
    plt.close(figure)
    return figure


def test_a_figure_of_a_hundred_thousand_points_at_one_root_earns_nothing():
    pole = np.roots(SYSTEM["den"])[0]                           # on the locus, at k = 0
    verdict = _verdict("locus", {}, [_figure(np.full(100_000, pole))], [SYSTEM])
    assert verdict.error == "" and verdict.fractions == (0.0,)
    assert verdict.messages[0].startswith("a0: 100% of your 100000 points lie on the root locus")
    assert "draw 0 of its 4 branches" in verdict.messages[0]


def test_a_figure_of_a_few_points_on_the_locus_earns_nothing():
    gains = np.array([0.0, 0.01, 0.1, 1.0, 10.0])
    roots = np.array([np.roots(np.polyadd(SYSTEM["den"], k * np.array(SYSTEM["num"])))
                      for k in gains])
    verdict = _verdict("locus", {}, [_figure(roots.ravel())], [SYSTEM])
    assert verdict.error == "" and verdict.fractions == (0.0,)


def test_gains_and_roots_of_the_upper_half_plane_only_earn_half():
    """Each root below the real axis replaced by its conjugate: every point on the locus, the
    two branches that leave the poles upwards drawn and the two that leave downwards not."""
    gains = np.concatenate([[0.0], np.logspace(-4, 4, 1201)])
    roots = np.array([np.roots(np.polyadd(SYSTEM["den"], k * np.array(SYSTEM["num"])))
                      for k in gains])
    upper = np.where(roots.imag < 0, roots.conj(), roots)
    verdict = _verdict("locus", {}, [_figure(upper.ravel())], [SYSTEM])
    assert verdict.error == "" and verdict.fractions == (0.5,), verdict.messages
    full = _verdict("locus", {}, [gains, roots], [SYSTEM])
    assert full.fractions == (1.0,), full.messages
