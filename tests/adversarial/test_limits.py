"""Per-submission cgroups (rootlocus_grader.sandbox.limits) on their own, with plain processes.

They run on whatever hierarchy the host has (v2 where its controllers are there, else v1):
``tests/hosts/cgroup2_vm.sh`` runs them on a cgroup v2 VM as root and as a delegated user."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import hostile as h
from rootlocus_grader.errors import CgroupUnavailableError
from rootlocus_grader.sandbox.limits import (
    V2_REQUIRED,
    CgroupLimits,
    cgroup_support,
    submission_cgroup,
)


FORK_UNTIL_REFUSED = """
import os, time
children = 0
while True:
    try:
        pid = os.fork()
    except OSError:
        break
    if pid == 0:
        os.closerange(0, 3)        # let the parent's pipes reach end-of-file
        time.sleep(1000)
        os._exit(0)
    children += 1
print(children, flush=True)
"""


@pytest.fixture
def usable() -> None:
    why = cgroup_support()
    h.require(not why, f"per-submission cgroups: {why}")


def test_a_fork_bomb_stops_at_the_cap_and_nothing_survives_the_cgroup(usable):
    with submission_cgroup(CgroupLimits(max_processes=12, memory_bytes=256 * 2**20)) as cgroup:
        assert cgroup is not None
        done = subprocess.run(cgroup.wrap([sys.executable, "-c", FORK_UNTIL_REFUSED]),
                              capture_output=True, text=True, timeout=60)
        assert int(done.stdout) == 11                 # 12 tasks: the parent and 11 children
        assert len(cgroup.processes()) == 11          # the children are still there, asleep
        assert "more processes than allowed" in cgroup.pressure()
    assert cgroup.processes() == ()
    assert not any(directory.exists() for directory in cgroup.directories)


def test_memory_over_the_cap_is_ended_by_the_oom_killer(usable):
    hog = "data = b'x' * (300 * 2**20)\nprint('survived')"
    with submission_cgroup(CgroupLimits(max_processes=8, memory_bytes=128 * 2**20)) as cgroup:
        assert cgroup is not None
        done = subprocess.run(cgroup.wrap([sys.executable, "-c", hog]), capture_output=True,
                              text=True, timeout=60)
        assert done.returncode == -9 and "survived" not in done.stdout
        assert "more memory than allowed" in cgroup.pressure()


def test_the_wrapper_joins_before_running_the_command(usable):
    with submission_cgroup(CgroupLimits(max_processes=8, memory_bytes=2**28)) as cgroup:
        assert cgroup is not None
        shown = subprocess.run(cgroup.wrap(["cat", "/proc/self/cgroup"]), capture_output=True,
                               text=True, timeout=30).stdout
    assert shown.count(cgroup.name) == len(cgroup.directories)   # v1: pids and memory; v2: one


def test_without_cgroups_a_warning_outside_ci_and_an_error_in_ci(monkeypatch, tmp_path):
    missing = tmp_path / "no-cgroups"
    monkeypatch.setenv("CI", "true")
    with pytest.raises(CgroupUnavailableError, match="no cgroup v2 hierarchy"):
        with submission_cgroup(CgroupLimits(8, 2**26), root=missing):
            pass
    monkeypatch.delenv("CI")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with submission_cgroup(CgroupLimits(8, 2**26), root=missing) as cgroup:
            assert cgroup is None
    assert any("rlimits only" in str(w.message) for w in caught)   # the reason names tmp_path


def test_limits_must_be_positive():
    with pytest.raises(ValueError, match="positive"):
        CgroupLimits(max_processes=0, memory_bytes=1)
    with pytest.raises(ValueError, match="positive"):
        CgroupLimits(max_processes=1, memory_bytes=1, cpu_cores=0.0)


def test_cgroups_of_a_grader_that_is_gone_are_found_and_removed(usable):
    from rootlocus_grader.sandbox.limits import PREFIX, find_parent, stale_cgroups

    parents = find_parent().directories
    name = f"{PREFIX}-999999999-{os.getpid()}"          # no process can have that pid
    for parent in parents:
        (parent / name).mkdir()
    try:
        found = [cgroup for cgroup in stale_cgroups() if cgroup.name == name]
        assert len(found) == 1 and found[0].processes() == ()
        found[0].remove()
        assert not any((parent / name).exists() for parent in parents)
    finally:
        for parent in parents:
            if (parent / name).exists():
                (parent / name).rmdir()
    with submission_cgroup(CgroupLimits(8, 2**26)) as mine:   # a live grader's: not stale
        assert mine is not None and mine.name not in [c.name for c in stale_cgroups()]


def test_sandboxes_left_by_a_dead_grader_are_killed_by_the_next_sweep(usable):
    """A process in the cgroup of a grader that is gone is ended, and the cgroup removed."""
    from rootlocus_grader.sandbox.limits import PREFIX, Cgroup, find_parent, sweep_stale_cgroups

    parent = find_parent()
    name = f"{PREFIX}-999999998-{os.getpid()}"
    directories = tuple(above / name for above in parent.directories)
    for directory in directories:
        directory.mkdir()
    leftover = subprocess.Popen(["sleep", "600"])
    try:
        Cgroup(name=name, version=parent.version, controllers=parent.controllers,
               directories=directories).add(leftover.pid)
        assert sweep_stale_cgroups() >= 1
        assert leftover.wait(timeout=5) == -9
        assert not any(directory.exists() for directory in directories)
    finally:
        leftover.kill()
        leftover.wait()
        for directory in directories:
            if directory.exists():
                directory.rmdir()


def test_the_cgroup_in_use_is_the_one_the_host_offers(usable):
    """v2 where the unified hierarchy has the controllers, else v1; v2 caps CPU too."""
    from rootlocus_grader.sandbox.limits import cgroup2_mounts, find_parent

    parent = find_parent()
    mountinfo = Path("/proc/self/mountinfo").read_text()
    unified = [m for m in cgroup2_mounts(mountinfo)
               if set(V2_REQUIRED) <= set((m / "cgroup.controllers").read_text().split())]
    assert parent.version == (2 if unified else 1)
    caps = CgroupLimits(max_processes=9, memory_bytes=96 * 2**20, cpu_cores=0.5)
    with submission_cgroup(caps) as cgroup:
        assert cgroup is not None and cgroup.version == parent.version
        if cgroup.version == 2:
            directory = cgroup.directories[0]
            assert (directory / "memory.max").read_text().split() == [str(96 * 2**20)]
            assert (directory / "pids.max").read_text().split() == ["9"]
            if "cpu" in cgroup.controllers:
                assert (directory / "cpu.max").read_text().split() == ["50000", "100000"]
            swap = directory / "memory.swap.max"
            assert not swap.exists() or swap.read_text().split() == ["0"]


def test_doctor_says_what_this_host_offers_and_what_grading_here_gets():
    import io

    from rootlocus_grader.cli import main

    out = io.StringIO()
    assert main(["doctor"], stdout=out) == 0
    lines = out.getvalue().splitlines()
    topics = [line.split(":")[0] for line in lines if line[:4] in ("ok  ", "no  ")]
    assert [t[4:] for t in topics][:3] == ["user namespaces", "bubblewrap", "cgroup v2"]
    cgroups = next(line for line in lines if line[4:].startswith("per-submission cgroups"))
    why = cgroup_support()
    assert cgroups.startswith("ok  " if not why else "no  ")
    assert (why in cgroups) if why else ("cgroup v" in cgroups)
    verdict = lines[-1]
    assert verdict.startswith("grading here: ")
    assert ("by a cgroup" in verdict) == (not why)
