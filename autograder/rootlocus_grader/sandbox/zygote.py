"""The fork server's zygote: a process that imports the course stack once and forks kernels.

Started by :class:`rootlocus_grader.sandbox.forkserver.ForkServer` as
``python -m rootlocus_grader.sandbox.zygote --socket FD`` with the student kernels' environment, it
imports :data:`PRELOAD` (numpy, scipy, sympy, control, matplotlib, IPython, ipykernel, the
course library), starts no thread, and then serves requests on its socket, one
:class:`SpawnRequest` at a time. It never reads a lesson, a connection file or a submission.
For each request it forks three processes, so that every kernel gets a sandbox of its own:

- the *keeper* joins the submission's cgroups, enters new namespaces
  (:func:`rootlocus_grader.sandbox.jail.enter_namespaces`), forks the init, hands the grader a pidfd
  of it over the request's own channel, waits for it and reports its exit status;
- the *init*, pid 1 of the new pid namespace, builds the sandbox's view
  (:func:`rootlocus_grader.sandbox.jail.build_view`), forks the kernel, says ``ready``, seals the
  runtime directory (makes it read-only) when the kernel asks
  (:func:`rootlocus_grader.sandbox.jail.serve_seal`), forwards signals to the kernel and reaps
  orphans; when it ends (the kernel exited, or the grader killed it) the Linux kernel kills
  every process of the namespace;
- the *kernel* starts a new session, takes its resource limits, drops every capability
  (while it is still single-threaded), gives the read-only files the libraries keep open
  (matplotlib's fonts) descriptions of its own, replaces its whole environment by the kernel
  environment, reseeds the random generators it inherited (``random`` reseeds itself at fork;
  numpy's and sympy's global generators are reseeded here), points matplotlib at its own
  config directory, initialises ``IPKernelApp`` on the connection file (binding its IPC
  sockets in the runtime directory), has the init seal that directory, and only then starts
  serving (:func:`rootlocus_grader.sandbox.launcher.run_kernel`), so no student code runs while
  the runtime directory is writable.

The zygote holds no file descriptor but its socket and the read-only files its libraries
opened, maps no memory shared and writable (so every page a kernel writes is its own copy),
and its only thread is its main thread, as a fork copies one thread only (all three are
checked when it starts). It pays the stack's first-use costs once (:func:`warm_up`: fonts,
mathtext, a figure drawn as a kernel displays it) and freezes its heap (:func:`freeze_heap`),
so that kernels inherit both copy-on-write and their garbage collector leaves the inherited
pages alone. Python's string hashing seed is the zygote's, so every kernel shares it (it orders
sets of strings; it reveals nothing about another submission).

Each of them dies with its parent (``PR_SET_PDEATHSIG``), and the zygote exits when the
grader closes its end of the socket, so nothing outlives the grader. Killing the init is
killing the whole sandbox.

Examples
--------
>>> request = SpawnRequest(mounts=(), root="/tmp/r", connection_file="/tmp/k.json",
...                        home="/home/student", tmp="/tmp", isolate=True,
...                        limits=(330, 2**31, 64, 2**26), cgroup_procs=(),
...                        kernel_arguments=("--DisplayFormatter.active_types", "text/plain"),
...                        seal=("/tmp/run",))
>>> SpawnRequest.from_json(request.to_json()) == request
True
"""

from __future__ import annotations

import argparse
import fcntl
import gc
import importlib
import json
import os
import signal
import socket
import stat
import sys
import threading
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NoReturn

PRELOAD = (
    "numpy", "numpy.linalg", "scipy", "scipy.linalg", "scipy.signal", "sympy", "control",
    "matplotlib", "matplotlib.pyplot", "matplotlib.figure", "IPython", "IPython.display",
    "IPython.core.interactiveshell", "IPython.core.completer", "ipykernel.kernelapp",
    "ipykernel.ipkernel", "ipykernel.zmqshell", "ipykernel.debugger", "sqlite3", "pdb",
    "tornado.queues", "tornado.locks", "IPython.core.pylabtools", "IPython.core.logger",
    "sympy.physics.units", "sympy.assumptions.wrapper", "sympy.sets.setexpr", "rootlocus",
    "rootlocus_grader.kernel",
)
"""Modules the zygote imports before it forks any kernel (and every submodule of
``rootlocus``, the course library). Besides the stack's top-level modules, it holds those that
a kernel would otherwise import on first use: IPython's figure printer, and what sympy
imports lazily inside ``simplify`` and ``Add`` (its units and tensor modules, about 0.3 s).
Never the ``matplotlib_inline`` package: importing it hooks figures into the shell that runs
it, so it must happen in the kernel (:func:`preload` refuses a list that imports it)."""

FONT_SIZES = ("xx-small", "x-small", "small", "medium", "large", "x-large", "xx-large",
              8.0, 9.0, 10.0, 11.0, 12.0, 14.0)
"""Font sizes whose font look-ups :func:`warm_up` caches (matplotlib's named sizes at its
default 10 pt, and the sizes figures commonly give by number)."""

INLINE_BACKEND = "module://matplotlib_inline.backend_inline"
"""The matplotlib backend an IPython kernel selects; set before matplotlib is imported."""

MESSAGE_BYTES = 65536


@dataclass(frozen=True)
class SpawnRequest:
    """What the zygote needs to start one kernel (plain data, sent as JSON).

    Attributes
    ----------
    mounts
        The sandbox's view, as ``(kind, source, target, size, inodes)`` rows of
        :func:`rootlocus_grader.sandbox.plan.sandbox_mounts`.
    root
        An empty host directory on which the sandbox's root tmpfs is mounted.
    connection_file
        The kernel's connection file (same path inside the sandbox).
    home
        The kernel's home and working directory (as the kernel sees it).
    tmp
        The kernel's temporary directory (as the kernel sees it).
    isolate
        False only with ``--sandbox none``: no namespaces, no view, no privilege drop.
    limits
        ``(cpu_seconds, memory_bytes, max_processes, file_bytes)`` rlimits of the kernel.
    cgroup_procs
        ``cgroup.procs`` files the sandbox joins before anything else (may be empty).
    kernel_arguments
        Options for ``IPKernelApp`` after ``-f CONNECTION_FILE``
        (:func:`rootlocus_grader.sandbox.plan.kernel_arguments`).
    seal
        Paths (inside the sandbox) made read-only once the kernel has bound its sockets
        (:func:`rootlocus_grader.sandbox.plan.sealed_paths`; empty when not isolated).
    """

    mounts: tuple[tuple[str, str, str, int, int], ...]
    root: str
    connection_file: str
    home: str
    tmp: str
    isolate: bool
    limits: tuple[int, int, int, int]
    cgroup_procs: tuple[str, ...]
    kernel_arguments: tuple[str, ...]
    seal: tuple[str, ...]

    def to_json(self) -> bytes:
        """The request as one JSON message."""
        return json.dumps(asdict(self)).encode()

    @classmethod
    def from_json(cls, raw: bytes) -> SpawnRequest:
        """Read a request written by :meth:`to_json`."""
        data = json.loads(raw)
        return cls(mounts=tuple(tuple(row) for row in data["mounts"]),  # type: ignore[misc]
                   root=str(data["root"]), connection_file=str(data["connection_file"]),
                   home=str(data["home"]), tmp=str(data["tmp"]), isolate=bool(data["isolate"]),
                   limits=tuple(int(x) for x in data["limits"]),  # type: ignore[arg-type]
                   cgroup_procs=tuple(str(p) for p in data["cgroup_procs"]),
                   kernel_arguments=tuple(str(a) for a in data["kernel_arguments"]),
                   seal=tuple(str(p) for p in data["seal"]))


def _send(channel: socket.socket, message: dict[str, Any], fds: Sequence[int] = ()) -> None:
    try:
        socket.send_fds(channel, [json.dumps(message).encode()], list(fds))
    except OSError:
        pass  # the grader gave up on this kernel; nothing is waiting for the message


def preload(modules: Sequence[str] = PRELOAD) -> None:
    """Import ``modules`` and every submodule of ``rootlocus``, then :func:`warm_up`.

    Raises
    ------
    RuntimeError
        When the imports pulled in ``matplotlib_inline`` (see :data:`PRELOAD`).
    """
    os.environ.setdefault("MPLBACKEND", INLINE_BACKEND)
    for name in modules:
        importlib.import_module(name)
    import pkgutil

    import rootlocus

    for info in pkgutil.walk_packages(rootlocus.__path__, "rootlocus."):   # rootlocus.plot's too
        if not info.name.endswith(".demo"):
            importlib.import_module(info.name)
    if "matplotlib_inline" in sys.modules:
        raise RuntimeError("preloading imported matplotlib_inline: kernels forked from here "
                           "would never hook the inline backend into their shell")
    warm_up()


def warm_up() -> None:
    """Pay once the first-use costs of the stack's caches, with no lasting state but those
    caches (no pyplot figure, no rcParams): matplotlib's font look-ups in every weight and
    common size and the fonts they open, mathtext's parser, a figure with constrained layout,
    legend, annotation and mathtext drawn and printed exactly as a kernel displays it
    (IPython's ``print_figure``: PNG cropped to its tight bounding box, base64), and sympy's
    LaTeX printer. (``sympy.simplify`` imports ``sympy.physics.units`` on its first call, which
    is why that is in :data:`PRELOAD`.)"""
    import sympy
    from IPython.core.pylabtools import print_figure
    from matplotlib.figure import Figure
    from matplotlib.font_manager import FontProperties, fontManager

    for weight in ("normal", "bold"):
        for style in ("normal", "italic"):
            for size in FONT_SIZES:
                fontManager.findfont(FontProperties(size=size, weight=weight, style=style))
    figure = Figure(figsize=(4, 2.5), dpi=50, layout="constrained")
    left, right = figure.subplots(1, 2)
    left.plot([0, 1], [0, 1], label=r"$\mu = -\zeta\,\omega_n$")
    left.plot([0.5], [0.5], "x", markersize=10)
    left.annotate(r"$e^{-1}$", (0.5, 0.4), xytext=(0, 6), textcoords="offset points", fontsize=8)
    left.set(xlabel=r"$\sigma$ (1/s)", ylabel=r"$\omega$ (rad/s)", title="warm-up")
    left.legend(fontsize=8)
    left.grid(True, alpha=0.3)
    right.plot([0, 1], [1, 0], linestyle="--")
    right.set_aspect("equal")
    right.set_title("two\nlines", color="tab:red")
    figure.suptitle(r"constant $\zeta$", fontsize=10)
    print_figure(figure, "png", bbox_inches="tight", base64=True)
    symbol = sympy.Symbol("s")
    sympy.latex(sympy.Matrix([[symbol / 3, sympy.sqrt(2)], [1, symbol**2]]))


def freeze_heap() -> None:
    """Collect the zygote's garbage, then move every object it holds into the collector's
    permanent generation (:func:`gc.freeze`), right after preloading: a kernel's full
    collections then never walk the preloaded heap (some 190 000 objects, 0.1 to 0.2 s of CPU
    each) nor write into its objects' headers, which would copy their pages (some 60 MB)
    into every kernel. The frozen objects are the stack's modules, which live as long as the
    kernel anyway. It comes before :func:`inherited_descriptors` is taken: garbage (a font
    object no figure holds any more) closes its file when collected, and a descriptor listed
    as inherited but closed would later be reused by a socket that the kernel's
    :func:`reopen_privately` then overwrites."""
    gc.collect()
    gc.freeze()


def inherited_descriptors(own: Sequence[int]) -> dict[int, str]:
    """File descriptors every kernel inherits besides stdio and ``own``: what the libraries
    opened while preloading (matplotlib keeps its font files open), by number -> path.

    Raises
    ------
    RuntimeError
        When one of them is not a read-only file: kernels must inherit nothing they could
        write through or talk over. (They are not closed in the kernel: the library objects
        that own them would later close a reused descriptor.)
    """
    found = {}
    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        if fd <= 2 or fd in own:
            continue
        try:
            flags = fcntl.fcntl(fd, fcntl.F_GETFL)
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue            # the descriptor of the directory listing itself
        if flags & os.O_ACCMODE != os.O_RDONLY or not target.startswith("/"):
            raise RuntimeError(f"the zygote holds descriptor {fd} ({target}, flags {flags:#o}) "
                               "after preloading; kernels would inherit it")
        found[fd] = target
    return found


_INHERITED: dict[int, str] = {}
"""The zygote's :func:`inherited_descriptors`, found once after preloading."""


def reopen_privately(descriptors: dict[int, str]) -> None:
    """Give each inherited descriptor an open file of this process's own, at the same number
    and offset: shared with the zygote, their file offsets would be shared by every kernel,
    and two kernels reading a font at once would read each other's bytes. A file the sandbox
    cannot open is replaced by ``/dev/null``.

    A descriptor closed since the zygote listed it is left alone, and so is its number if this
    process has reused it (for a socket of its own): matplotlib empties its font cache in
    every forked child, which closes the font files nothing else holds."""
    for fd, path in descriptors.items():
        try:
            held = os.fstat(fd)
        except OSError:
            continue                                  # closed since
        if not stat.S_ISREG(held.st_mode):
            continue                                  # reused for a socket or a pipe
        try:
            fresh = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
        except OSError:
            fresh = os.open(os.devnull, os.O_RDONLY | os.O_CLOEXEC)
        else:
            mine = os.fstat(fresh)
            if (mine.st_dev, mine.st_ino) != (held.st_dev, held.st_ino):
                os.close(fresh)                       # reused for another file
                continue
            os.lseek(fresh, os.lseek(fd, 0, os.SEEK_CUR), os.SEEK_SET)
        os.dup2(fresh, fd, inheritable=False)
        os.close(fresh)


def shared_writable_mappings() -> list[str]:
    """Memory the zygote maps shared and writable (its kernels would share it: there must be
    none; every other page is copied on write, so no kernel sees another's memory)."""
    with open("/proc/self/maps", encoding="utf-8") as maps:
        return [line.strip() for line in maps if line.split()[1][1] == "w"
                and line.split()[1][3] == "s"]


def threads() -> int:
    """How many threads this process has (the zygote must have one: it forks)."""
    return len(os.listdir("/proc/self/task"))


def serve(control: socket.socket) -> None:
    """Fork a kernel for every request on ``control`` until the grader closes it."""
    signal.signal(signal.SIGCHLD, signal.SIG_IGN)   # keepers are reaped by the kernel
    while True:
        try:
            raw, fds, _flags, _address = socket.recv_fds(control, MESSAGE_BYTES, 2)
        except (ConnectionResetError, InterruptedError):
            return
        if not raw:
            return
        if len(fds) != 2:
            for fd in fds:
                os.close(fd)
            continue
        channel_fd, log_fd = fds
        zygote = os.getpid()
        if os.fork() == 0:
            _keeper(control, zygote, raw, channel_fd, log_fd)
        os.close(channel_fd)
        os.close(log_fd)


def _fail(channel: socket.socket, where: str, error: BaseException) -> NoReturn:
    _send(channel, {"error": f"{where}: {type(error).__name__}: {error}"})
    os._exit(1)


def _keeper(control: socket.socket, zygote: int, raw: bytes, channel_fd: int,
            log_fd: int) -> NoReturn:
    channel = socket.socket(fileno=channel_fd)
    try:
        control.close()
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)
        from rootlocus_grader.sandbox.jail import die_with_parent, enter_namespaces

        die_with_parent()
        if os.getppid() != zygote:
            raise RuntimeError("the zygote ended while it forked this kernel")
        request = SpawnRequest.from_json(raw)
        for procs in request.cgroup_procs:
            Path(procs).write_text(f"{os.getpid()}\n")
        if request.isolate:
            enter_namespaces(os.getuid(), os.getgid())
        init = os.fork()
        if init == 0:
            _init(request, channel, log_fd)
        os.close(log_fd)
        pidfd = os.pidfd_open(init)
        _send(channel, {"pid": init}, [pidfd])
        os.close(pidfd)
        _pid, status = os.waitpid(init, 0)
        _send(channel, {"exit": os.waitstatus_to_exitcode(status)})
        os._exit(0)
    except BaseException as error:  # noqa: BLE001 - reported to the grader, then exit
        _fail(channel, "starting the sandbox", error)


def _init(request: SpawnRequest, channel: socket.socket, log_fd: int) -> NoReturn:
    try:
        from rootlocus_grader.sandbox.jail import build_view, die_with_parent, forward_signals, reap_until, serve_seal
        from rootlocus_grader.sandbox.plan import Mount

        die_with_parent()
        if request.isolate:
            mounts = [Mount(kind, source, target, size, inodes)  # type: ignore[arg-type]
                      for kind, source, target, size, inodes in request.mounts]
            build_view(mounts, request.root)
        sealer, kernel_end = (socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
                              if request.seal else (None, None))
        kernel = os.fork()
        if kernel == 0:
            if sealer is not None:
                sealer.close()
            _kernel(request, channel, log_fd, kernel_end)
        if kernel_end is not None:
            kernel_end.close()
        os.close(log_fd)
    except BaseException as error:  # noqa: BLE001 - reported to the grader, then exit
        _fail(channel, "building the sandbox", error)
    _send(channel, {"ready": True})
    channel.close()

    forward_signals(kernel)
    if sealer is not None:           # the kernel asks once its sockets are bound (or ends)
        serve_seal(sealer, request.seal)
    reap_until(kernel)


def _fresh_process_state(request: SpawnRequest) -> None:
    """Give the forked kernel the state a freshly started kernel would have."""
    import tempfile

    from rootlocus_grader.sandbox.plan import kernel_environment

    os.environ.clear()
    os.environ.update(kernel_environment(sys.executable, home=request.home, tmp=request.tmp))
    os.environ["PWD"] = request.home
    tempfile.tempdir = None
    os.chdir(request.home)
    if "numpy" in sys.modules:
        sys.modules["numpy"].random.seed()
    if "sympy.core.random" in sys.modules:
        sys.modules["sympy.core.random"].seed()
    if "matplotlib" in sys.modules:        # its config and cache directories follow the new env
        for function in (sys.modules["matplotlib"].get_configdir,
                         sys.modules["matplotlib"].get_cachedir):
            cells = dict(zip(function.__code__.co_freevars, function.__closure__ or ()))
            if "called" in cells:
                cells["called"].cell_contents = False


def _kernel(request: SpawnRequest, channel: socket.socket, log_fd: int,
            sealer: socket.socket | None) -> NoReturn:
    try:
        from rootlocus_grader.sandbox.jail import die_with_parent, drop_privileges
        from rootlocus_grader.sandbox.launcher import KernelLimits, apply_limits, run_kernel

        channel.close()
        die_with_parent()
        os.setsid()
        null = os.open("/dev/null", os.O_RDONLY)
        os.dup2(null, 0)
        os.dup2(log_fd, 1)
        os.dup2(log_fd, 2)
        os.close(log_fd)
        os.close(null)
        cpu, memory, processes, file_bytes = request.limits
        apply_limits(KernelLimits(cpu_seconds=cpu, memory_bytes=memory, max_processes=processes,
                                  file_bytes=file_bytes))
        if request.isolate:
            drop_privileges()        # before ipykernel starts threads: capabilities are per thread
        reopen_privately(_INHERITED)
        _fresh_process_state(request)
        run_kernel(["-f", request.connection_file, *request.kernel_arguments], sealer)
    except BaseException as error:  # noqa: BLE001 - its log is the grader's only news of it
        print(f"the forked kernel failed to start: {type(error).__name__}: {error}",
              file=sys.stderr, flush=True)
        os._exit(1)
    os._exit(0)


def main(argv: Sequence[str] | None = None) -> None:  # pragma: no cover - a process of its own
    """Preload, say ``ready`` (or why not) on the socket, then serve requests."""
    parser = argparse.ArgumentParser(prog="python -m rootlocus_grader.sandbox.zygote")
    parser.add_argument("--socket", type=int, required=True, help="inherited socket descriptor")
    args = parser.parse_args(argv)
    control = socket.socket(fileno=args.socket)
    if sys.path and sys.path[0] in ("", os.getcwd()):
        del sys.path[0]              # as ipykernel_launcher does: the cwd is not importable
    try:
        preload()
        freeze_heap()    # first: collecting garbage closes the font files it alone held
        _INHERITED.update(inherited_descriptors([args.socket]))
        if shared_writable_mappings():
            raise RuntimeError("the zygote maps memory shared and writable after preloading: "
                               f"{shared_writable_mappings()[:3]}")
        if threads() != 1 or threading.active_count() != 1:
            raise RuntimeError(f"the zygote has {threads()} threads after importing the course "
                               "stack and cannot fork safely")
    except BaseException as error:  # noqa: BLE001 - reported to the grader
        _send(control, {"error": f"preloading failed: {type(error).__name__}: {error}"})
        sys.exit(1)
    _send(control, {"ready": True, "pid": os.getpid()})
    serve(control)


if __name__ == "__main__":  # pragma: no cover
    main()
