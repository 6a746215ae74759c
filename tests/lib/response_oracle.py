"""Closed-loop responses in mpmath, from partial fractions at 700 digits: the reference the stiff
loops' tests hold the library to.

The roots of d + k n (its coefficients taken exactly as the doubles they are) are polished by
Newton's method from :func:`rootlocus.rootscales.graded_roots`; the oracle answers only where
they are distinct and their sum is that of the polynomial, and returns None otherwise.
"""

from __future__ import annotations

import mpmath
import numpy as np

from rootlocus.rootscales import graded_roots

DIGITS = 700


def exact_roots(coefficients: list) -> list | None:
    """The roots of a monic mpmath polynomial (highest power first), distinct, or None."""
    degree = len(coefficients) - 1
    derivative = [c * (degree - i) for i, c in enumerate(coefficients[:-1])]
    floats = np.array([float(c) for c in coefficients])
    if not np.all(np.isfinite(floats)) or floats[-1] == 0:
        return None
    roots = []
    for start in graded_roots(floats / np.abs(floats).max()):
        z = mpmath.mpc(complex(start))
        for _ in range(200):
            step = mpmath.polyval(coefficients, z) / mpmath.polyval(derivative, z)
            z -= step
            if abs(step) <= abs(z) * mpmath.mpf(10) ** (20 - DIGITS):
                break
        roots.append(z)
    largest = max(abs(r) for r in roots)
    distinct = all(abs(a - b) > mpmath.mpf(10) ** -8 * max(abs(a), abs(b))
                   for i, a in enumerate(roots) for b in roots[:i])
    if not distinct or abs(sum(roots) + coefficients[1]) > mpmath.mpf(10) ** -30 * largest:
        return None
    return roots


def response(den: list[float], num: list[float], gain: float, times: np.ndarray,
             kind: str) -> list | None:
    """y(t) of the closed loop d + k n at ``times``: ``"initial"`` (p(D) y = 0, y(0) = 1) or
    ``"step"`` (of k n / (d + k n)); None where the oracle cannot vouch for its roots."""
    with mpmath.workdps(DIGITS):
        numerator = [0.0] * (len(den) - len(num)) + list(num)
        closed = [mpmath.mpf(a) + mpmath.mpf(gain) * mpmath.mpf(b) for a, b in zip(den, numerator)]
        leading = closed[0]
        closed = [c / leading for c in closed]
        roots = exact_roots(closed)
        if roots is None:
            return None
        degree = len(closed) - 1
        derivative = [c * (degree - i) for i, c in enumerate(closed[:-1])]
        if kind == "initial":
            weights = [mpmath.polyval(closed[:degree], r) / mpmath.polyval(derivative, r)
                       for r in roots]
            constant = mpmath.mpf(0)
        else:
            if any(r == 0 for r in roots):
                return None
            top = [mpmath.mpf(gain) * mpmath.mpf(b) / leading for b in numerator]
            weights = [mpmath.polyval(top, r) / (r * mpmath.polyval(derivative, r)) for r in roots]
            constant = mpmath.polyval(top, 0) / closed[-1]
        return [mpmath.re(constant + sum(w * mpmath.exp(r * mpmath.mpf(float(t)))
                                         for w, r in zip(weights, roots))) for t in times]


def natural_size(den: list[float], num: list[float], gain: float, outputs: list,
                 kind: str) -> float:
    """The size a response's error is measured against: its largest |y|, and for a step its
    final value |T(0)| and its direct term, for the free response 1 (y(0)): the scale the
    matrix exponentials' errors are relative to."""
    with mpmath.workdps(60):
        sizes = [max(abs(y) for y in outputs)]
        closed_zero = mpmath.mpf(den[-1]) + mpmath.mpf(gain) * mpmath.mpf(num[-1])
        if kind == "step":
            if closed_zero != 0:
                sizes.append(abs(mpmath.mpf(gain) * mpmath.mpf(num[-1]) / closed_zero))
            if len(num) == len(den):
                sizes.append(abs(mpmath.mpf(gain) * mpmath.mpf(num[0])
                                 / (mpmath.mpf(den[0]) + mpmath.mpf(gain) * mpmath.mpf(num[0]))))
        else:
            sizes.append(mpmath.mpf(1))
        return float(max(sizes))
