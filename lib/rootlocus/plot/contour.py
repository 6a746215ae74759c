"""Root contours: one locus per value of a second parameter, in graded colours.

:func:`root_contour_plot` draws a :class:`rootlocus.contour.RootContour`: each locus (all its
branches) in one colour of a sequential map, its open-loop poles (where the first parameter is
zero) as crosses of the same colour, and (unless told not to) a legend naming the second
parameter's value.

Examples
--------
>>> import sympy
>>> from rootlocus import s
>>> from rootlocus.contour import root_contour
>>> a, b = sympy.symbols("a b")
>>> handle = root_contour_plot(root_contour(s**2 + b*s + a, a, b, [1.0, 2.0, 3.0]))
>>> len(handle.lines), [len(lines) for lines in handle.lines]
(3, [2, 2, 2])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..arguments import require
from ..contour import RootContour
from ._common import (TITLE_Y, X_LABEL, Y_LABEL, emptiest_corner, few_ticks, new_axes, png,
                      flag, root_figure, shown_points, square_view)


@dataclass(frozen=True)
class ContourPlot:
    """What :func:`root_contour_plot` drew.

    Attributes
    ----------
    figure, axes
    contour : RootContour
    lines : tuple of tuple of Line2D
        The branches of each locus, in the order of ``contour.values``.
    poles : tuple of Line2D
        The starting points of each locus.
    """

    figure: Figure
    axes: Axes
    contour: RootContour
    lines: tuple[tuple[Line2D, ...], ...]
    poles: tuple[Line2D, ...]

    def _repr_png_(self) -> bytes:
        return png(self.figure)


def root_contour_plot(contour: RootContour, ax: Axes | None = None, *,
                      view: tuple[complex, ...] = (), legend: bool = True) -> ContourPlot:
    """Draw every locus of a root contour, coloured by the second parameter.

    Parameters
    ----------
    contour
        From :func:`rootlocus.contour.root_contour`.
    ax
        Axes to draw in; by default a new Figure.
    view
        Points the view must show; by default the open-loop poles and zeros of every locus and
        the roots within 1.5 times the largest of their magnitudes.
    legend
        Draw the legend (in the corner where it hides the least of the loci). False draws
        none, for a caller that draws its own (``handle.axes.legend(...)`` finds the loci's
        labels, and those of whatever the caller added): a legend is the costliest single
        artist of the figure, and one replaced is built for nothing.

    Returns
    -------
    ContourPlot

    Raises
    ------
    ArgumentTypeError
        If ``contour`` is not a RootContour or ``ax`` not plain 2-D Axes.
    InvalidRootError
        If ``view`` is not a list of finite numbers (strings and booleans are refused).
    LocusRangeError
        If a point of ``view`` is farther than 1e306 from the origin.
    PlotOptionError
        If ``legend`` is not a bool.

    Examples
    --------
    >>> import sympy
    >>> from rootlocus import s
    >>> from rootlocus.contour import root_contour
    >>> a, b = sympy.symbols("a b")
    >>> handle = root_contour_plot(root_contour(s**2 + b*s + a, a, b, [2.0, 4.0]))
    >>> [line.get_label() for line in handle.axes.get_legend().get_lines()]
    ['b = 2', 'b = 4']
    >>> bare = root_contour_plot(root_contour(s**2 + b*s + a, a, b, [2.0, 4.0]), legend=False)
    >>> bare.axes.get_legend() is None, bare.axes.get_legend_handles_labels()[1]
    (True, ['b = 2', 'b = 4'])
    """
    require(contour, RootContour, "root_contour_plot",
            "make one with root_contour(polynomial, parameter, family, values)")
    legend = flag(legend, "legend")
    asked = shown_points(view, "view (points the view must show)")
    ax = new_axes(ax, (8.5, 6.5), equal_scale=True)
    cmap = colormaps["viridis"]
    count = len(contour.loci)
    lines, poles = [], []
    for number, (value, data) in enumerate(zip(contour.values, contour.loci)):
        colour = cmap(number / max(count - 1, 1) * 0.9)
        roots = np.where(np.isfinite(data.roots), data.roots, np.nan)
        branch_lines = []
        for column in range(roots.shape[1]):
            (line,) = ax.plot(roots[:, column].real, roots[:, column].imag, color=colour,
                              linewidth=1.3, label=f"{contour.family} = {value:g}" if column == 0
                              else None)
            branch_lines.append(line)
        lines.append(tuple(branch_lines))
        (marker,) = ax.plot(data.poles.real, data.poles.imag, "x", color=colour, markersize=8,
                            markeredgewidth=2)
        poles.append(marker)
    if asked.size:
        shown = asked
    else:
        singular = np.concatenate([np.concatenate([d.poles, d.zeros]) for d in contour.loci])
        scale = float(np.abs(singular).max(initial=0.0)) or 1.0
        roots = np.concatenate([d.roots.ravel() for d in contour.loci])
        roots = roots[np.isfinite(roots) & (np.abs(roots) <= 1.5 * scale)]
        shown = np.concatenate([singular, roots])
    square_view(ax, np.concatenate([shown, [0j]]), margin=0.1)
    few_ticks(ax)
    ax.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
    ax.axvline(0.0, color="0.6", linewidth=0.6, zorder=0)
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel(Y_LABEL)
    which = ">=" if contour.sign > 0 else "<="
    ax.set_title(f"Root contour: loci in {contour.parameter} {which} 0, one per {contour.family}",
                 y=TITLE_Y)
    if legend:
        handles, names = ax.get_legend_handles_labels()
        ax.legend(handles, names, fontsize=8, loc=emptiest_corner(ax, names))
    return ContourPlot(figure=root_figure(ax), axes=ax, contour=contour, lines=tuple(lines),
                       poles=tuple(poles))


__all__ = ["ContourPlot", "root_contour_plot"]
