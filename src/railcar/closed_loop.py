"""The closed loop of a plant and a realised output-feedback controller, with named signals.

The controller of the paper acts on ``sigma = -y + eta(t)`` (equation (5)); with the
controller realised as ``x_c_dot = A_c x_c + B_c sigma``, ``u = C_c x_c + D_c sigma``::

    u      = -D_c C x + C_c x_c + D_c eta
    x_dot  = (A - B D_c C) x + B C_c x_c + B D_c eta + B_d d + B_t y_t
    x_c_dot = -B_c C x + A_c x_c + B_c eta

The closed-loop state is ``[x; x_c]``; its inputs are the manifold signal ``eta``
(``eta_1 ..``), the disturbance forces ``d`` and the track alignment ``y_t``; its
outputs the measured ``y``, the control forces ``u`` and the plant's performance outputs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .analysis import balance_state_space
from .fraction import StateSpaceRealization
from .plant import RailcarPlant


@dataclass(frozen=True)
class ClosedLoop:
    """State-space matrices of the closed loop and the names of its signals."""

    plant: RailcarPlant = field(repr=False)
    controller: StateSpaceRealization = field(repr=False)
    A: np.ndarray = field(repr=False)
    B: dict[str, np.ndarray] = field(repr=False)
    C: dict[str, np.ndarray] = field(repr=False)
    D: dict[tuple[str, str], np.ndarray] = field(repr=False)
    state_names: tuple[str, ...] = ()
    input_names: dict[str, tuple[str, ...]] = field(default_factory=dict)
    output_names: dict[str, tuple[str, ...]] = field(default_factory=dict)

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    def poles(self) -> np.ndarray:
        """Closed-loop eigenvalues."""
        return np.linalg.eigvals(self.A)

    def max_real_eigenvalue(self) -> float:
        return float(np.max(self.poles().real))

    @property
    def stable(self) -> bool:
        return self.max_real_eigenvalue() < 0.0

    def matrices(self, inputs: Sequence[str] = ("disturbance",),
                 outputs: Sequence[str] = ("measured", "control", "performance")
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[str], list[str]]:
        """``(A, B, C, D, input names, output names)`` for chosen input and output groups.

        Input groups: ``reference`` (eta), ``disturbance``, ``track``. Output groups:
        ``measured``, ``control``, ``performance``.
        """
        for group in inputs:
            if group not in self.B:
                raise ValueError(f"unknown closed-loop input group {group!r}; use {sorted(self.B)}")
        for group in outputs:
            if group not in self.C:
                raise ValueError(f"unknown closed-loop output group {group!r}; use {sorted(self.C)}")
        B = np.hstack([self.B[g] for g in inputs])
        C = np.vstack([self.C[g] for g in outputs])
        D = np.vstack([np.hstack([self.D[(o, i)] for i in inputs]) for o in outputs])
        input_names = [n for g in inputs for n in self.input_names[g]]
        output_names = [n for g in outputs for n in self.output_names[g]]
        return self.A, B, C, D, input_names, output_names

    def to_statespace(self, inputs: Sequence[str] = ("disturbance",),
                      outputs: Sequence[str] = ("measured", "control", "performance")):
        """A python-control ``StateSpace`` of the chosen input and output groups, with names."""
        import control

        A, B, C, D, input_names, output_names = self.matrices(inputs, outputs)
        return control.ss(A, B, C, D, states=list(self.state_names), inputs=input_names,
                          outputs=output_names, name="railcar_closed_loop")


def close_loop(plant: RailcarPlant, controller: StateSpaceRealization) -> ClosedLoop:
    """Interconnect ``plant`` and ``controller`` (input sigma = -y + eta, output u)."""
    Ac, Bc, Cc, Dc = controller.A, controller.B, controller.C, controller.D
    r_in, r_out = Bc.shape[1], Cc.shape[0]
    if r_in != plant.n_outputs or r_out != plant.n_inputs:
        raise ValueError(f"controller is {r_out}x{r_in}, plant needs {plant.n_inputs}x{plant.n_outputs}")
    _n, nc = plant.n_states, Ac.shape[0]
    C_y = plant.C
    A = np.block([[plant.A - plant.B @ Dc @ C_y, plant.B @ Cc], [-Bc @ C_y, Ac]])
    zeros_c = np.zeros((nc, plant.B.shape[1]))
    B = {
        "reference": np.vstack([plant.B @ Dc, Bc]),
        "disturbance": np.vstack([plant.B_disturbance, zeros_c]),
        "track": np.vstack([plant.B_track, np.zeros((nc, plant.B_track.shape[1]))]),
    }
    control_row = np.hstack([-Dc @ C_y, Cc])
    D_pu = plant.D_performance_control
    C = {
        "measured": np.hstack([C_y, np.zeros((plant.n_outputs, nc))]),
        "control": control_row,
        "performance": np.hstack([plant.C_performance, np.zeros((len(plant.performance_names), nc))])
        + D_pu @ control_row,
    }
    n_y, n_u = plant.n_outputs, plant.n_inputs
    D = {
        ("measured", "reference"): np.zeros((n_y, r_in)),
        ("measured", "disturbance"): np.zeros((n_y, plant.B_disturbance.shape[1])),
        ("measured", "track"): np.zeros((n_y, plant.B_track.shape[1])),
        ("control", "reference"): Dc.copy(),
        ("control", "disturbance"): np.zeros((n_u, plant.B_disturbance.shape[1])),
        ("control", "track"): np.zeros((n_u, plant.B_track.shape[1])),
        ("performance", "reference"): D_pu @ Dc,
        ("performance", "disturbance"): plant.D_performance_disturbance.copy(),
        ("performance", "track"): plant.D_performance_track.copy(),
    }
    state_names = plant.state_names + tuple(f"controller_{i + 1}" for i in range(nc))
    input_names = {
        "reference": tuple(f"eta_{name}" for name in plant.output_names),
        "disturbance": plant.disturbance_names,
        "track": plant.track_names,
    }
    output_names = {
        "measured": tuple(f"measured_{name}" for name in plant.output_names),
        "control": plant.input_names,
        "performance": plant.performance_names,
    }
    return ClosedLoop(plant=plant, controller=controller, A=A, B=B, C=C, D=D,
                      state_names=state_names, input_names=input_names, output_names=output_names)


def equivalent_closed_loop_matrix(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                                  N: np.ndarray, eps: float) -> np.ndarray:
    """An exact closed-loop state matrix of plant (A, B, C) with ``D(eps s) u = -N(s) y``,
    free of the controller's ``eps^-nu`` gains.

    Along the closed loop ``s^k y = C A^k x + sum_(j<k) H_(j+1) s^(k-1-j) u`` with
    ``H_j = C A^(j-1) B``, so ``N(s) y = K_x x + Q(s) u`` with ``K_x = sum_k N_k C A^k`` and
    ``Q(s) = sum_m s^m sum_(k>m) N_k H_(k-m)`` (``Q = N_rho H_rho = D_0`` when the lower Markov
    parameters vanish). The closed-loop polynomial matrix ``[[sI - A, -B], [N(s) C, D(eps s)]]``
    is thereby unimodularly equivalent to ``[[sI - A, -B], [K_x, D(eps s) + Q(s)]]``, whose
    realisation with states ``x, w_k = eps^k u^(k)`` (k < nu) has gains of order ``1 / eps``
    only. Its eigenvalues are the closed-loop poles; the direct interconnection
    (:func:`close_loop`) forms ``B D_inf C`` with ``D_inf = O(eps^-nu)`` and loses the slow poles
    to rounding once ``eps^-nu`` approaches ``1 / eps_machine``.

    ``D`` holds ``D_0 .. D_nu`` (only ``D_1 .. D_nu`` are the controller's), ``N`` holds
    ``N_0 .. N_rho``. The plant matrices should be balanced.
    """
    n, r = A.shape[0], B.shape[1]
    nu, rho = D.shape[0] - 1, N.shape[0] - 1
    if nu < rho:
        raise ValueError(f"nu = {nu} < rho = {rho}: the controller is not proper")
    K_x = np.zeros((r, n))
    C_power = C.copy()
    markov = []
    for k in range(rho + 1):
        K_x += N[k] @ C_power
        markov.append(C_power @ B)  # H_(k+1)
        C_power = C_power @ A
    size = n + r * nu
    closed = np.zeros((size, size))
    closed[:n, :n] = A
    closed[:n, n:n + r] = B
    for k in range(nu - 1):
        closed[n + k * r:n + (k + 1) * r, n + (k + 1) * r:n + (k + 2) * r] = np.eye(r) / eps
    leading_inverse = np.linalg.inv(D[nu])
    last = slice(n + (nu - 1) * r, n + nu * r)
    closed[last, :n] = -leading_inverse @ K_x / eps
    for m in range(nu):
        # Coefficient of w_m = eps^m u^(m): D_m (m >= 1) + eps^-m sum_(k>m) N_k H_(k-m).
        coefficient = D[m].copy() if m >= 1 else np.zeros((r, r))
        for k in range(m + 1, rho + 1):
            coefficient += N[k] @ markov[k - m - 1] * eps ** (-m)
        closed[last, n + m * r:n + (m + 1) * r] = -leading_inverse @ coefficient / eps
    return closed


def equivalent_closed_loop(plant, D: np.ndarray, N: np.ndarray, eps: float,
                           derivative_rtol: float = 1e-9) -> ClosedLoop:
    """The closed loop in the eps-robust coordinates of :func:`equivalent_closed_loop_matrix`,
    with the same named inputs (``disturbance``, ``track``) and outputs (``measured``, ``control``,
    ``performance``) as :func:`close_loop`, for simulation at small eps. ``eta`` is zero.

    An input w enters the control law through ``Q_w(s) = sum_m s^m sum_(k>m) N_k C A^(k-m-1) B_w``
    (the same expansion of ``N(s) y`` as for u). Inputs whose ``Q_w`` has terms in s would need
    their own derivatives; they are left out of the result (a matched disturbance never has such
    terms, since it enters like u). An input group is dropped when
    ``||Q_w,m|| > derivative_rtol * ||Q_w,0||`` for some m >= 1.
    """
    A, B, C, scale = balance_state_space(plant.A, plant.B, plant.C)
    n, r = A.shape[0], B.shape[1]
    nu, rho = D.shape[0] - 1, N.shape[0] - 1
    closed = equivalent_closed_loop_matrix(A, B, C, D, N, eps)
    size = closed.shape[0]
    leading_inverse = np.linalg.inv(D[nu])
    last = slice(n + (nu - 1) * r, n + nu * r)
    groups = {"disturbance": plant.B_disturbance, "track": plant.B_track}
    B_out: dict[str, np.ndarray] = {}
    for group, B_w in groups.items():
        B_w = B_w / scale[:, np.newaxis]
        if B_w.shape[1] == 0:
            continue
        powers = [C @ np.linalg.matrix_power(A, j) @ B_w for j in range(rho)]
        Q = [sum(N[k] @ powers[k - m - 1] for k in range(m + 1, rho + 1)) for m in range(rho)]
        if any(np.linalg.norm(Q[m]) > derivative_rtol * max(np.linalg.norm(Q[0]), 1e-300) for m in range(1, rho)):
            continue
        column = np.zeros((size, B_w.shape[1]))
        column[:n] = B_w
        column[last] = -leading_inverse @ Q[0] / eps
        B_out[group] = column
    # Outputs in the original (unbalanced) plant coordinates: x = scale * x_balanced, u = w_0.
    to_plant = np.hstack([np.diag(scale), np.zeros((n, size - n))])
    control_row = np.zeros((r, size))
    control_row[:, n:n + r] = np.eye(r)
    D_pu = plant.D_performance_control
    C_out = {"measured": plant.C @ to_plant, "control": control_row,
             "performance": plant.C_performance @ to_plant + D_pu @ control_row}
    D_out = {}
    for group in B_out:
        width = B_out[group].shape[1]
        D_out[("measured", group)] = np.zeros((plant.n_outputs, width))
        D_out[("control", group)] = np.zeros((r, width))
        D_out[("performance", group)] = (plant.D_performance_disturbance if group == "disturbance"
                                         else plant.D_performance_track).copy()
    state_names = plant.state_names + tuple(f"eps^{k} u^({k})_{i + 1}" for k in range(nu) for i in range(r))
    input_names = {"disturbance": plant.disturbance_names, "track": plant.track_names}
    output_names = {"measured": tuple(f"measured_{name}" for name in plant.output_names),
                    "control": plant.input_names, "performance": plant.performance_names}
    return ClosedLoop(plant=plant, controller=None, A=closed, B=B_out, C=C_out, D=D_out,
                      state_names=state_names, input_names={g: input_names[g] for g in B_out},
                      output_names=output_names)
