"""Partial fractions of a rational function over groups of its poles that lie at scales far apart.

A transfer function N(s) / p(s) whose poles fall into groups of very different sizes (see
:mod:`rootlocus.rootscales`: a mode of 1 rad/s beside one of 1e200 rad/s) is stiff: no single
matrix exponential keeps the slow modes' digits beside the fast ones, and the sum of its modes
loses them where two roots of a group nearly coincide. Split into one fraction per group,

    N(s) / p(s) = D + sum_g R_g(s) / q_g(s),    q_g = prod (s - r) over the group's roots,

each fraction is an ordinary system at its own scale tau_g: in x = s / tau_g its roots are of
size about 1. R_g is found from N = R_g prod_(h != g) q_h modulo q_g, in x, where every other
group's factor is of size about 1 too once written as prod (x - r / tau) (a smaller group) or
prod (1 - x tau / r) (a larger one, its size kept apart in logarithms), so that nothing overflows
and the system of R_g's coefficients is well conditioned (the other groups' roots are far).

Examples
--------
>>> import numpy as np
>>> roots = np.array([-1.0, -1e200])                     # N / p = 1 / ((s + 1) (s + 1e200))
>>> slow, fast = group_fractions(np.array([0.0, 0.0, 1.0]), roots, [(0.0, 1), (460.5, 1)])
>>> slow.denominator.tolist(), float(slow.sign * np.exp(slow.log_gain) * slow.numerator[-1])
([1.0, 1.0], 1e-200)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .rootscales import scaled_to


@dataclass(frozen=True, eq=False)
class GroupFraction:
    """One group's fraction R_g(s) / q_g(s), written in x = s / exp(log_scale) as
    sign * exp(log_gain) * numerator(x) / denominator(x).

    Attributes
    ----------
    log_scale
        log tau_g, the group's size.
    log_gain, sign
        The fraction's size in logarithms (it may lie beyond the doubles) and its sign.
    numerator
        Coefficients of a polynomial in x of degree below the group's count, highest first,
        as long as ``denominator`` (a leading zero).
    denominator
        prod (x - r / tau_g) over the group's roots, monic, highest first.
    roots
        The group's roots divided by tau_g.
    """

    log_scale: float
    log_gain: float
    sign: float
    numerator: np.ndarray
    denominator: np.ndarray
    roots: np.ndarray


def group_fractions(numerator: np.ndarray, roots: np.ndarray, groups: list[tuple[float, int]]
                    ) -> list[GroupFraction]:
    """The fractions of numerator(s) / prod (s - roots) over ``groups`` (``(log tau, count)``
    smallest first, as :func:`rootlocus.rootscales.root_groups` gives them, roots at 0 counted
    in the first; the roots are taken in that order by size). ``numerator`` has as many
    coefficients as the roots plus one, the denominator being monic: its first is the direct
    term D, which no fraction holds (N = D p + ..., and p is 0 modulo every group's q_g).
    """
    ordered = roots[np.argsort(np.abs(roots), kind="stable")].astype(complex)
    members, begin = [], 0
    for log_scale, count in groups:
        members.append((log_scale, ordered[begin:begin + count]))
        begin += count
    degree = roots.size
    fractions = []
    for index, (log_scale, own) in enumerate(members):
        scaled_numerator, top = scaled_to(numerator, log_scale)
        denominator = np.poly(own / math.exp(log_scale)).real
        other_product, log_size, sign = np.array([1.0]), top - degree * log_scale, 1.0
        for other_index, (other_scale, other) in enumerate(members):
            if other_index == index:
                continue
            if other_index < index:
                factor = np.poly(other / math.exp(log_scale)).real
            else:                    # prod (x - r / tau) = prod (-r / tau) prod (1 - x tau / r)
                factor = np.poly(math.exp(log_scale) / other).real[::-1]
                at_own_scale = other / math.exp(other_scale)
                log_size -= (float(np.log(np.abs(at_own_scale)).sum())
                             + other.size * (other_scale - log_scale))
                sign *= float(np.sign(np.prod(-at_own_scale).real))
            other_product = _remainder(np.polymul(other_product, factor), denominator)
        fraction = _solve_modulo(scaled_numerator, other_product, denominator)
        fractions.append(GroupFraction(
            log_scale=log_scale, log_gain=log_size, sign=sign,
            numerator=np.concatenate([np.zeros(denominator.size - fraction.size), fraction]),
            denominator=denominator, roots=own / math.exp(log_scale)))
    return fractions


def _solve_modulo(value: np.ndarray, factor: np.ndarray, modulus: np.ndarray) -> np.ndarray:
    """R of degree below deg ``modulus`` with R ``factor`` = ``value`` modulo ``modulus`` (all
    highest power first), from the matrix of multiplication by ``factor`` modulo ``modulus``."""
    count = modulus.size - 1
    columns = []
    for power in range(count - 1, -1, -1):                   # x**power, highest first
        monomial = np.zeros(power + 1)
        monomial[0] = 1.0
        columns.append(_remainder(np.polymul(monomial, factor), modulus))
    return np.linalg.solve(np.array(columns).T, _remainder(value, modulus))


def _remainder(value: np.ndarray, modulus: np.ndarray) -> np.ndarray:
    """``value`` modulo the monic ``modulus``, as deg ``modulus`` coefficients, highest first
    (numpy's remainder keeps the dividend's length where it is of lower degree already)."""
    count = modulus.size - 1
    remainder = np.polydiv(value, modulus)[1] if value.size > count else value
    remainder = remainder[max(remainder.size - count, 0):]
    return np.concatenate([np.zeros(count - remainder.size), remainder])


__all__ = ["GroupFraction", "group_fractions"]
