"""Reading decoded answers into numbers: one reading of every honest form, NaN-safe, overflow-safe.

Wherever a number is asked, a Python number, a numpy 0-d array (or numpy scalar, which decodes
as one) and a sympy number (an expression without symbols, evaluated in the limited check
server) are read alike. Integers too large for a float (the codec admits 1000 digits) are read
as not finite, never as an exception; so are floats beyond the double range.
A value of the wrong form raises :class:`~rootlocus_grader.judge.base.Problem`.

Examples
--------
>>> scalar(3, "a number"), scalar(np.array(2.5), "a number")
((3+0j), (2.5+0j))
>>> scalar(10**400, "a number")
(nan+0j)
>>> vector([1, 2j, np.array(3.0)], "roots").tolist()
[(1+0j), 2j, (3+0j)]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from rootlocus_grader.codec.schema import FigureData, Missing, TooLarge, Unsupported
from rootlocus_grader.judge.base import Problem
from rootlocus_grader.judge.limited import run_limited

SYMPY_TIMEOUT = 5.0
"""Seconds allowed for evaluating the symbolic numbers of one answer (within the judge's own
limit, when it runs in the check server's child)."""


def marker_problem(value: Any) -> str | None:
    """The words for a missing, unsupported or too large answer, else None."""
    if isinstance(value, Missing):
        return "no answer was given (the variable is missing or still `...`)"
    if isinstance(value, Unsupported):
        return f"the answer is a {value.type_name}, which the grader cannot read"
    if isinstance(value, TooLarge):
        return f"the answer is too large to grade ({value.what})"
    return None


def describe(value: Any) -> str:
    """A short phrase for the type (and size) of a decoded value."""
    import sympy

    if isinstance(value, bool):
        return f"the boolean {value}"
    if isinstance(value, (int, float)):
        return "a real number"
    if isinstance(value, complex):
        return "a complex number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return f"a list of {len(value)} item{'' if len(value) == 1 else 's'}"
    if isinstance(value, dict):
        return "a dict"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    if isinstance(value, sympy.Poly):
        return "a sympy Poly"
    if isinstance(value, sympy.Basic):
        return "a sympy expression"
    if isinstance(value, FigureData):
        return "a figure"
    return f"a value of type {type(value).__name__}"


def wrong_type(value: Any, wanted: str) -> Problem:
    """The problem of a value of the wrong type."""
    return Problem(marker_problem(value) or f"the answer is {describe(value)}, but this "
                   f"question wants {wanted}")


def real_of_int(value: int) -> float:
    """A Python int as a float; beyond the double range, NaN (never OverflowError, and never a
    value that could match anything, an infinite interval end included).

    Examples
    --------
    >>> real_of_int(-10**400), real_of_int(7)
    (nan, 7.0)
    """
    try:
        return float(value)
    except OverflowError:
        return math.nan


def plain_number(value: Any) -> complex | None:
    """A Python or numpy number (not bool) as a complex, else None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return complex(real_of_int(value))
    if isinstance(value, (float, complex)):
        return complex(value)
    if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iufc":
        return complex(value.item())
    return None


def is_sympy_number(value: Any) -> bool:
    """True for a sympy expression (not a Poly) without free symbols."""
    import sympy

    return (isinstance(value, sympy.Expr) and not isinstance(value, sympy.Poly)
            and not value.free_symbols)


def is_scalar(value: Any) -> bool:
    """True for anything :func:`scalar` reads without looking at its value (a plain number, a
    0-d numeric array, a sympy number)."""
    return plain_number(value) is not None or is_sympy_number(value)


def numbers_task(values: Sequence[Any]) -> list[list[float]]:
    """Task ``numbers`` (runs in a limited child): each sympy number as ``[re, im]`` (NaN parts
    beyond the double range); TypeError for a value without a numerical value."""
    out = []
    for value in values:
        number = value.evalf(30)
        re_part, im_part = number.as_real_imag()
        parts = []
        for part in (re_part, im_part):
            try:
                parts.append(float(part))
            except OverflowError:
                parts.append(math.nan)
            except (TypeError, ValueError):
                raise TypeError(f"{str(value)[:60]} has no numerical value") from None
        out.append(parts)
    return out


def sympy_numbers(values: Sequence[Any], wanted: str) -> list[complex]:
    """Evaluate sympy numbers (no free symbols) in the limited check server."""
    for value in values:
        names = sorted(str(x) for x in value.free_symbols)
        if names:
            shown = ", ".join(names[:5]) + (" ..." if len(names) > 5 else "")
            raise Problem(f"the answer is a sympy expression in {shown}, but this "
                          f"question wants {wanted}; substitute numbers for the symbols")
    if not values:
        return []
    outcome, result = run_limited("numbers", (list(values),), SYMPY_TIMEOUT)
    if outcome == "timeout":
        raise Problem(f"the answer's symbolic value could not be evaluated within "
                      f"{SYMPY_TIMEOUT:g} s")
    if outcome == "error":
        raise Problem(f"the answer's symbolic value could not be evaluated to a number ({result})")
    return [complex(re, im) for re, im in result]


def unwrapped(value: Any) -> Any:
    """The element of a one-element list or 1-d array, else the value itself: how a number
    question with ``singleton = true`` reads its answer (the self-check reads it alike).

    Examples
    --------
    >>> unwrapped([0.5]), unwrapped(np.array([2.0])).shape, unwrapped([1.0, 2.0])
    (0.5, (), [1.0, 2.0])
    """
    if isinstance(value, list) and len(value) == 1:
        return value[0]
    if isinstance(value, np.ndarray) and value.shape == (1,):
        return value.reshape(())
    return value


def scalar(value: Any, wanted: str) -> complex:
    """One number (int, float, complex, 0-d array, sympy number) as a complex."""
    import sympy

    number = plain_number(value)
    if number is not None:
        return number
    if isinstance(value, sympy.Expr) and not isinstance(value, sympy.Poly):
        return sympy_numbers([value], wanted)[0]
    raise wrong_type(value, wanted)


def vector(value: Any, wanted: str) -> np.ndarray:
    """A list or 1-d array of numbers (items of any form :func:`scalar` reads) as a complex array."""
    import sympy

    if isinstance(value, np.ndarray):
        if value.ndim != 1 or value.dtype.kind not in "iufc":
            raise wrong_type(value, wanted)
        return value.astype(complex)
    if not isinstance(value, list):
        raise wrong_type(value, wanted)
    if value and all(type(item) is float for item in value):   # plain floats: one numpy pass
        return np.array(value, dtype=float).astype(complex)
    out = np.empty(len(value), dtype=complex)
    symbolic = []
    for i, item in enumerate(value):
        number = plain_number(item)
        if number is not None:
            out[i] = number
        elif isinstance(item, sympy.Expr) and not isinstance(item, sympy.Poly):
            symbolic.append(i)
        else:
            raise Problem(marker_problem(item) or f"item {i} of the answer is "
                          f"{describe(item)}; this question wants {wanted}")
    if symbolic:
        out[symbolic] = sympy_numbers([value[i] for i in symbolic], wanted)
    return out


def real_vector(value: Any, wanted: str) -> np.ndarray:
    """:func:`vector` with every imaginary part (near) zero, as a float array."""
    values = vector(value, wanted)
    with np.errstate(invalid="ignore", over="ignore"):
        tiny = np.abs(values.imag) <= 1e-12 * np.maximum(np.abs(values.real), 1.0)
    if not np.all(tiny | ~np.isfinite(values)):
        raise Problem(f"the answer has complex items; this question wants {wanted}")
    return np.where(np.isfinite(values), values.real, np.nan)


__all__ = ["SYMPY_TIMEOUT", "describe", "is_scalar", "is_sympy_number", "marker_problem",
           "numbers_task", "plain_number", "real_of_int", "real_vector", "scalar",
           "sympy_numbers", "unwrapped", "vector", "wrong_type"]
