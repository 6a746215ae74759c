"""Damping ratio and natural frequency of every closed-loop root along a locus.

For a feedback design the question is not where the roots are but what they mean: each root
lambda = mu + j nu of d(s) + k n(s) has the natural frequency omega_n = |lambda| and the damping
ratio zeta = -mu / |lambda| (see :mod:`rootlocus.modes`). :func:`damping_sweep` evaluates both
along the branches of a computed locus, so that the gain meeting a requirement can be read off
a plot of zeta against k.

Examples
--------
>>> from rootlocus import OpenLoop, root_locus_map, s
>>> sweep = damping_sweep(root_locus_map(OpenLoop(num=1, den=s * (s + 2)), gains=[0, 1, 2]))
>>> sweep.damping[2].round(6).tolist(), sweep.frequency[2].round(6).tolist()
([0.707107, 0.707107], [1.414214, 1.414214])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arguments import require
from .locus import LocusData


@dataclass(frozen=True, eq=False)
class DampingSweep:
    """zeta and omega_n of each branch of a locus, at each of its gains.

    Attributes
    ----------
    data : LocusData
        The locus the numbers belong to.
    gains : numpy.ndarray
        Shape (m,), the locus' gains.
    damping : numpy.ndarray
        Shape (m, n): zeta = -Re(lambda)/|lambda| of branch j at gain i; ``nan`` for a root at the
        origin or at infinity.
    frequency : numpy.ndarray
        Shape (m, n): omega_n = |lambda|; ``nan`` at infinity.
    oscillatory : numpy.ndarray
        Shape (m, n), bool: the root has a nonzero imaginary part (it belongs to a pair).
    """

    data: LocusData
    gains: np.ndarray
    damping: np.ndarray
    frequency: np.ndarray
    oscillatory: np.ndarray

    def __repr__(self) -> str:
        """A one-line summary; the arrays are the attributes.

        Examples
        --------
        >>> from rootlocus import OpenLoop, root_locus_map, s
        >>> damping_sweep(root_locus_map(OpenLoop(num=1, den=s**2 + 2*s + 4), gains=[0, 1, 2]))
        <DampingSweep of k > 0: 3 gains, 2 branches>
        """
        gains, branches = self.damping.shape
        side = ">" if self.data.sign > 0 else "<"
        return f"<DampingSweep of k {side} 0: {gains} gains, {branches} branches>"


def damping_sweep(data: LocusData) -> DampingSweep:
    """zeta and omega_n of every root of a computed locus.

    Parameters
    ----------
    data
        A locus from :func:`rootlocus.locus.root_locus_map`.

    Returns
    -------
    DampingSweep

    Examples
    --------
    >>> from rootlocus import OpenLoop, root_locus_map, s
    >>> sweep = damping_sweep(root_locus_map(OpenLoop(num=1, den=s**2 + 2*s + 4), gains=[0]))
    >>> sweep.damping[0].tolist(), sweep.frequency[0].tolist(), sweep.oscillatory[0].tolist()
    ([0.5, 0.5], [2.0, 2.0], [True, True])
    """
    require(data, LocusData, "damping_sweep", "make one with root_locus_map(openloop)")
    roots = data.roots
    finite = np.isfinite(roots)
    frequency = np.where(finite, np.abs(np.where(finite, roots, 0.0)), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        damping = np.where(finite & (frequency > 0), -np.where(finite, roots, 0.0).real / frequency,
                           np.nan)
    scale = max(float(data.scale), 1.0)
    oscillatory = finite & (np.abs(np.where(finite, roots, 0.0).imag) > 1e-9 * scale)
    return DampingSweep(data=data, gains=data.gains, damping=damping, frequency=frequency,
                        oscillatory=oscillatory)


__all__ = ["DampingSweep", "damping_sweep"]
