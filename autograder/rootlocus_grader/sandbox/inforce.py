"""Which caps held for one submission, by which mechanism, said in one line.

A grader's caps come from two places (:mod:`rootlocus_grader.sandbox.limits`): a cgroup of the
submission's own, which counts all its processes and pages together, and the rlimits of each
of its processes (:mod:`rootlocus_grader.sandbox.launcher`). Which of them hold depends on the
host: with a cgroup (v1 or v2) memory and processes are capped for the whole sandbox, and with
v2 its CPU share too; without one only each process's address space is capped, and the number
of processes only where ``RLIMIT_NPROC`` is enforced, that is when the kernel's user is not
root on the host (Linux exempts uid 0). The results, feedback pages and summary line say which
held, so that nobody takes an rlimit for a cgroup.

Examples
--------
>>> in_force(2 * 1024**3, 64, 1.0, cgroup_version=2, nproc_holds=False).sentence()
'memory 2 GiB, 64 processes and 1 CPU by cgroup v2'
>>> in_force(2 * 1024**3, 64, 1.0, cgroup_version=None, nproc_holds=True).sentence()
'memory 2 GiB per process and 64 processes by rlimit only'
>>> in_force(2 * 1024**3, 64, 1.0, cgroup_version=None, nproc_holds=False).sentence()
'memory 2 GiB per process by rlimit only; processes not capped'
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    from rootlocus_grader.sandbox.limits import Cgroup
    from rootlocus_grader.sandbox.plan import ResourceLimits

Mechanism = Literal["cgroup v1", "cgroup v2", "rlimit"]


def size_words(count: int) -> str:
    """A byte count in GiB or MiB, as a person would write it.

    Examples
    --------
    >>> size_words(2 * 1024**3), size_words(1536 * 1024**2), size_words(300 * 1024**2)
    ('2 GiB', '1.5 GiB', '300 MiB')
    """
    gib = count / 1024**3
    if gib >= 1:
        return f"{gib:g} GiB" if round(gib, 2) == gib else f"{round(count / 1024**2)} MiB"
    return f"{round(count / 1024**2)} MiB"


def _cores(cores: float) -> str:
    return f"{cores:g} CPU" + ("s" if cores > 1 else "")


def _listed(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


@dataclass(frozen=True)
class LimitsInForce:
    """The caps that held for one submission and what enforced each.

    Attributes
    ----------
    memory_bytes
        The memory cap: of the whole sandbox by a cgroup, of each process by rlimit.
    max_processes
        The process (task) cap.
    cpu_cores
        The CPU share cap, in cores.
    memory_by
        What enforced the memory cap.
    processes_by
        What enforced the process cap (``None``: nothing did).
    cpu_by
        What enforced the CPU share (``None``: nothing did; each process's CPU time is
        still capped by ``RLIMIT_CPU``).
    """

    memory_bytes: int
    max_processes: int
    cpu_cores: float
    memory_by: Mechanism
    processes_by: Mechanism | None
    cpu_by: Mechanism | None

    def sentence(self) -> str:
        """The caps in one line, grouped by mechanism (see the module's examples)."""
        groups: dict[Mechanism, list[str]] = {}
        memory = f"memory {size_words(self.memory_bytes)}"
        groups.setdefault(self.memory_by, []).append(
            memory + (" per process" if self.memory_by == "rlimit" else ""))
        if self.processes_by is not None:
            groups.setdefault(self.processes_by, []).append(f"{self.max_processes} processes")
        if self.cpu_by is not None:
            groups.setdefault(self.cpu_by, []).append(_cores(self.cpu_cores))
        only = " only" if list(groups) == ["rlimit"] else ""
        parts = [f"{_listed(items)} by {mechanism}{only if mechanism == 'rlimit' else ''}"
                 for mechanism, items in groups.items()]
        if self.processes_by is None:
            parts.append("processes not capped")
        return "; ".join(parts)


def in_force(memory_bytes: int, max_processes: int, cpu_cores: float, *,
             cgroup_version: int | None, nproc_holds: bool,
             cgroup_controllers: tuple[str, ...] = ("pids", "memory", "cpu")) -> LimitsInForce:
    """The caps that hold with a cgroup of ``cgroup_version`` (``None``: no cgroup) using
    ``cgroup_controllers``, when ``RLIMIT_NPROC`` is or is not enforced for the kernel's user
    (``nproc_holds``).

    Examples
    --------
    >>> in_force(2**31, 64, 1.0, cgroup_version=1, nproc_holds=False).sentence()
    'memory 2 GiB and 64 processes by cgroup v1'
    >>> in_force(2**31, 64, 1.0, cgroup_version=2, nproc_holds=False,
    ...          cgroup_controllers=("pids", "memory")).sentence()
    'memory 2 GiB and 64 processes by cgroup v2'
    """
    if cgroup_version in (1, 2):
        mechanism: Mechanism = "cgroup v1" if cgroup_version == 1 else "cgroup v2"
        return LimitsInForce(memory_bytes, max_processes, cpu_cores, memory_by=mechanism,
                             processes_by=mechanism,
                             cpu_by="cgroup v2" if cgroup_version == 2
                             and "cpu" in cgroup_controllers else None)
    return LimitsInForce(memory_bytes, max_processes, cpu_cores, memory_by="rlimit",
                         processes_by="rlimit" if nproc_holds else None, cpu_by=None)


def limits_in_force(limits: ResourceLimits, cgroup: Cgroup | None, *,
                    kernel_uid: int | None = None) -> LimitsInForce:
    """The caps that held for a kernel run with ``limits`` in ``cgroup`` (``None``: none),
    as user ``kernel_uid`` on the host (default: the grader's own uid, which the sandbox's
    user maps to).

    Examples
    --------
    >>> from rootlocus_grader.sandbox.plan import ResourceLimits
    >>> limits_in_force(ResourceLimits(memory_mb=512), None, kernel_uid=1000).sentence()
    'memory 512 MiB per process and 64 processes by rlimit only'
    """
    uid = os.getuid() if kernel_uid is None else kernel_uid
    return in_force(limits.memory_mb * 1024 * 1024, limits.max_processes, limits.cpu_cores,
                    cgroup_version=None if cgroup is None else cgroup.version,
                    cgroup_controllers=() if cgroup is None else cgroup.controllers,
                    nproc_holds=uid != 0)


__all__ = ["LimitsInForce", "Mechanism", "in_force", "limits_in_force", "size_words"]
