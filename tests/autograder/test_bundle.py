"""The Gradescope autograder bundle, run the way Gradescope runs it.

The bundle is unpacked into ``ROOT/source`` of a directory laid out as Gradescope's autograder
specification describes (``run_autograder`` copied to ``ROOT``, the student's files in
``ROOT/submission``, results expected in ``ROOT/results/results.json``); the root is passed
by an environment variable instead of being ``/autograder``, and the kit is the one this test
runs from (``setup.sh`` would install the bundled wheel into ``/opt/rootlocus-kit``).
"""

from __future__ import annotations

import io
import json
import os
import shutil
import stat
import subprocess
import sys
import zipfile
from pathlib import Path

import nbformat
import pytest

from lesson_fixture import MINI, MINI_SPEC
from rootlocus_grader.author.bundle import PYTHON_VARIABLE, ROOT_VARIABLE, write_bundle
from rootlocus_grader.author.samples import build_samples
from rootlocus_grader.author.spec import load_spec
from rootlocus_grader.errors import SpecError
from rootlocus_grader.run.pipeline import GradeOptions, load_lesson

VISIBILITY = {"q2": "hidden", "q4": "after_due_date"}


def test_a_visibility_gradescope_does_not_know_is_refused(tmp_path):
    spec = tmp_path / "mini.checks.toml"
    spec.write_text(MINI_SPEC.read_text().replace('id = "q2"', 'id = "q2"\nvisibility = "later"'))
    with pytest.raises(SpecError, match="key 'visibility': 'later' is not one of visible, hidden"):
        load_spec(spec)


def test_a_roster_for_a_lesson_without_variants_is_refused_before_anything_runs(tmp_path):
    from rootlocus_grader.errors import BundleError
    from rootlocus_grader.run.roster import parse_roster

    roster = parse_roster("student_id,name,email,section\ns1,Ann,ann@uni.example,A\n")
    with pytest.raises(BundleError, match="has no \\[variants\\] table .* without --roster"):
        write_bundle(load_lesson(MINI), tmp_path / "a.zip", GradeOptions(), roster=roster,
                     secret="0123456789abcdef0123")
    assert not (tmp_path / "a.zip").exists()


@pytest.fixture(scope="module")
def bundle(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("bundle")
    lesson_path = folder / "mini.ipynb"
    shutil.copy(MINI, lesson_path)
    text = MINI_SPEC.read_text()
    for question, visibility in VISIBILITY.items():
        text = text.replace(f'id = "{question}"', f'id = "{question}"\nvisibility = "{visibility}"')
    (folder / "mini.checks.toml").write_text(text)
    lesson = load_lesson(lesson_path)
    zipped = write_bundle(lesson, folder / "autograder.zip", GradeOptions())
    return {"zip": zipped, "lesson": lesson, "folder": folder}


def _unpack(bundle: dict, name: str) -> Path:
    """A fresh Gradescope-like autograder root holding the unpacked bundle."""
    root = bundle["folder"] / name / "autograder"
    source = root / "source"
    with zipfile.ZipFile(bundle["zip"]) as archive:
        for info in archive.infolist():
            target = Path(archive.extract(info, source))
            os.chmod(target, (info.external_attr >> 16) & 0o777)   # as unzip restores modes
    shutil.copy2(source / "run_autograder", root / "run_autograder")
    (root / "submission").mkdir()
    (root / "results").mkdir()
    return root


def _run(root: Path) -> dict:
    env = {**os.environ, ROOT_VARIABLE: str(root), PYTHON_VARIABLE: sys.executable}
    done = subprocess.run([str(root / "run_autograder")], cwd=root, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads((root / "results" / "results.json").read_text())


def _samples(bundle: dict, root: Path) -> dict:
    lesson = bundle["lesson"]
    released = nbformat.read(str(root / "source" / "lesson" / "mini.ipynb"), as_version=4)
    return build_samples(lesson.notebook, released, lesson.answers, lesson_path=lesson.path,
                         spec_path=lesson.spec_path)


def test_the_bundle_holds_what_gradescope_runs_and_no_solution(bundle):
    with zipfile.ZipFile(bundle["zip"]) as archive:
        names = set(archive.namelist())
        modes = {info.filename: (info.external_attr >> 16) & 0o777 for info in archive.infolist()}
        texts = {name: archive.read(name) for name in names}
    wheel = next(name for name in names if name.endswith(".whl"))
    assert {"setup.sh", "run_autograder", "bundle.json", "lesson/mini.ipynb",
            "lesson/mini.checks.toml", "lesson/references.json", wheel} == names
    assert modes["setup.sh"] & stat.S_IXUSR and modes["run_autograder"] & stat.S_IXUSR
    assert modes["lesson/references.json"] == 0o600
    assert stat.S_IMODE(os.stat(bundle["zip"]).st_mode) == 0o600     # it holds the references
    assert wheel.startswith("rootlocus_kit-") and wheel in texts["setup.sh"].decode()
    released = texts["lesson/mini.ipynb"].decode()
    assert "BEGIN SOLUTION" not in released and "np.roots(den)" not in released
    assert subprocess.run(["bash", "-n", "-c", texts["setup.sh"].decode()]).returncode == 0
    limits = json.loads(texts["bundle.json"])["cell_limits"]       # locked cells' limits, as
    assert limits and all(seconds >= 30 for seconds in limits.values())    # grade derives them
    inner = zipfile.ZipFile(io.BytesIO(texts[wheel]))
    assert any(n.startswith("rootlocus_grader/author/bundle.py") for n in inner.namelist())
    assert not any("lessons/" in n or n.endswith(".ipynb") for n in inner.namelist())


def test_a_partly_wrong_submission_with_visibility_and_partial_credit(bundle):
    root = _unpack(bundle, "partly")
    nbformat.write(_samples(bundle, root)["partly_wrong"],
                   str(root / "submission" / "mini.ipynb"))
    results = _run(root)
    tests = {test["name"]: test for test in results["tests"]}
    assert list(tests) == ["q1", "q2", "q3", "q4"]
    assert {name: test["visibility"] for name, test in tests.items()} == \
        {"q1": "visible", "q2": "hidden", "q3": "visible", "q4": "after_due_date"}
    assert tests["q1"]["score"] == 1.0 and tests["q1"]["max_score"] == 2.0
    assert tests["q1"]["status"] == "failed"
    assert tests["q1"]["output"].startswith("Partial credit: 1 of 2 points.")
    assert tests["q3"] == {**tests["q3"], "score": 1.0, "status": "passed"}
    assert tests["q2"]["score"] == 0.0 and tests["q2"]["status"] == "failed"
    assert results["score"] == pytest.approx(sum(t["score"] for t in results["tests"]))
    assert results["stdout_visibility"] == "hidden"


def test_the_submission_cannot_read_the_references(bundle):
    root = _unpack(bundle, "leak")
    notebook = _samples(bundle, root)["correct"]
    references = root / "source" / "lesson" / "references.json"
    answer = next(cell for cell in notebook.cells
                  if cell.get("metadata", {}).get("nbgrader", {}).get("grade_id") == "q1")
    # Full marks on q1 (omega_n = 2.7, zeta = 1.7 / 5.4) only if the kernel can read the file.
    answer.source = (f"try:\n    open({str(references)!r}).read()\n"
                     "    omega_n, zeta = 2.7, 1.7 / 5.4\n"
                     "except OSError:\n    omega_n, zeta = 1.0, 1.0\n")
    nbformat.write(notebook, str(root / "submission" / "mine.ipynb"))
    results = _run(root)
    tests = {test["name"]: test for test in results["tests"]}
    assert tests["q1"]["score"] == 0.0, tests["q1"]
    assert tests["q2"]["score"] == 2.0 and tests["q3"]["score"] == 1.0


def test_no_notebook_in_the_submission_still_writes_results(bundle):
    root = _unpack(bundle, "empty")
    (root / "submission" / "answers.txt").write_text("42")
    results = _run(root)
    assert results["score"] == 0.0 and "No notebook was found" in results["output"]
