"""Floating-point numbers and polynomials kept within double precision's range: the library's one
way to turn an exact number into a float (:func:`double`), to take the roots of a float
polynomial, and to scale one exactly before multiplying it with another.

numpy finds the roots of a polynomial as the eigenvalues of its companion matrix, whose entries
are its coefficients divided by the leading one. When one of those quotients overflows (a
leading coefficient of 5e-324 before 1, or 1e-300 before 1e10), a root lies beyond the range of
double precision and numpy stops with ``LinAlgError``; :func:`roots` says so instead, with what
to do. Multiplying two polynomials whose coefficients are both tiny (1e-200 each) underflows
to zero, and both huge ones overflow, though the roots of every factor are ordinary numbers:
:func:`normalized` scales a polynomial by a power of two, which changes no digit of any
coefficient and none of its roots, so that its largest coefficient lies in [0.5, 1).

Examples
--------
>>> import numpy as np
>>> roots(np.array([1e-200, 3e-200, 2e-200]), "d(s)").tolist()
[-2.0, -1.0]
>>> unit, exponent = normalized(np.array([1e-200, 3e-200, 2e-200]))
>>> bool(np.all(np.ldexp(unit, exponent) == [1e-200, 3e-200, 2e-200])), float(abs(unit).max()) < 1
(True, True)
>>> roots(np.array([5e-324, 1.0, 1.0]), "d(s)")
Traceback (most recent call last):
...
rootlocus.errors.LocusRangeError: a root of d(s) = 4.94066e-324*s**2 + 1*s + 1 lies beyond the range of double precision (its coefficient of s**1 is more than 1e308 times its leading one); rescale the model (change the units of time, s -> c s, or multiply n(s) or d(s) by a constant) and try again
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np
import sympy

from .errors import LocusRangeError
from .rootscales import graded_roots

#: The range every range error names.
RANGE = "the range of double precision (5e-324 to 1.8e308 in magnitude)"

#: What every range error of this module tells the user to do.
RESCALE = ("rescale the model (change the units of time, s -> c s, or multiply n(s) or d(s) by a "
           "constant) and try again")


def normalized(coefficients: np.ndarray) -> tuple[np.ndarray, int]:
    """``coefficients`` divided by a power of two, ``2**exponent``, so that the largest in
    magnitude lies in [0.5, 1), or as close to it as keeps every digit: scaling down stops where
    the smallest nonzero coefficient would leave the normal numbers (below 2**-1022, where
    halving drops bits). ``(coefficients, 0)`` when they are all zero. Exact:
    ``np.ldexp(result, exponent)`` gives the coefficients back.

    Examples
    --------
    >>> normalized(np.array([5e-324, 1.0, 1.0]))[1]           # 5e-324 cannot be halved
    0
    >>> normalized(np.array([1e-300, 1e300]))[1], normalized(np.array([3e-200, 1e-200]))[1]
    (25, -662)
    """
    array = np.asarray(coefficients, dtype=float)
    magnitudes = np.abs(array)
    top = float(np.max(magnitudes)) if array.size else 0.0
    if top == 0.0 or not np.isfinite(top):
        return array, 0
    exponent = int(np.frexp(top)[1])
    if exponent > 0:
        smallest = float(np.min(magnitudes[magnitudes > 0]))
        exponent = min(exponent, max(0, int(np.frexp(smallest)[1]) - 1 + 1022))
    return np.ldexp(array, -exponent), exponent


def double(value: Real, what: str) -> float:
    """An exact real number as the nearest double, or ``LocusRangeError`` when it has none.

    A nonzero number beyond 1.8e308 in magnitude would become infinity, and one below 5e-324
    zero: the float computations of the rules would then be about another polynomial.

    Parameters
    ----------
    value
        An ``int``, ``Fraction``, sympy rational or float.
    what
        What the number is, for the message ("the coefficient of s**2 of d(s)").

    Examples
    --------
    >>> from fractions import Fraction
    >>> double(Fraction(1, 3), "x")
    0.3333333333333333
    >>> double(10**400, "the coefficient of s**0 of d(s)")  # doctest: -NUMBER
    Traceback (most recent call last):
    ...
    rootlocus.errors.LocusRangeError: the coefficient of s**0 of d(s), about 1.000e+400, lies beyond the range of double precision (5e-324 to 1.8e308 in magnitude), which the library's float computations use; rescale the model (change the units of time, s -> c s, or multiply n(s) or d(s) by a constant) and try again
    """
    try:
        result = float(value)
    except OverflowError:
        result = math.inf
    if math.isfinite(result) and (result != 0.0 or not _provably_nonzero(value)):
        return result
    if isinstance(value, float):
        raise LocusRangeError(f"{what} is {value}, not a finite number")
    raise LocusRangeError(f"{what}, about {exact_text(value)}, lies beyond {RANGE}, which the "
                          f"library's float computations use; {RESCALE}")


def exact_text(value: Any) -> str:
    """A number no double holds, written to four significant digits from its exact value (its
    own digits may be thousands): the one way the library's messages write a number beyond
    double precision's range. A complex number is written as sympy writes it; a value sympy
    cannot read as a number (strings are never read) by the name of its type.

    Examples
    --------
    >>> from fractions import Fraction
    >>> large, small = exact_text(10**400), exact_text(-Fraction(999, 10**403))
    >>> large, small, exact_text(Fraction(-3, 4) * 2**1065)  # doctest: -NUMBER
    ('1.000e+400', '-9.990e-401', '-2.965e+320')
    >>> exact_text("1e400")
    'str'
    """
    try:
        return str(sympy.N(sympy.sympify(value, strict=True), 4))
    except (TypeError, ValueError, sympy.SympifyError):
        return type(value).__name__


def saturated(value: Real) -> float:
    """The nearest double to an exact real number, or an infinity of its sign beyond double
    precision's range (where ``float()`` raises ``OverflowError``), as FLINT's ball centres and
    numpy's arithmetic become; below the range it is 0.0, as ``float()`` gives.

    Examples
    --------
    >>> from fractions import Fraction
    >>> saturated(Fraction(1, 3)), saturated(-10**400), saturated(Fraction(1, 10**400))
    (0.3333333333333333, -inf, 0.0)
    """
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def _provably_nonzero(value: Real) -> bool:
    """Whether ``value`` is certainly not zero (a sympy expression may not say)."""
    if hasattr(value, "free_symbols"):                       # a sympy number
        return value.is_zero is False
    return value != 0


def roots(coefficients: np.ndarray, what: str) -> np.ndarray:
    """The roots of ``coefficients``, or :class:`~rootlocus.errors.LocusRangeError` naming
    ``what`` (``"d(s)"``) when a root lies beyond double precision's range.

    Leading zeros are dropped first, as numpy drops them. The roots are those of the
    polynomial scaled by :func:`normalized`, which are its own, found by
    :func:`rootlocus.rootscales.graded_roots`: ``np.roots``, or where the roots lie at scales
    far apart each group of them at its own scale, so that a root 1e20 times smaller than the
    largest keeps its digits.

    Examples
    --------
    >>> roots(np.array([1.0, 1e290, 0.0, 3e284]), "d(s)")[:2].round(12).tolist()   # np.roots: 0, 0
    [-0.001732050808j, 0.001732050808j]
    """
    array = np.atleast_1d(np.asarray(coefficients, dtype=float))
    nonzero = np.flatnonzero(array)
    if nonzero.size == 0:
        return np.roots(array)
    trimmed = normalized(array[nonzero[0]:])[0]
    with np.errstate(over="ignore", divide="ignore"):
        quotients = np.abs(trimmed[1:]) / abs(trimmed[0])
    beyond = np.flatnonzero(~np.isfinite(quotients) | (quotients > 1e308))
    if beyond.size:
        degree = trimmed.size - 1
        shown = array[nonzero[0]:]
        powers = {0: "", 1: "*s"}
        written = " + ".join(f"{c:g}{powers.get(degree - i, f'*s**{degree - i}')}"
                             for i, c in enumerate(shown) if c != 0)
        raise LocusRangeError(
            f"a root of {what} = {written} lies beyond the range of double precision (its "
            f"coefficient of s**{degree - 1 - int(beyond[0])} is more than 1e308 times its "
            f"leading one); {RESCALE}")
    return graded_roots(trimmed)


__all__ = ["RANGE", "RESCALE", "double", "exact_text", "normalized", "roots", "saturated"]
