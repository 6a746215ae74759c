"""What the test suite needs from the machine, and the one rule for when it is missing.

Outside CI a test that needs something this machine lacks (bubblewrap, Chromium, cgroups)
is skipped with the reason; in CI (``CI=true``), which installs all of it, the same test fails,
so that CI never passes by testing less. Tests marked ``sandbox`` or ``browser`` get the rule
from ``conftest.py``; a test that needs something else calls :func:`require` itself.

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
