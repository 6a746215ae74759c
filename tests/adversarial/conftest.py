"""The hostile tests' lesson, released once per session and its references computed once.

Every module here grades hostile submissions of lesson 1 (:data:`hostile.LESSON`): each gets
the student notebook that ``rootlocus-grader release`` wrote, and, where the grader runs as
the test's own user, the reference answers the solution notebook gave, put into the private
cache of its grading output directory (the grader reads them there instead of running the
solution again).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

import nbformat
import pytest

import hostile as h
from rootlocus_grader.cli import main
from rootlocus_grader.run.pipeline import CACHE_DIR, GradeOptions, load_lesson, reference_answers


@dataclass(frozen=True)
class ReleasedLesson:
    """Lesson 1 as released, and a grading output directory holding its references.

    Attributes
    ----------
    release_dir
        Where ``rootlocus-grader release`` wrote the student notebook.
    cache_dir
        A grading output directory whose private cache holds the references.
    """

    release_dir: Path
    cache_dir: Path

    def honest(self) -> h.Honest:
        """The lesson and its release, from which the hostile submissions are made."""
        return h.Honest(lesson=nbformat.read(str(h.LESSON), as_version=4),
                        released=nbformat.read(str(self.release_dir / h.LESSON.name),
                                               as_version=4))

    def seed(self, out: Path) -> Path:
        """Put the references into the private cache of the grading output directory
        ``out`` (made if missing); return the cache file's path there."""
        (cache,) = (self.cache_dir / CACHE_DIR).glob("references-*.json")
        private = out / CACHE_DIR
        private.mkdir(parents=True, exist_ok=True)
        private.chmod(0o700)
        return Path(shutil.copy2(cache, private / cache.name))


@pytest.fixture(scope="session")
def lesson_one(tmp_path_factory: pytest.TempPathFactory) -> ReleasedLesson:
    """Lesson 1 released by the command line and its solution run once for its references."""
    h.require(shutil.which("bwrap") is not None, "bubblewrap (bwrap) is not installed")
    root = tmp_path_factory.mktemp("lesson-one")
    assert main(["release", str(h.LESSON), "--out", str(root / "release")]) == 0
    reference_answers(load_lesson(h.LESSON), GradeOptions(), root / "grading")
    return ReleasedLesson(release_dir=root / "release", cache_dir=root / "grading")
