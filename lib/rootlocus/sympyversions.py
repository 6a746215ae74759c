"""The sympy versions the library's few uses of sympy's internals were checked against.

Two shortcuts rely on what sympy does not promise to keep: building a ``CRootOf`` as its private
``CRootOf._new`` does (:mod:`rootlocus.exactroots`), and recognising a Poly that sympy's
constructor would build as is, by its domain, its private order of generators and the precision
of its floats (:func:`rootlocus.openloop.as_polynomial`). Each is taken only with a sympy of
:data:`TESTED_SYMPY`; with any other the public path is taken, slower and with the same results.

Examples
--------
>>> is_tested_sympy("1.14.0"), is_tested_sympy("1.15.0rc1"), is_tested_sympy("nonsense")
(True, False, False)
"""

from __future__ import annotations

TESTED_SYMPY: tuple[tuple[int, int], tuple[int, int]] = ((1, 12), (1, 14))
"""The first and last (major, minor) versions of sympy the shortcuts were tested with."""


def is_tested_sympy(version: str) -> bool:
    """True when ``version`` is within :data:`TESTED_SYMPY` (inclusive)."""
    parts = version.split(".")
    try:
        key = (int(parts[0]), int("".join(ch for ch in parts[1] if ch.isdigit()) or "0"))
    except (IndexError, ValueError):
        return False
    low, high = TESTED_SYMPY
    return low <= key <= high


__all__ = ["TESTED_SYMPY", "is_tested_sympy"]
