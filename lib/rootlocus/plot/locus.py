"""Root-locus figures that show Evans' rules at work (the only module importing matplotlib).

:func:`root_locus_plot` draws a computed locus (:class:`rootlocus.locus.LocusData`) or, given an
:class:`~rootlocus.openloop.OpenLoop`, both loci k > 0 and k < 0, each in its own colour and
line style. On top it marks what Evans' rules predict: open-loop poles (x) and zeros (o), the
real-axis segments, the asymptotes as dashed rays from their centroid, breakaway points and
j-omega crossings labelled with their gains. When the slow modes (the phugoid) are much
closer to the origin than the fast ones (the short period), an inset magnifies them, so that
both scales can be read off one figure. The function returns a frozen :class:`LocusPlot`
holding every artist it made; it never calls ``pyplot.show``.

Examples
--------
>>> from rootlocus import OpenLoop, root_locus_plot, s
>>> handle = root_locus_plot(OpenLoop(num=1, den=s * (s + 1) * (s + 2)))
>>> sorted(handle.lines), handle.data[1].roots.shape[1]
([-1, 1], 3)
>>> handle.lines[1].get_xdata().size == handle.data[1].roots.size + 3   # 3 branches, 3 gaps
True
>>> handle.axes.get_xlabel()
'Real part, sigma (1/s)'
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text

from ..arguments import BUILD_OPENLOOP
from ..approx import numeric
from ..errors import ArgumentTypeError, InvalidRootError, LocusSignError
from ..evans import EvansRules, evans_rules
from ..locus import LocusData, root_locus_map
from ..openloop import OpenLoop
from ..scalars import locus_sign
from ._common import (TITLE_Y, Box, box_around, checked_axes, few_ticks, new_figure, png,
                      flag, root_figure, set_limits, shown_points, text)

#: Colour and line style of each locus: k > 0 solid blue, k < 0 dashed orange.
STYLES: Mapping[int, Mapping[str, str]] = MappingProxyType({
    +1: MappingProxyType({"color": "tab:blue", "linestyle": "-", "label": "k > 0"}),
    -1: MappingProxyType({"color": "tab:orange", "linestyle": "--", "label": "k < 0"}),
})

_X_LABEL = "Real part, sigma (1/s)"
_Y_LABEL = "Imaginary part, omega (rad/s)"
_SLOW_X_LABEL = "sigma (1/s)"  # beside the main axes, which name it in full
# An inset is drawn when the slow modes are at least this much closer to the origin.
_SCALE_SEPARATION = 8.0


@dataclass(frozen=True)
class LocusPlot:
    """Every artist :func:`root_locus_plot` made, for inspection or restyling.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
    axes : matplotlib.axes.Axes
        The main axes.
    data : Mapping[int, LocusData]
        The loci drawn, by sign.
    lines : Mapping[int, Line2D]
        The branches of each sign as one line, branch after branch (the columns of the data's
        ``roots``), each followed by a gap (``nan``); ``inf`` is drawn as a gap too.
    poles, zeros : Line2D
        The open-loop poles (x) and zeros (o) as marker-only lines (``zeros`` may hold no point).
    segments : Mapping[int, Line2D]
        The real-axis segments of each locus as one line, ``[start, end, nan]`` per segment.
    asymptotes : Mapping[int, Line2D or None]
        The asymptotes of each locus as one line, a dashed ray ``[centroid, far, nan]`` per
        asymptote (``None`` when deg n = deg d).
    events : tuple of Line2D
        Markers of breakaway points and j-omega crossings, one marker-only line for each kind
        and sign on each axes.
    labels : tuple of Text
        The gain labels of those events, one per event.
    inset : matplotlib.axes.Axes or None
        The axes magnifying the slow modes, if drawn.
    inset_lines : Mapping[int, Line2D]
        The branches drawn again in the inset (the same points as ``lines``).
    legend_handles : tuple of Artist
        The entries of the legend, in its order: the legend drawn (with ``legend=True``) shows
        them, and a legend of one's own can start from them
        (``ax.legend(handles=[*handle.legend_handles, mine])``) without building ours first.

    Examples
    --------
    >>> from rootlocus import OpenLoop, root_locus_plot, s
    >>> handle = root_locus_plot(OpenLoop(num=s + 3, den=s * (s + 1)), sign=+1)
    >>> handle.zeros.get_xdata().tolist(), handle.inset is None
    ([-3.0], True)
    """

    figure: Figure
    axes: Axes
    data: Mapping[int, LocusData]
    lines: Mapping[int, Line2D]
    poles: Line2D
    zeros: Line2D
    segments: Mapping[int, Line2D]
    asymptotes: Mapping[int, Line2D | None]
    events: tuple[Line2D, ...]
    labels: tuple[Text, ...]
    inset: Axes | None
    inset_lines: Mapping[int, Line2D]
    legend_handles: tuple[Artist, ...]

    def __repr__(self) -> str:
        signs = ", ".join(STYLES[sign]["label"] for sign in sorted(self.data, reverse=True))
        inset = ", with slow-mode axes" if self.inset is not None else ""
        return f"<LocusPlot of {signs}{inset}>"

    def _repr_png_(self) -> bytes:
        """The figure as PNG, so a handle left as a notebook cell's value shows as the picture."""
        return png(self.figure)


def root_locus_plot(data_or_openloop: LocusData | OpenLoop, ax: Axes | None = None, *,
                    sign: int | None = None, slow_mode_inset: bool = True,
                    grid: bool = False, title: str | None = None,
                    include: Sequence[complex] = (), legend: bool = True) -> LocusPlot:
    """Draw a root locus with the features Evans' rules predict.

    Parameters
    ----------
    data_or_openloop
        A computed :class:`~rootlocus.locus.LocusData` (one sign), or an open loop, whose
        loci are computed with :func:`~rootlocus.locus.root_locus_map`.
    ax
        Axes to draw in; by default a new :class:`matplotlib.figure.Figure` (not registered
        with pyplot, so nothing is shown or leaked).
    sign
        For an open loop: +1 or -1 draws only that locus, ``None`` (default) both. For
        LocusData it must be ``None`` or the data's own sign.
    slow_mode_inset
        Add an inset magnifying the poles, zeros and events near the origin when they are at
        least 8 times closer to it than the farthest pole or zero (as the phugoid is).
    grid
        Draw lines of constant damping ratio (rays) and natural frequency (circles).
    title
        Optional axes title.
    include
        Further points of the s-plane the main view must show (for example the closed-loop
        roots of the nominal airplane, drawn afterwards); the view always shows the poles,
        zeros, events, centroids and the origin, and the real-axis segments and asymptotes
        reach its edges.
    legend
        Draw the legend (lower left). False draws none, for a caller that draws its own from
        the handle's ``legend_handles`` or wants none (a grid of small loci): a legend is the
        costliest single artist of the figure, and one replaced is built for nothing.

    Returns
    -------
    LocusPlot

    Raises
    ------
    ArgumentTypeError
        If ``data_or_openloop`` is neither LocusData nor an OpenLoop, or ``ax`` is not plain
        2-D Axes (rectilinear, linear, in a figure, not twinned).
    LocusSignError
        If ``sign`` is not None, +1 or -1, or contradicts the LocusData given.
    InvalidRootError
        If a point of ``include`` is not a finite number.
    LocusRangeError
        If a point of ``include`` is farther than 1e306 from the origin.
    PlotOptionError
        If ``slow_mode_inset``, ``grid`` or ``legend`` is not a bool, or ``title`` neither a
        str (valid mathtext where it has some) nor None.

    Notes
    -----
    The ticks, tick labels and background grid of the figure's axes are drawn by one artist
    per axes (much cheaper than matplotlib's tick objects), so matplotlib's ``Axes.grid`` and
    ``Axes.tick_params`` do not change them. Give an axis ticks of its own
    (``handle.axes.set_xticks(...)``, ``set_yticks``) and matplotlib draws that axis again,
    after which both apply.

    Examples
    --------
    >>> from rootlocus import OpenLoop, root_locus_map, root_locus_plot
    >>> loop = OpenLoop.from_coeffs(num=[1], den=[1, 2.57, 9.68, 0.202, 0])
    >>> handle = root_locus_plot(root_locus_map(loop))
    >>> sorted(handle.lines), handle.inset is not None
    ([1], True)
    >>> any(label.get_text().startswith("K = 0.755") for label in handle.labels)
    True
    >>> wide = root_locus_plot(loop, slow_mode_inset=False, include=[-1.3 + 9j])
    >>> bool(wide.axes.get_ylim()[1] > 9)
    True
    >>> bare = root_locus_plot(loop, legend=False)
    >>> bare.axes.get_legend() is None, [h.get_label() for h in bare.legend_handles][:3]
    (True, ['k > 0', 'k < 0', 'poles'])
    """
    return draw_locus(data_or_openloop, ax, sign=sign, slow_mode_inset=slow_mode_inset,
                      grid=grid, title=title, include=include, legend=legend)


def draw_locus(data_or_openloop: LocusData | OpenLoop, ax: Axes | None = None, *,
               sign: int | None = None, slow_mode_inset: bool = True, grid: bool = False,
               title: str | None = None, include: Sequence[complex] = (), legend: bool = True,
               legend_extra: Sequence[Artist] = ()) -> LocusPlot:
    """:func:`root_locus_plot`, its legend ending with the already drawn ``legend_extra``
    (for the pictures built on a locus, which would otherwise build the legend twice)."""
    extra = _finite_points(include)
    slow_mode_inset = flag(slow_mode_inset, "slow_mode_inset")
    grid = flag(grid, "grid")
    legend = flag(legend, "legend")
    title = text(title, "title")
    if ax is not None:
        ax = checked_axes(ax, equal_scale=True)
    loci = _loci(data_or_openloop, sign)
    openloop = next(iter(loci.values())).openloop
    rules = evans_rules(openloop)
    poles = next(iter(loci.values())).poles
    zeros = next(iter(loci.values())).zeros
    points = _event_points(rules, tuple(loci))
    numbers = {k: _RuleNumbers.of(rules, k) for k in loci}
    wants_slow = slow_mode_inset and _slow_region(poles, zeros, points, 1.0) is not None
    inset: Axes | None = None
    if ax is None:
        if wants_slow:
            _, (ax, inset) = new_figure((12.0, 6.0), columns=2, width_ratios=[1.45, 1.0])
        else:
            _, (ax,) = new_figure((8.0, 6.0))
    figure = root_figure(ax)
    view = _view(poles, zeros, points, numbers, aspect=1.25, include=extra)
    if wants_slow and inset is None:
        inset = ax.inset_axes(_inset_position(poles, zeros, view))
    slow = None
    if inset is not None:
        slow = _slow_region(poles, zeros, points, 1.0 if inset in ax.child_axes else 0.85)

    if grid:
        _damping_grid(ax, view)
    segments = {k: _real_axis_segments(ax, numbers[k], view) for k in loci}
    asymptotes = {k: _asymptotes(ax, numbers[k], view) for k in loci}
    traces = {k: gapped(data.roots) for k, data in loci.items()}
    lines = {k: _branches(ax, k, trace) for k, trace in traces.items()}
    pole_line, zero_line = _poles_and_zeros(ax, poles, zeros)

    inset_lines: dict[int, Line2D] = {}
    if inset is not None and slow is not None:
        if grid:
            _damping_grid(inset, slow)
        for k in loci:
            _real_axis_segments(inset, numbers[k], slow)
            _asymptotes(inset, numbers[k], slow)
        inset_lines = {k: _branches(inset, k, trace) for k, trace in traces.items()}
        _poles_and_zeros(inset, poles, zeros)
        inset.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
        inset.axvline(0.0, color="0.6", linewidth=0.6, zorder=0)
        set_limits(inset, slow)
        if inset in ax.child_axes:
            inset.set_title("slow modes (magnified)", fontsize=8, y=TITLE_Y)
            ax.indicate_inset_zoom(inset, edgecolor="0.4")
        else:
            inset.set_title("slow modes (phugoid scale), magnified", y=TITLE_Y)
            inset.set_xlabel(_SLOW_X_LABEL)
            _mark_zoom(ax, slow)
    markers, labels = _events(ax, inset, slow, points)

    ax.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
    ax.axvline(0.0, color="0.6", linewidth=0.6, zorder=0)
    set_limits(ax, view)
    ax.set_xlabel(_X_LABEL)
    ax.set_ylabel(_Y_LABEL)
    if title is not None:
        ax.set_title(title, y=TITLE_Y)
    few_ticks(ax)
    if inset is not None:
        few_ticks(inset, fontsize=7.0 if inset in ax.child_axes else None)
    handles = (*_legend_handles(loci, pole_line, zero_line, asymptotes, markers), *legend_extra)
    if legend:
        ax.legend(handles=list(handles), loc="lower left", fontsize=8, framealpha=0.9)
    return LocusPlot(
        figure=figure, axes=ax, data=MappingProxyType(dict(loci)),
        lines=MappingProxyType(lines), poles=pole_line, zeros=zero_line,
        segments=MappingProxyType(segments), asymptotes=MappingProxyType(asymptotes),
        events=tuple(markers), labels=tuple(labels), inset=inset,
        inset_lines=MappingProxyType(inset_lines), legend_handles=handles)


def _loci(data_or_openloop: LocusData | OpenLoop, sign: int | None) -> dict[int, LocusData]:
    if sign is not None:
        sign = locus_sign(sign, "pass +1, -1 or None (both loci)")
    if isinstance(data_or_openloop, LocusData):
        if sign is not None and sign != data_or_openloop.sign:
            raise LocusSignError(
                f"sign={sign:+d} contradicts the LocusData, which holds the locus of sign "
                f"{data_or_openloop.sign:+d}; leave sign out, or pass the open loop instead")
        return {data_or_openloop.sign: data_or_openloop}
    if not isinstance(data_or_openloop, OpenLoop):
        raise ArgumentTypeError(
            f"root_locus_plot takes LocusData or an OpenLoop, not {type(data_or_openloop).__name__}; "
            f"{BUILD_OPENLOOP}, or pass what root_locus_map(openloop) returns")
    signs = (+1, -1) if sign is None else (sign,)
    return {k: root_locus_map(data_or_openloop, k) for k in signs}


@dataclass(frozen=True)
class _EventPoint:
    kind: str          # "breakaway" or "crossing"
    s: complex
    gain: float
    omega: float


def _event_points(rules: EvansRules, signs: tuple[int, ...]) -> tuple[_EventPoint, ...]:
    points: list[_EventPoint] = []
    for point in rules.breakaway_points:
        gain = _real(point.gain)
        if np.isfinite(gain) and np.sign(gain) in signs:
            points.append(_EventPoint("breakaway", complex(numeric(point.s)), gain, np.nan))
    for crossing in rules.imaginary_axis_crossings:
        gain, omega = _real(crossing.gain), _real(crossing.omega)
        if np.isfinite(gain) and gain != 0 and np.sign(gain) in signs:
            points.append(_EventPoint("crossing", complex(0.0, omega), gain, omega))
    return tuple(points)


def _real(value: object) -> float:
    """A real exact or float value (a gain, a frequency, an interval's end) as a double, with
    :func:`rootlocus.approx.numeric` (sympy's own refinement is slow); infinities stay
    infinite."""
    try:
        return complex(numeric(value)).real
    except InvalidRootError:
        return float(value)  # type: ignore[arg-type]  # sympy's oo, -oo


def _finite_points(include: Sequence[complex]) -> np.ndarray:
    """``include`` as a complex array, or a clear error naming the point that is not usable
    (:func:`~rootlocus.plot._common.shown_points`)."""
    return shown_points(include, "include= (points of the s-plane)")


@dataclass(frozen=True)
class _RuleNumbers:
    """The exact values of one sign's rules that the figure draws, as doubles, converted once
    for every panel: the real-axis segments (``None`` for an unbounded end), the centroid and
    the angles of the asymptotes (``None`` and empty when deg n = deg d)."""

    sign: int
    segments: tuple[tuple[float | None, float | None], ...]
    centroid: float | None
    angles: np.ndarray

    @classmethod
    def of(cls, rules: EvansRules, sign: int) -> _RuleNumbers:
        segments = tuple((_real(i.start) if i.start.is_finite else None,
                          _real(i.end) if i.end.is_finite else None)
                         for i in rules.real_axis_segments(sign))
        asymptotes = rules.asymptotes(sign)
        if asymptotes.centroid is None:
            return cls(sign, segments, None, np.array([]))
        return cls(sign, segments, _real(asymptotes.centroid),
                   np.array([_real(angle) for angle in asymptotes.angles]))


def _view(poles: np.ndarray, zeros: np.ndarray, points: tuple[_EventPoint, ...],
          numbers: Mapping[int, _RuleNumbers], aspect: float, include: np.ndarray) -> Box:
    """Limits that show poles, zeros, events, centroid, the origin and ``include`` (not the
    far branches)."""
    important = [poles, zeros, np.array([0.0 + 0j]), np.array([p.s for p in points]), include]
    for rule in numbers.values():
        if rule.centroid is not None:
            important.append(np.array([complex(rule.centroid)]))
    everything = np.concatenate([np.asarray(a, dtype=complex).ravel() for a in important])
    everything = everything[np.isfinite(everything)]
    scale = float(np.abs(everything).max()) or 1.0
    return box_around(everything, margin=0.15, minimum=scale, aspect=aspect)


def _slow_region(poles: np.ndarray, zeros: np.ndarray, points: tuple[_EventPoint, ...],
                 aspect: float) -> Box | None:
    singular = np.concatenate([poles, zeros])
    magnitudes = np.abs(singular)
    largest = float(magnitudes.max()) if magnitudes.size else 0.0
    if largest == 0.0:
        return None
    slow = singular[magnitudes * _SCALE_SEPARATION <= largest]
    nonzero = slow[np.abs(slow) > 0]
    if nonzero.size == 0:
        return None
    extra = np.array([p.s for p in points if abs(p.s) * _SCALE_SEPARATION <= largest],
                     dtype=complex)
    region = np.concatenate([slow, extra, [0j]])
    radius = float(np.abs(region).max())
    return box_around(region, margin=0.2, minimum=2.0 * radius, aspect=aspect)


def _inset_position(poles: np.ndarray, zeros: np.ndarray, view: Box) -> list[float]:
    """Upper-left or upper-right corner, whichever holds fewer poles and zeros."""
    singular = np.concatenate([poles, zeros])
    x = (singular.real - view.left) / (view.right - view.left)
    y = (singular.imag - view.bottom) / (view.top - view.bottom)
    left_count = np.sum((x < 0.45) & (y > 0.55))
    right_count = np.sum((x > 0.55) & (y > 0.55))
    return [0.02, 0.56, 0.42, 0.42] if left_count <= right_count else [0.56, 0.56, 0.42, 0.42]


def _mark_zoom(ax: Axes, box: Box) -> None:
    """Outline on ``ax`` the region shown magnified in the second panel."""
    ax.plot([box.left, box.right, box.right, box.left, box.left],
            [box.bottom, box.bottom, box.top, box.top, box.bottom], color="0.4",
            linewidth=0.8, zorder=4)


def gapped(columns: np.ndarray) -> np.ndarray:
    """The columns of ``columns`` (complex points, one branch a column) one after the other,
    each followed by a gap (``nan``), non-finite points made gaps too: one line draws them all.

    Examples
    --------
    >>> gapped(np.array([[1 + 1j, 2], [3, np.inf]])).round(1).tolist()
    [(1+1j), (3+0j), (nan+nanj), (2+0j), (nan+nanj), (nan+nanj)]
    """
    rows, count = columns.shape
    out = np.full((count, rows + 1), complex(np.nan, np.nan))
    out[:, :rows] = np.where(np.isfinite(columns), columns, complex(np.nan, np.nan)).T
    return out.ravel()


def _branches(ax: Axes, sign: int, trace: np.ndarray) -> Line2D:
    style = STYLES[sign]
    (line,) = ax.plot(trace.real, trace.imag, color=style["color"], linestyle=style["linestyle"],
                      linewidth=1.6, zorder=3)
    return line


def _poles_and_zeros(ax: Axes, poles: np.ndarray, zeros: np.ndarray) -> tuple[Line2D, Line2D]:
    (pole_line,) = ax.plot(poles.real, poles.imag, linestyle="none", marker="x", markersize=9,
                           markeredgewidth=2.0, color="black", zorder=5, label="poles")
    (zero_line,) = ax.plot(zeros.real, zeros.imag, linestyle="none", marker="o", markersize=8,
                           markeredgewidth=1.8, markerfacecolor="white", color="black",
                           zorder=5, label="zeros")
    return pole_line, zero_line


def _real_axis_segments(ax: Axes, rule: _RuleNumbers, box: Box) -> Line2D:
    style = STYLES[rule.sign]
    width = 2.0 * (box.right - box.left)
    x: list[float] = []
    for start, end in rule.segments:
        x += [box.left - width if start is None else start,
              box.right + width if end is None else end, np.nan]
    (line,) = ax.plot(x, np.zeros(len(x)), color=style["color"], linewidth=7, alpha=0.22,
                      solid_capstyle="butt", zorder=2)
    return line


def _asymptotes(ax: Axes, rule: _RuleNumbers, box: Box) -> Line2D | None:
    if rule.centroid is None:
        return None
    centroid, theta = rule.centroid, rule.angles
    length = 3.0 * box.span
    x = np.column_stack([np.full(theta.size, centroid), centroid + length * np.cos(theta),
                         np.full(theta.size, np.nan)]).ravel()
    y = np.column_stack([np.zeros(theta.size), length * np.sin(theta),
                         np.full(theta.size, np.nan)]).ravel()
    (line,) = ax.plot(x, y, color=STYLES[rule.sign]["color"], linestyle=(0, (2, 3)), linewidth=0.9,
                      alpha=0.8, zorder=1)
    return line


def _inside(box: Box | None, point: complex) -> bool:
    return box is not None and box.left <= point.real <= box.right \
        and box.bottom <= point.imag <= box.top


def _events(ax: Axes, inset: Axes | None, slow: Box | None,
            points: tuple[_EventPoint, ...]) -> tuple[list[Line2D], list[Text]]:
    """Mark and label every event; the markers of one kind and sign on one axes are one line."""
    groups: dict[tuple[int, str, int], list[complex]] = {}
    labels: list[Text] = []
    for number, point in enumerate(points):
        sign = int(np.sign(point.gain))
        where = [point.s] if point.kind == "breakaway" else [point.s, point.s.conjugate()]
        target = inset if inset is not None and _inside(slow, point.s) else ax
        for axes in {ax, target}:
            groups.setdefault((id(axes), point.kind, sign), []).extend(where)
        text = f"K = {point.gain:.3g}"
        if point.kind == "crossing":
            text += f"\nomega = {point.omega:.3g}"
        offset = (8, 10 + 14 * (number % 2)) if point.kind == "crossing" else (6, -18 - 12 * (number % 2))
        label = target.annotate(text, (point.s.real, point.s.imag), xytext=offset,
                                textcoords="offset points", fontsize=8, color="black",
                                bbox={"boxstyle": "round,pad=0.2", "fc": "white",
                                      "ec": STYLES[sign]["color"], "alpha": 0.85}, zorder=7)
        labels.append(label)
    axes_of = {id(a): a for a in (ax, inset) if a is not None}
    markers: list[Line2D] = []
    for (axes_id, kind, sign), where in groups.items():
        (marker,) = axes_of[axes_id].plot(
            np.real(where), np.imag(where), linestyle="none", marker="D" if kind == "breakaway"
            else "s", markersize=6, markerfacecolor=STYLES[sign]["color"],
            markeredgecolor="black", zorder=6)
        markers.append(marker)
    return markers, labels


def _damping_grid(ax: Axes, box: Box) -> None:
    """Rays of constant damping ratio, labelled, and circles of constant natural frequency,
    each family one line."""
    radius = np.hypot(max(abs(box.left), abs(box.right)), max(abs(box.bottom), abs(box.top)))
    zetas = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    ends = radius * (-zetas + 1j * np.sqrt(1.0 - zetas**2))
    rays = np.column_stack([ends, np.zeros(zetas.size), ends.conjugate(),
                            np.full(zetas.size, complex(np.nan, np.nan))]).ravel()
    ax.plot(rays.real, rays.imag, color="0.8", linewidth=0.6, zorder=0)
    for number, zeta in enumerate(zetas):   # on its ray inside the view, staggered in height
        sine = np.sqrt(1.0 - zeta**2)
        reach = (0.85 if number % 2 == 0 else 0.6) * min(-box.left / zeta, box.top / sine)
        if reach > 0:
            ax.text(-reach * zeta, reach * sine, f"zeta={zeta:g}", fontsize=6,
                    color="0.5", ha="center", va="center", clip_on=True)
    arc = np.append(np.exp(1j * np.linspace(np.pi / 2, 3 * np.pi / 2, 100)),
                    complex(np.nan, np.nan))
    circles = np.concatenate([omega * arc for omega in np.linspace(0, radius, 6)[1:]])
    ax.plot(circles.real, circles.imag, color="0.85", linewidth=0.6, zorder=0)


def _legend_handles(loci: Mapping[int, LocusData], poles: Line2D, zeros: Line2D,
                    asymptotes: Mapping[int, Line2D | None],
                    markers: list[Line2D]) -> list[Line2D]:
    handles = [Line2D([], [], color=STYLES[k]["color"], linestyle=STYLES[k]["linestyle"],
                      label=STYLES[k]["label"]) for k in loci]
    handles.append(poles)
    if zeros.get_xdata().size:
        handles.append(zeros)
    if any(line is not None for line in asymptotes.values()):
        handles.append(Line2D([], [], color="0.3", linestyle=(0, (2, 3)), label="asymptotes"))
    handles.append(Line2D([], [], color="0.3", linewidth=7, alpha=0.3,
                          label="real-axis segments"))
    if any(m.get_marker() == "D" for m in markers):
        handles.append(Line2D([], [], linestyle="none", marker="D", color="0.5",
                              markeredgecolor="black", label="breakaway / break-in"))
    if any(m.get_marker() == "s" for m in markers):
        handles.append(Line2D([], [], linestyle="none", marker="s", color="0.5",
                              markeredgecolor="black", label="j-omega crossing"))
    return handles


__all__ = ["LocusPlot", "STYLES", "root_locus_plot"]
