"""The paper's experiment (Section 4): one disturbance, the passive car and every controller.

At 300 km/h a band-limited random force acts on the front wheelset and, delayed by distance /
speed, on the others; it is scaled so that the passive car's peak front wheelset displacement is
5 mm. Each run of the experiment is a controller (by default the paper's three: the passive car,
the colocated design on wheelset sensors and the non-colocated design on bogie sensors, both by
Theorem 1) simulated on the same disturbance through its own closed loop
(:meth:`~railcar.controllers.Controller.closed_loop`), discretised exactly with a first-order
hold on the disturbance. :func:`paper_claims` checks the paper's statements on the result.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..controllers import Controller, Designer, PassiveController, PassiveDesigner, SlidingManifoldDesigner
from ..controllers.base import check_controller
from ..dynamics import PAPER_SPEED_M_S, build_plant, critical_speed, sensor_layout, wheelset_delays
from ..dynamics.assembly import check_vehicle
from ..errors import ExperimentError
from ..evaluation import RunMetrics, ratios, run_metrics
from ..excitation import DEFAULT_BAND_HZ, DEFAULT_ORDER, BandLimitedNoise, wheelset_signals
from ..excitation.forces import check_band
from ..lti import (
    HOLDS,
    NamedSystem,
    SimulationResult,
    marginal_tolerance,
    simulate_system,
    stability_class,
    time_grid,
    time_grid_samples,
)
from ..memory import check_fits
from ..units import as_callable, as_integer, as_positive, as_speed, m_s_to_kmh, shown
from ..vehicle import VehicleParameters

#: What a study calls as its work advances: ``progress(steps_done)``.
Progress = Callable[[int], object]

__all__ = [
    "PAPER_RUNS",
    "Claim",
    "ControllerRun",
    "ExperimentConfig",
    "ExperimentResult",
    "experiment_steps",
    "paper_claims",
    "run_paper_experiment",
    "simulate_controllers",
]


@dataclass(frozen=True)
class ControllerRun:
    """One run of the experiment: its name, the sensor layout it measures and its design method.

    Parameters
    ----------
    name : str
        The run's name (``"open_loop"``, ``"colocated"``, ...), non-empty; it keys the result.
    sensors : str
        The sensor layout the run's plant measures (:func:`railcar.dynamics.sensor_layout`:
        ``"wheelset"``, ``"bogie"``, ...).
    designer : Designer
        The design method, an object with ``design(plant)`` (``PassiveDesigner()``,
        ``SlidingManifoldDesigner()``, ... of :mod:`railcar.controllers`).

    Raises
    ------
    railcar.errors.ExperimentError
        An empty or non-string name, or a designer without ``design``.
    railcar.errors.SensorLayoutError
        An unknown sensor layout.
    """

    name: str
    sensors: str
    designer: Designer

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ExperimentError(f"a run's name must be a non-empty string, got {shown(self.name)}")
        sensor_layout(self.sensors)  # (a SensorLayoutError naming the layout)
        if not callable(getattr(self.designer, "design", None)):
            raise ExperimentError(f"the designer of run {self.name!r} must be a design method with design(plant) "
                                  f"(railcar.controllers: PassiveDesigner(), SlidingManifoldDesigner(), ...), got "
                                  f"{shown(self.designer)}")


#: The paper's three runs. The first is the reference: the passive car whose response the
#: disturbance is scaled on and to which every run is compared.
PAPER_RUNS: tuple[ControllerRun, ...] = (
    ControllerRun("open_loop", "wheelset", PassiveDesigner()),
    ControllerRun("colocated", "wheelset", SlidingManifoldDesigner()),
    ControllerRun("non_colocated", "bogie", SlidingManifoldDesigner()),
)
#: Peak memory of an experiment, measured with ``railcar reproduce`` (maximum resident set size at
#: 10, 100 and 200 s of 1 ms steps, three runs): about 180 MiB for the interpreter and libraries and
#: 1.2 kB per time sample per run (signals, the simulation's work arrays, the CSV text, the figures).
#: The estimate uses a margin above both.
MEMORY_BASE_BYTES = 250 * 2**20
MEMORY_BYTES_PER_SAMPLE_PER_RUN = 1300

#: The layout of the passive car used to scale the disturbance (any layout gives the same motion).
SCALING_LAYOUT = "wheelset"


@dataclass(frozen=True)
class ExperimentConfig:
    """Settings of the paper's experiment; the defaults are those of ``railcar reproduce``.

    ``runs`` are designed on the vehicle at ``speed_m_s``; ``reference_run`` names the run the
    others are compared with.

    Parameters
    ----------
    speed_m_s : float, optional
        The vehicle's speed, m/s (finite, positive). Default ``PAPER_SPEED_M_S`` (300 km/h).
    seed : int, optional
        The seed of the disturbance's noise, at least 0. Default 0.
    duration : float, optional
        The simulated time, s (positive). Default 10 s.
    dt : float, optional
        The time step of the simulation and the noise interval of the disturbance, s (positive,
        within the duration). Default 1 ms.
    band_hz : tuple of (float, float), optional
        The disturbance's band-pass edges, Hz, ``0 < low < high``. Default
        :data:`~railcar.excitation.forces.DEFAULT_BAND_HZ` (0.5 to 10 Hz).
    filter_order : int, optional
        The order of the Butterworth prototype of the disturbance filter, at least 1. Default
        :data:`~railcar.excitation.forces.DEFAULT_ORDER` (2).
    target_peak_displacement_m : float, optional
        The passive car's peak front wheelset displacement the disturbance is scaled to, m
        (positive). Default 5 mm (the paper's).
    hold : str, optional
        The disturbance's input hold in the exact discretisation, one of ``railcar.lti.HOLDS``
        (``"foh"``, ``"zoh"``). Default ``"foh"``.
    runs : tuple of ControllerRun, optional
        The runs, with distinct names. Default :data:`PAPER_RUNS` (the paper's three).
    reference_run : str, optional
        The run the others are compared with, one of ``runs``. Default ``"open_loop"``.

    Raises
    ------
    railcar.errors.SpeedError
        A speed that is not a finite positive number.
    railcar.errors.ExperimentError
        Any other setting that is out of range, of the wrong kind, an unknown hold, runs that
        are not :class:`ControllerRun` or share a name, a reference run that is not among them,
        or a time step that does not fit the duration.
    """

    speed_m_s: float = PAPER_SPEED_M_S
    seed: int = 0
    duration: float = 10.0
    dt: float = 1.0e-3
    band_hz: tuple[float, float] = DEFAULT_BAND_HZ
    filter_order: int = DEFAULT_ORDER
    target_peak_displacement_m: float = 5.0e-3
    hold: str = "foh"
    runs: tuple[ControllerRun, ...] = PAPER_RUNS
    reference_run: str = "open_loop"

    def __post_init__(self) -> None:
        error = ExperimentError
        object.__setattr__(self, "speed_m_s", as_speed(self.speed_m_s))
        object.__setattr__(self, "seed", as_integer("seed", self.seed, minimum=0, error=error))
        object.__setattr__(self, "duration", as_positive("duration", self.duration, "s", error))
        object.__setattr__(self, "dt", as_positive("time step", self.dt, "s", error))
        object.__setattr__(self, "target_peak_displacement_m",
                           as_positive("target displacement", self.target_peak_displacement_m, "m", error))
        object.__setattr__(self, "band_hz", check_band(self.band_hz, error))
        object.__setattr__(self, "filter_order", as_integer("filter order", self.filter_order, minimum=1,
                                                            error=error))
        if not isinstance(self.hold, str) or self.hold not in HOLDS:
            raise error(f"unknown input hold {self.hold!r}; use one of {', '.join(HOLDS)}")
        if isinstance(self.runs, str) or not isinstance(self.runs, tuple | list):
            raise error(f"runs must be a sequence of ControllerRun (railcar.studies.PAPER_RUNS), got "
                        f"{shown(self.runs)}")
        for run in self.runs:
            if not isinstance(run, ControllerRun):
                raise error(f"each run must be a ControllerRun (name, sensors, designer), got {shown(run)}")
        object.__setattr__(self, "runs", tuple(self.runs))
        names = [run.name for run in self.runs]
        if len(set(names)) != len(names):
            raise error(f"run names must be distinct, got {names}")
        if self.reference_run not in names:
            raise error(f"the reference run {self.reference_run!r} is not among the runs {names}")
        time_grid_samples(self.duration, self.dt, error)  # the grid's own checks (the step within the duration)

    @property
    def samples(self) -> int:
        """Number of time samples of every signal."""
        return time_grid_samples(self.duration, self.dt, ExperimentError)

    def memory_estimate_bytes(self, runs: int | None = None) -> int:
        """Peak memory the experiment will need (see :data:`MEMORY_BYTES_PER_SAMPLE_PER_RUN`).

        Parameters
        ----------
        runs : int or None, optional
            The number of runs simulated. Default ``None``: those of :attr:`runs`.

        Returns
        -------
        int
            The estimate, bytes.
        """
        count = len(self.runs) if runs is None else runs
        return int(MEMORY_BASE_BYTES + MEMORY_BYTES_PER_SAMPLE_PER_RUN * self.samples * count)

    def check_memory(self, runs: int | None = None) -> int:
        """The estimate, or :class:`~railcar.errors.ExperimentError` when it exceeds what is available.

        Parameters
        ----------
        runs : int or None, optional
            The number of runs simulated. Default ``None``: those of :attr:`runs`.

        Returns
        -------
        int
            The estimate of :meth:`memory_estimate_bytes`, bytes.

        Raises
        ------
        railcar.errors.ExperimentError
            The estimate exceeds the share of the available memory a study may use
            (:func:`railcar.memory.check_fits`).
        """
        estimate = self.memory_estimate_bytes(runs)
        check_fits(estimate, f"this experiment needs {self.samples} samples of {self.dt:g} s in "
                   f"{len(self.runs) if runs is None else runs} runs", ExperimentError,
                   ": shorten the duration or raise the time step")
        return estimate


@dataclass(frozen=True)
class ExperimentResult:
    """Everything one run of the experiment computed, keyed by run name.

    Made by :func:`run_paper_experiment`.

    Parameters
    ----------
    config : ExperimentConfig
        The settings of the experiment.
    vehicle : VehicleParameters
        The vehicle.
    time : numpy.ndarray of shape (N,)
        The time grid, s.
    disturbance : numpy.ndarray of shape (N, 4)
        The scaled disturbance force on each wheelset (front first, delayed copies on the
        others), N.
    disturbance_scale : float
        The factor on the unit-amplitude band-limited noise (N per unit-variance sample) that
        gives the passive target, dimensionless.
    controllers : dict of str to Controller
        Each run's controller.
    loops : dict of str to NamedSystem
        Each run's closed loop with its design plant.
    runs : dict of str to SimulationResult
        Each run's simulated measured, control and performance outputs (SI).
    metrics : dict of str to RunMetrics
        Each run's metrics (:func:`railcar.evaluation.run_metrics`).
    """

    config: ExperimentConfig
    vehicle: VehicleParameters
    time: np.ndarray = field(repr=False)
    disturbance: np.ndarray = field(repr=False)
    disturbance_scale: float
    controllers: dict[str, Controller] = field(repr=False)
    loops: dict[str, NamedSystem] = field(repr=False)
    runs: dict[str, SimulationResult] = field(repr=False)
    metrics: dict[str, RunMetrics] = field(repr=False)

    @property
    def run_names(self) -> tuple[str, ...]:
        """The runs' names, in the order they were simulated."""
        return tuple(self.runs)

    def ratios(self, run: str) -> dict[str, float]:
        """Metrics of a run divided by those of the reference run.

        Parameters
        ----------
        run : str
            The run's name, one of :attr:`run_names`.

        Returns
        -------
        dict of str to float
            Metric name to the ratio, dimensionless (:func:`railcar.evaluation.ratios`).
        """
        return ratios(self.metrics[run], self.metrics[self.config.reference_run])

    def closed_loop_spectral_abscissa(self, run: str) -> float:
        """Largest real part of the poles of a run's closed loop, 1/s.

        Parameters
        ----------
        run : str
            The run's name, one of :attr:`run_names`.

        Returns
        -------
        float
            The spectral abscissa, 1/s (negative: stable).
        """
        return self.loops[run].spectral_abscissa

    def to_dict(self) -> dict[str, Any]:
        """The ``summary.json`` content: the setting, and per run the controller and its metrics."""
        config = self.config
        runs: dict[str, Any] = {}
        for run in self.run_names:
            metrics = self.metrics[run]
            entry = {
                "controller": self.controllers[run].to_dict(),
                "front_wheelset_peak_displacement_m": metrics["front_wheelset_peak_displacement_m"],
                "car_peak_lateral_acceleration_m_s2": metrics["car_peak_lateral_acceleration_m_s2"],
                "car_rms_lateral_acceleration_m_s2": metrics["car_rms_lateral_acceleration_m_s2"],
                "peak_control_force_n": metrics["peak_control_force_n"],
                "closed_loop_max_real_eigenvalue_per_s": self.closed_loop_spectral_abscissa(run),
                "metrics": metrics.as_dict(),
            }
            if run != config.reference_run:
                entry["ratios_to_reference"] = self.ratios(run)
            runs[run] = entry
        return {
            "vehicle": self.vehicle.name,
            "speed_m_s": config.speed_m_s,
            "speed_km_h": m_s_to_kmh(config.speed_m_s),
            "seed": config.seed,
            "duration_s": config.duration,
            "dt_s": config.dt,
            "hold": config.hold,
            "disturbance": {"kind": "band-limited white noise, analog Butterworth band-pass",
                            "band_hz": list(config.band_hz), "filter_order": config.filter_order,
                            "scale_to_target_n": self.disturbance_scale,
                            "peak_force_n": float(np.max(np.abs(self.disturbance[:, 0]))),
                            "rms_force_n": float(np.sqrt(np.mean(self.disturbance[:, 0] ** 2))),
                            "target_open_loop_peak_front_wheelset_displacement_m":
                                config.target_peak_displacement_m},
            "reference_run": config.reference_run,
            "runs": runs,
            "claims": [claim.to_dict() for claim in paper_claims(self)],
        }


def _simulate(loop: NamedSystem, time: np.ndarray, disturbance: np.ndarray, hold: str) -> SimulationResult:
    return simulate_system(loop, time, {"disturbance": disturbance},
                           outputs=("measured", "control", "performance"), hold=hold)


def simulate_controllers(controllers: Mapping[str, Controller], time: np.ndarray, disturbance: np.ndarray,
                         hold: str = "foh", progress: Progress | None = None
                         ) -> tuple[dict[str, NamedSystem], dict[str, SimulationResult]]:
    """Each controller's closed loop (with its design plant) and its response to the disturbance forces;
    ``progress(1)`` after each.

    Parameters
    ----------
    controllers : mapping of str to Controller
        Run name to its designed controller.
    time : numpy.ndarray of shape (N,)
        The time grid, s.
    disturbance : numpy.ndarray of shape (N, 4)
        The disturbance force on each wheelset, N.
    hold : str, optional
        The disturbance's input hold in the exact discretisation (``"foh"`` or ``"zoh"``).
        Default ``"foh"``.
    progress : callable or None, optional
        Called with 1 after each run. Default ``None``: no progress.

    Returns
    -------
    tuple of (dict of str to NamedSystem, dict of str to SimulationResult)
        Each run's closed loop, and its simulated measured, control and performance outputs (SI).

    Raises
    ------
    railcar.errors.SimulationError
        A time grid, disturbance or hold the simulation refuses.
    """
    loops, runs = {}, {}
    for run, controller in controllers.items():
        loops[run] = controller.closed_loop()
        runs[run] = _simulate(loops[run], time, disturbance, hold)
        if progress is not None:
            progress(1)
    return loops, runs


def experiment_steps(config: ExperimentConfig) -> int:
    """The steps ``run_paper_experiment`` reports to its ``progress``: a design and a simulation per run.

    Parameters
    ----------
    config : ExperimentConfig
        The experiment's settings.

    Returns
    -------
    int
        ``2 * len(config.runs)``.
    """
    return 2 * len(config.runs)


def run_paper_experiment(vehicle: VehicleParameters, config: ExperimentConfig | None = None,
                         controllers: Mapping[str, Controller] | None = None,
                         progress: Progress | None = None) -> ExperimentResult:
    """Scale the disturbance to the passive target, design the runs (or take ``controllers``, a mapping
    of run name to a designed controller, which replaces ``config.runs``) and simulate them all.

    ``progress(n)``, when given, is called as the work advances (:func:`experiment_steps` in all).

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle; its passive car must be stable at ``config.speed_m_s``.
    config : ExperimentConfig or None, optional
        The settings. Default ``None``: ``ExperimentConfig()``, the paper's.
    controllers : mapping of str to Controller or None, optional
        Run name to a designed controller, replacing ``config.runs``; it must hold
        ``config.reference_run``. Default ``None``: design ``config.runs``.
    progress : callable or None, optional
        Called with the number of steps done as the work advances. Default ``None``.

    Returns
    -------
    ExperimentResult
        The time grid (s), the scaled disturbance (N), and per run the controller, closed loop,
        simulation and metrics.

    Raises
    ------
    railcar.errors.ParameterError
        ``vehicle`` that is not a :class:`~railcar.vehicle.parameters.VehicleParameters`.
    railcar.errors.ExperimentError
        A ``config`` that is not an :class:`ExperimentConfig`, ``controllers`` that is not a
        mapping of run names to controllers or lacks the reference run, a ``progress`` that
        cannot be called, an experiment too large for the memory, or a passive car that is not
        stable at the speed (the disturbance cannot be scaled).
    railcar.errors.DesignError
        A run's design that fails (for example an
        :class:`~railcar.errors.AssumptionError` of Theorem 1).
    """
    check_vehicle(vehicle)
    if config is None:
        config = ExperimentConfig()
    elif not isinstance(config, ExperimentConfig):
        raise ExperimentError(f"config must be an ExperimentConfig or None (the paper's), got {shown(config)}")
    if controllers is not None:
        if not isinstance(controllers, Mapping):
            raise ExperimentError(f"controllers must be a mapping of run name to a designed controller, or None (the "
                                  f"config's runs), got {shown(controllers)}")
        for name, controller in controllers.items():
            if not isinstance(name, str):
                raise ExperimentError(f"controllers must be keyed by run name (a string), got {shown(name)}")
            try:
                check_controller(controller, ExperimentError)
            except ExperimentError as error:
                raise ExperimentError(f"controllers[{name!r}]: {error}") from None
    if progress is not None:
        as_callable("progress", progress, ExperimentError, "a function of the number of steps done, or None")
    config.check_memory(None if controllers is None else len(controllers))
    speed = config.speed_m_s
    time = time_grid(config.duration, config.dt)
    noise = BandLimitedNoise(config.duration, config.band_hz, config.filter_order, config.seed,
                             noise_interval=config.dt)
    unit = wheelset_signals(noise, time, wheelset_delays(vehicle, speed))
    passive = PassiveController(build_plant(vehicle, speed, SCALING_LAYOUT))
    scaling_loop = passive.closed_loop()
    if stability_class(scaling_loop.spectral_abscissa, marginal_tolerance(scaling_loop.A)) != "stable":
        critical = critical_speed(vehicle)
        hint = (f" (its critical speed is {m_s_to_kmh(critical.speed_m_s):.1f} km/h)" if critical.speed_m_s else "")
        raise ExperimentError(f"the passive vehicle {vehicle.name} is not stable at {m_s_to_kmh(speed):.1f} km/h"
                              f"{hint}: the open-loop disturbance cannot be scaled to a displacement target")
    first = _simulate(scaling_loop, time, unit, config.hold)
    scale = config.target_peak_displacement_m / np.max(np.abs(first.signal("y_1")))
    disturbance = unit * scale
    if controllers is None:
        plants = {layout: build_plant(vehicle, speed, layout) for layout in {run.sensors for run in config.runs}}
        controllers = {}
        for run in config.runs:
            controllers[run.name] = run.designer.design(plants[run.sensors])
            if progress is not None:
                progress(1)
    elif config.reference_run not in controllers:
        raise ExperimentError(f"the reference run {config.reference_run!r} is not among the controllers "
                              f"{sorted(controllers)}")
    elif progress is not None:
        progress(len(config.runs))
    controllers = dict(controllers)
    loops, runs = simulate_controllers(controllers, time, disturbance, config.hold, progress)
    metrics = {run: run_metrics(result) for run, result in runs.items()}
    return ExperimentResult(config=config, vehicle=vehicle, time=time, disturbance=disturbance,
                            disturbance_scale=float(scale), controllers=controllers, loops=loops, runs=runs,
                            metrics=metrics)


# --------------------------------------------------------------------------- the paper's claims
@dataclass(frozen=True)
class Claim:
    """One statement of the paper, what railcar found, and whether the two agree.

    Parameters
    ----------
    claim : str
        The statement, in words.
    paper : str
        What the paper says (a value with its unit, or ``"yes"``).
    railcar : str
        What railcar found, with its unit.
    agrees : bool
        Whether the two agree (``note`` states the criterion when it is not a plain comparison).
    note : str, optional
        Appended to the verdict as written (start it with a space or a colon). Default ``""``.
    """

    claim: str
    paper: str
    railcar: str
    agrees: bool
    note: str = ""  # appended to the verdict as written (start it with a space or a colon)

    @property
    def verdict(self) -> str:
        """``agrees`` or ``**does not agree**`` (markdown bold), followed by ``note``."""
        return ("agrees" if self.agrees else "**does not agree**") + self.note

    def to_dict(self) -> dict[str, Any]:
        """The claim as JSON-ready data.

        Returns
        -------
        dict
            ``claim``, ``paper``, ``railcar``, ``agrees`` and ``note``.
        """
        return {"claim": self.claim, "paper": self.paper, "railcar": self.railcar, "agrees": self.agrees,
                "note": self.note}


#: The runs the paper's claims are about.
CLAIM_RUNS = ("open_loop", "colocated", "non_colocated")


def paper_claims(result: ExperimentResult) -> list[Claim]:
    """The paper's claims checked against the runs ``open_loop``, ``colocated`` and ``non_colocated``
    (empty when the experiment does not have them).

    The claims: the open-loop peak displacement (5 mm) and car body acceleration (about
    0.3 m/s^2), both controllers well below open loop, the colocated design better than the
    non-colocated in displacement, lateral, yaw and roll acceleration, and the control force
    shaped like minus the disturbance; a claim's note states its criterion where it is not a plain
    comparison.

    Parameters
    ----------
    result : ExperimentResult
        What :func:`run_paper_experiment` returns.

    Returns
    -------
    list of Claim
        The claims checked, or an empty list.
    """
    if not set(CLAIM_RUNS) <= set(result.run_names):
        return []
    m = {run: result.metrics[run] for run in CLAIM_RUNS}
    disp = {run: m[run]["front_wheelset_peak_displacement_m"] for run in CLAIM_RUNS}
    acc = {run: m[run]["car_peak_lateral_acceleration_m_s2"] for run in CLAIM_RUNS}
    yaw = {run: m[run]["car_peak_yaw_acceleration_rad_s2"] for run in CLAIM_RUNS}
    roll = {run: m[run]["car_peak_roll_acceleration_rad_s2"] for run in CLAIM_RUNS}
    claims = [
        Claim("open-loop peak front wheelset displacement", "5 mm", f"{disp['open_loop'] * 1e3:.3f} mm",
              abs(disp["open_loop"] / result.config.target_peak_displacement_m - 1) < 1e-6,
              " (the disturbance is scaled to it)"),
        Claim("open-loop peak car body lateral acceleration", "about 0.3 m/s^2", f"{acc['open_loop']:.3f} m/s^2",
              0.2 <= acc["open_loop"] <= 0.45,
              f": {acc['open_loop'] / 0.3:.2f} times 0.3 (criterion: within a factor 1.5). The ratio of car "
              "acceleration to wheelset displacement depends on the disturbance band and on the vehicle, neither "
              "of which the paper gives"),
    ]
    for run in ("colocated", "non_colocated"):
        claims.append(Claim(f"{run.replace('_', '-')}: displacement and acceleration well below open loop",
                            "both reduced", f"displacement x{disp[run] / disp['open_loop']:.3g}, "
                            f"acceleration x{acc[run] / acc['open_loop']:.3g}",
                            disp[run] < 0.2 * disp["open_loop"] and acc[run] < 0.2 * acc["open_loop"],
                            " (criterion: below 20 % of open loop)"))
    claims.append(Claim("colocated better than non-colocated in wheelset displacement", "yes",
                        f"{disp['colocated'] * 1e3:.4f} mm vs {disp['non_colocated'] * 1e3:.4f} mm",
                        disp["colocated"] < disp["non_colocated"]))
    claims.append(Claim("colocated better than non-colocated in car lateral acceleration", "yes",
                        f"{acc['colocated']:.4g} vs {acc['non_colocated']:.4g} m/s^2",
                        acc["colocated"] < acc["non_colocated"]))
    for name, values in (("yaw", yaw), ("roll", roll)):
        claims.append(Claim(f"the same holds for car {name} acceleration", "yes",
                            f"open {values['open_loop']:.4g}, colocated {values['colocated']:.4g}, "
                            f"non-colocated {values['non_colocated']:.4g} rad/s^2",
                            values["colocated"] < values["non_colocated"] < values["open_loop"]))
    for run in ("colocated", "non_colocated"):
        correlation = m[run]["wheelset_1_correlation_u_minus_d"]
        claims.append(Claim(f"{run.replace('_', '-')}: the control force compensates the disturbance",
                            "u shaped like -d", f"correlation(u_1, -d_1) = {correlation:.4f}",
                            correlation is not None and correlation > 0.9, " (criterion: above 0.9)"))
    return claims
