"""Tests of rootlocus.response: Phi(t) and modal superposition of initial-condition responses."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import sympy

from rootlocus.aircraft import example_quartic, short_period_matrix
from rootlocus.errors import (DefectiveMatrixError, InvalidTimesError, MatrixShapeError,
                              SymbolicCoefficientsError)
from rootlocus.modes import longitudinal_modes
from rootlocus.response import (
    initial_condition_response,
    state_transition_matrix,
    transition_matrix_numeric,
)

t = sympy.Symbol("t")
s = sympy.Symbol("s")

NUMERIC_2X2 = {
    "distinct real": [[0, 1], [-2, -3]],
    "oscillatory": [[0, 1], [-4, -2]],
    "repeated, one eigenvector": [[-1, 1], [0, -1]],
    "repeated, scalar": [[-2, 0], [0, -2]],
    "rational": [[sympy.Rational(-1, 2), 3], [-1, sympy.Rational(1, 3)]],
}


@pytest.mark.parametrize("F", NUMERIC_2X2.values(), ids=NUMERIC_2X2.keys())
def test_phi_equals_the_matrix_exponential(F: list[list[int]]) -> None:
    """Phi(t) against sympy's exp(F t), compared to 30 digits at several times (sympy cannot
    always simplify the difference of the two closed forms to 0)."""
    phi = state_transition_matrix(F, t)
    expected = (sympy.Matrix(F) * t).exp()
    for time in (sympy.Rational(3, 10), sympy.Rational(17, 10), sympy.Rational(21, 5)):
        difference = (phi - expected).subs(t, time).evalf(30)
        assert max(abs(complex(e)) for e in difference) < 1e-25
    assert all(e.is_real is not False for e in phi.subs(t, 1))


@pytest.mark.parametrize("F", [*NUMERIC_2X2.values(), [[0, 0], [0, 0]], [[1, 0], [0, 3]],
                               [[sympy.Rational(-1301, 1000), sympy.Rational(-1997, 250)], [1, sympy.Rational(-5, 4)]]])
def test_phi_of_a_rational_matrix_comes_out_expanded(F: list[list[int]]) -> None:
    """Each entry a sum of products, exactly as sympy.expand leaves it, also where nothing is expanded."""
    for time in (t, sympy.Symbol("t", nonnegative=True)):
        phi = state_transition_matrix(F, time)
        assert phi == phi.applyfunc(sympy.expand)


def test_phi_is_the_inverse_laplace_transform_of_the_resolvent() -> None:
    F = sympy.Matrix(NUMERIC_2X2["oscillatory"])
    phi = state_transition_matrix(F, t)
    resolvent = (s * sympy.eye(2) - F).inv()
    for i in range(2):
        for j in range(2):
            transform = sympy.laplace_transform(phi[i, j], t, s, noconds=True)
            assert sympy.simplify(transform - resolvent[i, j]) == 0


def test_symbolic_phi_solves_the_state_equation() -> None:
    """For the symbolic short-period matrix: Phi(0) = I and dPhi/dt = F Phi."""
    F = short_period_matrix()
    phi = state_transition_matrix(F, t)
    assert phi.subs(t, 0).applyfunc(sympy.simplify) == sympy.eye(2)
    residual = (phi.diff(t) - F * phi).applyfunc(sympy.simplify)
    assert residual == sympy.zeros(2, 2)


def test_symbolic_phi_agrees_with_expm_after_substitution() -> None:
    F = short_period_matrix()
    phi = state_transition_matrix(F, t)
    for values in ({"M_q": -1.2, "M_alpha": -8.5, "L_alpha": 220.0, "V_N": 180.0},   # oscillatory
                   {"M_q": -3.0, "M_alpha": 1.5, "L_alpha": 200.0, "V_N": 100.0}):   # real roots
        numbers = {sympy.Symbol(name): value for name, value in values.items()}
        numeric = np.array(F.subs(numbers).tolist(), dtype=float)
        at = np.array(phi.subs(numbers).subs(t, 0.7).evalf().tolist(), dtype=complex)
        np.testing.assert_allclose(at, scipy.linalg.expm(0.7 * numeric), rtol=1e-10, atol=1e-12)


def test_state_transition_matrix_is_for_2x2_only() -> None:
    with pytest.raises(MatrixShapeError, match="transition_matrix_numeric"):
        state_transition_matrix(sympy.eye(3), t)


def test_numeric_transition_matrix_shape_and_values() -> None:
    F = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-6.0, -11.0, -6.0]])
    times = np.linspace(0.0, 3.0, 7)
    phi = transition_matrix_numeric(F, times)
    assert phi.shape == (7, 3, 3)
    for k, time in enumerate(times):
        np.testing.assert_allclose(phi[k], scipy.linalg.expm(F * time), rtol=1e-12, atol=1e-14)
    closed = state_transition_matrix(NUMERIC_2X2["oscillatory"], t)
    phi2 = transition_matrix_numeric(np.array(NUMERIC_2X2["oscillatory"], dtype=float), [1.3])
    np.testing.assert_allclose(phi2[0], np.array(closed.subs(t, 1.3).evalf().tolist(), dtype=float))


def companion(poly) -> np.ndarray:
    return scipy.linalg.companion([float(c) for c in poly.all_coeffs()])


def test_contributions_sum_to_the_response_and_evolve_on_their_own() -> None:
    F = companion(example_quartic())
    x0 = np.array([1.0, -0.5, 0.25, 2.0])
    times = np.linspace(0.0, 60.0, 241)
    response = initial_condition_response(F, x0, times)
    assert response.states.shape == (241, 4)
    assert response.modal_contributions.shape == (2, 241, 4)
    expected = np.einsum("tij,j->ti", transition_matrix_numeric(F, times), x0)
    np.testing.assert_allclose(response.states, expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(response.modal_contributions.sum(axis=0), expected, rtol=1e-9, atol=1e-9)
    for contribution in response.modal_contributions:
        # each mode's part of the state stays in its own invariant subspace: x_i(t) = Phi(t) x_i(0)
        propagated = np.einsum("tij,j->ti", transition_matrix_numeric(F, times), contribution[0])
        np.testing.assert_allclose(contribution, propagated, rtol=1e-9, atol=1e-9)


def test_slow_and_fast_modes_separate() -> None:
    """In the lecture's quartic the short period dies out in seconds while the phugoid persists."""
    F = companion(example_quartic())
    times = np.linspace(0.0, 100.0, 1001)
    response = initial_condition_response(F, np.ones(4), times)
    lon = longitudinal_modes(example_quartic())
    assert [m.natural_frequency for m in response.modes] == pytest.approx(
        [lon.phugoid.natural_frequency, lon.short_period.natural_frequency])
    phugoid, short_period = np.abs(response.modal_contributions).max(axis=2)
    later = times >= 10.0
    assert short_period[later].max() < 1e-3 * short_period.max()
    assert phugoid[later].max() > 0.5 * phugoid.max()
    # The phugoid part oscillates with the phugoid's period: its sign changes every half period.
    crossings = np.flatnonzero(np.diff(np.sign(response.modal_contributions[0][:, 0])))
    spacing = np.diff(times[crossings])
    assert spacing == pytest.approx(lon.phugoid.period / 2, rel=0.05)


def test_response_arrays_are_read_only() -> None:
    response = initial_condition_response([[-1.0, 0.0], [0.0, -2.0]], [1.0, 1.0], [0.0, 1.0])
    with pytest.raises(ValueError):
        response.states[0, 0] = 5.0


def test_bad_inputs() -> None:
    with pytest.raises(DefectiveMatrixError, match="eigenvectors"):
        initial_condition_response([[-1.0, 1.0], [0.0, -1.0]], [1.0, 0.0], [0.0, 1.0])
    with pytest.raises(MatrixShapeError, match="x0 has 3 entries"):
        initial_condition_response(np.eye(2), [1.0, 2.0, 3.0], [0.0])
    with pytest.raises(InvalidTimesError, match="times"):
        initial_condition_response(np.eye(2), [1.0, 2.0], [[0.0, 1.0]])
    with pytest.raises(SymbolicCoefficientsError, match="M_q"):
        transition_matrix_numeric(short_period_matrix(), [0.0])
    with pytest.raises(MatrixShapeError, match="square"):
        transition_matrix_numeric(np.ones((2, 3)), [0.0])
