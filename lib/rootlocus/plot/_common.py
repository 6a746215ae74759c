"""Small helpers shared by the picture modules (figures, views)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator


MARGINS = {"left": 0.9, "right": 0.25, "bottom": 0.65, "top": 0.45, "gap": 0.95}
"""Inches around the axes of the course's figures and between side-by-side axes: room for tick
labels, an axis label and a one-line title. The figures are laid out once, here, rather than
by a layout engine, which measures every text of the figure twice more before each drawing."""


def new_figure(size: tuple[float, float], columns: int = 1,
               width_ratios: Sequence[float] | None = None) -> tuple[Figure, list[Axes]]:
    """A new Figure (never registered with pyplot) holding ``columns`` axes side by side, at the
    fixed :data:`MARGINS`.

    Examples
    --------
    >>> figure, (left, right) = new_figure((12.0, 6.0), columns=2, width_ratios=[1.5, 1.0])
    >>> [round(float(ax.get_position().width * 12.0), 2) for ax in (left, right)]
    [5.94, 3.96]
    >>> round(float(left.get_position().x0 * 12.0), 2), figure.get_layout_engine() is None
    (0.9, True)
    """
    width, height = size
    room = width - MARGINS["left"] - MARGINS["right"] - (columns - 1) * MARGINS["gap"]
    figure = Figure(figsize=size)
    figure.subplots_adjust(left=MARGINS["left"] / width, right=1.0 - MARGINS["right"] / width,
                           bottom=MARGINS["bottom"] / height, top=1.0 - MARGINS["top"] / height,
                           wspace=MARGINS["gap"] / (room / columns))
    axes = figure.subplots(1, columns, width_ratios=width_ratios, squeeze=False)[0]
    return figure, list(axes)


def new_axes(ax: Axes | None, size: tuple[float, float]) -> Axes:
    """``ax`` itself, or the axes of a new Figure (:func:`new_figure`)."""
    if ax is not None:
        return ax
    return new_figure(size)[1][0]


TICKS = 6
"""At most this many intervals between major ticks on a linear axis of the course's figures
(matplotlib's default fills a wide axis with ten or more): tick labels are the text a figure
spends most of its drawing time on, laying them out for the layout engine and again to draw."""


TITLE_Y = 1.0
"""Where every title of the course's figures sits (axes fraction; matplotlib's pad above it).
Given explicitly, it spares matplotlib a search of the axes' tick labels for room above them at
every drawing, which costs as much as laying out the y tick labels once more (none of these axes
has ticks on top)."""


def few_ticks(*axes: Axes) -> None:
    """Give the linear axes of each of ``axes`` at most :data:`TICKS` intervals between ticks, at
    matplotlib's usual round steps (a log axis keeps its own locator).

    Examples
    --------
    >>> ax = new_axes(None, (8.0, 6.0))
    >>> ax.set_xlim(-7.3, 2.1)
    (-7.3, 2.1)
    >>> few_ticks(ax)
    >>> ax.get_xticks().tolist()
    [-8.0, -6.0, -4.0, -2.0, 0.0, 2.0, 4.0]
    """
    for ax in axes:
        for axis in (ax.xaxis, ax.yaxis):
            if axis.get_scale() == "linear":
                axis.set_major_locator(MaxNLocator(nbins=TICKS, steps=[1, 2, 2.5, 5, 10]))


def png(figure: Figure) -> bytes:
    """The figure as PNG bytes (for ``_repr_png_``)."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=100)
    return buffer.getvalue()


@dataclass(frozen=True)
class Box:
    """An axes view: its limits in the s-plane."""

    left: float
    right: float
    bottom: float
    top: float

    @property
    def span(self) -> float:
        return max(self.right - self.left, self.top - self.bottom)


def box_around(points: np.ndarray, margin: float, minimum: float, aspect: float) -> Box:
    """A box holding ``points`` and their mirror images, padded, of width/height ``aspect``."""
    real, imag = points.real, np.abs(points.imag)
    left, right, top = float(real.min()), float(real.max()), float(imag.max())
    pad = margin * max(right - left, 2 * top, minimum)
    left, right, top = left - pad, right + pad, top + pad
    width, height = right - left, 2 * top
    if width < aspect * height:
        grow = 0.5 * (aspect * height - width)
        left, right = left - grow, right + grow
    else:
        top = 0.5 * width / aspect
    return Box(left, right, -top, top)


def set_limits(ax: Axes, box: Box) -> None:
    """Set ``ax`` to show ``box`` at equal scale."""
    ax.set_xlim(box.left, box.right)
    ax.set_ylim(box.bottom, box.top)
    ax.set_aspect("equal", adjustable="box")


def square_view(ax: Axes, points: np.ndarray, margin: float = 0.2, aspect: float = 1.25) -> None:
    """Equal-scale limits showing ``points`` (complex) and their mirror images, padded, in a box of
    width / height ``aspect`` (so that the axes fill a figure of that shape)."""
    points = np.asarray(points, dtype=complex).ravel()
    points = points[np.isfinite(points)]
    minimum = 1e-3 * max(1.0, float(np.abs(points).max()))
    set_limits(ax, box_around(points, margin, minimum, aspect))


X_LABEL = "Real part, sigma (1/s)"
Y_LABEL = "Imaginary part, omega (rad/s)"
