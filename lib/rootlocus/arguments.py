"""Checking that a function was given the kind of object it works on, with one message.

Every public function that takes one of the library's own objects (an
:class:`~rootlocus.openloop.OpenLoop`, or the data a computation returned, such as
:class:`~rootlocus.locus.LocusData`) checks it here first, so that anything else is refused
with an :class:`~rootlocus.errors.ArgumentTypeError` naming the function, what it takes and
how to make one, before any attribute of it is read.

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> loop = OpenLoop(num=1, den=s + 1)
>>> require_openloop(loop, "evans_rules") is loop
True
>>> require_openloop("1/(s+1)", "evans_rules")
Traceback (most recent call last):
...
rootlocus.errors.NotOpenLoopError: evans_rules takes an OpenLoop, not str; build one with OpenLoop(num=..., den=...) or OpenLoop.from_coeffs(num=[...], den=[...])
"""

from __future__ import annotations

from typing import Any, TypeVar

from .errors import ArgumentTypeError, NotOpenLoopError
from .openloop import OpenLoop

Kind = TypeVar("Kind")

BUILD_OPENLOOP = ("build one with OpenLoop(num=..., den=...) or "
                  "OpenLoop.from_coeffs(num=[...], den=[...])")
"""How to make an OpenLoop, for the messages that ask for one."""


def require(value: Any, kind: type[Kind], function: str, how: str,
            error: type[ArgumentTypeError] = ArgumentTypeError) -> Kind:
    """``value`` itself if it is a ``kind``, else ``error`` saying that ``function`` takes a
    ``kind`` and ``how`` to make one.

    Examples
    --------
    >>> from rootlocus.locus import LocusData
    >>> require(None, LocusData, "damping_sweep", "make one with root_locus_map(openloop)")
    Traceback (most recent call last):
    ...
    rootlocus.errors.ArgumentTypeError: damping_sweep takes LocusData, not NoneType; make one with root_locus_map(openloop)
    """
    if isinstance(value, kind):
        return value
    name = kind.__name__
    article = "" if name.endswith("Data") else "an " if name[0] in "AEIOU" else "a "
    raise error(f"{function} takes {article}{name}, not {type(value).__name__}; {how}")


def require_openloop(value: Any, function: str, how: str = BUILD_OPENLOOP) -> OpenLoop:
    """``value`` itself if it is an :class:`~rootlocus.openloop.OpenLoop`, else
    :class:`~rootlocus.errors.NotOpenLoopError` naming ``function``."""
    return require(value, OpenLoop, function, how, NotOpenLoopError)


__all__ = ["BUILD_OPENLOOP", "require", "require_openloop"]
