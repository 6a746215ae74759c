"""Handling-qualities requirements on the short period, as bands of the damping ratio.

The military flying-qualities specification MIL-F-8785C (1980), section 3.2.2.1.2, bounds the
equivalent short-period damping ratio zeta_sp by level (1: clearly adequate, 2: adequate with some
increase in pilot workload, 3: controllable) and by flight-phase category (A: non-terminal
phases needing rapid manoeuvring or precise tracking, such as air combat; B: gradual
non-terminal phases, such as climb and cruise; C: terminal phases, such as take-off and landing):

=====  ==================  ==================
level  categories A and C  category B
=====  ==================  ==================
1      0.35 to 1.30        0.30 to 2.00
2      0.25 to 2.00        0.20 to 2.00
3      at least 0.15       at least 0.15
=====  ==================  ==================

A requirement is a band, not a single value: any damping ratio inside it meets it.
:func:`short_period_damping` returns the band as a :class:`DampingBand`; ``contains`` tests a
damping ratio, and :func:`rootlocus.plot.damping_band` draws the band on a locus (the sector
between the two rays of constant zeta).

Examples
--------
>>> band = short_period_damping(level=1, category="A")
>>> band.zeta_min, band.zeta_max, band.contains(0.7), band.contains(0.3)
(0.35, 1.3, True, False)
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from .errors import RequirementError
from .scalars import finite_real, not_a_number


@dataclass(frozen=True)
class DampingBand:
    """An interval of damping ratios that meets a requirement.

    The bounds are stored as floats, whatever real numbers they were given as.

    Attributes
    ----------
    zeta_min : float
        The least damping ratio allowed.
    zeta_max : float
        The largest (``inf`` when there is no upper bound). Ratios above 1 are overdamped pairs:
        on the s-plane they lie on the real axis, so a band reaching past 1 includes the real axis.
    label : str
        Words naming the requirement, for legends.

    Raises
    ------
    RequirementError
        If a bound is not a real number (strings are never parsed, booleans are not numbers),
        ``zeta_min`` is not finite, the bounds are not 0 <= zeta_min < zeta_max, or ``label``
        is not a string.

    Examples
    --------
    >>> DampingBand(0, float("inf"), "any stable damping").zeta_max
    inf
    >>> DampingBand(0.5, "1", "x")
    Traceback (most recent call last):
    ...
    rootlocus.errors.RequirementError: zeta_max is '1'; pass a real number (strings are never parsed)
    """

    zeta_min: float
    zeta_max: float
    label: str

    def __post_init__(self) -> None:
        low = finite_real(self.zeta_min, "zeta_min", RequirementError)
        high = _upper_bound(self.zeta_max)
        if not (0.0 <= low < high):
            raise RequirementError(f"a damping band needs 0 <= zeta_min < zeta_max; got "
                                   f"{self.zeta_min!r} and {self.zeta_max!r}")
        if not isinstance(self.label, str):
            raise RequirementError(f"the label of a damping band is {self.label!r}; pass a string "
                                   "naming the requirement")
        object.__setattr__(self, "zeta_min", low)
        object.__setattr__(self, "zeta_max", high)

    def contains(self, zeta: float) -> bool:
        """True when ``zeta`` lies in the band (ends included).

        Raises
        ------
        RequirementError
            If ``zeta`` is not a finite real number (one damping ratio, not a sequence).
        """
        return self.zeta_min <= finite_real(zeta, "zeta", RequirementError) <= self.zeta_max


def _upper_bound(value: Any) -> float:
    """``zeta_max`` as a float: a finite real number, or positive infinity (no upper bound)."""
    if not isinstance(value, (str, bytes, bool, np.bool_, np.ndarray)):
        try:
            if float(value) == math.inf:
                return math.inf
        except (TypeError, ValueError, OverflowError):
            pass
    return finite_real(value, "zeta_max", RequirementError)


_BANDS = MappingProxyType({
    (1, "A"): (0.35, 1.30), (1, "C"): (0.35, 1.30), (1, "B"): (0.30, 2.00),
    (2, "A"): (0.25, 2.00), (2, "C"): (0.25, 2.00), (2, "B"): (0.20, 2.00),
    (3, "A"): (0.15, math.inf), (3, "B"): (0.15, math.inf), (3, "C"): (0.15, math.inf),
})


def short_period_damping(level: int, category: str) -> DampingBand:
    """The MIL-F-8785C band of the short-period damping ratio for a level and a category.

    Parameters
    ----------
    level
        1, 2 or 3.
    category
        ``"A"``, ``"B"`` or ``"C"``.

    Returns
    -------
    DampingBand

    Raises
    ------
    RequirementError
        For another level or category.

    Examples
    --------
    >>> short_period_damping(2, "B")
    DampingBand(zeta_min=0.2, zeta_max=2.0, label='Level 2, category B: 0.2 <= zeta_sp <= 2')
    >>> short_period_damping(1, "D")
    Traceback (most recent call last):
    ...
    rootlocus.errors.RequirementError: no short-period damping requirement for level 1, category 'D'; levels are 1, 2, 3 and categories 'A', 'B', 'C'
    """
    number = _level(level)
    bounds = _BANDS.get((number, category if isinstance(category, str) else None))
    if bounds is None:
        raise RequirementError(
            f"no short-period damping requirement for level {level!r}, category {category!r}; "
            "levels are 1, 2, 3 and categories 'A', 'B', 'C'")
    low, high = bounds
    upper = f" <= {high:g}" if math.isfinite(high) else ""
    return DampingBand(zeta_min=low, zeta_max=high,
                       label=f"Level {number}, category {category}: {low:g} <= zeta_sp{upper}")


def _level(level: Any) -> int | None:
    """``level`` as the int 1, 2 or 3, or None for anything else (booleans and numpy times
    included: numpy counts its timedelta64 as an integer)."""
    if not_a_number(level) is not None or not isinstance(level, numbers.Real):
        return None
    return int(level) if level in (1, 2, 3) else None


__all__ = ["DampingBand", "short_period_damping"]
