"""What a call gives, in a form that compares exactly: the test helper behind the corpus tests that
hold one way of building polynomials to another (test_polynomial_corpus.py, test_split.py)."""

from __future__ import annotations

from typing import Any, Callable

import sympy

from rootlocus import OpenLoop


def outcome(build: Callable[[], Any]) -> tuple:
    """What ``build()`` gives, in a form that compares exactly: Polys by srepr, domain and rep,
    a refusal by its type and message."""
    try:
        value = build()
    except Exception as error:  # the refusal is part of the outcome
        return ("refused", type(error), str(error))
    return ("built", described(value))


def described(value: Any) -> Any:
    """``value`` with every Poly in it (alone, in an OpenLoop or in a tuple) as its srepr, domain,
    generators and coefficients."""
    if isinstance(value, sympy.Poly):
        return (sympy.srepr(value), str(value.domain), value.domain, value.gens,
                tuple(value.rep.to_list()))
    if isinstance(value, OpenLoop):
        return (described(value.num), described(value.den))
    if isinstance(value, tuple):
        return tuple(described(v) for v in value)
    return value
