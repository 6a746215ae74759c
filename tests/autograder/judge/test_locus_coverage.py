"""The locus coverage measure depends on the points drawn on the locus, not on where they fall.

More points on the locus never cover less (exactly, sample by sample, for any superset of a
scatter's points, and for a line refined by more gains), and a logarithmic sampling of ten
or more gains per decade draws every branch of the lecture's loci wherever its gains fall.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rootlocus.geometry import closed_loop_roots
from rootlocus_grader.codec import AxesData, FigureData, LineData
from rootlocus_grader.judge.coverage import covered
from rootlocus_grader.judge.locus import LOCUS_COVER_FACTOR, _followed
from rootlocus_grader.judge.registry import build

QUARTIC_A0 = {"num": [1.0], "den": [1.0, 2.57, 9.68, 0.202, 0.0], "sign": 1}
QUARTIC_A1 = {"num": [1.0, 0.0], "den": [1.0, 2.57, 9.68, 0.0, 0.145], "sign": 1}
LOOPS = [QUARTIC_A0, QUARTIC_A1, {**QUARTIC_A1, "sign": -1}]
TOLERANCE = 0.02


def _roots(reference, gains):
    num, den = np.array(reference["num"]), np.array(reference["den"])
    padded = np.concatenate([np.zeros(len(den) - len(num)), num])
    return np.sort(closed_loop_roots(padded, den, reference["sign"] * gains), axis=1)


def _figure(lines) -> FigureData:
    return FigureData(axes=(AxesData(lines=tuple(LineData(x=np.real(line), y=np.imag(line),
                                                          label="") for line in lines),
                                     xlabel="Re", ylabel="Im"),))


def _drawn(reference, marks, lines=()):
    """The samples of the reference that ``marks`` and the steps of ``lines`` draw."""
    want = build("locus", {}).read_reference(reference)
    froms = np.concatenate([line[:-1] for line in lines]) if lines else marks[:0]
    tos = np.concatenate([line[1:] for line in lines]) if lines else marks[:0]
    return covered(want.true.samples, marks, froms, tos, LOCUS_COVER_FACTOR * TOLERANCE,
                   want.true.s_floor)


@pytest.mark.parametrize("reference", LOOPS)
def test_a_superset_of_points_on_the_locus_never_covers_less(reference):
    rng = np.random.default_rng(7)
    gains = np.concatenate([[0.0], np.logspace(-4, 4, 2000)])
    points = _roots(reference, gains).ravel()
    for _ in range(20):
        fewer = points[rng.random(len(points)) < rng.uniform(0.005, 0.2)]
        more = np.concatenate([fewer, points[rng.random(len(points)) < rng.uniform(0, 0.1)]])
        small, large = _drawn(reference, fewer), _drawn(reference, more)
        assert np.all(large >= small)
        assert np.sum(large) >= np.sum(small)


@pytest.mark.parametrize("reference", LOOPS)
def test_lines_refined_by_more_gains_never_cover_less(reference):
    """Each branch followed through the roots, as a student's lines, before and after gains
    are added between the old ones (the old gains kept)."""
    rng = np.random.default_rng(11)
    for _ in range(10):
        coarse = np.concatenate([[0.0], np.sort(10.0 ** rng.uniform(-4, 4, rng.integers(20, 200)))])
        fine = np.unique(np.concatenate([coarse, 10.0 ** rng.uniform(-4, 4, 300)]))
        drawn = []
        for gains in (coarse, fine):
            tracked = _followed(_roots(reference, gains))
            lines = [tracked[:, j] for j in range(tracked.shape[1])]
            drawn.append(_drawn(reference, tracked.ravel(), lines))
        assert np.all(drawn[1] >= drawn[0])


@pytest.mark.parametrize("reference", LOOPS)
@settings(max_examples=12, deadline=None)
@given(density=st.floats(10.0, 320.0), offset=st.floats(0.0, 1.0), jitter=st.floats(0.0, 0.3),
       seed=st.integers(0, 2**16))
def test_ten_or_more_log_gains_per_decade_draw_every_branch_wherever_they_fall(
        reference, density, offset, jitter, seed):
    steps = np.arange(int(8 * density) + 1) + offset
    steps = steps + np.random.default_rng(seed).uniform(-jitter, jitter, len(steps))
    gains = np.unique(np.concatenate([[0.0], 10.0 ** (-4 + steps / density)]))
    roots = _roots(reference, gains)
    check = build("locus", {})
    for answer in ({"gains": reference["sign"] * gains, "roots": roots},
                   _figure(list(roots.T)), _figure([roots.ravel()])):
        assert check(answer, reference).fraction == 1.0
