"""The few Linux system calls the fork server's sandbox needs, through ``ctypes``.

Python 3.11 has no ``os.unshare``, ``mount`` or ``pivot_root``; these thin wrappers call the C
library (or ``syscall(2)`` where it has no wrapper) and turn a failure into
:class:`~rootlocus_grader.errors.SandboxSetupError` naming the call, its arguments and the
reason. Nothing here decides policy: :mod:`rootlocus_grader.sandbox.jail` does.

Examples
--------
>>> NAMESPACES == (CLONE_NEWUSER | CLONE_NEWNS | CLONE_NEWPID | CLONE_NEWNET | CLONE_NEWIPC
...                | CLONE_NEWUTS | CLONE_NEWCGROUP)
True
>>> flags = os.statvfs_result((0,) * 8 + (os.ST_RDONLY | os.ST_NOSUID | os.ST_RELATIME, 255))
>>> mount_flags_of(flags) == MS_NOSUID | MS_RELATIME
True
"""

from __future__ import annotations

import ctypes
import errno
import os
import platform

from rootlocus_grader.errors import SandboxSetupError

CLONE_NEWNS = 0x00020000
CLONE_NEWCGROUP = 0x02000000
CLONE_NEWUTS = 0x04000000
CLONE_NEWIPC = 0x08000000
CLONE_NEWUSER = 0x10000000
CLONE_NEWPID = 0x20000000
CLONE_NEWNET = 0x40000000
NAMESPACES = (CLONE_NEWUSER | CLONE_NEWNS | CLONE_NEWPID | CLONE_NEWNET | CLONE_NEWIPC
              | CLONE_NEWUTS | CLONE_NEWCGROUP)
"""Every namespace a submission gets of its own: user, mount, pid, network, IPC, UTS, cgroup."""

MS_RDONLY = 1
MS_NOSUID = 2
MS_NODEV = 4
MS_NOEXEC = 8
MS_REMOUNT = 32
MS_NOATIME = 1024
MS_NODIRATIME = 2048
MS_BIND = 4096
MS_REC = 16384
MS_SLAVE = 1 << 19
MS_RELATIME = 1 << 21
MNT_DETACH = 2


PR_SET_PDEATHSIG = 1
PR_CAPBSET_DROP = 24
PR_SET_NO_NEW_PRIVS = 38
PR_CAP_AMBIENT = 47
PR_CAP_AMBIENT_CLEAR_ALL = 4
_CAPABILITY_VERSION_3 = 0x20080522

_PIVOT_ROOT = {"x86_64": 155, "aarch64": 41}

_libc = ctypes.CDLL(None, use_errno=True)


_UNSHARE_REFUSALS = {
    errno.EPERM: ("user namespaces are refused here: typically a container's seccomp profile "
                  "(Docker's default refuses unshare), the sysctl "
                  "kernel.unprivileged_userns_clone=0, or AppArmor's "
                  "kernel.apparmor_restrict_unprivileged_userns=1"),
    errno.ENOSPC: ("no user namespace may be made: the sysctl user.max_user_namespaces is 0 "
                   "(or its limit is reached)"),
    errno.EINVAL: "this kernel was built without user namespaces",
    errno.ENOSYS: "this kernel has no unshare system call",
}


def refusal_words(number: int) -> str:
    """Why ``unshare(CLONE_NEWUSER)`` failed with errno ``number``, for a person.

    Examples
    --------
    >>> refusal_words(errno.ENOSPC).split(":")[0]
    'no user namespace may be made'
    """
    return _UNSHARE_REFUSALS.get(number, f"unshare failed with {os.strerror(number)}")


def _check(result: int, call: str) -> None:
    if result != 0:
        number = ctypes.get_errno()
        why = (f"; {refusal_words(number)}" if call.startswith("unshare")
               and number in _UNSHARE_REFUSALS else "")
        raise SandboxSetupError(f"{call} failed: {os.strerror(number)} (errno {number}){why}; "
                                "the sandbox needs unprivileged user namespaces (sysctl "
                                "user.max_user_namespaces > 0); in a container that grades one "
                                "submission use --sandbox container")


def try_unshare(flags: int) -> int:
    """``unshare(2)`` with ``flags``: 0 when it worked, else its errno (nothing raised)."""
    return 0 if _libc.unshare(ctypes.c_int(flags)) == 0 else ctypes.get_errno()


def _bytes(text: str | None) -> bytes | None:
    return None if text is None else os.fsencode(text)


def unshare(flags: int) -> None:
    """``unshare(2)``: move this process into new namespaces (``CLONE_NEW*`` flags)."""
    _check(_libc.unshare(ctypes.c_int(flags)), f"unshare({flags:#x})")


def mount(source: str | None, target: str, fstype: str | None, flags: int,
          data: str | None = None) -> None:
    """``mount(2)``."""
    _check(_libc.mount(_bytes(source), _bytes(target), _bytes(fstype), ctypes.c_ulong(flags),
                       _bytes(data)),
           f"mount({source!r}, {target!r}, {fstype!r}, {flags:#x}, {data!r})")


def umount2(target: str, flags: int) -> None:
    """``umount2(2)``."""
    _check(_libc.umount2(_bytes(target), ctypes.c_int(flags)), f"umount2({target!r})")


def pivot_root(new_root: str, put_old: str) -> None:
    """``pivot_root(2)`` (through ``syscall(2)``: the C library has no wrapper)."""
    number = _PIVOT_ROOT.get(platform.machine())
    if number is None:
        raise SandboxSetupError(f"pivot_root: unknown system call number on "
                                f"{platform.machine()}; use --backend fresh on this machine")
    _check(_libc.syscall(ctypes.c_long(number), _bytes(new_root), _bytes(put_old)),
           f"pivot_root({new_root!r}, {put_old!r})")


def sethostname(name: str) -> None:
    """``sethostname(2)`` (in a UTS namespace of its own)."""
    raw = name.encode()
    _check(_libc.sethostname(raw, ctypes.c_size_t(len(raw))), f"sethostname({name!r})")


def prctl(option: int, arg2: int = 0) -> None:
    """``prctl(2)`` with one argument."""
    _check(_libc.prctl(ctypes.c_int(option), ctypes.c_ulong(arg2), ctypes.c_ulong(0),
                       ctypes.c_ulong(0), ctypes.c_ulong(0)), f"prctl({option}, {arg2})")


class _CapHeader(ctypes.Structure):
    _fields_ = [("version", ctypes.c_uint32), ("pid", ctypes.c_int)]


class _CapData(ctypes.Structure):
    _fields_ = [("effective", ctypes.c_uint32), ("permitted", ctypes.c_uint32),
                ("inheritable", ctypes.c_uint32)]


def drop_capabilities(last_cap: int) -> None:
    """Give up every capability for good: bounding set, ambient set, then effective,
    permitted and inheritable sets; then forbid gaining privileges through ``execve``.

    Parameters
    ----------
    last_cap
        The highest capability number of the running kernel (``/proc/sys/kernel/cap_last_cap``).
    """
    for cap in range(last_cap + 1):
        prctl(PR_CAPBSET_DROP, cap)
    prctl(PR_CAP_AMBIENT, PR_CAP_AMBIENT_CLEAR_ALL)
    header = _CapHeader(_CAPABILITY_VERSION_3, 0)
    data = (_CapData * 2)()
    _check(_libc.capset(ctypes.byref(header), data), "capset(0)")
    prctl(PR_SET_NO_NEW_PRIVS, 1)


_STAT_TO_MOUNT = ((os.ST_NOSUID, MS_NOSUID), (os.ST_NODEV, MS_NODEV), (os.ST_NOEXEC, MS_NOEXEC),
                  (os.ST_NOATIME, MS_NOATIME), (os.ST_NODIRATIME, MS_NODIRATIME),
                  (os.ST_RELATIME, MS_RELATIME))


def mount_flags_of(stat: os.statvfs_result) -> int:
    """The mount flags a remount must keep (``nosuid``, ``nodev``, ``noexec``, atime flags),
    from ``statvfs`` flags: in a user namespace, a remount that would clear one is refused."""
    return sum(flag for st_flag, flag in _STAT_TO_MOUNT if stat.f_flag & st_flag)
