"""The demo's spoiling of answers (``partly_wrong``): every kind of answer a lesson asks for comes
out wrong, none of them raises (a raising answer cell would be graded ``error``, not ``failed``)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from rootlocus_grader.author.samples import _SPOIL


def _spoil(value):
    namespace: dict = {}
    exec(compile(_SPOIL, "<spoil>", "exec"), namespace)  # noqa: S102 - the kit's own sample code
    return namespace["_spoil"](value)


def test_numbers_lists_and_arrays_are_moved():
    assert _spoil(2.0) == 4.0
    assert _spoil([1.0, (2.0, 0.0)]) == [2.5, [4.0, 1.0]]
    np.testing.assert_array_equal(_spoil(np.array([0.0, 2.0j])), [1.0, 1.0 + 3.0j])


def test_a_figure_is_the_same_figure_with_every_curve_moved():
    figure, (left, right) = plt.subplots(1, 2)
    left.plot([0.0, 1.0], [0.0, 2.0])
    right.plot([-1.0, 0.0, 1.0], [1.0, 0.0, -1.0], ".")
    try:
        assert _spoil(figure) is figure
        assert [list(line.get_ydata()) for axes in figure.get_axes() for line in axes.get_lines()] \
            == [[1.0, 4.0], [2.5, 1.0, -0.5]]
        assert list(left.get_lines()[0].get_xdata()) == [0.0, 1.0]
    finally:
        plt.close(figure)
