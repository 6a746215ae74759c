"""Test-suite wide settings: a headless matplotlib backend, and tests that need bubblewrap or
Chromium skipped with the reason on machines without them (failed in CI, see tests/support.py)."""

import os

import pytest

from tests.support import require_marked

os.environ.setdefault("MPLBACKEND", "Agg")


def pytest_runtest_setup(item: pytest.Item) -> None:
    require_marked({marker.name for marker in item.iter_markers()})
