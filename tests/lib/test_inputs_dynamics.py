"""Inputs of the dynamics: the Routh array of float polynomials, closed-loop responses and
polynomials at gains where they leave double precision or vanish, and systems the library
cannot read as continuous-time SISO loops."""

from __future__ import annotations

import warnings

import pytest
import sympy

import rootlocus as rl
from rootlocus import OpenLoop, s


@pytest.fixture(autouse=True)
def warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# --- the Routh array of float polynomials whose rows or first entries vanish ---

ZERO_ROW_OR_ENTRY = [                       # s**(n-1) is missing: row 1 vanishes or starts at 0
    s**2 + 1,
    s**3 + 1,
    s**3 + sympy.Integer(10)**100,
    s**3 + s + 1,
    s**3 - s + 1,
    s**4 - 1,
    (s**2 + 1) * (s**2 + 4),
    s**5 + s**3 + 2*s**2 + 1,
]


def as_floats(exact: sympy.Expr) -> sympy.Poly:
    return sympy.Poly([sympy.Float(c) for c in sympy.Poly(exact, s).all_coeffs()], s)


@pytest.mark.parametrize("exact", ZERO_ROW_OR_ENTRY, ids=str)
def test_float_routh_array_counts_as_the_exact_one(exact):
    exact_array, float_array = rl.routh_array(exact), rl.routh_array(as_floats(exact))
    assert float_array.first_column_signs == exact_array.first_column_signs
    assert float_array.right_half_plane_roots == exact_array.right_half_plane_roots
    assert float_array.is_hurwitz == exact_array.is_hurwitz
    assert float_array.epsilon_rows == exact_array.epsilon_rows
    assert float_array.auxiliary_rows == exact_array.auxiliary_rows


def test_float_routh_array_of_s2_plus_1_has_its_auxiliary_row():
    array = rl.routh_array(s**2 + 1.0)
    assert array.rows == ((1.0, 1.0), (2.0,), (1.0,))
    assert array.right_half_plane_roots == 0


def test_routh_array_of_a_float_loop_denominator():
    array = rl.routh_array(OpenLoop.from_coeffs([1], [1.0, 0.0, 1.0]).den)
    assert array.auxiliary_rows == (1,) and array.right_half_plane_roots == 0
