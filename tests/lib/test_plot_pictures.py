"""Tests of the construction and design pictures: what they draw is the data they were given,
and that data agrees with Evans' rules, finite differences and independent solvers."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import sympy  # noqa: E402
from scipy import signal  # noqa: E402

import rootlocus as rl  # noqa: E402
from rootlocus import OpenLoop, root_locus_map, s  # noqa: E402
from rootlocus.aircraft import M_alpha, M_q, example_flight_condition, short_period_matrix  # noqa: E402
from rootlocus.closedloop import closed_loop_responses  # noqa: E402
from rootlocus.contour import root_contour  # noqa: E402
from rootlocus.criterion import angle_construction  # noqa: E402
from rootlocus.errors import (  # noqa: E402
    InvalidGainsError,
    InvalidParameterError,
    InvalidRootError,
    InvalidTimesError,
    LocusSignError,
    RequirementError,
    UndefinedGainError,
)
from rootlocus.evans import evans_rules  # noqa: E402
from rootlocus.handling import DampingBand, short_period_damping  # noqa: E402
from rootlocus.plot import (  # noqa: E402
    angle_criterion_plot,
    damping_band,
    damping_plot,
    real_axis_gain_plot,
    real_axis_rule_plot,
    response_plot,
    root_contour_plot,
    root_locus_plot,
)
from rootlocus.plot._common import scale_marks  # noqa: E402
from rootlocus.realaxis import real_axis_gain, real_axis_rule  # noqa: E402
from rootlocus.sensitivity import root_sensitivity  # noqa: E402
from rootlocus.sweep import damping_sweep  # noqa: E402

LOOPS = [
    OpenLoop(num=s + 3, den=s * (s + 1) * (s + 5)),
    OpenLoop.from_coeffs(num=[1.0], den=[1.0, 2.57, 9.68, 0.202, 0.0]),
    OpenLoop.from_coeffs(num=[1.0, 0.0], den=[1.0, 2.57, 9.68, 0.0, 0.145]),
    OpenLoop(num=-(s + 1), den=s**2 + 2 * s + 5),        # negative leading coefficient
    OpenLoop(num=(s + 1) * (s + 3), den=s * (s + 2)),     # deg n = deg d
]
PITCH = rl.pitch_rate_loop().subs(example_flight_condition())


@pytest.fixture(autouse=True)
def no_pyplot_figures():
    before = set(plt.get_fignums())
    yield
    assert set(plt.get_fignums()) == before, "a pyplot figure was left open"


def xy(line) -> np.ndarray:
    return np.asarray(line.get_xdata(), float) + 1j * np.asarray(line.get_ydata(), float)


# --------------------------------------------------------------------------- angle criterion
@pytest.mark.parametrize("loop", LOOPS)
@pytest.mark.parametrize("point", [-0.7 + 0.9j, -2.5 + 0.3j, 0.4 + 1.7j, -4.2 - 0.6j])
def test_angle_sum_is_the_phase_error_of_evans_rules(loop: OpenLoop, point: complex) -> None:
    for sign in (+1, -1):
        construction = angle_construction(loop, point, sign)
        expected = math.degrees(evans_rules(loop).phase_error(point, sign))
        assert construction.error == pytest.approx(expected, abs=1e-9) or \
            abs(abs(construction.error) - 180) < 1e-9 and abs(abs(expected) - 180) < 1e-9
        assert construction.gain == pytest.approx(complex(evans_rules(loop).gain_at(point)))


@pytest.mark.parametrize("loop", LOOPS)
def test_points_of_the_traced_locus_satisfy_the_construction(loop: OpenLoop) -> None:
    for sign in (+1, -1):
        data = root_locus_map(loop, sign)
        rows = np.linspace(1, len(data.gains) - 2, 7).astype(int)
        for row in rows:
            for root in data.roots[row]:
                if not np.isfinite(root) or np.min(np.abs(np.concatenate(
                        [data.poles, data.zeros]) - root)) < 1e-3:
                    continue
                construction = angle_construction(loop, root, sign)
                assert abs(construction.error) < 1e-4, (sign, row, root)
                assert construction.gain.real == pytest.approx(data.gains[row], rel=1e-6)


def test_drawn_vectors_run_from_each_pole_and_zero_to_the_point() -> None:
    loop = LOOPS[0]
    construction = angle_construction(loop, -2 + 1.5j)
    handle = angle_criterion_plot(construction)
    assert len(handle.vectors) == len(construction.vectors) == 4
    for vector, line, label in zip(construction.vectors, handle.vectors, handle.labels):
        drawn = xy(line)
        assert drawn[0] == pytest.approx(vector.origin) and drawn[1] == pytest.approx(-2 + 1.5j)
        assert math.degrees(np.angle(drawn[1] - drawn[0])) == pytest.approx(vector.angle)
        assert label.get_text().endswith(f"{vector.angle:.1f} deg")
    assert {v.kind for v in construction.vectors} == {"pole", "zero"}
    assert xy(handle.point)[0] == -2 + 1.5j
    assert "off by" in handle.summary.get_text()
    on = angle_criterion_plot(angle_construction(OpenLoop(num=1, den=s * (s + 2)), -1 + 3j))
    assert "on the locus, K = 10" in on.summary.get_text()
    negative = angle_criterion_plot(angle_construction(OpenLoop(num=1, den=s * (s + 2)), 1.0, -1))
    assert "target 0 deg (k < 0): on the locus" in negative.summary.get_text()


def test_angle_construction_rejects_bad_input() -> None:
    loop = LOOPS[0]
    with pytest.raises(UndefinedGainError, match="is the pole"):
        angle_construction(loop, -1.0)
    with pytest.raises(LocusSignError):
        angle_construction(loop, 1j, 0)
    with pytest.raises(InvalidRootError):
        angle_construction(loop, float("nan"))
    with pytest.raises(InvalidRootError):
        angle_construction(loop, "1j")


# --------------------------------------------------------------------------- real axis
@pytest.mark.parametrize("loop", LOOPS)
def test_real_axis_rule_agrees_with_evans_segments_and_the_gain(loop: OpenLoop) -> None:
    rule = real_axis_rule(loop)
    rules = evans_rules(loop)
    for sign in (+1, -1):
        ours = [(i.start, i.end) for i in rule.intervals if i.sign == sign]
        merged: list[list[float]] = []
        for start, end in ours:
            if merged and merged[-1][1] == start:
                merged[-1][1] = end
            else:
                merged.append([start, end])
        theirs = [[float(i.start), float(i.end)] for i in rules.real_axis_segments(sign)]
        assert np.allclose(merged, theirs, rtol=1e-6) if theirs else not merged
    for interval in rule.intervals:
        middle = (0.5 * (interval.start + interval.end) if np.isfinite(interval.start + interval.end)
                  else (interval.end - 1.0 if np.isfinite(interval.end) else interval.start + 1.0))
        gain = -np.polyval(loop.den_array, middle) / np.polyval(loop.num_array, middle)
        assert np.sign(gain) == interval.sign
        parity = interval.count_right % 2 == 1
        assert (interval.sign == rule.leading_sign) == parity


@pytest.mark.parametrize("loop", LOOPS)
def test_real_axis_rule_holds_every_pole_and_zero_and_its_picture_marks_them(loop: OpenLoop) -> None:
    rule = real_axis_rule(loop)
    for held, coefficients, real in ((rule.poles, loop.den_array, rule.real_poles),
                                     (rule.zeros, loop.num_array, rule.real_zeros)):
        np.testing.assert_allclose(np.sort_complex(np.array(held)),
                                   np.sort_complex(np.roots(coefficients)), atol=1e-9)
        assert sorted(r.real for r in held if abs(r.imag) <= 1e-7 * max(1.0, abs(r))) == list(real)
    handle = real_axis_rule_plot(rule)
    marked = [complex(x, y) for line in handle.axes.lines if line.get_marker() in ("x", "o")
              for x, y in zip(line.get_xdata(), line.get_ydata())]
    assert sorted(marked, key=lambda z: (z.real, z.imag)) == \
        sorted([*rule.poles, *rule.zeros], key=lambda z: (z.real, z.imag))


def test_real_axis_rule_plot_draws_each_interval_in_its_locus_colour() -> None:
    rule = real_axis_rule(LOOPS[0])
    handle = real_axis_rule_plot(rule)
    assert len(handle.bands) == len(rule.intervals) == 5
    left, right = handle.axes.get_xlim()
    for interval, band, label in zip(rule.intervals, handle.bands, handle.labels):
        x = np.asarray(band.get_xdata(), float)
        assert x[0] == pytest.approx(max(interval.start, left))
        assert x[1] == pytest.approx(min(interval.end, right))
        assert band.get_color() == ("tab:blue" if interval.sign > 0 else "tab:orange")
        assert label.get_text().startswith(f"{interval.count_right} right")


@pytest.mark.parametrize("loop", LOOPS[:4])
def test_breakaway_points_are_the_extrema_of_the_real_axis_gain(loop: OpenLoop) -> None:
    curve = real_axis_gain(loop)
    with np.errstate(divide="ignore", invalid="ignore"):
        expected = -np.polyval(loop.den_array, curve.sigma) / np.polyval(loop.num_array, curve.sigma)
    finite = np.isfinite(curve.gain)
    np.testing.assert_allclose(curve.gain[finite], expected[finite], rtol=1e-12)
    real_points = [p for p in evans_rules(loop).breakaway_points if complex(p.s).imag == 0]
    assert len(curve.breakaways) == len(real_points) >= 1
    for point in curve.breakaways:
        h = 1e-5 * max(1.0, abs(point.sigma))
        k = lambda x: -np.polyval(loop.den_array, x) / np.polyval(loop.num_array, x)  # noqa: E731
        assert (k(point.sigma + h) - k(point.sigma - h)) / (2 * h) == pytest.approx(0, abs=1e-6)
        second = k(point.sigma + h) + k(point.sigma - h) - 2 * k(point.sigma)
        assert second != 0 and point.gain == pytest.approx(k(point.sigma))
        assert point.sigma in curve.sigma
    handle = real_axis_gain_plot(curve)
    np.testing.assert_array_equal(handle.line.get_xdata(), curve.sigma)
    np.testing.assert_array_equal(handle.line.get_ydata(), curve.gain)
    assert xy(handle.breakaways).tolist() == [complex(b.sigma, b.gain) for b in curve.breakaways]


def test_real_axis_gain_rejects_bad_samples() -> None:
    with pytest.raises(InvalidGainsError, match="increasing"):
        real_axis_gain(LOOPS[0], [1.0, 0.0])
    with pytest.raises(InvalidGainsError):
        real_axis_gain(LOOPS[0], [])


# --------------------------------------------------------------------------- damping, bands
def test_damping_plot_lines_are_zeta_and_omega_of_the_locus() -> None:
    data = root_locus_map(PITCH, -1)
    sweep = damping_sweep(data)
    band = short_period_damping(1, "C")
    handle = damping_plot(sweep, band=band, marks=(-0.3,))
    roots = data.roots
    for column, zeta_line, omega_line in zip(handle.branches, handle.damping_lines,
                                             handle.frequency_lines):
        np.testing.assert_array_equal(zeta_line.get_xdata(), np.abs(data.gains))
        upper = roots[:, column].imag >= 0
        zeta = np.asarray(zeta_line.get_ydata(), float)
        np.testing.assert_allclose(zeta[upper], (-roots[upper, column].real
                                                 / np.abs(roots[upper, column])), rtol=1e-12)
        assert np.all(np.isnan(zeta[~upper]))
        np.testing.assert_allclose(np.asarray(omega_line.get_ydata(), float)[upper],
                                   np.abs(roots[upper, column]), rtol=1e-12)
    # the short-period pair is drawn once while complex; past the break-in both roots are real
    # and both branches are kept (the lower one shows only its real part)
    assert handle.branches == (0, 1)
    assert np.isnan(np.asarray(handle.damping_lines[0].get_ydata(), float)).any() \
        != np.isnan(np.asarray(handle.damping_lines[1].get_ydata(), float)).any()
    (low, high) = handle.band.get_y(), handle.band.get_y() + handle.band.get_height()
    assert (low, high) == pytest.approx((0.35, 1.05))


def test_damping_band_sectors_hold_exactly_the_damping_ratios_of_the_band() -> None:
    handle = root_locus_plot(PITCH, sign=-1)
    for band in (short_period_damping(1, "A"), DampingBand(0.3, 0.8, "test")):
        sectors = damping_band(handle.axes, band, radius=20.0)
        assert len(sectors) == (1 if band.zeta_max >= 1 else 2)
        for sector in sectors:
            vertices = sector.get_xy()
            points = vertices[:, 0] + 1j * vertices[:, 1]
            points = points[np.abs(points) > 1e-9]
            zeta = -points.real / np.abs(points)
            assert zeta.min() == pytest.approx(band.zeta_min)
            assert zeta.max() == pytest.approx(min(band.zeta_max, 1.0))
            assert np.abs(points) == pytest.approx(20.0)


def test_handling_qualities_bands() -> None:
    assert (short_period_damping(1, "A").zeta_min, short_period_damping(1, "A").zeta_max) == (0.35, 1.30)
    assert short_period_damping(1, "C") .zeta_min == 0.35
    assert short_period_damping(1, "B").zeta_max == 2.0
    assert short_period_damping(3, "B").zeta_max == math.inf
    assert short_period_damping(1, "A").contains(0.7) and not short_period_damping(1, "A").contains(1.4)
    with pytest.raises(RequirementError, match="level 4"):
        short_period_damping(4, "A")
    with pytest.raises(RequirementError):
        short_period_damping(True, "A")
    with pytest.raises(RequirementError, match="zeta_min < zeta_max"):
        DampingBand(0.8, 0.3, "backwards")


# --------------------------------------------------------------------------- responses
def test_free_and_step_responses_agree_with_scipy() -> None:
    times = np.linspace(0.0, 8.0, 801)
    loop = LOOPS[0]
    responses = closed_loop_responses(loop, [0.5, 4.0], times)
    step = closed_loop_responses(loop, [0.5, 4.0], times, kind="step")
    for row, gain in enumerate(responses.gains):
        closed = np.polyadd(loop.den_array, gain * loop.num_array)
        np.testing.assert_allclose(np.sort_complex(responses.roots[row]),
                                   np.sort_complex(np.roots(closed)), rtol=1e-9)
        _, free = signal.impulse((closed[:-1], closed), T=times)
        np.testing.assert_allclose(responses.outputs[row], free, atol=1e-6)
        _, y = signal.step((gain * loop.num_array, closed), T=times)
        np.testing.assert_allclose(step.outputs[row], y, atol=1e-6)
        assert responses.outputs[row][0] == pytest.approx(1.0)
    # the step response settles at k n(0) / (d(0) + k n(0))
    long = closed_loop_responses(loop, [4.0], np.linspace(0, 60, 61), kind="step")
    assert long.outputs[0][-1] == pytest.approx(12.0 / 12.0, rel=1e-6)


def test_response_plot_marks_the_roots_of_each_gain_on_the_locus() -> None:
    times = np.linspace(0.0, 6.0, 301)
    responses = closed_loop_responses(PITCH, [-0.1, -0.5, -2.0], times)
    handle = response_plot(responses)
    assert len(handle.markers) == len(handle.lines) == 3
    for row, (marker, line) in enumerate(zip(handle.markers, handle.lines)):
        np.testing.assert_allclose(np.sort_complex(xy(marker)), np.sort_complex(responses.roots[row]))
        np.testing.assert_array_equal(line.get_ydata(), responses.outputs[row])
        assert marker.get_color() == line.get_color()
        assert marker.axes is handle.locus.axes and line.axes is handle.response_axes
        # every marked root is on the drawn locus: the angle criterion of the k < 0 locus holds
        for root in responses.roots[row]:
            assert abs(angle_construction(PITCH, root, -1).error) < 1e-6
    assert sorted(handle.locus.lines) == [-1]


def test_responses_reject_bad_input() -> None:
    with pytest.raises(InvalidTimesError):
        closed_loop_responses(LOOPS[0], [1.0], [0.0])
    with pytest.raises(InvalidTimesError):
        closed_loop_responses(LOOPS[0], [1.0], [0.0, 2.0, 1.0])
    with pytest.raises(InvalidGainsError):
        closed_loop_responses(LOOPS[0], [], [0.0, 1.0])
    with pytest.raises(InvalidGainsError, match="leading coefficient"):
        closed_loop_responses(LOOPS[4], [-1.0], [0.0, 1.0])
    with pytest.raises(ValueError, match="kind"):
        closed_loop_responses(LOOPS[0], [1.0], [0.0, 1.0], kind="ramp")


# --------------------------------------------------------------------------- sensitivity
@pytest.mark.parametrize("loop", LOOPS[:4] + [PITCH])
def test_root_sensitivity_matches_finite_differences_on_the_locus(loop: OpenLoop) -> None:
    for gain in (0.0, 0.37, -0.21):
        result = root_sensitivity(loop, gain)
        h = 1e-6
        ahead = root_locus_map(loop, 1 if gain >= 0 else -1,
                               gains=sorted([gain, gain + h * (1 if gain >= 0 else -1)], key=abs))
        start, moved = ahead.roots[0], ahead.roots[1]
        for root, derivative in zip(result.roots, result.derivatives):
            j = int(np.argmin(np.abs(start - root)))
            numeric = (moved[j] - start[j]) / (ahead.gains[1] - ahead.gains[0])
            assert derivative == pytest.approx(numeric, rel=1e-3, abs=1e-6)


def test_root_sensitivity_is_infinite_at_a_breakaway_point() -> None:
    result = root_sensitivity(OpenLoop(num=s + 3, den=s * (s + 1)), 5 - 2 * math.sqrt(6))
    assert np.isinf(result.derivatives).sum() == 2
    with pytest.raises(InvalidGainsError):
        root_sensitivity(LOOPS[0], float("inf"))


# --------------------------------------------------------------------------- contours
def test_root_contour_loci_are_the_splits_of_the_polynomial() -> None:
    condition = example_flight_condition()
    delta = rl.characteristic_polynomial(short_period_matrix())
    values = [-0.5, -1.301, -3.0]
    contour = root_contour(delta, M_alpha, M_q, values, fixed=condition, sign=-1)
    assert contour.values == tuple(values) and len(contour.loci) == 3
    for value, data in zip(values, contour.loci):
        full = delta.as_expr().subs({k: v for k, v in condition.items() if k not in (M_q, M_alpha)})
        for gain, roots in zip(data.gains[::40], data.roots[::40]):
            poly = sympy.Poly(full.subs({M_q: value, M_alpha: gain}), s)
            np.testing.assert_allclose(np.sort_complex(roots),
                                       np.sort_complex(np.roots([float(c) for c in poly.all_coeffs()])),
                                       rtol=1e-7, atol=1e-9)
    handle = root_contour_plot(contour)
    for lines, data in zip(handle.lines, contour.loci):
        for column, line in enumerate(lines):
            np.testing.assert_array_equal(xy(line), data.roots[:, column])
    with pytest.raises(InvalidParameterError, match="not a symbol"):
        root_contour(delta, M_alpha, sympy.Symbol("x"), [1.0], fixed=condition)
    with pytest.raises(InvalidParameterError):
        root_contour(delta, M_alpha, M_q, [], fixed=condition)


def test_root_contour_legend_false_draws_none_and_the_callers_legend_is_the_same() -> None:
    from rootlocus.plot._common import png

    contour = root_contour(rl.short_period_polynomial(), M_alpha, M_q, [-0.5, -3.0],
                           fixed=example_flight_condition(), sign=-1)
    drawn = root_contour_plot(contour)
    bare = root_contour_plot(contour, legend=False)
    assert drawn.axes.get_legend() is not None and bare.axes.get_legend() is None
    assert bare.axes.get_legend_handles_labels()[1] == ["M_q = -0.5", "M_q = -3"]
    # a caller adds a point of its own and draws one legend of everything: the same picture
    for handle in (drawn, bare):
        handle.axes.plot([-1.0], [2.0], "o", color="crimson", label="nominal")
        handle.axes.legend(fontsize=8, loc="upper right")
    assert png(drawn.figure) == png(bare.figure)

def _layout_pictures():
    loop = OpenLoop.from_coeffs(num=[1.0], den=[1.0, 2.57, 9.68, 0.202, 0.0])
    pitch = OpenLoop.from_coeffs(num=PITCH.num_array, den=PITCH.den_array)
    band = short_period_damping(1, "A")
    return {
        "locus with slow-mode panel": lambda: root_locus_plot(loop, title="k = a0, both signs"),
        "locus with grid": lambda: root_locus_plot(pitch, grid=True, title="pitch-rate loop"),
        "damping": lambda: damping_plot(damping_sweep(root_locus_map(pitch, -1)), band=band),
        "response": lambda: response_plot(closed_loop_responses(pitch, [-0.3, -1.0],
                                                                np.linspace(0, 8, 201))),
        "criterion": lambda: angle_criterion_plot(angle_construction(pitch, -2 + 2j, -1)),
        "real-axis rule": lambda: real_axis_rule_plot(real_axis_rule(LOOPS[0])),
        "real-axis gain": lambda: real_axis_gain_plot(real_axis_gain(LOOPS[0])),
        "contour": lambda: root_contour_plot(root_contour(
            rl.short_period_polynomial(), M_alpha, M_q, [-0.5, -3.0],
            fixed=example_flight_condition(), sign=-1)),
    }


def _drawn_ticklabels(ax, which: str = "xy") -> list:
    """The tick labels drawn on ``ax`` for its current view (by its ScaleMarks)."""
    marks = scale_marks(ax)
    assert marks is not None, "every axes of the course's figures has its ticks drawn"
    return [label for axis in which for label in marks.labels(axis)]


@pytest.mark.parametrize("name", list(_layout_pictures()))
def test_fixed_layout_keeps_titles_labels_and_ticks_inside_the_figure(name: str) -> None:
    # the figures are laid out at fixed margins, not by a layout engine: nothing may be cut off
    handle = _layout_pictures()[name]()
    figure = handle.figure
    assert figure.get_layout_engine() is None
    renderer = FigureCanvasAgg(figure).get_renderer()
    figure.draw(renderer)
    box = figure.bbox
    main = [ax for ax in figure.axes if ax.get_axes_locator() is None and ax not in
            {child for other in figure.axes for child in other.child_axes}]
    for ax in main:
        texts = [ax.title, ax.xaxis.label, ax.yaxis.label, *_drawn_ticklabels(ax)]
        for text in texts:
            if text.get_visible() and text.get_text():
                extent = text.get_window_extent(renderer)
                assert box.x0 - 1 <= extent.x0 and extent.x1 <= box.x1 + 1, (name, text.get_text())
                assert box.y0 - 1 <= extent.y0 and extent.y1 <= box.y1 + 1, (name, text.get_text())
    for first, second in zip(main, main[1:]):      # side by side: the y labels of the right one
        left = first.get_window_extent(renderer)    # stay clear of the left one
        labels = [second.yaxis.label, *_drawn_ticklabels(second, "y")]
        for text in labels:
            if text.get_visible() and text.get_text():
                assert text.get_window_extent(renderer).x0 >= left.x1 - 1, (name, text.get_text())
