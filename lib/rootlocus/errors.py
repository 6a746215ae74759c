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


class LocusSignError(RootLocusError):
    """The sign of the gain was given as something other than +1 (k > 0) or -1 (k < 0)."""


class UndefinedGainError(RootLocusError):
    """The gain -d(s0)/n(s0) or the phase of n(s0)/d(s0) was asked at a root of n(s) or d(s)."""


# --- model, split, modes, responses and feedback ---


class ParameterNotFoundError(RootLocusError):
    """The parameter to split on does not occur in the polynomial (or cancels out of it)."""


class InvalidParameterError(RootLocusError):
    """The parameter is neither a symbol nor a single product/ratio of symbols such as L_alpha/V_N."""


class MatrixShapeError(RootLocusError):
    """A matrix (or vector) has the wrong shape: not square, not 2x2 where 2x2 is needed, ..."""


class PolynomialDegreeError(RootLocusError):
    """A polynomial has the wrong degree (or is not monic) for what was asked of it."""


class NaturalFrequencyError(RootLocusError):
    """A quadratic s^2 + a1 s + a0 with a0 <= 0 has no natural frequency (its roots are real,
    one at or right of the origin)."""


class UnpairedRootError(RootLocusError):
    """A complex root was given without its complex conjugate."""


class ModeIdentificationError(RootLocusError):
    """Modes cannot be named as asked: no two oscillatory pairs in a quartic, no quadratic of a real mode."""


class DefectiveMatrixError(RootLocusError):
    """A matrix has too few independent eigenvectors for a modal (eigenvector) superposition."""


class FlightConditionError(RootLocusError):
    """A flight condition (airspeed, lift-to-drag ratio, g) is not a positive finite number."""


class InvalidGainsError(RootLocusError):
    """Explicit gains for a root locus are empty, not finite, of the wrong sign or out of order."""


class DegenerateLocusError(RootLocusError):
    """d(s) is a constant multiple of n(s), so d(s) + k n(s) vanishes identically at one gain."""


class InvalidRootError(RootLocusError):
    """A root or point of the s-plane given to the library is not a finite number (or no sequence
    of them was given)."""


# --- design pictures, requirements and the gain slider ---


class RequirementError(RootLocusError):
    """A handling-qualities requirement was asked for a level or category that has none, or a band
    was given with bounds out of order."""


class InvalidTimesError(RootLocusError):
    """Times for a response are empty, not finite, negative or not increasing."""


class ResponseKindError(RootLocusError):
    """A response was asked for of a kind the library does not compute (neither the free
    response to an initial condition nor the step response)."""


# --- variants of the flight condition ---


class VariantError(RootLocusError):
    """A variant family, a parameter range, a student id or a course secret is unusable for
    drawing per-student flight conditions."""


class VariantFamilyTooTightError(VariantError):
    """No draw of a variant family kept the lessons' story within the allowed number of tries:
    the ranges or the story bounds leave too few acceptable flight conditions."""


# --- coefficients and ranges a locus cannot use ---


class NonFiniteCoefficientError(NotPolynomialError):
    """A coefficient is NaN or infinite (a float or a sympy value such as ``nan``, ``oo``, ``zoo``)."""


class ArgumentTypeError(TypeError):
    """A function was given a value of the wrong type where it needs one of the library's own
    objects (an :class:`~rootlocus.openloop.OpenLoop`, the data a computation returned) or a
    matplotlib Axes; the message names the function, what it takes and how to make one.

    A TypeError rather than a :class:`RootLocusError`: the value is of the wrong type, not a
    wrong value of the right type.
    """


class NotOpenLoopError(ArgumentTypeError):
    """Something other than an :class:`~rootlocus.openloop.OpenLoop` was given where one is needed."""


class LocusRangeError(RootLocusError):
    """A locus needs gains or roots beyond the range of double precision, even after rescaling."""


class AssignmentCostError(RootLocusError):
    """A cost matrix for an optimal assignment is not 2-D with at most as many rows as columns,
    or holds NaN or infinite entries."""


class TickMarksError(RootLocusError):
    """Tick places or labels given for a figure's axes do not fit together: labels without
    places, a different number of labels than places, or places that are not finite numbers."""


class InvalidToleranceError(RootLocusError):
    """A tolerance is not a finite number at least zero (NaN, infinite, negative, complex, a
    boolean, an array or a symbol)."""


class PlotOptionError(RootLocusError):
    """An option of a picture (a flag such as ``legend``, a text such as ``title``, a colour, a
    radius, a view) is not of the kind it takes: the message names the option and what to pass."""
