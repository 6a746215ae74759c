"""Make a submitted notebook fit to run: read it, clean it, and add the grader's own cells.

Three transforms, applied in this order (none changes its input):

1. :func:`read_submission` turns the bytes of a file into a notebook, or raises
   :class:`~rootlocus_grader.errors.MalformedSubmissionError` with a message for the student
   (not JSON, not a notebook, unsupported nbformat, not a Python notebook).
2. :func:`sanitize` clears every output, drops metadata claiming to be the grader's, pins the
   kernelspec to ``python3``, gives duplicated, missing or grader-like cell ids fresh ones,
   restores every locked cell from the released notebook, and lays the cells out in the
   released order: each locked or answer cell where the release has it, each cell the student
   added after the released cell it followed. What it had to undo is reported in three kinds
   (see :class:`Sanitized`): *alterations* of what students may not change (a locked cell
   edited, retyped or repeated, an answer cell repeated, the grader's own marks in metadata or
   cell ids), which mark the submission ``tampered`` although it is graded as usual; answer
   cells that are gone, which make their question ``tampered``; and *notes* (a deleted locked
   cell, which is simply put back).
3. :func:`instrument` appends, after the last cell of each answer, a cell of the grader's own
   that calls ``rootlocus_grader.kernel.snapshot(question_id, names, nonce)``; the answers are
   later read only from those cells (found by the ids assigned here, see :mod:`.extract`).

Examples
--------
>>> from nbformat.v4 import new_notebook, new_code_cell
>>> answer = new_code_cell("x = 2", metadata={"nbgrader": {"solution": True, "locked": False,
...     "grade": False, "grade_id": "q1", "schema_version": 3}})
>>> done = instrument(new_notebook(cells=[answer]), {"q1": ("x",)}, nonce="abc123")
>>> done.notebook.cells[1].source
"import rootlocus_grader.kernel as _rlg_kernel; _rlg_kernel.snapshot('q1', ['x'], 'abc123')"
>>> done.probes[0].cell_index
1
"""

from __future__ import annotations

import copy
import functools
import json
import re
import uuid
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import nbformat
from nbformat import NotebookNode

from rootlocus_grader.errors import MalformedSubmissionError
from rootlocus_grader.keys import FIGURES_DRAWN, GRADER_KEY, KERNELSPEC, PROBE_PREFIX

MAX_SUBMISSION_BYTES = 50 * 1024 * 1024
MAX_CELLS = 5_000
_CELL_ID = re.compile(r"[a-zA-Z0-9-_]{1,64}")
_LISTED = 8
#: The grade_id of a lesson's one locked cell that defines ``condition``, the student's airplane.
VARIANT_CELL_ID = "flight-condition"
_READ_ONLY = ("the grader ran the released version of it instead, and your points come from "
              "that run; leave cells marked read-only as they are")


@dataclass(frozen=True)
class Sanitized:
    """A cleaned submission and what cleaning it found.

    Attributes
    ----------
    notebook
        The notebook to run.
    notes
        Sentences for the student about what was put back and costs nothing (deleted locked
        cells).
    tampered
        Question id -> why its answer cell cannot be graded (deleted, or its metadata changed).
    altered
        Sentences for the student, one per kind of alteration of what students may not change
        (a locked cell changed, retyped or repeated; an answer cell repeated; the grader's own
        metadata or cell ids): what was altered, what the grader ran instead, and what to do
        next time. Not empty means the submission is graded as usual but marked ``tampered``.
    """

    notebook: NotebookNode
    notes: tuple[str, ...]
    tampered: Mapping[str, str]
    altered: tuple[str, ...]


@dataclass(frozen=True)
class Probe:
    """One cell the grader appended: where it is and what it reads.

    Attributes
    ----------
    question_id
        The question whose answers it snapshots.
    names
        The variables it reads.
    cell_id
        The id the grader gave the cell.
    cell_index
        Its position in the instrumented notebook.
    answer_indices
        Positions of the question's answer cells (the cells it follows).
    """

    question_id: str
    names: tuple[str, ...]
    cell_id: str
    cell_index: int
    answer_indices: tuple[int, ...]


@dataclass(frozen=True)
class Instrumented:
    """A notebook with the grader's cells appended, and where those cells are."""

    notebook: NotebookNode
    probes: tuple[Probe, ...]
    nonce: str


def read_submission(raw: bytes) -> NotebookNode:
    """Parse a submitted file as a Jupyter notebook (nbformat 4) for a Python kernel.

    Parameters
    ----------
    raw
        The file's bytes.

    Returns
    -------
    NotebookNode

    Raises
    ------
    MalformedSubmissionError
        With a message saying what is wrong and how to hand in a readable notebook.

    Examples
    --------
    >>> read_submission(b'{"cells": [], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}').cells
    []
    >>> read_submission(b"print('hi')")
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.MalformedSubmissionError: the file is not a Jupyter notebook: it is not JSON (Expecting value at line 1, column 1); hand in the .ipynb file saved by Jupyter, not a script or an export
    """
    if len(raw) > MAX_SUBMISSION_BYTES:
        raise MalformedSubmissionError(
            f"the file is {len(raw) // (1024 * 1024)} MiB, more than the "
            f"{MAX_SUBMISSION_BYTES // (1024 * 1024)} MiB a notebook may have; clear the outputs "
            "(Edit > Clear Outputs of All Cells), save, and hand it in again")
    if not raw.strip():
        raise MalformedSubmissionError(
            "the file is empty; hand in the .ipynb file saved by Jupyter (File > Save Notebook "
            "first, then upload it again)")
    try:
        data = json.loads(raw.decode("utf-8-sig"))   # a byte-order mark some editors add
    except RecursionError:
        raise MalformedSubmissionError(
            "the file is not a Jupyter notebook: its JSON is nested far too deeply; hand in the "
            ".ipynb file saved by Jupyter") from None
    except UnicodeDecodeError:
        raise MalformedSubmissionError(
            "the file is not a Jupyter notebook: it is not UTF-8 text; hand in the .ipynb file "
            "saved by Jupyter") from None
    except json.JSONDecodeError as error:
        raise MalformedSubmissionError(
            f"the file is not a Jupyter notebook: it is not JSON ({error.msg} at line "
            f"{error.lineno}, column {error.colno}); hand in the .ipynb file saved by Jupyter, "
            "not a script or an export") from None
    major = data.get("nbformat") if isinstance(data, dict) else None
    if isinstance(major, int) and not isinstance(major, bool) and major != 4:
        raise MalformedSubmissionError(
            f"the notebook has format version {major!r}; only nbformat 4 (what current Jupyter "
            "saves) is supported: open it in JupyterLab, save it, and hand it in again")
    if not isinstance(data, dict) or not isinstance(data.get("cells"), list):
        raise MalformedSubmissionError(
            "the file is JSON but not a Jupyter notebook (it has no list of cells); hand in the "
            ".ipynb file saved by Jupyter")
    if major != 4:
        raise MalformedSubmissionError(
            f"the notebook has format version {major!r}; only nbformat 4 (what current Jupyter "
            "saves) is supported: open it in JupyterLab, save it, and hand it in again")
    metadata = data.get("metadata") if isinstance(data.get("metadata"), dict) else {}
    language = _language(metadata)
    if language is not None and language != "python":
        raise MalformedSubmissionError(
            f"the notebook is for a {language!r} kernel, but the lesson is Python: open the "
            "released notebook with the Python 3 kernel and hand that in")
    if len(data["cells"]) > MAX_CELLS:
        raise MalformedSubmissionError(
            f"the notebook has {len(data['cells'])} cells, more than the {MAX_CELLS} a submission "
            "may have; hand in the released notebook with your answers, without the extra cells")
    for position, cell in enumerate(data["cells"]):
        if not isinstance(cell, dict) or cell.get("cell_type") not in ("code", "markdown", "raw"):
            raise MalformedSubmissionError(
                f"cell {position + 1} of the notebook is damaged (not a code, markdown or raw "
                "cell); open the notebook in JupyterLab, save it, and hand it in again")
        source = cell.get("source", "")
        if not isinstance(source, str | list) or (
                isinstance(source, list) and not all(isinstance(s, str) for s in source)):
            raise MalformedSubmissionError(
                f"the source of cell {position + 1} is damaged; open the notebook in "
                "JupyterLab, save it, and hand it in again")
    try:
        return _rebuild(data)
    except RecursionError:
        raise MalformedSubmissionError(
            "the file is not a Jupyter notebook as Jupyter saves it: the metadata of a cell or "
            "of the notebook is nested far too deeply; hand in the .ipynb file saved by "
            "Jupyter") from None


def _language(metadata: Mapping[str, object]) -> str | None:
    for key, field in (("kernelspec", "language"), ("language_info", "name")):
        section = metadata.get(key)
        if isinstance(section, dict) and isinstance(section.get(field), str):
            return str(section[field]).lower()
    return None


def _rebuild(data: Mapping[str, object]) -> NotebookNode:
    """A fresh nbformat-4 notebook holding only the cells' types, sources, ids and metadata.

    What Jupyter itself would open is read, not refused: a cell without an id (notebooks of
    nbformat 4.0 to 4.4, as Google Colab and older Jupyter save them) or with an id the format
    does not allow gets a fresh one, and metadata that breaks the format's schema (a tag with a
    comma, ``"collapsed": "yes"``, a kernelspec without a name) is left out, field by field;
    the rest of each cell's and the notebook's metadata is kept. None of it is graded.
    """
    cells = []
    for cell in data["cells"]:  # type: ignore[union-attr]
        assert isinstance(cell, dict)
        source = cell.get("source", "")
        text = "".join(source) if isinstance(source, list) else source
        metadata = cell.get("metadata") if isinstance(cell.get("metadata"), dict) else {}
        make = _CELL_MAKERS[cell["cell_type"]]
        new = _with_valid_metadata(lambda fields: make(text, metadata=fields), metadata,
                                   _cell_check(make), _typed_fields()[cell["cell_type"]])
        cell_id = cell.get("id")
        new["id"] = cell_id if isinstance(cell_id, str) and _CELL_ID.fullmatch(cell_id) \
            else _fresh_id()
        cells.append(new)
    metadata = data.get("metadata") if isinstance(data.get("metadata"), dict) else {}
    return _with_valid_metadata(lambda fields: nbformat.v4.new_notebook(cells=cells,
                                                                        metadata=fields),
                                metadata, _notebook_check, _typed_fields()["notebook"])


_CELL_MAKERS = {"code": nbformat.v4.new_code_cell, "markdown": nbformat.v4.new_markdown_cell,
                "raw": nbformat.v4.new_raw_cell}


def _cell_check(make: Callable[..., NotebookNode]) -> Callable[[dict], object]:
    return lambda metadata: make("", metadata=metadata)


def _notebook_check(metadata: dict) -> object:
    return nbformat.v4.new_notebook(metadata=metadata)


@functools.cache
def _typed_fields() -> dict[str, frozenset[str]]:
    """The metadata fields to which the notebook format's schema (the version nbformat
    writes) gives a type, for each cell type and for the notebook: all other fields may hold
    any JSON."""
    schema_file = nbformat.v4.nbformat_schema[(nbformat.v4.nbformat, nbformat.v4.nbformat_minor)]
    schema = json.loads((Path(nbformat.v4.__file__).parent / schema_file).read_text())
    fields = {kind: frozenset(schema["definitions"][f"{kind}_cell"]["properties"]["metadata"]
                              .get("properties", {}))
              for kind in _CELL_MAKERS}
    fields["notebook"] = frozenset(schema["properties"]["metadata"].get("properties", {}))
    return fields


def _with_valid_metadata(build: Callable[[dict], NotebookNode], metadata: Mapping[str, object],
                         check: Callable[[dict], object],
                         typed: frozenset[str]) -> NotebookNode:
    """``build`` (a cell or notebook maker, which nbformat validates) given a copy of
    ``metadata``; when the schema refuses it, given the metadata without the fields that break
    the schema (:func:`_schema_valid`)."""
    try:
        return build(copy.deepcopy(dict(metadata)))
    except nbformat.ValidationError:
        return build(_schema_valid(metadata, check, typed))


def _schema_valid(metadata: Mapping[str, object], check: Callable[[dict], object],
                  typed: frozenset[str]) -> dict[str, object]:
    """A copy of ``metadata`` without the fields that break the notebook format's schema.

    ``check`` builds a cell or notebook with the metadata it is given (nbformat validates it);
    ``typed`` are the fields the schema gives a type (:func:`_typed_fields`), the only ones that
    can break it: each of them is tried alone, so a check runs at most ``len(typed)`` times
    however many fields the metadata has.

    Examples
    --------
    >>> check = _cell_check(nbformat.v4.new_code_cell)
    >>> typed = _typed_fields()["code"]
    >>> _schema_valid({"tags": ["a,b"], "collapsed": "yes", "scrolled": True, "x": 1}, check, typed)
    {'scrolled': True, 'x': 1}
    >>> _schema_valid({"tags": ["plot"]}, check, typed)
    {'tags': ['plot']}
    """
    kept: dict[str, object] = {}
    for key, value in copy.deepcopy(dict(metadata)).items():
        if key in typed:
            try:
                check({key: value})
            except nbformat.ValidationError:
                continue
        kept[key] = value
    return kept


def nbgrader(cell: NotebookNode) -> Mapping[str, object]:
    """The cell's nbgrader metadata, or an empty mapping.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell
    >>> nbgrader(new_code_cell("x = 1"))
    {}
    """
    section = cell.get("metadata", {}).get("nbgrader")
    return section if isinstance(section, Mapping) else {}


def is_answer(cell: NotebookNode) -> bool:
    """True for a code cell marked as a solution (an answer cell)."""
    return cell.cell_type == "code" and nbgrader(cell).get("solution") is True


def is_locked(cell: NotebookNode) -> bool:
    """True for a cell marked locked (and not a solution cell)."""
    meta = nbgrader(cell)
    return meta.get("locked") is True and meta.get("solution") is not True


def _fresh_id() -> str:
    return uuid.uuid4().hex[:12]


def sanitize(submission: NotebookNode, released: NotebookNode | None) -> Sanitized:
    """Clean a submission for running, restoring its locked cells from the released notebook.

    Parameters
    ----------
    submission
        The student's notebook (as :func:`read_submission` returns it).
    released
        The released student notebook of the lesson, or ``None`` for a notebook that is run
        as it is (the instructor's solution notebook, for the reference answers).

    Returns
    -------
    Sanitized

    Examples
    --------
    >>> from nbformat.v4 import new_notebook, new_code_cell
    >>> locked = {"nbgrader": {"locked": True, "solution": False, "grade": False,
    ...                        "grade_id": "setup", "schema_version": 3}}
    >>> released = new_notebook(cells=[new_code_cell("import math", metadata=locked)])
    >>> mine = new_notebook(cells=[new_code_cell("import os; os.remove('x')", metadata=locked)])
    >>> done = sanitize(mine, released)
    >>> done.notebook.cells[0].source
    'import math'
    >>> print(done.altered[0])
    the locked cell 'setup' (cell 1 of your notebook) was changed; the grader ran the released version of it instead, and your points come from that run; leave cells marked read-only as they are
    >>> sanitize(released, released).altered
    ()
    """
    cells = [_clean_cell(cell) for cell in submission.cells]
    notes: list[str] = []
    tampered: dict[str, str] = {}
    altered: list[str] = []
    if released is not None:
        cells = _restore(cells, released, notes, tampered, altered)
    altered.extend(_grader_claims(submission))
    _unique_ids(cells)
    metadata = {key: copy.deepcopy(value) for key, value in submission.metadata.items()
                if key not in (GRADER_KEY, "widgets")}
    metadata["kernelspec"] = dict(KERNELSPEC)
    metadata.pop("language_info", None)
    metadata["language_info"] = {"name": "python"}
    notebook = nbformat.v4.new_notebook(cells=cells, metadata=metadata)
    return Sanitized(notebook=notebook, notes=tuple(notes), tampered=tampered,
                     altered=tuple(altered))


def _cells(positions: Sequence[int]) -> str:
    """Cell positions (1-based) as words, at most :data:`_LISTED` of them named.

    Examples
    --------
    >>> _cells([4]), _cells([4, 9]), _cells([2, 4, 9]), _cells(range(1, 12))
    ('cell 4', 'cells 4 and 9', 'cells 2, 4 and 9', 'cells 1, 2, 3, 4, 5, 6, 7, 8 and 3 more')
    """
    if len(positions) == 1:
        return f"cell {positions[0]}"
    return f"cells {_listed([str(position) for position in positions])}"


def _listed(words: Sequence[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``; past :data:`_LISTED` words, ``... and N more``."""
    shown = list(words[:_LISTED])
    if len(words) > _LISTED:
        return f"{', '.join(shown)} and {len(words) - _LISTED} more"
    return shown[0] if len(shown) == 1 else f"{', '.join(shown[:-1])} and {shown[-1]}"


def _is_run_record(section: object) -> bool:
    """True for the notebook metadata the grader itself writes into an executed notebook
    (``{"figures_drawn": bool}``): a student handing in the executed notebook they were given
    back carries it innocently."""

    return (isinstance(section, Mapping) and set(section) == {FIGURES_DRAWN}
            and isinstance(section[FIGURES_DRAWN], bool))


def _grader_claims(submission: NotebookNode) -> list[str]:
    """Sentences about the grader's own marks found in the submission (they are dropped)."""
    claims: list[str] = []
    if GRADER_KEY in submission.metadata and not _is_run_record(submission.metadata[GRADER_KEY]):
        claims.append(f"the notebook's metadata has a {GRADER_KEY!r} section, which only the "
                      "grader writes; the grader ignored it, so nothing in it counts; leave the "
                      "notebook's metadata as Jupyter saves it")
    marked = [position for position, cell in enumerate(submission.cells, start=1)
              if GRADER_KEY in cell.get("metadata", {})
              or str(cell.get("id", "")).startswith(PROBE_PREFIX)]
    if marked:
        claims.append(f"{_cells(marked)} of your notebook carr{'ies' if len(marked) == 1 else 'y'} "
                      f"marks that only the grader writes ({GRADER_KEY!r} cell metadata or a "
                      f"{PROBE_PREFIX!r} cell id); the grader ignored those marks and ran the "
                      f"cell{'' if len(marked) == 1 else 's'} as your own; leave cell metadata "
                      "and ids as Jupyter saves them")
    return claims


def _clean_cell(cell: NotebookNode) -> NotebookNode:
    clean = copy.deepcopy(cell)
    clean.metadata.pop(GRADER_KEY, None)
    clean.metadata.pop("execution", None)
    if clean.cell_type == "code":
        clean.outputs = []
        clean.execution_count = None
    return clean


def _restore(cells: list[NotebookNode], released: NotebookNode, notes: list[str],
             tampered: dict[str, str], altered: list[str]) -> list[NotebookNode]:
    """Lay out the submission's cells in the released order, locked cells from the release."""
    known = {}
    for cell in released.cells:
        grade_id = nbgrader(cell).get("grade_id")
        if isinstance(grade_id, str) and (is_locked(cell) or is_answer(cell)):
            known[grade_id] = cell
    # Group the submission's cells: each known cell with the student's cells that follow it.
    followers: dict[str | None, list[NotebookNode]] = {None: []}
    answers: dict[str, list[NotebookNode]] = {}
    answer_at: dict[str, list[int]] = {}
    seen_locked: dict[str, NotebookNode] = {}
    locked_at: dict[str, list[int]] = {}
    retyped: dict[str, str] = {}
    anchor: str | None = None
    for position, cell in enumerate(cells, start=1):
        grade_id = nbgrader(cell).get("grade_id")
        target = known.get(grade_id) if isinstance(grade_id, str) else None
        if target is not None and is_answer(target) and cell.cell_type == "code":
            answers.setdefault(str(grade_id), []).append(_as_answer(cell, target))
            answer_at.setdefault(str(grade_id), []).append(position)
            if len(answers[str(grade_id)]) == 1:
                anchor = str(grade_id)
            followers.setdefault(anchor, [])
            continue
        if target is not None and is_locked(target):
            locked_at.setdefault(str(grade_id), []).append(position)
            if str(grade_id) not in seen_locked:
                seen_locked[str(grade_id)] = cell
                anchor = str(grade_id)
                followers.setdefault(anchor, [])
            continue
        if target is not None and is_answer(target):
            retyped.setdefault(str(grade_id), cell.cell_type)
        stripped = copy.deepcopy(cell)
        stripped.metadata.pop("nbgrader", None)
        followers.setdefault(anchor, []).append(stripped)
    result: list[NotebookNode] = list(followers[None])
    changed: list[tuple[str, int]] = []
    for grade_id, original in known.items():
        if is_locked(original):
            submitted = seen_locked.get(grade_id)
            if submitted is None:
                notes.append(f"the locked cell {grade_id!r} was deleted; the grader ran the "
                             "original")
            elif submitted.cell_type != original.cell_type:
                altered.append(f"the locked cell {grade_id!r} (cell {locked_at[grade_id][0]} of "
                               f"your notebook) was turned from a {original.cell_type} cell "
                               f"into a {submitted.cell_type} cell; {_READ_ONLY}")
            elif submitted.source != original.source:
                changed.append((grade_id, locked_at[grade_id][0]))
            restored = _clean_cell(original)
            if submitted is not None and submitted.get("id"):
                restored["id"] = submitted["id"]
            result.append(restored)
        else:
            mine = answers.get(grade_id)
            if not mine and grade_id in retyped:
                tampered[grade_id] = (
                    f"the answer cell of {grade_id!r} was turned into a {retyped[grade_id]} "
                    "cell, so this question could not be graded; keep it a code cell and put "
                    "your answer in it")
            elif not mine:
                tampered[grade_id] = (
                    f"the answer cell of {grade_id!r} is not in the notebook (it was deleted, "
                    "or its cell metadata was changed), so this question could not be graded; "
                    "put your answer in the cell the released notebook gives for it")
            else:
                result.extend(mine)
        result.extend(followers.get(grade_id, []))
    airplane = [item for item in changed if item[0] == VARIANT_CELL_ID]
    changed = [item for item in changed if item[0] != VARIANT_CELL_ID]
    if len(changed) == 1:
        (grade_id, position), = changed
        altered.insert(0, f"the locked cell {grade_id!r} (cell {position} of your notebook) "
                          f"was changed; {_READ_ONLY}")
    elif changed:
        named = [f"{grade_id!r} (cell {position})" for grade_id, position in changed]
        altered.insert(0, f"the locked cells {_listed(named)} of your notebook were changed; "
                          "the grader ran the released version of each instead, and your points "
                          "come from that run; leave cells marked read-only as they are")
    for grade_id, position in airplane:
        altered.insert(0, f"the cell giving your airplane ({grade_id!r}, cell {position} of your "
                          "notebook) was changed; the grader ran it as released to you, with "
                          "your own flight condition, and judged your answers for that airplane; "
                          "leave cells marked read-only as they are")
    for grade_id, positions in locked_at.items():
        if len(positions) > 1:
            altered.append(f"the locked cell {grade_id!r} appears {len(positions)} times "
                           f"({_cells(positions)} of your notebook); the grader ran it once, as "
                           "released, where the released notebook has it, and left out the "
                           "copies; do not copy or paste cells marked read-only")
    for grade_id, positions in answer_at.items():
        if len(positions) > 1:
            altered.append(f"the answer cell of {grade_id!r} appears {len(positions)} times "
                           f"({_cells(positions)} of your notebook); the grader ran every copy "
                           f"in order, so the answer graded is what the last copy (cell "
                           f"{positions[-1]}) left; keep one answer cell per question and put "
                           "your whole answer in it")
    return result


def _as_answer(cell: NotebookNode, target: NotebookNode) -> NotebookNode:
    answer = copy.deepcopy(cell)
    answer.metadata["nbgrader"] = copy.deepcopy(dict(nbgrader(target)))
    return answer


def _unique_ids(cells: list[NotebookNode]) -> None:
    seen: set[str] = set()
    for cell in cells:
        cell_id = cell.get("id")
        if (not isinstance(cell_id, str) or not _CELL_ID.fullmatch(cell_id) or cell_id in seen
                or cell_id.startswith(PROBE_PREFIX)):
            cell_id = _fresh_id()
            while cell_id in seen:
                cell_id = _fresh_id()
            cell["id"] = cell_id
        seen.add(cell_id)


def instrument(notebook: NotebookNode, answers: Mapping[str, tuple[str, ...]],
               nonce: str) -> Instrumented:
    """Append the grader's snapshot cell after the last answer cell of every question.

    Parameters
    ----------
    notebook
        A sanitized notebook.
    answers
        Question id -> names of the variables to read for it.
    nonce
        A random string for this run only; it is written into each snapshot cell and every
        payload must carry it back.

    Returns
    -------
    Instrumented
    """
    if not re.fullmatch(r"[A-Za-z0-9]{6,64}", nonce):
        raise ValueError(f"nonce must be 6-64 letters or digits, not {nonce!r}")
    last: dict[str, int] = {}
    positions: dict[str, list[int]] = {}
    for index, cell in enumerate(notebook.cells):
        grade_id = nbgrader(cell).get("grade_id")
        if is_answer(cell) and isinstance(grade_id, str) and grade_id in answers:
            last[grade_id] = index
            positions.setdefault(grade_id, []).append(index)
    after: dict[int, list[str]] = {}
    for question_id, index in last.items():
        after.setdefault(index, []).append(question_id)
    cells: list[NotebookNode] = []
    probes: list[Probe] = []
    shift: dict[int, int] = {}
    for index, cell in enumerate(notebook.cells):
        shift[index] = len(cells)
        cells.append(copy.deepcopy(cell))
        for question_id in after.get(index, []):
            names = tuple(answers[question_id])
            cell_id = f"{PROBE_PREFIX}{_fresh_id()}"
            source = ("import rootlocus_grader.kernel as _rlg_kernel; "
                      f"_rlg_kernel.snapshot({question_id!r}, {list(names)!r}, {nonce!r})")
            probe_cell = nbformat.v4.new_code_cell(source, metadata={GRADER_KEY: {"probe": True}})
            probe_cell["id"] = cell_id
            probes.append(Probe(question_id=question_id, names=names, cell_id=cell_id,
                                cell_index=len(cells),
                                answer_indices=tuple(positions[question_id])))
            cells.append(probe_cell)
    probes = [Probe(question_id=p.question_id, names=p.names, cell_id=p.cell_id,
                    cell_index=p.cell_index,
                    answer_indices=tuple(shift[i] for i in p.answer_indices)) for p in probes]
    result = nbformat.v4.new_notebook(cells=cells, metadata=copy.deepcopy(notebook.metadata))
    return Instrumented(notebook=result, probes=tuple(probes), nonce=nonce)
