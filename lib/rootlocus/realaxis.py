"""The locus on the real axis: the counting rule, and the gain k(sigma) = -d(sigma)/n(sigma).

A real point sigma that is neither a pole nor a zero is on the locus of d(s) + k n(s) = 0 for
the one gain k(sigma) = -d(sigma)/n(sigma), so it is on the k > 0 locus where k(sigma) > 0 and on
the k < 0 locus where k(sigma) < 0. Complex poles and zeros come in pairs whose angles cancel
on the real axis, and each real pole or zero to the left of sigma contributes 0 deg, each one
to its right 180 deg; hence the rule: with lc(n)/lc(d) > 0, sigma is on the k > 0 locus when an
odd number of real poles and zeros (with multiplicity) lie to its right, on the k < 0 locus when
that number is even (a negative ratio swaps the two). :func:`real_axis_rule` lists the
intervals between real poles and zeros with their counts; :func:`real_axis_gain` samples
k(sigma), whose extrema are the breakaway and break-in points of
:attr:`rootlocus.evans.EvansRules.breakaway_points` (dk/dsigma = 0 where n d' - n' d = 0).

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> rule = real_axis_rule(OpenLoop(num=s + 3, den=s * (s + 1)))
>>> [(i.start, i.end, i.count_right, i.sign) for i in rule.intervals]
[(-inf, -3.0, 3, 1), (-3.0, -1.0, 2, -1), (-1.0, 0.0, 1, 1), (0.0, inf, 0, -1)]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import doubles
from .approx import numeric
from .arguments import require_openloop
from .errors import InvalidGainsError
from .evans import evans_rules
from .openloop import OpenLoop
from .scalars import finite_reals

#: A root whose imaginary part is below this, relative to its magnitude (or 1), is real.
_REAL_RTOL = 1e-7
#: Points of the default grid of :func:`real_axis_gain`.
_GRID_POINTS = 1201


@dataclass(frozen=True)
class RealAxisInterval:
    """One interval of the real axis between consecutive real poles and zeros.

    Attributes
    ----------
    start, end : float
        Its ends (``-inf`` / ``inf`` for the outer two).
    count_right : int
        How many real poles and zeros, with multiplicity, lie at or right of ``end``.
    sign : int
        +1 when the interval is on the k > 0 locus, -1 on the k < 0 locus, by the counting rule.
    """

    start: float
    end: float
    count_right: int
    sign: int


@dataclass(frozen=True)
class RealAxisRule:
    """The real-axis rule of one open loop.

    Attributes
    ----------
    openloop : OpenLoop
    poles, zeros : tuple of complex
        Every root of d(s) and of n(s), as :func:`rootlocus.doubles.roots` gives them (the
        complex ones too: a picture of the rule shows them).
    real_poles, real_zeros : tuple of float
        The real ones among them, increasing, repeated by multiplicity.
    leading_sign : int
        The sign of lc(n)/lc(d); -1 swaps odd and even in the rule.
    intervals : tuple of RealAxisInterval
        Left to right, covering the whole real axis.
    """

    openloop: OpenLoop
    poles: tuple[complex, ...]
    zeros: tuple[complex, ...]
    real_poles: tuple[float, ...]
    real_zeros: tuple[float, ...]
    leading_sign: int
    intervals: tuple[RealAxisInterval, ...]


@dataclass(frozen=True)
class RealAxisBreakaway:
    """A real breakaway or break-in point: an extremum of k(sigma)."""

    sigma: float
    gain: float


@dataclass(frozen=True, eq=False)
class RealAxisGain:
    """k(sigma) = -d(sigma)/n(sigma) sampled along the real axis.

    Attributes
    ----------
    openloop : OpenLoop
    sigma : numpy.ndarray
        Increasing sample points, the breakaway points among them exactly.
    gain : numpy.ndarray
        k(sigma); ``nan`` at a zero of n (where k is infinite); where d(sigma) or n(sigma)
        passes double precision's range (1.8e308) it is infinite, or ``nan`` when both do.
    real_poles, real_zeros : tuple of float
        Where k(sigma) = 0 and where it is infinite.
    breakaways : tuple of RealAxisBreakaway
        The real breakaway points of :func:`rootlocus.evans.evans_rules` within the samples.
    """

    openloop: OpenLoop
    sigma: np.ndarray
    gain: np.ndarray
    real_poles: tuple[float, ...]
    real_zeros: tuple[float, ...]
    breakaways: tuple[RealAxisBreakaway, ...]

    def __repr__(self) -> str:
        """A one-line summary; the samples are the attributes.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> curve = real_axis_gain(OpenLoop(num=1, den=s * (s + 2)))
        >>> repr(curve).startswith("<RealAxisGain: k(sigma) at "), curve.breakaways
        (True, (RealAxisBreakaway(sigma=-1.0, gain=1.0),))
        """
        return (f"<RealAxisGain: k(sigma) at {len(self.sigma)} points, "
                f"{len(self.breakaways)} breakaway points>")


def real_axis_rule(openloop: OpenLoop) -> RealAxisRule:
    """The intervals between the real poles and zeros, their counts and their locus.

    Parameters
    ----------
    openloop
        The open loop k n(s)/d(s), numeric coefficients.

    Returns
    -------
    RealAxisRule

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an OpenLoop.
    SymbolicCoefficientsError
        If the open loop holds symbols.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> rule = real_axis_rule(OpenLoop(num=-1, den=(s + 1) * (s**2 + 4)))
    >>> rule.leading_sign, [(i.count_right, i.sign) for i in rule.intervals]
    (-1, [(1, -1), (0, 1)])
    """
    require_openloop(openloop, "real_axis_rule")
    num, den = openloop.num_array, openloop.den_array
    all_poles, all_zeros = doubles.roots(den, "d(s)"), doubles.roots(num, "n(s)")
    poles, zeros = _real(all_poles), _real(all_zeros)
    leading_sign = 1 if num[np.flatnonzero(num)[0]] / den[0] > 0 else -1
    points = sorted(set(poles) | set(zeros))
    edges = [-np.inf, *points, np.inf]
    everything = poles + zeros
    intervals = []
    for start, end in zip(edges[:-1], edges[1:]):
        count = sum(1 for x in everything if x >= end)
        sign = leading_sign if count % 2 == 1 else -leading_sign
        intervals.append(RealAxisInterval(start=float(start), end=float(end), count_right=count,
                                          sign=sign))
    return RealAxisRule(openloop=openloop, poles=tuple(complex(p) for p in all_poles),
                        zeros=tuple(complex(z) for z in all_zeros),
                        real_poles=tuple(poles), real_zeros=tuple(zeros),
                        leading_sign=leading_sign, intervals=tuple(intervals))


def real_axis_gain(openloop: OpenLoop, sigma: Any = None) -> RealAxisGain:
    """k(sigma) = -d(sigma)/n(sigma) on the real axis, with its extrema from Evans' rules.

    Parameters
    ----------
    openloop
        The open loop k n(s)/d(s), numeric coefficients.
    sigma
        Increasing, finite sample points. By default 1201 points spanning the real poles, zeros
        and breakaway points with a margin of half their spread on either side, the breakaway
        points and the poles and zeros inserted exactly.

    Returns
    -------
    RealAxisGain

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an OpenLoop.
    InvalidGainsError
        If ``sigma`` is not a non-empty, increasing sequence of finite numbers.
    SymbolicCoefficientsError
        If the open loop holds symbols.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> curve = real_axis_gain(OpenLoop(num=1, den=s * (s + 2)))
    >>> [(b.sigma, b.gain) for b in curve.breakaways]
    [(-1.0, 1.0)]
    >>> bool(np.nanmax(curve.gain[(curve.sigma > -2) & (curve.sigma < 0)]) == 1.0)
    True
    """
    require_openloop(openloop, "real_axis_gain")
    rules = evans_rules(openloop)
    points = [(complex(numeric(p.s)), complex(numeric(p.gain))) for p in rules.breakaway_points]
    breakaways = [RealAxisBreakaway(sigma=point.real, gain=gain.real)
                  for point, gain in points if point.imag == 0.0]
    rule = real_axis_rule(openloop)
    poles, zeros = rule.real_poles, rule.real_zeros
    if sigma is None:
        marks = np.array([*poles, *zeros, *(b.sigma for b in breakaways), 0.0])
        low, high = float(marks.min()), float(marks.max())
        margin = max(0.5 * (high - low), 1e-3 * max(1.0, float(np.abs(marks).max())), 1.0) \
            if high > low else 1.0
        grid = np.union1d(np.linspace(low - margin, high + margin, _GRID_POINTS), marks)
    else:
        grid = finite_reals(sigma, "sigma", InvalidGainsError)
        if np.any(grid[1:] <= grid[:-1]):
            raise InvalidGainsError("sigma must be a non-empty, strictly increasing sequence of "
                                    "finite real numbers")
    den, num = openloop.den_array, openloop.num_array
    with np.errstate(all="ignore"):   # beyond the doubles far out: infinite, or NaN (inf / inf)
        n_values = np.polyval(num, grid)
        gain = np.where(n_values != 0.0, -np.polyval(den, grid) / n_values, np.nan)
    inside = tuple(b for b in breakaways if grid[0] <= b.sigma <= grid[-1])
    return RealAxisGain(openloop=openloop, sigma=grid, gain=gain, real_poles=poles,
                        real_zeros=zeros, breakaways=inside)


def _real(roots: np.ndarray) -> list[float]:
    """The real ones of a polynomial's roots, increasing, repeated by multiplicity."""
    return sorted(float(r.real) for r in roots if abs(r.imag) <= _REAL_RTOL * max(1.0, abs(r)))


__all__ = ["RealAxisBreakaway", "RealAxisGain", "RealAxisInterval", "RealAxisRule",
           "real_axis_gain", "real_axis_rule"]
