"""rootlocus.assignment chooses as scipy's linear_sum_assignment does, ties included.

Oracle: scipy.optimize.linear_sum_assignment on the same matrices (random, integer-valued with
many equal totals, constant, distances between conjugate pairs, tiny and huge magnitudes).
The tracer must not need scipy.optimize: a fresh interpreter traces loci with breakaways
(ambiguous matches) and with escapes to infinity without importing it.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from rootlocus.assignment import optimal_assignment
from rootlocus.errors import AssignmentCostError


def cost_matrices(seed: int, count: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    matrices = []
    for trial in range(count):
        rows = int(rng.integers(1, 11))
        columns = rows if rng.random() < 0.7 else int(rng.integers(rows, 12))
        kind = trial % 5
        if kind == 0:
            matrix = rng.random((rows, columns))
        elif kind == 1:  # small integers: many optimal matchings of equal cost
            matrix = rng.integers(0, 3, (rows, columns)).astype(float)
        elif kind == 2:  # every matching optimal
            matrix = np.full((rows, columns), 2.5)
        elif kind == 3:  # squared distances to conjugate pairs, as at a breakaway
            pairs = rng.normal(size=columns) + 1j * rng.normal(size=columns)
            targets = np.concatenate([pairs, pairs.conj()])[:columns]
            sources = rng.normal(size=rows) + 0j
            matrix = np.abs(sources[:, None] - targets[None, :]) ** 2
        else:  # values whose sums round, at extreme magnitudes
            matrix = rng.choice([0.1, 0.2, 0.3, 0.30000000000000004], (rows, columns))
            matrix = matrix * rng.choice([1.0, 1e-300, 1e300])
        matrices.append(matrix)
    return matrices


@pytest.mark.parametrize("seed", range(4))
def test_same_assignment_as_scipy_ties_included(seed: int) -> None:
    for matrix in cost_matrices(seed, 1500):
        expected = linear_sum_assignment(matrix)[1]
        got = optimal_assignment(matrix)
        assert got.dtype == np.intp
        assert got.tolist() == expected.tolist(), matrix


def test_the_optimum_is_the_least_total_of_all_permutations() -> None:
    from itertools import permutations

    rng = np.random.default_rng(11)
    for _ in range(200):
        matrix = rng.integers(0, 5, (5, 5)).astype(float)
        best = min(sum(matrix[i, p[i]] for i in range(5)) for p in permutations(range(5)))
        columns = optimal_assignment(matrix)
        assert sorted(columns.tolist()) == list(range(5))
        assert matrix[np.arange(5), columns].sum() == best


def test_empty_and_single_entry() -> None:
    assert optimal_assignment(np.zeros((0, 3))).tolist() == []
    assert optimal_assignment(np.array([[7.0]])).tolist() == [0]


@pytest.mark.parametrize("matrix, words", [
    (np.ones((3, 2)), "at most as many rows as columns"),
    (np.ones(3), "2-D"),
    (np.array([[1.0, np.nan], [0.0, 1.0]]), "NaN or infinite"),
    (np.array([[1.0, np.inf], [0.0, 1.0]]), "NaN or infinite"),
])
def test_bad_cost_matrices_are_named(matrix: np.ndarray, words: str) -> None:
    with pytest.raises(AssignmentCostError, match=words):
        optimal_assignment(matrix)


def test_tracing_never_imports_scipy_optimize() -> None:
    script = (
        "import sys\n"
        "from rootlocus import OpenLoop, root_locus_map\n"
        "from rootlocus.geometry import pair_permutations\n"
        "loops = [([1.0], [1.0, 3.0, 2.0, 0.0]), ([1.0, 0.0], [1.0, 2.57, 9.68, 0.0, 0.145]),\n"
        "         ([1.0, 3.0], [1.0, 1.0, 0.0]), ([-1.0, 0.0, 1.0], [1.0, 3.0, 2.0])]\n"
        "for num, den in loops:\n"
        "    for sign in (1, -1):\n"
        "        root_locus_map(OpenLoop.from_coeffs(num=num, den=den), sign)\n"
        "import numpy\n"
        "tie = pair_permutations(numpy.array([[-1.0 + 0j, 1.0]]), numpy.array([[1j, -1j]]))\n"
        "print(tie.tolist())\n"
        "print(sorted(name for name in sys.modules if name.startswith('scipy.optimize')))\n"
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True)
    tie, imported = run.stdout.splitlines()
    # all four squared distances are 2: the matching scipy picks for a tied matrix
    assert tie == str([linear_sum_assignment(np.full((2, 2), 2.0))[1].tolist()])
    assert imported == "[]", run.stdout
