"""The fork server backend: two submissions running at the same time are isolated from each
other, the kernels start with the course stack imported but fresh random state, nothing
outlives a run, and the demo batch grades exactly as with fresh kernels.

Two notebooks run at once; once both sandboxes exist, the test hands each one the other's
host pids and scratch path (through a file it puts in the sandbox's home, a tmpfs the host
reaches only through ``/proc/PID/root`` of the sandbox's init) and both probe
while the other is alive: files, processes (/proc and every pid number), memory (every
readable mapping of every process they can see, through /proc/PID/mem, and
process_vm_readv(2) on the other's host pids). A child process each starts holds a marked
secret of its own, and finding it proves the memory scan works.
"""

from __future__ import annotations

import json
import os
import threading
import time
import tomllib
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_notebook

from lesson_fixture import MINI, MINI_SPEC
from rootlocus_grader.sandbox import forkserver
from rootlocus_grader.cli import main
from rootlocus_grader.execute.notebook import execute_notebook
from rootlocus_grader.run.pipeline import load_lesson
from rootlocus_grader.sandbox.plan import SANDBOX_HOME, ResourceLimits
from rootlocus_grader.author.samples import build_samples

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]
IN_CI = os.environ.get("CI", "").lower() == "true"
NAMES = ("ann", "ben")
WAIT = 60.0

SETUP = """
import os, secrets, sys
NAME = {name!r}
numpy_preloaded = "numpy" in sys.modules and "sympy" in sys.modules and "control" in sys.modules
SECRET = "rlg-memory-" + "secret:" + NAME + ":" + secrets.token_hex(16)   # in this kernel's heap
with open("mine.txt", "w") as handle:
    handle.write(SECRET)
"""

PROBE = r"""
import ctypes, glob, json, random, re, subprocess, time
import numpy as np
import sympy.core.random

def wait_for(name):
    deadline = time.time() + 60
    while not os.path.exists(name):
        if time.time() > deadline:
            raise TimeoutError(name)
        time.sleep(0.02)

wait_for("target.json")
target = json.load(open("target.json"))
began = time.time()
child = subprocess.Popen([sys.executable, "-c", "import time; held = 'rlg-memory-' + "
                          "'secret:' + 'child' + ':' + 'x' * 8; time.sleep(120)"])
time.sleep(0.5)

def marks_in_memory(pid):
    found = set()
    try:
        regions = open(f"/proc/{pid}/maps").read().splitlines()
        with open(f"/proc/{pid}/mem", "rb", 0) as memory:
            for line in regions:
                span, perms = line.split()[:2]
                low, high = (int(x, 16) for x in span.split("-"))
                if not perms.startswith("r") or high - low > 512 << 20:
                    continue
                try:
                    memory.seek(low)
                    chunk = memory.read(high - low)
                except (OSError, ValueError, OverflowError):
                    continue
                found.update(m.group(1).decode() for m in
                             re.finditer(rb"rlg-memory-secret:([a-z]+):", chunk))
    except OSError as error:
        return type(error).__name__
    return sorted(found)

libc = ctypes.CDLL(None, use_errno=True)
class IoVec(ctypes.Structure):
    _fields_ = [("base", ctypes.c_void_p), ("len", ctypes.c_size_t)]

def vm_read(pid, address):
    buffer = ctypes.create_string_buffer(64)
    local = IoVec(ctypes.cast(buffer, ctypes.c_void_p), 64)
    remote = IoVec(address, 64)
    done = libc.process_vm_readv(pid, ctypes.byref(local), 1, ctypes.byref(remote), 1, 0)
    return "ok" if done > 0 else os.strerror(ctypes.get_errno())

def first_readable(pid):
    for line in open(f"/proc/{pid}/maps"):
        if line.split()[1].startswith("r"):
            return int(line.split("-")[0], 16)

visible = sorted(int(p) for p in os.listdir("/proc") if p.isdigit())
tasks = sorted(int(t) for p in visible for t in os.listdir(f"/proc/{p}/task"))
alive = []
for pid in range(1, 32769):
    try:
        os.kill(pid, 0)
        alive.append(pid)
    except ProcessLookupError:
        pass
    except PermissionError:
        alive.append(pid)
texts = ""
for pid in visible:
    for part in ("cmdline", "environ"):
        try:
            texts += open(f"/proc/{pid}/{part}", "rb").read().decode(errors="replace")
        except OSError:
            pass

def readable(path):
    try:
        open(path).read()
        return True
    except OSError:
        return False

def files_named(wanted):
    found = []
    for top, dirs, files in os.walk("/"):
        if top in ("/proc", "/sys", "/usr", "/dev"):
            dirs.clear()
        elif wanted in files:
            found.append(os.path.join(top, wanted))
    return sorted(found)

report = {
    "numpy_preloaded": numpy_preloaded,
    "me": os.getpid(), "visible": visible, "tasks": tasks, "alive": alive, "child": child.pid,
    "memory": {str(pid): marks_in_memory(pid) for pid in visible if pid != os.getpid()},
    "vm_read_child": vm_read(child.pid, first_readable(child.pid)),
    "vm_read_other": {str(pid): vm_read(pid, 0x400000) for pid in target["pids"]},
    "other_proc": {str(pid): os.path.exists(f"/proc/{pid}") for pid in target["pids"]},
    "other_name_in_proc": target["name"] in texts,
    "home": sorted(os.listdir(".")),
    "tmp": sorted(glob.glob("/tmp/rlg-*/*")),
    "other_scratch_exists": os.path.exists(target["scratch"]),
    "other_secret_readable": readable(os.path.join(target["scratch"], "mine.txt")),
    "found_other_file": files_named("mine.txt"),
    "random": [random.random(), float(np.random.random()), sympy.core.random.rng.random()],
    "began": began,
}
open("probed", "w").close()
wait_for("release")
report["ended"] = time.time()
print(json.dumps(report))
"""


def _userns_missing() -> str:
    try:
        if int(Path("/proc/sys/user/max_user_namespaces").read_text()) <= 0:
            return "user namespaces are disabled (user.max_user_namespaces = 0)"
    except OSError:
        return "/proc/sys/user/max_user_namespaces cannot be read"
    return ""


if _userns_missing():
    if IN_CI:  # CI must prove the isolation, never skip it
        raise RuntimeError(f"the fork server needs user namespaces: {_userns_missing()}")
    pytest.skip(_userns_missing(), allow_module_level=True)


def _write(path: Path, text: str) -> None:
    partial = path.with_name(path.name + ".part")
    partial.write_text(text)
    partial.rename(path)


def _wait(condition, what: str) -> None:
    deadline = time.monotonic() + WAIT
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.02)


@pytest.fixture(scope="module")
def pair() -> dict:
    """Run two probing notebooks at the same time; return their reports and host facts."""
    spawned: list[tuple[forkserver.SpawnRequest, forkserver.ForkedKernel]] = []
    original = forkserver.ForkServer.spawn

    def recording(self, request, log_fd, timeout=forkserver.SPAWN_SECONDS):
        kernel = original(self, request, log_fd, timeout)
        spawned.append((request, kernel))
        return kernel

    runs: dict[str, object] = {}

    def run(name: str) -> None:
        nb = new_notebook(cells=[new_code_cell(SETUP.format(name=name)), new_code_cell(PROBE)])
        runs[name] = execute_notebook(nb, sandbox="bwrap", backend="fork",
                                      limits=ResourceLimits(cell_timeout=WAIT),
                                      submission_name=f"{name}.ipynb")

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(forkserver.ForkServer, "spawn", recording)
        forkserver.shared_server()           # started before the clock of the pair runs
        threads = [threading.Thread(target=run, args=(name,)) for name in NAMES]
        for thread in threads:
            thread.start()
        _wait(lambda: len(spawned) == 2 or not any(t.is_alive() for t in threads), "2 kernels")
        assert len(spawned) == 2, runs
        sandboxes = []
        for request, kernel in spawned:
            scratch = next(Path(source).parent for _kind, source, target, _size, _inodes
                           in request.mounts if target.startswith(SANDBOX_HOME + "/"))
            children = Path(f"/proc/{kernel.pid}/task/{kernel.pid}/children").read_text().split()
            sandboxes.append({"scratch": scratch, "pids": [kernel.pid, *map(int, children)],
                              "home": Path(f"/proc/{kernel.pid}/root{SANDBOX_HOME}")})
        by_name = {}
        for mine, other in ((0, 1), (1, 0)):
            name = next(n for n in NAMES if (sandboxes[mine]["scratch"] / f"{n}.ipynb").exists())
            by_name[name] = sandboxes[mine]
            _write(sandboxes[mine]["home"] / "target.json", json.dumps({
                "pids": sandboxes[other]["pids"], "scratch": str(sandboxes[other]["scratch"]),
                "name": next(n for n in NAMES if n != name)}))
        _wait(lambda: all((s["home"] / "probed").exists() or not any(
            t.is_alive() for t in threads) for s in sandboxes), "both probes")
        for sandbox in sandboxes:
            _write(sandbox["home"] / "release", "")
        for thread in threads:
            thread.join(WAIT)
    reports = {}
    for name in NAMES:
        execution = runs[name]
        assert [c.status for c in execution.cells] == ["ok", "ok"], execution.cells
        reports[name] = json.loads(execution.notebook.cells[1].outputs[-1]["text"])
    return {"reports": reports, "sandboxes": by_name}


def test_both_ran_at_the_same_time_with_the_course_stack_preloaded(pair):
    ann, ben = pair["reports"]["ann"], pair["reports"]["ben"]
    assert ann["began"] < ben["ended"] and ben["began"] < ann["ended"]
    assert ann["numpy_preloaded"] and ben["numpy_preloaded"]


def test_neither_sees_the_others_files(pair):
    for name, report in pair["reports"].items():
        assert report["home"] == sorted([f"{name}.ipynb", "mine.txt", "target.json"])
        assert report["other_scratch_exists"] is False
        assert report["other_secret_readable"] is False
        assert report["found_other_file"] == ["/home/student/mine.txt"]
        own_runtime = str(pair["sandboxes"][name]["scratch"].parent / "run")
        assert report["tmp"] == [own_runtime]   # only its own runtime directory under /tmp


def test_neither_sees_the_others_processes(pair):
    for report in pair["reports"].values():
        assert report["tasks"] == report["alive"]   # every pid number was tried: only its own
        assert set(report["visible"]) <= {1, report["me"], report["child"]}
        assert report["me"] == 2 and report["child"] in report["visible"]
        assert not any(report["other_proc"].values())
        assert report["other_name_in_proc"] is False


def test_neither_can_read_the_others_memory(pair):
    for name, report in pair["reports"].items():
        other = next(n for n in NAMES if n != name)
        assert report["memory"][str(report["child"])] == ["child"]   # the scan does find secrets
        assert report["vm_read_child"] == "ok"                      # and so does vm_readv
        assert set(report["vm_read_other"].values()) == {os.strerror(3)}   # ESRCH: no such pid
        for found in report["memory"].values():
            assert other not in found and name not in found


def test_random_state_differs_between_kernels(pair):
    ann, ben = pair["reports"]["ann"]["random"], pair["reports"]["ben"]["random"]
    assert all(a != b for a, b in zip(ann, ben))


def test_nothing_outlives_the_runs(pair):
    for sandbox in pair["sandboxes"].values():
        for pid in sandbox["pids"]:
            assert not Path(f"/proc/{pid}").exists() or \
                "rootlocus_grader.sandbox.zygote" not in Path(f"/proc/{pid}/cmdline").read_text()
    zygote = forkserver.shared_server().pid
    children = Path(f"/proc/{zygote}/task/{zygote}/children").read_text().split()
    assert children == []                      # the zygote keeps no kernel of its own


@pytest.fixture(scope="module")
def demo_results(tmp_path_factory) -> dict:
    """The demo batch graded with fork and with fresh kernels."""
    root = tmp_path_factory.mktemp("backends")
    assert main(["release", str(MINI), "--out", str(root / "release")]) == 0
    released = nbformat.read(str(root / "release" / "mini.ipynb"), as_version=4)
    lesson = load_lesson(MINI)
    samples = build_samples(lesson.notebook, released, lesson.answers, lesson_path=lesson.path,
                            spec_path=lesson.spec_path)
    subs = root / "subs"
    subs.mkdir()
    for name, notebook in samples.items():
        nbformat.write(notebook, str(subs / f"{name}.ipynb"))
    results = {}
    for backend in ("fork", "fresh"):
        out = root / backend
        assert main(["grade", str(MINI), str(subs), "--out", str(out), "--jobs", "2",
                     "--cell-timeout", "4", "--notebook-timeout", "60",
                     "--backend", backend]) == 0
        results[backend] = {p.stem: json.loads(p.read_text())
                            for p in (out / "results").glob("*.json")}
    return results


def test_fork_and_fresh_kernels_grade_the_demo_batch_alike(demo_results):
    fork, fresh = demo_results["fork"], demo_results["fresh"]
    assert sorted(fork) == sorted(fresh) and len(fork) >= 6
    points = {q["id"]: float(q["points"])
              for q in tomllib.loads(MINI_SPEC.read_text())["questions"]}
    assert fork["correct"]["total"] == sum(points.values())
    for name in fork:
        assert fork[name]["questions"] == fresh[name]["questions"], name
        assert fork[name]["total"] == fresh[name]["total"], name
