"""The paper's experiment (Section 4): one disturbance, the open loop and both closed loops.

At 300 km/h a band-limited random force acts on the front wheelset and, delayed by distance /
speed, on the others; it is scaled so that the open-loop peak front wheelset displacement is
5 mm. The colocated (wheelset sensors) and non-colocated (bogie sensors) controllers of
Theorem 1 are designed automatically and simulated on the same disturbance. Every closed loop
is simulated in the eps-robust equivalent coordinates
(:func:`railcar.closed_loop.equivalent_closed_loop`), discretised exactly with a first-order
hold on the disturbance.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .closed_loop import ClosedLoop, equivalent_closed_loop
from .design import SlidingManifoldController, SlidingManifoldDesigner, max_stable_eps
from .disturbances import DEFAULT_BAND_HZ, DEFAULT_ORDER, BandLimitedNoise, wheelset_signals
from .errors import RailcarError
from .metrics import RunMetrics, ratios, run_metrics
from .model import wheelset_delays
from .parameters import VehicleParameters
from .plant import KMH_PER_M_S, RailcarPlant, build_plant, check_speed
from .simulation import SimulationResult, simulate_linear_system, time_grid

RUNS = ("open_loop", "colocated", "non_colocated")
LAYOUT_OF_RUN = {"colocated": "wheelset", "non_colocated": "bogie"}


@dataclass(frozen=True)
class ExperimentConfig:
    """Settings of the paper's experiment; defaults are those of ``railcar reproduce``."""

    speed_m_s: float = 300.0 / KMH_PER_M_S
    seed: int = 0
    duration: float = 10.0
    dt: float = 1.0e-3
    band_hz: tuple[float, float] = DEFAULT_BAND_HZ
    filter_order: int = DEFAULT_ORDER
    target_peak_displacement_m: float = 5.0e-3
    hold: str = "foh"
    designer: SlidingManifoldDesigner = field(default_factory=SlidingManifoldDesigner)


@dataclass(frozen=True)
class ExperimentResult:
    """Everything one run of the experiment computed."""

    config: ExperimentConfig
    params: VehicleParameters
    time: np.ndarray = field(repr=False)
    disturbance: np.ndarray = field(repr=False)
    disturbance_scale: float
    runs: dict[str, SimulationResult] = field(repr=False)
    controllers: dict[str, SlidingManifoldController] = field(repr=False)
    eps_max_stable: dict[str, float | None]
    metrics: dict[str, RunMetrics] = field(repr=False)

    def ratios(self, run: str) -> dict[str, float]:
        """Metrics of a closed-loop run divided by those of the open loop."""
        return ratios(self.metrics[run], self.metrics["open_loop"])

    def closed_loop_max_real_eigenvalue(self, run: str) -> float:
        if run == "open_loop":
            return float(np.max(np.linalg.eigvals(self.controllers["colocated"].plant.A).real))
        return self.controllers[run].closed_loop_max_real_eigenvalue


def _simulate(loop_A: np.ndarray, loop_B: np.ndarray, outputs: list[tuple[np.ndarray, np.ndarray]],
              output_names: list[str], time: np.ndarray, disturbance: np.ndarray, input_names: tuple[str, ...],
              hold: str) -> SimulationResult:
    C = np.vstack([c for c, _ in outputs])
    D = np.vstack([d for _, d in outputs])
    return simulate_linear_system(loop_A, loop_B, C, D, time, disturbance, hold=hold, output_names=output_names,
                                  input_names=input_names, return_states=False)


def simulate_open_loop(plant: RailcarPlant, time: np.ndarray, disturbance: np.ndarray,
                       hold: str = "foh") -> SimulationResult:
    """The passive vehicle under the disturbance forces: performance outputs and ``u = 0``."""
    m = plant.B_disturbance.shape[1]
    outputs = [(plant.C_performance, plant.D_performance_disturbance),
               (np.zeros((plant.n_inputs, plant.n_states)), np.zeros((plant.n_inputs, m)))]
    names = list(plant.performance_names) + list(plant.input_names)
    return _simulate(plant.A, plant.B_disturbance, outputs, names, time, disturbance, plant.disturbance_names, hold)


def simulate_closed_loop(loop: ClosedLoop, time: np.ndarray, disturbance: np.ndarray,
                         hold: str = "foh") -> SimulationResult:
    """A closed loop under the disturbance forces: measured, control and performance outputs."""
    A, B, C, D, input_names, output_names = loop.matrices(inputs=("disturbance",),
                                                          outputs=("measured", "control", "performance"))
    return _simulate(A, B, [(C, D)], output_names, time, disturbance, tuple(input_names), hold)


def simulation_loop(controller: SlidingManifoldController) -> ClosedLoop:
    """The closed loop of a designed controller in the coordinates used for simulation."""
    return equivalent_closed_loop(controller.plant, controller.D, controller.N, controller.eps)


def run_paper_experiment(params: VehicleParameters, config: ExperimentConfig | None = None) -> ExperimentResult:
    """Design both controllers, scale the disturbance to the open-loop target and simulate all runs."""
    config = config or ExperimentConfig()
    speed = check_speed(config.speed_m_s)
    if not (np.isfinite(config.target_peak_displacement_m) and config.target_peak_displacement_m > 0):
        raise RailcarError(f"target displacement must be positive, got {config.target_peak_displacement_m!r} m")
    time = time_grid(config.duration, config.dt)
    delays = wheelset_delays(params, speed)
    noise = BandLimitedNoise(config.duration, config.band_hz, config.filter_order, config.seed,
                             noise_interval=config.dt)
    unit = wheelset_signals(noise, time, delays)
    plants = {layout: build_plant(params, speed, layout) for layout in ("wheelset", "bogie")}
    passive = plants["wheelset"]
    if np.max(np.linalg.eigvals(passive.A).real) >= 0:
        raise RailcarError(f"the passive vehicle is unstable at {speed * KMH_PER_M_S:.1f} km/h: the open-loop "
                           "disturbance cannot be scaled to a displacement target")
    first = simulate_open_loop(passive, time, unit, config.hold)
    scale = config.target_peak_displacement_m / np.max(np.abs(first.signal("y_1")))
    disturbance = unit * scale
    runs = {"open_loop": simulate_open_loop(passive, time, disturbance, config.hold)}
    controllers, eps_0 = {}, {}
    for run, layout in LAYOUT_OF_RUN.items():
        controller = config.designer.design(plants[layout])
        controllers[run] = controller
        largest = max_stable_eps(controller, upper=10.0)
        eps_0[run] = largest if largest is not None and largest < 10.0 else None
        runs[run] = simulate_closed_loop(simulation_loop(controller), time, disturbance, config.hold)
    metrics = {run: run_metrics(result, controlled=run != "open_loop") for run, result in runs.items()}
    return ExperimentResult(config=config, params=params, time=time, disturbance=disturbance,
                            disturbance_scale=float(scale), runs=runs, controllers=controllers,
                            eps_max_stable=eps_0, metrics=metrics)


def summary(result: ExperimentResult) -> dict[str, Any]:
    """The ``summary.json`` content: speed, seed, and per run the metrics of the issue."""
    out: dict[str, Any] = {
        "vehicle": result.params.name,
        "speed_m_s": result.config.speed_m_s,
        "speed_km_h": result.config.speed_m_s * KMH_PER_M_S,
        "seed": result.config.seed,
        "duration_s": result.config.duration,
        "dt_s": result.config.dt,
        "hold": result.config.hold,
        "disturbance": {"kind": "band-limited white noise, analog Butterworth band-pass",
                        "band_hz": list(result.config.band_hz), "filter_order": result.config.filter_order,
                        "scale_to_target": result.disturbance_scale,
                        "peak_force_n": float(np.max(np.abs(result.disturbance[:, 0]))),
                        "rms_force_n": float(np.sqrt(np.mean(result.disturbance[:, 0] ** 2))),
                        "target_open_loop_peak_front_wheelset_displacement_m":
                            result.config.target_peak_displacement_m},
    }
    for run in RUNS:
        metrics = result.metrics[run]
        entry = {
            "front_wheelset_peak_displacement_m": metrics["front_wheelset_peak_displacement_m"],
            "car_peak_lateral_acceleration_m_s2": metrics["car_peak_lateral_acceleration_m_s2"],
            "car_rms_lateral_acceleration_m_s2": metrics["car_rms_lateral_acceleration_m_s2"],
            "peak_control_force_n": metrics["peak_control_force_n"],
            "closed_loop_max_real_eigenvalue": result.closed_loop_max_real_eigenvalue(run),
            "metrics": metrics.as_dict(),
        }
        if run != "open_loop":
            controller = result.controllers[run]
            entry.update({"eps": controller.eps, "eps_max_stable": result.eps_max_stable[run],
                          "rho": controller.rho, "nu": controller.nu,
                          "controller_order": controller.controller_order,
                          "decentralised": controller.decentralised,
                          "ratios_to_open_loop": result.ratios(run)})
        out[run] = entry
    return out
