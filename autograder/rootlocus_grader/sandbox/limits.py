"""Hard caps on one submission's processes, memory and CPU: a cgroup (v2 or v1) per sandbox.

Resource limits set with ``setrlimit`` (see :mod:`rootlocus_grader.sandbox.launcher`) are per
process, and ``RLIMIT_NPROC`` is not enforced at all when the sandbox's user maps to root on the
host, so a fork bomb or many medium-sized processes would get past them. A cgroup counts every
process (and thread) and every page of the sandbox together, whatever they do:

- ``pids.max`` caps the tasks the sandbox may have at once (a fork bomb hits the cap, its
  ``fork`` calls fail, and the rest of the machine is untouched);
- ``memory.max`` (v2; ``memory.limit_in_bytes`` in v1) caps the memory of all of them together,
  files in its private tmpfs included; over it, the kernel's OOM killer ends a process of that
  cgroup only. In v2 ``memory.swap.max`` is 0, so the cap cannot be dodged into swap;
- ``cpu.max`` (v2 only) caps the CPU time per period, so that one submission cannot take more
  than its share of a shared machine's cores.

Two layouts are used, whichever the host has (:func:`find_parent`):

- **cgroup v2**, the unified hierarchy (current Debian, Ubuntu, Fedora). The submissions'
  cgroups are made in one directory, the *parent*: the grader's own cgroup when the grader
  may take it over (:func:`takeover`): when it is alone in it, or when that cgroup was
  delegated to it (a ``Delegate=yes`` unit, marked by systemd's ``trusted.delegate`` or
  ``user.delegate`` attribute, or, for an ordinary user, a cgroup it may write below one it may
  not). The grader then moves every other process of that cgroup (a wrapper shell, ``time``)
  into the leaf ``rootlocus-grader-others`` and itself and its children into a leaf of its
  own, ``rootlocus-grader-PID-grader``, as the "no internal processes" rule of v2 asks (and as
  ``systemd-run`` and ``runc`` do), and enables the controllers for its children. Otherwise
  the parent is the nearest cgroup above it that this user may write and that hands the
  ``memory`` and ``pids`` controllers down: for root a slice above its session, for an
  ordinary user the subtree the systemd user manager delegates to it,
  ``/sys/fs/cgroup/user.slice/user-UID.slice/user@UID.service``, when the grader runs inside it
  (a desktop terminal, ``systemd-run --user --scope``).
- **cgroup v1**, one hierarchy per controller at ``/sys/fs/cgroup/CONTROLLER``: a directory
  below the grader's own cgroup of ``pids`` and ``memory`` (root only).

The sandbox joins its cgroup before anything of the submission runs (:meth:`Cgroup.wrap` puts
a tiny shell in front of the command that writes its own pid into ``cgroup.procs`` and then
execs the command, so every child is born inside), and at the end :meth:`Cgroup.remove` kills
whatever is left in it (``cgroup.kill`` in v2) and removes it.

Where no cgroup can be made (no hierarchy with the controllers, not root and nothing
delegated) :func:`submission_cgroup` warns and yields ``None``; with ``CI=true`` in the
environment it raises :class:`~rootlocus_grader.errors.CgroupUnavailableError` instead, so CI
cannot pass without them. What then still holds is said by
:mod:`rootlocus_grader.sandbox.inforce`.

Examples
--------
>>> CgroupLimits(max_processes=64, memory_bytes=2 * 1024**3).cpu_max
'100000 100000'
>>> cgroup = Cgroup(name="rootlocus-grader-x", version=2, controllers=("pids", "memory"),
...                 directories=(Path("/cg/x"),))
>>> cgroup.wrap(["/usr/bin/bwrap", "--", "python"])[:2]
['/bin/sh', '-c']
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import signal
import time
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from rootlocus_grader.errors import CgroupUnavailableError

CGROUP_ROOT = Path("/sys/fs/cgroup")
"""Where the cgroup file systems are mounted: the v2 hierarchy itself (or, on a hybrid host,
at ``unified`` below it), the v1 hierarchies one directory per controller."""

V1_CONTROLLERS = ("pids", "memory")
"""The v1 controllers every submission's cgroup uses."""

V2_REQUIRED = ("pids", "memory")
"""The v2 controllers a submission's cgroup must have."""

V2_OPTIONAL = ("cpu",)
"""The v2 controllers a submission's cgroup uses when the parent offers them."""

PREFIX = "rootlocus-grader"
"""Name prefix of the grader's cgroups (followed by the grader's pid and a random part)."""

GRADER_LEAF = "grader"
"""Last part of the name of the leaf cgroup a v2 grader moves itself into."""

OTHERS_LEAF = f"{PREFIX}-others"
"""The leaf cgroup a v2 grader moves the other processes of a cgroup delegated to it into
(no grader pid in its name: it is never swept as a dead grader's)."""

DELEGATE_ATTRIBUTES = ("trusted.delegate", "user.delegate")
"""The extended attributes systemd sets to ``1`` on a cgroup it delegated (``Delegate=yes``)."""

MOVE_ROUNDS = 50
"""How many times a v2 grader empties its cgroup before giving up (processes in it may fork
while they are being moved)."""

CPU_PERIOD_US = 100_000
"""The period of ``cpu.max``, in microseconds."""

KILL_SECONDS = 10.0
"""How long :meth:`Cgroup.kill` keeps killing before it gives up."""

CgroupVersion = Literal[1, 2]

_JOIN = ('n=$1; shift; while [ "$n" -gt 0 ]; do echo $$ > "$1" || exit 125; shift; '
         'n=$((n - 1)); done; exec "$@"')


@dataclass(frozen=True)
class CgroupLimits:
    """The caps of one submission's cgroup.

    Attributes
    ----------
    max_processes
        ``pids.max``: tasks (processes and threads) the sandbox may have at once.
    memory_bytes
        ``memory.max`` (v1: ``memory.limit_in_bytes``): memory of the whole sandbox, tmpfs
        files included.
    cpu_cores
        ``cpu.max`` (v2 only): CPU time per period, in cores (1.0: one core's worth).

    Examples
    --------
    >>> CgroupLimits(max_processes=8, memory_bytes=2**26, cpu_cores=0.5).cpu_max
    '50000 100000'
    """

    max_processes: int
    memory_bytes: int
    cpu_cores: float = 1.0

    def __post_init__(self) -> None:
        if self.max_processes < 1 or self.memory_bytes < 1 or not self.cpu_cores > 0:
            raise ValueError(f"cgroup limits must be positive, not {self}")

    @property
    def cpu_max(self) -> str:
        """The ``cpu.max`` line of these limits: quota and period in microseconds."""
        return f"{max(1000, round(self.cpu_cores * CPU_PERIOD_US))} {CPU_PERIOD_US}"


@dataclass(frozen=True)
class Cgroup:
    """One submission's cgroup: a directory per controller (v1), or one directory (v2).

    Attributes
    ----------
    name
        The cgroup's name (the last part of each directory).
    version
        1 or 2.
    controllers
        The controllers it uses.
    directories
        v1: its directory in each controller's hierarchy, in the order of ``controllers``;
        v2: its one directory.
    """

    name: str
    version: CgroupVersion
    controllers: tuple[str, ...]
    directories: tuple[Path, ...]

    def wrap(self, argv: Sequence[str]) -> list[str]:
        """``argv`` preceded by a shell that joins this cgroup and then execs ``argv``.

        The process keeps its pid (``exec``), so whoever started it can still signal it;
        if it cannot join, it exits with status 125 before running anything.

        Examples
        --------
        >>> cgroup = Cgroup(name="g", version=1, controllers=("pids", "memory"),
        ...                 directories=(Path("/cg/pids/g"), Path("/cg/memory/g")))
        >>> cgroup.wrap(["true"])[3:]
        ['rootlocus-grader-join', '2', '/cg/pids/g/cgroup.procs', '/cg/memory/g/cgroup.procs',
         'true']
        """
        procs = self.procs_files
        return ["/bin/sh", "-c", _JOIN, "rootlocus-grader-join", str(len(procs)), *procs,
                *argv]

    @property
    def procs_files(self) -> tuple[str, ...]:
        """The ``cgroup.procs`` files a process writes its pid into to join this cgroup.

        Examples
        --------
        >>> Cgroup(name="g", version=2, controllers=("pids", "memory"),
        ...        directories=(Path("/cg/g"),)).procs_files
        ('/cg/g/cgroup.procs',)
        """
        return tuple(str(directory / "cgroup.procs") for directory in self.directories)

    def add(self, pid: int) -> None:
        """Move the process ``pid`` (not its existing children) into this cgroup."""
        for directory in self.directories:
            (directory / "cgroup.procs").write_text(f"{pid}\n")

    def processes(self) -> tuple[int, ...]:
        """The pids in this cgroup now (the union over its directories)."""
        found: set[int] = set()
        for directory in self.directories:
            found.update(_pids_in(directory))
        return tuple(sorted(found))

    def _directory(self, controller: str) -> Path | None:
        if controller not in self.controllers:
            return None
        if self.version == 2:
            return self.directories[0]
        return self.directories[self.controllers.index(controller)]

    def counter(self, controller: str, file: str, key: str) -> int:
        """A ``key value`` counter of a controller's file (``memory.events``' ``oom_kill``,
        ``pids.events``' ``max``); 0 when it is not there."""
        directory = self._directory(controller)
        if directory is None:
            return 0
        with contextlib.suppress(OSError, ValueError):
            for line in (directory / file).read_text().splitlines():
                parts = line.split()
                if len(parts) == 2 and parts[0] == key:
                    return int(parts[1])
        return 0

    def pressure(self) -> str:
        """Words on the caps the submission hit, for a student ("" when it hit none).

        Examples
        --------
        >>> Cgroup(name="gone", version=1, controllers=("pids",),
        ...        directories=(Path("/nonexistent/pids/gone"),)).pressure()
        ''
        """
        parts = []
        oom = "memory.events" if self.version == 2 else "memory.oom_control"
        if self.counter("memory", oom, "oom_kill"):
            parts.append("it used more memory than allowed, so the system ended it")
        if self.counter("pids", "pids.events", "max"):
            parts.append("it tried to start more processes than allowed")
        return "; ".join(parts)

    def kill(self, seconds: float = KILL_SECONDS) -> bool:
        """SIGKILL every process in the cgroup until none is left; True when it is empty.

        In v2 the Linux kernel does it at once through ``cgroup.kill`` (Linux 5.14 and
        later), so a process forking as fast as it can cannot slip past; the loop of
        ``kill(2)`` calls remains for older kernels and for v1.
        """
        deadline = time.monotonic() + seconds
        if self.version == 2:
            with contextlib.suppress(OSError):
                (self.directories[0] / "cgroup.kill").write_text("1\n")
        while True:
            pids = self.processes()
            if not pids:
                return True
            if time.monotonic() > deadline:
                return False
            for pid in pids:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(pid, signal.SIGKILL)
            time.sleep(0.01)

    def remove(self) -> None:
        """Kill whatever is left in the cgroup, then remove its directories.

        Raises
        ------
        CgroupUnavailableError
            When processes of the submission survive killing (the message names them).
        """
        if not self.kill():
            raise CgroupUnavailableError(
                f"processes {list(self.processes())} of cgroup {self.name} survived SIGKILL; "
                "end them by hand and remove the cgroup directories "
                f"{', '.join(map(str, self.directories))}")
        for directory in self.directories:
            for _attempt in range(200):
                try:
                    directory.rmdir()
                    break
                except FileNotFoundError:
                    break
                except OSError as error:  # EBUSY while the last tasks are being reaped
                    if error.errno != errno.EBUSY:
                        raise
                    time.sleep(0.01)


@dataclass(frozen=True)
class CgroupParent:
    """Where this grader makes its submissions' cgroups.

    Attributes
    ----------
    version
        1 or 2.
    controllers
        The controllers each submission's cgroup gets.
    directories
        v1: the parent directory in each controller's hierarchy (in the order of
        ``controllers``); v2: the one parent directory.
    move_self
        v2 only: the parent is the grader's own cgroup, which it must first empty
        (:func:`enter_grader_leaf`).
    others
        v2 only, with ``move_self``: the other processes of that cgroup when it was found,
        which go into :data:`OTHERS_LEAF`.
    """

    version: CgroupVersion
    controllers: tuple[str, ...]
    directories: tuple[Path, ...]
    move_self: bool = False
    others: tuple[int, ...] = ()

    def describe(self) -> str:
        """Where and how, in a few words.

        Examples
        --------
        >>> CgroupParent(2, ("pids", "memory", "cpu"), (Path("/sys/fs/cgroup/a.slice"),)).describe()
        'cgroup v2 below /sys/fs/cgroup/a.slice (pids, memory, cpu)'
        """
        where = ", ".join(map(str, self.directories))
        return f"cgroup v{self.version} below {where} ({', '.join(self.controllers)})"


# ----------------------------------------------------------------------------- reading the host

def own_cgroup(controller: str, proc_cgroup: str) -> str | None:
    """This process's cgroup path in a v1 ``controller`` (``""``: the v2 hierarchy), read
    from ``/proc/self/cgroup`` text.

    Examples
    --------
    >>> text = "8:pids:/\\n4:memory:/jobs/a1\\n1:cpu,cpuacct:/\\n0::/user.slice/x.scope"
    >>> own_cgroup("memory", text), own_cgroup("pids", text), own_cgroup("freezer", text)
    ('/jobs/a1', '/', None)
    >>> own_cgroup("", text)
    '/user.slice/x.scope'
    """
    for line in proc_cgroup.splitlines():
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        if (controller == "" and parts[0] == "0" and parts[1] == "") \
                or (controller and controller in parts[1].split(",")):
            return parts[2] or "/"
    return None


def cgroup2_mounts(mountinfo: str) -> tuple[Path, ...]:
    """Mount points of the cgroup v2 file system, from ``/proc/self/mountinfo`` text.

    Examples
    --------
    >>> text = ("32 23 0:29 / /sys/fs/cgroup rw - tmpfs tmpfs rw\\n"
    ...         "42 32 0:39 / /sys/fs/cgroup/unified rw,relatime - cgroup2 cgroup2 rw\\n")
    >>> cgroup2_mounts(text)
    (PosixPath('/sys/fs/cgroup/unified'),)
    """
    found = []
    for line in mountinfo.splitlines():
        fields, _sep, rest = line.partition(" - ")
        if rest.split(" ", 1)[0] == "cgroup2" and len(fields.split()) > 4:
            found.append(Path(fields.split()[4].encode().decode("unicode_escape")))
    return tuple(found)


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except OSError:
        return ""


def _pids_in(directory: Path) -> list[int]:
    return [int(word) for word in _read(directory / "cgroup.procs").split() if word.isdigit()]


def _words(path: Path) -> set[str]:
    return set(_read(path).split())


def _writable(directory: Path) -> bool:
    return all(os.access(path, os.W_OK) for path in
               (directory, directory / "cgroup.procs", directory / "cgroup.subtree_control"))


def _parent_pid(pid: int) -> int:
    text = _read(Path(f"/proc/{pid}/stat"))
    after = text.rpartition(")")[2].split()
    return int(after[1]) if len(after) > 1 else 0


def _ours(pid: int, me: int) -> bool:
    """True when ``pid`` is ``me`` or one of its descendants."""
    for _depth in range(64):
        if pid == me:
            return True
        if pid <= 1:
            return False
        pid = _parent_pid(pid)
    return False


def delegated(directory: Path) -> bool:
    """True when the cgroup ``directory`` was delegated to this user: systemd marked it
    (``trusted.delegate`` or ``user.delegate`` is ``1``), or, for an ordinary user, it may
    write it and not the cgroup above it (someone gave it that cgroup, as ``Delegate=yes``
    does, by owning it its ``cgroup.procs``, ``cgroup.threads`` and ``cgroup.subtree_control``).

    Examples
    --------
    >>> delegated(Path("/nonexistent/cgroup"))
    False
    """
    for name in DELEGATE_ATTRIBUTES:
        with contextlib.suppress(OSError):
            if os.getxattr(directory, name).strip(b"\0 \n") == b"1":
                return True
    return os.geteuid() != 0 and _writable(directory) and not _writable(directory.parent)


def takeover(own: Path, me: int) -> tuple[int, ...] | None:
    """What grader ``me`` must move out of its own v2 cgroup ``own`` to make its submissions'
    cgroups there: the pids of the other processes in it (``()`` when it is alone), or
    ``None`` when it may not take ``own`` over (it cannot write it, or others are in it and it
    was not delegated to this user: :func:`delegated`).

    Examples
    --------
    >>> takeover(Path("/nonexistent/cgroup"), os.getpid()) is None
    True
    """
    if not _writable(own):
        return None
    others = tuple(pid for pid in _pids_in(own) if not _ours(pid, me))
    if others and not delegated(own):
        return None
    return others


def grader_leaf_name(pid: int) -> str:
    """Name of the leaf cgroup grader ``pid`` moves itself into (v2).

    Examples
    --------
    >>> grader_leaf_name(42)
    'rootlocus-grader-42-grader'
    """
    return f"{PREFIX}-{pid}-{GRADER_LEAF}"


def _v2_parent(root: Path) -> CgroupParent | str:
    """The v2 parent directory of this grader's cgroups, or why there is none."""
    mounts = [m for m in cgroup2_mounts(_read(Path("/proc/self/mountinfo")))
              if m == root or root in m.parents]
    if not mounts:
        return f"no cgroup v2 hierarchy is mounted at {root}"
    mount = mounts[0]
    own_path = own_cgroup("", _read(Path("/proc/self/cgroup")))
    if own_path is None:
        return "/proc/self/cgroup names no cgroup v2 of this process"
    own = mount / own_path.lstrip("/")
    offered = _words(own / "cgroup.controllers")
    missing = [name for name in V2_REQUIRED if name not in offered]
    if missing:
        why = " (this host binds them to its cgroup v1 hierarchies)" if mount != root else ""
        return (f"the cgroup v2 hierarchy at {mount} offers no {' and no '.join(missing)} "
                f"controller to this process's cgroup {own}{why}")
    me = os.getpid()
    if own.name == grader_leaf_name(me) and _writable(own.parent):
        return _v2_found(own.parent, move_self=False)
    if own == mount:
        if _writable(own):
            return _v2_found(own, move_self=False)
    elif (others := takeover(own, me)) is not None:
        return _v2_found(own, move_self=True, others=others)
    for above in own.parents:
        if above != mount and mount not in above.parents:
            break
        if not _writable(above):
            continue
        enabled = _words(above / "cgroup.subtree_control")
        if set(V2_REQUIRED) <= enabled or (not _pids_in(above) and set(V2_REQUIRED)
                                           <= _words(above / "cgroup.controllers")):
            return _v2_found(above, move_self=False)
    why = ("holds other processes and was not delegated to" if _writable(own)
           else "may not be written by")
    return (f"this process's cgroup {own} {why} uid {os.getuid()}, and no cgroup above it is "
            "delegated to it (writable, with the memory and pids controllers)")


def _v2_found(parent: Path, *, move_self: bool, others: tuple[int, ...] = ()) -> CgroupParent:
    offered = _words(parent / "cgroup.controllers")
    controllers = V2_REQUIRED + tuple(name for name in V2_OPTIONAL if name in offered)
    return CgroupParent(version=2, controllers=controllers, directories=(parent,),
                        move_self=move_self, others=others)


def _v1_parent(root: Path) -> CgroupParent | str:
    """The v1 parent directories of this grader's cgroups, or why there are none."""
    text = _read(Path("/proc/self/cgroup"))
    if not text:
        return "/proc/self/cgroup cannot be read"
    parents = []
    for controller in V1_CONTROLLERS:
        own = own_cgroup(controller, text)
        if own is None:
            return f"the {controller!r} cgroup v1 controller is not mounted"
        parent = root / controller / own.lstrip("/")
        if not (parent / "cgroup.procs").is_file():
            return f"the {controller!r} hierarchy is not at {root / controller}"
        if not os.access(parent, os.W_OK):
            return f"{parent} is not writable (the grader must run as root to use cgroups v1)"
        parents.append(parent)
    return CgroupParent(version=1, controllers=V1_CONTROLLERS, directories=tuple(parents))


def find_parent(root: Path = CGROUP_ROOT) -> CgroupParent | str:
    """Where this grader can make its submissions' cgroups (v2 first, then v1), or why it
    cannot: the reasons for both, joined.

    Examples
    --------
    >>> print(find_parent(Path("/nonexistent")).replace("; ", ";\\n"))
    no cgroup v2 hierarchy is mounted at /nonexistent;
    the 'pids' hierarchy is not at /nonexistent/pids
    """
    unified = _v2_parent(root)
    if isinstance(unified, CgroupParent):
        return unified
    legacy = _v1_parent(root)
    if isinstance(legacy, CgroupParent):
        return legacy
    return f"{unified}; {legacy}"


def cgroup_support(root: Path = CGROUP_ROOT) -> str:
    """Empty when per-submission cgroups can be made under ``root``, else why not.

    Examples
    --------
    >>> cgroup_support(Path("/nonexistent")).startswith("no cgroup v2 hierarchy")
    True
    """
    found = find_parent(root)
    return found if isinstance(found, str) else ""


# ----------------------------------------------------------------------------- making cgroups

def enter_grader_leaf(parent: Path) -> None:
    """Empty ``parent``, this grader's own cgroup: move this grader and its descendants into
    the leaf :func:`grader_leaf_name`, and every other process into :data:`OTHERS_LEAF`
    (v2 lets a cgroup hand controllers down only when no process is in it), until none is
    left, processes forked meanwhile included.

    Raises
    ------
    OSError
        When a process cannot be moved, or ``parent`` is still not empty after
        :data:`MOVE_ROUNDS` rounds (``EBUSY``).
    """
    me = os.getpid()
    mine, others = parent / grader_leaf_name(me), parent / OTHERS_LEAF
    for _round in range(MOVE_ROUNDS):
        pids = _pids_in(parent)
        if not pids:
            return
        for pid in pids:
            leaf = mine if _ours(pid, me) else others
            leaf.mkdir(exist_ok=True)
            with contextlib.suppress(ProcessLookupError):
                (leaf / "cgroup.procs").write_text(f"{pid}\n")
    raise OSError(errno.EBUSY, f"processes {_pids_in(parent)} keep appearing in {parent}, "
                  "so it cannot hand controllers down")


def _enable(parent: Path, controllers: Sequence[str]) -> None:
    enabled = _words(parent / "cgroup.subtree_control")
    for name in controllers:
        if name not in enabled:
            (parent / "cgroup.subtree_control").write_text(f"+{name}\n")


def _create_v2(parent: CgroupParent, limits: CgroupLimits, name: str) -> Cgroup:
    above = parent.directories[0]
    if parent.move_self:
        enter_grader_leaf(above)
    _enable(above, parent.controllers)
    directory = above / name
    directory.mkdir()
    try:
        (directory / "memory.max").write_text(f"{limits.memory_bytes}\n")
        if (directory / "memory.swap.max").exists():
            (directory / "memory.swap.max").write_text("0\n")
        (directory / "pids.max").write_text(f"{limits.max_processes}\n")
        if "cpu" in parent.controllers:
            (directory / "cpu.max").write_text(f"{limits.cpu_max}\n")
    except OSError:
        with contextlib.suppress(OSError):
            directory.rmdir()
        raise
    return Cgroup(name=name, version=2, controllers=parent.controllers,
                  directories=(directory,))


def _create_v1(parent: CgroupParent, limits: CgroupLimits, name: str) -> Cgroup:
    made: list[Path] = []
    try:
        for controller, above in zip(parent.controllers, parent.directories):
            directory = above / name
            directory.mkdir()
            made.append(directory)
            if controller == "pids":
                (directory / "pids.max").write_text(f"{limits.max_processes}\n")
            else:
                (directory / "memory.limit_in_bytes").write_text(f"{limits.memory_bytes}\n")
                swap = directory / "memory.memsw.limit_in_bytes"
                if swap.exists():
                    swap.write_text(f"{limits.memory_bytes}\n")
    except OSError:
        for directory in reversed(made):
            with contextlib.suppress(OSError):
                directory.rmdir()
        raise
    return Cgroup(name=name, version=1, controllers=parent.controllers,
                  directories=tuple(made))


def create_cgroup(limits: CgroupLimits, *, root: Path = CGROUP_ROOT) -> Cgroup:
    """Make a fresh cgroup with ``limits`` where :func:`find_parent` says.

    Raises
    ------
    CgroupUnavailableError
        When there is no hierarchy this grader may use, or making the cgroup failed.
    """
    parent = find_parent(root)
    if isinstance(parent, str):
        raise CgroupUnavailableError(_unavailable(parent))
    name = f"{PREFIX}-{os.getpid()}-{secrets.token_hex(6)}"
    try:
        if parent.version == 2:
            return _create_v2(parent, limits, name)
        return _create_v1(parent, limits, name)
    except OSError as error:
        raise CgroupUnavailableError(_unavailable(f"making {name} in {parent.describe()} "
                                                  f"failed ({error})")) from None


def _unavailable(why: str) -> str:
    return (f"per-submission cgroups are unavailable: {why}. They cap a submission's processes "
            "(fork bombs), memory and CPU; on a cgroup v2 host run the grader as root, or as a "
            "user inside a delegated cgroup ('systemd-run --user --scope -p Delegate=yes "
            "rootlocus-grader ...'); on a cgroup v1 host run it as root. "
            "'rootlocus-grader doctor' says what this host offers")


def stale_cgroups(root: Path = CGROUP_ROOT) -> tuple[Cgroup, ...]:
    """The grader's cgroups (next to this grader's) whose grader process is gone.

    A grader killed in the middle of a batch (SIGKILL, power loss) cannot remove its cgroups,
    and a sandbox whose ``bwrap`` outlived it is still in one; ``Cgroup.remove()`` on each of
    these kills what is left and removes it. A cgroup whose grader pid is alive (or was reused)
    is left alone.

    Examples
    --------
    >>> stale_cgroups(Path("/nonexistent"))
    ()
    """
    parent = find_parent(root)
    if isinstance(parent, str):
        return ()
    found: dict[str, list[Path]] = {}
    for directory in parent.directories:
        for child in directory.glob(f"{PREFIX}-*-*"):
            owner = child.name.removeprefix(f"{PREFIX}-").split("-")[0]
            if owner.isdigit() and not Path(f"/proc/{owner}").exists():
                found.setdefault(child.name, []).append(child)
    # directories were found parent by parent, so each list is in the order of the controllers
    return tuple(Cgroup(name=name, version=parent.version, controllers=parent.controllers,
                        directories=tuple(dirs))
                 for name, dirs in sorted(found.items())
                 if len(dirs) == len(parent.directories))


def sweep_stale_cgroups(root: Path = CGROUP_ROOT) -> int:
    """Kill what dead graders left running and remove their cgroups; returns how many were swept.

    ``bwrap --die-with-parent`` does not end a sandbox whose grader was SIGKILLed (bwrap changes
    its credentials, which clears the parent-death signal), so each batch starts by ending the
    sandboxes of graders that are gone.

    Examples
    --------
    >>> sweep_stale_cgroups(Path("/nonexistent"))
    0
    """
    stale = stale_cgroups(root)
    for cgroup in stale:
        cgroup.remove()
    return len(stale)


_warned: set[str] = set()


@contextlib.contextmanager
def submission_cgroup(limits: CgroupLimits, *,
                      root: Path = CGROUP_ROOT) -> Iterator[Cgroup | None]:
    """A fresh cgroup for one submission, killed and removed on exit; ``None`` (with a
    warning, once per reason) where cgroups are unavailable, an error when ``CI=true``.

    Raises
    ------
    CgroupUnavailableError
        When cgroups are unavailable and the environment has ``CI=true``.

    Examples
    --------
    >>> import warnings
    >>> try:
    ...     with warnings.catch_warnings():
    ...         warnings.simplefilter("ignore")
    ...         with submission_cgroup(CgroupLimits(8, 2**26), root=Path("/nowhere")) as cgroup:
    ...             outcome = cgroup
    ... except CgroupUnavailableError:   # with CI=true
    ...     outcome = None
    >>> outcome is None
    True
    """
    why = cgroup_support(root)
    if why:
        message = _unavailable(why)
        if os.environ.get("CI", "").lower() == "true":
            raise CgroupUnavailableError(message)
        if why not in _warned:
            _warned.add(why)
            warnings.warn(message + "; grading goes on with per-process rlimits only",
                          RuntimeWarning, stacklevel=3)
        yield None
        return
    cgroup = create_cgroup(limits, root=root)
    try:
        yield cgroup
    finally:
        cgroup.remove()


__all__ = ["CGROUP_ROOT", "OTHERS_LEAF", "Cgroup", "CgroupLimits", "CgroupParent", "V1_CONTROLLERS",
           "V2_OPTIONAL", "V2_REQUIRED", "cgroup2_mounts", "cgroup_support", "create_cgroup",
           "delegated", "enter_grader_leaf", "find_parent", "grader_leaf_name", "own_cgroup",
           "stale_cgroups", "submission_cgroup", "sweep_stale_cgroups", "takeover"]
