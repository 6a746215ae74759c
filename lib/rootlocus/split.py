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

from . import openloop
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
        If ``poly`` is not a polynomial in ``s``, or a coefficient of d(s) or n(s) is known not
        to be real (``sympy.I*k``, ``sqrt(-2)*k``, a symbol declared imaginary): a
        characteristic polynomial d(s) + k n(s) has real coefficients.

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
    if isinstance(parameter, sympy.Symbol):
        if solve_for is not None and solve_for != parameter:
            raise InvalidParameterError(
                f"solve_for={solve_for} is not the parameter {parameter}; solve_for is only for a "
                "product or ratio of symbols, leave it out for a single symbol")
        read_off = _split_in_domain(polynomial, parameter)
        if read_off is not None:
            return _with_parameter(*read_off, parameter)
        return _affine_split(polynomial.as_expr(), parameter, parameter)
    expr: sympy.Expr | None = None
    failures: list[NonlinearParameterError] = []
    for symbol in _candidates(parameter, solve_for):
        rest = sympy.powsimp(parameter / symbol ** _exponent(parameter, symbol))
        if _exponent(parameter, symbol) == 1:       # symbol = k / rest: n(s) gains a factor 1/rest
            read_off = _split_in_domain(polynomial, symbol, rest)
            if read_off is not None:
                return _with_parameter(*read_off, parameter)
        new = sympy.Dummy("k")
        value = (new / rest) ** _exponent(parameter, symbol)
        expr = polynomial.as_expr() if expr is None else expr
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
    return _with_parameter(sympy.Poly(sympy.Add(*d_terms), s), sympy.Poly(sympy.Add(*n_terms), s),
                           shown)


def _with_parameter(d: sympy.Poly, n: sympy.Poly, shown: sympy.Expr) -> tuple[sympy.Poly, sympy.Poly]:
    """``(d, n)``, once ``n`` is known not to be zero and no coefficient of ``d`` or ``n`` to be
    other than real (``shown`` names the parameter)."""
    if n.is_zero:
        raise ParameterNotFoundError(
            f"{shown} cancels out of the polynomial (its n(s) is 0); it does not move any root")
    for poly, name in ((d, "d(s)"), (n, "n(s)")):
        openloop.check_coefficients(poly, f"{name} of poly = d(s) + {shown} n(s)")
    return d, n


def _split_in_domain(polynomial: sympy.Poly, k: sympy.Symbol,
                     rest: sympy.Expr | None = None) -> tuple[sympy.Poly, sympy.Poly] | None:
    """d(s), n(s) read off the coefficients of ``polynomial`` in its own domain, without
    turning them into expressions: when that domain is the one sympy builds for polynomials or
    ratios of polynomials in symbols, with integer or rational coefficients, and ``k`` is one of
    its symbols. With ``rest``, the parameter is ``k * rest`` (a product or ratio solved for
    ``k``): n(s) is then divided by ``rest``, a monomial in the domain's other symbols.

    Each coefficient p/q of ``polynomial`` is then a reduced ratio of polynomials in the
    symbols. It is affine in ``k`` exactly when q is free of ``k`` and p has degree at most 1 in
    it; its part free of ``k`` goes to d(s) and its part in ``k`` (``k`` divided out) to n(s),
    each over q, and each result gets the domain sympy picks for its coefficients
    (:meth:`sympy.Poly.retract`), as ``sympy.Poly(expression, s)`` would. This reads sympy's
    domain elements (their terms, numerators and denominators), so it is taken only with a
    tested sympy (:data:`rootlocus.openloop.SYMPY_SHORTCUTS`). ``None`` when it does not apply
    or ``k`` does not enter affinely: the general path then decides, and words the error.
    """
    domain = polynomial.domain
    if not openloop.SYMPY_SHORTCUTS or not (domain.is_PolynomialRing or domain.is_FractionField):
        return None
    if not (domain.domain.is_ZZ or domain.domain.is_QQ) or k not in domain.symbols:
        return None
    scale = None
    if rest is not None:
        if not domain.is_FractionField or not rest.free_symbols <= set(domain.symbols):
            return None
        scale = domain.from_sympy(1 / rest)
    index = list(domain.symbols).index(k)
    fractions = domain.is_FractionField
    free: dict[tuple[int, ...], Any] = {}
    linear: dict[tuple[int, ...], Any] = {}
    for power, coefficient in polynomial.rep.terms():
        numerator, denominator = ((coefficient.numer, coefficient.denom) if fractions
                                  else (coefficient, None))
        if denominator is not None and denominator.degree(index) > 0:
            return None
        parts: tuple[dict, dict] = ({}, {})
        for exponents, value in numerator.items():
            if exponents[index] > 1:
                return None
            parts[exponents[index]][exponents[:index] + (0,) + exponents[index + 1:]] = value
        for part, target in zip(parts, (free, linear)):
            if part:
                element = numerator.ring.from_dict(part)
                target[power] = domain.field.new(element, denominator) if fractions else element
    if scale is not None:
        linear = {power: element * scale for power, element in linear.items()}
    d, n = (sympy.Poly.from_dict(terms, s, domain=domain).retract() for terms in (free, linear))
    return d, n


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
