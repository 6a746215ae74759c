"""Encoding one answer inside the student kernel (standard library and the codec schema only)."""

from __future__ import annotations

import json
import math
import sys
from typing import Any

from rootlocus_grader.codec.bounds import Tally
from rootlocus_grader.codec.schema import DEFAULT_LIMITS, INT64, SYMBOL_NAME, SYMPY_FUNCTIONS, Limits
from rootlocus_grader.errors import LimitError

EVALUATION_DIGITS = 30
"""Digits to which a sympy number off the codec's whitelist is worked out before it is sent as
a double (so its double is correctly rounded)."""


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
    >>> import sympy
    >>> x = sympy.Symbol("x")
    >>> encode(sympy.CRootOf(x**5 - x + 1, 0))
    {'$sympy': ['Float', '-1.1673039782614187']}
    >>> encode(sympy.Union(sympy.Interval(-sympy.oo, -2), sympy.Interval(-1, 0)))
    [[{'$sympy': ['-oo']}, {'$sympy': ['Integer', '-2']}], [{'$sympy': ['Integer', '-1']}, {'$sympy': ['Integer', '0']}]]
    """
    if value is Ellipsis:
        return {"$missing": True}
    encoder = _Encoder(limits)
    try:
        result = encoder.value(value, 0)
    except LimitError as over:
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
    """Walks one answer; its sizes are counted by one :class:`~rootlocus_grader.codec.bounds.Tally`,
    the decoder's (its :class:`~rootlocus_grader.errors.LimitError` becomes ``$too_large``)."""

    def __init__(self, limits: Limits) -> None:
        self.limits = limits
        self.tally = Tally(limits)
        self.count = self.tally.count
        self.depth = self.tally.depth

    # -- scalars ---------------------------------------------------------------------------
    def integer(self, value: int) -> int:
        return self.tally.integer(int.__int__(value))  # the base value, whatever the subclass claims

    @staticmethod
    def real(value: float) -> Any:
        exact = float.__float__(value)
        if math.isfinite(exact):
            return exact
        return {"$float": "nan" if exact != exact else ("inf" if exact > 0 else "-inf")}

    def string(self, value: str) -> str:
        return self.tally.string(str.__str__(value))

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
            self.count(list.__len__(value))             # as the decoder counts a list
            return [self.value(list.__getitem__(value, i), depth + 1)
                    for i in range(list.__len__(value))]
        if isinstance(value, tuple):
            self.count(tuple.__len__(value))
            return [self.value(tuple.__getitem__(value, i), depth + 1)
                    for i in range(tuple.__len__(value))]
        if isinstance(value, dict):
            return self.mapping(value, depth)
        sympy = sys.modules.get("sympy")
        if sympy is not None and kind in (sympy.MutableDenseMatrix, sympy.ImmutableDenseMatrix):
            return self.value(value.tolist(), depth)
        if sympy is not None and isinstance(value, sympy.Set):
            return self.sympy_set(value, sympy, depth)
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
        self.tally.room(size)
        kind = array.dtype.kind
        if kind == "O":
            return self.value(array.tolist(), depth + 1) if shape else self.value(array.item(), depth)
        if kind not in "biufc":
            raise _Cannot(f"a numpy array of dtype {array.dtype.str} (use numbers)")
        self.count(size)
        if kind == "b":
            data: list[Any] = numpy.asarray(array, dtype=bool).ravel().tolist()
            dtype = "bool"
        elif kind in "iu" and not (kind == "u" and size and int(array.max()) >= INT64):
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
            number = self.evaluated(node, sympy)
            if number is not None:
                return number
            raise _Cannot(f"an expression containing {kind.__name__} (not on the codec's whitelist)")
        args = node.args
        if type(args) is not tuple:
            raise _Cannot(f"a sympy {name} with malformed arguments")
        self.count(len(args))
        return [name, [self.tree(arg, sympy, depth + 1) for arg in args]]

    @staticmethod
    def evaluated(node: Any, sympy: Any) -> list | None:
        """A sympy number off the whitelist (a root object of the course library, say) as the
        tree of its value at double precision (``EVALUATION_DIGITS`` digits worked out, so
        that an exact answer and a float one judge alike); None when it is not a number of
        sympy's own classes."""
        if not type.__dict__["__module__"].__get__(type(node)).startswith("sympy."):
            return None
        if not isinstance(node, sympy.Expr) or node.free_symbols:
            return None
        value = sympy.N(node, EVALUATION_DIGITS)
        re_part, im_part = (float(part) for part in value.as_real_imag())
        if not (math.isfinite(re_part) and math.isfinite(im_part)):
            return None
        real = ["Float", repr(re_part)]
        if im_part == 0:
            return real
        return ["Add", [real, ["Mul", [["Float", repr(im_part)], ["I"]]]]]

    def sympy_set(self, value: Any, sympy: Any, depth: int) -> list:
        """An Interval as ``[lo, hi]``, a Union of them as a list of such pairs, an empty set
        as ``[]``, a FiniteSet as the list of its elements (its order)."""
        kind = type(value)
        if kind is sympy.Interval:
            self.count(2)
            return [self.value(value.start, depth + 1), self.value(value.end, depth + 1)]
        if kind is sympy.Union:
            parts = list(value.args)
            if not all(type(part) is sympy.Interval for part in parts):
                raise _Cannot("a sympy Union of sets other than intervals")
            self.count(2 * len(parts))                # each part: a list node and its length
            return [self.sympy_set(part, sympy, depth + 1) for part in parts]
        if kind is type(sympy.S.EmptySet):
            return []
        if kind is sympy.FiniteSet:
            self.count(2 * len(value.args))
            return [self.value(item, depth + 1) for item in value.args]
        raise _Cannot(f"a sympy {kind.__name__} (use an Interval, a Union of them or a list)")

    # -- matplotlib ------------------------------------------------------------------------
    def figure(self, fig: Any, depth: int) -> Any:
        figure = sys.modules["matplotlib.figure"]
        lines_module = sys.modules.get("matplotlib.lines")
        collections = sys.modules.get("matplotlib.collections")
        axes_out = []
        all_axes = list(figure.Figure.get_axes(fig))
        self.count(len(all_axes))                     # as the decoder counts a figure
        for ax in all_axes:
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
                self.count(1)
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


__all__ = ["encode"]
