"""Where the ticks of the course's axes go, and how a decade is written (no mathtext)."""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import Locator, LogLocator, MaxNLocator


TICKS = 6
"""At most this many intervals between major ticks on a linear axis of the course's figures
(matplotlib's default fills a wide axis with ten or more): tick labels are the text a figure
spends most of its drawing time on, and their cost grows with every character drawn."""


def inside_view(ticks: np.ndarray, vmin: float, vmax: float) -> np.ndarray:
    """The ticks between ``vmin`` and ``vmax`` (either order), ends included to within rounding.

    Examples
    --------
    >>> inside_view(np.array([-8.0, -6.0, 0.0, 2.0, 4.0]), 2.1, -7.3).tolist()
    [-6.0, 0.0, 2.0]
    """
    low, high = sorted((vmin, vmax))
    slack = 1e-10 * max(high - low, abs(low), abs(high), 1e-300)
    return ticks[(ticks >= low - slack) & (ticks <= high + slack)]


class ViewTicks(MaxNLocator):
    """At most :data:`TICKS` intervals at matplotlib's usual round steps, as
    :class:`~matplotlib.ticker.MaxNLocator` places them, but only the ticks inside the view.

    matplotlib makes a tick (two lines and two texts) and formats a label for every location a
    locator returns, and then draws only those inside the view; MaxNLocator returns one more at
    each end, so a third of that work was never seen.

    Examples
    --------
    >>> ViewTicks().tick_values(-7.3, 2.1).tolist()
    [-6.0, -4.0, -2.0, 0.0, 2.0]
    >>> MaxNLocator(nbins=TICKS, steps=[1, 2, 2.5, 5, 10]).tick_values(-7.3, 2.1).tolist()
    [-8.0, -6.0, -4.0, -2.0, 0.0, 2.0, 4.0]
    """

    def __init__(self) -> None:
        super().__init__(nbins=TICKS, steps=[1, 2, 2.5, 5, 10])

    def tick_values(self, vmin: float, vmax: float) -> np.ndarray:
        return inside_view(super().tick_values(vmin, vmax), vmin, vmax)


class DecadeTicks(LogLocator):
    """Major ticks of a log axis at whole decades inside the view, at most :data:`TICKS` of
    them (every second or third decade on a wide axis).

    Examples
    --------
    >>> DecadeTicks().tick_values(0.03, 2000.0).tolist()
    [0.1, 1.0, 10.0, 100.0, 1000.0]
    >>> DecadeTicks().tick_values(1e-6, 1e4).tolist()
    [1e-06, 0.0001, 0.01, 1.0, 100.0, 10000.0]
    """

    def __init__(self) -> None:
        super().__init__(base=10.0, subs=(1.0,), numticks=TICKS + 1)

    def tick_values(self, vmin: float, vmax: float) -> np.ndarray:
        low, high = sorted((vmin, vmax))
        if not (np.isfinite(low) and np.isfinite(high)) or high <= 0:
            return np.array([])
        low = max(low, high * 1e-300)
        first, last = int(np.ceil(np.log10(low) - 1e-9)), int(np.floor(np.log10(high) + 1e-9))
        step = max(1, int(np.ceil((last - first) / TICKS)))
        return 10.0 ** np.arange(first, last + 1, step, dtype=float)


class BetweenDecades(LogLocator):
    """Minor ticks of a log axis at 2 and 5 times each decade inside the view, where the view
    spans at most three decades (on a wider axis the decades alone are read).

    Examples
    --------
    >>> BetweenDecades().tick_values(0.3, 20.0).tolist()
    [0.5, 2.0, 5.0, 20.0]
    >>> BetweenDecades().tick_values(1e-3, 1e4).tolist()
    []
    """

    def __init__(self) -> None:
        super().__init__(base=10.0, subs=(2.0, 5.0))

    def tick_values(self, vmin: float, vmax: float) -> np.ndarray:
        low, high = sorted((vmin, vmax))
        if not (np.isfinite(low) and np.isfinite(high)) or high <= 0:
            return np.array([])
        low = max(low, high * 1e-300)
        if np.log10(high) - np.log10(low) > 3.0:
            return np.array([])
        decades = 10.0 ** np.arange(np.floor(np.log10(low)), np.ceil(np.log10(high)) + 1)
        ticks = np.outer(decades, [2.0, 5.0]).ravel()
        return ticks[(ticks >= low) & (ticks <= high)]


class GivenTicks(Locator):
    """Ticks at the places given, only those inside the view (matplotlib's own fixed ticks are
    made, as Tick objects, at every place given, and drawn only inside the view).

    Examples
    --------
    >>> GivenTicks([50.0, 100.0, 200.0, 400.0]).tick_values(40.0, 300.0).tolist()
    [50.0, 100.0, 200.0]
    """

    def __init__(self, values) -> None:  # noqa: ANN001 - any sequence of numbers
        self.values = np.sort(np.asarray(values, dtype=float).ravel())

    def __call__(self) -> np.ndarray:
        return self.tick_values(*self.axis.get_view_interval())

    def tick_values(self, vmin: float, vmax: float) -> np.ndarray:
        return inside_view(self.values, vmin, vmax)


def decade_label(value: float, position: int | None = None) -> str:
    """A decade as plain text ("0.01", "1", "1000", "1e+06"), no mathtext to parse.

    Examples
    --------
    >>> [decade_label(v) for v in (1e-5, 0.01, 1.0, 1000.0, 1e6)]
    ['1e-05', '0.01', '1', '1000', '1e+06']
    """
    return f"{value:g}"


__all__ = ["TICKS", "BetweenDecades", "DecadeTicks", "GivenTicks", "ViewTicks", "decade_label",
           "inside_view"]
