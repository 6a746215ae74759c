"""A late policy: a due time and a penalty in percent per started day late.

When a submission was handed in is its file's modification time (kept by an LMS download once
unpacked, or the time a JupyterHub home was last saved); an LMS that marks a file late
(Canvas's ``_LATE_``) makes it at least one day late even when the file time was lost.

Examples
--------
>>> policy = LatePolicy(parse_due("2026-03-01T23:59+00:00"), 10.0)
>>> lateness("2026-03-03T08:00:00+00:00", False, policy)
Lateness(days=2, percent=20.0, basis='handed in 2026-03-03 08:00 UTC, due 2026-03-01 23:59 UTC')
>>> lateness("2026-03-01T12:00:00+00:00", True, policy).days
1
>>> lateness("2026-03-01T12:00:00+00:00", False, policy) is None
True
"""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass

from rootlocus_grader.errors import GraderError


@dataclass(frozen=True)
class LatePolicy:
    """When a lesson is due, and what each started day late costs (percent of the points)."""

    due: dt.datetime
    percent_per_day: float

    def __post_init__(self) -> None:
        if self.due.tzinfo is None:
            raise GraderError("the due time needs a time zone; build it with parse_due")
        if not (math.isfinite(self.percent_per_day) and 0 <= self.percent_per_day <= 100):
            raise GraderError(f"the late penalty must be between 0 and 100 percent per day, "
                              f"not {self.percent_per_day}")


@dataclass(frozen=True)
class Lateness:
    """How late one submission was, and what it costs."""

    days: int
    percent: float
    basis: str


def parse_due(text: str) -> dt.datetime:
    """An ISO 8601 date and time; without a time zone it is this machine's local time.

    Raises
    ------
    GraderError
        When ``text`` is not such a time.

    Examples
    --------
    >>> parse_due("2026-03-01T23:59:00+01:00").isoformat()
    '2026-03-01T23:59:00+01:00'
    >>> parse_due("next friday")
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.GraderError: the due time 'next friday' is not an ISO 8601 date and time; give one such as 2026-03-01T23:59 or 2026-03-01T23:59+01:00
    """
    try:
        moment = dt.datetime.fromisoformat(text)
    except ValueError:
        raise GraderError(f"the due time {text!r} is not an ISO 8601 date and time; give one "
                          "such as 2026-03-01T23:59 or 2026-03-01T23:59+01:00") from None
    return moment if moment.tzinfo is not None else moment.astimezone()


def _shown(moment: dt.datetime) -> str:
    return moment.astimezone(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def lateness(submitted: str, marked_late: bool, policy: LatePolicy | None) -> Lateness | None:
    """How late a submission handed in at ``submitted`` (ISO 8601, or ``""`` when unknown) is
    under ``policy``; ``None`` when it is on time or there is no policy."""
    if policy is None:
        return None
    days = 0
    basis = ""
    if submitted:
        moment = dt.datetime.fromisoformat(submitted)
        late_by = (moment - policy.due).total_seconds()
        if late_by > 0:
            days = math.ceil(late_by / 86400)
        basis = f"handed in {_shown(moment)}, due {_shown(policy.due)}"
    if marked_late and days == 0:
        days = 1
        basis = "marked late by the LMS"
    if days == 0:
        return None
    return Lateness(days=days, percent=min(100.0, days * policy.percent_per_day), basis=basis)
