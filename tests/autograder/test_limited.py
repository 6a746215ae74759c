"""The check server (rootlocus_grader.judge.limited): time and memory limits, threads, its lifetime."""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import pickle
import select
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import sympy

from rootlocus_grader.judge.tasks import LIMITED_TASKS
from rootlocus_grader.errors import UnknownTaskError
from rootlocus_grader.judge.limited import (PROCESS_NAME, LimitedServer, _load_arguments, run_limited,
                                      shared_server)

s, M_q = sympy.symbols("s M_q")
ENDLESS = (s**(10**9), "s")
"""Coefficients of s**(10**9): a dense list of 10**9 + 1 items (minutes, and 8 GB)."""


def _in_process(task, args):
    """The oracle: the task's function run in this process, through JSON as the server sends it."""
    return "ok", json.loads(json.dumps(LIMITED_TASKS[task](*args)))


def _children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(entry.name))
    return found


def _ends_within(pidfd: int, seconds: float) -> bool:
    readable, _, _ = select.select([pidfd], [], [], seconds)
    return bool(readable)


@pytest.mark.parametrize("task, args", [
    ("numbers", ([sympy.sqrt(2) + sympy.pi * sympy.I, sympy.Rational(-7, 3), sympy.E**2],)),
    ("coefficients", ((2 * s + 1)**3 * (s - sympy.Rational(1, 3)), "s")),
    ("coefficients", (sympy.Float("2.5", 40) * sympy.sqrt(3), None)),
    ("equivalence", ((s + M_q)**2, s**2 + 2 * s * M_q + M_q**2, 1e-6)),
    ("equivalence", (sympy.sin(M_q)**2, 1 - sympy.cos(M_q)**2, 1e-6)),
    ("equivalence", (s**2, s**2 + 1e-3, 1e-6)),
])
def test_the_server_answers_as_the_task_does_in_this_process(task, args):
    assert run_limited(task, args, 5.0) == _in_process(task, args)


def test_arguments_arrive_node_for_node():
    # an unevaluated tree stays unevaluated (plain unpickling would rebuild it evaluated)
    # and symbol assumptions and high-precision floats survive
    negative = sympy.Symbol("q", negative=True)
    args = (sympy.Add(sympy.Integer(1), sympy.Integer(-1), evaluate=False) * s,
            sympy.Pow(sympy.Pow(s, 30, evaluate=False), 30, evaluate=False),
            sympy.sqrt(negative) + sympy.Float("0.1", 40), [1.5, None, "text"])
    payload = pickle.dumps(args)
    loaded = _load_arguments(payload)
    assert [sympy.srepr(x) for x in loaded] == [sympy.srepr(x) for x in args]
    assert loaded[2].free_symbols == {negative}
    evaluated = pickle.loads(payload)
    assert evaluated[0] == 0 and evaluated[1] == s**900     # what the test guards against


def test_requests_from_many_threads_each_get_their_own_answer():
    before = shared_server().pid
    numbers = list(range(2, 42))
    start = threading.Barrier(8)

    def ask(i: int) -> list:
        start.wait()
        return [run_limited("numbers", ([sympy.sqrt(n)],), 5.0) for n in numbers[i::8]]

    with ThreadPoolExecutor(max_workers=8) as pool:
        answers = list(pool.map(ask, range(8)))
    for i, got in enumerate(answers):
        for n, (outcome, result) in zip(numbers[i::8], got):
            assert outcome == "ok"
            assert result[0][0] == pytest.approx(math.sqrt(n), rel=1e-15) and result[0][1] == 0
    assert shared_server().pid == before                   # one server, never restarted


def test_a_hanging_task_times_out_and_the_server_answers_the_next():
    before = shared_server().pid
    start = time.monotonic()
    assert run_limited("coefficients", ENDLESS, 0.5) == ("timeout", None)
    assert 0.5 <= time.monotonic() - start < 3
    assert not _children(before)                           # the child was killed and reaped
    args = (s**2 - 1, "s")
    assert run_limited("coefficients", args, 5.0) == _in_process("coefficients", args)
    assert shared_server().pid == before


def test_waiting_for_a_turn_does_not_count_against_a_time_limit():
    slow: list = []
    hanging = threading.Thread(target=lambda: slow.append(run_limited("coefficients", ENDLESS,
                                                                      1.5)))
    hanging.start()
    time.sleep(0.3)
    start = time.monotonic()
    quick = run_limited("numbers", ([sympy.Integer(5)],), 0.5)
    waited = time.monotonic() - start
    hanging.join()
    assert slow == [("timeout", None)]
    assert quick == ("ok", [[5.0, 0.0]]) and waited > 0.8   # it waited its turn, then ran


def test_a_memory_hungry_task_is_an_error():
    start = time.monotonic()
    outcome, text = run_limited("coefficients", ENDLESS, 60.0, memory=64 * 2**20)
    assert outcome == "error"
    assert text == "MemoryError: the computation needs more than 64 MiB of memory"
    assert time.monotonic() - start < 30                   # the cap, not the time limit


@pytest.mark.parametrize("name", ["os.system", "build", "_coefficients", "", "NUMBERS"])
def test_an_unknown_task_is_refused(name):
    with pytest.raises(UnknownTaskError, match="its tasks are: coefficients, equivalence, judge, numbers"):
        run_limited(name, ("rm -rf /",), 5.0)
    assert run_limited("numbers", ([sympy.Integer(1)],), 5.0) == ("ok", [[1.0, 0.0]])


def test_a_task_error_names_the_exception():
    outcome, text = run_limited("numbers", ([sympy.Function("f")(1)],), 5.0)
    assert outcome == "error" and text.startswith("TypeError: ")


def test_the_server_has_one_thread_and_a_name_of_its_own():
    pid = shared_server().pid
    assert len(os.listdir(f"/proc/{pid}/task")) == 1
    assert Path(f"/proc/{pid}/comm").read_text().strip() == PROCESS_NAME


def test_a_killed_server_takes_its_child_along_and_is_replaced():
    old = shared_server().pid
    answers: list = []
    asking = threading.Thread(target=lambda: answers.append(run_limited("coefficients", ENDLESS,
                                                                        1.0)))
    asking.start()
    deadline = time.monotonic() + 5
    while not _children(old) and time.monotonic() < deadline:
        time.sleep(0.02)
    (child,) = _children(old)
    pidfd = os.pidfd_open(child)
    try:
        os.kill(old, signal.SIGKILL)
        assert _ends_within(pidfd, 5), "the child outlived its server"
    finally:
        os.close(pidfd)
    asking.join()
    assert answers == [("timeout", None)]          # asked again of a fresh server
    assert shared_server().pid not in (None, old)
    assert run_limited("numbers", ([sympy.Integer(7)],), 5.0) == ("ok", [[7.0, 0.0]])


def test_a_closed_server_is_gone():
    server = LimitedServer()
    server.start()
    pidfd = os.pidfd_open(server.pid)
    try:
        server.close()
        assert not server.alive and _ends_within(pidfd, 5)
    finally:
        os.close(pidfd)


GRADER = """
import sys, threading, sympy
from rootlocus_grader.judge import limited

print(limited.run_limited("numbers", ([sympy.Integer(3)],), 5.0)[0], flush=True)
print(limited.shared_server().pid, flush=True)
s = sympy.Symbol("s")
threading.Thread(target=limited.run_limited, args=("coefficients", (s**(10**9), "s"), 60.0),
                 daemon=True).start()
sys.stdin.read()
"""


def test_the_server_and_its_child_die_with_a_killed_grader():
    grader = subprocess.Popen([sys.executable, "-c", GRADER], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    pidfds = []
    try:
        assert grader.stdout.readline().strip() == "ok"
        server = int(grader.stdout.readline())
        pidfds.append(os.pidfd_open(server))
        deadline = time.monotonic() + 10
        while not _children(server) and time.monotonic() < deadline:
            time.sleep(0.02)
        (child,) = _children(server)
        pidfds.append(os.pidfd_open(child))
        grader.kill()
        grader.wait()
        assert _ends_within(pidfds[0], 10), "the server outlived its grader"
        assert _ends_within(pidfds[1], 10), "the server's child outlived it"
    finally:
        if grader.poll() is None:
            grader.kill()
            grader.wait()
        for pidfd in pidfds:
            os.close(pidfd)


def _ask_in_a_daemon(connection) -> None:
    import sympy

    from rootlocus_grader.judge.limited import run_limited

    connection.send((multiprocessing.current_process().daemon,
                     run_limited("numbers", ([sympy.Rational(1, 8)],), 5.0)))


def test_it_works_in_a_daemonic_process_as_dask_workers_are():
    context = multiprocessing.get_context("spawn")
    ours, theirs = context.Pipe()
    process = context.Process(target=_ask_in_a_daemon, args=(theirs,), daemon=True)
    process.start()
    try:
        assert ours.poll(60), "no answer from the daemonic process"
        assert ours.recv() == (True, ("ok", [[0.125, 0.0]]))
    finally:
        process.join(30)
        if process.is_alive():
            process.kill()
            process.join()
