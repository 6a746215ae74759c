"""The wire format shared by the encoder (in the student kernel) and the decoder (in the grader).

Standard library only: the kernel side imports it.
"""

from __future__ import annotations

import enum
import math
import re
from dataclasses import dataclass
from typing import Any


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
    >>> Unsupported("builtins.set")
    Unsupported(type_name='builtins.set')
    """

    type_name: str


@dataclass(frozen=True)
class TooLarge:
    """The answer was over a :class:`Limits` bound in the kernel (``what`` says which).

    Examples
    --------
    >>> TooLarge("a string of 20 characters (limit 10)")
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
    >>> from rootlocus_grader.codec import decode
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

FUNCTION_ARITY = {name: 1 for name in SYMPY_FUNCTIONS} | {"atan2": 2}
CONSTANTS = ("I", "pi", "E", "oo", "-oo", "zoo", "nan")
NONFINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}
FLOAT_TEXT = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d{1,4})?|nan|inf|-inf")
INT_TEXT = re.compile(r"-?\d+")
MARKERS = ("$float", "$complex", "$array", "$dict", "$sympy", "$poly", "$figure", "$missing",
            "$unsupported", "$too_large")
ARRAY_DTYPES = ("bool", "int", "float", "complex")
INT64 = 2**63


__all__ = [
    "ARRAY_DTYPES", "CONSTANTS", "DEFAULT_LIMITS", "FLOAT_TEXT", "FUNCTION_ARITY", "INT64",
    "INT_TEXT", "MARKERS", "MISSING", "NONFINITE", "SYMBOL_NAME", "SYMPY_FUNCTIONS", "AxesData",
    "FigureData", "LineData", "Limits", "Missing", "TooLarge", "Unsupported",
]
