"""Structure of a linear system (A, B, C, D): spectral abscissa, invariant zeros, Markov
parameters and relative degree, PBH controllability and observability.

Numerical care: every rank or zero decision is made on a *balanced* system
(:func:`railcar.lti.balance.balance_state_space`, which leaves eigenvalues, zeros and Markov
parameters unchanged) with tolerances that are relative and named below. No Kalman rank test is
used: on a 34-state model in SI units the controllability matrix spans dozens of orders of
magnitude and its numerical rank is meaningless.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import RelativeDegreeError, ValidationError
from ..units import as_array, as_integer, as_non_negative, as_real
from .balance import balance_state_space, state_space_arrays

__all__ = [
    "MARGINAL_RTOL",
    "MARKOV_ROUNDING_FACTOR",
    "PBH_RTOL",
    "SINGULAR_CONDITION",
    "ZERO_REAL_RTOL",
    "RelativeDegree",
    "controllability_margin",
    "equilibrated_condition_number",
    "in_open_left_half_plane",
    "invariant_zeros_of",
    "marginal_tolerance",
    "markov_parameters",
    "observability_margin",
    "relative_degree_of",
    "spectral_abscissa",
    "stability_class",
]

#: Machine precision of float64.
EPS = float(np.finfo(float).eps)

#: A Markov parameter entry is taken as zero when it is below this multiple of
#: the floating-point rounding bound ``n eps (|C| |A|^(k-1) |B|)_ij`` of its own
#: computation: structural zeros sit at or below that bound, physical terms far above.
MARKOV_ROUNDING_FACTOR = 1.0e3

#: H_rho is called singular when its condition number, after row and column
#: equilibration, exceeds this (about 1e4 times the reciprocal of machine precision).
SINGULAR_CONDITION = 1.0e12

#: PBH: a mode is uncontrollable (unobservable) when the smallest singular value
#: of [lambda I - A, B] (of [lambda I - A; C]) on the balanced, input/output-normalised
#: system is below this fraction of the matrix's norm. Rounding puts a truly rank
#: deficient pencil near n eps ~ 1e-14; the weakest genuine modes of the railcar sit
#: many orders above this threshold (see ``controllability_margin``).
PBH_RTOL = 1.0e-10

#: An eigenvalue within ``MARGINAL_RTOL ||A||`` of the imaginary axis (1-norm of the balanced A) is
#: marginal: rounding cannot tell its sign. A double eigenvalue at zero (a free lateral drift with
#: no conicity and no gravitational stiffness) is moved by about ``sqrt(eps) ||A||``, far more than
#: the ``eps ||A||`` of a simple one, so the bound is ``sqrt(eps)``.
MARGINAL_RTOL = float(np.sqrt(EPS))

#: A zero (eigenvalue) is counted as being in the closed right half plane when its
#: real part exceeds ``-ZERO_REAL_RTOL * max(1, |z|)``; this guards the decision against
#: the rounding of the zeros themselves (their accuracy is about sqrt(eps) |z| at worst).
ZERO_REAL_RTOL = 1.0e-8


def _with_inputs_and_outputs(A: object, B: object, C: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C)`` checked by :func:`~railcar.lti.balance.state_space_arrays`, none of them ``None``."""
    A, B, C, _ = state_space_arrays(A, B, C)
    if B is None or C is None:
        raise ValidationError(f"{'B' if B is None else 'C'} must be a matrix, got None")
    return A, B, C


def _normalise_columns(matrix: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(matrix, axis=0)
    return matrix / np.where(norms > 0, norms, 1.0)


# --------------------------------------------------------------------------- spectrum
def spectral_abscissa(A: np.ndarray) -> float:
    """The largest real part of the eigenvalues of A, 1/s (negative when A is Hurwitz).

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.

    Returns
    -------
    float
        ``max Re(lambda_i(A))``, in 1/s; ``-inf`` without states.

    Raises
    ------
    railcar.errors.ValidationError
        If ``A`` is not a finite square 2-d array of numbers.
    """
    A = state_space_arrays(A)[0]
    return float(np.max(np.linalg.eigvals(A).real)) if A.size else float("-inf")


def marginal_tolerance(A: np.ndarray) -> float:
    """How close to the imaginary axis an eigenvalue of A can be and still be rounding (1/s):
    :data:`MARGINAL_RTOL` times the 1-norm of the balanced A.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.

    Returns
    -------
    float
        The tolerance, in 1/s (0.0 without states); pass it to :func:`stability_class`.

    Raises
    ------
    railcar.errors.ValidationError
        If ``A`` is not a finite square 2-d array of numbers.
    """
    A = state_space_arrays(A)[0]
    if A.size == 0:
        return 0.0
    return MARGINAL_RTOL * float(np.linalg.norm(balance_state_space(A)[0], 1))


def stability_class(abscissa: float, tolerance: float) -> str:
    """The stability class of a spectral abscissa, stable, unstable or marginal.

    ``"stable"``: every eigenvalue left of ``-tolerance``; ``"unstable"``: one right of
    ``+tolerance``; ``"marginal"``: the rightmost within rounding of the imaginary axis.

    Parameters
    ----------
    abscissa : float
        The spectral abscissa, in 1/s (:func:`spectral_abscissa`); infinities are allowed
        (``-inf`` for a system without states).
    tolerance : float
        How close to the imaginary axis counts as rounding, in 1/s, not negative
        (:func:`marginal_tolerance`).

    Returns
    -------
    str
        ``"stable"``, ``"unstable"`` or ``"marginal"``.

    Raises
    ------
    railcar.errors.ValidationError
        If ``abscissa`` is not a real number or is NaN, or ``tolerance`` is not a finite number
        at least 0.
    """
    abscissa = as_real("spectral abscissa", abscissa, "1/s")
    tolerance = as_non_negative("tolerance", tolerance, "1/s")
    if abscissa > tolerance:
        return "unstable"
    return "stable" if abscissa < -tolerance else "marginal"


# --------------------------------------------------------------------------- zeros
def invariant_zeros_of(A: np.ndarray, B: np.ndarray, C: np.ndarray,
                       D: np.ndarray | None = None) -> np.ndarray:
    """Invariant zeros of (A, B, C, D): the finite values of s where the system matrix
    ``[sI - A, -B; C, D]`` loses rank, on the balanced system: slycot ``ab08nd`` reduces the
    pencil to a regular one ``(A_f, B_f)`` of order nu whose generalised eigenvalues are the
    zeros (the route python-control's ``zeros()`` takes, without importing python-control).

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.
    B : numpy.ndarray of shape (n, m)
        Input matrix, in the units of the state derivative per unit of input.
    C : numpy.ndarray of shape (p, n)
        Output matrix, in the units of the outputs per unit of state.
    D : numpy.ndarray of shape (p, m) or None, optional
        Feedthrough, in the units of the outputs per unit of input; ``None`` (the default) is
        zero.

    Returns
    -------
    numpy.ndarray of shape (nu,)
        The finite invariant zeros, complex, in 1/s; empty when there are none or no states.

    Raises
    ------
    railcar.errors.ValidationError
        If ``B`` or ``C`` is ``None``, a matrix is not a finite 2-d array of numbers, or the
        shapes do not fit.
    """
    import slycot

    A, B, C, D = state_space_arrays(A, B, C, D)
    if B is None or C is None:
        raise ValidationError("invariant zeros need B and C, got None")
    A_b, B_b, C_b, _ = balance_state_space(A, B, C)
    if D is None:
        D = np.zeros((C.shape[0], B.shape[1]))
    n, m, p = A_b.shape[0], B_b.shape[1], C_b.shape[0]
    if n == 0:
        return np.zeros(0, dtype=complex)
    reduced = slycot.ab08nd(n, m, p, A_b.copy(), B_b.copy(), C_b.copy(), np.array(D, dtype=float))
    order, A_f, B_f = reduced[0], reduced[8], reduced[9]
    if order == 0:
        return np.zeros(0, dtype=complex)
    return np.asarray(scipy.linalg.eigvals(A_f[:order, :order], B_f[:order, :order]), dtype=complex)


def in_open_left_half_plane(values: np.ndarray) -> bool:
    """True when every value has a real part safely below zero (see :data:`ZERO_REAL_RTOL`).

    A value ``z`` counts as in the open left half plane when
    ``Re(z) < -ZERO_REAL_RTOL * max(1, |z|)``.

    Parameters
    ----------
    values : numpy.ndarray
        Complex values (zeros or eigenvalues), in 1/s; non-finite values are accepted (a NaN is
        never in the left half plane).

    Returns
    -------
    bool
        Whether every value is safely in the open left half plane (True for no values).

    Raises
    ------
    railcar.errors.ValidationError
        If ``values`` is not an array of numbers.
    """
    values = as_array("values", values, complex_values=True, finite=False)
    return bool(np.all(values.real < -ZERO_REAL_RTOL * np.maximum(1.0, np.abs(values))))


# --------------------------------------------------------------------------- Markov parameters
def markov_parameters(A: np.ndarray, B: np.ndarray, C: np.ndarray, count: int
                      ) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Markov parameters ``H_k = C A^(k-1) B`` for k = 1..count and their rounding bounds.

    The bound for H_k is ``n eps |C| |A|^(k-1) |B|`` (elementwise), the standard
    a-priori bound of the floating-point error of the product. Both are computed
    on the balanced system, where the products are best conditioned.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.
    B : numpy.ndarray of shape (n, m)
        Input matrix, in the units of the state derivative per unit of input.
    C : numpy.ndarray of shape (p, n)
        Output matrix, in the units of the outputs per unit of state.
    count : int
        How many Markov parameters, at least 0.

    Returns
    -------
    parameters : list of numpy.ndarray of shape (p, m)
        ``H_1 .. H_count``; ``H_k`` in the units of the outputs per unit of input times
        ``s^-(k-1)``.
    bounds : list of numpy.ndarray of shape (p, m)
        The elementwise rounding bound of each, in the same units.

    Raises
    ------
    railcar.errors.ValidationError
        If ``B`` or ``C`` is ``None``, a matrix is not a finite 2-d array of numbers, the shapes
        do not fit, or ``count`` is not an integer at least 0.
    """
    A, B, C = _with_inputs_and_outputs(A, B, C)
    count = as_integer("count", count, minimum=0)
    A_b, B_b, C_b, _ = balance_state_space(A, B, C)
    n = A.shape[0]
    parameters, bounds = [], []
    power_B, power_abs_B = B_b.copy(), np.abs(B_b)
    abs_A, abs_C = np.abs(A_b), np.abs(C_b)
    for _ in range(count):
        parameters.append(C_b @ power_B)
        bounds.append(n * EPS * (abs_C @ power_abs_B))
        power_B, power_abs_B = A_b @ power_B, abs_A @ power_abs_B
    return parameters, bounds


@dataclass(frozen=True)
class RelativeDegree:
    """MIMO relative degree from the Markov parameters (the paper's assumption (iii)).

    ``row_degrees[i]`` is the first k for which row i of H_k is non-zero.
    ``rho`` is their common value when they agree (``uniform``), else ``None``.
    ``markov_parameter`` is H_rho (``None`` when not uniform). ``markov_norms``
    lists ||H_k|| for k = 1 .. max(row_degrees) and ``rounding_bounds`` the
    rounding bound of each, so a user can see how far from zero each lies.

    Parameters
    ----------
    rho : int or None
        The relative degree common to every output row, or ``None`` when the rows differ.
    row_degrees : tuple of int
        For each output row ``i``, the first ``k`` for which row ``i`` of ``H_k`` is non-zero.
    markov_parameter : numpy.ndarray of shape (p, m) or None
        ``H_rho = C A^(rho-1) B``, in the units of the outputs per unit of input times
        ``s^-(rho-1)``; ``None`` when not uniform.
    condition_number : float
        Condition number of ``H_rho`` after row and column equilibration, dimensionless
        (:func:`equilibrated_condition_number`); ``inf`` when not uniform or ``H_rho`` is not
        square.
    markov_norms : tuple of float
        Frobenius norms ``||H_k||`` for ``k = 1 .. max(row_degrees)``, in the units of each ``H_k``.
    rounding_bounds : tuple of float
        The norm of the rounding bound of each ``H_k``, in the same units.
    """

    rho: int | None
    row_degrees: tuple[int, ...]
    markov_parameter: np.ndarray | None
    condition_number: float
    markov_norms: tuple[float, ...]
    rounding_bounds: tuple[float, ...]

    @property
    def uniform(self) -> bool:
        """True when every output row has the same relative degree (``rho`` is not ``None``)."""
        return self.rho is not None

    @property
    def invertible(self) -> bool:
        """True when uniform and ``condition_number`` is below :data:`SINGULAR_CONDITION`."""
        return self.uniform and self.condition_number < SINGULAR_CONDITION

    def require(self) -> RelativeDegree:
        """Return self, or raise :class:`RelativeDegreeError` unless rho is uniform and H_rho invertible.

        Returns
        -------
        RelativeDegree
            ``self``, for chaining.

        Raises
        ------
        railcar.errors.RelativeDegreeError
            If the relative degree is not uniform, or ``H_rho`` is singular (equilibrated
            condition number at least :data:`SINGULAR_CONDITION`): the paper's assumption (iii)
            fails.
        """
        if not self.uniform:
            raise RelativeDegreeError(
                f"non-uniform relative degree: the output rows reach their first non-zero Markov "
                f"parameter at k = {list(self.row_degrees)}; the paper's design needs one rho for all rows")
        if not self.invertible:
            raise RelativeDegreeError(
                f"H_{self.rho} = C A^{self.rho - 1} B is singular (condition number "
                f"{self.condition_number:.3g} >= {SINGULAR_CONDITION:.0e}); assumption (iii) fails")
        return self


def equilibrated_condition_number(matrix: np.ndarray) -> float:
    """2-norm condition number after scaling rows, then columns, to unit largest entry
    (infinite for a zero row or column): the conditioning that scaling cannot remove.

    Parameters
    ----------
    matrix : numpy.ndarray of shape (p, m)
        The matrix (e.g. the Markov parameter ``H_rho``), in any units.

    Returns
    -------
    float
        The 2-norm condition number of the equilibrated matrix, dimensionless; ``inf`` for a
        zero row or column.

    Raises
    ------
    railcar.errors.ValidationError
        If ``matrix`` is not a finite 2-d array of numbers or is empty.
    """
    matrix = as_array("matrix", matrix, ndim=2)
    if matrix.size == 0:
        raise ValidationError(f"matrix must not be empty, got shape {matrix.shape}")
    rows = np.max(np.abs(matrix), axis=1)
    if np.any(rows == 0):
        return float("inf")
    scaled = matrix / rows[:, np.newaxis]
    cols = np.max(np.abs(scaled), axis=0)
    if np.any(cols == 0):
        return float("inf")
    return float(np.linalg.cond(scaled / cols[np.newaxis, :]))


def relative_degree_of(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> RelativeDegree:
    """Relative degree of (A, B, C) with the scale-aware zero test of :func:`markov_parameters`.

    An entry of ``H_k`` is non-zero when it exceeds :data:`MARKOV_ROUNDING_FACTOR` times its
    rounding bound; the first ``n`` Markov parameters are examined (the paper's assumption (iii)).

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.
    B : numpy.ndarray of shape (n, m)
        Input matrix, in the units of the state derivative per unit of input.
    C : numpy.ndarray of shape (p, n)
        Output matrix, in the units of the outputs per unit of state.

    Returns
    -------
    RelativeDegree
        The row degrees, ``rho`` when uniform, ``H_rho`` and its conditioning, and the norms and
        rounding bounds of ``H_1 .. H_max(row degrees)``; call
        :meth:`RelativeDegree.require` to insist on a uniform, invertible one.

    Raises
    ------
    railcar.errors.ValidationError
        If ``B`` or ``C`` is ``None``, a matrix is not a finite 2-d array of numbers, the
        shapes do not fit, or ``C`` has no rows (a system without outputs has no relative degree).
    railcar.errors.RelativeDegreeError
        If an output has all ``n`` Markov parameters zero (it is not affected by the inputs).
    """
    A, B, C = _with_inputs_and_outputs(A, B, C)
    if C.shape[0] == 0:
        raise ValidationError(f"the relative degree needs at least one output: C has no rows, shape {C.shape}")
    n = A.shape[0]
    parameters, bounds = markov_parameters(A, B, C, n)
    row_degrees = []
    for row in range(C.shape[0]):
        degree = next((k + 1 for k in range(n) if np.any(
            np.abs(parameters[k][row]) > MARKOV_ROUNDING_FACTOR * bounds[k][row])), None)
        if degree is None:
            raise RelativeDegreeError(
                f"output {row} has all {n} Markov parameters zero: it is not affected by the inputs")
        row_degrees.append(degree)
    highest = max(row_degrees)
    uniform = len(set(row_degrees)) == 1
    H = parameters[highest - 1] if uniform else None
    condition = equilibrated_condition_number(H) if H is not None and H.shape[0] == H.shape[1] else float("inf")
    return RelativeDegree(rho=highest if uniform else None, row_degrees=tuple(row_degrees),
                          markov_parameter=H, condition_number=condition,
                          markov_norms=tuple(float(np.linalg.norm(parameters[k])) for k in range(highest)),
                          rounding_bounds=tuple(float(np.linalg.norm(bounds[k])) for k in range(highest)))


# --------------------------------------------------------------------------- PBH tests
def controllability_margin(A: np.ndarray, B: np.ndarray) -> tuple[float, complex]:
    """Smallest relative PBH singular value over the eigenvalues of A, and where it occurs.

    For each eigenvalue lambda of the balanced A, ``sigma_min([lambda I - A, B]) /
    ||[lambda I - A, B]||_2`` with the columns of B normalised. Zero means an
    uncontrollable mode.

    Compare with :data:`PBH_RTOL`: a margin below it is an uncontrollable mode.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.
    B : numpy.ndarray of shape (n, m)
        Input matrix, any units (its columns are normalised).

    Returns
    -------
    margin : float
        The smallest ratio, dimensionless, between 0 and 1; ``inf`` without states; 0 where the
        pencil is the zero matrix (``A - lambda I = 0`` and ``B = 0``: no mode is controllable).
    eigenvalue : complex
        The eigenvalue of the balanced A where it occurs, in 1/s (``0j`` without states).

    Raises
    ------
    railcar.errors.ValidationError
        If ``B`` is ``None``, a matrix is not a finite 2-d array of numbers, ``A`` is not square,
        or ``B`` has not ``n`` rows.
    """
    A, B, _, _ = state_space_arrays(A, B)
    if B is None:
        raise ValidationError("the controllability margin needs B, got None")
    A_b, B_b, _, _ = balance_state_space(A, B)
    B_b = _normalise_columns(B_b)
    n = A.shape[0]
    worst, where = np.inf, 0j
    for eigenvalue in np.linalg.eigvals(A_b):
        pencil = np.hstack([eigenvalue * np.eye(n) - A_b, B_b])
        singular_values = np.linalg.svd(pencil, compute_uv=False)
        # a zero pencil (its largest singular value 0) has rank 0 < n: the mode is uncontrollable
        ratio = singular_values[-1] / singular_values[0] if singular_values[0] > 0.0 else 0.0
        if ratio < worst:
            worst, where = ratio, complex(eigenvalue)
    return float(worst), where


def observability_margin(A: np.ndarray, C: np.ndarray) -> tuple[float, complex]:
    """PBH observability margin: the controllability margin of the dual pair (A^T, C^T).

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.
    C : numpy.ndarray of shape (p, n)
        Output matrix, any units (its rows are normalised).

    Returns
    -------
    margin : float
        The smallest ratio ``sigma_min([lambda I - A; C]) / ||[lambda I - A; C]||_2``,
        dimensionless, between 0 and 1 (zero: an unobservable mode); ``inf`` without states.
    eigenvalue : complex
        The eigenvalue where it occurs, in 1/s (``0j`` without states).

    Raises
    ------
    railcar.errors.ValidationError
        If ``C`` is ``None``, a matrix is not a finite 2-d array of numbers, ``A`` is not square,
        or ``C`` has not ``n`` columns.
    """
    A, _, C, _ = state_space_arrays(A, None, C)
    if C is None:
        raise ValidationError("the observability margin needs C, got None")
    return controllability_margin(A.T, C.T)
