"""Reading the numbers a user passed in: the library's one reader of a scalar input and of a
flat list of numbers.

Strings and booleans are refused (never parsed), as are numpy's times (``timedelta64`` and
``datetime64``, which numpy counts as integers) and sequences and arrays with more than one
element's worth of dimensions (a one-element list or array is not a number); everything else
is converted with ``float()`` or ``complex()`` and must be finite. A list of numbers
(:func:`finite_reals`, :func:`finite_complexes`) must be one flat list or 1-D array (never
flattened from rows) whose every element passes the same rules: one boolean among numbers
(``[True, 2]``, which numpy turns into integers) is refused as a boolean. Each caller names the value
and the narrow error type of :mod:`rootlocus.errors` it raises. Messages are built with the name as
a singular subject ("times holds nan", "the gain is '1'"): a name is an argument's name (``times``,
``poly_or_roots``) or a phrase in the singular, never a plural phrase such as "the roots".

Examples
--------
>>> from rootlocus.errors import InvalidGainsError
>>> finite_real(2, "the gain", InvalidGainsError), finite_complex(1j, "s0", InvalidGainsError)
(2.0, 1j)
>>> finite_reals([0, 0.5, 1], "gains", InvalidGainsError)
array([0. , 0.5, 1. ])
"""

from __future__ import annotations

import cmath
import numbers
from collections.abc import Sequence
from decimal import Decimal
from typing import Any

import numpy as np
import sympy

from .doubles import RANGE, exact_text
from .errors import LocusSignError, RootLocusError

SIGN_CHOICES = "pass +1 for the locus of k >= 0 or -1 for the complementary locus k <= 0"


def finite_real(value: Any, what: str, error: type[RootLocusError]) -> float:
    """``value`` as a finite float, or ``error`` naming ``what`` was wrong.

    A complex value is accepted only with a zero imaginary part (as ``numpy.roots`` returns
    real roots).

    Examples
    --------
    >>> from rootlocus.errors import InvalidGainsError
    >>> finite_real(np.float32(0.5), "the gain", InvalidGainsError)
    0.5
    >>> finite_real("1", "the gain", InvalidGainsError)
    Traceback (most recent call last):
    ...
    rootlocus.errors.InvalidGainsError: the gain is '1'; pass a real number (strings are never parsed)
    >>> finite_real(1 + 2j, "the gain", InvalidGainsError)
    Traceback (most recent call last):
    ...
    rootlocus.errors.InvalidGainsError: the gain is (1+2j), which is not real; pass a real number
    """
    number = _read(value, what, error, "a real number")
    if number.imag != 0:
        raise error(f"{what} is {value!r}, which is not real; pass a real number")
    return number.real


def finite_complex(value: Any, what: str, error: type[RootLocusError]) -> complex:
    """``value`` as a finite complex number, or ``error`` naming ``what`` was wrong.

    Examples
    --------
    >>> from rootlocus.errors import InvalidRootError
    >>> finite_complex(-1 + 1j, "the test point", InvalidRootError)
    (-1+1j)
    >>> finite_complex(float("nan"), "the test point", InvalidRootError)
    Traceback (most recent call last):
    ...
    rootlocus.errors.InvalidRootError: the test point is nan, which is not finite; pass a finite complex number
    """
    return _read(value, what, error, "a complex number")


def locus_sign(value: Any, choices: str = SIGN_CHOICES) -> int:
    """``value`` read as the sign of a locus: the int +1 or -1, or LocusSignError naming it.

    The library's one reader of a ``sign`` argument. A real number equal to +1 or -1 is a sign
    (a Python or numpy integer, a float such as ``1.0``, a Fraction, a Decimal, a sympy
    Integer); a boolean, a complex number (even ``1+0j``), an array of any shape but 0-d, a
    string and a time (numpy ``timedelta64``, ``datetime64``) are not.

    Parameters
    ----------
    value
        What was passed as ``sign``.
    choices
        What to pass instead, in the caller's words, ending the message.

    Returns
    -------
    int
        +1 or -1.

    Raises
    ------
    LocusSignError
        If ``value`` is not a real number equal to +1 or -1.

    Examples
    --------
    >>> locus_sign(np.int64(-1)), locus_sign(1.0)
    (-1, 1)
    >>> locus_sign(1 + 0j)
    Traceback (most recent call last):
    ...
    rootlocus.errors.LocusSignError: sign is (1+0j), a complex number; pass +1 for the locus of k >= 0 or -1 for the complementary locus k <= 0
    >>> locus_sign(np.array([1, -1]))
    Traceback (most recent call last):
    ...
    rootlocus.errors.LocusSignError: sign is an array of shape (2,); pass +1 for the locus of k >= 0 or -1 for the complementary locus k <= 0
    """
    number = value
    if isinstance(value, np.ndarray):
        if value.ndim != 0:
            raise LocusSignError(f"sign is an array of shape {value.shape}; {choices}")
        number = value[()]
    kind = not_a_number(number)
    if kind is not None:
        raise LocusSignError(f"sign is {value!r}, {kind}; {choices}")
    if isinstance(number, numbers.Complex) and not isinstance(number, numbers.Real):
        raise LocusSignError(f"sign is {value!r}, a complex number; {choices}")
    if isinstance(number, (numbers.Real, Decimal)) and _is_unit(number):
        return 1 if number > 0 else -1
    raise LocusSignError(f"sign is {value!r}; {choices}")


def _is_unit(number: numbers.Real | Decimal) -> bool:
    try:
        return number in (1, -1)
    except (TypeError, ValueError, ArithmeticError):
        return False


_BOOLEANS = (bool, np.bool_)
_TIMES = (np.timedelta64, np.datetime64)
_NOT_NUMBERS = _BOOLEANS + _TIMES
"""Types whose values ``complex()`` reads as numbers, though they are truth values or times."""


def not_a_number(value: Any) -> str | None:
    """What ``value`` is when Python or numpy would take it as a number though it is none: "a
    boolean" (``bool``, ``numpy.bool_``) or "a time, not a number" (numpy's ``timedelta64``,
    which numpy counts as an integer, and ``datetime64``), also as a 0-d array; None for
    anything else.

    The library's one rule for such values: every reader of a number refuses them by name.

    Examples
    --------
    >>> not_a_number(np.timedelta64(1)), not_a_number(np.array(True)), not_a_number(1)
    ('a time, not a number', 'a boolean', None)
    """
    scalar = value[()] if isinstance(value, np.ndarray) and value.ndim == 0 else value
    if isinstance(scalar, _BOOLEANS):
        return "a boolean"
    if isinstance(scalar, _TIMES):
        return "a time, not a number"
    return None


def _read(value: Any, what: str, error: type[RootLocusError], kind: str) -> complex:
    if isinstance(value, (str, bytes)):
        raise error(f"{what} is {value!r}; pass {kind} (strings are never parsed)")
    if isinstance(value, np.ndarray) and value.ndim != 0:
        raise error(f"{what} is an array of shape {value.shape}; pass one number, not an array")
    kind_of_value = not_a_number(value)
    if kind_of_value is not None:
        raise error(f"{what} is {value!r}, {kind_of_value}; pass {kind}")
    try:
        number = complex(value)
    except OverflowError:
        raise error(f"{what} is about {exact_text(value)}, beyond {RANGE}; pass {kind} "
                    "within it") from None
    except (TypeError, ValueError):
        raise error(f"{what} is {value!r}; pass {kind}") from None
    if not cmath.isfinite(number) and _is_finite(value):
        raise error(f"{what} is about {exact_text(value)}, beyond {RANGE}; pass {kind} "
                    "within it")
    if not cmath.isfinite(number):
        raise error(f"{what} is {value!r}, which is not finite; pass a finite "
                    f"{kind.removeprefix('a ')}")
    return number


def finite_reals(values: Any, what: str, error: type[RootLocusError], *,
                 at_least: int = 1) -> np.ndarray:
    """``values`` as a 1-D float array of at least ``at_least`` finite numbers, or ``error``
    naming what was wrong with ``what``.

    Examples
    --------
    >>> from rootlocus.errors import InvalidTimesError
    >>> finite_reals((0, 1, 2), "times", InvalidTimesError)
    array([0., 1., 2.])
    >>> finite_reals([[0, 1], [2, 3]], "times", InvalidTimesError)
    Traceback (most recent call last):
    ...
    rootlocus.errors.InvalidTimesError: times has shape (2, 2); pass one flat list of numbers
    >>> finite_reals(["0", "1"], "times", InvalidTimesError)
    Traceback (most recent call last):
    ...
    rootlocus.errors.InvalidTimesError: times holds the string '0'; pass numbers (strings are never parsed)
    """
    array = finite_complexes(values, what, error, at_least=at_least)
    complex_at = np.flatnonzero(array.imag != 0)
    if complex_at.size:
        raise error(f"{what} holds {array[complex_at[0]]}, which is not real; pass real numbers")
    return array.real.copy()


def finite_complexes(values: Any, what: str, error: type[RootLocusError], *,
                     at_least: int = 1) -> np.ndarray:
    """``values`` as a 1-D complex array of at least ``at_least`` finite numbers, or ``error``
    naming what was wrong with ``what``.

    Examples
    --------
    >>> from rootlocus.errors import InvalidRootError
    >>> finite_complexes([-1 + 1j, 2], "include", InvalidRootError)
    array([-1.+1.j,  2.+0.j])
    >>> finite_complexes([1, float("inf")], "include", InvalidRootError)
    Traceback (most recent call last):
    ...
    rootlocus.errors.InvalidRootError: include holds inf, which is not finite; pass finite numbers
    """
    if isinstance(values, (str, bytes)) or not (
            isinstance(values, (Sequence, np.ndarray)) or hasattr(values, "__array__")):
        raise error(f"{what} is {values!r}; pass a list or 1-D array of numbers")
    try:
        array = np.asarray(values)
    except (TypeError, ValueError):
        raise error(f"{what} is not one flat list of numbers (its rows differ in length); "
                    "pass a list or 1-D array of numbers") from None
    if array.ndim == 0:
        raise error(f"{what} is the one number {values!r}; pass a list or 1-D array of numbers")
    if array.ndim != 1:
        raise error(f"{what} has shape {array.shape}; pass one flat list of numbers")
    if array.size < at_least:
        raise error(f"{what} holds {array.size} value{'s' if array.size != 1 else ''}; pass at "
                    f"least {at_least}")
    if array.dtype.kind in "iufc" and not isinstance(values, np.ndarray):
        _refuse_hidden_non_numbers(values, what, error)
    if array.dtype.kind in "iufc":
        with np.errstate(over="ignore"):   # a long double beyond the doubles: named below
            numbers = array.astype(complex)
        beyond = np.flatnonzero(~np.isfinite(numbers) & np.isfinite(array))
        if beyond.size:
            raise error(f"{what} holds {str(array[beyond[0]])}, beyond {RANGE}; pass numbers within it")
    elif array.dtype.kind in "mM":
        raise error(f"{what} holds times ({array[0]!r}), not numbers; pass numbers")
    elif array.dtype.kind in "US":
        string = next((value for value in values if isinstance(value, (str, bytes, np.str_))),
                      array[0].item())
        raise error(f"{what} holds the string {str(string)!r}; pass numbers (strings are never "
                    "parsed)")
    elif array.dtype.kind == "b":
        raise error(f"{what} holds booleans ({array[0].item()!r}); pass numbers")
    else:
        numbers = np.array([_read(value, f"{what}[{index}]", error, "a number")
                            for index, value in enumerate(array.tolist())], dtype=complex)
    bad = np.flatnonzero(~np.isfinite(numbers))
    if bad.size:
        raise error(f"{what} holds {_shown(numbers[bad[0]])}, which is not finite; pass finite "
                    "numbers")
    return numbers


def _refuse_hidden_non_numbers(values: Any, what: str, error: type[RootLocusError]) -> None:
    """Refuse a boolean or a time that numpy turned into a number of a sequence's numeric array.

    Only sequences are scanned (by the set of their elements' types, then element by element
    when one of those is suspect): an array of a numeric dtype holds numbers.
    """
    if not any(issubclass(kind, (*_NOT_NUMBERS, np.ndarray)) for kind in set(map(type, values))):
        return
    for index, value in enumerate(values):
        kind = not_a_number(value)
        if kind is not None:
            raise error(f"{what}[{index}] is {value!r}, {kind}; pass numbers")


def _is_finite(value: Any) -> bool:
    """Whether an exact number whose double is infinite is finite itself (too large)."""
    if isinstance(value, sympy.Basic):
        return value.is_finite is True
    return isinstance(value, Decimal) and value.is_finite()


def _shown(number: complex) -> str:
    return str(number.real) if number.imag == 0 else str(number)


__all__ = ["SIGN_CHOICES", "finite_complex", "finite_complexes", "finite_real", "finite_reals",
           "locus_sign", "not_a_number"]
