"""Root contours: the loci in one parameter, drawn for several values of a second one.

When two parameters change, say M_alpha and M_q, the characteristic polynomial is affine in
each of them; split it in the first, d(s) + k n(s), for every fixed value of the second, and
each split gives one root locus. The family of those loci is the root contour: read along one
locus the first parameter changes, from locus to locus the second.

Examples
--------
>>> import sympy
>>> from rootlocus import s
>>> a, b = sympy.symbols("a b")
>>> contour = root_contour(s**2 + b*s + a, a, b, [1.0, 3.0])
>>> contour.values, [locus.poles.real.tolist() for locus in contour.loci]
((1.0, 3.0), [[-1.0, 0.0], [-3.0, 0.0]])
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import sympy

from .errors import InvalidParameterError
from .locus import LocusData, root_locus_map
from .openloop import OpenLoop, as_coefficient, as_polynomial
from .scalars import finite_reals, locus_sign
from .split import split


@dataclass(frozen=True, eq=False)
class RootContour:
    """A family of root loci: one in ``parameter`` for each value of ``family``.

    Attributes
    ----------
    parameter : sympy.Expr
        The gain along each locus: the polynomial is d(s) + parameter n(s).
    family : sympy.Symbol
        The parameter held fixed on each locus.
    values : tuple of float
        The values of ``family``, one per locus.
    sign : int
        Which locus of each: +1 for parameter >= 0, -1 for parameter <= 0.
    loci : tuple of LocusData
        The loci, in the order of ``values``.
    """

    parameter: sympy.Expr
    family: sympy.Symbol
    values: tuple[float, ...]
    sign: int
    loci: tuple[LocusData, ...]

    def __repr__(self) -> str:
        """A one-line summary; the loci are the attributes.

        Examples
        --------
        >>> import sympy
        >>> from rootlocus import s
        >>> a, b = sympy.symbols("a b")
        >>> root_contour(s**2 + b*s + a, a, b, [1, 2])
        <RootContour of 2 loci in a >= 0, b = 1, 2>
        """
        values = ", ".join(f"{value:g}" for value in self.values)
        return (f"<RootContour of {len(self.loci)} loci in {self.parameter} "
                f"{'>=' if self.sign > 0 else '<='} 0, {self.family} = {values}>")


def root_contour(polynomial: sympy.Poly | sympy.Expr, parameter: sympy.Expr,
                 family: sympy.Symbol, values: Sequence[float], *,
                 fixed: Mapping[sympy.Symbol, Any] | None = None, sign: int = +1) -> RootContour:
    """The loci in ``parameter`` of ``polynomial``, one for each value of ``family``.

    Parameters
    ----------
    polynomial
        A polynomial in ``s``, affine in ``parameter``.
    parameter
        The gain of each locus (a symbol, or a product or ratio of symbols, as in
        :func:`rootlocus.split.split`).
    family
        The second parameter, a symbol of ``polynomial``.
    values
        Numbers for ``family``, at least one.
    fixed
        Numbers for every other symbol (for example ``example_flight_condition()``; entries for
        ``parameter`` and ``family`` are ignored).
    sign
        +1 for parameter >= 0, -1 for parameter <= 0.

    Returns
    -------
    RootContour

    Raises
    ------
    InvalidParameterError
        If ``family`` is not a symbol of ``polynomial``, ``values`` is empty or not finite, or
        ``fixed`` is not a mapping from sympy symbols to numbers.
    NonlinearParameterError
        If ``parameter`` does not enter affinely.
    SymbolicCoefficientsError
        If a symbol is left without a number.
    LocusSignError
        If ``sign`` is not +1 or -1.

    Examples
    --------
    >>> import sympy
    >>> from rootlocus import s
    >>> a, b = sympy.symbols("a b")
    >>> contour = root_contour(s**2 + b*s + a, a, b, [2.0])
    >>> contour.loci[0].roots[0].tolist()
    [(-2+0j), 0j]
    """
    expr = as_polynomial(polynomial, "polynomial", "root_contour(polynomial, ...)").as_expr()
    if not isinstance(parameter, sympy.Expr):
        raise InvalidParameterError(f"parameter is {parameter!r}; pass a sympy symbol or a "
                                    "product or ratio of symbols")
    if not isinstance(family, sympy.Symbol) or family not in expr.free_symbols:
        raise InvalidParameterError(f"family is {family!r}, which is not a symbol of the "
                                    f"polynomial; pass one of {sorted(map(str, expr.free_symbols))}")
    array = finite_reals(values, "values (of the family)", InvalidParameterError)
    sign = locus_sign(sign, "pass +1 for parameter >= 0 or -1 for parameter <= 0")
    others = {key: as_coefficient(value, f"the value for {key}")
              for key, value in _fixed_values(fixed).items()
              if key != family and key not in parameter.free_symbols}
    # numbers in before the split, which then separates a polynomial in fewer symbols
    den, num = split(expr.subs(others), parameter)
    loop = OpenLoop(num=num, den=den)
    loci = tuple(root_locus_map(loop.subs({family: float(value)}), sign) for value in array)
    return RootContour(parameter=parameter, family=family,
                       values=tuple(float(v) for v in array), sign=sign, loci=loci)


def _fixed_values(fixed: Any) -> Mapping[sympy.Symbol, Any]:
    """``fixed`` checked to be a mapping whose keys are sympy symbols (names are never parsed)."""
    if fixed is None:
        return {}
    if not isinstance(fixed, Mapping):
        raise InvalidParameterError(
            f"fixed is a {type(fixed).__name__}, not a mapping; pass a dict from sympy symbols to "
            "numbers, such as example_flight_condition()")
    for key in fixed:
        if not isinstance(key, sympy.Symbol):
            raise InvalidParameterError(
                f"fixed has the key {key!r}, which is not a sympy symbol; key each number by "
                "its symbol (sympy.Symbol, as in example_flight_condition()), not by a name")
    return fixed


__all__ = ["RootContour", "root_contour"]
