"""The feedback plot draws loci as points: roots listed out of branch order draw no chords."""

from __future__ import annotations

import io

import matplotlib.image
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rootlocus_grader.report.figures import REFERENCE_COLOUR, STUDENT_COLOUR, locus_png, thinned
from rootlocus_grader.report.records import Curve, LocusPicture


def _close_to(pixels: np.ndarray, colour: str) -> np.ndarray:
    rgb = np.array([int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return np.abs(pixels[..., :3] - rgb).max(axis=2) < 0.12


def test_roots_that_swap_branches_are_not_joined_across_the_plane():
    # each "curve" hops between two far-apart vertical branches at every point, as a
    # column of numpy.roots output does where two roots trade places
    t = np.linspace(-1.0, 1.0, 400)
    hop = np.where(np.arange(t.size) % 2 == 0, -10.0, 10.0)
    picture = LocusPicture(reference=(Curve(tuple(hop), tuple(t)),),
                           student=(Curve(tuple(-hop[::9]), tuple(t[::9])),))
    pixels = matplotlib.image.imread(io.BytesIO(locus_png(picture)), format="png")
    blue, red = _close_to(pixels, REFERENCE_COLOUR), _close_to(pixels, STUDENT_COLOUR)
    columns = np.nonzero(blue.any(axis=0))[0]
    assert blue.sum() > 500 and red.sum() > 50          # both loci are drawn
    middle = (columns.min() + columns.max()) // 2
    between = blue[:, middle - 40:middle + 40].sum()
    assert between < 150       # nothing between the branches but, maybe, the legend's marker


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), min_size=1,
                max_size=200),
       st.floats(1e-3, 10.0))
def test_thinning_keeps_one_point_per_box_and_drops_none_alone_in_its_box(points, size):
    x, y = (np.array(column) for column in zip(*points))
    kept_x, kept_y = thinned(x, y, (size, size))
    def box(a, b):
        return (np.floor((a - x.min()) / size), np.floor((b - y.min()) / size))

    boxes = set(zip(*box(x, y)))
    kept = list(zip(*box(kept_x, kept_y)))
    assert len(kept) == len(set(kept)) == len(boxes)    # one point per occupied box
    assert set(zip(kept_x.tolist(), kept_y.tolist())) <= set(zip(x.tolist(), y.tolist()))
