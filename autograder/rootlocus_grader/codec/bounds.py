"""The one bounded count of an answer's size: elements, depth, strings and integers.

The encoder (in the student kernel) and the decoder (in the grader) walk an answer each in
its own way, but count it with the same :class:`Tally`, so that both enforce every limit of
:class:`~rootlocus_grader.codec.schema.Limits` alike, with one error type
(:class:`~rootlocus_grader.errors.LimitError`) and one message per limit. Standard library only
(the kernel side imports it). A tally stops a walk at the first element over a limit, so the
work of either walk is at most linear in the limits, whatever the answer holds.

Examples
--------
>>> from rootlocus_grader.codec.schema import Limits
>>> tally = Tally(Limits(max_elements=3, max_depth=2))
>>> tally.count(3)
>>> tally.count(1)
Traceback (most recent call last):
...
rootlocus_grader.errors.LimitError: more than 3 elements
>>> Tally(Limits(max_depth=2)).depth(3)
Traceback (most recent call last):
...
rootlocus_grader.errors.LimitError: nesting deeper than 2 levels
"""

from __future__ import annotations

from rootlocus_grader.codec.schema import Limits
from rootlocus_grader.errors import LimitError

BITS_PER_DIGIT = 3.33
"""Bits per decimal digit, rounded down: an integer of more bits than ``max_int_digits`` times
this (plus a margin) has too many digits, found without converting it to text."""


class Tally:
    """The elements of one answer counted against ``limits``, and its other sizes checked.

    Parameters
    ----------
    limits
        The limits of this walk (the encoder's may be a share of the payload's bytes; the
        decoder's are the codec's own).
    """

    def __init__(self, limits: Limits) -> None:
        self.limits = limits
        self.elements = 0

    def count(self, n: int = 1) -> None:
        """Count ``n`` more elements (scalars, list items, dict entries, sympy nodes)."""
        self.elements += n
        if self.elements > self.limits.max_elements:
            raise LimitError(f"more than {self.limits.max_elements} elements")

    def room(self, size: int) -> None:
        """Check, before reading it, that an array of ``size`` elements fits what is left.

        Examples
        --------
        >>> Tally(Limits(max_elements=10)).room(11)
        Traceback (most recent call last):
        ...
        rootlocus_grader.errors.LimitError: an array of 11 elements (limit 10)
        """
        if size > self.limits.max_elements - self.elements:
            raise LimitError(f"an array of {size} elements (limit {self.limits.max_elements})")

    def depth(self, depth: int) -> None:
        """Check a nesting depth (of lists, dicts and sympy trees)."""
        if depth > self.limits.max_depth:
            raise LimitError(f"nesting deeper than {self.limits.max_depth} levels")

    def string(self, text: str) -> str:
        """Check the length of a string; return it."""
        if len(text) > self.limits.max_string:
            raise LimitError(f"a string of {len(text)} characters (limit "
                             f"{self.limits.max_string})")
        return text

    def integer(self, value: int) -> int:
        """Check the digits of an integer (its bit length first, so that a huge one costs
        nothing to refuse); return it.

        Examples
        --------
        >>> Tally(Limits(max_int_digits=3)).integer(-999)
        -999
        >>> Tally(Limits(max_int_digits=3)).integer(1000)
        Traceback (most recent call last):
        ...
        rootlocus_grader.errors.LimitError: an integer of more than 3 digits
        """
        digits = self.limits.max_int_digits
        if value.bit_length() > digits * BITS_PER_DIGIT + 4 or len(str(abs(value))) > digits:
            raise LimitError(f"an integer of more than {digits} digits")
        return value

    def digits(self, text: str) -> str:
        """Check the digits of an integer written as text (a sign allowed); return it."""
        if len(text.lstrip("-")) > self.limits.max_int_digits:
            raise LimitError(f"an integer of more than {self.limits.max_int_digits} digits")
        return text


__all__ = ["BITS_PER_DIGIT", "Tally"]
