"""Each lesson's words against its check spec: stated tolerances, significant figures, form checks.

An exercise's text is the section of markdown that starts at a heading naming the question
(``### Exercise q4 ...`` or ``### Exercise 4 (q4, ...)``) and runs to the next heading or code
cell. A tolerance the text states must be the spec's; a text asking for N significant figures
must have a tolerance that admits N-figure rounding; the check cells after an answer cell must
look at every answer the spec grades.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from rootlocus_grader.author.spec import Question, load_spec

LESSONS = Path(__file__).resolve().parents[2] / "lessons"
NOTEBOOKS = sorted(LESSONS.glob("[0-9][0-9]_*.ipynb"))
NUMBER_WORDS = {"two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8}
SIGNIFICANT = re.compile(r"\b(two|three|four|five|six|seven|eight|\d)\s+significant\s+figures", re.I)
STATED_RTOL = re.compile(r"relative\s+tolerance\s+of\s+\$(?:(\d+(?:\.\d+)?)\s*\\times\s*)?10\^\{(-?\d+)\}\$")
HEADING = re.compile(r"^#{1,6} .*$", re.M)
ROUNDING_SAFETY = 1.1
"""A tolerance admits N-figure rounding when rtol >= 0.5 * 10^(1 - N) times this margin."""


def _spec(notebook: Path):
    return load_spec(notebook.with_name(notebook.stem + ".checks.toml"))


def _sections(nb: nbformat.NotebookNode) -> list[tuple[str, str]]:
    """(heading, text) for every markdown section; a section ends at a heading or a code cell."""
    sections: list[tuple[str, str]] = []
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            sections.append(("", ""))      # a code cell closes the open section
            continue
        source = cell.source
        starts = [m.start() for m in HEADING.finditer(source)]
        if not starts or starts[0] > 0:
            head_text = source[:starts[0]] if starts else source
            heading, text = sections.pop() if sections else ("", "")
            sections.append((heading, text + "\n" + head_text))
        for begin, end in zip(starts, starts[1:] + [len(source)]):
            block = source[begin:end]
            heading, _, text = block.partition("\n")
            sections.append((heading, text))
    return [(heading, text) for heading, text in sections if heading]


def exercise_text(nb: nbformat.NotebookNode, question_id: str) -> str:
    """The text of the exercise that asks question ``question_id`` (heading included)."""
    found = [heading + "\n" + text for heading, text in _sections(nb)
             if "exercise" in heading.lower() and re.search(rf"\b{re.escape(question_id)}\b", heading)]
    assert len(found) == 1, f"{question_id}: {len(found)} exercise headings name it, expected 1"
    return found[0]


def _stated_rtols(text: str) -> set[float]:
    return {float(f"{m.group(1) or 1}e{m.group(2)}") for m in STATED_RTOL.finditer(text)}


def _questions() -> list[tuple[Path, Question]]:
    return [(notebook, question) for notebook in NOTEBOOKS for question in _spec(notebook).questions]


QUESTIONS = _questions()
IDS = [f"{notebook.stem[:2]}-{question.id}" for notebook, question in QUESTIONS]


def test_the_texts_of_at_least_five_lessons_are_read():
    assert len(NOTEBOOKS) >= 5 and len(QUESTIONS) >= 5 * 4


@pytest.mark.parametrize(("notebook", "question"), QUESTIONS, ids=IDS)
def test_a_tolerance_the_text_states_is_the_spec_tolerance(notebook: Path, question: Question):
    text = exercise_text(nbformat.read(notebook, as_version=4), question.id)
    stated = _stated_rtols(text)
    if stated:
        assert "rtol" in question.params, f"{question.id} states a relative tolerance its check has not"
        assert stated == {question.params["rtol"]}, f"{question.id}: text {stated}, spec {question.params}"


@pytest.mark.parametrize(("notebook", "question"), QUESTIONS, ids=IDS)
def test_a_text_asking_for_n_significant_figures_admits_n_figure_rounding(notebook: Path,
                                                                           question: Question):
    text = exercise_text(nbformat.read(notebook, as_version=4), question.id)
    for match in SIGNIFICANT.finditer(text):
        word = match.group(1).lower()
        figures = NUMBER_WORDS.get(word) or int(word)
        needed = 0.5 * 10.0 ** (1 - figures) * ROUNDING_SAFETY
        assert question.params.get("rtol", 0) >= needed, (
            f"{question.id} asks for {figures} significant figures but its rtol "
            f"{question.params.get('rtol')} is below {needed:.2g}")


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_the_intro_tolerance_is_the_tolerance_of_every_question_that_states_none(notebook: Path):
    nb = nbformat.read(notebook, as_version=4)
    stated = sorted(_stated_rtols(nb.cells[0].source))
    if not stated:
        return
    default = max(stated)     # the intro names the number tolerance and the tighter polynomial one
    for question in _spec(notebook).questions:
        if question.kind in {"number", "complex", "roots", "intervals"} and not _stated_rtols(
                exercise_text(nb, question.id)):
            assert question.params["rtol"] == pytest.approx(default), question.id
        if question.kind == "polynomial":
            assert question.params["rtol"] in stated, question.id


def test_the_significant_figures_rule_fails_a_tolerance_that_is_too_tight():
    # the parsing and the rule, on a text like the one lesson 3 had before its tolerance was fixed
    text = "compute them, to at least four significant figures"
    (match,) = SIGNIFICANT.finditer(text)
    assert NUMBER_WORDS[match.group(1)] == 4
    assert not 2e-4 >= 0.5 * 10.0 ** (1 - 4) * ROUNDING_SAFETY
    assert _stated_rtols(r"within a relative tolerance of $6 \times 10^{-4}$, and") == {6e-4}


@pytest.mark.parametrize(("notebook", "question"), QUESTIONS, ids=IDS)
def test_the_check_cells_after_an_answer_look_at_every_answer(notebook: Path, question: Question):
    nb = nbformat.read(notebook, as_version=4)
    index = next(i for i, cell in enumerate(nb.cells)
                 if cell.metadata.get("nbgrader", {}).get("grade_id") == question.id)
    checked: set[str] = set()
    for cell in nb.cells[index + 1:]:
        calls = re.findall(rf"check\(\"{re.escape(question.id)}\",\s*(\w+)\)", cell.source)
        if cell.cell_type != "code" or not calls:
            break
        checked.update(calls)
    missing = set(question.answers) - checked
    assert not missing, f"{question.id}: no check() for {sorted(missing)}"
