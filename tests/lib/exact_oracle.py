"""The exact backend of Evans' rules as it was before FLINT isolated the roots: sympy's own
``all_roots`` / ``real_roots``, ``subs`` and ``radsimp``. Kept here only as the oracle that
the exact rules must still agree with (see test_exact_oracle.py)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy

from rootlocus.approx import numeric
from rootlocus.evans import AxisCrossing, BreakawayPoint, omega
from rootlocus.symbols import s

_K = sympy.Symbol("K")
_GAIN_IMAG_RTOL = 1e-6
Root = sympy.Expr | float | complex


def _root_key(root: Root) -> tuple[int, float, float]:
    value = _approx(root)
    is_complex = 0 if (isinstance(root, float) or (isinstance(root, sympy.Expr) and root.is_real)) else 1
    return (is_complex, value.real, value.imag)


@dataclass(frozen=True)
class ExactLoop:
    """The root-dependent rules of a loop with rational coefficients, computed by sympy.

    Every polynomial is factored and its roots isolated once; their double-precision values
    (for sorting and for the numeric parts of the rules) come from :func:`numeric`, never
    from sympy's refinement.
    """

    poles: tuple[sympy.Expr, ...]
    zeros: tuple[sympy.Expr, ...]
    fixed: tuple[sympy.Expr, ...]
    moving_poles: list[tuple[sympy.Expr, int]]
    moving_zeros: list[tuple[sympy.Expr, int]]
    real_critical_points: list[tuple[sympy.Expr, int]]
    breakaway_points: tuple[BreakawayPoint, ...]
    crossings: tuple[AxisCrossing, ...]
    breakaway_gains: tuple[float, ...]
    crossing_gains: tuple[float, ...]

    @classmethod
    def build(cls, den: sympy.Poly, num: sympy.Poly) -> ExactLoop:
        common = sympy.gcd(den, num)
        if common.degree() > 0:
            den1, num1 = den.quo(common), num.quo(common)
            poles, zeros, fixed = _exact_roots(den), _exact_roots(num), _exact_roots(common)
            moving_pole_roots, moving_zero_roots = _exact_roots(den1), _exact_roots(num1)
        else:
            den1, num1 = den, num
            poles, zeros, fixed = _exact_roots(den), _exact_roots(num), ()
            moving_pole_roots, moving_zero_roots = poles, zeros
        moving_poles, moving_zeros = _grouped(moving_pole_roots), _grouped(moving_zero_roots)
        real_points = sorted(((r, m) for r, m in moving_poles + moving_zeros if r.is_real),
                             key=lambda item: numeric(item[0]))
        merged: list[tuple[sympy.Expr, int]] = []
        for root, multiplicity in real_points:
            if merged and merged[-1][0] == root:
                merged[-1] = (root, merged[-1][1] + multiplicity)
            else:
                merged.append((root, multiplicity))
        breakaways = _exact_breakaways(den1, num1)
        crossings = _exact_crossings(den1, num1)
        return cls(
            poles=poles, zeros=zeros, fixed=fixed,
            moving_poles=moving_poles, moving_zeros=moving_zeros, real_critical_points=merged,
            breakaway_points=tuple(p for p, _ in breakaways),
            crossings=tuple(c for c, _ in crossings),
            breakaway_gains=tuple(g for _, g in breakaways),
            crossing_gains=tuple(g for _, g in crossings),
        )


def _exact_roots(poly: sympy.Poly) -> tuple[sympy.Expr, ...]:
    """All roots of a rational polynomial, repeated by multiplicity; real first, increasing."""
    if poly.degree() <= 0:
        return ()
    roots = poly.all_roots()
    real = [r for r in roots if r.is_real]
    complex_ = sorted((r for r in roots if not r.is_real),
                      key=lambda r: (_approx(r).real, _approx(r).imag))
    return tuple(real + complex_)


def _approx(value: Root) -> complex:
    """A double-precision value of a root or gain (see :func:`rootlocus.approx.numeric`)."""
    if not isinstance(value, sympy.Basic):
        return complex(value)
    return complex(numeric(value))


def _grouped(roots: Sequence[Root]) -> list[tuple[Any, int]]:
    groups: list[tuple[Any, int]] = []
    for root in roots:
        if groups and groups[-1][0] == root:
            groups[-1] = (root, groups[-1][1] + 1)
        else:
            groups.append((root, 1))
    return groups


def _tidy(value: sympy.Expr) -> sympy.Expr:
    """Simplify an exact number unless it holds CRootOf (then leave it as it is)."""
    if value.has(sympy.CRootOf):
        return value
    return sympy.radsimp(sympy.expand(value))


def _exact_breakaways(den: sympy.Poly, num: sympy.Poly) -> list[tuple[BreakawayPoint, float]]:
    """Breakaway points with the double-precision value of each gain, sorted by gain."""
    candidate = num * den.diff(s) - num.diff(s) * den
    if candidate.is_zero:
        return []
    both = den * num
    while True:  # remove every root shared with d or n (repeated poles and zeros)
        shared = sympy.gcd(candidate, both)
        if shared.degree() <= 0:
            break
        candidate = candidate.quo(shared)
    found: list[tuple[BreakawayPoint, float, tuple[int, float, float]]] = []
    den_array = np.array([float(c) for c in den.all_coeffs()])
    num_array = np.array([float(c) for c in num.all_coeffs()])

    def real_gain(point: complex) -> complex | None:
        value = complex(-np.polyval(den_array, point) / np.polyval(num_array, point))
        return None if abs(value.imag) > _GAIN_IMAG_RTOL * max(abs(value), 1e-300) else value

    _, factors = candidate.sqf_list()
    for factor, order in factors:
        if factor.degree() <= 0:
            continue
        real_roots = factor.real_roots()
        complex_count = factor.degree() - len(real_roots)
        # Complex roots are isolated exactly only if one of them has a real gain (rare).
        coefficients = np.array([float(c) for c in factor.all_coeffs()])
        estimates = np.roots(coefficients)
        by_imag = np.argsort(np.abs(estimates.imag), kind="stable")
        complex_estimates = estimates[by_imag[len(real_roots):]] if complex_count else []
        roots = list(real_roots)
        if any(real_gain(complex(z)) is not None for z in complex_estimates):
            roots += [r for r in factor.all_roots() if not r.is_real]
        for root in roots:
            point = _approx(root)
            value = real_gain(point)
            if value is None:
                continue
            if root.is_real:
                gain = _tidy(-den.as_expr().subs(s, root) / num.as_expr().subs(s, root))
            else:
                gain = _nearest_real_root(_breakaway_gain_polynomial(factor, den, num), value.real)
            point_key = _root_key(root)
            found.append((BreakawayPoint(s=root, gain=gain, multiplicity=order + 1), value.real,
                          point_key))
    found.sort(key=lambda item: (item[1], *item[2]))
    return [(point, gain) for point, gain, _ in found]


def _breakaway_gain_polynomial(factor: sympy.Poly, den: sympy.Poly, num: sympy.Poly) -> sympy.Poly:
    """The polynomial in K whose roots are the gains d + K n = 0 at the roots of ``factor``."""
    return sympy.Poly(sympy.resultant(factor.as_expr(), (den + _K * num).as_expr(), s), _K)


def _nearest_real_root(poly: sympy.Poly, value: float) -> sympy.Expr:
    return min(poly.real_roots(), key=lambda g: abs(numeric(g) - value))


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


def _exact_crossings(den: sympy.Poly, num: sympy.Poly) -> list[tuple[AxisCrossing, float]]:
    """Imaginary-axis crossings with the double-precision value of each gain."""
    crossings: list[tuple[AxisCrossing, float, float]] = []
    d0, n0 = den.eval(0), num.eval(0)
    if den.degree() > 0 and d0 != 0 and n0 != 0:
        gain = sympy.cancel(-d0 / n0)
        crossings.append((AxisCrossing(omega=sympy.Integer(0), gain=gain), numeric(gain), 0.0))
    d_re, d_im = _jw_parts(den)
    n_re, n_im = _jw_parts(num)
    x = sympy.Symbol("x")

    def in_x(poly: sympy.Poly, shift: int = 0) -> sympy.Poly:
        """The even (shift 0) or odd (shift 1, divided by omega) polynomial in x = omega**2."""
        terms = [c * x ** ((power - shift) // 2) for (power,), c in poly.terms()
                 if power % 2 == shift]
        return sympy.Poly(sum(terms, sympy.Integer(0)), x)

    def finish() -> list[tuple[AxisCrossing, float]]:
        crossings.sort(key=lambda item: (item[2], item[1]))
        return [(crossing, gain) for crossing, gain, _ in crossings]

    crossing = d_im * n_re - d_re * n_im
    if crossing.is_zero:
        return finish()
    reduced = in_x(crossing, shift=1)
    gain_num = in_x(d_re * n_re + d_im * n_im)
    gain_den = in_x(n_re**2 + n_im**2)
    excluded = gain_den * in_x(d_re**2 + d_im**2)
    while reduced.degree() > 0:  # drop omegas where n(j omega) = 0 or d(j omega) = 0
        shared = sympy.gcd(reduced, excluded)
        if shared.degree() <= 0:
            break
        reduced = reduced.quo(shared)
    if reduced.degree() <= 0:
        return finish()
    gain_num_array = np.array([float(c) for c in gain_num.all_coeffs()])
    gain_den_array = np.array([float(c) for c in gain_den.all_coeffs()])
    for root in dict.fromkeys(reduced.real_roots()):  # increasing, without repeats
        value = numeric(root)
        if not (root.is_positive if root.is_Rational else value > 0):
            continue
        gain = _tidy(-gain_num.as_expr().subs(x, root) / gain_den.as_expr().subs(x, root))
        gain_value = float(-np.polyval(gain_num_array, value) / np.polyval(gain_den_array, value))
        crossings.append((AxisCrossing(omega=_tidy(sympy.sqrt(root)), gain=gain), gain_value,
                          math.sqrt(value)))
    return finish()


