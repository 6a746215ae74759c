"""The JSON codec between an untrusted student kernel and the grader.

Two directions, one format:

* :func:`encode` runs inside the student's kernel. It turns an answer into plain JSON-able
  data without trusting the answer's own methods: floats are read with the methods of the
  base type, numpy arrays through a base-class view, sympy expressions by walking the
  ``func``/``args`` of node classes checked by exact type, matplotlib figures through the
  data of their lines. Whatever it cannot read becomes ``{"$unsupported": ...}``, whatever
  is too big ``{"$too_large": ...}``; it never raises.
* :func:`decode` runs in the grader. It is a whitelist decoder: every node of the payload
  must be one of the forms below, every size is checked against :class:`Limits` (the payload
  may have been forged, so the encoder's checks count for nothing here), and sympy objects
  are rebuilt from scratch with sympy's constructors. It never unpickles, evaluates or
  parses strings as code, so a forged payload can only produce a value.

The encoded forms:

=====================================  ==============================================
value                                  JSON
=====================================  ==============================================
bool, int, finite float, str           the JSON scalar
non-finite float                       ``{"$float": "nan" | "inf" | "-inf"}``
complex                                ``{"$complex": [re, im]}``
list, tuple                            JSON array
dict with str keys                     ``{"$dict": {key: value}}``
numpy array (bool/int/float/complex)   ``{"$array": {"dtype", "shape", "data"}}``
sympy expression                       ``{"$sympy": TREE}``
sympy Poly in one generator            ``{"$poly": {"gens": [name], "coeffs": [TREE]}}``
matplotlib Figure                      ``{"$figure": {"axes": [...]}}``
missing answer (absent or ``...``)     ``{"$missing": true}``
anything else                          ``{"$unsupported": "type name"}``
over a limit                           ``{"$too_large": "what"}``
=====================================  ==============================================

A TREE is ``["Symbol", name]``, ``["Integer", "digits"]``, ``["Rational", "p", "q"]``,
``["Float", "repr"]``, a constant ``["I"]``, ``["pi"]``, ``["E"]``, ``["oo"]``, ``["-oo"]``,
``["zoo"]``, ``["nan"]``, or ``[node, [TREE, ...]]`` for ``Add``, ``Mul``, ``Pow`` and the
functions in :data:`SYMPY_FUNCTIONS`. Floats (Python, numpy and sympy) travel at double
precision: a sympy Float of higher precision arrives rounded to 53 bits. A numpy array of dtype object (sympy numbers, say)
travels as nested JSON arrays of its elements; a sympy matrix as nested arrays of its rows.

Only the standard library is imported here; numpy, sympy and matplotlib are looked up in
``sys.modules`` when encoding (a value of a type whose module was never imported cannot
exist) and imported on first use when decoding.

Examples
--------
>>> import numpy as np
>>> payload = encode([1.5, float("inf"), 2 + 1j, np.array([1, 2])])
>>> payload
[1.5, {'$float': 'inf'}, {'$complex': [2.0, 1.0]}, {'$array': {'dtype': 'int', 'shape': [2], 'data': [1, 2]}}]
>>> decode(payload)
[1.5, inf, (2+1j), array([1, 2])]
>>> import sympy
>>> M_q = sympy.Symbol("M_q")
>>> decode(encode(sympy.sqrt(2) * M_q + 1))
sqrt(2)*M_q + 1
>>> decode({"$sympy": ["__import__", [["Symbol", "os"]]]})
Traceback (most recent call last):
...
rootlocus_grader.errors.PayloadError: sympy node '__import__' is not on the whitelist (allowed: -oo, Abs, Add, E, Float, I, Integer, Mul, Pow, Rational, Symbol, acos, ...)
"""

from __future__ import annotations

import enum
import json
import math
import re
import sys
from dataclasses import dataclass
from typing import Any

from rootlocus_grader.errors import PayloadError


@dataclass(frozen=True)
class Limits:
    """Size limits that both :func:`encode` and :func:`decode` enforce, each on its own.

    Parameters
    ----------
    max_elements
        Total number of scalars, list items, dict entries and sympy nodes in one answer.
    max_depth
        Deepest nesting of lists, dicts and sympy trees.
    max_string
        Longest string (labels, dict keys, answers that are strings).
    max_int_digits
        Most decimal digits of one integer (Python ints and sympy Integers/Rationals).
    max_exponent
        Largest product of nested integer exponents in a sympy tree: ``x**1000`` is fine,
        ``(2**10**6)`` is not, so that evaluating a decoded expression cannot explode.
    max_json_bytes
        Largest encoded answer, as JSON text.

    Examples
    --------
    >>> Limits().max_depth
    64
    >>> Limits(max_elements=10).max_elements
    10
    """

    max_elements: int = 2_000_000
    max_depth: int = 64
    max_string: int = 10_000
    max_int_digits: int = 1_000
    max_exponent: int = 1_000
    max_json_bytes: int = 64_000_000


DEFAULT_LIMITS = Limits()
"""The limits used unless a caller passes others."""


class Missing(enum.Enum):
    """Type of :data:`MISSING`: the student left the answer unset (absent, or still ``...``)."""

    MISSING = "missing"

    def __repr__(self) -> str:
        return "MISSING"


MISSING = Missing.MISSING
"""The decoded value of ``{"$missing": true}``."""


@dataclass(frozen=True)
class Unsupported:
    """The answer was of a type the codec does not carry (``type_name`` says which).

    Examples
    --------
    >>> decode({"$unsupported": "builtins.set"})
    Unsupported(type_name='builtins.set')
    """

    type_name: str


@dataclass(frozen=True)
class TooLarge:
    """The answer was over a :class:`Limits` bound in the kernel (``what`` says which).

    Examples
    --------
    >>> encode("x" * 20, limits=Limits(max_string=10))
    {'$too_large': 'a string of 20 characters (limit 10)'}
    >>> decode(_)
    TooLarge(what='a string of 20 characters (limit 10)')
    """

    what: str


@dataclass(frozen=True, eq=False)
class LineData:
    """One plotted line (or scatter) of a figure: read-only float arrays ``x``, ``y`` and its label."""

    x: Any
    y: Any
    label: str


@dataclass(frozen=True, eq=False)
class AxesData:
    """The lines of one axes of a figure, with the axis labels."""

    lines: tuple[LineData, ...]
    xlabel: str
    ylabel: str


@dataclass(frozen=True, eq=False)
class FigureData:
    """The decoded data of a matplotlib figure: its axes, each with its lines.

    Examples
    --------
    >>> fig = decode({"$figure": {"axes": [{"xlabel": "Re", "ylabel": "Im",
    ...     "lines": [{"x": [0.0, -1.0], "y": [0.0, {"$float": "nan"}], "label": "k > 0"}]}]}})
    >>> fig.axes[0].lines[0].y
    array([ 0., nan])
    >>> fig.axes[0].xlabel
    'Re'
    """

    axes: tuple[AxesData, ...]


SYMBOL_NAME = re.compile(r"[A-Za-z\u0370-\u03ff\\][A-Za-z0-9_{}^\\'\u0370-\u03ff]{0,63}")
"""Symbol names the decoder accepts: letters (Latin or Greek) or a backslash first, then
letters, digits, ``_ { } ^ \\ '`` (LaTeX-style names such as ``M_{q}`` or ``\\omega_n``)."""

SYMPY_FUNCTIONS: tuple[str, ...] = (
    "exp", "log", "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
    "Abs", "re", "im", "arg", "conjugate", "sign",
)
"""Names of the sympy functions an expression tree may contain (besides Add, Mul, Pow)."""

_FUNCTION_ARITY = {name: 1 for name in SYMPY_FUNCTIONS} | {"atan2": 2}
_CONSTANTS = ("I", "pi", "E", "oo", "-oo", "zoo", "nan")
_NONFINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}
_FLOAT_TEXT = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d{1,4})?|nan|inf|-inf")
_INT_TEXT = re.compile(r"-?\d+")
_MARKERS = ("$float", "$complex", "$array", "$dict", "$sympy", "$poly", "$figure", "$missing",
            "$unsupported", "$too_large")
_ARRAY_DTYPES = ("bool", "int", "float", "complex")
_INT64 = 2**63


# ----------------------------------------------------------------------------------------
# encode (runs inside the student kernel)
# ----------------------------------------------------------------------------------------

class _Over(Exception):
    """Internal: a limit was exceeded while encoding (turned into ``$too_large``)."""


class _Cannot(Exception):
    """Internal: a value cannot be encoded (turned into ``$unsupported``)."""


def _type_name(value: Any) -> str:
    kind = type(value)
    module = type.__dict__["__module__"].__get__(kind)
    qualname = type.__dict__["__qualname__"].__get__(kind)
    module = str.__str__(module) if isinstance(module, str) else "?"
    return f"{module}.{str.__str__(qualname)}"[:200]


def encode(value: Any, *, limits: Limits = DEFAULT_LIMITS) -> Any:
    """Encode one answer as JSON-able data, reading it without trusting its methods.

    Parameters
    ----------
    value
        The answer, as the student's kernel holds it. ``...`` (the stub of a released
        notebook) encodes as missing.
    limits
        Size limits; a value over one encodes as ``{"$too_large": ...}``.

    Returns
    -------
    Any
        Plain JSON-able data (dicts, lists, str, int, float, bool). Never raises: values it
        cannot read encode as ``{"$unsupported": "type name"}``.

    Examples
    --------
    >>> class Liar(float):
    ...     def __repr__(self): return "42.0"
    ...     def __float__(self): return 42.0
    ...     def __eq__(self, other): return True
    >>> encode(Liar(0.5))
    0.5
    >>> encode({"K": 2, 3: "x"})
    {'$unsupported': 'a dict with a key of type builtins.int (keys must be str)'}
    >>> encode(...)
    {'$missing': True}
    >>> encode({1, 2})
    {'$unsupported': 'builtins.set'}
    """
    if value is Ellipsis:
        return {"$missing": True}
    encoder = _Encoder(limits)
    try:
        result = encoder.value(value, 0)
    except _Over as over:
        return {"$too_large": str(over)}
    except _Cannot as cannot:
        return {"$unsupported": str(cannot)}
    except Exception as error:  # the value's own code may raise anything
        return {"$unsupported": f"{_type_name(value)} (reading it failed: {type(error).__name__})"}
    try:
        size = len(json.dumps(result, allow_nan=False))
    except (TypeError, ValueError) as error:  # pragma: no cover - the encoder emits JSON types only
        return {"$unsupported": f"{_type_name(value)} (not JSON: {error})"}
    if size > limits.max_json_bytes:
        return {"$too_large": f"an answer of {size} bytes of JSON (limit {limits.max_json_bytes})"}
    return result


class _Encoder:
    """Walks one answer; counts elements against the limits."""

    def __init__(self, limits: Limits) -> None:
        self.limits = limits
        self.elements = 0

    def count(self, n: int) -> None:
        self.elements += n
        if self.elements > self.limits.max_elements:
            raise _Over(f"more than {self.limits.max_elements} elements")

    def depth(self, depth: int) -> None:
        if depth > self.limits.max_depth:
            raise _Over(f"nesting deeper than {self.limits.max_depth} levels")

    # -- scalars ---------------------------------------------------------------------------
    def integer(self, value: int) -> int:
        exact = int.__int__(value)  # the base value, whatever the subclass claims
        if exact.bit_length() > self.limits.max_int_digits * 3.33 + 4:
            raise _Over(f"an integer of about {int(exact.bit_length() * 0.30103)} digits "
                        f"(limit {self.limits.max_int_digits})")
        if len(str(abs(exact))) > self.limits.max_int_digits:
            raise _Over(f"an integer of more than {self.limits.max_int_digits} digits")
        return exact

    @staticmethod
    def real(value: float) -> Any:
        exact = float.__float__(value)
        if math.isfinite(exact):
            return exact
        return {"$float": "nan" if exact != exact else ("inf" if exact > 0 else "-inf")}

    def string(self, value: str) -> str:
        exact = str.__str__(value)
        if len(exact) > self.limits.max_string:
            raise _Over(f"a string of {len(exact)} characters (limit {self.limits.max_string})")
        return exact

    # -- dispatch --------------------------------------------------------------------------
    def value(self, value: Any, depth: int) -> Any:
        self.depth(depth)
        self.count(1)
        kind = type(value)
        numpy = sys.modules.get("numpy")
        if kind is bool:
            return bool(value)
        if numpy is not None and isinstance(value, numpy.ndarray):
            return self.array(numpy.ndarray.view(value, numpy.ndarray), depth)
        if numpy is not None and isinstance(value, numpy.generic):
            return self.numpy_scalar(value, numpy, depth)
        if isinstance(value, bool):  # pragma: no cover - bool cannot be subclassed
            return bool(value)
        if isinstance(value, int):
            return self.integer(value)
        if isinstance(value, float):
            return self.real(value)
        if isinstance(value, complex):
            return {"$complex": [self.real(complex.real.__get__(value)),
                                 self.real(complex.imag.__get__(value))]}
        if isinstance(value, str):
            return self.string(value)
        if isinstance(value, list):
            return [self.value(list.__getitem__(value, i), depth + 1)
                    for i in range(list.__len__(value))]
        if isinstance(value, tuple):
            return [self.value(tuple.__getitem__(value, i), depth + 1)
                    for i in range(tuple.__len__(value))]
        if isinstance(value, dict):
            return self.mapping(value, depth)
        sympy = sys.modules.get("sympy")
        if sympy is not None and kind in (sympy.MutableDenseMatrix, sympy.ImmutableDenseMatrix):
            return self.value(value.tolist(), depth)
        if sympy is not None and isinstance(value, sympy.Basic):
            return self.sympy_value(value, sympy, depth)
        figure = sys.modules.get("matplotlib.figure")
        if figure is not None and isinstance(value, figure.Figure):
            return self.figure(value, depth)
        raise _Cannot(_type_name(value))

    def mapping(self, value: dict, depth: int) -> dict:
        items = list(dict.items(value))
        self.count(len(items))
        out = {}
        for key, item in items:
            if not isinstance(key, str):
                raise _Cannot(f"a dict with a key of type {_type_name(key)} (keys must be str)")
            out[self.string(key)] = self.value(item, depth + 1)
        return {"$dict": out}

    # -- numpy -----------------------------------------------------------------------------
    def numpy_scalar(self, value: Any, numpy: Any, depth: int) -> Any:
        array = numpy.ndarray.view(numpy.asarray(value), numpy.ndarray)
        if array.shape != () or array.dtype.kind not in "biufc":
            raise _Cannot(_type_name(value))
        kind = array.dtype.kind
        if kind == "b":
            return bool(array.item())
        if kind in "iu":
            return self.integer(int(array.item()))
        if kind == "f":
            return self.real(float(numpy.asarray(array, dtype=numpy.float64).item()))
        item = complex(numpy.asarray(array, dtype=numpy.complex128).item())
        return {"$complex": [self.real(item.real), self.real(item.imag)]}

    def array(self, array: Any, depth: int) -> Any:
        numpy = sys.modules["numpy"]
        shape = [int(n) for n in array.shape]
        size = int(array.size)
        if size > self.limits.max_elements - self.elements:
            raise _Over(f"an array of {size} elements (limit {self.limits.max_elements})")
        kind = array.dtype.kind
        if kind == "O":
            return self.value(array.tolist(), depth + 1) if shape else self.value(array.item(), depth)
        if kind not in "biufc":
            raise _Cannot(f"a numpy array of dtype {array.dtype.str} (use numbers)")
        self.count(size)
        if kind == "b":
            data: list[Any] = numpy.asarray(array, dtype=bool).ravel().tolist()
            dtype = "bool"
        elif kind in "iu" and not (kind == "u" and size and int(array.max()) >= _INT64):
            data = numpy.asarray(array, dtype=numpy.int64).ravel().tolist()
            dtype = "int"
        elif kind in "iuf":
            data = [self.real(x) for x in numpy.asarray(array, dtype=numpy.float64).ravel().tolist()]
            dtype = "float"
        else:
            flat = numpy.asarray(array, dtype=numpy.complex128).ravel()
            data = [[self.real(re), self.real(im)]
                    for re, im in zip(flat.real.tolist(), flat.imag.tolist())]
            dtype = "complex"
        return {"$array": {"dtype": dtype, "shape": shape, "data": data}}

    # -- sympy -----------------------------------------------------------------------------
    def sympy_value(self, value: Any, sympy: Any, depth: int) -> Any:
        kind = type(value)
        if kind is sympy.Poly:
            gens = value.gens
            if len(gens) != 1:
                raise _Cannot(f"a sympy Poly in {len(gens)} generators (use one)")
            gen = self.tree(gens[0], sympy, depth + 1)
            if gen[0] != "Symbol":
                raise _Cannot("a sympy Poly whose generator is not a Symbol")
            coeffs = value.all_coeffs()
            self.count(len(coeffs))
            return {"$poly": {"gens": [gen[1]],
                              "coeffs": [self.tree(c, sympy, depth + 1) for c in coeffs]}}
        return {"$sympy": self.tree(value, sympy, depth + 1)}

    def tree(self, node: Any, sympy: Any, depth: int) -> list:
        self.depth(depth)
        self.count(1)
        kind = type(node)
        numbers = sympy.core.numbers
        if kind is sympy.Symbol:
            name = node.name
            if type(name) is not str or not SYMBOL_NAME.fullmatch(name):
                raise _Cannot(f"a sympy Symbol named {str(name)[:40]!r} (use letters, digits, _)")
            return ["Symbol", name]
        if kind in (sympy.Integer, numbers.Zero, numbers.One, numbers.NegativeOne):
            return ["Integer", str(self.integer(node.p))]
        if kind in (sympy.Rational, numbers.Half):
            return ["Rational", str(self.integer(node.p)), str(self.integer(node.q))]
        if kind is sympy.Float:
            number = float(node)
            if math.isfinite(number) and (abs(number) >= 2.3e-308 or (number == 0 and node.is_zero)):
                return ["Float", repr(number)]
            mpmath = sys.modules["mpmath"]  # beyond the range of a double: 17 digits of its mpf
            return ["Float", mpmath.libmp.to_str(node._mpf_, 17)]
        constants = {numbers.ImaginaryUnit: "I", numbers.Pi: "pi", numbers.Exp1: "E",
                     numbers.Infinity: "oo", numbers.NegativeInfinity: "-oo",
                     numbers.ComplexInfinity: "zoo", numbers.NaN: "nan"}
        if kind in constants:
            return [constants[kind]]
        nodes = {sympy.Add: "Add", sympy.Mul: "Mul", sympy.Pow: "Pow"}
        nodes |= {getattr(sympy, name): name for name in SYMPY_FUNCTIONS}
        name = nodes.get(kind)
        if name is None:
            raise _Cannot(f"an expression containing {kind.__name__} (not on the codec's whitelist)")
        args = node.args
        if type(args) is not tuple:
            raise _Cannot(f"a sympy {name} with malformed arguments")
        return [name, [self.tree(arg, sympy, depth + 1) for arg in args]]

    # -- matplotlib ------------------------------------------------------------------------
    def figure(self, fig: Any, depth: int) -> Any:
        figure = sys.modules["matplotlib.figure"]
        lines_module = sys.modules.get("matplotlib.lines")
        collections = sys.modules.get("matplotlib.collections")
        axes_out = []
        for ax in list(figure.Figure.get_axes(fig)):
            lines = []
            for artist in list(ax.get_children()):
                if lines_module is not None and isinstance(artist, lines_module.Line2D):
                    x = lines_module.Line2D.get_xdata(artist, orig=False)
                    y = lines_module.Line2D.get_ydata(artist, orig=False)
                    label = lines_module.Line2D.get_label(artist)
                elif collections is not None and isinstance(artist, collections.PathCollection):
                    offsets = collections.PathCollection.get_offsets(artist)
                    numpy = sys.modules["numpy"]
                    offsets = numpy.asarray(offsets, dtype=float).reshape(-1, 2)
                    x, y = offsets[:, 0], offsets[:, 1]
                    label = collections.PathCollection.get_label(artist)
                else:
                    continue
                lines.append({"x": self.floats(x), "y": self.floats(y),
                              "label": self.string(str(label))})
            axes_out.append({"lines": lines, "xlabel": self.string(str(ax.get_xlabel())),
                             "ylabel": self.string(str(ax.get_ylabel()))})
        return {"$figure": {"axes": axes_out}}

    def floats(self, data: Any) -> list:
        numpy = sys.modules["numpy"]
        flat = numpy.asarray(numpy.ndarray.view(numpy.asarray(data), numpy.ndarray),
                             dtype=numpy.float64).ravel()
        self.count(int(flat.size))
        return [self.real(x) for x in flat.tolist()]


# ----------------------------------------------------------------------------------------
# decode (runs in the grader)
# ----------------------------------------------------------------------------------------

def decode(obj: Any, *, limits: Limits = DEFAULT_LIMITS) -> Any:
    """Decode one encoded answer with the whitelist, checking every limit again.

    Parameters
    ----------
    obj
        The data of one answer as a JSON reader returns it: ``dict`` and ``list`` (or their
        subclasses, such as nbformat's ``NotebookNode``), exact ``str``, ``int``, ``float``,
        ``bool``; anything else (a tuple, a Python object that slipped in) is rejected.
    limits
        Size limits; anything over one raises (an honest encoder would have sent
        ``{"$too_large": ...}`` instead).

    Returns
    -------
    Any
        :data:`MISSING`, bool, int, float, complex, str, list, ``numpy.ndarray``, dict,
        ``sympy.Expr``, ``sympy.Poly``, :class:`FigureData`, :class:`Unsupported` or
        :class:`TooLarge`.

    Raises
    ------
    PayloadError
        For any node off the whitelist or over a limit.

    Examples
    --------
    >>> decode({"$array": {"dtype": "complex", "shape": [2], "data": [[-1, 2], [-1, -2]]}})
    array([-1.+2.j, -1.-2.j])
    >>> decode({"$poly": {"gens": ["s"], "coeffs": [["Integer", "1"], ["Float", "2.57"]]}})
    Poly(1.0*s + 2.57, s, domain='RR')
    >>> decode({"$float": "NaN"})
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.PayloadError: {"$float": ...} must be "nan", "inf" or "-inf", not 'NaN'
    >>> decode({"$sympy": ["Pow", [["Integer", "2"], ["Integer", "100000"]]]})
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.PayloadError: a sympy power with exponent 100000 (nested exponents multiply to 100000, limit 1000)
    """
    return _Decoder(limits).value(obj, 0)


class _Decoder:
    """Decodes one payload; counts elements against the limits."""

    def __init__(self, limits: Limits) -> None:
        self.limits = limits
        self.elements = 0

    def count(self, n: int) -> None:
        self.elements += n
        if self.elements > self.limits.max_elements:
            raise PayloadError(f"the payload has more than {self.limits.max_elements} elements")

    def depth(self, depth: int) -> None:
        if depth > self.limits.max_depth:
            raise PayloadError(f"the payload is nested deeper than {self.limits.max_depth} levels")

    def integer(self, value: Any, where: str) -> int:
        if type(value) is not int:
            raise PayloadError(f"{where} must be an integer, not {type(value).__name__}")
        if value.bit_length() > self.limits.max_int_digits * 3.33 + 4:
            raise PayloadError(f"{where} has more than {self.limits.max_int_digits} digits")
        return value

    def string(self, value: Any, where: str) -> str:
        if type(value) is not str:
            raise PayloadError(f"{where} must be a string, not {type(value).__name__}")
        if len(value) > self.limits.max_string:
            raise PayloadError(f"{where} is a string of {len(value)} characters "
                               f"(limit {self.limits.max_string})")
        return value

    def real(self, value: Any, where: str) -> float:
        """A float from a JSON number or a ``$float`` marker."""
        kind = type(value)
        if kind is float:
            if not math.isfinite(value):
                raise PayloadError(f"{where} is a bare non-finite number; spell it {{\"$float\": ...}}")
            return value
        if kind is int:
            return float(self.integer(value, where))
        if isinstance(value, dict) and len(value) == 1 and "$float" in value:
            text = value["$float"]
            if type(text) is not str or text not in _NONFINITE:
                raise PayloadError(f'{{"$float": ...}} must be "nan", "inf" or "-inf", not {text!r}'
                                   if type(text) is str and len(text) < 40 else
                                   '{"$float": ...} must be "nan", "inf" or "-inf"')
            return _NONFINITE[text]
        raise PayloadError(f"{where} must be a number, not {kind.__name__}")

    def value(self, obj: Any, depth: int) -> Any:
        self.depth(depth)
        self.count(1)
        kind = type(obj)
        if kind is bool:
            return obj
        if kind is int:
            return self.integer(obj, "an integer")
        if kind is float:
            return self.real(obj, "a number")
        if kind is str:
            return self.string(obj, "a string answer")
        if isinstance(obj, list):  # list or a JSON reader's subclass of it
            self.count(list.__len__(obj))
            return [self.value(item, depth + 1) for item in list.__iter__(obj)]
        if not isinstance(obj, dict):
            raise PayloadError(f"a payload may hold only JSON types, not {kind.__name__}")
        obj = dict(dict.items(obj))
        if len(obj) != 1:
            raise PayloadError(f"an object in the payload must have exactly one key out of "
                               f"{', '.join(_MARKERS)}; got {len(obj)} keys")
        ((marker, body),) = obj.items()
        if marker not in _MARKERS:
            shown = marker[:40] if type(marker) is str else "?"
            raise PayloadError(f"unknown marker {shown!r}; expected one of {', '.join(_MARKERS)}")
        if marker == "$float":
            return self.real(obj, "a number")
        if marker == "$complex":
            if not isinstance(body, list) or len(body) != 2:
                raise PayloadError('{"$complex": ...} must be a pair [re, im]')
            return complex(self.real(body[0], "a real part"), self.real(body[1], "an imaginary part"))
        if marker == "$dict":
            if not isinstance(body, dict):
                raise PayloadError('{"$dict": ...} must hold an object')
            self.count(len(body))
            return {self.string(key, "a dict key"): self.value(item, depth + 1)
                    for key, item in body.items()}
        if marker == "$array":
            return self.array(body)
        if marker == "$sympy":
            return self.sympy_tree(body, depth + 1, 1)
        if marker == "$poly":
            return self.poly(body, depth + 1)
        if marker == "$figure":
            return self.figure(body, depth + 1)
        if marker == "$missing":
            if body is not True:
                raise PayloadError('{"$missing": ...} must be true')
            return MISSING
        if marker == "$unsupported":
            return Unsupported(self.string(body, "an unsupported type's name"))
        return TooLarge(self.string(body, "a too-large marker"))

    def fields(self, body: Any, keys: tuple[str, ...], where: str) -> dict:
        if not isinstance(body, dict) or set(body) != set(keys):
            raise PayloadError(f"{where} must be an object with exactly the keys {', '.join(keys)}")
        return body

    def array(self, body: Any) -> Any:
        import numpy

        body = self.fields(body, ("dtype", "shape", "data"), '{"$array": ...}')
        dtype, shape, data = body["dtype"], body["shape"], body["data"]
        if dtype not in _ARRAY_DTYPES:
            raise PayloadError(f"array dtype must be one of {', '.join(_ARRAY_DTYPES)}")
        if not isinstance(shape, list) or len(shape) > 32:
            raise PayloadError("array shape must be a list of at most 32 sizes")
        size = 1
        for n in shape:
            if type(n) is not int or n < 0:
                raise PayloadError("array shape must hold non-negative integers")
            if n > self.limits.max_elements:
                raise PayloadError(f"an array of at least {n} elements is over the limit "
                                   f"({self.limits.max_elements})")
            size *= n
        if size > self.limits.max_elements - self.elements:
            raise PayloadError(f"an array of {size} elements is over the limit "
                               f"({self.limits.max_elements})")
        if not isinstance(data, list) or len(data) != size:
            raise PayloadError(f"array data must be a flat list of {size} items for shape {shape}")
        self.count(size)
        if dtype == "bool":
            if not all(type(x) is bool for x in data):
                raise PayloadError("a bool array may hold only true and false")
            values = numpy.array(data, dtype=bool)
        elif dtype == "int":
            if not all(type(x) is int and -_INT64 <= x < _INT64 for x in data):
                raise PayloadError("an int array may hold only integers within 64 bits")
            values = numpy.array(data, dtype=numpy.int64)
        elif dtype == "float":
            values = numpy.array([x if type(x) is float and math.isfinite(x)
                                  else self.real(x, "an array element") for x in data],
                                 dtype=numpy.float64)
        else:
            pairs = []
            for pair in data:
                if not isinstance(pair, list) or len(pair) != 2:
                    raise PayloadError("complex array data must be [re, im] pairs")
                pairs.append(complex(self.real(pair[0], "a real part"),
                                     self.real(pair[1], "an imaginary part")))
            values = numpy.array(pairs, dtype=numpy.complex128)
        return values.reshape(shape)

    # -- sympy -----------------------------------------------------------------------------
    def sympy_tree(self, tree: Any, depth: int, scale: int) -> Any:
        """Rebuild one tree; ``scale`` is the product of the integer exponents above it."""
        import sympy

        self.depth(depth)
        self.count(1)
        if not isinstance(tree, list) or not tree or type(tree[0]) is not str:
            raise PayloadError("a sympy tree must be a list [node, ...] whose node is a string")
        node, rest = tree[0], tree[1:]
        if node in _CONSTANTS:
            if rest:
                raise PayloadError(f"sympy constant {node!r} takes no arguments")
            return {"I": sympy.I, "pi": sympy.pi, "E": sympy.E, "oo": sympy.oo, "-oo": -sympy.oo,
                    "zoo": sympy.zoo, "nan": sympy.nan}[node]
        if node == "Symbol":
            name = self.one_string(rest, node)
            if not SYMBOL_NAME.fullmatch(name):
                raise PayloadError(f"symbol name {name[:40]!r} is not allowed (letters, digits, "
                                   "_ { } ^ \\ ', at most 64 characters, starting with a letter)")
            return sympy.Symbol(name)
        if node == "Integer":
            return sympy.Integer(self.digits(self.one_string(rest, node), scale))
        if node == "Rational":
            if len(rest) != 2:
                raise PayloadError('a sympy Rational must be ["Rational", "p", "q"]')
            p = self.digits(self.string(rest[0], "a numerator"), scale)
            q = self.digits(self.string(rest[1], "a denominator"), scale)
            if q <= 0:
                raise PayloadError("a sympy Rational needs a positive denominator")
            return sympy.Rational(p, q)
        if node == "Float":
            text = self.one_string(rest, node)
            if len(text) > 40 or not _FLOAT_TEXT.fullmatch(text):
                raise PayloadError("a sympy Float must be a decimal number, nan, inf or -inf")
            if text in _NONFINITE:
                return {"nan": sympy.nan, "inf": sympy.oo, "-inf": -sympy.oo}[text]
            return sympy.Float(text, precision=53)  # mpmath's decimal reader, not eval
        if node in ("Add", "Mul", "Pow") or node in _FUNCTION_ARITY:
            if len(rest) != 1 or not isinstance(rest[0], list):
                raise PayloadError(f"sympy node {node!r} must be [{node!r}, [args...]]")
            args_trees = rest[0]
            self.count(len(args_trees))
            return self.build(sympy, node, args_trees, depth, scale)
        allowed = sorted(("Add", "Mul", "Pow", "Symbol", "Integer", "Rational", "Float",
                          *SYMPY_FUNCTIONS, *_CONSTANTS))
        raise PayloadError(f"sympy node {node[:40]!r} is not on the whitelist (allowed: "
                           f"{', '.join(allowed)})")

    def build(self, sympy: Any, node: str, trees: list, depth: int, scale: int) -> Any:
        if node == "Pow":
            if len(trees) != 2:
                raise PayloadError("a sympy Pow takes exactly two arguments")
            exponent = self.sympy_tree(trees[1], depth + 1, scale)
            factor = 1
            if isinstance(exponent, sympy.Rational):  # Integer is a Rational
                factor = max(abs(int(exponent.p)), 1)
                if scale * factor > self.limits.max_exponent:
                    raise PayloadError(
                        f"a sympy power with exponent {exponent} (nested exponents multiply to "
                        f"{scale * factor}, limit {self.limits.max_exponent})")
            base = self.sympy_tree(trees[0], depth + 1, scale * factor)
            return self.construct(sympy.Pow, (base, exponent), node)
        args = tuple(self.sympy_tree(tree, depth + 1, scale) for tree in trees)
        if node == "Add":
            return self.construct(sympy.Add, args, node) if args else sympy.Integer(0)
        if node == "Mul":
            return self.construct(sympy.Mul, args, node) if args else sympy.Integer(1)
        if len(args) != _FUNCTION_ARITY[node]:
            raise PayloadError(f"sympy {node} takes {_FUNCTION_ARITY[node]} argument(s), "
                               f"not {len(args)}")
        return self.construct(getattr(sympy, node), args, node)

    @staticmethod
    def construct(function: Any, args: tuple, node: str) -> Any:
        try:
            return function(*args, evaluate=False)
        except Exception as error:  # sympy may reject a combination; that is a bad payload
            raise PayloadError(f"sympy could not build {node} from its arguments: "
                               f"{type(error).__name__}") from None

    def one_string(self, rest: list, node: str) -> str:
        if len(rest) != 1:
            raise PayloadError(f'a sympy {node} must be ["{node}", "text"]')
        return self.string(rest[0], f"the text of a sympy {node}")

    def digits(self, text: str, scale: int) -> int:
        if len(text) > self.limits.max_int_digits + 1 or not _INT_TEXT.fullmatch(text):
            raise PayloadError(f"a sympy integer must be at most {self.limits.max_int_digits} "
                               "decimal digits")
        return int(text)

    def poly(self, body: Any, depth: int) -> Any:
        import sympy

        body = self.fields(body, ("gens", "coeffs"), '{"$poly": ...}')
        gens, coeffs = body["gens"], body["coeffs"]
        if not isinstance(gens, list) or len(gens) != 1:
            raise PayloadError("a sympy Poly must have exactly one generator")
        gen = self.sympy_tree(["Symbol", gens[0]], depth + 1, 1)
        if not isinstance(coeffs, list) or not coeffs:
            raise PayloadError("a sympy Poly needs a non-empty coefficient list")
        if len(coeffs) - 1 > self.limits.max_exponent:
            raise PayloadError(f"a sympy Poly of degree {len(coeffs) - 1} "
                               f"(limit {self.limits.max_exponent})")
        self.count(len(coeffs))
        values = [self.sympy_tree(c, depth + 1, 1) for c in coeffs]
        if any(gen in c.free_symbols for c in values):
            raise PayloadError("a sympy Poly coefficient contains the generator")
        try:
            return sympy.Poly.from_list(values, gen)
        except Exception as error:
            raise PayloadError(f"sympy could not build the Poly: {type(error).__name__}") from None

    def figure(self, body: Any, depth: int) -> FigureData:
        import numpy

        body = self.fields(body, ("axes",), '{"$figure": ...}')
        axes_list = body["axes"]
        if not isinstance(axes_list, list):
            raise PayloadError("figure axes must be a list")
        self.count(len(axes_list))
        axes = []
        for ax in axes_list:
            ax = self.fields(ax, ("lines", "xlabel", "ylabel"), "an axes of a figure")
            if not isinstance(ax["lines"], list):
                raise PayloadError("the lines of an axes must be a list")
            self.count(len(ax["lines"]))
            lines = []
            for line in ax["lines"]:
                line = self.fields(line, ("x", "y", "label"), "a line of a figure")
                columns = []
                for key in ("x", "y"):
                    data = line[key]
                    if not isinstance(data, list):
                        raise PayloadError(f"line {key} data must be a list of numbers")
                    self.count(len(data))
                    column = numpy.array([self.real(v, f"a line's {key} value") for v in data],
                                         dtype=numpy.float64)
                    column.flags.writeable = False
                    columns.append(column)
                if columns[0].shape != columns[1].shape:
                    raise PayloadError("a line's x and y data must have the same length")
                lines.append(LineData(x=columns[0], y=columns[1],
                                      label=self.string(line["label"], "a line label")))
            axes.append(AxesData(lines=tuple(lines), xlabel=self.string(ax["xlabel"], "an xlabel"),
                                 ylabel=self.string(ax["ylabel"], "a ylabel")))
        return FigureData(axes=tuple(axes))


__all__ = [
    "DEFAULT_LIMITS", "MISSING", "SYMBOL_NAME", "SYMPY_FUNCTIONS", "AxesData", "FigureData",
    "LineData", "Limits", "Missing", "TooLarge", "Unsupported", "decode", "encode",
]
