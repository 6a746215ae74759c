"""The [variants] table of a check spec, and the given cell that carries a student's airplane."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import nbformat
import pytest
import sympy

from rootlocus.aircraft import L_alpha, M_q, V_N, example_flight_condition
from rootlocus.variants import variant_for
from rootlocus_grader.author.release import release_notebook
from rootlocus_grader.author.variants import (VARIANT_CELL_ID, load_variants, parse_variants,
                                              variant_source, with_variant)
from rootlocus_grader.errors import VariantSpecError
from rootlocus_grader.prepare.sanitize import is_locked, sanitize

ROOT = Path(__file__).resolve().parents[2]
SECRET = "the instructor's secret for these tests"

HEAD = 'format = 1\ntitle = "t"\n'
VARIANTS = """
[variants]
max_tries = 20
V_N = { low = "90", high = "110", step = "1" }
M_q = { low = -1.6, high = -1.0, step = 0.001 }
L_alpha = { low = 110, high = 140, step = 1 }
"""
QUESTIONS = '\n[[questions]]\nid = "q1"\npoints = 1\nanswers = ["x"]\ncheck = "number"\n'
TABLE = HEAD + VARIANTS + QUESTIONS


def test_a_table_parses_into_a_family(tmp_path):
    spec = tmp_path / "lesson.checks.toml"
    spec.write_text(TABLE)
    family = load_variants(spec)
    assert family is not None and family.max_tries == 20
    ranges = {grid.symbol: grid for grid in family.ranges}
    assert set(ranges) == {V_N, M_q, L_alpha}
    assert ranges[M_q].low == sympy.Rational(-8, 5) and ranges[M_q].step == sympy.Rational(1, 1000)
    variant = variant_for("s1", SECRET, family)
    assert {name for name, _ in variant.values} == {"V_N", "M_q", "L_alpha"}


def test_a_spec_without_a_table_has_no_family(tmp_path):
    spec = tmp_path / "lesson.checks.toml"
    spec.write_text(HEAD + QUESTIONS)
    assert load_variants(spec) is None


@pytest.mark.parametrize("table, message", [
    ([1, 2], "must be a table"),
    ({}, "varies nothing"),
    ({"max_tries": 0, "M_q": {"low": "-1", "high": "0", "step": "1"}}, "positive integer"),
    ({"max_tries": True, "M_q": {"low": "-1", "high": "0", "step": "1"}}, "positive integer"),
    ({"M_x": {"low": "1", "high": "2", "step": "1"}}, "not a symbol of the flight condition"),
    ({"M_q": "-1.6 .. -1.0"}, "inline table"),
    ({"M_q": {"low": "-1.6", "high": "-1.0"}}, r"missing: step"),
    ({"M_q": {"low": "-1.6", "high": "-1.0", "step": "0.1", "mean": "0"}}, "unknown key 'mean'"),
    ({"M_q": {"low": "-1.0", "high": "-1.6", "step": "0.1"}}, "empty"),
    ({"M_q": {"low": "-1.6", "high": "-1.0", "step": "0.25"}}, "whole steps"),
    ({"M_q": {"low": "-1.6", "high": "lots", "step": "0.1"}}, "not a decimal"),
    ({"M_q": {"low": [1], "high": "-1.0", "step": "0.1"}}, "not a number"),
    ({"M_q": {"low": math.nan, "high": "-1.0", "step": "0.1"}}, "not a number"),
])
def test_bad_tables_get_clear_errors(table, message):
    with pytest.raises(VariantSpecError, match=message) as caught:
        parse_variants(table, "lessons/x.checks.toml")
    assert str(caught.value).startswith("lessons/x.checks.toml")


def test_unreadable_spec_files_are_reported(tmp_path):
    spec = tmp_path / "lesson.checks.toml"
    spec.write_text("[variants\n")
    with pytest.raises(VariantSpecError, match="cannot read the check spec"):
        load_variants(spec)


def _lesson() -> nbformat.NotebookNode:
    return nbformat.read(ROOT / "lessons" / "01_modes_of_motion.ipynb", as_version=4)


def _answers() -> dict[str, tuple[str, ...]]:
    import tomllib
    spec = tomllib.loads((ROOT / "lessons" / "01_modes_of_motion.checks.toml").read_text())
    return {q["id"]: tuple(q["answers"]) for q in spec["questions"]}


def test_the_given_cell_defines_the_students_condition():
    variant = variant_for("s7", SECRET)
    namespace: dict = {}
    exec(compile(variant_source(variant), "<variant>", "exec"), namespace)  # our own source
    condition = namespace["condition"]
    assert dict(condition) == dict(variant.condition())
    assert set(condition) == set(example_flight_condition())


def _given(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    (cell,) = [c for c in notebook.cells
               if c.metadata.get("nbgrader", {}).get("grade_id") == VARIANT_CELL_ID]
    return cell


def test_the_given_cell_of_the_release_takes_the_students_airplane_and_stays_locked():
    released = release_notebook(_lesson(), _answers(), {}, name="lesson", title="A lesson")
    variant = variant_for("s8", SECRET)
    before = copy.deepcopy(released)
    student = with_variant(released, variant)
    assert released == before                                     # pure
    assert len(student.cells) == len(released.cells)
    cell = _given(student)
    assert cell.source == variant_source(variant)
    assert is_locked(cell) and cell.metadata["editable"] is False and cell.metadata["deletable"] is False
    for name, _ in variant.values:
        assert f'aircraft.{name}: sympy.Rational("{variant.decimal(name)}")' in cell.source
    changed = [i for i, (a, b) in enumerate(zip(released.cells, student.cells)) if a != b]
    assert changed == [student.cells.index(cell)]
    nbformat.validate(student)


def test_an_edited_given_cell_is_restored_by_sanitize_and_flagged():
    student = with_variant(release_notebook(_lesson(), _answers(), {}, name="lesson", title="A lesson"), variant_for("s9", SECRET))
    edited = copy.deepcopy(student)
    cell = _given(edited)
    cell.source = cell.source.replace("aircraft.V_N: sympy.Rational(", "aircraft.V_N: 1 + sympy.Rational(")
    cleaned = sanitize(edited, student)
    assert _given(cleaned.notebook).source == _given(student).source
    assert any(VARIANT_CELL_ID in message for message in cleaned.altered)


def test_a_variant_written_twice_is_the_last_one():
    released = release_notebook(_lesson(), _answers(), {}, name="lesson", title="A lesson")
    twice = with_variant(with_variant(released, variant_for("s9", SECRET)), variant_for("s1", SECRET))
    assert twice == with_variant(released, variant_for("s1", SECRET))
