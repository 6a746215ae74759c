"""Lesson 2 finds the j-omega crossings by elimination; the full system, solved by sympy, agrees.

The lesson's given cells are executed here (the setup, the quartic, the split and the crossing
cell), and what they computed cheaply is checked against the expensive general route: sympy's
``solve`` on real and imaginary parts together, for the symbolic quartic and for the numbers.
"""

from __future__ import annotations

import gc
from pathlib import Path

import matplotlib
import nbformat
import numpy as np
import sympy as sp

LESSON = next((Path(__file__).resolve().parents[2] / "lessons").glob("02_*.ipynb"))


def _run_cells(cell_ids: list[str]) -> dict:
    nb = nbformat.read(LESSON, as_version=4)
    sources = {cell.get("id"): cell.source for cell in nb.cells}
    namespace: dict = {"display": lambda *args, **kwargs: None}
    frozen = gc.get_freeze_count()
    with np.printoptions(), matplotlib.rc_context():
        for cell_id in cell_ids:
            source = "\n".join(line for line in sources[cell_id].splitlines() if not line.startswith("%"))
            exec(compile(source, f"<{cell_id}>", "exec"), namespace)  # noqa: S102 - the kit's own lesson
    if not frozen:      # the setup cell freezes its kernel's heap; this process is the test run's
        gc.unfreeze()
    return namespace


def test_lesson2_crossings_by_elimination_are_the_solutions_of_the_whole_system():
    ns = _run_cells(["41b396f8", "dcdaa6a9", "e6ba6be9", "f737b3e1"])
    omega, k = ns["omega"], ns["k"]
    full = sp.solve([ns["real_part"], ns["imag_part"]], [omega, k], dict=True)
    key = lambda solution: sp.default_sort_key(solution[omega])  # noqa: E731
    assert len(ns["crossing"]) == len(full) == 2
    for mine, theirs in zip(sorted(ns["crossing"], key=key), sorted(full, key=key)):
        assert set(mine) == {omega, k}
        assert sp.simplify(mine[omega] - theirs[omega]) == 0 and sp.simplify(mine[k] - theirs[k]) == 0
    a_1, a_2, a_3 = ns["a_1"], ns["a_2"], ns["a_3"]
    (upper,) = [c for c in ns["crossing"] if c[omega].subs(ns["values"]).is_positive]
    assert sp.simplify(upper[k] - a_1 * (a_2 * a_3 - a_1) / a_3**2) == 0     # the text's formula
    assert ns["stable_a0"] == sp.Interval.open(0, upper[k].subs(ns["values"]))


def test_lesson2_q10_solution_by_elimination_matches_the_whole_system():
    ns = _run_cells(["41b396f8", "dcdaa6a9", "e6ba6be9", "584a7614", "f737b3e1", "72993d16"])
    omega, k = ns["omega"], ns["k"]
    full = sorted((float(sol[omega]), float(sol[k]))
                  for sol in sp.solve([ns["re_a1"], ns["im_a1"]], [omega, k], dict=True))
    mine = [(ns["omega_ph_cross"], ns["a1_min"]), (ns["omega_sp_cross"], ns["a1_max"])]
    assert np.allclose(mine, full, rtol=1e-12, atol=0)
