"""The Laplace variable shared by every module of the library.

Examples
--------
>>> from rootlocus import s
>>> s
s
>>> (s**2 + 1).subs(s, 2)
5
"""

from __future__ import annotations

import sympy

#: The Laplace variable, a plain sympy Symbol named ``s``.
s: sympy.Symbol = sympy.Symbol("s")

__all__ = ["s"]
