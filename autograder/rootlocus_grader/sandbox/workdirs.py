"""The grader's temporary work directories: named after the grader's process, swept when it is gone.

Every kernel run gets a work directory of its own in the system's temporary directory (its
scratch copy of the submission, its runtime directory with the connection file and sockets,
the mount point of a forked sandbox's root), and the fork server's zygote gets one for its
log. The grader removes each when it is done with it; a grader killed with SIGKILL cannot, and
would leave students' notebooks behind. So each directory's name carries the grader's process
id, ``rlg-<pid>-...``, and every batch starts by removing those whose grader is gone
(:func:`sweep_stale_work_directories`), as it does with their cgroups.

Examples
--------
>>> import os, shutil
>>> mine = new_work_directory()
>>> mine.name.startswith(f"rlg-{os.getpid()}-"), owner(mine.name) == os.getpid()
(True, True)
>>> shutil.rmtree(mine)
>>> owner("rlg-zygote-x1") is None
True
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path

PREFIX = "rlg-"
"""Name prefix of the grader's work directories (followed by the grader's pid and ``-``)."""

_OWNED = re.compile(rf"^{re.escape(PREFIX)}(\d+)-")


def new_work_directory(label: str = "") -> Path:
    """A new private directory of this grader process in the temporary directory.

    Parameters
    ----------
    label
        A word naming what it is for (``"zygote"``), or nothing.
    """
    middle = f"{label}-" if label else ""
    return Path(tempfile.mkdtemp(prefix=f"{PREFIX}{os.getpid()}-{middle}"))


def owner(name: str) -> int | None:
    """The process id of the grader a work directory called ``name`` belongs to (None when the
    name is not one of :func:`new_work_directory`'s).

    Examples
    --------
    >>> owner("rlg-4242-zygote-abc"), owner("rlg-abc"), owner("other-4242-x")
    (4242, None, None)
    """
    match = _OWNED.match(name)
    return int(match.group(1)) if match else None


def sweep_stale_work_directories(temporary: Path | None = None) -> int:
    """Remove the work directories in ``temporary`` (the system's temporary directory by
    default) whose grader process is gone; returns how many were removed.

    A directory whose owner's pid is alive (the grader still runs, or its pid was reused) is
    left alone, as is every name :func:`owner` does not recognise.

    Examples
    --------
    >>> import subprocess, sys
    >>> gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
    ...                       capture_output=True, text=True).stdout.strip()
    >>> top = Path(tempfile.mkdtemp())
    >>> for name in (f"rlg-{gone}-a", f"rlg-{os.getpid()}-b", "rlg-c"):
    ...     (top / name / "scratch").mkdir(parents=True)
    >>> sweep_stale_work_directories(top)
    1
    >>> sorted(p.name for p in top.iterdir()) == sorted(["rlg-c", f"rlg-{os.getpid()}-b"])
    True
    >>> shutil.rmtree(top)
    """
    top = Path(temporary) if temporary is not None else Path(tempfile.gettempdir())
    removed = 0
    try:
        entries = list(top.iterdir())
    except OSError:
        return 0
    for entry in entries:
        pid = owner(entry.name)
        if pid is None or Path(f"/proc/{pid}").exists() or not entry.is_dir() \
                or entry.is_symlink():
            continue
        shutil.rmtree(entry, ignore_errors=True)
        removed += not entry.exists()
    return removed


__all__ = ["PREFIX", "new_work_directory", "owner", "sweep_stale_work_directories"]
