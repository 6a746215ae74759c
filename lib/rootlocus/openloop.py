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

import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy

from .errors import (
    ImproperSystemError,
    InvalidParameterError,
    NonFiniteCoefficientError,
    NotPolynomialError,
    NotSISOError,
    SymbolicCoefficientsError,
    ZeroDenominatorError,
)
from .symbols import s

if TYPE_CHECKING:  # pragma: no cover
    import control

PolynomialLike = sympy.Poly | sympy.Expr | numbers.Number | Fraction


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
        For strings, complex numbers, ``None`` and expressions that contain ``s``.

    Examples
    --------
    >>> as_coefficient(3, "a0"), as_coefficient(0.5, "a1"), as_coefficient(Fraction(1, 3), "a2")
    (3, 0.5, 1/3)
    >>> as_coefficient("1/3", "a0")
    Traceback (most recent call last):
    ...
    rootlocus.errors.NotPolynomialError: a0 is the string '1/3'; strings are never parsed, pass a number or a sympy expression such as sympy.Rational(1, 3)
    """
    if isinstance(value, bool) or value is None:
        raise NotPolynomialError(f"{where} is {value!r}; pass a number or a sympy expression")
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
    _check_real_and_finite(expr, where)
    return expr


def _check_real_and_finite(expr: sympy.Expr, where: str) -> None:
    """Refuse NaN and infinite values, and numbers or symbols known not to be real."""
    if expr.has(sympy.nan, sympy.oo, -sympy.oo, sympy.zoo) or (
            expr.is_Float and not np.isfinite(float(expr))):
        raise NonFiniteCoefficientError(
            f"{where} is {expr}; coefficients must be finite numbers (NaN and infinity have no "
            "root locus), check how they were computed")
    if expr.is_real is False:
        raise NotPolynomialError(
            f"{where} is {expr}, which is not real; coefficients of a root locus must be real "
            "(declare symbols with real=True, or leave them without assumptions)")


def as_polynomial(value: Any, where: str) -> sympy.Poly:
    """Turn a polynomial-like value into a sympy ``Poly`` in ``s``.

    Parameters
    ----------
    value
        A sympy ``Poly`` or expression that is a polynomial in ``s``, or a plain number.
    where
        Words naming the value (``"num"``, ``"den"``), used in the error message.

    Returns
    -------
    sympy.Poly

    Raises
    ------
    NotPolynomialError
        When ``value`` is not a polynomial in ``s`` (``1/s``, ``sin(s)``), or is a sequence.

    Examples
    --------
    >>> as_polynomial(s**2 + 1, "den")
    Poly(s**2 + 1, s, domain='ZZ')
    >>> as_polynomial(1/s, "den")
    Traceback (most recent call last):
    ...
    rootlocus.errors.NotPolynomialError: den is 1/s, which is not a polynomial in s
    """
    if isinstance(value, sympy.Poly):
        if value.gens != (s,):
            value = sympy.Poly(value.as_expr(), s)
        expr = value.as_expr()
    elif isinstance(value, (str, bytes)):
        expr = as_coefficient(value, where)  # raises with the message about strings
    elif isinstance(value, (Sequence, np.ndarray)):
        raise NotPolynomialError(
            f"{where} is a sequence; OpenLoop(num=..., den=...) takes polynomials in s, use "
            "OpenLoop.from_coeffs(num=[...], den=[...]) for coefficient lists (highest power first)"
        )
    elif isinstance(value, sympy.Basic):
        expr = value
    else:
        expr = as_coefficient(value, where)
    if not isinstance(expr, sympy.Expr) or not expr.is_polynomial(s):
        raise NotPolynomialError(f"{where} is {value}, which is not a polynomial in s")
    poly = sympy.Poly(expr, s)
    coefficients = poly.all_coeffs()
    for power, coefficient in zip(range(len(coefficients) - 1, -1, -1), coefficients):
        _check_real_and_finite(coefficient, f"the coefficient of s**{power} in {where}")
    return poly


def coefficient_array(poly: sympy.Poly, where: str) -> np.ndarray:
    """The coefficients of ``poly`` as a float array, highest power first.

    Raises
    ------
    SymbolicCoefficientsError
        When a coefficient still holds a symbol.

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
    return np.array([float(c) for c in coefficients], dtype=float)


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
        num_poly = as_polynomial(num, "num")
        den_poly = as_polynomial(den, "den")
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
        """Build from a SISO python-control transfer function (its numerator and denominator).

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
        """d(s) + k n(s) as a ``Poly`` in ``s`` (``k`` a number or a symbol)."""
        return sympy.Poly(self.den.as_expr() + as_coefficient(k, "k") * self.num.as_expr(), s)

    def __repr__(self) -> str:
        return f"OpenLoop(num={self.num.as_expr()}, den={self.den.as_expr()})"


def _from_sequence(coefficients: Sequence[Any], where: str) -> sympy.Expr:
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
    degree = len(values) - 1
    return sum((as_coefficient(c, f"{where}[{i}]") * s ** (degree - i) for i, c in enumerate(values)),
               sympy.Integer(0))


__all__ = ["OpenLoop", "as_coefficient", "as_polynomial", "coefficient_array"]
