"""Modes of motion from roots: natural frequency, damping ratio, time constant, period.

Each real root lambda is a first-order mode x(t) = x(0) e^(lambda t); each complex-conjugate pair
mu +- j nu is an oscillatory mode with

- natural frequency  omega_n = sqrt(mu^2 + nu^2),
- damping ratio      zeta = -mu / omega_n,
- damped frequency   omega_d = nu = omega_n sqrt(1 - zeta^2),
- time constant      tau = -1 / mu = 1 / (zeta omega_n),
- period             2 pi / omega_d,

because (s - lambda)(s - lambda*) = s^2 - 2 mu s + mu^2 + nu^2 = s^2 + 2 zeta omega_n s + omega_n^2.
The envelope halves every ln 2 / (-mu) seconds when mu < 0 and doubles every ln 2 / mu when mu > 0.

:func:`longitudinal_modes` names the slow pair of a longitudinal quartic the phugoid and the fast
pair the short period; :func:`factor_quartic` and :func:`real_factors` give the corresponding
real factorisations.

Examples
--------
>>> from rootlocus import s
>>> phugoid, short_period = modes(s**4 + 2.57*s**3 + 9.68*s**2 + 0.202*s + 0.145)
>>> round(phugoid.natural_frequency, 4), round(phugoid.damping_ratio, 4)
(0.1228, 0.0692)
>>> round(short_period.natural_frequency, 4), round(short_period.damping_ratio, 4)
(3.1019, 0.4115)
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Literal

import numpy as np
import sympy

from . import doubles
from .errors import (
    InvalidRootError,
    LocusRangeError,
    ModeIdentificationError,
    NotPolynomialError,
    PolynomialDegreeError,
    UnpairedRootError,
)
from .openloop import as_polynomial, coefficient_array
from .scalars import finite_complex, finite_complexes
from .symbols import s

#: Relative size of an imaginary part below which a root counts as real.
_REAL_TOLERANCE = 1e-9
#: Relative distance within which two roots count as complex conjugates of each other.
_CONJUGATE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Mode:
    """One mode of motion: a real root or a complex-conjugate pair of roots.

    Attributes
    ----------
    kind : {"real", "oscillatory"}
    roots : tuple of complex
        The root (real mode) or the pair, the one with positive imaginary part first.
    natural_frequency : float
        omega_n = |lambda|, rad/s (0 for a root at the origin).
    damping_ratio : float or None
        zeta = -Re(lambda) / omega_n: in (-1, 1) for a pair, +1 for a stable real root, -1 for an
        unstable one, None for a root at the origin (where it is undefined).
    damped_frequency : float
        omega_d = Im(lambda) of the upper root, rad/s (0 for a real mode).
    time_constant : float or None
        tau = -1 / Re(lambda), s (1 / (zeta omega_n) for a pair); negative for a growing mode, None
        when Re(lambda) = 0 (a root at the origin or an undamped pair: nothing decays or grows,
        the time constant is infinite).
    period : float or None
        2 pi / omega_d, s, for a pair; None for a real mode.
    time_to_half : float or None
        ln 2 / (-Re(lambda)), s, the time for the amplitude (envelope) to halve; None unless stable.
    time_to_double : float or None
        ln 2 / Re(lambda), s, the time for the amplitude to double; None unless unstable.
    stable : bool
        Re(lambda) < 0: the mode decays. A mode with Re(lambda) = 0 is neutrally stable and not
        ``stable`` (see :attr:`neutrally_stable`).
    """

    kind: Literal["real", "oscillatory"]
    roots: tuple[complex, ...]
    natural_frequency: float
    damping_ratio: float | None
    damped_frequency: float
    time_constant: float | None
    period: float | None
    time_to_half: float | None
    time_to_double: float | None
    stable: bool

    @property
    def real_part(self) -> float:
        """Re(lambda), the decay (negative) or growth (positive) rate, 1/s."""
        return self.roots[0].real

    @property
    def neutrally_stable(self) -> bool:
        """Re(lambda) = 0: neither decays nor grows (a root at 0 or an undamped oscillation)."""
        return self.real_part == 0.0

    @property
    def quadratic(self) -> tuple[float, float, float]:
        """(1, 2 zeta omega_n, omega_n^2) of the pair, highest power first (pairs only).

        Raises
        ------
        ModeIdentificationError
            For a real mode.
        LocusRangeError
            If 2 zeta omega_n or omega_n^2 lies beyond double precision's range (a pair whose
            natural frequency is beyond 1.3e154 or below 2.2e-162), though zeta and omega_n
            do not.
        """
        if self.kind != "oscillatory":
            raise ModeIdentificationError(
                "a real mode has a linear factor s - lambda, not a quadratic one; use real_factors")
        mu, omega_n = self.real_part, self.natural_frequency
        return (1.0, *_quadratic_coefficients(self.roots, (mu, mu), (omega_n, omega_n)))


@dataclass(frozen=True)
class LongitudinalModes:
    """The two oscillatory modes of a longitudinal quartic: the slow phugoid and the fast short period."""

    phugoid: Mode
    short_period: Mode


def modes(poly_or_roots: sympy.Poly | sympy.Expr | Sequence[complex] | np.ndarray) -> tuple[Mode, ...]:
    """The modes of a polynomial (its roots) or of a list of roots, sorted by natural frequency.

    Parameters
    ----------
    poly_or_roots
        A polynomial in ``s`` with numeric coefficients (``Poly`` or expression), or a sequence of
        roots (complex roots must come with their conjugates).

    Returns
    -------
    tuple of Mode
        One per real root and one per complex-conjugate pair, by increasing natural frequency.

    Raises
    ------
    UnpairedRootError
        If a complex root has no conjugate among the roots.
    InvalidRootError
        If a root is not a finite number, or the argument is neither a polynomial nor a sequence.
    PolynomialDegreeError
        For a constant polynomial or an empty sequence (no roots).
    SymbolicCoefficientsError
        If the polynomial has symbolic coefficients.
    LocusRangeError
        If a number of a mode lies beyond double precision's range (the time constant of a
        root within 1e-308 of the imaginary axis, the natural frequency of a pair beyond
        1.3e308).

    Examples
    --------
    >>> from rootlocus import s
    >>> [m.kind for m in modes(s**3 + 3*s**2 + 4*s + 2)]
    ['real', 'oscillatory']
    >>> modes([0.0])[0].time_constant is None
    True
    >>> undamped = modes([2j, -2j])[0]
    >>> undamped.damping_ratio, undamped.time_constant, round(undamped.period, 4)
    (0.0, None, 3.1416)
    """
    return _modes_of(_roots_of(poly_or_roots, "modes", "poly_or_roots"))


def _modes_of(roots: list[complex]) -> tuple[Mode, ...]:
    for root in roots:
        if not math.isfinite(math.hypot(root.real, root.imag)):
            raise LocusRangeError(f"the root {root:.6g} has a magnitude |lambda| (its natural "
                                  f"frequency) beyond {doubles.RANGE}; {doubles.RESCALE}")
    found = [_real_mode(r) for r in roots if abs(r.imag) <= _REAL_TOLERANCE * max(1.0, abs(r))]
    upper = [r for r in roots if r.imag > _REAL_TOLERANCE * max(1.0, abs(r))]
    lower = [r for r in roots if -r.imag > _REAL_TOLERANCE * max(1.0, abs(r))]
    for root in sorted(upper, key=lambda r: (abs(r), r.real)):
        if not lower:
            raise UnpairedRootError(_unpaired_message(root))
        match = min(range(len(lower)), key=lambda i: abs(lower[i] - root.conjugate()))
        if abs(lower[match] - root.conjugate()) > _CONJUGATE_TOLERANCE * max(1.0, abs(root)):
            raise UnpairedRootError(_unpaired_message(root))
        found.append(_pair_mode(root, lower.pop(match)))
    if lower:
        raise UnpairedRootError(_unpaired_message(lower[0]))
    return tuple(sorted(found, key=lambda m: (m.natural_frequency, m.kind == "oscillatory",
                                              m.real_part)))


def longitudinal_modes(quartic: sympy.Poly | sympy.Expr) -> LongitudinalModes:
    """Name the slow oscillatory pair of a quartic the phugoid and the fast one the short period.

    Raises
    ------
    PolynomialDegreeError
        If the polynomial is not of degree 4.
    ModeIdentificationError
        If its roots are not two complex-conjugate pairs.

    Examples
    --------
    >>> from rootlocus.aircraft import example_quartic
    >>> lon = longitudinal_modes(example_quartic())
    >>> round(lon.phugoid.period, 1), round(lon.short_period.period, 2)
    (51.3, 2.22)
    """
    poly = _quartic(quartic, "longitudinal_modes")
    found = modes(poly)
    pairs = [m for m in found if m.kind == "oscillatory"]
    if len(pairs) != 2:
        roots = ", ".join(f"{r:.4g}" for m in found for r in m.roots)
        raise ModeIdentificationError(
            f"the roots of {poly.as_expr()} are {roots}: {len(pairs)} oscillatory pair(s), but a "
            "phugoid and a short period need two; look at modes(...) instead")
    return LongitudinalModes(phugoid=pairs[0], short_period=pairs[1])


def real_factors(poly: sympy.Poly | sympy.Expr | Sequence[complex]) -> tuple[sympy.Poly, ...]:
    """The monic real irreducible factors of a numeric polynomial, by increasing natural frequency.

    A linear factor s - lambda per real root and a quadratic s^2 + 2 zeta omega_n s + omega_n^2
    per complex-conjugate pair, with float coefficients. Their product is the polynomial divided by
    its leading coefficient.

    Parameters
    ----------
    poly
        A polynomial in ``s`` with numeric coefficients, or a sequence of its roots.

    Raises
    ------
    LocusRangeError
        If a number of a mode (see :func:`modes`) or a coefficient of a factor lies beyond
        double precision's range (omega_n^2 of a pair whose omega_n is beyond 1.3e154 or below
        2.2e-162).

    Examples
    --------
    >>> from rootlocus import s
    >>> [[round(float(c), 9) for c in f.all_coeffs()] for f in real_factors(s**3 + 3*s**2 + 4*s + 2)]
    [[1.0, 1.0], [1.0, 2.0, 2.0]]
    """
    return tuple(_factor(mode) for mode in _modes_of(_roots_of(poly, "real_factors", "poly")))


def factor_quartic(quartic: sympy.Poly | sympy.Expr) -> tuple[sympy.Poly, sympy.Poly]:
    """Two monic real quadratics, slow one first, whose product is the (monic) quartic.

    Each complex-conjugate pair gives one quadratic; real roots are paired with each other by
    increasing magnitude. A quartic that is not monic is divided by its leading coefficient first.

    Raises
    ------
    PolynomialDegreeError
        If the polynomial is not of degree 4.
    LocusRangeError
        If a coefficient of a quadratic lies beyond double precision's range.

    Examples
    --------
    >>> from rootlocus.aircraft import example_quartic
    >>> slow, fast = factor_quartic(example_quartic())
    >>> [round(float(c), 4) for c in slow.all_coeffs()], [round(float(c), 3) for c in fast.all_coeffs()]
    ([1.0, 0.017, 0.0151], [1.0, 2.553, 9.622])
    """
    poly = _quartic(quartic, "factor_quartic")
    found = modes(poly)
    quadratics = [_factor(m) for m in found if m.kind == "oscillatory"]
    real = sorted((m.roots[0].real for m in found if m.kind == "real"), key=lambda r: (abs(r), r))
    for first, second in zip(real[::2], real[1::2]):
        a1, a0 = _quadratic_coefficients((complex(first), complex(second)), (first, second),
                                         (first, second))
        quadratics.append(_monic([_coefficient(a1), _coefficient(a0)]))
    slow, fast = sorted(quadratics, key=lambda q: (abs(float(q.all_coeffs()[-1])),
                                                   float(q.all_coeffs()[1])))
    return slow, fast


def _factor(mode: Mode) -> sympy.Poly:
    if mode.kind == "real":
        return _monic([_coefficient(-mode.real_part)])
    _, a1, a0 = mode.quadratic
    return _monic([_coefficient(a1), _coefficient(a0)])


def _quadratic_coefficients(roots: tuple[complex, ...], terms: tuple[float, float],
                            factors: tuple[float, float]) -> tuple[float, float]:
    """-(x + y) and u * v for (x, y) = ``terms`` and (u, v) = ``factors``: the coefficients of
    s and 1 of the monic quadratic factor with ``roots``, or LocusRangeError naming the roots
    and the coefficient's size when one lies beyond double precision's range (it overflows, or
    the product of nonzero factors underflows to 0)."""
    a1, a0 = -(terms[0] + terms[1]), factors[0] * factors[1]
    if math.isfinite(a1) and math.isfinite(a0) and (a0 != 0.0 or 0.0 in factors):
        return a1, a0
    if math.isfinite(a1):
        power, value = 0, Fraction(factors[0]) * Fraction(factors[1])
    else:
        power, value = 1, -(Fraction(terms[0]) + Fraction(terms[1]))
    shown = " and ".join(f"{root:.6g}" for root in roots)
    raise LocusRangeError(
        f"the coefficient of s**{power} of the quadratic factor of the roots {shown}, about "
        f"{doubles.exact_text(value)}, lies beyond {doubles.RANGE}; {doubles.RESCALE}")


def _monic(coefficients: list[sympy.Expr]) -> sympy.Poly:
    """s**n + c_1 s**(n-1) + ... in the domain sympy picks for these coefficients: RR (named,
    so that sympy does not build a new real field for every factor) when one is a Float."""
    if any(isinstance(c, sympy.Float) for c in coefficients):
        return sympy.Poly([1, *coefficients], s, domain=sympy.RR)
    return sympy.Poly([1, *coefficients], s)


def _coefficient(value: float) -> sympy.Expr:
    # a Float, but an exact 0 for zero, as sympy makes of a term 0.0 * s^k
    return sympy.Float(value) if value != 0.0 else sympy.Integer(0)


def _quartic(quartic: sympy.Poly | sympy.Expr, caller: str) -> sympy.Poly:
    if isinstance(quartic, (Sequence, np.ndarray)) and not isinstance(quartic, (str, bytes)):
        raise NotPolynomialError(
            f"{caller} takes a quartic in s (a sympy Poly or expression), not a "
            f"{type(quartic).__name__}; for a list of roots use modes(...)")
    poly = as_polynomial(quartic, "quartic", f"{caller}(quartic)")
    if poly.degree() != 4:
        raise PolynomialDegreeError(
            f"{poly.as_expr()} has degree {poly.degree()}; {caller} needs a quartic")
    return poly


def _roots_of(value: sympy.Poly | sympy.Expr | Sequence[complex] | np.ndarray,
              caller: str, argument: str) -> list[complex]:
    """The roots of a polynomial or a sequence of roots passed as ``argument`` of ``caller``,
    as complex doubles; messages name the argument."""
    if isinstance(value, (sympy.Poly, sympy.Basic)):
        poly = as_polynomial(value, "the polynomial", f"{caller}(...)")
        if poly.degree() < 1:
            raise PolynomialDegreeError(
                f"{poly.as_expr()} is a constant; it has no roots and so no modes")
        return [complex(r) for r in doubles.roots(coefficient_array(poly, "the polynomial"),
                                                  "the polynomial")]
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise InvalidRootError(
            f"{caller} takes a polynomial in s or a sequence of roots, not {type(value).__name__}")
    if isinstance(value, np.ndarray) and value.ndim != 1:
        raise InvalidRootError(
            f"the roots are an array of shape {value.shape}; give a 1-D sequence of roots")
    if isinstance(value, np.ndarray) and value.dtype.kind in "iufc" and value.size:
        return finite_complexes(value, argument, InvalidRootError).tolist()
    roots: list[complex] = []
    for item in value.tolist() if isinstance(value, np.ndarray) else value:
        if isinstance(item, bool) or not isinstance(item, (numbers.Number, sympy.Expr)):
            raise InvalidRootError(f"the root {item!r} is not a number; give numbers (complex allowed)")
        roots.append(finite_complex(item, "a root", InvalidRootError))
    if not roots:
        raise PolynomialDegreeError("no roots were given, so there are no modes")
    return roots


def _real_mode(root: complex) -> Mode:
    mu = float(root.real)
    return _within_range(Mode(kind="real", roots=(complex(mu, 0.0),), natural_frequency=abs(mu),
                              damping_ratio=None if mu == 0.0 else (1.0 if mu < 0.0 else -1.0),
                              damped_frequency=0.0, period=None, **_growth(mu)))


def _pair_mode(upper: complex, lower: complex) -> Mode:
    mu = upper.real / 2.0 + lower.real / 2.0        # halves first: the sum may overflow
    nu = upper.imag / 2.0 - lower.imag / 2.0
    omega_n = math.hypot(mu, nu)
    return _within_range(Mode(kind="oscillatory", roots=(complex(mu, nu), complex(mu, -nu)),
                              natural_frequency=omega_n, damping_ratio=-mu / omega_n,
                              damped_frequency=nu, period=2.0 * math.pi / nu, **_growth(mu)))


_LN2 = math.log(2.0)


def _growth(mu: float) -> dict[str, float | bool | None]:
    # Python floats: a quotient beyond the doubles is inf, without numpy's warning
    return {
        "time_constant": None if mu == 0.0 else -1.0 / mu,
        "time_to_half": _LN2 / -mu if mu < 0.0 else None,
        "time_to_double": _LN2 / mu if mu > 0.0 else None,
        "stable": mu < 0.0,
    }


def _within_range(mode: Mode) -> Mode:
    """``mode`` itself, or LocusRangeError naming the first of its numbers (a time constant of
    a root within 1e-308 of the imaginary axis, the natural frequency of a pair beyond 1.3e308)
    that lies beyond double precision's range."""
    for name in ("natural_frequency", "time_constant", "period", "time_to_half",
                 "time_to_double"):
        value = getattr(mode, name)
        if value is not None and not math.isfinite(value):
            roots = " and ".join(f"{root:.6g}" for root in mode.roots)
            raise LocusRangeError(
                f"the {name.replace('_', ' ')} of the mode of {roots} lies beyond "
                f"{doubles.RANGE}; {doubles.RESCALE}")
    return mode


def _unpaired_message(root: complex) -> str:
    return (f"the complex root {root:.6g} has no complex conjugate among the roots; roots of a "
            "real polynomial come in pairs, give both")


__all__ = ["Mode", "LongitudinalModes", "modes", "longitudinal_modes", "real_factors",
           "factor_quartic"]
