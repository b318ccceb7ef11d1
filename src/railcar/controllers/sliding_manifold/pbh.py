"""Controllability and observability by the PBH test, decided on a pencil scaled so that the units of
the states and inputs do not enter the decision.

A mode ``lambda`` of A is uncontrollable when ``P(lambda) = [lambda I - A, B]`` loses rank. Changing
the units of the states (``x' = T x``, T diagonal) and of the inputs changes ``P`` to
``T P diag(T^-1, S)``: only its rows and columns are scaled, its rank is unchanged. A singular value
ratio of ``P`` itself is not: on the plant with actuators, whose inputs reach the car only through
the actuator forces (N, next to displacements in m), the ratio of ``P`` after balancing A (the test
railcar made before) is 7.6e-11 with a first-order 20 Hz actuator and 2.8e-13 with a second-order
one at 300 km/h, and 3.8e-5 and 2.8e-7 with the displacements and velocities in micrometres: against
its threshold of 1e-10 the verdict depended on the units.

Here every row and column of ``P`` is scaled first, by a scaling that is itself unchanged by any
diagonal row and column scaling of ``P``:

1. Curtis and Reid's scaling (IMA J. Appl. Math. 10, 1972): the row and column factors minimising
   ``sum (log2 |p_ij| + r_i + c_j)^2`` over the non-zero entries, one linear least-squares problem.
   Scaling the rows and columns of ``P`` shifts the logarithms, which the factors absorb exactly: the
   scaled pencil is the same to rounding.
2. :data:`SINKHORN_SWEEPS` sweeps bringing the rows to unit 2-norm and the columns to a common norm
   (Sinkhorn and Knopp), from the scaled pencil of step 1 (so the result stays exactly invariant):
   step 1 alone is dragged by a single tiny entry (a rounding residue of 4.8e-17 in the mpe2019 car's
   A), the sweeps are not.

The decision is then the ratio of the smallest to the largest singular value of the scaled pencil
against :data:`SCALED_PBH_RTOL`. Entries ``lambda - a_ii`` below the accuracy of the computed
eigenvalue are rounding and taken as zero (:data:`EIGENVALUE_ROUNDING_FACTOR`); a zero column (an
input that drives nothing) adds nothing to the rank and is left out, and a zero row is a lost rank.
"""

from __future__ import annotations

import numpy as np

from ...errors import ValidationError
from ...lti.balance import balance_state_space, state_space_arrays
from ...threads import one_blas_thread

__all__ = [
    "EIGENVALUE_ROUNDING_FACTOR",
    "SCALED_PBH_RTOL",
    "SINKHORN_SWEEPS",
    "equilibrated_pencil",
    "scaled_controllability_margin",
    "scaled_observability_margin",
]

EPS = float(np.finfo(float).eps)

#: A mode is uncontrollable (unobservable) when the smallest singular value of the scaled pencil is
#: below this fraction of its largest. Rounding puts a rank-deficient scaled pencil at about eps:
#: measured at most 4e-16 on the bundled cars made uncontrollable (one actuator undriven; two copies
#: of a car driven by the same forces and measured summed). The genuine modes of the five bundled cars
#: at 100 and 300 km/h, on the wheelset, bogie and wheelset-relative layouts, ideal or with 5 and
#: 20 Hz first-order and 5, 20 and 100 Hz second-order actuators, sit at 3.8e-4 (controllability) and
#: 7.1e-5 (observability) or above. The threshold lies five to six decades from each.
SCALED_PBH_RTOL = 1.0e-10
#: An entry ``lambda - a_ii`` of the pencil below this multiple of ``n eps ||A_b||_1`` (the accuracy of
#: an eigenvalue computed by a backward stable method from the balanced A_b) is the rounding of the
#: eigenvalue, and taken as zero; left in, the scaling would blow it up to the size of a genuine entry.
EIGENVALUE_ROUNDING_FACTOR = 1.0e3
#: Sinkhorn sweeps after the Curtis-Reid scaling (module docstring). Ten leave the margins within a
#: factor of 20 of their values after a thousand (measured on the weakest cases above), far less than
#: the decades on either side of the threshold, at a few hundredths of a second per check.
SINKHORN_SWEEPS = 10


def _curtis_reid_factors(pattern: np.ndarray, logs: np.ndarray, solvers: dict[bytes, np.ndarray]
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Row and column exponents of Curtis and Reid's scaling of a matrix with non-zero ``pattern`` and
    ``log2 |p_ij|`` in ``logs`` (zero off the pattern): the least-squares solution of the normal
    equations ``[diag(S 1), S; S^T, diag(S^T 1)] [r; c] = -[logs 1; logs^T 1]`` (singular: a constant
    may move from the rows to the columns; the pseudo-inverse picks one). ``solvers`` keeps the
    pseudo-inverse of each pattern met (the pencils of one matrix differ only in their diagonal)."""
    rows = pattern.shape[0]
    key = bytes(str(pattern.shape), "ascii") + np.packbits(pattern).tobytes()
    if key not in solvers:
        S = pattern.astype(float)
        normal = np.block([[np.diag(S.sum(axis=1)), S], [S.T, np.diag(S.sum(axis=0))]])
        solvers[key] = np.linalg.pinv(normal)
    solution = solvers[key] @ -np.concatenate([logs.sum(axis=1), logs.sum(axis=0)])
    return solution[:rows], solution[rows:]


def equilibrated_pencil(pencil: np.ndarray, solvers: dict[bytes, np.ndarray] | None = None) -> np.ndarray:
    """``pencil`` with its rows and columns scaled (module docstring, steps 1 and 2); every row and
    column must have a non-zero entry."""
    pencil = np.asarray(pencil)
    magnitude = np.abs(pencil)
    pattern = magnitude > 0
    if not (np.all(pattern.any(axis=1)) and np.all(pattern.any(axis=0))):
        raise ValidationError("the pencil to scale has a zero row or column")
    logs = np.zeros(pencil.shape)
    logs[pattern] = np.log2(magnitude[pattern])
    row_exponents, column_exponents = _curtis_reid_factors(pattern, logs, {} if solvers is None else solvers)
    scaled = pencil * np.exp2(row_exponents)[:, np.newaxis] * np.exp2(column_exponents)[np.newaxis, :]
    squares = np.abs(scaled) ** 2  # the sweeps need only the magnitudes: their factors are found on them
    rows, columns = np.ones(pencil.shape[0]), np.ones(pencil.shape[1])
    column_square = pencil.shape[0] / pencil.shape[1]  # rows of unit norm: the columns share the rest
    for _ in range(SINKHORN_SWEEPS):
        rows = 1.0 / np.sqrt(squares @ columns ** 2)
        columns = np.sqrt(column_square / (rows ** 2 @ squares))
    return scaled * rows[:, np.newaxis] * columns[np.newaxis, :]


def scaled_controllability_margin(A: np.ndarray, B: np.ndarray) -> tuple[float, complex]:
    """The smallest ratio ``sigma_min / sigma_max`` of the scaled pencil ``[lambda I - A, B]`` over the
    eigenvalues lambda of A, and the eigenvalue where it occurs (module docstring): zero, or rounding,
    for an uncontrollable mode; unchanged by the units of the states and inputs."""
    A, B, _, _ = state_space_arrays(A, B)
    if B is None:
        raise ValidationError("the controllability margin needs B, got None")
    if A.shape[0] == 0:
        return float("inf"), 0j
    with one_blas_thread():  # a few dozen small products and SVDs: a second thread only waits (railcar.threads)
        return _margin(A, B)


def _margin(A: np.ndarray, B: np.ndarray) -> tuple[float, complex]:
    n = A.shape[0]
    A_b = balance_state_space(A)[0]
    floor = EIGENVALUE_ROUNDING_FACTOR * n * EPS * np.linalg.norm(A_b, 1)
    diagonal = np.diag(A)
    off_diagonal = A - np.diag(diagonal)
    solvers: dict[bytes, np.ndarray] = {}
    worst, where = np.inf, 0j
    for eigenvalue in np.linalg.eigvals(A_b):
        if eigenvalue.imag < 0:  # A is real: the conjugate's pencil has the same singular values
            continue
        shift = eigenvalue - diagonal
        shift[np.abs(shift) <= floor] = 0.0
        pencil = np.hstack([np.diag(shift) - off_diagonal, B])
        pencil = pencil[:, np.any(pencil != 0, axis=0)]
        if pencil.shape[1] < n or not np.all(np.any(pencil != 0, axis=1)):
            return 0.0, complex(eigenvalue)
        singular_values = np.linalg.svd(equilibrated_pencil(pencil, solvers), compute_uv=False)
        ratio = float(singular_values[-1] / singular_values[0])
        if ratio < worst:
            worst, where = ratio, complex(eigenvalue)
    return worst, where


def scaled_observability_margin(A: np.ndarray, C: np.ndarray) -> tuple[float, complex]:
    """The observability margin: :func:`scaled_controllability_margin` of the dual pair (A^T, C^T)."""
    A, _, C, _ = state_space_arrays(A, None, C)
    if C is None:
        raise ValidationError("the observability margin needs C, got None")
    return scaled_controllability_margin(A.T, C.T)
