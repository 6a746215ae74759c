"""The lesson notebooks: stored clean, well formed, and graded 100 % / 0 % by the real grader.

The kernel tests release each lesson with ``rootlocus-grader release`` (which itself refuses a
solution that does not score 100 %), then grade the solution notebook and its blank release in one
batch with ``rootlocus-grader grade``, exactly as an instructor would.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import nbformat
import pytest

from rootlocus_grader.cli import main as grader
from rootlocus_grader.author.spec import load_spec

LESSONS = Path(__file__).resolve().parents[2] / "lessons"
NOTEBOOKS = sorted(LESSONS.glob("[0-9][0-9]_*.ipynb"))
COMPARATOR_KINDS = {"number", "complex", "roots", "polynomial", "expression", "angles", "intervals",
                    "locus"}
SOLUTION_REGION = re.compile(r"### BEGIN SOLUTION\n(.*?)### END SOLUTION", re.S)


def _spec_path(notebook: Path) -> Path:
    return notebook.with_name(notebook.stem + ".checks.toml")


def _answer_cells(nb: nbformat.NotebookNode) -> dict[str, nbformat.NotebookNode]:
    return {cell.metadata["nbgrader"]["grade_id"]: cell for cell in nb.cells
            if cell.metadata.get("nbgrader", {}).get("solution")}


def test_there_are_at_least_five_lessons_numbered_in_order_each_with_a_check_spec():
    assert len(NOTEBOOKS) >= 5
    assert [p.name[:2] for p in NOTEBOOKS] == [f"{n:02d}" for n in range(1, len(NOTEBOOKS) + 1)]
    for notebook in NOTEBOOKS:
        assert _spec_path(notebook).is_file(), f"{notebook.name} has no check spec beside it"


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_lesson_is_stored_clean_and_matches_its_spec(notebook: Path):
    nb = nbformat.read(notebook, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, "stored with outputs"
    spec = load_spec(_spec_path(notebook))
    assert len(spec.questions) >= 4
    answer_cells = _answer_cells(nb)
    assert set(answer_cells) == {q.id for q in spec.questions}
    for question in spec.questions:
        source = answer_cells[question.id].source
        assert SOLUTION_REGION.search(source), f"{question.id} has no solution region"
        for name in question.answers:
            assert re.search(rf"\b{re.escape(name)}\b", source), f"{question.id} never sets {name}"
        assert question.hint.strip(), f"{question.id} has no hint"
    body = "\n".join(cell.source for cell in nb.cells if cell.cell_type == "code")
    assert "import rootlocus" in body
    assert "from rootlocus_grader import check" in body


def test_every_comparator_kind_is_used_across_the_lessons():
    used = {q.kind for notebook in NOTEBOOKS for q in load_spec(_spec_path(notebook)).questions}
    assert used >= COMPARATOR_KINDS, f"unused kinds: {sorted(COMPARATOR_KINDS - used)}"


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """Release every lesson, then grade its solution and its blank release in one batch each."""
    runs = {}
    for notebook in NOTEBOOKS:
        out = tmp_path_factory.mktemp(notebook.stem)
        assert grader(["release", str(notebook), "--out", str(out / "release")]) == 0
        released = out / "release" / notebook.name
        blank = out / "blank.ipynb"
        blank.write_bytes(released.read_bytes())
        solution = out / "solution.ipynb"
        solution.write_bytes(notebook.read_bytes())
        assert grader(["grade", str(notebook), str(solution), str(blank), "--out", str(out / "grades"),
                       "--jobs", "2"]) == 0
        runs[notebook.stem] = out
    return runs


@pytest.mark.kernel
@pytest.mark.sandbox
@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_solution_scores_full_marks_and_runs_without_errors(graded, notebook: Path):
    out = graded[notebook.stem]
    result = json.loads((out / "grades" / "results" / "solution.json").read_text())
    assert result["status"] == "graded", result["message"]
    failing = {qid: q for qid, q in result["questions"].items() if q["status"] != "passed"}
    assert not failing
    assert result["total"] == result["max"] > 0
    executed = nbformat.read(out / "grades" / "executed" / "solution.ipynb", as_version=4)
    errors = [cell.source[:80] for cell in executed.cells if cell.cell_type == "code"
              and any(o.output_type == "error" for o in cell.get("outputs", []))]
    assert errors == []


@pytest.mark.kernel
@pytest.mark.sandbox
@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_blank_release_scores_zero_with_every_question_missing(graded, notebook: Path):
    out = graded[notebook.stem]
    result = json.loads((out / "grades" / "results" / "blank.json").read_text())
    assert result["total"] == 0
    assert {q["status"] for q in result["questions"].values()} == {"missing"}


@pytest.mark.kernel
@pytest.mark.sandbox
@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_release_holds_no_solution_and_runs_up_to_the_stubs(graded, notebook: Path):
    out = graded[notebook.stem]
    lesson = nbformat.read(notebook, as_version=4)
    released_text = (out / "release" / notebook.name).read_text()
    for cell in _answer_cells(lesson).values():
        for region in SOLUTION_REGION.findall(cell.source):
            for line in region.splitlines():
                if len(line.strip()) > 12:
                    assert line.strip() not in released_text, f"solution line leaked: {line!r}"
    assert "BEGIN SOLUTION" not in released_text
    executed = nbformat.read(out / "grades" / "executed" / "blank.ipynb", as_version=4)
    first_stub = next(i for i, cell in enumerate(executed.cells)
                      if cell.metadata.get("nbgrader", {}).get("solution"))
    for cell in executed.cells[:first_stub + 1]:
        if cell.cell_type == "code":
            assert not any(o.output_type == "error" for o in cell.get("outputs", [])), cell.source[:80]
