"""Per-student variants in a lesson: the ``[variants]`` table of its check spec, and the given cell.

A lesson whose airplane differs from student to student declares, in its ``NAME.checks.toml``,
which stability derivatives vary and over which decimal grid (see :mod:`rootlocus.variants`)::

    [variants]
    max_tries = 100                                  # optional: draws before giving up
    V_N = { low = "90", high = "110", step = "1" }   # one inline table per varied symbol
    M_q = { low = "-1.6", high = "-1.0", step = "0.001" }

Bounds are best written as strings, which are read as exact decimals; TOML integers and floats
are accepted too (a float as the shortest decimal that prints it). :func:`parse_variants`
validates such a table into a :class:`rootlocus.variants.VariantFamily`; :func:`load_variants`
reads it from a spec file.

:func:`with_variant` writes one student's variant into a lesson's one locked "given" code cell
with the grade_id ``flight-condition``, the cell that defines ``condition``, the flight condition
of that student's airplane: into the solution notebook for that variant's references, into the
student notebook for the student's release. :func:`class_variants` draws a whole class.

Examples
--------
>>> family = parse_variants({"M_q": {"low": "-1.6", "high": "-1.0", "step": "0.001"}}, "lesson")
>>> [(r.symbol.name, r.count) for r in family.ranges]
[('M_q', 601)]
>>> parse_variants({"M_x": {"low": "1", "high": "2", "step": "1"}}, "lesson")
Traceback (most recent call last):
...
rootlocus_grader.errors.VariantSpecError: lesson: [variants] key 'M_x': M_x is not a symbol of the flight condition; vary one of D_V, D_alpha, L_V, L_alpha, L_dE, M_V, M_alpha, M_dE, M_q, V_N, g
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from nbformat import NotebookNode

from rootlocus.aircraft import example_flight_condition
from rootlocus.errors import VariantError
from rootlocus.variants import (ParameterRange, Variant, VariantFamily, decimal_text, draw,
                                story_problems, variant_for)
from rootlocus_grader.errors import LessonError, VariantSpecError
from rootlocus_grader.prepare.sanitize import VARIANT_CELL_ID, nbgrader

_OPTIONS = ("max_tries",)
_RANGE_KEYS = ("low", "high", "step")


def parse_variants(table: Any, where: str) -> VariantFamily:
    """The variant family declared by a ``[variants]`` table.

    Parameters
    ----------
    table
        The table as ``tomllib`` parsed it.
    where
        Words naming the spec file, for messages.

    Returns
    -------
    rootlocus.variants.VariantFamily

    Raises
    ------
    VariantSpecError
        Naming the key that is wrong and what to write instead.

    Examples
    --------
    >>> parse_variants({"V_N": {"low": 90, "high": 110, "step": 1}, "max_tries": 5}, "x").max_tries
    5
    >>> parse_variants({"V_N": {"low": 90, "high": 110}}, "x")
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.VariantSpecError: x: [variants] key 'V_N': give low, high and step (missing: step)
    """
    if type(table) is not dict:
        raise VariantSpecError(f"{where}: 'variants' must be a table ([variants]), not "
                               f"{type(table).__name__}")
    symbols = {symbol.name: symbol for symbol in example_flight_condition()}
    options: dict[str, int] = {}
    ranges: list[ParameterRange] = []
    for key, value in table.items():
        label = f"{where}: [variants] key {key!r}"
        if key in _OPTIONS:
            if type(value) is not int or value < 1:
                raise VariantSpecError(f"{label}: give a positive integer, not {value!r}")
            options[key] = value
            continue
        if key not in symbols:
            raise VariantSpecError(f"{label}: {key} is not a symbol of the flight condition; "
                                   f"vary one of {', '.join(sorted(symbols))}")
        ranges.append(_range(symbols[key], value, label))
    if not ranges:
        raise VariantSpecError(f"{where}: [variants] varies nothing; add a line such as "
                               "M_q = { low = \"-1.6\", high = \"-1.0\", step = \"0.001\" }")
    try:
        return VariantFamily(ranges=tuple(ranges), **options)
    except VariantError as error:
        raise VariantSpecError(f"{where}: [variants]: {error}") from None


def load_variants(path: str | Path) -> VariantFamily | None:
    """The variant family of a check spec file, or None when it has no ``[variants]`` table.

    Raises
    ------
    VariantSpecError
        When the file is not valid TOML or the table is invalid.
    """
    spec = Path(path)
    try:
        data = tomllib.loads(spec.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise VariantSpecError(f"{spec}: cannot read the check spec ({error})") from None
    if "variants" not in data:
        return None
    return parse_variants(data["variants"], str(spec))


def variant_source(variant: Variant) -> str:
    """The source of the given cell that defines ``condition`` for ``variant``.

    Examples
    --------
    >>> import sympy
    >>> print(variant_source(Variant(values=(("M_q", sympy.Rational(-1102, 1000)),), attempt=0)))
    # Your airplane: the flight condition every exercise of this notebook uses (given, read-only).
    import sympy
    from rootlocus import aircraft
    <BLANKLINE>
    condition = aircraft.example_flight_condition() | {
        aircraft.M_q: sympy.Rational("-1.102"),
    }
    """
    lines = [f"    aircraft.{name}: sympy.Rational(\"{decimal_text(value)}\"),"
             for name, value in variant.values]
    return "\n".join([
        "# Your airplane: the flight condition every exercise of this notebook uses "
        "(given, read-only).",
        "import sympy",
        "from rootlocus import aircraft",
        "",
        "condition = aircraft.example_flight_condition() | {",
        *lines,
        "}",
    ])


def with_variant(notebook: NotebookNode, variant: Variant) -> NotebookNode:
    """A copy of a lesson or student notebook whose airplane is ``variant`` (the input is unchanged).

    A lesson whose answers depend on the airplane has exactly one locked code cell with the
    nbgrader grade_id :data:`VARIANT_CELL_ID` that defines ``condition``; its source is replaced
    by :func:`variant_source` and its metadata kept, so it stays locked (and
    :func:`~rootlocus_grader.prepare.sanitize.sanitize` restores it from the student's release
    when it is edited).

    Raises
    ------
    LessonError
        If the notebook has no such cell, more than one, or one that is not a locked code cell.

    Examples
    --------
    >>> import sympy
    >>> from nbformat.v4 import new_notebook, new_code_cell
    >>> given = new_code_cell("condition = rl.example_flight_condition()", metadata={
    ...     "nbgrader": {"locked": True, "grade_id": "flight-condition"}})
    >>> variant = Variant(values=(("V_N", sympy.Integer(97)),), attempt=0)
    >>> done = with_variant(new_notebook(cells=[given, new_code_cell("x = 1")]), variant)
    >>> done.cells[0].source.splitlines()[-2], done.cells[0].metadata["nbgrader"]["locked"]
    ('    aircraft.V_N: sympy.Rational("97"),', True)
    >>> with_variant(new_notebook(cells=[new_code_cell("x = 1")]), variant)
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.LessonError: the notebook has no cell with the nbgrader grade_id 'flight-condition', so no student's airplane can be written into it; give the lesson one locked code cell with that grade_id that defines condition
    """
    found = [i for i, cell in enumerate(notebook.cells)
             if nbgrader(cell).get("grade_id") == VARIANT_CELL_ID]
    if not found:
        raise LessonError(f"the notebook has no cell with the nbgrader grade_id "
                          f"{VARIANT_CELL_ID!r}, so no student's airplane can be written into it; "
                          "give the lesson one locked code cell with that grade_id that defines "
                          "condition")
    if len(found) > 1:
        raise LessonError(f"the notebook has {len(found)} cells with the nbgrader grade_id "
                          f"{VARIANT_CELL_ID!r} (cells {', '.join(str(i + 1) for i in found)}); "
                          "keep exactly one, the locked cell that defines condition")
    (position,) = found
    cell = notebook.cells[position]
    if cell.cell_type != "code" or nbgrader(cell).get("locked") is not True:
        raise LessonError(f"cell {position + 1} (grade_id {VARIANT_CELL_ID!r}) must be a locked "
                          "code cell (nbgrader \"locked\": true) that defines condition")
    result = copy.deepcopy(notebook)
    result.cells[position].source = variant_source(variant)
    result.cells[position].outputs = []
    result.cells[position].execution_count = None
    return result


def variant_key(variant: Variant) -> str:
    """The canonical text of a variant's values: equal keys, equal airplanes.

    Examples
    --------
    >>> import sympy
    >>> variant_key(Variant(values=(("V_N", sympy.Integer(97)), ("M_q", sympy.Rational(-13, 10))),
    ...                     attempt=2))
    '[["V_N", "97"], ["M_q", "-1.3"]]'
    """
    return json.dumps(variant_values(variant))


def variant_values(variant: Variant) -> list[list[str]]:
    """A variant's values as exact decimal texts, name by name (what :func:`variant_key` writes
    and a Gradescope bundle stores of each airplane).

    Examples
    --------
    >>> import sympy
    >>> variant_values(Variant(values=(("M_q", sympy.Rational(-13, 10)),), attempt=1))
    [['M_q', '-1.3']]
    """
    return [[name, decimal_text(value)] for name, value in variant.values]


def variant_from_values(values: Sequence[Sequence[str]]) -> Variant:
    """The variant whose values :func:`variant_values` wrote (read from the bundle, which the
    instructor's machine wrote; never from a submission).

    Examples
    --------
    >>> variant_from_values([["M_q", "-1.3"]]).values
    (('M_q', -13/10),)
    """
    import sympy

    return Variant(values=tuple((str(name), sympy.Rational(str(text))) for name, text in values),
                   attempt=0)


def variant_label(variant: Variant) -> str:
    """A short stable label of an airplane, for the instructor: ``A-`` and the first 8 hex
    digits of the SHA-256 of its :func:`variant_key` (equal airplanes, equal labels; it does
    not depend on the course secret or on who drew it).

    ``release`` prints it for every student and ``grades.csv`` has it in its ``airplane``
    column; nothing a student sees carries it.

    Examples
    --------
    >>> import sympy
    >>> label = variant_label(Variant(values=(("V_N", sympy.Integer(97)),), attempt=0))
    >>> label, label == variant_label(Variant(values=(("V_N", sympy.Integer(97)),), attempt=3))
    ('A-961fae4c', True)
    """
    return "A-" + hashlib.sha256(variant_key(variant).encode("utf-8")).hexdigest()[:8]


def draw_class(student_ids: Sequence[str], secret: str,
               family: VariantFamily) -> Iterator[tuple[str, Variant]]:
    """Every student's variant (:func:`rootlocus.variants.variant_for`), one at a time in
    roster order, the story of each distinct first draw checked once.

    Students whose first draws are the same airplane share one story check; a student whose
    first draw does not keep the story gets :func:`~rootlocus.variants.variant_for`'s answer
    (which draws on). Each pair is the same as calling ``variant_for`` for the student. A
    caller may start work on an airplane while the next ones are drawn.

    Raises
    ------
    VariantError, VariantFamilyTooTightError
        As :func:`~rootlocus.variants.variant_for` does.
    """
    kept: dict[str, bool] = {}
    for student in student_ids:
        first = draw(student, secret, family, 0)
        key = variant_key(first)
        if key not in kept:
            kept[key] = not story_problems(first.condition(), family.bounds, family.scenarios)
        yield student, first if kept[key] else variant_for(student, secret, family)


def class_variants(student_ids: Sequence[str], secret: str,
                   family: VariantFamily) -> dict[str, Variant]:
    """Every student's variant, student id -> variant (:func:`draw_class`, all at once).

    Raises
    ------
    VariantError, VariantFamilyTooTightError
        As :func:`~rootlocus.variants.variant_for` does.
    """
    return dict(draw_class(student_ids, secret, family))


def _range(symbol: Any, value: Any, label: str) -> ParameterRange:
    if type(value) is not dict:
        raise VariantSpecError(f"{label}: give an inline table {{ low = ..., high = ..., "
                               f"step = ... }}, not {value!r}")
    unknown = sorted(set(value) - set(_RANGE_KEYS))
    if unknown:
        raise VariantSpecError(f"{label}: unknown key {unknown[0]!r}; the keys are low, high "
                               "and step")
    missing = [key for key in _RANGE_KEYS if key not in value]
    if missing:
        raise VariantSpecError(f"{label}: give low, high and step (missing: {', '.join(missing)})")
    bounds = [_decimal(value[key], f"{label}, {key}") for key in _RANGE_KEYS]
    try:
        return ParameterRange(symbol, *bounds)
    except VariantError as error:
        raise VariantSpecError(f"{label}: {error}") from None


def _decimal(value: Any, label: str) -> str | int:
    if type(value) is int:
        return value
    if type(value) is float and math.isfinite(value):
        return repr(value)
    if type(value) is str:
        return value
    raise VariantSpecError(f"{label}: {value!r} is not a number; write a decimal such as "
                           "\"-1.6\"")


__all__ = ["VARIANT_CELL_ID", "parse_variants", "load_variants", "variant_source", "with_variant",
           "variant_key", "variant_values", "variant_from_values", "variant_label", "draw_class",
           "class_variants"]

