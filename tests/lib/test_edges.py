"""Every public entry point refuses bad input with a narrow error, or gives the right answer."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy

from rootlocus import OpenLoop, root_locus_map, s
from rootlocus.errors import (
    DegenerateLocusError,
    InvalidRootError,
    LocusRangeError,
    NonFiniteCoefficientError,
    NotOpenLoopError,
    NotPolynomialError,
)
from rootlocus.evans import evans_rules
from rootlocus.routh import stable_gain_range


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, np.float64("nan")])
def test_non_finite_coefficients_are_refused(bad: float) -> None:
    with pytest.raises(NonFiniteCoefficientError, match=r"den\[1\]"):
        OpenLoop.from_coeffs(num=[1], den=[1, bad])
    with pytest.raises(NonFiniteCoefficientError, match="finite"):
        OpenLoop(num=1, den=s**2 + bad)


@pytest.mark.parametrize("bad", [sympy.nan, sympy.oo, sympy.zoo])
def test_sympy_non_finite_values_are_refused(bad: sympy.Expr) -> None:
    with pytest.raises(NonFiniteCoefficientError):
        OpenLoop(num=1, den=s + bad)
    with pytest.raises(NonFiniteCoefficientError):
        OpenLoop(num=1, den=s + sympy.Symbol("a")).subs({sympy.Symbol("a"): bad})


def test_stable_gain_range_never_sees_a_nan() -> None:
    with pytest.raises(NonFiniteCoefficientError):
        stable_gain_range(OpenLoop.from_coeffs(num=[1], den=[1, 2, math.nan]))


def test_two_dimensional_coefficients_are_refused_not_flattened() -> None:
    with pytest.raises(NotPolynomialError, match=r"shape \(2, 2\)"):
        OpenLoop.from_coeffs(num=[1], den=np.array([[1.0, 2.0], [3.0, 4.0]]))
    with pytest.raises(NotPolynomialError, match="type list"):
        OpenLoop.from_coeffs(num=[1], den=[[1.0, 2.0]])


def test_symbols_that_are_not_real_are_refused() -> None:
    for symbol in (sympy.Symbol("a", imaginary=True), sympy.I * sympy.Symbol("b", positive=True)):
        with pytest.raises(NotPolynomialError, match="not real"):
            OpenLoop(num=1, den=s**2 + symbol * s + 1)
        with pytest.raises(NotPolynomialError, match="not real"):
            OpenLoop.from_coeffs(num=[1], den=[1, symbol])
    assert OpenLoop(num=1, den=s + sympy.Symbol("M_q")).symbols == {sympy.Symbol("M_q")}


@pytest.mark.parametrize("num, den", [(2, 2), (2 * s + 2, s + 1), (-(s**2 + 1), s**2 + 1)])
def test_degenerate_loops_are_refused(num: sympy.Expr, den: sympy.Expr) -> None:
    loop = OpenLoop(num=num, den=den)
    with pytest.raises(DegenerateLocusError):
        evans_rules(loop)
    with pytest.raises(DegenerateLocusError):
        root_locus_map(loop)


@pytest.mark.parametrize("bad", ["1", b"1", None, True, [1.0], math.nan, complex(math.inf, 0),
                                 sympy.nan, s + 1])
def test_points_must_be_one_finite_number(bad: object) -> None:
    rules = evans_rules(OpenLoop(num=1, den=s * (s + 2)))
    with pytest.raises(InvalidRootError):
        rules.gain_at(bad)
    with pytest.raises(InvalidRootError):
        rules.phase_error(bad, +1)


@pytest.mark.parametrize("bad", [None, "1/(s+1)", [1, 2], np.array([1.0, 2.0])])
def test_entry_points_taking_a_loop_refuse_other_types(bad: object) -> None:
    with pytest.raises(NotOpenLoopError, match="OpenLoop"):
        root_locus_map(bad)  # type: ignore[arg-type]
    with pytest.raises(NotOpenLoopError, match="OpenLoop"):
        evans_rules(bad)  # type: ignore[arg-type]
    assert issubclass(NotOpenLoopError, TypeError)


def residual(data, num: list[float], den: list[float]) -> float:
    """Largest |d + K n| / (|d| + |K n|) over the traced roots (each term's own size)."""
    worst = 0.0
    for gain, row in zip(data.gains, data.roots):
        for root in row[np.isfinite(row)]:
            d, n = np.polyval(den, root), np.polyval(num, root)
            size = np.polyval(np.abs(den), abs(root)) + abs(gain) * np.polyval(np.abs(num), abs(root))
            worst = max(worst, abs(d + gain * n) / max(size, np.finfo(float).tiny))
    return worst


@pytest.mark.parametrize("num, den", [([1.0], [1e-200, 1.0, 1.0]), ([1e-200], [1.0, 3.0, 2.0]),
                                      ([1.0], [1.0, 3e7, 2e14, 0.0])])
def test_tiny_and_huge_coefficients_are_rescaled_and_traced(num: list[float],
                                                            den: list[float]) -> None:
    data = root_locus_map(OpenLoop.from_coeffs(num=num, den=den))
    assert data.resolved and data.max_step <= 0.05 and data.reach >= 10
    assert np.isfinite(data.roots).all() and data.gains.size > 50
    assert residual(data, num, den) < 1e-9
    reference = root_locus_map(OpenLoop.from_coeffs(num=[1.0], den=[1.0, 3.0, 2.0]))
    if den == [1.0, 3.0, 2.0]:  # n scaled by 1e-200: the same locus at gains 1e200 times larger
        assert np.allclose(np.sort_complex(data.roots[-1]), np.sort_complex(reference.roots[-1]),
                           rtol=1e-6) or data.gains[-1] == pytest.approx(reference.gains[-1] * 1e200,
                                                                         rel=0.5)


def test_a_locus_beyond_double_precision_says_so() -> None:
    with pytest.raises(LocusRangeError, match="double precision"):
        root_locus_map(OpenLoop.from_coeffs(num=[1], den=[1, 1e200, 1e200]))
