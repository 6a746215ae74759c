"""Check specs: a good spec loads into frozen data; every kind of bad spec names its fault."""

from __future__ import annotations

import dataclasses
import textwrap
from pathlib import Path

import numpy as np
import pytest

from rootlocus_grader.judge.registry import build
from rootlocus_grader.errors import ReferenceValueError, SpecError
from rootlocus_grader.author.spec import FORMAT, LessonSpec, forms, load_spec

GOOD = """
format = 1
title = "Modes of motion"

[[questions]]
id = "q1"
points = 2
answers = ["omega_ph", "zeta_ph"]
check = "number"
rtol = 1e-2
hint = "The phugoid is the slow mode."

[[questions]]
id = "q2-roots"
points = 3
answers = ["poles"]
check = "roots"
reveal = true

[[questions]]
id = "q3"
points = 1.5
answers = ["asymptotes"]
check = "angles"
tol_deg = 1

[[questions]]
id = "q4"
points = 4
answers = ["gains", "roots"]
check = "locus"
system = ["num", "den"]
sign = -1

[[questions]]
id = "q5"
points = 2
answers = ["locus_figure"]
check = "locus"
system = ["num", "den"]
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "lesson.checks.toml"
    path.write_text(textwrap.dedent(text))
    return path


def test_a_good_spec_loads(tmp_path):
    spec = load_spec(write(tmp_path, GOOD))
    assert isinstance(spec, LessonSpec)
    assert spec.format == FORMAT and spec.title == "Modes of motion"
    assert [q.id for q in spec.questions] == ["q1", "q2-roots", "q3", "q4", "q5"]
    q1, q2, q3, q4, q5 = spec.questions
    assert q1.answers == ("omega_ph", "zeta_ph") and q1.points == 2.0
    assert repr(q1.check) == repr(build("number", {"rtol": 1e-2}))
    assert dict(q1.params) == {"rtol": 1e-2}
    assert q1.hint.startswith("The phugoid") and q1.reveal is False
    assert q2.reveal is True and q2.kind == "roots"
    assert q3.check.tol_deg == 1
    assert q4.system == ("num", "den") and q4.sign == -1
    assert q5.sign == 1 and q1.system is None and q1.sign is None
    assert spec.question("q3") is q3
    with pytest.raises(KeyError, match="q1, q2-roots"):
        spec.question("q9")
    with pytest.raises(dataclasses.FrozenInstanceError):
        q1.points = 5
    with pytest.raises(TypeError):
        q1.params["rtol"] = 1  # read-only


def question(**keys: object) -> str:
    base = {"id": '"q1"', "points": "1", "answers": '["x"]', "check": '"number"'}
    base.update({k: v for k, v in keys.items() if v is not None})
    lines = [f"{k} = {v}" for k, v in base.items() if v != "DROP"]
    return 'format = 1\ntitle = "t"\n[[questions]]\n' + "\n".join(lines) + "\n"


BAD = {
    "toml syntax": ('format = 1\ntitle = "t\n', r"TOML syntax error: .*line 2"),
    "format version": ('format = 2\ntitle = "t"\n', "format 2 is not supported"),
    "format as string": ('format = "1"\ntitle = "t"\n', "key 'format'"),
    "no title": ("format = 1\n", "key 'title'"),
    "no questions": ('format = 1\ntitle = "t"\n', "key 'questions'"),
    "unknown top key": ('format = 1\ntitle = "t"\nrtol = 1\n', "unknown top-level key 'rtol'"),
    "bad id": (question(id='"Q1"'), "question #1: key 'id': 'Q1' is not a valid id"),
    "missing id": (question(id="DROP"), "key 'id': None"),
    "zero points": (question(points="0"), "question 'q1': key 'points': 0 is not a positive"),
    "negative points": (question(points="-1"), "key 'points'"),
    "bool points": (question(points="true"), "key 'points'"),
    "empty answers": (question(answers="[]"), "key 'answers': list the variables"),
    "bad answer name": (question(answers='["2x"]'), "'2x' is not a Python variable name"),
    "keyword answer": (question(answers='["lambda"]'), "'lambda' is not a Python variable"),
    "repeated answer": (question(answers='["x", "x"]'), "listed twice"),
    "unknown kind": (question(check='"numbr"'), "key 'check': unknown check kind 'numbr'"),
    "unknown param": (question(rtl="1e-3"), "key 'rtl': check 'number' has no parameter 'rtl'"),
    "bad param": (question(rtol="-1"), "key 'rtol': check 'number': parameter 'rtol'"),
    "bad reveal": (question(reveal='"yes"'), "key 'reveal'"),
    "bad hint": (question(hint="3"), "key 'hint'"),
    "system on number": (question(system='["n", "d"]'), "only a check = \"locus\" question"),
    "locus without system": (question(check='"locus"'), "key 'system': a locus question needs"),
    "locus bad sign": (question(check='"locus"', system='["n", "d"]', sign="2"), "key 'sign'"),
    "locus three answers": (question(check='"locus"', system='["n", "d"]',
                                     answers='["a", "b", "c"]'), "[gains, roots]"),
}


@pytest.mark.parametrize("text, words", BAD.values(), ids=BAD.keys())
def test_bad_specs_raise_spec_error_naming_the_fault(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(SpecError, match=words.replace("[", r"\[").replace("(", r"\(")
                       if "line" not in words else words) as caught:
        load_spec(path)
    assert str(path) in str(caught.value)


def test_duplicate_ids_and_shared_answers(tmp_path):
    twice = GOOD + '\n[[questions]]\nid = "q1"\npoints = 1\nanswers = ["other"]\ncheck = "number"\n'
    with pytest.raises(SpecError, match="the id 'q1' is used twice"):
        load_spec(write(tmp_path, twice))
    shared = GOOD + '\n[[questions]]\nid = "q9"\npoints = 1\nanswers = ["poles"]\ncheck = "roots"\n'
    with pytest.raises(SpecError, match="'poles' is already an answer of question 'q2-roots'"):
        load_spec(write(tmp_path, shared))


def test_missing_file(tmp_path):
    with pytest.raises(SpecError, match="no such check spec"):
        load_spec(tmp_path / "absent.checks.toml")


def test_forms_from_references(tmp_path):
    spec = load_spec(write(tmp_path, GOOD))
    den = [1.0, 2.57, 9.68, 0.202, 0.0]
    references = {
        "q1": {"omega_ph": 0.124, "zeta_ph": 0.0678},
        "q2-roots": {"poles": np.roots([1.0, 2.57, 9.68, 0.202, 0.145])},
        "q3": {"asymptotes": [45.0, 135.0, 225.0, 315.0]},
        "q4": {"num": [1.0], "den": den},
        "q5": {"num": [1.0], "den": den},
    }
    assert forms(spec, references) == {
        "q1": {"omega_ph": {"kind": "number"}, "zeta_ph": {"kind": "number"}},
        "q2-roots": {"poles": {"kind": "roots", "count": 4, "complex": True}},
        "q3": {"asymptotes": {"kind": "angles", "count": 4}},
        "q4": {"gains": {"kind": "gains"}, "roots": {"kind": "locus_roots", "columns": 4}},
        "q5": {"locus_figure": {"kind": "figure"}},
    }
    # plain literals only: they are written into the released notebook with repr
    text = repr(forms(spec, references))
    assert "0.124" not in text and "array" not in text


def test_forms_need_usable_references(tmp_path):
    spec = load_spec(write(tmp_path, GOOD))
    with pytest.raises(ReferenceValueError, match="no value for omega_ph"):
        forms(spec, {})
    references = {"q1": {"omega_ph": 1.0, "zeta_ph": 1.0}, "q2-roots": {"poles": "x"}}
    with pytest.raises(ReferenceValueError, match="question 'q2-roots', answer poles"):
        forms(spec, references)
