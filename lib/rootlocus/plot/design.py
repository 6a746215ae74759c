"""Pictures for designing to a requirement: zeta and omega_n against the gain, bands on a locus.

:func:`damping_plot` draws a :class:`rootlocus.sweep.DampingSweep`: the damping ratio and the
natural frequency of every closed-loop root (one of each conjugate pair) against |k|, with a
requirement band (a :class:`rootlocus.handling.DampingBand`) shaded on the damping panel, so
the gains that meet it can be read off. :func:`damping_band` shades the same band on the
s-plane of a locus: the sector between the rays of constant zeta (zeta = cos of the angle from
the negative real axis).

Examples
--------
>>> from rootlocus import OpenLoop, root_locus_map, s
>>> from rootlocus.handling import short_period_damping
>>> from rootlocus.sweep import damping_sweep
>>> loop = OpenLoop(num=1, den=s * (s + 2))
>>> handle = damping_plot(damping_sweep(root_locus_map(loop)), band=short_period_damping(1, "A"))
>>> handle.band.get_label()
'Level 1, category A: 0.35 <= zeta_sp <= 1.3'
"""

from __future__ import annotations

from dataclasses import dataclass

import math
import sys

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import is_color_like
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon, Rectangle

from ..arguments import require
from ..errors import InvalidGainsError, PlotOptionError, RequirementError
from ..handling import DampingBand
from ..sweep import DampingSweep
from ..scalars import finite_real, finite_reals
from ._common import checked_axes, emptiest_corner, few_ticks, flag, new_figure, png, text


@dataclass(frozen=True)
class DampingPlot:
    """What :func:`damping_plot` drew.

    Attributes
    ----------
    figure
    damping_axes, frequency_axes : Axes
    sweep : DampingSweep
    damping_lines, frequency_lines : tuple of Line2D
        One per branch kept (the branches in the upper half-plane and on the real axis), x data
        |k|, y data zeta and omega_n (``nan`` where the branch is in the lower half-plane).
    branches : tuple of int
        The column of ``sweep`` each line shows.
    band : Rectangle or None
        The requirement band on the damping panel.
    """

    figure: Figure
    damping_axes: Axes
    frequency_axes: Axes
    sweep: DampingSweep
    damping_lines: tuple[Line2D, ...]
    frequency_lines: tuple[Line2D, ...]
    branches: tuple[int, ...]
    band: Rectangle | None

    def _repr_png_(self) -> bytes:
        return png(self.figure)


def damping_plot(sweep: DampingSweep, *, band: DampingBand | None = None,
                 marks: tuple[float, ...] = (), log_gain: bool | None = None) -> DampingPlot:
    """zeta and omega_n of the closed-loop roots against |k|, a requirement band shaded.

    Parameters
    ----------
    sweep
        From :func:`rootlocus.sweep.damping_sweep`.
    band
        A damping requirement to shade on the damping panel.
    marks
        Gains to mark with vertical lines (for example a design gain); a gain outside the view
        is not shown, and does not widen it.
    log_gain
        Logarithmic |k| axis; by default when the nonzero gains span more than two decades.
        True needs a nonzero gain in the sweep.

    Returns
    -------
    DampingPlot

    Raises
    ------
    ArgumentTypeError
        If ``sweep`` is not a DampingSweep or ``band`` not a DampingBand.
    InvalidGainsError
        If ``marks`` is not a list of finite real numbers, or ``log_gain`` is True for a sweep
        of k = 0 alone.
    PlotOptionError
        If ``log_gain`` is neither True, False nor None, or the band's label holds mathtext
        (between ``$`` signs) matplotlib cannot typeset.

    Examples
    --------
    >>> from rootlocus import OpenLoop, root_locus_map, s
    >>> from rootlocus.sweep import damping_sweep
    >>> handle = damping_plot(damping_sweep(root_locus_map(OpenLoop(num=1, den=s**2 + s + 4))))
    >>> handle.branches, round(float(handle.damping_lines[0].get_ydata()[0]), 6)
    ((1,), 0.25)
    """
    require(sweep, DampingSweep, "damping_plot", "make one with damping_sweep(root_locus_map(openloop))")
    if band is not None:
        require(band, DampingBand, "damping_plot", "make one with short_period_damping(level, category)")
    gains_marked = finite_reals(marks, "marks", InvalidGainsError, at_least=0)
    log_gain = flag(log_gain, "log_gain", none=True)
    figure, (damping_axes, frequency_axes) = new_figure((11.0, 4.2), columns=2)
    frequency_axes.sharex(damping_axes)
    magnitude = np.abs(sweep.gains)
    upper = np.where(np.isfinite(sweep.data.roots), sweep.data.roots, 0j).imag >= 0
    kept = tuple(j for j in range(sweep.damping.shape[1])
                 if np.count_nonzero(upper[:, j] & np.isfinite(sweep.damping[:, j]))
                 >= 0.5 * np.count_nonzero(np.isfinite(sweep.damping[:, j])))
    damping_lines, frequency_lines = [], []
    for number, column in enumerate(kept):
        colour = f"C{number % 10}"
        zeta = np.where(upper[:, column], sweep.damping[:, column], np.nan)
        omega = np.where(upper[:, column], sweep.frequency[:, column], np.nan)
        (line,) = damping_axes.plot(magnitude, zeta, color=colour, linewidth=1.5,
                                    label=f"branch {column}")
        damping_lines.append(line)
        (line,) = frequency_axes.plot(magnitude, omega, color=colour, linewidth=1.5,
                                      label=f"branch {column}")
        frequency_lines.append(line)
    patch = None
    if band is not None:
        zeta_min, zeta_max = _bounds(band)
        top = zeta_max if np.isfinite(zeta_max) else 1.05
        patch = damping_axes.axhspan(zeta_min, min(top, 1.05), color="tab:green", alpha=0.15,
                                     label=_label(band))
    nonzero = magnitude[(magnitude > 0) & np.isfinite(magnitude)]
    if log_gain is None:
        log_gain = bool(nonzero.size and nonzero.max() > 100 * nonzero.min())
    elif log_gain and nonzero.size == 0:
        raise InvalidGainsError("log_gain=True needs a nonzero gain, and the sweep has only "
                                "k = 0; pass log_gain=False or None, or sweep nonzero gains")
    if log_gain:
        damping_axes.set_xlim(*_log_limits(nonzero))
        damping_axes.set_xscale("log")
    omega = sweep.frequency[np.isfinite(sweep.frequency) & (sweep.frequency > 0)]
    if omega.size and omega.max() > 100 * omega.min():
        frequency_axes.set_ylim(*_log_limits(omega))
        frequency_axes.set_yscale("log")
    for gain in gains_marked:
        for ax in (damping_axes, frequency_axes):
            ax.add_artist(Line2D([abs(gain)] * 2, [0.0, 1.0], transform=ax.get_xaxis_transform(),
                                 color="crimson", linestyle="--", linewidth=1.0))
    few_ticks(damping_axes, frequency_axes, grid=True)
    sign_text = "k > 0" if sweep.data.sign > 0 else "k < 0"
    damping_axes.set_ylim(-0.2, 1.08)
    damping_axes.set_ylabel("damping ratio zeta")
    frequency_axes.set_ylabel("natural frequency omega_n (rad/s)")
    for ax in (damping_axes, frequency_axes):
        ax.set_xlabel(f"|k| ({sign_text})")
    handles, names = damping_axes.get_legend_handles_labels()
    damping_axes.legend(handles, names, fontsize=8, loc=emptiest_corner(damping_axes, names))
    return DampingPlot(figure=figure, damping_axes=damping_axes, frequency_axes=frequency_axes,
                       sweep=sweep, damping_lines=tuple(damping_lines),
                       frequency_lines=tuple(frequency_lines), branches=kept, band=patch)


def damping_band(ax: Axes, band: DampingBand, *, radius: float | None = None,
                 color: str = "tab:green") -> tuple[Polygon, ...]:
    """Shade on the s-plane ``ax`` where closed-loop roots meet a damping requirement.

    A root mu + j nu has zeta = -mu/|lambda| = cos(theta), theta its angle from the negative
    real axis; the band is the sector arccos(zeta_max) <= |theta| <= arccos(zeta_min) (down to
    the real axis itself when zeta_max >= 1).

    Parameters
    ----------
    ax
        Axes of a locus (for example ``root_locus_plot(...).axes``).
    band
        The requirement.
    radius
        How far the sector reaches; by default past the corners of the current view.
    color
        Its colour.

    Returns
    -------
    tuple of Polygon
        One sector (zeta_max >= 1) or two, upper and lower.

    Raises
    ------
    ArgumentTypeError
        If ``ax`` is not plain 2-D Axes or ``band`` not a DampingBand.
    PlotOptionError
        If ``radius`` is not a finite positive number, ``color`` not a matplotlib colour, or
        the band's label holds mathtext (between ``$`` signs) matplotlib cannot typeset.

    Examples
    --------
    >>> from rootlocus import OpenLoop, root_locus_plot, s
    >>> from rootlocus.handling import short_period_damping
    >>> handle = root_locus_plot(OpenLoop(num=1, den=s * (s + 2)), sign=1)
    >>> sectors = damping_band(handle.axes, short_period_damping(1, "A"), radius=10)
    >>> len(sectors), round(float(sectors[0].get_xy()[1][1]), 4)       # the ray zeta = 0.35
    (1, 9.3675)
    """
    ax = checked_axes(ax)
    require(band, DampingBand, "damping_band", "make one with short_period_damping(level, category)")
    zeta_min, zeta_max = _bounds(band)
    label = _label(band)
    if radius is None:
        radius = _past_the_corners(ax)
    else:
        radius = finite_real(radius, "radius", PlotOptionError)
        if radius <= 0:
            raise PlotOptionError(f"radius is {radius:g}; pass a positive reach of the sector")
    if not is_color_like(color):
        raise PlotOptionError(f"color is {color!r}, which matplotlib does not know as a colour; "
                              "pass a colour name such as 'tab:green', or '#2ca02c'")
    widest = float(np.arccos(min(zeta_min, 1.0)))
    narrowest = float(np.arccos(min(zeta_max, 1.0)))
    if narrowest == 0.0:
        arcs = [np.linspace(widest, -widest, 61)]
    else:
        arcs = [np.linspace(widest, narrowest, 40), np.linspace(-narrowest, -widest, 40)]
    sectors = []
    for number, theta in enumerate(arcs):
        edge = -radius * np.cos(theta) + 1j * radius * np.sin(theta)
        points = np.concatenate([[0j], edge])
        polygon = Polygon(np.column_stack([points.real, points.imag]), closed=True,
                          facecolor=color, edgecolor=color, alpha=0.12, zorder=0,
                          label=label if number == 0 else None)
        ax.add_patch(polygon)
        sectors.append(polygon)
    return tuple(sectors)


def _past_the_corners(ax: Axes) -> float:
    """1.5 times the distance from the origin to the farthest corner of the view of ``ax``
    (at most a quarter of the largest double, so that the sector's points stay finite)."""
    x = max(abs(float(limit)) for limit in ax.get_xlim())
    y = max(abs(float(limit)) for limit in ax.get_ylim())
    farthest = max(x, y)
    if farthest == 0.0:
        return 1.0
    ratio = 1.5 * math.hypot(x / farthest, y / farthest)
    ceiling = sys.float_info.max / 4.0
    return farthest * ratio if farthest <= ceiling / ratio else ceiling


def _label(band: DampingBand) -> str | None:
    """The band's label for a legend, its mathtext (between ``$`` signs) one matplotlib can
    typeset (:func:`~rootlocus.plot._common.text`)."""
    return text(band.label, "the damping band's label")


def _bounds(band: DampingBand) -> tuple[float, float]:
    """The band's zeta_min and zeta_max as floats (zeta_max may be infinite)."""
    try:
        return float(band.zeta_min), float(band.zeta_max)
    except (TypeError, ValueError):
        raise RequirementError(f"the damping band {band.label!r} has bounds {band.zeta_min!r} and "
                               f"{band.zeta_max!r}; a band needs real numbers") from None


def _log_limits(values: np.ndarray) -> tuple[float, float]:
    """Limits of a log axis showing the positive ``values``, padded by matplotlib's margin
    (5 % of the decades shown each side, a decade when they are one value), within the doubles."""
    low, high = np.log10(values.min()), np.log10(values.max())
    pad = 0.05 * (high - low) if high > low else 1.0
    return (float(10.0 ** max(low - pad, -307.0)), float(10.0 ** min(high + pad, 308.0)))


__all__ = ["DampingPlot", "damping_band", "damping_plot"]
