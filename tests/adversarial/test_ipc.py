"""System V shared memory and message queues, which no rlimit counts: capped per sandbox.

A segment made with ``shmget`` outlives every process that attached it, so without a memory
cgroup a submission could attach, fill and detach segment after segment, each within its
``RLIMIT_AS``, until the host's memory is gone. The fork backend's sandbox has an IPC namespace
of its own whose caps hold that to ``SHM_BYTES`` in all.
"""

from __future__ import annotations

import json

import pytest
from nbformat.v4 import new_code_cell, new_notebook

from rootlocus_grader.execute.notebook import execute_notebook
from rootlocus_grader.sandbox.plan import IPC_LIMITS, SHM_BYTES, ResourceLimits

SYSV = r"""
import ctypes, errno, json
libc = ctypes.CDLL(None, use_errno=True)
libc.shmat.restype = ctypes.c_void_p
IPC_PRIVATE, IPC_CREAT, IPC_RMID = 0, 0o1000, 0
def _segment(size):
    ident = libc.shmget(IPC_PRIVATE, ctypes.c_size_t(size), IPC_CREAT | 0o600)
    if ident < 0:
        return errno.errorcode[ctypes.get_errno()]
    address = libc.shmat(ident, None, 0)
    ctypes.memset(address, 1, size)        # the pages are really taken
    libc.shmdt(ctypes.c_void_p(address))   # ... and stay taken, detached
    return "made"
report = {{"too_big": _segment(2 * {shm}),
           "quarters": [_segment({shm} // 4) for _ in range(6)],
           "queues": []}}
for _ in range(40):
    queue = libc.msgget(IPC_PRIVATE, IPC_CREAT | 0o600)
    report["queues"].append("made" if queue >= 0 else errno.errorcode[ctypes.get_errno()])
report["sysctl"] = {{name: open("/proc/sys/" + name).read().split()[0]
                    for name in ("kernel/shmmax", "kernel/shmall", "kernel/shmmni",
                                 "kernel/msgmni")}}
print(json.dumps(report))
"""


@pytest.mark.kernel
@pytest.mark.sandbox
def test_a_sandbox_cannot_pile_up_shared_memory_segments_or_message_queues():
    nb = new_notebook(cells=[new_code_cell(SYSV.format(shm=SHM_BYTES))])
    execution = execute_notebook(nb, sandbox="bwrap", backend="fork", limits=ResourceLimits())
    assert [cell.status for cell in execution.cells] == ["ok"], execution.cells
    report = json.loads(execution.notebook.cells[0].outputs[-1]["text"])
    assert report["sysctl"] == {name: str(value) for name, value in IPC_LIMITS}
    assert report["too_big"] == "EINVAL"                      # over shmmax
    assert report["quarters"] == ["made"] * 4 + ["ENOSPC"] * 2  # shmall: SHM_BYTES in all
    assert report["queues"] == ["made"] * 16 + ["ENOSPC"] * 24
