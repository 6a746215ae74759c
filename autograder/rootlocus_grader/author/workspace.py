"""The student's workspace: the released version of every lesson, in a folder of its own.

``python3 kit.py lab`` opens this folder (``student/`` beside ``kit.py``), never the instructor
notebooks in ``lessons/``. :func:`build_workspace` releases each lesson into it on first use.
Releasing normally runs the solution notebook to prove it scores 100 %; here that proof is
cached by the lesson's fingerprint (a hash of the notebook, its check spec and the kit's
version) in a private directory outside the workspace, so later starts cost a fraction of a
second per lesson and a changed lesson is proved and released again.

A student notebook the student has worked in is never overwritten: when its lesson changes,
the build keeps the student's copy and says how to get the new version (rename the old one).
What was written for each lesson is recorded in :data:`STATE_FILE` inside the workspace.

Run it as ``python -m rootlocus_grader.author.workspace LESSONS OUT --cache DIR``.

Examples
--------
>>> decide(None, built=None, fingerprint="f1", current=None)
'built'
>>> decide({"fingerprint": "f1", "sha256": "h"}, built="h", fingerprint="f1", current="h")
'current'
>>> decide({"fingerprint": "f0", "sha256": "h"}, built="h", fingerprint="f1", current="h")
'rebuilt'
>>> decide({"fingerprint": "f0", "sha256": "h"}, built="h", fingerprint="f1", current="edited")
'kept'
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TextIO

STATE_FILE = ".rootlocus-workspace.json"
"""The workspace's record: lesson name -> the fingerprint it was released from and the hash
of the notebook written then."""

Action = Literal["built", "rebuilt", "current", "kept"]


@dataclass(frozen=True)
class WorkspaceEntry:
    """What the build did for one lesson.

    Attributes
    ----------
    lesson
        The lesson's name.
    path
        The student notebook in the workspace.
    action
        ``built`` (it was missing), ``rebuilt`` (the lesson changed and the student had not
        touched the old copy), ``current`` (nothing to do) or ``kept`` (the lesson changed but
        the student has worked in the old copy, which was left as it is).
    """

    lesson: str
    path: Path
    action: Action

    def sentence(self) -> str:
        """One line for the terminal, empty when nothing happened."""
        if self.action == "kept":
            return (f"{self.path.name}: the lesson changed since this copy was made, and you have "
                    "worked in it, so it was kept as it is; to get the new version, rename your "
                    f"copy (for example to {self.lesson}-mine.ipynb) and start the lab again")
        if self.action in ("built", "rebuilt"):
            return f"{self.path.name}: {self.action} from lessons/{self.lesson}.ipynb"
        return ""


def _sha256(path: Path) -> str | None:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except FileNotFoundError:
        return None


def decide(record: Mapping[str, Any] | None, *, built: str | None, fingerprint: str,
           current: str | None) -> Action:
    """What to do for one lesson (a pure function).

    Parameters
    ----------
    record
        The workspace's record of this lesson, or ``None``.
    built
        The hash of the notebook the record says was written (``record["sha256"]``).
    fingerprint
        The lesson's fingerprint now.
    current
        The hash of the student notebook on disk now, ``None`` when there is none.
    """
    if current is None:
        return "built"
    if record is not None and record.get("fingerprint") == fingerprint:
        return "current"
    if record is not None and built == current:
        return "rebuilt"
    return "kept"


def lesson_paths(lessons_dir: Path) -> list[Path]:
    """The lesson notebooks of a folder: every ``NAME.ipynb`` with a ``NAME.checks.toml``."""
    return sorted(path for path in lessons_dir.glob("*.ipynb")
                  if path.with_name(path.name.removesuffix(".ipynb") + ".checks.toml").is_file())


def build_workspace(lessons_dir: Path, out_dir: Path, *, cache_dir: Path,
                    progress: bool = True) -> list[WorkspaceEntry]:
    """Release every lesson of ``lessons_dir`` into ``out_dir`` unless already there.

    Parameters
    ----------
    lessons_dir
        The instructor notebooks (the kit's ``lessons/``).
    out_dir
        The workspace students open.
    cache_dir
        A private directory (not inside ``out_dir``) for the cached proof that each solution
        scores 100 % and the reference answers it gave.
    progress
        Show a progress bar on stderr (only when stderr is a terminal).

    Raises
    ------
    LessonError, SpecError, ReleaseError
        When a lesson is broken (validation problems, or a solution short of full marks).
    """
    import nbformat
    from tqdm import tqdm

    from rootlocus_grader.author.validate import require_valid
    from rootlocus_grader.report.files import write_atomic
    from rootlocus_grader.run.pipeline import (
        GradeOptions,
        load_lesson,
        reference_answers,
        released_notebook,
    )
    from rootlocus_grader.sandbox.plan import ResourceLimits

    if out_dir.resolve() in cache_dir.resolve().parents or out_dir.resolve() == cache_dir.resolve():
        raise ValueError(f"the cache {cache_dir} holds reference answers and must not be inside "
                         f"the student workspace {out_dir}")
    # The kit's own lessons are trusted: their solutions run without a sandbox, which a fresh
    # machine may not have.
    options = GradeOptions(sandbox="none", backend="fresh", limits=ResourceLimits())
    state_path = out_dir / STATE_FILE
    try:
        state: dict[str, Any] = json.loads(state_path.read_text())
    except (OSError, ValueError):
        state = {}
    entries: list[WorkspaceEntry] = []
    paths = lesson_paths(lessons_dir)
    bar = tqdm(paths, desc="student notebooks", unit="lesson", file=sys.stderr,
               disable=not progress or not sys.stderr.isatty())
    for path in bar:
        name = path.name.removesuffix(".ipynb")
        bar.set_postfix_str(name)
        target = out_dir / path.name
        record = state.get(name) if isinstance(state.get(name), dict) else None
        lesson = load_lesson(path)
        fingerprint = lesson.fingerprint()
        action = decide(record, built=(record or {}).get("sha256"), fingerprint=fingerprint,
                        current=_sha256(target))
        if action in ("built", "rebuilt"):
            require_valid(path)
            references = reference_answers(lesson, options, cache_dir)
            text = nbformat.writes(released_notebook(lesson, references))
            write_atomic(target, text)
            state[name] = {"fingerprint": fingerprint,
                           "sha256": hashlib.sha256(text.encode("utf-8")).hexdigest()}
            write_atomic(state_path, json.dumps(state, indent=2) + "\n")
        entries.append(WorkspaceEntry(lesson=name, path=target, action=action))
    bar.close()
    return entries


def main(argv: Sequence[str] | None = None, *, stdout: TextIO | None = None,
         stderr: TextIO | None = None) -> int:
    """Build the workspace from the command line; exit 1 (with the reason) for a broken lesson."""
    from rootlocus_grader.errors import KernelStartError

    stdout = stdout if stdout is not None else sys.stdout
    stderr = stderr if stderr is not None else sys.stderr
    parser = argparse.ArgumentParser(prog="python -m rootlocus_grader.author.workspace",
                                     description="Release every lesson into a student workspace.")
    parser.add_argument("lessons", type=Path, help="folder of instructor lesson notebooks")
    parser.add_argument("out", type=Path, help="the student workspace to fill")
    parser.add_argument("--cache", type=Path, required=True,
                        help="private folder for the cached proof of each solution (outside OUT)")
    args = parser.parse_args(argv)
    try:
        entries = build_workspace(args.lessons, args.out, cache_dir=args.cache)
    except (ValueError, KernelStartError) as error:  # GraderError is a ValueError
        print(f"student notebooks: error: {error}", file=stderr)
        return 1
    for entry in entries:
        if entry.sentence():
            print(entry.sentence(), file=stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
