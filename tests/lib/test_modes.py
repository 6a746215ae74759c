"""Tests of rootlocus.modes: modes of the lecture's quartic and of its root-locus splits."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from rootlocus import s
from rootlocus.aircraft import example_quartic
from rootlocus.errors import (
    InvalidRootError,
    ModeIdentificationError,
    PolynomialDegreeError,
    SymbolicCoefficientsError,
    UnpairedRootError,
)
from rootlocus.modes import Mode, factor_quartic, longitudinal_modes, modes, real_factors
from rootlocus.split import split


def significant(value: float, figures: int = 4) -> float:
    return float(f"{value:.{figures}g}")


def product(factors: tuple[sympy.Poly, ...]) -> np.ndarray:
    result = np.array([1.0])
    for factor in factors:
        result = np.polymul(result, [float(c) for c in factor.all_coeffs()])
    return result


def test_example_quartic_modes_to_four_figures() -> None:
    """The exact roots of the lecture's quartic: phugoid 0.0692 / 0.1228, short period 0.4115 / 3.102."""
    lon = longitudinal_modes(example_quartic())
    assert significant(lon.phugoid.damping_ratio) == 0.06922
    assert significant(lon.phugoid.natural_frequency) == 0.1228
    assert significant(lon.short_period.damping_ratio) == 0.4115
    assert significant(lon.short_period.natural_frequency) == 3.102
    # python-control computes the same from the same coefficients.
    wn, zeta, _ = control.tf([1], [1, 2.57, 9.68, 0.202, 0.145]).damp()
    order = np.argsort(wn)
    np.testing.assert_allclose(
        [lon.phugoid.natural_frequency, lon.short_period.natural_frequency], wn[order][[0, 2]], rtol=1e-9)
    np.testing.assert_allclose(
        [lon.phugoid.damping_ratio, lon.short_period.damping_ratio], zeta[order][[0, 2]], rtol=1e-9)


def test_lectures_rounded_factors_reproduce_the_quartic_only_approximately() -> None:
    """The lecture factors its quartic with zeta_P = 0.0678, omega_P = 0.124, zeta_SP = 0.411, omega_SP = 3.1.

    The short-period values are the exact 0.4115 and 3.102 cut to three and two figures (the
    lecture truncates; 0.4115 would round to 0.412). The phugoid values are neither roundings nor
    truncations of the exact 0.0692 and 0.1228: 0.124 is 1 % high and 0.0678 is 2 % low. Multiplied out, the factors give a3 = 2.565, a2 = 9.668 and a1 = 0.2008,
    within 0.7 % of the printed 2.57, 9.68 and 0.202; the constant term a0 = omega_P^2 omega_SP^2
    squares the 1 % excess of omega_P (the 0.06 % deficit of the rounded 3.1 barely offsets it),
    giving 0.148 instead of the printed 0.145, 2 % off.
    """
    lecture = np.polymul([1, 2 * 0.0678 * 0.124, 0.124**2], [1, 2 * 0.411 * 3.1, 3.1**2])
    printed = np.array([1, 2.57, 9.68, 0.202, 0.145])
    relative = np.abs(lecture - printed) / printed
    assert np.all(relative[:4] < 0.007)
    assert 0.015 < relative[4] < 0.025
    assert round(lecture[4], 3) == 0.148
    lon = longitudinal_modes(example_quartic())
    assert math.floor(lon.short_period.damping_ratio * 1000) == 411
    assert math.floor(lon.short_period.natural_frequency * 10) == 31
    assert math.floor(lon.phugoid.natural_frequency * 1000) == 122
    assert round(lon.phugoid.natural_frequency, 3) == 0.123
    assert lon.phugoid.natural_frequency == pytest.approx(0.124, rel=0.011)
    assert lon.phugoid.damping_ratio == pytest.approx(0.0678, rel=0.021)


def test_factor_quartic_multiplies_back() -> None:
    slow, fast = factor_quartic(example_quartic())
    np.testing.assert_allclose(product((slow, fast)), [1, 2.57, 9.68, 0.202, 0.145], rtol=1e-12)
    lon = longitudinal_modes(example_quartic())
    np.testing.assert_allclose([float(c) for c in slow.all_coeffs()], lon.phugoid.quadratic)
    np.testing.assert_allclose([float(c) for c in fast.all_coeffs()], lon.short_period.quadratic)


def test_a0_split_of_slide_19_has_a_misprinted_real_pole() -> None:
    """For k = a0, d(s) = s (s^3 + 2.57 s^2 + 9.68 s + 0.202) = s (s + 0.021)(s^2 + 2.55 s + 9.62).

    The lecture prints the real factor as (s + 0.21), ten times too large: with it, the cubic's
    constant term would be 0.21 x 9.62 = 2.02 instead of 0.202.
    """
    d, n = split(*example_with_parameter(0))
    assert n.as_expr() == 1
    origin, real_pole, quadratic = real_factors(d)
    assert origin.as_expr() == s
    pole = float(real_pole.all_coeffs()[1])
    assert round(pole, 3) == 0.021 and round(pole, 2) != 0.21
    # The lecture's 2.55 and 9.62 are the exact 2.549 and 9.627 to within a unit of the last digit.
    np.testing.assert_allclose([float(c) for c in quadratic.all_coeffs()], [1, 2.55, 9.62], atol=0.01)
    np.testing.assert_allclose(product((real_pole, quadratic)), [1, 2.57, 9.68, 0.202], rtol=1e-12)
    assert 0.21 * 9.62 == pytest.approx(10 * 0.202, rel=0.001)


def test_a1_split_of_slide_20_has_a_misprinted_phugoid_factor() -> None:
    """For k = a1, d(s) = s^4 + 2.57 s^3 + 9.68 s^2 + 0.145 = (s^2 - 0.0040 s + 0.0150)(s^2 + 2.57 s + 9.67).

    The lecture prints the slow factor as s^2 - 0.00041 s + 0.015, ten times too small in its
    s coefficient: with it, the product would have an s coefficient of about 0.035 where d(s)
    has none. The slow pair is slightly unstable (its real part is +0.002).
    """
    d, n = split(*example_with_parameter(1))
    assert n.as_expr() == s
    slow, fast = factor_quartic(d)
    slow_s = float(slow.all_coeffs()[1])
    assert f"{slow_s:.2g}" == "-0.004" and round(float(slow.all_coeffs()[2]), 4) == 0.0150
    # The lecture's 2.57 and 9.67 are the exact 2.574 and 9.675 to within a unit of the last digit.
    np.testing.assert_allclose([float(c) for c in fast.all_coeffs()], [1, 2.57, 9.67], atol=0.01)
    np.testing.assert_allclose(product((slow, fast)), [1, 2.57, 9.68, 0, 0.145], atol=1e-12)
    misprinted = np.polymul([1, -0.00041, 0.015], [1, 2.57, 9.67])
    assert misprinted[3] == pytest.approx(0.0346, abs=0.0005)
    assert not longitudinal_modes(d).phugoid.stable


def example_with_parameter(i: int) -> tuple[sympy.Expr, sympy.Symbol]:
    """The example quartic with its coefficient of s^i replaced by the symbol a_i."""
    a_i = sympy.Symbol(f"a_{i}")
    coefficients = example_quartic().all_coeffs()[::-1]
    return sum((a_i if j == i else c) * s**j for j, c in enumerate(coefficients)), a_i


def test_real_modes() -> None:
    unstable, stable = modes([-2.0, 0.5])
    assert stable.kind == "real" and stable.roots == (-2 + 0j,)
    assert (stable.natural_frequency, stable.damping_ratio, stable.time_constant) == (2.0, 1.0, 0.5)
    assert stable.time_to_half == pytest.approx(math.log(2) / 2) and stable.time_to_double is None
    assert stable.stable and stable.period is None and stable.damped_frequency == 0.0
    assert unstable.damping_ratio == -1.0 and unstable.time_constant == -2.0
    assert unstable.time_to_double == pytest.approx(2 * math.log(2)) and unstable.time_to_half is None
    assert not unstable.stable


def test_root_at_the_origin_and_undamped_pair() -> None:
    origin, undamped = modes(s**3 + 4 * s)
    assert origin.kind == "real" and origin.natural_frequency == 0.0
    assert origin.damping_ratio is None and origin.time_constant is None
    assert origin.time_to_half is None and origin.time_to_double is None
    assert not origin.stable and origin.neutrally_stable
    assert undamped.kind == "oscillatory" and undamped.damping_ratio == 0.0
    assert undamped.time_constant is None and undamped.period == pytest.approx(math.pi)
    assert not undamped.stable and undamped.neutrally_stable


@settings(max_examples=50, deadline=None)
@given(st.floats(0.01, 100.0), st.floats(-0.99, 0.99).filter(lambda z: abs(z) > 1e-6))
def test_pair_parameters_invert_the_lecture_formulas(omega_n: float, zeta: float) -> None:
    mu, nu = -zeta * omega_n, omega_n * math.sqrt(1 - zeta**2)
    (mode,) = modes([complex(mu, -nu), complex(mu, nu)])
    assert mode.kind == "oscillatory" and mode.roots[0].imag > 0
    assert mode.natural_frequency == pytest.approx(omega_n, rel=1e-12)
    assert mode.damping_ratio == pytest.approx(zeta, rel=1e-9, abs=1e-12)
    assert mode.damped_frequency == pytest.approx(nu, rel=1e-12)
    assert mode.time_constant == pytest.approx(1 / (zeta * omega_n), rel=1e-9)
    assert mode.period == pytest.approx(2 * math.pi / nu, rel=1e-12)
    assert mode.stable == (zeta > 0)
    if mode.stable:
        assert math.exp(mu * mode.time_to_half) == pytest.approx(0.5)
    else:
        assert math.exp(mu * mode.time_to_double) == pytest.approx(2.0)


def test_modes_are_sorted_by_natural_frequency() -> None:
    found = modes((s + 5) * (s**2 + 0.2 * s + 1) * (s - 0.1) * (s**2 + 2 * s + 9))
    assert [m.natural_frequency for m in found] == sorted(m.natural_frequency for m in found)
    assert [m.kind for m in found] == ["real", "oscillatory", "oscillatory", "real"]


def test_bad_inputs() -> None:
    with pytest.raises(UnpairedRootError, match="no complex conjugate"):
        modes([1 + 1j, -1.0])
    with pytest.raises(UnpairedRootError):
        modes([1 + 1j, 1 - 2j])
    with pytest.raises(PolynomialDegreeError):
        modes(sympy.Integer(3))
    with pytest.raises(PolynomialDegreeError):
        modes([])
    with pytest.raises(SymbolicCoefficientsError):
        modes(s**2 + sympy.Symbol("M_q") * s + 1)
    with pytest.raises(ModeIdentificationError, match="1 oscillatory pair"):
        longitudinal_modes((s + 1) * (s + 2) * (s**2 + s + 1))
    with pytest.raises(PolynomialDegreeError, match="quartic"):
        factor_quartic(s**3 + 1)
    with pytest.raises(InvalidRootError, match="not finite"):
        modes([float("nan")])
    with pytest.raises(InvalidRootError, match="not a number"):
        modes(["-1"])
    with pytest.raises(InvalidRootError, match="sequence of roots"):
        modes(-1.0)
    with pytest.raises(ModeIdentificationError, match="real_factors"):
        modes([-1.0])[0].quadratic


def test_factor_quartic_with_real_roots_pairs_them_by_magnitude() -> None:
    slow, fast = factor_quartic((s + 1) * (s + 2) * (s + 10) * (s + 20))
    np.testing.assert_allclose([float(c) for c in slow.all_coeffs()], [1, 3, 2])
    np.testing.assert_allclose([float(c) for c in fast.all_coeffs()], [1, 30, 200])
    slow, fast = factor_quartic((s + 0.1) * (s**2 + s + 1) * (s + 5))
    np.testing.assert_allclose([float(c) for c in slow.all_coeffs()], [1, 5.1, 0.5])
    np.testing.assert_allclose([float(c) for c in fast.all_coeffs()], [1, 1, 1])


def test_modes_are_frozen() -> None:
    (mode,) = modes([-1.0])
    with pytest.raises(AttributeError):
        mode.stable = False  # type: ignore[misc]
    assert isinstance(mode, Mode)
