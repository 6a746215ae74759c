"""Benchmark: the course's figures, built and rendered to PNG, against named peers.

Run with ``python bench/plots.py [--repetitions N]``. For each kind of figure the lessons show it
prints the milliseconds of CPU time (``time.process_time``: the machine is shared, and CPU time
is what a loaded machine inflates least) to build the figure and to render it to PNG at the
lessons' size and dpi, the median of interleaved runs, and the ratio to two peers drawn in the
same run and rendered the same way (the function a handle's ``_repr_png_`` calls, the one a
notebook uses to show it):

* python-control's ``root_locus_plot`` of the same loop (k > 0 only: it draws no k < 0 locus),
  on a figure of the same size (one axes per loop where the figure shows several), for the
  kinds that are root loci of k > 0;
* a bare matplotlib ``ax.plot`` of the same points (the traced branches of both signs, or the
  curves the figure shows), one call on a figure of the same size, default axes and ticks.

Computing the data (the exact rules, the responses, the sweeps) is left out of every timing,
except that ``root_locus_plot`` of an open loop traces both loci itself, as the lessons call it,
and python-control's traces its own: the ``trace`` column says how much of ours that is. The
first draw of every figure kind (fonts, caches) is done before timing. Nothing is asserted.

The kinds are the figures the lessons show, built as the lessons' cells call the plot package
(lesson 2's six families on axes of one pyplot-free figure, legends removed; lesson 6's gain
slider, whose figure is drawn once when the cell runs).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")

import control  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import rootlocus as rl  # noqa: E402
from rootlocus import OpenLoop, root_locus_map  # noqa: E402
from rootlocus.aircraft import M_alpha, M_q, example_flight_condition  # noqa: E402
from rootlocus.closedloop import closed_loop_responses  # noqa: E402
from rootlocus.contour import root_contour  # noqa: E402
from rootlocus.criterion import angle_construction  # noqa: E402
from rootlocus.handling import short_period_damping  # noqa: E402
from rootlocus.interactive import slider_state  # noqa: E402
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
from rootlocus.plot._common import png  # noqa: E402
from rootlocus.plot.slider import SliderFigure  # noqa: E402
from rootlocus.realaxis import real_axis_gain, real_axis_rule  # noqa: E402
from rootlocus.sweep import damping_sweep  # noqa: E402

REPETITIONS = 9

A0 = OpenLoop.from_coeffs(num=[1.0], den=[1.0, 2.57, 9.68, 0.202, 0.0])
A1 = OpenLoop.from_coeffs(num=[1.0, 0.0], den=[1.0, 2.57, 9.68, 0.0, 0.145])
_PITCH = rl.pitch_rate_loop().subs(example_flight_condition())
PITCH = OpenLoop.from_coeffs(num=_PITCH.num_array, den=_PITCH.den_array)
LAG = OpenLoop.from_coeffs(num=np.polymul(PITCH.num_array, [10.0]),
                           den=np.polymul(PITCH.den_array, [1.0, 10.0]))
BAND = short_period_damping(1, "A")
_S = rl.s
FAMILIES = [OpenLoop.from_coeffs(num=exact.num_array, den=exact.den_array) for exact in (
    OpenLoop(num=1, den=(_S + 1) * (_S + 3)), OpenLoop(num=1, den=_S**2 + 2 * _S + 5),
    OpenLoop(num=_S + 4, den=(_S + 1) * (_S + 2)), OpenLoop(num=_S + 3, den=_S**2 + 2 * _S + 5),
    OpenLoop(num=1, den=_S * (_S + 1) * (_S + 3)),
    OpenLoop(num=1, den=_S * (_S + 1) * (_S**2 + 2 * _S + 5)))]
"""Lesson 2's six families of loci, k > 0, in floats as the lesson draws them."""


@dataclass(frozen=True)
class Kind:
    """One kind of figure: how the lessons build it, the loop python-control draws for it (if it
    is a locus), and the points a bare ``ax.plot`` draws for it."""

    name: str
    build: Callable[[], Figure]
    size: tuple[float, float]
    loops: tuple[OpenLoop, ...]
    curves: list[tuple[np.ndarray, np.ndarray]]
    panels: tuple[int, int] = (1, 1)


def branches(loop: OpenLoop,
             signs: tuple[int, ...] = (+1, -1)) -> list[tuple[np.ndarray, np.ndarray]]:
    """The traced branches of ``signs`` as (x, y) columns, as a bare plot would take them."""
    out = []
    for sign in signs:
        roots = root_locus_map(loop, sign).roots
        roots = np.where(np.isfinite(roots), roots, np.nan)
        out.append((roots.real, roots.imag))
    return out


def kinds() -> list[Kind]:
    gain_curve = real_axis_gain(LAG)
    rule = real_axis_rule(LAG)
    times = np.linspace(0.0, 8.0, 801)
    responses = closed_loop_responses(PITCH, [-0.3, -1.0, -3.0], times)
    sweep = damping_sweep(root_locus_map(PITCH, -1))
    construction = angle_construction(PITCH, -2 + 2j, -1)
    contour = root_contour(rl.short_period_polynomial(), M_alpha, M_q, [-0.5, -1.3, -3.0, -5.0],
                           fixed=example_flight_condition(), sign=-1)

    def pitch_with_band() -> Figure:
        handle = root_locus_plot(PITCH, grid=True, title="Pitch-rate loop with the Level 1 band")
        damping_band(handle.axes, BAND)
        return handle.figure

    contour_curves = []
    for data in contour.loci:
        contour_curves.append((data.roots.real, data.roots.imag))
    traced = [root_locus_map(loop, +1) for loop in FAMILIES]

    def families() -> Figure:
        figure = Figure(figsize=(14.0, 9.5))
        grid = figure.subplots(2, 3)
        figure.subplots_adjust(hspace=0.35, wspace=0.3)
        for ax, data in zip(grid.ravel(), traced):
            root_locus_plot(data, ax=ax, slow_mode_inset=False, title="a family\nn - q = 2")
            ax.get_legend().remove()
        return figure

    slider_times = np.linspace(0.0, 4.0, 401)

    def slider() -> Figure:
        state = slider_state(LAG, -0.5, slider_times)
        return SliderFigure(LAG, -1, (-0.01, -20.0), state).figure
    return [
        Kind("locus k = a0, both signs, slow-mode axes",
             lambda: root_locus_plot(A0, title="k = a0: blue k > 0, orange k < 0").figure,
             (12.0, 6.0), (A0,), branches(A0)),
        Kind("locus k = a1, both signs, slow-mode axes",
             lambda: root_locus_plot(A1, title="k = a1: blue k > 0, orange k < 0").figure,
             (12.0, 6.0), (A1,), branches(A1)),
        Kind("locus, pitch-rate loop, grid and band", pitch_with_band, (8.0, 6.0), (PITCH,),
             branches(PITCH)),
        Kind("six loci k > 0 on given axes (lesson 2)", families, (14.0, 9.5), tuple(FAMILIES),
             [curve for loop in FAMILIES for curve in branches(loop, (+1,))], (2, 3)),
        Kind("real-axis gain k(sigma)", lambda: real_axis_gain_plot(gain_curve).figure,
             (8.0, 4.5), (), [(gain_curve.sigma, gain_curve.gain)]),
        Kind("real-axis rule", lambda: real_axis_rule_plot(rule).figure, (9.0, 3.2), (),
             [(np.array([i.start, i.end]), np.zeros(2)) for i in rule.intervals
              if np.isfinite(i.start) and np.isfinite(i.end)]),
        Kind("responses beside the locus", lambda: response_plot(responses).figure, (13.0, 5.2),
             (), branches(PITCH)[1:] + [(times, y) for y in responses.outputs]),
        Kind("zeta and omega_n against the gain", lambda: damping_plot(sweep, band=BAND).figure,
             (11.0, 4.2), (), [(np.abs(sweep.gains), sweep.damping),
                                 (np.abs(sweep.gains), sweep.frequency)]),
        Kind("angle criterion", lambda: angle_criterion_plot(construction).figure, (7.0, 6.0),
             (), branches(PITCH)[1:]),
        Kind("root contour", lambda: root_contour_plot(contour).figure, (8.5, 6.5), (),
             contour_curves),
        Kind("gain slider's figure (lesson 6)", slider, (12.0, 5.0), (),
             branches(LAG, (-1,))),
    ]


def cpu_ms(function: Callable[[], object]) -> float:
    start = time.process_time()
    function()
    return 1e3 * (time.process_time() - start)


def ours(kind: Kind) -> tuple[float, float]:
    """(build, render) milliseconds of one figure of ``kind``."""
    start = time.process_time()
    figure = kind.build()
    built = time.process_time()
    png(figure)
    return 1e3 * (built - start), 1e3 * (time.process_time() - built)


def python_control(kind: Kind) -> None:
    assert kind.loops
    figure = Figure(figsize=kind.size)
    for ax, loop in zip(np.ravel(figure.subplots(*kind.panels, squeeze=False)), kind.loops):
        control.root_locus_plot(control.tf(loop.num_array, loop.den_array), ax=ax)
    png(figure)


def bare(kind: Kind) -> None:
    figure = Figure(figsize=kind.size)
    ax = figure.add_subplot()
    for x, y in kind.curves:
        ax.plot(x, y)
    png(figure)


def trace(kind: Kind) -> None:
    """What the figure's own call traces (lesson 2's families are traced before the call)."""
    root_locus_map(kind.loops[0], +1)
    root_locus_map(kind.loops[0], -1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=REPETITIONS)
    args = parser.parse_args()
    load = os.getloadavg()
    print(f"figures built and rendered to PNG (dpi 100), CPU ms, median of {args.repetitions} "
          f"interleaved runs; matplotlib {matplotlib.__version__}, python-control "
          f"{control.__version__}; load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    header = (f"{'figure':44s} {'build':>6s} {'render':>6s} {'total':>6s} {'trace':>6s} "
              f"{'control':>7s} {'bare':>6s} {'/control':>8s} {'/bare':>6s}")
    print(header)
    for kind in kinds():
        ours(kind)
        if kind.loops:
            python_control(kind)
        bare(kind)
        times: dict[str, list[float]] = {"build": [], "render": [], "trace": [], "control": [],
                                         "bare": []}
        for _ in range(args.repetitions):
            build, render = ours(kind)
            times["build"].append(build)
            times["render"].append(render)
            if kind.loops:
                if kind.panels == (1, 1):
                    times["trace"].append(cpu_ms(lambda: trace(kind)))
                times["control"].append(cpu_ms(lambda: python_control(kind)))
            times["bare"].append(cpu_ms(lambda: bare(kind)))
        ms = {key: statistics.median(value) if value else float("nan")
              for key, value in times.items()}
        total = ms["build"] + ms["render"]
        versus_control = f"{total / ms['control']:8.2f}" if kind.loops else f"{'-':>8s}"
        print(f"{kind.name:44s} {ms['build']:6.1f} {ms['render']:6.1f} {total:6.1f} "
              f"{ms['trace']:6.1f} {ms['control']:7.1f} {ms['bare']:6.1f} {versus_control} "
              f"{total / ms['bare']:6.2f}")
        sys.stdout.flush()
    load = os.getloadavg()
    print(f"load average at the end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


if __name__ == "__main__":
    main()
