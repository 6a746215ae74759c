"""The check server's process: ``python -P -m rootlocus_grader.judge.server`` (see
:mod:`rootlocus_grader.judge.limited`, which starts it and holds the machinery it serves with).

It imports the judge's tasks (:data:`rootlocus_grader.judge.tasks.LIMITED_TASKS`) once, warms
them up, checks that it has one thread, and answers requests one at a time, each in a forked,
limited child.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

from rootlocus_grader.judge.limited import (
    PROCESS_NAME,
    _send_frame,
    _serve,
    _threads,
    run_inline_in_this_process,
)


def main(argv: Sequence[str] | None = None) -> None:  # pragma: no cover - a process of its own
    """Import the libraries, say ``ready`` (or why not) on the socket, then serve requests."""
    parser = argparse.ArgumentParser(prog="python -P -m rootlocus_grader.judge.server")
    parser.add_argument("--socket", type=int, required=True, help="inherited socket descriptor")
    parser.add_argument("--parent", type=int, required=True, help="the grader's process id")
    args = parser.parse_args(argv)
    channel = socket.socket(fileno=args.socket)
    try:
        parent = os.pidfd_open(args.parent)
        if os.getppid() != args.parent:
            raise RuntimeError("the grader ended before its check server started")
        Path("/proc/self/comm").write_text(PROCESS_NAME)
        import resource  # noqa: F401 - imported once here, so that no child pays for it

        import numpy  # noqa: F401
        import sympy  # noqa: F401

        from rootlocus_grader.sandbox import linux  # noqa: F401
        from rootlocus_grader.judge.tasks import LIMITED_TASKS, warm_up_limited_tasks

        run_inline_in_this_process(LIMITED_TASKS)

        warm_up_limited_tasks()

        if _threads() != 1 or threading.active_count() != 1:
            raise RuntimeError(f"the check server has {_threads()} threads after importing "
                               "numpy and sympy and cannot fork safely")
    except BaseException as error:  # noqa: BLE001 - reported to the grader
        _send_frame(channel, json.dumps({"error": f"{type(error).__name__}: {error}"}).encode())
        sys.exit(1)
    _send_frame(channel, json.dumps({"ready": True, "pid": os.getpid()}).encode())
    _serve(channel, parent, LIMITED_TASKS)


if __name__ == "__main__":  # pragma: no cover
    main()
