"""rootlocus: Evans' root-locus rules, exactly, for aircraft longitudinal dynamics.

The public names are importable from the package itself (``from rootlocus import evans_rules``);
each lives in a small module with one job, loaded on first use so that ``import rootlocus``
stays cheap in a student's kernel:

=====================  ===========================================================
module                 job
=====================  ===========================================================
``symbols``            the Laplace variable ``s``
``aircraft``           longitudinal state matrix, Delta_Lon(s), phugoid / short period
``split``              Delta(s) = d(s) + k n(s) for a parameter k that enters affinely
``openloop``           ``OpenLoop(num, den)``: immutable, exact or numeric
``evans``              Evans' rules as exact data, for k > 0 and k < 0
``approx``             ``numeric``: the double value of an exact root or gain, in microseconds
``routh``              Routh array, j-omega crossings
``modes``              natural frequency, damping ratio, time constant, ...
``response``           state transition matrix, initial-condition responses
``feedback``           closed-loop transfer functions and characteristic polynomials
``locus``              ``root_locus_map`` -> ``LocusData``
``criterion``          the angle criterion at a test point, vector by vector
``realaxis``           the real-axis rule and k(sigma) = -d(sigma)/n(sigma)
``sweep``              zeta and omega_n of every root along a locus
``closedloop``         free and step responses of the closed loop at chosen gains
``expm``               matrix exponentials exp(A t) without overflow on the way
``sensitivity``        root sensitivity dlambda/dk = -n(lambda)/p'(lambda)
``contour``            root contours: loci in one parameter for values of another
``handling``           handling-qualities bands of the short-period damping ratio
``interactive``        ``gain_slider``: drag k, the closed-loop roots move (ipywidgets)
``plot``               every picture (the only package that imports matplotlib)
``scalars``            the one reader of a number, or a list of numbers, a user passed in
``arguments``          the check that a function was given the kind of object it works on
``doubles``            exact numbers as floats, and roots of float polynomials, within double range
``sympyversions``      the sympy versions whose internals two shortcuts may read; a sympy mend
``lazy``               the package names imported from their modules on first use
=====================  ===========================================================

Coefficient arrays are highest power first throughout (the ``numpy.roots`` convention).

Examples
--------
>>> import rootlocus
>>> rootlocus.s
s
"""

from __future__ import annotations

from .lazy import lazy_names
from .modes import modes
from .split import split
from .symbols import s
from .sympyversions import mend_factor_cache

mend_factor_cache()  # sympy 1.14's factor cache raises on some integers' square roots

# ``split`` and ``modes`` share their names with their modules, so they are imported here
# eagerly: a lazy name would be shadowed by the submodule as soon as anything imports it.

_LAZY: dict[str, str] = {
    # aircraft
    "longitudinal_matrix": "aircraft",
    "characteristic_polynomial": "aircraft",
    "example_quartic": "aircraft",
    "example_flight_condition": "aircraft",
    "phugoid_matrix": "aircraft",
    "short_period_matrix": "aircraft",
    "phugoid_polynomial": "aircraft",
    "short_period_polynomial": "aircraft",
    "second_order_parameters": "aircraft",
    "phugoid_airspeed_approximation": "aircraft",
    "phugoid_table": "aircraft",
    "STABILITY_DERIVATIVES": "aircraft",
    # openloop
    "OpenLoop": "openloop",
    # evans
    "evans_rules": "evans",
    "EvansRules": "evans",
    # approx
    "numeric": "approx",
    # routh
    "routh_array": "routh",
    "stable_gain_range": "routh",
    # modes
    "Mode": "modes",
    "LongitudinalModes": "modes",
    "longitudinal_modes": "modes",
    "factor_quartic": "modes",
    "real_factors": "modes",
    # response
    "state_transition_matrix": "response",
    "transition_matrix_numeric": "response",
    "initial_condition_response": "response",
    # feedback
    "closed_loop_transfer_function": "feedback",
    "pitch_rate_loop": "feedback",
    # locus and plot
    "root_locus_map": "locus",
    "LocusData": "locus",
    "root_locus_plot": "plot",
    "LocusPlot": "plot",
    # constructions and design
    "angle_construction": "criterion",
    "real_axis_rule": "realaxis",
    "real_axis_gain": "realaxis",
    "damping_sweep": "sweep",
    "closed_loop_responses": "closedloop",
    "root_sensitivity": "sensitivity",
    "root_contour": "contour",
    "short_period_damping": "handling",
    "angle_criterion_plot": "plot",
    "real_axis_rule_plot": "plot",
    "real_axis_gain_plot": "plot",
    "damping_plot": "plot",
    "damping_band": "plot",
    "response_plot": "plot",
    "root_contour_plot": "plot",
    "tick_marks": "plot",
    "gain_slider": "interactive",
}


__getattr__, __dir__ = lazy_names(__name__, _LAZY, globals())


__all__ = ["s", "split", "modes", *_LAZY]
