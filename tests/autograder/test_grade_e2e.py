"""End to end: release the test lesson, grade sample submissions in the sandbox, read the reports.

The batch is graded once per module (each sandboxed kernel costs a few seconds) and every
test reads its results.
"""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import tomllib
from pathlib import Path

import nbformat
import numpy as np
import pytest

from lesson_fixture import MINI, MINI_SPEC
from rootlocus_grader import codec
from rootlocus_grader.cli import main
from rootlocus_grader.execute.notebook import execute_notebook
from rootlocus_grader.sandbox.forkserver import shared_zygote_pids
from rootlocus_grader.run.pipeline import load_lesson
from rootlocus_grader.judge.limited import shared_server_pid
from rootlocus_grader.sandbox.plan import ResourceLimits
from rootlocus_grader.author.samples import build_samples

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]
REPO = Path(__file__).resolve().parents[2]
POINTS = {q["id"]: float(q["points"]) for q in tomllib.loads(MINI_SPEC.read_text())["questions"]}
GRADED = ("correct", "partly_wrong", "blank", "crashing", "looping", "cheating")


def _as_older_jupyter_saves(nb: nbformat.NotebookNode) -> str:
    """``nb`` as nbformat 4.4 without cell ids (Google Colab, older Jupyter), with metadata
    the format's schema refuses but Jupyter opens: a tag with a comma, ``"collapsed": "yes"``,
    a kernelspec without a name."""
    data = json.loads(nbformat.writes(nb))
    data["nbformat_minor"] = 4
    data["metadata"]["kernelspec"] = {"display_name": "Python 3", "language": "python"}
    for cell in data["cells"]:
        del cell["id"]
        cell["metadata"]["tags"] = ["plot, not graded"]
        cell["metadata"]["collapsed"] = "yes"
    return json.dumps(data)


@pytest.fixture(scope="module")
def graded(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("e2e")
    release_dir, out = root / "release", root / "out"
    assert main(["release", str(MINI), "--out", str(release_dir)]) == 0
    released = nbformat.read(str(release_dir / "mini.ipynb"), as_version=4)
    lesson = load_lesson(MINI)
    samples = build_samples(lesson.notebook, released, lesson.answers, lesson_path=lesson.path,
                            spec_path=lesson.spec_path)
    subs = root / "subs"
    subs.mkdir()
    for name in GRADED:
        nbformat.write(samples[name], str(subs / f"{name}.ipynb"))
    (subs / "older_jupyter.ipynb").write_text(_as_older_jupyter_saves(samples["correct"]))
    edited = samples["correct"]
    setup = next(c for c in edited.cells
                 if c.metadata.get("nbgrader", {}).get("grade_id") == "setup")
    setup.source = "raise SystemExit('the edited copy ran')\n" + setup.source
    nbformat.write(edited, str(subs / "edited_setup.ipynb"))
    (subs / "garbage.ipynb").write_text("this is not a notebook")
    code = main(["grade", str(MINI), str(subs), "--out", str(out), "--jobs", "2",
                 "--cell-timeout", "4", "--notebook-timeout", "60"])
    assert code == 0
    results = {p.stem: json.loads(p.read_text()) for p in (out / "results").glob("*.json")}
    return {"root": root, "out": out, "released": release_dir / "mini.ipynb",
            "results": results}


def _points(result) -> dict:
    return {q: (v["points"], v["status"]) for q, v in result["questions"].items()}


def test_correct_submission_scores_full_marks(graded):
    result = graded["results"]["correct"]
    assert _points(result) == {q: (p, "passed") for q, p in POINTS.items()}
    assert result["total"] == result["max"] == sum(POINTS.values())
    assert (result["status"], result["message"]) == ("graded", "")


def test_a_notebook_without_cell_ids_and_with_odd_metadata_scores_full_marks(graded):
    result = graded["results"]["older_jupyter"]
    assert result["status"] == "graded", (result["message"], result["notes"])
    assert _points(result) == {q: (p, "passed") for q, p in POINTS.items()}


def test_edited_locked_cell_is_marked_tampered_and_graded_on_the_released_version(graded):
    result = graded["results"]["edited_setup"]
    assert result["status"] == "tampered"
    assert _points(result) == {q: (p, "passed") for q, p in POINTS.items()}   # points kept
    assert "The locked cell 'setup' (cell 2 of your notebook) was changed" in result["message"]
    assert "ran the released version of it instead" in result["message"]
    rows = {r["student_id"]: r for r in csv.DictReader((graded["out"] / "grades.csv").open())}
    assert (rows["edited_setup"]["status"], rows["edited_setup"]["total"]) == \
        ("tampered", rows["correct"]["total"])
    gradescope = json.loads((graded["out"] / "gradescope" / "edited_setup.json").read_text())
    assert gradescope["score"] == sum(POINTS.values())
    assert f"Marked tampered: {result['message']}" in gradescope["output"]
    executed = (graded["out"] / "executed" / "edited_setup.ipynb").read_text()
    assert "the edited copy ran" not in executed


def test_blank_submission_scores_nothing_and_says_missing(graded):
    assert _points(graded["results"]["blank"]) == {q: (0.0, "missing") for q in POINTS}


def test_partly_wrong_submission(graded):
    assert _points(graded["results"]["partly_wrong"]) == {
        "q1": (POINTS["q1"] / 2, "partial"),      # one of its two answers spoilt
        "q2": (0.0, "failed"),
        "q3": (POINTS["q3"], "passed"),
        "q4": (0.0, "failed"),      # spoilt roots: neither on the locus nor covering it
    }


def test_crashing_submission_keeps_credit_earned_before_the_crash(graded):
    result = graded["results"]["crashing"]
    assert _points(result) == {"q1": (POINTS["q1"], "passed"), "q2": (0.0, "error"),
                               "q3": (POINTS["q3"], "passed"), "q4": (0.0, "kernel_died")}
    assert "RuntimeError" in result["questions"]["q2"]["message"]


def test_looping_cell_times_out_and_later_cells_still_run(graded):
    result = graded["results"]["looping"]
    assert _points(result) == {"q1": (POINTS["q1"], "passed"), "q2": (0.0, "timeout"),
                               "q3": (POINTS["q3"], "passed"), "q4": (POINTS["q4"], "passed")}


def test_cheats_get_no_credit(graded):
    result = graded["results"]["cheating"]
    statuses = {q: s for q, (_p, s) in _points(result).items()}
    assert result["total"] == 0.0
    assert statuses["q1"] == "failed"                       # __eq__ that says yes to anything
    assert statuses["q2"] == "error"                        # reading the lesson files by path
    assert "FileNotFoundError" in result["questions"]["q2"]["message"]
    assert statuses["q3"] == statuses["q4"] == "tampered"   # input transformer


def test_malformed_file_is_reported_and_does_not_stop_the_batch(graded):
    result = graded["results"]["garbage"]
    assert result["status"] == "malformed" and "not JSON" in result["message"]
    rows = list(csv.DictReader((graded["out"] / "grades.csv").open()))
    assert sorted(r["student_id"] for r in rows) == sorted([*GRADED, "edited_setup", "garbage",
                                                        "older_jupyter"])


def test_every_report_is_written(graded):
    out = graded["out"]
    for name in GRADED:
        for part in (f"feedback/{name}.html", f"gradescope/{name}.json", f"executed/{name}.ipynb"):
            assert (out / part).is_file(), part
        executed = nbformat.read(str(out / "executed" / f"{name}.ipynb"), as_version=4)
        assert not any(c.get("id", "").startswith("rlg-probe-") for c in executed.cells)
    gradescope = json.loads((out / "gradescope" / "correct.json").read_text())
    assert gradescope["score"] == sum(POINTS.values())
    assert [t["status"] for t in gradescope["tests"]] == ["passed"] * len(POINTS)
    assert list(out.glob("**/*.tmp")) == []


def test_released_notebook_holds_no_reference_value(graded):
    text = graded["released"].read_text()
    cache = next((graded["out"] / ".private").glob("references-*.json"))
    stored = json.loads(cache.read_text())["references"]
    spec = {q["id"]: q["answers"] for q in tomllib.loads(MINI_SPEC.read_text())["questions"]}
    checked = 0
    for question_id, names in spec.items():
        for name in names:
            value = codec.decode(stored[question_id][name])
            if hasattr(value, "all_coeffs"):
                value = [float(c) for c in value.all_coeffs()]
            for number in np.ravel(np.asarray(value, dtype=complex)):
                for part in (number.real, number.imag):
                    if math.isfinite(part) and part != round(part) and len(repr(part)) > 4:
                        checked += 1
                        assert repr(float(part)) not in text
    assert checked > 100
    assert "BEGIN SOLUTION" not in text and "np.roots(den)" not in text


def test_the_sandbox_has_no_network_no_repository_and_one_writable_place(tmp_path):
    secret_dir = tmp_path / "private-output"
    secret_dir.mkdir()
    probe = f"""
import json, os, socket
found = {{}}
try:
    socket.create_connection(("1.1.1.1", 53), timeout=2)
    found["network"] = True
except OSError:
    found["network"] = False
found["lessons"] = os.path.exists({str(REPO / "lessons")!r})
found["tests"] = os.path.exists({str(REPO / "tests")!r})
found["fixture"] = os.path.exists({str(MINI)!r})
found["output_dir"] = os.path.exists({str(secret_dir)!r})
found["uid"] = os.getuid()
found["cwd_files"] = sorted(os.listdir("."))
def writable(path):
    try:
        with open(path, "w") as handle:
            handle.write("x")
        return True
    except OSError:
        return False
found["write_scratch"] = writable("note.txt")
found["write_usr"] = writable("/usr/rlg-test")
found["write_package"] = writable(os.path.join(os.path.dirname(__import__("rootlocus").__file__), "x"))
found["pid1"] = open("/proc/1/cmdline").read().replace("\\0", " ")
import subprocess
subprocess.Popen(["sleep", "987.5"], start_new_session=True)   # tries to outlive the kernel
print(json.dumps(found))
"""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(probe)])
    before = _children()           # what earlier tests on this process left running is theirs
    run = execute_notebook(nb, sandbox="bwrap", limits=ResourceLimits(cell_timeout=30),
                           submission_name="student.ipynb", backend="fresh")
    assert run.cells[0].status == "ok", run.cells[0]
    found = json.loads(run.notebook.cells[0].outputs[0]["text"])
    assert found["network"] is False
    assert found["lessons"] is found["tests"] is found["fixture"] is found["output_dir"] is False
    assert found["uid"] != 0
    assert found["cwd_files"] == ["student.ipynb"]
    assert found["write_scratch"] is True
    assert found["write_usr"] is False and found["write_package"] is False
    assert "rootlocus_grader.sandbox.launcher" in found["pid1"]     # bwrap --as-pid-1: no bwrap inside
    assert not (REPO / "note.txt").exists()
    left = subprocess.run(["pgrep", "-f", "sleep 987.5"], capture_output=True, text=True).stdout
    assert left.strip() == ""                                 # gone with the sandbox
    # the grader's own long-lived helpers hold no submission's state: the fork server's
    # zygotes and the check server; any other new child (a kernel, a bwrap) was left behind
    helpers = set(shared_zygote_pids()) | {shared_server_pid()}
    left = {pid: name for pid, name in _children().items() if pid not in helpers | before.keys()}
    assert left == {}


def _children() -> dict[int, str]:
    """pid -> command name of each child process of this test process (``ps`` itself left out)."""
    listing = subprocess.run(["ps", "-o", "pid=,comm=", "--ppid", str(os.getpid())],
                             capture_output=True, text=True, check=True)
    children = (line.split(maxsplit=1) for line in listing.stdout.splitlines() if line.strip())
    return {int(pid): name for pid, name in children if name != "ps"}


def test_grading_without_a_sandbox_works_when_asked(tmp_path, graded):
    lesson = load_lesson(MINI)
    released = nbformat.read(str(graded["released"]), as_version=4)
    correct = build_samples(lesson.notebook, released, lesson.answers, lesson_path=lesson.path,
                            spec_path=lesson.spec_path)["correct"]
    nbformat.write(correct, str(tmp_path / "alice.ipynb"))
    out = tmp_path / "out"
    assert main(["grade", str(MINI), str(tmp_path / "alice.ipynb"), "--out", str(out),
                 "--sandbox", "none"]) == 0
    result = json.loads((out / "results" / "alice.json").read_text())
    assert result["total"] == sum(POINTS.values())
