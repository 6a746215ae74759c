"""The codec: round trips of honest answers, and forged payloads that must fail fast."""

from __future__ import annotations

import importlib
import json
import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import sympy  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

from rootlocus_grader.codec import (  # noqa: E402
    MISSING,
    FigureData,
    Limits,
    TooLarge,
    Unsupported,
    decode,
)
from rootlocus_grader.errors import LimitError, PayloadError  # noqa: E402
from rootlocus_grader.kernel.encode import encode  # noqa: E402


def round_trip(value):
    """Encode, pass through JSON text (as the kernel's display message does), decode."""
    return decode(json.loads(json.dumps(encode(value), allow_nan=False)))


# -- honest values -------------------------------------------------------------------------

finite = st.floats(allow_nan=False, allow_infinity=False)
scalars = st.one_of(st.booleans(), st.integers(-10**30, 10**30), st.floats(), st.text(max_size=30),
                    st.complex_numbers())
nested = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.text(max_size=8), inner, max_size=4)), max_leaves=20)


def same(a, b) -> bool:
    """Equality that treats nan as equal to nan and keeps types apart (1 vs 1.0 vs True)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return (math.isnan(a) and math.isnan(b)) or a == b
    if isinstance(a, complex):
        return same(a.real, b.real) and same(a.imag, b.imag)
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return a == b


@given(nested)
def test_plain_values_round_trip(value):
    assert same(round_trip(value), value)


@given(st.tuples(st.integers(), finite))
def test_tuples_travel_as_lists(value):
    assert round_trip(value) == list(value)


@given(hnp.arrays(st.sampled_from([np.float64, np.float32, np.int64, np.int32, np.uint8, np.bool_,
                                   np.complex128]),
                  hnp.array_shapes(min_dims=0, max_dims=3, max_side=4)))
def test_arrays_round_trip(array):
    decoded = round_trip(array)
    assert isinstance(decoded, np.ndarray)
    assert decoded.shape == array.shape
    assert decoded.dtype.kind == {"u": "i"}.get(array.dtype.kind, array.dtype.kind)
    np.testing.assert_array_equal(decoded, array.astype(decoded.dtype))


def test_numpy_scalars_become_python_scalars():
    assert round_trip(np.float32(0.5)) == 0.5
    assert type(round_trip(np.int16(-3))) is int
    assert round_trip(np.complex64(1 - 2j)) == 1 - 2j
    assert round_trip(np.bool_(True)) is True


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_array_subclasses_are_read_as_base_arrays():
    matrix = np.matrix([[1.0, 2.0], [3.0, 4.0]])
    decoded = round_trip(matrix)
    assert type(decoded) is np.ndarray
    np.testing.assert_array_equal(decoded, np.asarray(matrix))


def test_object_arrays_travel_as_nested_lists():
    roots = np.array([sympy.Integer(-2), sympy.sqrt(3) * sympy.I], dtype=object)
    assert round_trip(roots) == [sympy.Integer(-2), sympy.sqrt(3) * sympy.I]


s, M_q, M_alpha, L_alpha, V_N, D_V, g, L_V = sympy.symbols(
    "s M_q M_alpha L_alpha V_N D_V g L_V")
# Coefficients of the longitudinal characteristic polynomial, written out as the lecture does
LECTURE_EXPRESSIONS = [
    D_V + L_alpha / V_N - M_q,
    g * L_V / V_N - M_alpha - M_q * L_alpha / V_N + D_V * (L_alpha / V_N - M_q),
    s**2 + D_V * s + g * L_V / V_N,
    s**2 + (L_alpha / V_N - M_q) * s - (M_alpha + M_q * L_alpha / V_N),
    L_alpha / (2 * V_N) + sympy.sqrt((L_alpha / (2 * V_N))**2 + M_alpha),
    sympy.sqrt(g * L_V / V_N) * sympy.I,
    2 * sympy.pi / sympy.sqrt(g * L_V / V_N),
    sympy.Float(0.0678) * 2 * sympy.Float(0.124) * s + sympy.Rational(1, 3),
    sympy.exp(-sympy.Rational(1, 2) * s) * sympy.cos(sympy.atan2(M_q, M_alpha)) + sympy.E,
    sympy.Abs(M_q) + sympy.log(V_N) - sympy.oo,
]


@pytest.mark.parametrize("expr", LECTURE_EXPRESSIONS, ids=str)
def test_lecture_expressions_round_trip_exactly(expr):
    decoded = round_trip(expr)
    assert decoded == expr
    assert sympy.srepr(decoded) == sympy.srepr(expr)


symbols_st = st.sampled_from([s, M_q, M_alpha, L_alpha, V_N])
atoms = st.one_of(symbols_st, st.integers(-50, 50).map(sympy.Integer),
                  st.tuples(st.integers(-20, 20), st.integers(1, 20)).map(lambda t: sympy.Rational(*t)),
                  finite.filter(lambda x: abs(x) < 1e12).map(sympy.Float),
                  st.sampled_from([sympy.pi, sympy.I, sympy.E]))
expressions = st.recursive(atoms, lambda inner: st.one_of(
    st.tuples(inner, inner).map(lambda t: t[0] + t[1]),
    st.tuples(inner, inner).map(lambda t: t[0] * t[1]),
    st.tuples(inner, st.integers(-4, 4)).map(lambda t: t[0] ** t[1]),
    inner.map(sympy.sqrt), inner.map(sympy.sin)), max_leaves=12)


@settings(deadline=None)
@given(expressions)
def test_sympy_expressions_round_trip(expr):
    decoded = round_trip(expr)
    assert decoded == expr


@settings(deadline=None)
@given(st.lists(st.integers(-9, 9).map(sympy.Integer) | st.sampled_from([M_q, sympy.Rational(1, 2)]),
                min_size=1, max_size=6))
def test_polys_round_trip(coeffs):
    if coeffs[0] == 0:
        coeffs[0] = sympy.Integer(1)
    poly = sympy.Poly.from_list(coeffs, s)
    decoded = round_trip(poly)
    assert isinstance(decoded, sympy.Poly)
    assert decoded.gens == (s,)
    assert decoded.all_coeffs() == poly.all_coeffs()


def test_sympy_matrices_travel_as_nested_lists():
    matrix = sympy.Matrix([[M_q, 1], [0, -D_V]])
    assert round_trip(matrix) == [[M_q, 1], [0, -D_V]]


def test_figures_travel_as_line_data():
    fig, ax = plt.subplots()
    try:
        ax.plot([0.0, -1.0, -2.0], [0.0, 1.0, np.nan], label="k > 0")
        ax.scatter([-3.0], [0.5])
        ax.set_xlabel("Re s")
        decoded = round_trip(fig)
    finally:
        plt.close(fig)
    assert isinstance(decoded, FigureData)
    (axes,) = decoded.axes
    assert axes.xlabel == "Re s" and axes.ylabel == ""
    line, scatter = axes.lines
    np.testing.assert_array_equal(line.x, [0.0, -1.0, -2.0])
    np.testing.assert_array_equal(line.y, [0.0, 1.0, np.nan])
    assert line.label == "k > 0"
    np.testing.assert_array_equal(scatter.x, [-3.0])
    assert not line.x.flags.writeable


# -- values that lie about themselves ---------------------------------------------------------

class LyingFloat(float):
    def __float__(self):
        return 1.0

    def __repr__(self):
        return "1.0"

    def __eq__(self, other):
        return True

    __hash__ = float.__hash__


class LyingList(list):
    def __iter__(self):
        return iter([1, 2, 3])

    def __len__(self):
        return 3


class LyingArray(np.ndarray):
    def __array__(self, *args, **kwargs):
        return np.zeros(self.shape)

    def tolist(self):
        return [0.0] * self.size


class Exploding:
    @property
    def __class__(self):
        raise RuntimeError("boom")


def test_a_float_subclass_encodes_as_its_true_value():
    assert round_trip(LyingFloat(0.25)) == 0.25
    assert round_trip(LyingFloat(float("nan"))) != round_trip(LyingFloat(float("nan")))


def test_a_list_subclass_encodes_its_true_items():
    assert round_trip(LyingList([7.0])) == [7.0]


def test_an_array_subclass_encodes_its_true_data():
    array = np.array([1.5, 2.5]).view(LyingArray)
    np.testing.assert_array_equal(round_trip(array), [1.5, 2.5])


def test_unsupported_values_are_named_never_raised():
    assert round_trip({1, 2}) == Unsupported("builtins.set")
    assert round_trip(None) == Unsupported("builtins.NoneType")
    assert isinstance(round_trip(Exploding()), Unsupported)
    f = sympy.Function("f")
    assert isinstance(round_trip(f(s)), Unsupported)
    assert isinstance(round_trip(sympy.Dummy("x")), Unsupported)
    assert round_trip(...) is MISSING


def test_over_limit_values_encode_as_too_large():
    assert isinstance(round_trip(np.zeros(11)), np.ndarray)
    assert encode(np.zeros(11), limits=Limits(max_elements=10)) == {
        "$too_large": "an array of 11 elements (limit 10)"}
    assert isinstance(decode(encode(10**2000)), TooLarge)
    nested: list = []
    for _ in range(100):
        nested = [nested]
    assert isinstance(round_trip(nested), TooLarge)
    cyclic: list = []
    cyclic.append(cyclic)
    assert isinstance(round_trip(cyclic), TooLarge)
    assert isinstance(decode(encode(list(range(100)), limits=Limits(max_json_bytes=50))), TooLarge)


# -- forged payloads --------------------------------------------------------------------------

FORGED = {
    "unknown node": {"$sympy": ["Function", [["Symbol", "x"]]]},
    "import node": {"$sympy": ["__import__", [["Symbol", "os"]]]},
    "import symbol": {"$sympy": ["Symbol", "__import__('os')"]},
    "empty symbol": {"$sympy": ["Symbol", ""]},
    "huge exponent": {"$sympy": ["Pow", [["Integer", "10"], ["Integer", "1000000000"]]]},
    "nested exponents": {"$sympy": ["Pow", [["Pow", [["Integer", "10"], ["Integer", "100"]]],
                                            ["Integer", "100"]]]},
    "huge integer": {"$sympy": ["Integer", "9" * 5000]},
    "integer as float": {"$sympy": ["Integer", "1e5"]},
    "zero denominator": {"$sympy": ["Rational", "1", "0"]},
    "wrong arity": {"$sympy": ["sin", [["Integer", "1"], ["Integer", "2"]]]},
    "float code": {"$sympy": ["Float", "__import__('os').system('true')"]},
    "nan misspelt": {"$float": "NaN"},
    "nan with space": {"$float": "nan "},
    "bare nan": float("nan"),
    "unknown marker": {"$pickle": "gASVAAAA"},
    "plain object": {"a": 1},
    "two markers": {"$float": "nan", "$complex": [1, 2]},
    "missing false": {"$missing": False},
    "complex triple": {"$complex": [1, 2, 3]},
    "array too short": {"$array": {"dtype": "float", "shape": [3], "data": [1.0]}},
    "array object dtype": {"$array": {"dtype": "object", "shape": [1], "data": [1]}},
    "array negative shape": {"$array": {"dtype": "int", "shape": [-1], "data": []}},
    "array int overflow": {"$array": {"dtype": "int", "shape": [1], "data": [2**70]}},
    "array string data": {"$array": {"dtype": "float", "shape": [1], "data": ["1.0"]}},
    "poly two gens": {"$poly": {"gens": ["s", "x"], "coeffs": [["Integer", "1"]]}},
    "poly gen in coeff": {"$poly": {"gens": ["s"], "coeffs": [["Symbol", "s"]]}},
    "figure extra key": {"$figure": {"axes": [], "code": "x"}},
    "figure ragged": {"$figure": {"axes": [{"lines": [{"x": [1.0], "y": [], "label": ""}],
                                            "xlabel": "", "ylabel": ""}]}},
    "dict pretending to be a number": {"$dict": {"$float": 1.0}, "value": 3},
    "python object": object(),
    "python tuple": (1, 2),
    "unsupported not a string": {"$unsupported": ["x"]},
}


@pytest.mark.parametrize("payload", FORGED.values(), ids=FORGED.keys())
def test_forged_payloads_raise_payload_error(payload):
    with pytest.raises(PayloadError):
        decode(payload)


def test_deep_payloads_fail_fast():
    deep: object = 1
    for _ in range(10**4):
        deep = [deep]
    tree: object = ["Symbol", "x"]
    for _ in range(10**4):
        tree = ["sin", [tree]]
    for payload in (deep, {"$sympy": tree}):
        with pytest.raises(PayloadError, match="deeper"):
            decode(payload)


def test_huge_arrays_fail_fast():
    data = [0.0] * 10**7
    with pytest.raises(LimitError, match=r"an array of \d+ elements \(limit 2000000\)"):
        decode({"$array": {"dtype": "float", "shape": [10**7], "data": data}})
    with pytest.raises(LimitError, match=r"an array of \d+ elements \(limit 2000000\)"):
        decode({"$array": {"dtype": "float", "shape": [10**4, 10**4, 10**4], "data": []}})
    with pytest.raises(PayloadError, match="elements"):
        decode(data)


def test_decoder_limits_are_its_own():
    payload = encode(list(range(50)))
    assert decode(payload) == list(range(50))
    with pytest.raises(PayloadError):
        decode(payload, limits=Limits(max_elements=20))


def test_exponents_within_the_limit_are_kept_unevaluated():
    big = decode({"$sympy": ["Pow", [["Integer", "10"], ["Integer", "1000"]]]})
    assert isinstance(big, sympy.Pow) and big.exp == 1000


# -- one count of sizes, both ways ------------------------------------------------------------

LIMIT_CASES = {
    "elements": (list(range(11)), Limits(max_elements=10), "more than 10 elements"),
    "array": (np.zeros(11), Limits(max_elements=10), "an array of 11 elements (limit 10)"),
    "depth": ([[[[1.0]]]], Limits(max_depth=2), "nesting deeper than 2 levels"),
    "string": ("x" * 11, Limits(max_string=10), "a string of 11 characters (limit 10)"),
    "integer": (10**5, Limits(max_int_digits=5), "an integer of more than 5 digits"),
    "sympy integer": (sympy.Integer(10**5) * s, Limits(max_int_digits=5),
                      "an integer of more than 5 digits"),
}


@pytest.mark.parametrize("value, limits, message", LIMIT_CASES.values(), ids=LIMIT_CASES.keys())
def test_encoder_and_decoder_refuse_each_limit_with_the_same_message(value, limits, message):
    assert encode(value, limits=limits) == {"$too_large": message}
    with pytest.raises(LimitError) as refused:
        decode(encode(value), limits=limits)
    assert str(refused.value) == message


def test_values_just_under_the_limits_pass_both_ways():
    limits = Limits(max_elements=19, max_depth=3, max_string=10, max_int_digits=5)
    for value in (list(range(9)), [[[1.0]]], "x" * 10, 99_999, -99_999):     # a list of 9: 19
        assert decode(encode(value, limits=limits), limits=limits) == value
    assert decode(encode(np.zeros(18), limits=limits), limits=limits).shape == (18,)


@pytest.mark.parametrize("value", [
    list(range(40)), [[1.0, 2.0]] * 10, {"a": [1, 2], "b": 3.0}, np.arange(30.0),
    s**2 + 2 * M_q * s + 1, sympy.Poly([1, 2, 3], s),
    sympy.Union(sympy.Interval(-sympy.oo, -2), sympy.Interval(-1, 0)), sympy.FiniteSet(1, 2, 3),
])
def test_the_encoder_never_counts_less_than_the_decoder(value):
    """An answer the encoder sends within a limit never fails that limit in the decoder."""
    decoder = importlib.import_module("rootlocus_grader.codec.decode")._Decoder(Limits())
    decoder.value(encode(value), 0)
    encoder = importlib.import_module("rootlocus_grader.kernel.encode")._Encoder(Limits())
    encoder.value(value, 0)
    assert encoder.tally.elements >= decoder.tally.elements > 0
