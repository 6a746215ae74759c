"""The grader's own plots for feedback pages: a student's locus drawn over the true one.

Runs on the instructor's side only (never in a student kernel), with matplotlib's Agg backend,
and returns PNG bytes for embedding in HTML. Both loci are drawn as points, the true one's
larger so that it shows around the student's: a locus answer holds roots gain by gain, in
whatever order the solver returned them, so joining them with lines would draw chords across
the plane wherever two roots swap places. Points that would land in the same pixel are drawn
once (:func:`thinned`), which keeps a dense locus as cheap to draw as a sparse one.

Drawing never raises on what a student plotted: points that are not finite, or farther out
than :data:`VIEW_FACTOR` times the extent of the true locus (at most :data:`PLOT_LIMIT`), are left
out (the legend says how many), and should matplotlib still fail, the figure says so in words.

Examples
--------
>>> from rootlocus_grader.report.records import Curve, LocusPicture
>>> picture = LocusPicture(reference=(Curve((0.0, -1.0), (0.0, 1.0)),),
...                        student=(Curve((0.0, -1.0), (0.0, 0.9)),))
>>> locus_png(picture)[:8]
b'\\x89PNG\\r\\n\\x1a\\n'
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import numpy as np

from rootlocus_grader.report.records import Curve, LocusPicture

REFERENCE_COLOUR = "#1f77b4"
STUDENT_COLOUR = "#d62728"
SIZE_INCHES = (6.4, 4.8)
REFERENCE_MARKER_SIZE = 5.0
STUDENT_MARKER_SIZE = 2.6

VIEW_FACTOR = 100.0
"""Student points beyond this many times the true locus's largest |s| are not drawn."""

PLOT_LIMIT = 1e12
"""No point beyond this magnitude is drawn (the view of a figure without a true locus)."""


def thinned(x: np.ndarray, y: np.ndarray, cell: tuple[float, float]) -> tuple[np.ndarray,
                                                                             np.ndarray]:
    """The points ``(x, y)`` with at most one in each ``cell``-sized box of the plane (the
    first of each box, in their order), and none that is not finite.

    Parameters
    ----------
    x, y
        Coordinates of the points.
    cell
        Width and height of a box, in data units (about a pixel of the plot).

    Returns
    -------
    tuple of numpy.ndarray
        The kept ``x`` and ``y``.

    Examples
    --------
    >>> x, y = thinned(np.array([0.0, 0.1, 1.0, np.nan]), np.array([0.0, 0.1, 0.0, 1.0]),
    ...                (0.5, 0.5))
    >>> x.tolist(), y.tolist()
    ([0.0, 1.0], [0.0, 0.0])
    """
    finite = np.isfinite(x) & np.isfinite(y) & (np.abs(x) <= PLOT_LIMIT) & (np.abs(y) <= PLOT_LIMIT)
    x, y = x[finite], y[finite]
    if x.size == 0:
        return x, y
    tiny = np.finfo(float).tiny
    with np.errstate(over="ignore", invalid="ignore"):
        column = np.clip(np.floor((x - x.min()) / max(cell[0], tiny)), 0, 2**62).astype(np.int64)
        row = np.clip(np.floor((y - y.min()) / max(cell[1], tiny)), 0, 2**62).astype(np.int64)
    _unique, first = np.unique(np.column_stack([column, row]), axis=0, return_index=True)
    keep = np.sort(first)
    return x[keep], y[keep]


def _points(curves: Sequence[Curve]) -> tuple[np.ndarray, np.ndarray]:
    if not curves:
        return np.empty(0), np.empty(0)
    return (np.concatenate([np.asarray(c.x, dtype=float) for c in curves]),
            np.concatenate([np.asarray(c.y, dtype=float) for c in curves]))


def _pixel(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], dpi: int) -> tuple[float, float]:
    """About one pixel of the plot in data units (no more: the axes span at least the
    points and the origin, and cover about three quarters of the figure)."""
    spans = []
    for values, inches in ((xs, SIZE_INCHES[0]), (ys, SIZE_INCHES[1])):
        finite = np.concatenate([v[np.isfinite(v)] for v in values] + [np.zeros(1)])
        span = float(finite.max() - finite.min())
        spans.append((span if 0 < span < np.inf else 1.0) / (inches * dpi))
    return spans[0], spans[1]


def _in_view(x: np.ndarray, y: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray, int]:
    """The finite points within ``limit`` of the origin (in each coordinate), and how many
    others were left out."""
    keep = np.isfinite(x) & np.isfinite(y) & (np.abs(x) <= limit) & (np.abs(y) <= limit)
    return x[keep], y[keep], int(x.size - np.count_nonzero(keep))


def _view_limit(reference: tuple[np.ndarray, np.ndarray]) -> float:
    x, y, _ = _in_view(reference[0], reference[1], PLOT_LIMIT)
    extent = float(max(np.max(np.abs(x), initial=0.0), np.max(np.abs(y), initial=0.0)))
    return min(VIEW_FACTOR * extent, PLOT_LIMIT) if extent > 0 else PLOT_LIMIT


def locus_png(picture: LocusPicture, *, dpi: int = 100) -> bytes:
    """Draw the reference locus (large blue points) and the student's (small red points).

    Parameters
    ----------
    picture
        The curves to draw.
    dpi
        Resolution of the PNG.

    Returns
    -------
    bytes
        A PNG image, 640 x 480 pixels at the default ``dpi``.
    """
    try:
        return _draw(picture, dpi)
    except (ArithmeticError, ValueError, RuntimeError, np.linalg.LinAlgError) as error:
        return _words(f"this locus could not be drawn ({type(error).__name__})", dpi)


def _draw(picture: LocusPicture, dpi: int) -> bytes:
    from matplotlib.figure import Figure  # a bare Figure draws with Agg, no global backend

    reference, student = _points(picture.reference), _points(picture.student)
    limit = _view_limit(reference)
    reference_x, reference_y, _ = _in_view(reference[0], reference[1], PLOT_LIMIT)
    student_x, student_y, left_out = _in_view(student[0], student[1], limit)
    cell = _pixel((reference_x, student_x), (reference_y, student_y), dpi)
    figure = Figure(figsize=SIZE_INCHES, dpi=dpi)
    axes = figure.add_subplot()
    drawn = 0
    your = "your locus" + (f" ({left_out} points far outside not drawn)" if left_out else "")
    for (x, y), colour, size, label in (((reference_x, reference_y), REFERENCE_COLOUR,
                                         REFERENCE_MARKER_SIZE, "true locus"),
                                        ((student_x, student_y), STUDENT_COLOUR,
                                         STUDENT_MARKER_SIZE, your)):
        x, y = thinned(x, y, cell)
        if x.size:
            axes.plot(x, y, linestyle="none", marker="o", markersize=size, markeredgewidth=0,
                      color=colour, label=label)
            drawn += 1
    axes.axhline(0.0, color="0.6", linewidth=0.8, zorder=0)
    axes.axvline(0.0, color="0.6", linewidth=0.8, zorder=0)
    axes.set_xlabel("real part")
    axes.set_ylabel("imaginary part")
    axes.grid(True, alpha=0.3)
    if drawn:
        axes.legend(loc="best", markerscale=1.5)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()


def _words(text: str, dpi: int) -> bytes:
    """A figure that says ``text`` instead of drawing a locus."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=SIZE_INCHES, dpi=dpi)
    figure.text(0.5, 0.5, text, ha="center", va="center")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()
