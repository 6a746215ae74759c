"""Tests of rootlocus.feedback: closed loops and the pitch-rate-to-elevator loop."""

from __future__ import annotations

import control
import numpy as np
import pytest
import sympy

from rootlocus import OpenLoop, s
from rootlocus.aircraft import short_period_matrix, short_period_polynomial
from rootlocus.errors import MatrixShapeError, ZeroDenominatorError
from rootlocus.feedback import (
    closed_loop_transfer_function,
    pitch_rate_loop,
    siso_transfer_function,
)
from rootlocus.modes import modes

M_q, M_alpha, L_alpha, V_N, M_dE, L_dE, K = sympy.symbols("M_q M_alpha L_alpha V_N M_dE L_dE K")

#: A plausible short-period flight condition (1/s, 1/s^2, m/s^2, m/s, per rad).
NUMBERS = {M_q: -1.2, M_alpha: -8.5, L_alpha: 220.0, V_N: 180.0, M_dE: -11.0, L_dE: 14.0}


def coefficients(poly: sympy.Poly) -> np.ndarray:
    return np.array([float(c) for c in poly.all_coeffs()])


def test_closed_loop_transfer_function_against_python_control() -> None:
    plant = OpenLoop(num=3 * (s + 2), den=s * (s + 1) * (s + 5))
    num, den = closed_loop_transfer_function(4, plant)
    reference = control.feedback(4 * plant.to_control(), 1)
    ref_num, ref_den = reference.num[0][0], reference.den[0][0]
    scale = ref_den[0]
    np.testing.assert_allclose(coefficients(den), ref_den / scale)
    np.testing.assert_allclose(coefficients(num), np.trim_zeros(ref_num / scale, "f"))
    np.testing.assert_allclose(np.sort_complex(np.roots(coefficients(plant.closed_loop_polynomial(4)))),
                               np.sort_complex(reference.poles()))


def test_closed_loop_is_k_n_over_d_plus_k_n() -> None:
    n, d = s + 2, s**2 + 3 * s + 1
    num, den = closed_loop_transfer_function(K, OpenLoop(num=n, den=d))
    assert sympy.expand(num.as_expr() - K * n) == 0
    assert sympy.expand(den.as_expr() - (d + K * n)) == 0
    assert OpenLoop(num=n, den=d).closed_loop_polynomial(K) == den


def test_pitch_rate_loop_is_derived_from_the_short_period_model() -> None:
    loop = pitch_rate_loop()
    assert loop.den == short_period_polynomial()
    k_q = loop.num.LC()
    z_q = sympy.solve(loop.num.as_expr(), s)[0]
    assert k_q == M_dE
    assert sympy.simplify(z_q - (M_alpha * L_dE - M_dE * L_alpha) / (M_dE * V_N)) == 0
    assert sympy.simplify(z_q.subs(L_dE, 0) + L_alpha / V_N) == 0


def test_pitch_rate_loop_against_python_control() -> None:
    F = np.array(short_period_matrix().subs(NUMBERS).tolist(), dtype=float)
    B = np.array([[NUMBERS[M_dE]], [-NUMBERS[L_dE] / NUMBERS[V_N]]])
    reference = control.ss2tf(control.ss(F, B, [[1.0, 0.0]], [[0.0]]))
    loop = pitch_rate_loop().subs(NUMBERS)
    scale = reference.den[0][0][0]
    np.testing.assert_allclose(loop.den_array, reference.den[0][0] / scale, rtol=1e-12)
    np.testing.assert_allclose(loop.num_array, np.trim_zeros(reference.num[0][0] / scale, "f"), rtol=1e-12)


def test_pitch_rate_feedback_acts_like_more_pitch_damping() -> None:
    """With deltaE = -K q, the gain replaces M_q by M_q - K M_dE in the s coefficient exactly.

    In the constant term the two differ by -K M_alpha L_dE / V_N, which vanishes when the
    elevator's lift L_dE is neglected; then the closed loop is the short period with more -M_q.
    """
    closed = pitch_rate_loop().closed_loop_polynomial(K)
    more_damping = sympy.Poly(short_period_polynomial().as_expr().subs(M_q, M_q - K * M_dE), s)
    _, s_closed, c_closed = closed.all_coeffs()
    _, s_damped, c_damped = more_damping.all_coeffs()
    assert sympy.cancel(s_closed - s_damped) == 0
    assert sympy.cancel(c_closed - c_damped - (-K * M_alpha * L_dE / V_N)) == 0
    assert sympy.expand(closed.as_expr().subs(L_dE, 0) - more_damping.as_expr()) == 0


def test_gain_of_the_sign_of_m_de_raises_the_short_period_damping() -> None:
    """M_dE < 0 here, so K < 0 (K M_dE > 0) adds damping and K > 0 removes it."""
    loop = pitch_rate_loop().subs(NUMBERS)
    gains = (-0.1, -0.05, 0.0, 0.05)
    damping = [modes(loop.closed_loop_polynomial(gain))[0].damping_ratio for gain in gains]
    assert damping == sorted(damping, reverse=True) and len(set(damping)) == len(gains)


def test_siso_transfer_function_checks_shapes() -> None:
    with pytest.raises(MatrixShapeError, match="b has shape 3x1"):
        siso_transfer_function([[0, 1], [-2, -3]], [0, 1, 2], [1, 0])
    with pytest.raises(MatrixShapeError, match="square"):
        siso_transfer_function([[0, 1]], [0, 1], [1, 0])
    loop = siso_transfer_function([[0, 1], [-2, -3]], [[0], [1]], [[0, 1]])
    assert loop.num.as_expr() == s and loop.den.as_expr() == s**2 + 3 * s + 2


def _by_adjugate(F: sympy.Matrix, b: sympy.Matrix, c: sympy.Matrix) -> sympy.Expr:
    """c adj(sI - F) b, the numerator's definition, cofactor by cofactor."""
    return sympy.expand((c * (s * sympy.eye(F.shape[0]) - F).adjugate() * b)[0, 0])


@pytest.mark.parametrize("seed", range(12))
def test_siso_numerator_is_c_adj_b_on_random_integer_systems(seed: int) -> None:
    rng = np.random.default_rng(seed)
    size = 1 + seed % 5
    F = sympy.Matrix(rng.integers(-4, 5, (size, size)).tolist())
    b = sympy.Matrix(rng.integers(-3, 4, (size, 1)).tolist())
    c = sympy.Matrix(rng.integers(-3, 4, (1, size)).tolist())
    if b[0] == 0:
        b[0] = 1                                    # a nonzero input column
    c[0] = c[0] or 1
    numerator = _by_adjugate(F, b, c)
    if numerator == 0:
        with pytest.raises(ZeroDenominatorError, match="num is identically zero"):
            siso_transfer_function(F, b, c)
        return
    loop = siso_transfer_function(F, b, c)
    assert loop.num == sympy.Poly(numerator, s)
    assert loop.den == sympy.Poly((s * sympy.eye(size) - F).det(), s)


def test_siso_numerator_is_c_adj_b_on_the_symbolic_longitudinal_model() -> None:
    from rootlocus.aircraft import longitudinal_matrix

    F = longitudinal_matrix()
    b = sympy.Matrix([0, L_dE / V_N, M_dE, -L_dE / V_N])
    c = sympy.Matrix([[0, 0, 1, 0]])
    loop = siso_transfer_function(F, b, c)
    assert sympy.expand(loop.num.as_expr() - _by_adjugate(F, b, c)) == 0
