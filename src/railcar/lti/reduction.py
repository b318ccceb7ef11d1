"""Balanced truncation of a stable system, with its error bound.

For a stable ``G(s) = C (sI - A)^-1 B + D`` with Hankel singular values ``sigma_1 >= sigma_2 >= ...``
(the square roots of the eigenvalues of ``P Q``, ``P`` and ``Q`` its controllability and
observability Gramians), truncating a balanced realisation to its first ``r`` states gives a stable
``G_r`` with ``||G - G_r||_inf <= 2 (sigma_(r+1) + ... + sigma_n)`` (Glover 1984; Enns 1984).

The reduction is slycot's ``ab09ad`` (SLICOT: the square-root balance & truncate method, the
Gramians' Cholesky factors from Hammarling's method, never the Gramians themselves). A realisation
whose matrices span many decades is first balanced (LAPACK ``gebal``, powers of two: exact) and its
input and output matrices divided by their largest entries (undone afterwards; the Hankel values
scale with them): on the raw realisation of a track filter and its Pade delays (``A`` up to 1e7,
``B`` 5e6, ``C`` 1e2) the Gramians' product has negative computed eigenvalues and its Hankel values
come out NaN; on the balanced one ``ab09ad`` computes all 62.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import AnalysisError
from ..units import as_integer
from .balance import balance_state_space, state_space_arrays
from .statespace import StateSpaceRealization

__all__ = ["BalancedTruncation", "balanced_truncation"]


@dataclass(frozen=True)
class BalancedTruncation:
    """A reduced model (:func:`balanced_truncation`) with its error bound.

    Parameters
    ----------
    realization : StateSpaceRealization
        The reduced system ``G_r``, in the full system's units.
    hankel_values : numpy.ndarray of shape (n,)
        Every Hankel singular value of the full system, decreasing, in the system's own units (those
        of its output per unit of its input).
    error_bound : float
        The bound ``2 (sigma_(r+1) + ... + sigma_n)`` on ``||G - G_r||_inf``, in the same units.
    """

    realization: StateSpaceRealization
    hankel_values: np.ndarray
    error_bound: float

    @property
    def order(self) -> int:
        """The reduced system's number of states."""
        return self.realization.order

    @property
    def relative_error_bound(self) -> float:
        """The error bound over the Hankel norm ``sigma_1`` (a lower bound of ``||G||_inf``), so an
        upper bound of ``||G - G_r||_inf / ||G||_inf``; 0 for a system of no gain."""
        return float(self.error_bound / self.hankel_values[0]) if len(self.hankel_values) and \
            self.hankel_values[0] > 0 else 0.0


def balanced_truncation(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray | None, order: int
                        ) -> BalancedTruncation:
    """The balanced truncation of the stable ``(A, B, C, D)`` to ``order`` states (module docstring).

    An order at or above that of a minimal realisation keeps the minimal part.

    Parameters
    ----------
    A, B, C : numpy.ndarray
        The stable system's state, input and output matrices (n x n, n x m, p x n), in any consistent
        units.
    D : numpy.ndarray or None
        Its feedthrough (p x m), kept as it is; ``None``: zero.
    order : int
        The states to keep, at least 0.

    Returns
    -------
    BalancedTruncation
        The reduced realisation, the full system's Hankel singular values and the error bound.

    Raises
    ------
    railcar.errors.AnalysisError
        ``A`` is not Hurwitz, or slycot's reduction fails.
    railcar.errors.ValidationError
        ``order`` negative or not an integer, or matrices of inconsistent shapes.
    """
    import slycot

    A, B, C, D = state_space_arrays(A, B, C, D)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    D = np.zeros((p, m)) if D is None else D
    order = as_integer("reduced order", order, 0)
    if n == 0:
        return BalancedTruncation(StateSpaceRealization(A, B, C, D, "balanced truncation"), np.zeros(0), 0.0)
    if not np.max(np.linalg.eigvals(A).real) < 0:
        raise AnalysisError("balanced truncation needs a stable system: its A has an eigenvalue with real part "
                            f"{np.max(np.linalg.eigvals(A).real):.3g}")
    A_b, B_b, C_b, _ = balance_state_space(A, B, C)
    input_scale = float(np.max(np.abs(B_b))) or 1.0
    output_scale = float(np.max(np.abs(C_b))) or 1.0
    try:
        kept, A_r, B_r, C_r, hankel = slycot.ab09ad("C", "B", "S", n, m, p, A_b.copy(), B_b / input_scale,
                                                     C_b / output_scale, nr=min(order, n), tol=0.0)
    except Exception as error:  # slycot's arithmetic errors and its parameter errors alike
        raise AnalysisError(f"the balanced truncation (slycot ab09ad) failed: {' '.join(str(error).split())}"
                            ) from None
    hankel = np.asarray(hankel, dtype=float) * input_scale * output_scale
    realization = StateSpaceRealization(np.asarray(A_r, dtype=float)[:kept, :kept],
                                        np.asarray(B_r, dtype=float)[:kept] * input_scale,
                                        np.asarray(C_r, dtype=float)[:, :kept] * output_scale, D.copy(),
                                        f"balanced truncation to {kept} of {n} states")
    return BalancedTruncation(realization, hankel, float(2.0 * np.sum(hankel[kept:])))
