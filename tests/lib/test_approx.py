"""Double-precision values of exact roots, against sympy's own refinement."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from rootlocus.approx import numeric
from rootlocus.errors import InvalidRootError, LocusRangeError, SymbolicCoefficientsError

x = sympy.Symbol("x")
POLYNOMIALS = [x**3 + x + 1, x**5 - x - 1, x**6 + 6*x**4 + 4*x**3 + 3*x**2 - x - 1,
               x**7 + 2*x**6 - 7*x**4 + 8*x**3 + 6*x**2 + 2*x + 1,
               (x**2 + 1)**2 + 3 * (x**2 + 1) + 1 + x]


def test_every_crootof_matches_sympy_evalf() -> None:
    for root in sympy.Poly(x**5 - x - 1, x).all_roots():
        expected = complex(root.evalf(20))
        assert abs(complex(numeric(root)) - expected) <= 1e-13 * max(1.0, abs(expected))


def test_each_crootof_is_the_root_sympy_means_by_its_index() -> None:
    for polynomial in POLYNOMIALS:
        for root in sympy.Poly(polynomial, x).all_roots():
            if isinstance(root, sympy.CRootOf):
                expected = complex(root.evalf(20))
                assert abs(complex(numeric(root)) - expected) <= 1e-13 * max(1.0, abs(expected))


def test_types_follow_the_value() -> None:
    assert numeric(sympy.Rational(-3, 4)) == -0.75 and isinstance(numeric(sympy.Integer(2)), float)
    assert numeric(sympy.sqrt(-4)) == 2j
    assert isinstance(numeric(-sympy.sqrt(3) / 3 - 1), float)
    assert numeric(sympy.pi) == pytest.approx(np.pi)
    real = sympy.CRootOf(x**3 - 2, 0)
    assert isinstance(numeric(real), float) and numeric(real) == pytest.approx(2 ** (1 / 3))
    assert numeric(sympy.sqrt(real)) == pytest.approx(2 ** (1 / 6))
    assert numeric(-(4 + 0 * sympy.I)) == -4.0
    assert numeric(sympy.sqrt(-real)) == pytest.approx(1j * 2 ** (1 / 6))
    assert numeric(np.float64(1.5)) == 1.5 and numeric(1 + 2j) == 1 + 2j


@pytest.mark.parametrize("bad", ["1", None, True, [1, 2], b"1", sympy.Interval(0, 1)])
def test_non_numbers_are_refused(bad: object) -> None:
    with pytest.raises(InvalidRootError, match="not a number"):
        numeric(bad)


def test_symbols_and_infinities_are_refused() -> None:
    with pytest.raises(SymbolicCoefficientsError, match="M_q"):
        numeric(sympy.Symbol("M_q") + 1)
    with pytest.raises(InvalidRootError, match="not finite"):
        numeric(sympy.oo)
    with pytest.raises(InvalidRootError, match="not finite"):
        numeric(float("nan"))


@pytest.mark.parametrize("value", [10**400, -10**400, Fraction(10**400, 3), Fraction(1, 10**400)],
                         ids=["10**400", "-10**400", "10**400/3", "1/10**400"])
def test_python_rationals_beyond_double_precision_are_named_as_sympys_are(value) -> None:
    """A Python int or Fraction went through complex(): OverflowError beyond 1.8e308, and a
    silent 0.0 below 5e-324; now as sympy's rationals, LocusRangeError naming the number."""
    with pytest.raises(LocusRangeError, match=r"the rational number, about -?\d\.\d{3}e[+-]\d+, lies beyond"):
        numeric(value)
    assert numeric(Fraction(1, 3)) == 1 / 3 and numeric(-7) == -7.0


def test_a_finite_exact_number_beyond_double_precision_is_named_as_such() -> None:
    """A root near 1e300 times 10**100: finite and exact, so not "not finite" but beyond the
    doubles (as a rational beyond them is), in a message of bounded length."""
    x = sympy.Symbol("x")
    root = sympy.CRootOf(x**3 - 10**900 - 1, 0)
    assert numeric(root) == 1e300
    with pytest.raises(LocusRangeError, match=r"\.\.\. \(\d+ characters\) lies beyond the range") as raised:
        numeric(10**100 * root)
    assert len(str(raised.value)) < 300
    with pytest.raises(InvalidRootError, match="not finite"):
        numeric(sympy.oo * root)


@settings(max_examples=15, deadline=None)
@given(st.lists(st.integers(-9, 9), min_size=3, max_size=8).filter(lambda c: c[0] != 0))
def test_random_polynomials_agree_with_nroots(coefficients: list[int]) -> None:
    poly = sympy.Poly(coefficients, x).sqf_part()
    ours = [complex(numeric(root)) for root in poly.all_roots()]
    expected = [complex(r) for r in poly.nroots(n=20, maxsteps=200)]
    for value in ours:  # as multisets: each of ours is one of the true roots, none twice
        distances = [abs(value - e) for e in expected]
        nearest = int(np.argmin(distances))
        assert distances[nearest] <= 1e-9 * max(1.0, abs(value))
        expected.pop(nearest)
