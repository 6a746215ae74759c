"""Scalar feedback: closed-loop transfer functions, characteristic polynomials, the pitch-rate loop.

For a plant H(s) = k n(s) / d(s) (an :class:`~rootlocus.openloop.OpenLoop` whose numerator is
k n(s), gain included) and the negative-feedback law u = K (y_c - y), the closed loop is

    y(s) / y_c(s) = K H / (1 + K H) = K k n(s) / (d(s) + K k n(s)),

so the closed-loop roots solve d(s) + K k n(s) = 0: the root locus of the loop in the gain K.

The pitch-rate loop feeds the pitch rate q back to the elevator, deltaE = K (q_c - q), on the
short-period model. Its closed-loop polynomial is the short-period polynomial with M_q replaced by
M_q - K M_dE in the s coefficient (exactly), plus K (M_dE L_alpha - M_alpha L_dE) / V_N in the
constant term; replacing M_q by M_q - K M_dE adds K M_dE L_alpha / V_N there, so the two agree
except for -K M_alpha L_dE / V_N, which vanishes when the elevator's lift L_dE is neglected. So
the feedback adds pitch damping (makes the effective M_q more negative) when K M_dE > 0: with the
usual M_dE < 0 (trailing edge down pitches the nose down) that is K < 0, deltaE = |K| q.

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> closed_loop_transfer_function(2, OpenLoop(num=s + 1, den=s**2))
(Poly(2*s + 2, s, domain='ZZ'), Poly(s**2 + 2*s + 2, s, domain='ZZ'))
"""

from __future__ import annotations

from typing import Any

import sympy

from .aircraft import as_matrix, as_square_matrix, characteristic_polynomial, short_period_control_vector, \
    short_period_matrix
from .arguments import require_openloop
from .errors import MatrixShapeError, ZeroDenominatorError
from .openloop import OpenLoop, as_coefficient
from .symbols import s


def closed_loop_transfer_function(K: Any, loop: OpenLoop) -> tuple[sympy.Poly, sympy.Poly]:
    """Numerator and denominator of K H(s) / (1 + K H(s)) for H(s) = loop.num / loop.den.

    Parameters
    ----------
    K
        The feedback gain (a number or a sympy expression), with u = K (y_c - y).
    loop
        The plant H(s) = k n(s) / d(s); ``loop.num`` is k n(s), its gain included.

    Returns
    -------
    (numerator, denominator) : tuple of sympy.Poly
        K k n(s) and d(s) + K k n(s), with no common factor cancelled.

    Raises
    ------
    NotOpenLoopError
        If ``loop`` is not an OpenLoop.
    NotPolynomialError
        If ``K`` is not a number or a sympy expression free of ``s``.
    DegenerateLocusError
        If d(s) + K k n(s) vanishes identically (the closed loop has no denominator).

    Examples
    --------
    >>> import sympy
    >>> from rootlocus import OpenLoop, s
    >>> K = sympy.Symbol("K")
    >>> num, den = closed_loop_transfer_function(K, OpenLoop(num=3, den=s + 1))
    >>> num.as_expr(), den.as_expr()
    (3*K, 3*K + s + 1)
    """
    require_openloop(loop, "closed_loop_transfer_function")
    gain = as_coefficient(K, "K")
    return sympy.Poly(gain * loop.num.as_expr(), s), loop.closed_loop_polynomial(gain)


def siso_transfer_function(F: Any, b: Any, c: Any) -> OpenLoop:
    """y(s)/u(s) = c (sI - F)^-1 b of dx/dt = F x + b u, y = c x, exactly, as an OpenLoop.

    The numerator c adj(sI - F) b comes from the matrix determinant lemma,
    det(A + b c) = det(A) + c adj(A) b, with A = sI - F: it is det(sI - (F - b c)) - det(sI - F),
    the characteristic polynomial of the loop closed by u = -y less the open loop's, so two
    characteristic polynomials replace the n^2 cofactors of the adjugate. No common factor of
    numerator and denominator is cancelled.

    Parameters
    ----------
    F
        An n x n matrix (sympy Matrix, nested list or array; symbols allowed).
    b
        The input column, n entries.
    c
        The output row, n entries.

    Raises
    ------
    MatrixShapeError
        If F is not square or b, c do not have n entries.
    ZeroDenominatorError
        If c (sI - F)^-1 b is identically zero (the output does not see the input).
    NotPolynomialError
        If an entry of F, b or c is not a number or a sympy expression (strings are never
        parsed), or F contains ``s``.
    NonFiniteCoefficientError
        If an entry of F, b or c is NaN or infinite.

    Examples
    --------
    >>> siso_transfer_function([[0, 1], [-2, -3]], [0, 1], [1, 0])
    OpenLoop(num=1, den=s**2 + 3*s + 2)
    """
    matrix = as_square_matrix(F, "F")
    size = matrix.shape[0]
    column = _vector(b, size, "b")
    row = _vector(c, size, "c").T
    open_loop = characteristic_polynomial(matrix)
    numerator = characteristic_polynomial(matrix - column * row) - open_loop
    if sympy.Poly(numerator, s).is_zero:
        raise ZeroDenominatorError(
            "c (sI - F)^-1 b is identically zero: the output y = c x does not see the input u "
            "(no state that b drives reaches c), so there is no transfer function to close a "
            "loop around; check b and c, or choose another output")
    return OpenLoop(num=numerator.as_expr(), den=open_loop)


def pitch_rate_loop() -> OpenLoop:
    """q(s)/deltaE(s) of the short-period model, k_q (s - z_q) / (s^2 + 2 zeta omega_n s + omega_n^2).

    Derived from the short-period matrix and the elevator column (M_dE, -L_dE/V_N) with
    :func:`siso_transfer_function`: k_q = M_dE and z_q = (M_alpha L_dE - M_dE L_alpha) / (M_dE V_N),
    which is -L_alpha/V_N when L_dE = 0. Feeding back deltaE = K (q_c - q) gives the closed-loop
    polynomial ``loop.closed_loop_polynomial(K)``; see the module notes for how K acts like
    a change of M_q.

    Examples
    --------
    >>> loop = pitch_rate_loop()
    >>> [sympy.expand(c) for c in loop.num.all_coeffs()]
    [M_dE, L_alpha*M_dE/V_N - L_dE*M_alpha/V_N]
    >>> loop.den.degree()
    2
    """
    return siso_transfer_function(short_period_matrix(), short_period_control_vector(), [1, 0])


def _vector(value: Any, size: int, where: str) -> sympy.Matrix:
    vector = as_matrix(value, where)
    if len(vector) != size or 1 not in vector.shape:
        raise MatrixShapeError(
            f"{where} has shape {vector.shape[0]}x{vector.shape[1]}; it must hold {size} entries, "
            "one per state")
    return vector.reshape(size, 1)


__all__ = ["closed_loop_transfer_function", "siso_transfer_function",
           "pitch_rate_loop"]
