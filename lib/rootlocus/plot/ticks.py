"""Tick marks for axes a lesson draws with matplotlib itself (``plt.subplots``).

:func:`tick_marks` gives such axes the ticks, tick labels and grid of the course's own figures:
one :class:`~rootlocus.plot._marks.ScaleMarks` artist per axes instead of matplotlib's Tick
objects (each two lines, a grid line and two texts, made for every place at once), drawing
the same pixels. It takes the places of the ticks, and their labels, as ``ax.set_xticks``
does, or leaves them to the view.

Examples
--------
>>> from matplotlib.figure import Figure
>>> from rootlocus.plot import tick_marks
>>> ax = Figure(figsize=(6.0, 4.0)).subplots()
>>> ax.set(xscale="log", xlim=(40.0, 450.0), ylim=(0.0, 2.0))
[None, (40.0, 450.0), (0.0, 2.0)]
>>> tick_marks(ax, x=[50, 100, 200, 400], x_labels=["50", "100", "200", "400"])
>>> list(ax.get_xticks())                     # matplotlib makes no ticks of its own
[]
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes

from ..errors import TickMarksError
from ..scalars import finite_reals
from ._common import flag, scale_marks, text
from ._marks import ScaleMarks


def tick_marks(*axes: Axes, x: Sequence[float] | None = None, y: Sequence[float] | None = None,
               x_labels: Sequence[str] | None = None, y_labels: Sequence[str] | None = None,
               grid: bool | None = None) -> None:
    """Draw the ticks, tick labels and grid of each of ``axes`` as the course's figures do.

    Set the axes' scales (``xscale="log"``) first; limits may be set before or after.

    Parameters
    ----------
    *axes
        The axes (from ``plt.subplots`` or any other matplotlib call).
    x, y
        Major ticks at these places, no minor ticks, as after ``ax.set_xticks(x)`` and
        ``ax.minorticks_off()``, except that only those inside the view are drawn (matplotlib
        widens the view to show them all). None (default): at most six
        intervals at matplotlib's round steps on a linear axis, whole decades (with unlabelled
        ticks at 2 and 5 times each, over at most three decades) on a log axis, where
        matplotlib puts them on an axis of categories or dates (plotted strings or dates),
        placed anew for the view at every drawing.
    x_labels, y_labels
        One label per place of ``x`` or ``y`` (empty strings: ticks without labels); None
        (default): the values written out, with a true minus sign and as many digits as
        tell the ticks apart; on an axis of categories or dates, as its formatter writes
        them.
    grid
        Grid lines at the major ticks; None (default) as matplotlib's ``axes.grid`` setting
        says.

    Raises
    ------
    TickMarksError
        If no axes are given or one is not rectilinear matplotlib Axes (polar and 3-D axes
        keep matplotlib's ticks), labels come without places,
        their number differs from the number of places, or the places are not one flat list
        of finite numbers or place a tick twice, or labels are not a list of strings.
    PlotOptionError
        If ``grid`` is not True, False or None, or a label holds mathtext (between ``$`` signs)
        matplotlib cannot typeset.

    Notes
    -----
    matplotlib's ``Axes.tick_params`` and ``Axes.grid`` do not reach these marks; ticks set
    afterwards with ``ax.set_xticks`` give that axis back to matplotlib.
    """
    if not axes:
        raise TickMarksError("tick_marks was given no axes; pass the axes to mark, for example "
                             "tick_marks(ax, x=[...])")
    for ax in axes:
        if not isinstance(ax, Axes):
            hint = (" (for the array plt.subplots returns, pass *axes.flat)"
                    if isinstance(ax, np.ndarray) else "")
            raise TickMarksError(f"tick_marks takes matplotlib Axes, not {type(ax).__name__}"
                                 f"{hint}")
        if ax.name != "rectilinear":
            raise TickMarksError(f"tick_marks marks rectilinear axes, not {ax.name} Axes "
                                 f"({type(ax).__name__}); leave the ticks of those to matplotlib "
                                 "(ax.set_xticks, ax.tick_params)")
    grid = flag(grid, "grid", none=True)
    places = {"x": _places("x", x, x_labels), "y": _places("y", y, y_labels)}
    for ax in axes:
        drawn = scale_marks(ax)
        if drawn is not None:
            drawn.remove()
        ScaleMarks(ax, grid=grid, x=places["x"], y=places["y"],
                   x_labels=None if x_labels is None else list(x_labels),
                   y_labels=None if y_labels is None else list(y_labels))


def _places(name: str, values: Sequence[float] | None,
            labels: Sequence[str] | None) -> list[float] | None:
    if values is None:
        if labels is not None:
            raise TickMarksError(f"{name}_labels given without {name}: pass the places of the "
                                 f"ticks as {name}=[...] with their labels")
        return None
    places = finite_reals(values, f"{name} (the places of the ticks)", TickMarksError,
                          at_least=0)
    if np.unique(places).size != places.size:
        raise TickMarksError(f"{name} places a tick twice; give each place once")
    if labels is None:
        return places.tolist()
    if (isinstance(labels, (str, bytes)) or not isinstance(labels, (Sequence, np.ndarray))
            or np.ndim(labels) != 1):
        raise TickMarksError(f"{name}_labels is {labels!r}; pass a list of strings, one per "
                             "place")
    if not all(isinstance(label, str) for label in labels):
        raise TickMarksError(f"{name}_labels holds something other than a str; pass a list of "
                             "strings, one per place")
    if len(labels) != places.size:
        raise TickMarksError(f"{len(labels)} {name}_labels for {places.size} places in {name}; "
                             "give one label per place")
    for number, label in enumerate(labels):
        text(label, f"{name}_labels[{number}]")
    return places.tolist()


__all__ = ["tick_marks"]
