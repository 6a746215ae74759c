"""Double-precision values of exact sympy numbers, without sympy's slow refinement.

The exact Evans' rules (:mod:`rootlocus.evans`) give roots and gains as sympy numbers:
rationals, radicals and ``CRootOf`` objects (indexed roots of irreducible polynomials). Asking
sympy for their decimal value (``complex(root)``, ``float(gain)``, ``root.evalf()``) refines
isolating intervals in exact rational arithmetic: tenths of a second per root. :func:`numeric`
is the library's one way to turn such a number into a ``float`` or ``complex``, and takes
microseconds:

* a ``CRootOf`` takes its value from :func:`rootlocus.exactroots.crootof_value`: the centre of
  FLINT's certified ball around the root (radius about 2**-120 relative), rounded to the nearest
  double, so the value is correctly rounded unless the root lies within that radius of a
  midpoint between two doubles. The balls of a polynomial are computed once and remembered,
  and the rules hand over the values they already know (the gains of breakaway points and
  crossings), so converting the rules' own numbers isolates nothing;
* a rational is divided once (correctly rounded);
* any other expression (radicals, a rational times a root) is evaluated in floating point from
  the values of its parts, within a few units in the last place.

Examples
--------
>>> import sympy
>>> x = sympy.Symbol("x")
>>> root = sympy.CRootOf(x**5 - x - 1, 0)
>>> numeric(root)
1.1673039782614...
>>> numeric(sympy.sqrt(2) * root)
1.6508...
>>> numeric(-1 + sympy.sqrt(3) * sympy.I)
(-1+1.7320508075688772j)
"""

from __future__ import annotations

import cmath
import math
import numbers
from typing import Any

import numpy as np
import sympy

from . import doubles
from .errors import InvalidRootError, LocusRangeError, SymbolicCoefficientsError
from .exactroots import crootof_value
from .scalars import not_a_number

def numeric(value: Any) -> float | complex:
    """The value of an exact number to double precision: ``float`` if real, else ``complex``.

    Parameters
    ----------
    value
        A sympy number (rational, radical, ``CRootOf``, or an expression built from them with
        +, -, *, / and powers), or a Python or numpy number.

    Returns
    -------
    float or complex
        ``float`` when the value has no imaginary part, ``complex`` otherwise.

    Raises
    ------
    SymbolicCoefficientsError
        If ``value`` holds a symbol.
    InvalidRootError
        If ``value`` is not a number (a string, ``None``, a sequence, a boolean, a numpy time),
        or is not finite.
    LocusRangeError
        If ``value`` is exact and finite but beyond double precision's range (above it, or
        nonzero and below it, as ``sympy.exp(-1000)``), or holds a rational beyond it.

    Examples
    --------
    >>> import sympy
    >>> numeric(sympy.Rational(1, 4)), numeric(2)
    (0.25, 2.0)
    >>> x = sympy.Symbol("x")
    >>> numeric(sympy.CRootOf(x**3 + x + 1, 1))
    (0.3411639019140...-1.1615413999972...j)
    """
    if isinstance(value, (str, bytes)) or value is None:
        raise InvalidRootError(f"{value!r} is not a number; numeric() takes a sympy or Python number")
    if (kind := not_a_number(value)) is not None:
        raise InvalidRootError(f"{value!r} is {kind.removesuffix(', not a number')}, not a "
                               "number; numeric() takes a sympy or Python number")
    if isinstance(value, sympy.CRootOf):  # the commonest exact number, and it holds no symbol
        result = crootof_value(value)
    elif isinstance(value, sympy.Basic):
        if not isinstance(value, sympy.Expr):
            raise InvalidRootError(f"{value!r} is not a number; numeric() takes a sympy number")
        if value.free_symbols:
            names = ", ".join(sorted(str(x) for x in value.free_symbols))
            raise SymbolicCoefficientsError(
                f"{value} holds the symbols {names}; substitute numbers for them first")
        result = _evaluate(value)
    elif isinstance(value, numbers.Rational) and not isinstance(value, np.integer):
        result = complex(doubles.double(value, "the rational number"))   # int, Fraction
    elif isinstance(value, numbers.Number) or isinstance(value, np.number):
        result = complex(value)
    else:
        raise InvalidRootError(
            f"{value!r} of type {type(value).__name__} is not a number; numeric() takes one "
            "sympy or Python number (map it over a sequence)")
    if not (math.isfinite(result.real) and math.isfinite(result.imag)):
        if isinstance(value, sympy.Basic) and not value.has(sympy.oo, sympy.zoo, sympy.nan):
            raise LocusRangeError(f"the exact number {_written(value)} lies beyond "
                                  f"{doubles.RANGE}; {doubles.RESCALE}")
        raise InvalidRootError(f"{value} is not finite; numeric() takes finite numbers")
    if result == 0 and isinstance(value, sympy.Basic) and value.is_zero is False:
        raise LocusRangeError(f"the exact number {_written(value)} is not zero but lies below "
                              f"{doubles.RANGE}; {doubles.RESCALE}")
    return float(result.real) + 0.0 if result.imag == 0 else complex(result)


def _written(value: sympy.Basic) -> str:
    """``value`` as text, cut short when it is long."""
    written = str(value)
    return written if len(written) <= 80 else f"{written[:60]}... ({len(written)} characters)"


def _evaluate(expr: sympy.Expr) -> complex:
    """Evaluate a numeric sympy expression in complex floating point, roots from numpy."""
    if expr.is_Rational:
        return complex(doubles.double(expr, "the rational number"))
    if isinstance(expr, sympy.CRootOf):
        return crootof_value(expr)
    if expr is sympy.I:
        return 1j
    if expr.is_Float:
        return complex(float(expr))
    if expr.is_Add:
        return sum((_evaluate(term) for term in expr.args), 0j)
    if expr.is_Mul:
        product = 1 + 0j
        for factor in expr.args:
            product *= _evaluate(factor)
        return product
    if expr.is_Pow:
        base, exponent = expr.args
        value = _evaluate(base)
        if value.imag == 0:
            value = complex(value.real, 0.0)  # a signed zero must not pick the lower branch
        if exponent.is_Integer:
            if value == 0 and exponent < 0:
                raise InvalidRootError(f"{expr} divides by zero")
            return value ** int(exponent)
        if exponent == sympy.S.Half:
            return cmath.sqrt(value)
        if value.imag == 0 and value.real > 0:
            return complex(value.real ** float(exponent))
        return cmath.exp(_evaluate(exponent) * cmath.log(value)) if value != 0 else 0j
    return complex(expr.evalf(17))  # pi, E, functions: rare here, and sympy is fast for them


__all__ = ["numeric"]
