"""``rootlocus-grader`` for an emulated test host: its fixed waits stretched by a measured factor.

    python3 tests/hosts/slow_grader.py FACTOR grade ...
    python3 tests/hosts/slow_grader.py measure [RUNS] (the shortest import time of RUNS, in s)

runs the grader's command line with every wait the grader process itself keeps (a kernel's
start-up and its first reply, the fork server's zygote start and each fork, a kernel's IPC
sockets, a locked cell's retry, the check server's start and the judging budget of each
submission) multiplied by FACTOR, which the VM script measures (the time Python takes to import
the kit's libraries there over the time it takes on the machine that built the batch). The
grader's code is not changed; the limits a submission is graded against (memory, processes,
the sandbox's files, the --cell-timeout and --notebook-timeout given) are untouched. For a
test VM only: on a real host the grader's own waits hold.
"""

from __future__ import annotations

import subprocess
import sys
import time

IMPORTS = "import numpy, scipy, sympy, matplotlib, nbformat, jupyter_client, rootlocus"
"""What the measure times: the libraries a kernel and the grader import."""


def import_seconds(runs: int = 3) -> float:
    """The shortest of ``runs`` wall-clock times of a fresh Python importing :data:`IMPORTS`."""
    times = []
    for _ in range(runs):
        began = time.perf_counter()
        subprocess.run([sys.executable, "-c", IMPORTS], check=True)
        times.append(time.perf_counter() - began)
    return min(times)


def stretch(factor: float) -> list[str]:
    """Multiply the grader's fixed waits by ``factor``; the names and new values, as lines."""
    from rootlocus_grader.execute import notebook
    from rootlocus_grader.judge import bounded, limited
    from rootlocus_grader.run import pipeline
    from rootlocus_grader.sandbox import forkserver

    for module, name in ((notebook, "STARTUP_SECONDS"), (notebook, "RECOVERY_SECONDS"),
                         (notebook, "LOCKED_RETRY_FACTOR"),
                         (forkserver, "ZYGOTE_START_SECONDS"), (forkserver, "LISTEN_SECONDS"),
                         (limited, "START_SECONDS"), (limited, "REPLY_GRACE_SECONDS"),
                         (bounded, "JUDGE_SECONDS"), (pipeline, "JUDGE_SECONDS")):
        setattr(module, name, type(getattr(module, name))(getattr(module, name) * factor))
    spawn = forkserver.ForkServer.spawn
    spawn.__defaults__ = (forkserver.SPAWN_SECONDS * factor,)
    return [f"slow_grader: waits x{factor:g}: kernel start {notebook.STARTUP_SECONDS} s, "
            f"zygote start {forkserver.ZYGOTE_START_SECONDS:g} s, fork {spawn.__defaults__[0]:g} s, "
            f"locked-cell retry x{notebook.LOCKED_RETRY_FACTOR:g}, check server start "
            f"{limited.START_SECONDS:g} s, judging {pipeline.JUDGE_SECONDS:g} s per submission"]


def main(argv: list[str]) -> int:
    if argv[:1] == ["measure"] and len(argv) <= 2:
        runs = int(argv[1]) if argv[1:] and argv[1].isdigit() and int(argv[1]) > 0 else 0
        if argv[1:] and not runs:
            print(f"slow_grader: RUNS must be a positive whole number, not {argv[1]!r}",
                  file=sys.stderr)
            return 2
        print(f"{import_seconds(runs or 3):.3f}")
        return 0
    if len(argv) < 2:
        print("usage: slow_grader.py FACTOR COMMAND [ARGS...]", file=sys.stderr)
        return 2
    try:
        factor = float(argv[0])
    except ValueError:
        factor = 0.0
    if not factor >= 1.0:
        print(f"slow_grader: FACTOR must be a number of at least 1, not {argv[0]!r}",
              file=sys.stderr)
        return 2
    from rootlocus_grader.cli import main as grader

    for line in stretch(factor):
        print(line, flush=True)
    return grader(argv[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
