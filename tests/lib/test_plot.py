"""Tests of rootlocus.plot: the handle holds the artists, and they show the computed locus."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rootlocus import OpenLoop, root_locus_map, root_locus_plot, s  # noqa: E402
from rootlocus.errors import InvalidRootError, LocusSignError  # noqa: E402
from rootlocus.evans import evans_rules  # noqa: E402
from rootlocus.plot import STYLES  # noqa: E402

LECTURE_A0 = OpenLoop.from_coeffs(num=[1.0], den=[1.0, 2.57, 9.68, 0.202, 0.0])
LECTURE_A1 = OpenLoop.from_coeffs(num=[1.0, 0.0], den=[1.0, 2.57, 9.68, 0.0, 0.145])
TEXTBOOK = OpenLoop(num=s + 3, den=s * (s + 1))
ESCAPE = OpenLoop(num=(s + 1) * (s + 3), den=s * (s + 2))


@pytest.fixture(autouse=True)
def no_show_no_leak(monkeypatch: pytest.MonkeyPatch):
    def forbidden(*args: object, **kwargs: object) -> None:
        raise AssertionError("root_locus_plot must not call plt.show()")

    monkeypatch.setattr(plt, "show", forbidden)
    before = set(plt.get_fignums())
    yield
    assert set(plt.get_fignums()) == before, "a pyplot figure was left open"


def as_complex(line) -> np.ndarray:
    return np.asarray(line.get_xdata(), float) + 1j * np.asarray(line.get_ydata(), float)


def pieces(line) -> list[np.ndarray]:
    """The runs of points of a line between its gaps (nan)."""
    points = as_complex(line)
    runs = np.split(points, np.flatnonzero(np.isnan(points)))
    return [run[~np.isnan(run)] for run in runs if np.count_nonzero(~np.isnan(run))]


@pytest.mark.parametrize("loop", [LECTURE_A0, LECTURE_A1, TEXTBOOK, ESCAPE])
def test_branch_lines_equal_the_locus_data(loop: OpenLoop) -> None:
    handle = root_locus_plot(loop)
    assert sorted(handle.lines) == [-1, 1]
    for sign, line in handle.lines.items():
        data = handle.data[sign]
        assert data.sign == sign and data.roots.shape[1] == loop.order
        # branch after branch, each followed by one gap: one line draws every branch
        rows = data.roots.shape[0]
        drawn = as_complex(line).reshape(loop.order, rows + 1)
        assert np.isnan(drawn[:, -1]).all()
        for column in range(loop.order):
            expected = data.roots[:, column]
            finite = np.isfinite(expected)
            np.testing.assert_array_equal(drawn[column, :-1][finite], expected[finite])
            assert np.isnan(drawn[column, :-1][~finite]).all()
        assert line.get_color() == STYLES[sign]["color"]
        assert line.get_linestyle() == STYLES[sign]["linestyle"]
        if handle.inset is not None:   # the slow-mode axes draw the same points
            np.testing.assert_array_equal(as_complex(handle.inset_lines[sign]), as_complex(line))
    # the two loci are told apart by colour and line style, and the legend says which is which
    assert STYLES[1]["color"] != STYLES[-1]["color"]
    assert STYLES[1]["linestyle"] != STYLES[-1]["linestyle"]
    legend = [text.get_text() for text in handle.axes.get_legend().get_texts()]
    assert "k > 0" in legend and "k < 0" in legend


def test_poles_and_zeros_markers() -> None:
    handle = root_locus_plot(LECTURE_A1)
    poles = np.roots(LECTURE_A1.den_array)
    assert handle.poles.get_marker() == "x" and handle.zeros.get_marker() == "o"
    np.testing.assert_allclose(np.sort_complex(as_complex(handle.poles)), np.sort_complex(poles))
    np.testing.assert_allclose(as_complex(handle.zeros), [0.0])


@pytest.mark.parametrize("loop", [LECTURE_A0, LECTURE_A1, TEXTBOOK])
def test_asymptotes_are_rays_from_the_centroid(loop: OpenLoop) -> None:
    handle = root_locus_plot(loop)
    rules = evans_rules(loop)
    poles, zeros = np.roots(loop.den_array), np.roots(loop.num_array)
    centroid = (poles.sum().real - zeros.sum().real) / loop.relative_degree
    for sign, line in handle.asymptotes.items():
        angles = sorted(float(a) for a in rules.asymptotes(sign).angles)
        rays = pieces(line)
        assert len(rays) == loop.relative_degree
        drawn = []
        for ray in rays:
            start, end = ray
            assert start == pytest.approx(centroid)
            drawn.append(np.angle(end - start) % (2 * np.pi))
        assert sorted(drawn) == pytest.approx(angles, abs=1e-9)
        # lecture rule: (pi + 2 m pi)/(n - q) for k > 0, 2 m pi/(n - q) for k < 0
        count = loop.relative_degree
        rule = [((np.pi if sign > 0 else 0.0) + 2 * m * np.pi) / count for m in range(count)]
        assert sorted(drawn) == pytest.approx(sorted(rule), abs=1e-9)


def test_no_asymptotes_when_degrees_are_equal() -> None:
    handle = root_locus_plot(ESCAPE)
    assert handle.asymptotes[1] is None and handle.asymptotes[-1] is None


@pytest.mark.parametrize("loop", [LECTURE_A0, LECTURE_A1, TEXTBOOK])
def test_events_are_marked_and_labelled_with_their_gains(loop: OpenLoop) -> None:
    handle = root_locus_plot(loop)
    rules = evans_rules(loop)
    texts = [label.get_text() for label in handle.labels]
    expected = [float(p.gain) for p in rules.breakaway_points]
    expected += [float(c.gain) for c in rules.imaginary_axis_crossings if float(c.gain) != 0]
    assert expected, "each of these loci has events"
    for gain in expected:
        assert any(text.startswith(f"K = {gain:.3g}") for text in texts), (gain, texts)
    # every breakaway point has a diamond at its location
    diamonds = np.concatenate([as_complex(m) for m in handle.events if m.get_marker() == "D"])
    for point in rules.breakaway_points:
        assert np.min(np.abs(diamonds - complex(point.s))) < 1e-12


def test_lecture_a0_crossing_label_and_slow_mode_panel() -> None:
    handle = root_locus_plot(LECTURE_A0)
    crossing = [t.get_text() for t in handle.labels if "omega" in t.get_text()]
    assert crossing == ["K = 0.755\nomega = 0.28"]
    assert handle.inset is not None
    left, right = handle.inset.get_xlim()
    # the magnified panel shows the phugoid scale, the main axes the short period
    assert right - left < 1.0
    main_bottom, main_top = handle.axes.get_ylim()
    assert main_top > 2.83 and main_bottom < -2.83
    assert handle.axes.get_xlabel() == "Real part, sigma (1/s)"
    assert handle.axes.get_ylabel() == "Imaginary part, omega (rad/s)"


def test_limits_show_poles_not_the_far_branches() -> None:
    handle = root_locus_plot(TEXTBOOK)
    left, right = handle.axes.get_xlim()
    assert left < -3 and right > 0  # zero at -3 and pole at 0 are in view
    reach = max(np.abs(d.roots[np.isfinite(d.roots)]).max() for d in handle.data.values())
    assert right - left < reach  # the branches traced to 10x are clipped, not framed


def test_include_widens_the_view_and_segments_reach_its_edge() -> None:
    plain = root_locus_plot(TEXTBOOK)
    far = complex(plain.axes.get_xlim()[0] * 3, plain.axes.get_ylim()[1] * 4)
    wide = root_locus_plot(TEXTBOOK, include=[far])
    (left, right), (bottom, top) = wide.axes.get_xlim(), wide.axes.get_ylim()
    assert left < far.real < right and bottom < -far.imag and far.imag < top
    assert (right - left) / (top - bottom) == pytest.approx(1.25)  # the view keeps its shape
    for line in wide.segments.values():  # each sign's unbounded segment runs past the new edge
        ends = np.asarray(line.get_xdata(), float)
        assert np.nanmin(ends) < left or np.nanmax(ends) > right
    assert plain.axes.get_xlim()[0] > far.real  # without include= the point was out of view


@pytest.mark.parametrize("include", [[complex("nan")], [1 + 1j, float("inf")], ["far"]])
def test_include_refuses_what_is_not_a_finite_point(include: list[object]) -> None:
    with pytest.raises(InvalidRootError, match="include="):
        root_locus_plot(TEXTBOOK, include=include)  # type: ignore[arg-type]


def test_real_axis_segments_match_the_rules() -> None:
    handle = root_locus_plot(TEXTBOOK)
    rules = evans_rules(TEXTBOOK)
    for sign, line in handle.segments.items():
        intervals = rules.real_axis_segments(sign)
        drawn = pieces(line)
        assert len(drawn) == len(intervals)
        for (start, end), interval in zip(drawn, intervals):
            if interval.start.is_finite:
                assert start.real == pytest.approx(float(interval.start))
            if interval.end.is_finite:
                assert end.real == pytest.approx(float(interval.end))
            assert start.imag == end.imag == 0.0


def test_locus_data_draws_one_sign_into_given_axes() -> None:
    figure, ax = plt.subplots()
    try:
        data = root_locus_map(LECTURE_A0, sign=-1)
        handle = root_locus_plot(data, ax)
        assert handle.axes is ax and handle.figure is figure
        assert sorted(handle.lines) == [-1] and handle.data[-1] is data
        assert handle.inset is not None and handle.inset in ax.child_axes
        with pytest.raises(LocusSignError, match="contradicts"):
            root_locus_plot(data, sign=+1)
    finally:
        plt.close(figure)


def test_grid_and_no_inset_options() -> None:
    plain = root_locus_plot(LECTURE_A0, sign=+1, slow_mode_inset=False)
    gridded = root_locus_plot(LECTURE_A0, sign=+1, slow_mode_inset=False, grid=True)
    assert plain.inset is None and sorted(plain.lines) == [1]
    assert len(gridded.axes.lines) > len(plain.axes.lines)
    with pytest.raises(LocusSignError):
        root_locus_plot(LECTURE_A0, sign=2)


def test_handle_renders_as_png_for_notebooks():
    handle = root_locus_plot(OpenLoop(num=1, den=s * (s + 1) * (s + 2)), sign=+1)
    png = handle._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    figure_width, figure_height = handle.figure.get_size_inches() * 100
    assert (width, height) == (round(figure_width), round(figure_height))


def test_handle_repr_is_short_and_names_the_signs():
    handle = root_locus_plot(OpenLoop(num=1, den=s * (s + 1) * (s + 2)))
    assert repr(handle) == "<LocusPlot of k > 0, k < 0>"


def test_legend_false_draws_none_and_handles_build_the_same_legend() -> None:
    from rootlocus.plot._common import png

    drawn = root_locus_plot(LECTURE_A1, title="k = a1")
    assert [h.get_label() for h in drawn.axes.get_legend().legend_handles] == \
        [h.get_label() for h in drawn.legend_handles]
    bare = root_locus_plot(LECTURE_A1, title="k = a1", legend=False)
    assert bare.axes.get_legend() is None
    # a caller's own legend from the handle's entries, as a lesson adds one of its own
    star, = drawn.axes.plot([-1.0], [0.5], "*", color="crimson", label="nominal")
    drawn.axes.legend(handles=[*drawn.axes.get_legend().legend_handles, star], loc="lower left",
                      fontsize=8, framealpha=0.9)
    star, = bare.axes.plot([-1.0], [0.5], "*", color="crimson", label="nominal")
    bare.axes.legend(handles=[*bare.legend_handles, star], loc="lower left", fontsize=8,
                     framealpha=0.9)
    assert png(drawn.figure) == png(bare.figure)
