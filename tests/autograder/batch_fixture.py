"""Helpers of the batch tests: a released test lesson, its reference cache, sample submissions.

The reference answers are computed once (one kernel) into a seed directory and copied into
each test's output directory, where the grader finds them in its private cache.
"""

from __future__ import annotations

import os
import shutil
import tomllib
from pathlib import Path

import nbformat

from lesson_fixture import MINI, MINI_SPEC
from rootlocus_grader.run.layouts import collect
from rootlocus_grader.run.manifest import Entry, assign
from rootlocus_grader.run.pipeline import CACHE_DIR, GradeOptions, load_lesson, release_lesson
from rootlocus_grader.run.roster import Roster
from rootlocus_grader.author.samples import build_samples
from rootlocus_grader.sandbox.plan import ResourceLimits

LESSON = MINI          # the lesson the batch tests grade
POINTS = {q["id"]: float(q["points"]) for q in tomllib.loads(MINI_SPEC.read_text())["questions"]}
FULL = sum(POINTS.values())
# the points of the partly_wrong sample (see rootlocus_grader.author.samples): the first question's
# last answer of two and the second and fourth questions are spoilt
PARTLY_WRONG = POINTS["q1"] / 2 + POINTS["q3"]   # q4 spoilt: neither on nor covering the locus


def in_ci() -> bool:
    """True on CI, where a missing feature must fail a test rather than skip it."""
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


def seed(root: Path, sandbox: str = "bwrap") -> tuple[dict[str, nbformat.NotebookNode], Path]:
    """Release the lesson (computing its references into ``root/seed``) and build its samples.

    Returns
    -------
    (samples, seed_dir)
        Sample name -> notebook, and the directory whose private cache holds the references.
    """
    lesson = load_lesson(LESSON)
    seed_dir = root / "seed"
    options = GradeOptions(sandbox=sandbox, limits=ResourceLimits(cell_timeout=10))
    released_path = release_lesson(lesson, root / "release", options, cache_dir=seed_dir)
    released = nbformat.read(str(released_path), as_version=4)
    samples = build_samples(lesson.notebook, released, lesson.answers, lesson_path=lesson.path,
                            spec_path=lesson.spec_path)
    return samples, seed_dir


def copy_references(seed_dir: Path, out: Path) -> None:
    """Put the seed's reference cache into the output directory ``out``."""
    (out / CACHE_DIR).mkdir(parents=True, exist_ok=True)
    for cache in (seed_dir / CACHE_DIR).glob("references-*.json"):
        shutil.copy2(cache, out / CACHE_DIR / cache.name)


def write_submissions(directory: Path, notebooks: dict[str, nbformat.NotebookNode]) -> list[Path]:
    """Write ``name.ipynb`` for each notebook; return the paths in name order."""
    directory.mkdir(parents=True, exist_ok=True)
    for name, notebook in notebooks.items():
        nbformat.write(notebook, str(directory / f"{name}.ipynb"))
    return sorted(directory / f"{name}.ipynb" for name in notebooks)


def entries_of(paths: list[Path], roster: Roster | None = None) -> tuple[Entry, ...]:
    """The manifest entries of submission files or directories, as ``grade`` makes them."""
    return assign(collect(paths), roster, LESSON.name)
