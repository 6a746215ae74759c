"""Exact roots from FLINT are the very sympy numbers that ``Poly.all_roots()`` gives."""

from __future__ import annotations

import random
from fractions import Fraction

import flint
import pytest
import sympy
from sympy.polys.polyroots import preprocess_roots

from rootlocus import exactroots
from rootlocus.errors import InvalidRootError
from rootlocus.exactroots import is_real_root, polynomial_roots, x
from rootlocus.sympyversions import is_tested_sympy

POLYNOMIALS = [
    x**3 + x + 1,
    x**5 - x - 1,
    x**6 + 6 * x**4 + 4 * x**3 + 3 * x**2 - x - 1,
    x**6 - 7 * x**5 + 8 * x**4 - 5 * x**3 + 9 * x**2 - 5 * x + 4,   # no real root
    x**4 + 5 * x**2 + 5,                                           # all roots on the j axis
    x**4 + 3 * x**2 + 1,                                           # reducible, on the axis
    x**6 + 3 * x**4 + 3 * x**2 + 2,                                # even, mixed
    x**4 - 2 * x**2 + 9,                                           # roots +-sqrt(2) +- j
    x**3 - 2,                                                      # a binomial
    x**4 + 2,                                                      # a binomial, no real root
    x**3 + 8 * x + 16,                                             # sympy scales x = 2 y
    x**5 + 512 * x + 1024,                                         # sympy scales x = 4 y
    (x**2 + 1)**2 * (x - 3) * (2 * x + 1),                         # repeated, rational
    (x**3 + x + 1)**2 * (x**2 - 2),                                # repeated, irrational
    3 * x**2 - 12 * x + 7,                                         # quadratic, real
    5 * x**2 + 2 * x + 3,                                          # quadratic, complex
    x**2 + 2,
    sympy.Rational(1, 3) * x**3 - sympy.Rational(1, 2) * x + 2,    # rational coefficients
    -x**4 + 4 * x**3 - 6 * x + 1,                                  # negative leading coefficient
]


def coefficients(polynomial: sympy.Expr) -> list[Fraction]:
    return [Fraction(int(c.p), int(c.q)) for c in sympy.Poly(polynomial, x).all_coeffs()]


@pytest.mark.parametrize("polynomial", POLYNOMIALS, ids=str)
def test_roots_are_sympys_own_numbers(polynomial: sympy.Expr) -> None:
    ours = polynomial_roots(coefficients(polynomial))
    theirs = sympy.Poly(polynomial, x).all_roots()
    assert sorted(map(sympy.srepr, (r.expr for r in ours))) == sorted(map(sympy.srepr, theirs))
    for root in ours:
        expected = complex(root.expr.evalf(30))
        assert abs(root.value - expected) <= 1e-13 * max(1.0, abs(expected))
        assert root.is_real == bool(root.expr.is_real) == is_real_root(root.expr)


@pytest.mark.parametrize("polynomial", POLYNOMIALS[2:5], ids=str)
def test_sympys_isolation_orders_the_upper_roots_as_the_replay(polynomial: sympy.Expr) -> None:
    for factor, _ in sympy.factor_list(sympy.Poly(polynomial, x))[1]:
        values = tuple(int(c) for c in factor.all_coeffs())
        if len(values) < 4:
            continue
        roots = exactroots._isolated(values)
        uppers = [r.value for r in roots if r.value.imag > 0]
        assert exactroots._sympy_ordered_uppers(values, uppers) == uppers


def test_order_is_real_increasing_then_complex_by_real_part() -> None:
    roots = polynomial_roots(coefficients((x**2 + 2 * x + 5) * (x**2 + 1) * (x - 1) * (x + 4)))
    assert [r.expr for r in roots] == [-4, 1, -1 - 2 * sympy.I, -1 + 2 * sympy.I, -sympy.I, sympy.I]


@pytest.mark.parametrize("polynomial", POLYNOMIALS, ids=str)
def test_scaling_is_sympys(polynomial: sympy.Expr) -> None:
    integers = exactroots._primitive_integers(coefficients(polynomial))
    scale, scaled = exactroots._integer_basis_scaled(integers)
    coeff, poly = preprocess_roots(sympy.Poly(integers, x))
    assert scale == coeff and [abs(c) for c in scaled] == [abs(int(c)) for c in poly.all_coeffs()]


@pytest.mark.parametrize("polynomial", [
    x**3 + 2**300 * x**2 + 2**600 * x + 2**900 + 1,     # sympy scales by divisors of 2**300
    x**2 + 2**500 * 3**40 * x + 2**1000 * 3**80 + 7,
    x**3 + 10**90 * x + 10**150,
], ids=["powers of two", "powers of two and three", "powers of ten"])
def test_coefficients_with_huge_common_factors_are_scaled_as_sympy_scales_them(
        polynomial: sympy.Expr) -> None:
    """The divisors of a gcd of 90 to 300 digits come from its factorisation (trial division up
    to its square root never ended): the same scale as sympy's, every root found (sympy's own
    isolation takes 4 to 11 s on the first two, so the roots are compared on the third only)."""
    integers = exactroots._primitive_integers(coefficients(polynomial))
    scale, _ = exactroots._integer_basis_scaled(integers)
    assert scale == preprocess_roots(sympy.Poly(integers, x))[0]
    ours = polynomial_roots(coefficients(polynomial))
    assert len(ours) == sympy.degree(polynomial, x)
    if max(len(str(c)) for c in integers) < 160:
        assert sorted(map(sympy.srepr, (r.expr for r in ours))) == \
            sorted(map(sympy.srepr, sympy.Poly(polynomial, x).all_roots()))


def _sympys_integer_basis(monoms: list[int], magnitudes: list[int]) -> int | None:
    """sympy's search: the largest divisor d > 1 of gcd(c) with d**m | c for every (m, c)."""
    for divisor in reversed(sympy.divisors(sympy.gcd_list(magnitudes))[1:]):
        if all(c % divisor**m == 0 for m, c in zip(monoms, magnitudes)):
            return int(divisor)
    return None


def test_the_largest_basis_is_the_divisor_sympy_finds() -> None:
    rng = random.Random(11)
    primes = [2, 3, 5, 7, 11, 13, 65537]
    checked = 0
    for _ in range(300):
        size = rng.randint(2, 4)
        monoms = sorted(rng.sample(range(1, 7), size))
        base = 1
        for prime in rng.sample(primes, rng.randint(0, 3)):
            base *= prime ** rng.randint(1, 3)
        magnitudes = [base**m * rng.choice([1, 2, 3, 4, 8, 9, 25, 6, 12]) for m in monoms]
        expected = _sympys_integer_basis(monoms, magnitudes)
        assert exactroots._largest_basis(monoms, magnitudes) == expected, (monoms, magnitudes)
        checked += expected is not None
    assert checked > 200


def test_a_gcd_with_millions_of_divisors_scales_at_once() -> None:
    """10**400 * 3**50 has 8.2 million divisors, which sympy's search and the kit's former
    one listed; the basis follows from its two primes."""
    basis = 10**400 * 3**50
    scale, scaled = exactroots._integer_basis_scaled([1, 3 * basis, 5 * basis**2])
    assert (scale, scaled) == (basis, [1, 3, 5])
    assert len(polynomial_roots([1, 3 * basis, 5 * basis**2])) == 2


def test_prime_factors_of_cofactors_flint_leaves_composite_come_from_sympy() -> None:
    first, second = int(sympy.nextprime(2**40)), int(sympy.nextprime(3 * 2**41))
    assert not flint.fmpz(first * second).is_probable_prime()
    assert exactroots._prime_factors(2**5 * first * second) == [(2, 5), (first, 1), (second, 1)]
    assert exactroots._prime_factors((first * second) ** 3 * 7) == [(7, 1), (first, 3), (second, 3)]
    assert exactroots._prime_factors(first**4) == [(first, 4)]


def test_crootof_values_come_without_sympy_refining() -> None:
    root = sympy.CRootOf(x**5 - x - 1, 3)
    assert exactroots.crootof_value(root) == pytest.approx(complex(root.evalf(20)), rel=1e-14)


@pytest.mark.parametrize("bad", [[0, 1], [], [1.5, 1], [sympy.sqrt(2), 1], ["1", 2], [True, 1]])
def test_non_rational_or_missing_leading_coefficients_are_refused(bad: list[object]) -> None:
    with pytest.raises(InvalidRootError, match="leading coefficient|not rational"):
        polynomial_roots(bad)


def test_private_constructor_is_used_only_in_the_tested_sympy_range() -> None:
    assert is_tested_sympy("1.12.1") and is_tested_sympy("1.14.0")
    assert not is_tested_sympy("1.15.0") and not is_tested_sympy("1.11.3")
    assert not is_tested_sympy("nonsense")
    assert exactroots._private_new_known() == is_tested_sympy(sympy.__version__)


@pytest.mark.parametrize("factor", [(1, 0, 1, 1), (2, -4, -3, 1), (1, 4, 5, 9, -6, -4, -6)])
def test_public_constructor_builds_the_same_root(monkeypatch: pytest.MonkeyPatch,
                                                 factor: tuple[int, ...]) -> None:
    for index in range(len(factor) - 1):
        private = exactroots._factor_root_expr(factor, index)
        if exactroots._private_new_known():
            made = sympy.CRootOf._new(exactroots._pure_poly(factor), index)
            assert private == made and hash(private) == hash(made) and private.args == made.args
        monkeypatch.setattr(exactroots, "_private_new_known", lambda: False)
        public = exactroots._factor_root_expr(factor, index)
        monkeypatch.undo()
        assert public == private and hash(public) == hash(private)
        assert (public.poly, public.index) == (private.poly, private.index)
        assert sympy.srepr(public) == sympy.srepr(private)


def _sympy_sum(rational: Fraction, coefficient: Fraction, radicand: int) -> sympy.Expr:
    return (sympy.Rational(rational.numerator, rational.denominator)
            + sympy.Rational(coefficient.numerator, coefficient.denominator)
            * sympy.sqrt(sympy.Integer(radicand)))


def _radical_cases() -> list[tuple[Fraction, Fraction, int]]:
    rng = random.Random(5)
    cases = [(Fraction(0), Fraction(1), 2), (Fraction(1), Fraction(-1), -1), (Fraction(0), Fraction(-1), -3),
             (Fraction(2), Fraction(0), 7), (Fraction(1, 2), Fraction(1), 12), (Fraction(3), Fraction(2), 9),
             (Fraction(-1, 3), Fraction(5, 2), -48), (Fraction(1), Fraction(1), 0)]
    for _ in range(400):
        radicand = rng.choice([rng.randint(-60, 60), rng.randint(-exactroots.FAST_RADICAND_BOUND,
                                                                exactroots.FAST_RADICAND_BOUND),
                               rng.randint(-10**30, 10**30)])
        rational = Fraction(rng.randint(-20, 20), rng.randint(1, 12)) if rng.random() < 0.7 else Fraction(0)
        coefficient = Fraction(rng.randint(-20, 20), rng.randint(1, 12))
        cases.append((rational, coefficient, radicand))
    return cases


def test_radicals_are_sympys_evaluated_sums_structurally() -> None:
    for rational, coefficient, radicand in _radical_cases():
        ours, theirs = exactroots.radical(rational, coefficient, radicand), _sympy_sum(
            rational, coefficient, radicand)
        assert ours == theirs and ours.args == theirs.args and hash(ours) == hash(theirs), \
            (rational, coefficient, radicand)
        assert [a.args for a in ours.args] == [a.args for a in theirs.args]


def test_quadratic_and_linear_roots_are_flints_balls_rounded() -> None:
    """The closed forms give the double values the certified enclosures give."""
    rng = random.Random(3)
    checked = 0
    for _ in range(600):
        size = rng.choice([9, 1000, 10**12])
        poly = flint.fmpz_poly([rng.randint(-size, size), rng.randint(-size, size),
                                rng.randint(1, size)][:rng.choice([2, 3])])
        _, factors = poly.factor()
        if len(factors) != 1 or factors[0][1] != 1 or factors[0][0].degree() != poly.degree():
            continue
        factor = tuple(int(c) for c in factors[0][0].coeffs()[::-1])
        factor = factor if factor[0] > 0 else tuple(-c for c in factor)
        balls = [ball for ball, _ in flint.fmpz_poly(list(factor[::-1])).complex_roots()]
        reals = sorted((b for b in balls if b.imag.is_zero()), key=lambda b: float(b.real.mid()))
        expected = [(complex(float(b.real.mid()), 0.0), True) for b in reals]
        for ball in (b for b in balls if b.imag > 0):
            value = complex(float(ball.real.mid()), float(ball.imag.mid()))
            expected += [(value.conjugate(), False), (value, False)]
        assert [(r.value, r.is_real) for r in exactroots._isolated.__wrapped__(factor)] == expected
        checked += 1
    assert checked > 300


@pytest.mark.parametrize("polynomial", POLYNOMIALS, ids=str)
def test_root_values_are_correctly_rounded(polynomial: sympy.Expr) -> None:
    """Each double is the one nearest the root (mpmath's roots at 60 digits, rounded once)."""
    import mpmath

    with mpmath.workdps(60):
        exact = mpmath.polyroots([mpmath.mpf(c.numerator) / c.denominator
                                  for c in coefficients(polynomial)], maxsteps=400, extraprec=400)
        nearest = [complex(float(mpmath.re(r)), float(mpmath.im(r))) for r in exact]
    for root in polynomial_roots(coefficients(polynomial)):
        assert root.value in nearest, root
        assert root.value.imag == 0.0 or not root.is_real


def test_real_root_enclosures_hold_sympys_real_roots_in_order() -> None:
    factor = (1, 0, -4, 1)                                   # three real roots
    balls = exactroots.real_root_enclosures(factor)
    for index, ball in enumerate(balls):
        value = sympy.CRootOf(x**3 - 4 * x + 1, index).evalf(40)
        assert ball.contains(flint.arb(str(value))) or ball.overlaps(flint.arb(str(value)))
        assert ball.rad() < 1e-30
    assert [float(b.mid()) for b in balls] == sorted(float(b.mid()) for b in balls)


@pytest.mark.parametrize("polynomial", [p for p in POLYNOMIALS if sympy.Poly(p, x).is_irreducible],
                         ids=str)
def test_scaled_factor_is_the_factor_polynomial_roots_names(polynomial: sympy.Expr) -> None:
    scale, factor = exactroots.scaled_factor(coefficients(polynomial))
    for root in polynomial_roots(coefficients(polynomial)):
        assert (root.scale, root.factor) == (scale, factor)


def test_remembered_real_roots_answer_without_isolating(monkeypatch: pytest.MonkeyPatch) -> None:
    exactroots.clear_cache()
    exactroots.remember_real_roots((1, 0, -4, 1), {1: 0.2541016883650524})

    def refuse(factor: tuple[int, ...]) -> object:
        raise AssertionError(f"{factor} was isolated")

    monkeypatch.setattr(exactroots, "_isolated", refuse)
    root = sympy.CRootOf(x**3 - 4 * x + 1, 1)
    assert exactroots.crootof_value(root) == 0.2541016883650524 + 0j
    assert is_real_root(root)
    monkeypatch.undo()
    exactroots.clear_cache()
    assert exactroots.crootof_value(root) == 0.2541016883650524 + 0j   # isolated: the same


@pytest.mark.parametrize("route", ["capped search", "sympy"])
@pytest.mark.parametrize("polynomial", POLYNOMIALS, ids=str)
def test_large_factors_get_the_same_roots_by_either_route(monkeypatch: pytest.MonkeyPatch,
                                                          polynomial: sympy.Expr, route: str) -> None:
    flint_roots = polynomial_roots(coefficients(polynomial))
    exactroots.clear_cache()
    monkeypatch.setattr(exactroots, "FLINT_ROOT_BITS", 0)       # every factor is large
    if route == "sympy":
        monkeypatch.setattr(exactroots, "CAPPED_PRECISION", 0)  # and no capped search
    sympy_roots = polynomial_roots(coefficients(polynomial))
    exactroots.clear_cache()
    assert [(r.factor, r.index, r.scale, r.is_real) for r in sympy_roots] == \
        [(r.factor, r.index, r.scale, r.is_real) for r in flint_roots]
    for ours, theirs in zip(sympy_roots, flint_roots):
        assert abs(ours.value - theirs.value) <= 1e-15 * max(1.0, abs(theirs.value))


@pytest.mark.parametrize("factor", [(1, 0, -4, 1), (1, 0, -2), (2, 0, -7, 0, 1),
                                    (10**60, -2 * 10**60, 10**60 - 1, 7)])
def test_sympys_real_enclosures_are_disjoint_balls_around_each_root(
        monkeypatch: pytest.MonkeyPatch, factor: tuple[int, ...]) -> None:
    monkeypatch.setattr(exactroots, "FLINT_ROOT_BITS", 0)
    monkeypatch.setattr(exactroots, "CAPPED_PRECISION", 0)
    exactroots.clear_cache()
    balls = exactroots.real_root_enclosures(factor)
    exactroots.clear_cache()
    poly = sympy.Poly(factor, x)
    assert len(balls) == poly.count_roots()
    assert all(left < right for left, right in zip(balls, balls[1:]))   # disjoint, increasing
    for index, ball in enumerate(balls):
        assert ball.contains(flint.arb(str(sympy.CRootOf(poly, index).evalf(80))))


def _wide_range_factors() -> list[tuple[int, ...]]:
    """Irreducible factors of degree 3 to 6 whose coefficients span 10**-150 .. 10**300 (made
    integer): beyond FLINT_ROOT_BITS, where sympy took seconds to minutes."""
    rng = random.Random(5)
    found = []
    while len(found) < 8:
        degree = rng.randint(3, 6)
        coefficients = [Fraction(rng.randint(1, 999) * rng.choice([1, -1])) * Fraction(10) ** rng.randint(-150, 300)
                        for _ in range(degree + 1)]
        for factor, _ in exactroots._factor(exactroots._primitive_integers(coefficients)):
            if len(factor) >= 4 and (len(factor) - 1) * max(abs(c).bit_length() for c in factor) \
                    > exactroots.FLINT_ROOT_BITS:
                found.append(factor)
    return found


WIDE_RANGE = _wide_range_factors()
CAPPED = [factor for factor in WIDE_RANGE if exactroots._capped_enclosures(factor) is not None]


def test_most_wide_ranging_factors_are_isolated_by_the_capped_search() -> None:
    assert len(CAPPED) >= len(WIDE_RANGE) - 2   # the others go to sympy


@pytest.mark.parametrize("factor", CAPPED, ids=lambda f: f"degree {len(f) - 1}")
def test_the_capped_search_gives_the_roots_flints_unbounded_one_gives(
        monkeypatch: pytest.MonkeyPatch, factor: tuple[int, ...]) -> None:
    """Checked against FLINT's own ``complex_roots`` (no cap; about a millisecond on these, and
    certified), forced by a threshold above the factor's size: the same real balls' roots, the
    same number of upper roots, and the same roots in the same order, to double precision."""
    found = exactroots._capped_enclosures(factor)
    exactroots.clear_cache()
    capped = exactroots._isolated(factor)
    monkeypatch.setattr(exactroots, "FLINT_ROOT_BITS", 10**9)
    exactroots.clear_cache()
    unbounded_reals, unbounded_uppers = exactroots._enclosures(factor)
    unbounded = exactroots._isolated(factor)
    exactroots.clear_cache()
    reals, uppers = found
    assert len(reals) == len(unbounded_reals) == sympy.Poly(factor, x).count_roots()
    assert len(uppers) == len(unbounded_uppers) and all(ball.imag > 0 for ball in uppers)
    with flint.ctx.workprec(max(abs(c).bit_length() for c in factor) + 200):
        for ball, other in zip(sorted(reals, key=lambda b: float(b.mid())), unbounded_reals):
            assert ball.overlaps(other)   # the i-th real root is in both
    assert [(r.index, r.is_real) for r in capped] == [(r.index, r.is_real) for r in unbounded]
    for mine, theirs in zip(capped, unbounded):   # the capped boxes are the tighter ones
        assert mine.value == theirs.value or abs(mine.value - theirs.value) <= 1e-15 * abs(theirs.value)


def test_clustered_roots_of_huge_coefficients_are_isolated_by_sympy() -> None:
    # (x - 1)**2 (x - 10**600) + 1: two roots 1 +- 1e-300, far beyond what FLINT's root finder
    # (which no interrupt reaches) isolates in a minute; sympy takes about a second
    factor = sympy.Poly((x - 1)**2 * (x - 10**600) + 1, x)
    assert exactroots._enclosures(tuple(int(c) for c in factor.all_coeffs())) is None  # gave up
    ours = polynomial_roots(coefficients(factor.as_expr()))
    assert [sympy.srepr(r.expr) for r in ours] == [sympy.srepr(r) for r in factor.all_roots()]
    assert [r.is_real for r in ours] == [True, True, True]
    assert [r.value for r in ours[:2]] == [1.0, 1.0]             # 1 -+ 1e-300 in doubles
