"""Decoding one answer's payload in the grader: a bounded whitelist decoder."""

from __future__ import annotations

import math
from typing import Any

from rootlocus_grader.codec.bounds import Tally
from rootlocus_grader.codec.schema import (
    ARRAY_DTYPES,
    CONSTANTS,
    DEFAULT_LIMITS,
    FLOAT_TEXT,
    FUNCTION_ARITY,
    INT64,
    INT_TEXT,
    MARKERS,
    MISSING,
    NONFINITE,
    SYMBOL_NAME,
    SYMPY_FUNCTIONS,
    AxesData,
    FigureData,
    LineData,
    Limits,
    TooLarge,
    Unsupported,
)
from rootlocus_grader.errors import PayloadError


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
    """Decodes one payload; its sizes are counted by one :class:`~rootlocus_grader.codec.bounds.Tally`
    (raising :class:`~rootlocus_grader.errors.LimitError`, a ``PayloadError``)."""

    def __init__(self, limits: Limits) -> None:
        self.limits = limits
        self.tally = Tally(limits)
        self.count = self.tally.count
        self.depth = self.tally.depth

    def integer(self, value: Any, where: str) -> int:
        if type(value) is not int:
            raise PayloadError(f"{where} must be an integer, not {type(value).__name__}")
        return self.tally.integer(value)

    def string(self, value: Any, where: str) -> str:
        if type(value) is not str:
            raise PayloadError(f"{where} must be a string, not {type(value).__name__}")
        return self.tally.string(value)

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
            if type(text) is not str or text not in NONFINITE:
                raise PayloadError(f'{{"$float": ...}} must be "nan", "inf" or "-inf", not {text!r}'
                                   if type(text) is str and len(text) < 40 else
                                   '{"$float": ...} must be "nan", "inf" or "-inf"')
            return NONFINITE[text]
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
            items = list(list.__iter__(obj))
            self.count(len(items))
            if items and all(type(item) is float for item in items):   # a list of numbers:
                self.depth(depth + 1)                                     # counted, checked and
                self.count(len(items))                                    # kept in one pass
                if all(map(math.isfinite, items)):
                    return items
            return [self.value(item, depth + 1) for item in items]
        if not isinstance(obj, dict):
            raise PayloadError(f"a payload may hold only JSON types, not {kind.__name__}")
        obj = dict(dict.items(obj))
        if len(obj) != 1:
            raise PayloadError(f"an object in the payload must have exactly one key out of "
                               f"{', '.join(MARKERS)}; got {len(obj)} keys")
        ((marker, body),) = obj.items()
        if marker not in MARKERS:
            shown = marker[:40] if type(marker) is str else "?"
            raise PayloadError(f"unknown marker {shown!r}; expected one of {', '.join(MARKERS)}")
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
        if dtype not in ARRAY_DTYPES:
            raise PayloadError(f"array dtype must be one of {', '.join(ARRAY_DTYPES)}")
        if not isinstance(shape, list) or len(shape) > 32:
            raise PayloadError("array shape must be a list of at most 32 sizes")
        size = 1
        for n in shape:
            if type(n) is not int or n < 0:
                raise PayloadError("array shape must hold non-negative integers")
            self.tally.room(n)            # each size bounded, so the product stays small
            size *= n
        self.tally.room(size)
        if not isinstance(data, list) or len(data) != size:
            raise PayloadError(f"array data must be a flat list of {size} items for shape {shape}")
        self.count(size)
        if dtype == "bool":
            if not all(type(x) is bool for x in data):
                raise PayloadError("a bool array may hold only true and false")
            values = numpy.array(data, dtype=bool)
        elif dtype == "int":
            if not all(type(x) is int and -INT64 <= x < INT64 for x in data):
                raise PayloadError("an int array may hold only integers within 64 bits")
            values = numpy.array(data, dtype=numpy.int64)
        elif dtype == "float":
            values = self.floats(numpy, data, "an array element")
        else:
            pairs = []
            for pair in data:
                if not isinstance(pair, list) or len(pair) != 2:
                    raise PayloadError("complex array data must be [re, im] pairs")
                pairs.append(complex(self.real(pair[0], "a real part"),
                                     self.real(pair[1], "an imaginary part")))
            values = numpy.array(pairs, dtype=numpy.complex128)
        return values.reshape(shape)

    def floats(self, numpy: Any, data: list, where: str) -> Any:
        """A float64 array of a list of JSON numbers and ``$float`` markers, in one numpy pass
        when every item is a finite float (the usual case), item by item otherwise."""
        if all(type(x) is float for x in data):
            values = numpy.array(data, dtype=numpy.float64)
            if numpy.isfinite(values).all():
                return values
        return numpy.array([x if type(x) is float and math.isfinite(x) else self.real(x, where)
                            for x in data], dtype=numpy.float64)

    # -- sympy -----------------------------------------------------------------------------
    def sympy_tree(self, tree: Any, depth: int, scale: int) -> Any:
        """Rebuild one tree; ``scale`` is the product of the integer exponents above it."""
        import sympy

        self.depth(depth)
        self.count(1)
        if not isinstance(tree, list) or not tree or type(tree[0]) is not str:
            raise PayloadError("a sympy tree must be a list [node, ...] whose node is a string")
        node, rest = tree[0], tree[1:]
        if node in CONSTANTS:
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
            if len(text) > 40 or not FLOAT_TEXT.fullmatch(text):
                raise PayloadError("a sympy Float must be a decimal number, nan, inf or -inf")
            if text in NONFINITE:
                return {"nan": sympy.nan, "inf": sympy.oo, "-inf": -sympy.oo}[text]
            return sympy.Float(text, precision=53)  # mpmath's decimal reader, not eval
        if node in ("Add", "Mul", "Pow") or node in FUNCTION_ARITY:
            if len(rest) != 1 or not isinstance(rest[0], list):
                raise PayloadError(f"sympy node {node!r} must be [{node!r}, [args...]]")
            args_trees = rest[0]
            self.count(len(args_trees))
            return self.build(sympy, node, args_trees, depth, scale)
        allowed = sorted(("Add", "Mul", "Pow", "Symbol", "Integer", "Rational", "Float",
                          *SYMPY_FUNCTIONS, *CONSTANTS))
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
        if len(args) != FUNCTION_ARITY[node]:
            raise PayloadError(f"sympy {node} takes {FUNCTION_ARITY[node]} argument(s), "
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
        self.tally.digits(text)
        if not INT_TEXT.fullmatch(text):
            raise PayloadError("a sympy integer must be written in decimal digits")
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
        symbolic = any(c.free_symbols for c in values)
        try:  # symbolic coefficients: sympy's EX domain, whose construction costs no search
            return sympy.Poly.from_list(values, gen, domain=sympy.EX if symbolic else None)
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
                    column = self.floats(numpy, data, f"a line's {key} value")
                    column.flags.writeable = False
                    columns.append(column)
                if columns[0].shape != columns[1].shape:
                    raise PayloadError("a line's x and y data must have the same length")
                lines.append(LineData(x=columns[0], y=columns[1],
                                      label=self.string(line["label"], "a line label")))
            axes.append(AxesData(lines=tuple(lines), xlabel=self.string(ax["xlabel"], "an xlabel"),
                                 ylabel=self.string(ax["ylabel"], "a ylabel")))
        return FigureData(axes=tuple(axes))


__all__ = ["decode"]
