"""Evans' rules of the root locus as exact data, for k > 0 and for k < 0.

The locus is the set of roots of the characteristic equation d(s) + k n(s) = 0 of an
:class:`~rootlocus.openloop.OpenLoop` as the real parameter k runs over (0, +oo) (``sign=+1``)
or over (-oo, 0) (``sign=-1``, the complementary locus). With n = deg d and q = deg n,
:func:`evans_rules` gathers what the classical rules say about it: n branches start at the
poles (roots of d), q of them end at the zeros (roots of n) and n - q leave along asymptotes;
real-axis segments; points where branches meet; departure and arrival angles; crossings of
the imaginary axis; and the gains at which something happens (:meth:`EvansRules.event_gains`).

Three kinds of coefficient are handled, and the kind decides the types of the results:

* rational (``int``, ``Fraction``, ``sympy.Rational``): roots are exact sympy numbers
  (radicals for low degrees, ``CRootOf`` otherwise), and so are the gains of breakaway points
  and crossings;
* floating point (or exact irrationals such as ``sqrt(2)``): roots are ``float`` when real and
  ``complex`` otherwise, found with ``numpy.roots``; repeated roots are recognised when numpy's
  copies of an m-fold root agree to within ``100 eps**(1/m)`` relative and the polynomial's first
  m - 1 derivatives vanish at their mean;
* symbols (stability derivatives): the rules that need no root, namely the number and angles of
  the asymptotes, their centroid, the breakaway polynomial and the imaginary-axis polynomial,
  are exact expressions; everything else raises
  :class:`~rootlocus.errors.SymbolicCoefficientsError` naming the symbols to substitute.

Common factors of n and d are *fixed roots*: closed-loop roots for every k. They are listed in
:attr:`EvansRules.fixed_roots` and divided out before the breakaway points, crossings and
angles are computed (the rules then speak of the roots that move).

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> rules = evans_rules(OpenLoop(num=1, den=s*(s + 1)*(s + 2)))
>>> rules.asymptotes(+1).degrees
(60, 180, 300)
>>> rules.asymptotes(+1).centroid
-1
>>> [(b.s, b.gain, b.multiplicity) for b in rules.breakaway_points]
[(-1 - sqrt(3)/3, -2*sqrt(3)/9, 2), (-1 + sqrt(3)/3, 2*sqrt(3)/9, 2)]
>>> [(c.omega, c.gain) for c in rules.imaginary_axis_crossings]
[(sqrt(2), 6)]
>>> rules.event_gains(+1)
(0.3849..., 6.0)
"""

from __future__ import annotations

import cmath
import functools
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import Any

import flint
import numpy as np
import sympy

from . import doubles
from .approx import numeric
from .arguments import require_openloop
from .errors import (
    DegenerateLocusError,
    InvalidRootError,
    InvalidToleranceError,
    LocusRangeError,
    SymbolicCoefficientsError,
    UndefinedGainError,
)
from .exactroots import (
    FAST_RADICAND_BOUND,
    ExactRoot,
    is_real_root,
    polynomial_roots,
    radical,
    real_root_enclosures,
    remember_real_roots,
    scaled_factor,
)
from .openloop import OpenLoop, coefficient_array
from .scalars import finite_real, locus_sign, not_a_number
from .symbols import s

#: The frequency variable of the imaginary-axis polynomial, s = j omega.
omega: sympy.Symbol = sympy.Symbol("omega", real=True)

_EPS = float(np.finfo(float).eps)
#: The smallest normal double: below it a float result may have lost its digits to underflow.
_TINY = float(np.finfo(float).tiny)
_REAL_RTOL = 1e-7        # |Im r| below this (relative) makes a numeric root real
_GAIN_IMAG_RTOL = 1e-6   # |Im K| below this (relative) makes a numeric gain real
_NEAR_RTOL = 1e-6        # a numeric root this close (relative) to a pole or zero is that point
_DEDUPE_RTOL = 1e-9      # event gains closer than this (relative) are one event
_GAIN_PRECISION = 128    # bits of the ball arithmetic that ranks gains at roots of degree >= 3

Root = sympy.Expr | float | complex
Gain = sympy.Expr | float


@dataclass(frozen=True)
class Asymptotes:
    """The straight lines that the n - q branches going to infinity approach.

    Attributes
    ----------
    count : int
        n - q, the number of asymptotes (0 when deg n = deg d: then there are none).
    angles : tuple of sympy.Expr
        Exact multiples of pi in [0, 2 pi), increasing.
    centroid : sympy.Expr or None
        The real point all asymptotes pass through, (sum of poles - sum of zeros)/(n - q),
        computed from the coefficients; ``None`` when there are no asymptotes.

    Examples
    --------
    >>> import sympy
    >>> Asymptotes(count=2, angles=(sympy.pi/2, 3*sympy.pi/2), centroid=sympy.Integer(-1)).degrees
    (90, 270)
    """

    count: int
    angles: tuple[sympy.Expr, ...]
    centroid: sympy.Expr | None

    @property
    def degrees(self) -> tuple[sympy.Expr, ...]:
        """The angles in degrees, exact.

        Examples
        --------
        >>> import sympy
        >>> Asymptotes(count=1, angles=(sympy.pi,), centroid=sympy.Integer(0)).degrees
        (180,)
        """
        return tuple(angle * 180 / sympy.pi for angle in self.angles)


@dataclass(frozen=True)
class BreakawayPoint:
    """A point where branches of the locus meet (and leave again), at one gain.

    Attributes
    ----------
    s : sympy.Expr, float or complex
        The point (may be complex: complex breakaway points exist).
    gain : sympy.Expr or float
        The real gain K = -d(s)/n(s) there; its sign says on which locus (k > 0 or k < 0).
    multiplicity : int
        How many branches meet: the multiplicity of ``s`` as a root of d + K n, which is the
        order of ``s`` as a root of n d' - n' d plus one.

    Examples
    --------
    >>> BreakawayPoint(s=-0.5, gain=0.25, multiplicity=2).gain
    0.25
    """

    s: Root
    gain: Gain
    multiplicity: int


@dataclass(frozen=True)
class AxisCrossing:
    """A gain at which a closed-loop root sits on the imaginary axis at s = +/- j omega.

    Attributes
    ----------
    omega : sympy.Expr or float
        The frequency, >= 0; ``omega = 0`` is a real root passing through the origin.
    gain : sympy.Expr or float
        The gain K (either sign) at which d(j omega) + K n(j omega) = 0.

    Examples
    --------
    >>> AxisCrossing(omega=1.0, gain=2.0).omega
    1.0
    """

    omega: Gain
    gain: Gain


def evans_rules(openloop: OpenLoop) -> EvansRules:
    """Evans' rules of the locus of d(s) + k n(s) = 0, for both signs of k.

    Parameters
    ----------
    openloop
        The open loop k n(s)/d(s).

    Returns
    -------
    EvansRules
        An immutable value; its parts are computed on first use. The rules of the last
        :data:`RULES_CACHE_SIZE` loops are remembered: asking again for an equal loop's rules
        gives the same value, computed once.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> rules = evans_rules(OpenLoop(num=s + 3, den=s*(s + 1)))
    >>> rules.poles, rules.zeros, rules.branches_to_infinity
    ((-1, 0), (-3,), 1)
    >>> rules.real_axis_segments(+1)
    (Interval(-oo, -3), Interval(-1, 0))
    """
    require_openloop(openloop, "evans_rules")
    return _remembered_rules(openloop)


#: How many loops' rules :func:`evans_rules` remembers (a lesson's rules and its figures ask
#: for the same loop's rules; the rules compute each part once, on first use).
RULES_CACHE_SIZE: int = 128


@functools.lru_cache(maxsize=RULES_CACHE_SIZE)
def _remembered_rules(openloop: OpenLoop) -> EvansRules:
    check_not_degenerate(openloop)
    return EvansRules(openloop)


def clear_rules_cache() -> None:
    """Forget the rules :func:`evans_rules` remembers (for benchmarks that must start cold).

    Examples
    --------
    >>> clear_rules_cache()
    """
    _remembered_rules.cache_clear()


def check_not_degenerate(openloop: OpenLoop) -> None:
    """Refuse a loop without branches (constant d) or with d(s) a constant multiple of n(s).

    Raises
    ------
    DegenerateLocusError
        If deg d = 0 (no closed-loop root to move) or n(s)/d(s) is a constant (the gain moves
        no root, and d + k n vanishes identically at one gain).

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> check_not_degenerate(OpenLoop(num=2*s + 2, den=s + 1))
    Traceback (most recent call last):
    ...
    rootlocus.errors.DegenerateLocusError: n(s)/d(s) = 2 is a constant: the gain moves no root and d + k n vanishes identically at k = -1/2; cancel the common factor, or choose another parameter
    """
    num, den = openloop.num, openloop.den
    if den.degree() == 0:
        raise DegenerateLocusError(
            f"d(s) = {den.as_expr()} is a constant: the loop has no closed-loop root, so there "
            "is no locus; a root locus needs deg d >= 1")
    if num.degree() == den.degree():
        ratio = num.LC() / den.LC()
        if (num - den * ratio).is_zero:
            raise DegenerateLocusError(
                f"n(s)/d(s) = {sympy.simplify(ratio)} is a constant: the gain moves no root and "
                f"d + k n vanishes identically at k = {sympy.simplify(-1 / ratio)}; cancel the "
                "common factor, or choose another parameter")


@dataclass(frozen=True)
class EvansRules:
    """Evans' rules of one open loop as data; build it with :func:`evans_rules`.

    Attributes
    ----------
    openloop : OpenLoop
        The loop whose locus solves d(s) + k n(s) = 0.

    Notes
    -----
    Roots are exact sympy numbers for rational coefficients and ``float`` / ``complex``
    otherwise (see the module docstring). Real roots come first in increasing order, then
    complex ones by real part and imaginary part. Methods taking ``sign`` accept +1 (k > 0)
    and -1 (k < 0) only.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> rules = evans_rules(OpenLoop(num=1, den=(s + 1)**2))
    >>> rules.departure_angles(+1)
    {-1: (-90.0, 90.0)}
    >>> rules.departure_angles(-1)
    {-1: (0.0, 180.0)}
    """

    openloop: OpenLoop

    # ------------------------------------------------------------------ kinds and reductions
    @cached_property
    def kind(self) -> str:
        """``"exact"`` (rational coefficients), ``"float"`` or ``"symbolic"``.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=1, den=s + 0.5)).kind
        'float'
        """
        coefficients = self.openloop.num_coeffs + self.openloop.den_coeffs
        if not all(c.is_number for c in coefficients):  # a symbol other than s (never s itself)
            return "symbolic"
        return "exact" if all(c.is_Rational for c in coefficients) else "float"

    def _require_numbers(self, what: str) -> None:
        if self.kind == "symbolic":
            names = ", ".join(sorted(str(x) for x in self.openloop.symbols))
            raise SymbolicCoefficientsError(
                f"{what} needs numeric coefficients, but the loop holds the symbols {names}; "
                f"substitute numbers for them first, for example evans_rules(loop.subs({{...}}))"
            )

    @cached_property
    def _exact(self) -> _ExactLoop:
        return _ExactLoop.build(self.openloop.den, self.openloop.num)

    @cached_property
    def _float(self) -> _FloatLoop:
        return _FloatLoop.build(self.openloop.den_array, self.openloop.num_array)

    # ------------------------------------------------------------------ counts and roots
    @property
    def branches(self) -> int:
        """n = deg d(s), the number of branches (closed-loop roots).

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=s, den=s**3 + 1)).branches
        3
        """
        return self.openloop.order

    @property
    def branches_to_infinity(self) -> int:
        """n - q, the number of branches that leave for infinity as |k| grows.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=s, den=s**3 + 1)).branches_to_infinity
        2
        """
        return self.openloop.relative_degree

    @cached_property
    def poles(self) -> tuple[Root, ...]:
        """The roots of d(s), repeated by multiplicity: the origins of the branches (k = 0).

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=1, den=(s + 2)*(s**2 + 1))).poles
        (-2, -I, I)
        """
        return self._roots("the poles", "poles")

    @cached_property
    def zeros(self) -> tuple[Root, ...]:
        """The roots of n(s), repeated by multiplicity: where q branches end as |k| grows.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=2.0*s + 1.0, den=s**2 + 1)).zeros
        (-0.5,)
        """
        return self._roots("the zeros", "zeros")

    @cached_property
    def fixed_roots(self) -> tuple[Root, ...]:
        """Common roots of n and d, repeated by multiplicity: roots that no gain moves.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=s + 1, den=(s + 1)*(s + 4))).fixed_roots
        (-1,)
        """
        return self._roots("the fixed roots", "fixed")

    def _roots(self, what: str, attribute: str) -> tuple[Root, ...]:
        """The ``attribute`` roots (poles, zeros, fixed) of the exact or float loop, by multiplicity."""
        self._require_numbers(what)
        if self.kind == "exact":
            return getattr(self._exact, attribute)
        return _expand(getattr(self._float, attribute))

    @cached_property
    def escape_gain(self) -> Gain | None:
        """For deg n = deg d, the gain -lc(d)/lc(n) at which one root passes through infinity.

        There the leading coefficient of d + k n vanishes, so one root leaves for infinity
        and comes back from the other side of the plane. ``None`` when deg n < deg d.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=s**2, den=s**2 + s + 1)).escape_gain
        -1
        >>> evans_rules(OpenLoop(num=s, den=s**2 + 1)).escape_gain is None
        True
        """
        if self.openloop.relative_degree != 0:
            return None
        ratio = -self.openloop.den.LC() / self.openloop.num.LC()
        if self.kind == "float":
            return float(ratio)
        return sympy.cancel(ratio)

    # ------------------------------------------------------------------ asymptotes
    @cached_property
    def _leading_ratio(self) -> sympy.Expr:
        """lc(n)/lc(d), whose sign decides which rules hold for k > 0."""
        return sympy.cancel(self.openloop.num.LC() / self.openloop.den.LC())

    def _effective_sign(self, sign: int) -> int:
        """sign * sign(lc(n)/lc(d)): +1 when the odd-multiple rules of k > 0 apply."""
        sign = _check_sign(sign)
        ratio = self._leading_ratio
        if ratio.is_positive:
            return sign
        if ratio.is_negative:
            return -sign
        raise SymbolicCoefficientsError(
            f"the sign of lc(n)/lc(d) = {ratio} decides which rules hold for k > 0 and k < 0, and "
            "it is not known; substitute numbers, or declare the symbols with positive=True or "
            "negative=True"
        )

    def asymptotes(self, sign: int) -> Asymptotes:
        """The asymptotes of the n - q branches that leave for infinity, for k of ``sign``.

        The angles are (2m + 1) pi/(n - q) for k > 0 and 2 m pi/(n - q) for k < 0
        (m = 0, ..., n - q - 1) when lc(n)/lc(d) > 0; a negative ratio swaps the two.
        The centroid follows from the coefficients by Vieta's formulas, without any root:
        (-d_(n-1)/d_n + n_(q-1)/n_q)/(n - q).

        Parameters
        ----------
        sign
            +1 for k > 0, -1 for k < 0.

        Examples
        --------
        >>> import sympy
        >>> from rootlocus import OpenLoop, s
        >>> M_q = sympy.Symbol("M_q")
        >>> evans_rules(OpenLoop(num=s - 2, den=s**2 - M_q*s + 4)).asymptotes(+1)
        Asymptotes(count=1, angles=(pi,), centroid=M_q - 2)
        >>> evans_rules(OpenLoop(num=s + 1, den=s + 2)).asymptotes(-1)
        Asymptotes(count=0, angles=(), centroid=None)
        """
        effective = self._effective_sign(sign)
        count = self.openloop.relative_degree
        if count == 0:
            return Asymptotes(count=0, angles=(), centroid=None)
        offset = 1 if effective > 0 else 0
        angles = tuple(sympy.pi * (2 * m + offset) / count for m in range(count))
        return Asymptotes(count=count, angles=angles, centroid=self.centroid)

    @cached_property
    def centroid(self) -> sympy.Expr | None:
        """(sum of poles - sum of zeros)/(n - q) from the coefficients; ``None`` if q = n.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=1, den=s**4 + 2.57*s**3 + 9.68*s**2 + 0.202*s)).centroid
        -0.6425
        """
        count = self.openloop.relative_degree
        if count == 0:
            return None
        den = self.openloop.den_coeffs
        num = self.openloop.num_coeffs
        zero_sum = -num[1] / num[0] if len(num) > 1 else sympy.Integer(0)
        pole_sum = -den[1] / den[0]
        return sympy.cancel((pole_sum - zero_sum) / count)

    # ------------------------------------------------------------------ real axis
    def real_axis_segments(self, sign: int) -> tuple[sympy.Interval, ...]:
        """The parts of the real axis on the locus of ``sign``, merged, in increasing order.

        A real point that is neither a pole nor a zero is on the locus when the gain
        -d(x)/n(x) there has the sign asked for; with lc(n)/lc(d) > 0 this is the rule of
        an odd (k > 0) or even (k < 0) count of real poles and zeros to its right, counted
        with multiplicity (a negative ratio swaps odd and even). Fixed roots count twice and
        so change nothing. Intervals are closed at finite ends and may be unbounded either
        way (on either side when deg n = deg d, as the escaping root comes back).

        Parameters
        ----------
        sign
            +1 for k > 0, -1 for k < 0.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> rules = evans_rules(OpenLoop(num=1, den=s*(s + 1)*(s + 2)))
        >>> rules.real_axis_segments(+1)
        (Interval(-oo, -2), Interval(-1, 0))
        >>> rules.real_axis_segments(-1)
        (Interval(-2, -1), Interval(0, oo))
        """
        effective = self._effective_sign(sign)
        self._require_numbers("the real-axis segments")
        if self.kind == "exact":
            points = self._exact.real_critical_points
        else:
            points = self._float.real_critical_points
        # gap i lies left of points[i] (gap len(points) is right of the last point)
        counts_right = [sum(m for _, m in points[i:]) for i in range(len(points) + 1)]
        on_locus = [((-1) ** (count + 1)) * effective > 0 for count in counts_right]
        edges: list[Any] = [-sympy.oo, *[p for p, _ in points], sympy.oo]
        segments: list[sympy.Interval] = []
        start = None
        for i, on in enumerate(on_locus):
            if on and start is None:
                start = edges[i]
            if start is not None and (not on or i == len(on_locus) - 1):
                end = edges[i + 1] if on else edges[i]
                segments.append(_interval(start, end))
                start = None
        return tuple(segments)

    # ------------------------------------------------------------------ breakaway points
    @cached_property
    def breakaway_polynomial(self) -> sympy.Poly:
        """n d' - n' d, whose roots hold every point where branches meet (works with symbols).

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=s + 3, den=s*(s + 1))).breakaway_polynomial
        Poly(s**2 + 6*s + 3, s, domain='ZZ')
        """
        num, den = self.openloop.num, self.openloop.den
        return num * den.diff(s) - num.diff(s) * den

    @cached_property
    def breakaway_points(self) -> tuple[BreakawayPoint, ...]:
        """Every point where two or more branches meet at a real nonzero gain.

        They are the roots of n1 d1' - n1' d1, where n1/d1 is n/d with the fixed roots divided
        out, whose gain K = -d1/n1 is real; roots of n1 d1' - n1' d1 that are also roots of d1
        (repeated poles, K = 0) or of n1 (repeated zeros, K infinite) are not breakaway
        points. Complex breakaway points are included. Sorted by gain, then by point.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> points = evans_rules(OpenLoop(num=s + 3, den=s*(s + 1))).breakaway_points
        >>> [(p.s, p.gain) for p in points]
        [(-3 + sqrt(6), 5 - 2*sqrt(6)), (-3 - sqrt(6), 2*sqrt(6) + 5)]
        """
        self._require_numbers("the breakaway points")
        if self.kind == "exact":
            return self._exact.breakaway_points
        return self._float.breakaway_points

    # ------------------------------------------------------------------ angles
    def departure_angles(self, sign: int) -> dict[Root, tuple[float, ...]]:
        """The angles (degrees, in (-180, 180]) at which branches leave each distinct pole.

        Given for every distinct pole that moves (fixed roots are divided out first); an
        m-fold pole has m angles, increasing. For k of ``sign`` the angle condition is
        arg(sign n(s)/d(s)) = 180 deg.

        Parameters
        ----------
        sign
            +1 for k > 0, -1 for k < 0.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> angles = evans_rules(OpenLoop(num=1, den=s*(s**2 + 2*s + 2))).departure_angles(+1)
        >>> {pole: tuple(round(a, 6) for a in value) for pole, value in angles.items()}
        {0: (180.0,), -1 - I: (45.0,), -1 + I: (-45.0,)}
        """
        effective = self._effective_sign(sign)
        self._require_numbers("the departure angles")
        return _branch_angles(*self._moving_roots(), effective, departing=True)

    def arrival_angles(self, sign: int) -> dict[Root, tuple[float, ...]]:
        """The angles (degrees, in (-180, 180]) at which branches arrive at each distinct zero.

        An m-fold zero has m angles. Same conventions as :meth:`departure_angles`.

        Parameters
        ----------
        sign
            +1 for k > 0, -1 for k < 0.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=s**2 + 1, den=s**3)).arrival_angles(+1)
        {-I: (0.0,), I: (0.0,)}
        """
        effective = self._effective_sign(sign)
        self._require_numbers("the arrival angles")
        return _branch_angles(*self._moving_roots(), effective, departing=False)

    def _moving_roots(self) -> tuple[list[tuple[Root, int]], list[tuple[Root, int]],
                                     list[complex], list[complex]]:
        """Distinct moving poles and zeros with multiplicities, and their double values."""
        if self.kind == "exact":
            loop = self._exact
            return loop.moving_poles, loop.moving_zeros, loop.pole_values, loop.zero_values
        poles, zeros = self._float.poles_moving, self._float.zeros_moving
        return poles, zeros, [complex(r) for r, _ in poles], [complex(r) for r, _ in zeros]

    # ------------------------------------------------------------------ imaginary axis
    @cached_property
    def jw_crossing_polynomial(self) -> sympy.Poly:
        """Im[d(j omega) n(-j omega)] as a polynomial in :data:`omega` (works with symbols).

        With d(j omega) = dR + j dI and n(j omega) = nR + j nI, a root is on the imaginary axis
        at some real K exactly when d(j omega)/n(j omega) is real, i.e. dI nR - dR nI = 0;
        then K = -(dR nR + dI nI)/(nR**2 + nI**2). The polynomial is odd, so omega = 0 is
        always one of its roots.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=1, den=s*(s + 1)*(s + 2))).jw_crossing_polynomial
        Poly(-omega**3 + 2*omega, omega, domain='ZZ')
        """
        d_re, d_im = _jw_parts(self.openloop.den)
        n_re, n_im = _jw_parts(self.openloop.num)
        return d_im * n_re - d_re * n_im

    @cached_property
    def imaginary_axis_crossings(self) -> tuple[AxisCrossing, ...]:
        """The gains (either sign) at which a closed-loop root is at s = +/- j omega.

        Found from the real and imaginary parts of d(j omega) + K n(j omega) = 0 after the
        fixed roots are divided out. ``omega = 0`` counts: a real root passing through the
        origin at K = -d(0)/n(0) (when that is finite and nonzero). Each omega > 0 stands for
        the conjugate pair. Sorted by omega, then gain.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> crossings = evans_rules(OpenLoop(num=s - 1, den=s**2 + 3*s + 2)).imaginary_axis_crossings
        >>> [(c.omega, c.gain) for c in crossings]
        [(0, 2), (sqrt(5), -3)]
        """
        self._require_numbers("the imaginary-axis crossings")
        if self.kind == "exact":
            return self._exact.crossings
        return self._float.crossings

    # ------------------------------------------------------------------ point criteria
    def gain_at(self, s0: Any) -> sympy.Expr | complex:
        """The gain K = -d(s0)/n(s0) that puts a closed-loop root at ``s0`` (magnitude criterion).

        It is real exactly when ``s0`` is on the locus of one sign. Exact for a rational or
        symbolic loop and an exact ``s0`` (a sympy number, int or Fraction); a ``complex``
        otherwise.

        Raises
        ------
        InvalidRootError
            If ``s0`` is not one finite number (or holds a symbol where a number is needed).
        UndefinedGainError
            If ``s0`` is a root of n(s) (no finite gain puts a root there).
        LocusRangeError
            If a numeric gain, or ``s0`` itself, lies beyond double precision's range.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> rules = evans_rules(OpenLoop(num=1, den=s*(s + 1)*(s + 2)))
        >>> rules.gain_at(sympy.sqrt(2)*sympy.I)
        6
        >>> rules.gain_at(-0.5)
        (0.375+0j)
        """
        _check_point(s0)
        if self.kind != "float" and isinstance(s0, (int, Fraction, sympy.Basic)):
            point = sympy.Rational(s0.numerator, s0.denominator) if isinstance(s0, Fraction) \
                else sympy.sympify(s0)
            num = self.openloop.num.as_expr().subs(s, point)
            if sympy.simplify(num) == 0:
                raise UndefinedGainError(
                    f"s0 = {point} is a zero of n(s); no finite gain puts a root there (it is "
                    "where branches end as |k| grows)")
            return sympy.simplify(-self.openloop.den.as_expr().subs(s, point) / num)
        self._require_numbers("a numeric gain")
        point = _numeric_point(s0, "a numeric gain")
        den, num = self._float_arrays()
        if _ScaledValue.of(num, point).is_zero:
            raise UndefinedGainError(
                f"s0 = {point} is a zero of n(s); no finite gain puts a root there (it is where "
                "branches end as |k| grows)")
        gain = _gain_value([Fraction(c) for c in den], [Fraction(c) for c in num], point,
                           f"the gain at s0 = {point}")
        if not cmath.isfinite(gain):
            raise LocusRangeError(f"the gain at s0 = {point} lies beyond {doubles.RANGE}; "
                                  f"{doubles.RESCALE}")
        return complex(gain.real + 0.0, gain.imag + 0.0)

    def phase_error(self, s0: Any, sign: int) -> float:
        """How far (radians, in (-pi, pi]) ``s0`` misses the angle criterion for k of ``sign``.

        Zero when arg(sign n(s0)/d(s0)) = pi, i.e. when ``s0`` is on the locus of that sign.

        Raises
        ------
        InvalidRootError
            If ``s0`` is not one finite number (a symbol, a string, NaN, ...).
        UndefinedGainError
            If ``s0`` is a root of n(s) or of d(s), where the phase is not defined.
        LocusRangeError
            If ``s0`` lies beyond double precision's range.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> rules = evans_rules(OpenLoop(num=1, den=s**2 + 1))
        >>> rules.phase_error(2j, +1), rules.phase_error(2j, -1)
        (0.0, 3.141592653589793)
        """
        sign = _check_sign(sign)
        _check_point(s0)
        self._require_numbers("the angle criterion")
        point = _numeric_point(s0, "the angle criterion")
        den, num = self._float_arrays()
        n_value, d_value = _ScaledValue.of(num, point), _ScaledValue.of(den, point)
        for value, name in ((n_value, "n"), (d_value, "d")):
            if value.is_zero:
                raise UndefinedGainError(
                    f"s0 = {point} is a root of {name}(s), where the phase of n(s)/d(s) is not "
                    "defined; test a point near it instead")
        error = _quotient_phase(n_value, d_value, point, sign)
        return float(error + 2 * math.pi if error <= -math.pi else error) + 0.0

    def angle_criterion(self, s0: Any, sign: int, tol: float = 1e-6) -> bool:
        """True when ``s0`` satisfies the angle criterion of the locus of ``sign``.

        Parameters
        ----------
        s0
            A point of the s-plane.
        sign
            +1 for k > 0, -1 for k < 0.
        tol
            The largest accepted :meth:`phase_error`, in radians: a finite real number >= 0.

        Raises
        ------
        InvalidToleranceError
            If ``tol`` is not a finite real number >= 0.
        UndefinedGainError
            If ``s0`` is a root of n(s) or of d(s), where the phase is not defined.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> rules = evans_rules(OpenLoop(num=1, den=s**2 + 1))
        >>> rules.angle_criterion(2j, +1), rules.angle_criterion(2j, -1)
        (True, False)
        >>> rules.angle_criterion(2j, +1, tol=-1)
        Traceback (most recent call last):
        ...
        rootlocus.errors.InvalidToleranceError: tol is -1, which is negative; pass a finite angle >= 0 in radians, such as 1e-6
        """
        limit = _tolerance(tol)
        return bool(abs(self.phase_error(s0, sign)) <= limit)

    def _float_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return self.openloop.den_array, self.openloop.num_array

    # ------------------------------------------------------------------ events
    def event_gains(self, sign: int) -> tuple[float, ...]:
        """The gains of ``sign`` at which the locus does something a tracer must not step over.

        Breakaway and break-in gains, imaginary-axis crossing gains and, for deg n = deg d,
        the escape gain -lc(d)/lc(n). Sorted, strictly of the given sign, nonzero, finite
        and without repeats. For floating-point loops this uses numpy only.

        Parameters
        ----------
        sign
            +1 for k > 0, -1 for k < 0.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> evans_rules(OpenLoop(num=s**2, den=s**2 + 3*s + 2)).event_gains(-1)
        (-1.0,)
        """
        sign = _check_sign(sign)
        self._require_numbers("the event gains")
        if self.kind == "float":
            gains = self._float.event_gains
        else:
            loop = self._exact
            gains = list(loop.breakaway_gains + loop.crossing_gains)
            if self.escape_gain is not None:
                gains.append(float(self.escape_gain))
        return _select_gains(gains, sign)

    # ------------------------------------------------------------------ rendering
    def summary(self) -> str:
        """A plain-text account of the rules for both signs of k (for printing).

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> print(evans_rules(OpenLoop(num=1, den=s*(s + 2))).summary())
        Locus of d(s) + k n(s) = 0 with n(s) = 1, d(s) = s**2 + 2*s
          2 branches; poles: -2, 0; zeros: none; 2 to infinity
        k > 0:
          asymptotes: 90, 270 deg about -1
          real axis: [-2, 0]
          breakaway points: s = -1 at K = 1 (2 branches)
          imaginary-axis crossings: none
          departure angles: -2: 0; 0: 180
          event gains: 1
        k < 0:
          asymptotes: 0, 180 deg about -1
          real axis: (-oo, -2], [0, oo)
          breakaway points: none
          imaginary-axis crossings: none
          departure angles: -2: 180; 0: 0
          event gains: none
        """
        return _render_summary(self)


# ====================================================================== exact backend
@dataclass(frozen=True)
class _ExactLoop:
    """The root-dependent rules of a loop with rational coefficients, as exact sympy numbers.

    Roots come from :func:`rootlocus.exactroots.polynomial_roots` (FLINT factors and isolates
    them; each root carries its double value), gains at rational and quadratic roots are
    computed in exact field arithmetic, and sympy builds only the numbers handed out.
    """

    poles: tuple[sympy.Expr, ...]
    zeros: tuple[sympy.Expr, ...]
    fixed: tuple[sympy.Expr, ...]
    moving_poles: list[tuple[sympy.Expr, int]]
    moving_zeros: list[tuple[sympy.Expr, int]]
    pole_values: list[complex]
    zero_values: list[complex]
    real_critical_points: list[tuple[sympy.Expr, int]]
    breakaway_points: tuple[BreakawayPoint, ...]
    crossings: tuple[AxisCrossing, ...]
    breakaway_gains: tuple[float, ...]
    crossing_gains: tuple[float, ...]

    @classmethod
    def build(cls, den: sympy.Poly, num: sympy.Poly) -> _ExactLoop:
        coefficient_array(den, "d(s)"), coefficient_array(num, "n(s)")   # refused beyond doubles
        den_q, num_q, common = _rational_polys(den, num)
        if common.degree() > 0:
            den1, num1 = den_q // common, num_q // common
            poles, zeros, fixed = _exact_roots(den_q), _exact_roots(num_q), _exact_roots(common)
            moving_pole_roots, moving_zero_roots = _exact_roots(den1), _exact_roots(num1)
        else:
            den1, num1 = den_q, num_q
            poles, zeros, fixed = _exact_roots(den_q), _exact_roots(num_q), ()
            moving_pole_roots, moving_zero_roots = poles, zeros
        moving = _grouped(moving_pole_roots) + _grouped(moving_zero_roots)
        real_points = sorted(((r, m) for r, m in moving if r.is_real),
                             key=lambda item: item[0].value.real)
        merged: list[tuple[sympy.Expr, int]] = []
        for root, multiplicity in real_points:
            if merged and merged[-1][0] == root.expr:
                merged[-1] = (root.expr, merged[-1][1] + multiplicity)
            else:
                merged.append((root.expr, multiplicity))
        den_coeffs, num_coeffs = _fractions(den1), _fractions(num1)
        breakaways = _exact_breakaways(den1, num1, den_coeffs, num_coeffs)
        crossings = _exact_crossings(den_coeffs, num_coeffs)
        return cls(
            poles=_exprs(poles), zeros=_exprs(zeros), fixed=_exprs(fixed),
            moving_poles=[(r.expr, m) for r, m in _grouped(moving_pole_roots)],
            moving_zeros=[(r.expr, m) for r, m in _grouped(moving_zero_roots)],
            pole_values=[r.value for r, _ in _grouped(moving_pole_roots)],
            zero_values=[r.value for r, _ in _grouped(moving_zero_roots)],
            real_critical_points=merged,
            breakaway_points=tuple(p for p, _ in breakaways),
            crossings=tuple(c for c, _ in crossings),
            breakaway_gains=tuple(g for _, g in breakaways),
            crossing_gains=tuple(g for _, g in crossings),
        )


def _rational_polys(den: sympy.Poly, num: sympy.Poly) -> tuple[flint.fmpq_poly, flint.fmpq_poly,
                                                                flint.fmpq_poly]:
    """d and n as FLINT polynomials, and their gcd normalised as ``sympy.gcd`` normalises it.

    Over the integers (both polynomials in ``ZZ``) that is the gcd with the gcd of the
    contents and a positive leading coefficient; otherwise the monic gcd. d and n divided by
    it are then the quotients sympy's ``quo`` gives, coefficient for coefficient.
    """
    den_coeffs, num_coeffs = _fractions(den), _fractions(num)
    den_q, num_q = _fmpq_poly(den_coeffs[::-1]), _fmpq_poly(num_coeffs[::-1])
    if all(c.denominator == 1 for c in den_coeffs + num_coeffs):
        common = flint.fmpz_poly([int(c) for c in den_coeffs[::-1]]).gcd(
            flint.fmpz_poly([int(c) for c in num_coeffs[::-1]]))
        return den_q, num_q, flint.fmpq_poly(common)
    return den_q, num_q, den_q.gcd(num_q)


def _fractions(poly: sympy.Poly | flint.fmpq_poly) -> list[Fraction]:
    """The coefficients of a rational polynomial, highest power first, as Fractions."""
    if isinstance(poly, flint.fmpq_poly):
        return _from_fmpq(poly)
    return [Fraction(int(c.p), int(c.q)) for c in poly.all_coeffs()]


def _exact_roots(poly: flint.fmpq_poly) -> tuple[ExactRoot, ...]:
    """All roots of a rational polynomial, repeated by multiplicity; real first, increasing."""
    if poly.degree() <= 0:
        return ()
    roots = polynomial_roots(_from_fmpq(poly))
    if not all(math.isfinite(abs(root.value)) for root in roots):
        raise LocusRangeError(f"a root of the loop's polynomial of degree {poly.degree()} lies "
                              "beyond the range of double precision, which the exact rules use "
                              f"to order the roots and gains; {doubles.RESCALE}")
    return roots


def _exprs(roots: Sequence[ExactRoot]) -> tuple[sympy.Expr, ...]:
    return tuple(r.expr for r in roots)


def _approx(value: Root) -> complex:
    """A double-precision value of a root or gain (see :func:`rootlocus.approx.numeric`)."""
    if not isinstance(value, sympy.Basic):
        return complex(value)
    return complex(numeric(value))


def _grouped(roots: Sequence[Any]) -> list[tuple[Any, int]]:
    groups: list[tuple[Any, int]] = []
    for root in roots:
        if groups and groups[-1][0] == root:
            groups[-1] = (root, groups[-1][1] + 1)
        else:
            groups.append((root, 1))
    return groups


def _horner(coefficients: Sequence[Any], point: Any) -> Any:
    """The polynomial with ``coefficients`` (highest first) at ``point``, by Horner's rule, in
    the arithmetic of its arguments (Fractions, FLINT balls, floats). On floats it performs the
    floating-point operations of ``numpy.polyval``, less its arrays.

    Examples
    --------
    >>> _horner([1.0, 0.0, 2.0], 1j) == complex(np.polyval([1.0, 0.0, 2.0], 1j))
    True
    """
    value = coefficients[0] * 0
    for c in coefficients:
        value = value * point + c
    return value


def _quadratic_parts(root: ExactRoot) -> tuple[Fraction, Fraction, int]:
    """(p, q, D), D square-free, with root = p + q sqrt(D) (a root of an irreducible quadratic)."""
    a, b, c = root.factor
    lower = root.index == 0  # sympy's index 0 is the smaller real root or the one below the axis
    square, free = _square_free(b * b - 4 * a * c)
    sign = -1 if lower else 1
    return Fraction(-b * root.scale, 2 * a), Fraction(sign * square * root.scale, 2 * a), free


SQUARE_TRIAL_LIMIT = 2**15
""":func:`_square_free` divides out the squares of the numbers up to this bound only (sympy's
own ``sqrt`` of an integer stops its trial division there too), so that a radicand with a
huge prime factor costs microseconds, not years."""


def _square_free(value: int) -> tuple[int, int]:
    """(k, f) with value = k**2 f, the sign staying with f, and f free of the squares of the
    numbers up to :data:`SQUARE_TRIAL_LIMIT` and not a perfect square unless it is 1 (so f is
    square-free whenever |value| < SQUARE_TRIAL_LIMIT**3; beyond, it may keep the square of a
    large prime, which changes the form of a radical, never its value).

    Examples
    --------
    >>> _square_free(-72), _square_free((2**61 - 1)**2)
    ((6, -2), (2305843009213693951, 1))
    >>> _square_free(3 * (2**61 - 1)**2) == (1, 3 * (2**61 - 1)**2)    # a large prime's square kept
    True
    """
    k, rest, p = 1, abs(value), 2
    while p * p <= rest and p <= SQUARE_TRIAL_LIMIT:
        while rest % (p * p) == 0:
            rest //= p * p
            k *= p
        p += 1 if p == 2 else 2
    root = math.isqrt(rest)
    if root > 1 and root * root == rest:
        k, rest = k * root, 1
    return k, rest if value > 0 else -rest


def _quadratic_ratio(top: Sequence[Fraction], bottom: Sequence[Fraction], p: Fraction, q: Fraction,
                     d: int) -> tuple[Fraction, Fraction]:
    """top(r)/bottom(r) = P + Q sqrt(d) for r = p + q sqrt(d), in the field Q(sqrt(d))."""
    def horner(coefficients: Sequence[Fraction]) -> tuple[Fraction, Fraction]:
        u, v = Fraction(0), Fraction(0)
        for c in coefficients:
            u, v = u * p + v * q * d + c, u * q + v * p
        return u, v

    (u, v), (w, z) = horner(top), horner(bottom)
    norm = w * w - z * z * d
    return (u * w - v * z * d) / norm, (v * w - u * z) / norm


def _rational(value: Fraction) -> sympy.Rational:
    return sympy.Rational(value.numerator, value.denominator)


def _gain_at(root: ExactRoot, top: Sequence[Fraction], bottom: Sequence[Fraction],
             known: dict[tuple[tuple[int, ...], int], _GainField]) -> sympy.Expr:
    """-top(r)/bottom(r) at a real root r, as an exact sympy number.

    Rational and quadratic roots give P + Q sqrt(D) from exact field arithmetic; other roots
    give the root of the gain's minimal polynomial (see :class:`_GainField`, and there for
    ``known``).
    """
    if root.degree == 1:
        point = Fraction(-root.factor[1] * root.scale, root.factor[0])
        return _rational(-_horner(top, point) / _horner(bottom, point))
    if root.degree == 2:
        p, q, d = _quadratic_parts(root)
        big_p, big_q = _quadratic_ratio(top, bottom, p, q, d)
        return radical(-big_p, -big_q, d)
    field = _gain_field(root, top, bottom, known)
    ranked = field.gains_at_real_roots
    if ranked is not None:
        return ranked[root.index]
    gain = field.nearest_real_gain(_gain_value(top, bottom, root.value).real)
    if gain is None:        # at a real root of f the gain is real: doubles could not follow it
        raise LocusRangeError("the gain at a real root of the loop's rules is beyond what double "
                              f"precision resolves; {doubles.RESCALE}")
    return gain


def _gain_value(top: Sequence[Fraction], bottom: Sequence[Fraction],
                point: float | complex, what: str = "a gain") -> complex:
    """-top(point)/bottom(point) in double precision, at a double ``point``.

    Evaluated in floats when every coefficient is a double and the result is finite and at
    least the smallest normal double; otherwise exactly, in Fractions (the products of d(s) and
    n(s) in a gain's numerator and denominator can pass 1e308 though the gain does not, and
    underflow to 0 though it is not 0), then rounded: a real part beyond double precision, or
    a nonzero gain whose size is below it, raises :class:`~rootlocus.errors.LocusRangeError`,
    and so does a point beyond it (an infinite double, as the value of an exact root beyond the
    range is).
    """
    if not cmath.isfinite(point):
        raise LocusRangeError("a point of the locus (a breakaway point or an imaginary-axis "
                              f"crossing) lies beyond {doubles.RANGE}; {doubles.RESCALE}")
    try:
        top_floats, bottom_floats = [float(c) for c in top], [float(c) for c in bottom]
    except OverflowError:
        top_floats = bottom_floats = None
    underflowed = top_floats is not None and any(
        f == 0.0 and c != 0 for f, c in zip(top_floats + bottom_floats, [*top, *bottom]))
    if top_floats is not None and not underflowed:
        with np.errstate(all="ignore"):
            below = _horner(bottom_floats, point)
            value = complex(-_horner(top_floats, point) / below) if below else complex(math.inf)
        if math.isfinite(value.real) and math.isfinite(value.imag) and abs(value) >= _TINY:
            return value
    x = (Fraction(point.real), Fraction(point.imag))
    (t_re, t_im), (b_re, b_im) = _complex_horner(top, x), _complex_horner(bottom, x)
    size = b_re * b_re + b_im * b_im
    if size == 0:
        raise LocusRangeError(f"the gain at {point} is undefined in double precision (the point "
                              f"rounds to a zero of its denominator); {doubles.RESCALE}")
    real = -(t_re * b_re + t_im * b_im) / size
    imag = -(t_im * b_re - t_re * b_im) / size
    magnitude = max(abs(real), abs(imag))
    if magnitude and not doubles.saturated(magnitude):
        doubles.double(magnitude, f"the size of {what}")   # raises: below the range
    return complex(doubles.double(real, what) if real else 0.0,
                   doubles.saturated(imag))


def _complex_horner(coefficients: Sequence[Fraction], point: tuple[Fraction, Fraction]
                    ) -> tuple[Fraction, Fraction]:
    """The polynomial (coefficients highest first) at the complex point (real, imaginary), in
    Fractions."""
    real, imag = Fraction(0), Fraction(0)
    for coefficient in coefficients:
        real, imag = real * point[0] - imag * point[1] + coefficient, real * point[1] + imag * point[0]
    return real, imag


def _interpolated(points: Sequence[int], values: Sequence[flint.fmpz]) -> flint.fmpq_poly:
    """The polynomial of degree < len(points) through (points[i], values[i]) (Newton's form).

    Examples
    --------
    >>> _interpolated([1, 2, 3], [flint.fmpz(v) for v in (2, 5, 10)])      # x**2 + 1
    x^2 + 1
    """
    differences = [flint.fmpq(v) for v in values]
    for step in range(1, len(points)):
        for i in range(len(points) - 1, step - 1, -1):
            differences[i] = (differences[i] - differences[i - 1]) / (points[i] - points[i - step])
    poly = flint.fmpq_poly([differences[-1]])
    for i in range(len(points) - 2, -1, -1):
        poly = poly * flint.fmpq_poly([-points[i], 1]) + differences[i]
    return poly


def _gain_field(root: ExactRoot, top: Sequence[Fraction], bottom: Sequence[Fraction],
                known: dict[tuple[tuple[int, ...], int], _GainField]) -> _GainField:
    key = (root.factor, root.scale)
    if key not in known:
        known[key] = _GainField(root.factor, root.scale, tuple(top), tuple(bottom))
    return known[key]


@dataclass(frozen=True)
class _GainField:
    """The gains -top(r)/bottom(r) at the roots r = scale rho of one irreducible ``factor``.

    With f(rho) = 0 the gain is h(rho) for the polynomial h = -top(scale y) bottom(scale y)**-1
    mod f; its minimal polynomial M is that of the matrix of multiplication by h in Q[y]/f,
    and M**(deg f / deg M) is the :attr:`characteristic_polynomial` of the gain. The gains at the conjugate roots of f share M, so one value serves them all (``known``
    in :func:`_gain_at` holds it by (f, scale) for one pair top, bottom).
    """

    factor: tuple[int, ...]
    scale: int
    top: tuple[Fraction, ...]
    bottom: tuple[Fraction, ...]

    @cached_property
    def minimal_polynomial(self) -> flint.fmpq_poly:
        """M, the minimal polynomial of the gain over Q."""
        f = flint.fmpq_poly(list(self.factor[::-1]))
        degree = f.degree()

        def scaled(coefficients: Sequence[Fraction]) -> flint.fmpq_poly:
            return _fmpq_poly([c * self.scale**k for k, c in enumerate(reversed(coefficients))])

        _, inverse, _ = scaled(self.bottom).xgcd(f)
        h = (-scaled(self.top) * inverse) % f
        columns, power = [], flint.fmpq_poly([1])
        for _ in range(degree):
            coefficients = ((h * power) % f).coeffs()
            columns.append(coefficients + [flint.fmpq(0)] * (degree - len(coefficients)))
            power = (power * flint.fmpq_poly([0, 1])) % f
        matrix = flint.fmpq_mat(degree, degree, [columns[j][i] for i in range(degree)
                                                  for j in range(degree)])
        return matrix.minpoly()

    @cached_property
    def characteristic_polynomial(self) -> flint.fmpq_poly:
        """prod (t - g) over the gains g at all deg f roots of f, up to a constant factor.

        It is the resultant Res_y(f(y), T(y) + t B(y)), where -T/B is -top/bottom at
        r = scale y with denominators cleared; being of degree deg f in t, it is interpolated
        from its values at deg f + 1 integers t where the degree of T + t B in y does not drop
        (each value one integer resultant). The zero polynomial if B vanishes at a root of f.
        """
        def integral(coefficients: Sequence[Fraction]) -> flint.fmpz_poly:
            low_first = [c * self.scale**k for k, c in enumerate(reversed(coefficients))]
            common = math.lcm(*(c.denominator for c in low_first))
            return flint.fmpz_poly([int(c * common) for c in low_first]), common

        (top, top_common), (bottom, bottom_common) = integral(self.top), integral(self.bottom)
        top, bottom = top * bottom_common, bottom * top_common     # -top/bottom is the gain
        f = flint.fmpz_poly(list(self.factor[::-1]))
        drops = top.degree() == bottom.degree()
        points: list[int] = []
        candidate = 1
        while len(points) < len(self.factor):
            if not (drops and top.leading_coefficient() + candidate * bottom.leading_coefficient()
                    == 0):
                points.append(candidate)
            candidate += 1
        return _interpolated(points, [f.resultant(top + t * bottom) for t in points])

    @cached_property
    def gains_at_real_roots(self) -> tuple[sympy.Expr, ...] | None:
        """The gain at each real root of f (by its index), or None when this cannot decide.

        When deg M = deg f, the gains at the deg f roots of f are the deg f distinct roots of
        M, so a gain at a non-real root of f is not real (its conjugate would repeat it): the
        real roots of M are the gains at the real roots of f, and the rank of each among them,
        read from FLINT's balls around the roots of f, is its index as a real root of M. None
        when deg M < deg f or two gains' balls overlap (then :meth:`nearest_real_gain`).
        The balls (:data:`_GAIN_PRECISION` bits) also give each gain's double value, which
        :func:`rootlocus.exactroots.remember_real_roots` keeps for ``numeric``.
        """
        minimal = self.characteristic_polynomial
        if minimal.degree() != len(self.factor) - 1 or minimal.gcd(minimal.derivative()).degree():
            return None     # deg M < deg f: M is a proper factor of it
        with flint.ctx.workprec(_GAIN_PRECISION):
            top = [flint.arb(flint.fmpq(c.numerator, c.denominator)) for c in self.top]
            bottom = [flint.arb(flint.fmpq(c.numerator, c.denominator)) for c in self.bottom]
            balls = []
            for rho in real_root_enclosures(self.factor):
                point = rho * self.scale
                denominator = _horner(bottom, point)
                if denominator.contains(0):
                    return None
                balls.append(-_horner(top, point) / denominator)
            order = sorted(range(len(balls)), key=lambda i: float(balls[i].mid()))
            if any(not balls[i] < balls[j] for i, j in zip(order, order[1:])):
                return None
            basis, factor = scaled_factor(_from_fmpq(minimal))
            rank = {position: index for index, position in enumerate(order)}
            remember_real_roots(factor, {rank[i]: float((balls[i] / basis).mid())
                                         for i in range(len(balls))})
        return tuple(ExactRoot(factor=factor, index=rank[i], scale=basis,
                               value=complex(float(balls[i].mid()), 0.0), is_real=True).expr
                     for i in range(len(balls)))

    @cached_property
    def _real_candidates(self) -> tuple[ExactRoot, ...]:
        return tuple(g for g in polynomial_roots(_from_fmpq(self.minimal_polynomial))
                     if g.is_real)

    def nearest_real_gain(self, value: float) -> sympy.Expr | None:
        """The real root of M nearest ``value`` (the gain to double precision); None when M has
        no real root (the gain is not real, though its double value looked real)."""
        if not self._real_candidates:
            return None
        return min(self._real_candidates, key=lambda g: abs(g.value.real - value)).expr


def _exact_breakaways(den: flint.fmpq_poly, num: flint.fmpq_poly, den_coeffs: list[Fraction],
                      num_coeffs: list[Fraction]) -> list[tuple[BreakawayPoint, float]]:
    """Breakaway points with the double-precision value of each gain, sorted by gain."""
    candidate = num * den.derivative() - num.derivative() * den
    if candidate.is_zero():
        return []
    both = den * num
    while True:  # remove every root shared with d or n (repeated poles and zeros)
        shared = candidate.gcd(both)
        if shared.degree() <= 0:
            break
        candidate = candidate // shared
    found: list[tuple[BreakawayPoint, float, tuple[int, float, float]]] = []

    def real_gain(point: complex) -> complex | None:
        value = _gain_value(den_coeffs, num_coeffs, point)   # exactly where floats overflow
        return None if abs(value.imag) > _GAIN_IMAG_RTOL * max(abs(value), 1e-300) else value

    known: dict[tuple[tuple[int, ...], int], _GainField] = {}
    _, factors = candidate.factor_squarefree()
    for factor, order in factors:
        if factor.degree() <= 0:
            continue
        roots = polynomial_roots(_from_fmpq(factor))
        # Complex roots count only if one of them has a real gain (rare).
        if not any(real_gain(r.value) is not None for r in roots if not r.is_real):
            roots = tuple(r for r in roots if r.is_real)
        for root in roots:
            value = real_gain(root.value)
            if value is None:
                continue
            if root.is_real:
                gain = _gain_at(root, den_coeffs, num_coeffs, known)
            else:
                gain = _gain_field(root, den_coeffs, num_coeffs, known).nearest_real_gain(
                    value.real)
                if gain is None:                # not real after all: no point of the locus
                    continue
            found.append((BreakawayPoint(s=root.expr, gain=gain, multiplicity=order + 1),
                          value.real, _value_key(root.value, root.is_real)))
    found.sort(key=lambda item: (item[1], *item[2]))
    return [(point, gain) for point, gain, _ in found]


def _jw_parts(poly: sympy.Poly) -> tuple[sympy.Poly, sympy.Poly]:
    """Real and imaginary parts of poly(j omega) as polynomials in omega."""
    real = sympy.Integer(0)
    imag = sympy.Integer(0)
    for (power,), coefficient in poly.terms():
        term = coefficient * omega**power
        quarter = power % 4
        if quarter == 0:
            real += term
        elif quarter == 1:
            imag += term
        elif quarter == 2:
            real -= term
        else:
            imag -= term
    return sympy.Poly(real, omega), sympy.Poly(imag, omega)


def _even_odd(coefficients: Sequence[Fraction]) -> tuple[flint.fmpq_poly, flint.fmpq_poly]:
    """E, O with p(j omega) = E(omega**2) + j omega O(omega**2), for p highest power first."""
    even: list[Fraction] = []
    odd: list[Fraction] = []
    for power, c in enumerate(reversed(coefficients)):
        sign = 1 if power % 4 in (0, 1) else -1
        (even if power % 2 == 0 else odd).append(sign * c)
    return _fmpq_poly(even), _fmpq_poly(odd)


def _fmpq_poly(low_first: Sequence[Fraction]) -> flint.fmpq_poly:
    return flint.fmpq_poly([flint.fmpq(c.numerator, c.denominator) for c in low_first] or [0])


def _from_fmpq(poly: flint.fmpq_poly) -> list[Fraction]:
    """Highest power first, as Fractions."""
    return [Fraction(int(c.p), int(c.q)) for c in poly.coeffs()][::-1]


def _exact_crossings(den: Sequence[Fraction],
                     num: Sequence[Fraction]) -> list[tuple[AxisCrossing, float]]:
    """Imaginary-axis crossings with the double-precision value of each gain.

    With d(j w) = Ed(w**2) + j w Od(w**2) and likewise for n, a crossing at w > 0 is a root
    x = w**2 of Od En - Ed On (once the roots of n(j w) and d(j w) are divided out), at the gain
    -(Ed En + x Od On)/(En**2 + x On**2).
    """
    crossings: list[tuple[AxisCrossing, float, float]] = []
    d0, n0 = den[-1], num[-1]
    if len(den) > 1 and d0 != 0 and n0 != 0:
        gain = _rational(-d0 / n0)
        crossings.append((AxisCrossing(omega=sympy.Integer(0), gain=gain),
                          doubles.double(-d0 / n0, "the gain of the crossing at s = 0"), 0.0))

    def finish() -> list[tuple[AxisCrossing, float]]:
        crossings.sort(key=lambda item: (item[2], item[1]))
        return [(crossing, gain) for crossing, gain, _ in crossings]

    d_even, d_odd = _even_odd(den)
    n_even, n_odd = _even_odd(num)
    shift = flint.fmpq_poly([0, 1])
    reduced = d_odd * n_even - d_even * n_odd
    if reduced == 0:
        return finish()
    gain_num = d_even * n_even + shift * d_odd * n_odd
    gain_den = n_even * n_even + shift * n_odd * n_odd
    excluded = gain_den * (d_even * d_even + shift * d_odd * d_odd)
    while reduced.degree() > 0:  # drop omegas where n(j omega) = 0 or d(j omega) = 0
        shared = reduced.gcd(excluded)
        if shared.degree() <= 0:
            break
        reduced = reduced // shared
    if reduced.degree() <= 0:
        return finish()
    top, bottom = _from_fmpq(gain_num), _from_fmpq(gain_den)
    seen: set[tuple[tuple[int, ...], int, int]] = set()
    known: dict[tuple[tuple[int, ...], int], _GainField] = {}
    for root in polynomial_roots(_from_fmpq(reduced)):
        key = (root.factor, root.index, root.scale)
        if not root.is_real or key in seen or root.value.real <= 0:
            continue
        seen.add(key)
        value = root.value.real
        gain = _gain_at(root, top, bottom, known)
        gain_value = _gain_value(top, bottom, value).real
        crossings.append((AxisCrossing(omega=_exact_sqrt(root), gain=gain), gain_value,
                          math.sqrt(value)))
    return finish()


def _exact_sqrt(root: ExactRoot) -> sympy.Expr:
    """The square root of a positive root, written as ``radsimp`` writes it.

    For p + q sqrt(D) whose rational parts share the denominator L > 1 that is
    sqrt(L) sqrt(L p + L q sqrt(D)) / L; for c times a positive ``CRootOf`` r it is
    sqrt(c) sqrt(r), built without sympy asking the root's sign (which would refine it);
    otherwise sqrt(root).
    """
    if isinstance(root.factor_root, sympy.CRootOf):
        half = sympy.Pow(root.factor_root, sympy.S.Half)
        return half if root.scale == 1 else sympy.sqrt(sympy.Integer(root.scale)) * half
    if root.degree == 2:
        p, q, d = _quadratic_parts(root)
        common = math.lcm(p.denominator, q.denominator)
        if p != 0 and abs(d) < FAST_RADICAND_BOUND:
            # p + q sqrt(d) is then a sum sympy takes the square root of without evaluating
            # anything, and sqrt(L) = k sqrt(f) a number it multiplies in front: build the
            # product as sympy's evaluation leaves it
            half = sympy.Pow(radical(p * common, q * common, d), sympy.S.Half, evaluate=False)
            if common == 1:
                return half
            k, f = _square_free(common)
            roots = [half] if f == 1 else [radical(0, 1, f), half]
            return sympy.Mul(sympy.Rational(k, common), *roots, evaluate=False)
        if common > 1:
            inner = radical(p * common, q * common, d)
            return radical(0, 1, common) * sympy.sqrt(inner) / common
    if root.degree == 1:
        value = Fraction(-root.factor[1] * root.scale, root.factor[0])
        return radical(0, Fraction(1, value.denominator), value.numerator * value.denominator)
    return sympy.sqrt(root.expr)

# ====================================================================== float backend
@dataclass(frozen=True)
class _FloatLoop:
    """The root-dependent rules of a floating-point loop, computed with numpy only."""

    poles: list[tuple[Root, int]]
    zeros: list[tuple[Root, int]]
    fixed: list[tuple[Root, int]]
    poles_moving: list[tuple[Root, int]]
    zeros_moving: list[tuple[Root, int]]
    den1: np.ndarray
    num1: np.ndarray
    gain_exponent: int
    """d(s) and n(s) are kept divided by powers of two (:func:`rootlocus.doubles.normalized`),
    so that multiplying them neither underflows nor overflows: a gain computed from them is the
    loop's gain divided by ``2**gain_exponent``."""

    @classmethod
    def build(cls, den: np.ndarray, num: np.ndarray) -> _FloatLoop:
        (den, den_exponent), (num, num_exponent) = doubles.normalized(den), doubles.normalized(num)
        with np.errstate(over="ignore"):
            products = float(np.max(np.abs(den))) * float(np.max(np.abs(num))) * (den.size + 1) ** 2
        if not math.isfinite(products):
            raise LocusRangeError(
                "the coefficients of d(s) and n(s) span more orders of magnitude than double "
                "precision holds (the rules multiply them: d(s) from "
                f"{_smallest(den):g} to {float(np.max(np.abs(den))):g} times 2**{den_exponent}, "
                f"n(s) from {_smallest(num):g} to {float(np.max(np.abs(num))):g} times "
                f"2**{num_exponent}); {doubles.RESCALE}")
        poles, zeros = _float_roots(den, "d(s)"), _float_roots(num, "n(s)")
        moving_poles = list(poles)
        moving_zeros: list[tuple[Root, int]] = []
        fixed: list[tuple[Root, int]] = []
        for zero, z_mult in zeros:
            for index, (pole, p_mult) in enumerate(moving_poles):
                if _close(zero, pole):
                    common = min(z_mult, p_mult)
                    fixed.append((pole, common))
                    moving_poles[index] = (pole, p_mult - common)
                    z_mult -= common
                    break
            if z_mult:
                moving_zeros.append((zero, z_mult))
        moving_poles = [(p, m) for p, m in moving_poles if m]
        if fixed:
            den1 = den[_leading(den)] * np.real(np.poly(_expand(moving_poles))) \
                if moving_poles else den[_leading(den):_leading(den) + 1]
            num1 = num[_leading(num)] * np.real(np.poly(_expand(moving_zeros))) \
                if moving_zeros else num[_leading(num):_leading(num) + 1]
        else:
            den1, num1 = den[_leading(den):], num[_leading(num):]
        return cls(poles=poles, zeros=zeros, fixed=fixed, poles_moving=moving_poles,
                   zeros_moving=moving_zeros, den1=np.atleast_1d(den1), num1=np.atleast_1d(num1),
                   gain_exponent=den_exponent - num_exponent)

    def gain(self, value: float, exponent: int = 0) -> float:
        """The loop's gain for ``value * 2**exponent``, a gain computed from :attr:`den1` and
        :attr:`num1`.

        Raises
        ------
        LocusRangeError
            If that gain lies beyond the range of double precision.
        """
        power = self.gain_exponent + exponent
        with np.errstate(over="ignore"):   # beyond the doubles: refused just below
            gain = float(np.ldexp(value, power))
        if not math.isfinite(gain) or (gain == 0.0) != (value == 0.0):
            raise LocusRangeError(
                f"a gain of this loop, about {doubles.exact_text(Fraction(value) * Fraction(2) ** power)}, "
                "lies beyond the range "
                "of double precision; rescale the model (multiply n(s) or d(s) by a constant) "
                "and try again")
        return gain

    @property
    def real_critical_points(self) -> list[tuple[float, int]]:
        merged: dict[float, int] = {}
        for root, multiplicity in self.poles_moving + self.zeros_moving:
            if isinstance(root, float):
                key = next((p for p in merged if _close(p, root)), root)
                merged[key] = merged.get(key, 0) + multiplicity
        return sorted(merged.items())

    @cached_property
    def breakaway_points(self) -> tuple[BreakawayPoint, ...]:
        den, num = self.den1, self.num1
        candidate = _trim(np.polysub(_polymul(num, np.polyder(den)), _polymul(np.polyder(num), den)))
        if candidate.size <= 1:
            return ()
        special = [r for r, _ in self.poles_moving + self.zeros_moving]
        points = []
        for root, order in _float_roots(candidate):
            if any(_close(root, other, _NEAR_RTOL) for other in special):
                continue
            value = complex(-np.polyval(den, root) / np.polyval(num, root))
            if abs(value.imag) > _GAIN_IMAG_RTOL * abs(value) or value == 0:
                continue
            points.append(BreakawayPoint(s=root, gain=self.gain(value.real), multiplicity=order + 1))
        return tuple(sorted(points, key=lambda p: (p.gain, *_root_key(p.s))))

    @cached_property
    def crossings(self) -> tuple[AxisCrossing, ...]:
        den, num = self.den1, self.num1
        crossings = []
        if den.size > 1 and den[-1] != 0 and num[-1] != 0:
            (top, top_exponent), (bottom, bottom_exponent) = map(math.frexp, (den[-1], num[-1]))
            gain = self.gain(-top / bottom, top_exponent - bottom_exponent)
            crossings.append(AxisCrossing(omega=0.0, gain=gain))
        d_re, d_im = _float_jw_parts(den)
        n_re, n_im = _float_jw_parts(num)
        polynomial = _trim(np.polysub(_polymul(d_im, n_re), _polymul(d_re, n_im)))
        if polynomial.size > 1:
            size = 1.0 + max((abs(r) for r, _ in self.poles_moving + self.zeros_moving), default=0.0)
            for root, _ in _float_roots(polynomial):
                if not isinstance(root, float) or root <= 1e-9 * size:
                    continue
                point = 1j * root
                n_value, d_value = np.polyval(num, point), np.polyval(den, point)
                if abs(n_value) <= _NEAR_RTOL * _scale(num, point) or \
                        abs(d_value) <= _NEAR_RTOL * _scale(den, point):
                    continue
                crossings.append(AxisCrossing(omega=root, gain=self.gain((-d_value / n_value).real)))
        return tuple(sorted(crossings, key=lambda c: (c.omega, c.gain)))

    @cached_property
    def event_gains(self) -> list[float]:
        gains = [p.gain for p in self.breakaway_points] + [c.gain for c in self.crossings]
        if self.den1.size == self.num1.size:
            gains.append(self.gain(-self.den1[0] / self.num1[0]))
        return gains


def _interval(start: Any, end: Any) -> sympy.Interval:
    """``sympy.Interval(start, end)`` for start < end, built without sympy comparing the ends.

    The ends come in increasing order already; comparing two ``CRootOf`` would make sympy
    refine both. Infinite ends are open, as ``sympy.Interval`` makes them.
    """
    return sympy.Basic.__new__(sympy.Interval, sympy.sympify(start), sympy.sympify(end),
                               sympy.true if start == -sympy.oo else sympy.false,
                               sympy.true if end == sympy.oo else sympy.false)


def _leading(coefficients: np.ndarray) -> int:
    nonzero = np.flatnonzero(coefficients)
    return int(nonzero[0]) if nonzero.size else 0


def _polymul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``numpy.polymul`` of two 1-D arrays, without its ``poly1d`` round trip.

    numpy drops the leading zeros of both factors (keeping one zero of an all-zero array) and
    convolves them; so does this, with the same floating-point operations.

    Examples
    --------
    >>> _polymul(np.array([0.0, 1.0, 2.0]), np.array([3.0, 1.0])).tolist()
    [3.0, 7.0, 2.0]
    """
    return np.convolve(_without_leading_zeros(a), _without_leading_zeros(b))


def _without_leading_zeros(coefficients: np.ndarray) -> np.ndarray:
    coefficients = np.atleast_1d(coefficients)
    nonzero = np.flatnonzero(coefficients)
    return coefficients[nonzero[0]:] if nonzero.size else np.zeros(1, coefficients.dtype)


def _smallest(coefficients: np.ndarray) -> float:
    """The smallest nonzero magnitude among ``coefficients`` (0.0 if all are zero)."""
    magnitudes = np.abs(coefficients)
    return float(np.min(magnitudes[magnitudes > 0])) if np.any(magnitudes > 0) else 0.0


def _trim(coefficients: np.ndarray) -> np.ndarray:
    """Drop leading coefficients that are rounding noise (relative to the largest one)."""
    coefficients = np.atleast_1d(np.asarray(coefficients, dtype=float))
    if not np.all(np.isfinite(coefficients)):
        raise LocusRangeError(
            "a polynomial of the rules (the breakaway condition n d' - n' d, or the imaginary-axis "
            "condition) leaves the range of double precision for this loop: its roots span too "
            "many orders of magnitude; rescale the model (change the units of time, s -> c s) "
            "and try again")
    top = float(np.max(np.abs(coefficients))) if coefficients.size else 0.0
    if top == 0.0:
        return coefficients[:1] * 0.0
    keep = np.flatnonzero(np.abs(coefficients) > 1e-12 * top)
    return coefficients[keep[0]:]


def _scale(coefficients: np.ndarray, point: complex) -> float:
    """sum |c_i| |point|**i: the size against which a polynomial value counts as zero."""
    return float(np.polyval(np.abs(coefficients), abs(point))) * 64


def _close(a: complex, b: complex, rtol: float = 1e-6) -> bool:
    return abs(a - b) <= rtol * max(1.0, abs(a), abs(b))


def _float_jw_parts(coefficients: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    powers = np.arange(coefficients.size - 1, -1, -1)
    rotated = coefficients * np.array([1, 1j, -1, -1j])[powers % 4]
    return np.real(rotated).copy(), np.imag(rotated).copy()


def _float_roots(coefficients: np.ndarray, what: str = "a polynomial of the rules") -> list[tuple[Root, int]]:
    """Distinct roots with multiplicities: real ones as float, complex ones as complex
    (``what`` names the polynomial should a root lie beyond double precision's range).

    Copies of an m-fold root, which numpy returns spread over about eps**(1/m), are merged
    when they agree to within 100 eps**(1/m) relative and the first m - 1 derivatives vanish
    at their mean as well; conjugate pairs are made exact.
    """
    raw = doubles.roots(coefficients, what)
    if raw.size == 0:
        return []
    values = [complex(r) for r in raw]
    groups: list[tuple[complex, int]] = []
    unused = list(range(len(values)))
    if _all_apart(raw):
        groups, unused = [(sum([value]) / 1, 1) for value in values], []  # as the loop has them
    while unused:
        first = unused[0]
        by_distance = sorted(unused, key=lambda i: abs(values[i] - values[first]))
        for size in range(len(by_distance), 0, -1):
            members = by_distance[:size]
            mean = sum(values[i] for i in members) / size
            spread = max(abs(values[i] - mean) for i in members)
            if size == 1 or (spread <= 100 * _EPS ** (1 / size) * max(1.0, abs(mean))
                             and _is_multiple_root(coefficients, mean, size)):
                groups.append((mean, size))
                unused = [i for i in unused if i not in members]
                break
    result: list[tuple[Root, int]] = []
    for mean, size in groups:
        if abs(mean.imag) <= _REAL_RTOL * max(1.0, abs(mean)):
            result.append((float(mean.real), size))
        elif mean.imag > 0:
            result.append((mean, size))
            result.append((mean.conjugate(), size))
    # a pair of real copies of a double root may have come back as a complex pair: count them
    counted = sum(m for _, m in result)
    if counted != len(values):
        raise RuntimeError(  # pragma: no cover - numpy returns conjugate pairs exactly
            f"could not group the roots {values} into conjugate pairs; report this polynomial")
    return sorted(result, key=lambda item: _root_key(item[0]))


def _all_apart(roots: np.ndarray) -> bool:
    """True when no two roots are close enough for :func:`_float_roots` to merge any of them.

    A group of m >= 2 copies is merged only if each is within 100 eps**(1/m) max(1, |mean|)
    of the mean, so two of its members are within twice that of each other; with M the largest
    root magnitude, no pair closer than 2 (100 eps**(1/n) max(1, M)) (n roots, m <= n) can be
    in a merged group. Then every root is a group of its own.
    """
    size = roots.size
    if size < 2:
        return True
    bound = 2 * 100 * _EPS ** (1 / size) * max(1.0, float(np.abs(roots).max())) * (1 + 1e-6)
    gaps = np.abs(roots[:, None] - roots[None, :])
    gaps[np.diag_indices(size)] = np.inf
    return bool(gaps.min() > bound)


def _is_multiple_root(coefficients: np.ndarray, point: complex, multiplicity: int) -> bool:
    """True when the first ``multiplicity - 1`` derivatives vanish at ``point`` too (relative)."""
    derivative = np.asarray(coefficients, dtype=float)
    for _ in range(multiplicity - 1):
        derivative = np.polyder(derivative)
        if abs(np.polyval(derivative, point)) > 1e-9 * _scale(derivative, point):
            return False
    return True


def _expand(groups: Sequence[tuple[Root, int]]) -> tuple[Root, ...]:
    return tuple(root for root, multiplicity in groups for _ in range(multiplicity))


def _root_key(root: Root) -> tuple[int, float, float]:
    real = isinstance(root, float) or (isinstance(root, sympy.Expr) and is_real_root(root))
    return _value_key(_approx(root), real)


def _value_key(value: complex, real: bool) -> tuple[int, float, float]:
    """Real roots first, then by real part and imaginary part."""
    return (0 if real else 1, value.real, value.imag)


# ====================================================================== shared helpers
def _check_point(s0: Any) -> None:
    """Refuse anything but one finite number (strings are never parsed).

    A Python int or Fraction is finite however large (as a sympy Integer is); whether it fits
    in a double is asked only where a double is needed, by :func:`_numeric_point`.
    """
    if isinstance(s0, sympy.Basic):
        if not isinstance(s0, sympy.Expr) or s in s0.free_symbols:
            raise InvalidRootError(f"s0 is {s0!r}; give a point of the s-plane, a number")
        if s0.is_number and s0.has(sympy.nan, sympy.oo, -sympy.oo, sympy.zoo):
            raise InvalidRootError(f"s0 is {s0}; give a finite point of the s-plane")
        return
    if isinstance(s0, (str, bytes)) or not_a_number(s0) is not None \
            or not isinstance(s0, (numbers.Number, np.number)):
        raise InvalidRootError(
            f"s0 is {s0!r} of type {type(s0).__name__}; give one point of the s-plane as a "
            "number (int, float, complex, Fraction or a sympy number); strings are never parsed")
    if isinstance(s0, (int, Fraction)):
        return
    try:
        finite = cmath.isfinite(complex(s0))
    except (OverflowError, TypeError, ValueError):
        finite = False
    if not finite:
        raise InvalidRootError(f"s0 is {s0!r}; give a finite point of the s-plane")


def _numeric_point(s0: Any, purpose: str) -> complex:
    """A checked ``s0`` as a complex double, for ``purpose``, which computes in doubles.

    Raises InvalidRootError for an ``s0`` holding symbols and LocusRangeError for one beyond
    double precision's range (above it, or nonzero and below it: an exact ``s0`` whose double
    is 0).
    """
    if isinstance(s0, sympy.Basic) and s0.free_symbols:
        names = ", ".join(sorted(map(str, s0.free_symbols)))
        raise InvalidRootError(f"s0 is {s0}, which holds the symbol(s) {names}; {purpose} needs a "
                               "number: substitute a value for each")
    try:
        point = complex(s0)
    except OverflowError:
        point = complex(math.inf)
    except (TypeError, ValueError):
        raise InvalidRootError(f"s0 is {s0!r}, which is not a number; give a point of the "
                               "s-plane, a number") from None
    if not cmath.isfinite(point) or (point == 0 and _is_nonzero(s0)):
        raise LocusRangeError(f"s0, about {doubles.exact_text(s0)}, lies beyond {doubles.RANGE}, which "
                              f"{purpose} uses; {doubles.RESCALE}")
    return point


def _is_nonzero(s0: Any) -> bool:
    """Whether a checked ``s0`` is certainly not zero (sympy may not know)."""
    return s0.is_zero is False if isinstance(s0, sympy.Basic) else bool(s0 != 0)


@dataclass(frozen=True)
class _ScaledValue:
    """A polynomial's value at a point as point**power * mantissa, without overflow.

    Far from the origin (abs(point) > 1 and the plain value overflows) the polynomial is
    evaluated in w = 1/point, ``mantissa = sum c_j w**j`` for the coefficients c_j highest
    first, with ``power`` its degree. Next to the origin (a nonzero point at which the plain
    value and its size underflow) a polynomial with a root of multiplicity m at 0 is
    point**m q(point), and ``mantissa`` is q(point), with ``power`` m. Elsewhere ``power`` is 0
    and ``mantissa`` the plain value (``numpy.polyval``'s). ``size`` is the same scaling of
    sum abs(c_j) abs(point)**j, the size against which the value counts as zero.

    Examples
    --------
    >>> _ScaledValue.of(np.array([1.0, 1.0, 0.0, 0.0, 0.0]), 1e-200)     # s**4 + s**3
    _ScaledValue(mantissa=(1+0j), size=64.0, power=3)
    """

    mantissa: complex
    size: float
    power: int

    @classmethod
    def of(cls, coefficients: np.ndarray, point: complex) -> _ScaledValue:
        with np.errstate(all="ignore"):
            value, size = complex(np.polyval(coefficients, point)), _scale(coefficients, point)
            if abs(point) <= 1:
                return cls._near_origin(coefficients, point, value, size)
            if cmath.isfinite(value) and math.isfinite(size):
                return cls(mantissa=value, size=size, power=0)
            reversed_ = coefficients[::-1]
            return cls(mantissa=complex(np.polyval(reversed_, 1 / point)),
                       size=_scale(reversed_, 1 / abs(point)), power=len(coefficients) - 1)

    @classmethod
    def _near_origin(cls, coefficients: np.ndarray, point: complex, value: complex,
                     size: float) -> _ScaledValue:
        nonzero = np.flatnonzero(coefficients)
        multiplicity = coefficients.size - 1 - int(nonzero[-1]) if nonzero.size else 0
        if point == 0 or multiplicity == 0 or size >= _SMALLEST_SIZE:
            return cls(mantissa=value, size=size, power=0)
        quotient = coefficients[:coefficients.size - multiplicity]
        with np.errstate(all="ignore"):
            return cls(mantissa=complex(np.polyval(quotient, point)),
                       size=_scale(quotient, point), power=multiplicity)

    @property
    def is_zero(self) -> bool:
        return abs(self.mantissa) <= _EPS * self.size


#: Below this size a value next to the origin is evaluated as point**m q(point): the plain
#: value and its size lose their digits to underflow (the smallest normal double over eps).
_SMALLEST_SIZE = float(np.finfo(float).tiny) / _EPS


def _quotient_phase(n_value: _ScaledValue, d_value: _ScaledValue, point: complex,
                    sign: int) -> float:
    """The phase in (-pi, pi] of -sign n/d from the scaled values of n and d at ``point``.

    The quotient of the plain values when it is a finite nonzero double; otherwise the phases
    of n and d, which stay defined where their values or their quotient overflow.
    """
    if n_value.power == d_value.power == 0:
        with np.errstate(all="ignore"):
            quotient = -sign * n_value.mantissa / d_value.mantissa
        if cmath.isfinite(quotient) and quotient != 0:
            return cmath.phase(quotient)
    angle = (cmath.phase(-sign * n_value.mantissa) - cmath.phase(d_value.mantissa)
             + (n_value.power - d_value.power) * cmath.phase(point))
    wrapped = math.remainder(angle, 2 * math.pi)
    return math.pi if wrapped <= -math.pi else wrapped


def _tolerance(tol: Any) -> float:
    """``tol`` as a finite float >= 0, or InvalidToleranceError naming it."""
    limit = finite_real(tol, "tol", InvalidToleranceError)
    if limit < 0:
        raise InvalidToleranceError(f"tol is {tol!r}, which is negative; pass a finite angle >= 0 "
                                    "in radians, such as 1e-6")
    return limit


def _check_sign(sign: Any) -> int:
    return locus_sign(sign, "pass +1 for the locus of k > 0 or -1 for k < 0")


def _select_gains(gains: Sequence[float], sign: int) -> tuple[float, ...]:
    chosen = sorted(g for g in gains if math.isfinite(g) and g * sign > 0)
    unique: list[float] = []
    for gain in chosen:
        if not unique or abs(gain - unique[-1]) > _DEDUPE_RTOL * max(abs(gain), abs(unique[-1])):
            unique.append(gain)
    return tuple(unique)


def _branch_angles(poles: list[tuple[Root, int]], zeros: list[tuple[Root, int]],
                   pole_values: list[complex], zero_values: list[complex], effective: int,
                   departing: bool) -> dict[Root, tuple[float, ...]]:
    """Departure (or arrival) angles of the branches at each distinct pole (or zero).

    On the locus, sum of angles from the zeros - sum of angles from the poles = target
    (mod 2 pi), with target = pi when the effective sign (sign times that of lc(n)/lc(d)) is
    positive and 0 otherwise. Near an m-fold pole p the m angles theta of s - p solve
    m theta = sum_z arg(p - z) - sum_(other poles) arg(p - p_j) - target (mod 2 pi); near an
    m-fold zero, m theta = target + sum_p arg(z - p) - sum_(other zeros) arg(z - z_i).
    ``pole_values`` and ``zero_values`` are the roots to double precision, in the same order.
    """
    target = math.pi if effective > 0 else 0.0
    own, other = (poles, zeros) if departing else (zeros, poles)
    own_values, other_values = (pole_values, zero_values) if departing else (zero_values,
                                                                              pole_values)
    result: dict[Root, tuple[float, ...]] = {}
    for index, (root, multiplicity) in enumerate(own):
        point = own_values[index]
        same = sum(m * cmath.phase(point - own_values[i])
                   for i, (_, m) in enumerate(own) if i != index)
        opposite = sum(m * cmath.phase(point - value) for (_, m), value in zip(other, other_values))
        if departing:
            total = opposite - same - target
        else:
            total = target + opposite - same
        angles = sorted(_wrap_degrees(math.degrees((total + 2 * math.pi * l) / multiplicity))
                        for l in range(multiplicity))
        result[root] = tuple(angles)
    return result


def _wrap_degrees(angle: float) -> float:
    wrapped = math.fmod(angle, 360.0)
    if wrapped <= -180.0 + 1e-9:
        wrapped += 360.0
    elif wrapped > 180.0 + 1e-9:
        wrapped -= 360.0
    wrapped = round(wrapped, 9)
    return 180.0 if wrapped == -180.0 else wrapped + 0.0


def _render_summary(rules: EvansRules) -> str:
    return "\n".join(_summary_lines(rules))


def _fmt(value: Any) -> str:
    if isinstance(value, sympy.Expr):
        if value.free_symbols or value.is_Integer:
            return str(value)
        if value.is_Rational:
            return f"{value} (= {float(value):.4g})" if value.q < 1000 else f"{float(value):.4g}"
        value = _approx(value)
    if isinstance(value, complex):
        if value.imag == 0:
            return f"{value.real:.4g}"
        sign = "+" if value.imag > 0 else "-"
        return f"{value.real:.4g} {sign} {abs(value.imag):.4g}j"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def _fmt_interval(interval: sympy.Interval) -> str:
    left = "(-oo" if interval.start == -sympy.oo else f"[{_fmt(interval.start)}"
    right = "oo)" if interval.end == sympy.oo else f"{_fmt(interval.end)}]"
    return f"{left}, {right}"


def _summary_lines(rules: EvansRules) -> list[str]:
    loop = rules.openloop
    lines = [f"Locus of d(s) + k n(s) = 0 with n(s) = {loop.num.as_expr()}, d(s) = {loop.den.as_expr()}"]
    has_numbers = rules.kind != "symbolic"
    if has_numbers:
        poles = ", ".join(_fmt(p) for p in rules.poles) or "none"
        zeros = ", ".join(_fmt(z) for z in rules.zeros) or "none"
        lines.append(f"  {rules.branches} branches; poles: {poles}; zeros: {zeros}; "
                     f"{rules.branches_to_infinity} to infinity")
        if rules.fixed_roots:
            lines.append("  fixed roots (common to n and d): "
                         + ", ".join(_fmt(r) for r in rules.fixed_roots))
    else:
        lines.append(f"  {rules.branches} branches, {rules.branches_to_infinity} to infinity; "
                     "substitute numbers for the roots")
    if rules.escape_gain is not None:
        lines.append(f"  a root passes through infinity at K = {_fmt(rules.escape_gain)}")
    for sign, label in ((1, "k > 0"), (-1, "k < 0")):
        lines.append(f"{label}:")
        asymptotes = rules.asymptotes(sign)
        if asymptotes.count == 0:
            lines.append("  asymptotes: none (deg n = deg d)")
        else:
            lines.append("  asymptotes: " + ", ".join(str(a) for a in asymptotes.degrees)
                         + f" deg about {_fmt(asymptotes.centroid)}")
        if not has_numbers:
            continue
        segments = rules.real_axis_segments(sign)
        lines.append("  real axis: " + (", ".join(_fmt_interval(i) for i in segments) or "none"))
        points = [p for p in rules.breakaway_points if numeric(p.gain) * sign > 0]
        lines.append("  breakaway points: " + (", ".join(
            f"s = {_fmt(p.s)} at K = {_fmt(p.gain)} ({p.multiplicity} branches)" for p in points)
            or "none"))
        crossings = [c for c in rules.imaginary_axis_crossings if numeric(c.gain) * sign > 0]
        lines.append("  imaginary-axis crossings: " + (", ".join(
            f"omega = {_fmt(c.omega)} at K = {_fmt(c.gain)}" for c in crossings) or "none"))
        angles = rules.departure_angles(sign)
        lines.append("  departure angles: " + "; ".join(
            f"{_fmt(p)}: " + ", ".join(f"{a:.4g}" for a in values) for p, values in angles.items()))
        if rules.zeros:
            arrivals = rules.arrival_angles(sign)
            if arrivals:
                lines.append("  arrival angles: " + "; ".join(
                    f"{_fmt(z)}: " + ", ".join(f"{a:.4g}" for a in values)
                    for z, values in arrivals.items()))
        gains = rules.event_gains(sign)
        lines.append("  event gains: " + (", ".join(f"{g:.4g}" for g in gains) or "none"))
    return lines


__all__ = [
    "Asymptotes",
    "AxisCrossing",
    "BreakawayPoint",
    "EvansRules",
    "RULES_CACHE_SIZE",
    "check_not_degenerate",
    "clear_rules_cache",
    "evans_rules",
    "omega",
]
