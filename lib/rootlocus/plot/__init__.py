"""Figures of the course, one module per kind of picture (the only package importing matplotlib).

==================  ==================================================================
module              picture
==================  ==================================================================
``locus``           :func:`root_locus_plot`: the locus with every rule marked
``criterion``       :func:`angle_criterion_plot`: vectors to a test point, their angles
``realaxis``        :func:`real_axis_rule_plot`, :func:`real_axis_gain_plot`
``design``          :func:`damping_plot` (zeta, omega_n against the gain),
                    :func:`damping_band` (a requirement drawn on a locus)
``response``        :func:`response_plot`: time responses at chosen gains, roots marked
``contour``         :func:`root_contour_plot`: loci in one parameter for values of another
``slider``          :class:`~rootlocus.plot.slider.SliderFigure`: the picture behind
                    :func:`rootlocus.interactive.gain_slider`
``ticks``           :func:`tick_marks`: the course's tick marks on axes a lesson draws
                    with matplotlib itself
==================  ==================================================================

Each function takes the data object its compute function returns (for example
:func:`rootlocus.criterion.angle_construction` -> :class:`~rootlocus.criterion.AngleConstruction`
-> :func:`angle_criterion_plot`), draws on a new :class:`matplotlib.figure.Figure` (never
registered with pyplot) or on given axes, and returns a frozen handle holding what it drew.

Examples
--------
>>> from rootlocus.plot import root_locus_plot, angle_criterion_plot
>>> callable(root_locus_plot) and callable(angle_criterion_plot)
True
"""

from __future__ import annotations

from .contour import ContourPlot, root_contour_plot
from .criterion import AngleCriterionPlot, angle_criterion_plot
from .design import DampingPlot, damping_band, damping_plot
from .locus import STYLES, LocusPlot, root_locus_plot
from .realaxis import RealAxisGainPlot, RealAxisRulePlot, real_axis_gain_plot, real_axis_rule_plot
from .response import ResponsePlot, response_plot
from .ticks import tick_marks

__all__ = [
    "STYLES", "AngleCriterionPlot", "ContourPlot", "DampingPlot", "LocusPlot", "RealAxisGainPlot",
    "RealAxisRulePlot", "ResponsePlot", "angle_criterion_plot", "damping_band", "damping_plot",
    "real_axis_gain_plot", "real_axis_rule_plot", "response_plot", "root_contour_plot",
    "root_locus_plot", "tick_marks",
]
