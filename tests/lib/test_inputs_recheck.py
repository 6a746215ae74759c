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
