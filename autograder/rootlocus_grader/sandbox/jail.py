"""Build one submission's sandbox from inside a forked process: namespaces, view, privileges.

The fork server's children cannot be started by bubblewrap (they are forks, not new
programs), so they build the same sandbox themselves, in three steps run by three processes
(see :mod:`rootlocus_grader.sandbox.zygote`):

1. :func:`enter_namespaces` (the *keeper*, forked from the zygote): new user, mount, pid,
   network, IPC, UTS and cgroup namespaces; the sandbox's uid/gid 1000 map to the grader's
   own, and nothing else is mapped, so no process inside can become root or gain a
   capability on the host;
2. :func:`build_view` (the sandbox's *init*, pid 1 of the new pid namespace): a tmpfs as the
   new root holding exactly the mounts of :func:`rootlocus_grader.sandbox.plan.sandbox_mounts`
   (the view the bubblewrap backend builds; here every tmpfs also gets its inode cap), a
   fresh ``/proc`` that shows only this sandbox's processes, ``pivot_root`` into it, the old
   root detached, the root itself read-only, ``/dev`` a tmpfs of
   :data:`~rootlocus_grader.sandbox.plan.DEV_BYTES`, the host name ``sandbox``;
3. :func:`drop_privileges` (the *kernel*): no capability left in any set, ``no_new_privs``,
   before the kernel starts any thread.

Once the kernel has bound its IPC sockets, and before it runs any student code, the runtime
directory is made read-only (*sealed*) in the sandbox's mount namespace: the kernel asks with
:func:`request_seal` and a process of the sandbox that still holds ``CAP_SYS_ADMIN`` of its
user namespace answers with :func:`serve_seal` (:func:`seal_readonly` does the remount). The
init answers in the fork backend, the launcher's first process under bubblewrap
(:mod:`rootlocus_grader.sandbox.launcher`). The kernel cannot seal on its own after it has
initialised: capabilities belong to threads, and by then ipykernel runs several threads
(IOPub, control, shell channel, heartbeat) that would keep them.

A fresh ``/proc`` cannot be mounted inside a bubblewrap sandbox (bubblewrap covers parts of
its ``/proc`` with read-only mounts, and the kernel refuses a new proc mount in a namespace
where an existing one is partly hidden), so the zygote runs on the grader's side and every
child builds its whole sandbox on its own.

Examples
--------
>>> from rootlocus_grader.sandbox.plan import Mount
>>> inside("/tmp/rlg-1/root", Mount("tmpfs", "", "/home/student"))
'/tmp/rlg-1/root/home/student'
>>> tmpfs_options(Mount("tmpfs", "", "/home/student", size=4096, inodes=64))
'mode=0755,size=4096,nr_inodes=64'
"""

from __future__ import annotations

import os
import signal
import socket
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from rootlocus_grader.sandbox import linux
from rootlocus_grader.errors import SandboxSetupError
from rootlocus_grader.sandbox.plan import (
    DEV_BYTES,
    DEV_INODES,
    IPC_LIMITS,
    SANDBOX_GID,
    SANDBOX_HOSTNAME,
    SANDBOX_UID,
    TMPFS_MODE,
    Mount,
)

OLD_ROOT = ".old-root"
DEVICES = ("null", "zero", "full", "random", "urandom", "tty")
DEV_LINKS = {"fd": "/proc/self/fd", "stdin": "/proc/self/fd/0", "stdout": "/proc/self/fd/1",
             "stderr": "/proc/self/fd/2", "ptmx": "pts/ptmx"}
PROC_COVERED = ("sys", "sysrq-trigger", "irq", "bus")
"""Parts of ``/proc`` made read-only in the sandbox (as bubblewrap does)."""

SEAL_REQUEST = b"seal"
SEALED = b"sealed"
SEAL_SECONDS = 30.0
"""How long a kernel waits for its runtime directory to be sealed."""

_BIND_FLAGS = linux.MS_BIND | linux.MS_REC | linux.MS_NOSUID | linux.MS_NODEV


def inside(root: str, mount: Mount) -> str:
    """Where ``mount``'s target is while the new root is being built at ``root``."""
    return os.path.join(root, mount.target.lstrip("/"))


def enter_namespaces(outer_uid: int, outer_gid: int) -> None:
    """Move this process into new namespaces where it is uid/gid 1000 (mapped to the grader's
    ``outer_uid``/``outer_gid``, the only ids mapped); its next child is pid 1 of the new pid
    namespace."""
    linux.unshare(linux.NAMESPACES)
    for name, text in (("setgroups", "deny"), ("uid_map", f"{SANDBOX_UID} {outer_uid} 1\n"),
                       ("gid_map", f"{SANDBOX_GID} {outer_gid} 1\n")):
        try:
            Path(f"/proc/self/{name}").write_text(text)
        except OSError as error:
            raise SandboxSetupError(f"writing /proc/self/{name} failed ({error.strerror}); "
                                    "use --backend fresh on this machine") from None
    limit_ipc()


def limit_ipc() -> None:
    """Give this process's (new) IPC namespace the caps of
    :data:`~rootlocus_grader.sandbox.plan.IPC_LIMITS`. Kernels older than 5.19 let only the
    host's root change them; there they are left as they are (the memory cgroup, where there
    is one, still counts every segment)."""
    for name, value in IPC_LIMITS:
        try:
            Path(f"/proc/sys/{name}").write_text(f"{value}\n")
        except PermissionError:
            return


def _remount_readonly(path: str) -> None:
    """Make the bind mount at ``path``, and every mount below it, read-only."""
    below = [point for point in _mount_points() if point == path or point.startswith(path + "/")]
    for point in below:
        flags = linux.mount_flags_of(os.statvfs(point))
        linux.mount(None, point, None, linux.MS_REMOUNT | linux.MS_BIND | linux.MS_RDONLY
                    | linux.MS_NOSUID | linux.MS_NODEV | flags)


def _mount_points() -> list[str]:
    points = []
    with open("/proc/self/mountinfo", encoding="utf-8") as handle:
        for line in handle:
            field = line.split()[4]
            points.append(field.encode().decode("unicode_escape"))
    return points


def _make_target(target: str, source: str) -> None:
    if os.path.isdir(source):
        os.makedirs(target, exist_ok=True)
    else:
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with open(target, "a", encoding="utf-8"):
            pass


def _bind(mount: Mount, target: str) -> None:
    if not os.path.exists(mount.source):
        if mount.kind == "ro-bind-try":
            return
        raise SandboxSetupError(f"the sandbox needs {mount.source!r}, which does not exist")
    _make_target(target, mount.source)
    linux.mount(mount.source, target, None, _BIND_FLAGS)
    if mount.kind != "bind":
        _remount_readonly(target)


def _proc(target: str) -> None:
    os.makedirs(target, exist_ok=True)
    linux.mount("proc", target, "proc", linux.MS_NOSUID | linux.MS_NODEV | linux.MS_NOEXEC)
    for name in PROC_COVERED:
        path = os.path.join(target, name)
        if os.path.exists(path):
            linux.mount(path, path, None, _BIND_FLAGS)
            _remount_readonly(path)


def _dev(target: str) -> None:
    os.makedirs(target, exist_ok=True)
    linux.mount("tmpfs", target, "tmpfs", linux.MS_NOSUID | linux.MS_NODEV,
                tmpfs_options(Mount("tmpfs", "", "/dev", size=DEV_BYTES, inodes=DEV_INODES)))
    for name in DEVICES:
        node = os.path.join(target, name)
        with open(node, "a", encoding="utf-8"):
            pass
        linux.mount(f"/dev/{name}", node, None, linux.MS_BIND | linux.MS_NOSUID)
    os.mkdir(os.path.join(target, "shm"), 0o1777)
    os.chmod(os.path.join(target, "shm"), 0o1777)
    os.mkdir(os.path.join(target, "pts"))
    linux.mount("devpts", os.path.join(target, "pts"), "devpts",
                linux.MS_NOSUID | linux.MS_NOEXEC, "newinstance,ptmxmode=0666,mode=620")
    for name, text in DEV_LINKS.items():
        os.symlink(text, os.path.join(target, name))


def tmpfs_options(mount: Mount) -> str:
    """The ``mount(2)`` data of a tmpfs: its mode, size cap and inode cap."""
    options = [f"mode={TMPFS_MODE:04o}"]
    if mount.size:
        options.append(f"size={mount.size}")
    if mount.inodes:
        options.append(f"nr_inodes={mount.inodes}")
    return ",".join(options)


def _apply(mount: Mount, root: str) -> None:
    target = inside(root, mount)
    if mount.kind in ("bind", "ro-bind", "ro-bind-try"):
        _bind(mount, target)
    elif mount.kind == "symlink":
        os.makedirs(os.path.dirname(target), exist_ok=True)
        os.symlink(mount.source, target)
    elif mount.kind == "proc":
        _proc(target)
    elif mount.kind == "dev":
        _dev(target)
    elif mount.kind == "tmpfs":
        os.makedirs(target, exist_ok=True)
        linux.mount("tmpfs", target, "tmpfs", linux.MS_NOSUID | linux.MS_NODEV,
                    tmpfs_options(mount))
    else:
        raise SandboxSetupError(f"unknown kind of sandbox mount {mount.kind!r}")


def build_view(mounts: Sequence[Mount], root: str) -> None:
    """Make ``mounts`` this process's whole file system view, on a tmpfs mounted at ``root``
    (an empty host directory), then ``pivot_root`` into it and detach the host's root.

    Must run as pid 1 of the new pid namespace (the fresh ``/proc`` belongs to the pid
    namespace of the process that mounts it).
    """
    linux.mount(None, "/", None, linux.MS_SLAVE | linux.MS_REC)
    linux.mount("tmpfs", root, "tmpfs", linux.MS_NOSUID | linux.MS_NODEV, "mode=0755")
    for mount in mounts:
        _apply(mount, root)
    os.mkdir(os.path.join(root, OLD_ROOT))
    linux.pivot_root(root, os.path.join(root, OLD_ROOT))
    os.chdir("/")
    linux.umount2("/" + OLD_ROOT, linux.MNT_DETACH)
    os.rmdir("/" + OLD_ROOT)
    linux.mount(None, "/", None, linux.MS_REMOUNT | linux.MS_BIND | linux.MS_RDONLY
                | linux.MS_NOSUID | linux.MS_NODEV)
    linux.sethostname(SANDBOX_HOSTNAME)


def die_with_parent() -> None:
    """Have this process killed when the process that forked it ends."""
    linux.prctl(linux.PR_SET_PDEATHSIG, signal.SIGKILL)


def drop_privileges() -> None:
    """Give up every capability this process holds in its user namespace, for good."""
    last = int(Path("/proc/sys/kernel/cap_last_cap").read_text())
    linux.drop_capabilities(last)


def own_mount_namespace() -> None:
    """Move this process into a mount namespace of its own, owned by its user namespace.

    Under bubblewrap the sandbox's mount namespace belongs to an outer user namespace
    (``bwrap`` nests the sandbox's user namespace inside the one it built the view in), so
    even with ``CAP_SYS_ADMIN`` the sandbox cannot remount anything in it; in a mount
    namespace of its own it can (the mounts it inherits are locked: they can be made
    read-only but not removed, nor their ``nosuid``/``nodev`` flags cleared).

    Raises
    ------
    SandboxSetupError
        When this process lacks ``CAP_SYS_ADMIN`` in its user namespace.
    """
    try:
        linux.unshare(linux.CLONE_NEWNS)
    except SandboxSetupError as error:
        reason = str(error).split(";")[0]
        raise SandboxSetupError(f"the sandbox cannot make a mount namespace of its own ({reason})"
                                "; bwrap must give it CAP_SYS_ADMIN (--cap-add CAP_SYS_ADMIN)") \
            from None


def seal_readonly(paths: Sequence[str]) -> None:
    """Make the mounts at ``paths`` (and every mount below them) read-only in this mount
    namespace; needs ``CAP_SYS_ADMIN`` of the user namespace that owns it."""
    for path in paths:
        _remount_readonly(path)


def serve_seal(channel: socket.socket, paths: Sequence[str]) -> bool:
    """Wait for the kernel's :func:`request_seal` on ``channel``, seal ``paths`` and answer.

    Returns
    -------
    bool
        True when the paths were sealed; False when the kernel ended without asking or the
        remount failed (the kernel is then told why, and does not start).
    """
    try:
        request = channel.recv(len(SEAL_REQUEST) + 1)
    except OSError:
        request = b""
    if request != SEAL_REQUEST:
        channel.close()
        return False
    try:
        seal_readonly(paths)
        reply = SEALED
    except (SandboxSetupError, OSError) as error:
        reply = f"{type(error).__name__}: {error}".encode()
    try:
        channel.send(reply)
    except OSError:
        pass  # the kernel is gone; it has nothing left to start
    channel.close()
    return reply == SEALED


def request_seal(channel: socket.socket, timeout: float = SEAL_SECONDS) -> None:
    """Ask the sandbox's sealer (:func:`serve_seal`) to make the runtime directory read-only,
    and wait until it has.

    Raises
    ------
    SandboxSetupError
        When it could not (the message carries its reason) or did not answer in time.
    """
    channel.settimeout(timeout)
    try:
        channel.send(SEAL_REQUEST)
        reply = channel.recv(4096)
    except OSError as error:
        reply = f"no answer ({error})".encode()
    finally:
        channel.close()
    if reply != SEALED:
        raise SandboxSetupError(
            "the sandbox could not make the kernel's runtime directory read-only ("
            f"{reply.decode(errors='replace') or 'no answer'}); the sandbox needs "
            "CAP_SYS_ADMIN in its own user namespace (bubblewrap run with --cap-add by root or "
            "by a user allowed unprivileged user namespaces)")


INIT_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1,
                signal.SIGUSR2)
"""Signals a sandbox's init passes on to its kernel (the grader interrupts and stops it so)."""


def forward_signals(kernel: int) -> None:
    """Have this process (a sandbox's init) pass :data:`INIT_SIGNALS` on to ``kernel``."""

    def forward(signum: int, _frame: object) -> None:
        try:
            os.kill(kernel, signum)
        except ProcessLookupError:
            pass

    for signum in INIT_SIGNALS:
        signal.signal(signum, forward)


def reap_until(kernel: int) -> NoReturn:
    """Reap orphans until ``kernel`` has ended, then exit with its status (as pid 1 of the
    sandbox's pid namespace, whose every process then ends with it)."""
    while True:
        try:
            pid, status = os.waitpid(-1, 0)
        except ChildProcessError:
            os._exit(0)
        if pid == kernel:
            os._exit(max(0, os.waitstatus_to_exitcode(status)) & 0xFF)
