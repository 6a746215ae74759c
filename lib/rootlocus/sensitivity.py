"""Root sensitivity: how fast each closed-loop root moves as the gain changes.

A root lambda(k) of p(s, k) = d(s) + k n(s) moves with k. Differentiating p(lambda(k), k) = 0,

    p'(lambda) dlambda/dk + n(lambda) = 0,   so   dlambda/dk = -n(lambda) / p'(lambda),

with p' = d' + k n' the derivative in s; at k = 0 the roots are the poles and this is
-n(lambda)/d'(lambda). The derivative is the tangent of the locus at the root (its direction is the
branch's direction of travel) and it is infinite at a breakaway point, where p' = 0 too and
two branches meet. Here the two roots move towards each other, to meet at s = -1 for k = 1. :func:`root_sensitivity` evaluates it at the roots of one gain.

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> result = root_sensitivity(OpenLoop(num=1, den=s * (s + 2)), 0.5)
>>> result.roots.round(6).tolist(), result.derivatives.round(6).tolist()
([(-1.707107+0j), (-0.292893+0j)], [(0.707107+0j), (-0.707107+0j)])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy

from . import doubles
from .arguments import require_openloop
from .closedloop import closed_loop_coefficients, real_gain
from .errors import LocusRangeError
from .openloop import OpenLoop


@dataclass(frozen=True, eq=False)
class RootSensitivity:
    """The closed-loop roots at one gain and their derivatives dlambda/dk.

    Attributes
    ----------
    openloop : OpenLoop
    gain : float
    roots : numpy.ndarray
        The roots of d + k n, sorted by real part, then imaginary part.
    derivatives : numpy.ndarray
        dlambda/dk at each root (``inf`` where p'(lambda) = 0, a multiple root).
    """

    openloop: OpenLoop
    gain: float
    roots: np.ndarray
    derivatives: np.ndarray


def root_sensitivity(openloop: OpenLoop, gain: Any) -> RootSensitivity:
    """dlambda/dk = -n(lambda)/p'(lambda) at every root lambda of p = d + k n, for one gain.

    Parameters
    ----------
    openloop
        The open loop k n(s)/d(s), numeric coefficients.
    gain
        The gain k, a finite real number.

    Returns
    -------
    RootSensitivity

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an OpenLoop.
    InvalidGainsError
        If ``gain`` is not a finite real number, or the leading coefficient of d + k n vanishes
        at it (a root goes to infinity), as :func:`rootlocus.closedloop.closed_loop_responses`
        refuses it.
    LocusRangeError
        If a root of d + k n lies beyond double precision's range, or a derivative is nonzero
        but below it (n(lambda) is not 0, yet -n(lambda)/p'(lambda) rounds to 0).

    Examples
    --------
    At a breakaway point the sensitivity is infinite:

    >>> from rootlocus import OpenLoop, s
    >>> root_sensitivity(OpenLoop(num=1, den=s * (s + 2)), 1.0).derivatives
    array([inf+0.j, inf+0.j])
    """
    require_openloop(openloop, "root_sensitivity")
    k = real_gain(gain)
    closed, divisor = closed_loop_coefficients(openloop, k)
    roots = doubles.roots(closed, f"d(s) + k n(s) at k = {k:g}").astype(complex)
    roots = roots[np.lexsort((roots.imag, roots.real))]
    slope = np.polyval(np.polyder(closed), roots)
    n_values = np.polyval(openloop.num_array / divisor, roots)
    size = np.polyval(np.abs(np.polyder(closed)), np.abs(roots)) + 1.0
    multiple = np.abs(slope) <= 1e-7 * size
    with np.errstate(divide="ignore", invalid="ignore"):
        derivatives = np.where(multiple, complex(np.inf, 0.0), -n_values / np.where(multiple, 1.0, slope))
    _refuse_underflow(derivatives, n_values, slope, roots)
    return RootSensitivity(openloop=openloop, gain=k, roots=roots, derivatives=derivatives)


def _refuse_underflow(derivatives: np.ndarray, n_values: np.ndarray, slope: np.ndarray,
                      roots: np.ndarray) -> None:
    """LocusRangeError naming the first derivative that is 0 though n(lambda) is not: its true
    value, n(lambda)/p'(lambda), is nonzero and below double precision's range."""
    lost = np.flatnonzero((derivatives == 0) & (n_values != 0))
    if lost.size:
        index = int(lost[0])
        size = _exact_size(n_values[index]) / _exact_size(slope[index])
        raise LocusRangeError(
            f"the root sensitivity dlambda/dk at the root {roots[index]:.6g}, of size about "
            f"{doubles.exact_text(size)}, lies beyond {doubles.RANGE}; {doubles.RESCALE}")


def _exact_size(value: complex) -> sympy.Expr:
    """|value| of a complex double, exactly (no overflow or underflow on the way)."""
    return sympy.sqrt(sympy.Rational(value.real) ** 2 + sympy.Rational(value.imag) ** 2)


__all__ = ["RootSensitivity", "root_sensitivity"]
