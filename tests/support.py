"""What the test suite needs from the machine, and the one rule for when it is missing.

Outside CI a test that needs something this machine lacks (bubblewrap, Chromium, cgroups)
is skipped with the reason; in CI (``CI=true``), which installs all of it, the same test fails,
so that CI never passes by testing less. Tests marked ``sandbox`` or ``browser`` get the rule
from ``conftest.py``; a test that needs something else calls :func:`require` itself.

Run on two pytest-xdist workers (``kit.py test -n 2 --dist loadgroup``), the tests of
one file always run on one worker (its module fixtures are set up once), and the tests that
share the host's state with each other (created users, cgroups, ``/dev/shm``, the work
directories a grader sweeps) all run on one worker, one after another: :func:`parallel_group`.

Examples
--------
>>> require(True, "never shown")
>>> sorted(MARKER_NEEDS)
['browser', 'sandbox']
"""

from __future__ import annotations

import os
import shutil

import pytest

IN_CI = os.environ.get("CI", "").lower() == "true"
"""True in CI, where a missing machine feature fails a test instead of skipping it."""

CHROMIUM = "/usr/bin/chromium"
"""Debian's chromium, which the browser tests drive."""


def require(ok: bool, why: str) -> None:
    """Skip the calling test when ``ok`` is false (fail it in CI: CI must test everything)."""
    if ok:
        return
    if IN_CI:
        pytest.fail(f"CI needs this: {why}")
    pytest.skip(why)


def _bwrap() -> str | None:
    if shutil.which("bwrap") is None:
        return "bubblewrap (bwrap) is not installed; 'apt-get install bubblewrap' runs this test"
    return None


def _chromium() -> str | None:
    if not os.path.exists(CHROMIUM):
        return f"Debian's chromium ({CHROMIUM}) is not installed; 'apt-get install chromium' runs this test"
    return None


MARKER_NEEDS = {"sandbox": _bwrap, "browser": _chromium}
"""Test marker -> a function giving why this machine cannot run such a test, or None."""


def require_marked(markers: set[str]) -> None:
    """Apply :func:`require` for every marker of a test that needs something of the machine."""
    for marker in sorted(markers & MARKER_NEEDS.keys()):
        why = MARKER_NEEDS[marker]()
        require(why is None, why or "")


HOST_GROUP = "host"
"""The pytest-xdist group of the tests that share the host's state; one worker runs them."""

HOST_STATE = ("tests/adversarial/test_attacks.py", "tests/adversarial/test_container.py",
              "tests/adversarial/test_disk.py", "tests/adversarial/test_ipc.py",
              "tests/adversarial/test_limits.py", "tests/adversarial/test_unprivileged.py",
              "tests/autograder/test_faults.py",
              "tests/autograder/test_gradebook.py", "tests/autograder/test_identity.py",
              "tests/autograder/test_resume.py")
"""Where the tests are that create users, cgroups or stale work directories, grade batches
(which sweep stale cgroups and work directories) beside them, or watch the host's
``/dev/shm`` and temporary directories."""

SWEPT = ("tests/adversarial/test_limits.py", "tests/autograder/test_resume.py")
"""The tests that leave cgroups or work directories for a sweep to find: no grading batch
of the other worker may run (and sweep them first) while one of them runs."""


def parallel_group(path: str, markers: set[str]) -> str:
    """The pytest-xdist group of the tests in the file ``path`` (relative to the repository,
    with ``/``) whose tests carry ``markers`` between them.

    Examples
    --------
    >>> parallel_group("tests/adversarial/test_ipc.py", {"kernel", "sandbox"})
    'host'
    >>> parallel_group("tests/adversarial/test_hostile_judge.py", set())
    'tests/adversarial/test_hostile_judge.py'
    >>> parallel_group("tests/autograder/test_interactive_browser.py", {"browser", "kernel"})
    'host'
    >>> parallel_group("tests/lessons/test_lessons.py", {"kernel", "sandbox"})
    'tests/lessons/test_lessons.py'
    >>> parallel_group("lib/rootlocus/routh.py", set())
    'lib/rootlocus/routh.py'
    """
    if path in HOST_STATE or "browser" in markers:
        return HOST_GROUP
    return path


def lock_mode(path: str, markers: set[str]) -> str:
    """How a test holds the suite's host lock under pytest-xdist: ``"exclusive"`` for the
    tests of :data:`SWEPT`, ``"shared"`` for the other tests that start grading kernels away
    from the host group, ``""`` for the rest.

    Examples
    --------
    >>> lock_mode("tests/autograder/test_resume.py", {"kernel"})
    'exclusive'
    >>> lock_mode("tests/lessons/test_lessons.py", {"kernel", "sandbox"})
    'shared'
    >>> lock_mode("tests/adversarial/test_attacks.py", {"kernel", "sandbox"})
    ''
    >>> lock_mode("tests/lib/test_routh.py", set())
    ''
    """
    if path in SWEPT:
        return "exclusive"
    if parallel_group(path, markers) != HOST_GROUP and markers & {"kernel", "sandbox"}:
        return "shared"
    return ""
