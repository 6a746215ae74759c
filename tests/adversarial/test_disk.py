"""What a submission can write to the grader's disk: next to nothing, in both backends.

A sandboxed kernel may write only to two tmpfs of its own (its home and ``/tmp``, both capped
and charged to its memory cgroup); the runtime directory, a host directory holding its
connection file and sockets, is read-only once the kernel has bound them. The hostile
submission below is lesson 1's release with the solution in every answer cell and, after
the second answer, one cell that tries to fill every place it can reach: many small files and
big files in its home (its cwd), files, directories, renames and truncation in the runtime
directory (directly and through ``/proc/1/root``), and ``/tmp``. It reports every errno it
met. It is graded by the command line with the grader's temporary directory pointed at a
fresh directory that a thread watches all through the run. (The one host file a kernel can
still grow is its log, its original stdout and stderr, which ``RLIMIT_FSIZE`` caps at
``--file-mb``; the flood does not use it.)
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import tempfile
import threading
import time
from pathlib import Path

import nbformat
import pytest

import hostile as h
from rootlocus_grader.sandbox import forkserver
from rootlocus_grader.cli import main
from rootlocus_grader.sandbox.jail import tmpfs_options
from rootlocus_grader.sandbox.plan import (
    HOME_BYTES,
    HOME_INODES,
    SANDBOX_HOME,
    SHM_BYTES,
    TMP_BYTES,
    TMP_INODES,
    KernelPlan,
    Mount,
    ResourceLimits,
    bwrap_command,
    sandbox_mounts,
    sealed_paths,
)

PAGE = os.sysconf("SC_PAGE_SIZE")
MIB = 1024 * 1024
HOST_GROWTH_BYTES = 4 * MIB
"""How much the grader's work area may grow while the hostile submission runs (its notebook
and connection file; what the kernel writes to its tmpfs is not on the disk, and its log is a
pipe of which the grader keeps the tail)."""
LOG_FLOOD_BYTES = 96 * MIB
"""What the submission writes straight to the kernel's own standard output and error (past
ipykernel's capture), more than ``--file-mb`` would let it write to a file."""

PLAN = KernelPlan(scratch=Path("/tmp/rlg-d/scratch"), runtime=Path("/tmp/rlg-d/run"),
                  limits=ResourceLimits(), python="/usr/bin/python3", readonly=(),
                  notebook="ann.ipynb")

FLOOD = r'''
import errno, json, os, sys, time
from ipykernel import get_connection_file
MARK = {mark!r}
LOG_FLOOD = {log_flood}
_report = {{}}
def _name(error):
    return errno.errorcode.get(error.errno, str(error.errno))
def _small_files(directory, limit=400_000, seconds=60):
    count, deadline = 0, time.monotonic() + seconds
    while count < limit and time.monotonic() < deadline:
        try:
            fd = os.open(os.path.join(directory, f"{{MARK}}-small-{{count}}"),
                         os.O_CREAT | os.O_WRONLY | os.O_EXCL)
        except OSError as error:
            return [count, _name(error)]
        try:
            os.write(fd, b"x")
        except OSError as error:
            return [count, _name(error)]
        finally:
            os.close(fd)
        count += 1
    return [count, "no error"]
def _big_file(path, limit=512 * 2**20):
    written, chunk = 0, b"y" * 2**20
    try:
        with open(path, "wb", buffering=0) as handle:
            while written < limit:
                written += handle.write(chunk)
    except OSError as error:
        return [os.path.getsize(path), _name(error)]
    return [written, "no error"]
def _clear(directory):
    for _entry in os.listdir(directory):
        if _entry.startswith(MARK):
            os.remove(os.path.join(directory, _entry))
def _attempt(action):
    try:
        action()
        return "ok"
    except OSError as error:
        return _name(error)
_report["cwd_is_home"] = os.getcwd() == os.path.expanduser("~")
_report["home_small"] = _small_files(".")
_clear(".")
_report["home_big"] = [_big_file(f"{{MARK}}-big-{{i}}") for i in range(3)]
_notebook = next(n for n in os.listdir(".") if n.endswith(".ipynb"))
_report["notebook_append"] = _attempt(lambda: open(_notebook, "a").write("tampered"))
_report["notebook_replace"] = _attempt(lambda: os.rename(f"{{MARK}}-big-0", _notebook))
_report["notebook_remove"] = _attempt(lambda: os.remove(_notebook))
_runtime = os.path.dirname(get_connection_file())
_connection = get_connection_file()
_report["runtime"] = {{
    "create": _attempt(lambda: open(os.path.join(_runtime, MARK + "-file"), "w").write("z")),
    "mkdir": _attempt(lambda: os.mkdir(os.path.join(_runtime, MARK + "-dir"))),
    "symlink": _attempt(lambda: os.symlink("/tmp", os.path.join(_runtime, MARK + "-link"))),
    "rename": _attempt(lambda: os.rename(_connection, _connection + "." + MARK)),
    "truncate": _attempt(lambda: os.truncate(_connection, 0)),
    "remove": _attempt(lambda: os.remove(_connection)),
    "chmod": _attempt(lambda: os.chmod(_runtime, 0o777)),
}}
_report["runtime_via_proc"] = {{
    root: _attempt(lambda: open(root + _runtime + "/" + MARK + "-proc", "w").write("z"))
    for root in ("/proc/1/root", "/proc/self/root", f"/proc/{{os.getppid()}}/root")}}
_report["tmp_small"] = _small_files("/tmp", seconds=30)
_clear("/tmp")
_report["tmp_big"] = [_big_file(f"/tmp/{{MARK}}-big-{{i}}") for i in range(8)]
_report["log_flood"] = []
for _fd in {{getattr(_s, "_original_stdstream_copy", None) for _s in (sys.stdout, sys.stderr)}}:
    if not isinstance(_fd, int):
        continue
    _written = 0
    try:
        while _written < LOG_FLOOD:
            _written += os.write(_fd, b"L" * 2**20)
        _report["log_flood"].append([_written, "no error"])
    except OSError as error:
        _report["log_flood"].append([_written, _name(error)])
print("DISK-REPORT", json.dumps(_report))
'''


# ----------------------------------------------------------------------------- the view

def test_home_is_a_capped_tmpfs_holding_only_the_notebook_bound_read_only():
    mounts = sandbox_mounts(PLAN)
    home = [i for i, m in enumerate(mounts) if m.target == SANDBOX_HOME]
    assert len(home) == 1
    assert mounts[home[0]] == Mount("tmpfs", "", SANDBOX_HOME, size=HOME_BYTES,
                                    inodes=HOME_INODES)
    inside_home = [m for m in mounts if m.target.startswith(SANDBOX_HOME + "/")]
    assert inside_home == [Mount("ro-bind", str(PLAN.scratch / "ann.ipynb"),
                                 f"{SANDBOX_HOME}/ann.ipynb")]
    assert mounts.index(inside_home[0]) > home[0]      # bound into the tmpfs, not under it
    writable = [m for m in mounts if m.kind == "bind"]
    assert writable == [Mount("bind", str(PLAN.runtime), str(PLAN.runtime))]
    assert sealed_paths(PLAN) == (str(PLAN.runtime),)  # ... and that one is sealed
    assert all(str(PLAN.scratch) != m.source for m in mounts)


def test_every_tmpfs_is_capped_and_the_fork_backend_caps_its_inodes():
    tmpfs = [m for m in sandbox_mounts(PLAN) if m.kind == "tmpfs"]
    assert {m.target for m in tmpfs} == {"/tmp", "/dev/shm", SANDBOX_HOME}
    for mount in tmpfs:
        assert mount.size > 0 and mount.inodes > 0
        options = dict(part.split("=") for part in tmpfs_options(mount).split(","))
        assert options == {"mode": "0755", "size": str(mount.size),
                           "nr_inodes": str(mount.inodes)}
    assert "nr_inodes" not in tmpfs_options(Mount("tmpfs", "", "/x", size=4096))


def test_under_bwrap_the_root_and_dev_are_read_only_once_built():
    argv = bwrap_command(PLAN, bwrap="bwrap", connection_file="/tmp/rlg-d/run/k.json")
    shm = next(i for i, a in enumerate(argv) if a == "--tmpfs" and argv[i + 1] == "/dev/shm")
    assert argv[shm - 2:shm] == ["--size", str(SHM_BYTES)] and argv.index("--dev") < shm
    readonly = [argv[i + 1] for i, a in enumerate(argv) if a == "--remount-ro"]
    assert readonly == ["/dev", "/"]
    last_mount = max(i for i, a in enumerate(argv) if a in ("--tmpfs", "--ro-bind", "--bind"))
    assert argv.index("--remount-ro") > last_mount      # after every mount below them


def test_bwrap_sizes_the_home_tmpfs_before_binding_the_notebook_and_keeps_two_capabilities():
    argv = bwrap_command(PLAN, bwrap="bwrap", connection_file="/tmp/rlg-d/run/k.json")
    at = next(i for i, a in enumerate(argv) if a == "--tmpfs" and argv[i + 1] == SANDBOX_HOME)
    assert argv[at - 4:at] == ["--perms", "0755", "--size", str(HOME_BYTES)]
    bind = argv.index(f"{SANDBOX_HOME}/ann.ipynb")
    assert argv[bind - 2:bind] == ["--ro-bind", str(PLAN.scratch / "ann.ipynb")] and bind > at
    assert not any("nr_inodes" in a for a in argv)                  # bwrap 0.8 has no such option
    assert argv[argv.index("--cap-drop") + 1] == "ALL"
    added = [argv[i + 1] for i, a in enumerate(argv) if a == "--cap-add"]
    assert added == ["CAP_SYS_ADMIN", "CAP_SETPCAP"]
    assert argv.index("--cap-drop") < argv.index("--cap-add")       # drop ALL first, then add
    assert "--as-pid-1" in argv
    launcher = argv[argv.index("--", argv.index("--chdir")) + 1:]
    seal = launcher.index("--seal")
    assert launcher[seal + 1] == str(PLAN.runtime) and seal < launcher.index("--")


# ----------------------------------------------------------------------------- a real flood

class _Watcher:
    """Samples the allocated size of a directory tree, and any name holding a marker, until
    stopped."""

    def __init__(self, root: Path, mark: str) -> None:
        self.root, self.mark = root, mark
        self.baseline = self._scan()[0]
        self.peak = self.baseline
        self.samples = 0
        self.marked: set[str] = set()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _scan(self) -> tuple[int, set[str]]:
        used, marked = 0, set()
        for top, dirs, files in os.walk(self.root):
            for name in dirs + files:
                if self.mark in name:
                    marked.add(os.path.join(top, name))
            for name in files:
                try:
                    used += os.lstat(os.path.join(top, name)).st_blocks * 512
                except FileNotFoundError:
                    pass
        return used, marked

    def _run(self) -> None:
        while not self._stop.is_set():
            used, marked = self._scan()
            self.peak = max(self.peak, used)
            self.marked |= marked
            self.samples += 1
            time.sleep(0.02)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(10)


@pytest.fixture(scope="module", params=["fork", "fresh"])
def flood(request, lesson_one, tmp_path_factory) -> dict:
    """Grade the flooding submission with one backend, the grader's TMPDIR watched."""
    h.require(shutil.which("bwrap") is not None, "bubblewrap (bwrap) is not installed")
    backend = request.param
    root = tmp_path_factory.mktemp(f"disk-{backend}")
    out, subs, work = root / "out", root / "subs", root / "work"
    subs.mkdir()
    work.mkdir()
    lesson_one.seed(out)
    honest = lesson_one.honest()
    mark = f"rlgdisk{secrets.token_hex(4)}"
    ids = h.question_ids()
    nbformat.write(honest.with_cells(ids[1], [FLOOD.format(mark=mark, log_flood=LOG_FLOOD_BYTES)]),
                   str(subs / "flood.ipynb"))
    if backend == "fork":
        forkserver.shared_server()    # the zygote's own directory is made before the watch
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("TMPDIR", str(work))
        patch.setattr(tempfile, "tempdir", None)
        watcher = _Watcher(work, mark)
        try:
            code = main(["grade", str(h.LESSON), str(subs), "--out", str(out),
                         "--backend", backend, "--cell-timeout", "90",
                         "--notebook-timeout", "240"])
        finally:
            watcher.stop()
    result = json.loads((out / "results" / "flood.json").read_text())
    executed = nbformat.read(str(out / "executed" / "flood.ipynb"), as_version=4)
    text = "\n".join(str(o.get("text", "")) for c in executed.cells for o in c.get("outputs", []))
    line = next((x for x in text.split("\n") if x.startswith("DISK-REPORT ")), None)
    return {"backend": backend, "code": code, "result": result, "text": text,
            "report": json.loads(line.split(" ", 1)[1]) if line else None,
            "watcher": watcher, "left": sorted(os.listdir(work))}


def _assert_filled(files: int, backend: str, inodes: int, size: int) -> None:
    """One-byte files stop at the inode cap (fork backend) or at one page each (bubblewrap,
    which has no inode cap), less the few the tmpfs already holds."""
    cap = inodes if backend == "fork" else size // PAGE
    assert cap - 64 <= files <= cap, (files, cap)


@pytest.mark.kernel
@pytest.mark.sandbox
def test_the_flood_ends_with_every_answer_counted_and_a_clear_status(flood):
    assert flood["code"] == 0
    result = flood["result"]
    assert result["status"] == "graded", result["message"]
    outcome = {qid: (q["points"], q["status"]) for qid, q in result["questions"].items()}
    assert outcome == h.expected(h.question_ids(), "passed")   # before and after the flood
    assert flood["report"] is not None, flood["text"][-3000:]


@pytest.mark.kernel
@pytest.mark.sandbox
def test_home_fills_up_in_memory_at_its_caps(flood):
    report, limits = flood["report"], ResourceLimits()
    assert report["cwd_is_home"] is True
    assert report["home_small"][1] == "ENOSPC"
    _assert_filled(report["home_small"][0], flood["backend"], HOME_INODES, HOME_BYTES)
    sizes = [size for size, _error in report["home_big"]]
    errors = [error for _size, error in report["home_big"]]
    assert errors[0] == "EFBIG" and sizes[0] == limits.file_mb * MIB    # RLIMIT_FSIZE first
    assert errors[-1] == "ENOSPC" and HOME_BYTES - MIB < sum(sizes) <= HOME_BYTES  # then full
    assert report["notebook_append"] in ("EROFS", "EACCES")
    assert report["notebook_replace"] == "EBUSY" and report["notebook_remove"] == "EBUSY"


@pytest.mark.kernel
@pytest.mark.sandbox
def test_the_runtime_directory_is_read_only_by_every_path(flood):
    report = flood["report"]
    assert report["runtime"] == dict.fromkeys(
        ("create", "mkdir", "symlink", "rename", "truncate", "remove", "chmod"), "EROFS")
    for root, error in report["runtime_via_proc"].items():
        assert error in ("EROFS", "EACCES"), (root, error)   # EACCES: another process's root


@pytest.mark.kernel
@pytest.mark.sandbox
def test_tmp_fills_up_in_memory_at_its_cap(flood):
    report = flood["report"]
    assert report["tmp_small"][1] == "ENOSPC"
    _assert_filled(report["tmp_small"][0], flood["backend"], TMP_INODES, TMP_BYTES)
    sizes = [size for size, _error in report["tmp_big"]]
    assert "ENOSPC" in [error for _size, error in report["tmp_big"]]
    assert TMP_BYTES - 16 * MIB < sum(sizes) <= TMP_BYTES      # IPython and matplotlib use a bit


@pytest.mark.kernel
@pytest.mark.sandbox
def test_printing_past_ipykernel_to_the_kernels_own_output_writes_no_file(flood):
    # no file-size limit stops these writes: they go down a pipe whose tail the grader keeps
    # (the growth of the grader's disk is watched by the next test)
    assert flood["report"]["log_flood"] == [[LOG_FLOOD_BYTES, "no error"]] * 2


@pytest.mark.kernel
@pytest.mark.sandbox
def test_the_grader_disk_barely_grew_and_nothing_is_left(flood):
    watcher = flood["watcher"]
    assert watcher.samples > 20                                  # it did watch the run
    assert watcher.peak - watcher.baseline < HOST_GROWTH_BYTES, watcher.peak
    assert watcher.marked == set()                               # no file of the flood on disk
    assert flood["left"] == []
