"""Write a characteristic polynomial as Delta(s) = d(s) + k n(s) for one parameter k.

A root locus follows the roots of Delta(s) as one parameter k varies with everything else held
fixed. That is possible when k enters Delta affinely: every coefficient of Delta is
(something free of k) + k (something free of k). Then d(s) = Delta(s) at k = 0 holds the roots
the locus starts from (its poles) and n(s) = dDelta/dk holds the roots it ends at (its zeros).

The parameter may be a single symbol (``M_q``, ``D_V``, a coefficient ``a_1`` of a generic
quartic) or a single product or ratio of symbols such as ``L_alpha/V_N`` or ``g*L_V/V_N``. A
ratio is treated as a new parameter: it is solved for one of its symbols (``L_alpha = k V_N``),
which is thereby eliminated from the polynomial, and the result must be affine in k.

Examples
--------
>>> import sympy
>>> from rootlocus import s
>>> from rootlocus.aircraft import D_V, L_V, g, V_N, phugoid_polynomial
>>> split(phugoid_polynomial(), D_V)
(Poly(s**2 + L_V*g/V_N, s, domain='ZZ(g,L_V,V_N)'), Poly(s, s, domain='ZZ'))
>>> d, n = split(phugoid_polynomial(), g*L_V/V_N)
>>> d.as_expr(), n.as_expr()
(D_V*s + s**2, 1)
"""

from __future__ import annotations

from typing import Any

import sympy

from .errors import InvalidParameterError, NonlinearParameterError, ParameterNotFoundError
from .openloop import as_polynomial
from .symbols import s


def split(poly: sympy.Poly | sympy.Expr, k: sympy.Expr, *,
          solve_for: sympy.Symbol | None = None) -> tuple[sympy.Poly, sympy.Poly]:
    """Split ``poly`` as d(s) + k n(s) with d and n free of the parameter ``k``.

    Parameters
    ----------
    poly
        A polynomial in ``s`` (a ``Poly`` or an expression) whose coefficients hold ``k``.
    k
        The parameter: a sympy Symbol, or a single product/ratio of symbols with integer powers
        (and an optional numeric factor), such as ``L_alpha/V_N`` or ``g*L_V/V_N``.
    solve_for
        Only for a product/ratio ``k``: the symbol of ``k`` to eliminate (it must occur in ``k``
        to the power 1 or -1). By default the symbols of ``k``'s numerator are tried first, then
        those of its denominator, each group in alphabetical order, and the first one that makes
        the polynomial affine in ``k`` is used (``L_alpha`` for ``L_alpha/V_N``, ``L_V`` for
        ``g*L_V/V_N``).

    Returns
    -------
    (d, n) : tuple of sympy.Poly
        Polynomials in ``s`` with ``poly == d + k*n`` identically; neither holds ``k`` (nor the
        eliminated symbol).

    Raises
    ------
    ParameterNotFoundError
        If a symbol of ``k`` does not occur in ``poly``, or ``k`` cancels out of it.
    NonlinearParameterError
        If ``k`` does not enter affinely (for example ``V_N``, which enters Delta_Lon as 1/V_N).
    InvalidParameterError
        If ``k`` is not a symbol or a single product/ratio of symbols, or ``solve_for`` is not
        one of its symbols to the power +-1.
    NotPolynomialError
        If ``poly`` is not a polynomial in ``s``.

    Examples
    --------
    >>> import sympy
    >>> from rootlocus import s
    >>> a1 = sympy.Symbol("a_1")
    >>> d, n = split(s**4 + 3*s**3 + 2*s**2 + a1*s + 5, a1)
    >>> d.as_expr(), n.as_expr()
    (s**4 + 3*s**3 + 2*s**2 + 5, s)
    >>> V = sympy.Symbol("V_N")
    >>> split(s**2 + s/V + 1, V)
    Traceback (most recent call last):
    ...
    rootlocus.errors.NonlinearParameterError: V_N does not enter the polynomial affinely: in the coefficient of s, 1/V_N, it appears in a denominator; a root locus needs Delta(s) = d(s) + V_N n(s) with d and n free of V_N (try a ratio in which it occurs, such as 1/V_N or (symbol)/V_N)
    """
    polynomial = as_polynomial(poly, "poly", "split(poly, k)")
    parameter = _as_parameter(k)
    present = polynomial.free_symbols - {s}
    missing = sorted((str(x) for x in parameter.free_symbols - present))
    if missing:
        raise ParameterNotFoundError(
            f"{', '.join(missing)} does not occur in the polynomial, whose symbols are "
            f"{', '.join(sorted(str(x) for x in present)) or '(none)'}; pick one of those")
    expr = polynomial.as_expr()
    if isinstance(parameter, sympy.Symbol):
        if solve_for is not None and solve_for != parameter:
            raise InvalidParameterError(
                f"solve_for={solve_for} is not the parameter {parameter}; solve_for is only for a "
                "product or ratio of symbols, leave it out for a single symbol")
        return _affine_split(expr, parameter, parameter)
    failures: list[NonlinearParameterError] = []
    for symbol in _candidates(parameter, solve_for):
        rest = sympy.powsimp(parameter / symbol ** _exponent(parameter, symbol))
        new = sympy.Dummy("k")
        value = (new / rest) ** _exponent(parameter, symbol)
        try:
            d, n = _affine_split(sympy.expand(expr.subs(symbol, value)), new, parameter)
        except NonlinearParameterError as error:
            failures.append(error)
            continue
        return d, n
    raise failures[0]


def _as_parameter(k: Any) -> sympy.Expr:
    """Check that ``k`` is a symbol or one product/ratio of symbols, and return it."""
    if not isinstance(k, sympy.Expr):
        raise InvalidParameterError(
            f"k is {k!r}; pass a sympy Symbol such as sympy.Symbol('M_q') or a product/ratio of "
            "symbols such as L_alpha/V_N (strings are never parsed)")
    if s in k.free_symbols:
        raise InvalidParameterError(f"k is {k}, which contains s; the parameter must be free of s")
    if not k.free_symbols:
        raise InvalidParameterError(f"k is the number {k}; the parameter must hold a symbol")
    if isinstance(k, sympy.Symbol):
        return k
    for base, exponent in k.as_powers_dict().items():
        if base.is_number and exponent == 1:
            if base.is_finite and base.is_real and base != 0:
                continue
            raise InvalidParameterError(
                f"k is {k}, whose numeric factor {base} is not a finite nonzero real number; "
                "use a real factor or the bare symbol")
        if isinstance(base, sympy.Symbol) and exponent.is_integer and exponent != 0:
            continue
        raise InvalidParameterError(
            f"k is {k}; a parameter must be a symbol or a single product/ratio of symbols such as "
            "L_alpha/V_N or g*L_V/V_N (split on each symbol of a sum separately)")
    return k


def _exponent(parameter: sympy.Expr, symbol: sympy.Symbol) -> sympy.Integer:
    return parameter.as_powers_dict()[symbol]


def _candidates(parameter: sympy.Expr, solve_for: sympy.Symbol | None) -> list[sympy.Symbol]:
    """The symbols of a product/ratio that may be eliminated, in the order they are tried."""
    powers = parameter.as_powers_dict()
    usable = [x for x, e in powers.items() if isinstance(x, sympy.Symbol) and e in (1, -1)]
    if solve_for is not None:
        if solve_for not in usable:
            raise InvalidParameterError(
                f"solve_for={solve_for} does not occur in k = {parameter} to the power 1 or -1; "
                f"choose one of {', '.join(sorted(str(x) for x in usable)) or '(none)'}")
        return [solve_for]
    if not usable:
        raise InvalidParameterError(
            f"k = {parameter} holds no symbol to the power 1 or -1, so it cannot be solved for "
            "one of its symbols; split on the symbol itself")
    return sorted(usable, key=lambda x: (bool(powers[x] < 0), x.name))


def _affine_split(expr: sympy.Expr, k: sympy.Symbol, shown: sympy.Expr) -> tuple[sympy.Poly, sympy.Poly]:
    """d(s), n(s) of ``expr`` affine in the symbol ``k``; ``shown`` names the parameter in messages."""
    terms = _affine_terms_by_polynomial(expr, k)
    if terms is None:
        terms = _affine_terms_by_cancel(expr, k, shown)
    d_terms, n_terms = terms
    n = sympy.Poly(sympy.Add(*n_terms), s)
    if n.is_zero:
        raise ParameterNotFoundError(
            f"{shown} cancels out of the polynomial (its n(s) is 0); it does not move any root")
    return sympy.Poly(sympy.Add(*d_terms), s), n


def _affine_terms_by_polynomial(expr: sympy.Expr,
                                k: sympy.Symbol) -> tuple[list[sympy.Expr], list[sympy.Expr]] | None:
    """The terms of d(s) and n(s) read off ``expr`` as one polynomial in ``s`` and ``k``.

    Over integer or rational coefficients, or polynomials or rational functions of other symbols
    with such coefficients, sympy's polynomial form is canonical: ``expr`` is affine in ``k``
    exactly when its degree in ``k`` is at most 1. ``None`` when that form does not apply (``k``
    in a denominator or inside a function, floats, sympy's catch-all domain) or the degree is
    higher; the caller then decides coefficient by coefficient, and words the error.
    """
    try:
        both = sympy.Poly(expr, s, k)
    except sympy.PolynomialError:
        return None
    domain = both.domain
    ground = domain.dom if (domain.is_PolynomialRing or domain.is_FractionField) else domain
    if not (ground.is_ZZ or ground.is_QQ):
        return None
    if (domain.is_PolynomialRing or domain.is_FractionField) and any(
            {s, k} & symbol.free_symbols for symbol in domain.symbols):
        return None
    if both.degree(k) > 1:
        return None
    d_terms: list[sympy.Expr] = []
    n_terms: list[sympy.Expr] = []
    for (power, k_power), coefficient in both.terms():
        term = sympy.expand(domain.to_sympy(coefficient)) * s**power
        (n_terms if k_power else d_terms).append(term)
    return d_terms, n_terms


def _affine_terms_by_cancel(expr: sympy.Expr, k: sympy.Symbol,
                            shown: sympy.Expr) -> tuple[list[sympy.Expr], list[sympy.Expr]]:
    """The terms of d(s) and n(s), each coefficient of ``expr`` cancelled and differentiated in ``k``."""
    poly = sympy.Poly(expr, s)
    degree = poly.degree()
    d_terms: list[sympy.Expr] = []
    n_terms: list[sympy.Expr] = []
    for power, coefficient in zip(range(degree, -1, -1), poly.all_coeffs()):
        c = sympy.cancel(coefficient)
        if not _is_zero(sympy.diff(c, k, 2)):
            raise NonlinearParameterError(_nonlinear_message(c, k, shown, power))
        n_i = sympy.cancel(sympy.diff(c, k))
        d_i = sympy.cancel(c - k * n_i)
        if k in d_i.free_symbols:
            d_i = sympy.simplify(d_i)
        d_terms.append(sympy.expand(d_i) * s**power)
        n_terms.append(sympy.expand(n_i) * s**power)
    return d_terms, n_terms


def _is_zero(expr: sympy.Expr) -> bool:
    expr = sympy.cancel(expr)
    if expr == 0:
        return True
    return bool(sympy.simplify(expr) == 0)


def _nonlinear_message(coefficient: sympy.Expr, k: sympy.Symbol, shown: sympy.Expr, power: int) -> str:
    label = str(shown) if isinstance(shown, sympy.Symbol) else f"({shown})"
    name = sympy.Symbol(label)
    written = sympy.expand(coefficient.subs(k, name))
    numerator, denominator = sympy.fraction(sympy.cancel(coefficient))
    if k in denominator.free_symbols:
        reason = "it appears in a denominator"
        hint = f"try a ratio in which it occurs, such as 1/{name} or (symbol)/{name}"
    elif numerator.is_polynomial(k):
        reason = f"it enters with degree {sympy.Poly(numerator, k).degree()}"
        hint = "pick a parameter that occurs to the first power only"
    else:
        reason = "it enters through a function that is not linear in it"
        hint = "pick a parameter that occurs to the first power only"
    place = "the constant coefficient" if power == 0 else f"the coefficient of {s**power}"
    return (
        f"{label} does not enter the polynomial affinely: in {place}, {written}, {reason}; "
        f"a root locus needs Delta(s) = d(s) + {label} n(s) with d and n free of {label} ({hint})")


__all__ = ["split"]
