"""Per-student variants of the lessons' flight condition, drawn reproducibly and kept on story.

A *variant family* is a set of parameter ranges around
:func:`rootlocus.aircraft.example_flight_condition`: each varied stability derivative takes a
value on a decimal grid ``low, low + step, ..., high`` (so every value is an exact rational
that prints as a short decimal), every other symbol keeps its nominal value. The default family
(:func:`default_family`) varies

===========  ===================  =========  ===============================================
symbol       range                nominal    physical meaning
===========  ===================  =========  ===============================================
``V_N``      90 ... 110 m/s       100        airspeed of the jet transport's cruise point
``L_alpha``  110 ... 140 m/s^2    125        lift slope (times dynamic pressure over mass)
``M_alpha``  -9.5 ... -6.5 1/s^2  -7.988     static stability: static margin times lift slope
                                             over pitch inertia (more negative: cg forward)
``M_q``      -1.6 ... -1.0 1/s    -1.301     pitch damping (tail volume)
``D_V``      0.015 ... 0.022 1/s  0.01868    speed damping, 2 g / (V_N L/D): L/D 8 to 15
``L_V``      0.17 ... 0.2 1/s     0.185      lift per speed, about 2 g / V_N in level flight
``M_dE``     -6 ... -4 1/s^2      -5         elevator effectiveness
===========  ===================  =========  ===============================================

A draw keeps the lessons' story when all of the following hold (:func:`story_problems`; the
bounds are those of :class:`StoryBounds`):

* the full model has two oscillatory pairs, a phugoid with damping ratio in [0.03, 0.15]
  (lightly damped; nominal 0.069) and a short period with damping ratio in [0.3, 0.6]
  (well damped; nominal 0.41), and the short period's natural frequency is at least 12 times
  the phugoid's (nominal 25): the modes are well separated;
* every root-locus split the lessons draw (:func:`lesson_splits`) has the same signature as the
  nominal one: as many real and complex poles and zeros, as many real breakaway points and
  positive-frequency imaginary-axis crossings on each of the k > 0 and k < 0 loci, and the same
  count of asymptotes;
* no split is degenerate: no two poles and no pole and zero within 1e-6 (relative) of each
  other, no root common to d(s) and n(s) (the nominal D_V split has a zero 4e-4 from a pole:
  that near-cancellation is part of the story, and its signature keeps it);
* the exercises' what-if conditions (:data:`LESSON_SCENARIOS`) still behave as the lessons say.

Draws are reproducible from a student id and a course secret and from nothing else:
candidate number ``attempt`` of a student takes, for each varied symbol, the grid index
HMAC-SHA256(secret, [family id, student id, attempt, symbol]) modulo the grid size;
:func:`variant_for` returns the first candidate that keeps the story (a rejection loop of
at most ``family.max_tries`` candidates).

Examples
--------
>>> from rootlocus.aircraft import M_q
>>> variant = variant_for("s1234567", "a course secret kept by the instructor")
>>> variant == variant_for("s1234567", "a course secret kept by the instructor")
True
>>> variant.decimal("M_q"), variant.decimal("D_V")
('-1.191', '0.0202')
>>> float(variant.condition()[M_q]) == float(variant.value("M_q"))
True
>>> story_problems(variant.condition())
()
"""

from __future__ import annotations

import functools
import hashlib
import hmac
import json
import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from decimal import Decimal
from types import MappingProxyType
from typing import Any

import sympy

from . import aircraft, doubles
from .arguments import require, require_openloop
from .aircraft import (D_V, L_alpha, L_V, M_alpha, M_dE, M_q, V_N, characteristic_polynomial,
                       example_flight_condition, g, longitudinal_matrix, phugoid_polynomial,
                       short_period_polynomial)
from .errors import ArgumentTypeError, RootLocusError, VariantError, VariantFamilyTooTightError
from .evans import evans_rules
from .feedback import pitch_rate_loop
from .modes import modes
from .openloop import OpenLoop
from .scalars import finite_real, not_a_number
from .split import split
from .symbols import s

#: Shortest course secret accepted, in bytes (a short one lets students guess the draws).
MIN_SECRET_BYTES = 16

#: Most significant digits a bound or step of a :class:`ParameterRange` may have (a double
#: carries 17).
MAX_DECIMAL_DIGITS = 30

_REAL_RTOL = 1e-7
_NEAR_RTOL = 1e-6

_MAKE_FAMILY = ("make one with VariantFamily(ranges=(ParameterRange(symbol, low, high, step), ...)) "
                "or default_family()")
_MAKE_RANGES = "give one ParameterRange(symbol, low, high, step) per varied symbol"
_MAKE_BOUNDS = "make them with StoryBounds(...) or leave the default"
_MAKE_SCENARIOS = "give Scenario(description, changes, holds) objects, as LESSON_SCENARIOS holds"


@dataclass(frozen=True)
class ParameterRange:
    """The values one stability derivative may take: ``low, low + step, ..., high``.

    Parameters
    ----------
    symbol
        A symbol of :mod:`rootlocus.aircraft` (one of the flight condition's keys).
    low, high
        The ends of the range, inclusive; ``low < high``.
    step
        The grid spacing, positive; ``high - low`` must be a whole number of steps.

    Give the numbers as decimal strings (``"-1.6"``) or integers: they are kept as exact
    rationals, so every value of the grid prints as a short decimal.

    Raises
    ------
    VariantError
        If a bound is not a finite decimal within the range of double precision with at most
        :data:`MAX_DECIMAL_DIGITS` significant digits, the range is empty or the step does not
        divide it.

    Examples
    --------
    >>> from rootlocus.aircraft import M_q
    >>> grid = ParameterRange(M_q, "-1.6", "-1.0", "0.001")
    >>> grid.count, grid.value(0), grid.value(grid.count - 1)
    (601, -8/5, -1)
    >>> ParameterRange(M_q, "-1.0", "-1.6", "0.001")
    Traceback (most recent call last):
    ...
    rootlocus.errors.VariantError: the range of M_q is empty: low -1.0 is not below high -1.6; give low < high
    """

    symbol: sympy.Symbol
    low: sympy.Rational
    high: sympy.Rational
    step: sympy.Rational

    def __init__(self, symbol: sympy.Symbol, low: str | int, high: str | int,
                 step: str | int) -> None:
        if not isinstance(symbol, sympy.Symbol):
            raise VariantError(f"a parameter range needs a sympy Symbol, not {symbol!r}; use the "
                               "symbols of rootlocus.aircraft")
        name = symbol.name
        low_q = _decimal_rational(low, f"low of {name}")
        high_q = _decimal_rational(high, f"high of {name}")
        step_q = _decimal_rational(step, f"step of {name}")
        if low_q >= high_q:
            raise VariantError(f"the range of {name} is empty: low {low} is not below high "
                               f"{high}; give low < high")
        if step_q <= 0:
            raise VariantError(f"the step of {name} is {step}; give a positive step")
        if ((high_q - low_q) / step_q).q != 1:
            raise VariantError(f"the step {step} of {name} does not divide the range "
                               f"{low} ... {high} into whole steps; pick a step that does")
        object.__setattr__(self, "symbol", symbol)
        object.__setattr__(self, "low", low_q)
        object.__setattr__(self, "high", high_q)
        object.__setattr__(self, "step", step_q)

    @property
    def count(self) -> int:
        """How many values the grid has (both ends included)."""
        return int((self.high - self.low) / self.step) + 1

    def value(self, index: int) -> sympy.Rational:
        """The ``index``-th value of the grid, exactly (0 is ``low``).

        Parameters
        ----------
        index
            A position in the grid: an int (or a numpy or sympy integer) from 0 to
            ``count - 1``.

        Raises
        ------
        VariantError
            If ``index`` is not a whole number (a float, even 2.0, a Fraction, an array, a
            boolean, a string) or lies outside the grid.

        Examples
        --------
        >>> from rootlocus.aircraft import M_q
        >>> ParameterRange(M_q, "-1.6", "-1.0", "0.001").value(0.5)
        Traceback (most recent call last):
        ...
        rootlocus.errors.VariantError: the index into the grid of M_q is 0.5, not a whole number; give an int from 0 to 600
        """
        how = f"give an int from 0 to {self.count - 1}"
        position = _whole_number(index, f"the index into the grid of {self.symbol.name}", how)
        if not 0 <= position < self.count:
            raise VariantError(f"index {position} is outside the grid of {self.symbol.name} "
                               f"(0 ... {self.count - 1}); {how}")
        return self.low + position * self.step


@dataclass(frozen=True)
class StoryBounds:
    """What "keeps the lessons' story" means for the modes of the full model.

    Attributes
    ----------
    phugoid_damping
        Allowed damping ratio of the phugoid, (low, high): lightly damped.
    short_period_damping
        Allowed damping ratio of the short period, (low, high): well damped.
    frequency_ratio
        Smallest allowed ratio of the short period's natural frequency to the phugoid's.

    The bounds are kept as floats (a list of two numbers as a tuple).

    Raises
    ------
    VariantError
        If a damping range is not two real numbers (low, high) with low <= high, or the
        frequency ratio is not a finite real number at least 0 (strings are never parsed,
        booleans are not numbers).

    Examples
    --------
    >>> StoryBounds().phugoid_damping
    (0.03, 0.15)
    >>> StoryBounds(frequency_ratio="12")
    Traceback (most recent call last):
    ...
    rootlocus.errors.VariantError: StoryBounds' frequency_ratio is '12'; pass a real number (strings are never parsed)
    """

    phugoid_damping: tuple[float, float] = (0.03, 0.15)
    short_period_damping: tuple[float, float] = (0.3, 0.6)
    frequency_ratio: float = 12.0

    def __post_init__(self) -> None:
        for name in ("phugoid_damping", "short_period_damping"):
            object.__setattr__(self, name, _damping_range(getattr(self, name), name))
        ratio = finite_real(self.frequency_ratio, "StoryBounds' frequency_ratio", VariantError)
        if ratio < 0:
            raise VariantError(f"StoryBounds' frequency_ratio is {self.frequency_ratio!r}; give the "
                               "smallest allowed ratio of the modes' natural frequencies, at least 0")
        object.__setattr__(self, "frequency_ratio", ratio)


def _damping_range(value: Any, name: str) -> tuple[float, float]:
    """A (low, high) pair of damping ratios as floats, or VariantError naming StoryBounds' ``name``."""
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise VariantError(f"StoryBounds' {name} is {value!r}; give (low, high), two real numbers "
                           "with low <= high")
    low, high = (finite_real(end, f"the {label} end of StoryBounds' {name}", VariantError)
                 for end, label in zip(value, ("low", "high")))
    if low > high:
        raise VariantError(f"StoryBounds' {name} is {value!r}, an empty range; give (low, high) "
                           "with low <= high")
    return low, high


@dataclass(frozen=True)
class Scenario:
    """A what-if of an exercise: some symbols changed, and what must then be true.

    Attributes
    ----------
    description
        The exercise's claim, in words (used in :func:`story_problems`' messages).
    changes
        Symbol -> value replacing the variant's value.
    holds
        A pure function of the changed flight condition, True when the claim holds.

    Raises
    ------
    VariantError
        If the description is not a string, the changes are not a mapping of sympy Symbols to
        finite real numbers, or ``holds`` cannot be called.
    """

    description: str
    changes: Mapping[sympy.Symbol, sympy.Rational] = field(hash=False)
    holds: Callable[[Mapping[sympy.Symbol, sympy.Expr]], bool] = field(hash=False)

    def __post_init__(self) -> None:
        if not isinstance(self.description, str):
            raise VariantError(f"a scenario's description is {self.description!r}; give the "
                               "exercise's claim in words, as a string")
        if not isinstance(self.changes, Mapping):
            raise VariantError(f"the changes of scenario {self.description!r} are "
                               f"{type(self.changes).__name__}; give a mapping symbol -> value, "
                               "such as {M_alpha: sympy.Rational(5, 2)}")
        for symbol, value in self.changes.items():
            if not isinstance(symbol, sympy.Symbol):
                raise VariantError(f"scenario {self.description!r} changes {symbol!r}, not a "
                                   "sympy Symbol; use the symbols of rootlocus.aircraft")
            finite_real(value, f"the value of {symbol.name} in scenario {self.description!r}",
                        VariantError)
        if not callable(self.holds):
            raise VariantError(f"the holds of scenario {self.description!r} is {self.holds!r}; give "
                               "a function of the changed flight condition returning True when "
                               "the claim holds")


def _short_period_diverges(condition: Mapping[sympy.Symbol, sympy.Expr]) -> bool:
    found = modes(_roots(short_period_polynomial(), condition))
    signs = sorted(mode.real_part > 0 for mode in found if mode.kind == "real")
    return len(found) == 2 and signs == [False, True]


def _two_oscillatory_pairs(condition: Mapping[sympy.Symbol, sympy.Expr]) -> bool:
    found = modes(_roots(_delta_lon(), condition))
    return sum(mode.kind == "oscillatory" for mode in found) == 2


def _phugoid_overdamped(condition: Mapping[sympy.Symbol, sympy.Expr]) -> bool:
    return all(mode.kind == "real"
               for mode in modes(_roots(phugoid_polynomial(), condition)))


#: The lessons' exercises that change the airplane: each must still tell its story.
LESSON_SCENARIOS: tuple[Scenario, ...] = (
    Scenario("with M_alpha = 5/2 the short-period approximation has one diverging and one "
             "converging real root", MappingProxyType({M_alpha: sympy.Rational(5, 2)}),
             _short_period_diverges),
    Scenario("with M_alpha = -4 (cg moved aft) the full model still has a phugoid and a short "
             "period", MappingProxyType({M_alpha: sympy.Integer(-4)}), _two_oscillatory_pairs),
    Scenario("with D_V = 3/10 the phugoid approximation's roots are real",
             MappingProxyType({D_V: sympy.Rational(3, 10)}), _phugoid_overdamped),
)


@dataclass(frozen=True)
class VariantFamily:
    """The flight conditions students may get: ranges around the nominal condition, and a story.

    Attributes
    ----------
    ranges
        One :class:`ParameterRange` per varied symbol (each symbol at most once).
    bounds
        The bounds on the modes (:class:`StoryBounds`).
    scenarios
        The exercises' what-ifs that every variant must keep (:data:`LESSON_SCENARIOS`).
    max_tries
        How many candidates :func:`variant_for` draws before it gives up (an int, or a numpy
        or sympy integer kept as an int).
    family_id
        A name that enters every draw: changing it gives every student a new variant.

    Raises
    ------
    VariantError
        If a symbol is varied twice or is not one of the nominal flight condition's symbols,
        ``max_tries`` is not a positive integer, or ``family_id`` is not a string that can be
        encoded as UTF-8.
    ArgumentTypeError
        If ``ranges`` is not a tuple (or list) of :class:`ParameterRange`, ``bounds`` is not a
        :class:`StoryBounds`, or ``scenarios`` is not a tuple (or list) of :class:`Scenario`.
        A list is kept as a tuple.

    Examples
    --------
    >>> VariantFamily(ranges=None)
    Traceback (most recent call last):
    ...
    rootlocus.errors.ArgumentTypeError: VariantFamily(ranges=...) takes a tuple of ParameterRange, not NoneType; give one ParameterRange(symbol, low, high, step) per varied symbol
    """

    ranges: tuple[ParameterRange, ...]
    bounds: StoryBounds = StoryBounds()
    scenarios: tuple[Scenario, ...] = LESSON_SCENARIOS
    max_tries: int = 100
    family_id: str = "rootlocus-flight-condition-1"

    def __post_init__(self) -> None:
        object.__setattr__(self, "ranges", _tuple_of(self.ranges, ParameterRange,
                                                     "VariantFamily(ranges=...)", _MAKE_RANGES))
        require(self.bounds, StoryBounds, "VariantFamily(bounds=...)", _MAKE_BOUNDS)
        object.__setattr__(self, "scenarios", _tuple_of(self.scenarios, Scenario,
                                                        "VariantFamily(scenarios=...)",
                                                        _MAKE_SCENARIOS))
        if not isinstance(self.family_id, str):
            raise VariantError(f"the family id is {self.family_id!r}; give a string naming the "
                               "family (changing it gives every student a new variant)")
        _utf8(self.family_id, "the family id", "give a name of ordinary characters")
        known = set(example_flight_condition())
        names = [r.symbol.name for r in self.ranges]
        if not self.ranges:
            raise VariantError("a variant family needs at least one parameter range")
        for grid in self.ranges:
            if grid.symbol not in known:
                raise VariantError(f"{grid.symbol.name} is not a symbol of the flight condition; "
                                   f"vary one of {', '.join(sorted(x.name for x in known))}")
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise VariantError(f"{', '.join(duplicates)} is varied more than once; give one "
                               "range per symbol")
        tries = _whole_number(self.max_tries, "max_tries", "give a positive integer")
        if tries < 1:
            raise VariantError(f"max_tries is {self.max_tries!r}; give a positive integer")
        object.__setattr__(self, "max_tries", tries)

    def range_of(self, name: str) -> ParameterRange:
        """The range of the symbol called ``name``."""
        for grid in self.ranges:
            if grid.symbol.name == name:
                return grid
        raise VariantError(f"{name} is not varied in this family; it varies "
                           f"{', '.join(r.symbol.name for r in self.ranges)}")


def _tuple_of(values: Any, kind: type, where: str, how: str) -> tuple:
    """``values`` as a tuple if it is a tuple or list of ``kind``, else ArgumentTypeError."""
    if not isinstance(values, (tuple, list)):
        raise ArgumentTypeError(f"{where} takes a tuple of {kind.__name__}, not "
                                f"{type(values).__name__}; {how}")
    for position, item in enumerate(values):
        if not isinstance(item, kind):
            raise ArgumentTypeError(f"{where} takes a tuple of {kind.__name__}, but item "
                                    f"{position} is {type(item).__name__}; {how}")
    return tuple(values)


def default_family() -> VariantFamily:
    """The course's variant family (the ranges of the module's table).

    Examples
    --------
    >>> [grid.symbol.name for grid in default_family().ranges]
    ['V_N', 'L_alpha', 'M_alpha', 'M_q', 'D_V', 'L_V', 'M_dE']
    """
    return VariantFamily(ranges=(
        ParameterRange(V_N, "90", "110", "1"),
        ParameterRange(L_alpha, "110", "140", "1"),
        ParameterRange(M_alpha, "-9.5", "-6.5", "0.01"),
        ParameterRange(M_q, "-1.6", "-1.0", "0.001"),
        ParameterRange(D_V, "0.015", "0.022", "0.0001"),
        ParameterRange(L_V, "0.17", "0.2", "0.001"),
        ParameterRange(M_dE, "-6", "-4", "0.1"),
    ))


@dataclass(frozen=True)
class Variant:
    """One student's flight condition: the varied symbols' values, exactly.

    Attributes
    ----------
    values
        (symbol name, value) per varied symbol, in the family's order; values are exact
        rationals on the family's decimal grid.
    attempt
        Which candidate of the rejection loop this is (0 for the first); kept as an int.

    Raises
    ------
    VariantError
        If a value is not a (name, number) pair with the name of a symbol of the flight
        condition and a finite real number, or ``attempt`` is not a whole number at least 0.
    """

    values: tuple[tuple[str, sympy.Rational], ...]
    attempt: int

    def __post_init__(self) -> None:
        if not isinstance(self.values, (tuple, list)):
            raise VariantError(f"a variant's values are {type(self.values).__name__}; give "
                               "(symbol name, value) pairs, such as (('M_q', "
                               "sympy.Rational(-13, 10)),)")
        names = {symbol.name for symbol in example_flight_condition()}
        for pair in self.values:
            if not (isinstance(pair, tuple) and len(pair) == 2 and isinstance(pair[0], str)
                    and pair[0] in names):
                raise VariantError(f"a variant's value {pair!r} is not a (symbol name, value) pair "
                                   f"of the flight condition; name one of {', '.join(sorted(names))}")
            finite_real(pair[1], f"the variant's {pair[0]}", VariantError)
        object.__setattr__(self, "values", tuple(self.values))
        object.__setattr__(self, "attempt", _attempt(self.attempt))

    def value(self, name: str) -> sympy.Rational:
        """The value of the varied symbol called ``name``."""
        for key, value in self.values:
            if key == name:
                return value
        raise VariantError(f"{name} is not varied in this variant; it varies "
                           f"{', '.join(key for key, _ in self.values)}")

    def decimal(self, name: str) -> str:
        """The value of ``name`` as a short exact decimal string (for the lesson's text).

        Examples
        --------
        >>> Variant(values=(("M_q", sympy.Rational(-1301, 1000)),), attempt=0).decimal("M_q")
        '-1.301'
        """
        return decimal_text(self.value(name))

    def condition(self) -> Mapping[sympy.Symbol, sympy.Rational]:
        """The full flight condition: the nominal one with the varied symbols replaced (read-only)."""
        condition = dict(example_flight_condition())
        by_name = {symbol.name: symbol for symbol in condition}
        for name, value in self.values:
            condition[by_name[name]] = value
        return MappingProxyType(condition)


def _exact_rational(value: Any) -> sympy.Rational:
    """``value`` as a sympy Rational: an int, a Fraction, a sympy Rational, a finite Decimal, or
    a finite float (exactly, as its binary value), or VariantError."""
    if isinstance(value, numbers.Rational) and not_a_number(value) is None:
        return sympy.Rational(value)
    if isinstance(value, (float, sympy.Float)) and math.isfinite(float(value)):
        return sympy.Rational(value)
    if isinstance(value, Decimal) and value.is_finite():
        numerator, denominator = value.as_integer_ratio()
        return sympy.Rational(numerator, denominator)
    raise VariantError(f"{value!r} is not a finite rational number; decimal_text takes an int, "
                       "a Fraction, a sympy Rational, a Decimal or a finite float (strings are never "
                       "parsed)")


def decimal_text(value: sympy.Rational) -> str:
    """A rational with a terminating decimal expansion, written out exactly.

    Raises
    ------
    VariantError
        If the expansion does not terminate (the denominator has a prime factor other than 2, 5),
        or ``value`` is not a finite rational number (NaN, an infinity, a complex number, a
        string, a boolean).

    Examples
    --------
    >>> decimal_text(sympy.Rational(1868, 100000)), decimal_text(sympy.Integer(100))
    ('0.01868', '100')
    """
    rational = _exact_rational(value)
    q = int(rational.q)
    twos = fives = 0
    while q % 2 == 0:
        q //= 2
        twos += 1
    while q % 5 == 0:
        q //= 5
        fives += 1
    if q != 1:
        raise VariantError(f"{rational} has no finite decimal expansion; keep variant values on "
                           "a decimal grid")
    digits = max(twos, fives)
    text = format(Decimal(int(rational.p)) / Decimal(int(rational.q)), "f")
    if digits and "." in text:
        text = text.rstrip("0").rstrip(".")
    return text


def draw(student_id: str, secret: str | bytes, family: VariantFamily, attempt: int) -> Variant:
    """Candidate number ``attempt`` of a student, before any story check.

    Each varied symbol takes the grid index HMAC-SHA256(secret, message) mod grid size, where
    the message is the JSON array [family id, student id, attempt, symbol name].

    Raises
    ------
    VariantError
        For an empty student id, a secret shorter than :data:`MIN_SECRET_BYTES`, a student id
        or secret that is not valid text (a str that cannot be encoded as UTF-8), or an
        ``attempt`` that is not a whole number at least 0 (an int or a numpy or sympy integer;
        a boolean or a float is not a candidate's number).
    ArgumentTypeError
        If ``family`` is not a :class:`VariantFamily`.

    Examples
    --------
    >>> family = default_family()
    >>> draw("ada", "0123456789abcdef", family, 0) != draw("ada", "0123456789abcdef", family, 1)
    True
    """
    require(family, VariantFamily, "draw", _MAKE_FAMILY)
    key = _secret_bytes(secret)
    student = _student_id(student_id)
    number = _attempt(attempt)
    values = []
    for grid in family.ranges:
        message = json.dumps([family.family_id, student, number, grid.symbol.name],
                             ensure_ascii=False).encode("utf-8")
        digest = hmac.new(key, message, hashlib.sha256).digest()
        values.append((grid.symbol.name, grid.value(int.from_bytes(digest, "big") % grid.count)))
    return Variant(values=tuple(values), attempt=number)


def variant_for(student_id: str, secret: str | bytes,
                family: VariantFamily | None = None) -> Variant:
    """The student's variant: the first candidate of :func:`draw` that keeps the lessons' story.

    Parameters
    ----------
    student_id
        The student's id from the roster (any non-empty string; it is used exactly as given).
    secret
        The course secret kept by the instructor, at least :data:`MIN_SECRET_BYTES` bytes.
    family
        The family to draw from; :func:`default_family` when omitted.

    Returns
    -------
    Variant

    Raises
    ------
    VariantError
        For an empty student id, a short secret, or a student id or secret that cannot be
        encoded as UTF-8.
    ArgumentTypeError
        If ``family`` is given and is not a :class:`VariantFamily`.
    VariantFamilyTooTightError
        If none of ``family.max_tries`` candidates keeps the story; the message gives the
        reasons the last candidates were refused, so the ranges can be widened.

    Examples
    --------
    >>> variant_for("ada", "0123456789abcdef").attempt >= 0
    True
    """
    chosen = default_family() if family is None else require(family, VariantFamily, "variant_for",
                                                             _MAKE_FAMILY)
    reasons: dict[str, int] = {}
    for attempt in range(chosen.max_tries):
        candidate = draw(student_id, secret, chosen, attempt)
        problems = story_problems(candidate.condition(), chosen.bounds, chosen.scenarios)
        if not problems:
            return candidate
        for problem in problems:
            reasons[problem] = reasons.get(problem, 0) + 1
    common = sorted(reasons.items(), key=lambda item: -item[1])[:3]
    raise VariantFamilyTooTightError(
        f"none of {chosen.max_tries} draws for student {student_id!r} kept the lessons' story; "
        "the most common reasons: " + "; ".join(f"{text} ({count}x)" for text, count in common)
        + ". Narrow the ranges towards the nominal flight condition, loosen the story bounds, "
        "or allow more tries")


# ------------------------------------------------------------------ the story


@dataclass(frozen=True)
class SplitSignature:
    """The qualitative shape of one root locus, for k > 0 and for k < 0.

    Attributes
    ----------
    real_poles, complex_poles, real_zeros, complex_zeros
        Counts of the roots of d(s) and of n(s).
    breakaways
        Real breakaway points on the (k > 0, k < 0) loci.
    crossings
        Imaginary-axis crossings at omega > 0 on the (k > 0, k < 0) loci.
    asymptotes
        Number of branches going to infinity.
    """

    real_poles: int
    complex_poles: int
    real_zeros: int
    complex_zeros: int
    breakaways: tuple[int, int]
    crossings: tuple[int, int]
    asymptotes: int


@dataclass(frozen=True)
class LessonSplit:
    """A root locus the lessons draw: a polynomial split as d(s) + k n(s) on a parameter.

    Attributes
    ----------
    name
        Words naming it (in messages).
    loop
        The symbolic open loop n(s)/d(s) (symbols of :mod:`rootlocus.aircraft` in it).
    """

    name: str
    loop: OpenLoop

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise VariantError(f"a lesson split's name is {self.name!r}; give words naming it, as "
                               "a string")
        require_openloop(self.loop, "LessonSplit")

    def numeric(self, condition: Mapping[sympy.Symbol, sympy.Expr]) -> OpenLoop:
        """The open loop with the numbers of ``condition`` in it, as floats.

        Examples
        --------
        >>> split = lesson_splits()[0]
        >>> split.numeric(example_flight_condition()).num_array.round(4).tolist()
        [1.0, 2.551, 9.6142, 0.0]
        """
        num = numeric_coefficients(self.loop.num, condition)
        den = numeric_coefficients(self.loop.den, condition)
        return OpenLoop(num=_float_poly(num), den=_float_poly(den))


def numeric_coefficients(poly: sympy.Poly, condition: Mapping[sympy.Symbol, sympy.Expr]) -> list[float]:
    """The coefficients of a polynomial in ``s`` (highest power first) at a flight condition, as floats.

    The coefficients are compiled once per polynomial (``sympy.lambdify``), so evaluating them
    for many conditions is cheap.

    Raises
    ------
    ArgumentTypeError
        If ``poly`` is not a sympy Poly.
    VariantError
        If ``condition`` is not a mapping, has no value for a symbol of ``poly``, a value is not a finite real
        number (strings are never parsed, booleans are not numbers), or the coefficients are
        not finite there (a division by a zero V_N, an overflow).

    Examples
    --------
    >>> numeric_coefficients(phugoid_polynomial(), example_flight_condition())
    [1.0, 0.01868, 0.0181485]
    """
    require(poly, sympy.Poly, "numeric_coefficients", "make one with sympy.Poly(expression, s), as "
            "rootlocus.aircraft's polynomials are")
    _flight_condition(condition)
    symbols, evaluate = _compiled(poly)
    missing = [x.name for x in symbols if x not in condition]
    if missing:
        raise VariantError(f"the flight condition has no value for {', '.join(missing)}; give "
                           "a number for every symbol of the model")
    values = [finite_real(condition[x], f"the flight condition's {x.name}", VariantError)
              for x in symbols]
    try:
        coefficients = [float(c) for c in evaluate(*values)]
    except (ZeroDivisionError, OverflowError) as error:
        raise VariantError(f"the flight condition gives {poly.as_expr()} no finite coefficients "
                           f"({error}); {_CONDITION_VALUES}") from None
    if not all(math.isfinite(c) for c in coefficients):
        raise VariantError(f"the flight condition gives {poly.as_expr()} coefficients beyond the "
                           f"range of double precision; {_CONDITION_VALUES}")
    return coefficients


_CONDITION_VALUES = "give every symbol a finite real value in ordinary units (V_N not zero)"


def _flight_condition(condition: Any) -> Mapping[sympy.Symbol, Any]:
    """``condition`` itself if it is a mapping (symbol -> value), else VariantError."""
    if not isinstance(condition, Mapping):
        raise VariantError(f"the flight condition is {type(condition).__name__}, not a mapping; "
                           "give one of symbol -> number, as example_flight_condition() and "
                           "Variant.condition() return")
    return condition


def _float_poly(coefficients: Sequence[float]) -> sympy.Poly:
    # sympy Floats (not Python floats) keep sympy from building a new real domain per coefficient
    return sympy.Poly.from_list([sympy.Float(float(c)) for c in coefficients], s, domain=sympy.RR)


@functools.cache
def _delta_lon() -> sympy.Poly:
    return characteristic_polynomial(longitudinal_matrix())


def _roots(poly: sympy.Poly, condition: Mapping[sympy.Symbol, sympy.Expr]) -> list[complex]:
    return [complex(r) for r in doubles.roots(numeric_coefficients(poly, condition), "the polynomial")]


@functools.cache
def _compiled(poly: sympy.Poly) -> tuple[tuple[sympy.Symbol, ...], Callable[..., list[float]]]:
    symbols = tuple(sorted(poly.free_symbols - {s}, key=lambda x: x.name))
    return symbols, sympy.lambdify(symbols, [sympy.expand(c) for c in poly.all_coeffs()], "math")


@functools.cache
def lesson_splits() -> tuple[LessonSplit, ...]:
    """The parameter splits whose loci the lessons draw, as symbolic open loops.

    The full model Delta_Lon on D_V, L_alpha/V_N, M_alpha and M_q; the quartic's own
    coefficients a0 and a1 (lesson 2); the phugoid approximation on g L_V/V_N and D_V; the
    short-period approximation on M_alpha, M_q and L_alpha/V_N; the pitch-rate loop.

    Examples
    --------
    >>> [split.name for split in lesson_splits()][:2]
    ['full model, k = D_V', 'full model, k = L_alpha/V_N']
    """
    delta = characteristic_polynomial(longitudinal_matrix())
    found = []
    for poly, label, parameters in (
            (delta, "full model", (D_V, L_alpha / V_N, M_alpha, M_q)),
            (phugoid_polynomial(), "phugoid approximation", (g * L_V / V_N, D_V)),
            (short_period_polynomial(), "short-period approximation",
             (M_alpha, M_q, L_alpha / V_N))):
        for k in parameters:
            d, n = split(poly, k)
            found.append(LessonSplit(f"{label}, k = {k}", OpenLoop(num=n, den=d)))
        if label == "full model":
            coefficients = delta.all_coeffs()
            for power, name in ((0, "a0"), (1, "a1")):
                d_expr = delta.as_expr() - coefficients[-1 - power] * s**power
                found.append(LessonSplit(f"quartic, k = {name}", OpenLoop(num=s**power, den=d_expr)))
    found.append(LessonSplit("pitch-rate loop, k = K", pitch_rate_loop()))
    return tuple(found)


def split_signature(loop: OpenLoop) -> tuple[SplitSignature, tuple[str, ...]]:
    """The signature of a numeric open loop, and what makes it degenerate (empty if nothing).

    Raises
    ------
    NotOpenLoopError
        If ``loop`` is not an :class:`~rootlocus.openloop.OpenLoop`.

    Examples
    --------
    >>> signature, problems = split_signature(OpenLoop(num=s + 3, den=s * (s + 1)))
    >>> signature.breakaways, signature.real_poles, problems
    ((2, 0), 2, ())
    >>> split_signature(OpenLoop(num=s + 1, den=(s + 1) * (s + 2)))[1]
    ('d(s) and n(s) share the root -1', 'a zero lies within 1e-6 (relative) of a pole')
    """
    require_openloop(loop, "split_signature")
    rules = evans_rules(loop if loop.is_numeric and not loop.is_exact else OpenLoop(
        num=_float_poly(loop.num_array), den=_float_poly(loop.den_array)))
    poles = [complex(p) for p in rules.poles]
    zeros = [complex(z) for z in rules.zeros]
    problems = [f"d(s) and n(s) share the root {complex(r).real:.4g}"
                + (f"{complex(r).imag:+.4g}j" if abs(complex(r).imag) > 0 else "")
                for r in rules.fixed_roots]
    if _any_close(poles, poles, same=True):
        problems.append("two poles lie within 1e-6 (relative) of each other")
    if _any_close(zeros, poles, same=False):
        problems.append("a zero lies within 1e-6 (relative) of a pole")
    real_points = [b for b in rules.breakaway_points if _is_real(complex(b.s))]
    crossings = [c for c in rules.imaginary_axis_crossings if float(c.omega) > 0]
    signature = SplitSignature(
        real_poles=sum(_is_real(p) for p in poles), complex_poles=sum(not _is_real(p) for p in poles),
        real_zeros=sum(_is_real(z) for z in zeros), complex_zeros=sum(not _is_real(z) for z in zeros),
        breakaways=(sum(float(b.gain) > 0 for b in real_points),
                    sum(float(b.gain) < 0 for b in real_points)),
        crossings=(sum(float(c.gain) > 0 for c in crossings),
                   sum(float(c.gain) < 0 for c in crossings)),
        asymptotes=rules.branches_to_infinity)
    return signature, tuple(problems)


def story_problems(condition: Mapping[sympy.Symbol, sympy.Expr],
                   bounds: StoryBounds = StoryBounds(),
                   scenarios: tuple[Scenario, ...] = LESSON_SCENARIOS) -> tuple[str, ...]:
    """Why a flight condition does not keep the lessons' story (empty when it does).

    Parameters
    ----------
    condition
        Numbers for every symbol of the model (as :meth:`Variant.condition` gives).
    bounds
        The bounds on the modes.
    scenarios
        The exercises' what-ifs to check.

    Returns
    -------
    tuple of str
        One sentence per problem.

    Raises
    ------
    VariantError
        If ``condition`` is not a mapping with a finite real value for every symbol of the
        model, or its polynomials have no finite coefficients.
    ArgumentTypeError
        If ``bounds`` is not a :class:`StoryBounds` or ``scenarios`` is not a tuple (or list)
        of :class:`Scenario`.
    LocusRangeError
        If a split's locus needs gains or roots beyond the range of double precision.

    Examples
    --------
    >>> story_problems(example_flight_condition())
    ()
    >>> from rootlocus.aircraft import M_q
    >>> story_problems({**example_flight_condition(), M_q: sympy.Rational(-4)})[0]
    'the short period has damping ratio 0.73, outside [0.3, 0.6]'
    """
    require(bounds, StoryBounds, "story_problems(bounds=...)", _MAKE_BOUNDS)
    scenarios = _tuple_of(scenarios, Scenario, "story_problems(scenarios=...)", _MAKE_SCENARIOS)
    _flight_condition(condition)
    problems: list[str] = []
    found = modes(_roots(_delta_lon(), condition))
    pairs = [mode for mode in found if mode.kind == "oscillatory"]
    if len(pairs) != 2:
        return ("the full model does not have two oscillatory modes",)
    phugoid, short_period = pairs
    for label, mode, (low, high) in (("phugoid", phugoid, bounds.phugoid_damping),
                                     ("short period", short_period,
                                      bounds.short_period_damping)):
        zeta = float(mode.damping_ratio or 0.0)
        if not low <= zeta <= high:
            problems.append(f"the {label} has damping ratio {zeta:.2f}, outside [{low:g}, {high:g}]")
    ratio = short_period.natural_frequency / phugoid.natural_frequency
    if ratio < bounds.frequency_ratio:
        problems.append(f"the short period is only {ratio:.1f} times faster than the phugoid "
                        f"(at least {bounds.frequency_ratio:g} wanted)")
    nominal = _nominal_signatures()
    for lesson_split, expected in zip(lesson_splits(), nominal):
        signature, degenerate = split_signature(lesson_split.numeric(condition))
        problems.extend(f"{lesson_split.name}: {text}" for text in degenerate)
        if signature != expected:
            problems.append(f"{lesson_split.name}: the locus changes shape ({_difference(expected, signature)})")
    for scenario in scenarios:
        changed = {**condition, **scenario.changes}
        try:
            kept = scenario.holds(changed)
        except RootLocusError:
            kept = False
        if not kept:
            problems.append(f"the exercise's claim fails: {scenario.description}")
    return tuple(problems)


@functools.cache
def _nominal_signatures() -> tuple[SplitSignature, ...]:
    condition = aircraft.example_flight_condition()
    return tuple(split_signature(item.numeric(condition))[0] for item in lesson_splits())


def _difference(expected: SplitSignature, got: SplitSignature) -> str:
    parts = []
    for name in SplitSignature.__dataclass_fields__:
        want, have = getattr(expected, name), getattr(got, name)
        if want != have:
            parts.append(f"{name.replace('_', ' ')} {have} instead of {want}")
    return ", ".join(parts)


def _is_real(root: complex) -> bool:
    return abs(root.imag) <= _REAL_RTOL * max(1.0, abs(root))


def _any_close(first: list[complex], second: list[complex], *, same: bool) -> bool:
    for i, a in enumerate(first):
        for j, b in enumerate(second):
            if same and j <= i:
                continue
            if abs(a - b) <= _NEAR_RTOL * max(abs(a), abs(b), 1e-12):
                return True
    return False


def _decimal_rational(value: str | int, where: str) -> sympy.Rational:
    if isinstance(value, bool) or not isinstance(value, (str, int)):
        raise VariantError(f"the {where} is {value!r}; give a decimal string such as '-1.6' "
                           "or an integer")
    try:
        number = Decimal(value.strip() if isinstance(value, str) else value)
    except ArithmeticError:
        raise VariantError(f"the {where} is {value!r}, not a decimal number; write it like "
                           "'-1.6' or '0.0001'") from None
    if not number.is_finite():
        raise VariantError(f"the {where} is {value!r}; give a finite decimal number")
    if not math.isfinite(float(number)) or (number != 0 and float(number) == 0):
        raise VariantError(f"the {where} is about {number:.4g}, beyond {doubles.RANGE}; give a "
                           "number within it")
    digits = len("".join(map(str, number.as_tuple().digits)).strip("0"))
    if digits > MAX_DECIMAL_DIGITS:
        raise VariantError(f"the {where} has {digits} significant digits, more than "
                           f"{MAX_DECIMAL_DIGITS}; round it to a shorter decimal")
    numerator, denominator = number.as_integer_ratio()
    return sympy.Rational(numerator, denominator)


def _whole_number(value: Any, what: str, how: str) -> int:
    """``value`` as an int if it is a Python, numpy or sympy integer (not a boolean), else
    VariantError saying ``what`` it is and ``how`` to give it."""
    if (kind := not_a_number(value)) is not None:
        raise VariantError(f"{what} is {value!r}, {kind}; {how}")
    if not isinstance(value, numbers.Integral):
        raise VariantError(f"{what} is {value!r}, not a whole number; {how}")
    return int(value)


def _attempt(attempt: Any) -> int:
    """The number of a candidate of the rejection loop, an int at least 0, or VariantError."""
    how = "give the candidate's number in the rejection loop, an int from 0 up"
    number = _whole_number(attempt, "the attempt", how)
    if number < 0:
        raise VariantError(f"the attempt is {attempt!r}; {how}")
    return number


def _secret_bytes(secret: str | bytes) -> bytes:
    if isinstance(secret, str):
        key = _utf8(secret, "the course secret", "give the secret as its file holds it, or as bytes",
                    shown=False)
    elif isinstance(secret, bytes):
        key = secret
    else:
        raise VariantError(f"the course secret is a {type(secret).__name__}; give a str or bytes")
    if len(key) < MIN_SECRET_BYTES:
        raise VariantError(
            f"the course secret has {len(key)} bytes, fewer than {MIN_SECRET_BYTES}; make one with "
            "python -c 'import secrets; print(secrets.token_hex(32))' and keep it from students")
    return key


def _student_id(student_id: str) -> str:
    if not isinstance(student_id, str) or not student_id.strip():
        raise VariantError(f"the student id is {student_id!r}; give the non-empty id of the "
                           "roster")
    _utf8(student_id, "the student id", "give the id as the roster spells it")
    return student_id


def _utf8(text: str, what: str, how: str, *, shown: bool = True) -> bytes:
    """``text`` encoded as UTF-8, or VariantError saying ``what`` is not valid text (it holds a
    lone surrogate); the text itself is in the message only when ``shown``."""
    try:
        return text.encode("utf-8")
    except UnicodeEncodeError as error:
        named = f"{what} {text!r}" if shown else what
        raise VariantError(f"{named} is not valid text: it cannot be encoded as UTF-8 (character "
                           f"{error.start} is a lone surrogate, {text[error.start]!r}); {how}") from None


__all__ = ["MIN_SECRET_BYTES", "MAX_DECIMAL_DIGITS", "ParameterRange", "StoryBounds", "Scenario", "LESSON_SCENARIOS",
           "VariantFamily", "default_family", "Variant", "decimal_text", "draw", "variant_for",
           "SplitSignature", "LessonSplit", "lesson_splits", "split_signature", "story_problems"]
