"""Start an IPython kernel under resource limits: set rlimits, then exec ipykernel.

The grader launches every student kernel through this module (inside the sandbox when there is
one), so that a submission cannot use more CPU time, memory, processes or file size than the
instructor allowed. It imports only the standard library and replaces itself with
``python -m ipykernel_launcher ARGS...`` once the limits are in place::

    python -m rootlocus_grader.launcher --cpu-seconds 330 --memory-mb 2048 \\
        --max-processes 64 --file-mb 100 -- -f /path/to/kernel.json

Examples
--------
>>> limits = parse_arguments(["--cpu-seconds", "5", "--memory-mb", "512", "--max-processes", "8",
...                           "--file-mb", "10", "--", "-f", "k.json"])
>>> limits.memory_bytes, limits.kernel_arguments
(536870912, ('-f', 'k.json'))
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
from dataclasses import dataclass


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
    kernel_arguments
        Arguments passed on to ``ipykernel_launcher`` (for example ``-f CONNECTION_FILE``).
    """

    cpu_seconds: int
    memory_bytes: int
    max_processes: int
    file_bytes: int
    kernel_arguments: tuple[str, ...]


def parse_arguments(argv: list[str]) -> KernelLimits:
    """Read the limits and the kernel's arguments from a command line.

    Parameters
    ----------
    argv
        The arguments after the module name; ipykernel's own arguments follow ``--``.

    Returns
    -------
    KernelLimits

    Examples
    --------
    >>> parse_arguments(["--cpu-seconds", "1", "--memory-mb", "1", "--max-processes", "1",
    ...                  "--file-mb", "1"]).cpu_seconds
    1
    """
    parser = argparse.ArgumentParser(prog="python -m rootlocus_grader.launcher")
    parser.add_argument("--cpu-seconds", type=int, required=True)
    parser.add_argument("--memory-mb", type=int, required=True)
    parser.add_argument("--max-processes", type=int, required=True)
    parser.add_argument("--file-mb", type=int, required=True)
    parser.add_argument("kernel_arguments", nargs="*")
    args = parser.parse_args(argv)
    mega = 1024 * 1024
    return KernelLimits(
        cpu_seconds=args.cpu_seconds,
        memory_bytes=args.memory_mb * mega,
        max_processes=args.max_processes,
        file_bytes=args.file_mb * mega,
        kernel_arguments=tuple(args.kernel_arguments),
    )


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


def main(argv: list[str]) -> None:  # pragma: no cover - replaces the process
    """Apply the limits given on the command line, then become ``ipykernel_launcher``."""
    limits = parse_arguments(argv)
    apply_limits(limits)
    os.execv(sys.executable, [sys.executable, "-m", "ipykernel_launcher", *limits.kernel_arguments])


if __name__ == "__main__":  # pragma: no cover
    main(sys.argv[1:])
