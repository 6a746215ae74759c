"""The grader's side of the fork server: start the zygote, ask it for kernels, own them.

A fresh kernel spends most of its life starting: about half a second to answer, more than a
second importing numpy, sympy, control and matplotlib, and a graceful shutdown at the end.
The fork server pays for the imports once: :class:`ForkServer` starts the zygote
(:mod:`rootlocus_grader.sandbox.zygote`), which imports the course stack and then forks one kernel per
submission, each in a sandbox of its own built by :mod:`rootlocus_grader.sandbox.jail` (new user,
mount, pid, network, IPC, UTS and cgroup namespaces; the same file system view as the
bubblewrap backend; no capabilities). Two submissions running at the same time cannot see
each other's files, processes or memory: each sees only its own home (a private tmpfs holding
its notebook), its own runtime directory and its own pid namespace.

The grader holds each kernel as a :class:`ForkedKernel`: a pidfd of the sandbox's init (pid 1
of its pid namespace). Killing it ends every process of the submission at once, and the
pidfd says, race-free, when that has happened. :class:`ForkProvisioner` lets jupyter_client's
kernel manager (and so nbclient) drive such a kernel like any other.

:func:`shared_server` gives the process one server, started on first use (as Python's
``multiprocessing`` forkserver is) and closed at exit.

Examples
--------
>>> ForkServer().alive
False
"""

from __future__ import annotations

import asyncio
import atexit
import contextlib
import json
import os
import select
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from collections.abc import Callable
from typing import Any

from jupyter_client.connect import KernelConnectionInfo
from jupyter_client.provisioning.local_provisioner import LocalProvisioner

from rootlocus_grader.errors import SandboxSetupError
from rootlocus_grader.sandbox.plan import KernelPlan, kernel_arguments, kernel_environment, sandbox_mounts
from rootlocus_grader.sandbox.workdirs import new_work_directory
from rootlocus_grader.sandbox.zygote import INLINE_BACKEND, MESSAGE_BYTES, SpawnRequest

ZYGOTE_START_SECONDS = 120.0
SPAWN_SECONDS = 30.0
LISTEN_SECONDS = 30.0
LISTEN_POLL_SECONDS = 0.002
ZYGOTE_LOG_TAIL = 2_000


def spawn_request(plan: KernelPlan, *, root: Path, connection_file: str, isolate: bool,
                  cgroup_procs: tuple[str, ...] = ()) -> SpawnRequest:
    """The request that starts the kernel of ``plan`` (sandboxed unless ``isolate`` is False).

    Examples
    --------
    >>> from rootlocus_grader.sandbox.plan import ResourceLimits
    >>> plan = KernelPlan(scratch=Path("/tmp/w/scratch"), runtime=Path("/tmp/w/run"),
    ...                   limits=ResourceLimits(), python="/usr/bin/python3", readonly=())
    >>> request = spawn_request(plan, root=Path("/tmp/w/root"), connection_file="/tmp/w/run/k.json",
    ...                         isolate=True)
    >>> request.home, request.seal
    ('/home/student', ('/tmp/w/run',))
    >>> request.mounts[-1]
    ('ro-bind', '/tmp/w/scratch/submission.ipynb', '/home/student/submission.ipynb', 0, 0)
    """
    from rootlocus_grader.sandbox.plan import SANDBOX_HOME, sealed_paths

    limits = plan.limits
    mega = 1024 * 1024
    rows = tuple((m.kind, m.source, m.target, m.size, m.inodes) for m in sandbox_mounts(plan))
    return SpawnRequest(
        mounts=rows if isolate else (), root=str(root), connection_file=connection_file,
        home=SANDBOX_HOME if isolate else str(plan.scratch),
        tmp="/tmp" if isolate else str(plan.runtime / "tmp"), isolate=isolate,
        limits=(limits.cpu_seconds, limits.memory_mb * mega, limits.max_processes,
                limits.file_mb * mega),
        cgroup_procs=cgroup_procs, kernel_arguments=kernel_arguments(figures=plan.figures),
        seal=sealed_paths(plan) if isolate else ())


class ForkedKernel:
    """One kernel forked by the zygote, held by a pidfd of its sandbox's init.

    Attributes
    ----------
    pid
        The init's pid (on the grader's side); in the sandbox it is pid 1.
    """

    def __init__(self, pid: int, pidfd: int, channel: socket.socket) -> None:
        self.pid = pid
        self._pidfd: int | None = pidfd
        self._channel = channel
        self._exit: int | None = None

    def _read_exit(self) -> None:
        with contextlib.suppress(OSError, ValueError):
            self._channel.setblocking(False)
            while True:
                raw, _fds, _flags, _address = socket.recv_fds(self._channel, MESSAGE_BYTES, 1)
                if not raw:
                    return
                message = json.loads(raw)
                if "exit" in message:
                    self._exit = int(message["exit"])

    def poll(self) -> int | None:
        """``None`` while the sandbox lives, else its exit code (-1 when it is not known)."""
        if self._pidfd is None:
            return self._exit if self._exit is not None else -1
        watch = select.poll()
        watch.register(self._pidfd, select.POLLIN)
        if not watch.poll(0):
            return None
        self._read_exit()
        return self._exit if self._exit is not None else -1

    async def wait(self) -> int:
        """Wait until every process of the sandbox has ended; return its exit code."""
        if self._pidfd is not None and self.poll() is None:
            loop = asyncio.get_running_loop()
            ended = loop.create_future()
            loop.add_reader(self._pidfd, lambda: ended.done() or ended.set_result(None))
            try:
                await ended
            finally:
                loop.remove_reader(self._pidfd)
        code = self.poll()
        return -1 if code is None else code

    def send_signal(self, signum: int) -> None:
        """Signal the sandbox: SIGKILL ends all of it, other signals go on to the kernel."""
        if self._pidfd is not None:
            with contextlib.suppress(ProcessLookupError):
                signal.pidfd_send_signal(self._pidfd, signum)

    def kill(self) -> None:
        """End every process of the sandbox at once."""
        self.send_signal(signal.SIGKILL)

    def close(self) -> None:
        """Kill the sandbox (if still alive) and let go of its pidfd and channel."""
        if self._pidfd is not None:
            self.kill()
            os.close(self._pidfd)
            self._pidfd = None
        self._channel.close()


class ForkServer:
    """A zygote process with the course stack imported, forking sandboxed kernels on request.

    Parameters
    ----------
    python
        The Python that runs the zygote (and so every kernel).
    """

    def __init__(self, python: str = sys.executable) -> None:
        self.python = python
        self._process: subprocess.Popen[bytes] | None = None
        self._control: socket.socket | None = None
        self._home: Path | None = None
        self._lock = threading.Lock()

    @property
    def pid(self) -> int | None:
        """The zygote's process id while it runs."""
        return self._process.pid if self.alive and self._process is not None else None

    @property
    def alive(self) -> bool:
        """True while the zygote runs."""
        return self._process is not None and self._process.poll() is None

    def _log_tail(self) -> str:
        if self._home is None:
            return ""
        with contextlib.suppress(OSError):
            return (self._home / "zygote.log").read_text(errors="replace")[-ZYGOTE_LOG_TAIL:]
        return ""

    def start(self) -> None:
        """Start the zygote and wait until it has imported the course stack.

        Raises
        ------
        SandboxSetupError
            When it cannot start or its imports fail (the message carries its words).
        """
        self._home = new_work_directory("zygote")
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        env = kernel_environment(self.python, home=str(self._home), tmp=str(self._home))
        env["MPLBACKEND"] = INLINE_BACKEND
        with (self._home / "zygote.log").open("wb") as log:
            self._process = subprocess.Popen(
                [self.python, "-m", "rootlocus_grader.sandbox.zygote", "--socket", str(theirs.fileno())],
                cwd=self._home, env=env, stdin=subprocess.DEVNULL, stdout=log, stderr=log,
                pass_fds=(theirs.fileno(),), start_new_session=True)
        theirs.close()
        self._control = ours
        ours.settimeout(ZYGOTE_START_SECONDS)
        try:
            raw, _fds, _flags, _address = socket.recv_fds(ours, MESSAGE_BYTES, 0)
        except OSError as error:
            raw = json.dumps({"error": f"no answer ({error})"}).encode()
        message = json.loads(raw) if raw else {"error": "it exited"}
        if not message.get("ready"):
            self.close()
            raise SandboxSetupError(f"the fork server's zygote did not start: "
                                    f"{message.get('error')}; {self._log_tail()}".strip())
        ours.settimeout(None)

    def spawn(self, request: SpawnRequest, log_fd: int,
              timeout: float = SPAWN_SECONDS) -> ForkedKernel:
        """Fork a kernel for ``request`` (its output goes to ``log_fd``) and return it once its
        sandbox is built; the kernel then starts on the request's connection file.

        Raises
        ------
        SandboxSetupError
            When the zygote is gone or the sandbox could not be built.
        """
        if self._control is None or not self.alive:
            raise SandboxSetupError("the fork server's zygote is not running; "
                                    f"{self._log_tail()}".strip())
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            with self._lock:
                socket.send_fds(self._control, [request.to_json()], [theirs.fileno(), log_fd])
        except OSError as error:
            ours.close()
            raise SandboxSetupError(f"the fork server's zygote does not answer ({error})") \
                from None
        finally:
            theirs.close()
        return _await_ready(ours, time.monotonic() + timeout)

    def close(self) -> None:
        """Stop the zygote (it exits when its socket closes) and remove its directory."""
        if self._control is not None:
            self._control.close()
            self._control = None
        if self._process is not None:
            try:
                self._process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._process.kill()
                self._process.wait()
            self._process = None
        if self._home is not None:
            shutil.rmtree(self._home, ignore_errors=True)
            self._home = None


def _await_ready(channel: socket.socket, deadline: float) -> ForkedKernel:
    pid, pidfd = 0, -1
    try:
        while True:
            channel.settimeout(max(0.01, deadline - time.monotonic()))
            try:
                raw, fds, _flags, _address = socket.recv_fds(channel, MESSAGE_BYTES, 1)
            except TimeoutError:
                raise SandboxSetupError("the sandbox was not ready in time") from None
            if not raw:
                raise SandboxSetupError("the sandbox's processes ended before it was ready")
            message = json.loads(raw)
            if "pid" in message and fds:
                pid, pidfd = int(message["pid"]), fds[0]
            elif "error" in message:
                raise SandboxSetupError(f"the fork server could not start a kernel: "
                                        f"{message['error']}")
            elif message.get("ready") and pidfd >= 0:
                return ForkedKernel(pid, pidfd, channel)
    except BaseException:
        if pidfd >= 0:
            with contextlib.suppress(ProcessLookupError):
                signal.pidfd_send_signal(pidfd, signal.SIGKILL)
            os.close(pidfd)
        channel.close()
        raise


_shared: dict[str, ForkServer] = {}
_shared_lock = threading.Lock()


def shared_server() -> ForkServer:
    """This process's fork server, started on first use (and again if its zygote died);
    closed when the process exits."""
    with _shared_lock:
        server = _shared.get(sys.executable)
        if server is None or not server.alive:
            if server is not None:
                server.close()
            server = ForkServer(sys.executable)
            server.start()
            if not _shared:
                atexit.register(close_shared_servers)
            _shared[sys.executable] = server
        return server


def shared_zygote_pids() -> frozenset[int]:
    """Process ids of the zygotes :func:`shared_server` runs (the grader's own long-lived
    children; they hold no submission's state and fork nothing unasked)."""
    with _shared_lock:
        return frozenset(server.pid for server in _shared.values() if server.pid is not None)


def close_shared_servers() -> None:
    """Stop the servers :func:`shared_server` started."""
    with _shared_lock:
        for server in _shared.values():
            server.close()
        _shared.clear()


class ForkProvisioner(LocalProvisioner):  # type: ignore[misc]
    """A kernel provisioner whose kernels come from the fork server, not from ``Popen``.

    ``launch`` is called with the file descriptor of the kernel's log (the write end of the
    grader's :class:`~rootlocus_grader.execute.notebook.KernelLog` pipe) and returns the
    :class:`ForkedKernel`; everything else (connection file, ports) is jupyter_client's.
    """

    launch: Callable[[int], ForkedKernel] | None = None
    kernel: ForkedKernel | None = None

    @property
    def has_process(self) -> bool:
        return self.kernel is not None

    async def launch_kernel(self, cmd: list[str], **kwargs: Any) -> KernelConnectionInfo:
        if self.launch is None:
            raise SandboxSetupError("ForkProvisioner.launch is not set")
        log = kwargs.get("stdout")
        if log is None:
            raise SandboxSetupError("a forked kernel needs a log to write to (the 'stdout' "
                                    "argument)")
        self.kernel = self.launch(log.fileno())
        self.pid, self.pgid = self.kernel.pid, None
        return self.connection_info

    async def post_launch(self, **kwargs: Any) -> None:
        """Wait until the kernel listens on all its IPC sockets (or ends), so that the client
        connects at once and misses none of the kernel's first messages."""
        await super().post_launch(**kwargs)
        info = self.connection_info
        if info.get("transport") != "ipc":
            return
        paths = [Path(f"{info['ip']}-{info[f'{name}_port']}")
                 for name in ("shell", "iopub", "stdin", "control", "hb")]
        deadline = time.monotonic() + LISTEN_SECONDS
        while self.kernel is not None and self.kernel.poll() is None \
                and time.monotonic() < deadline and not all(p.exists() for p in paths):
            await asyncio.sleep(LISTEN_POLL_SECONDS)

    async def poll(self) -> int | None:
        return 0 if self.kernel is None else self.kernel.poll()

    async def wait(self) -> int | None:
        if self.kernel is None:
            return 0
        code = await self.kernel.wait()
        self.kernel.close()
        self.kernel = None
        return code

    async def send_signal(self, signum: int) -> None:
        if self.kernel is not None:
            self.kernel.send_signal(signum)

    async def kill(self, restart: bool = False) -> None:
        if self.kernel is not None:
            self.kernel.kill()

    async def terminate(self, restart: bool = False) -> None:
        await self.send_signal(signal.SIGTERM)

    async def cleanup(self, restart: bool = False) -> None:
        if self.kernel is not None:
            self.kernel.close()
            self.kernel = None
