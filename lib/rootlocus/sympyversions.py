"""The sympy versions the library's few uses of sympy's internals were checked against.

Two shortcuts rely on what sympy does not promise to keep: building a ``CRootOf`` as its private
``CRootOf._new`` does (:mod:`rootlocus.exactroots`), and recognising a Poly that sympy's
constructor would build as is, by its domain, its private order of generators and the precision
of its floats (:func:`rootlocus.openloop.as_polynomial`). Each is taken only with a sympy of
:data:`TESTED_SYMPY`; with any other the public path is taken, slower and with the same results.

It also mends one bug of sympy 1.14 that exact arithmetic on the course's numbers can hit
(:func:`mend_factor_cache`); ``import rootlocus`` applies it.

Examples
--------
>>> is_tested_sympy("1.14.0"), is_tested_sympy("1.15.0rc1"), is_tested_sympy("nonsense")
(True, False, False)
"""

from __future__ import annotations

TESTED_SYMPY: tuple[tuple[int, int], tuple[int, int]] = ((1, 12), (1, 14))
"""The first and last (major, minor) versions of sympy the shortcuts were tested with."""


def is_tested_sympy(version: str) -> bool:
    """True when ``version`` is within :data:`TESTED_SYMPY` (inclusive)."""
    key = sympy_version_key(version)
    low, high = TESTED_SYMPY
    return key is not None and low <= key <= high


FACTOR_CACHE_BUG: tuple[int, int] = (1, 14)
"""The (major, minor) version of sympy whose factor cache :func:`mend_factor_cache` mends."""


def mend_factor_cache() -> bool:
    """Keep sympy 1.14's factor cache from failing on a partial factorisation (sympy issue 28621).

    sympy 1.14 caches the prime factors ``factorint`` finds. When ``factorint`` is asked for a
    partial factorisation (a ``limit``, as ``sqrt`` and every power of an integer ask) and
    Fermat's method splits the number into two parts that are not themselves prime, it hands
    those composite parts to the cache, which refuses them with ``ValueError: ... is not a prime
    factor of ...``. So ``sympy.sqrt(25*10**98 + 1)`` raises, and so does every exact root or
    rule of a loop whose quadratic factor has that discriminant. sympy's fix (caching only
    what is known to be prime) is not released; this applies the same rule to sympy 1.14: the
    cache keeps each prime factor it is given and skips a composite one, instead of raising.
    ``factorint``'s results are unchanged; only what it remembers is.

    Returns True when the mend is in place (installed now or before), False when this sympy
    is not 1.14 or has no such cache, and nothing is changed.

    Examples
    --------
    >>> import sympy
    >>> mend_factor_cache() == (sympy_version_key(sympy.__version__) == FACTOR_CACHE_BUG)
    True
    >>> sympy.sqrt(25 * 10**98 + 1) ** 2 == 25 * 10**98 + 1
    True
    """
    import sympy
    from sympy.ntheory import factor_

    cache_type = getattr(factor_, "FactorCache", None)
    if sympy_version_key(sympy.__version__) != FACTOR_CACHE_BUG or cache_type is None:
        return False
    if getattr(cache_type.add, "mends_sympy_28621", False):
        return True
    remove = factor_.remove

    def add(self, n: int, factors) -> None:  # noqa: ANN001 - sympy's own signature
        for factor in sorted(factors, reverse=True):
            try:
                self[n] = factor
            except ValueError:  # a composite part of a partial factorisation: not remembered
                continue
            n, _ = remove(n, factor)
            n = int(n)

    add.mends_sympy_28621 = True  # type: ignore[attr-defined]
    add.__doc__ = cache_type.add.__doc__
    cache_type.add = add
    return True


def sympy_version_key(version: str) -> tuple[int, int] | None:
    """The (major, minor) of a sympy version string, None when it cannot be read.

    Examples
    --------
    >>> sympy_version_key("1.14.0"), sympy_version_key("1.15.0rc1"), sympy_version_key("x")
    ((1, 14), (1, 15), None)
    """
    parts = version.split(".")
    try:
        return int(parts[0]), int("".join(ch for ch in parts[1] if ch.isdigit()) or "0")
    except (IndexError, ValueError):
        return None


__all__ = ["FACTOR_CACHE_BUG", "TESTED_SYMPY", "is_tested_sympy", "mend_factor_cache",
           "sympy_version_key"]
