"""Run a pure function under a time and memory limit in a child of a single-threaded server.

sympy cannot be interrupted, and an answer may be built to be slow or to need a great deal of
memory, so the grader's sympy work (evaluating a symbolic number, expanding a polynomial,
deciding whether two expressions are equal) runs in a child process that is killed at its
deadline and whose address space is capped.

That child is not a fork of the grader. The grader runs several threads (one per submission,
plus those of nbclient and zmq), and a fork copies only the forking thread together with every
lock the other threads held at that instant: a child that then needs one of those locks waits
forever, and the question would be judged undecidable through no fault of the answer. So each
grader process has one small check server, ``python -P -m rootlocus_grader.judge.server``, started
with :mod:`subprocess` (not :mod:`multiprocessing`, whose daemonic processes, Dask's nanny
workers among them, may not have children). It imports numpy, sympy and
:mod:`rootlocus_grader.judge.tasks` once, pays sympy's first-use costs
(:func:`rootlocus_grader.judge.tasks.warm_up_limited_tasks`), makes sure it has exactly one thread,
and then answers one request at a time: it forks a child, which caps its address space, runs
the task and writes the JSON of its result to a pipe; the server kills the child at the
deadline and sends the grader ``("ok", result)``, ``("error", text)`` or ``("timeout", None)``.

A request names a task of :data:`rootlocus_grader.judge.tasks.LIMITED_TASKS`, a fixed registry of
module-level functions (never an arbitrary importable name; any other name is refused), and
carries the task's arguments. The arguments travel pickled: they are values the grader built
itself (answers the codec decoded from a kernel's JSON, reference values, numbers), pickled by
the grader, sent over a socket pair that only the grader and its server hold, and unpickled
only in the child, under its limits. Nothing that came out of a student kernel is ever
unpickled, and results travel back as JSON. Pickle keeps every value exactly (sympy's symbol
assumptions, floats of any precision) at no cost of a second parser; unpickling runs with
sympy's evaluation turned off, so that each expression is rebuilt node for node as the grader
held it (an unevaluated tree stays unevaluated) without redoing the work that built it.

:func:`run_limited` uses the process's shared server (:func:`shared_server`), started on first
use and again if it died, and stopped at exit. Requests from several threads take turns on
it; each child's time limit counts from its own fork, so waiting for a turn never costs a
request its time. The server ends when the grader closes its end of the socket or when the
grader's process ends, even by SIGKILL (the server watches a pidfd of it), and each child is
killed with the server (``PR_SET_PDEATHSIG``), so nothing outlives the grader.

Examples
--------
>>> import sympy
>>> run_limited("numbers", ([sympy.sqrt(2) * sympy.I],), 5.0)
('ok', [[0.0, 1.4142135623730951]])
"""

from __future__ import annotations

import atexit
import json
import os
import pickle
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any, Literal, NoReturn

from rootlocus_grader.errors import LimitedServerError, UnknownTaskError

CHILD_MEMORY = 2 * 1024**3
"""Bytes of address space a child may map beyond its size at the fork (the default cap)."""

START_SECONDS = 60.0
"""Seconds the server may take to import its libraries and say it is ready."""

REPLY_GRACE_SECONDS = 10.0
"""Seconds beyond a request's time limit the grader waits for the server's reply before it
takes the server for broken (the server kills the child at the limit itself)."""

RESULT_BYTES = 64 * 1024**2
"""The largest result (as JSON) a child may send back."""

PROCESS_NAME = "rootlocus-check"
"""The server's process name, as ``ps`` and ``top`` show it (its children inherit it)."""

LOG_TAIL = 2_000
"""Characters of the server's standard error quoted when it fails to start."""

Outcome = (tuple[Literal["ok"], Any] | tuple[Literal["error"], str]
           | tuple[Literal["timeout"], None])
"""What a request gives: ``("ok", result)``, ``("error", text)`` or ``("timeout", None)``."""

_LENGTH = struct.Struct(">Q")

_inline: dict[str, Mapping[str, Callable[..., Any]]] = {}
"""Set in the check server and its children (which are limited already): there a request runs
in the process itself, under the limits of the child it is part of."""


def run_inline_in_this_process(tasks: Mapping[str, Callable[..., Any]]) -> None:
    """Make :func:`run_limited` call ``tasks`` directly in this process (the check server and
    its children, which are limited already, call it; never the grader)."""
    _inline["tasks"] = tasks


class _Closed(Exception):
    """Internal: the other end of the channel has closed it."""


class _Gone(Exception):
    """Internal: the server ended before it answered (a fresh one may be asked); the text is
    the end of its log."""


# ----------------------------------------------------------------------------------------
# framing: each message is its length (8 bytes, big-endian) and then its bytes
# ----------------------------------------------------------------------------------------

def _set_deadline(channel: socket.socket, deadline: float | None) -> None:
    if deadline is not None:
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            raise TimeoutError("the deadline has passed")
        channel.settimeout(remaining)


def _send_frame(channel: socket.socket, body: bytes, deadline: float | None = None) -> None:
    _set_deadline(channel, deadline)
    channel.sendall(_LENGTH.pack(len(body)), socket.MSG_NOSIGNAL)
    _set_deadline(channel, deadline)
    channel.sendall(body, socket.MSG_NOSIGNAL)


def _receive_exactly(channel: socket.socket, count: int, deadline: float | None) -> bytes:
    buffer = bytearray(count)
    view = memoryview(buffer)
    received = 0
    while received < count:
        _set_deadline(channel, deadline)
        got = channel.recv_into(view[received:])
        if got == 0:
            raise _Closed
        received += got
    return bytes(buffer)


def _receive_frame(channel: socket.socket, deadline: float | None = None) -> bytes:
    (length,) = _LENGTH.unpack(_receive_exactly(channel, _LENGTH.size, deadline))
    return _receive_exactly(channel, length, deadline)


def _reply(outcome: str, result: Any) -> bytes:
    return json.dumps([outcome, result]).encode()


# ----------------------------------------------------------------------------------------
# the server (a process of its own) and its children
# ----------------------------------------------------------------------------------------

def _serve(channel: socket.socket, parent: int, tasks: Mapping[str, Callable[..., Any]]) -> None:
    """Answer requests on ``channel`` one at a time until the grader closes it or ends.

    Parameters
    ----------
    channel
        The server's end of the socket pair shared with the grader.
    parent
        A pidfd of the grader's process: when it becomes readable the grader has ended.
    tasks
        Task name -> the function a child runs for it.
    """
    while True:
        readable, _, _ = select.select([channel, parent], [], [])
        if parent in readable:
            return
        try:
            header = json.loads(_receive_frame(channel))
            payload = _receive_frame(channel)
        except _Closed:
            return
        reply = _answer(header, payload, tasks, channel, parent)
        if reply is None:
            return
        try:
            _send_frame(channel, reply)
        except OSError:
            return


def _answer(header: Mapping[str, Any], payload: bytes, tasks: Mapping[str, Callable[..., Any]],
            channel: socket.socket, parent: int) -> bytes | None:
    """The reply to one request, or None when the grader went away while it ran."""
    name = header.get("task")
    function = tasks.get(name) if isinstance(name, str) else None
    if function is None:
        return _reply("refused", f"the check server has no task {name!r}; its tasks are: "
                                 f"{', '.join(sorted(tasks))}")
    timeout, memory = float(header["timeout"]), int(header["memory"])
    deadline = time.monotonic() + timeout
    read_end, write_end = os.pipe()
    server = os.getpid()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - runs in the child; its outcome is tested through the pipe
        os.close(read_end)
        _child(function, payload, memory, write_end, server, (channel.fileno(), parent))
    os.close(write_end)
    return _collect(pid, read_end, deadline, (channel, parent))


def _collect(pid: int, read_end: int, deadline: float,
             watch: tuple[socket.socket, int]) -> bytes | None:
    """Read the child's result until it ends, the deadline passes or the grader goes."""
    chunks: list[bytes] = []
    size = 0
    state = "timeout"
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            readable, _, _ = select.select([read_end, *watch], [], [], remaining)
            if not readable:
                break
            if read_end not in readable:
                state = "gone"
                break
            chunk = os.read(read_end, 1 << 16)
            if not chunk:
                state = "finished"
                break
            size += len(chunk)
            if size > RESULT_BYTES:
                state = "large"
                break
            chunks.append(chunk)
    finally:
        os.close(read_end)
        if state != "finished":
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:  # pragma: no cover - it ended just now
                pass
        _, status = os.waitpid(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if state == "gone":
        return None
    if state == "timeout":
        return _reply("timeout", None)
    if state == "large":
        return _reply("error", f"the result is larger than {RESULT_BYTES // 2**20} MiB")
    if code == 0 and chunks:
        return b"".join(chunks)
    if code < 0:
        return _reply("error", f"the computation was ended by {signal.Signals(-code).name}")
    return _reply("error", f"the computation ended without a result (exit status {code})")


def _child(function: Callable[..., Any], payload: bytes, memory: int, write_end: int,
           server: int, inherited: Sequence[int]) -> NoReturn:  # pragma: no cover - a child
    """Run ``function`` on the unpickled arguments; write the JSON of the outcome; exit."""
    text: str | None = None
    try:
        from rootlocus_grader.sandbox.linux import PR_SET_PDEATHSIG, prctl

        prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() != server:
            os._exit(1)
        for fd in inherited:
            os.close(fd)
        _cap_memory(memory)
        text = json.dumps(["ok", function(*_load_arguments(payload))])
    except MemoryError:
        pass  # reported below, once the frames that held the memory are gone
    except BaseException as error:  # noqa: BLE001 - anything the child hits is reported
        text = json.dumps(["error", f"{type(error).__name__}: {error}"[:300]])
    if text is None:
        text = json.dumps(["error", f"MemoryError: the computation needs more than "
                                    f"{memory // 2**20} MiB of memory"])
    data = memoryview(text.encode())
    try:
        while data:
            data = data[os.write(write_end, data):]
    except OSError:
        os._exit(1)
    os._exit(0)


def _load_arguments(payload: bytes) -> tuple[Any, ...]:
    """Unpickle a request's arguments with sympy's evaluation off: every expression is rebuilt
    node for node as the grader held it, an unevaluated tree staying unevaluated."""
    import sympy

    with sympy.evaluate(False):
        return tuple(pickle.loads(payload))


def _cap_memory(memory: int) -> None:  # pragma: no cover - runs in the child
    """Cap this process's address space at its present size plus ``memory`` bytes (or at the
    hard limit it inherited, when that is lower)."""
    import resource

    with open("/proc/self/statm") as stream:
        size = int(stream.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    _, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = size + memory if hard == resource.RLIM_INFINITY else min(size + memory, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))


def _threads() -> int:
    """How many threads this process has (the server must have one: it forks)."""
    return len(os.listdir("/proc/self/task"))


# ----------------------------------------------------------------------------------------
# the grader's side
# ----------------------------------------------------------------------------------------

def _server_environment() -> dict[str, str]:
    """The grader's environment, with single-threaded math libraries and this package first
    on the import path (so the server runs the very code the grader runs)."""
    env = dict(os.environ)
    env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    root = str(Path(__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [os.environ.get("PYTHONPATH")])])
    return env


class LimitedServer:
    """One check server process and the grader's channel to it.

    Requests from several threads take turns (a lock is held from the request to its reply).

    Parameters
    ----------
    python
        The Python that runs the server (the grader's own by default).

    Examples
    --------
    >>> import sympy
    >>> server = LimitedServer()
    >>> server.alive
    False
    >>> server.start()
    >>> server.run("numbers", ([sympy.Rational(1, 4)],), 5.0)
    ('ok', [[0.25, 0.0]])
    >>> server.close()
    >>> server.alive
    False
    """

    def __init__(self, python: str = sys.executable) -> None:
        self.python = python
        self._process: subprocess.Popen[bytes] | None = None
        self._channel: socket.socket | None = None
        self._log: IO[bytes] | None = None
        self._lock = threading.Lock()

    @property
    def alive(self) -> bool:
        """True while the server process runs."""
        return self._process is not None and self._process.poll() is None

    @property
    def pid(self) -> int | None:
        """The server's process id while it runs."""
        process = self._process
        return process.pid if process is not None and process.poll() is None else None

    def _log_tail(self) -> str:
        if self._log is None:
            return ""
        self._log.seek(0)
        return self._log.read().decode(errors="replace")[-LOG_TAIL:].strip()

    def start(self) -> None:
        """Start the server and wait until it has imported its libraries.

        Raises
        ------
        LimitedServerError
            When it cannot start (the message carries its last words).
        """
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
        self._log = tempfile.TemporaryFile(prefix="rootlocus-check-")
        try:
            self._process = subprocess.Popen(
                [self.python, "-P", "-m", "rootlocus_grader.judge.server", "--socket",
                 str(theirs.fileno()), "--parent", str(os.getpid())],
                env=_server_environment(), cwd="/", stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL, stderr=self._log, pass_fds=(theirs.fileno(),),
                start_new_session=True)
        except OSError as error:
            ours.close()
            self._stop()
            raise LimitedServerError(f"the check server could not be started with "
                                     f"{self.python} ({error}); check that this Python "
                                     "exists and runs") from None
        finally:
            theirs.close()
        self._channel = ours
        try:
            message = json.loads(_receive_frame(ours, time.monotonic() + START_SECONDS))
        except (_Closed, OSError, ValueError) as error:
            message = {"error": f"no answer ({type(error).__name__})"}
        if not isinstance(message, dict) or not message.get("ready"):
            problem = message.get("error") if isinstance(message, dict) else message
            tail = self._log_tail()
            self._stop()
            raise LimitedServerError(f"the check server did not start: {problem}"
                                     f"{'; ' + tail if tail else ''}; run "
                                     f"{self.python} -c 'import rootlocus_grader.judge.server' "
                                     "to see why")
        ours.settimeout(None)

    def run(self, task: str, args: Sequence[Any], timeout: float, *,
            memory: int = CHILD_MEMORY) -> Outcome:
        """Run ``task`` on ``args`` in a child killed after ``timeout`` seconds whose address
        space may grow by ``memory`` bytes.

        Raises
        ------
        UnknownTaskError
            When ``task`` is not in the server's registry.
        LimitedServerError
            When the server does not answer in time (it is then stopped).
        """
        payload = pickle.dumps(tuple(args), protocol=pickle.HIGHEST_PROTOCOL)
        header = json.dumps({"task": task, "timeout": timeout, "memory": memory}).encode()
        with self._lock:
            channel = self._channel
            if channel is None or not self.alive:
                raise _Gone(self._log_tail())
            deadline = time.monotonic() + timeout + REPLY_GRACE_SECONDS
            try:
                _send_frame(channel, header, deadline)
                _send_frame(channel, payload, deadline)
                reply = _receive_frame(channel, deadline)
            except TimeoutError:
                self._stop()
                raise LimitedServerError(
                    f"the check server did not answer within {timeout:g} s + "
                    f"{REPLY_GRACE_SECONDS:g} s; it was stopped (the next check starts a "
                    "new one); if this machine is overloaded, grade fewer submissions at "
                    "once (--jobs)") from None
            except (_Closed, OSError):
                tail = self._log_tail()
                self._stop()
                raise _Gone(tail) from None
        return _outcome(reply)

    def _stop(self) -> None:
        if self._process is not None:
            if self._process.poll() is None:
                self._process.kill()
            self._process.wait()
            self._process = None
        if self._channel is not None:
            self._channel.close()
            self._channel = None
        if self._log is not None:
            self._log.close()
            self._log = None

    def close(self) -> None:
        """Stop the server (it holds no state; a child it runs dies with it)."""
        process = self._process
        if process is not None and process.poll() is None:
            process.kill()  # first, so that a request in progress ends at once
        with self._lock:
            self._stop()


def _outcome(reply: bytes) -> Outcome:
    try:
        outcome, result = json.loads(reply)
    except (ValueError, TypeError):
        return "error", "the computation ended without a result"
    if outcome == "refused":
        raise UnknownTaskError(str(result))
    if outcome == "ok":
        return "ok", result
    if outcome == "timeout":
        return "timeout", None
    if outcome == "error" and isinstance(result, str):
        return "error", result
    return "error", "the computation ended without a result"


_shared: dict[int, LimitedServer] = {}
"""The shared server of each process that started one, by its process id (a forked copy of
the grader must not talk over its parent's channel)."""
_shared_lock = threading.Lock()


def shared_server() -> LimitedServer:
    """This process's check server, started on first use (and again if it died); stopped
    when the process exits.

    Raises
    ------
    LimitedServerError
        When it cannot start.

    Examples
    --------
    >>> shared_server() is shared_server()
    True
    """
    with _shared_lock:
        server = _shared.get(os.getpid())
        if server is None or not server.alive:
            if server is not None:
                server.close()
            server = LimitedServer()
            server.start()
            _shared[os.getpid()] = server
        return server


def shared_server_pid() -> int | None:
    """The process id of this process's running check server, or None (none is started).

    Examples
    --------
    >>> close_shared_server()
    >>> shared_server_pid() is None
    True
    >>> server = shared_server()
    >>> shared_server_pid() == server.pid != None
    True
    """
    with _shared_lock:
        server = _shared.get(os.getpid())
    return None if server is None else server.pid


def close_shared_server() -> None:
    """Stop the server :func:`shared_server` started in this process, if any (the next
    :func:`shared_server` starts a new one).

    Examples
    --------
    >>> server = shared_server()
    >>> close_shared_server()
    >>> server.alive, shared_server() is server
    (False, False)
    """
    with _shared_lock:
        server = _shared.pop(os.getpid(), None)
    if server is not None:
        server.close()


atexit.register(close_shared_server)


def run_limited(task: str, args: Sequence[Any], timeout: float, *,
                memory: int = CHILD_MEMORY) -> Outcome:
    """Run the task ``task`` of :data:`rootlocus_grader.judge.tasks.LIMITED_TASKS` on ``args`` in a
    child of the shared check server, killed after ``timeout`` seconds, its address space
    capped at its size at the fork plus ``memory`` bytes.

    Parameters
    ----------
    task
        A task name of the registry.
    args
        The task's positional arguments (values the grader built; they are pickled).
    timeout
        Seconds the child may run, counted from its fork.
    memory
        Bytes of address space the child may add.

    Returns
    -------
    tuple
        ``("ok", result)`` with the task's JSON-able result (as JSON gives it back: tuples
        become lists), ``("error", text)`` naming the exception it raised (or how it
        ended), or ``("timeout", None)``.

    Raises
    ------
    UnknownTaskError
        When the registry has no task ``task``.
    LimitedServerError
        When the server cannot start, or does not answer, or ends twice while answering.

    Examples
    --------
    >>> import sympy
    >>> s = sympy.Symbol("s")
    >>> run_limited("coefficients", (2 * s**2 + 3, "s"), 5.0)
    ('ok', [[2.0, 0.0], [0.0, 0.0], [3.0, 0.0]])
    >>> run_limited("coefficients", (s**(10**9), "s"), 0.2)
    ('timeout', None)
    >>> run_limited("coefficients", (1 / s + 1, "s"), 5.0)
    ('error', 'ValueError: it is not a polynomial in s')
    """
    tasks = _inline.get("tasks")
    if tasks is not None:
        function = tasks.get(task)
        if function is None:
            raise UnknownTaskError(f"the check server has no task {task!r}; its tasks are: "
                                   f"{', '.join(sorted(tasks))}")
        try:
            return "ok", json.loads(json.dumps(function(*args)))
        except MemoryError:
            raise
        except Exception as error:  # noqa: BLE001 - reported as the outcome, as a child would
            return "error", f"{type(error).__name__}: {error}"[:300]
    tail = ""
    for _attempt in range(2):
        server = shared_server()
        try:
            return server.run(task, args, timeout, memory=memory)
        except _Gone as gone:
            tail = str(gone)
    raise LimitedServerError("the check server ended twice while answering a request; look "
                             "for a lack of memory or of processes on this machine (dmesg) "
                             f"and run again{'; its last words: ' + tail if tail else ''}")


__all__ = ["CHILD_MEMORY", "LOG_TAIL", "PROCESS_NAME", "REPLY_GRACE_SECONDS", "RESULT_BYTES",
           "START_SECONDS", "LimitedServer", "Outcome", "close_shared_server", "run_inline_in_this_process",
           "run_limited", "shared_server", "shared_server_pid"]


