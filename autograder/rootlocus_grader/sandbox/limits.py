"""Hard caps on one submission's processes and memory: a cgroup (v1) per sandbox.

Resource limits set with ``setrlimit`` (see :mod:`rootlocus_grader.sandbox.launcher`) are per process,
and ``RLIMIT_NPROC`` is not enforced at all when the sandbox's user maps to root on the host,
so a fork bomb or many medium-sized processes would get past them. A cgroup counts every
process (and thread) and every page of the sandbox together, whatever they do:

- ``pids.max`` caps the tasks the sandbox may have at once (a fork bomb hits the cap, its
  ``fork`` calls fail, and the rest of the machine is untouched);
- ``memory.limit_in_bytes`` caps the memory of all of them together, files in its private
  tmpfs included; over it, the kernel's OOM killer ends a process of that cgroup only.

The cgroup is made below the grader's own cgroup of each controller (so the grader's own
limits still apply above it), the sandbox joins it before anything of the submission runs
(:meth:`Cgroup.wrap` puts a tiny shell in front of the command that writes its own pid into
``cgroup.procs`` and then execs the command, so every child is born inside), and at the end
:meth:`Cgroup.remove` kills whatever is left in it and removes it.

Where cgroups are not available (no v1 hierarchy, not root) :func:`submission_cgroup`
warns and yields ``None``; with ``CI=true`` in the environment it raises
:class:`~rootlocus_grader.errors.CgroupUnavailableError` instead, so CI cannot pass without them.

Examples
--------
>>> CgroupLimits(max_processes=64, memory_bytes=2 * 1024**3).memory_bytes
2147483648
>>> cgroup = Cgroup(name="rootlocus-grader-x", controllers=("pids",),
...                 directories=(Path("/cg/pids/x"),))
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

from rootlocus_grader.errors import CgroupUnavailableError

CGROUP_ROOT = Path("/sys/fs/cgroup")
"""Where the cgroup v1 hierarchies are mounted, one directory per controller."""

CONTROLLERS = ("pids", "memory")
"""The controllers every submission's cgroup uses."""

PREFIX = "rootlocus-grader"
"""Name prefix of the grader's cgroups (followed by the grader's pid and a random part)."""

KILL_SECONDS = 10.0
"""How long :meth:`Cgroup.kill` keeps killing before it gives up."""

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
        ``memory.limit_in_bytes``: memory of the whole sandbox, tmpfs files included.
    """

    max_processes: int
    memory_bytes: int

    def __post_init__(self) -> None:
        if self.max_processes < 1 or self.memory_bytes < 1:
            raise ValueError(f"cgroup limits must be positive, not {self}")


@dataclass(frozen=True)
class Cgroup:
    """One submission's cgroup: a directory per controller.

    Attributes
    ----------
    name
        The cgroup's name (the last part of each directory).
    controllers
        The controllers it uses.
    directories
        Its directory in each controller's hierarchy, in the order of ``controllers``.
    """

    name: str
    controllers: tuple[str, ...]
    directories: tuple[Path, ...]

    def wrap(self, argv: Sequence[str]) -> list[str]:
        """``argv`` preceded by a shell that joins this cgroup and then execs ``argv``.

        The process keeps its pid (``exec``), so whoever started it can still signal it;
        if it cannot join, it exits with status 125 before running anything.

        Examples
        --------
        >>> cgroup = Cgroup(name="g", controllers=("pids", "memory"),
        ...                 directories=(Path("/cg/pids/g"), Path("/cg/memory/g")))
        >>> cgroup.wrap(["true"])[3:]
        ['rootlocus-grader-join', '2', '/cg/pids/g/cgroup.procs', '/cg/memory/g/cgroup.procs', 'true']
        """
        procs = self.procs_files
        return ["/bin/sh", "-c", _JOIN, "rootlocus-grader-join", str(len(procs)), *procs,
                *argv]

    @property
    def procs_files(self) -> tuple[str, ...]:
        """The ``cgroup.procs`` files a process writes its pid into to join this cgroup.

        Examples
        --------
        >>> Cgroup(name="g", controllers=("pids",), directories=(Path("/cg/pids/g"),)).procs_files
        ('/cg/pids/g/cgroup.procs',)
        """
        return tuple(str(directory / "cgroup.procs") for directory in self.directories)

    def add(self, pid: int) -> None:
        """Move the process ``pid`` (not its existing children) into this cgroup."""
        for directory in self.directories:
            (directory / "cgroup.procs").write_text(f"{pid}\n")

    def processes(self) -> tuple[int, ...]:
        """The pids in this cgroup now (the union over its controllers)."""
        found: set[int] = set()
        for directory in self.directories:
            with contextlib.suppress(FileNotFoundError):
                found.update(int(line) for line in
                             (directory / "cgroup.procs").read_text().split() if line.strip())
        return tuple(sorted(found))

    def counter(self, controller: str, file: str, key: str) -> int:
        """A ``key value`` counter of a controller's file (``memory.oom_control``'s
        ``oom_kill``, ``pids.events``' ``max``); 0 when it is not there."""
        for name, directory in zip(self.controllers, self.directories):
            if name != controller:
                continue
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
        >>> Cgroup(name="gone", controllers=("pids",),
        ...        directories=(Path("/nonexistent/pids/gone"),)).pressure()
        ''
        """
        parts = []
        if self.counter("memory", "memory.oom_control", "oom_kill"):
            parts.append("it used more memory than allowed, so the system ended it")
        if self.counter("pids", "pids.events", "max"):
            parts.append("it tried to start more processes than allowed")
        return "; ".join(parts)

    def kill(self, seconds: float = KILL_SECONDS) -> bool:
        """SIGKILL every process in the cgroup until none is left; True when it is empty."""
        deadline = time.monotonic() + seconds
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


def own_cgroup(controller: str, proc_cgroup: str) -> str | None:
    """This process's cgroup path in a v1 ``controller``, read from ``/proc/self/cgroup`` text.

    Examples
    --------
    >>> text = "8:pids:/\\n4:memory:/jobs/a1\\n1:cpu,cpuacct:/\\n0::/"
    >>> own_cgroup("memory", text), own_cgroup("pids", text), own_cgroup("freezer", text)
    ('/jobs/a1', '/', None)
    """
    for line in proc_cgroup.splitlines():
        parts = line.split(":", 2)
        if len(parts) == 3 and controller in parts[1].split(","):
            return parts[2] or "/"
    return None


def _parents(root: Path) -> dict[str, Path] | str:
    """Controller -> the directory to create cgroups in, or why there is none."""
    try:
        text = Path("/proc/self/cgroup").read_text()
    except OSError as error:
        return f"/proc/self/cgroup cannot be read ({error.strerror})"
    parents = {}
    for controller in CONTROLLERS:
        own = own_cgroup(controller, text)
        if own is None:
            return f"the {controller!r} cgroup v1 controller is not mounted"
        parent = root / controller / own.lstrip("/")
        if not (parent / "cgroup.procs").is_file():
            return f"the {controller!r} hierarchy is not at {root / controller}"
        if not os.access(parent, os.W_OK):
            return f"{parent} is not writable (the grader must run as root to use cgroups)"
        parents[controller] = parent
    return parents


def cgroup_support(root: Path = CGROUP_ROOT) -> str:
    """Empty when per-submission cgroups can be made under ``root``, else why not.

    Examples
    --------
    >>> cgroup_support(Path("/nonexistent"))
    "the 'pids' hierarchy is not at /nonexistent/pids"
    """
    found = _parents(root)
    return found if isinstance(found, str) else ""


def create_cgroup(limits: CgroupLimits, *, root: Path = CGROUP_ROOT) -> Cgroup:
    """Make a fresh cgroup with ``limits`` below the grader's own cgroup of each controller.

    Raises
    ------
    CgroupUnavailableError
        When the hierarchies are missing or not writable.
    """
    parents = _parents(root)
    if isinstance(parents, str):
        raise CgroupUnavailableError(_unavailable(parents))
    name = f"{PREFIX}-{os.getpid()}-{secrets.token_hex(6)}"
    made: list[Path] = []
    try:
        for controller in CONTROLLERS:
            directory = parents[controller] / name
            directory.mkdir()
            made.append(directory)
            if controller == "pids":
                (directory / "pids.max").write_text(f"{limits.max_processes}\n")
            else:
                (directory / "memory.limit_in_bytes").write_text(f"{limits.memory_bytes}\n")
                swap = directory / "memory.memsw.limit_in_bytes"
                if swap.exists():
                    swap.write_text(f"{limits.memory_bytes}\n")
    except OSError as error:
        for directory in reversed(made):
            with contextlib.suppress(OSError):
                directory.rmdir()
        raise CgroupUnavailableError(_unavailable(f"making {name} failed ({error})")) from None
    return Cgroup(name=name, controllers=CONTROLLERS, directories=tuple(made))


def _unavailable(why: str) -> str:
    return (f"per-submission cgroups are unavailable: {why}. They cap a submission's processes "
            "(fork bombs) and memory; run the grader as root on a machine with the cgroup v1 "
            "'pids' and 'memory' hierarchies mounted at /sys/fs/cgroup")


def stale_cgroups(root: Path = CGROUP_ROOT) -> tuple[Cgroup, ...]:
    """The grader's cgroups (below this process's own cgroups) whose grader process is gone.

    A grader killed in the middle of a batch (SIGKILL, power loss) cannot remove its cgroups,
    and a sandbox whose ``bwrap`` outlived it is still in one; ``Cgroup.remove()`` on each of
    these kills what is left and removes it. A cgroup whose grader pid is alive (or was reused)
    is left alone.

    Examples
    --------
    >>> stale_cgroups(Path("/nonexistent"))
    ()
    """
    parents = _parents(root)
    if isinstance(parents, str):
        return ()
    found: dict[str, list[Path]] = {}
    for controller in CONTROLLERS:
        for directory in parents[controller].glob(f"{PREFIX}-*-*"):
            owner = directory.name.removeprefix(f"{PREFIX}-").split("-")[0]
            if owner.isdigit() and not Path(f"/proc/{owner}").exists():
                found.setdefault(directory.name, []).append(directory)
    # directories were found controller by controller, so each list is in CONTROLLERS order
    return tuple(Cgroup(name=name, controllers=CONTROLLERS, directories=tuple(dirs))
                 for name, dirs in sorted(found.items()) if len(dirs) == len(CONTROLLERS))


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


__all__ = ["CGROUP_ROOT", "CONTROLLERS", "Cgroup", "CgroupLimits", "cgroup_support",
           "create_cgroup", "own_cgroup", "stale_cgroups", "sweep_stale_cgroups", "submission_cgroup"]
