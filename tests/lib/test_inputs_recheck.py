"""Inputs of the computation API found again after its first round of checks: the package's
names, float Routh arrays whose rows vanish up to rounding, test points below the doubles,
stiff closed-loop step responses and long grids of times."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import sympy

import rootlocus as rl
from rootlocus import OpenLoop, s


@pytest.fixture(autouse=True)
def warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# --- the package's names ---

def test_every_public_name_of_routh_is_a_name_of_the_package():
    import rootlocus.routh as routh
    for name in ("routh_array", "stable_gain_range"):
        assert getattr(rl, name) is getattr(routh, name)
        assert name in rl.__all__


# --- float Routh arrays: rows that vanish for the decimals the coefficients print as ---

ROWS_VANISHING_UP_TO_ROUNDING = [           # roots on the imaginary axis, +-j sqrt(a)
    s**5 + 2*s**3 + s,                                                  # (s**2 + 1)**2 s
    (s**2 + sympy.Rational(7, 10)) * (s + sympy.Rational(1, 10)),
    (s**2 + sympy.Rational(257, 100)) * (s + sympy.Rational(3, 10)),
    (s**2 + sympy.Rational(1, 10)) * (s**2 + s + sympy.Rational(7, 10)),
    (s**2 + sympy.Rational(7, 10))**2 * (s + sympy.Rational(3, 10)),
    (s**2 + 3) * (s**3 + sympy.Rational(3, 10)*s**2 + 2*s + sympy.Rational(1, 10)),
]


@pytest.mark.parametrize("exact", ROWS_VANISHING_UP_TO_ROUNDING, ids=str)
def test_float_routh_array_has_the_rows_of_the_exact_one(exact):
    coefficients = sympy.Poly(exact, s).all_coeffs()
    floats = sympy.Poly([sympy.Float(float(c)) for c in coefficients], s)
    exact_array, float_array = rl.routh_array(exact), rl.routh_array(floats)
    assert float_array.auxiliary_rows == exact_array.auxiliary_rows
    assert float_array.epsilon_rows == exact_array.epsilon_rows
    assert float_array.sign_changes == exact_array.sign_changes
    for exact_row, float_row in zip(exact_array.rows, float_array.rows):
        assert all(isinstance(entry, sympy.Float) for entry in float_row)
        assert [float(e) for e in float_row] == pytest.approx([float(e) for e in exact_row])


# --- the step response of a stiff loop with a slow double root ---

def step_of_double_root_beside_a_fast_one(a: float, fast: float, times: np.ndarray) -> np.ndarray:
    """y(t) of 1/(s (s + a)**2 (s + fast)) by partial fractions, in mpmath at 50 digits."""
    import mpmath
    with mpmath.workdps(50):
        a, fast = mpmath.mpf(a), mpmath.mpf(fast)
        constant = 1 / (a**2 * fast)
        simple = -(fast - 2*a) / (a**2 * (fast - a)**2)
        double = 1 / (-a * (fast - a))
        quick = 1 / (-fast * (a - fast)**2)
        return np.array([float(constant + (simple + double * t) * mpmath.exp(-a * t)
                               + quick * mpmath.exp(-fast * t)) for t in map(mpmath.mpf, times)])


@pytest.mark.parametrize("a, fast", [(0.5, 2.0**40), (0.125, 2.0**50), (2.0, 2.0**40)])
@pytest.mark.parametrize("end", [10.0, 1000.0])
def test_step_response_of_a_stiff_loop_keeps_its_slow_double_root(a, fast, end):
    closed = np.polymul(np.polymul([1.0, a], [1.0, a]), [1.0, fast])     # exact in doubles
    loop = OpenLoop.from_coeffs([1.0], closed - [0.0, 0.0, 0.0, 1.0])   # k = 1 closes it
    times = np.linspace(0.0, end, 101)
    output = rl.closed_loop_responses(loop, [1.0], times, kind="step").outputs[0]
    truth = step_of_double_root_beside_a_fast_one(a, fast, times)
    assert np.max(np.abs(output - truth)) <= 1e-6 * np.max(np.abs(truth))


# --- the phase next to a multiple pole at the origin, where d(s0) underflows ---

def lowest_term(polynomial: sympy.Expr) -> tuple[float, int]:
    """The lowest nonzero coefficient of a polynomial in s and its power."""
    (power,), coefficient = sympy.Poly(polynomial, s).terms()[-1]
    return float(coefficient), power


@pytest.mark.parametrize("point", [1e-200, 1e-300, 5e-324, -1e-200 + 1e-200j, 1e-160j])
@pytest.mark.parametrize("num, den", [(1, s**3 * (s + 1)), (s + 2, s**4), (s**2, s**2 * (s + 3)),
                                      (-1, 2 * s**3 + s**5)])
def test_phase_next_to_a_multiple_root_at_the_origin_is_that_of_the_lowest_terms(point, num, den):
    (n0, a), (d0, b) = lowest_term(num), lowest_term(den)
    expected = np.pi + np.angle(n0 / d0) + (a - b) * np.angle(point)   # of -n(s0)/d(s0)
    error = rl.evans_rules(OpenLoop(num=num, den=den)).phase_error(point, +1)
    assert abs(np.remainder(error - expected + np.pi, 2 * np.pi) - np.pi) < 1e-12


# --- long lists of roots ---

def test_real_factors_of_a_long_array_of_roots_share_one_real_field():
    roots = -np.linspace(1.0, 10.0, 5000)
    factors = rl.real_factors(roots)
    assert len({id(f.domain) for f in factors}) == 1    # sympy built a real field per factor
    assert factors[:3] == tuple(sympy.Poly([1, -r], s) for r in roots[:3])
    assert all(f.domain == sympy.RR for f in factors)
    assert [m.roots[0].real for m in rl.modes(roots)[:2]] == [-1.0, roots[1]]
