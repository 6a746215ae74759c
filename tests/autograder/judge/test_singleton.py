"""``singleton = true``: a number question whose text allows a one-element list or array reads
its element; the self-check and the judge read it alike; validate refuses it elsewhere."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy

from rootlocus_grader.author.validate import validate
from rootlocus_grader.codec import decode
from rootlocus_grader.judge.registry import build
from rootlocus_grader.kernel import form_report
from rootlocus_grader.kernel.encode import encode

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from lesson_fixture import MINI, MINI_SPEC  # noqa: E402  (the grader tests' fixture lesson)


def _credit(kind, params, answer, reference):
    return build(kind, params)(decode(encode(answer)), reference).fraction


@pytest.mark.parametrize("answer", [[0.1242], np.array([0.1242]), [np.float32(0.1242)],
                                    [sympy.Rational(1242, 10000)], np.roots([1.0, -0.1242])])
def test_a_one_element_list_reads_as_its_element_only_where_the_spec_allows_it(answer):
    assert _credit("number", {"rtol": 1e-3, "singleton": True}, answer, 0.1242) == 1.0
    assert _credit("number", {"rtol": 1e-3}, answer, 0.1242) == 0.0
    form = build("number", {"singleton": True}).form(0.1242)
    assert form == {"kind": "number", "singleton": True}
    assert form_report(form, encode(answer))[0] is True
    assert form_report({"kind": "number"}, encode(answer))[0] is False


@pytest.mark.parametrize("answer, credit", [
    ([0.2], 0.0), ([0.1242, 0.1242], 0.0), ([[0.1242]], 0.0), (np.array([[0.1242]]), 0.0),
    ([], 0.0), (0.1242, 1.0), (np.array(0.1242), 1.0),
])
def test_singleton_reads_one_element_only(answer, credit):
    assert _credit("number", {"rtol": 1e-3, "singleton": True}, answer, 0.1242) == credit


def test_a_complex_singleton():
    root = np.roots([1.0, 1.2765 - 2.8270j])              # one complex root, as an array
    assert _credit("complex", {"singleton": True}, root, -1.2765 + 2.8270j) == 1.0
    assert _credit("complex", {}, root, -1.2765 + 2.8270j) == 0.0
    assert build("complex", {"singleton": True}).form(1j) == {"kind": "complex",
                                                               "singleton": True}


def test_singleton_must_be_true_or_false():
    with pytest.raises(ValueError, match="'singleton' must be true or false"):
        build("number", {"singleton": 1})


@pytest.mark.parametrize("kind, extra", [("roots", ""), ("polynomial", ""), ("angles", ""),
                                         ("intervals", "")])
def test_validate_refuses_singleton_on_kinds_it_does_not_apply_to(tmp_path, kind, extra):
    lesson, spec = tmp_path / "mini.ipynb", tmp_path / "mini.checks.toml"
    shutil.copy(MINI, lesson)
    text = MINI_SPEC.read_text()
    question = text.split("[[questions]]")[2]          # q2, a roots question
    changed = question.replace('check = "roots"', f'check = "{kind}"\nsingleton = true')
    spec.write_text(text.replace(question, changed))
    messages = [str(problem) for problem in validate(lesson)]
    assert any("question 'q2': key 'singleton': only a question of kind number or complex"
               in message for message in messages), messages


def test_validate_accepts_singleton_on_a_number_question(tmp_path):
    lesson, spec = tmp_path / "mini.ipynb", tmp_path / "mini.checks.toml"
    shutil.copy(MINI, lesson)
    spec.write_text(MINI_SPEC.read_text().replace('rtol = 1e-3\n', 'rtol = 1e-3\nsingleton = true\n', 1))
    assert validate(lesson) == []
