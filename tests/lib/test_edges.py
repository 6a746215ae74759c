"""Every public entry point refuses bad input with a narrow error, or gives the right answer."""

from __future__ import annotations

import math
import re
from fractions import Fraction

import numpy as np
import pytest
import sympy

from rootlocus import OpenLoop, root_locus_map, s
from rootlocus.aircraft import second_order_parameters
from rootlocus.closedloop import closed_loop_responses, real_gain
from rootlocus.contour import root_contour
from rootlocus.criterion import angle_construction
from rootlocus.errors import (
    ArgumentTypeError,
    DegenerateLocusError,
    InvalidGainsError,
    InvalidParameterError,
    InvalidRootError,
    LocusRangeError,
    NonFiniteCoefficientError,
    NotOpenLoopError,
    NotPolynomialError,
    ParameterNotFoundError,
    PolynomialDegreeError,
    RootLocusError,
    SymbolicCoefficientsError,
    UnpairedRootError,
)
from rootlocus.evans import _gain_value, evans_rules
from rootlocus.modes import factor_quartic, longitudinal_modes, modes
from rootlocus.realaxis import real_axis_gain
from rootlocus.routh import routh_array, stable_gain_range
from rootlocus.sensitivity import root_sensitivity
from rootlocus.split import split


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
    # K n(s) passes 1e308 along the trace: numpy's eigvals raised LinAlgError
    far = OpenLoop.from_coeffs(num=[1.7e308], den=[-1.0, -1.0, 1.0, -1e-100, -1e-310])
    with np.errstate(all="ignore"), pytest.raises(LocusRangeError, match="beyond the range of double"):
        root_locus_map(far)


EXTREME = (5e-324, 1e-310, 1e-300, 1e-200, 1e-100, 1e-20, 1.0, 1e20, 1e100, 1e200, 1e300, 1.7e308)


def _extreme_loops(count: int) -> list[OpenLoop]:
    """Loops whose float coefficients are drawn from :data:`EXTREME` (degree 1 to 4, both signs)."""
    rng = np.random.default_rng(7)
    loops = []
    while len(loops) < count:
        degree = int(rng.integers(1, 5))
        den = [float(rng.choice(EXTREME)) * float(rng.choice((1, -1))) for _ in range(degree + 1)]
        num = [float(rng.choice(EXTREME)) for _ in range(int(rng.integers(1, degree + 2)))]
        try:
            loops.append(OpenLoop.from_coeffs(num=num, den=den))
        except RootLocusError:   # an improper or degenerate draw
            continue
    return loops


def test_coefficients_at_the_ends_of_double_precision_get_answers_or_the_librarys_errors() -> None:
    """Coefficients from 5e-324 to 1.7e308: every float computation of a loop either answers or
    says which root or gain lies beyond double precision (LocusRangeError), never numpy's
    LinAlgError, an IndexError or a silent zero gain."""
    answered = refused = 0
    with np.errstate(all="ignore"):
        for loop in _extreme_loops(60):
            calls = (lambda: evans_rules(loop).breakaway_points,
                     lambda: evans_rules(loop).imaginary_axis_crossings,
                     lambda: evans_rules(loop).departure_angles(+1),
                     lambda: evans_rules(loop).summary(),
                     lambda: root_locus_map(loop, sign=-1),
                     lambda: real_axis_gain(loop),
                     lambda: closed_loop_responses(loop, [0.5, 2.0], np.linspace(0.0, 1.0, 11)),
                     lambda: angle_construction(loop, -1 + 1j, +1),
                     lambda: root_sensitivity(loop, 1.0))
            for call in calls:
                try:
                    result = call()
                except RootLocusError as error:
                    assert "double precision" in str(error) or not isinstance(error, LocusRangeError)
                    refused += 1
                else:
                    answered += 1
                    if isinstance(result, tuple) and result and hasattr(result[0], "gain"):
                        assert all(p.gain != 0.0 and math.isfinite(p.gain) for p in result)
    assert answered > 100 and refused > 50      # both outcomes are exercised


WITHIN = (sympy.Rational(1, 10**20), sympy.Rational(3, 10**7), sympy.Integer(1), sympy.Integer(7),
          sympy.Integer(10)**20)
"""Exact coefficients well within double precision's range."""
BEYOND = (sympy.Rational(1, 10**400), sympy.Integer(10)**310, sympy.Integer(3)**700)
"""Exact coefficients beyond it."""


def _exact_extreme_loops(pool: tuple[sympy.Expr, ...], count: int, seed: int) -> list[OpenLoop]:
    """Exact loops of degree 1 to 3 whose coefficients are drawn from ``pool``, both signs."""
    rng = np.random.default_rng(seed)
    loops = []
    while len(loops) < count:
        degree = int(rng.integers(1, 4))
        den = [pool[int(rng.integers(len(pool)))] * int(rng.choice((1, -1))) for _ in range(degree + 1)]
        num = [pool[int(rng.integers(len(pool)))] for _ in range(int(rng.integers(1, degree + 2)))]
        try:
            loops.append(OpenLoop(num=sum(c * s**(len(num) - 1 - i) for i, c in enumerate(num)),
                                  den=sum(c * s**(len(den) - 1 - i) for i, c in enumerate(den))))
        except RootLocusError:
            continue
    return loops


def test_exact_coefficients_beyond_the_ends_of_double_precision_get_answers_or_the_librarys_errors(
        ) -> None:
    """Exact coefficients from 1e-400 to 3**700: the float computations, and the exact rules
    (which order roots and gains in doubles), answer or raise LocusRangeError naming double
    precision. Before, such loops leaked OverflowError (float() of a coefficient, of a root, of
    an integer root's guess), numpy's LinAlgError and an IndexError."""
    outcomes = {"answered": 0, "refused": 0}
    with np.errstate(all="ignore"):
        for loop in _exact_extreme_loops(WITHIN + BEYOND, 40, seed=11):
            for call in (lambda: evans_rules(loop).summary(), lambda: root_locus_map(loop, sign=1),
                         lambda: real_axis_gain(loop), lambda: angle_construction(loop, -1 + 1j, +1)):
                try:
                    call()
                except LocusRangeError as error:
                    assert "double precision" in str(error)
                    outcomes["refused"] += 1
                except RootLocusError:
                    outcomes["refused"] += 1
                else:
                    outcomes["answered"] += 1
    assert min(outcomes.values()) >= 8, outcomes            # both outcomes are exercised


def test_a_gain_value_with_an_imaginary_part_beyond_double_precision_is_infinite() -> None:
    # -10**400 / j = 10**400 j: the exact evaluation rounds the imaginary part to infinity (it
    # raised OverflowError) and keeps the real part, 0, exact
    assert _gain_value([Fraction(10**400)], [Fraction(1), Fraction(0)], 1j) == complex(0.0, math.inf)


def test_a_gain_at_a_point_beyond_double_precision_is_refused_by_name() -> None:
    # an exact root beyond the doubles has an infinite double value: Fraction(inf) raised
    # OverflowError from the imaginary-axis crossings of an exact loop
    with pytest.raises(LocusRangeError, match="a point of the locus .* lies beyond the range"):
        _gain_value([Fraction(1), Fraction(2)], [Fraction(1)], complex(math.inf, 0.0))


@pytest.mark.parametrize("loop", [
    OpenLoop(num=s + 1, den=(s + sympy.Integer(10)**150) * (s + 2) * (s + 3)),
    OpenLoop.from_coeffs(num=[1.0], den=[1.0, 1e300, 1e300]),
], ids=["exact, a pole at -1e150", "float, coefficients 1e300"])
def test_loops_whose_values_pass_the_doubles_far_out_warn_of_nothing(loop: OpenLoop, recwarn) -> None:
    """numpy's overflow RuntimeWarnings reached the user from k(sigma) far from the poles, from
    the tracer's rescaling back to s and from the check that d is a multiple of n; the values
    are infinite there (k(sigma)) or refused (the tracer), and nothing warns."""
    curve = real_axis_gain(loop)
    finite = np.isfinite(curve.gain)
    assert finite.any() and not finite.all()
    with np.errstate(all="ignore"):
        expected = -np.polyval(loop.den_array, curve.sigma) / np.polyval(loop.num_array, curve.sigma)
    np.testing.assert_allclose(curve.gain[finite], expected[finite], rtol=1e-12)
    try:
        root_locus_map(loop)
    except LocusRangeError as refused:
        assert "beyond the range of double" in str(refused) or "orders of magnitude" in str(refused)
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_a_sympy_float_beyond_double_precision_is_finite_and_named_as_out_of_range() -> None:
    # sympy.Float("1e400") is a finite real number (sympy's NaN and infinities are not Floats):
    # the loop is built, and its float computations name double precision's range; it was
    # refused as "NaN and infinity" when it was built
    loop = OpenLoop(num=1, den=s**2 + sympy.Float("1e400"))
    with pytest.raises(LocusRangeError, match=r"s\*\*0 of den, about 1\.000e\+400, lies beyond"):
        loop.den_array
    with pytest.raises(LocusRangeError, match="double precision"):
        root_locus_map(loop)
    with pytest.raises(NonFiniteCoefficientError):
        OpenLoop(num=1, den=s**2 + sympy.Float("inf"))


def test_an_exact_coefficient_beyond_double_precision_is_named() -> None:
    loop = OpenLoop(num=1, den=s**2 + sympy.Integer(10)**400)
    with pytest.raises(LocusRangeError, match=r"s\*\*0 of den, about 1\.000e\+400, lies beyond"):
        loop.den_array
    with pytest.raises(LocusRangeError, match=r"s\*\*0 of d\(s\), about 1\.000e\+400"):
        evans_rules(loop).poles
    tiny = OpenLoop(num=sympy.Rational(1, 10**400), den=s + 1)
    with pytest.raises(LocusRangeError, match=r"s\*\*0 of num, about 1\.000e-400"):
        root_locus_map(tiny)
    far = OpenLoop(num=1, den=sympy.Rational(1, 10**300) * s + sympy.Integer(10)**300)  # root -1e600
    with pytest.raises(LocusRangeError, match="a root of the loop's polynomial of degree 1 lies beyond"):
        evans_rules(far).poles


def test_breakaway_gains_whose_float_evaluation_overflows_are_exact_or_named(recwarn) -> None:
    """d = (s + 10**300)(s + 1)(s + 2): the breakaway points near -1.7e150 have gains near
    -1e300, which Horner's rule in floats passed through infinity to NaN on the way (numpy's
    RuntimeWarning, and a NaN gain); they are evaluated exactly instead. With n = 1 one gain is
    about -1.481e899 (near -(4/27) 1e900: d at -2e300/3), beyond double precision, and is named."""
    den = (s + sympy.Integer(10)**300) * (s + 1) * (s + 2)
    rules = evans_rules(OpenLoop(num=s**2 + 1, den=den))
    assert len(rules.breakaway_points) == 4
    for point in rules.breakaway_points:
        exact = sympy.N(-(den / (s**2 + 1)).subs(s, point.s), 30)
        assert complex(point.gain if not isinstance(point.gain, sympy.Expr) else sympy.N(point.gain, 30)) \
            == pytest.approx(complex(exact), rel=1e-12)
    with pytest.raises(LocusRangeError, match=r"a gain, about -1\.481e\+899, lies beyond"):
        evans_rules(OpenLoop(num=1, den=den)).breakaway_points
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


@pytest.mark.parametrize("factor", [1e-200, 1e-150, 1e150, 1e200])
def test_the_rules_of_a_loop_whose_num_and_den_are_both_scaled_are_the_loops(factor: float) -> None:
    """n and d both multiplied by 1e-200 (or 1e200): their products would underflow (overflow),
    yet the poles, breakaway points, crossings and gains are those of the plain loop."""
    plain = evans_rules(OpenLoop.from_coeffs(num=[1.0, 4.0], den=[1.0, 3.0, 2.0, 0.0]))
    scaled = evans_rules(OpenLoop.from_coeffs(num=[factor, 4 * factor],
                                              den=[factor, 3 * factor, 2 * factor, 0.0]))
    assert len(scaled.breakaway_points) == len(plain.breakaway_points) == 3
    for mine, theirs in zip(scaled.breakaway_points, plain.breakaway_points):
        assert mine.s == pytest.approx(theirs.s, rel=1e-9)
        assert mine.gain == pytest.approx(theirs.gain, rel=1e-9)
    assert scaled.event_gains(+1) == pytest.approx(plain.event_gains(+1), rel=1e-9)


def test_a_root_beyond_double_precision_says_so() -> None:
    loop = OpenLoop.from_coeffs(num=[1.0], den=[5e-324, 1.0, 1.0])   # a root near -2e323
    for call in (lambda: evans_rules(loop).breakaway_points, lambda: root_locus_map(loop),
                 lambda: closed_loop_responses(loop, [1.0], [0.0, 1.0])):
        with pytest.raises(LocusRangeError, match="beyond the range of double precision"):
            call()


# --- split, modes, routh and the one reader of a single number ----------------------------

M_Q, L_ALPHA, V_N = sympy.symbols("M_q L_alpha V_N")


@pytest.mark.parametrize("poly, error", [
    ("s**2 + M_q", NotPolynomialError), (None, NotPolynomialError),
    (np.ones((2, 2)), NotPolynomialError), ([1.0, 2.0], NotPolynomialError),
    (s**2 + M_Q * s + math.nan, NonFiniteCoefficientError),
    (s**2 + M_Q * s + sympy.oo, NonFiniteCoefficientError),
    (s**2 + M_Q * s + sympy.Symbol("a", imaginary=True), NotPolynomialError),
    (1 / s + M_Q, NotPolynomialError),
])
def test_split_refuses_what_is_not_a_real_polynomial(poly: object, error: type) -> None:
    with pytest.raises(error):
        split(poly, M_Q)  # type: ignore[arg-type]


@pytest.mark.parametrize("k, words", [
    ("M_q", "strings are never parsed"), (2.5, "pass a sympy Symbol"), (None, "pass a sympy Symbol"),
    (sympy.nan * M_Q, "the number nan"), (sympy.oo * M_Q, "not a finite nonzero real"),
    (sympy.I * M_Q, "single product/ratio"), (M_Q + L_ALPHA, "single product/ratio"),
    (s * M_Q, "contains s"),
])
def test_split_refuses_what_is_not_a_parameter(k: object, words: str) -> None:
    with pytest.raises(InvalidParameterError, match=words):
        split(s**2 + M_Q * L_ALPHA * s + 1, k)  # type: ignore[arg-type]


def test_split_refuses_a_solve_for_that_is_not_a_symbol_of_k() -> None:
    with pytest.raises(InvalidParameterError, match="does not occur in k"):
        split(s**2 + L_ALPHA / V_N * s + 1, L_ALPHA / V_N, solve_for="L_alpha")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="is not the parameter"):
        split(s**2 + M_Q * s + 1, M_Q, solve_for=L_ALPHA)


def test_split_of_a_polynomial_without_the_parameter_says_so() -> None:
    with pytest.raises(ParameterNotFoundError):
        split(sympy.Integer(0), M_Q)
    with pytest.raises(ParameterNotFoundError):
        split(s**2 + M_Q - M_Q, M_Q)


@pytest.mark.parametrize("bad, error", [
    (np.array([[1.0, 2.0], [3.0, 4.0]]), InvalidRootError), (np.array(5.0), InvalidRootError),
    ([sympy.Symbol("a")], InvalidRootError), ([1.0, "2"], InvalidRootError), ([True], InvalidRootError),
    ([math.nan], InvalidRootError), ([complex(0, math.inf)], InvalidRootError), ("s + 1", InvalidRootError),
    ([], PolynomialDegreeError), (sympy.Integer(3), PolynomialDegreeError), ([1j], UnpairedRootError),
    (s**2 + M_Q, SymbolicCoefficientsError), (s**2 + math.nan, NonFiniteCoefficientError),
])
def test_modes_refuse_what_are_not_roots_or_a_polynomial(bad: object, error: type) -> None:
    with pytest.raises(error):
        modes(bad)  # type: ignore[arg-type]


def test_modes_read_numpy_and_sympy_roots_alike() -> None:
    from_numpy = modes(np.array([-1.0 + 2.0j, -1.0 - 2.0j]))
    from_sympy = modes([-1 + 2 * sympy.I, -1 - 2 * sympy.I])
    assert from_numpy == from_sympy and from_numpy[0].natural_frequency == pytest.approx(math.sqrt(5))


@pytest.mark.parametrize("function", [longitudinal_modes, factor_quartic])
def test_quartic_functions_refuse_roots_and_other_degrees(function) -> None:
    with pytest.raises(NotPolynomialError, match="modes"):
        function([1.0, 2.0, 3.0, 4.0])
    with pytest.raises(NotPolynomialError, match="strings"):
        function("s**4 + 1")
    with pytest.raises(PolynomialDegreeError, match="quartic"):
        function(s**3 + 1)


@pytest.mark.parametrize("poly, error", [
    ("s + 1", NotPolynomialError), (None, NotPolynomialError), ([1, 2, 3], NotPolynomialError),
    (np.ones((2, 2)), NotPolynomialError), (s + math.nan, NonFiniteCoefficientError),
    (s + sympy.zoo, NonFiniteCoefficientError), (1 / s, NotPolynomialError),
    (sympy.Integer(0), NotPolynomialError), (s + sympy.Symbol("a", imaginary=True), NotPolynomialError),
])
def test_routh_array_refuses_what_is_not_a_real_polynomial(poly: object, error: type) -> None:
    with pytest.raises(error):
        routh_array(poly)  # type: ignore[arg-type]


def test_routh_array_of_a_constant_and_of_float_coefficients() -> None:
    assert routh_array(sympy.Integer(5)).is_hurwitz
    # (s + 0.1)(s**2 + 0.3): a row of zeros, roots on the imaginary axis
    array = routh_array(s**3 + 0.1 * s**2 + 0.3 * s + 0.03)
    assert array.auxiliary_rows == (2,) and not array.is_hurwitz


@pytest.mark.parametrize("bad", [None, s + 1, "1/(s+1)", [1, 2]])
def test_stable_gain_range_takes_an_open_loop(bad: object) -> None:
    with pytest.raises(NotOpenLoopError, match="OpenLoop"):
        stable_gain_range(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("num, den", [(2, 2), (2 * s + 2, s + 1)])
def test_stable_gain_range_refuses_degenerate_loops(num: sympy.Expr, den: sympy.Expr) -> None:
    with pytest.raises(DegenerateLocusError):
        stable_gain_range(OpenLoop(num=num, den=den))


def test_stable_gain_range_of_tiny_leading_coefficients_is_exact() -> None:
    # 1e-200 s**2 + s + 1 + k: Hurwitz exactly when 1 + k > 0
    loop = OpenLoop.from_coeffs(num=[1], den=[1e-200, 1, 1])
    assert stable_gain_range(loop) == sympy.Interval.open(-1, sympy.oo)


@pytest.mark.parametrize("bad", ["1", b"1", True, np.bool_(True), None, [1.0], np.array([1.0]),
                                 math.nan, math.inf, complex(1, 2), sympy.Symbol("k"), 10**400])
def test_one_reader_of_a_real_gain(bad: object) -> None:
    with pytest.raises(InvalidGainsError, match="the gain"):
        real_gain(bad)


def test_real_gain_reads_numbers_of_every_kind() -> None:
    assert [real_gain(v) for v in (2, 0.5, np.float32(0.25), np.array(3.0), sympy.Rational(1, 4),
                                   complex(2, 0))] == [2.0, 0.5, 0.25, 3.0, 0.25, 2.0]


@pytest.mark.parametrize("bad", ["1", True, None, [1.0], np.array([1.0, 2.0]), complex(math.nan, 0),
                                 sympy.Symbol("z"), sympy.zoo])
def test_one_reader_of_a_test_point(bad: object) -> None:
    with pytest.raises(InvalidRootError, match="the test point"):
        angle_construction(OpenLoop(num=1, den=s * (s + 2)), bad)


def _library_objects():
    """One of each object the library's functions take, and how to get one."""
    from rootlocus.closedloop import closed_loop_responses
    from rootlocus.contour import root_contour
    from rootlocus.criterion import angle_construction
    from rootlocus.handling import short_period_damping
    from rootlocus.realaxis import real_axis_gain, real_axis_rule
    from rootlocus.sweep import damping_sweep

    loop = OpenLoop(num=s + 3, den=s * (s + 1) * (s + 2))
    a, b = sympy.symbols("a b")
    return {"loop": loop, "data": root_locus_map(loop), "rule": real_axis_rule(loop),
            "curve": real_axis_gain(loop), "construction": angle_construction(loop, -1 + 1j),
            "sweep": damping_sweep(root_locus_map(loop)),
            "responses": closed_loop_responses(loop, [1.0], [0.0, 1.0]),
            "contour": root_contour(s**2 + a * s + b, a, b, [1.0]),
            "band": short_period_damping(1, "A")}


def _takers():
    """(name, call with the bad value in the place of the library's object)."""
    from rootlocus import plot
    from rootlocus.closedloop import closed_loop_responses
    from rootlocus.criterion import angle_construction
    from rootlocus.feedback import closed_loop_transfer_function
    from rootlocus.interactive import gain_slider
    from rootlocus.realaxis import real_axis_gain, real_axis_rule
    from rootlocus.sensitivity import root_sensitivity
    from rootlocus.sweep import damping_sweep

    return [
        ("root_locus_map", lambda bad: root_locus_map(bad)),
        ("evans_rules", lambda bad: evans_rules(bad)),
        ("stable_gain_range", lambda bad: stable_gain_range(bad)),
        ("angle_construction", lambda bad: angle_construction(bad, -1 + 1j)),
        ("real_axis_rule", lambda bad: real_axis_rule(bad)),
        ("real_axis_gain", lambda bad: real_axis_gain(bad)),
        ("root_sensitivity", lambda bad: root_sensitivity(bad, 1.0)),
        ("closed_loop_transfer_function", lambda bad: closed_loop_transfer_function(2, bad)),
        ("closed_loop_responses", lambda bad: closed_loop_responses(bad, [1.0], [0.0, 1.0])),
        ("gain_slider", lambda bad: gain_slider(bad, static=True)),
        ("damping_sweep", lambda bad: damping_sweep(bad)),
        ("root_locus_plot", lambda bad: plot.root_locus_plot(bad)),
        ("real_axis_rule_plot", lambda bad: plot.real_axis_rule_plot(bad)),
        ("real_axis_gain_plot", lambda bad: plot.real_axis_gain_plot(bad)),
        ("angle_criterion_plot", lambda bad: plot.angle_criterion_plot(bad)),
        ("damping_plot", lambda bad: plot.damping_plot(bad)),
        ("response_plot", lambda bad: plot.response_plot(bad)),
        ("root_contour_plot", lambda bad: plot.root_contour_plot(bad)),
        ("damping_band", lambda bad: plot.damping_band(plot.root_locus_plot(
            _library_objects()["data"]).axes, bad)),
    ]


@pytest.mark.parametrize("bad", [None, "1/(s+1)", 3.5, [1, 2], np.array([1.0, 2.0])])
def test_every_function_taking_a_library_object_refuses_other_types_by_name(bad: object) -> None:
    for name, call in _takers():
        with pytest.raises(ArgumentTypeError, match=rf"^{name} takes .*not {type(bad).__name__};"):
            call(bad)
    assert issubclass(NotOpenLoopError, ArgumentTypeError)
    assert issubclass(ArgumentTypeError, TypeError)


def test_the_library_objects_of_the_type_check_are_accepted() -> None:
    from rootlocus import plot

    made = _library_objects()
    assert plot.root_locus_plot(made["data"]).axes is not None
    assert plot.real_axis_rule_plot(made["rule"]).axes is not None
    assert plot.damping_plot(made["sweep"], band=made["band"]) is not None
    assert plot.response_plot(made["responses"]) is not None
    assert plot.root_contour_plot(made["contour"]) is not None
    assert plot.angle_criterion_plot(made["construction"]) is not None
    assert plot.real_axis_gain_plot(made["curve"]) is not None


@pytest.mark.parametrize("bad", [3, "ax", np.empty(2, dtype=object)])
def test_plots_refuse_an_ax_that_is_not_a_matplotlib_axes(bad: object) -> None:
    from rootlocus import plot

    made = _library_objects()
    calls = [lambda: plot.root_locus_plot(made["data"], ax=bad),
             lambda: plot.real_axis_rule_plot(made["rule"], ax=bad),
             lambda: plot.real_axis_gain_plot(made["curve"], ax=bad),
             lambda: plot.angle_criterion_plot(made["construction"], ax=bad),
             lambda: plot.root_contour_plot(made["contour"], ax=bad),
             lambda: plot.damping_band(bad, made["band"])]
    hint = "axes\\[0\\]" if isinstance(bad, np.ndarray) else "leave ax out"
    for call in calls:
        with pytest.raises(ArgumentTypeError, match=rf"ax is a {type(bad).__name__}, not a matplotlib Axes.*{hint}"):
            call()


def _list_takers():
    """(what, narrow error, call with the bad list where the function reads a list of numbers)."""
    from rootlocus import plot
    from rootlocus.closedloop import closed_loop_responses
    from rootlocus.contour import root_contour
    from rootlocus.errors import InvalidTimesError, MatrixShapeError
    from rootlocus.interactive import gain_slider
    from rootlocus.realaxis import real_axis_gain
    from rootlocus.response import initial_condition_response, transition_matrix_numeric

    loop = OpenLoop(num=s + 3, den=s * (s + 1) * (s + 2))
    a, b = sympy.symbols("a b")
    spring = [[0.0, 1.0], [-1.0, -0.5]]
    return [
        ("gains", InvalidGainsError, lambda bad: root_locus_map(loop, gains=bad)),
        ("gains", InvalidGainsError, lambda bad: closed_loop_responses(loop, bad, [0.0, 1.0])),
        ("times", InvalidTimesError, lambda bad: closed_loop_responses(loop, [1.0], bad)),
        ("times", InvalidTimesError, lambda bad: gain_slider(loop, times=bad, static=True)),
        ("sigma", InvalidGainsError, lambda bad: real_axis_gain(loop, bad)),
        ("values", InvalidParameterError, lambda bad: root_contour(s**2 + a * s + b, a, b, bad)),
        ("x0", MatrixShapeError, lambda bad: initial_condition_response(spring, bad, [0.0, 1.0])),
        ("times", InvalidTimesError, lambda bad: initial_condition_response(spring, [1.0, 0.0], bad)),
        ("times", InvalidTimesError, lambda bad: transition_matrix_numeric(spring, bad)),
        ("include", InvalidRootError, lambda bad: plot.root_locus_plot(loop, include=bad)),
    ]


@pytest.mark.parametrize(("bad", "words"), [
    (["0", "1"], "the string '0'"),
    ([0.0, "1"], "the string '1'"),
    ([[0.0, 1.0], [2.0, 3.0]], r"shape \(2, 2\)"),
    ([[0.0, 1.0], [2.0]], "rows differ in length"),
    ([False, True], "booleans"),
    ("0 1", "pass a list"),
    (5.0, "pass a list"),
    ([0.0, math.nan], "nan, which is not finite"),
    ([0.0, None], r"\[1\] is None"),
])
def test_every_list_of_numbers_is_read_one_way(bad: object, words: str) -> None:
    for what, error, call in _list_takers():
        with pytest.raises(error, match=rf"{re.escape(what)}.*{words}"):
            call(bad)


def test_second_order_parameters_refuse_a_quadratic_without_natural_frequency() -> None:
    from rootlocus.aircraft import second_order_parameters
    from rootlocus.errors import NaturalFrequencyError

    for quadratic in (s**2 - 1, s**2 + 3 * s, s**2 + s - sympy.Rational(1, 2)):
        with pytest.raises(NaturalFrequencyError, match="no natural frequency"):
            second_order_parameters(quadratic)
    a = sympy.Symbol("a")
    assert second_order_parameters(s**2 + s + a) == (sympy.sqrt(a), 1 / (2 * sympy.sqrt(a)))


def test_a_response_of_an_unknown_kind_and_a_level_that_is_a_list_are_refused_narrowly() -> None:
    from rootlocus.closedloop import closed_loop_responses
    from rootlocus.errors import RequirementError, ResponseKindError
    from rootlocus.handling import short_period_damping

    with pytest.raises(ResponseKindError, match="'impulse'"):
        closed_loop_responses(OpenLoop(num=1, den=s + 1), [1.0], [0.0, 1.0], kind="impulse")
    with pytest.raises(RequirementError, match=r"level \[1\]"):
        short_period_damping([1], "A")


def test_real_factors_names_itself_when_refusing() -> None:
    from rootlocus.modes import real_factors

    with pytest.raises(InvalidRootError, match="^real_factors takes"):
        real_factors("s + 1")
    with pytest.raises(InvalidRootError, match="^modes takes"):
        modes("s + 1")


@pytest.mark.parametrize(("values", "words"), [
    (None, "not NoneType"), ([(sympy.Symbol("a"), 1)], "not list"),
    ({1: 2}, "the key 1"), ({"a": 2}, "the key 'a'"), ({s: 0}, "the key s"),
])
def test_substituting_takes_symbols_only(values: object, words: str) -> None:
    loop = OpenLoop(num=1, den=s**2 + sympy.Symbol("a") * s + 1)
    with pytest.raises(InvalidParameterError, match=words):
        loop.subs(values)  # type: ignore[arg-type]
    assert loop.subs({sympy.Symbol("a"): 2}).den.as_expr() == s**2 + 2 * s + 1


SEQUENCE_TAKERS = [
    (lambda value: routh_array(value), "routh_array(poly)"),
    (lambda value: split(value, sympy.Symbol("a_0")), "split(poly, k)"),
    (lambda value: second_order_parameters(value), "second_order_parameters(poly)"),
    (lambda value: root_contour(value, sympy.Symbol("a_0"), sympy.Symbol("a_1"), [1.0]),
     "root_contour(polynomial, ...)"),
]


@pytest.mark.parametrize("call, words", SEQUENCE_TAKERS)
def test_a_sequence_is_refused_in_the_words_of_the_call_it_was_given_to(call, words: str) -> None:
    for sequence, shown in (([1, 2, 3], "[1, 2, 3]"), ((1.0, -2.5), "[1.0, -2.5]"),
                            (np.array([1.0, 2.0]), "[1.0, 2.0]"), (list(range(1, 12)), "[...]"),
                            ([sympy.Symbol("a_0"), 1], "[...]")):
        with pytest.raises(NotPolynomialError) as refused:
            call(sequence)
        assert str(refused.value).endswith(
            f"is a sequence; {words} takes polynomials in s, use sympy.Poly({shown}, rl.s) for "
            "coefficient lists (highest power first)")
        assert "OpenLoop" not in str(refused.value)


def test_the_advice_for_a_sequence_is_a_call_that_works() -> None:
    with pytest.raises(NotPolynomialError, match=r"sympy\.Poly\(\[1, 2, 3\], rl\.s\)"):
        routh_array([1, 2, 3])
    assert routh_array(sympy.Poly([1, 2, 3], s)).rows == routh_array(s**2 + 2 * s + 3).rows
    a_0, a_1 = sympy.symbols("a_0 a_1")
    assert split(sympy.Poly([1, a_1, a_0], s), a_0) == split(s**2 + a_1 * s + a_0, a_0)


def test_open_loop_refuses_a_sequence_pointing_at_from_coeffs() -> None:
    for where, build in (("num", lambda: OpenLoop(num=[1, 2], den=s**2)),
                         ("den", lambda: OpenLoop(num=1, den=(1, 2)))):
        with pytest.raises(NotPolynomialError) as refused:
            build()
        assert str(refused.value) == (
            f"{where} is a sequence; OpenLoop(num=..., den=...) takes polynomials in s, use "
            "OpenLoop.from_coeffs(num=[...], den=[...]) for coefficient lists (highest power first)")
