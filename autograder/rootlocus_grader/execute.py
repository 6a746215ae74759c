"""Run one notebook in a fresh kernel, cell by cell, and record how every cell ended.

The kernel is started by nbclient through a kernel manager whose command is the sandbox's
(:func:`rootlocus_grader.sandbox.bwrap_command`) or, with ``sandbox="none"``, the bare rlimit
launcher. Kernel and grader talk over IPC sockets in a private runtime directory. Cells run in
order with errors allowed; a cell that runs past its timeout is interrupted (over the control
channel) and, if the kernel answers again within a few seconds, the remaining cells still run;
otherwise the kernel is killed and the rest of the notebook is recorded as not run. The whole
notebook has its own wall-clock budget. Outputs are capped per cell as they arrive, and widget
comms are ignored. The kernel is killed at the end without waiting for a graceful shutdown; in
the sandbox every process it started dies with its pid namespace.

The result is plain data: the executed notebook and one :class:`CellRun` per cell.

Examples
--------
>>> CellRun(index=3, status="error", detail="ZeroDivisionError: division by zero").failed
True
"""

from __future__ import annotations

import asyncio
import copy
import json
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import nbformat
from jupyter_client.manager import AsyncKernelManager
from nbclient import NotebookClient
from nbclient.exceptions import CellTimeoutError, DeadKernelError
from nbformat import NotebookNode

from .sandbox import (
    KernelPlan,
    ResourceLimits,
    bwrap_command,
    find_bwrap,
    kernel_environment,
    launcher_command,
    python_roots,
)

SandboxMode = Literal["bwrap", "none"]
CellStatus = Literal["ok", "error", "timeout", "kernel_died", "not_run", "skipped"]

OUTPUT_CHARS_PER_CELL = 200_000
OUTPUT_CHARS_PER_NOTEBOOK = 4_000_000
PROBE_CHARS = 8_000_000
RECOVERY_SECONDS = 5
STARTUP_SECONDS = 60
KERNEL_LOG_TAIL = 2_000


@dataclass(frozen=True)
class CellRun:
    """How one cell of the notebook ended.

    Attributes
    ----------
    index
        Position of the cell in the executed notebook.
    status
        ``ok``; ``error`` (it raised); ``timeout`` (it ran past its time); ``kernel_died``
        (the kernel died while it ran); ``not_run`` (the notebook stopped before it);
        ``skipped`` (markdown, raw or empty).
    detail
        ``"ExceptionName: message"`` for errors, otherwise a sentence on what happened.
    cause
        For ``not_run`` cells, why the notebook stopped: ``timeout`` or ``kernel_died``.
    """

    index: int
    status: CellStatus
    detail: str = ""
    cause: Literal["", "timeout", "kernel_died"] = ""

    @property
    def failed(self) -> bool:
        """True when the cell did not finish cleanly."""
        return self.status not in ("ok", "skipped")


@dataclass(frozen=True)
class Execution:
    """The executed notebook and how each of its cells ended.

    Attributes
    ----------
    notebook
        The executed notebook (a copy; the input is never changed).
    cells
        One :class:`CellRun` per cell of ``notebook``.
    seconds
        Wall-clock time of the run, kernel start and stop included.
    """

    notebook: NotebookNode
    cells: tuple[CellRun, ...]
    seconds: float


class _PlannedKernelManager(AsyncKernelManager):
    """A kernel manager whose kernel command is given by the grader, interrupted by message."""

    def __init__(self, command: Callable[[str, list[str]], list[str]], **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._command = command

    def format_kernel_cmd(self, extra_arguments: list[str] | None = None) -> list[str]:
        return self._command(os.path.realpath(self.connection_file), list(extra_arguments or []))

    def interrupt_by_message(self) -> None:
        """Ask the kernel to interrupt itself (works where signals cannot reach it)."""
        message = self.session.msg("interrupt_request", content={})
        self._connect_control_socket()
        self.session.send(self._control_socket, message)


class _GraderClient(NotebookClient):
    """nbclient with outputs capped per cell as they arrive and widget comms ignored."""

    def __init__(self, nb: NotebookNode, km: AsyncKernelManager, probe_cells: frozenset[int],
                 **kwargs: Any) -> None:
        super().__init__(nb, km=km, **kwargs)
        self._probe_cells = probe_cells
        self._chars: dict[int, int] = {}
        self._capped: set[int] = set()
        self._total = 0
        self.replies: dict[int, dict[str, Any]] = {}
        self.on_cell_executed = self._remember_reply

    def _remember_reply(self, cell: NotebookNode, cell_index: int,
                        execute_reply: dict[str, Any]) -> None:
        self.replies[cell_index] = dict(execute_reply.get("content", {}))

    def output(self, outs: list[NotebookNode], msg: dict[str, Any], display_id: str | None,
               cell_index: int) -> NotebookNode | None:
        probe = cell_index in self._probe_cells
        budget = PROBE_CHARS if probe else OUTPUT_CHARS_PER_CELL
        size = len(json.dumps(msg.get("content", {}), default=str))
        used = self._chars.get(cell_index, 0) + size
        self._chars[cell_index] = used
        if not probe:
            self._total += size
        over = used > budget or (not probe and self._total > OUTPUT_CHARS_PER_NOTEBOOK)
        room = budget - (used - size)
        if over and msg.get("msg_type") == "stream" and cell_index not in self._capped \
                and room > 0:
            content = dict(msg["content"])
            content["text"] = str(content.get("text", ""))[:room]
            super().output(outs, {**msg, "content": content}, None, cell_index)
        if over:
            if cell_index not in self._capped:
                self._capped.add(cell_index)
                outs.append(nbformat.v4.new_output(
                    "stream", name="stderr",
                    text="[the grader kept only the start of this cell's output: a cell may "
                         f"print {budget} characters, a notebook {OUTPUT_CHARS_PER_NOTEBOOK}]\n"))
            return None
        # display ids are dropped: no cell may rewrite another cell's outputs
        return super().output(outs, msg, None, cell_index)

    def handle_comm_msg(self, outs: list[NotebookNode], msg: dict[str, Any],
                        cell_index: int) -> None:
        return None


def _ended(index: int, reply: dict[str, Any] | None) -> CellRun:
    if reply is not None and reply.get("status") == "error":
        name = str(reply.get("ename", "Exception"))[:200]
        value = str(reply.get("evalue", ""))[:500]
        return CellRun(index=index, status="error", detail=f"{name}: {value}" if value else name)
    return CellRun(index=index, status="ok")


async def _recovered(client: _GraderClient, km: _PlannedKernelManager) -> bool:
    """Interrupt a kernel stuck in a cell; True if it then runs a trivial cell in time."""
    try:
        km.interrupt_by_message()
        assert client.kc is not None
        msg_id = client.kc.execute("pass", store_history=False, stop_on_error=False)
        client.timeout = RECOVERY_SECONDS
        return await client.async_wait_for_reply(msg_id) is not None
    except (CellTimeoutError, DeadKernelError, RuntimeError, OSError):
        return False


async def _run_cells(client: _GraderClient, km: _PlannedKernelManager, nb: NotebookNode,
                     limits: ResourceLimits, runs: list[CellRun], start: dict[str, Any]) -> None:
    try:
        await _run_cells_in_kernel(client, km, nb, limits, runs, start)
    finally:
        await _kill(client, km)


async def _kill(client: _GraderClient, km: _PlannedKernelManager) -> None:
    """End the kernel at once (SIGKILL to its process group; in the sandbox, bwrap's pid
    namespace takes every process the submission started with it) and reap it."""
    try:
        if km.has_kernel:
            await km.shutdown_kernel(now=True)
    except (RuntimeError, OSError):
        pass
    if client.kc is not None:
        client.kc.stop_channels()
        client.kc = None


async def _run_cells_in_kernel(client: _GraderClient, km: _PlannedKernelManager,
                               nb: NotebookNode, limits: ResourceLimits, runs: list[CellRun],
                               start: dict[str, Any]) -> None:
    deadline = time.monotonic() + limits.notebook_timeout
    async with client.async_setup_kernel(**start):
        assert client.kc is not None
        client.timeout = STARTUP_SECONDS
        info = await client.async_wait_for_reply(client.kc.kernel_info())
        if info is not None and "language_info" in info["content"]:
            nb.metadata["language_info"] = info["content"]["language_info"]
        for index, cell in enumerate(nb.cells):
            if cell.cell_type != "code" or not cell.source.strip():
                runs.append(CellRun(index=index, status="skipped"))
                continue
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                _stop(runs, nb, index, f"the notebook ran out of its {limits.notebook_timeout:g} s "
                                       "budget before this cell", "timeout")
                return
            cell_budget = min(limits.cell_timeout, remaining)
            client.timeout = max(1, int(round(cell_budget)))
            try:
                await client.async_execute_cell(cell, index,
                                                execution_count=client.code_cells_executed + 1)
            except CellTimeoutError:
                whole = cell_budget < limits.cell_timeout
                why = (f"the notebook's {limits.notebook_timeout:g} s budget ran out in this cell"
                       if whole else f"this cell ran longer than {limits.cell_timeout:g} s")
                runs.append(CellRun(index=index, status="timeout", detail=why))
                if whole or not await _recovered(client, km):
                    _stop(runs, nb, index + 1, f"the kernel was stopped in the earlier cell "
                                               f"{_first_line(cell)}: {why}", "timeout")
                    return
                continue
            except DeadKernelError:
                runs.append(CellRun(index=index, status="kernel_died",
                                    detail="the kernel died while this cell ran (it crashed, "
                                           "exited, or used more memory or CPU time than allowed)"))
                _stop(runs, nb, index + 1,
                      f"the kernel died in the earlier cell {_first_line(cell)}", "kernel_died")
                return
            runs.append(_ended(index, client.replies.get(index)))


def _first_line(cell: NotebookNode) -> str:
    """The first non-empty line of a cell, quoted and shortened, to name it to a student."""
    line = next((text.strip() for text in cell.source.split("\n") if text.strip()), "")
    return repr(line if len(line) <= 60 else line[:57] + "...")


def _stop(runs: list[CellRun], nb: NotebookNode, first: int, why: str,
          cause: Literal["timeout", "kernel_died"]) -> None:
    for index in range(first, len(nb.cells)):
        if nb.cells[index].cell_type == "code" and nb.cells[index].source.strip():
            runs.append(CellRun(index=index, status="not_run", detail=why, cause=cause))
        else:
            runs.append(CellRun(index=index, status="skipped"))


def _tail(path: Path) -> str:
    try:
        with path.open("rb") as handle:
            handle.seek(0, os.SEEK_END)
            handle.seek(max(0, handle.tell() - KERNEL_LOG_TAIL))
            return handle.read().decode("utf-8", "replace").strip()
    except OSError:
        return ""


def execute_notebook(nb: NotebookNode, *, sandbox: SandboxMode, limits: ResourceLimits,
                     submission_name: str = "submission.ipynb",
                     probe_cells: frozenset[int] = frozenset()) -> Execution:
    """Run ``nb`` in a fresh kernel and record how every cell ended.

    Parameters
    ----------
    nb
        The notebook to run (already sanitized); it is copied, never changed.
    sandbox
        ``"bwrap"`` to run the kernel in bubblewrap, ``"none"`` to run it unconfined.
    limits
        Time and resource limits.
    submission_name
        File name under which ``nb`` (without outputs) is put in the scratch directory.
    probe_cells
        Indices of the grader's own cells, whose outputs get a larger size budget.

    Returns
    -------
    Execution

    Raises
    ------
    SandboxUnavailableError
        When ``sandbox="bwrap"`` and bubblewrap is missing.
    """
    bwrap = find_bwrap() if sandbox == "bwrap" else None
    work = Path(tempfile.mkdtemp(prefix="rlg-"))
    began = time.monotonic()
    try:
        return _execute_in(work, nb, bwrap, limits, submission_name, probe_cells, began)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _execute_in(work: Path, nb: NotebookNode, bwrap: str | None, limits: ResourceLimits,
                submission_name: str, probe_cells: frozenset[int], began: float) -> Execution:
    scratch, runtime = work / "scratch", work / "run"
    scratch.mkdir()
    runtime.mkdir()
    (runtime / "tmp").mkdir()
    nb = copy.deepcopy(nb)
    safe_name = Path(submission_name).name or "submission.ipynb"
    nbformat.write(nb, str(scratch / safe_name))
    plan = KernelPlan(scratch=scratch, runtime=runtime, limits=limits, python=sys.executable,
                      readonly=python_roots())

    def command(connection_file: str, extra: list[str]) -> list[str]:
        if bwrap is None:
            return launcher_command(plan, connection_file) + extra
        return bwrap_command(plan, bwrap=bwrap, connection_file=connection_file) + extra

    km = _PlannedKernelManager(command, kernel_name="python3", transport="ipc",
                               ip=str(runtime / "k"), connection_file=str(runtime / "kernel.json"))
    client = _GraderClient(nb, km, probe_cells, allow_errors=True, interrupt_on_timeout=False,
                           shutdown_kernel="immediate", startup_timeout=STARTUP_SECONDS,
                           iopub_timeout=4, record_timing=False, kernel_name="python3")
    log_path = work / "kernel.log"
    runs: list[CellRun] = []
    with log_path.open("wb") as log:
        start: dict[str, Any] = {"stdout": log, "stderr": log, "stdin": None}
        if bwrap is None:
            start["cwd"] = str(scratch)
            start["env"] = kernel_environment(sys.executable, home=str(scratch),
                                              tmp=str(runtime / "tmp"))
        else:
            start["env"] = {"PATH": os.environ.get("PATH", "/usr/bin:/bin")}
        try:
            asyncio.run(_run_cells(client, km, nb, limits, runs, start))
        except (DeadKernelError, RuntimeError, OSError, TimeoutError) as error:
            if not runs:
                last_words = _tail(log_path)
                why = f"the kernel did not start ({type(error).__name__}: {error})"
                if last_words:
                    why += f"; it said: {last_words}"
                _stop(runs, nb, 0, why, "kernel_died")
            else:
                _stop(runs, nb, len(runs), f"the kernel stopped answering ({error})",
                      "kernel_died")
    return Execution(notebook=nb, cells=tuple(runs), seconds=time.monotonic() - began)

