"""The open loop k n(s)/d(s) whose root locus the library draws.

An :class:`OpenLoop` holds the numerator n(s) and the denominator d(s) of the
characteristic equation d(s) + k n(s) = 0 as sympy polynomials in :data:`rootlocus.s`.
Coefficients may be exact (integers, rationals, symbols such as ``M_q``) or floating
point; nothing is normalised away: common factors of n and d stay (they are roots that
the gain cannot move), and the leading coefficients stay as given.

Coefficient sequences are highest power first, the ``numpy.roots`` convention.

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> loop = OpenLoop(num=s + 2, den=s**2 + 3*s)
>>> loop
OpenLoop(num=s + 2, den=s**2 + 3*s)
>>> loop.order, loop.relative_degree
(2, 1)
>>> OpenLoop.from_coeffs(num=[1], den=[1, 2.57, 9.68, 0.202, 0]).den_array
array([1.   , 2.57 , 9.68 , 0.202, 0.   ])
>>> loop.closed_loop_polynomial(5).as_expr()
s**2 + 8*s + 10
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy
from sympy.polys import polyutils

from .errors import (
    DegenerateLocusError,
    ImproperSystemError,
    InvalidParameterError,
    NonFiniteCoefficientError,
    NotPolynomialError,
    NotSISOError,
    SymbolicCoefficientsError,
    ZeroDenominatorError,
)
from .doubles import double
from .scalars import not_a_number
from .symbols import s
from .sympyversions import is_tested_sympy

if TYPE_CHECKING:  # pragma: no cover
    import control

PolynomialLike = sympy.Poly | sympy.Expr | numbers.Number | Fraction

SYMPY_SHORTCUTS = is_tested_sympy(sympy.__version__)
"""Whether this sympy is one whose domains, generator order (the private
``sympy.polys.polyutils._sort_gens``) and float precision (``Float._prec``) the shortcuts of
:func:`as_polynomial` and :meth:`OpenLoop.from_coeffs` were checked against
(:data:`rootlocus.sympyversions.TESTED_SYMPY`). With any other sympy they are not taken:
every Poly is built by sympy's public constructor and every coefficient checked, as the
shortcuts give the same results with a tested sympy (tests/lib/test_polynomial_corpus.py)."""

_OPENLOOP = "OpenLoop(num=..., den=...)"
_FROM_COEFFS = "OpenLoop.from_coeffs(num=[...], den=[...])"


def as_coefficient(value: Any, where: str) -> sympy.Expr:
    """Turn one coefficient into a sympy expression free of ``s``, without parsing strings.

    Parameters
    ----------
    value
        An int, float, Fraction, numpy scalar or sympy expression not containing ``s``.
    where
        Words naming the coefficient, used in the error message.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    NotPolynomialError
        For strings, complex numbers, ``None``, booleans, numpy times (``timedelta64``,
        ``datetime64``) and expressions that contain ``s``.

    Examples
    --------
    >>> as_coefficient(3, "a0"), as_coefficient(0.5, "a1"), as_coefficient(Fraction(1, 3), "a2")
    (3, 0.5, 1/3)
    >>> as_coefficient("1/3", "a0")
    Traceback (most recent call last):
    ...
    rootlocus.errors.NotPolynomialError: a0 is the string '1/3'; strings are never parsed, pass a number or a sympy expression such as sympy.Rational(1, 3)
    """
    if value is None:
        raise NotPolynomialError(f"{where} is None; pass a number or a sympy expression")
    kind = not_a_number(value)
    if kind is not None:
        raise NotPolynomialError(f"{where} is {value!r}, {kind}; pass a number or a sympy "
                                 "expression")
    if isinstance(value, str):
        raise NotPolynomialError(
            f"{where} is the string {value!r}; strings are never parsed, pass a number or a "
            "sympy expression such as sympy.Rational(1, 3)"
        )
    if isinstance(value, sympy.Basic):
        expr = value
    elif isinstance(value, Fraction):
        expr = sympy.Rational(value.numerator, value.denominator)
    elif isinstance(value, numbers.Integral):
        expr = sympy.Integer(int(value))
    elif isinstance(value, numbers.Real):
        expr = sympy.Float(float(value))
    else:
        raise NotPolynomialError(
            f"{where} is {value!r} of type {type(value).__name__}; coefficients must be real "
            "numbers or sympy expressions"
        )
    if not isinstance(expr, sympy.Expr) or s in expr.free_symbols:
        raise NotPolynomialError(f"{where} is {expr!r}; a coefficient must not contain s")
    if expr.has(s):
        raise NotPolynomialError(
            f"{where} is {expr}, a constant written with s inside it (bound, as in CRootOf or an "
            "Integral), which sympy cannot keep as a coefficient of a polynomial in s; pass its "
            f"value as a number (float({where}) or its radicals) or write it without s")
    _check_real_and_finite(expr, where)
    return expr


def _check_real_and_finite(expr: sympy.Expr, where: str) -> None:
    """Refuse NaN and infinite values, and numbers or symbols known not to be real."""
    if expr.is_Rational:
        return  # an integer or a fraction: finite and real
    if expr.is_Float:
        return  # real and finite, beyond 1e308 too: sympy's NaN and infinities are not Floats
    if expr.has(sympy.nan, sympy.oo, -sympy.oo, sympy.zoo):
        raise NonFiniteCoefficientError(
            f"{where} is {expr}; coefficients must be finite numbers (NaN and infinity have no "
            "root locus), check how they were computed")
    if expr.is_real is False:
        raise NotPolynomialError(
            f"{where} is {expr}, which is not real; coefficients of a root locus must be real "
            "(declare symbols with real=True, or leave them without assumptions)")


def check_coefficients(poly: sympy.Poly, where: str) -> None:
    """Refuse ``poly`` (in ``s``) with NonFiniteCoefficientError if a coefficient is NaN or
    infinite, or with NotPolynomialError if one is known not to be real (``sympy.I``,
    ``sqrt(-2)``, a symbol declared imaginary): the library's one rule for the coefficients of
    d(s) and n(s)."""
    if SYMPY_SHORTCUTS and _finite_and_possibly_real(poly):
        return
    coefficients = poly.all_coeffs()
    for power, coefficient in zip(range(len(coefficients) - 1, -1, -1), coefficients):
        _check_real_and_finite(coefficient, f"the coefficient of s**{power} in {where}")


def _finite_and_possibly_real(poly: sympy.Poly) -> bool:
    """True when the domain of ``poly`` alone shows that no coefficient can be refused.

    Integers and fractions are finite and real; a float is, unless it overflows a float. A
    polynomial or a ratio of polynomials with integer or rational coefficients in symbols each
    of which may be real holds no NaN or infinity, and sympy cannot know it not to be real: at
    real values of its symbols it is real. A symbol declared zero is left to the full check
    (sympy finds ``1/z`` not real). Anything else (symbols declared imaginary or infinite,
    sympy's catch-all domain, algebraic numbers) is checked coefficient by coefficient with
    :func:`_check_real_and_finite`.
    """
    domain = poly.domain
    if domain.is_ZZ or domain.is_QQ:
        return True
    if domain.is_RR:
        return all(math.isfinite(float(c)) for c in poly.rep.to_list())
    if (domain.is_PolynomialRing or domain.is_FractionField) and (
            domain.domain.is_ZZ or domain.domain.is_QQ):
        return all(isinstance(x, sympy.Symbol) and x.is_real is not False and x.is_zero is not True
                   for x in domain.symbols)
    return False


def _is_canonical(poly: sympy.Poly) -> bool:
    """True when ``poly`` (in ``s``) is exactly what ``sympy.Poly(poly.as_expr(), s)`` builds.

    That is: its domain is the one sympy picks for its coefficients (integers, then fractions,
    then floats; polynomials, then ratios of polynomials in the symbols that occur, in sympy's
    order of generators). Polys the library and sympy's constructor build are canonical; a Poly
    built with an explicit or a unified domain may not be, and is then rebuilt.
    """
    domain = poly.domain
    coefficients = poly.rep.to_list()
    if domain.is_ZZ:
        return True
    if domain.is_QQ:
        return any(c.denominator != 1 for c in coefficients)
    if domain.is_RR:
        return domain == sympy.RR and bool(coefficients)
    ring_over = domain.is_PolynomialRing and (domain.domain.is_ZZ or domain.domain.is_QQ)
    field_over = domain.is_FractionField and domain.domain.is_ZZ
    if not (ring_over or field_over):
        return False
    symbols = tuple(domain.symbols)
    if not all(isinstance(x, sympy.Symbol) for x in symbols) or s in symbols or \
            tuple(polyutils._sort_gens(symbols)) != symbols:
        return False
    used = [False] * len(symbols)
    if domain.is_PolynomialRing:
        parts = coefficients
        if domain.domain.is_QQ and not any(c.denominator != 1 for element in coefficients
                                           for c in element.values()):
            return False
    else:
        if not any(not element.denom.is_ground for element in coefficients):
            return False
        parts = [part for element in coefficients for part in (element.numer, element.denom)]
    for part in parts:
        for i, degree in enumerate(part.degrees()):
            if degree > 0:
                used[i] = True
    return all(used)


def as_polynomial(value: Any, where: str, caller: str, *, instead: str | None = None) -> sympy.Poly:
    """Turn a polynomial-like value into a sympy ``Poly`` in ``s``.

    Parameters
    ----------
    value
        A sympy ``Poly`` or expression that is a polynomial in ``s``, or a plain number.
    where
        Words naming the value (``"num"``, ``"den"``), used in the error message.
    caller
        The call that was given ``value`` (``"routh_array(poly)"``), named when ``value`` is a
        sequence.
    instead
        What to call instead with a sequence of coefficients; by default ``sympy.Poly`` of
        that sequence and ``rl.s``.

    Returns
    -------
    sympy.Poly
        ``value`` itself when it is already a ``Poly`` in ``s`` in the domain sympy picks for
        its coefficients; otherwise ``sympy.Poly(expression, s)``.

    Raises
    ------
    NotPolynomialError
        When ``value`` is not a polynomial in ``s`` (``1/s``, ``sin(s)``), or is a sequence.
    NonFiniteCoefficientError
        When a coefficient is NaN or infinite.

    Examples
    --------
    >>> as_polynomial(s**2 + 1, "den", "OpenLoop(num=..., den=...)")
    Poly(s**2 + 1, s, domain='ZZ')
    >>> as_polynomial(1/s, "den", "OpenLoop(num=..., den=...)")
    Traceback (most recent call last):
    ...
    rootlocus.errors.NotPolynomialError: den is 1/s, which is not a polynomial in s
    >>> as_polynomial([1, 2, 3], "poly", "routh_array(poly)")
    Traceback (most recent call last):
    ...
    rootlocus.errors.NotPolynomialError: poly is a sequence; routh_array(poly) takes polynomials in s, use sympy.Poly([1, 2, 3], rl.s) for coefficient lists (highest power first)
    """
    if isinstance(value, sympy.Poly):
        if value.gens != (s,):
            value = sympy.Poly(value.as_expr(), s)
        if SYMPY_SHORTCUTS and _is_canonical(value):
            check_coefficients(value, where)
            return value
        expr = value.as_expr()
    elif isinstance(value, (str, bytes)):
        expr = as_coefficient(value, where)  # raises with the message about strings
    elif isinstance(value, (Sequence, np.ndarray)):
        raise NotPolynomialError(
            f"{where} is a sequence; {caller} takes polynomials in s, use "
            f"{instead or _poly_call(value)} for coefficient lists (highest power first)")
    elif isinstance(value, sympy.Basic):
        expr = value
    else:
        expr = as_coefficient(value, where)
    if not isinstance(expr, sympy.Expr) or not expr.is_polynomial(s):
        raise NotPolynomialError(f"{where} is {value}, which is not a polynomial in s")
    poly = sympy.Poly(expr, s)
    check_coefficients(poly, where)
    return poly


def _poly_call(coefficients: Sequence[Any] | np.ndarray) -> str:
    """``sympy.Poly([...], rl.s)``, showing the given coefficients when they are a few numbers."""
    values = coefficients.tolist() if isinstance(coefficients, np.ndarray) else coefficients
    if isinstance(values, (list, tuple)) and 0 < len(values) <= 8 and all(
            isinstance(c, (int, float, Fraction)) and not isinstance(c, bool) for c in values):
        shown = repr(list(values))
        if len(shown) <= 60:
            return f"sympy.Poly({shown}, rl.s)"
    return "sympy.Poly([...], rl.s)"


def coefficient_array(poly: sympy.Poly, where: str) -> np.ndarray:
    """The coefficients of ``poly`` as a float array, highest power first.

    Raises
    ------
    SymbolicCoefficientsError
        When a coefficient still holds a symbol.
    LocusRangeError
        When a nonzero coefficient is beyond the range of double precision (it would become
        infinity or zero).

    Examples
    --------
    >>> coefficient_array(sympy.Poly(s**2 + sympy.Rational(1, 2), s), "den")
    array([1. , 0. , 0.5])
    """
    coefficients = poly.all_coeffs()
    symbols = sorted({str(x) for c in coefficients for x in c.free_symbols})
    if symbols:
        raise SymbolicCoefficientsError(
            f"{where} has symbolic coefficients ({', '.join(symbols)}); substitute numbers first, "
            "for example loop.subs({...})"
        )
    degree = len(coefficients) - 1
    return np.array([double(c, f"the coefficient of s**{degree - i} of {where}")
                     for i, c in enumerate(coefficients)], dtype=float)


@dataclass(frozen=True, init=False)
class OpenLoop:
    """The open loop k n(s)/d(s), immutable; its root locus solves d(s) + k n(s) = 0.

    Parameters
    ----------
    num
        The numerator n(s): a sympy polynomial or expression in ``s``, or a number.
    den
        The denominator d(s), likewise; it must not be identically zero and its degree must
        be at least that of ``num``.

    Attributes
    ----------
    num, den : sympy.Poly
        Polynomials in :data:`rootlocus.s`, exactly as given.

    Raises
    ------
    NotPolynomialError
        If either is not a polynomial in ``s``.
    ZeroDenominatorError
        If ``den`` is identically zero.
    ImproperSystemError
        If ``deg num > deg den``.

    Examples
    --------
    >>> import sympy
    >>> from rootlocus import OpenLoop, s
    >>> M_q = sympy.Symbol("M_q")
    >>> OpenLoop(num=-(s + 1), den=s**2 + s - M_q).symbols
    frozenset({M_q})
    >>> OpenLoop(num=s**3, den=s + 1)
    Traceback (most recent call last):
    ...
    rootlocus.errors.ImproperSystemError: deg n(s) = 3 exceeds deg d(s) = 1: k n(s)/d(s) is improper; a root locus needs deg n <= deg d (swap num and den to study 1/k)
    """

    num: sympy.Poly
    den: sympy.Poly

    def __init__(self, num: PolynomialLike, den: PolynomialLike) -> None:
        num_poly = as_polynomial(num, "num", _OPENLOOP, instead=_FROM_COEFFS)
        den_poly = as_polynomial(den, "den", _OPENLOOP, instead=_FROM_COEFFS)
        if den_poly.is_zero:
            raise ZeroDenominatorError("den is identically zero; d(s) must be a nonzero polynomial")
        if num_poly.is_zero:
            raise ZeroDenominatorError(
                "num is identically zero; then k does not move any root, so there is no locus"
            )
        if num_poly.degree() > den_poly.degree():
            raise ImproperSystemError(
                f"deg n(s) = {num_poly.degree()} exceeds deg d(s) = {den_poly.degree()}: k n(s)/d(s) "
                "is improper; a root locus needs deg n <= deg d (swap num and den to study 1/k)"
            )
        object.__setattr__(self, "num", num_poly)
        object.__setattr__(self, "den", den_poly)

    @classmethod
    def from_coeffs(cls, num: Sequence[Any], den: Sequence[Any]) -> OpenLoop:
        """Build from coefficient sequences, highest power first.

        Examples
        --------
        >>> OpenLoop.from_coeffs(num=[1, 0], den=[1, 2.57, 9.68, 0, 0.145]).num.as_expr()
        s
        """
        return cls(num=_from_sequence(num, "num"), den=_from_sequence(den, "den"))

    @classmethod
    def from_control(cls, system: control.TransferFunction) -> OpenLoop:
        """Build from a continuous-time SISO python-control transfer function (its numerator and
        denominator).

        Raises
        ------
        NotSISOError
            If ``system`` is not a transfer function, has more than one input or output, or is
            discrete-time (its ``dt`` neither 0 nor None).

        Examples
        --------
        >>> import control
        >>> OpenLoop.from_control(control.tf([1, 2], [1, 3, 0]))
        OpenLoop(num=s + 2, den=s**2 + 3*s)
        """
        import control

        if not isinstance(system, control.TransferFunction):
            raise NotSISOError(
                f"from_control takes a control.TransferFunction, not {type(system).__name__}; "
                "convert a state-space model with control.ss2tf first"
            )
        if system.ninputs != 1 or system.noutputs != 1:
            raise NotSISOError(
                f"the system has {system.ninputs} inputs and {system.noutputs} outputs; a root "
                "locus needs a SISO transfer function, pick one entry with system[i, j]"
            )
        if system.dt not in (0, None):
            raise NotSISOError(
                f"the system is discrete-time (dt = {system.dt}); from_control takes "
                "continuous-time systems only (dt = 0 or None), as a pole in the z-plane is no "
                "pole in s; build the continuous-time model, for example control.tf(num, den)")
        return cls.from_coeffs(num=list(system.num[0][0]), den=list(system.den[0][0]))

    def to_control(self) -> control.TransferFunction:
        """The python-control transfer function n(s)/d(s) (numeric coefficients only).

        Examples
        --------
        >>> OpenLoop(num=1, den=s**2 + 1).to_control().poles()
        array([-0.+1.j, -0.-1.j])
        """
        import control

        return control.tf(self.num_array, self.den_array)

    @cached_property
    def num_coeffs(self) -> tuple[sympy.Expr, ...]:
        """Coefficients of n(s), highest power first."""
        return tuple(self.num.all_coeffs())

    @cached_property
    def den_coeffs(self) -> tuple[sympy.Expr, ...]:
        """Coefficients of d(s), highest power first."""
        return tuple(self.den.all_coeffs())

    @cached_property
    def num_array(self) -> np.ndarray:
        """Coefficients of n(s) as floats, highest power first (symbols raise)."""
        return coefficient_array(self.num, "num")

    @cached_property
    def den_array(self) -> np.ndarray:
        """Coefficients of d(s) as floats, highest power first (symbols raise)."""
        return coefficient_array(self.den, "den")

    @property
    def order(self) -> int:
        """n = deg d(s): the number of closed-loop roots (branches of the locus)."""
        return int(self.den.degree())

    @property
    def relative_degree(self) -> int:
        """n - q = deg d(s) - deg n(s): how many roots leave for infinity as |k| grows."""
        return int(self.den.degree() - self.num.degree())

    @property
    def symbols(self) -> frozenset[sympy.Symbol]:
        """The symbols other than ``s`` in the coefficients."""
        return frozenset((self.num.free_symbols | self.den.free_symbols) - {s})

    @property
    def is_numeric(self) -> bool:
        """True when every coefficient is a number (no symbol other than ``s``)."""
        return not self.symbols

    @cached_property
    def is_exact(self) -> bool:
        """True when no coefficient holds a floating-point number."""
        return not any(c.has(sympy.Float) for c in self.num_coeffs + self.den_coeffs)

    def subs(self, values: Mapping[sympy.Symbol, Any]) -> OpenLoop:
        """A new open loop with numbers (or expressions) substituted for symbols.

        Examples
        --------
        >>> M_q = sympy.Symbol("M_q")
        >>> OpenLoop(num=s, den=s**2 - M_q*s + 4).subs({M_q: -2}).den.as_expr()
        s**2 + 2*s + 4

        Raises
        ------
        InvalidParameterError
            If ``values`` is not a mapping, or one of its keys is not a sympy Symbol other
            than ``s``.
        NotPolynomialError
            If a value is not a real number or expression free of ``s``.
        """
        if not isinstance(values, Mapping):
            raise InvalidParameterError(
                f"subs takes a mapping of symbols to values, such as {{M_q: -2}}, not "
                f"{type(values).__name__}")
        for symbol in values:
            if not isinstance(symbol, sympy.Symbol) or symbol == s:
                raise InvalidParameterError(
                    f"subs was given the key {symbol!r}; its keys are the sympy Symbols of the "
                    "loop's coefficients (s itself stays)")
        mapping = {symbol: as_coefficient(value, f"the value for {symbol}")
                   for symbol, value in values.items()}
        return OpenLoop(num=self.num.as_expr().subs(mapping), den=self.den.as_expr().subs(mapping))

    def closed_loop_polynomial(self, k: Any) -> sympy.Poly:
        """d(s) + k n(s) as a ``Poly`` in ``s`` (``k`` a number or a symbol).

        Raises
        ------
        NotPolynomialError
            If ``k`` is not a number or a sympy expression free of ``s``.
        DegenerateLocusError
            If d(s) + k n(s) vanishes identically at ``k`` (d is -k times n): there is no
            closed-loop polynomial and no root.

        Examples
        --------
        >>> OpenLoop(num=1, den=s + 2).closed_loop_polynomial(3)
        Poly(s + 5, s, domain='ZZ')
        >>> OpenLoop(num=1, den=1).closed_loop_polynomial(-1)
        Traceback (most recent call last):
        ...
        rootlocus.errors.DegenerateLocusError: at k = -1, d(s) + k n(s) = 1 + (-1)*(1) vanishes identically, so the closed loop has no characteristic polynomial; choose another gain (d(s)/n(s) is the constant 1)
        """
        gain = as_coefficient(k, "k")
        closed = sympy.Poly(self.den.as_expr() + gain * self.num.as_expr(), s)
        if closed.is_zero:
            raise DegenerateLocusError(
                f"at k = {gain}, d(s) + k n(s) = {self.den.as_expr()} + ({gain})*({self.num.as_expr()}) "
                "vanishes identically, so the closed loop has no characteristic polynomial; "
                f"choose another gain (d(s)/n(s) is the constant {sympy.cancel(self.den.as_expr() / self.num.as_expr())})")
        return closed

    def __repr__(self) -> str:
        return f"OpenLoop(num={self.num.as_expr()}, den={self.den.as_expr()})"


def _from_sequence(coefficients: Sequence[Any], where: str) -> sympy.Poly | sympy.Expr:
    if isinstance(coefficients, (str, bytes)) or not isinstance(coefficients, (Sequence, np.ndarray)):
        raise NotPolynomialError(
            f"{where} must be a sequence of coefficients, highest power first, not {coefficients!r}"
        )
    if isinstance(coefficients, np.ndarray) and coefficients.ndim != 1:
        raise NotPolynomialError(
            f"{where} is an array of shape {coefficients.shape}; give a 1-D sequence of "
            "coefficients, highest power first (one polynomial, not a table)")
    values = list(coefficients)
    if not values:
        raise NotPolynomialError(f"{where} is an empty sequence; give at least one coefficient")
    checked = [as_coefficient(c, f"{where}[{i}]") for i, c in enumerate(values)]
    if SYMPY_SHORTCUTS and all(c.is_Rational or c.is_Float for c in checked):
        return _number_polynomial(checked)
    degree = len(checked) - 1
    return sum((c * s ** (degree - i) for i, c in enumerate(checked)), sympy.Integer(0))


def _number_polynomial(coefficients: list[sympy.Expr]) -> sympy.Poly:
    """The Poly that sympy builds of the sum of ``c s^k`` for integers, fractions and floats
    ``c`` (highest power first), without building the sum: a term ``0.0 s^k`` vanishes from it,
    and the domain is picked from the other coefficients (floats of double precision: ``RR``)."""
    kept = [sympy.Integer(0) if c.is_Float and float(c) == 0.0 and c.is_zero else c
            for c in coefficients]
    floats = [c for c in kept if c.is_Float]
    if floats and all(c._prec == sympy.RR.precision for c in floats):
        return sympy.Poly.from_list(kept, s, domain=sympy.RR)
    return sympy.Poly.from_list(kept, s)


__all__ = ["OpenLoop", "as_coefficient", "as_polynomial", "check_coefficients", "coefficient_array"]
