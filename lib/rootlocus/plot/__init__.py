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

from ..lazy import lazy_names

_LAZY: dict[str, str] = {
    "ContourPlot": "contour", "root_contour_plot": "contour",
    "AngleCriterionPlot": "criterion", "angle_criterion_plot": "criterion",
    "DampingPlot": "design", "damping_band": "design", "damping_plot": "design",
    "STYLES": "locus", "LocusPlot": "locus", "root_locus_plot": "locus",
    "RealAxisGainPlot": "realaxis", "RealAxisRulePlot": "realaxis",
    "real_axis_gain_plot": "realaxis", "real_axis_rule_plot": "realaxis",
    "ResponsePlot": "response", "response_plot": "response",
    "tick_marks": "ticks",
}
"""Each name of the package -> the module defining it, imported when the name is first used:
a lesson that only marks its own axes (:func:`tick_marks`) or draws loci imports neither the
other pictures nor the computations behind them."""


__getattr__, __dir__ = lazy_names(__name__, _LAZY, globals())


__all__ = sorted(_LAZY)
