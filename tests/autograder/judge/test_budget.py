"""One judging deadline per submission: a slow honest answer to an early question gets most of
it, and one built to hang costs the questions after it nothing."""

from __future__ import annotations

import time

import numpy as np
import pytest
import sympy

from rootlocus_grader.judge.bounded import (
    JUDGE_SECONDS,
    RESERVE_SECONDS,
    Budget,
    judge_bounded,
)
from rootlocus_grader.judge.expression import equivalence_task
from rootlocus_grader.judge.registry import build
from rootlocus_grader.kernel.encode import encode

s, M_q, L_a = sympy.symbols("s M_q L_alpha")
QUARTIC = [1.0, 2.57, 9.68, 0.202, 0.145]
OLD_EQUAL_SHARE = JUDGE_SECONDS / 7


def test_a_question_may_use_what_is_left_less_a_reserve_for_each_question_after_it():
    budget = Budget(JUDGE_SECONDS, 7)
    assert budget.share() == pytest.approx(JUDGE_SECONDS - 6 * RESERVE_SECONDS)
    budget.charge(8.0)
    assert budget.share() == pytest.approx((JUDGE_SECONDS - 8.0) - 5 * RESERVE_SECONDS)
    for _ in range(5):
        budget.charge(0.0)
    assert budget.share() == pytest.approx(JUDGE_SECONDS - 8.0)


def test_with_very_many_questions_each_still_gets_an_equal_share_of_what_is_left():
    budget = Budget(JUDGE_SECONDS, 100)
    assert budget.share() == pytest.approx(JUDGE_SECONDS / 100)


def _slow_honest_answer() -> tuple[sympy.Expr, sympy.Expr, float]:
    """An expanded polynomial in three symbols, equal to the factored reference, whose
    equivalence takes longer than an equal seventh of the budget to decide on this machine
    (measured here, in this process: the size grows until it does)."""
    for power in range(8, 40, 2):
        reference = (s + M_q + L_a + 1) ** power
        answer = sympy.expand(reference)
        began = time.monotonic()
        assert equivalence_task(answer, reference, 1e-6)[0] == "passed"
        seconds = time.monotonic() - began
        if seconds > 1.5 * OLD_EQUAL_SHARE:
            return answer, reference, seconds
    pytest.skip("no honest answer of the sizes tried was slow enough on this machine")


def _honest_rest() -> list[tuple[str, dict, list, list]]:
    """Six more questions answered right: (kind, params, answers, references)."""
    roots = list(np.roots(QUARTIC))
    gains = np.concatenate([[0.0], np.logspace(-4, 4, 1201)])
    locus_roots = np.array([np.roots(np.polyadd(QUARTIC, k * np.array([1.0, 0.0])))
                            for k in gains])
    return [
        ("number", {"rtol": 1e-3}, [0.1242], [0.1242]),
        ("roots", {"rtol": 1e-4}, [roots], [roots]),
        ("polynomial", {"rtol": 1e-6}, [sympy.Poly(QUARTIC, s)], [QUARTIC]),
        ("angles", {}, [[45.0, 135.0, -45.0, -135.0]], [[45.0, 135.0, 225.0, 315.0]]),
        ("intervals", {}, [[[-sympy.oo, -2], [-1, 0]]], [[[-np.inf, -2.0], [-1.0, 0.0]]]),
        ("locus", {}, [gains, locus_roots], [{"num": [1.0, 0.0], "den": QUARTIC, "sign": 1}]),
    ]


def _judge_all(first, rest):
    budget = Budget(JUDGE_SECONDS, 1 + len(rest))
    verdicts = []
    for kind, params, answers, references in [first, *rest]:
        check = build(kind, params)
        locus = kind == "locus"
        wants = [check.read_reference(r) for r in references]
        names = tuple(f"{kind}{i}" for i in range(len(answers)))
        verdicts.append(judge_bounded(check, locus, names, [encode(a) for a in answers], wants,
                                      reveal=False, picture=False, budget=budget,
                                      context=f"a submission, {kind}"))
    return verdicts


def test_a_slow_honest_first_answer_and_the_answers_after_it_all_earn_their_points():
    answer, reference, seconds = _slow_honest_answer()
    first = ("expression", {"symbols": ["s", "M_q", "L_alpha"]}, [answer], [reference])
    verdicts = _judge_all(first, _honest_rest())
    assert [v.error for v in verdicts] == [""] * 7, (seconds, verdicts[0])
    assert [v.fractions for v in verdicts] == [(1.0,), (1.0,), (1.0,), (1.0,), (1.0,), (1.0,),
                                               (1.0,)]


def test_a_hung_first_answer_is_an_error_and_the_answers_after_it_still_earn_their_points():
    hung = (s + M_q + 1) ** 300 - 1
    first = ("expression", {"symbols": ["s", "M_q"]}, [hung], [sympy.expand((s + 1) ** 3)])
    verdicts = _judge_all(first, _honest_rest())
    assert verdicts[0].error.startswith("the answer could not be judged within the grader's "
                                        "limits")
    assert verdicts[0].fractions == ()
    assert [v.error for v in verdicts[1:]] == [""] * 6
    assert [v.fractions for v in verdicts[1:]] == [(1.0,)] * 6


@pytest.mark.parametrize("tampered, values, status", [
    (None, {}, "missing"),
    ("the answer cell was edited", {}, "tampered"),
])
def test_a_question_that_ends_before_judging_gives_its_reserve_back(tampered, values, status):
    from types import SimpleNamespace

    from rootlocus_grader.execute.extract import Snapshot
    from rootlocus_grader.prepare.sanitize import Probe
    from rootlocus_grader.run.pipeline import judge_question

    question = SimpleNamespace(id="q1", points=1, answers=("x",), kind="number", hint="",
                               reveal=False)
    probe = Probe(question_id="q1", names=("x",), cell_id="grader-q1", cell_index=3,
                  answer_indices=(2,))
    budget = Budget(JUDGE_SECONDS, 3)
    result = judge_question(question, build("number", {}), probe, Snapshot("q1", values), [],
                            {"x": 0.5}, tampered, budget=budget)
    assert result.status == status
    # two questions left: the next may use all but the reserve of the one after it
    assert budget.share() == pytest.approx(JUDGE_SECONDS - RESERVE_SECONDS)
