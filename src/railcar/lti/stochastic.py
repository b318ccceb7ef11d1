"""Stationary response to coloured noise: Lyapunov covariances (also of delayed copies of one
signal, exactly), exact white-noise discretisation, and the variance of a PSD.

A coloured source is a stable filter ``x_s' = A_s x_s + B_s n``, signals ``C_s x_s``, driven by
unit white noise n (two-sided intensity 1, ``E n(t) n(t')^T = I delta(t - t')``): its signals have
the one-sided PSD ``G(w) = (1 / pi) H(j w) H(j w)^*`` in units^2/(rad/s), and a system driven by
it has the stationary state covariance P of ``A P + P A^T + B B^T = 0``. Everything here is
railcar-agnostic; the Lyapunov equations are solved on balanced matrices (:mod:`.balance`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import SimulationError
from ..units import as_positive
from .balance import balance_state_space
from .named import NamedSystem

__all__ = [
    "ColouredSource",
    "delayed_branches_covariance",
    "driven_system",
    "psd_variance",
    "stability_and_covariance",
    "stationary_covariance",
    "white_noise_discretisation",
]

#: A derivative of a source's signals exists (finite variance) only while ``C A^(k-1) B`` vanishes:
#: "vanishes" relative to ``||C|| ||A||^(k-1) ||B||`` below this.
DERIVATIVE_EXISTS_RTOL = 1e-12


def stability_and_covariance(A: np.ndarray, B: np.ndarray, C: np.ndarray | None = None
                             ) -> tuple[float, np.ndarray | None]:
    """The spectral abscissa of A (1/s) and, when A is Hurwitz, the stationary covariance ``P`` of
    ``x' = A x + B n`` (``A P + P A^T + B B^T = 0``), or of the outputs ``C x`` (``C P C^T``) when C
    is given; both from one real Schur form of the balanced A (Bartels-Stewart:
    ``T Y + Y T^T = -W W^T``, ``W = Z^T B``, by LAPACK ``trsyl``; ``P = Z Y Z^T``). ``None`` for an
    unstable A."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    if A.size == 0:
        return -np.inf, np.zeros((0, 0) if C is None else (len(C), len(C)))
    A_b, B_b, C_b, scale = balance_state_space(A, B, None if C is None else np.asarray(C, dtype=float))
    T, Z = scipy.linalg.schur(A_b, output="real")
    # A 2 x 2 block of a complex pair has equal diagonal entries, the pair's real part.
    abscissa = float(np.max(np.diag(T)))
    if not abscissa < 0:
        return abscissa, None
    W = Z.T @ B_b
    Y, factor, info = scipy.linalg.lapack.dtrsyl(T, T, -(W @ W.T), trana="N", tranb="T", isgn=1)
    if info < 0:
        raise SimulationError(f"LAPACK trsyl failed (argument {-info})")
    Y = 0.5 * (Y + Y.T) / factor
    if C is not None:
        V = C_b @ Z
        return abscissa, V @ Y @ V.T
    return abscissa, (Z @ Y @ Z.T) * scale[:, np.newaxis] * scale[np.newaxis, :]


def stationary_covariance(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The stationary covariance ``P`` of ``x' = A x + B n``, n unit white noise:
    ``A P + P A^T + B B^T = 0`` (:func:`stability_and_covariance`). Raises
    :class:`~railcar.errors.SimulationError` unless A is Hurwitz."""
    abscissa, P = stability_and_covariance(A, B)
    if P is None:
        raise SimulationError(f"no stationary covariance: the system is not asymptotically stable "
                              f"(spectral abscissa {abscissa:.3g} 1/s)")
    return P


def white_noise_discretisation(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Phi, Q)`` of the exact sampled process ``x_(k+1) = Phi x_k + w_k``, ``w_k ~ N(0, Q)``,
    ``Q = int_0^dt e^(A s) B B^T e^(A^T s) ds`` (Van Loan, IEEE TAC 23, 1978: one exponential of
    ``[[-A, B B^T], [0, A^T]] dt``)."""
    dt = as_positive("time step", dt, "s", SimulationError)
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    n = A.shape[0]
    A_b, B_b, _, scale = balance_state_space(A, B)
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n], block[:n, n:], block[n:, n:] = -A_b * dt, B_b @ B_b.T * dt, A_b.T * dt
    exponential = scipy.linalg.expm(block)
    Phi_b = exponential[n:, n:].T
    Q_b = Phi_b @ exponential[:n, n:]
    Q_b = 0.5 * (Q_b + Q_b.T)
    Phi = Phi_b * scale[:, np.newaxis] / scale[np.newaxis, :]
    return Phi, Q_b * scale[:, np.newaxis] * scale[np.newaxis, :]


@dataclass(frozen=True)
class ColouredSource:
    """``x_s' = A x_s + B n``, signals ``C x_s`` (strictly proper: no white noise reaches them)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    def derivative_output(self, order: int) -> np.ndarray:
        """``C A^order``: the ``order``-th time derivative of the signals, which exists while the
        source's relative degree exceeds ``order``; :class:`~railcar.errors.SimulationError`
        otherwise (the derivative would hold white noise, of infinite variance)."""
        C = self.C
        for k in range(order):
            leak = C @ self.B
            bound = np.linalg.norm(C) * np.linalg.norm(self.B) + 1e-300
            if np.linalg.norm(leak) > DERIVATIVE_EXISTS_RTOL * bound:
                raise SimulationError(f"the source's signals have no derivative of order {k + 1} with finite variance "
                                      f"(relative degree {k + 1}): raise the source's relative degree")
            C = C @ self.A
        return C

    def response(self, s: complex) -> np.ndarray:
        """``H(s) = C (s I - A)^-1 B``."""
        return self.C @ np.linalg.solve(s * np.eye(self.n_states) - self.A, self.B)

    def then(self, A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray) -> ColouredSource:
        """The source followed by the system ``(A, B, C, D)`` (its input: this source's signals)."""
        n_s, n = self.n_states, A.shape[0]
        A_new = np.block([[self.A, np.zeros((n_s, n))], [B @ self.C, A]])
        return ColouredSource(A_new, np.vstack([self.B, np.zeros((n, self.B.shape[1]))]),
                              np.hstack([D @ self.C, C]))


def delayed_branches_covariance(system: NamedSystem, source: ColouredSource, inputs: Mapping[str, int],
                                delays_s: np.ndarray, outputs: tuple[str, ...]) -> np.ndarray:
    """The stationary covariance of the ``outputs`` groups of ``system`` when column j of every input
    group ``g`` in ``inputs`` carries the ``inputs[g]``-th derivative of the source's one signal
    delayed by ``delays_s[j]``: exact, without approximating the delays.

    By linearity the response is ``sum_j o_j(t - tau_j)``, ``o_j`` the response to the undelayed
    signal at column j alone. The branches and the source form one system ``Z`` (the source's states,
    then one copy of the system's states per branch) with stationary covariance ``P_Z`` (Lyapunov)
    and lagged covariance ``E Z(t + d) Z(t)^T = e^(A_Z d) P_Z`` (d >= 0), so
    ``cov = sum_ij G_i E[Z(t - tau_i) Z(t - tau_j)^T] G_j^T`` with ``G_j`` branch j's output map."""
    delays = np.asarray(delays_s, dtype=float)
    if source.C.shape[0] != 1:
        raise SimulationError(f"the source must have one signal, it has {source.C.shape[0]}")
    width = {system.B[g].shape[1] for g in inputs}
    if width != {len(delays)}:
        raise SimulationError(f"every input group needs one column per delay ({len(delays)}), got {sorted(width)}")
    n, n_s, branches = system.n_states, source.n_states, len(delays)
    size = n_s + branches * n
    A_Z = np.zeros((size, size))
    A_Z[:n_s, :n_s] = source.A
    C_out = np.vstack([system.C[o] for o in outputs])
    G = []
    for j in range(branches):
        rows = slice(n_s + j * n, n_s + (j + 1) * n)
        A_Z[rows, rows] = system.A
        G_j = np.zeros((C_out.shape[0], size))
        G_j[:, rows] = C_out
        for group, order in inputs.items():
            signal = source.derivative_output(order)
            A_Z[rows, :n_s] += system.B[group][:, [j]] @ signal
            direct = np.vstack([system.feedthrough(o, group) for o in outputs])[:, [j]]
            G_j[:, :n_s] += direct @ signal
        G.append(G_j)
    B_Z = np.vstack([source.B, np.zeros((branches * n, source.B.shape[1]))])
    P_Z = stationary_covariance(A_Z, B_Z)
    A_b, _, _, scale = balance_state_space(A_Z)
    covariance = np.zeros((C_out.shape[0], C_out.shape[0]))
    for i in range(branches):
        for j in range(branches):
            lag = delays[j] - delays[i]  # Z(t - tau_i) leads Z(t - tau_j) by this
            if lag >= 0:
                transition = scipy.linalg.expm(A_b * lag) * scale[:, np.newaxis] / scale[np.newaxis, :]
                cross = transition @ P_Z
            else:
                transition = scipy.linalg.expm(A_b * -lag) * scale[:, np.newaxis] / scale[np.newaxis, :]
                cross = P_Z @ transition.T
            covariance += G[i] @ cross @ G[j].T
    return 0.5 * (covariance + covariance.T)


def driven_system(system: NamedSystem, source: ColouredSource, inputs: Mapping[str, int],
                  outputs: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C)`` of ``system`` with the input groups ``inputs`` driven by the source: each
    group ``g`` gets the ``inputs[g]``-th derivative of the source's signals (as many signals as
    the group has inputs), the others nothing; input the source's white noise, outputs the
    ``outputs`` groups stacked. States: the system's, then the source's."""
    n, n_s = system.n_states, source.n_states
    coupling = np.zeros((n, n_s))
    C_out = [np.hstack([system.C[o], np.zeros((system.C[o].shape[0], n_s))]) for o in outputs]
    for group, order in inputs.items():
        signal = source.derivative_output(order)
        coupling += system.B[group] @ signal
        for i, o in enumerate(outputs):
            C_out[i][:, n:] += system.feedthrough(o, group) @ signal
    A = np.block([[system.A, coupling], [np.zeros((n_s, n)), source.A]])
    B = np.vstack([np.zeros((n, source.B.shape[1])), source.B])
    return A, B, np.vstack(C_out)


def psd_variance(frequencies_rad_s: np.ndarray, psd: np.ndarray) -> np.ndarray:
    """``int G(w) dw`` of a one-sided PSD sampled on a grid (rad/s; trapezoidal rule along axis 0)."""
    return np.trapezoid(np.asarray(psd), np.asarray(frequencies_rad_s, dtype=float), axis=0)
