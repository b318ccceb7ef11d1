"""The H-infinity design for the track: the worst-case counterpart of the H2 design of
:mod:`railcar.controllers.track_design`, on the same generalised plant.

:func:`~railcar.controllers.track_design.track_generalised_plant` gives the car behind the hardware's
input delay, the track's alignment from unit white noise through its shaping filter and the
wheelset gaps' Pade cascades, the comfort-weighted floor accelerations, the wheelsets' displacements
relative to the track and the commanded forces through the roll-off weight. The H-infinity plant on
it (:func:`track_hinf_plant`) has

* exogenous inputs: the track's unit white noise; the model-error force on each wheelset
  (:attr:`~railcar.controllers.track_design.TrackDesign.model_error_force_rms_n` spread white over
  the paper's band, the process noise the H2 design's estimator allows; not in the force budget);
  each sensor's noise in units of ``sigma_i sqrt(h)`` (the white noise of intensity ``sigma_i^2 h``
  the H2 design and :func:`~railcar.controllers.track_design.track_figures` take: the sampled noise
  of rms ``sigma_i`` every ``h`` seconds). Without the model-error force the design met the budget
  and rode as well as the H2 design on the design model (Wd 0.161 m/s^2) but its sampled loop's
  disk margin was 0.05 and 0.04 (the H2 design's 0.99 and 1.02), and through the force limit the
  bogie layout's loop sat at the limit 99.6 % of the time; with it, 1.18 and 1.14;
* regulated outputs: the Wd-weighted floor accelerations (m/s^2 per unit noise), the relative
  displacements per :attr:`~railcar.controllers.track_design.TrackDesign.relative_displacement_scale_m`
  and the commands through the roll-off weight divided by the force weight ``w_f`` (N);
* the controls in units of the force budget, the measurements in units of their noise.

The synthesis minimises the worst gain from those inputs to those outputs over frequency (slycot
``sb10ad``, the central controller at each gamma); the force weight is chosen, as the H2 design's, so
that the largest actuator's rms command under the track and the noise (a Lyapunov equation on the
full generalised plant, :func:`~railcar.controllers.track_design.track_figures`) meets the force budget.

The full plant has 118 states at 300 km/h (62 of them the track: its filter and the 3, 23 and 3 Pade
sections of the wheelset gaps); ``control.hinfsyn`` on it did not finish in 6 CPU minutes (it
bisects gamma from 1e100 to an absolute 1.5e-8, some 360 Riccati pairs). So the synthesis is done on a
reduced plant: the track block, a stable system from the white noise to the four wheelsets'
alignments through which every other part of the plant sees the track, is replaced by its balanced
truncation to :data:`TRACK_MODEL_ORDER` states (:func:`railcar.lti.balanced_truncation`; its error
bound, ``2 sum`` of the discarded Hankel values, is recorded), and gamma is bisected in Python to
:data:`GAMMA_RTOL` (``sb10ad`` at one gamma, ``job = 4``). Each gamma's controller is checked as
:mod:`railcar.controllers.hinf` checks its own: its closed loop ``F_l(P, K)`` is formed here and its
norm computed (slycot ``ab13dd``); a gamma whose loop is unstable or whose norm exceeds it (slycot's
Riccati equations near the optimum are singular to working precision, and its own stability test
passes controllers that miss gamma by a factor of two) counts as not achieved. The chosen
controller's loop is also closed on the full, unreduced plant: it must be stable there (every rms
force is computed there) and its norm there is recorded beside the reduced plant's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from ..errors import AnalysisError, DesignError
from ..lti import BalancedTruncation, Plant, StateSpaceRealization, balanced_truncation
from .base import MIN_DECAY_RATE_PER_S
from .lqg import engineering_scales
from .realised import RealisedController
from .track_design import (
    GeneralisedPlant,
    TrackDesign,
    design_noise_and_budget,
    track_figures,
    track_generalised_plant,
)

__all__ = [
    "ACHIEVED_NORM_RTOL",
    "FORCE_BUDGET_BAND",
    "FULL_PLANT_NORM_RTOL",
    "GAMMA_RTOL",
    "MAX_FORCE_WEIGHT_SYNTHESES",
    "NORM_TOLERANCE",
    "TRACK_MODEL_ORDER",
    "HinfPlant",
    "closed_loop_norm",
    "design_hinf_for_track",
    "reduced_track_plant",
    "track_alignment_output",
    "track_hinf_plant",
]

#: How far a closed loop's norm may exceed its gamma: ab13dd computes it to :data:`NORM_TOLERANCE`
#: and the loop is formed in floating point, so a synthesis that achieves gamma agrees with it far
#: better than 1e-3; the failures seen were factors of 2 to 49.
ACHIEVED_NORM_RTOL = 1.0e-3
NORM_TOLERANCE = 1.0e-8
#: The order of the track's reduced model. At 300 km/h on ERRI low the Hankel values of the
#: 62-state track block fall slowly (a delay has no finite-order model): 5.1e-3, 1.3e-3, 5.5e-4 m ...;
#: 2 sum of those after the 36th is 1.5e-5 m, 0.3 % of the first (0.17 % of the block's peak gain,
#: 0.0087 m at low frequency). Measured on the default car: at 16 states (bound 6.5 %) the loop's norm
#: on the full plant is 1.6 times the reduced plant's and the ride no better than the passive car's,
#: at 24 (2.2 %) twice on the bogie layout, at 36 and 40 the two norms agree to 4e-4.
TRACK_MODEL_ORDER = 36
#: gamma is bisected (on its logarithm) until the achieved and the failed gamma are within this
#: fraction: the controller is 1 % suboptimal at most (at 5 % the rms force of designs at nearby
#: force weights scattered by 15 %, which defeated the force weight's search).
GAMMA_RTOL = 0.01
#: The first gamma tried (the plant is scaled to order one) and the factor of each step outward
#: while no bracket is found, and the number of such steps.
INITIAL_GAMMA = 1.0
GAMMA_STEP = 2.0
MAX_GAMMA_STEPS = 20
#: The force weight's search stops at a design whose rms force is within this fraction below the
#: budget, or after :data:`MAX_FORCE_WEIGHT_SYNTHESES` syntheses (each a gamma bisection, about a
#: second), keeping the best ride of those within the budget.
FORCE_BUDGET_BAND = 0.05
MAX_FORCE_WEIGHT_SYNTHESES = 6
#: How far the force weight may move in one step of its search (a factor), and the slope of
#: ``log force`` against ``log weight`` assumed before two designs bracket the budget (measured on
#: the default car at 300 km/h: 0.57 to 0.66 near the budget, on both layouts).
MAX_FORCE_WEIGHT_STEP = 100.0
ASSUMED_FORCE_SLOPE = 0.6
#: How far the chosen loop's norm on the full (unreduced) plant may exceed its gamma: more means the
#: track's reduced model is too coarse for that controller, which is then discarded (measured at
#: order 36: within 4e-4 on both layouts; at order 24 on the bogie layout a factor of 2).
FULL_PLANT_NORM_RTOL = 1.0e-2
#: The residual, relative to the coupling, of the track's coupling rows written as a combination of
#: the four alignments (exact in exact arithmetic: every part of the plant sees the track through
#: them; least squares on a 4-column matrix leaves round-off).
COUPLING_RTOL = 1.0e-9


def track_alignment_output(g: GeneralisedPlant, plant: Plant) -> np.ndarray:
    """``C_t``: the wheelsets' alignments from the track states of ``g``, recovered from the plant's
    track input (``A[plant, track] = B_track C_t``, ``B_track`` of full column rank)."""
    n_p = plant.A.shape[0]
    coupling = g.A[np.ix_(g.plant_states[:n_p], g.track_states)]
    C_t, *_ = np.linalg.lstsq(plant.B_track, coupling, rcond=None)
    residual = np.max(np.abs(plant.B_track @ C_t - coupling), initial=0.0)
    if residual > COUPLING_RTOL * max(np.max(np.abs(coupling), initial=0.0), np.finfo(float).tiny):
        raise DesignError("the track enters the generalised plant other than through the plant's track input; "
                          "its model cannot be reduced as the wheelsets' alignments")
    return C_t


def reduced_track_plant(g: GeneralisedPlant, plant: Plant, order: int = TRACK_MODEL_ORDER
                        ) -> tuple[GeneralisedPlant, BalancedTruncation]:
    """``g`` with its track block ``(A_t, B_t, C_t)`` replaced by its balanced truncation to ``order``
    states: each coupling ``X[:, track] = M_X C_t`` becomes ``M_X C_r``; the other states keep their
    order and the reduced track's follow them. Returns it and the truncation."""
    track = g.track_states
    others = np.setdiff1d(np.arange(g.n_states), track)
    if np.any(g.A[np.ix_(track, others)]):
        raise DesignError("the track's states of the generalised plant depend on the car's: it is not a track")
    C_t = track_alignment_output(g, plant)
    A_t, B_t = g.A[np.ix_(track, track)], g.B_w[track]
    try:
        reduction = balanced_truncation(A_t, B_t, C_t, None, order)
    except AnalysisError as error:
        raise DesignError(f"the track's model could not be reduced: {error}") from None
    r = reduction.realization
    to_alignments = np.linalg.pinv(C_t)

    def coupled(X: np.ndarray) -> np.ndarray:
        M = X[:, track] @ to_alignments
        if np.max(np.abs(M @ C_t - X[:, track]), initial=0.0) > COUPLING_RTOL * max(
                np.max(np.abs(X[:, track]), initial=0.0), np.finfo(float).tiny):
            raise DesignError("a part of the generalised plant sees the track other than through its alignments")
        return np.hstack([X[:, others], M @ r.C])

    n_o, k = len(others), r.order
    A = np.zeros((n_o + k, n_o + k))
    A[:n_o] = coupled(g.A[others])
    A[n_o:, n_o:] = r.A

    def rows(X: np.ndarray, track_rows: np.ndarray) -> np.ndarray:
        return np.vstack([X[others], track_rows])

    position = {old: new for new, old in enumerate(others)}
    reduced = dataclasses.replace(
        g, A=A, B_w=rows(g.B_w, r.B), B_f=rows(g.B_f, np.zeros((k, g.B_f.shape[1]))),
        B_u=rows(g.B_u, np.zeros((k, g.B_u.shape[1]))), C_z=coupled(g.C_z), C_y=coupled(g.C_y), C_r=coupled(g.C_r),
        plant_states=np.array([position[i] for i in g.plant_states], dtype=int),
        track_states=np.arange(n_o, n_o + k), weighting_states=np.array([position[i] for i in g.weighting_states],
                                                                        dtype=int))
    return reduced, reduction


@dataclass(frozen=True)
class HinfPlant:
    """The scaled H-infinity plant of :func:`track_hinf_plant`: ``x = T x_s``, ``u = scale_u u_s``,
    ``y = scale_y y_s``; inputs ``[w; v; u_s]``, outputs ``[z; y_s]``."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    exogenous: int
    regulated: int
    controls: int
    measurements: int
    scale_u: float
    scale_y: np.ndarray

    def system(self):
        import control

        return control.ss(self.A, self.B, self.C, self.D)


def track_hinf_plant(g: GeneralisedPlant, plant: Plant, force_weight_n: float, noise_rms: np.ndarray,
                     sample_time_s: float, scale_u: float, model_error_n: float = 0.0) -> HinfPlant:
    """The H-infinity plant of the module docstring on ``g`` (full or reduced) at force weight
    ``force_weight_n``, the controls per ``scale_u`` newtons, the model-error force on the wheelsets
    ``model_error_n`` (N per unit white noise; 0: none) an exogenous input after the track's; its
    states scaled by the car's engineering units (:func:`railcar.controllers.lqg.engineering_scales`) and then balanced
    (LAPACK ``gebal``, powers of two)."""
    m, p, N = g.B_u.shape[1], g.C_y.shape[0], g.n_states
    scale_y = np.asarray(noise_rms, dtype=float) * np.sqrt(sample_time_s)
    units = np.ones(N)
    n_p = plant.A.shape[0]
    units[g.plant_states[:n_p]] = engineering_scales(plant.state_names)
    A_u = g.A * units[None, :] / units[:, None]
    _, (balance, _) = scipy.linalg.matrix_balance(A_u, permute=False, separate=True)
    T = units * balance
    A = g.A * T[None, :] / T[:, None]
    C_1 = np.vstack([g.C_z, g.C_r / force_weight_n]) * T[None, :]
    D_12 = np.vstack([g.D_zu, g.D_r / force_weight_n]) * scale_u
    B_w = np.hstack([g.B_w, g.B_f * model_error_n]) if model_error_n > 0 else g.B_w
    n_w = B_w.shape[1]
    B_1 = np.hstack([B_w, np.zeros((N, p))]) / T[:, None]
    B_2 = g.B_u * scale_u / T[:, None]
    C_2 = g.C_y * T[None, :] / scale_y[:, None]
    D_21 = np.hstack([np.zeros((p, n_w)), np.eye(p)])
    n_z = C_1.shape[0]
    D = np.block([[np.zeros((n_z, n_w + p)), D_12], [D_21, np.zeros((p, m))]])
    return HinfPlant(A, np.hstack([B_1, B_2]), np.vstack([C_1, C_2]), D, n_w + p, n_z, m, p, float(scale_u), scale_y)


@dataclass(frozen=True)
class _Synthesis:
    gamma: float
    controller: StateSpaceRealization  # scaled: y_s -> u_s
    norm: float


def closed_loop_norm(P: Any, K: Any, controls: int, measurements: int) -> tuple[Any, float]:
    """The closed loop ``F_l(P, K)`` of two python-control systems, formed here, and its H-infinity
    norm (slycot ``ab13dd`` to :data:`NORM_TOLERANCE`; ``inf`` when the loop is unstable): how both
    H-infinity designs check what a synthesis achieved."""
    import control

    closed = P.lft(K, nu=controls, ny=measurements)
    if not np.max(np.linalg.eigvals(np.asarray(closed.A)).real) < 0:
        return closed, float("inf")
    return closed, float(control.linfnorm(closed, NORM_TOLERANCE)[0])


def _closed_loop_norm(P: HinfPlant, K: StateSpaceRealization) -> float:
    """:func:`closed_loop_norm` of the scaled plant and a scaled controller."""
    import control

    return closed_loop_norm(P.system(), control.ss(K.A, K.B, K.C, K.D), P.controls, P.measurements)[1]


def _at_gamma(P: HinfPlant, gamma: float) -> _Synthesis | None:
    """The central controller at ``gamma`` (slycot ``sb10ad``, ``job = 4``) if it achieves it (module
    docstring), else ``None``."""
    import slycot

    n = P.A.shape[0]
    try:
        out = slycot.sb10ad(n, P.B.shape[1], P.C.shape[0], P.controls, P.measurements, gamma, P.A, P.B, P.C, P.D,
                            job=4)
    except Exception:  # slycot's "not admissible", "Riccati equation not solved", "not stabilising"
        return None
    K = StateSpaceRealization(*(np.asarray(x, dtype=float) for x in out[1:5]), "H-infinity central controller")
    try:
        norm = _closed_loop_norm(P, K)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):
        return None
    return _Synthesis(gamma, K, norm) if norm <= gamma * (1 + ACHIEVED_NORM_RTOL) else None


def _gamma_bisection(P: HinfPlant, start: float) -> tuple[_Synthesis | None, int]:
    """The least achieved gamma to :data:`GAMMA_RTOL` (module docstring), from ``start``; and the
    number of syntheses it took. ``None`` when no gamma up to ``start * GAMMA_STEP^MAX_GAMMA_STEPS`` is
    achieved."""
    tries = 1
    best = _at_gamma(P, start)
    failed = start if best is None else None
    for _ in range(MAX_GAMMA_STEPS):  # find a bracket
        if best is not None and failed is not None:
            break
        gamma = start * GAMMA_STEP ** (tries if best is None else -tries)
        tries += 1
        found = _at_gamma(P, gamma)
        if found is not None:
            best = found
        else:
            failed = gamma
            if best is not None:
                break
    if best is None:
        return None, tries
    low = failed if failed is not None else 0.0
    while low > 0 and best.gamma / low > 1 + GAMMA_RTOL:
        gamma = float(np.sqrt(best.gamma * low))
        tries += 1
        found = _at_gamma(P, gamma)
        if found is not None:
            best = found
        else:
            low = gamma
    return best, tries


def _si(K: StateSpaceRealization, P: HinfPlant, name: str) -> StateSpaceRealization:
    """The scaled controller ``y_s -> u_s`` as ``y -> u`` in SI units."""
    return StateSpaceRealization(K.A, K.B / P.scale_y[None, :], K.C * P.scale_u,
                                 K.D * P.scale_u / P.scale_y[None, :], name)


def design_hinf_for_track(plant: Plant, design: TrackDesign, noise_rms: np.ndarray, sample_time_s: float,
                          input_delay_s: float, force_limit_n: float | None, name: str = "hinf",
                          track_order: int = TRACK_MODEL_ORDER) -> RealisedController:
    """The H-infinity design of the module docstring for ``plant``, its sensors' noise ``noise_rms``
    (one per measured output) sampled every ``sample_time_s``, behind the input delay; the track's
    model reduced to ``track_order`` states. :class:`~railcar.errors.DesignError` when no force
    weight tried gives a loop within the force budget."""
    noise, budget = design_noise_and_budget(plant, design, noise_rms, force_limit_n)
    full = track_generalised_plant(plant, design, input_delay_s)
    reduced, reduction = reduced_track_plant(full, plant, track_order)
    model_error_n = design.model_error_force_density_n  # as the H2 design's estimator takes it
    description = (f"H-infinity design for the {design.track.name} track (slycot sb10ad on its generalised plant, "
                   f"the track reduced to {reduction.order} states)")
    attempts: list[dict[str, Any]] = []
    candidates: list[tuple[float, float, _Synthesis, HinfPlant, Any, dict[str, Any]]] = []  # within the budget
    feasible: list[tuple[float, float]] = []  # (force weight, rms force) within the budget
    infeasible: list[tuple[float, float]] = []
    weight, gamma_start = float(budget), INITIAL_GAMMA
    for _ in range(MAX_FORCE_WEIGHT_SYNTHESES):
        P = track_hinf_plant(reduced, plant, weight, noise, sample_time_s, budget, model_error_n)
        synthesis, tries = _gamma_bisection(P, gamma_start)
        entry: dict[str, Any] = {"force_weight_n": weight, "syntheses": tries}
        attempts.append(entry)
        figures = None
        if synthesis is not None:
            entry["gamma"] = synthesis.gamma
            entry["achieved_norm"] = synthesis.norm
            gamma_start = synthesis.gamma
            figures = track_figures(full, _si(synthesis.controller, P, description), noise, sample_time_s)
        if figures is None or figures.decay_rate_per_s < MIN_DECAY_RATE_PER_S:
            entry["force_rms_n"] = float("inf")
            infeasible.append((weight, float("inf")))
        else:
            entry["force_rms_n"] = figures.force_rms_n
            entry["floor_weighted_rms_m_s2"] = figures.floor_weighted_rms_m_s2
            if figures.force_rms_n <= budget:
                feasible.append((weight, figures.force_rms_n))
                candidates.append((figures.floor_weighted_rms_m_s2, weight, synthesis, P, figures, entry))
                if figures.force_rms_n >= budget * (1 - FORCE_BUDGET_BAND):
                    break
            else:
                infeasible.append((weight, figures.force_rms_n))
        weight = _next_weight(feasible, infeasible, budget)
    chosen = None
    for candidate in sorted(candidates, key=lambda c: c[0]):  # the best ride whose loop holds on the full plant
        _, weight, synthesis, _, _, entry = candidate
        full_norm = _closed_loop_norm(track_hinf_plant(full, plant, weight, noise, sample_time_s, budget,
                                                       model_error_n), synthesis.controller)
        entry["achieved_norm_full_plant"] = full_norm
        if full_norm <= synthesis.gamma * (1 + FULL_PLANT_NORM_RTOL):
            chosen = candidate
            break
    if chosen is None:
        tried = "; ".join(f"{a['force_weight_n']:.4g} N: " + (f"{a['force_rms_n']:.0f} N rms" if np.isfinite(
            a["force_rms_n"]) else "no stable loop") for a in attempts)
        raise DesignError(f"no H-infinity design for the {design.track.name} track meets the force budget of "
                          f"{budget:.0f} N rms with a loop that achieves its gamma on the full plant "
                          f"({len(attempts)} force weights: {tried})")
    _, chosen_weight, synthesis, P, figures, entry = chosen
    realization = _si(synthesis.controller, P, description)
    full_norm = entry["achieved_norm_full_plant"]
    record = design.to_dict() | {
        "force_budget_rms_n": budget, "force_weight_n": chosen_weight,
        "design_force_rms_n": figures.force_rms_n, "design_floor_weighted_rms_m_s2": figures.floor_weighted_rms_m_s2,
        "input_delay_s": input_delay_s, "gamma": synthesis.gamma, "achieved_norm": synthesis.norm,
        "achieved_norm_full_plant": full_norm, "gamma_rtol": GAMMA_RTOL,
        "wheelset_gap_pade_sections": list(full.track_delays), "generalised_plant_states": full.n_states,
        "reduced_plant_states": reduced.n_states, "track_model_order": reduction.order,
        "track_model_error_bound_m": reduction.error_bound,
        "track_model_relative_error_bound": reduction.relative_error_bound,
        "track_hankel_values_m": reduction.hankel_values.tolist(), "sensor_noise_rms_si": noise.tolist(),
        "model_error_force_per_sqrt_hz_n": model_error_n, "force_weight_search": attempts,
    }
    return RealisedController(name, plant, realization, record,
                              {"A": full.A, "B_u": full.B_u, "B_w": full.B_w, "C_y": full.C_y, "C_z": full.C_z,
                               "reduced_A": reduced.A})


def _next_weight(feasible: list[tuple[float, float]], infeasible: list[tuple[float, float]], budget: float) -> float:
    """The next force weight: aiming at ``budget (1 - FORCE_BUDGET_BAND / 2)``, on the line through
    the nearest weights either side of the budget in ``log force`` against ``log weight`` (the rms
    force rises with the weight), or with slope :data:`ASSUMED_FORCE_SLOPE` from the one side known;
    within a bracket, never beyond it, and at most :data:`MAX_FORCE_WEIGHT_STEP` from the last."""
    target = budget * (1 - FORCE_BUDGET_BAND / 2)
    below = max(feasible, default=None)  # the largest weight within the budget
    above = min((x for x in infeasible if below is None or x[0] > below[0]), default=None)  # the least over it
    if below is not None and above is not None:
        if not np.isfinite(above[1]) or above[1] <= below[1]:
            return float(np.sqrt(below[0] * above[0]))
        slope = np.log(above[1] / below[1]) / np.log(above[0] / below[0])
        guess = below[0] * (target / below[1]) ** (1 / slope)
        low, high = below[0] * (above[0] / below[0]) ** 0.1, below[0] * (above[0] / below[0]) ** 0.9
        return float(np.clip(guess, low, high))
    if below is not None:
        ratio = (target / max(below[1], np.finfo(float).tiny)) ** (1 / ASSUMED_FORCE_SLOPE)
        return float(below[0] * min(ratio, MAX_FORCE_WEIGHT_STEP))
    if above is None:  # nothing tried yet
        return float(budget)
    ratio = (target / above[1]) ** (1 / ASSUMED_FORCE_SLOPE) if np.isfinite(above[1]) else \
        1 / np.sqrt(MAX_FORCE_WEIGHT_STEP)
    return float(above[0] * max(ratio, 1 / MAX_FORCE_WEIGHT_STEP))
