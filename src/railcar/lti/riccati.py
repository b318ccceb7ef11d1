"""The stabilising solution of a continuous algebraic Riccati equation, checked.

``A^T P + P A - (P B + S) R^-1 (B^T P + S^T) + Q = 0`` with ``A - B K`` Hurwitz,
``K = R^-1 (B^T P + S^T)``. A model in SI units spans many decades (a wheelset's displacement in
metres, a force in newtons, a Pade section's state at a kilohertz), and the Hamiltonian's stable
subspace is then found inaccurately or not at all; so the equation is solved on the balanced system
``x = T x_b`` (:func:`~railcar.lti.balance.balance_state_space`, T diagonal, exact in floating
point: powers of two) by scipy's Schur method, with python-control's (slycot ``sb02md``) as the
second attempt, and the answer is accepted only when its relative residual is below
:data:`RICCATI_RESIDUAL_RTOL` and ``A - B K`` is Hurwitz.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg

from ..errors import AnalysisError
from .balance import balance_state_space

__all__ = ["RICCATI_RESIDUAL_RTOL", "minimum_energy_riccati", "riccati_residual", "stabilising_riccati"]

#: The largest accepted residual of the equation, relative to ``||Q|| + ||P B R^-1 B^T P||``
#: (the size of its terms): 1e-8 leaves room for the solvers' 1e-12 or so on a 100-state problem.
RICCATI_RESIDUAL_RTOL = 1e-8
#: A pole within this fraction of its modulus (or of 1/s) from the imaginary axis is on it, and an
#: unstable mode whose controllability Gramian is below this fraction of the largest is uncontrollable.
MINIMUM_ENERGY_AXIS_RTOL = 1e-10


def riccati_residual(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray,
                     P: np.ndarray) -> float:
    """The relative residual of ``P`` (module docstring)."""
    gain_term = (P @ B + S) @ np.linalg.solve(R, B.T @ P + S.T)
    residual = A.T @ P + P @ A - gain_term + Q
    return float(np.linalg.norm(residual) / max(np.linalg.norm(Q) + np.linalg.norm(gain_term), 1e-300))


def stabilising_riccati(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray | None = None,
                        what: str = "Riccati equation") -> tuple[np.ndarray, np.ndarray]:
    """``(P, K)`` of the equation (module docstring); :class:`~railcar.errors.AnalysisError` naming
    ``what`` and the best residual when neither solver gives a stabilising solution."""
    A, B, Q, R = (np.asarray(m, dtype=float) for m in (A, B, Q, R))
    S = np.zeros(B.shape) if S is None else np.asarray(S, dtype=float)
    A_b, B_b, _, scale = balance_state_space(A, B)
    Q_b, S_b = Q * np.outer(scale, scale), S * scale[:, None]
    failures = []
    for solver in (_scipy_solution, _slycot_solution):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                P_b = solver(A_b, B_b, Q_b, R, S_b)
        except (ValueError, np.linalg.LinAlgError, ArithmeticError, UserWarning) as error:
            failures.append(" ".join(str(error).split()) or type(error).__name__)
            continue
        P_b = 0.5 * (P_b + P_b.T)
        P = P_b / np.outer(scale, scale)
        K = np.linalg.solve(R, B.T @ P + S.T)
        residual = riccati_residual(A_b, B_b, Q_b, R, S_b, P_b)
        abscissa = float(np.max(np.linalg.eigvals(A_b - B_b @ (K * scale[None, :])).real))
        if residual <= RICCATI_RESIDUAL_RTOL and abscissa < 0:
            return P, K
        failures.append(f"residual {residual:.2g}, closed-loop abscissa {abscissa:.3g} 1/s")
    raise AnalysisError(f"the {what} has no stabilising solution that the solvers find: {'; '.join(failures)}")


def _scipy_solution(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray) -> np.ndarray:
    return scipy.linalg.solve_continuous_are(A, B, Q, R, s=S)


def _slycot_solution(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray) -> np.ndarray:
    import control

    P, _, _ = control.care(A, B, Q, R, S)
    return np.asarray(P)


def minimum_energy_riccati(A: np.ndarray, B: np.ndarray, R: np.ndarray | None = None
                           ) -> tuple[np.ndarray, np.ndarray]:
    """``(P, K)`` of the equation with ``Q = 0``, the minimum-energy stabilising state feedback: it
    moves each pole of A in the closed right half plane to its mirror image and leaves the others.

    Solved without the Hamiltonian (whose eigenvalues are then the pairs ``+-lambda`` of every pole,
    the lightly damped stable ones among them, so that Schur methods lose their accuracy): in the
    ordered real Schur form ``A = Z [[T_s, T_su], [0, T_u]] Z^T`` of the balanced A, the antistable
    block's solution is ``P_u = Y^-1`` with ``T_u Y + Y T_u^T = B_u R^-1 B_u^T`` (a Lyapunov equation,
    Y positive definite when the unstable modes are controllable) and ``P = Z diag(0, P_u) Z^T``.
    :class:`~railcar.errors.AnalysisError` when an unstable mode cannot be controlled or A has a pole
    on the imaginary axis."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    R = np.eye(B.shape[1]) if R is None else np.asarray(R, dtype=float)
    A_b, B_b, _, scale = balance_state_space(A, B)
    T, Z, stable = scipy.linalg.schur(A_b, output="real", sort="lhp")
    poles = np.linalg.eigvals(A_b)
    if np.any(np.abs(poles.real) <= MINIMUM_ENERGY_AXIS_RTOL * np.maximum(np.abs(poles), 1.0)):
        raise AnalysisError("the minimum-energy Riccati equation needs no pole on the imaginary axis")
    P_b = np.zeros_like(A_b)
    if stable < A_b.shape[0]:
        T_u = T[stable:, stable:]
        B_u = (Z.T @ B_b)[stable:]
        Y = scipy.linalg.solve_continuous_lyapunov(T_u, B_u @ np.linalg.solve(R, B_u.T))
        Y = 0.5 * (Y + Y.T)
        eigenvalues = np.linalg.eigvalsh(Y)
        if not eigenvalues[0] > MINIMUM_ENERGY_AXIS_RTOL * eigenvalues[-1]:
            raise AnalysisError("an unstable mode cannot be controlled: the minimum-energy Riccati equation has "
                                "no stabilising solution")
        P_u = np.linalg.inv(Y)
        Z_u = Z[:, stable:]
        P_b = Z_u @ (0.5 * (P_u + P_u.T)) @ Z_u.T
    P = P_b / np.outer(scale, scale)
    K = np.linalg.solve(R, B.T @ P)
    return P, K
