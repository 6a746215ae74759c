"""Per-student variants of the flight condition: reproducible, different, and on story."""

from __future__ import annotations

import numpy as np
import pytest
import sympy

from rootlocus.aircraft import (D_V, M_alpha, M_q, V_N, characteristic_polynomial, example_flight_condition,
                                longitudinal_matrix)
from rootlocus.errors import VariantError, VariantFamilyTooTightError
from rootlocus.modes import longitudinal_modes
from rootlocus.variants import (LESSON_SCENARIOS, ParameterRange, StoryBounds, Variant, VariantFamily,
                                decimal_text, default_family, draw, lesson_splits, split_signature,
                                story_problems, variant_for)

SECRET = "course secret of the test suite, 2026"
IDS = [f"s{number:07d}" for number in range(100)]


@pytest.fixture(scope="module")
def class_variants() -> dict[str, Variant]:
    return {student: variant_for(student, SECRET) for student in IDS}


def test_the_nominal_condition_keeps_the_story_it_defines():
    assert story_problems(example_flight_condition()) == ()
    lon = longitudinal_modes(characteristic_polynomial(longitudinal_matrix().subs(example_flight_condition())))
    bounds = StoryBounds()
    assert bounds.phugoid_damping[0] < lon.phugoid.damping_ratio < bounds.phugoid_damping[1]
    assert bounds.short_period_damping[0] < lon.short_period.damping_ratio < bounds.short_period_damping[1]


def test_the_nominal_condition_lies_inside_every_default_range():
    nominal = example_flight_condition()
    for grid in default_family().ranges:
        assert grid.low <= nominal[grid.symbol] <= grid.high


def test_draws_are_reproducible_from_id_and_secret():
    assert variant_for("s0000042", SECRET) == variant_for("s0000042", SECRET)
    assert variant_for("s0000042", SECRET.encode()) == variant_for("s0000042", SECRET)


def test_the_secret_changes_the_draws():
    other = "another course secret, 2026 edition"
    changed = sum(variant_for(student, SECRET) != variant_for(student, other) for student in IDS[:20])
    assert changed == 20


def test_different_ids_give_different_variants(class_variants):
    distinct = {variant.values for variant in class_variants.values()}
    assert len(distinct) == len(IDS)


def test_values_spread_over_each_range(class_variants):
    for grid in default_family().ranges:
        values = [variant.value(grid.symbol.name) for variant in class_variants.values()]
        assert all(grid.low <= v <= grid.high for v in values)
        width = grid.high - grid.low
        assert min(values) < grid.low + width / 4 and max(values) > grid.high - width / 4


def test_every_draw_of_a_class_of_100_keeps_the_story(class_variants):
    bounds = StoryBounds()
    for student, variant in class_variants.items():
        assert story_problems(variant.condition()) == (), student
        # the modes once more, independently: eigenvalues of the numeric 4x4 matrix
        F = np.array(longitudinal_matrix().subs(variant.condition()).evalf().tolist(), dtype=float)
        eigenvalues = np.linalg.eigvals(F)
        assert np.all(np.abs(eigenvalues.imag) > 0) and np.all(eigenvalues.real < 0), student
        slow, fast = sorted({(round(abs(e), 9), round(-e.real / abs(e), 9)) for e in eigenvalues})
        assert bounds.phugoid_damping[0] <= slow[1] <= bounds.phugoid_damping[1]
        assert bounds.short_period_damping[0] <= fast[1] <= bounds.short_period_damping[1]
        assert fast[0] / slow[0] >= bounds.frequency_ratio


def test_a_changed_locus_shape_is_named():
    from rootlocus import OpenLoop, s
    nominal, _ = split_signature(OpenLoop(num=s + 3, den=s * (s + 1)))
    other, _ = split_signature(OpenLoop(num=s + 3, den=s**2 + s + 5))
    assert nominal.breakaways != other.breakaways and nominal.real_poles == 2 and other.real_poles == 0


def test_the_nominal_splits_are_not_degenerate():
    nominal = example_flight_condition()
    for split in lesson_splits():
        assert split_signature(split.numeric(nominal))[1] == (), split.name


def test_values_are_exact_short_decimals(class_variants):
    variant = class_variants[IDS[0]]
    for name, value in variant.values:
        assert isinstance(value, sympy.Rational)
        text = variant.decimal(name)
        assert sympy.Rational(text) == value and len(text) <= 8


def test_condition_replaces_only_the_varied_symbols(class_variants):
    variant = class_variants[IDS[1]]
    condition, nominal = variant.condition(), example_flight_condition()
    varied = {name for name, _ in variant.values}
    assert set(condition) == set(nominal)
    for symbol, value in nominal.items():
        if symbol.name not in varied:
            assert condition[symbol] == value
    with pytest.raises(TypeError):
        condition[V_N] = 1  # type: ignore[index]


def test_the_story_rejects_conditions_that_break_it():
    nominal = dict(example_flight_condition())
    assert any("short period" in p for p in story_problems({**nominal, M_q: sympy.Integer(-4)}))
    statically_unstable = story_problems({**nominal, M_alpha: sympy.Integer(1)})
    assert statically_unstable != ()
    tight = StoryBounds(phugoid_damping=(0.2, 0.3))
    assert any("phugoid" in p for p in story_problems(nominal, tight))


def test_the_scenarios_hold_at_the_nominal_condition_and_can_fail():
    nominal = example_flight_condition()
    for scenario in LESSON_SCENARIOS:
        assert scenario.holds({**nominal, **scenario.changes}), scenario.description
    overdamped = LESSON_SCENARIOS[2]
    assert not overdamped.holds({**nominal, D_V: sympy.Rational(1, 100)})


def test_a_degenerate_split_is_named():
    from rootlocus import OpenLoop, s
    _, problems = split_signature(OpenLoop(num=s + 2, den=(s + 2) * (s + 5)))
    assert any("share the root -2" in p for p in problems)
    _, problems = split_signature(OpenLoop(num=1, den=(s + 1) ** 2))
    assert problems == ("two poles lie within 1e-6 (relative) of each other",)


def test_the_rejection_loop_is_bounded_and_says_why():
    impossible = VariantFamily(ranges=(ParameterRange(M_q, "-4", "-3.5", "0.1"),), max_tries=7)
    with pytest.raises(VariantFamilyTooTightError, match=r"none of 7 draws for student 's0000001' kept .* locus changes shape"):
        variant_for("s0000001", SECRET, impossible)


def test_candidates_differ_from_attempt_to_attempt():
    family = default_family()
    assert len({draw("x1", SECRET, family, attempt).values for attempt in range(10)}) == 10


@pytest.mark.parametrize("secret, message", [
    ("short", "fewer than 16"),
    (12345678901234567890, "give a str or bytes"),
])
def test_bad_secrets_are_refused(secret, message):
    with pytest.raises(VariantError, match=message):
        variant_for("s1", secret)


@pytest.mark.parametrize("student", ["", "   ", None, 7])
def test_bad_student_ids_are_refused(student):
    with pytest.raises(VariantError, match="student id"):
        variant_for(student, SECRET)


@pytest.mark.parametrize("args, message", [
    (("-1.0", "-1.6", "0.001"), "empty"),
    (("-1.6", "-1.0", "0"), "positive step"),
    (("-1.6", "-1.0", "0.07"), "whole steps"),
    (("-1.6", "abc", "0.1"), "not a decimal"),
    (("-1.6", "inf", "0.1"), "finite"),
    ((-1.6, "-1.0", "0.1"), "decimal string"),
])
def test_bad_ranges_are_refused(args, message):
    with pytest.raises(VariantError, match=message):
        ParameterRange(M_q, *args)


def test_bad_families_are_refused():
    grid = ParameterRange(M_q, "-1.6", "-1.0", "0.001")
    with pytest.raises(VariantError, match="more than once"):
        VariantFamily(ranges=(grid, grid))
    with pytest.raises(VariantError, match="not a symbol of the flight condition"):
        VariantFamily(ranges=(ParameterRange(sympy.Symbol("Z"), "1", "2", "1"),))
    with pytest.raises(VariantError, match="max_tries"):
        VariantFamily(ranges=(grid,), max_tries=0)


def test_decimal_text_refuses_non_terminating_values():
    assert decimal_text(sympy.Rational(-8, 5)) == "-1.6"
    with pytest.raises(VariantError, match="no finite decimal"):
        decimal_text(sympy.Rational(1, 3))
