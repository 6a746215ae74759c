"""Time responses of the closed loop at chosen gains of a locus.

At a gain k the closed-loop roots are those of p(s) = d(s) + k n(s). Two responses show what
they mean in time:

* ``"initial"``: the free motion y(t) of the closed loop, the solution of p(D) y = 0 with
  y(0) = 1 and every other derivative zero. With p monic of degree n,
  Y(s) = (s^(n-1) + p_1 s^(n-2) + ... + p_(n-1)) / p(s), whose impulse response is y(t). Every
  closed-loop mode is excited, each with the weight this initial condition gives it.
* ``"step"``: the unit-step response of the closed-loop transfer function k n(s) / p(s) of the
  feedback loop u = k (y_c - y) around the plant n(s)/d(s) (see :mod:`rootlocus.feedback`).

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> import numpy as np
>>> responses = closed_loop_responses(OpenLoop(num=1, den=s + 1), [1.0], [0.0, 1.0])
>>> responses.outputs.round(6).tolist()          # y = exp(-2 t)
[[1.0, 0.135335]]
>>> closed_loop_responses(OpenLoop(num=1, den=s + 1), [1.0], [0, 1], kind="step").outputs.round(6)
array([[0.      , 0.432332]])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from . import doubles
from .arguments import require_openloop
from .errors import InvalidGainsError, InvalidTimesError, LocusRangeError, ResponseKindError
from .expm import DIRECT_NORM, propagated
from .openloop import OpenLoop
from .partialfractions import group_fractions
from .rootscales import SEPARATION, root_groups
from .scalars import finite_real, finite_reals

ResponseKind = Literal["initial", "step"]


@dataclass(frozen=True, eq=False)
class ClosedLoopResponses:
    """Responses of the closed loop at several gains.

    Attributes
    ----------
    openloop : OpenLoop
    kind : {"initial", "step"}
    gains : numpy.ndarray
        Shape (g,).
    times : numpy.ndarray
        Shape (t,), increasing, from 0 or later.
    outputs : numpy.ndarray
        Shape (g, t): y(t) at each gain.
    roots : numpy.ndarray
        Shape (g, n): the closed-loop roots at each gain (``numpy.roots`` order).
    """

    openloop: OpenLoop
    kind: ResponseKind
    gains: np.ndarray
    times: np.ndarray
    outputs: np.ndarray
    roots: np.ndarray

    def __repr__(self) -> str:
        """A one-line summary; the arrays are the attributes.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> closed_loop_responses(OpenLoop(num=1, den=s + 1), [1, 2], [0, 0.5, 1])
        <ClosedLoopResponses (initial) at k = 1, 2; 3 times from 0 to 1>
        """
        gains = ", ".join(f"{gain:g}" for gain in self.gains)
        return (f"<ClosedLoopResponses ({self.kind}) at k = {gains}; {len(self.times)} times "
                f"from {self.times[0]:g} to {self.times[-1]:g}>")


def closed_loop_responses(openloop: OpenLoop, gains: Sequence[float] | np.ndarray,
                          times: Sequence[float] | np.ndarray, *,
                          kind: ResponseKind = "initial") -> ClosedLoopResponses:
    """The free (``"initial"``) or unit-step (``"step"``) response of the closed loop at each gain.

    Parameters
    ----------
    openloop
        The open loop k n(s)/d(s), numeric coefficients.
    gains
        Finite real gains (either sign), at least one.
    times
        Increasing, finite, non-negative times, at least two.
    kind
        ``"initial"`` or ``"step"`` (see the module notes).

    Returns
    -------
    ClosedLoopResponses

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an OpenLoop.
    InvalidGainsError
        If ``gains`` is empty or not finite, or a gain makes the leading coefficient vanish.
    LocusRangeError
        If at a gain the closed loop is unstable and y(t) passes :data:`LIMIT` (1e308, near the
        end of double precision) within ``times``; the message gives the time it does, about.
        A root of d + k n beyond double precision is refused by name too.
    InvalidTimesError
        If ``times`` is not an increasing sequence of at least two finite times >= 0.
    ResponseKindError
        If ``kind`` is neither ``"initial"`` nor ``"step"``.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> loop = OpenLoop(num=1, den=s * (s + 2))
    >>> responses = closed_loop_responses(loop, [1.0, 10.0], np.linspace(0, 5, 6))
    >>> responses.roots.shape, responses.outputs.shape
    ((2, 2), (2, 6))
    >>> bool(responses.outputs[1].min() < 0 < responses.outputs[0].min())   # k = 10 overshoots
    True
    """
    require_openloop(openloop, "closed_loop_responses")
    _check_kind(kind)
    gain_array = _gains(gains)
    time_array = _times(times)
    outputs = np.empty((gain_array.size, time_array.size))
    roots = np.empty((gain_array.size, openloop.den_array.size - 1), dtype=complex)
    for row, gain in enumerate(gain_array):
        outputs[row], roots[row], within = _response(openloop, gain, time_array, kind)
        if within < time_array.size:
            raise LocusRangeError(_beyond_range_message(gain, time_array, outputs[row], within,
                                                        roots[row]))
    return ClosedLoopResponses(openloop=openloop, kind=kind, gains=gain_array, times=time_array,
                               outputs=outputs, roots=roots)


#: The largest |y(t)| (and |state|) a response holds: beyond it y(t) has left double precision's
#: range, or is about to (the largest double is 1.8e308).
LIMIT = 1e308


def responses_within_range(openloop: OpenLoop, gain: Any, times: Sequence[float] | np.ndarray, *,
                           kind: ResponseKind = "initial") -> tuple[ClosedLoopResponses, float | None]:
    """The response at one gain up to the last of ``times`` at which |y(t)| stays within
    :data:`LIMIT`, and the time, about, at which it passes it (None when it never does).

    The response of an unstable closed loop grows without bound; where
    :func:`closed_loop_responses` refuses times beyond the range, this gives what is in range.

    Raises
    ------
    The errors of :func:`closed_loop_responses`, except the LocusRangeError of a response
    leaving the range.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> responses, leaves = responses_within_range(OpenLoop(num=1, den=s - 1), 0.0, [0, 100, 1000])
    >>> responses.times.tolist(), round(leaves, 1)                # y = exp(t) passes 1e308 at 709.2
    ([0.0, 100.0], 709.2)
    """
    require_openloop(openloop, "responses_within_range")
    _check_kind(kind)
    k = real_gain(gain)
    time_array = _times(times)
    output, roots, within = _response(openloop, k, time_array, kind)
    leaves = None if within == time_array.size else _leaving_time(time_array, output, within, roots)
    responses = ClosedLoopResponses(openloop=openloop, kind=kind, gains=np.array([k]),
                                    times=time_array[:within], outputs=output[None, :within],
                                    roots=roots[None, :])
    return responses, leaves


def _check_kind(kind: Any) -> None:
    if kind not in ("initial", "step"):
        raise ResponseKindError(f"kind is {kind!r}; pass 'initial' (free response) or 'step'")


def closed_loop_coefficients(openloop: OpenLoop, gain: float) -> tuple[np.ndarray, float]:
    """The coefficients of d(s) + k n(s) divided by ``scale`` (1, or |k| where they would
    overflow, or 2 max(1, |k|) where they would even so: the same roots), and ``scale``.

    Raises
    ------
    InvalidGainsError
        If the leading coefficient vanishes at ``gain`` (a root goes to infinity).

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> closed_loop_coefficients(OpenLoop(num=s + 1, den=s**2), 2.0)
    (array([1., 2., 2.]), 1.0)
    >>> closed_loop_coefficients(OpenLoop(num=4*s + 4, den=s**2), 1e308)[0].tolist()
    [1e-308, 4.0, 4.0]
    """
    den, num = openloop.den_array, openloop.num_array
    num = np.concatenate([np.zeros(den.size - num.size), num])
    with np.errstate(over="ignore", invalid="ignore"):
        closed = den + gain * num
    scale = 1.0
    if not np.all(np.isfinite(closed)):          # the same polynomial divided by |k|
        scale = abs(gain)
        with np.errstate(over="ignore", invalid="ignore"):
            closed = den / scale + (gain / scale) * num
    if not np.all(np.isfinite(closed)):          # |k| <= 1, or both terms near 1e308: by
        scale = 2.0 * max(1.0, abs(gain))        # 2 max(1, |k|), which no coefficient can pass
        closed = den / scale + (gain / scale) * num
    if abs(closed[0]) <= 1e-12 * (abs(den[0]) / scale + abs(gain / scale * num[0])):
        raise InvalidGainsError(
            f"at k = {gain:g} the leading coefficient of d(s) + k n(s) vanishes (a root is at "
            "infinity); choose another gain")
    return closed, scale


def _response(openloop: OpenLoop, gain: float, times: np.ndarray, kind: ResponseKind
              ) -> tuple[np.ndarray, np.ndarray, int]:
    """y at ``times``, the closed-loop roots, and how many of the first times y stays within
    :data:`LIMIT` (the outputs after them are NaN)."""
    closed, scale = closed_loop_coefficients(openloop, gain)
    num = np.concatenate([np.zeros(closed.size - openloop.num_array.size), openloop.num_array])
    roots = doubles.roots(closed, f"d(s) + k n(s) at k = {gain:g}")   # first: refuses overflow
    leading = closed[0]
    closed = closed / leading
    try:
        if kind == "initial":
            output = _free_response(closed, times, roots)
        else:
            output = _step_response((gain / scale) * num / leading, closed, times, roots)
    except _StiffResponseError as error:
        sizes = np.abs(roots[roots != 0])
        raise LocusRangeError(
            f"at k = {gain:g} the closed loop is stiff (its roots range from {sizes.min():.3g} "
            f"to {sizes.max():.3g} in size) and its {kind} response over these times cannot be "
            f"computed within double precision: {error}; pass times on the scale of the modes "
            f"you want to see, or rescale the model") from None
    out = ~(np.abs(output) <= LIMIT)
    within = int(np.argmax(out)) if out.any() else times.size
    output[within:] = np.nan
    return output, roots, within


def _leaving_time(times: np.ndarray, output: np.ndarray, within: int, roots: np.ndarray) -> float:
    """About when |y| passes :data:`LIMIT`: from the last time within it, growing as the fastest
    root does (at the first time beyond it when that root does not grow)."""
    growth = float(roots.real.max(initial=0.0))
    if within == 0 or growth <= 0:
        return float(times[within])
    last = max(abs(float(output[within - 1])), 1.0)
    estimate = float(times[within - 1]) + math.log(LIMIT / last) / growth
    return min(estimate, float(times[within]))


def _beyond_range_message(gain: float, times: np.ndarray, output: np.ndarray, within: int,
                          roots: np.ndarray) -> str:
    leaves = _leaving_time(times, output, within, roots)
    fastest = roots[int(np.argmax(roots.real))] if roots.size else 0j
    cause = (f"the closed loop is unstable (its root {fastest:.4g} grows as "
             f"exp({fastest.real:.4g} t)), so " if fastest.real > 0 else "")
    return (f"at k = {gain:g} {cause}y(t) passes {LIMIT:g}, the end of double precision's range, "
            f"at about t = {leaves:.4g} (times run to {times[-1]:g}); pass times that end "
            f"before {leaves:.4g}, or a gain at which the closed loop is stable")


def _free_response(closed: np.ndarray, times: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """y(t) of p(D) y = 0, y(0) = 1, other derivatives 0 (state: y and its derivatives).

    Where a step of ``times`` is too long for the roots to take exp(A t) as it is (see
    :data:`DIRECT_NORM`), y is the sum of its modes (:func:`_modal_free_response`) when the
    roots are distinct enough, so that a slow mode beside a fast one (roots -1 and -1e200) keeps
    its weight; otherwise, for roots at scales far apart, the sum of one response per group of
    them (:func:`_stiff_response`).
    """
    order = closed.size - 1
    if order == 0:
        return np.zeros_like(times)
    if _beyond_direct(closed, times):
        modal = _modal_free_response(roots, times)
        if modal is None:
            modal = _stiff_response(np.concatenate([[0.0], closed[:-1]]), closed, roots, times,
                                    impulse=True)
        if modal is not None:
            return modal
    matrix = np.zeros((order, order))
    matrix[np.arange(order - 1), np.arange(1, order)] = 1.0
    matrix[-1, :] = -closed[:0:-1]
    start = np.zeros(order)
    start[0] = 1.0
    return _propagate(matrix, start, times)[:, 0]


def _beyond_direct(closed: np.ndarray, times: np.ndarray) -> bool:
    """Whether some step of ``times`` (from 0) times the companion matrix's 1-norm passes
    :data:`DIRECT_NORM`."""
    norm = max(1.0, float(np.abs(closed[1:]).max(initial=0.0)) + 1.0)
    longest = float(max(times[0], np.diff(times).max()))
    return norm * longest > DIRECT_NORM


def _modal_free_response(roots: np.ndarray, times: np.ndarray) -> np.ndarray | None:
    """1 + sum_i c_i (exp(r_i t) - 1), c_i = prod_(j != i) r_j / (r_j - r_i) (the c_i sum to
    y(0) = 1); None when the roots are not distinct or the sum loses its digits (see
    :func:`_sum_of_modes`)."""
    roots = roots.astype(complex)
    differences = _differences(roots)
    if differences is None:
        return None
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = -roots[None, :] / differences          # r_j / (r_j - r_i), row i
        np.fill_diagonal(ratios, 1.0)
        logs = np.log(np.abs(ratios)).sum(axis=1)
        phases = np.angle(ratios).sum(axis=1)
    return _sum_of_modes(1.0, logs, phases, roots, times)


def _differences(roots: np.ndarray) -> np.ndarray | None:
    """r_i - r_j (row i, column j), 1 on the diagonal; None where two roots coincide."""
    differences = roots[:, None] - roots[None, :]
    np.fill_diagonal(differences, 1.0)
    return None if np.any(differences == 0) else differences


def _sum_of_modes(start: float, logs: np.ndarray, phases: np.ndarray, roots: np.ndarray,
                  times: np.ndarray) -> np.ndarray | None:
    """y(t) = start + sum_i w_i (exp(r_i t) - 1) with w_i = exp(logs_i + 1j phases_i): each
    weight meets its mode in logarithms (a weight beyond the doubles beside a mode that has
    decayed below them), and exp(r t) - 1 is taken as expm1 where r t is small, so that a slow
    mode's motion (r t = 1e-30) is not lost to the 1 it starts from.

    None where a term overflows, or where the terms' sizes pass :data:`MODAL_SPREAD` times the
    largest |y| (their cancellation would leave fewer than about 8 digits of the roots'), or
    where y is not real within 1e-8 of the terms' sizes (a conjugate pair's phases, each
    omega t rounded, leave about omega t times the rounding unit).
    """
    if roots.size == 0:
        return np.full_like(times, start)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        moved = _expm1(roots[None, :] * times[:, None])
        exponents = logs[None, :] + np.log(np.abs(moved))
        if np.any(np.isnan(exponents)) or np.any(exponents > 709.0):
            return None
        terms = np.exp(exponents) * np.exp(1j * (phases[None, :] + np.angle(moved)))
        output = start + terms.sum(axis=1)
        size = max(float(np.abs(output).max()), np.finfo(float).tiny)
        spread = float(np.abs(terms).sum(axis=1).max())
    if not np.isfinite(spread) or spread > MODAL_SPREAD * size:
        return None
    if np.any(np.abs(output.imag) > 1e-8 * spread):
        return None
    return output.real


#: The largest ratio of the sum of the modes' sizes to the largest |y(t)| a modal response is
#: taken at: the roots are found to about 1e-14 of their sizes, so y keeps about 8 digits.
MODAL_SPREAD = 1e6


def _expm1(values: np.ndarray) -> np.ndarray:
    """exp(z) - 1 for complex z, accurate where |z| is small: expm1(x) cos y - 2 sin(y/2)**2
    + 1j exp(x) sin y.

    Examples
    --------
    >>> complex(_expm1(np.array([1e-30 + 1e-30j]))[0])
    (1e-30+1e-30j)
    """
    real, imag = values.real, values.imag
    with np.errstate(over="ignore", invalid="ignore"):
        growth = np.exp(real)
        result = (np.expm1(real) * np.cos(imag) - 2.0 * np.sin(imag / 2.0) ** 2
                  + 1j * np.where(imag == 0.0, 0.0, growth * np.sin(imag)))
    return np.where(growth == 0.0, -1.0 + 0j, result)


def _propagate(matrix: np.ndarray, start: np.ndarray, times: np.ndarray) -> np.ndarray:
    """exp(matrix t) start at every time, shape (t, n), all the times at once (see
    :func:`rootlocus.expm.propagated`). Once the state leaves :data:`LIMIT` (an unstable matrix)
    the states after it are NaN.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        states = propagated(matrix, start, times)
        beyond = ~np.all(np.abs(states) <= LIMIT, axis=1)     # NaN and infinities too
    if beyond.any():
        states[int(np.argmax(beyond)):] = np.nan
    return states


def _step_response(numerator: np.ndarray, closed: np.ndarray, times: np.ndarray,
                   roots: np.ndarray) -> np.ndarray:
    """Unit-step response of numerator/closed (closed monic with ``roots``, numerator as long):
    the state of the realisation augmented by the constant input, propagated exactly; where a
    step of ``times`` is too long for the roots to take exp(A t) as it is (see
    :data:`DIRECT_NORM`), the sum of the modes (:func:`_modal_step_response`) when it holds."""
    if closed.size == 1:
        return np.full_like(times, numerator[-1])
    if _beyond_direct(closed, times):
        modal = _modal_step_response(numerator, roots, times)
        if modal is None:
            modal = _stiff_response(numerator, closed, roots, times, impulse=False)
        if modal is not None:
            return modal
    a, b, c, d = _controllable_realisation(numerator, closed)
    order = a.shape[0]
    augmented = np.zeros((order + 1, order + 1))
    augmented[:order, :order], augmented[:order, order:] = a, b
    start = np.zeros(order + 1)
    start[order] = 1.0
    states = _propagate(augmented, start, times)
    with np.errstate(over="ignore", invalid="ignore"):
        return states[:, :order] @ c + d


def _modal_step_response(numerator: np.ndarray, roots: np.ndarray, times: np.ndarray
                         ) -> np.ndarray | None:
    """y(t) of Y(s) = N(s) / (s p(s)) from its residues: D + sum_i w_i (exp(r_i t) - 1) with
    w_i = N(r_i) / (r_i p'(r_i)), N(r_i) = b prod_l (r_i - z_l) from the zeros z_l of N,
    p'(r_i) = prod_(j != i) (r_i - r_j) and D = y(0+) the direct term (the residue at s = 0 is
    constant and gives no motion); None where 0 and the roots are not distinct or the sum loses
    its digits (see :func:`_sum_of_modes`).
    """
    nonzero = np.flatnonzero(numerator)
    if nonzero.size == 0:
        return np.zeros_like(times)
    leading = float(numerator[nonzero[0]])
    zeros = doubles.roots(numerator, "N(s)").astype(complex)
    roots = roots.astype(complex)
    differences = _differences(roots)
    if differences is None or np.any(roots == 0):
        return None
    with np.errstate(divide="ignore", invalid="ignore"):
        at_zeros = roots[:, None] - zeros[None, :]
        logs = (math.log(abs(leading)) + np.log(np.abs(at_zeros)).sum(axis=1)
                - np.log(np.abs(roots)) - np.log(np.abs(differences)).sum(axis=1))
        phases = (math.atan2(0.0, leading) + np.angle(at_zeros).sum(axis=1)
                  - np.angle(roots) - np.angle(differences).sum(axis=1))
    return _sum_of_modes(float(numerator[0]), logs, phases, roots, times)


#: A group of modes whose roots (at its own scale) all have real parts below -DECAYED_RATE has
#: decayed entirely (exp(-DECAYED_RATE t) = 0) by the time exp(DECAYED_LOG): where its own
#: times would pass the doubles, they are cut there.
DECAYED_RATE = 1e-3
DECAYED_LOG = 690.0

#: A group of modes is scaled by exp(-log tau): below log tau = -EDGE_LOG (2.2e-308, the
#: smallest normal double) tau has lost digits and its inverse overflows.
EDGE_LOG = 708.0


class _StiffResponseError(Exception):
    """A stiff closed loop's response that no route here keeps the digits of (see
    :func:`_stiff_response`); :func:`_response` names the gain and raises LocusRangeError."""


def _stiff_response(numerator: np.ndarray, closed: np.ndarray, roots: np.ndarray,
                    times: np.ndarray, *, impulse: bool) -> np.ndarray | None:
    """The step (or, ``impulse``, the impulse) response of numerator/closed as the sum of one
    response per group of roots at scales far apart (:mod:`rootlocus.partialfractions`), each
    taken in its own time t tau_g where it is an ordinary system: nearly coinciding roots in a
    group, and times at which the slow modes have hardly moved, keep their digits there. None
    where the roots form one group (the loop is not stiff: the caller's matrix exponential
    holds).

    Raises
    ------
    _StiffResponseError
        Where the groups' responses cancel beyond :data:`MODAL_SPREAD` (a direct term beside a
        fast group: their sum is far smaller than each) or pass the doubles in their own time.
    """
    at_zero = closed.size - 1 - int(np.flatnonzero(closed)[-1])
    groups = root_groups(closed[:closed.size - at_zero]) if closed.size - at_zero > 1 else []
    if at_zero:                                    # roots at 0 join the smallest group near 1
        if groups and groups[0][0] <= math.log(SEPARATION):
            groups[0] = (groups[0][0], groups[0][1] + at_zero)
        else:
            groups.insert(0, (0.0, at_zero))
    if len(groups) <= 1:
        return None
    if groups[0][0] < -EDGE_LOG:
        raise _StiffResponseError("its slowest modes lie below the normal doubles (their "
                                  f"roots are about {math.exp(groups[0][0]):.3g} in size), "
                                  "where they cannot be scaled to their own time")
    total = np.full_like(times, 0.0 if impulse else float(numerator[0]))
    spread = np.abs(total)
    for fraction in group_fractions(numerator, roots, groups):
        with np.errstate(over="ignore"):
            scaled_times = times * math.exp(fraction.log_scale)
        part_numerator, log_gain = fraction.numerator, fraction.log_gain
        if impulse:                                # the impulse response of R is the step of x R
            part_numerator = np.concatenate([part_numerator[1:], [0.0]])
            log_gain += fraction.log_scale
        if not np.all(np.isfinite(scaled_times)):
            if np.any(fraction.roots.real > -DECAYED_RATE):
                raise _StiffResponseError("its fastest modes' times pass the doubles")
            scaled_times = np.minimum(scaled_times, math.exp(DECAYED_LOG))  # exp(-1e-3 t) = 0
        part = _step_response(part_numerator, fraction.denominator, scaled_times, fraction.roots)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            contribution = fraction.sign * np.sign(part) * np.exp(log_gain + np.log(np.abs(part)))
        total = total + contribution
        spread = spread + np.abs(contribution)
    if not np.all(np.isfinite(spread)):
        return total                               # beyond LIMIT: the caller names it
    if spread.max() > MODAL_SPREAD * max(float(np.abs(total).max()), np.finfo(float).tiny):
        raise _StiffResponseError("the responses of its groups of modes cancel beyond the "
                                  "digits of double precision")
    return total


def _controllable_realisation(numerator: np.ndarray, closed: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A, B, C, D of numerator(s)/closed(s) in controllable canonical form.

    ``closed`` is monic of degree n >= 1 and ``numerator`` has n + 1 coefficients (leading zeros
    for a strictly proper transfer function). The first row of A is -closed[1:], ones sit below
    the diagonal, B = e_1 and D = numerator[0]; C is the remainder numerator - D closed without
    its leading zero (C is 1-D, D a float). This is the realisation ``scipy.signal.tf2ss`` gives.

    Examples
    --------
    >>> a, b, c, d = _controllable_realisation(np.array([0.0, 1.0, 3.0]), np.array([1.0, 2.0, 5.0]))
    >>> a.tolist(), b.ravel().tolist(), c.tolist(), d
    ([[-2.0, -5.0], [1.0, 0.0]], [1.0, 0.0], [1.0, 3.0], 0.0)
    """
    order = closed.size - 1
    a = np.zeros((order, order))
    a[0] = -closed[1:]
    a[np.arange(1, order), np.arange(order - 1)] = 1.0
    b = np.zeros((order, 1))
    b[0, 0] = 1.0
    d = float(numerator[0])
    return a, b, numerator[1:] - d * closed[1:], d


def real_gain(gain: Any) -> float:
    """One gain as a finite float; strings and booleans are refused, never parsed.

    Examples
    --------
    >>> real_gain(2), real_gain(np.float32(0.5))
    (2.0, 0.5)
    >>> real_gain("1")
    Traceback (most recent call last):
    ...
    rootlocus.errors.InvalidGainsError: the gain is '1'; pass a real number (strings are never parsed)
    """
    return finite_real(gain, "the gain", InvalidGainsError)


def _gains(gains: Any) -> np.ndarray:
    return finite_reals(gains, "gains", InvalidGainsError)


def _times(times: Any) -> np.ndarray:
    array = finite_reals(times, "times", InvalidTimesError, at_least=2)
    if array[0] < 0 or np.any(np.diff(array) <= 0):
        raise InvalidTimesError("times must hold at least two finite, non-negative, strictly "
                                "increasing values (for example numpy.linspace(0, 10, 501))")
    return array


__all__ = ["LIMIT", "ClosedLoopResponses", "ResponseKind", "closed_loop_coefficients",
           "closed_loop_responses", "real_gain",
           "responses_within_range"]
