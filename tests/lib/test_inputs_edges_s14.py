"""Inputs at the library's edges: factors of modes beyond double precision, numpy scalars
that are not numbers among coefficients, gains below the smallest double, complex
coefficients of a characteristic polynomial, and the wording of messages about lists."""

from __future__ import annotations

import math

import pytest
import sympy

import rootlocus
from rootlocus import s
from rootlocus.errors import LocusRangeError

# ------------------------------------------------------------- factors of modes


FAR_PAIRS = [
    pytest.param((1e308 + 1e308j, 1e308 - 1e308j), 1, id="a1-and-a0-overflow"),
    pytest.param((-1e200 + 1e200j, -1e200 - 1e200j), 0, id="a0-overflows"),
    pytest.param((2e154j, -2e154j), 0, id="undamped-a0-overflows"),
]


@pytest.mark.parametrize("pair, power", FAR_PAIRS)
def test_the_quadratic_factor_of_a_far_pair_is_a_range_error(pair, power):
    (mode,) = rootlocus.modes(list(pair))
    assert math.isfinite(mode.natural_frequency) and -1 < mode.damping_ratio < 1
    pattern = (rf"^the coefficient of s\*\*{power} of the quadratic factor of the roots "
               r".* and .*, about .*E\+\d+, lies beyond the range of double precision")
    with pytest.raises(LocusRangeError, match=pattern):
        mode.quadratic
    with pytest.raises(LocusRangeError, match=pattern):
        rootlocus.real_factors(list(pair))
