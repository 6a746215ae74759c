"""The JSON codec between an untrusted student kernel and the grader.

Two directions, one format:

* :func:`rootlocus_grader.kernel.encode.encode` runs inside the student's kernel. It turns an answer into plain JSON-able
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

The package has two modules: :mod:`~rootlocus_grader.codec.schema` (the limits, the markers,
the whitelisted node types and the decoded value types; standard library only, shared with the
encoder in :mod:`rootlocus_grader.kernel.encode`) and :mod:`~rootlocus_grader.codec.decode` (the
grader's decoder, which imports numpy and sympy on first use).

Examples
--------
>>> import numpy as np
>>> from rootlocus_grader.kernel.encode import encode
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

from rootlocus_grader.codec.decode import decode
from rootlocus_grader.codec.schema import (
    DEFAULT_LIMITS,
    MISSING,
    SYMBOL_NAME,
    SYMPY_FUNCTIONS,
    AxesData,
    FigureData,
    LineData,
    Limits,
    Missing,
    TooLarge,
    Unsupported,
)

__all__ = [
    "DEFAULT_LIMITS", "MISSING", "SYMBOL_NAME", "SYMPY_FUNCTIONS", "AxesData", "FigureData",
    "LineData", "Limits", "Missing", "TooLarge", "Unsupported", "decode",
]
