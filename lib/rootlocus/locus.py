"""Numeric root locus: the roots of d(s) + K n(s) = 0 traced over K, one branch per root.

:func:`root_locus_map` chooses the gains itself so that the locus is resolved on every scale at
once, which the lecture's systems need: the phugoid lives near |s| ~ 0.1 and the short period
near |s| ~ 3. The gains it picks

* start at K = 0 and grow in |K|, all of one sign (``sign=-1`` gives the complementary locus);
* include every event gain of that sign exactly (breakaway and break-in gains, j-omega
  crossings, and the gain at which a root escapes to infinity when deg n = deg d), as reported
  by :func:`rootlocus.evans.evans_rules`;
* are refined until, along every branch, consecutive roots differ by at most
  :data:`STEP_BOUND` (5 %) relative displacement

  .. math:: |s_{i+1} - s_i| / \\max(\\min(|s_i|, |s_{i+1}|), s_{ref}) \\le 0.05,

  with :math:`s_{ref}` = :data:`S_REF_FACTOR` times the smallest nonzero pole or zero
  magnitude, so that roots near the origin are resolved too (see :func:`relative_steps`);
* end where the branches that leave for infinity are at least :data:`REACH_FACTOR` (10) times
  the largest pole or zero magnitude away, and the others have closed in on their zeros.

Roots are computed for all gains of a batch at once: the first gains as eigenvalues of a stack
of companion matrices, the gains added by refinement by Newton's method from roots interpolated
along the branches of their interval, checked against the coefficients (eigenvalues where the
check fails). Consecutive rows are matched to branches by optimal assignment (least total
squared displacement), solved only where the nearest-neighbour match is ambiguous. Roots that have left for infinity (only possible at the escape gain of a system
with deg n = deg d) are stored as ``inf``.

Examples
--------
>>> from rootlocus import OpenLoop, root_locus_map, s
>>> data = root_locus_map(OpenLoop(num=1, den=s * (s + 1) * (s + 2)))
>>> data.roots.shape[1], float(data.gains[0]), bool(data.resolved)
(3, 0.0, True)
>>> bool(data.max_step <= 0.05), bool(data.reach >= 10)
(True, True)
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import doubles
from .arguments import require_openloop
from .errors import (
    DegenerateLocusError,
    InvalidGainsError,
    LocusRangeError,
)
from .assignment import optimal_assignment
from .geometry import closed_loop_roots, follow_branches, pair_permutations
from .openloop import OpenLoop
from .scalars import finite_reals, locus_sign

#: Largest relative displacement allowed between consecutive roots of a branch.
STEP_BOUND: float = 0.05
#: s_ref, the floor of the step metric's denominator, is this times the smallest nonzero
#: pole or zero magnitude.
S_REF_FACTOR: float = 1e-3
#: Branches that leave for infinity are traced until this many times the largest pole or zero
#: magnitude.
REACH_FACTOR: float = 10.0
#: Most gains :func:`root_locus_map` samples for one sign.
MAX_GAINS: int = 2000

# Branches that end on a zero are traced until they are this close to it, relative to the
# zero's magnitude (or to the smallest nonzero pole or zero magnitude for a zero at the origin).
_ZERO_APPROACH = 0.02
# Refinement splits an offending interval into ceil(_OVERSHOOT * step / STEP_BOUND) pieces,
# at most _MAX_SPLIT, and gives up after _MAX_ROUNDS rounds.
_OVERSHOOT = 1.0
_LATE_OVERSHOOT = 1.5
_MAX_SPLIT = 16
_MAX_ROUNDS = 40
# Distance standing for "unmatchable" where a root is infinite.
_UNMATCHABLE = 1e200
# Points per decade of |K| in the initial geometric grid.
_PER_DECADE = 8
# Rungs of the end gain's ladder tried before the rest.
_FIRST_RUNGS = 5
# Event gains this close (relative) are one event computed twice.
_SAME_GAIN = 1e-12


@dataclass(frozen=True, eq=False)
class LocusData:
    """A computed root locus: gains, the roots at each gain, and how well they resolve it.

    Attributes
    ----------
    openloop : OpenLoop
        The open loop K n(s)/d(s) the locus belongs to.
    sign : int
        +1 for K >= 0, -1 for the complementary locus K <= 0.
    gains : numpy.ndarray
        Shape (m,), float, every entry of sign ``sign`` (or zero), monotone in |K|; for a map
        chosen by :func:`root_locus_map` it starts at 0.
    roots : numpy.ndarray
        Shape (m, n), complex: row i holds the n roots of d(s) + gains[i] n(s), column j is
        branch j, continuous from row to row. A root that has left for infinity is ``inf``.
    poles, zeros : numpy.ndarray
        The roots of d(s) and of n(s) (complex).
    event_gains : tuple of float
        The event gains of this sign that were sampled exactly (a subset of ``gains``).
    s_ref : float
        Floor of the step metric's denominator (see :func:`relative_steps`).
    scale : float
        Largest pole or zero magnitude (1.0 when all of them are zero).
    max_step : float
        Largest relative step between consecutive roots of one branch (steps to or from
        ``inf`` excluded).
    reach : float
        Largest finite root magnitude divided by ``scale``.
    resolved : bool
        True when ``max_step <= STEP_BOUND``; False says the bound could not be met within
        :data:`MAX_GAINS` gains (or, for explicit gains, that the given gains are too coarse).

    Examples
    --------
    >>> from rootlocus import OpenLoop, root_locus_map, s
    >>> data = root_locus_map(OpenLoop(num=s + 3, den=s * (s + 1)), gains=[0, 1, 2])
    >>> import numpy as np
    >>> np.sort_complex(data.roots[1])
    array([-1.-1.41421356j, -1.+1.41421356j])
    >>> bool(data.resolved)
    False
    """

    openloop: OpenLoop
    sign: int
    gains: np.ndarray
    roots: np.ndarray
    poles: np.ndarray
    zeros: np.ndarray
    event_gains: tuple[float, ...]
    s_ref: float
    scale: float
    max_step: float
    reach: float
    resolved: bool


def root_locus_map(openloop: OpenLoop, sign: int = +1,
                   gains: Sequence[float] | np.ndarray | None = None) -> LocusData:
    """Trace the root locus of d(s) + K n(s) = 0 for gains K of one sign.

    Parameters
    ----------
    openloop
        The open loop K n(s)/d(s); its coefficients must be numbers.
    sign
        +1 for the locus K >= 0, -1 for the complementary locus K <= 0.
    gains
        Gains to use exactly, finite, all of sign ``sign`` (zero allowed), in order of growing
        |K|. When omitted the gains are chosen adaptively (see the module notes): every event
        gain of this sign, refinement to :data:`STEP_BOUND` relative steps, at most
        :data:`MAX_GAINS` gains, branches to infinity traced to :data:`REACH_FACTOR` times the
        largest pole or zero magnitude.

    Returns
    -------
    LocusData

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an OpenLoop.
    LocusSignError
        If ``sign`` is not +1 or -1.
    InvalidGainsError
        If ``gains`` is empty, not 1-D, not finite, of the wrong sign or not ordered by |K|.
    SymbolicCoefficientsError
        If the open loop has symbols other than ``s`` in its coefficients.
    DegenerateLocusError
        If d(s) is a constant multiple of n(s) (then d + K n vanishes identically at one gain).

    Examples
    --------
    The lecture's locus for k = a0 has one j-omega crossing, near omega = 0.28:

    >>> from rootlocus import OpenLoop, root_locus_map
    >>> loop = OpenLoop.from_coeffs(num=[1], den=[1, 2.57, 9.68, 0.202, 0])
    >>> data = root_locus_map(loop)
    >>> crossing = [k for k in data.event_gains if abs(k - 0.75) < 0.05]
    >>> row = list(data.gains).index(crossing[0])
    >>> round(float(max(abs(data.roots[row].imag[abs(data.roots[row].real) < 1e-6]))), 2)
    0.28
    >>> negative = root_locus_map(loop, sign=-1)
    >>> bool((negative.gains <= 0).all()), len(negative.gains) <= 2000
    (True, True)
    """
    require_openloop(openloop, "root_locus_map")
    sign = _checked_sign(sign)
    num, den = _aligned_coefficients(openloop)
    scales = _scales(openloop)
    if gains is None:
        scaled = _rescaled(openloop, num, den, scales)
        if scaled is None:
            return _trace(openloop, sign, _event_gains(openloop, sign), scales=scales)
        loop_t, sigma, gain_factor = scaled
        events = _event_gains(loop_t, sign)
        return _unscaled(_trace(loop_t, sign, events), openloop, sigma, gain_factor)
    return _evaluate(openloop, sign, _checked_gains(gains, sign), num, den, scales)


# Coefficients and root magnitudes inside these bounds are traced as they are; beyond them
# the variable and the gain are rescaled first (s = sigma t, K = c K_t).
_PLAIN_ROOT_RANGE = (1e-6, 1e6)
_PLAIN_COEFFICIENT_RANGE = (1e-100, 1e100)


def _float_twin(openloop: OpenLoop) -> OpenLoop:
    """The loop itself if its coefficients are floats, else the same loop in floats.

    The tracer needs event gains to double precision only; the float rules give them with
    numpy alone, where exact rules would isolate every root exactly first.
    """
    if not openloop.is_exact:
        return openloop
    return OpenLoop.from_coeffs(num=list(openloop.num_array), den=list(openloop.den_array))


def _rescaled(openloop: OpenLoop, num: np.ndarray, den: np.ndarray,
              scales: _Scales) -> tuple[OpenLoop, float, float] | None:
    """The loop in t = s / sigma with balanced coefficients, or None if it needs no rescaling.

    With d_t(t) = d(sigma t)/M_d and n_t(t) = n(sigma t)/M_n (M the largest coefficient
    magnitude), d + K n = 0 is d_t + K_t n_t = 0 with K = K_t M_d/M_n. sigma is the largest
    pole or zero magnitude, so that the roots in t are at most 1.
    """
    magnitudes = np.abs(np.concatenate([den, num]))
    magnitudes = magnitudes[magnitudes > 0]
    roots = np.abs(np.concatenate([scales.poles, scales.zeros]))
    roots = roots[roots > 0]
    plain_roots = roots.size == 0 or (np.isfinite(roots).all()
                                      and _PLAIN_ROOT_RANGE[0] <= roots.max() <= _PLAIN_ROOT_RANGE[1])
    plain_coefficients = (_PLAIN_COEFFICIENT_RANGE[0] <= magnitudes.min()
                          and magnitudes.max() <= _PLAIN_COEFFICIENT_RANGE[1])
    if plain_roots and plain_coefficients:
        return None
    log_sigma = _log_root_bound(den, num)
    powers = np.arange(den.size - 1, -1, -1)
    log_den, log_num = _scaled_logs(den, powers, log_sigma), _scaled_logs(num, powers, log_sigma)
    top_den, top_num = np.max(log_den), np.max(log_num)
    den_t = np.sign(den) * np.exp(log_den - top_den)
    num_t = np.sign(num) * np.exp(log_num - top_num)
    with np.errstate(over="ignore"):
        gain_factor = float(np.exp(top_den - top_num))
    if not np.isfinite(gain_factor) or gain_factor == 0.0 or not np.isfinite(np.exp(log_sigma)):
        raise LocusRangeError(
            f"the locus of {openloop!r} spans more orders of magnitude than double precision "
            f"holds: its gains scale like 10**{(top_den - top_num) / np.log(10):.0f}; rescale "
            "the model (for example change the units of time or of the gain) and trace again")
    num_t = num_t[np.flatnonzero(num_t)[0]:]
    loop_t = OpenLoop.from_coeffs(num=list(num_t), den=list(den_t))
    return loop_t, float(np.exp(log_sigma)), gain_factor


def _scaled_logs(coefficients: np.ndarray, powers: np.ndarray, log_sigma: float) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return np.where(coefficients != 0, np.log(np.abs(coefficients)) + powers * log_sigma, -np.inf)


def _log_root_bound(den: np.ndarray, num: np.ndarray) -> float:
    """log of the largest root magnitude of d and n, from balanced numpy roots."""
    largest = -np.inf
    for coefficients in (den, num):
        nonzero = np.flatnonzero(coefficients)
        if nonzero.size < 2:
            continue
        trimmed = coefficients[nonzero[0]:nonzero[-1] + 1]
        # Fujiwara's bound in logs, then numpy's roots of the polynomial scaled by it.
        degree = trimmed.size - 1
        logs = np.log(np.abs(trimmed[1:]) + 0.0, where=trimmed[1:] != 0,
                      out=np.full(degree, -np.inf)) - np.log(abs(trimmed[0]))
        bound = float(np.max(logs / np.arange(1, degree + 1))) + np.log(2.0)
        logs_t = _scaled_logs(trimmed, np.arange(degree, -1, -1), bound)
        balanced = np.sign(trimmed) * np.exp(logs_t - np.max(logs_t))
        roots = np.abs(np.roots(balanced))
        roots = roots[roots > 0]
        if roots.size:
            largest = max(largest, bound + float(np.log(roots.max())))
    return float(largest) if np.isfinite(largest) else 0.0


def _unscaled(data: LocusData, openloop: OpenLoop, sigma: float, gain_factor: float) -> LocusData:
    """A locus traced in t = s / sigma and K_t = K / gain_factor, back in s and K."""
    with np.errstate(over="ignore", invalid="ignore"):   # beyond the doubles: refused below
        gains = data.gains * gain_factor
        roots = data.roots * sigma
    if not (np.isfinite(gains).all() and np.isfinite(roots[np.isfinite(data.roots)]).all()):
        raise LocusRangeError(
            f"the locus of {openloop!r} needs gains or roots beyond the range of double "
            "precision; rescale the model (for example change the units of time or of the "
            "gain) and trace again")
    for array in (gains, roots):
        array.flags.writeable = False
    return LocusData(openloop=openloop, sign=data.sign, gains=gains, roots=roots,
                     poles=data.poles * sigma, zeros=data.zeros * sigma,
                     event_gains=tuple(k * gain_factor for k in data.event_gains),
                     s_ref=data.s_ref * sigma, scale=data.scale * sigma, max_step=data.max_step,
                     reach=data.reach, resolved=data.resolved)


def relative_steps(roots: np.ndarray, s_ref: float) -> np.ndarray:
    """Relative displacement of every branch from each row of ``roots`` to the next.

    The step from s_i to s_(i+1) is ``|s_(i+1) - s_i| / max(min(|s_i|, |s_(i+1)|), s_ref)``;
    steps to or from ``inf`` are ``nan``.

    Parameters
    ----------
    roots
        Shape (m, n) complex, column j one branch (as in :attr:`LocusData.roots`).
    s_ref
        Positive floor of the denominator, which keeps steps near s = 0 finite.

    Returns
    -------
    numpy.ndarray
        Shape (m - 1, n), float.

    Examples
    --------
    >>> import numpy as np
    >>> relative_steps(np.array([[1.0 + 0j, 0.0], [1.05, 1e-4], [np.inf, 2e-4]]), s_ref=1e-3)
    array([[0.05, 0.1 ],
           [ nan, 0.1 ]])
    """
    roots = np.asarray(roots, dtype=complex)
    return _steps(roots[:-1], roots[1:], float(s_ref))


def _checked_sign(sign: Any) -> int:
    return locus_sign(sign, "pass sign=+1 for the locus K >= 0 or sign=-1 for the complementary "
                            "locus K <= 0")


def _checked_gains(gains: Sequence[float] | np.ndarray, sign: int) -> np.ndarray:
    values = finite_reals(gains, "gains", InvalidGainsError)
    wrong = values[values * sign < 0]
    if wrong.size:
        other = "-1" if sign > 0 else "+1"
        raise InvalidGainsError(
            f"gain {wrong[0]} has the wrong sign for sign={sign:+d}; give gains of one sign and "
            f"call root_locus_map again with sign={other} for the others")
    if np.any(np.diff(np.abs(values)) < 0):
        raise InvalidGainsError(
            "gains must be ordered by growing |K| so that branches can be followed from one "
            "gain to the next; sort them first (for example numpy.sort(gains) for K >= 0)")
    return values


def _padded(openloop: OpenLoop) -> tuple[np.ndarray, np.ndarray]:
    """n(s) padded to the length of d(s), and d(s) (highest power first)."""
    den = openloop.den_array
    num = np.zeros_like(den)
    num[den.size - openloop.num_array.size:] = openloop.num_array
    return num, den


def _aligned_coefficients(openloop: OpenLoop) -> tuple[np.ndarray, np.ndarray]:
    """n(s) padded to the length of d(s), and d(s), for a loop whose locus is defined."""
    num, den = _padded(openloop)
    with np.errstate(over="ignore", invalid="ignore"):   # a multiple beyond the doubles is none
        proportional = num[0] != 0 and np.allclose(den, num * (den[0] / num[0]), rtol=1e-13, atol=0)
    if proportional:
        raise DegenerateLocusError(
            f"d(s) = {openloop.den.as_expr()} is a constant multiple of n(s) = "
            f"{openloop.num.as_expr()}: the gain moves no root, and at K = {-den[0] / num[0]:g} "
            "d + K n vanishes identically; cancel the common factor first")
    return num, den


def _event_gains(openloop: OpenLoop, sign: int) -> tuple[float, ...]:
    """The event gains of this sign, from Evans' rules (see :func:`event_gains_of_both_signs`)."""
    return event_gains_of_both_signs(openloop)[0 if sign > 0 else 1]


@functools.lru_cache(maxsize=64)
def event_gains_of_both_signs(openloop: OpenLoop) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The event gains for k > 0 and for k < 0 of one loop, remembered for the last 64 loops.

    They come from the float rules of the loop's float copy (an exact loop's copy is built
    only here, once for both signs). A locus is usually traced for both signs; the rules
    behind both come from one set of roots. :func:`clear_cache` forgets them (benchmarks do).

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> event_gains_of_both_signs(OpenLoop.from_coeffs(num=[1.0], den=[1.0, 3.0, 2.0, 0.0]))
    ((0.3849..., 6.0...), (-0.3849...,))
    >>> event_gains_of_both_signs(OpenLoop(num=1, den=s * (s + 1) * (s + 2)))
    ((0.3849..., 6.0...), (-0.3849...,))
    """
    from .evans import evans_rules

    rules = evans_rules(_float_twin(openloop))
    return (tuple(float(k) for k in rules.event_gains(+1)),
            tuple(float(k) for k in rules.event_gains(-1)))


def clear_cache() -> None:
    """Forget what the tracer remembers of the last loops: event gains, poles and zeros.

    Both signs' loci of one loop share them; a benchmark that must time each call afresh
    clears them first.

    Examples
    --------
    >>> clear_cache()
    """
    event_gains_of_both_signs.cache_clear()
    _scales.cache_clear()


def _steps(before: np.ndarray, after: np.ndarray, s_ref: float) -> np.ndarray:
    finite = np.isfinite(before) & np.isfinite(after)
    with np.errstate(invalid="ignore"):
        step = np.abs(after - before) / np.maximum(np.minimum(np.abs(before), np.abs(after)),
                                                   s_ref)
    return np.where(finite, step, np.nan)


@dataclass(frozen=True)
class _Scales:
    poles: np.ndarray
    zeros: np.ndarray
    scale: float
    s_ref: float
    smallest: float
    num: np.ndarray
    den: np.ndarray

    @functools.cached_property
    def first_gain(self) -> float:
        """:func:`_first_gain` of the loop, the same for both signs."""
        return _first_gain(self.num, self.den, self)


@functools.lru_cache(maxsize=64)
def _scales(openloop: OpenLoop) -> _Scales:
    """Poles, zeros and the scales of the step metric, shared by both signs' loci of a loop."""
    with np.errstate(all="ignore"):
        poles = doubles.roots(openloop.den_array, "d(s)").astype(complex)
        zeros = doubles.roots(openloop.num_array, "n(s)").astype(complex)
    for array in (poles, zeros):
        array.flags.writeable = False
    magnitudes = np.abs(np.concatenate([poles, zeros]))
    largest = float(magnitudes.max()) if magnitudes.size else 0.0
    nonzero = magnitudes[magnitudes > 1e-10 * largest] if largest > 0 else magnitudes[:0]
    scale = largest if nonzero.size else 1.0
    smallest = float(nonzero.min()) if nonzero.size else 1.0
    num, den = _padded(openloop)
    num.flags.writeable = False
    return _Scales(poles=poles, zeros=zeros, scale=scale, s_ref=S_REF_FACTOR * smallest,
                   smallest=smallest, num=num, den=den)


def _evaluate(openloop: OpenLoop, sign: int, gains: np.ndarray, num: np.ndarray,
              den: np.ndarray, scales: _Scales) -> LocusData:
    raw = closed_loop_roots(num, den, gains)
    return _package(openloop, sign, gains, raw, pair_permutations(raw[:-1], raw[1:]), scales, ())


def _package(openloop: OpenLoop, sign: int, gains: np.ndarray, raw: np.ndarray,
             permutations: np.ndarray, scales: _Scales, events: tuple[float, ...],
             max_step: float | None = None) -> LocusData:
    """The LocusData of matched rows; ``max_step`` is measured here unless the caller has it."""
    roots = follow_branches(raw, permutations) if raw.shape[1] else raw
    if max_step is None:
        steps = _counted(_steps(roots[:-1], roots[1:], scales.s_ref), roots[:-1], roots[1:],
                         REACH_FACTOR * scales.scale)
        measured = np.isfinite(steps).any() or roots.shape[0] < 2
        max_step = float(np.nanmax(steps)) if np.isfinite(steps).any() else (0.0 if measured else np.inf)
    finite = np.abs(roots[np.isfinite(roots)])
    reach = float(finite.max()) / scales.scale if finite.size else 0.0
    for array in (gains, roots):
        array.flags.writeable = False
    return LocusData(openloop=openloop, sign=sign, gains=gains, roots=roots, poles=scales.poles,
                     zeros=scales.zeros, event_gains=events, s_ref=scales.s_ref,
                     scale=scales.scale, max_step=max_step, reach=reach,
                     resolved=bool(max_step <= STEP_BOUND))


def _trace(openloop: OpenLoop, sign: int, events: Sequence[float], max_gains: int = MAX_GAINS,
           scales: _Scales | None = None) -> LocusData:
    """The adaptive locus of one sign, sampling the given event gains exactly.

    ``scales`` are those of ``openloop`` when the caller has them already.
    """
    scales = _scales(openloop) if scales is None else scales
    num, den = scales.num, scales.den
    order, zeros_count = den.size - 1, openloop.num.degree()
    far = REACH_FACTOR * scales.scale
    anchors = {abs(float(k)) for k in events if np.isfinite(k) and k * sign > 0}
    if zeros_count == order and den[0] / num[0] * sign < 0:
        # the escape gain, unless Evans' rules report it already (to within rounding)
        escape = abs(den[0] / num[0])
        if not any(abs(k - escape) <= _SAME_GAIN * escape for k in anchors):
            anchors.add(escape)
    anchors = np.array(sorted(anchors))
    end = _end_gain(num, den, sign, anchors, scales, order - zeros_count)
    magnitudes = _initial_grid(np.concatenate([[0.0], anchors, [end]]),
                               scales.first_gain)
    if magnitudes.size > max_gains:
        magnitudes = _thinned(magnitudes, np.concatenate([[0.0], anchors, [end]]), max_gains)
    raw = closed_loop_roots(num, den, sign * magnitudes)
    permutations, worst = _assess(raw[:-1], raw[1:], scales.s_ref, far)
    for round_ in range(_MAX_ROUNDS):
        offending = np.flatnonzero(worst > STEP_BOUND)
        room = max_gains - magnitudes.size
        if offending.size == 0 or room <= 0:
            break
        # The first round splits just enough; later ones, few and local, split generously
        # so as to finish in one more round.
        overshoot = _OVERSHOOT if round_ == 0 else _LATE_OVERSHOOT
        pieces = np.minimum(np.ceil(overshoot * worst[offending] / STEP_BOUND), _MAX_SPLIT)
        pieces = pieces.astype(int)
        if (pieces - 1).sum() > room:
            offending, pieces = _within_budget(offending, pieces, worst[offending], room)
        new = _subdivide(magnitudes, offending, pieces)
        # The new gains of interval i go between rows i and i + 1; interval i becomes
        # pieces[i] intervals, which are assessed afresh, the others keep their assessment.
        counts = np.ones(worst.size, dtype=int)
        counts[offending] = pieces
        owner = np.repeat(np.arange(worst.size), counts)
        first = np.cumsum(counts) - counts  # new index of interval i's first piece (and row i)
        fresh = np.flatnonzero(np.repeat(counts > 1, counts))
        kept = np.zeros(owner.size + 1, dtype=bool)
        kept[first], kept[-1] = True, True
        grown = np.empty(owner.size + 1)
        grown[kept], grown[~kept] = magnitudes, new
        grown_roots = np.empty((owner.size + 1, order), dtype=complex)
        grown_roots[kept], grown_roots[~kept] = raw, closed_loop_roots(
            num, den, sign * new, near=_interpolated(magnitudes, raw, permutations, offending,
                                                     pieces, new))
        magnitudes, raw = grown, grown_roots
        permutations, worst = permutations[owner], worst[owner]
        permutations[fresh], worst[fresh] = _assess(raw[fresh], raw[fresh + 1], scales.s_ref, far)
    sampled = tuple(float(sign * k) for k in anchors)
    # With every root finite, an interval's demand is its largest counted step (_assess), and
    # the first interval (from the poles, inside the view) always counts: the largest demand
    # is the locus' max_step.
    max_step = float(worst.max()) if np.isfinite(raw).all() else None
    return _package(openloop, sign, sign * magnitudes, raw, permutations, scales, sampled, max_step)


def _interpolated(magnitudes: np.ndarray, raw: np.ndarray, permutations: np.ndarray,
                  intervals: np.ndarray, pieces: np.ndarray, new: np.ndarray) -> np.ndarray:
    """Estimates of the roots at the ``new`` gains, linear in |K| along each matched branch.

    ``new`` holds the interior points of the ``intervals`` split into ``pieces`` (as
    :func:`_subdivide` returns them); the roots at either end of an interval are paired by
    its matching.
    """
    owner = np.repeat(intervals, pieces - 1)
    low, high = magnitudes[owner], magnitudes[owner + 1]
    before = raw[owner]
    order = raw.shape[1]
    after = np.take(raw[owner + 1].ravel(), permutations[owner] + (order * np.arange(owner.size))[:, None])
    with np.errstate(invalid="ignore"):
        return before + ((new - low) / (high - low))[:, None] * (after - before)


def _assess(before: np.ndarray, after: np.ndarray, s_ref: float,
            far: float) -> tuple[np.ndarray, np.ndarray]:
    """Optimal matchings of ``after`` rows to ``before`` rows, and each interval's demand.

    The demand is the largest relative step of the interval (steps with both ends beyond
    ``far`` excluded), or, where a branch goes to ``inf``, how far short of ``far`` its finite
    end is.
    """
    permutations = pair_permutations(before, after)
    matched = np.take(after.ravel(), permutations + (after.shape[1] * np.arange(after.shape[0]))[:, None])
    if np.isfinite(matched).all() and np.isfinite(before).all():
        size_before, size_after = np.abs(before), np.abs(matched)
        steps = np.abs(matched - before) / np.maximum(np.minimum(size_before, size_after), s_ref)
        steps[(size_before >= far) & (size_after >= far)] = 0.0
        return permutations, steps.max(axis=1)
    steps = _counted(_steps(before, matched, s_ref), before, matched, far)
    demand = np.maximum(np.nan_to_num(steps, nan=0.0),
                        _escape_demand(before, matched, far, s_ref))
    return permutations, demand.max(axis=1)


def _counted(steps: np.ndarray, before: np.ndarray, after: np.ndarray, far: float) -> np.ndarray:
    """``steps`` with those beyond ``far`` at both ends set to nan (they are out of view)."""
    with np.errstate(invalid="ignore"):
        beyond = (np.abs(before) >= far) & (np.abs(after) >= far)
    return np.where(beyond, np.nan, steps)


def _escape_demand(before: np.ndarray, after: np.ndarray, far: float,
                   s_ref: float) -> np.ndarray:
    """Refinement demand on steps to or from ``inf``: the finite end must be at least ``far``."""
    one_infinite = np.isfinite(before) != np.isfinite(after)
    finite_end = np.where(np.isfinite(before), np.abs(before), np.abs(after))
    with np.errstate(invalid="ignore", divide="ignore"):
        demand = STEP_BOUND * 2.0 * far / np.maximum(finite_end, s_ref)
    return np.where(one_infinite & (finite_end < far), demand, 0.0)


def _within_budget(offending: np.ndarray, pieces: np.ndarray, worst: np.ndarray,
                   room: int) -> tuple[np.ndarray, np.ndarray]:
    """Keep the worst offenders whose extra gains fit in ``room`` (at least one gain each)."""
    keep = np.argsort(-worst, kind="stable")
    extra = np.cumsum(pieces[keep] - 1)
    chosen = keep[extra <= room]
    if chosen.size == 0:
        chosen, pieces = keep[:room], np.full(pieces.shape, 2)
    chosen = np.sort(chosen)
    return offending[chosen], pieces[chosen]


def _subdivide(magnitudes: np.ndarray, intervals: np.ndarray, pieces: np.ndarray) -> np.ndarray:
    """Interior points splitting each interval [m_i, m_(i+1)] into ``pieces`` equal parts."""
    counts = pieces - 1
    owner = np.repeat(np.arange(intervals.size), counts)
    start = np.cumsum(counts) - counts
    rank = np.arange(owner.size) - start[owner] + 1
    low = magnitudes[intervals][owner]
    high = magnitudes[intervals + 1][owner]
    return low + (high - low) * rank / pieces[owner]


def _initial_grid(anchors: np.ndarray, first: float) -> np.ndarray:
    """|K| values: the anchors (0, events, end) with geometric filling between them.

    The first interval is filled from ``first``, an estimate of the gain at which the first
    root has moved by one allowed step, up to the first nonzero anchor.
    """
    low = np.concatenate([[min(first, 0.5 * anchors[1])], anchors[1:-1]])
    high = anchors[1:]
    decades = np.log10(high / low)
    counts = np.maximum(3, np.ceil(_PER_DECADE * decades).astype(int))
    owner = np.repeat(np.arange(low.size), counts)
    rank = np.arange(owner.size) - np.repeat(np.cumsum(counts) - counts, counts)
    inner = low[owner] * 10.0 ** (decades[owner] * rank / counts[owner])
    return np.unique(np.concatenate([anchors, inner]))


def _thinned(magnitudes: np.ndarray, anchors: np.ndarray, size: int) -> np.ndarray:
    """At most ``size`` of ``magnitudes``, evenly spread, always keeping the anchors."""
    others = np.setdiff1d(magnitudes, anchors)
    keep = max(size - anchors.size, 0)
    chosen = others[np.linspace(0, others.size - 1, keep).round().astype(int)] if keep else others[:0]
    return np.union1d(anchors, chosen)


def _first_gain(num: np.ndarray, den: np.ndarray, scales: _Scales) -> float:
    """A gain at which some root has moved about one allowed step from its pole.

    From the sensitivity ds/dK = -n(p)/d'(p) at the simple poles p; multiple poles, whose
    roots move like K**(1/m), are left to the refinement.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = np.abs(np.polyval(num, scales.poles) / np.polyval(np.polyder(den), scales.poles))
        gains = STEP_BOUND * np.maximum(np.abs(scales.poles), scales.s_ref) / speed
    gains = gains[np.isfinite(gains) & (gains > 0)]
    return float(gains.min()) if gains.size else np.inf


def _end_gain(num: np.ndarray, den: np.ndarray, sign: int, anchors: np.ndarray,
              scales: _Scales, infinite: int) -> float:
    """The smallest |K| (on a fine geometric ladder) at which the locus has run its course.

    Branches that leave for infinity must be at least ``REACH_FACTOR * scale`` away and the
    others within ``_ZERO_APPROACH`` of their zeros.
    """
    far = REACH_FACTOR * scales.scale
    guess = 2.0 * anchors[-1] if anchors.size else 0.0
    if infinite > 0:
        centroid = (scales.poles.sum().real - scales.zeros.sum().real) / infinite
        angles = (np.arange(infinite) * 2 + (1 if sign > 0 else 0)) * np.pi / infinite
        points = centroid + 1.2 * far * np.exp(1j * angles)
        guess = max(guess, 0.25 * float(np.max(np.abs(np.polyval(den, points)
                                                        / np.polyval(num, points)))))
    else:
        guess = max(guess, abs(den[0] / num[0]))
    guess = max(guess, np.finfo(float).tiny ** 0.5)
    ladder = guess * 10.0 ** (np.arange(0, 17) / 4)
    # The first few rungs usually suffice: their roots are computed before the others'.
    for rungs in (ladder[:_FIRST_RUNGS], ladder[_FIRST_RUNGS:]):
        first = _first_done(num, den, sign * rungs, scales, far, infinite)
        if first < rungs.size:
            return float(rungs[first])
    ladder = ladder[-1] * 10.0 ** np.arange(1, 13)
    return float(ladder[min(_first_done(num, den, sign * ladder, scales, far, infinite),
                            ladder.size - 1)])


def _first_done(num: np.ndarray, den: np.ndarray, gains: np.ndarray, scales: _Scales,
                far: float, infinite: int) -> int:
    """Index of the first gain at which the locus has run its course (len(gains) if none)."""
    roots = closed_loop_roots(num, den, gains)
    magnitude = np.abs(roots)
    done = (magnitude >= far).sum(axis=1) >= infinite
    if scales.zeros.size:
        rows = np.flatnonzero(done)
        if rows.size == 0:
            return gains.size
        tolerance = _ZERO_APPROACH * np.maximum(np.abs(scales.zeros), scales.smallest)
        distance = np.abs(scales.zeros[None, :, None] - roots[rows][:, None, :])
        distance = np.where(np.isfinite(distance), distance, _UNMATCHABLE)   # (rows, zeros, n)
        cols, nearest = distance.argmin(axis=2), distance.min(axis=2)
        # Where the nearest roots of the zeros are distinct, they are the least-total
        # assignment already; where two zeros share one, the solver decides (in gain order,
        # up to the first row settled without it).
        distinct = (np.diff(np.sort(cols, axis=1), axis=1) != 0).all(axis=1)
        settled = distinct & (nearest <= tolerance).all(axis=1)
        limit = int(np.argmax(settled)) if settled.any() else rows.size
        zeros = np.arange(cols.shape[1])
        for k in np.flatnonzero(~distinct[:limit]):
            if np.all(distance[k, zeros, optimal_assignment(distance[k])] <= tolerance):
                return int(rows[k])
        return int(rows[limit]) if limit < rows.size else gains.size
    hits = np.flatnonzero(done)
    return int(hits[0]) if hits.size else gains.size


__all__ = ["LocusData", "MAX_GAINS", "clear_cache", "event_gains_of_both_signs", "REACH_FACTOR", "STEP_BOUND", "S_REF_FACTOR",
           "relative_steps", "root_locus_map"]
