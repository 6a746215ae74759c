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
from rootlocus.plot._common import scale_marks  # noqa: E402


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
