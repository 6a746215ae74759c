"""Tests of rootlocus.plot._marks: ticks, tick labels and grid drawn by one artist per axes look
as matplotlib's own would, follow the view, and step aside for ticks a user sets."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from PIL import Image  # noqa: E402

from rootlocus import OpenLoop, root_locus_map, root_locus_plot  # noqa: E402
from rootlocus.errors import TickMarksError  # noqa: E402
from rootlocus.plot import damping_plot, tick_marks  # noqa: E402
from rootlocus.plot._common import few_ticks, new_axes, png, scale_marks  # noqa: E402
from rootlocus.plot._locators import (  # noqa: E402
    BetweenDecades,
    DecadeTicks,
    ViewTicks,
    decade_label,
)
from rootlocus.plot._marks import ScaleMarks, linear_labels  # noqa: E402
from rootlocus.sweep import damping_sweep  # noqa: E402

LECTURE_A0 = OpenLoop.from_coeffs(num=[1.0], den=[1.0, 2.57, 9.68, 0.202, 0.0])
LABELPAD = matplotlib.rcParams["axes.labelpad"]


def pixels(figure: Figure) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png(figure))).convert("RGB"))


def matplotlib_twin(limits: tuple[tuple[float, float], tuple[float, float]], scale: str = "linear",
                    grid: bool = False, fontsize: float | None = None) -> Figure:
    """The same axes with matplotlib's own ticks at the same places and labels."""
    ax = new_axes(None, (6.0, 4.0))
    ax.set_xscale(scale)
    ax.set_yscale(scale)
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    for axis, (low, high) in zip((ax.xaxis, ax.yaxis), limits):
        major = (DecadeTicks() if scale == "log" else ViewTicks()).tick_values(low, high)
        labels = [decade_label(v) for v in major] if scale == "log" else linear_labels(major)
        axis.set_ticks(major, labels)
        if scale == "log":
            minor = BetweenDecades().tick_values(low, high)
            axis.set_ticks(minor[~np.isin(minor, major)], minor=True)
            axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    if fontsize is not None:
        ax.tick_params(labelsize=fontsize)
    if grid:
        ax.grid(alpha=0.3)
    ax.set_xlabel("sigma")
    ax.set_ylabel("omega")
    return ax.figure


def ours(limits, scale: str = "linear", grid: bool = False,
         fontsize: float | None = None) -> Figure:
    ax = new_axes(None, (6.0, 4.0))
    ax.set_xscale(scale)
    ax.set_yscale(scale)
    ax.set_xlim(*limits[0])
    ax.set_ylim(*limits[1])
    few_ticks(ax, grid=grid, fontsize=fontsize)
    ax.set_xlabel("sigma")
    ax.set_ylabel("omega")
    return ax.figure


@pytest.mark.parametrize("case", [
    {"limits": ((-7.3, 2.1), (-0.35, 0.35))},
    {"limits": ((-7.3, 2.1), (-0.35, 0.35)), "grid": True},
    {"limits": ((-0.05, 0.03), (-1234.0, 20.0)), "fontsize": 7.0},
    {"limits": ((0.03, 2000.0), (0.3, 20.0)), "scale": "log", "grid": True},
])
def test_marks_draw_the_pixels_matplotlibs_ticks_draw(case: dict) -> None:
    # same ticks, labels, grid and axis-label places: the picture is the same, pixel for pixel
    np.testing.assert_array_equal(pixels(ours(**case)), pixels(matplotlib_twin(**case)))


def test_marks_follow_limits_set_after_the_figure_is_built() -> None:
    handle = root_locus_plot(LECTURE_A0, slow_mode_inset=False)
    marks = scale_marks(handle.axes)
    handle.axes.set(xlim=(-0.05, 0.03), ylim=(-0.2, 0.2))
    np.testing.assert_allclose(marks.ticks("x"), [-0.04, -0.02, 0.0, 0.02], atol=1e-15)
    assert [text.get_text() for text in marks.labels("y")] == \
        ["−0.2", "−0.1", "0.0", "0.1", "0.2"]
    png(handle.figure)   # drawn at the new view, the texts are the same ones, moved
    assert [text.get_text() for text in marks.labels("x")] == ["−0.04", "−0.02", "0.00", "0.02"]


def test_an_axis_given_its_own_ticks_is_left_to_matplotlib() -> None:
    ax = new_axes(None, (6.0, 4.0))
    ax.set_xlim(-4.0, 4.0)
    ax.set_ylim(-4.0, 4.0)
    few_ticks(ax)
    ax.set_xticks([-4, 0, 4])
    marks = scale_marks(ax)
    assert marks.labels("x") == [] and [t.get_text() for t in marks.labels("y")][0] == "−4"
    assert ax.get_xticks().tolist() == [-4, 0, 4]
    plain = new_axes(None, (6.0, 4.0))       # matplotlib's x ticks, the y ticks set by hand
    plain.set_xlim(-4.0, 4.0)
    plain.set_ylim(-4.0, 4.0)
    plain.set_xticks([-4, 0, 4])
    major = ViewTicks().tick_values(-4.0, 4.0)
    plain.set_yticks(major, linear_labels(major))
    np.testing.assert_array_equal(pixels(ax.figure), pixels(plain.figure))


def test_grid_follows_matplotlibs_setting_unless_asked() -> None:
    with plt.rc_context({"axes.grid": True, "grid.alpha": 0.5}):
        ax = new_axes(None, (6.0, 4.0))
        few_ticks(ax)
    grid = [line for line in scale_marks(ax)._axes["x"].artists() if line.get_alpha() == 0.5]
    assert len(grid) == 1
    ax = new_axes(None, (6.0, 4.0))
    few_ticks(ax)
    assert all(axis.lines()[2] is None for axis in scale_marks(ax)._axes.values())


def test_marks_never_drawn_make_no_lines_and_drawn_ones_keep_the_settings_they_were_made_with() -> None:
    with plt.rc_context({"xtick.major.size": 9.0, "axes.grid": True}):
        ax = new_axes(None, (6.0, 4.0))
        ax.set_xlim(-4.0, 4.0)
        few_ticks(ax)
    marks = scale_marks(ax)
    assert all(axis._lines is None for axis in marks._axes.values())   # a figure never drawn
    png(ax.figure)
    ticks, _, grid = marks._axes["x"].lines()
    assert ticks.get_markersize() == 9.0 and grid is not None
    assert list(ticks.get_xdata()) == [-4.0, -2.0, 0.0, 2.0, 4.0]

def test_tight_bounding_box_keeps_the_tick_labels() -> None:
    ax = new_axes(None, (6.0, 4.0))
    ax.set_ylim(-12345.0, 12345.0)
    few_ticks(ax)
    figure = ax.figure
    renderer = FigureCanvasAgg(figure).get_renderer()
    figure.draw(renderer)
    tight = figure.get_tightbbox(renderer)
    labels = [text.get_window_extent(renderer) for text in scale_marks(ax).labels("y")]
    assert labels and all(tight.x0 * figure.dpi <= box.x0 + 1 for box in labels)


def test_shared_axes_each_draw_their_marks() -> None:
    # damping_plot's two panels share |k|; both show its ticks
    handle = damping_plot(damping_sweep(root_locus_map(LECTURE_A0, +1)))
    for ax in (handle.damping_axes, handle.frequency_axes):
        assert len(scale_marks(ax).labels("x")) >= 2


def test_marks_are_one_artist_per_axes_and_no_ticks_of_matplotlib() -> None:
    handle = root_locus_plot(LECTURE_A0)
    png(handle.figure)
    for ax in (handle.axes, handle.inset):
        assert sum(isinstance(child, ScaleMarks) for child in ax.get_children()) == 1
        assert len(ax.xaxis.get_major_locator()()) == 0


def test_a_second_locus_on_the_same_axes_keeps_one_set_of_marks() -> None:
    once = root_locus_plot(LECTURE_A0, slow_mode_inset=False)
    twice = root_locus_plot(LECTURE_A0, slow_mode_inset=False)
    png(twice.figure)
    root_locus_plot(LECTURE_A0, ax=twice.axes, slow_mode_inset=False)
    assert sum(isinstance(child, ScaleMarks) for child in twice.axes.get_children()) == 1
    assert twice.axes.xaxis.labelpad == once.axes.xaxis.labelpad == LABELPAD
    png(once.figure)
    png(twice.figure)
    assert twice.axes.yaxis.labelpad == once.axes.yaxis.labelpad


def test_tick_styling_applies_once_an_axis_has_ticks_of_its_own() -> None:
    # as root_locus_plot's notes say: Axes.grid and Axes.tick_params do not reach the marks,
    # and an axis given its own ticks is styled by matplotlib again
    with plt.rc_context({"axes.grid": True}):
        handle = root_locus_plot(LECTURE_A0, slow_mode_inset=False)
    before = pixels(handle.figure)
    handle.axes.grid(False)
    handle.axes.tick_params(labelsize=14)
    np.testing.assert_array_equal(pixels(handle.figure), before)
    handle.axes.set_xticks([-2.0, -1.0, 0.0])
    handle.axes.set_yticks([-2.0, 0.0, 2.0])
    plain = pixels(handle.figure)
    handle.axes.grid(True)
    gridded = pixels(handle.figure)
    handle.axes.tick_params(labelsize=6)
    assert (plain != gridded).any() and (gridded != pixels(handle.figure)).any()


def given_ticks(ours_too: bool, grid: bool) -> Figure:
    """Log and linear axes with ticks at given places, as ``tick_marks`` or matplotlib draw them."""
    figure = Figure(figsize=(9.0, 3.5))
    figure.subplots_adjust(left=0.08, right=0.98, bottom=0.15, top=0.9, wspace=0.35)
    log, linear = figure.subplots(1, 2)
    log.set(xscale="log", yscale="log", xlim=(40.0, 450.0), ylim=(0.03, 0.3))
    linear.set(xlim=(-0.3, 2.3), ylim=(4.0, 45.0))
    x, x_labels = [50, 100, 200, 400], ["50", "100", "200", "400"]
    y, y_labels = [0.035, 0.07, 0.14, 0.28], ["0.035", "0.07", "0.14", "0.28"]
    if ours_too:   # a place outside the view is left out (matplotlib would widen the view)
        tick_marks(log, x=[*x, 800], x_labels=[*x_labels, "800"], y=y, y_labels=y_labels,
                   grid=grid)
        tick_marks(linear, x=[0.0, 0.5, 1.0, 1.5, 2.0], y=[10, 20, 30, 40], grid=grid)
    else:
        log.set_xticks(x, x_labels)
        log.set_yticks(y, y_labels)
        log.minorticks_off()
        linear.set_xticks([0.0, 0.5, 1.0, 1.5, 2.0])
        linear.set_yticks([10, 20, 30, 40])
        if grid:
            for ax in (log, linear):
                ax.grid(alpha=0.3)
    for ax in (log, linear):
        ax.set_xlabel("airspeed V_N (m/s)")
        ax.set_ylabel("ωₙ (rad/s)")
    return figure


@pytest.mark.parametrize("grid", [False, True])
def test_given_ticks_draw_the_pixels_matplotlibs_fixed_ticks_draw(grid: bool) -> None:
    np.testing.assert_array_equal(pixels(given_ticks(True, grid)), pixels(given_ticks(False, grid)))


def test_given_ticks_inside_the_view_only_and_labels_may_be_empty() -> None:
    ax = new_axes(None, (6.0, 4.0))
    ax.set(xscale="log", xlim=(0.1, 10.0))
    tick_marks(ax, x=[0.1, 1.0, 10.0, 100.0], x_labels=["", "", "", ""], y=[0.0, 1.0])
    marks = scale_marks(ax)
    assert marks.ticks("x").tolist() == [0.1, 1.0, 10.0]        # 100 is outside the view
    assert marks.labels("x") == []                               # ticks without labels
    ax.set_ylim(-0.5, 0.5)
    assert [text.get_text() for text in marks.labels("y")] == ["0"]
    tick_marks(ax)                                               # again: one set of marks, placed for the view
    assert sum(isinstance(child, ScaleMarks) for child in ax.get_children()) == 1
    assert scale_marks(ax).ticks("x").tolist() == [0.1, 1.0, 10.0]


@pytest.mark.parametrize("kwargs, words", [
    ({"x_labels": ["1"]}, "x_labels given without x"),
    ({"y": [1.0, 2.0], "y_labels": ["1"]}, "1 y_labels for 2 places"),
    ({"x": [1.0, float("nan")]}, "nan, which is not finite"),
    ({"y": ["one"]}, "the string 'one'"),
    ({"y": ["0.5", "1"]}, "strings are never parsed"),
    ({"x": [[1.0, 2.0], [3.0, 4.0]]}, "shape \\(2, 2\\)"),
    ({"y": 2.0}, "pass a list"),
])
def test_tick_marks_rejects_labels_and_places_that_do_not_fit(kwargs: dict, words: str) -> None:
    ax = new_axes(None, (6.0, 4.0))
    with pytest.raises(TickMarksError, match=words):
        tick_marks(ax, **kwargs)


def test_tick_marks_names_what_is_not_an_axes() -> None:
    ax = new_axes(None, (6.0, 4.0))
    grid = np.array([[ax, ax]], dtype=object)
    with pytest.raises(TickMarksError, match=r"not ndarray \(for the array plt.subplots returns"):
        tick_marks(grid, x=[0.0, 1.0])
    with pytest.raises(TickMarksError, match="not Figure"):
        tick_marks(ax.figure, x=[0.0, 1.0])
    with pytest.raises(TickMarksError, match="no axes"):
        tick_marks(x=[0.0, 1.0])
    with pytest.raises(TickMarksError, match="not NoneType"):
        tick_marks(ax, None)
    assert scale_marks(ax) is None                       # nothing half-done on the good axes
