"""Exact roots of rational polynomials, as sympy gives them, isolated with FLINT.

``sympy.Poly.all_roots()`` returns rationals, radicals (quadratic and binomial factors) and
``CRootOf(f, i)`` objects, where ``f`` is an irreducible factor and ``i`` the root's index in
sympy's order: the real roots of ``f`` increasing, then its complex roots as sympy's
Collins-Krandick isolation finds them (upper half-plane roots by the lower-left corner of
their first isolating rectangle, each preceded by its conjugate). sympy isolates those roots
in exact rational arithmetic, which takes tens to hundreds of milliseconds a polynomial.

:func:`polynomial_roots` gives the same sympy numbers from FLINT instead (python-flint): the
polynomial is scaled as sympy scales it (``preprocess_roots``), factored over the integers
(``fmpz_poly.factor``), the roots of each factor are enclosed in certified balls
(``fmpz_poly.complex_roots``), and sympy's index of each complex root follows from replaying
sympy's bisection of its isolating rectangle on those balls. When a ball touches one of the
bisection lines (a root exactly on it, such as a root on the imaginary axis), the replay
cannot tell which side sympy puts it on, and sympy's own public ``CRootOf`` decides instead.
Each root also carries its double-precision value (the ball's centre), so nothing has to ask
sympy for decimals. FLINT's root finder runs in C, where no interrupt reaches it, and its time
grows steeply with the size of the coefficients when roots are close: a factor whose degree
times the bits of its largest coefficient exceeds :data:`FLINT_ROOT_BITS` gets a search whose
precision is capped (:data:`CAPPED_PRECISION`), so that it ends soon, found or not; where it
does not isolate every root, sympy does (slower, exact, interruptible).

Examples
--------
>>> roots = polynomial_roots([1, 0, 1, 1])           # x**3 + x + 1
>>> [r.expr for r in roots]
[CRootOf(x**3 + x + 1, 0), CRootOf(x**3 + x + 1, 1), CRootOf(x**3 + x + 1, 2)]
>>> [r.is_real for r in roots]
[True, False, False]
>>> roots[0].value
(-0.68232780382801...+0j)
>>> [r.expr for r in polynomial_roots([2, 0, -4])]   # 2 x**2 - 4
[-sqrt(2), sqrt(2)]
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import flint
import sympy
from sympy.polys.polyclasses import DMP
from sympy.polys.polyroots import roots_binomial
from sympy.polys.rootisolation import dup_isolate_complex_roots_sqf

from .doubles import saturated
from .errors import InvalidRootError
from .sympyversions import is_tested_sympy

#: The variable of sympy's root objects (``CRootOf(x**3 + x + 1, 0)``).
x: sympy.Symbol = sympy.Symbol("x")


_MAX_DEPTH = 400  # bisections of sympy's rectangle before the replay gives up

#: FLINT isolates the roots of an irreducible factor when its degree times the bits of its
#: largest coefficient is at most this; sympy isolates the others. Measured on this project's
#: 2-core machine, FLINT took 0.02 to 0.24 s at this size on Mignotte's polynomials and on
#: clustered ones ((x - 1)**2 (x - 10**e) ... + 1) of degree 3 to 20, 7.5 s on a clustered cubic
#: of size 4 000, and never ended on a cubic of 1 432-digit coefficients (from the Routh array of
#: a loop with coefficients across the double range), which sympy isolates in 2 s. Factors of
#: the course's loops have sizes below 500.
FLINT_ROOT_BITS: int = 1500

#: A larger factor's roots are searched for at a precision of at most this many times its
#: coefficients' bits (plus 64): a few milliseconds, found or not. Measured on this project's
#: machine: 46 of 49 irreducible factors of degree 3 to 6 with coefficients from 10**-150 to
#: 10**300 isolated in at most 6 ms (sympy took up to minutes on them); the clustered cubic
#: (x - 1)**2 (x - 10**e) + 1 gave up in 3 to 60 ms for e = 100 to 600. 0 turns the search off.
CAPPED_PRECISION: int = 16


@dataclass(frozen=True)
class ExactRoot:
    """One root of a rational polynomial: which root it is, and its double value.

    The root is ``scale`` times root number ``index`` (sympy's ``CRootOf`` index) of the
    irreducible integer polynomial ``factor``.

    Attributes
    ----------
    factor : tuple of int
        The irreducible factor, highest power first, primitive, positive leading coefficient.
    index : int
        sympy's index of the root among the roots of ``factor``.
    scale : int
        The integer sympy scaled the polynomial's variable by before factoring it.
    value : complex
        The root to double precision.
    is_real : bool
        Whether the root is real (certified, not a tolerance).

    Examples
    --------
    >>> root = ExactRoot(factor=(1, 0, -2), index=1, scale=1, value=1.4142135623730951 + 0j,
    ...                  is_real=True)
    >>> root.expr
    sqrt(2)
    """

    factor: tuple[int, ...]
    index: int
    scale: int
    value: complex
    is_real: bool

    @cached_property
    def factor_root(self) -> sympy.Expr:
        """Root ``index`` of ``factor`` itself (before scaling), as sympy writes it."""
        return _factor_root_expr(self.factor, self.index)

    @cached_property
    def expr(self) -> sympy.Expr:
        """The root as the sympy number ``Poly.all_roots()`` gives for it."""
        root = self.factor_root
        return root if self.scale == 1 else sympy.Integer(self.scale) * root

    @property
    def degree(self) -> int:
        """The degree of the root's irreducible factor (1 rational, 2 quadratic irrational)."""
        return len(self.factor) - 1


def polynomial_roots(coefficients: Sequence[int | Fraction]) -> tuple[ExactRoot, ...]:
    """All roots of a rational polynomial, repeated by multiplicity.

    Real roots come first, increasing, then complex roots by real part, then imaginary part.
    The ``expr`` of each root is the sympy number that ``Poly(coefficients, x).all_roots()``
    holds for it.

    Parameters
    ----------
    coefficients
        Rational coefficients, highest power first; the leading one nonzero.

    Returns
    -------
    tuple of ExactRoot

    Raises
    ------
    InvalidRootError
        If a coefficient is not rational or the leading one is zero.

    Examples
    --------
    >>> [(r.expr, r.value) for r in polynomial_roots([1, 2, 5, 0])]
    [(0, 0j), (-1 - 2*I, (-1-2j)), (-1 + 2*I, (-1+2j))]
    """
    integers = _primitive_integers(coefficients)
    scale, scaled = _integer_basis_scaled(integers)
    real: list[ExactRoot] = []
    other: list[ExactRoot] = []
    for factor, multiplicity in _factor(scaled):
        for root in _isolated(factor):
            scaled_root = root if scale == 1 else ExactRoot(
                factor=root.factor, index=root.index, scale=scale,
                value=_scaled_value(root.value, scale), is_real=root.is_real)
            (real if root.is_real else other).extend([scaled_root] * multiplicity)
    real.sort(key=lambda r: r.value.real)
    other.sort(key=lambda r: (r.value.real, r.value.imag))
    return tuple(real + other)


def _scaled_value(value: complex, scale: int) -> complex:
    """``scale * value``, infinite (not an OverflowError) in a part beyond double precision."""
    factor = saturated(scale)
    return complex(value.real * factor if value.real else 0.0,
                   value.imag * factor if value.imag else 0.0)


def scaled_factor(coefficients: Sequence[int | Fraction]) -> tuple[int, tuple[int, ...]]:
    """The scale b and the integer polynomial q of an irreducible rational polynomial's roots.

    For an irreducible p (over Q) every root is b times a root of q, and the
    :class:`ExactRoot` objects :func:`polynomial_roots` gives for p have ``scale = b`` and
    ``factor = q``: q is p with denominators cleared, scaled as sympy scales it, primitive,
    with a positive leading coefficient. Nothing is factored, so p must be irreducible.

    Examples
    --------
    >>> scaled_factor([1, 0, 8, 16])               # x**3 + 8 x + 16 = 8 (y**3 + 2 y + 2), x = 2 y
    (2, (1, 0, 2, 2))
    >>> scaled_factor([Fraction(-1, 2), 0, 0, 1])
    (1, (1, 0, 0, -2))
    """
    scale, scaled = _integer_basis_scaled(_primitive_integers(coefficients))
    content = math.gcd(*scaled) * (1 if scaled[0] > 0 else -1)
    return scale, tuple(c // content for c in scaled)


def crootof_value(root: sympy.CRootOf) -> complex:
    """The double value of a sympy ``CRootOf``, from FLINT's enclosures of its polynomial's roots.

    Examples
    --------
    >>> crootof_value(sympy.CRootOf(x**3 - x - 1, 1))
    (-0.662358978622373...-0.562279512062301...j)
    """
    return _crootof_root(root).value


@functools.lru_cache(maxsize=8192)
def _crootof_root(root: sympy.CRootOf) -> ExactRoot:
    factor = tuple(int(c) for c in root.poly.rep.to_list())
    known = _KNOWN_REAL.get((factor, root.index))
    if known is not None:
        return ExactRoot(factor=factor, index=root.index, scale=1, value=complex(known, 0.0),
                         is_real=True)
    return _isolated(factor)[root.index]


#: How many real roots :func:`remember_real_roots` keeps (the oldest are forgotten first).
KNOWN_ROOTS_SIZE: int = 8192

_KNOWN_REAL: dict[tuple[tuple[int, ...], int], float] = {}


def remember_real_roots(factor: Sequence[int], values: Mapping[int, float]) -> None:
    """Record the double values of real roots of ``factor``, so none is isolated for them.

    :func:`crootof_value` (and so :func:`rootlocus.approx.numeric`) then answers for
    ``CRootOf(factor, index)`` from ``values`` instead of isolating every root of ``factor``.
    For callers that know real roots already, certified: each value must be root number
    ``index`` of ``factor`` (sympy's order, real roots first), rounded to the nearest double
    (the centre of a FLINT ball around it, as :func:`polynomial_roots` rounds its values).

    Parameters
    ----------
    factor
        An irreducible integer polynomial, highest power first, primitive, positive leading
        coefficient (as :attr:`ExactRoot.factor` holds them).
    values
        The double value of each real root by its index.

    Examples
    --------
    >>> remember_real_roots((1, 0, -3, -1), {2: 1.8793852415718169})
    >>> crootof_value(sympy.CRootOf(x**3 - 3*x - 1, 2))
    (1.8793852415718169+0j)
    """
    key_factor = tuple(int(c) for c in factor)
    for index, value in values.items():
        _KNOWN_REAL.pop((key_factor, index), None)
        _KNOWN_REAL[(key_factor, index)] = float(value)
    while len(_KNOWN_REAL) > KNOWN_ROOTS_SIZE:
        del _KNOWN_REAL[next(iter(_KNOWN_REAL))]


def is_real_root(root: sympy.Expr) -> bool:
    """Whether an exact root (rational, radical or ``CRootOf``) is real, without sympy isolating it.

    Examples
    --------
    >>> is_real_root(sympy.CRootOf(x**3 - x - 1, 0)), is_real_root(1 + sympy.I)
    (True, False)
    """
    if isinstance(root, sympy.CRootOf):
        return _crootof_root(root).is_real
    found = [c for c in root.atoms(sympy.CRootOf)]
    if not found:
        return bool(root.is_real)
    if root.func is sympy.Mul and len(root.args) == 2 and root.args[0].is_Rational:
        return is_real_root(root.args[1])
    return bool(root.is_real)


def clear_cache() -> None:
    """Forget every isolated polynomial and remembered root (for benchmarks that must start cold).

    Examples
    --------
    >>> clear_cache()
    """
    _isolated.cache_clear()
    _enclosures.cache_clear()
    _sympy_real_enclosures.cache_clear()
    _KNOWN_REAL.clear()
    _crootof_root.cache_clear()
    _pure_poly.cache_clear()


# ---------------------------------------------------------------------- sympy's preprocessing
def _primitive_integers(coefficients: Sequence[int | Fraction]) -> list[int]:
    """Integer coefficients, denominators cleared and content divided out (sign kept)."""
    pairs: list[tuple[int, int]] = []  # (numerator, denominator) of each coefficient
    for c in coefficients:
        if isinstance(c, (int, Fraction)) and not isinstance(c, bool):
            pairs.append((c.numerator, c.denominator))
        elif isinstance(c, sympy.Basic):
            if not c.is_Rational:
                raise InvalidRootError(f"the coefficient {c} is not rational; exact roots need "
                                       "rational coefficients")
            pairs.append((int(c.p), int(c.q)))
        else:
            raise InvalidRootError(f"the coefficient {c!r} is not rational; exact roots need "
                                   "int, Fraction or sympy.Rational coefficients")
    if not pairs or pairs[0][0] == 0:
        raise InvalidRootError("the leading coefficient is zero or missing; give the polynomial "
                               "highest power first, with a nonzero leading coefficient")
    denominator = math.lcm(*(q for _, q in pairs))
    integers = [p * (denominator // q) for p, q in pairs]
    content = math.gcd(*integers)
    return [c // content for c in integers]


def _integer_basis_scaled(coefficients: list[int]) -> tuple[int, list[int]]:
    """sympy's ``_integer_basis``: the b with p(b y) = m q(y), q of smaller coefficients.

    Returns b (1 when there is none) and q, as ``preprocess_roots`` computes them.
    """
    n = len(coefficients) - 1
    terms = [(n - i, c) for i, c in enumerate(coefficients) if c != 0]
    monoms = [m for m, _ in terms]
    magnitudes = [abs(c) for _, c in terms]
    basis = None
    if magnitudes[0] < magnitudes[-1]:
        magnitudes = list(reversed(magnitudes))
        top = monoms[0]
        monoms = [top - m for m in reversed(monoms)]
        monoms, magnitudes = monoms[:-1], magnitudes[:-1]
        if len(monoms) == 1:
            root = _integer_root(magnitudes[0], monoms[0])
            basis = root
        else:
            basis = _largest_basis(monoms, magnitudes)
    if basis is None:
        return 1, coefficients
    return basis, [c // basis**i for i, c in enumerate(coefficients)]


def _integer_root(value: int, degree: int) -> int | None:
    """The integer r >= 0 with r**degree == value, or None."""
    if degree <= 0 or value < 0:
        return None
    root, exact = sympy.integer_nthroot(value, degree)
    return int(root) if exact else None


def _largest_basis(monoms: list[int], magnitudes: list[int]) -> int | None:
    """The largest b > 1 with b**m dividing c for every pair (m >= 1, c), None when there is none.

    sympy's ``_integer_basis`` tries the divisors of gcd(c) from the largest down. A divisor b
    passes exactly when, for each prime p, its exponent in b is at most the least of
    floor(v_p(c) / m); so the largest passing divisor is the product of p to that least
    exponent, found from the primes of the gcd without listing its divisors (10**400 * 3**50
    has 8 million).

    Examples
    --------
    >>> _largest_basis([1, 2], [12, 144]), _largest_basis([1, 3], [6, 16]), _largest_basis([2], [7])
    (12, 2, None)
    >>> _largest_basis([1, 2], [10**400 * 3**50, 10**800 * 3**101]) == 10**400 * 3**50
    True
    """
    basis = 1
    for prime, _ in _prime_factors(math.gcd(*magnitudes)):
        basis *= prime ** min(_valuation(c, prime) // m for m, c in zip(monoms, magnitudes))
    return basis if basis > 1 else None


def _valuation(n: int, prime: int) -> int:
    """The exponent of ``prime`` in ``n`` > 0."""
    exponent = 0
    while n % prime == 0:
        n //= prime
        exponent += 1
    return exponent


#: :func:`_prime_factors` takes the primes below about 2 ** _SMOOTH_BITS from FLINT.
_SMOOTH_BITS: int = 16


def _prime_factors(n: int) -> list[tuple[int, int]]:
    """The prime factorisation of n >= 1, as (prime, exponent) pairs, increasing.

    FLINT's ``factor_smooth`` takes out the small primes (below about 2 ** _SMOOTH_BITS)
    and recognises a cofactor that is a prime or a power of one, in a millisecond. A cofactor
    made of larger primes is factored by sympy's ``factorint``, as sympy would factor it:
    FLINT's full factoriser runs in C, where no interrupt reaches it, and on this project's
    machine it took 4.6 s on a product of two 30-digit primes and more than a minute on one of
    two 40-digit primes.

    Examples
    --------
    >>> _prime_factors(12), _prime_factors(1), _prime_factors(2**1000 * 5**30)[1]
    ([(2, 2), (3, 1)], [], (5, 30))
    >>> _prime_factors(65537 * 65539 * 7**2)
    [(7, 2), (65537, 1), (65539, 1)]
    """
    found: dict[int, int] = {}
    for base, exponent in flint.fmpz(n).factor_smooth(_SMOOTH_BITS):
        base, exponent = int(base), int(exponent)
        if flint.fmpz(base).is_probable_prime():
            found[base] = found.get(base, 0) + exponent
        else:
            for prime, inner in sympy.factorint(base).items():
                found[int(prime)] = found.get(int(prime), 0) + int(inner) * exponent
    return sorted(found.items())


def _factor(coefficients: list[int]) -> list[tuple[tuple[int, ...], int]]:
    """Irreducible factors over Z (primitive, positive leading coefficient) and multiplicities."""
    if len(coefficients) == 1:
        return []
    _, factors = flint.fmpz_poly(coefficients[::-1]).factor()
    result = []
    for factor, multiplicity in factors:
        values = [int(c) for c in factor.coeffs()][::-1]
        if values[0] < 0:
            values = [-c for c in values]
        result.append((tuple(values), int(multiplicity)))
    return result


# ---------------------------------------------------------------------- isolation
@functools.lru_cache(maxsize=4096)
def _isolated(factor: tuple[int, ...]) -> tuple[ExactRoot, ...]:
    """The roots of an irreducible integer polynomial in sympy's index order."""
    if len(factor) <= 3:
        return tuple(ExactRoot(factor=factor, index=i, scale=1, value=v, is_real=real)
                     for i, (v, real) in enumerate(_low_degree_values(factor)))
    found = _enclosures(factor)
    if found is None:
        roots = [sympy.CRootOf(_pure_poly(factor), i) for i in range(len(factor) - 1)]
        return tuple(ExactRoot(factor=factor, index=i, scale=1, value=complex(root.evalf(17)),
                               is_real=bool(root.is_real)) for i, root in enumerate(roots))
    reals, uppers = found
    on_axis = _on_imaginary_axis(factor, uppers)
    upper_values = [complex(0.0 if i in on_axis else float(b.real.mid()), float(b.imag.mid()))
                    for i, b in enumerate(uppers)]
    order = _replayed_order(factor, uppers, on_axis)
    if order is None:
        upper_values = _sympy_ordered_uppers(factor, upper_values)
    else:
        upper_values = [upper_values[i] for i in order]
    values: list[tuple[complex, bool]] = [(complex(float(b.mid()), 0.0), True) for b in reals]
    for value in upper_values:
        values += [(value.conjugate(), False), (value, False)]
    return tuple(ExactRoot(factor=factor, index=i, scale=1, value=v, is_real=real)
                 for i, (v, real) in enumerate(values))


Enclosures = tuple[tuple[flint.arb, ...], tuple[flint.acb, ...]]


@functools.lru_cache(maxsize=4096)
def _enclosures(factor: tuple[int, ...]) -> Enclosures | None:
    """FLINT's balls around the real roots (increasing) and the upper half-plane roots of an
    irreducible factor, or None where FLINT is not asked (a large factor whose capped search
    did not isolate every root)."""
    if (len(factor) - 1) * max(abs(c).bit_length() for c in factor) > FLINT_ROOT_BITS:
        found = _capped_enclosures(factor)
        if found is None:
            return None
        reals, uppers = found
    else:
        balls = [ball for ball, _ in flint.fmpz_poly(list(factor[::-1])).complex_roots()]
        reals = [b.real for b in balls if b.imag.is_zero()]
        uppers = [b for b in balls if b.imag > 0]
    return tuple(sorted(reals, key=lambda b: float(b.mid()))), tuple(uppers)


def _capped_enclosures(factor: tuple[int, ...]) -> tuple[list[flint.arb], list[flint.acb]] | None:
    """The balls of :func:`_enclosures` from a search of capped precision, or None.

    The polynomial is taken exactly (at a working precision above its coefficients' bits), and
    FLINT's ``acb_poly.roots`` either isolates every root (disjoint boxes, each holding exactly
    one root) to within 2**-60 of the smallest root's magnitude (Cauchy's lower bound
    |a_0| / (|a_0| + max |a_i|)), so that every box's centre is its root to double precision,
    or gives up at :data:`CAPPED_PRECISION` times that working precision. A real root's box
    meets the real axis; so when exactly as many boxes meet it as the factor has real roots
    (sympy's exact count, by Sturm's theorem), those boxes hold the real roots and every other
    box lies off the axis. Otherwise None.
    """
    if CAPPED_PRECISION <= 0:
        return None
    bits = max(abs(c).bit_length() for c in factor) + 64
    smallest = flint.fmpq(abs(factor[-1]), abs(factor[-1]) + max(abs(c) for c in factor[:-1]))
    with flint.ctx.workprec(bits):
        try:
            boxes = flint.acb_poly(flint.fmpz_poly(list(factor[::-1]))).roots(
                tol=flint.arb(smallest) * flint.arb(2) ** -60, maxprec=CAPPED_PRECISION * bits)
        except ValueError:  # not isolated within the cap
            return None
    meeting = [box for box in boxes if box.imag.contains(0)]
    if len(meeting) != _pure_poly(factor).count_roots():
        return None
    uppers = [box for box in boxes if box.imag > 0]
    if len(meeting) + 2 * len(uppers) != len(factor) - 1:
        return None
    return [box.real for box in meeting], uppers


def real_root_enclosures(factor: Sequence[int]) -> tuple[flint.arb, ...]:
    """Certified enclosures of the real roots of an irreducible integer polynomial, increasing.

    The i-th ball holds root number i of ``factor`` in sympy's index order (``CRootOf(f, i)``,
    real roots first), and no other root. The balls are FLINT's, computed once per polynomial
    and shared with :func:`polynomial_roots`.

    Parameters
    ----------
    factor
        The integer coefficients of an irreducible polynomial of degree >= 1, highest power
        first (as :attr:`ExactRoot.factor` holds them).

    Examples
    --------
    >>> [float(b.mid()) for b in real_root_enclosures((1, 0, -2))]
    [-1.414213562373..., 1.414213562373...]
    >>> (ball,) = real_root_enclosures((1, 0, 1, 1))    # x**3 + x + 1: one real root
    >>> round(float(ball.mid()), 12), float(ball.rad()) < 1e-15
    (-0.682327803828, True)
    """
    factor = tuple(int(c) for c in factor)
    found = _enclosures(factor)
    return found[0] if found is not None else _sympy_real_enclosures(factor)


@functools.lru_cache(maxsize=1024)
def _sympy_real_enclosures(factor: tuple[int, ...]) -> tuple[flint.arb, ...]:
    """Disjoint balls around the real roots of an irreducible factor, increasing, from sympy's
    isolating intervals.

    sympy's intervals may share an end (never a root); each such end is first moved into its
    left interval, on the same side of the root there. The ball of an interval [a, b] is then the
    union of FLINT's balls of a and b, which may reach a little beyond [a, b]: its exact ends
    must lie within the nearer halves of the gaps next to [a, b], which hold no root, or [a, b]
    is halved (on the factor's sign) and its ball taken again.
    """
    intervals = [[_fraction(a), _fraction(b)] for (a, b), _ in _pure_poly(factor).intervals()]
    for left, right in zip(intervals, intervals[1:]):
        if left[1] == right[0]:
            left[1] = _moved_towards(factor, left[1], left[0])
    balls = []
    for i, (low, high) in enumerate(intervals):
        floor = (intervals[i - 1][1] + low) / 2 if i else None         # the gaps' midpoints
        ceiling = (high + intervals[i + 1][0]) / 2 if i + 1 < len(intervals) else None
        while True:
            ball = _ball_around(low, high)
            below, above = _ball_ends(ball)
            if (floor is None or below > floor) and (ceiling is None or above < ceiling):
                break
            low, high = halved(factor, low, high)
        balls.append(ball)
    return tuple(balls)


def _moved_towards(factor: tuple[int, ...], end: Fraction, other: Fraction) -> Fraction:
    """A point between ``end`` and ``other`` (ends of an interval holding one simple root of
    ``factor``, ``end`` not a root) with no root between it and ``end``."""
    point = (end + other) / 2
    while sign_at(factor, point) != sign_at(factor, end):
        point = (point + end) / 2
    return point


def _fraction(value: sympy.Rational) -> Fraction:
    return Fraction(int(value.p), int(value.q))


def _ball_around(low: Fraction, high: Fraction) -> flint.arb:
    """A ball holding [low, high], to more bits than the ends' numerators and denominators."""
    bits = 64 + 2 * max(abs(v).bit_length() for v in (low.numerator, low.denominator,
                                                       high.numerator, high.denominator))
    with flint.ctx.workprec(bits):
        return flint.arb(flint.fmpq(low.numerator, low.denominator)).union(
            flint.arb(flint.fmpq(high.numerator, high.denominator)))


def _ball_ends(ball: flint.arb) -> tuple[Fraction, Fraction]:
    """The ends mid - rad and mid + rad of a real ball, exactly (both are dyadic rationals)."""
    middle = _dyadic(*ball.mid().man_exp())
    radius = _dyadic(*flint.arb(ball.rad()).man_exp())
    return middle - radius, middle + radius


def _dyadic(mantissa: flint.fmpz, exponent: flint.fmpz) -> Fraction:
    """mantissa * 2**exponent as a Fraction."""
    mantissa, exponent = int(mantissa), int(exponent)
    return Fraction(mantissa << exponent) if exponent >= 0 else Fraction(mantissa, 1 << -exponent)


def halved(coefficients: Sequence[int], low: Fraction, high: Fraction) -> tuple[Fraction, Fraction]:
    """The half of [low, high] that holds the one root there of an integer polynomial.

    The polynomial (coefficients highest power first) must change sign once on [low, high], at
    a root that is not the midpoint (an irrational root, for example).

    Examples
    --------
    >>> halved([1, 0, -2], Fraction(1), Fraction(2))      # sqrt(2) is in [1, 3/2]
    (Fraction(1, 1), Fraction(3, 2))
    """
    middle = (low + high) / 2
    if sign_at(coefficients, middle) == sign_at(coefficients, low):
        return middle, high
    return low, middle


def sign_at(coefficients: Sequence[int], value: Fraction) -> int:
    """The sign (-1, 0 or 1) of an integer polynomial at a rational, in integer arithmetic.

    With ``value`` = p/q (q > 0) it is the sign of q**n f(p/q), a sum of integers.

    Parameters
    ----------
    coefficients
        Integer coefficients, highest power first.
    value
        The rational point.

    Examples
    --------
    >>> [sign_at([1, 0, -2], Fraction(v)) for v in (1, Fraction(3, 2), Fraction(-7, 5))]
    [-1, 1, -1]
    """
    numerator, denominator = value.numerator, value.denominator
    total, power = 0, 1
    for coefficient in coefficients:        # Horner's rule on the homogenised polynomial
        total = total * numerator + coefficient * power
        power *= denominator
    return (total > 0) - (total < 0)


def _low_degree_values(factor: tuple[int, ...]) -> list[tuple[complex, bool]]:
    """Values and realness of the roots of an irreducible linear or quadratic, in sympy's order.

    A linear factor a x + b has the root -b/a; a quadratic a x**2 + b x + c (a > 0, its
    discriminant D not a square) has (-b -/+ sqrt(D))/(2 a), smaller first, when D > 0, and
    otherwise the pair below and above the real axis, in that order. The square root is taken
    in integers to far more bits than a double holds, so each value is the rational nearest to
    the root, rounded once.
    """
    if len(factor) == 2:
        a, b = factor
        return [(complex(saturated(Fraction(-b, a)), 0.0), True)]
    a, b, c = factor
    discriminant = b * b - 4 * a * c
    bits = 128 + a.bit_length() + abs(b).bit_length() + abs(c).bit_length()
    root = Fraction(math.isqrt(abs(discriminant) << (2 * bits)), 1 << bits)  # sqrt(|D|), floor
    if discriminant > 0:
        return [(complex(saturated((-b - root) / (2 * a)), 0.0), True),
                (complex(saturated((-b + root) / (2 * a)), 0.0), True)]
    real, imag = saturated(Fraction(-b, 2 * a)), saturated(root / (2 * a))
    return [(complex(real, -imag), False), (complex(real, imag), False)]


def _on_imaginary_axis(factor: tuple[int, ...], uppers: list[flint.acb]) -> frozenset[int]:
    """The upper roots that are certainly on the imaginary axis.

    An irreducible polynomial with a root j y is even, f(x) = g(x**2), and then its roots on
    the axis are the square roots of the negative real roots of g: as many in the upper
    half-plane as g has negative real roots (counted exactly, by Sturm's theorem; g(0) is not
    0). Those are the roots whose real part's ball holds 0 when the counts agree; otherwise
    none is certain.
    """
    if any(c for c in factor[1::2]):
        return frozenset()
    negative = _pure_poly(tuple(factor[::2])).count_roots(sup=0)
    touching = frozenset(i for i, b in enumerate(uppers) if b.real.contains(0))
    return touching if len(touching) == negative else frozenset()


def _replayed_order(factor: tuple[int, ...], uppers: list[flint.acb],
                    on_axis: frozenset[int]) -> list[int] | None:
    """Positions of the upper half-plane roots in sympy's order, or None if undecidable.

    sympy isolates them in the rectangle [-B, B] x [0, B], B = 2 max |c_i / lc|, halving a
    rectangle across its longer side (vertically when wider than tall) until each holds one
    root, and orders the roots by the lower-left corners of those rectangles. A root on the
    imaginary axis (the first vertical line) goes to the right half, as sympy puts it.
    """
    lc = abs(factor[0])
    bound = 2 * max(flint.fmpq(abs(c), lc) for c in factor)
    leaves: list[tuple[tuple[flint.fmpq, flint.fmpq], int]] = []
    stack = [(-bound, flint.fmpq(0), bound, bound, list(range(len(uppers))), 0)]
    while stack:
        u, v, s, t, members, depth = stack.pop()
        if len(members) == 1:
            leaves.append(((u, v), members[0]))
            continue
        if depth > _MAX_DEPTH:
            return None
        vertical = s - u > t - v
        middle = (u + s) / 2 if vertical else (v + t) / 2
        line = flint.arb(middle)
        low, high = [], []
        for i in members:
            part = uppers[i].real if vertical else uppers[i].imag
            if vertical and middle == 0 and i in on_axis:
                high.append(i)
            elif part < line:
                low.append(i)
            elif part > line:
                high.append(i)
            else:
                return None
        if vertical:
            children = [(u, v, middle, t, low), (middle, v, s, t, high)]
        else:
            children = [(u, v, s, middle, low), (u, middle, s, t, high)]
        stack.extend((*child, depth + 1) for child in children if child[4])
    leaves.sort(key=lambda leaf: leaf[0])
    return [i for _, i in leaves]


def _sympy_ordered_uppers(factor: tuple[int, ...], uppers: list[complex]) -> list[complex]:
    """The upper half-plane roots in sympy's order, from sympy's own isolating rectangles."""
    boxes = dup_isolate_complex_roots_sqf(list(factor), sympy.ZZ, blackbox=True)
    rectangles = [box for box in boxes if not box.conj]
    ordered = []
    for box in rectangles:  # each rectangle holds exactly one of the roots
        low, high = complex(float(box.ax), float(box.ay)), complex(float(box.bx), float(box.by))
        centre = (low + high) / 2
        inside = [z for z in uppers
                  if low.real <= z.real <= high.real and low.imag <= z.imag <= high.imag]
        ordered.append(min(inside or uppers, key=lambda z: abs(z - centre)))
    return ordered


# ---------------------------------------------------------------------- sympy numbers
def radical(rational: Fraction, coefficient: Fraction, radicand: int) -> sympy.Expr:
    """``rational + coefficient * sqrt(radicand)`` as sympy evaluates it, built much faster.

    sympy's evaluation factors the radicand and combines the powers of the numbers in the
    product, which costs far more than the result: with radicand = k**2 f, f square-free, it is
    a rational plus a product of the rational k coefficient, ``I`` when f < 0 and ``f**(1/2)``.
    That form is built directly when |radicand| is below :data:`FAST_RADICAND_BOUND` (sympy's
    trial division then factors it completely, so its form is this one); beyond, sympy
    evaluates it.

    Parameters
    ----------
    rational, coefficient
        Rationals (``int`` or ``Fraction``).
    radicand
        An integer.

    Examples
    --------
    >>> radical(Fraction(1, 2), Fraction(-1, 2), 20)
    1/2 - sqrt(5)
    >>> radical(Fraction(-1), Fraction(1, 2), -12) == -1 + sympy.sqrt(-12) / 2
    True
    """
    rational, coefficient = Fraction(rational), Fraction(coefficient)
    if abs(radicand) >= FAST_RADICAND_BOUND:
        return _sympy_rational(rational) + _sympy_rational(coefficient) * sympy.sqrt(
            sympy.Integer(radicand))
    square = _square_part(abs(radicand))
    free = radicand // (square * square)
    coefficient *= square
    if free in (0, 1) or coefficient == 0:
        return _sympy_rational(rational + coefficient * free)
    if free == -1:
        factors: list[sympy.Expr] = [sympy.I]
    elif free < 0:
        factors = [sympy.I, _half_power(-free)]
    else:
        factors = [_half_power(free)]
    if coefficient != 1:
        factors.insert(0, _sympy_rational(coefficient))
    term = factors[0] if len(factors) == 1 else sympy.Mul(*factors, evaluate=False)
    if rational == 0:
        return term
    return sympy.Add(_sympy_rational(rational), term, evaluate=False)


#: Radicands below this in magnitude get their square factors from :func:`radical`'s own trial
#: division (at most 2**9 steps); sympy's trial division to 2**15 factors them completely too.
FAST_RADICAND_BOUND: int = 2**18


def _square_part(value: int) -> int:
    """The largest k with k**2 dividing ``value`` > 0 (trial division, for small values)."""
    k, rest, p = 1, value, 2
    while p * p <= rest:
        while rest % (p * p) == 0:
            rest //= p * p
            k *= p
        if rest % p == 0:
            rest //= p  # an odd power of p: the one left is no square's
        p += 1 if p == 2 else 2
    return k


def _half_power(base: int) -> sympy.Expr:
    return sympy.Pow(sympy.Integer(base), sympy.S.Half, evaluate=False)


def _sympy_rational(value: Fraction) -> sympy.Rational:
    return sympy.Rational(value.numerator, value.denominator)


def _factor_root_expr(factor: tuple[int, ...], index: int) -> sympy.Expr:
    """Root ``index`` of an irreducible factor as sympy's ``_postprocess_root`` writes it."""
    degree = len(factor) - 1
    if degree == 1:
        return sympy.Rational(-factor[1], factor[0])
    if degree == 2:
        # (-b -/+ sqrt(b**2 - 4 a c))/(2 a); with b = 0 sympy writes -/+ sqrt(-c/a), which is
        # (-/+ 1/a) sqrt(-a c) once simplified. sympy applies factor_terms to the sum, which
        # leaves a rational times a square root as it is.
        a, b, c = factor
        sign = 1 if index == 1 else -1
        if max(abs(a * c), abs(b * b - 4 * a * c)) < FAST_RADICAND_BOUND:
            if b == 0:
                return radical(0, Fraction(sign, a), -a * c)
            return radical(Fraction(-b, 2 * a), Fraction(sign, 2 * a), b * b - 4 * a * c)
        if b == 0:
            half = sympy.sqrt(sympy.Rational(-c, a))
            return (-half, half)[index]
        shift = sympy.Rational(-b, 2 * a)
        half = sympy.sqrt(sympy.Integer(b * b - 4 * a * c)) / (2 * a)
        return (shift - half, shift + half)[index]
    poly = _pure_poly(factor)
    if sum(1 for c in factor if c) == 2 and factor[-1] != 0:
        return roots_binomial(poly)[index]
    if _private_new_known():
        root = sympy.Expr.__new__(sympy.CRootOf)
        root.poly, root.index = poly, index
        return root
    return sympy.CRootOf(poly.as_expr(), index)


@functools.lru_cache(maxsize=1024)
def _pure_poly(factor: tuple[int, ...]) -> sympy.PurePoly:
    """The factor as sympy's ``PurePoly`` over ZZ in :data:`x`, built from its raw coefficients.

    The coefficients become elements of ``ZZ`` one by one, which is all that ``DMP.from_list``
    does to them, less its generic conversion.
    """
    return sympy.PurePoly.new(DMP([sympy.ZZ(c) for c in factor], sympy.ZZ), x)


@functools.cache
def _private_new_known() -> bool:
    """Whether to build roots as the private ``CRootOf._new(poly, index)`` does (without
    isolating anything: an ``Expr`` holding the public attributes ``poly``, sympy's own
    ``PurePoly``, and ``index``), less its copy of the ``PurePoly``; otherwise the public
    ``CRootOf(f, i)`` (which factors f once more) is used. Both give the same object."""
    return is_tested_sympy(sympy.__version__) and hasattr(sympy.CRootOf, "_new")


__all__ = ["CAPPED_PRECISION", "ExactRoot", "FAST_RADICAND_BOUND", "FLINT_ROOT_BITS", "KNOWN_ROOTS_SIZE", "remember_real_roots",
           "clear_cache", "crootof_value",
           "is_real_root", "polynomial_roots", "radical", "real_root_enclosures",
           "halved", "scaled_factor", "sign_at", "x"]
