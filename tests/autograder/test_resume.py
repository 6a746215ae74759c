"""A batch killed with SIGKILL in the middle and run again finishes the rest, reusing what was done.

One real run of ``rootlocus-grader grade`` (a subprocess, sandbox on) is killed as soon as two
results exist; one finished submission is then changed; the same command is run again. The
module's tests read what the two runs left.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from batch_fixture import FULL, LESSON, PARTLY_WRONG, copy_references, seed, write_submissions

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]
GRADER = Path(sys.executable).with_name("rootlocus-grader")
# name -> sample; graded one at a time in this (sorted) order
CLASS = {"a_correct": "correct", "b_blank": "blank", "c_partly": "partly_wrong",
         "d_correct": "correct", "e_blank": "blank"}
EXPECTED = {"correct": FULL, "blank": 0.0, "partly_wrong": PARTLY_WRONG}
CHANGED = "a_correct"     # finished before the kill, then replaced by a blank notebook


def _command(subs: Path, out: Path) -> list[str]:
    return [str(GRADER), "grade", str(LESSON), str(subs), "--out", str(out), "--jobs", "1",
            "--cell-timeout", "10"]


def _finished(out: Path) -> dict[str, dict]:
    found = {}
    for path in (out / "results").glob("*.json"):
        found[path.stem] = json.loads(path.read_text())
    return found


def _stamp(path: Path) -> tuple[int, int]:
    status = path.stat()
    return status.st_ino, status.st_mtime_ns


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("resume")
    samples, seed_dir = seed(root)
    subs, out = root / "subs", root / "out"
    write_submissions(subs, {name: samples[kind] for name, kind in CLASS.items()})
    copy_references(seed_dir, out)

    first = subprocess.Popen(_command(subs, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    deadline = time.monotonic() + 240
    while len(list((out / "results").glob("*.json"))) < 2:
        assert first.poll() is None, first.communicate()
        assert time.monotonic() < deadline, "the first run finished no two submissions in time"
        time.sleep(0.02)
    first.send_signal(signal.SIGKILL)
    first.communicate()
    assert first.returncode == -signal.SIGKILL

    finished = _finished(out)
    assert 2 <= len(finished) < len(CLASS), sorted(finished)
    assert CHANGED in finished
    stamps = {name: {part: _stamp(out / part / f"{name}{suffix}")
                     for part, suffix in (("results", ".json"), ("executed", ".ipynb"),
                                          ("feedback", ".html"))}
              for name in finished}
    grades_after_kill = (out / "grades.csv").exists()
    left_by_kill = sorted(Path(tempfile.gettempdir()).glob(f"rlg-{first.pid}-*"))
    (subs / f"{CHANGED}.ipynb").write_bytes((subs / "b_blank.ipynb").read_bytes())

    second = subprocess.run(_command(subs, out), capture_output=True, text=True, timeout=300)
    return {"out": out, "finished": finished, "stamps": stamps, "second": second,
            "grades_after_kill": grades_after_kill, "left_by_kill": left_by_kill}


def test_the_killed_run_left_whole_results_and_no_gradebook(runs):
    for name, record in runs["finished"].items():
        assert record["name"] == name and len(record["key"]) == 64
    assert runs["grades_after_kill"] is False       # grades.csv only once the batch is done


def test_the_rerun_reuses_the_unchanged_finished_submissions(runs):
    second = runs["second"]
    assert second.returncode == 0, second.stderr
    reused = len(runs["finished"]) - 1               # all finished but the changed one
    assert f"; {reused} reused from an earlier run;" in second.stdout
    for name, stamps in runs["stamps"].items():
        now = {part: _stamp(runs["out"] / part / f"{name}{suffix}")
               for part, suffix in (("results", ".json"), ("executed", ".ipynb"),
                                    ("feedback", ".html"))}
        if name == CHANGED:
            assert now["results"] != stamps["results"] and now["executed"] != stamps["executed"]
        else:
            assert now == stamps, f"{name} was written again"


def test_the_changed_submission_was_graded_again(runs):
    before = runs["finished"][CHANGED]
    after = json.loads((runs["out"] / "results" / f"{CHANGED}.json").read_text())
    assert before["total"] == FULL and after["total"] == 0.0
    assert before["key"] != after["key"]
    assert {q["status"] for q in after["questions"].values()} == {"missing"}


def test_the_gradebook_has_one_right_row_per_submission(runs):
    rows = list(csv.DictReader((runs["out"] / "grades.csv").open()))
    assert [row["student_id"] for row in rows] == sorted(CLASS)
    expected = {name: EXPECTED[kind] for name, kind in CLASS.items()}
    expected[CHANGED] = EXPECTED["blank"]
    assert {row["student_id"]: float(row["total"]) for row in rows} == expected
    for row in rows:
        record = json.loads((runs["out"] / "results" / f"{row['student_id']}.json").read_text())
        assert float(row["total"]) == pytest.approx(record["total"])


def test_nothing_half_written_is_left(runs):
    out = runs["out"]
    assert list(out.rglob("*.tmp")) == []
    names = sorted(CLASS)
    for part, suffix in (("results", ".json"), ("feedback", ".html"), ("gradescope", ".json"),
                         ("executed", ".ipynb")):
        assert sorted(p.name.removesuffix(suffix) for p in (out / part).iterdir()) == names


def test_the_rerun_removed_the_work_directories_the_killed_grader_left(runs):
    # the killed grader could not remove its zygote's directory nor the running kernel's
    assert runs["left_by_kill"], "the killed grader left no work directory to sweep"
    assert [path for path in runs["left_by_kill"] if path.exists()] == []


def test_a_finished_batch_run_again_grades_nothing(runs):
    third = subprocess.run(_command(runs["out"].parent / "subs", runs["out"]),
                           capture_output=True, text=True, timeout=120)
    assert third.returncode == 0, third.stderr
    assert f"; {len(CLASS)} reused from an earlier run;" in third.stdout
    assert os.path.getsize(runs["out"] / "grades.csv") > 0
