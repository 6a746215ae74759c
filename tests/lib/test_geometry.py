"""Closed-loop roots from estimates agree with eigenvalues; bad estimates fall back to them."""

from __future__ import annotations

import numpy as np
import pytest

from rootlocus.geometry import (
    FEW_REORDERINGS,
    POLISH_MIN_ROWS,
    closed_loop_roots,
    follow_branches,
    pair_permutations,
)


def matched_error(roots: np.ndarray, reference: np.ndarray) -> float:
    """Largest relative distance between two root sets, row by row, after optimal matching."""
    permutations = pair_permutations(reference, roots)
    matched = np.take_along_axis(roots, permutations, axis=1)
    finite = np.isfinite(reference)
    assert np.array_equal(finite, np.isfinite(matched))
    return float(np.max(np.abs(matched[finite] - reference[finite])
                        / np.maximum(np.abs(reference[finite]), 1e-300)))


def test_polished_estimates_match_eigenvalues() -> None:
    den, num = np.array([1.0, 2.57, 9.68, 0.0, 0.145]), np.array([0.0, 0.0, 0.0, 1.0, 0.0])
    gains = np.geomspace(1e-3, 1e4, 4 * POLISH_MIN_ROWS)
    reference = closed_loop_roots(num, den, gains)
    rng = np.random.default_rng(3)
    estimates = reference * (1 + 0.01 * (rng.normal(size=reference.shape)
                                         + 1j * rng.normal(size=reference.shape)))
    assert matched_error(closed_loop_roots(num, den, gains, near=estimates), reference) < 1e-9


def test_useless_estimates_fall_back_to_eigenvalues() -> None:
    den, num = np.array([1.0, 3.0, 2.0, 0.0]), np.array([0.0, 0.0, 0.0, 1.0])
    gains = np.linspace(0.1, 50.0, 2 * POLISH_MIN_ROWS)
    reference = closed_loop_roots(num, den, gains)
    # every estimate on one root: Newton cannot find the others, the backward check sees it
    collapsed = np.repeat(reference[:, :1], 3, axis=1)
    assert matched_error(closed_loop_roots(num, den, gains, near=collapsed), reference) < 1e-12
    nan_rows = reference.copy()
    nan_rows[::3] = np.nan
    assert matched_error(closed_loop_roots(num, den, gains, near=nan_rows), reference) < 1e-9


def test_rows_whose_degree_drops_keep_their_infinite_roots() -> None:
    den, num = np.array([1.0, 3.0, 2.0]), np.array([-1.0, 0.0, 1.0])  # escape at K = 1
    gains = np.linspace(0.0, 2.0, 2 * POLISH_MIN_ROWS + 1)
    assert 1.0 in gains
    reference = closed_loop_roots(num, den, gains)
    assert np.isinf(reference[gains == 1.0]).sum() == 1
    estimates = np.where(np.isfinite(reference), reference, 5.0) * 1.001
    roots = closed_loop_roots(num, den, gains, near=estimates)
    assert matched_error(roots, reference) < 1e-9


def test_polished_roots_are_exact_conjugate_pairs_and_exact_reals() -> None:
    den, num = np.array([1.0, 3.0, 2.0, 0.0]), np.array([0.0, 0.0, 0.0, 1.0])
    gains = np.linspace(0.05, 20.0, 2 * POLISH_MIN_ROWS)
    reference = closed_loop_roots(num, den, gains)
    # estimates off the real axis for the real roots, and not conjugate for the pairs
    estimates = reference + 1e-3 * (1 + 2j)
    roots = closed_loop_roots(num, den, gains, near=estimates)
    assert matched_error(roots, reference) < 1e-9
    for row in roots:
        assert sorted(row.tolist(), key=lambda z: (z.real, z.imag)) == \
            sorted(row.conj().tolist(), key=lambda z: (z.real, z.imag))
    assert (roots.imag == 0).sum() == (reference.imag == 0).sum()


def _composed_row_by_row(roots: np.ndarray, permutations: np.ndarray) -> np.ndarray:
    """follow_branches' definition, one row at a time."""
    index = np.lexsort((roots[0].imag, roots[0].real))
    rows = [roots[0][index]]
    for i, permutation in enumerate(permutations):
        index = permutation[index]
        rows.append(roots[i + 1][index])
    return np.array(rows)


@pytest.mark.parametrize("reorderings", [0, 1, 5, FEW_REORDERINGS, FEW_REORDERINGS + 1, 199])
def test_follow_branches_composes_few_and_many_reorderings_alike(reorderings: int) -> None:
    rng = np.random.default_rng(reorderings)
    roots = rng.normal(size=(200, 4)) + 1j * rng.normal(size=(200, 4))
    permutations = np.tile(np.arange(4), (199, 1))
    for row in rng.choice(199, size=reorderings, replace=False):
        permutations[row] = rng.permutation(4)
        while (permutations[row] == np.arange(4)).all():
            permutations[row] = rng.permutation(4)
    followed = follow_branches(roots, permutations)
    assert np.array_equal(followed, _composed_row_by_row(roots, permutations))


def test_follow_branches_of_one_row_sorts_it() -> None:
    roots = np.array([[2.0 + 1j, -1.0, 2.0 - 1j]])
    assert follow_branches(roots, np.zeros((0, 3), dtype=np.intp)).tolist() == [
        [-1.0 + 0j, 2.0 - 1j, 2.0 + 1j]]


@pytest.mark.parametrize("order", [1, 2, 4, 62, 63, 70])
def test_rows_that_are_not_permutations_are_found_at_any_degree(order: int) -> None:
    from rootlocus.geometry import _not_permutations

    rng = np.random.default_rng(order)
    choice = np.array([rng.permutation(order) for _ in range(40)])
    broken = [3, 17, 39] if order > 1 else []
    for row in broken:
        choice[row, 0] = choice[row, -1] if order > 1 else 0
    assert _not_permutations(choice).tolist() == broken
