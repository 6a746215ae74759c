"""rootlocus_grader: release, execute and grade the rootlocus-kit lesson notebooks.

Inside a student's notebook only the self-check is meant to be used::

    from rootlocus_grader import check
    check("q3", my_answer)      # feedback on form only: type, shape, count

Everything else (release, grade, report) runs on the instructor's side, outside the
student's kernel; see ``rootlocus-grader --help``.
"""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    if name == "check":
        from rootlocus_grader.kernel import check

        return check
    raise AttributeError(f"module 'rootlocus_grader' has no attribute {name!r}")


__all__ = ["check"]
