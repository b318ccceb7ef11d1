"""Left matrix fractions ``G(s) = D(tau s)^-1 N(s)`` and their state-space realisations.

The paper's controller (equation (15)) is the left matrix fraction
``C(s, eps) = D(eps s)^-1 N(s)``. No library provides polynomial matrices or matrix
fractions, so this module does: coefficient storage, evaluation at complex s,
poles, and a realisation that is checked against direct evaluation.

Realisation (Kailath, *Linear Systems*, 1980, section 6.4, observer form of a
left fraction). For ``D`` row reduced with row degrees ``k_i``, write
``D(p) = S(p) D_hr + Psi(p) D_lr`` with ``S = diag(p^k_i)`` and ``Psi`` the block
rows ``[p^(k_i - 1), ..., 1]``, and likewise ``N``. Then with the block shift
``A_0`` and the selector ``C_0`` (``S C_0 = Psi (pI - A_0)``)::

    D_inf = D_hr^-1 N_hr,  A = A_0 - D_lr D_hr^-1 C_0,  B = N_lr - D_lr D_inf,  C = D_hr^-1 C_0

realises ``D(p)^-1 N(p)`` and is observable; it is minimal iff ``D`` and ``N``
are left coprime (:meth:`LeftMatrixFraction.minimal_realization` removes the
rest with slycot ``tb01pd``).

Scaling. The fraction is realised in the scaled variable ``p = tau s`` (the
controller's fast time), where ``D`` has coefficients of order one and the
numerator ``N(p / tau)`` carries ``tau^-k``; the result is mapped back by
``A = A_p / tau, B = B_p / tau``. So ``tau^nu`` and ``tau^-nu`` never meet in one
product, and a final diagonal balancing (slycot ``tb01id``) evens out the rest.
What cannot be removed is inherent in any state-space form: for a biproper
fraction the feedthrough ``D_inf`` is ``O(tau^-nu)``, and evaluating
``C (sI - A)^-1 B + D_inf`` where ``|G(j w)|`` is much smaller costs about
``eps_machine |D_inf| / |G(j w)|`` of relative accuracy
(:meth:`LeftMatrixFraction.evaluation_condition`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FractionError
from ..units import as_positive
from .balance import balance_system_matrix
from .polynomial import as_coefficients, determinant_roots, polynomial_matrix_value, row_degrees
from .statespace import StateSpaceRealization

__all__ = ["LeftMatrixFraction"]

#: A leading row coefficient matrix whose reciprocal condition number is below this is
#: treated as singular: the denominator is then not row reduced.
ROW_REDUCED_RCOND = 1.0e-12

#: Relative tolerance of the rank decisions in the minimal realisation (slycot tb01pd),
#: applied to the balanced realisation.
MINIMAL_REALIZATION_TOL = 1.0e-10


@dataclass(frozen=True)
class LeftMatrixFraction:
    """``G(s) = D(tau s)^-1 N(s)`` with ``D`` and ``N`` given by ascending coefficients.

    ``denominator[k]`` multiplies ``(tau s)^k`` and ``numerator[k]`` multiplies ``s^k``;
    both are arrays of shape ``(degree + 1, rows, columns)``. With ``tau = eps`` this is
    the paper's equation (15), without folding ``eps^k`` into the coefficients.

    Parameters
    ----------
    denominator : numpy.ndarray of shape (degree + 1, r, r)
        Ascending coefficients of ``D(p)`` in the scaled variable ``p = tau s`` (dimensionless);
        a single ``(r, r)`` matrix is degree 0. Stored as a float array.
    numerator : numpy.ndarray of shape (degree + 1, r, m)
        Ascending coefficients of ``N(s)``, ``numerator[k]`` in the units of ``G`` times
        ``s^k`` (``s`` in 1/s); a single ``(r, m)`` matrix is degree 0. Stored as a float array.
    time_scale : float, optional
        ``tau``, in s (the paper's ``eps``); default 1.0.

    Raises
    ------
    railcar.errors.FractionError
        If a coefficient array is not numbers, not a sequence of matrices or not finite, the
        denominator is not square, the numerator's rows differ from the denominator's, or
        ``time_scale`` is not a finite positive number.
    """

    denominator: np.ndarray
    numerator: np.ndarray
    time_scale: float = 1.0

    def __post_init__(self) -> None:
        D = as_coefficients(self.denominator, "denominator")
        N = as_coefficients(self.numerator, "numerator")
        if D.shape[1] != D.shape[2]:
            raise FractionError(f"denominator must be square, got {D.shape[1]}x{D.shape[2]}")
        if N.shape[1] != D.shape[1]:
            raise FractionError(f"numerator has {N.shape[1]} rows, denominator {D.shape[1]}")
        object.__setattr__(self, "time_scale", as_positive("time scale", self.time_scale, "s", FractionError))
        object.__setattr__(self, "denominator", D)
        object.__setattr__(self, "numerator", N)

    # ----------------------------------------------------------------- shape
    @property
    def n_outputs(self) -> int:
        """Number of outputs ``r`` of ``G`` (the rows of the denominator), dimensionless."""
        return self.denominator.shape[1]

    @property
    def n_inputs(self) -> int:
        """Number of inputs ``m`` of ``G`` (the columns of the numerator), dimensionless."""
        return self.numerator.shape[2]

    def denominator_value(self, s: complex) -> np.ndarray:
        """``D(tau s)``.

        Parameters
        ----------
        s : complex
            Complex frequency, in 1/s (``j omega`` with ``omega`` in rad/s on the imaginary axis).

        Returns
        -------
        numpy.ndarray of shape (r, r)
            The complex matrix ``D(tau s)``, by Horner's rule.
        """
        return polynomial_matrix_value(self.denominator, self.time_scale * s)

    def numerator_value(self, s: complex) -> np.ndarray:
        """``N(s)``.

        Parameters
        ----------
        s : complex
            Complex frequency, in 1/s (``j omega`` with ``omega`` in rad/s on the imaginary axis).

        Returns
        -------
        numpy.ndarray of shape (r, m)
            The complex matrix ``N(s)``, by Horner's rule.
        """
        return polynomial_matrix_value(self.numerator, s)

    def __call__(self, s: complex) -> np.ndarray:
        """Direct evaluation ``D(tau s)^-1 N(s)`` at a complex frequency."""
        return np.linalg.solve(self.denominator_value(s), self.numerator_value(s))

    # ----------------------------------------------------------------- structure
    def scaled_numerator(self) -> np.ndarray:
        """Coefficients of ``N(p / tau)`` in the scaled variable ``p = tau s``.

        Returns
        -------
        numpy.ndarray of shape (degree + 1, r, m)
            ``numerator[k] * tau^-k``: the ascending coefficients in ``p`` (dimensionless), in
            the units of ``G``.
        """
        powers = self.time_scale ** -np.arange(self.numerator.shape[0], dtype=float)
        return self.numerator * powers[:, np.newaxis, np.newaxis]

    def _row_structure(self) -> tuple[np.ndarray, np.ndarray]:
        degrees = row_degrees(self.denominator)
        if np.any(degrees < 0):
            raise FractionError("the denominator has a zero row: D(s) is singular")
        leading = np.array([self.denominator[degrees[i], i] for i in range(self.n_outputs)])
        rcond = 1.0 / np.linalg.cond(leading) if np.all(np.isfinite(leading)) else 0.0
        if not rcond > ROW_REDUCED_RCOND:
            raise FractionError(
                f"the denominator is not row reduced (leading row coefficient matrix has "
                f"reciprocal condition {rcond:.2e}); its determinant degree is below the sum of "
                f"its row degrees {list(degrees)}")
        return degrees, leading

    def is_proper(self) -> bool:
        """True when each numerator row has at most the degree of the denominator row.

        Returns
        -------
        bool
            Whether the fraction is proper (for a row-reduced denominator).

        Raises
        ------
        railcar.errors.FractionError
            If the denominator has a zero row or is not row reduced (its leading row coefficient
            matrix has reciprocal condition number at most ``ROW_REDUCED_RCOND``).
        """
        degrees, _ = self._row_structure()
        return bool(np.all(row_degrees(self.numerator) <= degrees))

    def poles(self) -> np.ndarray:
        """Roots of ``det D(tau s)``: :func:`~railcar.lti.polynomial.determinant_roots` of D, divided by tau.

        Returns
        -------
        numpy.ndarray of shape (k,)
            The finite poles of ``G``, complex, in 1/s (rad/s for the imaginary parts).
        """
        return determinant_roots(self.denominator) / self.time_scale

    def _proper_structure(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Row degrees and leading row coefficients of D, the scaled numerator padded to the degree
        of D, and the feedthrough ``D_inf = D_hr^-1 N_hr`` (proper fractions only)."""
        if not self.is_proper():
            raise FractionError("the fraction is not proper: a numerator row has a higher degree "
                                "than the denominator row, so no state-space realisation exists")
        degrees, leading = self._row_structure()
        numerator = np.zeros((degrees.max() + 1, self.n_outputs, self.n_inputs))
        scaled = self.scaled_numerator()
        numerator[: scaled.shape[0]] = scaled[: degrees.max() + 1]
        leading_numerator = np.array([numerator[degrees[i], i] for i in range(self.n_outputs)])
        return degrees, leading, numerator, np.linalg.solve(leading, leading_numerator)

    def evaluation_condition(self, s: complex) -> float:
        """``||D_inf|| / ||G(s)||``: how much a state-space form must cancel at ``s``.

        Any realisation evaluates ``G = D_inf + (strictly proper part)``; where this ratio
        is large the two terms nearly cancel, and double precision gives at best
        ``eps_machine`` times this ratio of relative accuracy.

        Parameters
        ----------
        s : complex
            Complex frequency, in 1/s (``j omega`` with ``omega`` in rad/s on the imaginary axis).

        Returns
        -------
        float
            The ratio of spectral norms ``||D_inf||_2 / ||G(s)||_2``, dimensionless; at a zero of
            ``G`` (``G(s) = 0``) ``inf`` when ``D_inf`` is not zero (the terms cancel to the last
            digit) and 0 when it is (a strictly proper fraction: nothing to cancel).

        Raises
        ------
        railcar.errors.FractionError
            If the fraction is not proper, or the denominator has a zero row or is not row
            reduced.
        """
        feedthrough = float(np.linalg.norm(self._proper_structure()[3], 2))
        gain = float(np.linalg.norm(self(s), 2))
        if gain == 0.0:  # G(s) = 0: no division (a warning, an error under filterwarnings = error)
            return float("inf") if feedthrough > 0.0 else 0.0
        return feedthrough / gain

    # ----------------------------------------------------------------- realisation
    def realization(self, balance: bool = True) -> StateSpaceRealization:
        """The observer-form realisation of the module docstring, of order ``sum(row degrees of D)``.

        Realised in ``p = tau s`` and mapped back by ``A = A_p / tau, B = B_p / tau``; always
        observable, minimal iff ``D`` and ``N`` are left coprime
        (:meth:`minimal_realization`).

        Parameters
        ----------
        balance : bool, optional
            Whether to balance the system matrix diagonally afterwards
            (:func:`~railcar.lti.balance.balance_system_matrix`, slycot ``tb01id``); default True.

        Returns
        -------
        StateSpaceRealization
            ``A, B, C, D_inf`` (``A`` in 1/s) with a ``method`` string saying how it was built.

        Raises
        ------
        railcar.errors.FractionError
            If the fraction is not proper, or the denominator has a zero row or is not row
            reduced.
        """
        degrees, leading, numerator, feedthrough = self._proper_structure()
        r, m = self.n_outputs, self.n_inputs
        n = int(degrees.sum())
        offsets = np.concatenate([[0], np.cumsum(degrees)])
        A0, C0 = np.zeros((n, n)), np.zeros((r, n))
        D_lr, N_lr = np.zeros((n, r)), np.zeros((n, m))
        for i in range(r):
            k, start = degrees[i], offsets[i]
            if k == 0:
                continue
            A0[start:start + k - 1, start + 1:start + k] = np.eye(k - 1)
            C0[i, start] = 1.0
            for j in range(k):  # state j of block i goes with p^(k - 1 - j)
                D_lr[start + j] = self.denominator[k - 1 - j, i]
                N_lr[start + j] = numerator[k - 1 - j, i]
        leading_inverse = np.linalg.inv(leading)
        A_p = A0 - D_lr @ leading_inverse @ C0
        B_p = N_lr - D_lr @ feedthrough
        C = leading_inverse @ C0
        A, B = A_p / self.time_scale, B_p / self.time_scale
        method = "observer form of the left fraction in p = tau s"
        if balance and n > 0:
            A, B, C = balance_system_matrix(A, B, C)
            method += ", balanced (slycot tb01id)"
        return StateSpaceRealization(A, B, C, feedthrough, method)

    def minimal_realization(self, tol: float = MINIMAL_REALIZATION_TOL) -> StateSpaceRealization:
        """A minimal realisation: the observer form with its uncontrollable part removed (tb01pd).

        The observer form is always observable, so only a common left factor of D and N
        (a fraction that is not left coprime) makes it non-minimal.

        Parameters
        ----------
        tol : float, optional
            Relative tolerance of the rank decisions of slycot ``tb01pd``, dimensionless,
            applied to the balanced realisation; default ``MINIMAL_REALIZATION_TOL`` (1e-10).

        Returns
        -------
        StateSpaceRealization
            The reduced ``A, B, C`` and the unchanged feedthrough ``D_inf``; the full
            realisation itself when its order is 0.

        Raises
        ------
        railcar.errors.FractionError
            If the fraction is not proper, or the denominator has a zero row or is not row
            reduced.
        """
        full = self.realization(balance=True)
        if full.order == 0:
            return full
        import slycot

        n, m, p = full.order, full.B.shape[1], full.C.shape[0]
        A, B, C, order = slycot.tb01pd(n, m, p, full.A.copy(), full.B.copy(), full.C.copy(),
                                       job="M", equil="S", tol=tol)[:4]
        return StateSpaceRealization(A[:order, :order], B[:order, :m], C[:p, :order], full.D.copy(),
                                     full.method + ", minimal (slycot tb01pd)")

