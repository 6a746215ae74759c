"""The data objects behind the course's figures print as one line, whatever their size.

A figure handle left as a cell's value is shown by its PNG, but its text form is computed too
(and is what a front end without images shows): a dataclass repr would print every array.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import sympy  # noqa: E402

import rootlocus as rl  # noqa: E402
from rootlocus import OpenLoop, s  # noqa: E402
from rootlocus.plot import (damping_plot, real_axis_gain_plot, response_plot,  # noqa: E402
                            root_contour_plot)

LOOP = OpenLoop.from_coeffs(num=[-5.0, -5.4512], den=[1.0, 2.551, 9.61425])


def test_damping_sweep_names_its_sign_and_its_shape() -> None:
    data = rl.root_locus_map(LOOP, -1)
    sweep = rl.damping_sweep(data)
    assert repr(sweep) == f"<DampingSweep of k < 0: {len(data.gains)} gains, 2 branches>"
    assert len(repr(damping_plot(sweep))) < 1000


def test_root_contour_names_its_parameter_family_and_values() -> None:
    a, b = sympy.symbols("a b")
    contour = rl.root_contour(s**2 + b * s + a, a, b, [-0.5, 1.25, 3], sign=-1)
    assert repr(contour) == "<RootContour of 3 loci in a <= 0, b = -0.5, 1.25, 3>"
    assert len(repr(root_contour_plot(contour))) < 1000


def test_closed_loop_responses_name_their_gains_and_times() -> None:
    responses = rl.closed_loop_responses(LOOP, [-0.3, -1.0], np.linspace(0.0, 8.0, 801), kind="step")
    assert repr(responses) == "<ClosedLoopResponses (step) at k = -0.3, -1; 801 times from 0 to 8>"
    assert len(repr(response_plot(responses))) < 1000


def test_real_axis_gain_names_its_samples_and_breakaways() -> None:
    curve = rl.real_axis_gain(LOOP)
    assert repr(curve) == (f"<RealAxisGain: k(sigma) at {len(curve.sigma)} points, "
                           f"{len(curve.breakaways)} breakaway points>")
    assert len(curve.breakaways) == 2 and len(repr(real_axis_gain_plot(curve))) < 1000
