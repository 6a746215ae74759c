"""Judging one submission within a budget: every answer judged in a limited child, failures contained.

The grader's own process decodes and reads no student answer beyond :data:`PLAIN_ELEMENTS` plain
numbers (whose cost that size bounds): anything else it sends as the payload (JSON data), with
the comparator and the references (read once per batch), to the limited check server, whose
child decodes and judges it (:func:`rootlocus_grader.judge.question.judge_encoded`) with a time
limit and an address-space cap. A submission has one deadline, :data:`JUDGE_SECONDS` of
judging in all, and each child :data:`JUDGE_MEMORY`; the questions take turns, and each may use
what is left of the submission's time minus :data:`RESERVE_SECONDS` kept for every question
still to judge after it (never less than an equal share of what is left). So an honest but
slow answer to an early question gets most of the 10 s, and one answer built to hang costs
the others nothing: each of them still has its reserve, and most answers take milliseconds.

Over its share a question is ``error``, with :data:`LIMITS_MESSAGE`; any failure of the
grader's own code while judging it is ``error`` with :data:`FAILED_MESSAGE`, logged (logger
``rootlocus_grader.judge``) with what went wrong. Neither raises.

Examples
--------
>>> budget = Budget(seconds=10.0, questions=4)
>>> budget.share()            # 10 s less a reserve of 0.25 s for each of the 3 after it
9.25
>>> budget.charge(0.05)
>>> budget.share()
9.45
>>> _plain_size([1.0, {"$complex": [1.0, 2.0]}]), _plain_size({"$sympy": ["pi"]}) is None
(5, True)
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from rootlocus_grader.judge.base import Check
from rootlocus_grader.judge.limited import run_limited
from rootlocus_grader.judge.question import judge_encoded

JUDGE_SECONDS = 10.0
"""Seconds of judging one submission may take in all (decoding, reading, comparing)."""

RESERVE_SECONDS = 0.25
"""Seconds of a submission's judging time kept back for each question still to judge after
the one being judged (the plain answers of most questions take well under a millisecond; a
symbolic one, judged in a child of the check server, about a tenth of a second)."""

JUDGE_MEMORY = 512 * 2**20
"""Bytes of address space the child judging one question may add to the check server's."""

LIMITS_MESSAGE = ("the answer could not be judged within the grader's limits ({seconds:.3g} s, "
                  f"{JUDGE_MEMORY // 2**20} MiB); make it smaller or simpler")
"""The message of a question whose judging ran out of time or memory."""

FAILED_MESSAGE = "the grader failed on this answer; please report it"
"""The message of a question on which the grader's own code failed."""

LOG = logging.getLogger("rootlocus_grader.judge")


@dataclass
class Budget:
    """The judging time left to one submission, and the questions still to judge.

    Parameters
    ----------
    seconds
        Time in all.
    questions
        How many questions will draw on it.
    """

    seconds: float
    questions: int
    _spent: float = field(default=0.0, repr=False)

    def share(self) -> float:
        """The time the next question may take: what is left less :data:`RESERVE_SECONDS`
        for each question after it, and never less than an equal share of what is left
        (a lesson of very many questions)."""
        left = max(self.seconds - self._spent, 0.0)
        after = max(self.questions - 1, 0)
        return max(left - RESERVE_SECONDS * after, left / (after + 1))

    def charge(self, seconds: float) -> None:
        """Count ``seconds`` spent by one question (which no longer draws on the budget): the
        time its judging took in the child, never the time spent waiting for the check server
        (its start, other submissions' turns), so that a loaded machine costs no one a mark."""
        self._spent += max(seconds, 0.0)
        self.questions = max(self.questions - 1, 0)


@dataclass(frozen=True)
class Verdict:
    """What judging one question gave.

    Attributes
    ----------
    fractions
        Credit per result (one per answer; one for a locus question).
    messages
        A message per result.
    curves
        For a locus question, the student's curves ``[[x, y], ...]`` for the feedback figure.
    error
        ``""``, or the message of a question that could not be judged (the question is then
        ``error``, with no credit).
    """

    fractions: tuple[float, ...]
    messages: tuple[str, ...]
    curves: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = ()
    error: str = ""


def _failed(context: str, detail: str) -> Verdict:
    LOG.error("the grader failed while judging %s: %s", context, detail)
    return Verdict((), (), (), FAILED_MESSAGE)


def _fraction(value: Any) -> float:
    if type(value) not in (int, float) or not math.isfinite(value) or not 0 <= value <= 1:
        raise ValueError(f"a fraction of credit must be in [0, 1], not {value!r}")
    return float(value)


def _verdict(result: Any, count: int) -> Verdict:
    """The verdict of a child's JSON result (checked: a malformed one is a failure of ours)."""
    rows = result["results"]
    if not isinstance(rows, list) or len(rows) != count:
        raise ValueError(f"expected {count} results, got {rows!r:.80}")
    fractions = tuple(_fraction(row[0]) for row in rows)
    messages = tuple(str(row[1]) for row in rows)
    curves = tuple((tuple(float(v) for v in x), tuple(float(v) for v in y))
                   for x, y in (result.get("curves") or ()))
    return Verdict(fractions, messages, curves)


PLAIN_ELEMENTS = 256
"""An answer of at most this many plain numbers (JSON numbers, ``$float``, ``$complex``, numeric
``$array``, lists of them) is judged in the grader's own process: decoding and comparing it
costs microseconds, bounded by this size, and needs no sympy (a child would cost a fork)."""

PLAIN_KINDS = ("number", "complex", "roots", "polynomial", "angles", "intervals")
"""The comparators whose plain answers are judged in the grader's process."""


def _plain_size(obj: Any, depth: int = 0) -> int | None:
    """The number of elements of a payload made of plain numbers only, else None."""
    kind = type(obj)
    if kind in (int, float, bool):
        return None if kind is int and abs(obj) >= 2**1023 else 1
    if kind is list and depth < 3:
        sizes = [_plain_size(item, depth + 1) for item in obj[:PLAIN_ELEMENTS + 1]]
        return None if any(n is None for n in sizes) else sum(sizes, 1)  # type: ignore[arg-type]
    if kind is dict and len(obj) == 1:
        ((key, body),) = obj.items()
        if key in ("$float", "$missing"):
            return 1
        if key == "$complex":
            return _plain_size(body, depth + 1)
        if key == "$array" and isinstance(body, dict) and body.get("dtype") in ("int", "float",
                                                                                "complex"):
            data = body.get("data")
            return len(data) + 1 if isinstance(data, list) else None
    return None


def _plain(check: Check, encoded: Sequence[Any]) -> bool:
    if getattr(check, "kind", None) not in PLAIN_KINDS:
        return False
    sizes = [_plain_size(obj) for obj in encoded]
    return all(n is not None for n in sizes) and sum(sizes) <= PLAIN_ELEMENTS  # type: ignore[arg-type]


def judge_bounded(check: Check, locus: bool, names: Sequence[str], encoded: Sequence[Any],
                  wants: Sequence[Any], *, reveal: bool, picture: bool, budget: Budget,
                  context: str) -> Verdict:
    """Judge one question's answers in a limited child, drawing on ``budget``; never raises.

    Parameters
    ----------
    check, locus, names, encoded, wants, reveal, picture
        As for :func:`rootlocus_grader.judge.question.judge_encoded`.
    budget
        The submission's budget (charged with the time this question took).
    context
        Words naming the submission and question, for the log.
    """
    seconds = budget.share()
    charged = 0.0
    try:
        if seconds <= 0:
            return Verdict((), (), (), LIMITS_MESSAGE.format(seconds=0.0))
        if not locus and _plain(check, encoded):
            try:
                plain = judge_encoded(check, locus, tuple(names), list(encoded), list(wants),
                                      reveal, picture)
            except Exception as error:  # noqa: BLE001 - a failure of ours on this answer only
                return _failed(context, f"{type(error).__name__}: {error}")
            return _verdict(plain, len(names))
        outcome, result = run_limited(
            "judge", (check, locus, tuple(names), list(encoded), list(wants), reveal, picture),
            seconds, memory=JUDGE_MEMORY)
        if outcome == "timeout" or (outcome == "error" and str(result).startswith("MemoryError")):
            charged = seconds
            LOG.warning("judging %s ran out of its limits (%.3g s, %d MiB)", context, seconds,
                        JUDGE_MEMORY // 2**20)
            return Verdict((), (), (), LIMITS_MESSAGE.format(seconds=seconds))
        if outcome == "error":
            return _failed(context, str(result))
        charged = min(float(result["seconds"]), seconds)
        return _verdict(result, 1 if locus else len(names))
    except Exception as error:  # noqa: BLE001 - a failure of ours (LimitedServerError among them)
        return _failed(context, f"{type(error).__name__}: {error}")
    finally:
        budget.charge(charged)


__all__ = ["FAILED_MESSAGE", "JUDGE_MEMORY", "JUDGE_SECONDS", "LIMITS_MESSAGE", "RESERVE_SECONDS",
           "Budget", "Verdict", "judge_bounded"]
