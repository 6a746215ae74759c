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

:func:`with_variant` writes one student's variant into the student notebook as a single locked
"given" code cell that defines ``condition``, the flight condition of that student's airplane,
marked read-only like every other locked cell of a release.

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
import math
import tomllib
from pathlib import Path
from typing import Any

import nbformat
from nbformat import NotebookNode

from rootlocus.aircraft import example_flight_condition
from rootlocus.errors import VariantError
from rootlocus.variants import ParameterRange, Variant, VariantFamily, decimal_text
from rootlocus_grader.errors import LessonError, VariantSpecError
from rootlocus_grader.prepare.sanitize import nbgrader

#: The grade_id (and cell id) of the given cell holding a student's flight condition.
VARIANT_CELL_ID = "flight-condition-variant"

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
    """A copy of a student notebook with the variant's given cell inserted (the input is unchanged).

    The cell goes right after the first locked code cell that imports ``rootlocus`` (the
    setup cell), or first when there is none. It is marked locked like every locked cell of
    a release (nbgrader ``locked``, JupyterLab ``editable`` and ``deletable`` false), with the
    grade_id and cell id :data:`VARIANT_CELL_ID`.

    Raises
    ------
    LessonError
        If the notebook already has a cell with that grade_id or id (a variant was written
        into it before).

    Examples
    --------
    >>> import sympy
    >>> from nbformat.v4 import new_notebook, new_code_cell
    >>> setup = new_code_cell("import rootlocus as rl", metadata={"nbgrader": {"locked": True}})
    >>> variant = Variant(values=(("V_N", sympy.Integer(97)),), attempt=0)
    >>> done = with_variant(new_notebook(cells=[setup, new_code_cell("x = 1")]), variant)
    >>> [cell.get("id") for cell in done.cells][1], done.cells[1].metadata["nbgrader"]["locked"]
    ('flight-condition-variant', True)
    """
    for cell in notebook.cells:
        if cell.get("id") == VARIANT_CELL_ID or nbgrader(cell).get("grade_id") == VARIANT_CELL_ID:
            raise LessonError(f"the notebook already has a cell {VARIANT_CELL_ID!r}; write a "
                              "variant into the blank student notebook, once")
    result = copy.deepcopy(notebook)
    cell = nbformat.v4.new_code_cell(variant_source(variant), metadata={
        "nbgrader": {"locked": True, "solution": False, "grade": False,
                     "grade_id": VARIANT_CELL_ID, "schema_version": 3},
        "editable": False, "deletable": False})
    cell["id"] = VARIANT_CELL_ID
    position = next((i + 1 for i, c in enumerate(result.cells)
                     if c.cell_type == "code" and nbgrader(c).get("locked") is True
                     and "rootlocus" in c.source), 0)
    result.cells.insert(position, cell)
    return result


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


__all__ = ["VARIANT_CELL_ID", "parse_variants", "load_variants", "variant_source", "with_variant"]

