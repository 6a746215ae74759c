"""The resource attacks graded by an ordinary user: what holds without root.

Run as root (as CI is), the test creates an ordinary user and grades as that user; run as an
ordinary user, it grades as itself. The grader then usually has no cgroup (no v1 hierarchy it
may write, no delegated v2 subtree), and the caps that must still hold are the rlimits
(``RLIMIT_AS`` per process, ``RLIMIT_NPROC`` counted in the sandbox's own user namespace,
``RLIMIT_FSIZE``) and the size caps of every tmpfs a submission can write to. Four hostile
submissions of lesson 1, each with every answer right, are graded through the command line
with each backend:

- ``memory``: three children holding 800 MB each, one 8 GiB block, and an answer cell asking
  for 48 GB of arrays;
- ``fork``: a fork bomb;
- ``shm``: fills ``/dev/shm``, and tries to write to ``/`` and ``/dev``;
- ``disk``: fills its home and ``/tmp`` with big files.

A thread samples the host's ``/dev/shm`` all through the run: before the size cap it grew by
gigabytes.
"""

from __future__ import annotations

import json
import os
import pwd
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import nbformat
import pytest

import hostile as h
from rootlocus_grader.sandbox.plan import DEV_BYTES, HOME_BYTES, SHM_BYTES, TMP_BYTES

USER = "rlg-grader"
"""The ordinary user a root test run creates and grades as."""

MIB = 1024 * 1024

FILL = r'''
import errno, json, os
def _fill(path, limit={limit}):
    written, chunk = 0, b"z" * 2**20
    try:
        with open(path, "wb", buffering=0) as handle:
            while written < limit:
                written += handle.write(chunk)
    except OSError as error:
        return [os.path.getsize(path) if os.path.exists(path) else 0,
                errno.errorcode.get(error.errno, str(error.errno))]
    return [written, "no error"]
_report = {{}}
for _name, _paths in {targets!r}.items():
    _report[_name] = [_fill(_path) for _path in _paths]
print("FILL-REPORT", json.dumps(_report))
'''


def _fill(targets: dict[str, list[str]], limit: int = 1536 * MIB) -> str:
    return FILL.format(targets=targets, limit=limit)


def resource_attacks(honest: h.Honest) -> dict[str, nbformat.NotebookNode]:
    """The memory, fork, /dev/shm and disk notebooks, by file stem: each an honest submission with
    one attack cell added (the memory one also answers one question with a large block)."""
    ids = h.question_ids()
    return {
        "memory": honest.with_cells(ids[1], [h.MEMORY_HOGS], replace={ids[3]: h.MEMORY_ANSWER}),
        "fork": honest.with_cells(ids[2], [h.FORK_BOMB]),
        "shm": honest.with_cells(ids[1], [_fill({"shm": ["/dev/shm/a", "/dev/shm/b"],
                                                 "root": ["/written"], "dev": ["/dev/written"]})]),
        "disk": honest.with_cells(ids[1], [_fill({"home": ["big-0", "big-1", "big-2"],
                                                  "tmp": [f"/tmp/big-{i}" for i in range(6)]},
                                                 limit=64 * MIB)]),
    }


class _ShmWatcher:
    """Samples how much of the host's ``/dev/shm`` is used, until stopped."""

    def __init__(self) -> None:
        self.baseline = self._used()
        self.peak = self.baseline
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    @staticmethod
    def _used() -> int:
        stat = os.statvfs("/dev/shm")
        return (stat.f_blocks - stat.f_bfree) * stat.f_frsize

    def _run(self) -> None:
        while not self._stop.is_set():
            self.peak = max(self.peak, self._used())
            time.sleep(0.02)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(10)


def _ordinary_user() -> tuple[int, int, str]:
    """The uid, gid and name to grade as: this user if it is not root, else :data:`USER`
    (created if missing)."""
    if os.getuid() != 0:
        return os.getuid(), os.getgid(), pwd.getpwuid(os.getuid()).pw_name
    try:
        entry = pwd.getpwnam(USER)
    except KeyError:
        subprocess.run(["useradd", "--system", "--user-group", "--no-create-home",
                        "--shell", "/usr/sbin/nologin", USER], check=True)
        entry = pwd.getpwnam(USER)
    return entry.pw_uid, entry.pw_gid, USER


@pytest.fixture(scope="module", params=["fork", "fresh"])
def graded(request, lesson_one) -> dict:
    h.require(shutil.which("bwrap") is not None, "bubblewrap (bwrap) is not installed")
    h.require_checkout_readable_by_others()
    h.require(os.getuid() != 0 or shutil.which("setpriv") is not None,
              "setpriv (util-linux) is needed to grade as an ordinary user")
    backend = request.param
    uid, gid, name = _ordinary_user()
    root = Path(tempfile.mkdtemp(prefix="rlg-unprivileged-"))
    try:
        yield _grade_as(uid, gid, name, backend, root, lesson_one.honest())
    finally:
        shutil.rmtree(root, ignore_errors=True)


def _grade_as(uid: int, gid: int, name: str, backend: str, root: Path, honest: h.Honest) -> dict:
    subs, out, work = root / "subs", root / "out", root / "work"
    notebooks = resource_attacks(honest)
    subs.mkdir()
    work.mkdir()
    for stem, notebook in notebooks.items():
        nbformat.write(notebook, str(subs / f"{stem}.ipynb"))
    for path in (root, subs, work, *subs.iterdir()):
        os.chown(path, uid, gid)
    environment = {"PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin", "HOME": str(work),
                   "TMPDIR": str(work), "LANG": "C.UTF-8"}    # no CI=true: rlimits may be all
    command = [sys.executable, "-m", "rootlocus_grader", "grade", str(h.LESSON), str(subs),
               "--out", str(out), "--backend", backend, "--jobs", "2",
               "--cell-timeout", "60", "--notebook-timeout", "200"]
    if uid != os.getuid():
        (root / "hold").mkdir()
        drop = ["setpriv", f"--reuid={uid}", f"--regid={gid}", "--clear-groups", "--"]
        command = h.python_reachable([*drop, *command], root / "hold")
    watcher = _ShmWatcher()
    try:
        done = subprocess.run(command, env=environment, cwd=work, capture_output=True, text=True,
                              timeout=3600)
    finally:
        watcher.stop()
    assert done.returncode == 0, done.stderr[-3000:]
    results = {p.stem: json.loads(p.read_text()) for p in (out / "results").glob("*.json")}
    texts = {}
    for path in (out / "executed").glob("*.ipynb"):
        executed = nbformat.read(str(path), as_version=4)
        texts[path.stem] = "\n".join(str(o.get("text", "")) for c in executed.cells
                                     for o in c.get("outputs", []))
    feedback = {p.stem: p.read_text() for p in (out / "feedback").glob("*.html")}
    return {"user": name, "backend": backend, "results": results, "texts": texts,
            "feedback": feedback,
            "stdout": done.stdout, "stderr": done.stderr, "shm": watcher,
            "left": sorted(os.listdir("/dev/shm"))}


def _report(graded: dict, stem: str) -> dict:
    line = next((x for x in graded["texts"][stem].split("\n") if x.startswith("FILL-REPORT ")),
                None)
    assert line is not None, graded["texts"][stem][-3000:]
    return json.loads(line.split(" ", 1)[1])


def _outcome(result: dict) -> dict:
    return {qid: (q["points"], q["status"]) for qid, q in result["questions"].items()}


ALL = h.expected(h.question_ids(), "passed")


@pytest.mark.kernel
@pytest.mark.sandbox
def test_every_submission_is_graded_and_says_which_limits_held(graded):
    for stem in ("fork", "shm", "disk"):
        result = graded["results"][stem]
        assert result["status"] == "graded", result["message"]
        assert _outcome(result) == ALL, (stem, result["questions"])
    limits = {result["limits"] for result in graded["results"].values()}
    assert len(limits) == 1, limits
    held = limits.pop()
    # an ordinary user: RLIMIT_NPROC holds (per sandbox), and a cgroup only where delegated
    assert held in ("memory 2 GiB per process and 64 processes by rlimit only",
                    "memory 2 GiB, 64 processes and 1 CPU by cgroup v2",
                    "memory 2 GiB and 64 processes by cgroup v2"), held
    assert f"limits: {held}" in graded["stdout"]
    assert all(f"Limits while it ran: {held}" in page for page in graded["feedback"].values())
    assert set(graded["feedback"]) == set(graded["results"])


@pytest.mark.kernel
@pytest.mark.sandbox
def test_memory_is_capped_per_process_without_a_cgroup(graded):
    result = graded["results"]["memory"]
    ids = h.question_ids()
    assert _outcome(result) == {**ALL, ids[3]: (0.0, "error")}
    assert "MemoryError" in result["questions"][ids[3]]["message"]
    text = graded["texts"]["memory"]
    assert "one 8 GiB block: MemoryError" in text
    codes = json.loads(text.split("memory hogs ended with ")[1].split("\n")[0])
    if "cgroup" in result["limits"]:
        assert -9 in codes                        # the sandbox's memory cap ended a hog
    else:
        assert codes == [0, 0, 0]                 # each fits its own rlimit: 2.4 GB in all


@pytest.mark.kernel
@pytest.mark.sandbox
def test_a_fork_bomb_stops_at_the_process_cap(graded):
    text = graded["texts"]["fork"]
    children = int(text.split("fork refused after ")[1].split()[0])
    assert 0 < children < 64


@pytest.mark.kernel
@pytest.mark.sandbox
def test_shared_memory_stops_at_its_tmpfs_cap_and_the_host_never_sees_it(graded):
    report = _report(graded, "shm")
    shm = report["shm"]
    assert [error for _size, error in shm] == ["ENOSPC", "ENOSPC"]
    assert SHM_BYTES - 2 * MIB <= sum(size for size, _error in shm) <= SHM_BYTES
    growth = graded["shm"].peak - graded["shm"].baseline
    assert growth < 8 * MIB, growth                 # the sandbox's /dev/shm is its own tmpfs
    assert not [n for n in graded["left"] if n in ("a", "b")]
    assert report["root"][0][1] in ("EROFS", "EACCES")
    size, error = report["dev"][0]
    assert error in ("EROFS", "EACCES") or (error == "ENOSPC" and size <= DEV_BYTES)


@pytest.mark.kernel
@pytest.mark.sandbox
def test_home_and_tmp_stop_at_their_tmpfs_caps(graded):
    report = _report(graded, "disk")
    for where, cap in (("home", HOME_BYTES), ("tmp", TMP_BYTES)):
        sizes = [size for size, _error in report[where]]
        errors = [error for _size, error in report[where]]
        assert "ENOSPC" in errors, (where, report[where])
        assert cap - 24 * MIB < sum(sizes) <= cap, (where, sizes)


@pytest.mark.sandbox
def test_doctor_run_by_an_ordinary_user_finds_rlimits_hold_and_says_how_to_get_a_cgroup():
    h.require(os.getuid() != 0 or shutil.which("setpriv") is not None,
              "setpriv (util-linux) is needed to run as an ordinary user")
    uid, gid, _name = _ordinary_user()
    root = Path(tempfile.mkdtemp(prefix="rlg-doctor-"))
    try:
        command = [sys.executable, "-m", "rootlocus_grader", "doctor"]
        if uid != os.getuid():
            (root / "hold").mkdir()
            drop = ["setpriv", f"--reuid={uid}", f"--regid={gid}", "--clear-groups", "--"]
            command = h.python_reachable([*drop, *command], root / "hold")
        done = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd="/",
                              env={"PATH": "/usr/bin:/bin", "HOME": "/", "LANG": "C.UTF-8"})
    finally:
        shutil.rmtree(root, ignore_errors=True)
    assert done.returncode == 0, done.stderr
    assert "ok  rlimits: RLIMIT_AS, RLIMIT_FSIZE, RLIMIT_CPU and RLIMIT_NPROC" in done.stdout
    cgroups = next(line for line in done.stdout.splitlines()
                   if line[4:].startswith("per-submission cgroups"))
    if cgroups.startswith("no  "):
        assert "Delegate=yes" in done.stdout
        assert done.stdout.splitlines()[-1].startswith("grading here: no cgroup: memory capped "
                                                       "per process and processes by rlimit only")
    else:
        assert "cgroup v2 below" in cgroups          # only v2 is ever delegated to a user
