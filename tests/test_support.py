"""The suite's rule for tests that need something of the machine: skip here, fail in CI."""

from __future__ import annotations

import pytest

from tests import support


def test_a_missing_need_skips_outside_ci_and_fails_in_ci(monkeypatch):
    monkeypatch.setattr(support, "IN_CI", False)
    with pytest.raises(pytest.skip.Exception, match="no bwrap here"):
        support.require(False, "no bwrap here")
    monkeypatch.setattr(support, "IN_CI", True)
    with pytest.raises(pytest.fail.Exception, match="CI needs this: no bwrap here"):
        support.require(False, "no bwrap here")
    support.require(True, "never raised")


def test_marked_tests_are_checked_for_what_their_marker_needs(monkeypatch):
    monkeypatch.setattr(support, "IN_CI", False)
    monkeypatch.setattr(support.shutil, "which", lambda name: None)
    with pytest.raises(pytest.skip.Exception, match="apt-get install bubblewrap"):
        support.require_marked({"kernel", "sandbox"})
    monkeypatch.setattr(support, "CHROMIUM", "/nonexistent/chromium")
    with pytest.raises(pytest.skip.Exception, match="apt-get install chromium"):
        support.require_marked({"browser"})
    support.require_marked({"kernel"})                  # needs nothing of the machine
