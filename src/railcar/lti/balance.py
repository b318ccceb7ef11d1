"""Diagonal balancing of state-space systems: similarity transformations that change no pole,
zero or transfer function, taken before every rank, eigenvalue and exponential computation.

* :func:`balance_state_space` balances A alone (LAPACK ``gebal`` through scipy, without
  permutation); the scale factors are powers of two, so the transformation is exact.
* :func:`balance_system_matrix` balances the whole system matrix ``[A B; C 0]`` (slycot
  ``tb01id``), for realisations whose B and C are as badly scaled as A.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..errors import ValidationError
from ..units import as_array

__all__ = ["balance_state_space", "balance_system_matrix", "state_space_arrays"]


def state_space_arrays(A: object, B: object = None, C: object = None, D: object = None,
                       error: type[ValidationError] = ValidationError
                       ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    """``A`` (n x n), ``B`` (n x m), ``C`` (p x n), ``D`` (p x m) as float arrays (``None`` stays
    ``None``), or ``error`` naming the matrix unless each is a finite matrix and their shapes fit."""
    A = as_array("A", A, error, ndim=2)
    n = A.shape[0]
    if A.shape != (n, n):
        raise error(f"A must be square, got shape {A.shape}")
    B = None if B is None else as_array("B", B, error, ndim=2)
    C = None if C is None else as_array("C", C, error, ndim=2)
    D = None if D is None else as_array("D", D, error, ndim=2)
    if B is not None and B.shape[0] != n:
        raise error(f"B has {B.shape[0]} rows for {n} states (A {A.shape}, B {B.shape})")
    if C is not None and C.shape[1] != n:
        raise error(f"C has {C.shape[1]} columns for {n} states (A {A.shape}, C {C.shape})")
    if D is not None and ((C is not None and D.shape[0] != C.shape[0]) or (B is not None and D.shape[1] != B.shape[1])):
        raise error(f"D has shape {D.shape} for {'?' if C is None else C.shape[0]} outputs and "
                    f"{'?' if B is None else B.shape[1]} inputs")
    return A, B, C, D


def balance_state_space(A: np.ndarray, B: np.ndarray | None = None, C: np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal similarity ``T`` (a vector) balancing A; returns ``T^-1 A T, T^-1 B, C T, T``.

    LAPACK ``gebal`` through ``scipy.linalg.matrix_balance``, without permutation; the scale
    factors are powers of two, so the transformation is exact and changes no pole, zero or
    transfer function.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in the units of the system's states (1/s for a continuous-time system).
    B : numpy.ndarray of shape (n, m) or None, optional
        Input matrix, in the units of the states per unit of input. ``None`` (the default) is an
        empty ``(n, 0)`` matrix (no inputs).
    C : numpy.ndarray of shape (p, n) or None, optional
        Output matrix, in the units of the outputs per unit of state. ``None`` (the default) is an
        empty ``(0, n)`` matrix (no outputs).

    Returns
    -------
    A_balanced : numpy.ndarray of shape (n, n)
        ``T^-1 A T``, same units as ``A``.
    B_balanced : numpy.ndarray of shape (n, m)
        ``T^-1 B``.
    C_balanced : numpy.ndarray of shape (p, n)
        ``C T``.
    scale : numpy.ndarray of shape (n,)
        The diagonal of ``T`` (powers of two, dimensionless); the balanced state is ``T^-1 x``.

    Raises
    ------
    railcar.errors.ValidationError
        If a matrix is not a finite 2-d array of numbers, ``A`` is not square, or the shapes of
        ``B`` and ``C`` do not fit the ``n`` states of ``A``.
    """
    A, B, C, _ = state_space_arrays(A, B, C)
    n = A.shape[0]
    B = np.zeros((n, 0)) if B is None else B
    C = np.zeros((0, n)) if C is None else C
    if n == 0:
        return A.copy(), B.copy(), C.copy(), np.ones(0)
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A_b = A * scale[np.newaxis, :] / scale[:, np.newaxis]
    return A_b, B / scale[:, np.newaxis], C * scale[np.newaxis, :], scale


def balance_system_matrix(A: np.ndarray, B: np.ndarray, C: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Diagonal similarity balancing of the system matrix ``[A B; C 0]`` (slycot ``tb01id``).

    For realisations whose B and C are as badly scaled as A; unlike
    :func:`balance_state_space` the scale factors are not returned.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in the units of the system's states (1/s for a continuous-time system).
    B : numpy.ndarray of shape (n, m)
        Input matrix, in the units of the states per unit of input.
    C : numpy.ndarray of shape (p, n)
        Output matrix, in the units of the outputs per unit of state.

    Returns
    -------
    A_balanced : numpy.ndarray of shape (n, n)
        ``T^-1 A T`` for the diagonal similarity ``T`` chosen by ``tb01id``.
    B_balanced : numpy.ndarray of shape (n, m)
        ``T^-1 B``.
    C_balanced : numpy.ndarray of shape (p, n)
        ``C T``.

    Raises
    ------
    railcar.errors.ValidationError
        If ``B`` or ``C`` is ``None``, a matrix is not a finite 2-d array of numbers, ``A`` is not
        square, or the shapes of ``B`` and ``C`` do not fit the ``n`` states of ``A``.
    """
    import slycot

    A, B, C, _ = state_space_arrays(A, B, C)
    if B is None or C is None:
        raise ValidationError(f"{'B' if B is None else 'C'} must be a matrix, got None")
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    result = slycot.tb01id(n, m, p, 10.0, A.copy(), B.copy(), C.copy(), job="A")
    return result[1], result[2], result[3]
