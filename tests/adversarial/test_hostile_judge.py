"""The judge under attack: answers built to be slow, huge, extreme or non-finite never hang the
grader, never earn credit and never cost the other answers theirs; a failure of the grader on
one answer is that question's ``error`` and nothing more."""

from __future__ import annotations

import logging
import math
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.spatial
import sympy

from rootlocus_grader.codec import decode
from rootlocus_grader.judge.bounded import FAILED_MESSAGE, Budget, judge_bounded
from rootlocus_grader.judge.question import judge_encoded
from rootlocus_grader.judge.registry import build
from rootlocus_grader.kernel.encode import encode
from rootlocus_grader.report.figures import locus_png
from rootlocus_grader.report.records import Curve, LocusPicture

s = sympy.Symbol("s")
QUARTIC = [1.0, 2.57, 9.68, 0.202, 0.145]
SYSTEM = {"num": [1.0, 0.0], "den": QUARTIC, "sign": 1}


def _judge(kind, params, answers, references, budget=None):
    check = build(kind, params)
    locus = kind == "locus"
    wants = [check.read_reference(r) for r in references]
    names = tuple(f"a{i}" for i in range(len(answers)))
    return judge_bounded(check, locus, names, [encode(a) for a in answers], wants,
                         reveal=False, picture=locus, budget=budget or Budget(10.0, 1),
                         context="a hostile submission")


# -- unbounded work --------------------------------------------------------------------------

def test_a_poly_over_thousands_of_symbols_decodes_without_searching_a_domain():
    symbols = sympy.symbols("a0:3000")
    payload = {"$poly": {"gens": ["s"], "coeffs": [["Symbol", str(x)] for x in symbols[:1000]]}}
    value = decode(payload)
    assert value.domain == sympy.EX and value.degree() == 999


def test_a_poly_over_thousands_of_symbols_is_judged_within_limits():
    symbols = sympy.symbols("a0:3000")
    answer = sympy.Poly(sum(x * s**(i % 900) for i, x in enumerate(symbols)), s)
    verdict = _judge("polynomial", {}, [answer], [QUARTIC])
    assert verdict.error == "" and verdict.fractions == (0.0,)
    assert "symbols in its coefficients" in verdict.messages[0]


def test_a_sum_of_a_thousand_reciprocal_symbols_is_judged_within_limits():
    answer = sum(1 / x for x in sympy.symbols("x0:1000"))
    for kind, reference in (("polynomial", QUARTIC), ("number", 0.5), ("roots", [1.0, 2.0])):
        verdict = _judge(kind, {}, [answer], [reference])
        assert verdict.fractions == (0.0,) and len(verdict.messages[0]) < 300, kind


def test_an_answer_slower_than_its_share_is_an_error_and_the_others_keep_their_credit():
    budget = Budget(2.0, 2)
    slow = (s + sympy.Symbol("M_q") + 1)**300 - 1
    first = _judge("expression", {"timeout": 30.0, "symbols": ["s", "M_q"]}, [slow],
                   [sympy.expand((s + 1)**3)], budget)
    assert first.error.startswith("the answer could not be judged within the grader's limits")
    second = _judge("number", {}, [0.5], [0.5], budget)
    assert second.fractions == (1.0,) and second.error == ""


def test_figures_of_many_equal_points_build_their_trees_on_the_distinct_ones(monkeypatch):
    sizes = []
    real = scipy.spatial.cKDTree

    def counting(data, *args, **kwargs):
        sizes.append(len(data))
        return real(data, *args, **kwargs)

    monkeypatch.setattr(scipy.spatial, "cKDTree", counting)
    check = build("locus", {})
    want = check.read_reference(SYSTEM)
    sizes.clear()
    pole = complex(np.roots(SYSTEM["den"])[0])     # on the locus: its copies mark it, once
    points = np.full(450_000, pole)
    figure = {"$figure": {"axes": [{"xlabel": "", "ylabel": "", "lines": [
        {"x": points.real.tolist(), "y": points.imag.tolist(), "label": ""}]}]}}
    result = judge_encoded(check, True, ("fig",), [figure], [want], False, True)
    assert result["results"][0][0] == 0.0
    student_trees = [n for n in sizes if n not in (len(np.unique(want.true.points)),
                                                   len(np.unique(want.other.points)),
                                                   len(want.true.samples.points))]
    assert student_trees and max(student_trees) <= 2


# -- extreme and non-finite numbers ----------------------------------------------------------

def test_a_huge_integer_fails_its_answer_only():
    verdict = _judge("number", {}, [10**400, 0.5], [0.5, 0.5])
    assert verdict.error == "" and verdict.fractions == (0.0, 1.0)
    assert "not a finite number" in verdict.messages[0]


@pytest.mark.parametrize("kind, reference, answer", [
    ("number", 0.124, math.nan),
    ("number", 0.124, math.inf),
    ("complex", 1 + 1j, complex(math.nan, 1.0)),
    ("complex", 1 + 1j, complex(1e308, 1e308)),
    ("roots", [1.0, 2.0], [math.nan, math.nan]),
    ("roots", [1.0, 2.0], [1e308 + 1e308j, -1e308 - 1e308j]),
    ("polynomial", QUARTIC, [1e308 + 1e308j] * 5),
    ("polynomial", QUARTIC, [1e-320, 1.0, 1.0, 1.0, 1.0]),
    ("polynomial", QUARTIC, [math.nan] * 5),
    ("angles", [45.0, 135.0], [math.nan, math.nan]),
    ("angles", [45.0, 135.0], [1e308, -1e308]),
    ("intervals", [[-math.inf, -1.0]], [[-math.inf, math.nan]]),
    ("intervals", [[-math.inf, -1.0]], [[-10**400, -1.0]]),
    ("intervals", [[-math.inf, -1.0]], [[-1.7e308, -1.0]]),
])
def test_non_finite_and_extreme_answers_never_earn_credit(kind, reference, answer):
    verdict = _judge(kind, {}, [answer], [reference])
    assert verdict.error == "" and verdict.fractions == (0.0,), verdict.messages


def test_a_locus_at_the_float_limits_earns_nothing_and_still_draws():
    gains = np.array([0.0, 1e308, -1e308, 1.0])
    roots = np.full((4, 4), 1.7e308 + 1.7e308j)
    verdict = _judge("locus", {}, [gains, roots], [SYSTEM])
    assert verdict.error == "" and verdict.fractions == (0.0,)
    points = {"$figure": {"axes": [{"xlabel": "", "ylabel": "", "lines": [
        {"x": [1.7e308, -1.7e308, 1e308, 0.0], "y": [1.7e308, 0.0, -1e308, 0.0], "label": ""}]}]}}
    check = build("locus", {})
    result = judge_encoded(check, True, ("fig",), [points], [check.read_reference(SYSTEM)],
                           False, True)
    assert result["results"][0][0] == 0.0
    student = tuple(Curve(tuple(x), tuple(y)) for x, y in result["curves"])
    png = locus_png(LocusPicture(reference=(Curve((0.0, -1.0), (0.0, 1.0)),), student=student))
    assert png.startswith(b"\x89PNG")


@pytest.mark.parametrize("x, y", [
    ((1.7e308, -1.7e308), (1.7e308, -1.7e308)),
    ((math.nan, math.inf, -math.inf), (0.0, 1.0, 2.0)),
    ((5e-324, -5e-324), (5e-324, 0.0)),
    (tuple(np.full(100_000, 0.25)), tuple(np.full(100_000, 0.25))),
])
def test_feedback_figures_never_raise(x, y):
    for reference in ((Curve((0.0, -1.0), (0.0, 1.0)),), ()):
        assert locus_png(LocusPicture(reference=reference, student=(Curve(x, y),))) \
            .startswith(b"\x89PNG")


# -- no lookup oracle ------------------------------------------------------------------------

def test_feedback_lists_no_more_of_a_students_values_than_the_reference_has():
    reference = [-1.0, -2.0, -3.0, -4.0]
    candidates = list(np.linspace(-10.0, 10.0, 100))
    verdict = _judge("roots", {}, [candidates], [reference])
    assert verdict.fractions == (0.0,) and "-2" not in verdict.messages[0]
    wrong = [-1.0, 5.0, 6.0, 7.0]
    message = _judge("roots", {}, [wrong], [reference]).messages[0]
    assert message.count(", ") <= len(reference)


# -- failures of the grader ------------------------------------------------------------------

def test_a_failure_of_the_grader_on_one_answer_is_that_questions_error(caplog):
    with caplog.at_level(logging.ERROR, logger="rootlocus_grader.judge"):
        verdict = judge_bounded(SimpleNamespace(), False, ("x",), [1.0], [1.0], reveal=False,
                                picture=False, budget=Budget(10.0, 1), context="anna, q1")
    assert verdict.error == FAILED_MESSAGE
    assert "anna, q1" in caplog.text


def test_a_failure_while_judging_one_question_leaves_the_others_judged(monkeypatch):
    from nbformat.v4 import new_notebook

    from rootlocus_grader.execute.notebook import Execution
    from rootlocus_grader.prepare.sanitize import Instrumented
    from rootlocus_grader.run import pipeline

    questions = [SimpleNamespace(id=q, points=1.0, answers=("x",), kind="number", hint="",
                                 reveal=False, system=None) for q in ("q1", "q2")]
    lesson = SimpleNamespace(questions=questions)
    real = pipeline.judge_question

    def judge_question(question, *args, **kwargs):
        if question.id == "q1":
            raise RuntimeError("a bug of ours")
        return real(question, *args, **kwargs)

    monkeypatch.setattr(pipeline, "judge_question", judge_question)
    instrumented = Instrumented(notebook=new_notebook(), probes=(), nonce="n")
    execution = Execution(new_notebook(), (), 0.0)
    references = pipeline.References(encoded={}, values={})
    checks = {"q1": build("number", {}), "q2": build("number", {})}
    results = pipeline.judge_run(lesson, checks, instrumented, execution, references, {})
    assert [r.status for r in results] == ["error", "tampered"]
    assert results[0].message.startswith(FAILED_MESSAGE)
