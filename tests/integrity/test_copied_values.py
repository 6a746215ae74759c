"""Copied values: answers that fit another student's airplane better than the student's own."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rootlocus.aircraft import D_V, L_V, M_q, V_N, g, short_period_matrix
from rootlocus.variants import variant_for
from rootlocus_grader import codec
from rootlocus_grader.author.spec import load_spec
from rootlocus_grader.errors import IntegrityError
from rootlocus_grader.integrity.copied_values import class_copied_values, copied_values

ROOT = Path(__file__).resolve().parents[2]
SECRET = "the instructor's secret for these tests"
STUDENTS = ("ann", "bob", "cy", "dee", "eve")
SPEC = load_spec(ROOT / "lessons" / "04_phugoid_short_period.checks.toml")
QUESTIONS = [SPEC.question("q1"), SPEC.question("q3"), SPEC.question("q6")]


def _references(student: str) -> dict:
    """What the lesson's solution computes for q1, q3 and q6, for the student's airplane."""
    c = {k: float(v) for k, v in variant_for(student, SECRET).condition().items()}
    omega = math.sqrt(c[g] * c[L_V] / c[V_N])
    zeta = c[D_V] / (2 * omega)
    damped = dict(variant_for(student, SECRET).condition())
    damped[M_q] = 2 * damped[M_q]
    F = np.array(short_period_matrix().subs(damped).evalf().tolist(), dtype=float)
    return {
        "q1": {"omega_ph_a": omega, "zeta_ph_a": zeta,
               "period_ph_a": 2 * math.pi / (omega * math.sqrt(1 - zeta**2))},
        # q3's second answer does not depend on the airplane: 60 s period at g = 9.81
        "q3": {"LD_implied": 2 * c[g] / (c[V_N] * c[D_V]), "V_for_60s": 60 * 9.81 / (math.sqrt(2) * math.pi)},
        "q6": {"roots_2mq": np.linalg.eigvals(F)},
    }


@pytest.fixture(scope="module")
def references() -> dict:
    return {student: _references(student) for student in STUDENTS}


def test_honest_answers_are_not_reported(references):
    for student in STUDENTS:
        assert copied_values(student, references[student], references, QUESTIONS) is None


def test_answers_typed_from_another_variant_are_reported_with_both_names(references):
    copied = {qid: dict(values) for qid, values in references["bob"].items()}
    finding = copied_values("ann", copied, references, QUESTIONS)
    assert finding is not None
    assert (finding.student, finding.source_ids) == ("ann", ("bob",))
    names = {(e.question_id, e.name) for e in finding.evidence}
    assert names == {("q1", "omega_ph_a"), ("q1", "zeta_ph_a"), ("q1", "period_ph_a"),
                     ("q3", "LD_implied"), ("q6", "roots_2mq")}
    assert ("q3", "V_for_60s") not in names            # the same for every airplane: no evidence
    assert finding.fits_source == 5 and finding.fits_own == 0
    assert all("tolerance" in e.own or "match" in e.own for e in finding.evidence)


def test_one_copied_answer_is_not_enough(references):
    answers = {qid: dict(values) for qid, values in references["ann"].items()}
    answers["q1"]["omega_ph_a"] = references["cy"]["q1"]["omega_ph_a"]
    assert copied_values("ann", answers, references, QUESTIONS) is None
    assert copied_values("ann", answers, references, QUESTIONS, min_evidence=1) is None  # 4 fit ann
    everything = {qid: dict(values) for qid, values in references["cy"].items()}
    assert copied_values("ann", everything, references, QUESTIONS,
                         min_evidence=5).source_ids == ("cy",)
    assert copied_values("ann", everything, references, QUESTIONS, min_evidence=6) is None


def test_a_mix_that_fits_the_own_variant_better_is_not_reported(references):
    answers = {qid: dict(values) for qid, values in references["ann"].items()}
    answers["q1"]["omega_ph_a"] = references["dee"]["q1"]["omega_ph_a"]
    answers["q1"]["zeta_ph_a"] = references["dee"]["q1"]["zeta_ph_a"]
    assert copied_values("ann", answers, references, QUESTIONS) is None   # 2 fit dee, 3 fit ann


def test_missing_and_wrong_answers_are_no_evidence(references):
    blank = {"q1": {name: codec.MISSING for name in ("omega_ph_a", "zeta_ph_a", "period_ph_a")}}
    assert copied_values("ann", blank, references, QUESTIONS) is None
    wrong = {"q1": {"omega_ph_a": 1.0, "zeta_ph_a": 1.0, "period_ph_a": 1.0}}
    assert copied_values("ann", wrong, references, QUESTIONS) is None


def test_students_with_the_same_variant_are_never_reported(references):
    twins = dict(references)
    twins["zed"] = references["bob"]
    assert copied_values("zed", references["bob"], twins, QUESTIONS) is None
    assert copied_values("bob", references["bob"], twins, QUESTIONS) is None


def test_the_class_report_lists_findings_only(references):
    answers = {student: references[student] for student in STUDENTS}
    answers["eve"] = references["cy"]
    findings = class_copied_values(answers, references, QUESTIONS)
    assert [(f.student, f.source_ids) for f in findings] == [("eve", ("cy",))]
    (source,) = findings[0].sources
    assert (source.handed_in, source.same_values) == (True, 5)     # eve typed cy's own values


def test_bad_inputs_are_refused(references):
    with pytest.raises(IntegrityError, match="no references for student 'nobody'"):
        copied_values("nobody", {}, references, QUESTIONS)
    with pytest.raises(IntegrityError, match="min_evidence"):
        copied_values("ann", {}, references, QUESTIONS, min_evidence=0)


def _rounded(answers: dict, digits: int) -> dict:
    """``answers`` as a student would type them: every number to ``digits`` significant digits."""
    def rounded(value):
        if isinstance(value, np.ndarray):
            return np.array([complex(f"{z.real:.{digits}g}") + 1j * float(f"{z.imag:.{digits}g}")
                             for z in value])
        return float(f"{value:.{digits}g}")
    return {qid: {name: rounded(value) for name, value in values.items()}
            for qid, values in answers.items()}


def test_every_student_sharing_the_fitting_airplane_is_named_with_the_evidence_for_each(
        references):
    class_references = {**references, "fay": references["cy"], "gus": references["cy"]}
    handed_in = {"ann": references["ann"], "cy": references["cy"],
                 "fay": _rounded(references["cy"], 6), "eve": _rounded(references["cy"], 6)}
    findings = class_copied_values(handed_in, class_references, QUESTIONS)
    (finding,) = findings
    assert finding.student == "eve" and finding.fits_source == 5
    # all three with cy's airplane are named; fay handed in exactly eve's numbers, cy her own
    # unrounded ones, gus nothing
    assert finding.source_ids == ("fay", "cy", "gus")
    assert [(s.handed_in, s.same_values) for s in finding.sources] == [
        (True, 5), (True, 0), (False, 0)]
    alone = copied_values("eve", handed_in["eve"], class_references, QUESTIONS)
    assert alone.source_ids == ("cy", "fay", "gus")              # without the class's answers
    assert {s.handed_in for s in alone.sources} == {None}


def test_the_instructors_page_names_every_student_of_the_airplane(references):
    from rootlocus_grader.integrity.page import integrity_page
    answers = {student: references[student] for student in STUDENTS}
    answers["eve"] = references["cy"]
    findings = class_copied_values(answers, {**references, "<i>cy</i>": references["cy"]}, QUESTIONS)
    page = integrity_page("Lesson 4", None, findings)
    # the two students of the airplane are both named, escaped, with the evidence for each
    assert ("<td>eve</td><td>cy: handed in the same values for 5 of the 5<br>"
            "&lt;i&gt;cy&lt;/i&gt;: handed in nothing that was compared</td>") in page
    assert "q1 omega_ph_a" in page and "<i>cy</i>" not in page
