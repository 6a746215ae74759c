"""tick_marks on axes of categories, dates and tiny views; the options of the pictures read one
way each."""

from __future__ import annotations

import datetime
import warnings

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.dates import DateFormatter  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import rootlocus as rl  # noqa: E402
from rootlocus import OpenLoop, s  # noqa: E402
from rootlocus.closedloop import closed_loop_responses  # noqa: E402
from rootlocus.errors import (ArgumentTypeError, LocusRangeError, PlotOptionError,  # noqa: E402
                              TickMarksError)
from rootlocus.handling import DampingBand  # noqa: E402
from rootlocus.interactive import slider_state  # noqa: E402
from rootlocus.plot._common import scale_marks  # noqa: E402
from rootlocus.plot.slider import SliderFigure  # noqa: E402
from rootlocus.realaxis import real_axis_gain  # noqa: E402
from rootlocus.sweep import damping_sweep  # noqa: E402


@pytest.fixture(autouse=True)
def _warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def _labels(ax, which: str = "x") -> list[str]:
    ax.figure.canvas.draw()
    return [text.get_text() for text in scale_marks(ax).labels(which)]


# tick_marks: axes of matplotlib's units, views too narrow for three significant digits

DAYS = [datetime.date(2020, 1, day) for day in (1, 5, 20)]


@pytest.mark.parametrize("marks_first", [False, True])
@pytest.mark.parametrize("which", ["x", "y"])
def test_tick_marks_label_categories_by_name(marks_first, which) -> None:
    ax = Figure().subplots()
    if marks_first:
        rl.tick_marks(ax)
    names, values = ["low", "mid", "high"], [1.0, 2.0, 3.0]
    ax.plot(*((names, values) if which == "x" else (values, names)))
    if not marks_first:
        rl.tick_marks(ax)
    assert _labels(ax, which) == names


@pytest.mark.parametrize("marks_first", [False, True])
def test_tick_marks_label_dates_as_dates(marks_first) -> None:
    ax = Figure().subplots()
    if marks_first:
        rl.tick_marks(ax)
    ax.plot(DAYS, [1.0, 2.0, 3.0])
    if not marks_first:
        rl.tick_marks(ax)
    labels = _labels(ax)
    assert labels and all(label.startswith("2020-01") for label in labels)


def test_tick_marks_keep_a_date_formatter_set_on_the_axis() -> None:
    ax = Figure().subplots()
    ax.plot(DAYS, [1.0, 2.0, 3.0])
    ax.xaxis.set_major_formatter(DateFormatter("%d %b"))
    rl.tick_marks(ax, grid=True)
    labels = _labels(ax)
    assert labels and all(label.endswith(" Jan") for label in labels)


def test_tick_marks_name_the_categories_at_places_given() -> None:
    ax = Figure().subplots()
    ax.plot(["low", "mid", "high"], [1.0, 2.0, 3.0])
    rl.tick_marks(ax, x=[0, 2])
    assert _labels(ax) == ["low", "high"]


@pytest.mark.parametrize("low, width", [(1.0, 1e-13), (-1.0, 3e-15), (1e6, 3.0), (1e6, 1e-6),
                                        (123.456, 1e-9), (1e300, 1e288)])
def test_tick_marks_label_every_tick_of_a_narrow_view_differently(low, width) -> None:
    ax = Figure().subplots()
    ax.set_xlim(low, low + width)
    rl.tick_marks(ax)
    labels = _labels(ax)
    ticks = scale_marks(ax).ticks("x")
    assert len(labels) == ticks.size >= 2
    assert len(set(labels)) == len(labels)
    read = [float(label.replace("\N{MINUS SIGN}", "-")) for label in labels]
    step = float(np.min(np.diff(ticks)))
    assert np.all(np.abs(np.array(read) - ticks) < 0.5 * step)


@pytest.mark.parametrize("labels", [["$\\foo$", "b"], ["a", "$x^$"]])
def test_tick_marks_refuse_labels_matplotlib_cannot_typeset(labels) -> None:
    ax = Figure().subplots()
    with pytest.raises(PlotOptionError, match=r"x_labels\[\d\] is .*mathtext"):
        rl.tick_marks(ax, x=[0.0, 1.0], x_labels=labels)


# response_plot and SliderFigure read their options as the other pictures do

L3 = OpenLoop(num=1, den=s * (s + 1) * (s + 3))
RESPONSES = closed_loop_responses(L3, [1.0, 2.0], np.linspace(0.0, 2.0, 21))
NOT_TEXTS = [3, ["a"], b"label", object(), np.array(["a", "b"]), "$\\foo$", "$x^$"]


@pytest.mark.parametrize("ylabel", NOT_TEXTS)
def test_response_plot_refuses_a_ylabel_that_is_not_a_text(ylabel) -> None:
    with pytest.raises(PlotOptionError, match="^ylabel is "):
        rl.response_plot(RESPONSES, ylabel=ylabel)


@pytest.mark.parametrize("ylabel, shown", [(None, "free response y(t), y(0) = 1"),
                                           ("pitch rate q (rad/s)", "pitch rate q (rad/s)"),
                                           (np.str_("q"), "q"), ("", "")])
def test_response_plot_labels_its_axis_as_asked(ylabel, shown) -> None:
    handle = rl.response_plot(RESPONSES, ylabel=ylabel, grid=np.False_)
    assert handle.response_axes.get_ylabel() == shown


@pytest.mark.parametrize("state", [None, 2.0, "state", rl.root_locus_map(L3)])
def test_slider_figure_shows_only_a_slider_state(state) -> None:
    figure = SliderFigure(L3, 1, (0.1, 10.0), slider_state(L3, 2.0, np.linspace(0.0, 2.0, 21)))
    with pytest.raises(ArgumentTypeError, match="^SliderFigure.show takes a SliderState"):
        figure.show(state)


# what the earlier pictures still let through

@pytest.mark.parametrize("projection", ["polar", "3d"])
@pytest.mark.parametrize("options", [{}, {"x": [0.0, 1.0]}, {"y": [0.5]}])
def test_tick_marks_refuse_axes_that_are_not_rectilinear(projection, options) -> None:
    ax = Figure().add_subplot(projection=projection)
    with pytest.raises(TickMarksError, match=f"not {projection} Axes"):
        rl.tick_marks(ax, **options)


@pytest.mark.parametrize("labels", [np.array("a"), np.array(1.0), np.array([["a", "b"]])])
def test_tick_marks_refuse_labels_that_are_not_a_flat_list(labels) -> None:
    with pytest.raises(TickMarksError, match="^x_labels is .*pass a list of strings"):
        rl.tick_marks(Figure().subplots(), x=[1.0, 2.0], x_labels=labels)


@pytest.mark.parametrize("label", ["$\\foo$", "a$x^$b"])
def test_damping_pictures_refuse_a_band_label_matplotlib_cannot_typeset(label) -> None:
    band = DampingBand(0.5, 0.6, label)
    with pytest.raises(PlotOptionError, match="^the damping band's label is "):
        rl.damping_plot(damping_sweep(rl.root_locus_map(L3)), band=band)
    with pytest.raises(PlotOptionError, match="^the damping band's label is "):
        rl.damping_band(rl.root_locus_plot(L3, sign=1).axes, band)


@pytest.mark.parametrize("loop", [L3, OpenLoop(num=1, den=s), OpenLoop(num=s, den=s**2 + 2 * s + 2)])
@pytest.mark.parametrize("sigma", [[-1e308, 1e308], [-1.0, 1e307], [-2e306]])
def test_real_axis_gain_plot_refuses_a_curve_beyond_the_view(loop, sigma) -> None:
    with pytest.raises(LocusRangeError, match="too far from the origin"):
        rl.real_axis_gain_plot(real_axis_gain(loop, sigma=sigma))
