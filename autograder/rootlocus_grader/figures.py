"""The grader's own plots for feedback pages: a student's locus drawn over the true one.

Runs on the instructor's side only (never in a student kernel), with matplotlib's Agg backend,
and returns PNG bytes for embedding in HTML.

Examples
--------
>>> from rootlocus_grader.results import Curve, LocusPicture
>>> picture = LocusPicture(reference=(Curve((0.0, -1.0), (0.0, 1.0)),),
...                        student=(Curve((0.0, -1.0), (0.0, 0.9)),))
>>> locus_png(picture)[:8]
b'\\x89PNG\\r\\n\\x1a\\n'
"""

from __future__ import annotations

import io

from .results import LocusPicture

REFERENCE_COLOUR = "#1f77b4"
STUDENT_COLOUR = "#d62728"


def locus_png(picture: LocusPicture, *, dpi: int = 100) -> bytes:
    """Draw the reference locus (blue lines) and the student's (red dots) in the s-plane.

    Parameters
    ----------
    picture
        The curves to draw.
    dpi
        Resolution of the PNG.

    Returns
    -------
    bytes
        A PNG image, about 640 x 480 pixels at the default ``dpi``.
    """
    from matplotlib.figure import Figure  # a bare Figure draws with Agg, no global backend

    figure = Figure(figsize=(6.4, 4.8), dpi=dpi)
    axes = figure.add_subplot()
    for index, curve in enumerate(picture.reference):
        axes.plot(curve.x, curve.y, color=REFERENCE_COLOUR, linewidth=2.5,
                  label="true locus" if index == 0 else None)
    for index, curve in enumerate(picture.student):
        axes.plot(curve.x, curve.y, linestyle="none", marker="o", markersize=3.5,
                  color=STUDENT_COLOUR, label="your locus" if index == 0 else None)
    axes.axhline(0.0, color="0.6", linewidth=0.8)
    axes.axvline(0.0, color="0.6", linewidth=0.8)
    axes.set_xlabel("real part")
    axes.set_ylabel("imaginary part")
    axes.grid(True, alpha=0.3)
    if picture.reference or picture.student:
        axes.legend(loc="best")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png")
    return buffer.getvalue()
