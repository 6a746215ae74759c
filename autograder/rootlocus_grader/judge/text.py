"""Words for numbers and places in feedback messages (never a reference value unless revealed).

Examples
--------
>>> number_text(-1.25 + 2j), number_text(3.0)
('-1.25+2j', '3')
"""

from __future__ import annotations


def number_text(z: complex) -> str:
    """A number in six significant figures."""
    if z.imag == 0:
        return f"{z.real:.6g}"
    return f"{z.real:.6g}{z.imag:+.6g}j"


def limits_text(rtol: float, atol: float) -> str:
    """The tolerance of a check, as the spec writes it."""
    return f"rtol={rtol!r}, atol={atol!r}"


def where_text(z: complex, scale: float) -> str:
    """Words for where a root lies, without its value."""
    tiny = 1e-6 * max(scale, 1e-300)
    if abs(z) <= 1e-3 * scale:
        return "a root at or very near the origin"
    kind = "a real root" if abs(z.imag) <= tiny else "a complex root"
    if abs(z.real) <= 1e-3 * scale:
        return f"{kind} on or near the imaginary axis"
    half = "left" if z.real < 0 else "right"
    return f"{kind} in the {half} half-plane"


__all__ = ["limits_text", "number_text", "where_text"]
