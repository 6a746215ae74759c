"""The linearised longitudinal model of an aircraft, its characteristic polynomial and its approximations.

The state is (dV, dgamma, dq, dalpha): airspeed, flight-path angle, pitch rate and angle of
attack perturbations about a nominal flight condition at airspeed ``V_N``. The dynamics are
dx/dt = F dx with the 4x4 matrix of :func:`longitudinal_matrix`, written with dimensional
stability derivatives (``D_V`` = dD/dV divided by the mass, ``M_alpha`` = dM/dalpha divided by
the pitch moment of inertia, and so on; the sign convention makes ``M_q`` and ``M_alpha``
negative for a statically stable, pitch-damped airplane).

The symbols are plain sympy Symbols without assumptions, so ``sympy.Symbol("M_q")`` typed in a
notebook is the very same symbol as :data:`M_q` here.

The characteristic polynomial det(sI - F) (:func:`characteristic_polynomial`) is the lecture's
Delta_Lon(s). Two second-order approximations split it into its two modes: the phugoid
(dV, dgamma) and the short period (dq, dalpha); :func:`second_order_parameters` gives their
natural frequency and damping ratio exactly, and :func:`phugoid_airspeed_approximation`
evaluates the classical airspeed and lift-to-drag estimates of the phugoid.

Examples
--------
>>> from rootlocus.aircraft import characteristic_polynomial, short_period_matrix
>>> short_period_matrix()
Matrix([
[M_q,        M_alpha],
[  1, -L_alpha/V_N]])
>>> characteristic_polynomial(short_period_matrix()).as_expr()
s**2 + s*(L_alpha - M_q*V_N)/V_N + (-L_alpha*M_q - M_alpha*V_N)/V_N
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import sympy

from .errors import (FlightConditionError, MatrixShapeError, NaturalFrequencyError,
                     NonFiniteCoefficientError, NotPolynomialError, PolynomialDegreeError)
from .openloop import as_polynomial
from .scalars import finite_real, finite_reals, not_a_number
from .symbols import s

#: Drag change per unit airspeed change, divided by mass (1/s).
D_V: sympy.Symbol = sympy.Symbol("D_V")
#: Drag change per unit angle of attack, divided by mass (m/s^2 per rad).
D_alpha: sympy.Symbol = sympy.Symbol("D_alpha")
#: Lift change per unit airspeed change, divided by mass (1/s).
L_V: sympy.Symbol = sympy.Symbol("L_V")
#: Lift change per unit angle of attack, divided by mass (m/s^2 per rad).
L_alpha: sympy.Symbol = sympy.Symbol("L_alpha")
#: Pitching moment change per unit airspeed change, divided by the pitch inertia.
M_V: sympy.Symbol = sympy.Symbol("M_V")
#: Pitching moment change per unit angle of attack, divided by the pitch inertia (1/s^2).
M_alpha: sympy.Symbol = sympy.Symbol("M_alpha")
#: Pitching moment change per unit pitch rate, divided by the pitch inertia (1/s): pitch damping.
M_q: sympy.Symbol = sympy.Symbol("M_q")
#: Acceleration of gravity (m/s^2).
g: sympy.Symbol = sympy.Symbol("g")
#: Nominal airspeed (m/s).
V_N: sympy.Symbol = sympy.Symbol("V_N")
#: Lift change per unit pitch rate, divided by mass (usually neglected).
L_q: sympy.Symbol = sympy.Symbol("L_q")
#: Drag change per unit pitch rate, divided by mass (usually neglected).
D_q: sympy.Symbol = sympy.Symbol("D_q")
#: Nominal flight-path angle (rad); zero in level flight.
gamma_N: sympy.Symbol = sympy.Symbol("gamma_N")
#: Pitching moment per unit elevator deflection, divided by the pitch inertia (control derivative).
M_dE: sympy.Symbol = sympy.Symbol("M_dE")
#: Lift per unit elevator deflection, divided by mass (control derivative).
L_dE: sympy.Symbol = sympy.Symbol("L_dE")

#: The nine symbols of the level-flight model, in the order D_V, D_alpha, L_V, L_alpha, M_V,
#: M_alpha, M_q, g, V_N (seven stability derivatives, then gravity and the nominal airspeed).
STABILITY_DERIVATIVES: tuple[sympy.Symbol, ...] = (D_V, D_alpha, L_V, L_alpha, M_V, M_alpha, M_q, g, V_N)

#: Standard acceleration of gravity, m/s^2 (the default of the phugoid airspeed estimates).
STANDARD_GRAVITY: float = 9.80665


def longitudinal_matrix(*, pitch_rate_derivatives: bool = False,
                        flight_path_angle: bool = False) -> sympy.Matrix:
    """The 4x4 longitudinal stability matrix F for the state (dV, dgamma, dq, dalpha).

    Parameters
    ----------
    pitch_rate_derivatives
        Keep the pitch-rate derivatives ``L_q`` and ``D_q``; by default they are zero.
    flight_path_angle
        Keep a nominal flight-path angle ``gamma_N``; by default the flight is level
        (gamma_N = 0, so cos gamma_N = 1 and sin gamma_N = 0).

    Returns
    -------
    sympy.Matrix
        A new 4x4 matrix (callers may modify it freely).

    Notes
    -----
    The rows are the linearised force equations along and normal to the flight path, the pitch
    moment equation, and d(alpha)/dt = q - d(gamma)/dt, which is why the last row is the
    pitch-rate row's 1 minus the flight-path row.

    Examples
    --------
    >>> longitudinal_matrix()
    Matrix([
    [    -D_V, -g,   0,     -D_alpha],
    [ L_V/V_N,  0,   0,  L_alpha/V_N],
    [     M_V,  0, M_q,      M_alpha],
    [-L_V/V_N,  0,   1, -L_alpha/V_N]])
    >>> longitudinal_matrix(pitch_rate_derivatives=True)[3, 2]
    -L_q/V_N + 1
    """
    lq = L_q if pitch_rate_derivatives else sympy.Integer(0)
    dq = D_q if pitch_rate_derivatives else sympy.Integer(0)
    cos_gamma = sympy.cos(gamma_N) if flight_path_angle else sympy.Integer(1)
    sin_gamma = sympy.sin(gamma_N) if flight_path_angle else sympy.Integer(0)
    return sympy.Matrix([
        [-D_V, -g * cos_gamma, -dq, -D_alpha],
        [L_V / V_N, g * sin_gamma / V_N, lq / V_N, L_alpha / V_N],
        [M_V, 0, M_q, M_alpha],
        [-L_V / V_N, -g * sin_gamma / V_N, 1 - lq / V_N, -L_alpha / V_N],
    ])


def characteristic_polynomial(F: Any) -> sympy.Poly:
    """det(sI - F) as a monic ``Poly`` in :data:`rootlocus.s`.

    Parameters
    ----------
    F
        A square matrix: a sympy Matrix, a nested list or a numpy array; entries may be numbers
        or sympy expressions, but must not contain ``s``.

    Returns
    -------
    sympy.Poly
        Monic, of degree n for an n x n matrix.

    Raises
    ------
    MatrixShapeError
        If F is not a non-empty square matrix.
    NotPolynomialError
        If an entry of F contains ``s`` or is not a number or a sympy expression (strings are
        never parsed, booleans and ``None`` are not numbers).
    NonFiniteCoefficientError
        If an entry of F is NaN or infinite.

    Examples
    --------
    >>> characteristic_polynomial([[0, 1], [-2, -3]])
    Poly(s**2 + 3*s + 2, s, domain='ZZ')
    >>> characteristic_polynomial([[1, 2, 3]])
    Traceback (most recent call last):
    ...
    rootlocus.errors.MatrixShapeError: F has shape 1x3; det(sI - F) needs a non-empty square matrix
    """
    matrix = as_square_matrix(F, "F")
    if any(s in entry.free_symbols for entry in matrix):
        raise NotPolynomialError("F contains the Laplace variable s; F must be a constant matrix")
    return sympy.Poly(matrix.charpoly(s).as_expr(), s)


def as_square_matrix(F: Any, where: str) -> sympy.Matrix:
    """``F`` as a new non-empty square sympy Matrix, or an error naming ``where``.

    The entries are read by :func:`as_matrix`.

    Raises
    ------
    MatrixShapeError
        If ``F`` is not a non-empty square matrix.
    NotPolynomialError
        If an entry is not a number or a sympy expression (a string, ``None``, a boolean).
    NonFiniteCoefficientError
        If an entry is NaN or infinite.

    Examples
    --------
    >>> as_square_matrix([[1, 0], [0, 1]], "F").shape
    (2, 2)
    """
    matrix = as_matrix(F, where)
    rows, cols = matrix.shape
    if rows == 0 or rows != cols:
        raise MatrixShapeError(
            f"{where} has shape {rows}x{cols}; det(sI - {where}) needs a non-empty square matrix")
    return matrix


def as_matrix(value: Any, where: str) -> sympy.Matrix:
    """``value`` as a new sympy Matrix whose entries are numbers or expressions, never parsed.

    ``value`` is a sympy Matrix, a 2-D numpy array or a list of rows (lists, tuples, 1-D arrays
    or one-row sympy matrices); a flat list or 1-D array is a column, as ``sympy.Matrix`` makes
    it. An entry is a real number of any numeric type (int, float, Fraction, Decimal, numpy
    scalars, a complex number with no imaginary part) or a sympy expression (symbols allowed,
    not known to be complex); it must be finite.

    Raises
    ------
    MatrixShapeError
        If ``value`` is not one- or two-dimensional (a number, a string, a 3-D array, rows of
        different lengths).
    NotPolynomialError
        If an entry is a string, bytes, ``None``, a boolean or another object that is not a
        number, or is not real.
    NonFiniteCoefficientError
        If an entry is NaN or infinite.

    Examples
    --------
    >>> as_matrix([0, 1], "b").shape
    (2, 1)
    >>> as_matrix([[1, 2], [3, "x"]], "F")
    Traceback (most recent call last):
    ...
    rootlocus.errors.NotPolynomialError: F[1, 1] is the string 'x'; entries are never parsed, pass a number or a sympy expression (sympy.Rational(1, 3), sympy.Symbol('M_q'))
    >>> as_matrix([[float("nan"), 0], [0, 1]], "F")
    Traceback (most recent call last):
    ...
    rootlocus.errors.NonFiniteCoefficientError: F[0, 0] is nan; the entries of a matrix must be finite numbers or sympy expressions
    """
    rows, flat = _rows(value, where)
    entries = [[_entry(item, f"{where}[{i}]" if flat else f"{where}[{i}, {j}]")
                for j, item in enumerate(row)] for i, row in enumerate(rows)]
    if not entries:
        return sympy.zeros(0, 0)
    return sympy.Matrix(entries)


_HOW_TO_PASS_A_MATRIX = "pass a sympy Matrix, a list of rows (a flat list for a vector) or a numpy array"


def _rows(value: Any, where: str) -> tuple[list[list[Any]], bool]:
    """The rows of ``value`` as lists of its raw entries, and whether ``value`` was flat (a flat
    sequence is one column)."""
    if isinstance(value, sympy.MatrixBase):
        return value.tolist(), False
    if isinstance(value, np.ndarray):
        if value.ndim not in (1, 2):
            raise MatrixShapeError(f"{where} is an array of shape {value.shape}; "
                                   f"{_HOW_TO_PASS_A_MATRIX}")
        listed = value.tolist()
        return ([[item] for item in listed], True) if value.ndim == 1 else (listed, False)
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise MatrixShapeError(f"{where} is {_shown(value)}, not a matrix; {_HOW_TO_PASS_A_MATRIX}")
    as_rows = [_row(item) for item in value]
    if not any(row is not None for row in as_rows):
        return [[item] for item in value], True         # a flat list: one column
    if any(row is None for row in as_rows):
        raise MatrixShapeError(f"{where} mixes rows and single entries; {_HOW_TO_PASS_A_MATRIX}")
    if len({len(row) for row in as_rows}) > 1:
        raise MatrixShapeError(f"{where} has rows of different lengths "
                               f"({', '.join(str(len(row)) for row in as_rows)}); every row needs "
                               "as many entries")
    for i, row in enumerate(as_rows):
        for j, item in enumerate(row):
            if _row(item) is not None:
                raise MatrixShapeError(f"{where}[{i}, {j}] is itself a sequence, so {where} has "
                                       f"more than two dimensions; {_HOW_TO_PASS_A_MATRIX}")
    return as_rows, False


def _row(item: Any) -> list[Any] | None:
    """``item`` as a list of entries if it is a row (a sequence, array or sympy matrix), else None."""
    if isinstance(item, sympy.MatrixBase):
        return list(item) if 1 in item.shape else [item]
    if isinstance(item, np.ndarray):
        return item.tolist() if item.ndim == 1 else [item] if item.ndim > 1 else None
    if isinstance(item, Sequence) and not isinstance(item, (str, bytes)):
        return list(item)
    return None


def _entry(value: Any, where: str) -> sympy.Expr:
    """One entry of a matrix as a finite sympy expression, or a narrow error naming ``where``."""
    if isinstance(value, (str, bytes, np.str_, np.bytes_)):
        raise NotPolynomialError(
            f"{where} is the string {value!r}; entries are never parsed, pass a number or a sympy "
            "expression (sympy.Rational(1, 3), sympy.Symbol('M_q'))")
    if not_a_number(value) is not None or value is None or not isinstance(
            value, (numbers.Number, sympy.Expr)):
        raise NotPolynomialError(f"{where} is {_shown(value)}, not a number; pass a number or a "
                                 "sympy expression")
    expr = value if isinstance(value, sympy.Expr) else sympy.sympify(value)
    if expr.has(sympy.nan, sympy.oo, -sympy.oo, sympy.zoo):
        raise NonFiniteCoefficientError(f"{where} is {expr}; the entries of a matrix must be "
                                        "finite numbers or sympy expressions")
    if expr.is_real is False:
        raise NotPolynomialError(f"{where} is {_shown(value)}, which is not real; the entries of a state "
                                 "matrix are real numbers or real sympy expressions")
    return expr


def _shown(value: Any) -> str:
    """``repr(value)``, cut short when it is long."""
    written = repr(value)
    return written if len(written) <= 60 else f"{written[:20]}... ({len(written)} characters)"


def example_quartic() -> sympy.Poly:
    """The lecture's "typical flight condition" Delta_Lon(s), with exact rational coefficients.

    s^4 + 2.57 s^3 + 9.68 s^2 + 0.202 s + 0.145, as printed (to three significant figures) in the
    root-locus lecture of Stengel's Aircraft Flight Dynamics (MAE 331, 2018), where it is
    factored into a phugoid (zeta about 0.068, omega_n about 0.124 rad/s) and a short period
    (zeta about 0.41, omega_n about 3.1 rad/s). The coefficients are kept as exact rationals
    (257/100, 242/25, ...) so that splits and factorisations of it are exact.

    Notes
    -----
    The exact roots give zeta = 0.0692, omega_n = 0.1228 rad/s (phugoid) and zeta = 0.4115,
    omega_n = 3.102 rad/s (short period). The lecture's short-period values are these cut to
    three and two figures; its phugoid values (0.0678, 0.124) are 2 % and 1 % off, so its
    factored form multiplies back to the printed coefficients only approximately (the constant
    term omega_P^2 omega_SP^2 comes out 0.148, not 0.145). Use :func:`rootlocus.modes.modes`
    for the values of this quartic.

    Examples
    --------
    >>> example_quartic()
    Poly(s**4 + 257/100*s**3 + 242/25*s**2 + 101/500*s + 29/200, s, domain='QQ')
    """
    R = sympy.Rational
    return sympy.Poly(s**4 + R(257, 100) * s**3 + R(968, 100) * s**2 + R(202, 1000) * s
                      + R(145, 1000), s)


def example_flight_condition() -> Mapping[sympy.Symbol, sympy.Rational]:
    """A representative flight condition for the lessons: exact numbers for every symbol of F.

    The lecture prints only the coefficients of its example quartic (:func:`example_quartic`),
    not the stability derivatives behind them. These numbers describe a jet transport at
    V_N = 100 m/s (lift-to-drag ratio about 10), obtained as follows: V_N, g = 9.81 m/s^2,
    L_alpha = 125 m/s^2 (so L_alpha/V_N = 1.25 1/s), D_alpha = 0.5 m/s^2 and M_V = 0 were set
    by hand; D_V, L_V, M_q and M_alpha were then solved from the four equations "coefficient of
    det(sI - F) = coefficient of the lecture's quartic" and rounded to four significant figures,
    so that Delta_Lon(s) reproduces 2.57, 9.68, 0.202 and 0.145 to the printed three figures.
    The elevator derivatives M_dE = -5 1/s^2 and L_dE = 10 m/s^2 (per radian) are illustrative
    values of the usual signs, for the pitch-rate loop.

    Returns
    -------
    Mapping
        A read-only mapping from the symbols of this module to sympy Rationals, ready for
        ``F.subs(...)``.

    Examples
    --------
    >>> condition = example_flight_condition()
    >>> condition[V_N], condition[M_q]
    (100, -1301/1000)
    >>> quartic = characteristic_polynomial(longitudinal_matrix().subs(condition))
    >>> [round(float(c), 3) for c in quartic.all_coeffs()]
    [1.0, 2.57, 9.679, 0.202, 0.145]
    """
    R = sympy.Rational
    return MappingProxyType({
        V_N: R(100), g: R(981, 100), L_alpha: R(125), D_alpha: R(1, 2), M_V: R(0),
        D_V: R(1868, 100000), L_V: R(185, 1000), M_q: R(-1301, 1000), M_alpha: R(-7988, 1000),
        M_dE: R(-5), L_dE: R(10),
    })


def phugoid_matrix() -> sympy.Matrix:
    """The 2x2 phugoid approximation for (dV, dgamma): the upper-left block of level-flight F.

    Examples
    --------
    >>> phugoid_matrix()
    Matrix([
    [   -D_V, -g],
    [L_V/V_N,  0]])
    """
    return longitudinal_matrix()[:2, :2]


def short_period_matrix() -> sympy.Matrix:
    """The 2x2 short-period approximation for (dq, dalpha): the lower-right block of level-flight F.

    Examples
    --------
    >>> short_period_matrix()[1, 1]
    -L_alpha/V_N
    """
    return longitudinal_matrix()[2:, 2:]


def short_period_control_vector() -> sympy.Matrix:
    """The elevator column of the short-period model: (M_dE, -L_dE/V_N) for (dq, dalpha).

    Examples
    --------
    >>> short_period_control_vector().T
    Matrix([[M_dE, -L_dE/V_N]])
    """
    return sympy.Matrix([M_dE, -L_dE / V_N])


def phugoid_polynomial() -> sympy.Poly:
    """det(sI - F_phugoid) = s^2 + D_V s + g L_V/V_N.

    Examples
    --------
    >>> phugoid_polynomial().all_coeffs()
    [1, D_V, L_V*g/V_N]
    """
    return characteristic_polynomial(phugoid_matrix())


def short_period_polynomial() -> sympy.Poly:
    """det(sI - F_short_period) = s^2 + (L_alpha/V_N - M_q) s - (M_alpha + M_q L_alpha/V_N).

    Examples
    --------
    >>> [sympy.expand(c) for c in short_period_polynomial().all_coeffs()]
    [1, L_alpha/V_N - M_q, -L_alpha*M_q/V_N - M_alpha]
    """
    return characteristic_polynomial(short_period_matrix())


def second_order_parameters(poly: sympy.Poly | sympy.Expr) -> tuple[sympy.Expr, sympy.Expr]:
    """Natural frequency and damping ratio (omega_n, zeta) of a monic quadratic s^2 + a1 s + a0.

    Matching s^2 + a1 s + a0 with s^2 + 2 zeta omega_n s + omega_n^2 gives omega_n = sqrt(a0)
    and zeta = a1 / (2 sqrt(a0)), exactly (the coefficients are expanded first).

    Parameters
    ----------
    poly
        A monic quadratic in ``s``, as a ``Poly`` or an expression; coefficients may be symbols.

    Returns
    -------
    tuple of sympy.Expr
        (omega_n, zeta).

    Raises
    ------
    PolynomialDegreeError
        If ``poly`` is not of degree 2 or not monic.
    NaturalFrequencyError
        If ``a0`` is known to be zero or negative (no natural frequency).
    NotPolynomialError
        If ``poly`` is not a polynomial in ``s``.

    Examples
    --------
    >>> second_order_parameters(phugoid_polynomial())
    (sqrt(L_V*g/V_N), D_V/(2*sqrt(L_V*g/V_N)))
    >>> second_order_parameters(s**2 + 2*s + 4)
    (2, 1/2)
    """
    quadratic = as_polynomial(poly, "poly", "second_order_parameters(poly)")
    if quadratic.degree() != 2:
        raise PolynomialDegreeError(
            f"{quadratic.as_expr()} has degree {quadratic.degree()}; second_order_parameters "
            "needs a quadratic s**2 + a1*s + a0")
    lead, a1, a0 = (sympy.expand(c) for c in quadratic.all_coeffs())
    if sympy.simplify(lead - 1) != 0:
        raise PolynomialDegreeError(
            f"{quadratic.as_expr()} has leading coefficient {lead}; divide by it first "
            "(second_order_parameters needs a monic quadratic)")
    if a0.is_nonpositive:
        raise NaturalFrequencyError(
            f"{quadratic.as_expr()} has a0 = {a0} <= 0: its roots are real, one of them at or "
            "right of the origin, so it has no natural frequency omega_n = sqrt(a0); its modes "
            "are real (modes(poly) gives their time constants)")
    omega_n = sympy.sqrt(a0)
    return omega_n, a1 / (2 * omega_n)


@dataclass(frozen=True)
class PhugoidApproximation:
    """Phugoid estimates for one airspeed and lift-to-drag ratio (compressibility and T_V neglected).

    Attributes
    ----------
    airspeed : float
        V_N, m/s.
    lift_to_drag : float
        (L/D)_N at the nominal flight condition.
    natural_frequency : float
        omega_n ~ sqrt(2) g / V_N, rad/s.
    period : float
        2 pi / omega_n ~ sqrt(2) pi V_N / g, s (the undamped period).
    damping_ratio : float
        zeta ~ 1 / (sqrt(2) (L/D)_N).
    """

    airspeed: float
    lift_to_drag: float
    natural_frequency: float
    period: float
    damping_ratio: float


def phugoid_airspeed_approximation(airspeed: float, lift_to_drag: float,
                                   g: float = STANDARD_GRAVITY) -> PhugoidApproximation:
    """The airspeed and L/D estimates of the phugoid's frequency, period and damping.

    With lift equal to weight, g L_V / V_N ~ 2 g^2 / V_N^2 and D_V ~ 2 g / (V_N (L/D)), so the
    phugoid approximation gives omega_n ~ sqrt(2) g / V_N, a period 2 pi / omega_n
    ~ sqrt(2) pi V_N / g, and zeta ~ 1 / (sqrt(2) L/D) (see :func:`phugoid_approximate_parameters`
    for the symbolic derivation).

    Parameters
    ----------
    airspeed
        V_N in m/s, positive.
    lift_to_drag
        (L/D)_N, positive.
    g
        Acceleration of gravity, m/s^2.

    Returns
    -------
    PhugoidApproximation

    Raises
    ------
    FlightConditionError
        If any argument is not a positive finite real number (strings are never parsed,
        booleans are not numbers), or the estimates lie beyond double precision's range.

    Examples
    --------
    >>> row = phugoid_airspeed_approximation(100, 10)
    >>> round(row.natural_frequency, 3), round(row.period, 1), round(row.damping_ratio, 3)
    (0.139, 45.3, 0.071)
    """
    speed = _positive(airspeed, "airspeed")
    ratio = _positive(lift_to_drag, "lift_to_drag")
    gravity = _positive(g, "g")
    omega_n = math.sqrt(2.0) * gravity / speed
    period = 2.0 * math.pi / omega_n if omega_n != 0.0 else math.inf
    zeta = 1.0 / (math.sqrt(2.0) * ratio)
    estimates = {"natural frequency": omega_n, "period": period, "damping ratio": zeta}
    beyond = [name for name, value in estimates.items() if not 0.0 < value < math.inf]
    if beyond:
        raise FlightConditionError(
            f"airspeed={speed:g}, lift_to_drag={ratio:g}, g={gravity:g} give a {beyond[0]} beyond "
            "the range of double precision (5e-324 to 1.8e308); pass the flight condition in "
            "ordinary units (m/s and m/s^2)")
    return PhugoidApproximation(airspeed=speed, lift_to_drag=ratio, natural_frequency=omega_n,
                                period=period, damping_ratio=zeta)


def phugoid_table(airspeeds: Sequence[float] = (50, 100, 200, 400),
                  lift_to_drag: Sequence[float] = (5, 10, 20, 40),
                  g: float = STANDARD_GRAVITY) -> tuple[PhugoidApproximation, ...]:
    """One :class:`PhugoidApproximation` per row, pairing ``airspeeds[i]`` with ``lift_to_drag[i]``.

    The defaults are the rows of the lecture's table of phugoid estimates.

    Raises
    ------
    FlightConditionError
        If either is not a flat list or 1-D array of positive finite numbers, or the two differ
        in length.

    Examples
    --------
    >>> [round(row.damping_ratio, 3) for row in phugoid_table()]
    [0.141, 0.071, 0.035, 0.018]
    """
    speeds = finite_reals(airspeeds, "airspeeds", FlightConditionError)
    ratios = finite_reals(lift_to_drag, "lift_to_drag", FlightConditionError)
    if len(speeds) != len(ratios):
        raise FlightConditionError(
            f"{len(speeds)} airspeeds but {len(ratios)} lift-to-drag ratios; give one L/D per airspeed")
    return tuple(phugoid_airspeed_approximation(v, ld, g)
                 for v, ld in zip(speeds.tolist(), ratios.tolist()))


def phugoid_airspeed_substitution(lift_to_drag: sympy.Expr) -> dict[sympy.Symbol, sympy.Expr]:
    """The substitutions {L_V: 2 g / V_N, D_V: 2 g / (V_N (L/D))} behind the phugoid estimates.

    Neglecting compressibility, L_V = C_L rho V_N S / m; with lift equal to weight
    (C_L rho V_N^2 S / 2 = m g) this is 2 g / V_N. Likewise D_V = C_D rho V_N S / m
    = 2 g (C_D / C_L) / V_N (thrust independent of airspeed).

    Parameters
    ----------
    lift_to_drag
        The lift-to-drag ratio: a sympy symbol or expression, or a positive finite real number.

    Raises
    ------
    FlightConditionError
        If ``lift_to_drag`` is a string, a boolean, not a number, not finite, not positive, or
        an expression holding ``s``.

    Examples
    --------
    >>> phugoid_airspeed_substitution(sympy.Symbol("E"))
    {D_V: 2*g/(E*V_N), L_V: 2*g/V_N}
    """
    ratio = _lift_to_drag(lift_to_drag)
    return {D_V: 2 * g / (V_N * ratio), L_V: 2 * g / V_N}


def phugoid_approximate_parameters(lift_to_drag: sympy.Expr) -> tuple[sympy.Expr, sympy.Expr]:
    """(omega_n, zeta) of the phugoid approximation after :func:`phugoid_airspeed_substitution`.

    g, V_N and the symbols of the lift-to-drag ratio are taken as positive, so the square root
    of (g / V_N)^2 that the substitution leaves is g / V_N; nothing else is rewritten (a
    lift-to-drag expression stays as it is given).

    Raises
    ------
    FlightConditionError
        If ``lift_to_drag`` is not a sympy expression or a positive finite real number, as in
        :func:`phugoid_airspeed_substitution`.

    Examples
    --------
    >>> phugoid_approximate_parameters(sympy.Symbol("E"))
    (sqrt(2)*g/V_N, sqrt(2)/(2*E))
    >>> phugoid_approximate_parameters(10)
    (sqrt(2)*g/V_N, sqrt(2)/20)
    """
    omega_n, zeta = second_order_parameters(phugoid_polynomial())
    substitution = phugoid_airspeed_substitution(lift_to_drag)
    return (_as_positive(omega_n.subs(substitution)), _as_positive(zeta.subs(substitution)))


def _as_positive(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` evaluated as if all its symbols were positive, returned in the original symbols.

    sympy's automatic evaluation does the work: sqrt(x**2) is x for a positive x.
    """
    positive = {x: sympy.Dummy(x.name, positive=True) for x in expr.free_symbols}
    back = {dummy: x for x, dummy in positive.items()}
    return expr.subs(positive).subs(back)


def _positive(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise FlightConditionError(f"{name} is {_shown(value)}; it must be a positive real number")
    try:
        float(value)
    except OverflowError:
        raise FlightConditionError(f"{name} is {_shown(value)}, beyond the range of double "
                                   "precision (1.8e308); pass it in ordinary units") from None
    number = finite_real(value, name, FlightConditionError)
    if number <= 0.0:
        raise FlightConditionError(f"{name} is {value!r}; it must be a positive finite number")
    return number


def _lift_to_drag(value: Any) -> sympy.Expr:
    """A lift-to-drag ratio as a sympy expression: a symbol or expression free of ``s`` that is
    not known to be zero or negative, or a positive finite real number (kept exact when it is an
    integer or a fraction)."""
    if isinstance(value, sympy.Basic):
        if not isinstance(value, sympy.Expr) or s in value.free_symbols or value.has(
                sympy.nan, sympy.oo, -sympy.oo, sympy.zoo) or value.is_positive is False:
            raise FlightConditionError(
                f"lift_to_drag is {value}; pass a positive finite number or a sympy symbol for "
                "the lift-to-drag ratio")
        return value
    number = _positive(value, "lift_to_drag")
    if isinstance(value, numbers.Integral):
        return sympy.Integer(int(value))
    if isinstance(value, numbers.Rational):
        return sympy.Rational(int(value.numerator), int(value.denominator))
    return sympy.Float(number)


__all__ = [
    "D_V", "D_alpha", "L_V", "L_alpha", "M_V", "M_alpha", "M_q", "g", "V_N", "L_q", "D_q",
    "gamma_N", "M_dE", "L_dE", "STABILITY_DERIVATIVES", "STANDARD_GRAVITY", "example_flight_condition",
    "longitudinal_matrix", "characteristic_polynomial", "as_matrix", "as_square_matrix", "example_quartic",
    "phugoid_matrix", "short_period_matrix", "short_period_control_vector", "phugoid_polynomial",
    "short_period_polynomial", "second_order_parameters", "PhugoidApproximation",
    "phugoid_airspeed_approximation", "phugoid_table", "phugoid_airspeed_substitution",
    "phugoid_approximate_parameters",
]
