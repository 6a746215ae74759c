"""Sanitize: submissions are read strictly, cleaned, and restored to the released layout."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import nbformat
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from nbformat.v4 import new_code_cell, new_markdown_cell, new_output

from lesson_fixture import MINI, mini_answers, mini_notebook
from rootlocus_grader.errors import MalformedSubmissionError
from rootlocus_grader.keys import FIGURES_DRAWN
from rootlocus_grader.run.pipeline import load_lesson
from rootlocus_grader.author.release import release_notebook
from rootlocus_grader.prepare.sanitize import (
    GRADER_KEY,
    PROBE_PREFIX,
    instrument,
    is_answer,
    is_locked,
    nbgrader,
    _typed_fields,
    _with_valid_metadata,
    read_submission,
    sanitize,
)


@pytest.fixture(scope="module")
def released() -> nbformat.NotebookNode:
    return release_notebook(mini_notebook(), mini_answers(), {}, name="mini", title="Mini")


LESSONS = sorted((Path(__file__).resolve().parents[2] / "lessons").glob("[0-9][0-9]_*.ipynb"))


def _known_ids(nb):
    return [nbgrader(c)["grade_id"] for c in nb.cells if is_locked(c) or is_answer(c)]


def _at(nb, grade_id: str) -> int:
    return next(i for i, c in enumerate(nb.cells) if nbgrader(c).get("grade_id") == grade_id)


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


def _without_ids(nb, minor: int) -> dict:
    data = json.loads(nbformat.writes(nb))
    data["nbformat_minor"] = minor
    for cell in data["cells"]:
        del cell["id"]
    return data


@pytest.mark.parametrize("minor", [0, 4])
def test_a_notebook_saved_without_cell_ids_reads_with_fresh_ones(released, minor):
    nb = read_submission(json.dumps(_without_ids(released, minor)).encode())
    assert [c.source for c in nb.cells] == [c.source for c in released.cells]
    assert [nbgrader(c) for c in nb.cells] == [nbgrader(c) for c in released.cells]
    ids = [c["id"] for c in nb.cells]
    assert len(set(ids)) == len(ids) and all(ids)
    nbformat.validate(nb)


@pytest.mark.parametrize("cell_id", ["", "a b", "x" * 65, "abc\n", 7, None])
def test_a_cell_id_the_format_refuses_is_replaced(released, cell_id):
    data = json.loads(nbformat.writes(released))
    data["cells"][1]["id"] = cell_id
    nb = read_submission(json.dumps(data).encode())
    assert nb.cells[1]["id"] not in ("", cell_id) and nb.cells[2]["id"] == data["cells"][2]["id"]


@pytest.mark.parametrize("where, field, value", [
    ("cell", "tags", ["a,b"]), ("cell", "tags", "plot"), ("cell", "collapsed", "yes"),
    ("cell", "name", 3), ("cell", "execution", {"iopub.execute_input": 5}),
    ("notebook", "kernelspec", {"display_name": "Python 3"}), ("notebook", "authors", "me"),
    ("notebook", "language_info", {"version": "3.11"}),
])
def test_metadata_the_format_refuses_is_left_out_and_the_rest_kept(released, where, field,
                                                                    value):
    data = json.loads(nbformat.writes(released))
    target = data["cells"][1]["metadata"] if where == "cell" else data["metadata"]
    target[field] = value
    target["kept"] = {"any": "value"}
    nb = read_submission(json.dumps(data).encode())
    read = nb.cells[1].metadata if where == "cell" else nb.metadata
    assert field not in read and read["kept"] == {"any": "value"}
    assert [nbgrader(c) for c in nb.cells] == [nbgrader(c) for c in released.cells]
    nbformat.validate(nb)


def test_metadata_is_checked_a_bounded_number_of_times_however_many_fields_it_has():
    checked = []

    def check(metadata: dict) -> None:
        checked.append(len(metadata))
        nbformat.v4.new_code_cell("", metadata=metadata)

    def build(metadata: dict) -> nbformat.NotebookNode:
        checked.append(len(metadata))
        return nbformat.v4.new_code_cell("x = 1", metadata=metadata)

    typed = _typed_fields()["code"]
    metadata = {f"field{i}": i for i in range(5000)} | {"tags": ["a,b"], "collapsed": True}
    kept = _with_valid_metadata(build, metadata, check, typed).metadata
    assert "tags" not in kept and kept["collapsed"] is True and len(kept) == 5001
    # the whole, each typed field alone, then the cell without the field that broke the schema
    assert checked == [5002, 1, 1, 5001] and len(checked) <= len(typed) + 2


@pytest.mark.parametrize("where", ["cell", "notebook"])
def test_metadata_nested_far_too_deeply_gets_a_message_for_the_student(released, where):
    data = json.loads(nbformat.writes(released))
    deep: object = 1
    for _ in range(700):
        deep = {"a": deep}
    (data["cells"][1]["metadata"] if where == "cell" else data["metadata"])["deep"] = deep
    with pytest.raises(MalformedSubmissionError, match="nested far too deeply"):
        read_submission(json.dumps(data).encode())


def test_a_notebook_saved_with_a_byte_order_mark_reads(released):
    nb = read_submission(b"\xef\xbb\xbf" + nbformat.writes(released).encode())
    assert [c.source for c in nb.cells] == [c.source for c in released.cells]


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
    sanitized = sanitize(mine, released)
    done = sanitized.notebook
    assert all(c.outputs == [] and c.execution_count is None
               for c in done.cells if c.cell_type == "code")
    assert all(GRADER_KEY not in c.metadata for c in done.cells)
    assert GRADER_KEY not in done.metadata and done.metadata.kernelspec.name == "python3"
    nbformat.validate(done)
    # the grader's marks are alterations: one sentence for the notebook, one for the cells
    assert len(sanitized.altered) == 2
    notebook_claim, cell_claim = sanitized.altered
    assert "notebook's metadata" in notebook_claim and "ignored" in notebook_claim
    assert cell_claim.startswith("cell 4 of your notebook carries marks that only the grader")


def test_forged_probe_ids_and_cell_metadata_are_named_by_position(released):
    mine = copy.deepcopy(released)
    mine.cells[5]["id"] = PROBE_PREFIX + "0123456789ab"
    mine.cells[10].metadata[GRADER_KEY] = {"probe": True}
    done = sanitize(mine, released)
    assert done.altered == (
        f"cells 6 and 11 of your notebook carry marks that only the grader writes "
        f"({GRADER_KEY!r} cell metadata or a {PROBE_PREFIX!r} cell id); the grader ignored "
        "those marks and ran the cells as your own; leave cell metadata and ids as Jupyter "
        "saves them",)
    assert not any(c["id"].startswith(PROBE_PREFIX) for c in done.notebook.cells)


def test_an_executed_notebook_handed_back_in_is_not_tampered(released):
    mine = copy.deepcopy(released)
    mine.metadata[GRADER_KEY] = {FIGURES_DRAWN: False}       # what an executed notebook has
    done = sanitize(mine, released)
    assert done.altered == () and GRADER_KEY not in done.notebook.metadata
    mine.metadata[GRADER_KEY] = {FIGURES_DRAWN: False, "score": 100}
    assert len(sanitize(mine, released).altered) == 1


def test_changed_and_deleted_locked_cells_are_restored_and_reported(released):
    mine = copy.deepcopy(released)
    setup = _at(mine, "setup")
    mine.cells[setup].source = "import os"
    del mine.cells[_at(mine, "system")]
    done = sanitize(mine, released)
    originals = {nbgrader(c)["grade_id"]: c.source for c in released.cells if is_locked(c)}
    for cell in done.notebook.cells:
        if is_locked(cell):
            assert cell.source == originals[nbgrader(cell)["grade_id"]]
    # a changed locked cell is an alteration; a deleted one only a note
    assert done.altered == (
        f"the locked cell 'setup' (cell {setup + 1} of your notebook) was changed; the grader "
        "ran the released version of it instead, and your points come from that run; leave "
        "cells marked read-only as they are",)
    assert done.notes == ("the locked cell 'system' was deleted; the grader ran the original",)
    assert _known_ids(done.notebook) == _known_ids(released)
    assert done.tampered == {}


def test_several_changed_locked_cells_make_one_sentence(released):
    mine = copy.deepcopy(released)
    for grade_id in ("setup", "system", "locked-6"):
        mine.cells[_at(mine, grade_id)].source += "\nimport os"
    (sentence,) = sanitize(mine, released).altered
    assert sentence.startswith("the locked cells 'setup' (cell 2), 'locked-6' (cell 7) and "
                               "'system' (cell 8) of your notebook were changed; the grader ran "
                               "the released version of each instead")


def test_a_retyped_locked_cell_is_restored_as_released(released):
    mine = copy.deepcopy(released)
    at = _at(mine, "system")
    cell = mine.cells[at]
    mine.cells[at] = new_markdown_cell(cell.source, metadata=cell.metadata)
    done = sanitize(mine, released)
    assert done.altered[0].startswith(f"the locked cell 'system' (cell {at + 1} of your "
                                      "notebook) was turned from a code cell into a markdown cell")
    restored = done.notebook.cells[_at(done.notebook, "system")]
    assert (restored.cell_type, restored.source) == ("code", released.cells[at].source)


def test_a_repeated_locked_cell_runs_once_where_released(released):
    mine = copy.deepcopy(released)
    setup = _at(mine, "setup")
    mine.cells.append(copy.deepcopy(mine.cells[setup]))
    done = sanitize(mine, released)
    assert done.altered == (
        f"the locked cell 'setup' appears 2 times (cells {setup + 1} and {len(mine.cells)} of "
        "your notebook); the grader ran it once, as released, where the released notebook has "
        "it, and left out the copies; do not copy or paste cells marked read-only",)
    assert _known_ids(done.notebook) == _known_ids(released)
    assert len(done.notebook.cells) == len(released.cells)


def test_a_repeated_answer_cell_runs_every_copy_and_says_which_counted(released):
    mine = copy.deepcopy(released)
    at = _at(mine, "q2")
    mine.cells[at].source = "poles = [-1.0]"
    first = copy.deepcopy(mine.cells[at])
    first.source = "poles = 0"
    mine.cells.insert(at, first)
    done = sanitize(mine, released)
    assert done.altered == (
        f"the answer cell of 'q2' appears 2 times (cells {at + 1} and {at + 2} of your "
        "notebook); the grader ran every copy in order, so the answer graded is what the last "
        f"copy (cell {at + 2}) left; keep one answer cell per question and put your whole "
        "answer in it",)
    copies = [c.source for c in done.notebook.cells if nbgrader(c).get("grade_id") == "q2"]
    assert copies == ["poles = 0", "poles = [-1.0]"] and done.tampered == {}


@settings(max_examples=40, deadline=None)
@given(st.sets(st.integers(0, 16), max_size=5))
def test_only_repeated_locked_or_answer_cells_are_alterations(repeated):
    released = release_notebook(mini_notebook(), mini_answers(), {}, name="mini", title="Mini")
    mine = copy.deepcopy(released)
    for index in sorted(repeated, reverse=True):
        mine.cells.insert(index + 1, copy.deepcopy(mine.cells[index]))
    done = sanitize(mine, released)
    guarded = [i for i in repeated if is_locked(released.cells[i]) or is_answer(released.cells[i])]
    assert len(done.altered) == len(guarded)
    assert all("appears 2 times" in sentence for sentence in done.altered)
    assert done.tampered == {} and done.notes == ()


def test_the_instructors_own_notebook_is_not_tampered():
    for path in [MINI, *LESSONS]:
        lesson = load_lesson(path)
        done = sanitize(lesson.notebook, release_notebook(lesson.notebook, lesson.answers, {},
                                                          name=lesson.name, title=lesson.title))
        assert (done.altered, done.tampered) == ((), {}), path.name
        assert done.notes and all("was deleted" in note for note in done.notes)


def test_a_deleted_answer_cell_makes_its_question_tampered(released):
    mine = copy.deepcopy(released)
    mine.cells = [c for c in mine.cells if nbgrader(c).get("grade_id") != "q2"]
    done = sanitize(mine, released)
    assert set(done.tampered) == {"q2"} and "not in the notebook" in done.tampered["q2"]
    assert done.altered == ()          # the question says so; the submission is not marked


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
    released = release_notebook(mini_notebook(), mini_answers(), {}, name="mini", title="Mini")
    mine = copy.deepcopy(released)
    random.shuffle(mine.cells)
    done = sanitize(mine, released)
    assert _known_ids(done.notebook) == _known_ids(released)
    assert done.tampered == {} and done.altered == () and done.notes == ()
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
