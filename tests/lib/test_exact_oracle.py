"""The exact Evans' rules agree with sympy's own root isolation and simplification.

The oracle (exact_oracle.py) is the exact backend as it was when sympy isolated every root
(``all_roots``, ``real_roots``) and simplified every gain (``subs``, ``radsimp``); the rules
now take their roots from FLINT. On a fixed set of loops both must give the same sympy
numbers: roots structurally (the same ``CRootOf`` polynomial and index, the same radical),
gains as the same number: ``radsimp`` wrote some over a common denominator where the rules
now write them expanded (the difference expands to 0), and a gain at a root of degree >= 3
was the expression -d(r)/n(r) in the root object where it is now the root of its minimal
polynomial (that polynomial vanishes at the old expression, exactly, and the index is the
one whose value the old expression has).
"""

from __future__ import annotations

import random
from fractions import Fraction

import pytest
import sympy

from tests.lib.exact_oracle import ExactLoop as OracleLoop
from rootlocus import OpenLoop, s
from rootlocus.approx import numeric
from rootlocus.errors import RootLocusError
from rootlocus.evans import _ExactLoop


def bench_like_loops(seed: int, per_degree: int) -> list[OpenLoop]:
    """Random loops as bench/evans.py draws them: monic d of degree 2..6, deg n < deg d."""
    rng = random.Random(seed)
    loops = []
    for degree in range(2, 7):
        count = 0
        while count < per_degree:
            den = [1] + [rng.randint(-9, 9) for _ in range(degree)]
            num = [rng.choice([1, 2, 3, -1])] + [rng.randint(-9, 9)
                                                 for _ in range(rng.randint(0, degree - 1))]
            try:
                loops.append(OpenLoop.from_coeffs(num=num, den=den))
            except RootLocusError:
                continue
            count += 1
    return loops


AWKWARD = [
    OpenLoop(num=1, den=s * (s + 1) * (s + 2)),
    OpenLoop(num=s + 3, den=s * (s + 1)),
    OpenLoop(num=s + 1, den=(s + 1) * (s + 4) * (s**2 + 2)),           # a fixed root
    OpenLoop(num=(s + 2)**2, den=(s + 2)**2 * (s**3 + s + 1)),         # fixed, repeated
    OpenLoop(num=1, den=(s + 1)**3),                                   # a triple pole
    OpenLoop(num=s**2 + 1, den=s**3),                                  # zeros on the axis
    OpenLoop(num=1, den=s**4 + 5 * s**2 + 5),                          # poles on the axis
    OpenLoop(num=s + 1, den=s**3 - 2),                                 # a binomial
    OpenLoop(num=1, den=s**3 + 8 * s + 16),                            # scaled by sympy
    OpenLoop(num=1, den=s**5 + 512 * s + 1024),                        # scaled by sympy
    OpenLoop(num=s - 1, den=s**2 + 3 * s + 2),
    OpenLoop(num=2 * s**2 + 1, den=s**2 + s + 1),                      # deg n = deg d
    OpenLoop(num=1, den=s**4 + sympy.Rational(257, 100) * s**3 + sympy.Rational(968, 100) * s**2
             + sympy.Rational(202, 1000) * s),                          # the lecture's a0 loop
    OpenLoop(num=s, den=s**4 + sympy.Rational(257, 100) * s**3 + sympy.Rational(968, 100) * s**2
             + sympy.Rational(145, 1000)),                              # the lecture's a1 loop
    OpenLoop(num=s + Fraction(1, 3), den=s**3 + Fraction(1, 2) * s**2 + 4 * s + 1),
    OpenLoop(num=1, den=s**6 + 3 * s**4 + 3 * s**2 + 2),                # even sextic
]

LOOPS = AWKWARD + bench_like_loops(seed=41, per_degree=3)


def fields(loop: _ExactLoop | OracleLoop) -> dict[str, object]:
    return {
        "poles": loop.poles, "zeros": loop.zeros, "fixed": loop.fixed,
        "moving_poles": loop.moving_poles, "moving_zeros": loop.moving_zeros,
        "real_critical_points": loop.real_critical_points,
        "breakaway_points": [(p.s, p.multiplicity) for p in loop.breakaway_points],
        "crossing_omegas": [c.omega for c in loop.crossings],
    }


def gains(loop: _ExactLoop | OracleLoop) -> list[sympy.Expr]:
    return [p.gain for p in loop.breakaway_points] + [c.gain for c in loop.crossings]


def same_number(new: sympy.Expr, old: sympy.Expr) -> bool:
    """True when the rules' gain ``new`` and the oracle's ``old`` are the same number."""
    if new == old or sympy.expand(new - old) == 0:
        return True
    atoms = old.atoms(sympy.CRootOf)
    if len(atoms) != 1:
        return False
    (root,) = atoms
    y, k = sympy.Symbol("y"), sympy.Symbol("k")
    minimal = sympy.minimal_polynomial(new, k)
    at_old = sympy.together(minimal.subs(k, old.subs(root, y)))
    vanishes = sympy.rem(sympy.numer(at_old), root.poly.as_expr().subs(root.poly.gen, y), y) == 0
    value = complex(old.evalf(30))
    return vanishes and abs(numeric(new) - value) <= 1e-12 * max(1.0, abs(value))


@pytest.mark.parametrize("loop", LOOPS, ids=lambda loop: f"{loop.num.as_expr()} / {loop.den.as_expr()}")
def test_exact_rules_equal_the_sympy_oracle(loop: OpenLoop) -> None:
    ours = _ExactLoop.build(loop.den, loop.num)
    oracle = OracleLoop.build(loop.den, loop.num)
    for name, expected in fields(oracle).items():
        assert fields(ours)[name] == expected, name
    ours_gains, oracle_gains = gains(ours), gains(oracle)
    assert len(ours_gains) == len(oracle_gains)
    assert all(same_number(a, b) for a, b in zip(ours_gains, oracle_gains)), (ours_gains, oracle_gains)
    assert ours.breakaway_gains == pytest.approx(oracle.breakaway_gains, rel=1e-12)
    assert ours.crossing_gains == pytest.approx(oracle.crossing_gains, rel=1e-12)
