"""Watch, from outside the sandbox, what a grading run takes from its host.

    python3 tests/hosts/watch.py [--under DIR] -- COMMAND...

runs COMMAND (its output passes through) and samples every 0.2 s, until it ends: each of the
grader's per-submission cgroups (``rootlocus-grader-PID-*``, PID being COMMAND's own process,
anywhere under /sys/fs/cgroup: v2, or the v1 memory and pids hierarchies) with its peak memory
and processes and its OOM kills, the host's ``/dev/shm`` use and the lowest ``MemAvailable``.
It then prints one ``watch:`` line per cgroup and a ``watch: host`` line, and exits with
COMMAND's status. With ``--under DIR`` every ``rootlocus-grader-*`` cgroup below the cgroup
directory DIR is watched instead: for a COMMAND that starts the grader in another process
(``systemd-run``, a wrapper shell, another user) inside DIR, which no other grader uses. Only this machine's own files are read; nothing the submissions wrote is.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path("/sys/fs/cgroup")
PREFIX = "rootlocus-grader-"
PERIOD = 0.2
MIB = 1024 * 1024


@dataclass
class Peak:
    """The largest values seen for one cgroup."""

    memory: int = 0
    pids: int = 0
    oom_kills: int = 0
    seen: float = field(default_factory=time.monotonic)


def _number(path: Path, key: str | None = None) -> int | None:
    try:
        text = path.read_text()
    except OSError:
        return None
    if key is None:
        word = text.split()[0] if text.split() else ""
        return int(word) if word.isdigit() else None
    for line in text.splitlines():
        words = line.split()
        if len(words) >= 2 and words[0] == key and words[1].isdigit():
            return int(words[1])
    return None


def _cgroups(prefix: str, under: Path) -> list[Path]:
    found = []
    for top, dirs, _files in os.walk(under):
        for name in dirs:
            if name.startswith(prefix):
                found.append(Path(top) / name)
    return found


def _shm_used() -> int:
    stat = os.statvfs("/dev/shm")
    return (stat.f_blocks - stat.f_bfree) * stat.f_frsize


def _available() -> int:
    return (_number(Path("/proc/meminfo"), "MemAvailable:") or 0) * 1024


class Watcher:
    """Samples the cgroups and the host until :meth:`stop`."""

    def __init__(self, grader: int | None, under: Path = ROOT) -> None:
        self.prefix = PREFIX if grader is None else f"{PREFIX}{grader}-"
        self.under = under
        self.peaks: dict[str, Peak] = {}
        self.shm_base = self.shm_peak = _shm_used()
        self.available_base = self.available_low = _available()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _sample(self) -> None:
        for directory in _cgroups(self.prefix, self.under):
            key = directory.name
            peak = self.peaks.setdefault(key, Peak())
            memory = _number(directory / "memory.current") or _number(
                directory / "memory.usage_in_bytes")
            pids = _number(directory / "pids.current")
            ooms = _number(directory / "memory.events", "oom_kill") or _number(
                directory / "memory.oom_control", "oom_kill")
            peak.memory = max(peak.memory, memory or 0)
            peak.pids = max(peak.pids, pids or 0)
            peak.oom_kills = max(peak.oom_kills, ooms or 0)
        self.shm_peak = max(self.shm_peak, _shm_used())
        self.available_low = min(self.available_low, _available())

    def _run(self) -> None:
        while not self._stop.is_set():
            self._sample()
            time.sleep(PERIOD)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(30)

    def lines(self) -> list[str]:
        rows = sorted(self.peaks.items(), key=lambda item: item[1].seen)
        out = [f"watch: cgroup {name}: peak memory {p.memory / MIB:.0f} MiB, peak processes "
               f"{p.pids}, OOM kills {p.oom_kills}" for name, p in rows]
        out.append(f"watch: host: {len(rows)} of the grader's cgroups seen; /dev/shm "
                   f"{self.shm_base / MIB:.1f} MiB before, peak {self.shm_peak / MIB:.1f} MiB; "
                   f"MemAvailable {self.available_base / MIB:.0f} MiB before, lowest "
                   f"{self.available_low / MIB:.0f} MiB")
        return out


def main(argv: list[str]) -> int:
    under = Path(argv[1]) if argv[:1] == ["--under"] and len(argv) > 1 else None
    argv = argv[2:] if under is not None else argv
    if argv[:1] != ["--"] or len(argv) < 2:
        print("usage: watch.py [--under DIR] -- COMMAND...", file=sys.stderr)
        return 2
    if under is not None and not (under / "cgroup.procs").is_file():
        print(f"watch.py: {under} is not a cgroup directory", file=sys.stderr)
        return 2
    began = time.monotonic()
    grader = subprocess.Popen(argv[1:])
    watcher = Watcher(None, under) if under is not None else Watcher(grader.pid)
    try:
        status = grader.wait()
    finally:
        watcher.stop()
    for line in watcher.lines():
        print(line, flush=True)
    print(f"watch: the command ended with status {status} after "
          f"{time.monotonic() - began:.0f} s", flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
