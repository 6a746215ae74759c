"""Per-submission cgroups (rootlocus_grader.sandbox.limits) on their own, with plain processes.

They run on whatever hierarchy the host has (v2 where its controllers are there, else v1):
``tests/hosts/cgroup2_vm.sh`` runs them on a cgroup v2 VM as root. How a v2 grader empties a
cgroup delegated to it is tested on any real cgroup2 mount, with or without controllers (a
hybrid host's ``/sys/fs/cgroup/unified`` too), as root: in a scratch cgroup, a wrapper shell
that stays behind and a grader process below it."""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import pytest

import hostile as h
from rootlocus_grader.errors import CgroupUnavailableError
from rootlocus_grader.sandbox.limits import (
    OTHERS_LEAF,
    V2_REQUIRED,
    CgroupLimits,
    cgroup2_mounts,
    cgroup_support,
    grader_leaf_name,
    submission_cgroup,
)
from test_unprivileged import _ordinary_user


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


GRADER_IN_CGROUP = """
import json, os, sys
from pathlib import Path
from rootlocus_grader.sandbox.limits import enter_grader_leaf, own_cgroup, takeover
cgroup = Path(sys.argv[1])
others = takeover(cgroup, os.getpid())
if others is not None:
    enter_grader_leaf(cgroup)
where = lambda pid: own_cgroup("", Path(f"/proc/{pid}/cgroup").read_text())
print(json.dumps({"others": others, "wrapper": os.getppid(), "in_wrapper": where(os.getppid()),
                  "me": os.getpid(), "in_me": where(os.getpid()),
                  "left": (cgroup / "cgroup.procs").read_text().split()}))
"""
"""A grader's first step in its own v2 cgroup (argv[1]): take it over if it may."""

BEHIND_A_WRAPPER = 'echo $$ > "$0/cgroup.procs" && exec "$@"'
"""Join the cgroup $0, then exec the rest (as root, before dropping to a user)."""

WRAPPER = '"$@"; echo "wrapper: done"'
"""A shell that waits for its command and stays in its cgroup meanwhile."""


@pytest.fixture
def scratch_v2() -> Path:
    """A fresh cgroup in the host's cgroup2 mount (made by root), removed afterwards."""
    h.require(os.getuid() == 0, "making a scratch cgroup needs root")
    mounts = cgroup2_mounts(Path("/proc/self/mountinfo").read_text())
    h.require(bool(mounts), "no cgroup2 hierarchy is mounted")
    directory = mounts[0] / f"rlg-test-{os.getpid()}-{secrets.token_hex(4)}"
    directory.mkdir()
    try:
        yield directory
    finally:
        leaves = [path for path in directory.iterdir() if path.is_dir()]
        for cgroup in (*leaves, directory):
            for pid in (cgroup / "cgroup.procs").read_text().split():
                with contextlib.suppress(ProcessLookupError):
                    os.kill(int(pid), 9)
        for cgroup in (*leaves, directory):
            _rmdir(cgroup)


def _rmdir(directory: Path) -> None:
    for _attempt in range(200):
        try:
            directory.rmdir()
            return
        except OSError:
            time.sleep(0.01)
    directory.rmdir()


def _grade_behind_a_wrapper(cgroup: Path, drop: list[str] = ()) -> dict:
    """Start, as root, a wrapper shell in ``cgroup`` (optionally dropped to a user) that runs
    :data:`GRADER_IN_CGROUP`; what it printed."""
    command = ["sh", "-c", BEHIND_A_WRAPPER, str(cgroup), *drop, "sh", "-c", WRAPPER, "wrapper",
               sys.executable, "-c", GRADER_IN_CGROUP, str(cgroup)]
    with tempfile.TemporaryDirectory(prefix="rlg-hold-") as hold:
        if drop:
            command = h.python_reachable(command, Path(hold))
        done = subprocess.run(command, capture_output=True, text=True, timeout=120, cwd="/")
    assert done.returncode == 0 and done.stdout.endswith("wrapper: done\n"), done.stderr
    return json.loads(done.stdout.splitlines()[0])


def test_a_grader_behind_a_wrapper_takes_over_its_cgroup_only_when_delegated(scratch_v2):
    """Root in a cgroup systemd did not delegate leaves it (and its wrapper) alone; marked
    delegated (``trusted.delegate``, as systemd's Delegate=yes does), the grader moves the
    wrapper into the others' leaf and itself into its own, and the cgroup is empty."""
    alone = _grade_behind_a_wrapper(scratch_v2)
    assert alone["others"] is None
    assert alone["in_me"] == alone["in_wrapper"] == f"/{scratch_v2.name}"
    os.setxattr(scratch_v2, "trusted.delegate", b"1")
    moved = _grade_behind_a_wrapper(scratch_v2)
    assert moved["others"] == [moved["wrapper"]]
    assert moved["in_wrapper"] == f"/{scratch_v2.name}/{OTHERS_LEAF}"
    assert moved["in_me"] == f"/{scratch_v2.name}/{grader_leaf_name(moved['me'])}"
    assert moved["left"] == []
    offered = (scratch_v2 / "cgroup.controllers").read_text().split()
    for controller in offered:          # v2 hands controllers down from an empty cgroup only
        (scratch_v2 / "cgroup.subtree_control").write_text(f"+{controller}\n")
    assert (scratch_v2 / "cgroup.subtree_control").read_text().split() == offered


def test_an_ordinary_user_empties_a_cgroup_delegated_to_it_by_hand(scratch_v2):
    """A cgroup whose procs, threads and subtree_control files root gave to a user (what
    Delegate=yes does, without systemd): that user's grader moves its wrapper shell out, with
    the kernel's own permission checks."""
    h.require(shutil.which("setpriv") is not None, "setpriv (util-linux) is needed")
    h.require_checkout_readable_by_others()
    uid, gid, _name = _ordinary_user()
    for path in (scratch_v2, *(scratch_v2 / name for name in
                               ("cgroup.procs", "cgroup.threads", "cgroup.subtree_control"))):
        os.chown(path, uid, gid)
    drop = ["setpriv", f"--reuid={uid}", f"--regid={gid}", "--clear-groups", "--"]
    moved = _grade_behind_a_wrapper(scratch_v2, drop)
    assert moved["others"] == [moved["wrapper"]]
    assert moved["in_wrapper"] == f"/{scratch_v2.name}/{OTHERS_LEAF}"
    assert moved["in_me"] == f"/{scratch_v2.name}/{grader_leaf_name(moved['me'])}"
    assert moved["left"] == []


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
