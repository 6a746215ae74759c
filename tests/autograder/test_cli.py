"""The command line: questions, exit statuses for instructor mistakes, the bwrap refusal, demo."""

from __future__ import annotations

import io
import json
import tomllib

import pytest

from lesson_fixture import MINI, MINI_SPEC
from rootlocus_grader.cli import demo_lesson, main


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    code = main(argv, stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


def test_questions_json_lists_the_spec():
    code, out, _ = _run(["questions", str(MINI), "--json"])
    spec = tomllib.loads(MINI_SPEC.read_text())["questions"]
    assert code == 0
    assert json.loads(out) == [{"id": q["id"], "points": q["points"], "kind": q["check"],
                                "answers": q["answers"]} for q in spec]


def test_questions_as_text():
    code, out, _ = _run(["questions", str(MINI)])
    assert code == 0 and len(out.strip().splitlines()) == 4 and "locus" in out


def test_an_unknown_lesson_is_an_instructor_error(tmp_path):
    code, _, err = _run(["questions", str(tmp_path / "nope.ipynb")])
    assert code == 1 and "does not exist" in err


def test_a_missing_submission_path_is_an_instructor_error(tmp_path):
    code, _, err = _run(["grade", str(MINI), str(tmp_path / "missing.ipynb"), "--out",
                         str(tmp_path / "o"), "--sandbox", "none"])
    assert code == 1 and "does not exist" in err
    assert not (tmp_path / "o" / "grades.csv").exists()


@pytest.mark.parametrize("flags", [["--jobs", "0"], ["--cell-timeout", "-1"],
                                   ["--sandbox", "docker"]])
def test_bad_flags_exit_with_2(tmp_path, flags):
    with pytest.raises(SystemExit) as stop:
        main(["grade", str(MINI), str(MINI), "--out", str(tmp_path), *flags],
             stdout=io.StringIO(), stderr=io.StringIO())
    assert stop.value.code == 2


@pytest.mark.parametrize(("flags", "drawn"), [([], False), (["--figures"], True)])
def test_figures_are_drawn_only_when_asked(flags, drawn):
    from rootlocus_grader.cli import _options, build_parser

    args = build_parser().parse_args(["grade", str(MINI), str(MINI), "--out", "o", *flags])
    assert _options(args).figures is drawn


def test_grade_help_documents_figures(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["grade", "--help"])
    assert stop.value.code == 0 and "--figures" in capsys.readouterr().out


def test_missing_bubblewrap_is_refused_with_the_install_command(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))          # a PATH without bwrap
    fresh = ["--backend", "fresh"]                      # the fork backend needs no bwrap
    code, _, err = _run(["grade", str(MINI), str(MINI), "--out", str(tmp_path / "o"), *fresh])
    assert code == 1 and "apt-get install bubblewrap" in err and "--sandbox none" in err
    assert not (tmp_path / "o").exists()
    code, _, err = _run(["release", str(MINI), "--out", str(tmp_path / "r"), *fresh])
    assert code == 1 and "apt-get install bubblewrap" in err
    assert not (tmp_path / "r").exists()


@pytest.mark.kernel
def test_release_refuses_a_solution_that_does_not_score_full_marks(tmp_path):
    import nbformat

    lesson = nbformat.read(str(MINI), as_version=4)
    for cell in lesson.cells:
        if cell.metadata.get("nbgrader", {}).get("grade_id") == "q2":
            cell.source = cell.source.replace("poles = np.roots(den)", "poles = 1 / 0")
    broken = tmp_path / "broken.ipynb"
    nbformat.write(lesson, str(broken))
    (tmp_path / "broken.checks.toml").write_text(MINI_SPEC.read_text())
    code, _, err = _run(["release", str(broken), "--out", str(tmp_path / "r"),
                         "--sandbox", "none"])
    assert code == 1 and "nothing was released" in err and "q2 (error" in err
    assert "ZeroDivisionError" in err
    assert not (tmp_path / "r" / "broken.ipynb").exists()


@pytest.mark.kernel
@pytest.mark.sandbox
def test_demo_prints_the_gradebook(tmp_path):
    code, out, _ = _run(["demo", "--out", str(tmp_path), "--cell-timeout", "3"])
    assert code == 0
    lines = out.splitlines()
    table = lines[lines.index(next(l for l in lines if l.startswith("student"))):]
    totals = {row.split()[0]: row.split()[1] for row in table[2:]}
    assert list(totals) == ["blank", "cheating", "correct", "crashing", "looping",
                            "partly_wrong"]                 # the gradebook's order: by student
    demo_spec = demo_lesson().with_name(demo_lesson().stem + ".checks.toml")
    possible = sum(q["points"] for q in tomllib.loads(demo_spec.read_text())["questions"])
    assert totals["correct"] == f"{possible}/{possible}"
    assert totals["cheating"] == totals["blank"] == f"0/{possible}"
    assert (tmp_path / "grading" / "grades.csv").is_file()
