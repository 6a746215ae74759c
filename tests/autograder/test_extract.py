"""Extract: answers are read only from the grader's own cells, with this run's nonce."""

from __future__ import annotations

import pytest
from nbformat.v4 import new_code_cell, new_notebook, new_output

from rootlocus_grader.execute.extract import ANSWERS_MIME, read_probe
from rootlocus_grader.prepare.sanitize import Probe

NONCE = "f00dcafe1234"
PROBE = Probe("q1", ("x", "y"), "rlg-probe-abc", 1, (0,))


def _payload(answers, nonce=NONCE, question="q1"):
    return {"nonce": nonce, "question": question, "answers": answers}


def _notebook(probe_outputs, student_outputs=()):
    student = new_code_cell("x = 1")
    student.outputs = list(student_outputs)
    probe = new_code_cell("snapshot")
    probe["id"] = PROBE.cell_id
    probe.outputs = list(probe_outputs)
    return new_notebook(cells=[student, probe])


def _display(data):
    return new_output("display_data", data=data)


def test_a_good_payload_is_kept_encoded_for_the_judge():
    nb = _notebook([_display({ANSWERS_MIME: _payload({"x": 1.5, "y": {"$complex": [1, -2]}})})])
    snapshot = read_probe(nb, PROBE, NONCE)
    assert snapshot.problem == ""
    assert snapshot.values == {"x": 1.5, "y": {"$complex": [1, -2]}}
    assert type(snapshot.values) is dict and type(snapshot.values["y"]) is dict


def test_missing_names_are_missing_and_nothing_is_decoded_here():
    nb = _notebook([_display({ANSWERS_MIME: _payload({"x": {"$sympy": ["__import__", []]}})})])
    snapshot = read_probe(nb, PROBE, NONCE)
    assert snapshot.values["x"] == {"$sympy": ["__import__", []]}
    assert snapshot.values["y"] == {"$missing": True}


@pytest.mark.parametrize("outputs, words", [
    ([], "reported nothing"),
    ([_display({ANSWERS_MIME: _payload({}, nonce="0123456789ab")})], "not the grader's own"),
    ([_display({ANSWERS_MIME: _payload({}, question="q2")})], "not the grader's own"),
    ([_display({ANSWERS_MIME: _payload({})}), _display({ANSWERS_MIME: _payload({})})],
     "more than once"),
    ([_display({ANSWERS_MIME: _payload({}), "text/plain": "hi"})], "unexpected form"),
    ([_display({ANSWERS_MIME: "not a dict"})], "not the grader's own"),
])
def test_payloads_that_are_not_exactly_the_graders_are_refused(outputs, words):
    assert words in read_probe(_notebook(outputs), PROBE, NONCE).problem


def test_a_payload_in_a_student_cell_is_ignored():
    forged = [_display({ANSWERS_MIME: _payload({"x": 2.0, "y": 3.0})})]
    snapshot = read_probe(_notebook([], student_outputs=forged), PROBE, NONCE)
    assert snapshot.problem and snapshot.values == {}


def test_a_missing_probe_cell_is_a_problem():
    nb = _notebook([])
    nb.cells[1]["id"] = "someone-else"
    assert "gone" in read_probe(nb, PROBE, NONCE).problem


def test_answers_keep_the_encoding():
    nb = _notebook([_display({ANSWERS_MIME: _payload({"x": {"$float": "nan"}})})])
    assert read_probe(nb, PROBE, NONCE).values == {"x": {"$float": "nan"}, "y": {"$missing": True}}
