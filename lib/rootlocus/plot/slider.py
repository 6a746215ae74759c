"""The figure behind :func:`rootlocus.interactive.gain_slider`: a locus, the roots at one gain,
their zeta and omega_n, and the free response, redrawn in place when the gain changes.

Examples
--------
>>> import numpy as np
>>> from rootlocus import OpenLoop, s
>>> from rootlocus.interactive import slider_state
>>> loop = OpenLoop(num=1, den=s * (s + 2))
>>> drawing = SliderFigure(loop, 1, (0.1, 10.0), slider_state(loop, 2.0, np.linspace(0, 5, 51)))
>>> np.sort_complex(drawing.roots.get_xdata() + 1j * drawing.roots.get_ydata()).round(9).tolist()
[(-1-1j), (-1+1j)]
>>> drawing.show(slider_state(loop, 0.5, np.linspace(0, 5, 51)))
>>> np.sort(drawing.roots.get_xdata()).round(4).tolist()
[-1.7071, -0.2929]
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..arguments import require, require_openloop
from ..errors import InvalidGainsError
from ..locus import root_locus_map
from ..openloop import OpenLoop
from ..scalars import finite_reals
from ._common import TITLE_Y, few_ticks, new_figure, png
from .locus import root_locus_plot

if TYPE_CHECKING:  # pragma: no cover
    from ..interactive import SliderState


class SliderFigure:
    """Locus on the left with the roots marked, free response on the right; updated by :meth:`show`.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
    locus : rootlocus.plot.LocusPlot
    roots : matplotlib.lines.Line2D
        The closed-loop roots at the current gain (marker-only line).
    response : matplotlib.lines.Line2D
        The free response at the current gain.
    readout : matplotlib.text.Text
        The gain and the zeta, omega_n of the roots, as text on the locus.

    Raises
    ------
    NotOpenLoopError
        If ``openloop`` is not an OpenLoop.
    InvalidGainsError
        If ``gains`` is not two finite real numbers.
    ArgumentTypeError
        If ``state`` is not a SliderState.
    """

    def __init__(self, openloop: OpenLoop, sign: int, gains: tuple[float, float],
                 state: SliderState) -> None:
        require_openloop(openloop, "SliderFigure")
        ends = finite_reals(gains, "gains", InvalidGainsError, at_least=2)
        if ends.size != 2:
            raise InvalidGainsError(f"gains holds {ends.size} values; pass the slider's two "
                                    "ends (start, stop)")
        gains = (float(ends[0]), float(ends[1]))
        _checked_state(state, "SliderFigure")
        self.figure, (locus_axes, self.response_axes) = new_figure((12.0, 5.0), columns=2,
                                                                  width_ratios=[1.2, 1.0])
        far = root_locus_map(openloop, sign, gains=[0.0, gains[0], gains[1]])
        self.locus = root_locus_plot(openloop, locus_axes, sign=sign, slow_mode_inset=False,
                                     grid=True, include=far.roots[np.isfinite(far.roots)].ravel())
        (self.roots,) = locus_axes.plot([], [], "o", color="crimson", markersize=10,
                                        markeredgecolor="black", zorder=9, label="closed loop")
        self.readout = locus_axes.text(0.98, 0.98, "", transform=locus_axes.transAxes,
                                       ha="right", va="top", fontsize=9, family="monospace",
                                       zorder=10, bbox={"boxstyle": "round", "fc": "white",
                                                        "ec": "0.5", "alpha": 0.9})
        (self.response,) = self.response_axes.plot([], [], color="crimson", linewidth=1.6)
        self.response_axes.axhline(0.0, color="0.6", linewidth=0.6)
        self.response_axes.set_xlabel("time t (s)")
        self.response_axes.set_ylabel("free response y(t), y(0) = 1")
        few_ticks(self.response_axes, grid=True)
        self.show(state)

    def show(self, state: SliderState) -> None:
        """Move the markers, the readout and the response to ``state``.

        Raises
        ------
        ArgumentTypeError
            If ``state`` is not a SliderState.
        """
        _checked_state(state, "SliderFigure.show")
        self.roots.set_data(state.roots.real, state.roots.imag)
        lines = [f"k = {state.gain:.4g}"]
        for row in state.table():
            lines.append(f"{row['real']:.3g}{row['imag']:+.3g}j: zeta {row['zeta']:.3f}, "
                         f"omega_n {row['omega_n']:.3g}")
        self.readout.set_text("\n".join(lines))
        self.response.set_data(state.times, state.response)
        self.response_axes.relim()
        self.response_axes.autoscale_view()
        title = f"closed loop at k = {state.gain:.4g}"
        if state.leaves_range_at is not None:
            title += (f"\nunstable: y(t) passes 1e308 at about t = {state.leaves_range_at:.3g} s; "
                      "drawn up to there")
        self.response_axes.set_title(title, y=TITLE_Y)

    def png(self) -> bytes:
        """The figure as PNG bytes."""
        return png(self.figure)


def _checked_state(state: object, where: str) -> SliderState:
    """``state`` if it is a SliderState, else ArgumentTypeError saying how to make one."""
    from ..interactive import SliderState  # here: interactive imports scipy, a costly import

    return require(state, SliderState, where,
                   "make one with slider_state(openloop, gain, times)")


__all__ = ["SliderFigure"]
