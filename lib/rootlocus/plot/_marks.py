"""The ticks, tick labels and grid of the course's axes, drawn by one artist per axes.

matplotlib draws an axis's ticks as :class:`~matplotlib.axis.Tick` objects, each two lines, a
grid line and two texts with all their properties, made again whenever an axis needs more of
them than it has: in the course's figures that costs more than any curve. :class:`ScaleMarks`
draws the same marks with a handful of artists: per axis one marker-only line for the major
ticks and one for the minor ticks (matplotlib's own tick markers, at its sizes), one line for
the grid (``nan`` between its segments), and one plain :class:`~matplotlib.text.Text` per
label, kept and reused from one drawing to the next. Where the ticks go is decided at each
drawing from the axes' current view, so limits set after a figure is built (``ax.set_xlim``)
get ticks of their own, as with matplotlib's.

The axes keep a :class:`~matplotlib.ticker.NullLocator` for their own ticks (their formatters
are left as they are); an axis given ticks of its own afterwards (``ax.set_xticks``, a new
scale) is left to matplotlib, which then draws and labels them as it would have. An axis of
categories or dates (matplotlib's units, set by plotting strings or dates on it, before or
after the marks are made) has its ticks where its units put them and labels its formatter
writes, as matplotlib's own ticks would.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib import rcParams
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.axis import Axis
from matplotlib.lines import TICKDOWN, TICKLEFT, Line2D
from matplotlib.text import Text
from matplotlib.ticker import Formatter, Locator, NullLocator
from matplotlib.transforms import Bbox, Transform, offset_copy

from ._locators import (BetweenDecades, DecadeTicks, GivenTicks, ViewTicks, decade_label,
                        inside_view)

GRID_ALPHA = 0.3
"""Opacity of the grid lines a figure of the course asks for (``grid=True``); a grid that comes
from matplotlib's settings (``axes.grid``) keeps its own (``grid.alpha``)."""
MINUS = "\N{MINUS SIGN}"


class MarksDrawn(NullLocator):
    """The locator of an axis whose ticks a :class:`ScaleMarks` draws: none of matplotlib's."""


def linear_labels(values: Sequence[float]) -> list[str]:
    """Labels of evenly spaced ticks with the decimals their step needs, a true minus sign, no
    mathtext ("0.0", "2.5", "5.0"; "1e-05" style where fixed decimals would not do, with as
    many significant digits as it takes to tell the ticks apart).

    Examples
    --------
    >>> linear_labels([-4.0, -2.0, 0.0, 2.0])
    ['−4', '−2', '0', '2']
    >>> linear_labels([0.0, 2.5, 5.0]), linear_labels([-0.2, 0.0, 0.2])
    (['0.0', '2.5', '5.0'], ['−0.2', '0.0', '0.2'])
    >>> linear_labels([0.0, 0.25, 0.5]), linear_labels([0.0, 1e6, 2e6]), linear_labels([1.0])
    (['0.00', '0.25', '0.50'], ['0', '1e+06', '2e+06'], ['1'])
    >>> linear_labels([1.0, 1.0 + 2e-14, 1.0 + 4e-14])
    ['1', '1.00000000000002', '1.00000000000004']
    """
    values = [float(v) for v in values]
    steps = [b - a for a, b in zip(values, values[1:]) if b != a]
    step = min((abs(s) for s in steps), default=abs(values[0]) if values else 1.0) or 1.0
    biggest = max((abs(v) for v in values), default=0.0)
    if biggest >= 1e6 or step < 1e-4:
        texts = _distinct_significant(values)
    else:
        decimals = max(0, -math.floor(math.log10(step) + 1e-9))
        while decimals < 8 and abs(round(step * 10**decimals) - step * 10**decimals) > 1e-6:
            decimals += 1
        texts = [f"{v:.{decimals}f}" for v in values]
    return [MINUS + t[1:] if t.startswith("-") and t.strip("-0.") else t.lstrip("-")
            for t in texts]


def _distinct_significant(values: list[float]) -> list[str]:
    """``values`` in "g" style with three significant digits, or as many more (up to the 17
    that tell any two doubles apart) as it takes to write different values differently.

    Examples
    --------
    >>> _distinct_significant([1e6, 1e6 + 0.5, 1e6 + 1.0])
    ['1000000', '1000000.5', '1000001']
    """
    for digits in range(3, 18):
        texts = [f"{v:.{digits}g}" for v in values]
        if len(set(texts)) == len(set(values)):
            return texts
    return [repr(v) for v in values]


def unit_ticks(axis: Axis) -> tuple[Locator, Formatter] | None:
    """Where the units of ``axis`` (categories, dates: matplotlib's converters) put its ticks
    and how its formatter writes them, as matplotlib's own ticks of it would be placed and
    written; None for an axis of plain numbers.

    The locator is the converter's, made anew for the current units; the formatter is the
    axis's own where one was set on it (``ax.xaxis.set_major_formatter``), else the
    converter's.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().subplots()
    >>> _ = ax.plot(["low", "high"], [1.0, 2.0])
    >>> locator, formatter = unit_ticks(ax.xaxis)
    >>> formatter.format_ticks(list(locator())), unit_ticks(ax.yaxis)
    (['low', 'high'], None)
    """
    converter = axis.get_converter()
    if converter is None:
        return None
    info = converter.axisinfo(axis.get_units(), axis)
    if info is None:
        return None
    locator = info.majloc if info.majloc is not None else ViewTicks()
    locator.set_axis(axis)
    formatter = (info.majfmt if info.majfmt is not None and axis.isDefault_majfmt
                 else axis.get_major_formatter())
    if formatter is not axis.get_major_formatter():
        formatter.set_axis(axis)
    return locator, formatter


class _Axis:
    """The marks of one axis (x or y) of the axes: locators, lines and reused label texts."""

    def __init__(self, marks: ScaleMarks, name: str, grid: dict | None,
                 given: Sequence[float] | None = None,
                 given_labels: Sequence[str] | None = None) -> None:
        ax = marks.axes
        self.name = name
        tick = rcParams[f"{name}tick.major.size"], rcParams[f"{name}tick.minor.size"]
        width = rcParams[f"{name}tick.major.width"], rcParams[f"{name}tick.minor.width"]
        colour = rcParams[f"{name}tick.color"]
        self.pad = tick[0] + rcParams[f"{name}tick.major.pad"]
        self.axis = ax.xaxis if name == "x" else ax.yaxis
        log = self.axis.get_scale() == "log"
        self.major: Locator = (GivenTicks(given) if given is not None
                               else DecadeTicks() if log else ViewTicks())
        self.minor: Locator | None = BetweenDecades() if log and given is None else None
        self.given = given is not None
        self.given_labels = (None if given_labels is None else
                             dict(zip(np.asarray(given, dtype=float).ravel().tolist(),
                                      given_labels)))
        self.log = log
        self.labelpad = self.axis.labelpad
        self.axis.set_major_locator(MarksDrawn())
        self.axis.set_minor_locator(NullLocator())
        self.marker = TICKDOWN if name == "x" else TICKLEFT
        self.sizes, self.widths, self.colour = tick, width, colour
        self.grid_style = grid
        self._lines: tuple[Line2D, Line2D, Line2D | None] | None = None
        self.label_transform: Transform | None = None
        self.texts: list[Text] = []
        self.fontsize = (marks.fontsize if marks.fontsize is not None
                         else rcParams[f"{name}tick.labelsize"])
        self.label_colour = rcParams[f"{name}tick.labelcolor"]
        if self.label_colour == "inherit":
            self.label_colour = colour

    def lines(self) -> tuple[Line2D, Line2D, Line2D | None]:
        """The major ticks, the minor ticks and the grid (None: no grid), each one line, made
        on first use, with the settings of the time the marks were made: a figure that is
        never drawn (as in a notebook graded without figures) makes none."""
        if self._lines is None:
            ax = self.axis.axes
            base = ax.get_xaxis_transform() if self.name == "x" else ax.get_yaxis_transform()
            ticks, minor = (Line2D([], [], linestyle="none", marker=self.marker, markersize=size,
                                   markeredgewidth=width, color=self.colour, transform=base,
                                   clip_on=False)
                            for size, width in zip(self.sizes, self.widths))
            grid = (Line2D([], [], transform=base, **self.grid_style)
                    if self.grid_style is not None else None)
            for line in (ticks, minor, grid):
                if line is not None:
                    line.set_figure(ax.figure)
            if grid is not None:
                grid.set_clip_path(ax.patch)
            self._lines = (ticks, minor, grid)
        return self._lines

    @property
    def active(self) -> bool:
        """False once the axis was given ticks of its own (then matplotlib draws them)."""
        return isinstance(self.axis.get_major_locator(), MarksDrawn) and self.axis.get_visible()

    def update(self) -> None:
        """Place the ticks and labels for the current view."""
        low, high = self.axis.get_view_interval()
        units = unit_ticks(self.axis)
        locations = np.asarray(units[0]() if units is not None and not self.given
                               else self.major.tick_values(low, high), dtype=float)
        locations = inside_view(locations, low, high)
        minor = (np.asarray(self.minor.tick_values(low, high), dtype=float)
                 if self.minor is not None else np.array([]))
        minor = minor[~np.isin(minor, locations)]
        zeros = np.zeros(locations.size)
        ticks, minor_ticks, grid = self.lines()
        if self.name == "x":
            ticks.set_data(locations, zeros)
            minor_ticks.set_data(minor, np.zeros(minor.size))
        else:
            ticks.set_data(zeros, locations)
            minor_ticks.set_data(np.zeros(minor.size), minor)
        if grid is not None:
            across = np.tile([0.0, 1.0, np.nan], locations.size)
            along = np.repeat(locations, 3)
            along[2::3] = np.nan
            grid.set_data((along, across) if self.name == "x" else (across, along))
        if self.given_labels is not None:
            labels = [self.given_labels[v] for v in locations.tolist()]
        elif units is not None:
            labels = [str(label) for label in units[1].format_ticks(locations.tolist())]
        else:
            labels = ([decade_label(v) for v in locations] if self.log
                      else linear_labels(locations))
        if self.label_transform is None and labels:
            ax = self.axis.axes
            base = ax.get_xaxis_transform() if self.name == "x" else ax.get_yaxis_transform()
            self.label_transform = (offset_copy(base, ax.figure, y=-self.pad, units="points")
                                    if self.name == "x" else
                                    offset_copy(base, ax.figure, x=-self.pad, units="points"))
        while len(self.texts) < len(labels):
            text = Text(0.0, 0.0, "", fontsize=self.fontsize, color=self.label_colour,
                        transform=self.label_transform, clip_on=False,
                        ha="center" if self.name == "x" else "right",
                        va="top" if self.name == "x" else "center_baseline")
            text.set_figure(self.axis.axes.figure)
            self.texts.append(text)
        for text, value, label in zip(self.texts, locations, labels):
            text.set_position((value, 0.0) if self.name == "x" else (0.0, value))
            text.set_text(label)
        for text in self.texts[len(labels):]:
            text.set_text("")

    def shown(self) -> list[Text]:
        return [text for text in self.texts if text.get_text()]

    def extents(self, renderer) -> list[Bbox]:
        return [text.get_window_extent(renderer) for text in self.shown()]

    def artists(self) -> list[Artist]:
        ticks, minor_ticks, grid = self.lines()
        return [a for a in (grid, minor_ticks, ticks) if a is not None] + self.shown()

    def place_label(self, renderer) -> None:
        """Put the axis label its ``axes.labelpad`` clear of the tick labels, as matplotlib
        does. Every single-line label of one font has the same height in matplotlib's layout
        (each line is as tall as "lp"), so below the x axis one label says how far down they
        reach; beside the y axis the widest one counts, and every label is measured."""
        shown = self.shown() if self.active else []
        if self.name == "x":
            shown = shown[:1]
        extents = [text.get_window_extent(renderer) for text in shown]
        if not extents:
            self.axis.labelpad = self.labelpad
            return
        box = Bbox.union(extents)
        spine = self.axis.axes.spines["bottom" if self.name == "x" else "left"]
        edge = spine.get_window_extent(renderer)
        gap = (edge.y0 - box.y0) if self.name == "x" else (edge.x0 - box.x0)
        self.axis.labelpad = max(gap, 0.0) * 72.0 / self.axis.axes.figure.dpi + self.labelpad


class ScaleMarks(Artist):
    """Ticks, tick labels and (optionally) the grid of one axes, both axes' worth.

    Made by :func:`rootlocus.plot._common.few_ticks`; drawn beneath the axes' lines (at
    matplotlib's own zorder for ticks and grid), so the grid stays behind every curve. Sizes,
    widths, pads and colours are matplotlib's settings (``xtick.major.size`` and so on) at the
    time the marks are made.

    Parameters
    ----------
    ax
        The axes; its own ticks are switched off (:class:`~matplotlib.ticker.NullLocator`).
    grid
        Draw grid lines at the major ticks (at :data:`GRID_ALPHA`); by default as matplotlib's
        settings ``axes.grid`` and ``axes.grid.axis`` say (at ``grid.alpha``).
    fontsize
        Size of the tick labels (``xtick.labelsize``, ``ytick.labelsize`` when None).
    x, y
        Major ticks at these places of the x or y axis (those inside the view), with no minor
        ticks; by default placed for the view (see :func:`~rootlocus.plot._common.few_ticks`).
    x_labels, y_labels
        Their labels, one per place (empty strings for ticks without labels); by default the
        values written as the axis's own ticks would be.

    Examples
    --------
    >>> from rootlocus.plot._common import new_axes
    >>> ax = new_axes(None, (6.0, 4.0))
    >>> ax.set_xlim(-7.3, 2.1)
    (-7.3, 2.1)
    >>> marks = ScaleMarks(ax)
    >>> [text.get_text() for text in marks.labels("x")]
    ['−6', '−4', '−2', '0', '2']
    >>> list(ax.get_xticks())                     # matplotlib's own ticks are off
    []
    """

    zorder = 1.5

    def __init__(self, ax: Axes, *, grid: bool | None = None,
                 fontsize: float | None = None, x: Sequence[float] | None = None,
                 y: Sequence[float] | None = None, x_labels: Sequence[str] | None = None,
                 y_labels: Sequence[str] | None = None) -> None:
        super().__init__()
        self.fontsize = fontsize
        ax.add_artist(self)
        self.set_clip_on(False)
        style = {"color": rcParams["grid.color"], "linestyle": rcParams["grid.linestyle"],
                 "linewidth": rcParams["grid.linewidth"]}
        if grid is None:
            on = rcParams["axes.grid"] and rcParams["axes.grid.which"] in ("major", "both")
            which = rcParams["axes.grid.axis"]
            axes = ("x", "y") if which == "both" else (which,)
            grids = {name: ({**style, "alpha": rcParams["grid.alpha"]} if on and name in axes
                            else None) for name in ("x", "y")}
        else:
            grids = dict.fromkeys(("x", "y"), {**style, "alpha": GRID_ALPHA} if grid else None)
        given = {"x": (x, x_labels), "y": (y, y_labels)}
        self._axes = {name: _Axis(self, name, grids[name], *given[name]) for name in ("x", "y")}

    def remove(self) -> None:
        """Take the marks off the axes, their axis labels back where they were."""
        for axis in self._axes.values():
            axis.axis.labelpad = axis.labelpad
        super().remove()

    def labels(self, which: str) -> list[Text]:
        """The tick labels of axis ``which`` ("x" or "y") for the current view."""
        axis = self._axes[which]
        axis.update()
        return axis.shown() if axis.active else []

    def ticks(self, which: str) -> np.ndarray:
        """The major tick locations of axis ``which`` for the current view."""
        axis = self._axes[which]
        axis.update()
        line = axis.lines()[0]
        return np.asarray(line.get_xdata() if which == "x" else line.get_ydata(), dtype=float)

    def _active(self) -> list[_Axis]:
        for axis in self._axes.values():
            axis.update()
        return [axis for axis in self._axes.values() if axis.active]

    def draw(self, renderer) -> None:
        if not self.get_visible():
            return
        active = self._active()
        for axis in self._axes.values():
            axis.place_label(renderer)
        for axis in active:
            for artist in axis.artists():
                artist.draw(renderer)
        self.stale = False

    def get_window_extent(self, renderer=None) -> Bbox:
        extents = [box for axis in self._active() for box in axis.extents(renderer)]
        return Bbox.union(extents) if extents else Bbox.null()

    def get_tightbbox(self, renderer=None) -> Bbox:
        return self.get_window_extent(renderer)


__all__ = ["MarksDrawn", "ScaleMarks", "linear_labels", "unit_ticks"]
