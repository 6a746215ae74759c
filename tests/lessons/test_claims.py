"""Numbers the lessons state in their markdown, recomputed with the library.

Each claim names the lesson, a phrase that must appear in one of its markdown cells (whitespace
normalised) and the number written in it, and computes that number from the library. The
written number must be the computed one rounded to the figures shown (``slack`` widens that for
a claim worded "about").
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import nbformat
import numpy as np
import pytest
import sympy as sp

import rootlocus as rl
from rootlocus import OpenLoop, s
from rootlocus.aircraft import D_V, L_alpha, V_N
from rootlocus.routh import stable_gain_range

LESSONS = Path(__file__).resolve().parents[2] / "lessons"


@dataclass(frozen=True)
class Claim:
    lesson: str
    phrase: str
    written: str
    value: Callable[[], float]
    slack: float = 0.0

    @property
    def id(self) -> str:
        return f"{self.lesson}: {self.phrase[:40]}"


@cache
def _markdown(lesson: str) -> str:
    (path,) = LESSONS.glob(f"{lesson}_*.ipynb")
    nb = nbformat.read(path, as_version=4)
    return " ".join(" ".join(cell.source.split()) for cell in nb.cells if cell.cell_type == "markdown")


@cache
def _condition():
    return rl.example_flight_condition()


@cache
def _lecture_modes():
    return rl.longitudinal_modes(rl.example_quartic())


def _quartic_loop(coefficient: int) -> OpenLoop:
    """The lecture quartic split for k = a0 (coefficient 0) or k = a1 (coefficient 1)."""
    coeffs = [float(c) for c in rl.example_quartic().all_coeffs()]
    den = list(coeffs)
    den[-1 - coefficient] = 0.0
    num = [0.0] * len(coeffs)
    num[-1 - coefficient] = 1.0
    return OpenLoop.from_coeffs(num=num, den=den)


def _breakaway(loop: OpenLoop, sign: int, left_of: float = math.inf) -> tuple[float, float]:
    points = [(float(p.s), float(p.gain)) for p in rl.evans_rules(loop).breakaway_points
              if np.sign(float(p.gain)) == sign and float(p.s) < left_of]
    assert len(points) == 1
    return points[0]


def _crossing_gains(loop: OpenLoop) -> list[float]:
    return sorted(float(c.gain) for c in rl.evans_rules(loop).imaginary_axis_crossings if float(c.omega) > 0)


def _value(symbolic) -> float:
    return float(sp.sympify(symbolic).subs(_condition()))


CLAIMS = [
    # Lessons 1 and 3 to 6 fly the student's own airplane: the numbers of that airplane are printed by
    # given cells, not typed, and tests/lessons/test_lesson_variants.py checks the printed ones for three
    # airplanes. What stays typed is the lecture's: its quartic (lesson 2 works on it) and its tables.
    # lesson 1
    Claim("01", r"$\zeta_P = 0.0692$", "0.0692", lambda: _lecture_modes().phugoid.damping_ratio),
    Claim("01", r"$\omega_{n_P} = 0.1228$", "0.1228", lambda: _lecture_modes().phugoid.natural_frequency),
    Claim("01", r"$\zeta_{SP} = 0.4115$", "0.4115", lambda: _lecture_modes().short_period.damping_ratio),
    Claim("01", r"$\omega_{n_{SP}} = 3.1019$", "3.1019",
          lambda: _lecture_modes().short_period.natural_frequency),
    Claim("01", "constant term of about $0.148$", "0.148", lambda: 0.124**2 * 3.1**2),
    Claim("01", "$0.0678$ and $0.124$ are 2 %", "2",
          lambda: 100 * abs(0.0678 / _lecture_modes().phugoid.damping_ratio - 1)),
    Claim("01", "are 2 % and 1 % away", "1",
          lambda: 100 * abs(0.124 / _lecture_modes().phugoid.natural_frequency - 1)),
    # lesson 2
    Claim("02", r"all from $\sigma_c = -2.57/4 = -0.6425$", "-0.6425",
          lambda: float(rl.evans_rules(_quartic_loop(0)).centroid)),
    Claim("02", r"a_1(a_2 a_3 - a_1)/a_3^2 \approx 0.755$", "0.755",
          lambda: float(stable_gain_range(_quartic_loop(0)).end)),
    Claim("02", r"at $\omega = \sqrt{a_1/a_3} \approx 0.28$", "0.28", lambda: math.sqrt(0.202 / 2.57)),
    Claim("02", r"at $k = a_0 \approx 0.00106$", "0.00106", lambda: _breakaway(_quartic_loop(0), +1)[1]),
    Claim("02", r"meet at $s \approx -0.0105$", "-0.0105", lambda: _breakaway(_quartic_loop(0), +1)[0]),
    Claim("02", r"$a_1 > 0.0386$ pulls it", "0.0386", lambda: _crossing_gains(_quartic_loop(1))[0]),
    Claim("02", r"a very large $a_1 \approx 24.8$", "24.8", lambda: _crossing_gains(_quartic_loop(1))[-1]),
    Claim("02", r"at $a_1 \approx 2.33$ it becomes", "2.33", lambda: _breakaway(_quartic_loop(1), +1)[1]),
    Claim("02", r"(the break-in at $-0.126$)", "-0.126", lambda: _breakaway(_quartic_loop(1), +1)[0]),
    # lesson 3
    Claim("03", "the constant term comes out near 0.148 instead of 0.145", "0.148", lambda: 0.124**2 * 3.1**2),
    # lesson 4
    Claim("04", r"with $\zeta \approx 0.3$ the two differ by 5 %", "5",
          lambda: 100 * (1 / math.sqrt(1 - 0.3**2) - 1)),
    Claim("04", r"with $\zeta = 0.44$ by 11 %", "11", lambda: 100 * (1 / math.sqrt(1 - 0.44**2) - 1)),
    Claim("04", r"(the inertia rows: $2.3\sqrt2 \approx 3.25$)", "3.25", lambda: 2.3 * math.sqrt(2)),
    # lesson 5
    Claim("05", "(about 5 % in a second-order step response)", "5",
          lambda: 100 * math.exp(-math.pi * 0.7 / math.sqrt(1 - 0.7**2))),
]


def _half_unit(written: str) -> float:
    decimals = len(written.split(".")[1]) if "." in written else 0
    return 0.5 * 10.0 ** -decimals


@pytest.mark.parametrize("claim", CLAIMS, ids=lambda c: c.id)
def test_a_number_in_a_lesson_text_is_the_library_value_rounded(claim: Claim):
    text = _markdown(claim.lesson)
    phrase = " ".join(claim.phrase.split())
    assert phrase in text, f"lesson {claim.lesson} no longer says {claim.phrase!r}"
    assert claim.written in phrase
    value = claim.value()
    assert abs(value - float(claim.written)) <= _half_unit(claim.written) * (1 + 1e-9) + claim.slack, (
        f"lesson {claim.lesson} writes {claim.written}, the library gives {value:.6g}")


def test_the_rounding_rule_rejects_the_number_lesson_3_had_wrong():
    # "-L_alpha/V_N ~ -1.24": L_alpha/V_N is 1.25 exactly, so -1.24 is not its rounding
    assert not abs(_value(-L_alpha / V_N) - (-1.24)) <= _half_unit("-1.24")
    assert re.fullmatch(r"-?\d+(\.\d+)?", "-1.24")


def test_lesson_4_computes_with_one_value_of_g():
    (path,) = LESSONS.glob("04_*.ipynb")
    nb = nbformat.read(path, as_version=4)
    code = "\n".join(cell.source for cell in nb.cells if cell.cell_type == "code")
    typed = {float(x) for x in re.findall(r"\b9\.8\d*\b", code)}
    typed |= {981 / 100 for _ in re.findall(r"Rational\(981,\s*100\)", code)}
    assert typed == {9.81} and float(_condition()[rl.aircraft.g]) == 9.81
    for call in re.findall(r"phugoid_(?:airspeed_approximation|table)\([^)]*\)", code):
        assert "g=" in call, f"{call} falls back to standard gravity"


def test_lesson_4_q1_periods_differ_by_less_than_a_tenth_of_a_percent_but_more_than_its_tolerance():
    assert "which differ by less than 0.1 % here" in _markdown("04")
    omega_expr, zeta_expr = rl.second_order_parameters(rl.phugoid_polynomial())
    cruise = {V_N: 230, rl.aircraft.L_V: sp.Rational(85, 1000), D_V: sp.Rational(52, 10000),
              rl.aircraft.g: sp.Rational(981, 100)}
    zeta = float(zeta_expr.subs(cruise))
    ratio = 1 / math.sqrt(1 - zeta**2) - 1           # damped period / undamped period - 1
    assert 1e-4 < ratio < 1e-3                        # rtol 1e-4 tells them apart


def test_lesson_5_full_model_gain_differs_from_the_design_gain_by_well_under_a_percent():
    from scipy.optimize import brentq

    from rootlocus.aircraft import L_dE, M_dE
    from rootlocus.feedback import siso_transfer_function

    assert "`K_full` differs from `K_design` by well under one per cent" in _markdown("05")
    loop = rl.pitch_rate_loop().subs(_condition())
    gain = sp.Symbol("K")
    _, b1, b0 = loop.closed_loop_polynomial(gain).all_coeffs()
    design = [float(k) for k in sp.solve(b1**2 - 4 * sp.Rational(49, 100) * b0, gain) if b1.subs(gain, k) > 0]
    b_full = sp.Matrix([0, L_dE / V_N, M_dE, -L_dE / V_N])
    exact = siso_transfer_function(rl.longitudinal_matrix(), b_full, [0, 0, 1, 0]).subs(_condition())
    full = OpenLoop.from_coeffs(num=exact.num_array, den=exact.den_array)

    def zeta_sp(k: float) -> float:
        coeffs = np.polyadd(full.den_array, k * full.num_array)
        return rl.longitudinal_modes(sp.Poly(coeffs.tolist(), s)).short_period.damping_ratio

    k_full = brentq(lambda k: zeta_sp(k) - 0.7, -0.8, 0.0, xtol=1e-12)
    (k_design,) = design
    assert abs(k_full / k_design - 1) < 0.005          # for three other airplanes: test_lesson_variants.py
