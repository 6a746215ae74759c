"""The sympy versions the library's shortcuts were tested with, and its mend of sympy 1.14's factor cache."""

from __future__ import annotations

import json
import math
import random
import subprocess
import sys

import numpy as np
import pytest
import sympy

import rootlocus as rl
from rootlocus.routh import stable_gain_range
from rootlocus.sympyversions import FACTOR_CACHE_BUG, mend_factor_cache, sympy_version_key

THIS_SYMPY_HAS_THE_BUG = sympy_version_key(sympy.__version__) == FACTOR_CACHE_BUG


def _fermat_splittable(count: int, seed: int) -> list[int]:
    """Products of two close composites, each of two primes above sympy's trial-division limit:
    the integers whose partial factorisation hands sympy 1.14's cache a composite part."""
    rng = random.Random(seed)
    numbers = []
    for _ in range(count):
        first = sympy.nextprime(rng.randrange(2**40, 2**41)) * sympy.nextprime(rng.randrange(2**40, 2**41))
        numbers.append(first * (first + 2 * rng.randrange(1, 50)))
    return numbers


NUMBERS = [25 * 10**98 + 1, 978188756923448938700236182276357436, *_fermat_splittable(12, seed=1)]


def _square_roots_failing_without_the_mend(numbers: list[int]) -> list[int]:
    """The numbers whose ``sympy.sqrt`` raises ValueError in a fresh Python with plain sympy."""
    program = (
        "import json, sys, sympy\n"
        "failing = []\n"
        "for n in json.loads(sys.stdin.read()):\n"
        "    try:\n"
        "        sympy.sqrt(sympy.Integer(n))\n"
        "    except ValueError:\n"
        "        failing.append(n)\n"
        "print(json.dumps(failing))\n")
    done = subprocess.run([sys.executable, "-c", program], input=json.dumps(numbers),
                          capture_output=True, text=True, timeout=120, check=True)
    return json.loads(done.stdout)


def test_the_mend_is_applied_exactly_where_sympy_has_the_bug():
    failing = _square_roots_failing_without_the_mend(NUMBERS)
    assert bool(failing) == THIS_SYMPY_HAS_THE_BUG, (
        f"sympy {sympy.__version__}: {len(failing)} of {len(NUMBERS)} square roots fail without "
        "the mend; FACTOR_CACHE_BUG must name the versions that need it")
    if THIS_SYMPY_HAS_THE_BUG:
        assert 25 * 10**98 + 1 in failing and len(failing) > 2
    assert mend_factor_cache() is THIS_SYMPY_HAS_THE_BUG
    assert mend_factor_cache() is THIS_SYMPY_HAS_THE_BUG  # a second call changes nothing


@pytest.mark.parametrize("n", NUMBERS)
def test_with_the_mend_square_roots_and_partial_factorisations_are_right(n):
    root = sympy.sqrt(sympy.Integer(n))
    assert root**2 == n
    factors = sympy.factorint(n, limit=2**15)
    assert math.prod(p**e for p, e in factors.items()) == n
    assert sympy.factorint(n, limit=2**15) == factors  # the same again, from whatever was cached


def test_the_mended_cache_remembers_only_prime_factors():
    from sympy.ntheory.factor_ import factor_cache

    for n in NUMBERS:
        sympy.sqrt(sympy.Integer(n))
    remembered = list(factor_cache)
    assert remembered, "the cache remembers nothing: the check below would be empty"
    for key in remembered:
        factor = factor_cache.get(key)
        assert key % factor == 0 and sympy.isprime(factor)


def test_exact_rules_of_a_loop_whose_discriminant_sympy_1_14_could_not_take_the_root_of():
    loop = rl.OpenLoop(num=1, den=rl.s**2 + rl.s - sympy.Rational(25 * 10**98, 4))
    rules = rl.evans_rules(loop)
    assert sorted(float(p) for p in rules.poles) == pytest.approx(
        sorted(np.roots(loop.den_array).real), rel=1e-12)
    (point,) = rules.breakaway_points
    assert point.s == sympy.Rational(-1, 2) and point.gain == sympy.Rational(25 * 10**98 + 1, 4)
    assert stable_gain_range(loop) == sympy.Interval.open(sympy.Rational(25 * 10**98, 4), sympy.oo)
    assert "breakaway points: s = -1/2" in rules.summary()
