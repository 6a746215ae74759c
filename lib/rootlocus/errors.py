"""Exception types of the ``rootlocus`` library, all narrow subclasses of ValueError.

Each message names what was wrong with the input and what to do instead.
Modules add their own types here, so a user finds every error of the library in one place.
"""

from __future__ import annotations


class RootLocusError(ValueError):
    """Base class of every input error raised by the ``rootlocus`` library."""


class NotPolynomialError(RootLocusError):
    """An input that should be a polynomial in ``s`` is not one (for example ``1/s`` or ``sin(s)``)."""


class ZeroDenominatorError(RootLocusError):
    """The denominator polynomial d(s) of an open loop is identically zero."""


class ImproperSystemError(RootLocusError):
    """deg n(s) > deg d(s): the open loop k n(s)/d(s) is improper and has no root locus of n branches."""


class NonlinearParameterError(RootLocusError):
    """The parameter does not enter the polynomial affinely, so it cannot be split as d(s) + k n(s)."""


class SymbolicCoefficientsError(RootLocusError):
    """A numeric result (roots, gains, angles) was asked of a system whose coefficients hold symbols."""


class NotSISOError(RootLocusError):
    """A python-control system with more than one input or output was given where SISO is needed."""
