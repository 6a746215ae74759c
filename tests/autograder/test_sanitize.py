"""Sanitize: submissions are read strictly, cleaned, and restored to the released layout."""

from __future__ import annotations

import copy
import json

import nbformat
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from nbformat.v4 import new_code_cell, new_markdown_cell, new_output

from lesson_fixture import mini_answers, mini_notebook
from rootlocus_grader.errors import MalformedSubmissionError
from rootlocus_grader.release import release_notebook
from rootlocus_grader.sanitize import (
    GRADER_KEY,
    PROBE_PREFIX,
    instrument,
    is_answer,
    is_locked,
    nbgrader,
    read_submission,
    sanitize,
)


@pytest.fixture(scope="module")
def released() -> nbformat.NotebookNode:
    return release_notebook(mini_notebook(), mini_answers(), {})


def _known_ids(nb):
    return [nbgrader(c)["grade_id"] for c in nb.cells if is_locked(c) or is_answer(c)]


@pytest.mark.parametrize("raw, words", [
    (b"\xff\xfe", "not UTF-8"),
    (b"x = 1\n", "not JSON"),
    (b'{"cells": 3}', "no list of cells"),
    (b'[1, 2]', "no list of cells"),
    (b'{"cells": [], "nbformat": 3, "metadata": {}}', "format version 3"),
    (b'{"cells": [], "nbformat": 4, "metadata": {"kernelspec": {"language": "R"}}}', "'r' kernel"),
    (b'{"cells": [{"cell_type": "weird"}], "nbformat": 4, "metadata": {}}', "cell 1"),
    (b'{"cells": [{"cell_type": "code", "source": 5}], "nbformat": 4, "metadata": {}}',
     "source of cell 1"),
])
def test_malformed_files_get_a_message_for_the_student(raw, words):
    with pytest.raises(MalformedSubmissionError, match=words):
        read_submission(raw)


def test_a_saved_notebook_reads_back(released):
    nb = read_submission(nbformat.writes(released).encode())
    assert [c.source for c in nb.cells] == [c.source for c in released.cells]


def test_outputs_and_grader_metadata_are_dropped_and_the_kernel_pinned(released):
    mine = copy.deepcopy(released)
    mine.cells[3].outputs = [new_output("stream", name="stdout", text="hello")]
    mine.cells[3].execution_count = 4
    mine.cells[3].metadata[GRADER_KEY] = {"probe": True}
    mine.metadata[GRADER_KEY] = {"graded": True, "score": 100}
    mine.metadata["kernelspec"] = {"name": "evil", "display_name": "x", "language": "python"}
    done = sanitize(mine, released).notebook
    assert all(c.outputs == [] and c.execution_count is None
               for c in done.cells if c.cell_type == "code")
    assert all(GRADER_KEY not in c.metadata for c in done.cells)
    assert GRADER_KEY not in done.metadata and done.metadata.kernelspec.name == "python3"
    nbformat.validate(done)


def test_changed_and_deleted_locked_cells_are_restored_and_reported(released):
    mine = copy.deepcopy(released)
    setup = next(i for i, c in enumerate(mine.cells) if nbgrader(c).get("grade_id") == "setup")
    mine.cells[setup].source = "import os"
    system = next(i for i, c in enumerate(mine.cells) if nbgrader(c).get("grade_id") == "system")
    del mine.cells[system]
    done = sanitize(mine, released)
    originals = {nbgrader(c)["grade_id"]: c.source for c in released.cells if is_locked(c)}
    for cell in done.notebook.cells:
        if is_locked(cell):
            assert cell.source == originals[nbgrader(cell)["grade_id"]]
    assert any("'setup' was changed" in n for n in done.notes)
    assert any("'system' was deleted" in n for n in done.notes)
    assert _known_ids(done.notebook) == _known_ids(released)


def test_a_deleted_answer_cell_makes_its_question_tampered(released):
    mine = copy.deepcopy(released)
    mine.cells = [c for c in mine.cells if nbgrader(c).get("grade_id") != "q2"]
    done = sanitize(mine, released)
    assert set(done.tampered) == {"q2"} and "not in the notebook" in done.tampered["q2"]


def test_student_cells_stay_after_the_cell_they_followed(released):
    mine = copy.deepcopy(released)
    q1 = next(i for i, c in enumerate(mine.cells) if nbgrader(c).get("grade_id") == "q1")
    mine.cells.insert(q1 + 1, new_code_cell("helper = 1"))
    mine.cells.insert(0, new_markdown_cell("my notes"))
    done = sanitize(mine, released).notebook
    sources = [c.source for c in done.cells]
    assert sources[0] == "my notes"
    position = next(i for i, c in enumerate(done.cells) if nbgrader(c).get("grade_id") == "q1")
    assert sources[position + 1] == "helper = 1"


def test_duplicate_and_grader_like_cell_ids_are_replaced(released):
    mine = copy.deepcopy(released)
    for cell in mine.cells[:4]:
        cell["id"] = "same"
    mine.cells[5]["id"] = PROBE_PREFIX + "forged"
    ids = [c["id"] for c in sanitize(mine, released).notebook.cells]
    assert len(ids) == len(set(ids)) and not any(i.startswith(PROBE_PREFIX) for i in ids)


def test_the_submission_is_not_changed(released):
    mine = copy.deepcopy(released)
    mine.cells[1].source = "changed"
    before = json.dumps(mine, sort_keys=True)
    sanitize(mine, released)
    assert json.dumps(mine, sort_keys=True) == before


@settings(max_examples=40, deadline=None)
@given(st.randoms(use_true_random=False))
def test_shuffled_cells_come_back_in_the_released_order(random):
    released = release_notebook(mini_notebook(), mini_answers(), {})
    mine = copy.deepcopy(released)
    random.shuffle(mine.cells)
    done = sanitize(mine, released)
    assert _known_ids(done.notebook) == _known_ids(released)
    assert done.tampered == {}
    assert len(done.notebook.cells) == len(released.cells)


def test_instrument_puts_one_probe_after_each_question_with_fresh_ids(released):
    nonce = "abcdef123456"
    done = instrument(sanitize(released, released).notebook, mini_answers(), nonce)
    assert [p.question_id for p in done.probes] == list(mini_answers())
    for probe in done.probes:
        cell = done.notebook.cells[probe.cell_index]
        assert cell["id"] == probe.cell_id and cell["id"].startswith(PROBE_PREFIX)
        assert nonce in cell.source and repr(probe.question_id) in cell.source
        assert probe.answer_indices == (probe.cell_index - 1,)
        assert nbgrader(done.notebook.cells[probe.cell_index - 1])["grade_id"] == probe.question_id
    with pytest.raises(ValueError, match="nonce"):
        instrument(released, mini_answers(), "bad nonce!")
