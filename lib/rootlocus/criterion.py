"""The angle criterion at a test point, as the construction a student draws by hand.

A point s0 is on the locus of d(s) + k n(s) = 0 when k = -d(s0)/n(s0) is real, that is when
the phase of n(s0)/d(s0) is 180 deg (k > 0) or 0 deg (k < 0). Written with the poles p_i and
zeros z_j of the open loop and the sign of its leading coefficients,

    arg n(s0)/d(s0) = sum_j arg(s0 - z_j) - sum_i arg(s0 - p_i) + arg(lc(n)/lc(d)),

each term the angle of the vector from a pole or zero to s0. :func:`angle_construction`
returns those vectors, their angles and the sum against its target.

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> construction = angle_construction(OpenLoop(num=1, den=s * (s + 2)), -1 + 1j)
>>> [round(v.angle, 6) for v in construction.vectors]
[45.0, 135.0]
>>> construction.total, construction.target, construction.on_locus
(180.0, 180.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from . import doubles
from .arguments import require_openloop
from .errors import InvalidRootError, UndefinedGainError
from .evans import evans_rules
from .openloop import OpenLoop
from .scalars import finite_complex, locus_sign

#: A test point closer than this (relative to the largest pole or zero) to one of them is on it.
_AT_SINGULARITY = 1e-9


@dataclass(frozen=True)
class AngleVector:
    """The vector from one pole or zero to the test point.

    Attributes
    ----------
    kind : {"pole", "zero"}
    origin : complex
        The pole or zero.
    angle : float
        arg(s0 - origin) in degrees, in (-180, 180].
    length : float
        |s0 - origin|.
    """

    kind: Literal["pole", "zero"]
    origin: complex
    angle: float
    length: float


@dataclass(frozen=True)
class AngleConstruction:
    """The angle criterion worked out at one test point.

    Attributes
    ----------
    openloop : OpenLoop
    point : complex
        The test point s0.
    sign : int
        +1 (the target is 180 deg, k > 0) or -1 (0 deg, k < 0).
    vectors : tuple of AngleVector
        Poles first, then zeros, each in the order of ``numpy.roots``.
    leading : float
        arg(lc(n)/lc(d)) in degrees: 0 or 180.
    total : float
        Zero angles minus pole angles plus ``leading``, wrapped to (-180, 180].
    target : float
        180.0 for k > 0, 0.0 for k < 0.
    error : float
        ``total - target`` wrapped to (-180, 180].
    gain : complex
        -d(s0)/n(s0), real when s0 is on a locus (the magnitude criterion).
    on_locus : bool
        True when |error| <= 1e-6 deg.
    """

    openloop: OpenLoop
    point: complex
    sign: int
    vectors: tuple[AngleVector, ...]
    leading: float
    total: float
    target: float
    error: float
    gain: complex
    on_locus: bool


def angle_construction(openloop: OpenLoop, point: Any, sign: int = +1) -> AngleConstruction:
    """The vectors from every pole and zero to ``point``, their angles and the criterion.

    Parameters
    ----------
    openloop
        The open loop k n(s)/d(s), numeric coefficients.
    point
        The test point s0 (a number; not a pole or zero).
    sign
        +1 to test against 180 deg (k > 0), -1 against 0 deg (k < 0).

    Returns
    -------
    AngleConstruction

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an OpenLoop.
    LocusSignError
        If ``sign`` is not +1 or -1.
    InvalidRootError
        If ``point`` is not a finite number.
    UndefinedGainError
        If ``point`` is a pole or a zero (an angle from it is not defined).
    LocusRangeError
        If the gain at ``point`` (or ``point`` itself) lies beyond double precision's range.
    SymbolicCoefficientsError
        If the open loop holds symbols.

    Examples
    --------
    The lecture's k = a0 loop at a point near the phugoid that misses its k > 0 locus:

    >>> from rootlocus import OpenLoop
    >>> loop = OpenLoop.from_coeffs(num=[1], den=[1, 2.57, 9.68, 0.202, 0])
    >>> off = angle_construction(loop, -0.05 + 0.2j)
    >>> len(off.vectors), off.on_locus
    (4, False)
    >>> round(off.error, 1)
    -25.3
    """
    require_openloop(openloop, "angle_construction")
    sign = locus_sign(sign, "pass +1 (target 180 deg) or -1 (target 0 deg)")
    s0 = finite_complex(point, "the test point", InvalidRootError)
    den, num = openloop.den_array, openloop.num_array
    poles, zeros = doubles.roots(den, "d(s)"), doubles.roots(num, "n(s)")
    scale = max(1.0, float(np.abs(np.concatenate([poles, zeros])).max(initial=0.0)))
    vectors: list[AngleVector] = []
    for kind, roots in (("pole", poles), ("zero", zeros)):
        for root in roots:
            delta = s0 - complex(root)
            if abs(delta) <= _AT_SINGULARITY * scale:
                raise UndefinedGainError(
                    f"the test point {s0} is the {kind} {complex(root):.6g}: the angle from it "
                    "is not defined; test a point near it instead")
            vectors.append(AngleVector(kind=kind, origin=complex(root),
                                       angle=_wrap(math.degrees(math.atan2(delta.imag, delta.real))),
                                       length=abs(delta)))
    leading = 0.0 if num[np.flatnonzero(num)[0]] / den[0] > 0 else 180.0
    total = _wrap(sum(v.angle for v in vectors if v.kind == "zero")
                  - sum(v.angle for v in vectors if v.kind == "pole") + leading)
    target = 180.0 if sign > 0 else 0.0
    error = _wrap(total - target)
    gain = evans_rules(openloop).gain_at(s0)
    return AngleConstruction(openloop=openloop, point=s0, sign=sign, vectors=tuple(vectors),
                             leading=leading, total=total, target=target, error=error,
                             gain=gain, on_locus=abs(error) <= 1e-6)


def _wrap(degrees: float) -> float:
    """An angle in degrees brought into (-180, 180]."""
    wrapped = math.fmod(degrees, 360.0)
    if wrapped <= -180.0:
        wrapped += 360.0
    elif wrapped > 180.0:
        wrapped -= 360.0
    if abs(abs(wrapped) - 180.0) < 1e-9:
        return 180.0 if abs(wrapped) > 0 else wrapped
    return wrapped + 0.0


__all__ = ["AngleConstruction", "AngleVector", "angle_construction"]
