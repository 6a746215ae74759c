"""The small test lesson of the grader's tests (``fixtures/mini.ipynb`` + ``mini.checks.toml``)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import nbformat

FIXTURES = Path(__file__).resolve().parent / "fixtures"
MINI = FIXTURES / "mini.ipynb"
MINI_SPEC = FIXTURES / "mini.checks.toml"


def mini_notebook() -> nbformat.NotebookNode:
    """A fresh copy of the test lesson notebook (with solutions)."""
    return nbformat.read(str(MINI), as_version=4)


def mini_answers() -> dict[str, tuple[str, ...]]:
    """Question id -> answer variables, read from the check spec with tomllib."""
    spec = tomllib.loads(MINI_SPEC.read_text())
    return {q["id"]: tuple(q["answers"]) for q in spec["questions"]}
