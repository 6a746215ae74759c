"""Time every lesson notebook executed headless with nbclient, as a student's kernel would run it.

Run with ``python3 kit.py bench bench/lessons.py`` (or ``.venv/bin/python bench/lessons.py``). Prints
the seconds per lesson and the total against the course's targets (under 60 s each, under 180 s for
all five on a 2-core machine); it measures, it asserts nothing.
"""

from __future__ import annotations

import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

LESSONS = Path(__file__).resolve().parents[1] / "lessons"
TARGET_EACH_S = 60.0
TARGET_ALL_S = 180.0


def main() -> None:
    total = 0.0
    print(f"{'lesson':<40} {'seconds':>8}")
    for notebook in sorted(LESSONS.glob("[0-9][0-9]_*.ipynb")):
        nb = nbformat.read(notebook, as_version=4)
        started = time.perf_counter()
        NotebookClient(nb, timeout=300, kernel_name="python3",
                       resources={"metadata": {"path": str(LESSONS)}}).execute()
        seconds = time.perf_counter() - started
        total += seconds
        print(f"{notebook.stem:<40} {seconds:8.1f}   ({seconds / TARGET_EACH_S:.2f} of the {TARGET_EACH_S:.0f} s target)")
    print(f"{'all lessons':<40} {total:8.1f}   ({total / TARGET_ALL_S:.2f} of the {TARGET_ALL_S:.0f} s target)")


if __name__ == "__main__":
    main()
