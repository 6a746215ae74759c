"""Inputs of rootlocus.variants that are not what its functions take are refused by name."""

from __future__ import annotations

from fractions import Fraction
from types import MappingProxyType

import numpy as np
import pytest
import sympy

from rootlocus import OpenLoop, s
from rootlocus.aircraft import M_alpha, M_q, example_flight_condition, phugoid_polynomial
from rootlocus.errors import ArgumentTypeError, NotOpenLoopError, VariantError
from rootlocus.variants import (LESSON_SCENARIOS, LessonSplit, ParameterRange, Scenario, StoryBounds, Variant,
                                VariantFamily, default_family, draw, numeric_coefficients,
                                split_signature, story_problems, variant_for)

SECRET = "0123456789abcdef"
NOT_OBJECTS = [0, None, "family", [1], object()]


@pytest.fixture(scope="module")
def family() -> VariantFamily:
    return default_family()


# ------------------------------------------------------------- object types


@pytest.mark.parametrize("value", NOT_OBJECTS)
def test_draw_and_variant_for_take_a_variant_family_only(value):
    with pytest.raises(ArgumentTypeError, match=r"^draw takes a VariantFamily, not .*default_family\(\)"):
        draw("ada", SECRET, value, 0)
    if value is not None:
        with pytest.raises(ArgumentTypeError, match=r"^variant_for takes a VariantFamily"):
            variant_for("ada", SECRET, family=value)


@pytest.mark.parametrize("value", NOT_OBJECTS + ["s + 1", s + 1])
def test_split_signature_takes_an_open_loop_only(value):
    with pytest.raises(NotOpenLoopError, match=r"^split_signature takes an OpenLoop"):
        split_signature(value)


@pytest.mark.parametrize("ranges", [None, 0, "V_N", iter(()), [1], (None,), [M_q]])
def test_a_family_takes_a_tuple_of_parameter_ranges(ranges):
    with pytest.raises(ArgumentTypeError, match=r"^VariantFamily\(ranges=\.\.\.\) takes a tuple of "
                                                r"ParameterRange.*ParameterRange\(symbol, low"):
        VariantFamily(ranges=ranges)


def test_a_family_keeps_lists_of_ranges_and_scenarios_as_tuples(family):
    listed = VariantFamily(ranges=list(family.ranges), scenarios=list(LESSON_SCENARIOS))
    assert listed == family and hash(listed) == hash(family)
    assert story_problems(example_flight_condition(), listed.bounds, listed.scenarios) == ()


@pytest.mark.parametrize("field, value, error, words", [
    ("bounds", None, ArgumentTypeError, r"^VariantFamily\(bounds=\.\.\.\) takes a StoryBounds"),
    ("bounds", (0.03, 0.15), ArgumentTypeError, r"^VariantFamily\(bounds=\.\.\.\) takes a StoryBounds"),
    ("scenarios", None, ArgumentTypeError, r"^VariantFamily\(scenarios=\.\.\.\) takes a tuple of Scenario"),
    ("scenarios", (1,), ArgumentTypeError, r"item 0 is int"),
    ("scenarios", "abc", ArgumentTypeError, r"takes a tuple of Scenario, not str"),
    ("family_id", None, VariantError, r"^the family id is None; give a string"),
    ("family_id", 1, VariantError, r"^the family id is 1; give a string"),
])
def test_a_family_checks_its_other_fields(family, field, value, error, words):
    with pytest.raises(error, match=words):
        VariantFamily(ranges=family.ranges, **{field: value})


@pytest.mark.parametrize("field, value, words", [
    ("frequency_ratio", "12", r"frequency_ratio is '12'; pass a real number \(strings are never parsed\)"),
    ("frequency_ratio", None, r"frequency_ratio is None"),
    ("frequency_ratio", True, r"frequency_ratio is True, a boolean"),
    ("frequency_ratio", float("nan"), r"frequency_ratio is nan, which is not finite"),
    ("frequency_ratio", -1, r"frequency_ratio is -1; give .* at least 0"),
    ("short_period_damping", None, r"short_period_damping is None; give \(low, high\)"),
    ("short_period_damping", 0.5, r"short_period_damping is 0.5; give \(low, high\)"),
    ("short_period_damping", (0.3, 0.4, 0.5), r"give \(low, high\)"),
    ("short_period_damping", "ab", r"give \(low, high\)"),
    ("phugoid_damping", ("0.03", 0.15), r"the low end of StoryBounds' phugoid_damping is '0.03'"),
    ("phugoid_damping", (0.03, float("inf")), r"the high end of StoryBounds' phugoid_damping is inf"),
    ("phugoid_damping", (0.15, 0.03), r"phugoid_damping is \(0.15, 0.03\), an empty range"),
])
def test_story_bounds_are_read_as_numbers(field, value, words):
    with pytest.raises(VariantError, match=words):
        StoryBounds(**{field: value})


def test_story_bounds_keep_valid_numbers_as_floats():
    bounds = StoryBounds(phugoid_damping=[0, 1], frequency_ratio=12)
    assert bounds.phugoid_damping == (0.0, 1.0) and bounds.frequency_ratio == 12.0
    assert StoryBounds() == StoryBounds((0.03, 0.15), (0.3, 0.6), 12.0)
    hash(bounds)


@pytest.mark.parametrize("kwargs, words", [
    ({"description": None}, r"^a scenario's description is None"),
    ({"changes": None}, r"the changes of scenario 'claim' are NoneType; give a mapping"),
    ({"changes": {"M_alpha": 1}}, r"changes 'M_alpha', not a sympy Symbol"),
    ({"changes": {M_alpha: "1"}}, r"the value of M_alpha in scenario 'claim' is '1'"),
    ({"changes": {M_alpha: float("nan")}}, r"the value of M_alpha in scenario 'claim' is nan"),
    ({"holds": None}, r"the holds of scenario 'claim' is None; give a function"),
])
def test_a_scenario_checks_its_fields(kwargs, words):
    fields = {"description": "claim", "changes": MappingProxyType({M_alpha: sympy.Integer(-4)}),
              "holds": lambda condition: True, **kwargs}
    with pytest.raises(VariantError, match=words):
        Scenario(**fields)


@pytest.mark.parametrize("loop", [None, 0, "1/(s+1)"])
def test_a_lesson_split_takes_an_open_loop(loop):
    with pytest.raises(NotOpenLoopError, match=r"^LessonSplit takes an OpenLoop"):
        LessonSplit("split", loop)
    with pytest.raises(VariantError, match=r"^a lesson split's name is 1"):
        LessonSplit(1, OpenLoop(num=1, den=s + 1))


@pytest.mark.parametrize("condition", [None, 0, [1, 2], "V_N", {1, 2}])
def test_a_flight_condition_is_a_mapping(condition):
    pattern = r"^the flight condition is \w+, not a mapping"
    with pytest.raises(VariantError, match=pattern):
        story_problems(condition)
    with pytest.raises(VariantError, match=pattern):
        numeric_coefficients(phugoid_polynomial(), condition)


@pytest.mark.parametrize("poly", [None, "s**2 + 1", s**2 + 1, [1, 0, 1]])
def test_numeric_coefficients_takes_a_poly(poly):
    with pytest.raises(ArgumentTypeError, match=r"^numeric_coefficients takes a Poly"):
        numeric_coefficients(poly, example_flight_condition())


@pytest.mark.parametrize("bounds, scenarios, words", [
    (None, LESSON_SCENARIOS, r"^story_problems\(bounds=\.\.\.\) takes a StoryBounds"),
    ((0.03, 0.15), LESSON_SCENARIOS, r"^story_problems\(bounds=\.\.\.\) takes a StoryBounds"),
    (StoryBounds(), None, r"^story_problems\(scenarios=\.\.\.\) takes a tuple of Scenario"),
    (StoryBounds(), ("x",), r"item 0 is str"),
])
def test_story_problems_checks_bounds_and_scenarios(bounds, scenarios, words):
    with pytest.raises(ArgumentTypeError, match=words):
        story_problems(example_flight_condition(), bounds, scenarios)


# ------------------------------------------------------------- the attempt


@pytest.mark.parametrize("attempt, words", [
    (float("nan"), "nan, not a whole number"), (float("inf"), "inf, not a whole number"),
    (None, "None, not a whole number"), ([], r"\[\], not a whole number"),
    ("abc", "'abc', not a whole number"), ("1", "'1', not a whole number"),
    (2j, r"2j, not a whole number"), (0.5, "0.5, not a whole number"), (2.0, "2.0, not a whole number"),
    (True, "True, a boolean"), (np.bool_(False), r"np.False_, a boolean"), (-1, r"-1; give"),
    (np.int64(-2), r"np.int64\(-2\); give"),
])
def test_an_attempt_is_a_count(family, attempt, words):
    pattern = rf"^the attempt is {words}.*an int from 0 up"
    with pytest.raises(VariantError, match=pattern):
        draw("ada", SECRET, family, attempt)
    with pytest.raises(VariantError, match=pattern):
        Variant(values=(("M_q", sympy.Integer(-1)),), attempt=attempt)


@pytest.mark.parametrize("attempt", [np.int64(3), np.uint8(3), sympy.Integer(3)])
def test_an_integer_attempt_of_numpy_or_sympy_draws_as_the_int(family, attempt):
    drawn = draw("ada", SECRET, family, attempt)
    assert drawn == draw("ada", SECRET, family, 3)
    assert type(drawn.attempt) is int


@pytest.mark.parametrize("values, words", [
    (None, r"^a variant's values are NoneType"),
    ((("X", 1),), r"^a variant's value \('X', 1\) is not a \(symbol name, value\) pair"),
    ((([1], 1),), r"is not a \(symbol name, value\) pair"),
    ((("M_q", 1, 2),), r"is not a \(symbol name, value\) pair"),
    (("M_q",), r"is not a \(symbol name, value\) pair"),
    ((("M_q", "-1.3"),), r"^the variant's M_q is '-1.3'; pass a real number"),
    ((("M_q", float("nan")),), r"^the variant's M_q is nan"),
])
def test_a_variant_checks_its_values(values, words):
    with pytest.raises(VariantError, match=words):
        Variant(values=values, attempt=0)


# ------------------------------------------------------------- text that is not UTF-8

LONE_SURROGATES = ["\ud800", "s12\udfff34", "ada\udc80"]


@pytest.mark.parametrize("student_id", LONE_SURROGATES)
def test_a_student_id_with_a_lone_surrogate_is_refused_by_name(family, student_id):
    pattern = r"^the student id .* is not valid text: it cannot be encoded as UTF-8"
    with pytest.raises(VariantError, match=pattern):
        variant_for(student_id, SECRET)
    with pytest.raises(VariantError, match=pattern):
        draw(student_id, SECRET, family, 0)


@pytest.mark.parametrize("secret", [text * 16 for text in LONE_SURROGATES])
def test_a_secret_with_a_lone_surrogate_is_refused_without_showing_it(family, secret):
    with pytest.raises(VariantError, match=r"^the course secret is not valid text: it cannot be "
                                           r"encoded as UTF-8 .*or as bytes") as refused:
        draw("ada", secret, family, 0)
    assert secret not in str(refused.value)


def test_a_family_id_with_a_lone_surrogate_is_refused(family):
    with pytest.raises(VariantError, match=r"^the family id 'x\\udfff' is not valid text"):
        VariantFamily(ranges=family.ranges, family_id="x\udfff")


# ------------------------------------------------------------- a grid's index and bounds


@pytest.fixture(scope="module")
def grid() -> ParameterRange:
    return ParameterRange(M_q, "-1.6", "-1.0", "0.001")


@pytest.mark.parametrize("index, words", [
    (0.5, "0.5, not a whole number"), (3.0, "3.0, not a whole number"),
    (Fraction(1, 2), r"Fraction\(1, 2\), not a whole number"), (np.float64(2), "not a whole number"),
    (np.array(1), r"array\(1\), not a whole number"), (np.array([1, 2]), "not a whole number"),
    (2j, "2j, not a whole number"), ("1", "'1', not a whole number"), (None, "None, not a whole number"),
    (float("nan"), "nan, not a whole number"), (sympy.Rational(1, 2), "1/2, not a whole number"),
    (True, "True, a boolean"), (np.bool_(True), "a boolean"),
])
def test_a_grid_value_takes_an_index_only(grid, index, words):
    with pytest.raises(VariantError, match=rf"^the index into the grid of M_q is .*{words}; give an int "
                                           r"from 0 to 600$"):
        grid.value(index)


@pytest.mark.parametrize("index", [-1, 601, np.int64(10**6)])
def test_an_index_outside_the_grid_says_what_to_give(grid, index):
    with pytest.raises(VariantError, match=r"is outside the grid of M_q \(0 \.\.\. 600\); give an int from 0 to 600"):
        grid.value(index)
    for inside, expected in ((np.int64(3), sympy.Rational(-1597, 1000)), (sympy.Integer(600), sympy.Integer(-1))):
        assert grid.value(inside) == expected and isinstance(grid.value(inside), sympy.Rational)


@pytest.mark.parametrize("low, high, step, words", [
    ("-1", "1", "9" * 5000, r"^the step of M_q is about 1\.000e\+5000, beyond the range of double precision"),
    pytest.param("-1", "1", 10**5000 - 1, r"^the step of M_q is about 1\.000e\+5000, beyond the range",
                 id="a 5000-digit int"),
    ("-1", "1e400", "1", r"^the high of M_q is about 1e\+400, beyond the range"),
    ("-1e999999999", "1", "1", r"^the low of M_q is about -1e\+999999999, beyond the range"),
    ("-1", "1", "1e-400", r"^the step of M_q is about 1e-400, beyond the range"),
    ("-1", "1", "0." + "1" * 40, r"^the step of M_q has 40 significant digits, more than 30"),
    ("-1", "1", "0." + "1" * 5000, r"^the step of M_q has 5000 significant digits"),
])
def test_range_bounds_beyond_double_precision_or_too_long_are_refused(low, high, step, words):
    with pytest.raises(VariantError, match=words):
        ParameterRange(M_q, low, high, step)


def test_a_step_of_too_many_digits_is_refused_but_trailing_zeros_are_no_digits():
    with pytest.raises(VariantError, match=r"^the step of M_q has 31 significant digits, more than 30"):
        ParameterRange(M_q, "-1", "1", "0.5" + "0" * 29 + "1")
    long = ParameterRange(M_q, "-1.6" + "0" * 40, "-1.0", "0.001" + "0" * 40)
    assert long == ParameterRange(M_q, "-1.6", "-1.0", "0.001")


@pytest.mark.parametrize("tries, words", [(2.0, "2.0, not a whole number"), ("5", "'5', not a whole number"),
                                          (None, "None, not a whole number"), (True, "True, a boolean"),
                                          (0, "0; give")])
def test_max_tries_is_a_count_read_like_the_attempt(family, tries, words):
    with pytest.raises(VariantError, match=rf"^max_tries is {words}.*a positive integer$"):
        VariantFamily(ranges=family.ranges, max_tries=tries)
    numpy_tries = VariantFamily(ranges=family.ranges, max_tries=np.int64(5))
    assert numpy_tries.max_tries == 5 and type(numpy_tries.max_tries) is int
