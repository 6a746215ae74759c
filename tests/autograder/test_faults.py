"""Faults of the grader's machine and of kernels: unwritable or full output directories, a write
failing in the middle of a batch, a second run on the same directory, kernels that die.

The batch-layer tests drive :func:`rootlocus_grader.run.batch.run_batch` with a runner that makes
results without kernels (the part under test is what happens around them); the kernel tests
run real crashing notebooks, one batch each, sharing one reference run.
"""

from __future__ import annotations

import copy
import csv
import errno
import json
import os
import subprocess
import threading
import time
from pathlib import Path

import nbformat
import pytest

import rootlocus_grader.run.batch as batch_module
import rootlocus_grader.run.pipeline as grade_module
from batch_fixture import (
    FULL,
    LESSON,
    POINTS,
    copy_references,
    entries_of,
    in_ci,
    seed,
    write_submissions,
)
from lesson_fixture import MINI_SPEC
from rootlocus_grader.run.batch import Done, grading_fingerprint, run_batch, submission_key
from rootlocus_grader.run.outdir import estimate_bytes, output_directory
from rootlocus_grader.cli import main
from rootlocus_grader.errors import KernelStartError, OutputDirectoryError
from rootlocus_grader.execute.notebook import CellRun, Execution
from rootlocus_grader.run.pipeline import GradeOptions, RunPlan, execute_submission, load_lesson
from rootlocus_grader.report.records import QuestionResult, SubmissionResult
from rootlocus_grader.sandbox.plan import ResourceLimits
from rootlocus_grader.prepare.sanitize import is_answer, nbgrader

OPTIONS = GradeOptions(sandbox="none", limits=ResourceLimits(cell_timeout=10))
CLASS = ("anna", "ben", "cleo")


def _run_cli(argv):
    import io

    out, err = io.StringIO(), io.StringIO()
    code = main(argv, stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture
def no_kernels(monkeypatch):
    """Fail the test if the batch gets as far as computing references (a kernel)."""
    def refuse(*_args, **_kwargs):
        raise AssertionError("the batch started work it should have refused")

    monkeypatch.setattr(batch_module, "prepare_batch", refuse)


@pytest.fixture
def tmpfs(tmp_path):
    """Mount small tmpfs file systems (root only); unmounted after the test."""
    mounted: list[Path] = []

    def mount(name: str, options: str) -> Path:
        target = tmp_path / name
        target.mkdir()
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(target)],
                              capture_output=True, text=True)
        if done.returncode != 0:
            message = f"cannot mount a tmpfs here ({done.stderr.strip()}); the test needs root"
            if in_ci():
                pytest.fail(message)
            pytest.skip(message)
        mounted.append(target)
        return target

    yield mount
    for target in reversed(mounted):
        subprocess.run(["umount", str(target)], check=False)


def _submissions(directory: Path) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in CLASS:       # distinct bytes each: the runner below never parses them
        path = directory / f"{name}.ipynb"
        path.write_text(json.dumps({"submission of": name}))
        paths.append(path)
    return paths


class FakeRunner:
    """Grades each job at once with full marks, and remembers which jobs it was given."""

    def __init__(self) -> None:
        self.asked: list[str] = []

    def __call__(self, _batch, pending, fingerprint):
        for job in pending:
            self.asked.append(job.name)
            questions = tuple(QuestionResult(qid, points, points, "passed", "right", "")
                              for qid, points in POINTS.items())
            result = SubmissionResult(job.name, str(job.path), "graded", "", questions, (), 0.1,
                                      FULL)
            yield Done(job=job, key=submission_key(job.path.read_bytes(), fingerprint),
                       result=result)


@pytest.fixture
def fake_batch(monkeypatch):
    monkeypatch.setattr(batch_module, "prepare_batch", lambda *_args: object())


# ----------------------------------------------------------------------------- before any work

@pytest.mark.parametrize("kind", ["under a regular file", "read-only file system"])
def test_an_unwritable_output_directory_is_refused_before_any_work(tmp_path, tmpfs, no_kernels,
                                                                   kind):
    if kind == "under a regular file":
        (tmp_path / "plain.txt").write_text("a file, not a directory")
        out = tmp_path / "plain.txt" / "out"
    else:
        out = tmpfs("readonly", "size=1m,ro") / "out"
    sub = _submissions(tmp_path / "subs")[0]
    code, _, err = _run_cli(["grade", str(LESSON), str(sub), "--out", str(out),
                             "--sandbox", "none"])
    assert code == 1
    assert f"the output directory {str(out)!r} cannot be used: creating it failed" in err
    assert "--out directory that can be created and written" in err


def test_a_disk_too_full_for_the_batch_is_refused_before_any_work(tmp_path, tmpfs, no_kernels):
    disk = tmpfs("tiny", "size=64k")
    subs = _submissions(tmp_path / "subs")
    code, _, err = _run_cli(["grade", str(LESSON), *map(str, subs), "--out", str(disk / "out"),
                             "--sandbox", "none"])
    assert code == 1
    assert f"not enough free space for the reports in {str(disk / 'out')!r}" in err
    assert "grading 3 submissions writes up to about" in err and "nothing was graded" in err
    assert estimate_bytes([p.stat().st_size for p in subs]) > 64 * 1024
    assert list((disk / "out" / "results").iterdir()) == []


def test_a_second_run_on_the_same_directory_is_refused(tmp_path, fake_batch):
    out = tmp_path / "out"
    with output_directory(out):
        with pytest.raises(OutputDirectoryError, match=f"run \\(pid {os.getpid()}\\) is writing"):
            run_batch(load_lesson(LESSON), entries_of(_submissions(tmp_path / "subs")), out, OPTIONS,
                      runner=FakeRunner())
    assert run_batch(load_lesson(LESSON), entries_of(_submissions(tmp_path / "subs")), out, OPTIONS,
                     runner=FakeRunner()).graded == len(CLASS)      # free again afterwards


# ----------------------------------------------------------------------------- during the batch

@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EACCES])
def test_a_failed_write_stops_the_batch_and_the_next_run_resumes(tmp_path, monkeypatch,
                                                                 fake_batch, code):
    lesson, out = load_lesson(LESSON), tmp_path / "out"
    paths = _submissions(tmp_path / "subs")
    real_replace = os.replace

    def replace(source, target, *args, **kwargs):
        if Path(target) == out / "results" / "ben.json":
            raise OSError(code, os.strerror(code), str(source))
        return real_replace(source, target, *args, **kwargs)

    monkeypatch.setattr(os, "replace", replace)
    first = FakeRunner()
    with pytest.raises(OutputDirectoryError) as stop:
        run_batch(lesson, entries_of(paths), out, OPTIONS, runner=first)
    message = str(stop.value)
    assert f"cannot write the reports of 'ben' in {str(out / 'results')!r}: {os.strerror(code)}" \
        in message
    assert "1 of 3 submissions are finished" in message and "run the same command again" in message
    assert first.asked == ["anna", "ben"]          # stopped at once: cleo never started
    anna = json.loads((out / "results" / "anna.json").read_text())
    assert anna["total"] == FULL and len(anna["key"]) == 64
    assert not (out / "results" / "ben.json").exists()
    assert (out / "feedback" / "ben.html").exists()    # a half-written set: graded again below
    assert not (out / "grades.csv").exists() and list(out.rglob("*.tmp")) == []

    monkeypatch.setattr(os, "replace", real_replace)
    (out / "results" / ".cleo.json.left-by-a-kill.tmp").write_text("{")
    second = FakeRunner()
    outcome = run_batch(lesson, entries_of(paths), out, OPTIONS, runner=second)
    assert second.asked == ["ben", "cleo"] and (outcome.graded, outcome.reused) == (2, 1)
    rows = list(csv.DictReader((out / "grades.csv").open()))
    assert [(row["student_id"], float(row["total"])) for row in rows] == [(n, FULL) for n in CLASS]
    assert list(out.rglob("*.tmp")) == []


def test_grading_keys_follow_the_submission_the_lesson_and_the_options(tmp_path):
    lesson = load_lesson(LESSON)
    base = grading_fingerprint(lesson, OPTIONS)
    assert grading_fingerprint(load_lesson(LESSON), OPTIONS) == base
    slower = GradeOptions(sandbox="none", limits=ResourceLimits(cell_timeout=11))
    assert grading_fingerprint(lesson, slower) != base
    assert grading_fingerprint(lesson, GradeOptions(sandbox="bwrap", limits=OPTIONS.limits)) != base
    copy_dir = tmp_path / "lesson"
    copy_dir.mkdir()
    (copy_dir / "mini.ipynb").write_bytes(LESSON.read_bytes())
    (copy_dir / "mini.checks.toml").write_text(MINI_SPEC.read_text() + "\n# one more line\n")
    assert grading_fingerprint(load_lesson(copy_dir / "mini.ipynb"), OPTIONS) != base
    assert submission_key(b"a", base) != submission_key(b"b", base)
    assert submission_key(b"a", base) != submission_key(b"a", grading_fingerprint(lesson, slower))


# ----------------------------------------------------------------------------- dead kernels, faked

def _fake_runs(monkeypatch, outcomes: list[str]) -> list[int]:
    """Make every run of a notebook end as the next of ``outcomes``: ok, died or no_start."""
    calls: list[int] = []

    def run(notebook, names, options, file_name, locked_limits=None, cell_slots=None):
        calls.append(1)
        instrumented = grade_module.instrument(notebook, names, nonce="n" * 32)
        cells = {"ok": (CellRun(0, "ok"),),
                 "died": (CellRun(0, "ok"), CellRun(1, "kernel_died", "the kernel died"),
                          CellRun(2, "not_run", "the kernel died earlier", "kernel_died")),
                 "no_start": (CellRun(0, "not_run", "the kernel did not start", "kernel_died"),
                              CellRun(1, "not_run", "the kernel did not start", "kernel_died"))}
        return instrumented, Execution(instrumented.notebook, cells[outcomes[len(calls) - 1]],
                                       0.1)

    monkeypatch.setattr(grade_module, "_run", run)
    return calls


@pytest.mark.parametrize("outcomes, attempts, died", [
    (["ok"], 1, False), (["died", "ok"], 2, False), (["died", "died"], 2, True),
    (["no_start", "ok"], 2, False)])
def test_a_dead_kernel_is_replaced_once(monkeypatch, outcomes, attempts, died):
    calls = _fake_runs(monkeypatch, outcomes)
    lesson = load_lesson(LESSON)
    plan = RunPlan(released=lesson.notebook, answers=lesson.answers, options=OPTIONS)
    executed = execute_submission(plan, LESSON.read_bytes(), name="anna")
    assert (len(calls), executed.attempts) == (attempts, attempts)
    assert grade_module.kernel_died(executed.execution) is died


def test_a_kernel_that_never_starts_stops_the_batch(monkeypatch):
    calls = _fake_runs(monkeypatch, ["no_start", "no_start"])
    lesson = load_lesson(LESSON)
    plan = RunPlan(released=lesson.notebook, answers=lesson.answers, options=OPTIONS)
    with pytest.raises(KernelStartError, match="no kernel could be started for the submission "
                                               "'anna', twice"):
        execute_submission(plan, LESSON.read_bytes(), name="anna")
    assert len(calls) == 2


def test_a_kernel_that_never_starts_stops_the_batch_from_the_judging_thread():
    """The local runner runs a submission on one thread and judges it on another: the
    running half's host fault must reach the judging half as itself, and stop the batch."""
    error = KernelStartError("no kernel could be started for the submission 'anna', twice")

    def never_starts():
        raise error

    with pytest.raises(KernelStartError) as raised:
        batch_module.settle(None, None, "", batch_module._ran(never_starts))
    assert raised.value is error


# ----------------------------------------------------------------------------- real kernels

CRASHES = {
    "exits": "import os\nos._exit(3)",
    "segfaults": "import ctypes\nctypes.string_at(0)",
    # the memory limit's OOM killer ends a process with SIGKILL; so does this
    "is_killed": "import os, signal\nos.kill(os.getpid(), signal.SIGKILL)",
}


def _with_cell_after_first_answer(notebook: nbformat.NotebookNode,
                                  source: str) -> nbformat.NotebookNode:
    first = next(i for i, cell in enumerate(notebook.cells)
                 if is_answer(cell) and nbgrader(cell).get("grade_id") == next(iter(POINTS)))
    changed = copy.deepcopy(notebook)
    changed.cells.insert(first + 1, nbformat.v4.new_code_cell(source))
    return changed


@pytest.fixture(scope="module")
def seeded(tmp_path_factory):
    root = tmp_path_factory.mktemp("faults")
    samples, seed_dir = seed(root)
    return root, samples, seed_dir


@pytest.fixture(scope="module")
def crashed(seeded) -> dict:
    root, samples, seed_dir = seeded
    notebooks = {name: _with_cell_after_first_answer(samples["correct"], source)
                 for name, source in CRASHES.items()}
    notebooks["steady"] = samples["correct"]
    out = root / "crashes"
    copy_references(seed_dir, out)
    subs = write_submissions(root / "crash-subs", notebooks)
    code, stdout, stderr = _run_cli(["grade", str(LESSON), *map(str, subs), "--out", str(out),
                                     "--jobs", "2", "--cell-timeout", "10"])
    assert code == 0, stderr
    return {name: json.loads((out / "results" / f"{name}.json").read_text())
            for name in notebooks}


@pytest.mark.kernel
@pytest.mark.sandbox
@pytest.mark.parametrize("name", sorted(CRASHES))
def test_a_crashing_kernel_is_retried_once_then_recorded(crashed, name):
    result = crashed[name]
    first = next(iter(POINTS))
    assert result["attempts"] == 2
    assert result["questions"][first] == crashed["steady"]["questions"][first]
    assert (result["questions"][first]["points"], result["questions"][first]["status"]) == \
        (POINTS[first], "passed")
    assert {q: v["status"] for q, v in result["questions"].items() if q != first} == \
        {q: "kernel_died" for q in POINTS if q != first}
    assert any("ran it once more on a fresh kernel; that one died too" in note
               for note in result["notes"])


@pytest.mark.kernel
@pytest.mark.sandbox
def test_a_steady_submission_in_the_same_batch_runs_once(crashed):
    assert crashed["steady"]["attempts"] == 1 and crashed["steady"]["total"] == FULL
    assert crashed["steady"]["notes"] == []


@pytest.mark.kernel
def test_a_kernel_that_dies_only_once_is_graded_from_the_second_run(seeded, tmp_path):
    root, samples, seed_dir = seeded
    marker = tmp_path / "died-once"          # unsandboxed, the kernel can leave a mark
    flaky = _with_cell_after_first_answer(samples["correct"], (
        "import os, pathlib\n"
        f"if not pathlib.Path({str(marker)!r}).exists():\n"
        f"    pathlib.Path({str(marker)!r}).write_text('x')\n"
        "    os._exit(1)"))
    out = tmp_path / "out"
    copy_references(seed_dir, out)
    subs = write_submissions(tmp_path / "subs", {"flaky": flaky})
    code, _, stderr = _run_cli(["grade", str(LESSON), *map(str, subs), "--out", str(out),
                                "--sandbox", "none", "--cell-timeout", "10"])
    assert code == 0, stderr
    result = json.loads((out / "results" / "flaky.json").read_text())
    assert marker.exists() and result["attempts"] == 2 and result["total"] == FULL
    assert any("this grade comes from a second run on a fresh kernel" in note
               for note in result["notes"])


@pytest.mark.kernel
def test_a_disk_filling_up_mid_batch_stops_it_and_the_rerun_resumes(seeded, tmp_path, tmpfs):
    root, samples, seed_dir = seeded
    disk = tmpfs("disk", "size=4m")
    out = disk / "out"
    copy_references(seed_dir, out)
    subs = write_submissions(tmp_path / "subs", {name: samples["correct"] for name in CLASS})
    ballast = disk / "ballast"

    def fill_when_first_result_exists() -> None:
        deadline = time.monotonic() + 120
        while not list((out / "results").glob("*.json")) and time.monotonic() < deadline:
            time.sleep(0.01)
        with ballast.open("wb") as handle:
            try:
                while True:
                    handle.write(b"\0" * 65536)
                    handle.flush()
            except OSError as error:
                assert error.errno == errno.ENOSPC

    filler = threading.Thread(target=fill_when_first_result_exists)
    filler.start()
    argv = ["grade", str(LESSON), *map(str, subs), "--out", str(out), "--sandbox", "none",
            "--cell-timeout", "10"]
    code, _, stderr = _run_cli(argv)
    filler.join()
    assert code == 1, stderr
    assert "No space left on device" in stderr and "run the same command again" in stderr
    assert "cannot write the reports of" in stderr and str(out) in stderr
    kept = {p.stem: json.loads(p.read_text()) for p in (out / "results").glob("*.json")}
    assert 1 <= len(kept) < len(CLASS) and all(r["total"] == FULL for r in kept.values())

    ballast.unlink()
    code, stdout, stderr = _run_cli(argv)
    assert code == 0, stderr
    assert f"; {len(kept)} reused from an earlier run;" in stdout
    rows = list(csv.DictReader((out / "grades.csv").open()))
    assert [(row["student_id"], float(row["total"])) for row in rows] == [(n, FULL) for n in CLASS]
    assert list(out.rglob("*.tmp")) == []


def test_a_file_that_cannot_be_read_becomes_its_own_row_and_the_others_are_keyed(tmp_path):
    # both runners (local and Dask) read a job's file through read_job
    from types import SimpleNamespace

    from rootlocus_grader.run.batch import Job, read_job

    batch = SimpleNamespace(lesson=SimpleNamespace(max_points=FULL), variant="")
    readable = tmp_path / "anna.ipynb"
    readable.write_text(json.dumps({"submission of": "anna"}))
    missing = tmp_path / "ben.ipynb"          # a directory where a file should be
    missing.mkdir()
    jobs = [Job(index=i, path=path, name=path.stem, student_id=path.stem, student_name="")
            for i, path in enumerate((readable, missing))]
    raw, key = read_job(batch, jobs[0], "f00d")
    assert raw == readable.read_bytes() and key == submission_key(raw, "f00d")
    done = read_job(batch, jobs[1], "f00d")
    assert isinstance(done, Done) and done.key == "" and done.job is jobs[1]
    assert done.result.status == "malformed" and done.result.max_points == FULL
    assert done.result.message.startswith("the file could not be read (")
