"""Time responses at chosen gains beside the locus, the roots of each gain marked on it.

:func:`response_plot` draws a :class:`rootlocus.closedloop.ClosedLoopResponses`: on the left the
locus (:func:`rootlocus.plot.root_locus_plot`) with the closed-loop roots of every chosen gain
marked in that gain's colour, on the right the responses y(t) in the same colours, so that a
root's place on the locus and the motion it makes can be compared directly.

Examples
--------
>>> import numpy as np
>>> from rootlocus import OpenLoop, s
>>> from rootlocus.closedloop import closed_loop_responses
>>> responses = closed_loop_responses(OpenLoop(num=1, den=s * (s + 2)), [0.5, 5.0],
...                                   np.linspace(0, 6, 301))
>>> handle = response_plot(responses)
>>> [line.get_label() for line in handle.lines]
['k = 0.5', 'k = 5']
>>> np.sort_complex(handle.markers[1].get_xdata() + 1j * handle.markers[1].get_ydata())
array([-1.-2.j, -1.+2.j])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..arguments import require
from ._common import emptiest_corner, few_ticks, flag, new_figure, png, text
from .locus import LocusPlot, draw_locus

if TYPE_CHECKING:  # for annotations only: closedloop imports scipy.signal, a costly import
    from ..closedloop import ClosedLoopResponses

_COLOURS = ("crimson", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")


@dataclass(frozen=True)
class ResponsePlot:
    """What :func:`response_plot` drew.

    Attributes
    ----------
    figure
    locus : LocusPlot
        The locus panel.
    response_axes : Axes
    responses : ClosedLoopResponses
    markers : tuple of Line2D
        The closed-loop roots of each gain on the locus panel (marker-only lines), in the order
        of ``responses.gains``.
    lines : tuple of Line2D
        y(t) at each gain, same order.
    """

    figure: Figure
    locus: LocusPlot
    response_axes: Axes
    responses: ClosedLoopResponses
    markers: tuple[Line2D, ...]
    lines: tuple[Line2D, ...]

    def _repr_png_(self) -> bytes:
        return png(self.figure)


def response_plot(responses: ClosedLoopResponses, *, grid: bool = True,
                  ylabel: str | None = None) -> ResponsePlot:
    """The locus with the roots of each chosen gain marked, and the responses beside it.

    Parameters
    ----------
    responses
        From :func:`rootlocus.closedloop.closed_loop_responses`.
    grid
        Draw lines of constant zeta and omega_n on the locus.
    ylabel
        Label of the response axis (a str, empty for none); None (default) names the kind of
        response.

    Returns
    -------
    ResponsePlot

    Raises
    ------
    ArgumentTypeError
        If ``responses`` is not a ClosedLoopResponses.
    PlotOptionError
        If ``grid`` is not True or False, or ``ylabel`` neither a str nor None.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> from rootlocus.closedloop import closed_loop_responses
    >>> handle = response_plot(closed_loop_responses(OpenLoop(num=1, den=s + 1), [1.0, 3.0],
    ...                                              [0.0, 0.5, 1.0], kind="step"))
    >>> [line.get_ydata()[-1].round(4) for line in handle.lines]      # 1/2 (1 - e^-2), 3/4 (1 - e^-4)
    [np.float64(0.4323), np.float64(0.7363)]
    """
    from ..closedloop import ClosedLoopResponses  # here, not at the top: see TYPE_CHECKING

    require(responses, ClosedLoopResponses, "response_plot",
            "make one with closed_loop_responses(openloop, gains, times)")
    grid = flag(grid, "grid")
    ylabel = text(ylabel, "ylabel")
    if ylabel is None:
        ylabel = ("free response y(t), y(0) = 1" if responses.kind == "initial"
                  else "unit-step response y(t)")
    figure, (locus_axes, response_axes) = new_figure((13.0, 5.2), columns=2,
                                                     width_ratios=[1.15, 1.0])
    signs = sorted({1 if g >= 0 else -1 for g in responses.gains}, reverse=True)
    markers, lines = [], []
    for number, gain in enumerate(responses.gains):
        colour = _COLOURS[number % len(_COLOURS)]
        roots = responses.roots[number]
        (marker,) = locus_axes.plot(roots.real, roots.imag, "o", color=colour, markersize=8,
                                    markeredgecolor="black", zorder=8, label=f"k = {gain:g}")
        markers.append(marker)
        (line,) = response_axes.plot(responses.times, responses.outputs[number], color=colour,
                                     linewidth=1.5, label=f"k = {gain:g}")
        lines.append(line)
    locus = draw_locus(responses.openloop, locus_axes, sign=signs[0] if len(signs) == 1 else None,
                       slow_mode_inset=False, grid=grid, include=responses.roots.ravel(),
                       legend_extra=markers)
    response_axes.axhline(0.0, color="0.6", linewidth=0.6)
    response_axes.set_xlabel("time t (s)")
    response_axes.set_ylabel(ylabel)
    few_ticks(response_axes, grid=True)
    handles, names = response_axes.get_legend_handles_labels()
    response_axes.legend(handles, names, fontsize=8, loc=emptiest_corner(response_axes, names))
    return ResponsePlot(figure=figure, locus=locus, response_axes=response_axes,
                        responses=responses, markers=tuple(markers), lines=tuple(lines))


__all__ = ["ResponsePlot", "response_plot"]
