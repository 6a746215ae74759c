"""Tests of the gain slider without a browser: its callback, its figure, its widget."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import rootlocus as rl  # noqa: E402
from rootlocus import OpenLoop, s  # noqa: E402
from rootlocus.aircraft import example_flight_condition  # noqa: E402
from rootlocus.criterion import angle_construction  # noqa: E402
from rootlocus.errors import InvalidGainsError, LocusSignError  # noqa: E402
from rootlocus.interactive import gain_slider, slider_state  # noqa: E402

PITCH = rl.pitch_rate_loop().subs(example_flight_condition())
TIMES = np.linspace(0.0, 6.0, 121)


def xy(line) -> np.ndarray:
    return np.asarray(line.get_xdata(), float) + 1j * np.asarray(line.get_ydata(), float)


@pytest.mark.parametrize("gain", [-0.05, -0.4, -3.0])
def test_slider_state_is_the_closed_loop_at_that_gain(gain: float) -> None:
    state = slider_state(PITCH, gain, TIMES)
    expected = np.roots(np.polyadd(PITCH.den_array, gain * PITCH.num_array))
    np.testing.assert_allclose(np.sort_complex(state.roots), np.sort_complex(expected), rtol=1e-10)
    np.testing.assert_allclose(state.frequency, np.abs(state.roots))
    np.testing.assert_allclose(state.damping, -state.roots.real / np.abs(state.roots))
    assert state.response[0] == pytest.approx(1.0)
    for root in state.roots:
        assert abs(angle_construction(PITCH, root, -1).error) < 1e-6
    rows = state.table()
    assert all(row["imag"] >= 0 for row in rows) and len(rows) in (1, 2)


def test_static_slider_moves_the_drawn_roots_and_the_response() -> None:
    slider = gain_slider(PITCH, gains=(-0.01, -10.0), value=-0.1, times=TIMES, static=True)
    assert slider.widget is None and slider.sign == -1
    drawing = slider._drawing
    before_roots, before_response = xy(drawing.roots), np.array(drawing.response.get_ydata())
    state = slider.set_gain(-2.0)
    assert state is slider.state and state.gain == -2.0
    np.testing.assert_allclose(np.sort_complex(xy(drawing.roots)), np.sort_complex(state.roots))
    np.testing.assert_array_equal(drawing.response.get_ydata(), state.response)
    assert not np.allclose(np.sort_complex(before_roots), np.sort_complex(xy(drawing.roots)))
    assert not np.allclose(before_response, drawing.response.get_ydata())
    assert "k = -2" in drawing.readout.get_text()
    bundle = slider._repr_mimebundle_()
    assert bundle["image/png"].startswith(b"\x89PNG") and "GainSlider" in bundle["text/plain"]
    assert "application/vnd.jupyter.widget-view+json" not in bundle


def test_widget_slider_callback_updates_state_picture_and_table() -> None:
    pytest.importorskip("ipywidgets")
    slider = gain_slider(PITCH, gains=(-0.01, -10.0), value=-0.1, times=TIMES, static=False)
    assert slider.slider.value == pytest.approx(0.1)
    picture, table = slider._image.value, slider._table.value
    slider.slider.value = 2.0                      # what dragging the handle does
    assert slider.state.gain == pytest.approx(-2.0)
    assert slider._image.value != picture and slider._table.value != table
    assert "k = -2" in slider._table.value
    bundle = slider._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle and "image/png" in bundle


def test_widget_and_display_share_one_rendering_per_gain(monkeypatch) -> None:
    pytest.importorskip("ipywidgets")
    slider = gain_slider(PITCH, gains=(-0.01, -10.0), value=-0.1, times=TIMES, static=False)
    drawing = slider._drawing
    renders = []
    render = type(drawing).png
    monkeypatch.setattr(drawing, "png", lambda: renders.append(1) or render(drawing))
    first = slider._repr_mimebundle_()["image/png"]
    assert first == slider._image.value and renders == []      # drawn once, when the widget was built
    slider.set_gain(-2.0)
    assert len(renders) == 1
    second = slider._repr_mimebundle_()["image/png"]
    assert second == slider._image.value != first and len(renders) == 1
    assert second == render(drawing)                            # the picture of the figure as it is now


def test_default_range_spans_the_event_gains() -> None:
    slider = gain_slider(PITCH, sign=-1, static=True, times=TIMES)
    events = [abs(g) for g in rl.evans_rules(PITCH).event_gains(-1)]
    low, high = sorted(abs(g) for g in slider.gains)
    assert low == pytest.approx(max(events) / 100) and high == pytest.approx(max(events) * 100)
    assert slider.state.gain < 0


def test_bad_input_gets_a_clear_error() -> None:
    with pytest.raises(InvalidGainsError, match="one sign"):
        gain_slider(PITCH, gains=(-1.0, 1.0), static=True)
    with pytest.raises(InvalidGainsError, match="value="):
        gain_slider(PITCH, gains=(-0.1, -1.0), value=0.5, static=True)
    with pytest.raises(LocusSignError):
        gain_slider(PITCH, sign=0, static=True)
    slider = gain_slider(OpenLoop(num=1, den=s * (s + 2)), gains=(0.1, 10.0), static=True)
    with pytest.raises(InvalidGainsError, match="outside"):
        slider.set_gain(100.0)
    with pytest.raises(InvalidGainsError):
        slider_state(PITCH, "1", TIMES)
