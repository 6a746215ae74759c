"""The verdict of one comparator on one answer: a frozen value.

Examples
--------
>>> CheckResult.scored(0.75, "3 of 4 roots match")
CheckResult(fraction=0.75, status='partial', message='3 of 4 roots match')
>>> CheckResult.failed("no answer").status
'failed'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

Status = Literal["passed", "partial", "failed"]


def _status(fraction: float) -> Status:
    return "passed" if fraction == 1.0 else "failed" if fraction == 0 else "partial"


@dataclass(frozen=True)
class CheckResult:
    """The verdict of one check on one answer.

    Parameters
    ----------
    fraction
        Credit in [0, 1] (never NaN).
    status
        ``"passed"`` (fraction 1), ``"partial"`` (strictly between) or ``"failed"`` (0).
    message
        What was right or wrong, in words a student understands.
    """

    fraction: float
    status: Status
    message: str

    def __post_init__(self) -> None:
        if not (isinstance(self.fraction, float) and 0.0 <= self.fraction <= 1.0):
            raise ValueError(f"fraction must be a float in [0, 1], not {self.fraction!r}")
        if self.status != _status(self.fraction):
            raise ValueError(f"status {self.status!r} does not fit fraction {self.fraction}")

    @classmethod
    def scored(cls, fraction: float, message: str) -> CheckResult:
        """The result for ``fraction`` (clipped to [0, 1]; NaN counts as 0) with the status that
        fits it."""
        value = float(fraction)
        value = 0.0 if math.isnan(value) else min(max(value, 0.0), 1.0)
        return cls(value, _status(value), message)

    @classmethod
    def failed(cls, message: str) -> CheckResult:
        """A result with no credit."""
        return cls(0.0, "failed", message)


__all__ = ["CheckResult", "Status"]
