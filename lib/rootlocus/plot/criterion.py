"""The angle-criterion construction: vectors from every pole and zero to a test point.

Draws a :class:`rootlocus.criterion.AngleConstruction`: the poles (x) and zeros (o), the test
point, one arrow-less segment from each pole and zero to it with its angle written at its
origin (a small arc from the positive real direction), and a box summing the angles against the
target, 180 deg for k > 0 or 0 deg for k < 0. The locus of that sign is drawn faintly beneath,
so a point on it and a point off it can be told apart at a glance.

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> from rootlocus.criterion import angle_construction
>>> handle = angle_criterion_plot(angle_construction(OpenLoop(num=s + 3, den=s * (s + 1)), -2 + 1j))
>>> len(handle.vectors), [label.get_text() for label in handle.labels]
(3, ['pole -1: 135.0 deg', 'pole 0: 153.4 deg', 'zero -3: 45.0 deg'])
>>> print(handle.summary.get_text())
45.0 - (135.0 + 153.4) = -243.4 = 116.6 deg (mod 360)
target 180 deg (k > 0): off by -63.4 deg
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text

from ..arguments import require
from ..criterion import AngleConstruction
from ..locus import root_locus_map
from ._common import (TITLE_Y, X_LABEL, Y_LABEL, few_ticks, flag, new_axes, png, root_figure,
                      square_view)
from .locus import STYLES


@dataclass(frozen=True)
class AngleCriterionPlot:
    """What :func:`angle_criterion_plot` drew.

    Attributes
    ----------
    figure, axes
    construction : AngleConstruction
        The data drawn.
    vectors : tuple of Line2D
        One segment per pole and zero (same order as ``construction.vectors``), origin to point.
    arcs : tuple of Line2D
        The angle arcs, same order.
    labels : tuple of Text
        The angle labels, same order.
    point : Line2D
        The test point.
    locus : tuple of Line2D
        The faint branches of the locus of the construction's sign.
    summary : Text
        The sum of the angles against the target.
    """

    figure: Figure
    axes: Axes
    construction: AngleConstruction
    vectors: tuple[Line2D, ...]
    arcs: tuple[Line2D, ...]
    labels: tuple[Text, ...]
    point: Line2D
    locus: tuple[Line2D, ...]
    summary: Text

    def _repr_png_(self) -> bytes:
        return png(self.figure)


def angle_criterion_plot(construction: AngleConstruction, ax: Axes | None = None, *,
                         show_locus: bool = True) -> AngleCriterionPlot:
    """Draw the angle-criterion construction at one test point.

    Parameters
    ----------
    construction
        From :func:`rootlocus.criterion.angle_construction`.
    ax
        Axes to draw in; by default a new Figure.
    show_locus
        Draw the locus of the construction's sign faintly beneath.

    Returns
    -------
    AngleCriterionPlot

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> from rootlocus.criterion import angle_construction
    >>> on = angle_criterion_plot(angle_construction(OpenLoop(num=1, den=s * (s + 2)), -1 + 2j))
    >>> on.summary.get_text().splitlines()[1]
    'target 180 deg (k > 0): on the locus, K = 5'
    """
    require(construction, AngleConstruction, "angle_criterion_plot",
            "make one with angle_construction(openloop, point)")
    ax = new_axes(ax, (7.0, 6.0), equal_scale=True)
    style = STYLES[construction.sign]
    locus_lines: list[Line2D] = []
    if flag(show_locus, "show_locus"):
        data = root_locus_map(construction.openloop, construction.sign)
        roots = np.where(np.isfinite(data.roots), data.roots, np.nan)
        for column in range(roots.shape[1]):
            (line,) = ax.plot(roots[:, column].real, roots[:, column].imag, color=style["color"],
                              linestyle=style["linestyle"], alpha=0.35, linewidth=1.2, zorder=1)
            locus_lines.append(line)
    s0 = construction.point
    origins = np.array([v.origin for v in construction.vectors])
    spread = float(np.abs(np.concatenate([origins, [s0]]) - s0).max()) or 1.0
    vectors, arcs, labels = [], [], []
    for number, vector in enumerate(construction.vectors):
        colour = "tab:red" if vector.kind == "pole" else "tab:green"
        (segment,) = ax.plot([vector.origin.real, s0.real], [vector.origin.imag, s0.imag],
                             color=colour, linewidth=1.3, zorder=3)
        radius = 0.12 * spread
        theta = np.radians(np.linspace(0.0, vector.angle, 40))
        (arc,) = ax.plot(vector.origin.real + radius * np.cos(theta),
                         vector.origin.imag + radius * np.sin(theta), color=colour,
                         linewidth=0.9, zorder=3)
        middle = np.radians(0.5 * vector.angle)
        reach = (1.7 if number % 2 == 0 else 2.6) * radius
        label = ax.annotate(f"{vector.kind} {_short(vector.origin)}: {vector.angle:.1f} deg",
                            (vector.origin.real + reach * np.cos(middle),
                             vector.origin.imag + reach * np.sin(middle)),
                            fontsize=8, color=colour, ha="center", va="center", zorder=6,
                            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                                  "alpha": 0.8})
        vectors.append(segment)
        arcs.append(arc)
        labels.append(label)
    poles = [v.origin for v in construction.vectors if v.kind == "pole"]
    zeros = [v.origin for v in construction.vectors if v.kind == "zero"]
    ax.plot(np.real(poles), np.imag(poles), "x", color="black", markersize=9, markeredgewidth=2,
            zorder=5)
    if zeros:
        ax.plot(np.real(zeros), np.imag(zeros), "o", color="black", markerfacecolor="white",
                markersize=8, zorder=5)
    (point,) = ax.plot([s0.real], [s0.imag], marker="*", markersize=14, linestyle="none",
                       color="gold", markeredgecolor="black", zorder=7, label="test point s0")
    summary = ax.text(0.02, 0.98, _summary_text(construction), transform=ax.transAxes,
                      fontsize=9, va="top", family="monospace", zorder=8,
                      bbox={"boxstyle": "round", "fc": "white", "ec": "0.5", "alpha": 0.9})
    ax.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
    ax.axvline(0.0, color="0.6", linewidth=0.6, zorder=0)
    square_view(ax, np.concatenate([origins, [s0, 0j]]), margin=0.25)
    few_ticks(ax)
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel(Y_LABEL)
    ax.set_title(f"Angle criterion at s0 = {_short(s0)}", y=TITLE_Y)
    return AngleCriterionPlot(figure=root_figure(ax), axes=ax, construction=construction,
                              vectors=tuple(vectors), arcs=tuple(arcs), labels=tuple(labels),
                              point=point, locus=tuple(locus_lines), summary=summary)


_SUMMARY_WIDTH = 60  # characters of the summary's monospace lines that fit the axes


def _summary_text(construction: AngleConstruction) -> str:
    zeros = [v.angle for v in construction.vectors if v.kind == "zero"]
    poles = [v.angle for v in construction.vectors if v.kind == "pole"]
    raw = sum(zeros) - sum(poles) + construction.leading
    zero_text = " + ".join(f"{a:.1f}" for a in zeros) or "0"
    pole_text = " + ".join(f"{a:.1f}" for a in poles)
    lead = " + 180 (lc(n)/lc(d) < 0)" if construction.leading else ""
    first = f"{zero_text} - ({pole_text}){lead} = {raw:.1f}"
    if abs(raw - construction.total) > 1e-6:
        reduced = f" = {construction.total:.1f} deg (mod 360)"
        # a long sum (many angles, or the 180 of a negative lc(n)/lc(d)) keeps inside the box
        first += reduced if len(first) + len(reduced) <= _SUMMARY_WIDTH else "\n" + reduced
    else:
        first += " deg"
    which = "k > 0" if construction.sign > 0 else "k < 0"
    second = f"target {construction.target:.0f} deg ({which}): "
    if construction.on_locus:
        second += f"on the locus, K = {construction.gain.real:.4g}"
    else:
        second += f"off by {construction.error:.1f} deg"
    return first + "\n" + second


def _short(z: complex) -> str:
    if abs(z.imag) < 1e-12:
        return f"{z.real:.3g}"
    return f"{z.real:.3g}{z.imag:+.3g}j"


__all__ = ["AngleCriterionPlot", "angle_criterion_plot"]
