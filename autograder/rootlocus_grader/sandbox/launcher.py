"""Start an IPython kernel under resource limits, its runtime directory sealed before it runs.

The grader launches every fresh student kernel through this module (inside the bubblewrap
sandbox when there is one), so that a submission cannot use more CPU time, memory, processes
or file size than the instructor allowed::

    python -m rootlocus_grader.sandbox.launcher --cpu-seconds 330 --memory-mb 2048 \\
        --max-processes 64 --file-mb 100 --seal /tmp/rlg-x/run -- -f /tmp/rlg-x/run/k.json

It sets the rlimits, then starts ``IPKernelApp`` in this same process (as
``ipykernel_launcher`` would). With ``--seal`` (in the sandbox, where bubblewrap runs it as
pid 1 with ``CAP_SYS_ADMIN`` and ``CAP_SETPCAP`` of the sandbox's user namespace) it first
moves into a mount namespace of its own (:func:`rootlocus_grader.sandbox.jail.own_mount_namespace`;
no process is left in bubblewrap's, whose runtime directory stays writable) and forks:

- the first process, the sandbox's init, keeps the capabilities until it has sealed, then
  gives them up, forwards signals to the kernel and reaps orphans until the kernel ends
  (its pid namespace, and every process in it, ends with it);
- the second gives up every capability (:func:`rootlocus_grader.sandbox.jail.drop_privileges`)
  while it is still single-threaded and becomes the kernel: it initialises (binding its IPC
  sockets in the runtime directory; ipykernel also rewrites the connection file there if
  it lacks anything), waits until every
  socket is bound, asks the init to make the runtime directory read-only, and only then
  starts serving, so no student code ever runs while it is writable.

Without ``--seal`` (``--sandbox none``) nothing is sealed and the kernel runs in the
launcher's own process.

:func:`run_kernel` is shared with the fork server's kernels (:mod:`rootlocus_grader.sandbox.zygote`),
whose sealer is the sandbox's init.

Examples
--------
>>> launch = parse_arguments(["--cpu-seconds", "5", "--memory-mb", "512", "--max-processes",
...                           "8", "--file-mb", "10", "--seal", "/r", "--", "-f", "k.json"])
>>> launch.limits.memory_bytes, launch.seal, launch.kernel_arguments
(536870912, ('/r',), ('-f', 'k.json'))
"""

from __future__ import annotations

import argparse
import os
import resource
import socket
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

BIND_SECONDS = 30.0
"""How long a kernel waits for its IPC sockets to be bound before it asks to be sealed."""

BIND_POLL_SECONDS = 0.002


@dataclass(frozen=True)
class KernelLimits:
    """Resource limits of one kernel process and everything it starts.

    Attributes
    ----------
    cpu_seconds
        RLIMIT_CPU: CPU time of each process, in seconds.
    memory_bytes
        RLIMIT_AS: address space of each process, in bytes.
    max_processes
        RLIMIT_NPROC: processes of the kernel's user (not enforced by Linux for uid 0).
    file_bytes
        RLIMIT_FSIZE: largest file a process may write, in bytes.
    """

    cpu_seconds: int
    memory_bytes: int
    max_processes: int
    file_bytes: int


@dataclass(frozen=True)
class Launch:
    """What the launcher's command line asks for.

    Attributes
    ----------
    limits
        The kernel's rlimits.
    seal
        Paths made read-only once the kernel has bound its sockets (empty: none).
    kernel_arguments
        Arguments for ``IPKernelApp`` (for example ``-f CONNECTION_FILE``).
    user
        ``(uid, gid)`` to switch to once the limits are set (``None``: stay).
    """

    limits: KernelLimits
    seal: tuple[str, ...]
    kernel_arguments: tuple[str, ...]
    user: tuple[int, int] | None = None


def parse_arguments(argv: list[str]) -> Launch:
    """Read the limits, the paths to seal and the kernel's arguments from a command line.

    Parameters
    ----------
    argv
        The arguments after the module name; ipykernel's own arguments follow ``--``.

    Returns
    -------
    Launch

    Examples
    --------
    >>> launch = parse_arguments(["--cpu-seconds", "1", "--memory-mb", "1", "--max-processes",
    ...                           "1", "--file-mb", "1"])
    >>> launch.limits.cpu_seconds, launch.seal
    (1, ())
    """
    parser = argparse.ArgumentParser(prog="python -m rootlocus_grader.sandbox.launcher")
    parser.add_argument("--cpu-seconds", type=int, required=True)
    parser.add_argument("--memory-mb", type=int, required=True)
    parser.add_argument("--max-processes", type=int, required=True)
    parser.add_argument("--file-mb", type=int, required=True)
    parser.add_argument("--seal", action="append", default=[], metavar="PATH")
    parser.add_argument("--user", default=None, metavar="UID:GID")
    parser.add_argument("kernel_arguments", nargs="*")
    args = parser.parse_args(argv)
    mega = 1024 * 1024
    limits = KernelLimits(cpu_seconds=args.cpu_seconds, memory_bytes=args.memory_mb * mega,
                          max_processes=args.max_processes, file_bytes=args.file_mb * mega)
    user = None
    if args.user is not None:
        uid, _sep, gid = args.user.partition(":")
        user = (int(uid), int(gid or uid))
    return Launch(limits=limits, seal=tuple(args.seal),
                  kernel_arguments=tuple(args.kernel_arguments), user=user)


def become(user: tuple[int, int]) -> None:
    """Switch this process, for good, to ``user`` (uid, gid) with no supplementary groups."""
    uid, gid = user
    os.setgroups([])
    os.setgid(gid)
    os.setuid(uid)


def apply_limits(limits: KernelLimits) -> None:
    """Lower this process's rlimits (soft and hard) to ``limits``; children inherit them."""
    for which, value in (
        (resource.RLIMIT_CPU, limits.cpu_seconds),
        (resource.RLIMIT_AS, limits.memory_bytes),
        (resource.RLIMIT_NPROC, limits.max_processes),
        (resource.RLIMIT_FSIZE, limits.file_bytes),
        (resource.RLIMIT_CORE, 0),
    ):
        _soft, hard = resource.getrlimit(which)
        bounded = value if hard == resource.RLIM_INFINITY else min(value, hard)
        resource.setrlimit(which, (bounded, bounded))


def socket_files(app: Any) -> tuple[Path, ...]:
    """The IPC socket files an initialised ``IPKernelApp`` binds (none over TCP).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> app = SimpleNamespace(transport="ipc", ip="/r/k", shell_port=1, iopub_port=2,
    ...                       stdin_port=3, control_port=4, hb_port=5)
    >>> [path.name for path in socket_files(app)]
    ['k-1', 'k-2', 'k-3', 'k-4', 'k-5']
    """
    if app.transport != "ipc":
        return ()
    ports = (app.shell_port, app.iopub_port, app.stdin_port, app.control_port, app.hb_port)
    return tuple(Path(f"{app.ip}-{port}") for port in ports)


def _wait_until_bound(app: Any, timeout: float = BIND_SECONDS) -> None:
    """Wait until every socket of ``app`` is bound (the heartbeat binds in its own thread)."""
    from rootlocus_grader.errors import SandboxSetupError

    deadline = time.monotonic() + timeout
    files = socket_files(app)
    while not all(path.exists() for path in files):
        if time.monotonic() > deadline:
            missing = [str(path) for path in files if not path.exists()]
            raise SandboxSetupError(f"the kernel did not bind its sockets {missing} within "
                                    f"{timeout:g} s")
        time.sleep(BIND_POLL_SECONDS)


def run_kernel(kernel_arguments: Sequence[str], sealer: socket.socket | None) -> None:
    """Initialise ``IPKernelApp`` with ``kernel_arguments``; if ``sealer`` is given, have the
    runtime directory sealed through it (:func:`rootlocus_grader.sandbox.jail.request_seal`) once
    every socket is bound; then serve until the kernel ends.

    Raises
    ------
    SandboxSetupError
        When the sockets are not bound in time or the sealer could not seal.
    """
    import ipykernel
    from ipykernel.kernelapp import IPKernelApp

    launcher = Path(ipykernel.__file__).resolve().parent.parent / "ipykernel_launcher.py"
    sys.argv = [str(launcher), *kernel_arguments]       # what a fresh kernel's sys.argv says
    app = IPKernelApp.instance()
    app.initialize(list(kernel_arguments))
    if sealer is not None:
        from rootlocus_grader.sandbox.jail import request_seal

        _wait_until_bound(app)
        request_seal(sealer)
    app.start()


def _sealer(channel: socket.socket, paths: Sequence[str], kernel: int) -> NoReturn:
    """The sandbox's init: seal ``paths`` when the kernel asks, give up every capability,
    forward signals to the kernel, reap orphans, and exit with the kernel's status."""
    from rootlocus_grader.sandbox.jail import drop_privileges, forward_signals, reap_until, serve_seal

    forward_signals(kernel)
    serve_seal(channel, paths)
    drop_privileges()
    reap_until(kernel)


def _split_sealer(paths: Sequence[str]) -> socket.socket:
    """Fork the sealer (:func:`_sealer`, which never returns); in the kernel, drop every
    capability and return the channel to the sealer."""
    from rootlocus_grader.errors import SandboxSetupError
    from rootlocus_grader.sandbox.jail import die_with_parent, drop_privileges, own_mount_namespace

    own_mount_namespace()
    ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    kernel = os.fork()
    if kernel != 0:
        theirs.close()
        _sealer(ours, paths, kernel)
    ours.close()
    die_with_parent()
    try:
        drop_privileges()
    except SandboxSetupError as error:
        reason = str(error).split(";")[0]
        raise SandboxSetupError(f"the kernel could not give up its capabilities ({reason}); "
                                "bwrap must give the sandbox CAP_SETPCAP") from None
    return theirs


def main(argv: list[str]) -> None:  # pragma: no cover - becomes the kernel
    """Apply the limits given on the command line, split off the sealer if asked to seal,
    then run the kernel."""
    launch = parse_arguments(argv)
    apply_limits(launch.limits)
    if launch.user is not None:   # the grader wrote the connection file for itself alone
        arguments = list(launch.kernel_arguments)
        if "-f" in arguments[:-1]:
            os.chown(arguments[arguments.index("-f") + 1], *launch.user)
        become(launch.user)
    if sys.path and sys.path[0] in ("", os.getcwd()):
        del sys.path[0]              # as ipykernel_launcher does: the cwd is not importable
    from rootlocus_grader.errors import SandboxSetupError

    try:
        sealer = _split_sealer(launch.seal) if launch.seal else None
        run_kernel(launch.kernel_arguments, sealer)
    except SandboxSetupError as error:   # its log is the grader's only news of it
        print(f"the kernel did not start: {error}", file=sys.stderr, flush=True)
        sys.exit(1)


if __name__ == "__main__":  # pragma: no cover
    main(sys.argv[1:])
