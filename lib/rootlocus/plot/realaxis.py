"""The real axis: the counting rule, and the gain k(sigma) whose extrema are the breakaway points.

:func:`real_axis_rule_plot` draws a :class:`rootlocus.realaxis.RealAxisRule`: every interval
between real poles and zeros, shaded in the colour of the locus it belongs to and labelled with
the number of real poles and zeros to its right; complex poles and zeros are drawn grey (their
angles cancel on the real axis, so they do not count). :func:`real_axis_gain_plot` draws
k(sigma) = -d(sigma)/n(sigma) of a :class:`rootlocus.realaxis.RealAxisGain` with its breakaway
points marked: where k(sigma) > 0 the real axis is on the k > 0 locus, where k(sigma) < 0 on the
k < 0 one, and a breakaway point is where k(sigma) turns.

Examples
--------
>>> from rootlocus import OpenLoop, s
>>> from rootlocus.realaxis import real_axis_gain, real_axis_rule
>>> loop = OpenLoop(num=s + 3, den=s * (s + 1))
>>> rule = real_axis_rule_plot(real_axis_rule(loop))
>>> [label.get_text() for label in rule.labels]
['3 right: k > 0', '2 right: k < 0', '1 right: k > 0', '0 right: k < 0']
>>> curve = real_axis_gain_plot(real_axis_gain(loop))
>>> [text.get_text() for text in curve.labels]
['s = -0.551, K = 0.101', 's = -5.45, K = 9.9']
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text

from ..arguments import require
from ..realaxis import RealAxisGain, RealAxisRule
from ..errors import LocusRangeError
from ._common import (TITLE_Y, VIEW_LIMIT, X_LABEL, emptiest_corner, few_ticks, new_axes, png,
                      root_figure)
from .locus import STYLES


@dataclass(frozen=True)
class RealAxisRulePlot:
    """What :func:`real_axis_rule_plot` drew.

    Attributes
    ----------
    figure, axes
    rule : RealAxisRule
    bands : tuple of Line2D
        One thick segment per interval (the outer ones clipped to the view), left to right.
    labels : tuple of Text
        The count and the locus of each interval, same order.
    """

    figure: Figure
    axes: Axes
    rule: RealAxisRule
    bands: tuple[Line2D, ...]
    labels: tuple[Text, ...]

    def _repr_png_(self) -> bytes:
        return png(self.figure)


@dataclass(frozen=True)
class RealAxisGainPlot:
    """What :func:`real_axis_gain_plot` drew.

    Attributes
    ----------
    figure, axes
    curve : RealAxisGain
    line : Line2D
        k(sigma) against sigma.
    breakaways : Line2D
        Markers at the breakaway points (sigma, K).
    labels : tuple of Text
        Their labels, in the order of ``curve.breakaways``.
    """

    figure: Figure
    axes: Axes
    curve: RealAxisGain
    line: Line2D
    breakaways: Line2D
    labels: tuple[Text, ...]

    def _repr_png_(self) -> bytes:
        return png(self.figure)


def real_axis_rule_plot(rule: RealAxisRule, ax: Axes | None = None) -> RealAxisRulePlot:
    """Draw the real-axis rule: each interval, its count of real poles and zeros to the right.

    Parameters
    ----------
    rule
        From :func:`rootlocus.realaxis.real_axis_rule`.
    ax
        Axes to draw in; by default a new Figure.

    Returns
    -------
    RealAxisRulePlot

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> from rootlocus.realaxis import real_axis_rule
    >>> handle = real_axis_rule_plot(real_axis_rule(OpenLoop(num=1, den=s * (s**2 + 2*s + 2))))
    >>> [band.get_color() for band in handle.bands]
    ['tab:blue', 'tab:orange']
    """
    require(rule, RealAxisRule, "real_axis_rule_plot", "make one with real_axis_rule(openloop)")
    ax = new_axes(ax, (9.0, 3.2))
    poles, zeros = np.array(rule.poles, dtype=complex), np.array(rule.zeros, dtype=complex)
    marks = np.array([*rule.real_poles, *rule.real_zeros, 0.0])
    low, high = float(marks.min()), float(marks.max())
    width = max(high - low, 1.0)
    left, right = low - 0.35 * width, high + 0.35 * width
    bands, labels = [], []
    for number, interval in enumerate(rule.intervals):
        start = max(interval.start, left)
        end = min(interval.end, right)
        style = STYLES[interval.sign]
        (band,) = ax.plot([start, end], [0.0, 0.0], color=style["color"], linewidth=9,
                          alpha=0.45 if interval.sign > 0 else 0.3, solid_capstyle="butt", zorder=2)
        which = "k > 0" if interval.sign > 0 else "k < 0"
        label = ax.annotate(f"{interval.count_right} right: {which}", (0.5 * (start + end), 0.0),
                            xytext=(0, 14 if number % 2 == 0 else -22), textcoords="offset points",
                            ha="center", fontsize=8, color=style["color"])
        bands.append(band)
        labels.append(label)
    is_real = np.abs(poles.imag) <= 1e-7 * np.maximum(1.0, np.abs(poles))
    ax.plot(poles[is_real].real, poles[is_real].imag, "x", color="black", markersize=10,
            markeredgewidth=2, zorder=5)
    ax.plot(poles[~is_real].real, poles[~is_real].imag, "x", color="0.6", markersize=9,
            markeredgewidth=1.5, zorder=5)
    if zeros.size:
        real_zero = np.abs(zeros.imag) <= 1e-7 * np.maximum(1.0, np.abs(zeros))
        ax.plot(zeros[real_zero].real, zeros[real_zero].imag, "o", color="black",
                markerfacecolor="white", markersize=9, zorder=5)
        ax.plot(zeros[~real_zero].real, zeros[~real_zero].imag, "o", color="0.6",
                markerfacecolor="white", markersize=8, zorder=5)
    extent = max(float(np.abs(np.concatenate([poles, zeros]).imag).max(initial=0.0)), 0.25 * width)
    ax.set_xlim(left, right)
    ax.set_ylim(-1.2 * extent, 1.2 * extent)
    few_ticks(ax)
    ax.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
    ax.set_xlabel(X_LABEL)
    ax.set_title("Real-axis rule: real poles and zeros to the right of each interval "
                 f"(lc(n)/lc(d) {'>' if rule.leading_sign > 0 else '<'} 0)", fontsize=10, y=TITLE_Y)
    return RealAxisRulePlot(figure=root_figure(ax), axes=ax, rule=rule, bands=tuple(bands),
                            labels=tuple(labels))


def real_axis_gain_plot(curve: RealAxisGain, ax: Axes | None = None) -> RealAxisGainPlot:
    """Draw k(sigma) = -d(sigma)/n(sigma) along the real axis, its extrema marked.

    Parameters
    ----------
    curve
        From :func:`rootlocus.realaxis.real_axis_gain`.
    ax
        Axes to draw in; by default a new Figure.

    Returns
    -------
    RealAxisGainPlot

    Raises
    ------
    ArgumentTypeError
        If ``curve`` is not a RealAxisGain or ``ax`` not plain 2-D Axes.
    LocusRangeError
        If the curve reaches a sigma more than 1e306 from the origin.

    Examples
    --------
    >>> from rootlocus import OpenLoop, s
    >>> from rootlocus.realaxis import real_axis_gain
    >>> handle = real_axis_gain_plot(real_axis_gain(OpenLoop(num=1, den=s * (s + 2))))
    >>> handle.breakaways.get_xdata().tolist(), handle.breakaways.get_ydata().tolist()
    ([-1.0], [1.0])
    """
    require(curve, RealAxisGain, "real_axis_gain_plot", "make one with real_axis_gain(openloop)")
    _within_view(curve.sigma)
    ax = new_axes(ax, (8.0, 4.5))
    (line,) = ax.plot(curve.sigma, curve.gain, color="black", linewidth=1.4, zorder=3,
                      label="k(sigma) = -d(sigma)/n(sigma)")
    finite = np.isfinite(curve.gain)
    ax.fill_between(curve.sigma, 0, curve.gain, where=finite & (curve.gain > 0),
                    color=STYLES[1]["color"], alpha=0.15, label="on the k > 0 locus")
    ax.fill_between(curve.sigma, 0, curve.gain, where=finite & (curve.gain < 0),
                    color=STYLES[-1]["color"], alpha=0.15, label="on the k < 0 locus")
    for zero in curve.real_zeros:
        ax.axvline(zero, color="0.5", linestyle=":", linewidth=0.9, zorder=1)
    ax.plot(curve.real_poles, np.zeros(len(curve.real_poles)), "x", color="black", markersize=9,
            markeredgewidth=2, zorder=5)
    if curve.real_zeros:
        ax.plot(curve.real_zeros, np.zeros(len(curve.real_zeros)), "o", color="black",
                markerfacecolor="white", markersize=8, zorder=5)
    (markers,) = ax.plot([b.sigma for b in curve.breakaways], [b.gain for b in curve.breakaways],
                         "D", color="crimson", markeredgecolor="black", zorder=6,
                         label="breakaway / break-in (extremum)")
    labels = [ax.annotate(f"s = {b.sigma:.3g}, K = {b.gain:.3g}", (b.sigma, b.gain),
                          xytext=(6, 8), textcoords="offset points", fontsize=8)
              for b in curve.breakaways]
    scale = [abs(b.gain) for b in curve.breakaways]
    values = np.abs(curve.gain[finite])
    typical = float(np.quantile(values, 0.6)) if values.size else 1.0
    limit = 2.5 * max(scale) if scale else 2.0 * typical
    limit = min(limit, VIEW_LIMIT) if limit > 0 else 1.0
    ax.set_ylim(-limit, limit)
    ax.set_xlim(*_sigma_limits(curve.sigma))
    few_ticks(ax)
    ax.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
    ax.set_xlabel("sigma, a point of the real axis (1/s)")
    ax.set_ylabel("gain k that puts a root at sigma")
    handles, names = ax.get_legend_handles_labels()
    ax.legend(handles, names, loc=emptiest_corner(ax, names), fontsize=8)
    return RealAxisGainPlot(figure=root_figure(ax), axes=ax, curve=curve, line=line,
                            breakaways=markers, labels=tuple(labels))


def _within_view(sigma: np.ndarray) -> None:
    """:class:`~rootlocus.errors.LocusRangeError` if a sigma of the curve lies beyond
    :data:`~rootlocus.plot._common.VIEW_LIMIT`, where the view (and matplotlib's margins
    around it) would leave double precision."""
    far = np.flatnonzero(np.abs(sigma) > VIEW_LIMIT)
    if far.size:
        raise LocusRangeError(
            f"the curve reaches sigma = {float(sigma[far[0]]):g}, too far from the origin for a "
            f"view in double precision; make it with real_axis_gain(openloop, sigma=...) within "
            f"{VIEW_LIMIT:g} of the origin")


def _sigma_limits(sigma: np.ndarray) -> tuple[float, float]:
    """The first and last sigma; around a single sigma, half its magnitude (at least 1/2) on
    either side."""
    left, right = float(sigma[0]), float(sigma[-1])
    if left == right:
        pad = 0.5 * max(abs(left), 1.0)
        left, right = left - pad, right + pad
    return left, right


__all__ = ["RealAxisGainPlot", "RealAxisRulePlot", "real_axis_gain_plot", "real_axis_rule_plot"]
