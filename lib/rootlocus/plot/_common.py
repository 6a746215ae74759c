"""Small helpers shared by the picture modules (figures, views)."""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib import cbook
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.figure import Figure, SubFigure
from matplotlib.mathtext import MathTextParser
from PIL import Image

from ..errors import ArgumentTypeError, InvalidRootError, LocusRangeError, PlotOptionError
from ..scalars import finite_complexes
from ._marks import ScaleMarks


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


def new_axes(ax: Axes | None, size: tuple[float, float], *, equal_scale: bool = False) -> Axes:
    """``ax`` itself (:func:`checked_axes`), or the axes of a new Figure (:func:`new_figure`)."""
    if ax is not None:
        return checked_axes(ax, equal_scale=equal_scale)
    return new_figure(size)[1][0]


PLAIN_AXES = ("pass a plain 2-D Axes (for example ax from fig, ax = plt.subplots()) or leave ax "
              "out for a figure of its own")
"""What to pass instead of axes a picture cannot draw in."""


def checked_axes(ax: object, *, equal_scale: bool = False) -> Axes:
    """``ax`` itself if it is matplotlib Axes a picture of the s-plane or of a real axis can
    draw in, else :class:`~rootlocus.errors.ArgumentTypeError` saying what to pass.

    The pictures need rectilinear axes (not polar, not 3-D), linear on both axes, still in a
    figure; one drawn at equal scale (``equal_scale``, the s-plane's pictures) also needs axes
    not twinned (``ax.twinx()``), whose box matplotlib cannot adjust to that scale. Axes of a
    subfigure are fine.

    Examples
    --------
    >>> checked_axes([1, 2])
    Traceback (most recent call last):
    ...
    rootlocus.errors.ArgumentTypeError: ax is a list, not a matplotlib Axes; pass one Axes (for example ax from fig, ax = plt.subplots()) or leave ax out for a figure of its own
    >>> figure, (ax,) = new_figure((4.0, 3.0))
    >>> ax.set_xscale("log")
    >>> checked_axes(ax)
    Traceback (most recent call last):
    ...
    rootlocus.errors.ArgumentTypeError: ax has a log x axis; the picture needs linear axes: set ax.set_xscale("linear"), or pass a plain 2-D Axes (for example ax from fig, ax = plt.subplots()) or leave ax out for a figure of its own
    """
    if not isinstance(ax, Axes):
        hint = " (plt.subplots gave an array of them: pass one, such as axes[0])" \
            if isinstance(ax, np.ndarray) else ""
        raise ArgumentTypeError(
            f"ax is a {type(ax).__name__}, not a matplotlib Axes{hint}; pass one Axes (for "
            "example ax from fig, ax = plt.subplots()) or leave ax out for a figure of its own")
    if ax.name != "rectilinear":
        raise ArgumentTypeError(f"ax is a {ax.name} Axes ({type(ax).__name__}); the picture "
                                f"needs rectilinear axes: {PLAIN_AXES}")
    if ax.figure is None:
        raise ArgumentTypeError(f"ax was removed from its figure; {PLAIN_AXES}")
    for name, scale in (("x", ax.get_xscale()), ("y", ax.get_yscale())):
        if scale != "linear":
            raise ArgumentTypeError(
                f"ax has a {scale} {name} axis; the picture needs linear axes: set "
                f'ax.set_{name}scale("linear"), or {PLAIN_AXES}')
    if equal_scale and _twinned(ax):
        raise ArgumentTypeError(
            "ax is twinned (ax.twinx() or ax.twiny()), and a twinned Axes cannot keep the "
            f"equal scale of the s-plane; {PLAIN_AXES}")
    return ax


def _twinned(ax: Axes) -> bool:
    """Whether ``ax`` shares its position with a twin (matplotlib keeps them in a grouper)."""
    twins = getattr(ax, "_twinned_axes", None)
    return twins is not None and len(twins.get_siblings(ax)) > 1


def root_figure(ax: Axes) -> Figure:
    """The Figure that holds ``ax``, through any subfigures between them."""
    return whole_figure(ax.figure)


def whole_figure(figure: Figure | SubFigure) -> Figure:
    """``figure`` itself, or the Figure that holds the subfigure ``figure``."""
    while isinstance(figure, SubFigure):
        figure = figure.figure
    return figure


def flag(value: object, name: str, *, none: bool = False) -> bool | None:
    """``value`` of the option ``name`` as a bool (numpy's bool too; None where ``none``), or
    :class:`~rootlocus.errors.PlotOptionError` naming it: a string, a number or an array is
    never taken for true or false.

    Examples
    --------
    >>> flag(np.True_, "legend"), flag(None, "log_gain", none=True)
    (True, None)
    >>> flag("no", "legend")
    Traceback (most recent call last):
    ...
    rootlocus.errors.PlotOptionError: legend is 'no'; pass True or False
    """
    if none and value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    shown = f"an array of shape {value.shape}" if isinstance(value, np.ndarray) else repr(value)
    raise PlotOptionError(f"{name} is {shown}; pass True or False{' or None' if none else ''}")


def text(value: object, name: str) -> str | None:
    """``value`` of the option ``name`` as a text (a str or None), or
    :class:`~rootlocus.errors.PlotOptionError` naming it; a text holding mathtext (between
    an even number of ``$`` signs) must be mathtext matplotlib can typeset.

    Examples
    --------
    >>> text("Pitch loop", "title"), text(None, "title")
    ('Pitch loop', None)
    >>> text(3, "title")
    Traceback (most recent call last):
    ...
    rootlocus.errors.PlotOptionError: title is 3 (int); pass a str or None
    """
    if value is None:
        return None
    if not isinstance(value, str):
        raise PlotOptionError(f"{name} is {value!r} ({type(value).__name__}); pass a str or None")
    if cbook.is_math_text(value):
        try:
            MathTextParser("path").parse(value)
        except ValueError:
            raise PlotOptionError(
                f"{name} is {value!r}, whose mathtext (between $ signs) matplotlib cannot "
                r"typeset; write valid mathtext, or escape a dollar sign as \$") from None
    return str(value)


VIEW_LIMIT = 1e306
"""The largest magnitude of a point a picture of the s-plane is asked to show: its view, padded
and with asymptotes three times its span, stays well within double precision."""


def shown_points(points: object, what: str) -> np.ndarray:
    """The points of the s-plane a caller asks a picture to show (``include``, ``view``), as a
    complex array (empty for none): :class:`~rootlocus.errors.InvalidRootError` for what is not
    a list of finite numbers, :class:`~rootlocus.errors.LocusRangeError` for a point beyond
    :data:`VIEW_LIMIT`.

    Examples
    --------
    >>> shown_points([-1 + 2j, 3], "include").tolist()
    [(-1+2j), (3+0j)]
    >>> shown_points([1e308], "include")
    Traceback (most recent call last):
    ...
    rootlocus.errors.LocusRangeError: include holds 1e+308, too far from the origin for a view in double precision; pass points within 1e+306 of it
    """
    array = finite_complexes(points, what, InvalidRootError, at_least=0)
    far = np.flatnonzero(np.abs(array) > VIEW_LIMIT)
    if far.size:
        point = array[far[0]]
        shown = f"{point.real:g}" if point.imag == 0 else f"{point:g}"
        raise LocusRangeError(f"{what} holds {shown}, too far from the origin for a view in "
                              f"double precision; pass points within {VIEW_LIMIT:g} of it")
    return array


TITLE_Y = 1.0
"""Where every title of the course's figures sits (axes fraction; matplotlib's pad above it).
Given explicitly, it spares matplotlib a search of the axes' tick labels for room above them at
every drawing, which costs as much as laying out the y tick labels once more (none of these axes
has ticks on top)."""


def few_ticks(*axes: Axes, grid: bool | None = None, fontsize: float | None = None) -> None:
    """Give each axes of ``axes`` its ticks, tick labels and (with ``grid``) grid lines as one
    :class:`~rootlocus.plot._marks.ScaleMarks` artist instead of matplotlib's Tick objects (a
    grid where ``grid`` is True, or, when None, where matplotlib's ``axes.grid`` says): at
    most :data:`~rootlocus.plot._locators.TICKS` intervals between major ticks, only those
    inside the view, on a linear axis at matplotlib's usual round steps
    (:class:`~rootlocus.plot._locators.ViewTicks`), on a log axis at whole decades
    (:class:`~rootlocus.plot._locators.DecadeTicks`) labelled in plain text, with unlabelled
    minor ticks between them (:class:`~rootlocus.plot._locators.BetweenDecades`). Set the
    axes' scales first.

    Examples
    --------
    >>> ax = new_axes(None, (8.0, 6.0))
    >>> ax.set_xlim(-7.3, 2.1)
    (-7.3, 2.1)
    >>> few_ticks(ax)
    >>> scale_marks(ax).ticks("x").tolist()
    [-6.0, -4.0, -2.0, 0.0, 2.0]
    """
    for ax in axes:
        drawn = scale_marks(ax)
        if drawn is not None:   # a second picture on the same axes: one set of marks
            drawn.remove()
        ScaleMarks(ax, grid=grid, fontsize=fontsize)


def scale_marks(ax: Axes) -> ScaleMarks | None:
    """The :class:`~rootlocus.plot._marks.ScaleMarks` of ``ax`` (None if it has none)."""
    return next((child for child in ax.get_children() if isinstance(child, ScaleMarks)), None)


DPI = 100
"""Dots per inch of every PNG a handle renders (``_repr_png_``)."""

PNG_COMPRESSION = 3
"""zlib level of those PNGs: about as small as matplotlib's default level (6) for these
figures, at half the time."""


def png(figure: Figure | SubFigure) -> bytes:
    """The figure as PNG bytes (for ``_repr_png_``), at :data:`DPI`.

    The figure is drawn by matplotlib's Agg renderer, as ``savefig`` draws it, but on a canvas
    the figure keeps (``savefig`` makes a new canvas and a new pixel buffer for a figure that has
    none at every call) where it has no canvas of a backend; a figure on another backend's canvas
    (SVG, PDF, a GUI's) is drawn on a new Agg canvas and keeps its own. A subfigure is drawn as
    the whole figure that holds it; a figure whose every pixel is opaque (the course's figures are: their
    background is white) is stored as RGB without the alpha channel, which would only repeat
    255, at :data:`PNG_COMPRESSION`.

    Examples
    --------
    >>> figure, (ax,) = new_figure((4.0, 3.0))
    >>> data = png(figure)
    >>> data[1:4], int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    (b'PNG', 400, 300)
    >>> data[25]                                      # colour type 2: RGB, no alpha channel
    2
    >>> png(figure) == data                           # drawn again on the same canvas
    True
    """
    figure = whole_figure(figure)
    kept = figure.canvas
    canvas = kept if isinstance(kept, FigureCanvasAgg) else FigureCanvasAgg(figure)
    dpi = figure.dpi
    figure.dpi = DPI
    try:
        canvas.draw()
        pixels = np.asarray(canvas.buffer_rgba())
        opaque = bool(np.all(pixels[:, :, 3] == 255))
        image = Image.fromarray(np.ascontiguousarray(pixels[:, :, :3]) if opaque
                                else pixels.copy())
    finally:
        figure.dpi = dpi
        if type(kept) is not FigureCanvasBase:
            figure.set_canvas(kept)
    buffer = io.BytesIO()
    image.save(buffer, format="png", compress_level=PNG_COMPRESSION, dpi=(DPI, DPI))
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


CORNERS = ("upper right", "upper left", "lower left", "lower right")
"""Where :func:`emptiest_corner` may put a legend, in the order it prefers on a tie."""


def emptiest_corner(ax: Axes, labels: Sequence[str], fontsize: float = 8.0) -> str:
    """The corner of ``ax`` (one of :data:`CORNERS`) where a legend of ``labels`` hides the
    least of its lines, in its current view.

    matplotlib's ``loc="best"`` answers the same question at every drawing, by laying out the
    legend and testing every vertex against it at nine places; the course's figures ask once,
    after their limits are set: the legend's box is estimated from its labels' lengths, and
    the lines are sampled every 1/50 of the axes (so that a steep stretch with few data points
    counts as much as it shows, and a line drawn with many points no more than it shows).

    Examples
    --------
    >>> ax = new_axes(None, (6.0, 4.0))
    >>> _ = ax.plot([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 4.0, 9.0])    # a curve rising to the right
    >>> emptiest_corner(ax, ["a curve"])
    'upper left'
    """
    box = ax.get_position()
    width_in, height_in = root_figure(ax).get_size_inches()
    em_x = fontsize / 72.0 / (box.width * width_in)      # one em as a fraction of the axes
    em_y = fontsize / 72.0 / (box.height * height_in)
    longest = max((len(label) for label in labels), default=0)
    width = min(1.0, (0.6 * longest + 4.0) * em_x)
    height = min(1.0, (1.3 * len(labels) + 0.8) * em_y)
    to_axes = ax.transScale + ax.transLimits
    counts = dict.fromkeys(CORNERS, 0)
    for line in ax.get_lines():
        xy = np.asarray(line.get_xydata(), dtype=float).reshape(-1, 2)
        if not line.get_visible() or xy.size == 0 or line.get_transform() is not ax.transData:
            continue
        with np.errstate(all="ignore"):
            x, y = to_axes.transform(xy).T
            if line.get_linestyle() not in ("None", "none", "", " "):
                x, y = _along(x, y)
        for corner in CORNERS:
            inside_x = x >= 1.0 - width if "right" in corner else x <= width
            inside_y = y >= 1.0 - height if "upper" in corner else y <= height
            counts[corner] += int(np.count_nonzero(inside_x & inside_y & (x >= 0) & (x <= 1)
                                                   & (y >= 0) & (y <= 1)))
    return min(CORNERS, key=lambda corner: counts[corner])


def _along(x: np.ndarray, y: np.ndarray, step: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
    """Points every ``step`` (at most 200 a segment) along the finite segments of a polyline."""
    dx, dy = np.diff(x), np.diff(y)
    length = np.hypot(dx, dy)
    count = np.where(np.isfinite(length), np.minimum(np.ceil(length / step), 200), 0).astype(int)
    segment = np.repeat(np.arange(count.size), count)
    first = np.repeat(np.cumsum(count) - count, count)
    fraction = (np.arange(segment.size) - first) / np.repeat(np.maximum(count, 1), count)
    return x[segment] + fraction * dx[segment], y[segment] + fraction * dy[segment]


X_LABEL = "Real part, sigma (1/s)"
Y_LABEL = "Imaginary part, omega (rad/s)"
