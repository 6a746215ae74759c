"""Grading where user namespaces are refused, and the in-container mode for such places.

Refusal is made real, not simulated: the grader runs in a user namespace of the test's own
whose ``user.max_user_namespaces`` is 0 (that sysctl belongs to each user namespace), so every
``unshare(CLONE_NEWUSER)`` in it fails with ENOSPC, as on a host with the sysctl at 0.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

import hostile as h
from rootlocus_grader.sandbox.plan import CONTAINER_UID

WHO = "import os\nprint('KERNEL-USER', os.getuid(), os.getgid(), flush=True)"


def _grader(*args: str) -> list[str]:
    return [sys.executable, "-m", "rootlocus_grader", *args]


@pytest.mark.sandbox
def test_grading_where_user_namespaces_are_refused_stops_with_the_reason(tmp_path):
    h.require(shutil.which("unshare") is not None, "unshare (util-linux) is not installed")
    h.require_checkout_readable_by_others()
    script = 'echo 0 > /proc/sys/user/max_user_namespaces && exec "$@"'
    refused = ["unshare", "--user", "--map-root-user", "sh", "-c", script, "refuse"]
    probe = subprocess.run([*refused, "unshare", "--user", "true"], capture_output=True,
                           text=True, timeout=60)
    h.require(probe.returncode != 0, "a nested user namespace could not be refused here")
    doctor = subprocess.run([*refused, *_grader("doctor")], capture_output=True, text=True,
                            timeout=120)
    assert doctor.returncode == 0, doctor.stderr
    assert "no  user namespaces: no user namespace may be made" in doctor.stdout
    assert "--sandbox container" in doctor.stdout
    done = subprocess.run([*refused, *_grader("grade", str(h.LESSON), str(h.LESSON),
                                              "--out", str(tmp_path / "out"))],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 1
    assert "the sandbox cannot be built: no user namespace may be made" in done.stderr
    assert "user.max_user_namespaces" in done.stderr and "--sandbox container" in done.stderr
    assert not (tmp_path / "out" / "results").exists()


@pytest.mark.kernel
@pytest.mark.sandbox
def test_container_mode_runs_the_kernel_as_a_user_of_its_own_under_the_caps_left(tmp_path,
                                                                                 lesson_one):
    h.require(os.getuid() == 0, "the container mode's own user needs a root grader")
    h.require_checkout_readable_by_others()
    subs, out = tmp_path / "subs", tmp_path / "out"
    lesson_one.seed(out)
    honest = lesson_one.honest()
    ids = h.question_ids()
    subs.mkdir()
    nbformat.write(honest.with_cells(ids[1], [WHO, h.FORK_BOMB]), str(subs / "fork.ipynb"))
    (tmp_path / "hold").mkdir()
    done = subprocess.run(h.python_reachable(_grader("grade", str(h.LESSON), str(subs), "--out",
                                                     str(out), "--sandbox", "container",
                                                     "--cell-timeout", "60"), tmp_path / "hold"),
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    result = json.loads((out / "results" / "fork.json").read_text())
    assert result["status"] == "graded", result["message"]
    assert {q["status"] for q in result["questions"].values()} == {"passed"}
    executed = nbformat.read(str(out / "executed" / "fork.ipynb"), as_version=4)
    text = "\n".join(str(o.get("text", "")) for c in executed.cells for o in c.get("outputs", []))
    assert f"KERNEL-USER {CONTAINER_UID} {CONTAINER_UID}" in text
    children = int(text.split("fork refused after ")[1].split()[0])
    assert 0 < children < 64
    # the process cap holds by a cgroup where there is one, else by RLIMIT_NPROC of uid 65534
    assert "64 processes by" in result["limits"], result["limits"]
    assert f"limits: {result['limits']}" in done.stdout


@pytest.mark.sandbox
def test_container_mode_refuses_a_python_its_user_cannot_read(tmp_path):
    h.require(os.getuid() == 0, "the container mode's own user needs a root grader")
    from rootlocus_grader.errors import SandboxUnavailableError
    from rootlocus_grader.sandbox.plan import require_reachable

    first = next(p for p in [*reversed(tmp_path.parents), tmp_path]
                 if p.stat().st_mode & 0o005 != 0o005)     # pytest's own are 0700
    with pytest.raises(SandboxUnavailableError, match=f"cannot enter {first} .mode 0700."):
        require_reachable((tmp_path / "python",), CONTAINER_UID)
    h.require_checkout_readable_by_others()
    require_reachable((Path(__file__).parent,), CONTAINER_UID)
