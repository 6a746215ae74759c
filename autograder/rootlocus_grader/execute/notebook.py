"""Run one notebook in a kernel of its own, cell by cell, and record how every cell ended.

Two backends start the kernel, with the same sandbox view and limits. ``fork`` (the default)
asks the fork server (:mod:`rootlocus_grader.sandbox.forkserver`) for a kernel forked from a process
that has imported the course stack; it builds its sandbox itself (new namespaces, the view of
:func:`rootlocus_grader.sandbox.plan.sandbox_mounts`, no capabilities). ``fresh`` starts a new
kernel process through a kernel manager whose command is the sandbox's
(:func:`rootlocus_grader.sandbox.plan.bwrap_command`) or, with ``sandbox="none"``, the bare rlimit
launcher. Either way the client sees the kernel ready as soon as it has answered
``kernel_info`` on shell and IOPub. Kernel and grader talk over IPC sockets in a private
runtime directory, read-only for a sandboxed kernel once it has bound them; the sandboxed
kernel's home is a tmpfs of its own (:mod:`rootlocus_grader.sandbox.plan`), so what it writes
never reaches the grader's disk, and the grader reads nothing back from it but its messages.
The grader removes its whole work directory after the run. Cells run in
order with errors allowed; a cell that runs past its timeout is interrupted (over the control
channel) and, if the kernel answers again within a few seconds, the remaining cells still run;
otherwise the kernel is killed and the rest of the notebook is recorded as not run. The whole
notebook has its own wall-clock budget. Outputs are capped per cell as they arrive, and widget
comms are ignored. The kernel is killed at the end without waiting for a graceful shutdown; in
the sandbox every process it started dies with its pid namespace. Unless asked to, the kernel
draws no figure as an image (nothing is judged from a picture: a figure is graded from its
plotted data), which saves the second or two a notebook with a few plots spends rasterising.

The result is plain data: the executed notebook and one :class:`CellRun` per cell.

Examples
--------
>>> CellRun(index=3, status="error", detail="ZeroDivisionError: division by zero").failed
True
"""

from __future__ import annotations

import asyncio
import copy
import dataclasses
import functools
import json
import os
import queue
import shutil
import sys
import threading
import time
import uuid
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import nbformat
import zmq
from jupyter_client.asynchronous.client import AsyncKernelClient
from jupyter_client.kernelspec import KernelSpec, KernelSpecManager
from jupyter_client.manager import AsyncKernelManager
from jupyter_client.session import Session
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionComplete, CellTimeoutError, DeadKernelError
from nbformat import NotebookNode

from rootlocus_grader.sandbox.forkserver import ForkedKernel, ForkProvisioner, ForkServer, shared_server, spawn_request
from rootlocus_grader.sandbox.inforce import limits_in_force
from rootlocus_grader.sandbox.limits import Cgroup, CgroupLimits, submission_cgroup
from rootlocus_grader.keys import ANSWERS_MIME, FIGURES_DRAWN, GRADER_KEY
from rootlocus_grader.prepare.sanitize import is_locked
from rootlocus_grader.sandbox.plan import (
    KernelPlan,
    ResourceLimits,
    bwrap_command,
    find_bwrap,
    kernel_environment,
    container_user,
    launcher_command,
    python_roots,
)
from rootlocus_grader.sandbox.workdirs import new_work_directory

SandboxMode = Literal["bwrap", "container", "none"]
Backend = Literal["fork", "fresh"]
CellStatus = Literal["ok", "error", "timeout", "kernel_died", "not_run", "skipped"]

OUTPUT_CHARS_PER_CELL = 200_000
OUTPUT_CHARS_PER_NOTEBOOK = 4_000_000
PROBE_CHARS = 8_000_000

IMAGE_CHARS_PER_CELL = 2_000_000
"""Characters of images (base64 PNG and the like) a cell may show when figures are drawn,
apart from its text budget :data:`OUTPUT_CHARS_PER_CELL` (a lesson's figure is 40 000 to
260 000 characters as a tight-cropped PNG)."""

IMAGE_CHARS_PER_NOTEBOOK = 16_000_000
"""Characters of images a whole notebook may show when figures are drawn."""

RECOVERY_SECONDS = 5
RECONNECT_MS = 10
IOPUB_READY_SECONDS = 0.5
STARTUP_SECONDS = 60
SLOT_POLL_SECONDS = 0.005
"""How often a started kernel waiting for one of a batch's cell slots looks again."""
KERNEL_LOG_TAIL = 2_000

LOCKED_CELL_FLOOR = 30.0
"""Seconds a locked (instructor's) cell may take at least, whatever the solution took."""

LOCKED_CELL_FACTOR = 10.0
"""A locked cell may take this many times what it took in the solution's own run."""

LOCKED_RETRY_FACTOR = 3.0
"""A locked cell that timed out runs once more with this many times its limit."""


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
        For ``not_run`` cells, why the notebook stopped: ``timeout`` or ``kernel_died``; for a
        locked (instructor's) cell that timed out twice, ``host``: a fault of the grading
        machine, never charged to the student.
    seconds
        How long the cell ran (0 for cells that did not run).
    """

    index: int
    status: CellStatus
    detail: str = ""
    cause: Literal["", "timeout", "kernel_died", "host"] = ""
    seconds: float = 0.0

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
    limits
        The caps that held and what enforced them, in one line
        (:meth:`rootlocus_grader.sandbox.inforce.LimitsInForce.sentence`).
    """

    notebook: NotebookNode
    cells: tuple[CellRun, ...]
    seconds: float
    limits: str = ""


class _TolerantSession(Session):
    """A session that drops what the student's code forged or broke on the kernel's sockets
    (no delimiter, bad signature, not JSON, wrong shape) instead of raising in the grader: such
    a message is replaced by one that answers no request, so nothing reads it. Clones (one per
    client) keep the class."""

    def feed_identities(self, msg_list: Any, copy: bool = True) -> tuple[list[Any], list[Any]]:
        try:
            return super().feed_identities(msg_list, copy=copy)
        except Exception:  # noqa: BLE001 - whatever the frames were, they are dropped
            return [], []

    def deserialize(self, msg_list: Any, content: bool = True,
                    copy: bool = True) -> dict[str, Any]:
        try:
            msg = super().deserialize(msg_list, content=content, copy=copy)
            if all(isinstance(msg.get(key), dict)
                   for key in ("header", "parent_header", "content", "metadata")) \
                    and isinstance(msg.get("msg_type"), str):
                return msg
        except Exception:  # noqa: BLE001 - see the class docstring
            pass
        return {"header": {"msg_type": "garbled", "msg_id": ""}, "msg_id": "",
                "msg_type": "garbled", "parent_header": {}, "content": {}, "metadata": {},
                "buffers": []}


class _ReadyKernelClient(AsyncKernelClient):
    """A kernel client that knows the kernel is ready as soon as it has answered
    ``kernel_info`` on the shell channel and reported idle for it on IOPub (jupyter_client's
    own client waits for 0.2 s of silence on IOPub after that)."""

    async def wait_for_ready(self, timeout: float | None = None) -> None:
        """Return once the kernel answers on shell and IOPub; raise RuntimeError if it died
        or did not answer within ``timeout`` seconds."""
        deadline = time.monotonic() + (float("inf") if timeout is None else timeout)
        while True:
            msg_id = self.kernel_info()
            reply = await self._reply_to(msg_id, deadline)
            if reply is not None and await self._idle_after(msg_id, IOPUB_READY_SECONDS):
                self._handle_kernel_info_reply(reply)
                return
            if not await self._async_is_alive():
                raise RuntimeError("Kernel died before replying to kernel_info")
            if time.monotonic() > deadline:
                raise RuntimeError(f"Kernel didn't respond in {timeout:g} seconds")

    async def _reply_to(self, msg_id: str, deadline: float) -> dict[str, Any] | None:
        """The shell reply to ``msg_id``, or None after a second (or at the deadline)."""
        until = min(deadline, time.monotonic() + 1.0)
        while (left := until - time.monotonic()) > 0:
            try:
                msg = await self.shell_channel.get_msg(timeout=left)
            except queue.Empty:
                return None
            if msg.get("parent_header", {}).get("msg_id") == msg_id:
                return msg
        return None

    async def _idle_after(self, msg_id: str, seconds: float) -> bool:
        """True once IOPub reports idle for ``msg_id`` within ``seconds`` (IOPub is connected)."""
        until = time.monotonic() + seconds
        while (left := until - time.monotonic()) > 0:
            try:
                msg = await self.iopub_channel.get_msg(timeout=left)
            except queue.Empty:
                return False
            if msg.get("parent_header", {}).get("msg_id") == msg_id \
                    and msg.get("content", {}).get("execution_state") == "idle":
                return True
        return False


@functools.lru_cache(maxsize=4)
def _kernel_spec(name: str) -> KernelSpec:
    """The kernel spec named ``name``, looked up once per process (a look-up searches every
    Jupyter data directory; the grader only reads the spec's language, env and metadata)."""
    return KernelSpecManager().get_kernel_spec(name)


class _PlannedKernelManager(AsyncKernelManager):
    """A kernel manager whose kernel command is given by the grader, interrupted by message.

    With ``launch``, the kernel comes from the fork server instead of a command:
    ``launch(log_fd)`` returns the :class:`~rootlocus_grader.sandbox.forkserver.ForkedKernel`.
    """

    def __init__(self, command: Callable[[str, list[str]], list[str]],
                 launch: Callable[[int], ForkedKernel] | None = None, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._kernel_spec = _kernel_spec(self.kernel_name)
        self._command = command
        self._launch = launch
        self.session = _TolerantSession(parent=self)
        self.client_factory = _ReadyKernelClient

    async def _async_pre_start_kernel(self, **kw: Any) -> tuple[list[str], dict[str, Any]]:
        if self._launch is not None and self.provisioner is None:
            self.kernel_id = self.kernel_id or str(uuid.uuid4())
            provisioner = ForkProvisioner(kernel_id=self.kernel_id, kernel_spec=self.kernel_spec,
                                          parent=self)
            provisioner.launch = self._launch
            self.provisioner = provisioner
        return await super()._async_pre_start_kernel(**kw)

    def client(self, **kwargs: Any) -> Any:
        """The kernel's client; it connects before the kernel listens, so its sockets retry
        every few milliseconds instead of zmq's default 100 ms."""
        kc = super().client(**kwargs)
        kc.context.setsockopt(zmq.RECONNECT_IVL, RECONNECT_MS)
        return kc

    async def _async_wait(self, pollinterval: float = 0.1) -> None:
        """Wait for the kernel's end (a forked kernel says so at once through its pidfd)."""
        if self.provisioner is not None and self.has_kernel:
            await self.provisioner.wait()

    def format_kernel_cmd(self, extra_arguments: list[str] | None = None) -> list[str]:
        return self._command(os.path.realpath(self.connection_file), list(extra_arguments or []))

    def interrupt_by_message(self) -> None:
        """Ask the kernel to interrupt itself (works where signals cannot reach it)."""
        message = self.session.msg("interrupt_request", content={})
        self._connect_control_socket()
        self.session.send(self._control_socket, message)


class _GraderClient(NotebookClient):
    """nbclient with outputs capped per cell as they arrive and widget comms ignored.

    With ``figures``, the images a cell shows have budgets of their own
    (:data:`IMAGE_CHARS_PER_CELL`, :data:`IMAGE_CHARS_PER_NOTEBOOK`), so that a drawn figure is
    kept whole however large its PNG; without, an image counts as text (a graded kernel then
    computes none: only a raw display could show one).
    """

    def __init__(self, nb: NotebookNode, km: AsyncKernelManager, probe_cells: frozenset[int],
                 figures: bool = False, **kwargs: Any) -> None:
        super().__init__(nb, km=km, **kwargs)
        self._probe_cells = probe_cells
        self._figures = figures
        self._chars: dict[int, int] = {}
        self._image_chars: dict[int, int] = {}
        self._capped: set[int] = set()
        self._total = 0
        self._images = 0
        self.replies: dict[int, dict[str, Any]] = {}
        self.on_cell_executed = self._remember_reply

    def _remember_reply(self, cell: NotebookNode, cell_index: int,
                        execute_reply: dict[str, Any]) -> None:
        self.replies[cell_index] = dict(execute_reply.get("content", {}))

    def output(self, outs: list[NotebookNode], msg: dict[str, Any], display_id: str | None,
               cell_index: int) -> NotebookNode | None:
        probe = cell_index in self._probe_cells
        if probe and not _answers_output(msg):
            return None  # a grader's cell keeps only answer payloads (threads may print into it)
        budget = PROBE_CHARS if probe else OUTPUT_CHARS_PER_CELL
        size = len(json.dumps(msg.get("content", {}), default=str))
        pictures = min(_image_chars(msg), size) if self._figures and not probe else 0
        size -= pictures                  # the rest of the message counts as text
        used = self._chars.get(cell_index, 0) + size
        self._chars[cell_index] = used
        if not probe:
            self._total += size
        over = used > budget or (not probe and self._total > OUTPUT_CHARS_PER_NOTEBOOK)
        words = f"print {budget} characters, a notebook {OUTPUT_CHARS_PER_NOTEBOOK}"
        if pictures:
            drawn = self._image_chars.get(cell_index, 0) + pictures
            self._image_chars[cell_index] = drawn
            self._images += pictures
            if drawn > IMAGE_CHARS_PER_CELL or self._images > IMAGE_CHARS_PER_NOTEBOOK:
                over = True
                words = (f"show {IMAGE_CHARS_PER_CELL} characters of images, a notebook "
                         f"{IMAGE_CHARS_PER_NOTEBOOK}")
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
                         f"{words}]\n"))
            return None
        # display ids are dropped: no cell may rewrite another cell's outputs
        return super().output(outs, msg, None, cell_index)

    def handle_comm_msg(self, outs: list[NotebookNode], msg: dict[str, Any],
                        cell_index: int) -> None:
        return None

    def clear_output(self, outs: list[NotebookNode], msg: dict[str, Any],
                     cell_index: int) -> None:
        if cell_index in self._probe_cells:
            return None  # nothing may wipe the grader's cell (a thread's clear_output, say)
        return super().clear_output(outs, msg, cell_index)

    def process_message(self, msg: dict[str, Any], cell: NotebookNode,
                        cell_index: int) -> NotebookNode | None:
        """nbclient's handling, except that a well-signed message with content nbclient cannot
        use (forged from inside the kernel) is dropped instead of stopping the grader."""
        try:
            return super().process_message(msg, cell, cell_index)
        except CellExecutionComplete:
            raise
        except Exception:  # noqa: BLE001 - the message came from the student's kernel
            return None


def _image_chars(msg: dict[str, Any]) -> int:
    """Characters of the images (``image/*`` entries) a display message carries, as JSON.

    Examples
    --------
    >>> _image_chars({"msg_type": "display_data", "content": {"data": {
    ...     "image/png": "iVBOR", "text/plain": "<Figure size 640x480 with 1 Axes>"}}})
    7
    >>> _image_chars({"msg_type": "stream", "content": {"text": "image/png"}})
    0
    """
    data = msg.get("content", {}).get("data")
    if msg.get("msg_type") not in ("display_data", "execute_result", "update_display_data") \
            or not isinstance(data, dict):
        return 0
    return sum(len(json.dumps(value, default=str)) for key, value in data.items()
               if isinstance(key, str) and key.startswith("image/"))


def _answers_output(msg: dict[str, Any]) -> bool:
    """True for a display_data / execute_result message that carries an answers payload."""
    data = msg.get("content", {}).get("data")
    return msg.get("msg_type") in ("display_data", "execute_result") \
        and isinstance(data, dict) and ANSWERS_MIME in data


def _ended(index: int, reply: dict[str, Any] | None) -> CellRun:
    if reply is not None and reply.get("status") == "error":
        name = str(reply.get("ename", "Exception"))[:200]
        value = str(reply.get("evalue", ""))[:500]
        return CellRun(index=index, status="error", detail=f"{name}: {value}" if value else name)
    return CellRun(index=index, status="ok")


def joined_streams(outputs: list[NotebookNode]) -> list[NotebookNode]:
    r"""``outputs`` with each run of consecutive pieces of one stream joined into one output.

    The kernel sends what a cell prints in pieces, cut wherever its output thread flushes
    (``print("a", x)`` may arrive as ``"a"`` and ``" x"``); JupyterLab shows, and saves,
    consecutive pieces of one stream as one output, and so does the executed notebook, so that
    a printed line is never split across two outputs. One pass, each piece copied once,
    however many pieces a kernel sends.

    Examples
    --------
    >>> from nbformat.v4 import new_output
    >>> joined = joined_streams([new_output("stream", name="stdout", text="FILL"),
    ...                          new_output("stream", name="stdout", text=" 1\n")])
    >>> [out["text"] for out in joined]
    ['FILL 1\n']
    """
    joined: list[NotebookNode] = []
    pieces: list[list[str] | None] = []
    for out in outputs:
        stream = out.get("output_type") == "stream"
        if stream and joined and pieces[-1] is not None \
                and joined[-1].get("name") == out.get("name"):
            pieces[-1].append(str(out.get("text", "")))
            continue
        joined.append(out)
        pieces.append([str(out.get("text", ""))] if stream else None)
    for out, parts in zip(joined, pieces):
        if parts is not None and len(parts) > 1:
            out["text"] = "".join(parts)
    return joined


async def _recovered(client: _GraderClient, km: _PlannedKernelManager) -> bool:
    """Interrupt a kernel stuck in a cell; True if it then runs a trivial cell in time."""
    try:
        km.interrupt_by_message()
        assert client.kc is not None
        msg_id = client.kc.execute("pass", store_history=False, stop_on_error=False)
        client.timeout = RECOVERY_SECONDS
        # with a cell, nbclient raises CellTimeoutError on timeout (without one, it asserts)
        probe = nbformat.v4.new_code_cell("pass")
        return await client.async_wait_for_reply(msg_id, probe) is not None
    except (CellTimeoutError, DeadKernelError, RuntimeError, OSError):
        return False


async def _run_cells(client: _GraderClient, km: _PlannedKernelManager, nb: NotebookNode,
                     limits: ResourceLimits, runs: list[CellRun], start: dict[str, Any],
                     locked_limits: Mapping[str, float],
                     cell_slots: threading.Semaphore | None = None) -> None:
    try:
        await _run_cells_in_kernel(client, km, nb, limits, runs, start, locked_limits,
                                   cell_slots)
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


def locked_cell_limit(cell: NotebookNode, limits: ResourceLimits,
                      locked_limits: Mapping[str, float]) -> float | None:
    """The time limit of a locked (instructor's) cell: the one derived from the solution's run
    for its ``grade_id`` (see :func:`derived_cell_limit`), else the usual cell limit; None
    for a cell that is not locked.

    Examples
    --------
    >>> from nbformat.v4 import new_code_cell
    >>> cell = new_code_cell("import rootlocus", metadata={"nbgrader": {
    ...     "locked": True, "solution": False, "grade_id": "setup"}})
    >>> locked_cell_limit(cell, ResourceLimits(), {"setup": 45.0})
    45.0
    >>> locked_cell_limit(new_code_cell("x = 1"), ResourceLimits(), {}) is None
    True
    """
    if not is_locked(cell):
        return None
    grade_id = cell.metadata.get("nbgrader", {}).get("grade_id")
    return float(locked_limits.get(grade_id, limits.cell_timeout)) \
        if isinstance(grade_id, str) else float(limits.cell_timeout)


def derived_cell_limit(seconds: float) -> float:
    """A locked cell's default time limit from its run time in the solution notebook:
    ``max(LOCKED_CELL_FLOOR, LOCKED_CELL_FACTOR * seconds)``.

    Examples
    --------
    >>> derived_cell_limit(0.2), derived_cell_limit(7.5)
    (30.0, 75.0)
    """
    return max(LOCKED_CELL_FLOOR, LOCKED_CELL_FACTOR * float(seconds))


async def _execute_timed(client: _GraderClient, cell: NotebookNode, index: int,
                         seconds: float) -> float:
    """Run one cell with a time limit; the seconds it took (CellTimeoutError past the limit)."""
    client.timeout = max(1, int(round(seconds)))
    began = time.monotonic()
    await client.async_execute_cell(cell, index, execution_count=client.code_cells_executed + 1)
    return time.monotonic() - began


async def _take_slot(cell_slots: threading.Semaphore) -> float:
    """Wait (without blocking the event loop, and so that a cancelled wait holds nothing)
    until one of ``cell_slots`` is free and take it; the seconds waited."""
    began = time.monotonic()
    while not cell_slots.acquire(blocking=False):
        await asyncio.sleep(SLOT_POLL_SECONDS)
    return time.monotonic() - began


async def _run_cells_in_kernel(client: _GraderClient, km: _PlannedKernelManager,
                               nb: NotebookNode, limits: ResourceLimits, runs: list[CellRun],
                               start: dict[str, Any], locked_limits: Mapping[str, float],
                               cell_slots: threading.Semaphore | None = None) -> None:
    deadline = time.monotonic() + limits.notebook_timeout
    async with client.async_setup_kernel(**start):
        assert client.kc is not None
        client.timeout = STARTUP_SECONDS
        info = await client.async_wait_for_reply(client.kc.kernel_info())
        if info is not None and "language_info" in info["content"]:
            nb.metadata["language_info"] = info["content"]["language_info"]
        waited = 0.0 if cell_slots is None else await _take_slot(cell_slots)
        try:          # the wait for a slot is not the notebook's time
            await _run_each_cell(client, km, nb, limits, runs, locked_limits, deadline + waited)
        finally:
            if cell_slots is not None:
                cell_slots.release()


async def _run_each_cell(client: _GraderClient, km: _PlannedKernelManager, nb: NotebookNode,
                         limits: ResourceLimits, runs: list[CellRun],
                         locked_limits: Mapping[str, float], deadline: float) -> None:
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "code" or not cell.source.strip():
            runs.append(CellRun(index=index, status="skipped"))
            continue
        locked = locked_cell_limit(cell, limits, locked_limits)
        if locked is not None:  # the instructor's cell: its time is not the student's
            began = time.monotonic()
            run = await _run_locked(client, km, cell, index, locked)
            deadline += time.monotonic() - began
            runs.append(run)
            if run.cause == "host" and run.detail.endswith("the kernel was stopped"):
                _stop(runs, nb, index + 1, run.detail, "host")
                return
            if run.status == "kernel_died":
                _stop(runs, nb, index + 1,
                      f"the kernel died in the earlier cell {_first_line(cell)}",
                      "kernel_died")
                return
            continue
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            _stop(runs, nb, index, f"the notebook ran out of its {limits.notebook_timeout:g} s "
                                   "budget before this cell", "timeout")
            return
        cell_budget = min(limits.cell_timeout, remaining)
        try:
            took = await _execute_timed(client, cell, index, cell_budget)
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
        ended = _ended(index, client.replies.get(index))
        runs.append(dataclasses.replace(ended, seconds=took))


async def _run_locked(client: _GraderClient, km: _PlannedKernelManager, cell: NotebookNode,
                      index: int, seconds: float) -> CellRun:
    """Run a locked cell; past its limit, interrupt it and run it once more with
    :data:`LOCKED_RETRY_FACTOR` times the limit. A second timeout is a fault of the host
    (cause ``host``), never charged to the student."""
    limit = seconds
    for attempt in range(2):
        try:
            took = await _execute_timed(client, cell, index, limit)
        except CellTimeoutError:
            recovered = await _recovered(client, km)
            if attempt == 0 and recovered:
                limit = seconds * LOCKED_RETRY_FACTOR
                continue
            return CellRun(index=index, status="timeout", cause="host",
                           detail=f"the instructor's cell {_first_line(cell)} ran longer than "
                                  f"{limit:g} s{' (it was run twice)' if attempt else ''}: the "
                                  "grading machine was too slow, which is no fault of the "
                                  "notebook" + ("" if recovered else "; the kernel was stopped"))
        except DeadKernelError:
            return CellRun(index=index, status="kernel_died",
                           detail="the kernel died while this cell ran (it crashed, exited, or "
                                  "used more memory or CPU time than allowed)")
        ended = _ended(index, client.replies.get(index))
        return dataclasses.replace(ended, seconds=took)
    raise AssertionError("unreachable")  # pragma: no cover


def _first_line(cell: NotebookNode) -> str:
    """The first non-empty line of a cell, quoted and shortened, to name it to a student."""
    line = next((text.strip() for text in cell.source.split("\n") if text.strip()), "")
    return repr(line if len(line) <= 60 else line[:57] + "...")


def _stop(runs: list[CellRun], nb: NotebookNode, first: int, why: str,
          cause: Literal["timeout", "kernel_died", "host"]) -> None:
    for index in range(first, len(nb.cells)):
        if nb.cells[index].cell_type == "code" and nb.cells[index].source.strip():
            runs.append(CellRun(index=index, status="not_run", detail=why, cause=cause))
        else:
            runs.append(CellRun(index=index, status="skipped"))


class KernelLog:
    """A kernel's standard output and error, read from a pipe as they come, of which only the
    last :data:`KERNEL_LOG_TAIL` characters are kept: nothing a kernel prints to them reaches
    the grader's disk, however much it prints.

    The pipe's write end (:attr:`writer`, a file object) goes to the kernel as its stdout
    and stderr; a daemon thread drains the read end, which it owns and closes at end of file.

    Examples
    --------
    >>> log = KernelLog()
    >>> _ = log.writer.write(b"x" * 100_000 + b" last words")
    >>> log.close()
    >>> log.tail().endswith("last words"), len(log.tail()) <= KERNEL_LOG_TAIL
    (True, True)
    """

    SETTLE_SECONDS = 0.05
    """:meth:`tail` waits until nothing has come for this long (the kernel's last words)."""

    def __init__(self) -> None:
        read_fd, write_fd = os.pipe()
        self.writer = os.fdopen(write_fd, "wb", buffering=0)
        self._kept = bytearray()
        self._lock = threading.Lock()
        self._last = time.monotonic()
        self._done = threading.Event()
        threading.Thread(target=self._drain, args=(read_fd,), name="kernel-log",
                         daemon=True).start()

    def _drain(self, read_fd: int) -> None:
        try:
            while chunk := os.read(read_fd, 1 << 16):
                with self._lock:
                    self._kept += chunk
                    if len(self._kept) > 4 * KERNEL_LOG_TAIL:
                        del self._kept[:-2 * KERNEL_LOG_TAIL]
                    self._last = time.monotonic()
        except OSError:
            pass
        finally:
            os.close(read_fd)
            self._done.set()

    def tail(self, wait: float = 1.0) -> str:
        """The last words, once the kernel has stopped writing (at most ``wait`` seconds)."""
        deadline = time.monotonic() + wait
        while not self._done.is_set() and time.monotonic() < deadline \
                and time.monotonic() - self._last < self.SETTLE_SECONDS:
            time.sleep(self.SETTLE_SECONDS / 5)
        with self._lock:
            text = bytes(self._kept).decode("utf-8", "replace")
        return text[-KERNEL_LOG_TAIL:].strip()

    def close(self) -> None:
        """Close the grader's write end and give the reader a moment to take what is left."""
        self.writer.close()
        self._done.wait(1.0)


def execute_notebook(nb: NotebookNode, *, sandbox: SandboxMode, limits: ResourceLimits,
                     submission_name: str = "submission.ipynb",
                     probe_cells: frozenset[int] = frozenset(),
                     backend: Backend = "fork", figures: bool = False,
                     locked_limits: Mapping[str, float] | None = None,
                     cell_slots: threading.Semaphore | None = None) -> Execution:
    """Run ``nb`` in a kernel of its own and record how every cell ended.

    Parameters
    ----------
    nb
        The notebook to run (already sanitized); it is copied, never changed.
    sandbox
        ``"bwrap"`` to run the kernel sandboxed; ``"container"`` inside a container that
        grades one submission (no namespaces: rlimits, as uid 65534 when the grader is root;
        :func:`rootlocus_grader.sandbox.plan.container_user`); ``"none"`` to run it unconfined.
    limits
        Time and resource limits.
    submission_name
        File name under which ``nb`` (without outputs) is put in the scratch directory.
    probe_cells
        Indices of the grader's own cells, whose outputs get a larger size budget.
    backend
        ``"fork"``: a kernel forked by the fork server (course stack already imported), in a
        sandbox it builds itself (:mod:`rootlocus_grader.sandbox.jail`); ``"fresh"``: a new kernel
        process, sandboxed by bubblewrap. Both give the kernel the same view and limits.
    figures
        True to have the kernel draw the figures it displays as PNG images, kept whole within
        budgets of their own (:data:`IMAGE_CHARS_PER_CELL`). By default it
        draws none (:func:`rootlocus_grader.sandbox.plan.kernel_arguments`: nothing is judged from
        a picture), and the executed notebook's metadata says so (:data:`FIGURES_DRAWN`).
    locked_limits
        ``grade_id`` -> seconds for the locked (instructor's) cells, derived from the solution's
        own run (:func:`derived_cell_limit`); other locked cells get ``limits.cell_timeout``. A
        locked cell past its limit is interrupted and run once more with
        :data:`LOCKED_RETRY_FACTOR` times it, and its time does not count against the
        notebook's budget: time the instructor's code takes is not the student's.
    cell_slots
        Shared by the kernels of a batch so that at most its count of them run cells at a
        time: the kernel starts (sandbox, kernel, ``kernel_info``), then waits for a slot
        (not counted against the notebook's budget), takes it for its cells and gives it
        back before it is stopped. A batch can so start one kernel more than it has slots,
        and build the next sandbox, and tear down the last, while its slots run cells.
        None: no waiting.

    Returns
    -------
    Execution

    Raises
    ------
    SandboxUnavailableError
        When ``sandbox="bwrap"``, ``backend="fresh"`` and bubblewrap is missing.
    SandboxSetupError
        When ``backend="fork"`` and the fork server's zygote cannot be started.
    """
    bwrap = find_bwrap() if sandbox == "bwrap" and backend == "fresh" else None
    server = shared_server() if backend == "fork" and sandbox != "container" else None
    user = container_user() if sandbox == "container" else None
    work = new_work_directory()
    began = time.monotonic()
    try:
        caps = CgroupLimits(max_processes=limits.max_processes,
                            memory_bytes=limits.memory_mb * 1024 * 1024,
                            cpu_cores=limits.cpu_cores)
        with submission_cgroup(caps) as cgroup:  # every process of the kernel is born inside
            execution = _execute_in(work, nb, bwrap, limits, submission_name, probe_cells,
                                    began, cgroup, server, isolate=sandbox == "bwrap",
                                    figures=figures, user=user,
                                    locked_limits=locked_limits or {}, cell_slots=cell_slots)
            held = limits_in_force(limits, cgroup,
                                   kernel_uid=None if user is None else user[0]).sentence()
            return _explained(execution, cgroup.pressure() if cgroup is not None else "", held)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _explained(execution: Execution, pressure: str, held: str) -> Execution:
    """Say in the cells where the kernel died which of the sandbox's caps it hit, and which
    caps held."""
    cells = tuple(CellRun(index=run.index, status=run.status,
                          detail=f"{run.detail} ({pressure})", cause=run.cause)
                  if pressure and run.status == "kernel_died" else run
                  for run in execution.cells)
    return Execution(notebook=execution.notebook, cells=cells, seconds=execution.seconds,
                     limits=held)


def _execute_in(work: Path, nb: NotebookNode, bwrap: str | None, limits: ResourceLimits,
                submission_name: str, probe_cells: frozenset[int], began: float,
                cgroup: Cgroup | None = None, server: ForkServer | None = None,
                isolate: bool = True, figures: bool = False,
                user: tuple[int, int] | None = None,
                locked_limits: Mapping[str, float] | None = None,
                cell_slots: threading.Semaphore | None = None) -> Execution:
    scratch, runtime = work / "scratch", work / "run"
    scratch.mkdir()
    runtime.mkdir()
    (runtime / "tmp").mkdir()
    nb = copy.deepcopy(nb)
    safe_name = Path(submission_name).name or "submission.ipynb"
    nbformat.write(nb, str(scratch / safe_name))
    if user is not None:   # the kernel's own user may enter its directories and nothing else
        work.chmod(0o711)
        for path in (scratch, runtime, runtime / "tmp", scratch / safe_name):
            os.chown(path, *user)
    plan = KernelPlan(scratch=scratch, runtime=runtime, limits=limits, python=sys.executable,
                      readonly=python_roots(), figures=figures, notebook=safe_name, user=user)

    def command(connection_file: str, extra: list[str]) -> list[str]:
        if bwrap is None:
            argv = launcher_command(plan, connection_file, sealed=()) + extra
        else:
            argv = bwrap_command(plan, bwrap=bwrap, connection_file=connection_file) + extra
        return argv if cgroup is None else cgroup.wrap(argv)

    launch = None
    if server is not None:
        root = work / "root"
        root.mkdir()
        request = spawn_request(plan, root=root, connection_file=str(runtime / "kernel.json"),
                                isolate=isolate,
                                cgroup_procs=() if cgroup is None else tuple(
                                    str(d / "cgroup.procs") for d in cgroup.directories))

        def launch(log_fd: int) -> ForkedKernel:
            return server.spawn(request, log_fd)

    km = _PlannedKernelManager(command, launch, kernel_name="python3", transport="ipc",
                               ip=str(runtime / "k"), connection_file=str(runtime / "kernel.json"))
    client = _GraderClient(nb, km, probe_cells, figures=figures, allow_errors=True,
                           interrupt_on_timeout=False, shutdown_kernel="immediate",
                           startup_timeout=STARTUP_SECONDS, iopub_timeout=4, record_timing=False,
                           kernel_name="python3")
    log = KernelLog()
    runs: list[CellRun] = []
    try:
        start: dict[str, Any] = {"stdout": log.writer, "stderr": log.writer, "stdin": None}
        if server is not None:
            pass  # the forked kernel builds its own environment and cwd
        elif bwrap is None:
            start["cwd"] = str(scratch)
            start["env"] = kernel_environment(sys.executable, home=str(scratch),
                                              tmp=str(runtime / "tmp"))
        else:  # bwrap's own process shows its environment and cwd to the sandbox (/proc/1)
            start["cwd"] = str(runtime)
            start["env"] = {"PATH": "/usr/bin:/bin"}
        try:
            asyncio.run(_run_cells(client, km, nb, limits, runs, start, locked_limits or {},
                                   cell_slots))
        except (DeadKernelError, RuntimeError, OSError, TimeoutError) as error:
            if not runs:
                last_words = log.tail()
                why = f"the kernel did not start ({type(error).__name__}: {error})"
                if last_words:
                    why += f"; it said: {last_words}"
                _stop(runs, nb, 0, why, "kernel_died")
            else:
                _stop(runs, nb, len(runs), f"the kernel stopped answering ({error})",
                      "kernel_died")
    finally:
        log.close()
    for cell in nb.cells:
        if cell.get("outputs"):
            cell.outputs = joined_streams(cell.outputs)
    nb.metadata[GRADER_KEY] = {FIGURES_DRAWN: figures}
    return Execution(notebook=nb, cells=tuple(runs), seconds=time.monotonic() - began)

