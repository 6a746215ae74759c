"""Drive a locus: a gain slider that moves the closed-loop roots along it.

:func:`gain_slider` shows the locus of d(s) + k n(s) = 0 for one sign of k with the closed-loop
roots at the slider's gain marked on it, a table of their damping ratio zeta and natural
frequency omega_n, and the free response of the closed loop (y(0) = 1, see
:mod:`rootlocus.closedloop`). Dragging the slider (ipywidgets, logarithmic in |k|) moves the
roots and updates the table and the response.

Everything the slider shows comes from one pure function, :func:`slider_state`: gain -> a frozen
:class:`SliderState`, so it can be tested without a browser. Where no widget front end exists
(ipywidgets not installed, no kernel, a graded or CI run through nbclient) the same object
shows as a static figure at its initial gain: its display carries the figure as PNG beside the
widget, and a front end that cannot draw widgets shows the picture instead.

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> state = slider_state(OpenLoop(num=1, den=s * (s + 2)), 2.0, [0.0, 1.0])
>>> state.roots.round(9).tolist(), state.damping.round(4).tolist(), state.frequency.round(4).tolist()
([(-1-1j), (-1+1j)], [0.7071, 0.7071], [1.4142, 1.4142])
>>> slider = gain_slider(OpenLoop(num=1, den=s * (s + 2)), gains=(0.1, 10.0), value=2.0,
...                      static=True)
>>> slider.widget is None, slider.state.gain
(True, 2.0)
>>> slider.set_gain(0.5).roots.real.round(4).tolist()
[-1.7071, -0.2929]
"""

from __future__ import annotations

import html
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import doubles
from .arguments import require_openloop
from .closedloop import real_gain, responses_within_range
from .errors import InvalidGainsError, InvalidTimesError
from .evans import evans_rules
from .openloop import OpenLoop
from .scalars import finite_real, finite_reals, locus_sign

#: Times of the free response when none are given: about five time constants of the slowest
#: nonzero pole, at most 600 s, in 401 points.
_DEFAULT_POINTS = 401

#: The smallest positive double (subnormal): the default range never reaches down to zero.
_SMALLEST_GAIN = 5e-324


@dataclass(frozen=True, eq=False)
class SliderState:
    """What the slider shows at one gain.

    Attributes
    ----------
    gain : float
    roots : numpy.ndarray
        The closed-loop roots, sorted by real part, then imaginary part (complex).
    damping : numpy.ndarray
        zeta of each root (``nan`` for a root at the origin).
    frequency : numpy.ndarray
        omega_n = |root| of each root.
    times : numpy.ndarray
        The times asked for, up to the last at which the response stays within 1e308.
    response : numpy.ndarray
        The free response y(t) of the closed loop, y(0) = 1, at ``times``.
    leaves_range_at : float or None
        About when the response of an unstable closed loop passes 1e308, the end of double
        precision's range, before the last time asked for (None when it stays within).
    """

    gain: float
    roots: np.ndarray
    damping: np.ndarray
    frequency: np.ndarray
    times: np.ndarray
    response: np.ndarray
    leaves_range_at: float | None = None

    def table(self) -> list[dict[str, float]]:
        """One row per root in the upper half-plane or on the real axis: its parts, zeta, omega_n.

        Examples
        --------
        >>> from rootlocus import OpenLoop, s
        >>> slider_state(OpenLoop(num=1, den=s**2 + 2*s + 4), 0.0, [0, 1]).table()
        [{'real': -1.0, 'imag': 1.732051, 'zeta': 0.5, 'omega_n': 2.0}]
        """
        rows = []
        for root, zeta, omega in zip(self.roots, self.damping, self.frequency):
            if root.imag < 0:
                continue
            rows.append({"real": round(float(root.real), 6), "imag": round(float(root.imag), 6),
                         "zeta": round(float(zeta), 6), "omega_n": round(float(omega), 6)})
        return rows


def slider_state(openloop: OpenLoop, gain: Any, times: Sequence[float] | np.ndarray) -> SliderState:
    """The closed-loop roots, their zeta and omega_n and the free response at one gain.

    The response of an unstable closed loop is given up to the last time at which it stays
    within 1e308 (:func:`rootlocus.closedloop.responses_within_range`), and the state says about
    when it passes it.

    Parameters
    ----------
    openloop
        The open loop k n(s)/d(s), numeric coefficients.
    gain
        k, a finite real number at which d + k n keeps its degree.
    times
        Times of the response (increasing, from 0 or later).

    Returns
    -------
    SliderState

    Raises
    ------
    InvalidGainsError
        If ``gain`` is not a finite real number.
    InvalidTimesError
        If ``times`` is not usable.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> state = slider_state(OpenLoop(num=1, den=s - 1), 0.5, [0, 1000, 2000, 3000])
    >>> state.times.tolist(), round(state.leaves_range_at)          # y = exp(t / 2)
    ([0.0, 1000.0], 1418)
    """
    k = real_gain(gain)
    responses, leaves = responses_within_range(openloop, k, times, kind="initial")
    roots = responses.roots[0].astype(complex)
    roots = roots[np.lexsort((roots.imag, roots.real))]
    scale = max(1.0, float(np.abs(roots).max(initial=0.0)))
    roots = np.where(np.abs(roots.imag) <= 1e-10 * scale, roots.real + 0j, roots)
    frequency = np.abs(roots)
    with np.errstate(divide="ignore", invalid="ignore"):
        damping = np.where(frequency > 0, -roots.real / np.where(frequency > 0, frequency, 1.0),
                           np.nan)
    return SliderState(gain=k, roots=roots, damping=damping, frequency=frequency,
                       times=responses.times, response=responses.outputs[0],
                       leaves_range_at=leaves)


class GainSlider:
    """A locus with a gain slider; build it with :func:`gain_slider`.

    Attributes
    ----------
    openloop : OpenLoop
    sign : int
        The sign of every gain the slider reaches.
    gains : tuple of float
        The slider's range (k at either end).
    state : SliderState
        What is shown now.
    figure : matplotlib.figure.Figure
        The locus, the roots at ``state.gain`` and the response.
    widget : ipywidgets.VBox or None
        The slider with the picture and the table; None where widgets are not used.
    slider : ipywidgets.FloatLogSlider or None
        The slider itself (its value is |k|).
    """

    def __init__(self, openloop: OpenLoop, gains: tuple[float, float], value: float,
                 times: np.ndarray, widgets: Any | None) -> None:
        from .plot.slider import SliderFigure

        self.openloop = openloop
        self.gains = gains
        self.sign = 1 if gains[0] > 0 else -1
        self.times = times
        self.state = slider_state(openloop, value, times)
        self._drawing = SliderFigure(openloop, self.sign, gains, self.state)
        self.figure = self._drawing.figure
        self.widget = None
        self.slider = None
        self._image = None
        self._table = None
        self._png: bytes | None = None
        if widgets is not None:
            self._build_widget(widgets)

    def _build_widget(self, widgets: Any) -> None:
        low, high = sorted(abs(g) for g in self.gains)
        self.slider = widgets.FloatLogSlider(
            value=abs(self.state.gain), base=10, min=math.log10(low), max=math.log10(high),
            step=(math.log10(high) - math.log10(low)) / 400,
            description="|k|" if self.sign > 0 else "|k|, k < 0", continuous_update=False,
            readout_format=".4g", layout=widgets.Layout(width="70%"),
            style={"description_width": "initial"})
        self._image = widgets.Image(value=self._picture(), format="png",
                                    layout=widgets.Layout(width="76%", height="auto"))
        self._table = widgets.HTML(value=_table_html(self.state),
                                   layout=widgets.Layout(width="23%", margin="0 0 0 1%"))
        self.slider.observe(self._on_change, names="value")
        self.widget = widgets.VBox([self.slider, widgets.HBox([self._image, self._table])],
                                   layout=widgets.Layout(width="100%"))

    def _on_change(self, change: dict[str, Any]) -> None:
        self.set_gain(self.sign * float(change["new"]))

    def set_gain(self, gain: float) -> SliderState:
        """Move the roots to ``gain``: recompute the state and redraw (the widget too).

        Raises
        ------
        InvalidGainsError
            If ``gain`` is not a finite real number (strings and booleans are refused), or has
            the wrong sign or is outside the slider's range.
        """
        gain = _gain_within(gain, "the gain", self.gains, tolerance=1e-9)
        self.state = slider_state(self.openloop, gain, self.times)
        self._drawing.show(self.state)
        self._png = None
        if self._image is not None:
            self._image.value = self._picture()
            self._table.value = _table_html(self.state)
        return self.state

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict[str, Any]:
        bundle: dict[str, Any] = {}
        if self.widget is not None:
            bundle.update(self.widget._repr_mimebundle_(include=include, exclude=exclude) or {})
        if _png_wanted():
            bundle["image/png"] = self._picture()
        bundle["text/plain"] = repr(self)
        return bundle

    def _picture(self) -> bytes:
        """The figure at the current gain as PNG, rendered once per gain (the widget's image and
        the display's static copy are the same picture)."""
        if self._png is None:
            self._png = self._drawing.png()
        return self._png

    def __repr__(self) -> str:
        return (f"<GainSlider k = {self.state.gain:.4g} in {self.gains[0]:g} .. {self.gains[1]:g}, "
                f"{len(self.state.roots)} closed-loop roots>")


def gain_slider(openloop: OpenLoop, *, sign: int = +1, gains: tuple[float, float] | None = None,
                value: float | None = None, times: Sequence[float] | np.ndarray | None = None,
                static: bool | None = None) -> GainSlider:
    """A root locus whose closed-loop roots follow a gain slider.

    Parameters
    ----------
    openloop
        The open loop k n(s)/d(s), numeric coefficients.
    sign
        The locus: +1 (k > 0) or -1 (k < 0); ignored when ``gains`` is given.
    gains
        The slider's range (k at either end, both nonzero and of one sign); by default from
        1/100 to 100 times the largest event gain of that sign (breakaway, j-omega crossing),
        or 0.01 .. 100 when it has none.
    value
        The initial gain; by default the geometric mean of the range.
    times
        Times of the free response; by default 0 to five time constants of the slowest stable
        open-loop pole (at most 600 s), 401 points.
    static
        True for a static figure only, False to require widgets; by default widgets are used
        when ipywidgets is installed and the code runs in a Jupyter kernel that displays images
        (not in a graded run, whose kernel computes only the text form of what it shows).

    Returns
    -------
    GainSlider
        Show it as a cell's value; move it by dragging, or with :meth:`GainSlider.set_gain`.

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an OpenLoop.
    LocusSignError
        If ``sign`` is not +1 or -1.
    InvalidGainsError
        If ``gains`` is not two different finite real gains of one sign, or ``value`` is not a
        finite real gain within them (strings and booleans are refused, never parsed).
    ModuleNotFoundError
        If ``static=False`` and ipywidgets is not installed (``pip install ipywidgets``).
    """
    require_openloop(openloop, "gain_slider")
    sign = locus_sign(sign, "pass +1 (k > 0) or -1 (k < 0)")
    if gains is None:
        events = [abs(g) for g in evans_rules(openloop).event_gains(sign)]
        reference = max(events) if events else 1.0
        gains = (sign * max(reference / 100.0, _SMALLEST_GAIN),
                 sign * min(reference * 100.0, sys.float_info.max))
    gains = _checked_range(gains)
    value = _geometric_mean(gains) if value is None else value
    value = _gain_within(value, "value", gains, tolerance=0.0)
    grid = (finite_reals(times, "times", InvalidTimesError, at_least=2) if times is not None
            else _default_times(openloop))
    widgets = None
    if static is not True:
        widgets = _widgets(required=static is False)
    return GainSlider(openloop, gains, value, grid, widgets)


def _checked_range(gains: Any) -> tuple[float, float]:
    """The slider's range read from ``gains``: two different finite real gains of one sign,
    smaller |k| first."""
    ends = finite_reals(gains, "gains", InvalidGainsError, at_least=2)
    if ends.size != 2:
        raise InvalidGainsError(f"gains holds {ends.size} values; pass two gains (start, stop)")
    first, second = float(ends[0]), float(ends[1])
    if first == 0 or second == 0 or (first > 0) != (second > 0) or first == second:
        raise InvalidGainsError(
            f"gains=({first:g}, {second:g}); the slider is logarithmic in |k|, so give two "
            "different nonzero gains of one sign, for example (-0.01, -10)")
    return (first, second) if abs(first) < abs(second) else (second, first)


def _geometric_mean(gains: tuple[float, float]) -> float:
    """The gain halfway along the logarithmic slider, computed in logarithms so that neither
    the product of the ends nor its square root leaves double precision's range."""
    middle = math.exp((math.log(abs(gains[0])) + math.log(abs(gains[1]))) / 2.0)
    low, high = sorted(abs(g) for g in gains)
    return math.copysign(min(max(middle, low), high), gains[0])


def _gain_within(value: Any, what: str, gains: tuple[float, float], tolerance: float) -> float:
    """``value`` as a float gain of the slider's sign within its range (``tolerance`` relative
    at either end), or InvalidGainsError naming ``what``."""
    gain = finite_real(value, what, InvalidGainsError)
    low, high = sorted(abs(g) for g in gains)
    same_sign = gain != 0 and (gain > 0) == (gains[0] > 0)
    if not same_sign or not (low * (1 - tolerance) <= abs(gain) <= high * (1 + tolerance)):
        shown = f"{what}={gain:g}" if what.isidentifier() else f"{what} {gain:g}"
        raise InvalidGainsError(f"{shown} is outside the slider's range "
                                f"{gains[0]:g} .. {gains[1]:g}; pass a gain within it")
    return gain


def _default_times(openloop: OpenLoop) -> np.ndarray:
    poles = doubles.roots(openloop.den_array, "d(s)")
    stable = -poles.real[poles.real < 0]
    slowest = float(stable.min()) if stable.size else 1.0
    return np.linspace(0.0, min(5.0 / slowest, 600.0), _DEFAULT_POINTS)


def _widgets(required: bool) -> Any | None:
    try:
        import ipywidgets
    except ModuleNotFoundError:
        if required:
            raise ModuleNotFoundError(
                "static=False needs ipywidgets: pip install ipywidgets (or "
                "pip install 'rootlocus-kit[lab]')") from None
        return None
    if required:
        return ipywidgets
    try:
        from IPython import get_ipython
    except ModuleNotFoundError:
        return None
    shell = get_ipython()
    in_kernel = shell is not None and getattr(shell, "kernel", None) is not None
    # a kernel that computes no images (a graded run) shows nothing a widget could draw into
    return ipywidgets if in_kernel and _png_wanted() else None


def _png_wanted() -> bool:
    """False where the kernel computes no images (a graded run); True otherwise."""
    try:
        from IPython import get_ipython
    except ModuleNotFoundError:
        return True
    shell = get_ipython()
    if shell is None:
        return True
    formatter = shell.display_formatter.formatters.get("image/png")
    return bool(formatter is not None and formatter.enabled)


def _table_html(state: SliderState) -> str:
    rows = "".join(
        f"<tr><td>{row['real']:.4g} {'+' if row['imag'] >= 0 else '-'} j{abs(row['imag']):.4g}</td>"
        f"<td>{row['zeta']:.3f}</td><td>{row['omega_n']:.4g}</td></tr>" for row in state.table())
    return (f"<b>k = {html.escape(f'{state.gain:.4g}')}</b>"
            "<table><tr><th>root</th><th>zeta</th><th>omega_n (rad/s)</th></tr>"
            f"{rows}</table>")


__all__ = ["GainSlider", "SliderState", "gain_slider", "slider_state"]
