"""Polynomial matrices ``P(s) = sum_k P_k s^k``, stored as arrays of ascending coefficients of
shape ``(degree + 1, rows, columns)``: evaluation, row degrees, the roots of the determinant,
and scalar polynomials from their roots."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg

from ..errors import FractionError, ValidationError
from ..units import as_array

__all__ = [
    "as_coefficients",
    "determinant_roots",
    "polynomial_from_roots",
    "polynomial_matrix_value",
    "row_degrees",
]

#: A generalised eigenvalue (alpha, beta) of the companion pencil is infinite when
#: ``|beta| <= DETERMINANT_INFINITE_RTOL |alpha|``.
DETERMINANT_INFINITE_RTOL = 1.0e-12
#: A polynomial built from roots is real when its imaginary parts are below this fraction of
#: its largest coefficient (the rounding of ``numpy.poly`` on a conjugate-closed set).
CONJUGATE_RTOL = 1.0e-9


def as_coefficients(coefficients: object, name: str) -> np.ndarray:
    """``coefficients`` as a float array ``(degree + 1, rows, columns)``; a single matrix is degree 0."""
    try:
        array = np.asarray(coefficients, dtype=float)
    except (TypeError, ValueError):
        raise FractionError(f"{name} must be an array of numbers") from None
    if array.ndim == 2:
        array = array[np.newaxis]
    if array.ndim != 3:
        raise FractionError(f"{name} must be a sequence of matrices (ascending powers), "
                            f"got an array of shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise FractionError(f"{name} has non-finite coefficients")
    return array


def polynomial_matrix_value(coefficients: np.ndarray, s: complex) -> np.ndarray:
    """``sum_k coefficients[k] s^k`` by Horner's rule."""
    value = np.zeros(coefficients.shape[1:], dtype=complex)
    for coefficient in coefficients[::-1]:
        value = value * s + coefficient
    return value


def row_degrees(coefficients: np.ndarray) -> np.ndarray:
    """Degree of each row of a polynomial matrix (-1 for a zero row)."""
    degrees = np.full(coefficients.shape[1], -1)
    for k in range(coefficients.shape[0]):
        nonzero = np.any(coefficients[k] != 0, axis=1)
        degrees[nonzero] = k
    return degrees


def determinant_roots(coefficients: np.ndarray) -> np.ndarray:
    """Roots of ``det P(s)`` for a square polynomial matrix (ascending coefficients).

    Finite generalised eigenvalues of the block companion pencil (scipy QZ), so the
    leading coefficient may be singular; infinite eigenvalues are dropped (an eigenvalue
    ``(alpha, beta)`` is infinite when ``|beta| <= DETERMINANT_INFINITE_RTOL |alpha|``).

    Parameters
    ----------
    coefficients : numpy.ndarray of shape (degree + 1, r, r)
        Ascending coefficients ``P_0 .. P_degree`` of ``P(s) = sum_k P_k s^k``; a single
        ``(r, r)`` matrix is degree 0. Units are those of ``P``; ``s`` is in rad/s (or in the
        unit of the caller's time scale).

    Returns
    -------
    numpy.ndarray of shape (k,)
        The finite roots, complex, in the unit of ``s``; empty for degree 0.

    Raises
    ------
    railcar.errors.FractionError
        If ``coefficients`` is not an array of numbers, not a sequence of matrices, or has
        non-finite entries.
    """
    P = as_coefficients(coefficients, "polynomial matrix")
    degree, r = P.shape[0] - 1, P.shape[1]
    if degree == 0:
        return np.zeros(0, dtype=complex)
    companion = np.zeros((degree * r, degree * r))
    companion[: (degree - 1) * r, r:] = np.eye((degree - 1) * r)
    companion[(degree - 1) * r:, :] = -np.hstack(list(P[:degree]))
    E = np.eye(degree * r)
    E[(degree - 1) * r:, (degree - 1) * r:] = P[degree]
    alpha, beta = scipy.linalg.eigvals(companion, E, homogeneous_eigvals=True)
    finite = np.abs(beta) > DETERMINANT_INFINITE_RTOL * np.abs(alpha)
    return alpha[finite] / beta[finite]


def polynomial_from_roots(roots: Sequence[complex]) -> np.ndarray:
    """Monic real polynomial with the given roots, its coefficients ascending (``c_0`` to ``c_n = 1``).

    Parameters
    ----------
    roots : sequence of complex
        The roots, closed under complex conjugation, in the unit of the polynomial's variable
        (rad/s for a Laplace variable); an empty sequence gives the constant polynomial 1.

    Returns
    -------
    numpy.ndarray of shape (n + 1,)
        Real ascending coefficients ``c_0 .. c_n``, with ``c_n = 1``.

    Raises
    ------
    railcar.errors.ValidationError
        If ``roots`` is not a finite 1-d array of numbers, or is not closed under conjugation
        (the imaginary parts of the coefficients exceed ``CONJUGATE_RTOL`` of the largest).
    """
    roots = as_array("roots", roots, complex_values=True)
    if roots.ndim != 1:
        raise ValidationError(f"roots must be a sequence of numbers, got an array of shape {roots.shape}")
    if roots.size == 0:
        return np.ones(1)
    coefficients = np.poly(roots)[::-1]
    if np.max(np.abs(coefficients.imag)) > CONJUGATE_RTOL * np.max(np.abs(coefficients)):
        raise ValidationError(f"roots {[complex(z) for z in np.round(roots, 6)]} are not closed under "
                              "conjugation: the polynomial would not be real")
    return coefficients.real.copy()
