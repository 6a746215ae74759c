"""The student's self-check and the judge read answers alike: whatever ``check()`` calls "the
form looks right", the judge can read as an answer of that form, and vice versa."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rootlocus_grader.codec import decode
from rootlocus_grader.errors import PayloadError
from rootlocus_grader.judge.base import Problem, within
from rootlocus_grader.judge.registry import build
from rootlocus_grader.kernel import form_report
from rootlocus_grader.kernel.encode import encode

REFERENCES = {
    "number": 0.124,
    "complex": -1.0 + 2.0j,
    "angles": [45.0, 135.0],
    "roots": [-1.0 + 2.0j, -1.0 - 2.0j],
    "intervals": [[-math.inf, -2.0], [-1.0, 0.0]],
    "polynomial": [1.0, 3.0, 2.0],
}

reals = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(min_value=-10**30, max_value=10**30),
    st.sampled_from([10**400, -10**400, 0, 1, -2]),
)
# complex numbers either real or clearly complex (an imaginary part within the tolerance of a
# real number question is the judge's to forgive, which the self-check, knowing no tolerance,
# does not)
complexes = st.builds(lambda re, k: complex(re, k * max(1.0, abs(re))), st.floats(-1e6, 1e6),
                      st.sampled_from([0.0, 1.0, -2.5]))


@st.composite
def numpy_numbers(draw):
    value = draw(st.one_of(st.floats(-1e6, 1e6), complexes, st.integers(-1000, 1000)))
    wrap = draw(st.sampled_from(["scalar", "0-d", "1-element"]))
    array = np.asarray(value)
    return {"scalar": array[()], "0-d": array, "1-element": array.reshape(1)}[wrap]


sympy_numbers = st.one_of(
    st.builds(sympy.Integer, st.integers(-10**6, 10**6)),
    st.builds(sympy.Rational, st.integers(-1000, 1000), st.integers(1, 1000)),
    st.builds(sympy.Float, st.floats(-1e6, 1e6)),
    st.builds(lambda n: sympy.sqrt(n), st.integers(0, 1000)),
    st.builds(lambda a, b: sympy.Integer(a) + sympy.Integer(b) * sympy.I,
              st.integers(-10, 10), st.integers(1, 10)),
    st.just(sympy.pi), st.just(-sympy.oo), st.just(sympy.oo),
    st.just(sympy.Symbol("s")), st.just(sympy.Symbol("s") + 1),
)
others = st.sampled_from([True, False, None, "0.124", {"a": 1.0}, {1, 2}, ...])
scalars = st.one_of(reals, complexes, numpy_numbers(), sympy_numbers, others)
pairs = st.one_of(st.lists(scalars, min_size=0, max_size=3),
                  st.builds(lambda a, b: np.array([a, b]), st.floats(-10, 10), st.floats(-10, 10)))
values = st.one_of(
    scalars,
    st.lists(scalars, min_size=0, max_size=4),
    st.lists(pairs, min_size=0, max_size=3),
    st.builds(lambda rows: np.array(rows, dtype=float).reshape(-1, 2),
              st.lists(st.floats(-10, 10), min_size=2, max_size=6).filter(lambda v: len(v) % 2 == 0)),
    st.builds(lambda c: sympy.Poly(c, sympy.Symbol("s")),
              st.lists(st.integers(-5, 5), min_size=1, max_size=4).filter(lambda c: c[0] != 0)),
    st.builds(lambda n: np.arange(float(n)), st.integers(0, 4)),
)


PARAMS = {"": {}, "singleton": {"singleton": True}}
"""Spec options that change how an answer is read (for the kinds that have them)."""


def _params(kind: str, option: str) -> dict:
    return PARAMS[option] if kind in ("number", "complex") else {}


def _judge_reads(kind: str, value, option: str = "") -> bool:
    """True when the judge reads ``value`` as an answer of the reference's form."""
    check = build(kind, _params(kind, option))
    want = check.read_reference(REFERENCES[kind])
    try:
        got = check.read_answer(decode(encode(value)), want)
    except (Problem, PayloadError):
        return False
    if kind == "complex":
        return True
    if kind == "number":
        value = got.value
        return value.imag == 0 or within(abs(value.imag), check.atol + check.rtol * abs(value.real))
    if kind == "polynomial":
        return len(got.values) - 1 == check.form(REFERENCES[kind])["degree"]
    return check.form_of(got)["count"] == check.form(REFERENCES[kind])["count"]


def _form_says(kind: str, value, option: str = "") -> bool:
    form = build(kind, _params(kind, option)).form(REFERENCES[kind])
    return form_report(form, encode(value))[0]


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from(sorted(REFERENCES)), option=st.sampled_from(sorted(PARAMS)),
       value=values)
def test_the_self_check_and_the_judge_agree_on_the_form(kind, option, value):
    assert _form_says(kind, value, option) == _judge_reads(kind, value, option), \
        (kind, option, value, encode(value))


@pytest.mark.parametrize("value", [[[-10**400, 1], [2, 3]], [[1, 10**400], [2, 3]], [-10**400, 0]])
def test_an_interval_end_beyond_floats_is_refused_by_both(value):
    assert _form_says("intervals", value) is False
    assert _judge_reads("intervals", value) is False
    ok, words = form_report(build("intervals", {}).form(REFERENCES["intervals"]), encode(value))
    assert "beyond the range of floats" in words


ZEROS = [0, -0.0, 0j, complex(-0.0, 0.0), sympy.Integer(0), sympy.Float(0), sympy.Rational(0, 7),
         sympy.sqrt(0), np.float64(0), np.int64(0), np.float32(0), np.complex128(0), np.array(0.0),
         np.array(0j)]


@pytest.mark.parametrize("zero", ZEROS, ids=repr)
@pytest.mark.parametrize("shape", ["zero polynomial", "one leading zero", "two leading zeros",
                                   "a zero inside"])
def test_both_trim_a_polynomials_leading_zeros_in_every_encoding_of_zero(zero, shape):
    """Hypothesis found [sympy.Integer(0), 0.0, 0.0]: the self-check trimmed only a plain 0,
    so it took the list for a quadratic while the judge read the zero polynomial."""
    value = {"zero polynomial": [zero, 0.0, 0.0], "one leading zero": [zero, 1.0, 3.0, 2.0],
             "two leading zeros": [zero, zero, 1.0, 3.0, 2.0], "a zero inside": [1.0, zero, 2.0]}[shape]
    expected = shape != "zero polynomial"   # the reference is a quadratic
    assert _judge_reads("polynomial", value) is expected
    assert _form_says("polynomial", value) is expected
