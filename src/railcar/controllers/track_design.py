"""A design for the track: the H2 (LQG) output feedback whose disturbance is the track the car rides on.

The other designs are tuned to the paper's force disturbance (Section 4: a band-limited force on the
wheelsets). A car rides on the track's alignment, which enters every wheelset through its creep and
gravitational forces, one wheelset after another. This design's generalised plant has:

* the plant with its actuators (:func:`railcar.dynamics.build_plant`), and before each actuator the
  hardware's input delay ``tau_u`` (the computation delay plus half a sample of the hold), a Pade
  cascade (:func:`railcar.lti.pade_delay`);
* the track: the alignment under wheelset 1 from a rational shaping filter driven by unit white
  noise (the track's spectrum at the plant's speed), under wheelset j the same delayed by
  ``tau_j`` (a Pade cascade for each gap between consecutive wheelsets, as many sections as keep
  its phase within :data:`railcar.lti.delay.DELAY_PHASE_TOLERANCE_RAD` up to
  :attr:`TrackDesign.highest_rad_s`); the evaluation (:mod:`railcar.evaluation.ride`) has the
  delays exact;
* the performance: each floor point's lateral acceleration through the comfort weighting
  (:data:`railcar.dynamics.FLOOR_ACCELERATIONS`), and the commanded forces divided by a force weight;
* the sensor noise of the hardware, white at the sample rate: intensity ``sigma_i^2 h``.

The H2 controller is the LQG one of this plant (the separation principle), ``x_e' = A x_e + B u +
L (y - C x_e)``, ``u = -K x_e``; its two Riccati equations are solved by their structure, which
makes them well posed: the track's states cannot be controlled and the weighting's cannot be
observed. The regulator's equation is solved on the rest (:func:`railcar.lti.stabilising_riccati`)
and the track's part of K, the feedforward of the previewed track, from a Sylvester equation; the
estimator's on the plant and the track, the weighting's part of L from a Sylvester equation.

The force weight is found by bisection on its logarithm so that the largest rms command force of
the design model's closed loop (track and sensor noise, a Lyapunov equation) equals the force
budget: by default the rms whose Gaussian force exceeds the hardware's limit on any of the ``m``
channels for at most :data:`DEFAULT_LIMIT_FRACTION` of the time (the union bound:
``limit / Phi^-1(1 - fraction / (2 m))``, 3.3 kN for 10 kN and four actuators).
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
import scipy.linalg
import scipy.stats

from ..disturbance_band import DISTURBANCE_BANDWIDTH_HZ
from ..dynamics import FLOOR_ACCELERATIONS, wheelset_delays
from ..dynamics.plant import RELATIVE_DISPLACEMENTS
from ..errors import AnalysisError, DesignError
from ..lti import Plant, StateSpaceRealization
from ..lti.delay import delay_sections, pade_delay
from ..lti.riccati import minimum_energy_riccati, stabilising_riccati
from ..lti.statespace import series
from ..lti.stochastic import stability_and_covariance
from ..units import as_instance, as_non_negative, as_positive
from .base import MIN_DECAY_RATE_PER_S
from .realised import RealisedController

__all__ = [
    "DEFAULT_LIMIT_FRACTION",
    "FORCE_BUDGET_RTOL",
    "LeastStabilisingForce",
    "TrackDesign",
    "TrackFigures",
    "TrackShaping",
    "design_for_track",
    "design_noise_and_budget",
    "force_budget_n",
    "least_stabilising_force",
    "track_figures",
    "track_generalised_plant",
]

#: The fraction of time the commanded force may sit at the hardware's limit (on any channel).
DEFAULT_LIMIT_FRACTION = 0.01
#: The force weight's bisection stops when the rms force is within this fraction of the budget.
FORCE_BUDGET_RTOL = 0.01
#: The command's weight rises from 1 to :data:`DEFAULT_ROLLOFF_RATIO` above this frequency (Hz), a
#: lead ``(s / w_1 + 1) / (s / w_2 + 1)``: the controller then rolls off where the sampled loop's
#: delay and hold would eat its phase.
DEFAULT_ROLLOFF_HZ = 10.0
DEFAULT_ROLLOFF_RATIO = 100.0
#: The estimator's allowance for the model being wrong (N rms on each wheelset over the paper's
#: disturbance band, :data:`railcar.disturbance_band.DISTURBANCE_BAND_HZ`): a car in service differs
#: from its model in conicity, creep and mass, and that difference acts on the wheelsets as an
#: unknown force. An estimator that believes only in the track trusts the nominal model so fully
#: that no other car survives it; this process noise, at the plant's force inputs, brings back the
#: regulator's robustness at those inputs (the idea of loop transfer recovery). Not in the force budget.
DEFAULT_MODEL_ERROR_FORCE_RMS_N = 1.5e3
#: The wheelsets' displacements relative to the track are weighed too, each divided by this (m;
#: Bryson's rule: what is acceptable, a fraction of the flange clearance): the comfort weighting alone
#: would let the wheelsets roam, and damping them is what keeps a car of another conicity stable.
DEFAULT_RELATIVE_DISPLACEMENT_SCALE_M = 2.0e-3
#: Where the bisection on the force weight looks (N): from a whisper to a hundred times the limit.
FORCE_WEIGHT_RANGE_N = (1.0, 1.0e6)


@runtime_checkable
class TrackShaping(Protocol):
    """A rational model of the track's alignment (:meth:`railcar.excitation.ShapingFilter.for_design`)."""

    name: str

    def temporal_state_space(self, speed_m_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class TrackDesign:
    """What a design for the track is designed for (module docstring): the track's shaping filter,
    the comfort weighting (a SISO realisation applied to each floor acceleration), the force budget
    (``None``: from the hardware's limit and :attr:`limit_fraction`) and the highest frequency the
    Pade delays must hold to (``None``: the actuator's bandwidth, or 20 Hz without one)."""

    track: TrackShaping
    weighting: StateSpaceRealization
    weighting_name: str = "Wd"
    force_budget_rms_n: float | None = None
    limit_fraction: float = DEFAULT_LIMIT_FRACTION
    highest_rad_s: float | None = None
    rolloff_hz: float | None = DEFAULT_ROLLOFF_HZ
    rolloff_ratio: float = DEFAULT_ROLLOFF_RATIO
    model_error_force_rms_n: float = DEFAULT_MODEL_ERROR_FORCE_RMS_N
    relative_displacement_scale_m: float | None = DEFAULT_RELATIVE_DISPLACEMENT_SCALE_M

    def __post_init__(self) -> None:
        as_instance("track", self.track, TrackShaping, "a track shaping filter (railcar.excitation.design_shaping)",
                    DesignError)
        as_instance("weighting", self.weighting, StateSpaceRealization, "a StateSpaceRealization", DesignError)
        if self.weighting.D.shape != (1, 1):
            raise DesignError(f"the comfort weighting must be single-input single-output, got {self.weighting.D.shape}")
        if self.force_budget_rms_n is not None:
            as_positive("force budget", self.force_budget_rms_n, "N", DesignError)
        fraction = as_positive("fraction of time at the limit", self.limit_fraction, "", DesignError)
        if fraction >= 1.0:
            raise DesignError(f"the fraction of time at the force limit must be below 1, got {fraction:g}")
        if self.highest_rad_s is not None:
            as_positive("highest design frequency", self.highest_rad_s, "rad/s", DesignError)
        as_non_negative("model error force", self.model_error_force_rms_n, "N", DesignError)
        if self.relative_displacement_scale_m is not None:
            as_positive("relative displacement scale", self.relative_displacement_scale_m, "m", DesignError)
        if self.rolloff_hz is not None:
            as_positive("roll-off frequency", self.rolloff_hz, "Hz", DesignError)
        if not as_positive("roll-off ratio", self.rolloff_ratio, "", DesignError) >= 1.0:
            raise DesignError(f"the roll-off ratio must be at least 1, got {self.rolloff_ratio:g}")

    @property
    def model_error_force_density_n(self) -> float:
        """The model-error force on each wheelset as white noise, N per unit of unit-intensity white
        noise: :attr:`model_error_force_rms_n` spread evenly over the paper's disturbance band
        (:data:`~railcar.disturbance_band.DISTURBANCE_BANDWIDTH_HZ` wide, both sides of zero)."""
        return self.model_error_force_rms_n / float(np.sqrt(2 * DISTURBANCE_BANDWIDTH_HZ))

    def to_dict(self) -> dict[str, Any]:
        return {"design_track": self.track.name, "weighting": self.weighting_name,
                "force_budget_rms_n": self.force_budget_rms_n, "limit_fraction": self.limit_fraction,
                "highest_design_frequency_rad_s": self.highest_rad_s, "rolloff_hz": self.rolloff_hz,
                "rolloff_ratio": self.rolloff_ratio, "model_error_force_rms_n": self.model_error_force_rms_n,
                "relative_displacement_scale_m": self.relative_displacement_scale_m}


def design_noise_and_budget(plant: Plant, design: TrackDesign, noise_rms: np.ndarray, force_limit_n: float | None
                            ) -> tuple[np.ndarray, float]:
    """What every design for the track starts from: the sensors' noise rms (one positive value per
    measured output, in its unit) and the force budget (N rms: ``design``'s, or
    :func:`force_budget_n` of the hardware's limit); :class:`~railcar.errors.DesignError` when either
    is missing or wrong."""
    noise = np.asarray(noise_rms, dtype=float)
    if noise.shape != (plant.C.shape[0],) or not np.all(noise > 0):
        raise DesignError(f"a design for the track needs a positive noise rms for each of the {plant.C.shape[0]} "
                          f"measured outputs, got {noise.tolist()}")
    budget = design.force_budget_rms_n
    if budget is None:
        budget = force_budget_n(force_limit_n, plant.B.shape[1], design.limit_fraction)
    if budget is None:
        raise DesignError("a design for the track needs a force budget: give one, or a hardware force limit")
    return noise, budget


def force_budget_n(force_limit_n: float | None, channels: int, fraction: float = DEFAULT_LIMIT_FRACTION
                   ) -> float | None:
    """The rms force at which a zero-mean Gaussian force on any of ``channels`` exceeds the limit at
    most ``fraction`` of the time (union bound); ``None`` without a limit."""
    if force_limit_n is None:
        return None
    per_channel = fraction / (2 * channels)
    return float(force_limit_n / scipy.stats.norm.isf(per_channel))


@dataclass(frozen=True)
class GeneralisedPlant:
    """``x' = A x + B_w w + B_f f + B_u u``, ``z = C_z x + D_zu u`` (weighted floor accelerations),
    ``y = C_y x`` (plus the sensor noise), ``f`` the forces on the wheelsets the estimator allows for
    the model's error; the index sets of its parts."""

    A: np.ndarray
    B_w: np.ndarray
    B_f: np.ndarray
    B_u: np.ndarray
    C_z: np.ndarray
    D_zu: np.ndarray
    C_y: np.ndarray
    C_r: np.ndarray
    D_r: np.ndarray
    plant_states: np.ndarray
    track_states: np.ndarray
    weighting_states: np.ndarray
    track_delays: tuple[int, ...]

    @property
    def n_states(self) -> int:
        return self.A.shape[0]


def _block_diagonal_copies(realization: StateSpaceRealization, copies: int) -> tuple[np.ndarray, ...]:
    eye = np.eye(copies)
    return tuple(np.kron(eye, m) for m in (realization.A, realization.B, realization.C, realization.D))


def _highest(design: TrackDesign, plant: Plant) -> float:
    if design.highest_rad_s is not None:
        return design.highest_rad_s
    actuator = getattr(plant, "actuator", None)
    return 2 * np.pi * (actuator.bandwidth_hz if actuator is not None else 20.0)


def track_generalised_plant(plant: Plant, design: TrackDesign, input_delay_s: float) -> GeneralisedPlant:
    """The generalised plant of the module docstring for ``plant`` (a RailcarPlant with its
    performance outputs) at its speed."""
    names = list(getattr(plant, "performance_names", ()))
    missing = [name for name in FLOOR_ACCELERATIONS if name not in names]
    if missing or not hasattr(plant, "B_track"):
        raise DesignError(f"a design for the track needs the railway plant's track inputs and floor "
                          f"accelerations (railcar.build_plant); this plant lacks {', '.join(missing) or 'B_track'}")
    speed = plant.speed_m_s
    highest = _highest(design, plant)
    m = plant.B.shape[1]
    # The plant behind its input delay: u -> Pade per channel -> actuator command.
    delay = pade_delay(input_delay_s, delay_sections(input_delay_s, highest)) if input_delay_s > 0 else None
    n_p = plant.A.shape[0]
    A_p, B_p, C_y = plant.A, plant.B, plant.C
    rows = [names.index(name) for name in FLOOR_ACCELERATIONS]
    C_a, D_au = plant.C_performance[rows], plant.D_performance_control[rows]
    if delay is not None:
        A_d, B_d, C_d, D_d = _block_diagonal_copies(delay, m)
        n_d = A_d.shape[0]
        A_p = np.block([[plant.A, plant.B @ C_d], [np.zeros((n_d, n_p)), A_d]])
        B_p = np.vstack([plant.B @ D_d, B_d])
        C_y = np.hstack([plant.C, np.zeros((plant.C.shape[0], n_d))])
        C_a = np.hstack([C_a, D_au @ C_d])
        D_au = D_au @ D_d
    n_x = A_p.shape[0]
    B_t_plant = np.vstack([plant.B_track, np.zeros((n_x - n_p, plant.B_track.shape[1]))])
    D_at = plant.D_performance_track[rows]
    D_yt = getattr(plant, "D_measured_track", None)
    D_yt = np.zeros((C_y.shape[0], plant.B_track.shape[1])) if D_yt is None else D_yt
    # The track: the shaping filter, then the gaps between consecutive wheelsets, each a Pade cascade.
    chain = StateSpaceRealization(*(np.asarray(x, dtype=float) for x in design.track.temporal_state_space(speed)),
                                  "track shaping filter")
    outputs_C, outputs_D = [chain.C], [chain.D]
    delays = list(wheelset_delays(plant.vehicle, speed).values())
    sections = []
    for earlier, later in itertools.pairwise(delays):
        gap = later - earlier
        count = delay_sections(gap, highest)
        sections.append(count)
        chain = series(chain, pade_delay(gap, count))
        outputs_C = [np.hstack([c, np.zeros((c.shape[0], chain.order - c.shape[1]))]) for c in outputs_C]
        outputs_C.append(chain.C)
        outputs_D.append(chain.D)
    A_t, B_t = chain.A, chain.B
    C_t, D_t = np.vstack(outputs_C), np.vstack(outputs_D)  # wheelset alignments from the track states
    n_t = A_t.shape[0]
    W = design.weighting
    n_w, floors = W.A.shape[0], len(rows)
    n_r = m if design.rolloff_hz is not None else 0
    N = n_x + n_t + n_w * floors + n_r
    A = np.zeros((N, N))
    B_w = np.zeros((N, B_t.shape[1]))
    B_u = np.zeros((N, m))
    plant_rows, track_rows = slice(0, n_x), slice(n_x, n_x + n_t)
    A[plant_rows, plant_rows] = A_p
    A[plant_rows, track_rows] = B_t_plant @ C_t
    B_w[plant_rows] = B_t_plant @ D_t
    B_u[plant_rows] = B_p
    B_f = np.zeros((N, plant.B_disturbance.shape[1]))
    B_f[:n_p] = plant.B_disturbance
    D_af = plant.D_performance_disturbance[rows]
    A[track_rows, track_rows] = A_t
    B_w[track_rows] = B_t
    C_z = np.zeros((floors, N))
    D_zu = np.zeros((floors, m))
    for i in range(floors):  # a_i = C_a x + D_at y_t + D_au u through the weighting
        w = slice(n_x + n_t + i * n_w, n_x + n_t + (i + 1) * n_w)
        a_state = np.zeros((1, N))
        a_state[0, plant_rows] = C_a[i]
        a_state[0, track_rows] = D_at[i] @ C_t
        a_noise, a_control = D_at[i:i + 1] @ D_t, D_au[i:i + 1]
        A[w, w] = W.A
        A[w] += W.B @ a_state
        B_w[w] += W.B @ a_noise
        B_u[w] = W.B @ a_control
        B_f[w] = W.B @ D_af[i:i + 1]
        C_z[i, w] = W.C[0]
        C_z[i] += W.D[0, 0] * a_state[0]
        D_zu[i] = W.D[0, 0] * a_control[0]
        if np.any(W.D[0, 0] * a_noise):
            raise DesignError("the weighted floor acceleration depends on the track's white noise directly: "
                              "the track's shaping filter must be strictly proper")
    if design.relative_displacement_scale_m is not None:  # y_j - y_tj, weighed directly
        relative = [names.index(name) for name in RELATIVE_DISPLACEMENTS]
        C_rel = np.zeros((len(relative), N))
        C_rel[:, plant_rows] = np.hstack([plant.C_performance[relative],
                                          np.zeros((len(relative), n_x - n_p))])
        C_rel[:, track_rows] = plant.D_performance_track[relative] @ C_t
        if delay is not None:
            C_rel[:, n_p:n_x] = plant.D_performance_control[relative] @ C_d
        D_rel = plant.D_performance_control[relative] @ (D_d if delay is not None else np.eye(m))
        C_z = np.vstack([C_z, C_rel / design.relative_displacement_scale_m])
        D_zu = np.vstack([D_zu, D_rel / design.relative_displacement_scale_m])
    # The command's weight (s / w_1 + 1) / (s / w_2 + 1) = r + r (w_1 - w_2) / (s + w_2), r = w_2 / w_1.
    C_r, D_r = np.zeros((m, N)), np.eye(m)
    if n_r:
        w_1 = 2 * np.pi * design.rolloff_hz
        w_2, ratio = w_1 * design.rolloff_ratio, design.rolloff_ratio
        r = slice(N - n_r, N)
        A[r, r] = -w_2 * np.eye(m)
        B_u[r] = np.eye(m)
        C_r[:, r] = ratio * (w_1 - w_2) * np.eye(m)
        D_r = ratio * np.eye(m)
    C_y_g = np.zeros((C_y.shape[0], N))
    C_y_g[:, plant_rows] = C_y
    C_y_g[:, track_rows] = D_yt @ C_t
    if np.any(D_yt @ D_t):
        raise DesignError("the measured outputs depend on the track's white noise directly: "
                          "the track's shaping filter must be strictly proper")
    index = np.arange(N)
    return GeneralisedPlant(A, B_w, B_f, B_u, C_z, D_zu, C_y_g, C_r, D_r, index[plant_rows], index[track_rows],
                            index[n_x + n_t:], tuple(sections))


@dataclass(frozen=True)
class _Gains:
    K: np.ndarray
    L: np.ndarray
    force_weight_n: float
    force_rms_n: float


def _regulator(g: GeneralisedPlant, force_weight_n: float) -> np.ndarray:
    """K of the H2 regulator: the Riccati equation on the plant and the weighting, the track's part
    from ``(A_11 - B_1 K_1)^T P_12 + P_12 A_22 = -(P_11 A_12 + C_1^T C_2 - K_1^T D^T C_2)``."""
    m = g.B_u.shape[1]
    controlled = np.concatenate([g.plant_states, g.weighting_states])
    track = g.track_states
    A_11, A_12, A_22 = (g.A[np.ix_(controlled, controlled)], g.A[np.ix_(controlled, track)],
                        g.A[np.ix_(track, track)])
    B_1 = g.B_u[controlled]
    C_z = np.vstack([g.C_z, g.C_r / force_weight_n])
    C_1, C_2, D = C_z[:, controlled], C_z[:, track], np.vstack([g.D_zu, g.D_r / force_weight_n])
    R = D.T @ D
    P_11, K_1 = stabilising_riccati(A_11, B_1, C_1.T @ C_1, R, C_1.T @ D, "regulator's Riccati equation")
    P_12 = scipy.linalg.solve_sylvester((A_11 - B_1 @ K_1).T, A_22, -(P_11 @ A_12 + C_1.T @ C_2 - K_1.T @ D.T @ C_2))
    K = np.zeros((m, g.n_states))
    K[:, controlled] = K_1
    K[:, track] = np.linalg.solve(R, B_1.T @ P_12 + D.T @ C_2)
    return K


def _estimator(g: GeneralisedPlant, noise_rms: np.ndarray, sample_time_s: float,
               model_noise: np.ndarray | None = None) -> np.ndarray:
    """L of the Kalman filter: the (dual) Riccati equation on the plant and the track, the
    weighting's part from ``A_ww S_wo + S_wo (A_oo - L_o C_o)^T = -(A_wo S_oo + G_w G_o^T)``; the
    measurements scaled by their noise (unit intensity times h) so that the equation is balanced."""
    observed = np.concatenate([g.plant_states, g.track_states])
    weighting = g.weighting_states
    A_oo, A_wo, A_ww = (g.A[np.ix_(observed, observed)], g.A[np.ix_(weighting, observed)],
                        g.A[np.ix_(weighting, weighting)])
    G = g.B_w if model_noise is None else np.hstack([g.B_w, model_noise])
    G_o, G_w = G[observed], G[weighting]
    C_o = g.C_y[:, observed] / noise_rms[:, None]
    V = np.eye(len(noise_rms)) * sample_time_s
    S_oo, L_o_t = stabilising_riccati(A_oo.T, C_o.T, G_o @ G_o.T, V, None, "Kalman filter's Riccati equation")
    L_o = L_o_t.T
    L = np.zeros((g.n_states, len(noise_rms)))
    L[observed] = L_o
    if len(weighting):
        S_wo = scipy.linalg.solve_sylvester(A_ww, (A_oo - L_o @ C_o).T, -(A_wo @ S_oo + G_w @ G_o.T))
        L[weighting] = S_wo @ C_o.T / sample_time_s
    return L / noise_rms[None, :]


def _command_covariance(g: GeneralisedPlant, K: np.ndarray, L: np.ndarray, noise_rms: np.ndarray,
                        sample_time_s: float) -> tuple[float, np.ndarray | None]:
    """The spectral abscissa of the design model's closed loop ``[x; x_e]`` driven by the track's
    white noise and the sensor noise (intensity ``sigma^2 h``), and the covariance of its command
    (``None`` when it is unstable)."""
    A_cl = np.block([[g.A, -g.B_u @ K], [L @ g.C_y, g.A - g.B_u @ K - L @ g.C_y]])
    noise = L * (noise_rms * np.sqrt(sample_time_s))[None, :]
    B_cl = np.block([[g.B_w, np.zeros((g.n_states, len(noise_rms)))],
                     [np.zeros((g.n_states, g.B_w.shape[1])), noise]])
    C_u = np.hstack([np.zeros_like(K), -K])
    return stability_and_covariance(A_cl, B_cl, C_u)


def _force_rms(g: GeneralisedPlant, K: np.ndarray, L: np.ndarray, noise_rms: np.ndarray,
               sample_time_s: float) -> float:
    """The largest rms command of :func:`_command_covariance`'s loop; ``inf`` when it is unstable or
    decays more slowly than :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S`."""
    abscissa, covariance = _command_covariance(g, K, L, noise_rms, sample_time_s)
    if covariance is None or abscissa > -MIN_DECAY_RATE_PER_S:
        return float("inf")
    return float(np.sqrt(np.max(np.diag(covariance))))


def _gains(g: GeneralisedPlant, force_weight_n: float, noise_rms: np.ndarray, sample_time_s: float,
           L: np.ndarray) -> _Gains:
    """The regulator at one force weight and its rms force; a weight so high that its Riccati
    equation is beyond the solvers counts as over any budget (the bisection then looks lower)."""
    try:
        K = _regulator(g, force_weight_n)
    except AnalysisError:
        return _Gains(np.zeros(g.B_u.T.shape), L, force_weight_n, float("inf"))
    return _Gains(K, L, force_weight_n, _force_rms(g, K, L, noise_rms, sample_time_s))


@dataclass(frozen=True)
class TrackFigures:
    """A controller on the generalised plant (:func:`track_figures`): the closed loop's decay rate
    (1/s), the worst floor point's weighted rms acceleration (m/s^2) and the largest actuator's rms
    command (N), under the track and the sensor noise."""

    decay_rate_per_s: float
    floor_weighted_rms_m_s2: float
    force_rms_n: float


def track_figures(g: GeneralisedPlant, realization: StateSpaceRealization | None,
                  noise_rms: np.ndarray | None = None, sample_time_s: float | None = None) -> TrackFigures | None:
    """:class:`TrackFigures` of the LTI controller ``realization`` (from the measured outputs to the
    commands; ``None``: the passive car) on ``g``, ``None`` when the loop is unstable; under the track
    alone without ``noise_rms``. With it the sensor noise is white (intensity ``sigma^2 h``) and
    through a feedthrough ``D`` reaches the command as the sampled noise does (``D diag(sigma^2) D^T``
    added to its variance): right for a controller that rolls off below the Nyquist frequency (as
    :func:`design_for_track`'s does); for one that does not, continuous white noise overstates the
    sampled noise, whose exact force is :meth:`railcar.controllers.SampledLoop.noise_force_rms`."""
    floors = len(FLOOR_ACCELERATIONS)
    m, p = g.B_u.shape[1], g.C_y.shape[0]
    if realization is None:
        A_c, B_c, C_c, D_c = np.zeros((0, 0)), np.zeros((0, p)), np.zeros((m, 0)), np.zeros((m, p))
    else:
        A_c, B_c, C_c, D_c = realization.A, realization.B, realization.C, realization.D
    k = A_c.shape[0]
    if noise_rms is None:
        sigma, white = np.zeros(p), np.zeros((p, 0))
    else:
        sigma = np.asarray(noise_rms, dtype=float)
        white = np.diag(sigma * np.sqrt(sample_time_s))
    A_cl = np.block([[g.A + g.B_u @ D_c @ g.C_y, g.B_u @ C_c], [B_c @ g.C_y, A_c]])
    B_cl = np.block([[g.B_w, g.B_u @ D_c @ white], [np.zeros((k, g.B_w.shape[1])), B_c @ white]])
    C_u = np.hstack([D_c @ g.C_y, C_c])
    C_floor = np.hstack([g.C_z[:floors], np.zeros((floors, k))]) + g.D_zu[:floors] @ C_u
    abscissa, covariance = stability_and_covariance(A_cl, B_cl, np.vstack([C_u, C_floor]))
    if covariance is None:
        return None
    sampled = D_c @ np.diag(sigma ** 2) @ D_c.T
    force = np.diag(covariance)[:m] + np.diag(sampled)
    floor = np.diag(covariance)[m:] + np.diag(g.D_zu[:floors] @ sampled @ g.D_zu[:floors].T)
    return TrackFigures(-abscissa, float(np.sqrt(np.max(floor))), float(np.sqrt(np.max(force))))


@dataclass(frozen=True)
class LeastStabilisingForce:
    """What the least force that stabilises a car on a track is (:func:`least_stabilising_force`):
    ``per_actuator_bound_n`` is ``sqrt(min trace E[u u^T] / m)``, so no linear time-invariant
    controller that stabilises the design model has every actuator's rms force below it (the largest
    rms of ``m`` forces is at least the root of their mean square); ``largest_actuator_n`` is the
    largest actuator's rms force of the controller that attains the minimum; both 0 for a car that is
    stable without control. ``unstable_modes`` counts the design model's unstable poles."""

    per_actuator_bound_n: float
    largest_actuator_n: float
    unstable_modes: int

    def to_dict(self) -> dict[str, Any]:
        return {"per_actuator_bound_n": self.per_actuator_bound_n, "largest_actuator_n": self.largest_actuator_n,
                "unstable_modes": self.unstable_modes}


def _least_force(g: GeneralisedPlant, noise_rms: np.ndarray, sample_time_s: float) -> LeastStabilisingForce:
    """:class:`LeastStabilisingForce` of the generalised plant ``g`` (its command weight ``D_r`` the
    identity, no roll-off): the H2 problem whose only cost is ``E[u^T u]``, solved by the
    separation principle with the true noise (the track's and the sensors', no model-error force).
    The regulator's Riccati equation then has ``Q = 0``: its stabilising solution moves each unstable
    pole to its mirror image and leaves the stable ones (the minimum-energy control)."""
    plant = g.plant_states
    unstable = int(np.sum(np.linalg.eigvals(g.A[np.ix_(plant, plant)]).real >= 0.0))
    if unstable == 0:
        return LeastStabilisingForce(0.0, 0.0, 0)
    m, N = g.B_u.shape[1], g.n_states
    bare = dataclasses.replace(g, C_z=np.zeros((0, N)), D_zu=np.zeros((0, m)), C_r=np.zeros((m, N)),
                               D_r=np.eye(m))
    controlled = np.concatenate([g.plant_states, g.weighting_states])
    track = g.track_states
    A_11, A_12, A_22 = (g.A[np.ix_(controlled, controlled)], g.A[np.ix_(controlled, track)],
                        g.A[np.ix_(track, track)])
    B_1 = g.B_u[controlled]
    P_11, K_1 = minimum_energy_riccati(A_11, B_1)
    K = np.zeros((m, N))
    K[:, controlled] = K_1
    if len(track):  # the previewed track's part, as in _regulator with no state cost
        K[:, track] = B_1.T @ scipy.linalg.solve_sylvester((A_11 - B_1 @ K_1).T, A_22, -(P_11 @ A_12))
    L = _estimator(bare, noise_rms, sample_time_s)
    abscissa, covariance = _command_covariance(bare, K, L, noise_rms, sample_time_s)
    if covariance is None:
        raise AnalysisError(f"the least-force loop is not stable (abscissa {abscissa:.3g} 1/s)")
    return LeastStabilisingForce(float(np.sqrt(np.trace(covariance) / m)),
                                 float(np.sqrt(np.max(np.diag(covariance)))), unstable)


def least_stabilising_force(plant: Plant, design: TrackDesign, noise_rms: np.ndarray, sample_time_s: float,
                            input_delay_s: float) -> LeastStabilisingForce:
    """The least rms force with which any linear time-invariant controller stabilises ``plant``
    (with its actuators, behind the input delay) on ``design``'s track, its sensors' noise
    ``noise_rms`` sampled every ``sample_time_s`` (:class:`LeastStabilisingForce`; continuous time,
    the wheelset gaps as the design's Pade cascades). A controller designed for any other purpose
    that stabilises this car on this track needs at least this force there: where it exceeds the
    force budget, no controller is stable on that car through the hardware's force limit."""
    noise = np.asarray(noise_rms, dtype=float)
    if noise.shape != (plant.C.shape[0],) or not np.all(noise > 0):
        raise DesignError(f"the least stabilising force needs a positive noise rms for each of the "
                          f"{plant.C.shape[0]} measured outputs, got {noise.tolist()}")
    bare = dataclasses.replace(design, rolloff_hz=None, relative_displacement_scale_m=None)
    try:
        return _least_force(track_generalised_plant(plant, bare, input_delay_s), noise, sample_time_s)
    except AnalysisError as error:
        raise DesignError(f"the least stabilising force could not be computed: {error}") from None


def design_for_track(plant: Plant, design: TrackDesign, noise_rms: np.ndarray, sample_time_s: float,
                     input_delay_s: float, force_limit_n: float | None, name: str = "lqg"
                     ) -> RealisedController:
    """The H2 design of the module docstring for ``plant``, its sensors' noise ``noise_rms`` (one per
    measured output, in its unit) sampled every ``sample_time_s``, with the hardware's input delay;
    :class:`~railcar.errors.DesignError` when no force weight meets the budget or a Riccati equation
    has no stabilising solution."""
    noise, budget = design_noise_and_budget(plant, design, noise_rms, force_limit_n)
    try:
        g = track_generalised_plant(plant, design, input_delay_s)
        model_noise = g.B_f * design.model_error_force_density_n
        L = _estimator(g, noise, sample_time_s, model_noise)
        low, high = (_gains(g, w, noise, sample_time_s, L) for w in FORCE_WEIGHT_RANGE_N)
        if low.force_rms_n > budget:
            raise DesignError(f"even the lightest force weight ({low.force_weight_n:g} N) needs "
                              f"{low.force_rms_n:.0f} N rms against a budget of {budget:.0f} N (the sensor noise "
                              f"alone, or an unstable loop)")
        best = low if high.force_rms_n > budget else high
        while high.force_rms_n > budget and high.force_weight_n / low.force_weight_n > 1.0 + FORCE_BUDGET_RTOL:
            middle = _gains(g, float(np.sqrt(low.force_weight_n * high.force_weight_n)), noise, sample_time_s, L)
            if middle.force_rms_n <= budget:
                low = best = middle
            else:
                high = middle
    except AnalysisError as error:
        raise DesignError(f"the design for the track failed: {error}") from None
    K, L = best.K, best.L
    realization = StateSpaceRealization(g.A - g.B_u @ K - L @ g.C_y, L, -K, np.zeros((K.shape[0], L.shape[1])),
                                        f"H2 design for the {design.track.name} track (LQG on its generalised plant)")
    record = design.to_dict() | {
        "force_budget_rms_n": budget, "force_weight_n": best.force_weight_n,
        "design_force_rms_n": best.force_rms_n, "input_delay_s": input_delay_s,
        "wheelset_gap_pade_sections": list(g.track_delays), "generalised_plant_states": g.n_states,
        "sensor_noise_rms_si": noise.tolist(),
        "regulator_max_real_pole_per_s": float(np.max(np.linalg.eigvals(g.A - g.B_u @ K).real)),
        "estimator_max_real_pole_per_s": float(np.max(np.linalg.eigvals(g.A - L @ g.C_y).real)),
    }
    return RealisedController(name, plant, realization, record,
                              {"K": K, "L": L, "A": g.A, "B_u": g.B_u, "B_w": g.B_w, "C_y": g.C_y, "C_z": g.C_z},
                              anti_windup=g.B_u)
