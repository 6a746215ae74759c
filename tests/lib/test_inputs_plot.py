"""Bad arguments to the plots and the gain slider get a narrow error naming the argument; the
ranges and figures the library builds itself stay usable."""

from __future__ import annotations

import warnings
from fractions import Fraction

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import sympy  # noqa: E402
from matplotlib.backends.backend_pdf import FigureCanvasPdf  # noqa: E402
from matplotlib.backends.backend_ps import FigureCanvasPS  # noqa: E402
from matplotlib.backends.backend_svg import FigureCanvasSVG  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import rootlocus as rl  # noqa: E402
from rootlocus import OpenLoop, s  # noqa: E402
from rootlocus.errors import (  # noqa: E402
    ArgumentTypeError, InvalidGainsError, InvalidRootError,
    LocusRangeError, NotOpenLoopError, PlotOptionError, TickMarksError,
)
from rootlocus.handling import DampingBand, short_period_damping  # noqa: E402
from rootlocus.interactive import slider_state  # noqa: E402
from rootlocus.plot._common import png  # noqa: E402
from rootlocus.plot.slider import SliderFigure  # noqa: E402

L3 = OpenLoop(num=1, den=s * (s + 1) * (s + 3))
TIMES = np.linspace(0.0, 2.0, 21)


@pytest.fixture(autouse=True)
def _warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# gain_slider: its own default range, the initial gain and the range it is given

@pytest.mark.parametrize("openloop, options", [
    (OpenLoop.from_coeffs(num=[1e-200], den=[1.0, 3.0, 2.0]), {}),
    (OpenLoop.from_coeffs(num=[1e200], den=[1.0, 3.0, 2.0]), {}),
    (OpenLoop.from_coeffs(num=[1.0], den=[1.0, 1e300]), {"sign": -1}),
    (L3, {"gains": (1e200, 1e300)}),
    (L3, {"gains": (1e-200, 1e-300)}),
    (L3, {"gains": (-1e-320, -1.0)}),
])
def test_gain_slider_starts_at_the_middle_of_any_range_of_doubles(openloop, options) -> None:
    slider = rl.gain_slider(openloop, static=True, times=TIMES, **options)
    low, high = sorted(abs(g) for g in slider.gains)
    middle = np.exp((np.log(low) + np.log(high)) / 2)
    assert slider.state.gain == pytest.approx(np.copysign(middle, slider.gains[0]), rel=1e-9)


@pytest.mark.parametrize("gain", [np.int64(2), np.float32(2.0), Fraction(2), sympy.Integer(2),
                                  sympy.Float(2.0), 2, 2.0])
def test_gain_slider_takes_any_real_number_as_a_gain(gain) -> None:
    slider = rl.gain_slider(L3, gains=(0.01, 100), value=gain, static=True, times=TIMES)
    assert slider.state.gain == 2.0 and type(slider.state.gain) is float
    assert slider.set_gain(gain).gain == 2.0


@pytest.mark.parametrize("gain, message", [
    ("2", "string"), (True, "boolean"), (np.bool_(True), "boolean"), (2 + 1j, "not real"),
    (float("nan"), "not finite"), ([2.0], "real number"), (200.0, "outside"), (-2.0, "outside"),
    (0.0, "outside"),
])
def test_gain_slider_refuses_what_is_not_a_gain_within_its_range(gain, message) -> None:
    with pytest.raises(InvalidGainsError, match="value") as caught:
        rl.gain_slider(L3, gains=(0.01, 100), value=gain, static=True, times=TIMES)
    assert message in str(caught.value)
    slider = rl.gain_slider(L3, gains=(0.01, 100), static=True, times=TIMES)
    with pytest.raises(InvalidGainsError, match="the gain"):
        slider.set_gain(gain)


@pytest.mark.parametrize("gains", [("0.1", "10"), (b"1", b"10"), np.array([True, True]),
                                   (0.1, np.complex64(10 + 5j)), (0.1, 1.0, 10.0), (0.1,), 5,
                                   "0.1 10", {0.1, 10.0}])
def test_gain_slider_refuses_gains_that_are_not_two_real_numbers(gains) -> None:
    with pytest.raises(InvalidGainsError, match="gains"):
        rl.gain_slider(L3, gains=gains, static=True, times=TIMES)


# the axes a picture is drawn in

def _contour():
    a, b = sympy.symbols("a b")
    return rl.root_contour(s**2 + b * s + a, a, b, [1.0, 2.0])


def _band():
    from rootlocus.handling import short_period_damping
    return short_period_damping(1, "A")


PICTURES = {
    "root_locus_plot": lambda ax: rl.root_locus_plot(L3, ax, sign=1),
    "angle_criterion_plot": lambda ax: rl.angle_criterion_plot(
        rl.angle_construction(L3, -1 + 1j, 1), ax),
    "real_axis_rule_plot": lambda ax: rl.real_axis_rule_plot(rl.real_axis_rule(L3), ax),
    "real_axis_gain_plot": lambda ax: rl.real_axis_gain_plot(rl.real_axis_gain(L3), ax),
    "root_contour_plot": lambda ax: rl.root_contour_plot(_contour(), ax),
    "damping_band": lambda ax: rl.damping_band(ax, _band()),
}
EQUAL_SCALE = {"root_locus_plot", "angle_criterion_plot", "root_contour_plot"}


def _render(handle, ax) -> bytes:
    if isinstance(handle, tuple):
        return png(ax.figure)
    return handle._repr_png_()


def _polar():
    return Figure().add_subplot(projection="polar")


def _three_d():
    return Figure().add_subplot(projection="3d")


def _log_x():
    ax = Figure().add_subplot()
    ax.set_xscale("log")
    return ax


def _log_y():
    ax = Figure().add_subplot()
    ax.set_yscale("log")
    return ax


def _removed():
    ax = Figure().add_subplot()
    ax.remove()
    return ax


@pytest.mark.parametrize("picture", PICTURES)
@pytest.mark.parametrize("make_axes, message", [
    (_polar, "rectilinear"), (_three_d, "rectilinear"), (_log_x, "linear"), (_log_y, "linear"),
    (_removed, "removed"),
])
def test_pictures_refuse_axes_they_cannot_draw_in(picture, make_axes, message) -> None:
    with pytest.raises(ArgumentTypeError, match=message):
        _render(PICTURES[picture](make_axes()), None)


@pytest.mark.parametrize("picture", sorted(EQUAL_SCALE))
def test_equal_scale_pictures_refuse_twinned_axes(picture) -> None:
    with pytest.raises(ArgumentTypeError, match="twinned"):
        PICTURES[picture](Figure().add_subplot().twinx())


@pytest.mark.parametrize("picture", sorted(set(PICTURES) - EQUAL_SCALE))
def test_other_pictures_draw_on_twinned_axes(picture) -> None:
    ax = Figure().add_subplot().twinx()
    assert _render(PICTURES[picture](ax), ax)[1:4] == b"PNG"


@pytest.mark.parametrize("picture", PICTURES)
def test_pictures_draw_in_a_subfigure(picture) -> None:
    figure = Figure(figsize=(10, 4))
    ax = figure.subfigures(1, 2)[1].add_subplot()
    handle = PICTURES[picture](ax)
    data = _render(handle, ax) if not isinstance(handle, tuple) else png(figure)
    assert int.from_bytes(data[16:20], "big") == 1000
    if not isinstance(handle, tuple):
        assert handle.figure is figure


@pytest.mark.parametrize("canvas", [FigureCanvasSVG, FigureCanvasPdf, FigureCanvasPS])
def test_a_figure_keeps_its_own_canvas_when_shown_as_png(canvas) -> None:
    figure = Figure()
    own = canvas(figure)
    handle = rl.root_locus_plot(L3, figure.add_subplot(), sign=1)
    first = handle._repr_png_()
    assert figure.canvas is own and handle._repr_png_() == first
    assert handle.figure.canvas is own


# damping_plot and damping_band


SWEEP = rl.damping_sweep(rl.root_locus_map(L3))


@pytest.mark.parametrize("band", [rl.root_locus_map(L3), 0, "abc", 1j, (0.3, 0.8)])
def test_damping_plot_refuses_a_band_that_is_not_a_damping_band(band) -> None:
    with pytest.raises(ArgumentTypeError, match="DampingBand"):
        rl.damping_plot(SWEEP, band=band)


@pytest.mark.parametrize("band", [DampingBand(0, sympy.oo, "any"),
                                  DampingBand(Fraction(1, 3), Fraction(1, 2), "thirds"),
                                  DampingBand(sympy.Rational(1, 3), sympy.Integer(2), "exact")])
def test_damping_pictures_take_a_band_of_any_real_bounds(band) -> None:
    handle = rl.damping_plot(SWEEP, band=band)
    assert handle._repr_png_()[1:4] == b"PNG"
    locus = rl.root_locus_plot(L3, sign=1)
    sectors = rl.damping_band(locus.axes, band)
    assert all(np.isfinite(sector.get_xy()).all() for sector in sectors)
    locus._repr_png_()


@pytest.mark.parametrize("marks", [5, ["1"], np.zeros((2, 2)), [1j, 2.0], [float("nan")],
                                   np.array([True, False])])
def test_damping_plot_refuses_marks_that_are_not_gains(marks) -> None:
    with pytest.raises(InvalidGainsError, match="marks"):
        rl.damping_plot(SWEEP, marks=marks)


@pytest.mark.parametrize("mark", [1e308, -1e300, 1e-300])
def test_a_mark_outside_the_view_leaves_it(mark) -> None:
    plain = rl.damping_plot(SWEEP)
    marked = rl.damping_plot(SWEEP, marks=[mark, 2.0])
    marked._repr_png_()
    assert marked.damping_axes.get_xlim() == plain.damping_axes.get_xlim()


@pytest.mark.parametrize("gains", [[1e-300, 1e300], [1e-300, 1.0], [1.0, 1e300]])
def test_damping_plot_log_axis_over_any_range_of_doubles(gains) -> None:
    handle = rl.damping_plot(rl.damping_sweep(rl.root_locus_map(L3, gains=gains)))
    handle._repr_png_()
    low, high = handle.damping_axes.get_xlim()
    assert handle.damping_axes.get_xscale() == "log" and 0 < low <= min(gains) <= max(gains) <= high


def test_damping_plot_log_axis_needs_a_nonzero_gain() -> None:
    sweep = rl.damping_sweep(rl.root_locus_map(L3, gains=[0]))
    with pytest.raises(InvalidGainsError, match="log_gain"):
        rl.damping_plot(sweep, log_gain=True)
    rl.damping_plot(sweep)._repr_png_()


@pytest.mark.parametrize("radius", ["5", -1, 0, float("nan"), float("inf"), True,
                                    np.array([1, 2]), None.__class__])
def test_damping_band_refuses_a_radius_that_is_not_a_positive_number(radius) -> None:
    locus = rl.root_locus_plot(L3, sign=1)
    with pytest.raises(PlotOptionError, match="radius"):
        rl.damping_band(locus.axes, short_period_damping(1, "A"), radius=radius)


@pytest.mark.parametrize("radius", [Fraction(3), sympy.Integer(3), np.float32(3.0), 3])
def test_damping_band_takes_any_positive_radius(radius) -> None:
    locus = rl.root_locus_plot(L3, sign=1)
    (sector,) = rl.damping_band(locus.axes, short_period_damping(1, "A"), radius=radius)
    assert np.abs(sector.get_xy()).max() == pytest.approx(3.0)
    locus._repr_png_()


@pytest.mark.parametrize("color", ["notacolor", "#12", 5, None])
def test_damping_band_refuses_what_is_not_a_colour(color) -> None:
    locus = rl.root_locus_plot(L3, sign=1)
    with pytest.raises(PlotOptionError, match="color"):
        rl.damping_band(locus.axes, short_period_damping(1, "A"), color=color)


def test_damping_band_default_radius_on_the_widest_view_is_finite() -> None:
    ax = Figure().add_subplot()
    ax.set_xlim(-1e308, 1e308)
    ax.set_ylim(-1e308, 1e308)
    (sector,) = rl.damping_band(ax, short_period_damping(1, "A"))
    assert np.isfinite(sector.get_xy()).all() and np.abs(sector.get_xy()).max() > 1e307


# points a view must show: root_contour_plot(view=...), root_locus_plot(include=...)



@pytest.mark.parametrize("view", [2, [[1, 2], [3, 4]], [""], {1}, ["5", 1.0], [float("nan")],
                                  np.array([True, False]), "1 2"])
def test_contour_view_refuses_what_is_not_a_list_of_points(view) -> None:
    with pytest.raises(InvalidRootError, match="view"):
        rl.root_contour_plot(_contour(), view=view)


@pytest.mark.parametrize("view", [[1e308, -1e308], [1e308], [1e307j]])
def test_contour_view_refuses_points_beyond_any_drawable_view(view) -> None:
    with pytest.raises(LocusRangeError, match="view"):
        rl.root_contour_plot(_contour(), view=view)


@pytest.mark.parametrize("view", [np.array([1.0, 2.0]), [-3 + 2j], (), np.array([]), [1e6]])
def test_contour_view_takes_any_list_of_points(view) -> None:
    handle = rl.root_contour_plot(_contour(), view=view)
    handle._repr_png_()
    x0, x1 = handle.axes.get_xlim()
    assert all(x0 <= complex(point).real <= x1 for point in view)


@pytest.mark.parametrize("include", [[1e308], [-1e307], [2e306j]])
def test_locus_include_refuses_points_beyond_any_drawable_view(include) -> None:
    with pytest.raises(LocusRangeError, match="include"):
        rl.root_locus_plot(L3, include=include)


# flags and texts of the pictures

FLAGS = [
    ("legend", lambda bad: rl.root_locus_plot(L3, sign=1, legend=bad)),
    ("grid", lambda bad: rl.root_locus_plot(L3, sign=1, grid=bad)),
    ("slow_mode_inset", lambda bad: rl.root_locus_plot(L3, sign=1, slow_mode_inset=bad)),
    ("show_locus", lambda bad: rl.angle_criterion_plot(rl.angle_construction(L3, -1 + 1j, 1),
                                                       show_locus=bad)),
    ("log_gain", lambda bad: rl.damping_plot(SWEEP, log_gain=bad)),
    ("legend", lambda bad: rl.root_contour_plot(_contour(), legend=bad)),
    ("grid", lambda bad: rl.tick_marks(Figure().add_subplot(), grid=bad)),
]


@pytest.mark.parametrize("name, draw", FLAGS)
@pytest.mark.parametrize("bad", ["no", "", np.array([True, False]), 1, 0.0, [True]])
def test_flags_refuse_what_is_not_a_bool(name, draw, bad) -> None:
    with pytest.raises(PlotOptionError, match=name):
        draw(bad)


@pytest.mark.parametrize("name, draw", FLAGS)
@pytest.mark.parametrize("good", [np.True_, False])
def test_flags_take_bools_and_numpy_bools(name, draw, good) -> None:
    handle = draw(good)
    assert handle is None or handle._repr_png_()[1:4] == b"PNG"


@pytest.mark.parametrize("title, message", [(5, "str"), (["a"], "str"), (b"a", "str"),
                                            ("$\\alpha_$", "mathtext"), ("$x^$", "mathtext")])
def test_titles_refuse_what_is_not_a_text_matplotlib_can_set(title, message) -> None:
    with pytest.raises(PlotOptionError, match=message):
        rl.root_locus_plot(L3, sign=1, title=title)


@pytest.mark.parametrize("title", ["cost $5", "$\\alpha$ and $\\zeta$", None, "a \\$ b"])
def test_titles_take_any_text_matplotlib_can_set(title) -> None:
    rl.root_locus_plot(L3, sign=1, title=title)._repr_png_()


@pytest.mark.parametrize("sigma", [[-0.5], [0.0], [-1e300]])
def test_real_axis_gain_plot_of_one_sigma_shows_it_in_a_view_of_its_own(sigma) -> None:
    handle = rl.real_axis_gain_plot(rl.real_axis_gain(L3, sigma=sigma))
    handle._repr_png_()
    left, right = handle.axes.get_xlim()
    assert left < sigma[0] < right


# the slider's figure, built directly



@pytest.mark.parametrize("arguments, error", [
    (("1/s", 1, (0.1, 10.0)), NotOpenLoopError),
    ((L3, 1, (0.1,)), InvalidGainsError),
    ((L3, 1, None), InvalidGainsError),
    ((L3, 1, ("0.1", "10")), InvalidGainsError),
    ((L3, 1, (0.1, 1.0, 10.0)), InvalidGainsError),
])
def test_slider_figure_refuses_what_is_not_a_loop_and_its_range(arguments, error) -> None:
    with pytest.raises(error):
        SliderFigure(*arguments, slider_state(L3, 2.0, TIMES))


def test_slider_figure_refuses_a_state_that_is_not_a_slider_state() -> None:
    with pytest.raises(ArgumentTypeError, match="SliderState"):
        SliderFigure(L3, 1, (0.1, 10.0), None)


# tick_marks' places and labels



@pytest.mark.parametrize("x, x_labels", [
    ([1.0, 2.0], 5), ([1.0, 2.0], "ab"), ([1.0, 2.0], iter(["a", "b"])), ([1.0, 2.0], ["a", 2]),
    ([1.0, 1.0], ["a", "b"]), ([1.0, 1.0], None),
])
def test_tick_marks_refuses_labels_that_are_not_one_string_a_place(x, x_labels) -> None:
    with pytest.raises(TickMarksError, match="x"):
        rl.tick_marks(Figure().add_subplot(), x=x, x_labels=x_labels)


@pytest.mark.parametrize("labels", [["a", "b"], ("a", ""), np.array(["a", "b"])])
def test_tick_marks_takes_a_list_of_strings(labels) -> None:
    ax = Figure().add_subplot()
    ax.set_xlim(0, 3)
    rl.tick_marks(ax, x=[1.0, 2.0], x_labels=labels)
    png(ax.figure)
