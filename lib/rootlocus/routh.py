"""The Routh array of a polynomial, and the gains that keep d(s) + k n(s) Hurwitz.

For p(s) = a_n s**n + a_(n-1) s**(n-1) + ... + a_0 the array has one row per power of s,
from s**n down to s**0. The first two rows hold the coefficients of alternate powers; each
later row follows from the two above it,

    c_j = (b_0 a_(j+1) - a_0 b_(j+1)) / b_0,

where a and b are the rows two and one above. The number of sign changes down the first
column equals the number of roots in the open right half-plane, and p is Hurwitz (every root
in the open left half-plane) exactly when the first column is free of zeros and of sign
changes. Two cases need care, handled as textbooks do:

* a zero first element in an otherwise nonzero row is replaced by a small positive symbol
  epsilon (the "epsilon method"), and signs are read in the limit epsilon -> 0+;
* a row of zeros means the row above is an auxiliary polynomial A(s) (even or odd) whose roots
  are roots of p symmetric about the origin; the zero row is replaced by the coefficients of
  A'(s).

Entries are sympy expressions, so a symbolic gain k in the coefficients gives rational
functions of k (zero tests then mean "identically zero"). :func:`stable_gain_range` uses this
to find, exactly, the set of real k for which d(s) + k n(s) is Hurwitz.

Examples
--------
>>> import sympy
>>> from rootlocus import s
>>> k = sympy.Symbol("k")
>>> routh_array(s**3 + 3*s**2 + 2*s + k).first_column
(1, 3, 2 - k/3, k)
>>> routh_array(s**3 + s**2 + 2*s + 8).right_half_plane_roots
2
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import sympy
from mpmath.libmp import prec_to_dps

from .arguments import BUILD_OPENLOOP, require_openloop
from .errors import NotPolynomialError, SymbolicCoefficientsError
from .evans import check_not_degenerate
from .exactroots import halved, sign_at
from .openloop import OpenLoop, PolynomialLike, as_polynomial
from .symbols import s

#: The small positive number of the epsilon method.
epsilon: sympy.Symbol = sympy.Symbol("epsilon", positive=True)


@dataclass(frozen=True)
class RouthArray:
    """The Routh array of one polynomial; build it with :func:`routh_array`.

    Attributes
    ----------
    polynomial : sympy.Poly
        The polynomial in ``s`` the array was built from.
    rows : tuple of tuple of sympy.Expr
        ``rows[i]`` is the row of s**(n - i); row lengths shrink as the powers do.
    epsilon_rows : tuple of int
        Indices of the rows whose zero first element was replaced by :data:`epsilon`.
    auxiliary_rows : tuple of int
        Indices of the rows that were all zero and were replaced by the derivative of the
        auxiliary polynomial formed from the row above.

    Examples
    --------
    >>> from rootlocus import s
    >>> array = routh_array(s**4 + s**3 + 3*s**2 + 3*s + 2)
    >>> array.epsilon_rows, array.sign_changes
    ((2,), 2)
    """

    polynomial: sympy.Poly
    rows: tuple[tuple[sympy.Expr, ...], ...]
    epsilon_rows: tuple[int, ...]
    auxiliary_rows: tuple[int, ...]

    @property
    def first_column(self) -> tuple[sympy.Expr, ...]:
        """The first element of every row, from s**n down to s**0.

        Examples
        --------
        >>> from rootlocus import s
        >>> routh_array(s**2 + 2*s + 5).first_column
        (1, 2, 5)
        """
        return tuple(row[0] for row in self.rows)

    @cached_property
    def first_column_signs(self) -> tuple[int, ...]:
        """Signs (+1/-1, or 0 for an exactly zero entry) of the first column, epsilon -> 0+.

        Raises
        ------
        SymbolicCoefficientsError
            If an entry holds a symbol other than :data:`epsilon`.

        Examples
        --------
        >>> from rootlocus import s
        >>> routh_array(s**3 + s**2 + 2*s + 8).first_column_signs
        (1, 1, -1, 1)
        """
        return tuple(_sign_as_epsilon_vanishes(entry) for entry in self.first_column)

    @property
    def sign_changes(self) -> int:
        """The number of sign changes down the first column (numeric polynomials).

        Examples
        --------
        >>> from rootlocus import s
        >>> routh_array(s**2 - 1).sign_changes
        1
        """
        signs = [sign for sign in self.first_column_signs if sign != 0]
        return sum(1 for a, b in zip(signs, signs[1:]) if a != b)

    @property
    def right_half_plane_roots(self) -> int:
        """How many roots lie in the open right half-plane (the number of sign changes).

        Examples
        --------
        >>> from rootlocus import s
        >>> routh_array((s - 1)*(s - 2)*(s + 3)).right_half_plane_roots
        2
        """
        return self.sign_changes

    @property
    def is_hurwitz(self) -> bool:
        """True when every root lies in the open left half-plane.

        That is: a regular array (no epsilon, no auxiliary row) whose first column has one
        strict sign throughout.

        Examples
        --------
        >>> from rootlocus import s
        >>> routh_array(s**2 + 2*s + 5).is_hurwitz, routh_array(s**2 + 4).is_hurwitz
        (True, False)
        """
        signs = self.first_column_signs
        if self.epsilon_rows or self.auxiliary_rows or 0 in signs:
            return False
        return len(set(signs)) == 1

    @property
    def auxiliary_polynomials(self) -> tuple[sympy.Poly, ...]:
        """The auxiliary polynomials A(s), one per all-zero row; their roots are roots of p.

        Examples
        --------
        >>> from rootlocus import s
        >>> routh_array(s**3 + 2*s**2 + 4*s + 8).auxiliary_polynomials
        (Poly(2*s**2 + 8, s, domain='ZZ'),)
        """
        degree = self.polynomial.degree()
        polynomials = []
        for index in self.auxiliary_rows:
            above = self.rows[index - 1]
            power = degree - (index - 1)
            polynomials.append(sympy.Poly(
                sum(c * s ** (power - 2 * j) for j, c in enumerate(above)), s))
        return tuple(polynomials)


def routh_array(poly: PolynomialLike) -> RouthArray:
    """The Routh array of ``poly`` (a polynomial in ``s``, coefficients may hold symbols).

    A polynomial whose coefficients are numbers, some of them floating-point, has its Floats
    read as the decimals they print as (2.57 as 257/100, 0.1 as 1/10, as
    :func:`stable_gain_range` reads them), its array computed exactly and its entries written
    back as Floats of the coefficients' precision. So a row that vanishes for those decimals is
    a row of zeros, as for the exact polynomial, not a rounding residue such as 6.7e-16 whose
    sign would be noise: ``1.0*s**5 + 2.0*s**3 + 1.0*s`` has the auxiliary rows of
    ``s**5 + 2*s**3 + s``. Digits beyond those a Float prints (15 significant for a double)
    are not read.

    Parameters
    ----------
    poly
        A sympy ``Poly`` or expression in :data:`rootlocus.s`; highest power first is the
        order of its rows.

    Returns
    -------
    RouthArray

    Raises
    ------
    NotPolynomialError
        If ``poly`` is not a polynomial in ``s``, or is identically zero.

    Examples
    --------
    >>> from rootlocus import s
    >>> routh_array(s**3 + 2*s**2 + 4*s + 8).rows
    ((1, 4), (2, 8), (4,), (8,))
    >>> routh_array(s**3 + 2*s**2 + 4*s + 8).auxiliary_rows
    (2,)
    >>> routh_array(1.0*s**5 + 2.0*s**3 + 1.0*s).auxiliary_rows
    (1, 4)
    """
    polynomial = as_polynomial(poly, "poly", "routh_array(poly)")
    if polynomial.is_zero:
        raise NotPolynomialError("poly is identically zero; a Routh array needs a nonzero polynomial")
    precision = _float_precision(polynomial)
    coefficients = [sympy.cancel(c) for c in polynomial.all_coeffs()]
    if precision:
        coefficients = [_decimal_rational(c) for c in coefficients]
    degree = len(coefficients) - 1
    rows: list[list[sympy.Expr]] = [coefficients[0::2], coefficients[1::2]] if degree else \
        [coefficients]
    epsilon_rows: list[int] = []
    auxiliary_rows: list[int] = []

    def fix(index: int) -> None:
        row = rows[index]
        if all(_vanishes(entry) for entry in row):
            above = rows[index - 1]
            power = degree - (index - 1)
            rows[index] = [sympy.cancel((power - 2 * j) * above[j]) for j in range(len(row))]
            auxiliary_rows.append(index)
        if _vanishes(rows[index][0]):
            rows[index][0] = epsilon
            epsilon_rows.append(index)

    if degree:
        rows[1] = rows[1] or [sympy.Integer(0)]
        fix(1)
    for index in range(2, degree + 1):
        above, last = rows[index - 2], rows[index - 1]
        width = (degree - index) // 2 + 1

        def entry(row: list[sympy.Expr], j: int) -> sympy.Expr:
            return row[j] if j < len(row) else sympy.Integer(0)

        rows.append([sympy.cancel((last[0] * entry(above, j + 1) - above[0] * entry(last, j + 1))
                                  / last[0]) for j in range(width)])
        fix(index)
    if precision:
        rows = [[_as_float(entry, precision) for entry in row] for row in rows]
    return RouthArray(polynomial=polynomial, rows=tuple(tuple(row) for row in rows),
                      epsilon_rows=tuple(epsilon_rows), auxiliary_rows=tuple(auxiliary_rows))


def stable_gain_range(openloop: OpenLoop) -> sympy.Set:
    """The set of real k for which every root of d(s) + k n(s) is in the open left half-plane.

    Built from the Routh array of d + k n with k symbolic: the first column must keep one
    strict sign. The real roots of the numerators and denominators of its entries cut the real
    line into open gaps in none of which an entry changes sign, so one rational test point
    decides each gap. Exact for rational coefficients (the ends are rationals, square roots or
    ``CRootOf`` numbers); floating-point coefficients are read as the decimals they print as
    (2.57 as 257/100). A gain at which the degree of d + k n drops (deg n = deg d) is never in
    the set.

    Parameters
    ----------
    openloop
        The loop k n(s)/d(s), with numeric coefficients.

    Returns
    -------
    sympy.Set
        An ``Interval``, a ``Union`` of them, or ``EmptySet``.

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an :class:`~rootlocus.openloop.OpenLoop`.
    DegenerateLocusError
        If d(s) is a constant or a constant multiple of n(s) (no root moves with k).
    SymbolicCoefficientsError
        If the loop holds symbols (they would have to be numbers to decide the signs).

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> stable_gain_range(OpenLoop(num=1, den=s*(s + 1)*(s + 2)))
    Interval.open(0, 6)
    >>> stable_gain_range(OpenLoop(num=s - 1, den=s**2 + 3*s + 2))
    Interval.open(-3, 2)
    >>> stable_gain_range(OpenLoop(num=s, den=s**4 + s**3 + 3*s**2 + 1))
    Interval.open(3/2 - sqrt(5)/2, sqrt(5)/2 + 3/2)
    """
    require_openloop(openloop, "stable_gain_range",
                     BUILD_OPENLOOP + " (for one polynomial use routh_array(poly).is_hurwitz)")
    check_not_degenerate(openloop)
    if not openloop.is_numeric:
        names = ", ".join(sorted(str(x) for x in openloop.symbols))
        raise SymbolicCoefficientsError(
            f"the stable gain range needs numeric coefficients, but the loop holds {names}; "
            "substitute numbers first, for example stable_gain_range(loop.subs({...}))")
    k = sympy.Symbol("k", real=True)
    rational = {c: _decimal_rational(c)
                for c in openloop.num_coeffs + openloop.den_coeffs if c.has(sympy.Float)}
    den = openloop.den.as_expr().xreplace(rational)
    num = openloop.num.as_expr().xreplace(rational)
    array = routh_array(sympy.Poly(den + k * num, s))
    if array.epsilon_rows or array.auxiliary_rows:
        return sympy.S.EmptySet  # a first-column entry vanishes for every k: never Hurwitz
    return _one_strict_sign_set(array.first_column, k)


def _one_strict_sign_set(column: tuple[sympy.Expr, ...], k: sympy.Symbol) -> sympy.Set:
    """The real k at which every entry of ``column`` (rational functions of k) has one strict sign.

    Every real root of a numerator or a denominator is excluded (an entry is zero or undefined
    there); between two neighbouring roots no entry changes sign, so one rational test point
    decides each gap exactly. The roots are exact: rationals, square roots for quadratic factors,
    ``CRootOf`` otherwise; an irrational root is built only where it ends a piece of the set.
    Signs are taken in integer arithmetic (:func:`rootlocus.exactroots.sign_at`), the gaps are found by
    :func:`_isolating_intervals`.
    """
    parts = [_integer_coefficients(sympy.Poly(part, k))
             for entry in column for part in sympy.fraction(sympy.cancel(entry))]
    rational_roots: set[Fraction] = set()
    factors: list[sympy.Poly] = []             # the distinct irreducible factors of degree >= 2
    for part in parts:
        for factor, _ in sympy.Poly(part, k).factor_list()[1]:
            if factor.degree() == 1:
                rational_roots.add(Fraction(int(-factor.nth(0)), int(factor.nth(1))))
            elif not any(known.degree() == factor.degree() and known.rem(factor).is_zero
                         for known in factors):
                factors.append(factor)
    points: list[tuple[Fraction, Fraction, int | None]] = [(q, q, None) for q in rational_roots]
    if factors:
        points += _isolating_intervals(factors, rational_roots)
    points.sort(key=lambda point: point[:2])
    tests = [(points[0][0] - 1 if points else Fraction(0)),
             *((left[1] + right[0]) / 2 for left, right in zip(points, points[1:])),
             *([points[-1][1] + 1] if points else [])]
    ends = _Ends(factors, points)
    pieces = []
    for gap, test in enumerate(tests):
        signs = {sign_at(parts[i], test) * sign_at(parts[i + 1], test)
                 for i in range(0, len(parts), 2)}
        if len(signs) == 1:
            pieces.append(sympy.Interval.open(ends.at(gap - 1), ends.at(gap)))
    return sympy.Union(*pieces) if pieces else sympy.S.EmptySet


class _Ends:
    """The exact real roots of the sorted ``points`` by index (-1 and len(points): -oo and oo).

    A point (q, q, None) is the rational q; a point (a, b, i) is the one root of ``factors[i]``
    in (a, b), the j-th real root of that factor when j points before it belong to it too. Each
    factor's real roots are built (sympy's radicals or ``CRootOf``) when one is first asked for.
    """

    def __init__(self, factors: list[sympy.Poly], points: list[tuple[Fraction, Fraction, int | None]]):
        self.factors = factors
        self.points = points
        self.roots: dict[int, list[sympy.Expr]] = {}

    def at(self, index: int) -> sympy.Expr:
        if index < 0:
            return sympy.S.NegativeInfinity
        if index >= len(self.points):
            return sympy.S.Infinity
        low, _, owner = self.points[index]
        if owner is None:
            return sympy.Rational(low.numerator, low.denominator)
        if owner not in self.roots:
            self.roots[owner] = self.factors[owner].real_roots()
        rank = sum(point[2] == owner for point in self.points[:index])
        return self.roots[owner][rank]


def _isolating_intervals(factors: list[sympy.Poly], avoid: set[Fraction]
                         ) -> list[tuple[Fraction, Fraction, int]]:
    """(a, b, i) for each real root of the product of ``factors`` (distinct, irreducible, of degree
    >= 2): a < b rational, the root the one of ``factors[i]`` in (a, b), no number of ``avoid``
    in the closed [a, b], the closed intervals disjoint, in increasing order.

    sympy isolates each factor's real roots (``Poly.intervals``: disjoint for one factor). Where
    two factors' intervals meet, the wider is halved, keeping the half where its factor changes
    sign, until they part; an interval that holds a number to avoid is cut there and halved
    towards its root. Both end, because distinct irreducible factors share no root and none of
    their roots is rational, and each step costs one exact evaluation: the cost grows with the
    digits of the coefficients and with how close the closest two roots are, not with how far
    apart in scale the roots are (refining every interval to the narrowest one's width, as this
    function did before, took 10 to 28 s on loops with coefficients from 5e-324 to 1.7e308).
    """
    coefficients = [_integer_coefficients(factor) for factor in factors]
    found = sorted((Fraction(int(a.p), int(a.q)), Fraction(int(b.p), int(b.q)), owner)
                   for owner, factor in enumerate(factors) for (a, b), _ in factor.intervals())
    index = 0                          # the intervals before found[index] are disjoint
    while index + 1 < len(found):
        (low, high, _), (next_low, next_high, _) = found[index], found[index + 1]
        if high < next_low:
            index += 1
            continue
        low, high, owner = found.pop(index if high - low >= next_high - next_low else index + 1)
        bisect.insort(found, (*halved(coefficients[owner], low, high), owner))
        index = max(index - 1, 0)
    separated = []
    for low, high, owner in found:
        for q in sorted(avoid):
            if low <= q <= high:
                low, high = _without(coefficients[owner], low, high, q)
        separated.append((low, high, owner))
    return separated


def _without(coefficients: list[int], low: Fraction, high: Fraction, q: Fraction
             ) -> tuple[Fraction, Fraction]:
    """A part of [low, high] that still holds the one root there of the polynomial, and not q.

    The polynomial changes sign once on [low, high], at an irrational root, and low <= q <= high:
    its sign at q says on which side of q the root is, and that side is halved towards q until a
    midpoint falls between q and the root.
    """
    sign_at_q = sign_at(coefficients, q)
    far = high if sign_at_q == sign_at(coefficients, low) else low
    while True:
        middle = (q + far) / 2
        if sign_at(coefficients, middle) == sign_at_q:   # the root is between middle and far
            return (middle, far) if middle < far else (far, middle)
        far = middle


def _float_precision(polynomial: sympy.Poly) -> int:
    """The binary precision of the widest Float among the coefficients of a polynomial free of
    symbols, or 0 when a coefficient holds a symbol or none is a Float (an exact array)."""
    coefficients = polynomial.all_coeffs()
    if any(c.free_symbols for c in coefficients):
        return 0
    return max((_bits(number) for c in coefficients for number in c.atoms(sympy.Float)), default=0)


def _bits(number: sympy.Float) -> int:
    """The binary precision of a sympy Float: sympy's own ``_prec`` (not public API), or a
    double's 53 bits where a sympy has none."""
    bits = getattr(number, "_prec", None)
    return bits if isinstance(bits, int) and bits > 0 else 53


def _decimal_rational(number: sympy.Expr) -> sympy.Expr:
    """``number`` with its Floats read as the decimals they print as (2.57 as 257/100).

    Examples
    --------
    >>> _decimal_rational(sympy.Float(2.57)), _decimal_rational(sympy.Float(0.8) + sympy.I)
    (257/100, 4/5 + I)
    """
    return sympy.nsimplify(number, rational=True)


def _as_float(entry: sympy.Expr, precision: int) -> sympy.Expr:
    """An exact array entry (a number, or a rational function of epsilon) written with Floats of
    ``precision`` bits, as the float polynomial it came from was."""
    if entry.is_number and entry.is_real:
        return sympy.Float(entry, precision=precision)
    return sympy.nfloat(entry, prec_to_dps(precision), exponent=False)


def _vanishes(entry: sympy.Expr) -> bool:
    """Whether an array entry (already cancelled) is zero: exactly, as a float (``Float(0.0)``,
    which sympy does not count as equal to ``0``), or identically in its symbols.

    Examples
    --------
    >>> _vanishes(sympy.Float(0.0)), _vanishes(sympy.Integer(0)), _vanishes(epsilon)
    (True, True, False)
    """
    return entry.is_zero is True


def _integer_coefficients(poly: sympy.Poly) -> list[int]:
    """Integer coefficients of a positive multiple of ``poly``, highest power first."""
    _, cleared = poly.clear_denoms()
    return [int(c) for c in cleared.all_coeffs()]


def _sign_as_epsilon_vanishes(entry: sympy.Expr) -> int:
    """The sign of ``entry`` for small positive epsilon (0 only for an exact zero)."""
    others = entry.free_symbols - {epsilon}
    if others:
        names = ", ".join(sorted(str(x) for x in others))
        raise SymbolicCoefficientsError(
            f"the first-column entry {entry} holds {names}, so its sign is unknown; substitute "
            "numbers first (or use stable_gain_range for a gain k)")
    numer, denom = sympy.fraction(sympy.cancel(entry))
    sign = 1
    for part in (numer, denom):
        poly = sympy.Poly(part, epsilon)
        if poly.is_zero:
            return 0
        lowest = poly.terms()[-1][1]  # coefficient of the lowest power of epsilon
        sign *= 1 if lowest > 0 else -1
    return sign


__all__ = ["RouthArray", "epsilon", "routh_array", "stable_gain_range"]
