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

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from scipy import linalg

from . import doubles
from .arguments import require_openloop
from .errors import InvalidGainsError, InvalidTimesError, ResponseKindError
from .openloop import OpenLoop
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
    if kind not in ("initial", "step"):
        raise ResponseKindError(f"kind is {kind!r}; pass 'initial' (free response) or 'step'")
    gain_array = _gains(gains)
    time_array = _times(times)
    den, num = openloop.den_array, openloop.num_array
    num = np.concatenate([np.zeros(den.size - num.size), num])
    outputs = np.empty((gain_array.size, time_array.size))
    roots = np.empty((gain_array.size, den.size - 1), dtype=complex)
    for row, gain in enumerate(gain_array):
        closed = den + gain * num
        if abs(closed[0]) <= 1e-12 * (abs(den[0]) + abs(gain * num[0])):
            raise InvalidGainsError(
                f"at k = {gain:g} the leading coefficient of d(s) + k n(s) vanishes (a root is at "
                "infinity); choose another gain")
        roots[row] = doubles.roots(closed, f"d(s) + k n(s) at k = {gain:g}")   # first: refuses overflow
        closed = closed / closed[0]
        if kind == "initial":
            outputs[row] = _free_response(closed, time_array)
        else:
            outputs[row] = _step_response(gain * num / (den[0] + gain * num[0]), closed, time_array)
    return ClosedLoopResponses(openloop=openloop, kind=kind, gains=gain_array, times=time_array,
                               outputs=outputs, roots=roots)


def _free_response(closed: np.ndarray, times: np.ndarray) -> np.ndarray:
    """y(t) of p(D) y = 0, y(0) = 1, other derivatives 0 (state: y and its derivatives)."""
    order = closed.size - 1
    if order == 0:
        return np.zeros_like(times)
    matrix = np.zeros((order, order))
    matrix[np.arange(order - 1), np.arange(1, order)] = 1.0
    matrix[-1, :] = -closed[:0:-1]
    start = np.zeros(order)
    start[0] = 1.0
    return _propagate(matrix, start, times)[:, 0]


def _propagate(matrix: np.ndarray, start: np.ndarray, times: np.ndarray) -> np.ndarray:
    """exp(matrix t) start at every time, shape (t, n): one matrix exponential per distinct step.

    Uniformly spaced times (the usual numpy.linspace) need a single exponential, applied step by
    step; others get one per step.
    """
    states = np.empty((times.size, start.size))
    state = linalg.expm(matrix * times[0]) @ start if times[0] != 0 else start.copy()
    states[0] = state
    steps = np.diff(times)
    uniform = bool(np.allclose(steps, steps[0], rtol=1e-9, atol=0.0))
    transition = linalg.expm(matrix * steps[0]) if uniform else None
    for i, step in enumerate(steps, start=1):
        state = (transition if uniform else linalg.expm(matrix * step)) @ state
        states[i] = state
    return states


def _step_response(numerator: np.ndarray, closed: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Unit-step response of numerator/closed (closed monic, numerator as long): the state of the
    realisation augmented by the constant input, propagated exactly."""
    if closed.size == 1:
        return np.full_like(times, numerator[-1])
    a, b, c, d = _controllable_realisation(numerator, closed)
    order = a.shape[0]
    augmented = np.zeros((order + 1, order + 1))
    augmented[:order, :order], augmented[:order, order:] = a, b
    start = np.zeros(order + 1)
    start[order] = 1.0
    states = _propagate(augmented, start, times)
    return states[:, :order] @ c + d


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


__all__ = ["ClosedLoopResponses", "ResponseKind", "closed_loop_responses", "real_gain"]
