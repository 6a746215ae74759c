"""The comparators: pass, fail, partial, wrong types, markers, repr, forged values."""

from __future__ import annotations

import math
import os

import control
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from rootlocus_grader.judge import intervals as intervals_module
from rootlocus_grader.judge import locus as locus_module
from rootlocus_grader.judge import polynomial as polynomial_module
from rootlocus_grader.judge import read as read_module
from rootlocus_grader.judge.base import Problem
from rootlocus_grader.judge.registry import REGISTRY, build
from rootlocus_grader.judge.result import CheckResult
from rootlocus_grader.codec import MISSING, AxesData, FigureData, LineData, TooLarge, Unsupported, decode
from rootlocus_grader.errors import ReferenceValueError, SpecError

s, M_q, M_alpha, L_alpha, V_N = sympy.symbols("s M_q M_alpha L_alpha V_N")

# The lecture's longitudinal example: Delta_Lon(s) = s^4 + 2.57 s^3 + 9.68 s^2 + 0.202 s + 0.145
DELTA_LON = [1.0, 2.57, 9.68, 0.202, 0.145]
LECTURE_ROOTS = np.roots(DELTA_LON)

MARKERS = [MISSING, Unsupported("builtins.set"), TooLarge("an array of 10**9 elements")]
KINDS_AND_REFERENCES = {
    "number": 0.124,
    "complex": -1.27 + 2.82j,
    "roots": list(LECTURE_ROOTS),
    "polynomial": DELTA_LON,
    "expression": s**2 + (L_alpha / V_N - M_q) * s,
    "angles": [60.0, 180.0, 300.0],
    "intervals": [[-math.inf, -2.55], [-0.21, 0.0]],
    "locus": {"num": [1.0], "den": [1.0, 2.57, 9.68, 0.202, 0.0], "sign": 1},
}


# -- results and the registry -----------------------------------------------------------------

def test_check_result_status_must_fit_fraction():
    assert CheckResult.scored(0.5, "half").status == "partial"
    assert CheckResult.scored(1.0, "all").status == "passed"
    assert CheckResult.scored(0.0, "none").status == "failed"
    with pytest.raises(ValueError):
        CheckResult(0.5, "passed", "x")
    with pytest.raises(ValueError):
        CheckResult(1.5, "passed", "x")


def test_registry_covers_the_contract_kinds():
    assert set(REGISTRY) == set(KINDS_AND_REFERENCES)


@pytest.mark.parametrize("kind, params, text", [
    ("number", {}, "close_to(rtol=0.001, atol=0, singleton=False)"),
    ("complex", {"atol": 1e-6}, "complex_close_to(rtol=0.001, atol=1e-06, singleton=False)"),
    ("roots", {"rtol": 0.01}, "same_roots(rtol=0.01, atol=0)"),
    ("polynomial", {}, "same_polynomial(rtol=0.001, scale='common')"),
    ("expression", {}, "equivalent_expression(symbols=None, rtol=1e-06, timeout=5.0)"),
    ("angles", {"tol_deg": 2}, "same_angles(tol_deg=2)"),
    ("intervals", {}, "same_intervals(rtol=0.001, atol=0)"),
    ("locus", {"tolerance": 0.05}, "on_locus(tolerance=0.05)"),
])
def test_built_checks_have_readable_reprs(kind, params, text):
    check = build(kind, params)
    assert repr(check) == text
    assert check.kind == kind
    with pytest.raises(Exception):
        check.rtol = 5  # frozen


@pytest.mark.parametrize("kind, params, words", [
    ("nombre", {}, "unknown check kind 'nombre'"),
    ("number", {"tol": 1}, "no parameter 'tol'"),
    ("number", {"rtol": -1}, "'rtol' must be non-negative"),
    ("number", {"rtol": True}, "'rtol' must be a finite number"),
    ("number", {"atol": "0.1"}, "'atol' must be a finite number"),
    ("angles", {"tol_deg": math.nan}, "'tol_deg' must be a finite number"),
    ("expression", {"timeout": 0}, "'timeout' must be positive"),
    ("expression", {"symbols": "s"}, "'symbols' must be a list"),
    ("expression", {"symbols": ["s", "__import__"]}, "not a symbol name"),
    ("locus", {"tolerance": 0}, "'tolerance' must be positive"),
])
def test_build_rejects_bad_kinds_and_parameters(kind, params, words):
    with pytest.raises(SpecError, match=words.replace("(", r"\(")):
        build(kind, params)


@pytest.mark.parametrize("kind", KINDS_AND_REFERENCES)
@pytest.mark.parametrize("marker", MARKERS, ids=repr)
def test_markers_fail_with_a_message_never_raise(kind, marker):
    result = build(kind, {})(marker, KINDS_AND_REFERENCES[kind])
    assert result.status == "failed" and result.fraction == 0
    assert any(word in result.message for word in ("no answer", "cannot read", "too large"))


FORGED_VALUES = [
    decode({"$dict": {"$float": "nan"}}),              # a dict pretending to be a number
    decode({"$dict": {"real": 0.124, "imag": 0}}),
    decode("0.124"),                                      # a string
    decode(True),
    decode({"$figure": {"axes": []}}),
    decode([[0.124]]),
]


@pytest.mark.parametrize("kind", KINDS_AND_REFERENCES)
@pytest.mark.parametrize("value", FORGED_VALUES, ids=lambda v: type(v).__name__)
def test_forged_values_fail_without_raising(kind, value):
    result = build(kind, {})(value, KINDS_AND_REFERENCES[kind])
    assert result.fraction < 1.0
    assert result.message


@pytest.mark.parametrize("kind", KINDS_AND_REFERENCES)
def test_the_reference_passes_its_own_check(kind):
    reference = KINDS_AND_REFERENCES[kind]
    if kind == "locus":
        gains = np.concatenate([[0.0], np.logspace(-4, 5, 600)])
        answer = {"gains": gains, "roots": np.array(
            [np.roots(np.polyadd(reference["den"], [k])) for k in gains])}
    else:
        answer = reference
    assert build(kind, {})(answer, reference).status == "passed"


# -- number and complex -----------------------------------------------------------------------

def test_number_tolerances():
    check = build("number", {"rtol": 1e-2})
    assert check(0.1245, 0.124).status == "passed"
    assert check(0.13, 0.124).status == "failed"
    assert build("number", {"atol": 1e-9})(1e-12, 0.0).status == "passed"
    assert build("number", {})(1e-12, 0.0).status == "failed"


def test_number_hides_the_reference_unless_revealed():
    hidden = build("number", {})(0.2, 0.124)
    shown = build("number", {})(0.2, 0.124, reveal=True)
    assert "0.124" not in hidden.message and "0.2" in hidden.message
    assert "0.124" in shown.message


def test_number_type_strictness():
    check = build("number", {})
    assert "list of 1 item" in check([0.124], 0.124).message
    assert "array of shape (1,)" in check(np.array([0.124]), 0.124).message
    assert check(np.array(0.124), 0.124).status == "passed"
    assert "boolean" in check(True, 1.0).message
    assert "complex" in check(0.124 + 0.5j, 0.124).message
    assert check(0.124 + 1e-20j, 0.124).status == "passed"
    assert "not a finite" in check(math.inf, 0.124).message


def test_number_accepts_symbolic_numbers_only():
    omega = sympy.sqrt(sympy.Rational(961, 100))  # 3.1
    result = build("number", {})(omega, 3.1)
    assert result.status == "passed" and "evaluated" in result.message
    assert "M_q" in build("number", {})(M_q + 1, 3.1).message
    pi_answer = decode({"$sympy": ["Mul", [["Integer", "2"], ["pi"]]]})
    assert build("number", {})(pi_answer, 2 * math.pi).status == "passed"


def test_complex_check():
    check = build("complex", {})
    z = complex(LECTURE_ROOTS[0])
    assert check(z * (1 + 1e-5), z).status == "passed"
    assert "imaginary part" in check(z.conjugate(), z).message
    assert check(2.0, 2.0 + 0j).status == "passed"
    assert check(sympy.I * 2 - 1, -1 + 2j).status == "passed"


# -- roots ------------------------------------------------------------------------------------

def test_roots_are_order_free_and_multiset():
    check = build("roots", {})
    shuffled = LECTURE_ROOTS[[2, 0, 3, 1]]
    assert check(shuffled, list(LECTURE_ROOTS)).status == "passed"
    assert check([-1, -1, -2], [-2, -1, -1]).status == "passed"
    result = check([-1, -2, -2], [-2, -1, -1])
    assert result.status == "partial" and result.fraction == pytest.approx(2 / 3)


def test_roots_partial_credit_and_missing_and_extra():
    check = build("roots", {})
    result = check(list(LECTURE_ROOTS[:3]) + [5.0], list(LECTURE_ROOTS))
    assert result.fraction == pytest.approx(0.75)
    assert "3 of 4 roots match" in result.message
    assert "missing: a complex root in the left half-plane" in result.message
    assert "your 5" in result.message
    for root in LECTURE_ROOTS:
        assert f"{root.real:.4g}" not in result.message.split("your")[0]
    revealed = check(list(LECTURE_ROOTS[:3]) + [5.0], list(LECTURE_ROOTS), reveal=True).message
    assert "missing: -" in revealed


def test_a_set_of_roots_of_the_wrong_size_earns_nothing_and_lists_nothing():
    for answer in (list(LECTURE_ROOTS) + [-7.0, -8.0], list(LECTURE_ROOTS[:3])):
        result = build("roots", {})(answer, list(LECTURE_ROOTS))
        assert (result.fraction, result.status) == (0.0, "failed")
        assert result.message == (f"you gave {len(answer)} roots; the answer has 4 (no credit "
                                  "for a set of the wrong size)")


def test_a_root_at_the_origin_computed_in_floating_point_matches():
    reference = [0.0, -0.21, -1.275 + 2.8j, -1.275 - 2.8j]
    computed = np.roots(np.poly(reference))
    assert build("roots", {})(computed, reference).status == "passed"


def test_roots_type_strictness():
    check = build("roots", {})
    assert "single number" in check(-1.0, [-1.0]).message
    assert "empty" in check([], [-1.0]).message
    assert "item 1" in check([-1.0, "x"], [-1.0, -2.0]).message
    assert "not finite" in check([math.nan], [-1.0]).message
    assert check([sympy.Integer(-1), -sympy.sqrt(2)], [-1.0, -math.sqrt(2)]).status == "passed"


@settings(deadline=None, max_examples=40)
@given(st.lists(st.complex_numbers(max_magnitude=100, allow_nan=False, allow_infinity=False),
                min_size=1, max_size=6), st.randoms())
def test_roots_pass_under_any_permutation(reference, generator):
    answer = list(reference)
    generator.shuffle(answer)
    assert build("roots", {})(answer, reference).status == "passed"


# -- polynomial -------------------------------------------------------------------------------

def test_polynomial_forms_and_scale():
    check = build("polynomial", {})
    poly = sympy.Poly(sum(c * s**(4 - i) for i, c in enumerate(DELTA_LON)), s)
    assert check(poly, DELTA_LON).status == "passed"
    assert check(-3 * poly.as_expr(), DELTA_LON).status == "passed"
    assert check(np.array(DELTA_LON) * 0.5, poly).status == "passed"
    assert check([0.0] + DELTA_LON, DELTA_LON).status == "passed"


def test_polynomial_failures_say_what():
    check = build("polynomial", {})
    assert "degree 3" in check(DELTA_LON[1:], DELTA_LON).message
    assert "polynomial in x" in check(sympy.Symbol("x")**2 + 1, s**2 + 1).message
    assert "symbols" in check(s**2 + M_q * s, DELTA_LON).message
    assert "not a polynomial" in check(1 / s + 1, DELTA_LON).message
    assert "zero polynomial" in check([0, 0], DELTA_LON).message
    assert "coefficients of 1 differ" in check(DELTA_LON[:4] + [0.2], DELTA_LON).message


def test_polynomial_compares_small_coefficients_relatively():
    # the phugoid's s term (0.00041) is tiny next to 9.67 but must still be right
    reference = list(np.polymul([1, -0.00041, 0.015], [1, 2.57, 9.67]))
    wrong = list(np.polymul([1, +0.00041, 0.015], [1, 2.57, 9.67]))
    assert build("polynomial", {})(wrong, reference).status == "failed"


def test_polynomial_matches_python_control():
    system = control.tf([1], DELTA_LON)
    assert build("polynomial", {})(list(system.den[0][0]), DELTA_LON).status == "passed"


# -- expression -------------------------------------------------------------------------------

def test_expression_equivalence():
    check = build("expression", {})
    reference = (s + L_alpha / V_N) * (s - M_q) - M_alpha
    expanded = s**2 + (L_alpha / V_N - M_q) * s - (M_alpha + M_q * L_alpha / V_N)
    assert check(expanded, reference).status == "passed"
    assert check(expanded + 1e-3 * M_q, reference).status == "failed"
    trig = sympy.sin(M_q)**2 + sympy.cos(M_q)**2
    assert "uses M_q" in check(trig, sympy.Integer(1)).message
    assert build("expression", {"symbols": ["M_q"]})(trig, sympy.Integer(1)).status == "passed"


def test_expression_symbols_are_matched_by_name():
    check = build("expression", {})
    positive_m = sympy.Symbol("M_q", negative=True)
    assert check(2 * positive_m, 2 * M_q).status == "passed"
    assert "uses Mq" in check(sympy.Symbol("Mq"), M_q).message
    allowed = build("expression", {"symbols": ["M_q", "k"]})
    assert allowed(M_q, M_q).status == "passed"


def test_expression_type_strictness():
    check = build("expression", {})
    assert "string" in check("s**2", s**2).message
    assert "list" in check([s], s).message
    assert check(2, sympy.Integer(2)).status == "passed"


def test_expression_timeout_is_a_failed_result():
    check = build("expression", {"timeout": 0.5})
    slow = sympy.expand((s + M_q + 1)**40) - 1
    reference = ((s + M_q + 1)**40 - 1) * (1 + 0 * s)
    result = check((s + M_q + L_alpha + V_N + M_alpha)**60 + slow,
                   (s + M_q + L_alpha + V_N + M_alpha)**60 + reference + 1)
    assert result.status == "failed"
    assert "could not decide within 0.5 s" in result.message


def test_expression_from_a_forged_payload_cannot_explode():
    # exponent tower under the decoder's limits stays unevaluated and is judged in time
    tower = decode({"$sympy": ["Pow", [["Pow", [["Symbol", "s"], ["Integer", "30"]]],
                                       ["Integer", "30"]]]})
    assert build("expression", {})(tower, s**900).status == "passed"


# -- symbolic work in the check server --------------------------------------------------------

def test_symbolic_work_never_forks_the_grader(monkeypatch):
    # the grader has many threads: a fork of it could copy a lock another thread holds
    def refuse() -> int:
        raise AssertionError("the grader process forked")

    monkeypatch.setattr(os, "fork", refuse)
    assert build("number", {})(sympy.sqrt(2), math.sqrt(2)).status == "passed"
    assert build("roots", {})([-sympy.I, sympy.I], [1j, -1j]).status == "passed"
    assert build("polynomial", {})((s + 1) * (s + 2), list(np.poly([-1, -2]))).status == "passed"
    assert build("expression", {})((s + M_q)**2, s**2 + 2 * s * M_q + M_q**2).status == "passed"


def test_symbolic_work_that_times_out_or_fails_is_a_message():
    with pytest.raises(Problem, match="could not be worked out within 0.3 s"):
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(polynomial_module, "SYMPY_TIMEOUT", 0.3)
            polynomial_module.read_coefficients(s**(10**9))
    with pytest.raises(Problem, match=r"could not be evaluated to a number \(TypeError"):
        read_module.sympy_numbers([sympy.Function("f")(1)], "a number")
    assert "could not be evaluated to a number" in \
        build("number", {})(sympy.Function("f")(2), 1.0).message


# -- angles -----------------------------------------------------------------------------------

def test_angles_modulo_360():
    check = build("angles", {})
    assert check([-300, 180, -60], [60, 180, 300]).status == "passed"
    assert check(420, [60]).status == "passed"
    result = check([60, 180], [60, 180, 300])
    assert result.fraction == 0.0 and "you gave 2 angles" in result.message
    assert "300" not in result.message
    partial = check([60, 180, 10], [60, 180, 300])
    assert partial.fraction == pytest.approx(2 / 3) and "300" not in partial.message
    assert "missing: 300" in check([60, 180, 10], [60, 180, 300], reveal=True).message


def test_angles_from_the_asymptote_rule():
    # n - q = 4 for k n/d with n = 1 and d the lecture's quartic: asymptotes at 45 + 90 i degrees
    reference = [45.0, 135.0, 225.0, 315.0]
    computed = [float(np.degrees((2 * i + 1) * np.pi / 4)) for i in range(4)]
    assert build("angles", {})(computed, reference).status == "passed"
    assert "radians" in build("angles", {})(list(np.radians(reference)), reference).message


def test_angles_type_strictness():
    check = build("angles", {})
    assert "complex" in check([1 + 1j], [45.0]).message
    assert "not finite" in check([math.inf], [45.0]).message


# -- intervals --------------------------------------------------------------------------------

def test_intervals_are_merged_and_order_free():
    reference = [[-math.inf, -2.55], [-0.21, 0.0]]
    check = build("intervals", {})
    assert check([[-0.21, -0.1], [-0.1, 0.0], [-2.55, -math.inf]], reference).status == "passed"
    assert check(np.array([[-0.21, 0.0], [-math.inf, -2.55]]), reference).status == "passed"
    assert build("intervals", {})([-1.0, 0.0], [[-1.0, 0.0]]).status == "passed"
    result = check([[-math.inf, -2.55]], reference)
    assert result.fraction == 0.0
    assert check([], []).status == "passed"


def test_intervals_type_strictness():
    check = build("intervals", {})
    assert "pair" in check([[-1.0, 0.0, 1.0]], [[-1.0, 0.0]]).message
    assert "nan" in check([[math.nan, 0.0]], [[-1.0, 0.0]]).message
    assert "wants real-axis segments" in check(3.0, [[-1.0, 0.0]]).message


# -- locus ------------------------------------------------------------------------------------

LOCUS = KINDS_AND_REFERENCES["locus"]


def _control_locus(num, den, sign, gains=None):
    """python-control's map of d + k n for k of ``sign``: its default gains unless given (>= 0)."""
    data = control.root_locus_map(control.tf(num, den) * sign, gains=gains)
    return {"gains": data.gains * sign, "roots": data.loci}


def _library_locus(num, den, sign):
    from rootlocus import OpenLoop, root_locus_map

    data = root_locus_map(OpenLoop.from_coeffs(num=num, den=den), sign=sign)
    return {"gains": data.gains, "roots": data.roots}


def _figure(branches):
    lines = tuple(LineData(x=np.real(b), y=np.imag(b), label="") for b in branches)
    return FigureData(axes=(AxesData(lines=lines, xlabel="Re", ylabel="Im"),))


def _both_forms(answer):
    """The gains + roots answer, and the figure of its branches (rows with roots at infinity
    left out)."""
    roots = answer["roots"]
    finite = roots[np.all(np.isfinite(roots), axis=1)]
    return [answer, _figure([finite[:, j] for j in range(finite.shape[1])])]


# The lecture's loop with k = a1 (n = s), as lesson 2 grades it: the phugoid poles at
# |s| = 0.12, the short period at |s| = 3.1.
A1_LOCUS = {"num": [1.0, 0.0], "den": [1.0, 2.57, 9.68, 0.0, 0.145], "sign": 1}
LECTURE_LOOPS = [(LOCUS["num"], LOCUS["den"]), (A1_LOCUS["num"], A1_LOCUS["den"])]


@pytest.mark.parametrize("num, den, sign", [
    ([1.0], [1.0, 3.0, 2.0, 0.0], 1),  # 1 / (s (s + 1) (s + 2))
    ([1.0], [1.0, 3.0, 2.0, 0.0], -1),
    ([1.0], [1.0, 2.57, 9.68, 0.202, 0.0], -1),  # the lecture's loop, a0 < 0
    ([1.0, 1.5], [1.0, 2.0, 5.0], 1),
    ([1.0, 1.5], [1.0, 2.0, 5.0], -1),
    ([1.0, 2.0, 5.0], [1.0, 3.0, 4.0, 0.0, 0.0], 1),
    ([1.0, 2.0, 5.0], [1.0, 3.0, 4.0, 0.0, 0.0], -1),
])
def test_python_control_default_loci_pass_where_they_resolve_the_locus(num, den, sign):
    """python-control's default gains resolve these loci, all on one scale: full credit."""
    reference = {"num": num, "den": den, "sign": sign}
    for answer in _both_forms(_control_locus(num, den, sign)):
        result = build("locus", {})(answer, reference)
        assert result.status == "passed", result.message


@pytest.mark.parametrize("num, den", LECTURE_LOOPS)
@pytest.mark.parametrize("sign", [1, -1])
def test_true_loci_of_the_lecture_pass(num, den, sign):
    """The library's map, and python-control's at 200 gains per decade, both forms."""
    reference = {"num": num, "den": den, "sign": sign}
    dense = np.concatenate([[0.0], np.logspace(-4, 4, 1601)])
    for answer in (_library_locus(num, den, sign), _control_locus(num, den, sign, dense)):
        for form in _both_forms(answer):
            result = build("locus", {})(form, reference)
            assert result.status == "passed", result.message


@pytest.mark.parametrize("reference", [LOCUS, A1_LOCUS])
def test_python_control_default_map_steps_over_the_phugoid(reference):
    """python-control's default gains for a lecture loop jump from 0 (or 1e-3) to k ~ 2, over the
    whole phugoid loop at |s| ~ 0.1, which is drawn as one straight step: that map does not
    resolve the slow mode, and resolving the phugoid and the short period in one picture is
    the point of the course. Its points are on the locus (half credit); its coverage is not.
    """
    answer = _control_locus(reference["num"], reference["den"], 1)
    assert np.sum(answer["gains"] < 1.0) <= 2                    # the jump this is about
    for form in _both_forms(answer):
        result = build("locus", {})(form, reference)
        assert result.status == "partial", result.message
        assert "part of the locus is missing" in result.message
        assert _coverage_share(result) < 0.9


@pytest.mark.parametrize("a1", [0.202, 0.5])
def test_locus_of_a_loop_wrong_only_at_the_phugoid_is_not_full_credit(a1):
    """d(s) with a1 left in: the locus of d + k s is the true one from k = a1 on, so its short
    period is right, and its phugoid too but for the start: it misses the open-loop phugoid
    poles, 0.2 (a1 = 0.5) and 0.09 (a1 = 0.202) of their |s| away."""
    wrong = [1.0, 2.57, 9.68, a1, 0.145]
    poles = np.roots(A1_LOCUS["den"])
    slow = poles[np.abs(poles) < 1]
    assert np.min(np.abs(np.roots(wrong)[:, None] - slow[None, :]), axis=0).max() < 0.25 * 0.13
    results = [build("locus", {})(form, A1_LOCUS)
               for form in _both_forms(_library_locus(A1_LOCUS["num"], wrong, 1))]
    assert [r.fraction <= 0.5 for r in results] == [True, True], results   # gains+roots, figure
    for result in results:
        assert "start at every open-loop pole" in result.message
        assert "0.1224" not in result.message and "0.202" not in result.message


@pytest.mark.parametrize("wrong_den", [[1.0, 2.57, 5.0, 0.202, 0.0], [1.0, 2.0, 9.68, 0.202, 0.0]])
def test_locus_of_the_wrong_system_fails(wrong_den):
    result = build("locus", {})(_control_locus([1.0], wrong_den, 1), LOCUS)
    assert result.status == "failed"
    assert "need 95% of the points on the locus" in result.message


@pytest.mark.parametrize("count", [100, 400])
def test_locus_wrong_only_near_the_origin_is_not_full_credit(count):
    # a1 = 0.5 instead of 0.202 moves only the roots near the origin; sampled as a student
    # would (logarithmic gains), as gains and roots and as a figure
    gains = np.concatenate([[0.0], np.logspace(-4, 4, count)])
    roots = np.array([np.roots(np.polyadd([1.0, 2.57, 9.68, 0.5, 0.0], [k])) for k in gains])
    assert build("locus", {})({"gains": gains, "roots": roots}, LOCUS).fraction < 1.0
    assert build("locus", {})(_figure(list(roots.T)), LOCUS).fraction < 1.0


def test_locus_of_the_wrong_sign_fails():
    result = build("locus", {})(_control_locus(LOCUS["num"], LOCUS["den"], -1), LOCUS)
    assert result.status == "failed"


@pytest.mark.parametrize("top", [0.05, 1.0])
def test_locus_drawn_only_near_its_poles_earns_nothing(top):
    """Every point on the locus, but no branch drawn out to the reach: no credit."""
    answer = _library_locus(LOCUS["num"], LOCUS["den"], 1)
    keep = answer["gains"] <= top
    result = build("locus", {})({"gains": answer["gains"][keep], "roots": answer["roots"][keep]},
                                LOCUS)
    assert result.fraction == 0.0 and result.message.startswith("100% of your")
    assert "draw 0 of its 4 branches" in result.message and "missing" in result.message


def test_locus_every_point_is_judged_at_its_own_gain():
    answer = _library_locus(LOCUS["num"], LOCUS["den"], 1)
    shifted = np.roll(answer["gains"], 5)  # right points, wrong gains
    result = build("locus", {})({"gains": shifted, "roots": answer["roots"]}, LOCUS)
    assert result.fraction < 1.0


def test_locus_accepts_transposed_roots_and_says_so():
    answer = _library_locus(LOCUS["num"], LOCUS["den"], 1)
    result = build("locus", {})({"gains": answer["gains"], "roots": answer["roots"].T}, LOCUS)
    assert result.status == "passed" and "transposed" in result.message


def test_locus_type_strictness():
    check = build("locus", {})
    assert "shape" in check({"gains": [0.0, 1.0], "roots": np.zeros((2, 3))}, LOCUS).message
    assert "wants a root locus" in check([1, 2, 3], LOCUS).message
    assert "no plotted points" in check(_figure([]), LOCUS).message
    assert "unusable" in check(_figure([]), {"num": [1.0], "den": [2.0], "sign": 1}).message
    assert "no answer" in check({"gains": MISSING, "roots": MISSING}, LOCUS).message


# -- forms ------------------------------------------------------------------------------------

def test_forms_reveal_kinds_and_counts_not_values():
    roots_form = build("roots", {}).form(list(LECTURE_ROOTS))
    assert roots_form == {"kind": "roots", "count": 4, "complex": True}
    assert build("polynomial", {}).form(DELTA_LON) == {"kind": "polynomial", "degree": 4}
    assert build("angles", {}).form([45.0, 135.0]) == {"kind": "angles", "count": 2}
    assert build("locus", {}).form(LOCUS) == {"kind": "locus", "order": 4}
    for kind, reference in KINDS_AND_REFERENCES.items():
        form = build(kind, {}).form(reference)
        for value in form.values():
            assert not isinstance(value, float)


def test_form_of_an_unfit_reference_raises():
    with pytest.raises(ReferenceValueError, match="same_roots"):
        build("roots", {}).form("not roots")


# -- locus: coverage by length, scatters, the cached reference --------------------------------

# Lesson 4's pitch-damping locus d(s) + M_q n(s), M_q <= 0. For k = -M_q >= 0 it is
# s^2 + (1.25 + k) s + 7.988 + 1.25 k: a circle about the zero -1.25 of radius sqrt(d(-1.25))
# through the poles, a break-in on the real axis, one root to the zero and one to -infinity.
MQ_LOCUS = {"num": [-1.0, -1.25], "den": [1.0, 1.25, 7.988], "sign": -1}


def _mq_geometry() -> dict[str, float]:
    """The circle, the reach, and lengths relative to |s| (all of this locus has |s| >= 1.25,
    above s_floor, so the relative length of a piece is the integral of |ds| / |s|)."""
    from scipy.integrate import quad

    zero, radius = -1.25, math.sqrt(np.polyval(MQ_LOCUS["den"], -1.25))
    pole = np.roots(MQ_LOCUS["den"])[0]
    reach = locus_module._reach(np.array(MQ_LOCUS["num"]), np.array(MQ_LOCUS["den"]))
    start = abs(np.angle(pole - zero))
    arc, _ = quad(lambda theta: radius / abs(zero + radius * np.exp(1j * theta)), start, math.pi)
    break_in = zero - radius
    real = math.log(break_in / zero) + math.log(reach / -break_in)  # [b, zero], [-R, b]
    return {"zero": zero, "radius": radius, "reach": reach, "length": 2 * arc + real,
            "real": real}


def _coverage_share(result: CheckResult) -> float:
    import re

    match = re.search(r"and cover (\d+)% of the locus", result.message)
    assert match, result.message
    return int(match.group(1)) / 100


def _branches_of(num, den, gains):
    roots = np.array([np.sort_complex(np.roots(np.polyadd(den, k * np.asarray(num))))
                      for k in gains])
    return [roots[:, j] for j in range(roots.shape[1])]


def test_reference_samples_are_even_by_arc_length_not_crowded_at_a_zero():
    num, den = np.array(MQ_LOCUS["num"]), np.array(MQ_LOCUS["den"])
    shape = _mq_geometry()
    true = locus_module._true_locus(num, den, -1, 0.02, shape["reach"])
    assert len(true.cover) == locus_module.LOCUS_COVER_SAMPLES
    assert len(true.points) < 20_000
    assert np.all(np.abs(true.cover) <= shape["reach"] * (1 + 1e-9))
    # every sample lies on the circle or on the real axis (within a fraction of the tolerance:
    # across the break-in the sampled locus is a chord)
    to_circle = np.abs(np.abs(true.cover - shape["zero"]) - shape["radius"])
    to_axis = np.abs(true.cover.imag)
    assert np.all(np.minimum(to_circle, to_axis) <= 0.02 * np.abs(true.cover) / 2)
    on_circle, on_axis = to_circle < 1e-9, to_axis < 1e-9
    # shares of samples are shares of length relative to |s|: the real axis, and the 0.05 next
    # to the zero (on the real axis, left of it)
    assert np.mean(on_axis & ~on_circle) == pytest.approx(shape["real"] / shape["length"],
                                                          abs=0.01)
    near_zero = math.log((0.05 - shape["zero"]) / -shape["zero"])
    assert np.mean(np.abs(true.cover - shape["zero"]) <= 0.05) == pytest.approx(
        near_zero / shape["length"], abs=0.002)


def test_locus_plotted_to_a_moderate_gain_covers_the_locus_near_a_zero():
    # plotted down to M_q = -100 (the branch stops 0.076 short of the zero), with the
    # break-in gain k = -d(s)/n(s) at the real root of n d' - n' d left of the zero
    num, den = MQ_LOCUS["num"], MQ_LOCUS["den"]
    meeting = np.roots(np.polysub(np.polymul(num, np.polyder(den)),
                                  np.polymul(np.polyder(num), den)))
    s_in = float(np.min(meeting.real))
    k_in = -np.polyval(den, s_in) / np.polyval(num, s_in)
    gains = -np.sort(np.concatenate([[0.0, abs(k_in)], np.logspace(-3, 2, 500)]))
    figure = _figure(_branches_of(num, den, gains))
    result = build("locus", {})(figure, MQ_LOCUS)
    assert result.status == "passed", result.message
    assert _coverage_share(result) >= 0.97


def _s_s3_lengths(top: float) -> tuple[float, float]:
    """k / (s (s + 3)), k >= 0: the real segment [-3, 0] (branches 0 -> -1.5 <- -3), then the
    line Re s = -1.5 up to +-j top. Lengths relative to |s| (s_floor = 0.3, a tenth of the
    pole -3): of that much of the locus, and of all of it within the reach R = 6."""
    s_floor = locus_module.LOCUS_S_FLOOR * 3.0
    real = 1.0 + math.log(1.5 / s_floor) + math.log(2.0)
    reach = locus_module._reach(np.array([1.0]), np.array([1.0, 3.0, 0.0]))
    line = lambda y: 2 * math.asinh(y / 1.5)                      # noqa: E731
    return real + line(top), real + line(math.sqrt(reach**2 - 1.5**2))


def test_locus_coverage_is_the_share_of_the_locus_length():
    # the share of the locus length, measured relative to |s|, that a locus drawn up to
    # -1.5 +- j top covers
    reference = {"num": [1.0], "den": [1.0, 3.0, 0.0], "sign": 1}
    for top in (1.0, 2.5, 4.0):
        k_top = 2.25 + top**2                         # roots -1.5 +- j top
        gains = np.concatenate([[0.0], np.linspace(1e-4, k_top, 4000)])
        answer = {"gains": gains, "roots": np.array([np.roots([1.0, 3.0, k]) for k in gains])}
        result = build("locus", {})(answer, reference)
        covered, total = _s_s3_lengths(top)
        assert _coverage_share(result) == pytest.approx(covered / total, abs=0.02)


def test_coverage_weighs_the_slow_roots_by_their_own_scale():
    # k / (s (s + 0.1) (s + 3)): the loop of the slow roots is 30 times smaller than the fast
    # part; drawn only where |s| > 0.5 the locus leaves out most of the slow loop's length
    # relative to |s|, although that part is short in absolute terms
    num, den = [1.0], [1.0, 3.1, 0.3, 0.0]
    reference = {"num": num, "den": den, "sign": 1}
    gains = np.concatenate([[0.0], np.logspace(-5, 4, 2000)])
    branches = _branches_of(num, den, gains)
    full = build("locus", {})(_figure(branches), reference)
    assert full.status == "passed", full.message
    fast_only = [b[np.abs(b) > 0.5] for b in branches]
    result = build("locus", {})(_figure(fast_only), reference)
    # the branch from -3 is drawn; the two of the slow roots are not: 1 of 3 branches
    assert result.fraction == pytest.approx(1 / 3) and _coverage_share(result) < 0.8, \
        result.message
    assert "draw 1 of its 3 branches" in result.message
    true = locus_module._true_locus(np.array(num), np.array(den), 1, 0.02,
                              locus_module._reach(np.array(num), np.array(den)))
    # each sample stands for the same length relative to |s|, so for an absolute length
    # proportional to max(|s|, s_floor): the slow part is short, yet a large share of the samples
    absolute = np.maximum(np.abs(true.cover), true.s_floor)
    slow = np.abs(true.cover) <= 0.5
    assert np.sum(absolute[slow]) / np.sum(absolute) < 0.1 and np.mean(slow) > 0.3


def _scatter(branches):
    rows = np.column_stack(branches).ravel()          # all roots of one gain, then the next
    return FigureData(axes=(AxesData(lines=(LineData(x=rows.real, y=rows.imag, label=""),),
                                     xlabel="", ylabel=""),))


LESSON2_NUM, LESSON2_DEN = [1.0, 0.0], [1.0, 2.57, 9.68, 0.0, 0.145]   # k multiplies s


def test_a_scatter_hopping_between_branches_covers_only_its_points():
    gains = np.concatenate([[0.0], np.logspace(-4, 4, 1000)])
    scatter = _scatter(_branches_of(LESSON2_NUM, LESSON2_DEN, gains))
    wrong_sign = build("locus", {})(scatter, {"num": LESSON2_NUM, "den": LESSON2_DEN, "sign": -1})
    assert wrong_sign.status == "failed", wrong_sign.message
    assert _coverage_share(wrong_sign) < 0.2
    right_sign = build("locus", {})(scatter, {"num": LESSON2_NUM, "den": LESSON2_DEN, "sign": 1})
    assert right_sign.status == "passed", right_sign.message


def test_a_step_covers_the_locus_where_it_follows_it_and_is_a_gap_where_it_leaves_it():
    # k / (s (s + 3)): one line, densely along [-3, -2.5] and [-0.5, 0] of the real-axis
    # segment with a single step between the two runs: that step is longer than LOCUS_JOIN
    # of |s|, a gap covering its ends only
    reference = {"num": [1.0], "den": [1.0, 3.0, 0.0], "sign": 1}
    runs = [np.linspace(-3.0, -2.5, 60), np.linspace(-0.5, 0.0, 60)]
    s_floor = locus_module.LOCUS_S_FLOOR * 3.0
    covered, total = _s_s3_lengths(0.0)
    gap = _coverage_share(build("locus", {})(_figure([np.concatenate(runs) + 0j]), reference))
    assert gap == pytest.approx((math.log(3.0 / 2.5) + 1.0 + math.log(0.5 / s_floor)) / total,
                                abs=0.02)
    # 30 evenly spaced points: steps along the real axis, which is on the locus, are drawn
    steady = np.linspace(-3.0, 0.0, 30) + 0j
    assert _coverage_share(build("locus", {})(_figure([steady]), reference)) == pytest.approx(
        covered / total, abs=0.02)
    # densely along [-3, -2.5], then one step across the corner to -1.5 + 1j and densely up
    # the line Re s = -1.5 to -1.5 + 2j: the step leaves the locus, a gap covering its ends
    corner = [np.linspace(-3.0, -2.5, 60) + 0j, -1.5 + 1j * np.linspace(1.0, 2.0, 60)]
    result = build("locus", {})(_figure([np.concatenate(corner)]), reference)
    drawn = math.log(3.0 / 2.5) + math.asinh(2.0 / 1.5) - math.asinh(1.0 / 1.5)
    assert _coverage_share(result) == pytest.approx(drawn / total, abs=0.02)
    assert result.fraction == 0.0          # no branch drawn out to the reach


def test_the_reference_locus_is_computed_once_per_system():
    locus_module._reference_locus.cache_clear()
    answer = _library_locus(LOCUS["num"], LOCUS["den"], 1)
    check = build("locus", {})
    first = check(answer, LOCUS)
    after_first = locus_module._reference_locus.cache_info()
    second = check(answer, {"num": list(LOCUS["num"]), "den": list(LOCUS["den"]), "sign": 1})
    after_second = locus_module._reference_locus.cache_info()
    assert first == second
    # both signs' loci are read (the other sign's tells a figure that draws both)
    assert after_second.hits == after_first.hits + 2 and after_second.misses == after_first.misses
    build("locus", {"tolerance": 0.05})(answer, LOCUS)
    assert locus_module._reference_locus.cache_info().misses == after_first.misses + 2
    num, den = np.array(LOCUS["num"]), np.array(LOCUS["den"])
    cached = locus_module._true_locus(num, den, 1, 0.02, locus_module._reach(num, den))
    with pytest.raises(ValueError):
        cached.samples.points[0] = 0.0                 # shared between calls: read-only


# -- tolerance floors at 0 --------------------------------------------------------------------

def test_an_interval_end_at_zero_computed_in_floating_point_matches():
    reference = [[-math.inf, -2.55], [-0.21, 0.0]]
    check = build("intervals", {"rtol": 1e-4})
    assert check([[-math.inf, -2.55], [-0.21, 1e-17]], reference).status == "passed"
    assert check([[-math.inf, -2.55], [-0.21, -3e-17]], reference).status == "passed"
    assert check([[-math.inf, -2.55], [-0.21, 0.01]], reference).fraction == 0.5
    # the floor: INTERVAL_SCALE_FLOOR of the largest finite |end|, times rtol
    floor = 2.55 * intervals_module.INTERVAL_SCALE_FLOOR * 1e-4
    assert check([[-math.inf, -2.55], [-0.21, 0.9 * floor]], reference).status == "passed"
    assert check([[-math.inf, -2.55], [-0.21, 1.1 * floor]], reference).fraction == 0.5


def test_interval_ends_at_zero_with_no_other_finite_end():
    check = build("intervals", {})
    assert check([[-math.inf, 1e-17]], [[-math.inf, 0.0]]).status == "passed"
    assert check([[-math.inf, 0.1]], [[-math.inf, 0.0]]).status == "failed"


def test_roots_all_at_the_origin_computed_in_floating_point_match():
    check = build("roots", {})
    assert check([1e-17, -2e-17], [0.0, 0.0]).status == "passed"
    assert check([0.01, 0.0], [0.0, 0.0]).fraction == 0.5
