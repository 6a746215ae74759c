"""Reading one number that a user passed in: the library's one reader of a scalar input.

Strings and booleans are refused (never parsed), as are sequences and arrays with more than
one element's worth of dimensions (a one-element list or array is not a number); everything
else is converted with ``float()`` or ``complex()`` and must be finite. Each caller names the
value and the narrow error type of :mod:`rootlocus.errors` it raises.

Examples
--------
>>> from rootlocus.errors import InvalidGainsError
>>> finite_real(2, "the gain", InvalidGainsError), finite_complex(1j, "s0", InvalidGainsError)
(2.0, 1j)
"""

from __future__ import annotations

import cmath
from typing import Any

import numpy as np

from .errors import RootLocusError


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


def _read(value: Any, what: str, error: type[RootLocusError], kind: str) -> complex:
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise error(f"{what} is {value!r}; pass {kind} (strings are never parsed)")
    if isinstance(value, np.ndarray) and value.ndim != 0:
        raise error(f"{what} is an array of shape {value.shape}; pass one number, not an array")
    try:
        number = complex(value)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what} is {value!r}; pass {kind}") from None
    if not cmath.isfinite(number):
        raise error(f"{what} is {value!r}, which is not finite; pass a finite "
                    f"{kind.removeprefix('a ')}")
    return number


__all__ = ["finite_complex", "finite_real"]
