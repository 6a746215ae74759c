"""root_contour: each locus is the split of the polynomial, numbers substituted, at one family value."""

from __future__ import annotations

import numpy as np
import pytest
import sympy

import rootlocus as rl
from rootlocus import OpenLoop, s
from rootlocus.aircraft import L_alpha, M_alpha, M_q, V_N
from rootlocus.split import split
from rootlocus.variants import variant_for


def _split_then_substituted(polynomial, parameter, family, value, fixed):
    """The contour's definition, step by step: split symbolically, then put every number in."""
    den, num = split(polynomial, parameter)
    others = {k: v for k, v in fixed.items() if k != family and k not in parameter.free_symbols}
    return OpenLoop(num=num, den=den).subs(others).subs({family: float(value)})


CASES = [
    (rl.short_period_polynomial(), M_alpha, M_q, [-0.5, -1.301, -3.0, -5.0]),
    (rl.short_period_polynomial(), M_q, M_alpha, [-2.0, -8.5]),
    (rl.short_period_polynomial(), L_alpha / V_N, M_alpha, [-4.0, -9.0]),
    (rl.characteristic_polynomial(rl.longitudinal_matrix()), M_alpha, M_q, [-1.0, -4.0]),
]


CONDITIONS = [rl.example_flight_condition(), variant_for("contour-test", "the contour tests secret, not a course's").condition()]


@pytest.mark.parametrize("condition", CONDITIONS, ids=["nominal", "variant"])
@pytest.mark.parametrize(("polynomial", "parameter", "family", "values"), CASES)
def test_each_locus_traces_the_substituted_split(polynomial, parameter, family, values, condition) -> None:
    contour = rl.root_contour(polynomial, parameter, family, values, fixed=condition, sign=-1)
    for value, data in zip(values, contour.loci):
        expected = _split_then_substituted(polynomial.as_expr(), parameter, family, value, condition)
        assert data.openloop == expected
        np.testing.assert_array_equal(data.openloop.den_array, expected.den_array)
        np.testing.assert_array_equal(data.openloop.num_array, expected.num_array)
        reference = rl.root_locus_map(expected, -1)
        np.testing.assert_array_equal(data.gains, reference.gains)
        np.testing.assert_array_equal(data.roots, reference.roots)


def test_a_value_that_is_not_a_number_is_named() -> None:
    condition = dict(rl.example_flight_condition())
    condition[V_N] = "fast"
    with pytest.raises(rl.errors.RootLocusError, match="V_N"):
        rl.root_contour(rl.short_period_polynomial(), M_alpha, M_q, [-1.0], fixed=condition)


def test_a_symbol_left_without_a_number_is_an_error() -> None:
    condition = {k: v for k, v in rl.example_flight_condition().items() if k != V_N}
    with pytest.raises(rl.errors.SymbolicCoefficientsError):
        rl.root_contour(rl.short_period_polynomial(), M_alpha, M_q, [-1.0], fixed=condition)


def test_a_parameter_that_enters_twice_is_refused() -> None:
    x = sympy.Symbol("x")
    with pytest.raises(rl.errors.NonlinearParameterError):
        rl.root_contour(s**2 + x**2 * s + M_q, x, M_q, [1.0])
