"""The tasks the limited check server runs: a fixed registry of module-level functions.

Examples
--------
>>> sorted(LIMITED_TASKS)
['coefficients', 'equivalence', 'judge', 'numbers']
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from rootlocus_grader.judge.expression import equivalence_task
from rootlocus_grader.judge.polynomial import coefficients_task
from rootlocus_grader.judge.question import judge_encoded
from rootlocus_grader.judge.read import numbers_task

LIMITED_TASKS: Mapping[str, Callable[..., Any]] = MappingProxyType({
    "numbers": numbers_task,
    "coefficients": coefficients_task,
    "equivalence": equivalence_task,
    "judge": judge_encoded,
})
"""Task name -> the module-level function that :func:`rootlocus_grader.judge.limited.run_limited`
runs for it in a time- and memory-limited child; the check server runs no other."""


def warm_up_limited_tasks() -> None:
    """Run each task of :data:`LIMITED_TASKS` once on small fixed values.

    The check server calls it once before it forks any child, so that first-use costs (lazy
    imports of sympy, scipy and the course library, the caches of evalf and of the
    trigonometric functions) are paid there rather than in every child.

    Examples
    --------
    >>> warm_up_limited_tasks()
    """
    import numpy as np
    import sympy

    from rootlocus_grader.judge.registry import build

    x = sympy.Symbol("x")
    LIMITED_TASKS["numbers"]([sympy.sqrt(3) + sympy.E * sympy.I])
    LIMITED_TASKS["coefficients"](5 * x**3 + x / 7 + 2.5, "x")
    LIMITED_TASKS["equivalence"]((x + 2)**2, x**2 + 4 * x + 4, 1e-6)
    LIMITED_TASKS["equivalence"](sympy.sin(x)**2 + sympy.cos(x)**2 + sympy.exp(x),
                                 sympy.exp(x) + 1, 1e-6)
    locus = build("locus", {})
    want = locus.read_reference({"num": [1.0], "den": [1.0, 3.0, 0.0], "sign": 1})
    gains = np.concatenate([[0.0], np.logspace(-2, 2, 50)])
    roots = np.array([np.roots([1.0, 3.0, k]) for k in gains])
    locus.judge({"gains": gains, "roots": roots}, want)
    roots_check = build("roots", {})
    roots_check([1, 2], [2, 1])


__all__ = ["LIMITED_TASKS", "warm_up_limited_tasks"]
