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

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon, Rectangle

from ..arguments import require
from ..handling import DampingBand
from ..sweep import DampingSweep
from ._common import checked_axes, emptiest_corner, few_ticks, new_figure, png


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
        Gains to mark with vertical lines (for example a design gain).
    log_gain
        Logarithmic |k| axis; by default when the nonzero gains span more than two decades.

    Returns
    -------
    DampingPlot

    Examples
    --------
    >>> from rootlocus import OpenLoop, root_locus_map, s
    >>> from rootlocus.sweep import damping_sweep
    >>> handle = damping_plot(damping_sweep(root_locus_map(OpenLoop(num=1, den=s**2 + s + 4))))
    >>> handle.branches, round(float(handle.damping_lines[0].get_ydata()[0]), 6)
    ((1,), 0.25)
    """
    require(sweep, DampingSweep, "damping_plot", "make one with damping_sweep(root_locus_map(openloop))")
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
        top = band.zeta_max if np.isfinite(band.zeta_max) else 1.05
        patch = damping_axes.axhspan(band.zeta_min, min(top, 1.05), color="tab:green", alpha=0.15,
                                     label=band.label)
    for gain in marks:
        for ax in (damping_axes, frequency_axes):
            ax.axvline(abs(gain), color="crimson", linestyle="--", linewidth=1.0)
    nonzero = magnitude[magnitude > 0]
    if log_gain is None:
        log_gain = bool(nonzero.size and nonzero.max() > 100 * nonzero.min())
    if log_gain:
        damping_axes.set_xscale("log")
    omega = sweep.frequency[np.isfinite(sweep.frequency) & (sweep.frequency > 0)]
    if omega.size and omega.max() > 100 * omega.min():
        frequency_axes.set_yscale("log")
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
    if radius is None:
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        radius = 1.5 * float(np.hypot(max(abs(x0), abs(x1)), max(abs(y0), abs(y1))))
    widest = float(np.arccos(min(band.zeta_min, 1.0)))
    narrowest = float(np.arccos(min(band.zeta_max, 1.0)))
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
                          label=band.label if number == 0 else None)
        ax.add_patch(polygon)
        sectors.append(polygon)
    return tuple(sectors)


__all__ = ["DampingPlot", "damping_band", "damping_plot"]
