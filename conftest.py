"""Test-suite wide settings: a headless matplotlib backend; tests that need bubblewrap or
Chromium skipped with the reason on machines without them (failed in CI, see tests/support.py);
and, on pytest-xdist workers, each test's group and its hold on the host lock."""

import fcntl
import os
import tempfile
from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.support import lock_mode, parallel_group, require_marked

os.environ.setdefault("MPLBACKEND", "Agg")


def pytest_runtest_setup(item: pytest.Item) -> None:
    require_marked({marker.name for marker in item.iter_markers()})


def _markers(item: pytest.Item) -> set[str]:
    return {marker.name for marker in item.iter_markers()}


def _path(item: pytest.Item, root: Path) -> str:
    return Path(item.path).resolve().relative_to(root).as_posix()


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """On the workers of ``--dist loadgroup``, put each test into the group of
    :func:`~tests.support.parallel_group`."""
    if not getattr(config.option, "loadgroup", False):   # xdist sets it on such workers
        return
    root = config.rootpath.resolve()
    by_file: dict[str, set[str]] = defaultdict(set)
    for item in items:
        by_file[_path(item, root)] |= _markers(item)
    for item in items:
        path = _path(item, root)
        item.add_marker(pytest.mark.xdist_group(parallel_group(path, by_file[path])))


def _host_lock() -> Path | None:
    """The lock file the xdist workers of this run share, or None outside xdist."""
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    return Path(tempfile.gettempdir()) / f"rootlocus-tests-{run}.lock" if run else None


@pytest.hookimpl(wrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: pytest.Item | None) -> Iterator[None]:
    """On an xdist worker, hold the run's host lock through the test's set-up, call and
    tear-down as :func:`~tests.support.lock_mode` says (elsewhere tests run one at a time)."""
    path = _host_lock()
    mode = lock_mode(_path(item, item.config.rootpath.resolve()), _markers(item)) if path else ""
    if path is None or not mode:
        return (yield)
    with path.open("a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX if mode == "exclusive" else fcntl.LOCK_SH)
        try:
            return (yield)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def pytest_unconfigure(config: pytest.Config) -> None:
    """A worker that is done removes the lock file (a worker still running makes its own)."""
    path = _host_lock()
    if path is not None:
        path.unlink(missing_ok=True)
