"""Build, on this host, the batch a slow test host (an emulated VM) only has to grade.

Releases lesson 1, writes an honest submission and the four hostile resource submissions of
``tests/adversarial/test_unprivileged.py`` (memory, fork, shm, disk) built from that release,
and grades the honest one here once so that the grader's private reference cache (the
solution's answers and its locked cells' time limits, from running the solution notebook) is
filled by this host; a grading run elsewhere given a copy of that cache in its ``--out``
directory then runs the submissions only.

    .venv/bin/python tests/hosts/hostile_batch.py DIR

writes ``DIR/release/``, ``DIR/subs/*.ipynb`` and ``DIR/seed/`` (whose ``.private/`` is the
cache); everything the grader prints goes to this script's stdout and stderr.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(REPO), str(REPO / "tests" / "adversarial")]

import nbformat  # noqa: E402

import hostile as h  # noqa: E402
from rootlocus_grader.cli import main  # noqa: E402
from test_unprivileged import resource_attacks  # noqa: E402


def submissions(honest: h.Honest) -> dict[str, nbformat.NotebookNode]:
    """The honest notebook and the four hostile ones, by file stem."""
    return {"honest": honest.answered(), **resource_attacks(honest)}


def build(root: Path) -> int:
    """Write the release, the submissions and the seeded cache under ``root``; 0 on success."""
    shutil.rmtree(root, ignore_errors=True)
    release, subs, seed = root / "release", root / "subs", root / "seed"
    if main(["release", str(h.LESSON), "--out", str(release)]) != 0:
        return 1
    honest = h.Honest(lesson=nbformat.read(str(h.LESSON), as_version=4),
                      released=nbformat.read(str(release / h.LESSON.name), as_version=4))
    subs.mkdir(parents=True)
    for stem, notebook in submissions(honest).items():
        nbformat.write(notebook, str(subs / f"{stem}.ipynb"))
    return main(["grade", str(h.LESSON), str(subs / "honest.ipynb"), "--out", str(seed)])


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: hostile_batch.py DIR")
    sys.exit(build(Path(sys.argv[1]).resolve()))
