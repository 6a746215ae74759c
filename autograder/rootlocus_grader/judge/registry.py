"""The registry of comparators: a check spec's kind and parameters -> a built comparator.

=============  ======================================  ==========================================
kind           factory                                 answer
=============  ======================================  ==========================================
number         ``close_to(rtol, atol, singleton)``     a real number
complex        ``complex_close_to(rtol, atol, ...)``   a complex (or real) number
roots          ``same_roots(rtol, atol)``              a list/array of roots, order-free
polynomial     ``same_polynomial(rtol, scale)``        coefficients (highest first), Poly or expr
expression     ``equivalent_expression(symbols, ...)`` a sympy expression
angles         ``same_angles(tol_deg)``                a list of angles in degrees, modulo 360
intervals      ``same_intervals(rtol, atol)``          real-axis segments ``[[lo, hi], ...]``
locus          ``on_locus(tolerance)``                 ``{"gains", "roots"}`` or a figure
=============  ======================================  ==========================================

Comparators are type-strict and never raise on a student's answer: a missing, unreadable or
wrongly typed answer gives a failed result whose message says what was wrong. Messages never
show reference values unless the caller passes ``reveal=True``.

Examples
--------
>>> build("angles", {"tol_deg": 1})
same_angles(tol_deg=1)
>>> build("expression", {"symbols": ["s", "M_q"]})
equivalent_expression(symbols=('s', 'M_q'), rtol=1e-06, timeout=5.0)
>>> build("polynomial", {"scale": "each"})
same_polynomial(rtol=0.001, scale='each')
>>> build("numbr", {})
Traceback (most recent call last):
...
rootlocus_grader.errors.SpecError: unknown check kind 'numbr'; use one of: number, complex, roots, polynomial, expression, angles, intervals, locus
>>> build("number", {"rtl": 1e-3})
Traceback (most recent call last):
...
rootlocus_grader.errors.SpecError: check 'number' has no parameter 'rtl'; its parameters are: rtol, atol, singleton
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from rootlocus_grader.errors import SpecError
from rootlocus_grader.judge.angles import same_angles
from rootlocus_grader.judge.base import Check
from rootlocus_grader.judge.complex import complex_close_to
from rootlocus_grader.judge.expression import equivalent_expression
from rootlocus_grader.judge.intervals import same_intervals
from rootlocus_grader.judge.locus import on_locus
from rootlocus_grader.judge.number import close_to
from rootlocus_grader.judge.polynomial import same_polynomial
from rootlocus_grader.judge.roots import same_roots

REGISTRY: Mapping[str, Callable[..., Check]] = MappingProxyType({
    "number": close_to,
    "complex": complex_close_to,
    "roots": same_roots,
    "polynomial": same_polynomial,
    "expression": equivalent_expression,
    "angles": same_angles,
    "intervals": same_intervals,
    "locus": on_locus,
})
"""Comparator kind (the ``check`` key of a check spec) -> factory."""


def build(kind: str, params: Mapping[str, Any]) -> Check:
    """Build the comparator ``kind`` with ``params`` (the other keys of a spec's question).

    Raises
    ------
    SpecError
        For an unknown kind, an unknown parameter or an invalid value, naming it.
    """
    factory = REGISTRY.get(kind) if isinstance(kind, str) else None
    if factory is None:
        raise SpecError(f"unknown check kind {kind!r}; use one of: {', '.join(REGISTRY)}")
    names = list(inspect.signature(factory).parameters)
    for key in params:
        if key not in names:
            raise SpecError(f"check {kind!r} has no parameter {key!r}; its parameters are: "
                            f"{', '.join(names)}")
    try:
        return factory(**params)
    except SpecError as error:
        raise SpecError(f"check {kind!r}: {error}") from None


__all__ = ["REGISTRY", "Check", "build"]
