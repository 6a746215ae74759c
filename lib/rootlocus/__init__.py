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
``routh``              Routh array, j-omega crossings
``modes``              natural frequency, damping ratio, time constant, ...
``response``           state transition matrix, initial-condition responses
``feedback``           closed-loop transfer functions and characteristic polynomials
``locus``              ``root_locus_map`` -> ``LocusData``
``plot``               ``root_locus_plot`` (the only module that imports matplotlib)
=====================  ===========================================================

Coefficient arrays are highest power first throughout (the ``numpy.roots`` convention).

Examples
--------
>>> import rootlocus
>>> rootlocus.s
s
"""

from __future__ import annotations

import importlib
from typing import Any

from .symbols import s

_LAZY: dict[str, str] = {
    # aircraft
    "longitudinal_matrix": "aircraft",
    "characteristic_polynomial": "aircraft",
    "phugoid_matrix": "aircraft",
    "short_period_matrix": "aircraft",
    "phugoid_polynomial": "aircraft",
    "short_period_polynomial": "aircraft",
    "phugoid_airspeed_approximation": "aircraft",
    "phugoid_table": "aircraft",
    "STABILITY_DERIVATIVES": "aircraft",
    # split
    "split": "split",
    # openloop
    "OpenLoop": "openloop",
    # evans
    "evans_rules": "evans",
    "EvansRules": "evans",
    # routh
    "routh_array": "routh",
    # modes
    "modes": "modes",
    # locus and plot
    "root_locus_map": "locus",
    "LocusData": "locus",
    "root_locus_plot": "plot",
}


def __getattr__(name: str) -> Any:
    module_name = _LAZY.get(name)
    if module_name is None:
        raise AttributeError(f"module 'rootlocus' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module_name}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["s", *_LAZY]
