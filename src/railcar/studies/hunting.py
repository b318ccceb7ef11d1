"""Hunting of the nonlinear car: limit cycles against speed, the nonlinear critical speed, and the
controllers on the car they will run on.

* **Linear critical speed**: where the largest real part of the eigenvalues of the loop at rest
  (the Jacobian of the nonlinear loop, which is the linear loop) crosses zero.
* **Limit-cycle branch** (path following by simulation): from a large initial displacement at the
  highest speed, each speed is simulated ``settle_s`` and then measured over ``measure_s`` from the
  final state of the speed above, downwards. The amplitude is the largest wheelset displacement
  relative to the track in the measurement window; a motion whose amplitude changes by less than
  :data:`CYCLE_TOLERANCE` between the window's halves is a limit cycle, one below
  :data:`REST_AMPLITUDE_M` is rest.
* **Nonlinear critical speed**: the lowest speed at which the branch still holds a limit cycle,
  refined by bisection between it and the speed below where the motion dies out (each trial from
  the cycle's state): below it the car returns to rest from any disturbance the branch reached.
* **Periodic orbits** (passive car): single shooting and pseudo-arclength continuation
  (:mod:`railcar.evaluation.periodic`) follow the cycles from the branch's lowest stable cycle down
  to the fold, where the stable cycles turn into unstable ones, and from the small unstable cycle
  born at the Hopf point (the linear critical speed) down in speed; the Floquet multipliers say
  which are stable.
* **Ramp method**: the speed decreasing slowly (``ramp_deceleration_m_s2``) from the top of the
  branch; the hunting stops (amplitude below :data:`RAMP_STOP_AMPLITUDE_M`) near the nonlinear
  critical speed, a little lower the faster the ramp.
* **Controllers on the nonlinear car**: every controller, designed at ``design_speed_m_s`` on the
  linear plant as in ``railcar compare``, run as the hardware's digital implementation (sample rate,
  computation delay, sensor noise, force limit; ``sampled=False``: continuous with the force limit)
  with its actuators, switched on in the passive car hunting at each test speed: does it bring the
  car to rest, how long is a flange in contact, the peak lateral wheel force Y and Y / Q (static
  wheel load Q), and the force it needs. With ``controller`` set, the branch, the critical speeds
  (the linear one of the sampled loop: its spectral radius) and the ramp are the controlled car's.

The branch and its bisection run one after another (each speed starts from the state of the one
above); the rest are independent runs (the two continuations, each compared controller with its
design, the ramp), tasks of :mod:`railcar.parallel` spread over ``workers`` local processes or a Dask
``scheduler``, assembled in the study's order: the same numbers wherever they ran. The passive car's
runs use scipy's RK45 (:data:`PASSIVE_METHOD`) and every run the compiled car
(:mod:`railcar.dynamics.kernel`, :mod:`railcar.dynamics.compiled_loop`).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..controllers import Controller, DigitalImplementation, case_labels, controller_case
from ..dynamics.nonlinear import NonlinearCar
from ..dynamics.plant import PLAUSIBLE_SPEED_M_S
from ..errors import AnalysisError, ExperimentError, RailcarError
from ..evaluation import DEFAULT_HARDWARE, Hardware
from ..evaluation.guidance import GuidanceForces, guidance_forces
from ..evaluation.nonlinear import (
    DEFAULT_METHOD,
    NonlinearLoop,
    NonlinearRun,
    SpeedRamp,
    simulate_nonlinear,
    simulate_nonlinear_sampled,
)
from ..evaluation.periodic import PeriodicOrbit
from ..parallel import check_scheduler_address, check_workers, run_tasks
from ..units import as_positive, kmh_to_m_s, m_s_to_kmh
from ..vehicle import VehicleParameters
from .designs import design_controller

__all__ = ["HuntingConfig", "HuntingResult", "LimitCycle", "NonlinearCriticalSearch", "hunting_steps", "run_hunting",
           "search_nonlinear_critical"]

#: Below this amplitude (m) the car is at rest: a thousandth of the flange clearance.
REST_AMPLITUDE_M = 1e-5
#: A motion whose amplitude changes by less than this fraction over half the measurement window
#: is a limit cycle.
CYCLE_TOLERANCE = 0.02
#: The ramp's hunting has stopped once its amplitude stays below this (m).
RAMP_STOP_AMPLITUDE_M = 1e-3
#: Output step of the simulations (s): 50 points per cycle of 20 Hz.
OUTPUT_DT_S = 1e-3
#: The integrator of the passive car's runs: scipy's RK45 (run compiled, :mod:`railcar.dynamics.compiled_loop`).
#: The car is not stiff (its fastest modes are about 300 1/s against the 10 ms longest step), and RK45
#: needs about half of LSODA's evaluations on the hunting car (41,000 against 76,000 for 8 s at 360 km/h,
#: the cycle's amplitude the same to 5e-5).
PASSIVE_METHOD = "RK45"
#: The range searched for the linear critical speed (m/s): from 20 km/h to the fastest plausible speed.
LINEAR_SEARCH_M_S = (kmh_to_m_s(20.0), PLAUSIBLE_SPEED_M_S[1])


@dataclass(frozen=True)
class HuntingConfig:
    """The settings of :func:`run_hunting` (SI units)."""

    from_m_s: float = kmh_to_m_s(200.0)
    to_m_s: float = kmh_to_m_s(360.0)
    step_m_s: float = kmh_to_m_s(10.0)
    controller: str = "passive"
    #: test speeds of the controller comparison (default: 10 % above the passive nonlinear critical speed)
    test_speeds_m_s: tuple[float, ...] | None = None
    compared: tuple[str, ...] = ("passive", "sliding-manifold@wheelset", "sliding-manifold@bogie",
                                 "sliding-manifold-constrained@wheelset", "lqg@wheelset", "hinf@wheelset",
                                 "skyhook@wheelset")
    design_speed_m_s: float = kmh_to_m_s(300.0)
    hardware: Hardware = field(default_factory=lambda: DEFAULT_HARDWARE)
    settle_s: float = 6.0
    measure_s: float = 2.0
    bisection_steps: int = 4
    ramp_deceleration_m_s2: float = 0.5
    ramp: bool = True
    #: the initial lateral displacement of the leading wheelset (m; default just into flange contact)
    initial_displacement_m: float | None = None
    #: run the controllers as the hardware's digital implementation says (sampled, delayed, noisy,
    #: limited); False: continuous, with the force limit only
    sampled: bool = True
    #: follow the limit cycles, stable and unstable, by shooting and pseudo-arclength (passive car only)
    continuation: bool = True
    continuation_step: float = 0.1
    continuation_orbits: int = 40
    #: local worker processes the study's independent runs are spread over (:mod:`railcar.parallel`), or a
    #: Dask scheduler's address; the results do not depend on them (and are not part of :meth:`to_dict`)
    workers: int = 1
    scheduler: str | None = None

    def __post_init__(self) -> None:
        for name in ("from_m_s", "to_m_s", "step_m_s", "design_speed_m_s", "settle_s", "measure_s",
                     "ramp_deceleration_m_s2"):
            object.__setattr__(self, name, as_positive(name, getattr(self, name), "", ExperimentError))
        if self.to_m_s <= self.from_m_s:
            raise ExperimentError(f"the highest speed ({m_s_to_kmh(self.to_m_s):g} km/h) must be above the lowest "
                                  f"({m_s_to_kmh(self.from_m_s):g} km/h)")
        if self.bisection_steps < 0:
            raise ExperimentError(f"bisection_steps must not be negative, got {self.bisection_steps}")
        object.__setattr__(self, "workers", check_workers(self.workers))
        if self.scheduler is not None:
            check_scheduler_address(self.scheduler)
        object.__setattr__(self, "controller", controller_case(self.controller).label)
        object.__setattr__(self, "compared", case_labels(self.compared) if self.compared else ())
        if self.test_speeds_m_s is not None:
            object.__setattr__(self, "test_speeds_m_s", tuple(
                as_positive("test speed", v, "m/s", ExperimentError) for v in self.test_speeds_m_s))

    @property
    def speeds_m_s(self) -> np.ndarray:
        """The branch's speeds, highest first."""
        count = int(np.floor((self.to_m_s - self.from_m_s) / self.step_m_s + 1e-9))
        return self.to_m_s - self.step_m_s * np.arange(count + 1)

    def to_dict(self) -> dict[str, Any]:
        return {"from_m_s": self.from_m_s, "to_m_s": self.to_m_s, "step_m_s": self.step_m_s,
                "controller": self.controller, "design_speed_m_s": self.design_speed_m_s,
                "settle_s": self.settle_s, "measure_s": self.measure_s, "bisection_steps": self.bisection_steps,
                "ramp_deceleration_m_s2": self.ramp_deceleration_m_s2 if self.ramp else None,
                "continuation": self.continuation and self.controller == "passive",
                "compared": list(self.compared), "sampled": self.sampled, "hardware": self.hardware.to_dict()}


@dataclass(frozen=True)
class LimitCycle:
    """The motion measured at one speed after settling (see the module docstring)."""

    speed_m_s: float
    amplitude_m: float
    frequency_hz: float | None
    state: str  # "limit cycle", "rest" or "transient"
    growth: float  # amplitude of the window's second half over its first
    flange_contact_fraction: float
    peak_wheel_lateral_force_n: float
    peak_y_over_q: float
    peak_force_n: float
    #: Sum Y against Prud'homme and the instability criterion, Y/Q (EN 14363)
    guidance: GuidanceForces | None = None

    @property
    def hunting(self) -> bool:
        return self.state == "limit cycle" or (self.state == "transient" and self.growth >= 1.0)

    def to_dict(self) -> dict[str, Any]:
        return {"speed_m_s": self.speed_m_s, "speed_km_h": m_s_to_kmh(self.speed_m_s), "amplitude_m": self.amplitude_m,
                "frequency_hz": self.frequency_hz, "state": self.state, "amplitude_growth": self.growth,
                "flange_contact_fraction": self.flange_contact_fraction,
                "peak_wheel_lateral_force_n": self.peak_wheel_lateral_force_n, "peak_y_over_q": self.peak_y_over_q,
                "peak_force_n": self.peak_force_n,
                "guidance": None if self.guidance is None else self.guidance.to_dict()}


def measure_motion(run: NonlinearRun, speed_m_s: float, window_s: float) -> LimitCycle:
    """The amplitude, frequency and contact figures of the last ``window_s`` of ``run``."""
    keep = run.time >= run.time[-1] - window_s - 1e-12
    window = dataclasses.replace(run, time=run.time[keep], states=run.states[keep],
                                 commanded=None if run.commanded is None else run.commanded[keep],
                                 applied=None if run.applied is None else run.applied[keep])
    signals = window.signals()
    y = signals["y_rel_track"]
    half = y.shape[0] // 2
    amplitude = float(np.max(np.abs(y)))
    first, second = float(np.max(np.abs(y[:half]))), float(np.max(np.abs(y[half:])))
    growth = second / first if first > 0.0 else 1.0
    if amplitude < REST_AMPLITUDE_M:
        state = "rest"
    elif abs(growth - 1.0) < CYCLE_TOLERANCE:
        state = "limit cycle"
    else:
        state = "transient"
    leading = y[:, 0]
    crossings = np.flatnonzero((leading[:-1] < 0.0) & (leading[1:] >= 0.0))
    frequency = None
    if state != "rest" and crossings.size >= 2:
        frequency = float((crossings.size - 1) / (window.time[crossings[-1]] - window.time[crossings[0]]))
    load = run.loop.car.wheel_load_n
    flange = np.any(signals["flange_force"] != 0.0, axis=1)
    wheel = np.abs(signals["wheel_lateral_force"])
    guidance = guidance_forces(window.time, signals["lateral_force"], signals["wheel_lateral_force"], speed_m_s,
                               run.loop.car.vehicle.axle_load())
    return LimitCycle(speed_m_s, amplitude, frequency, state, growth, float(np.mean(flange)), float(wheel.max()),
                      float(wheel.max() / load), float(np.max(np.abs(signals["applied_force"]))), guidance)


@dataclass(frozen=True)
class ControllerOnTrack:
    """One controller on the nonlinear car at one speed, started in flange contact."""

    controller: str
    speed_m_s: float
    stable: bool
    final_amplitude_m: float
    flange_contact_s: float
    peak_wheel_lateral_force_n: float
    peak_y_over_q: float
    peak_force_n: float
    rms_force_n: float
    limit_time_fraction: float
    error: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"controller": self.controller, "speed_m_s": self.speed_m_s, "speed_km_h": m_s_to_kmh(self.speed_m_s),
                "returns_to_rest": self.stable, "final_amplitude_m": self.final_amplitude_m,
                "flange_contact_s": self.flange_contact_s,
                "peak_wheel_lateral_force_n": self.peak_wheel_lateral_force_n, "peak_y_over_q": self.peak_y_over_q,
                "peak_force_n": self.peak_force_n, "rms_force_n": self.rms_force_n,
                "time_at_force_limit_fraction": self.limit_time_fraction, "error": self.error}


@dataclass(frozen=True)
class HuntingResult:
    """What :func:`run_hunting` found (see the module docstring)."""

    vehicle: VehicleParameters
    config: HuntingConfig
    linear_critical_speed_m_s: float | None
    nonlinear_critical_speed_m_s: float | None
    nonlinear_bracket_m_s: tuple[float, float] | None
    branch: list[LimitCycle]
    ramp_speed_m_s: np.ndarray | None = field(default=None, repr=False)
    ramp_amplitude_m: np.ndarray | None = field(default=None, repr=False)
    ramp_stop_speed_m_s: float | None = None
    comparison: list[ControllerOnTrack] = field(default_factory=list)
    equivalent_conicity: dict[str, Any] = field(default_factory=dict)
    #: the continued branches: from the lowest stable cycle of the simulation, and from the Hopf point
    orbit_branches: dict[str, list[PeriodicOrbit]] = field(default_factory=dict)
    continuation_stopped: dict[str, str] = field(default_factory=dict)
    #: where the flange meets the rail (:attr:`railcar.dynamics.nonlinear.NonlinearCar.flange_contact_m`)
    flange_contact_m: float = 0.0
    #: the contact the car runs on, in words
    contact_description: str = ""

    @property
    def orbits(self) -> list[PeriodicOrbit]:
        return [orbit for branch in self.orbit_branches.values() for orbit in branch]

    @property
    def fold_speed_m_s(self) -> float | None:
        """The speed where the continued branch turned back (its fold), ``None`` if it did not turn."""
        orbits = self.orbit_branches.get("from the stable cycle", [])
        if not orbits:
            return None
        speeds = np.array([o.speed_m_s for o in orbits])
        lowest = int(np.argmin(speeds))
        return float(speeds[lowest]) if lowest < speeds.size - 1 and speeds[-1] > speeds[lowest] else None

    @property
    def limit_cycles(self) -> list[LimitCycle]:
        return [cycle for cycle in self.branch if cycle.state == "limit cycle"]

    def to_dict(self) -> dict[str, Any]:
        return {
            "vehicle": self.vehicle.name, "contact": self.vehicle.contact.to_dict(), "config": self.config.to_dict(),
            "controller": self.config.controller,
            "linear_critical_speed_m_s": self.linear_critical_speed_m_s,
            "nonlinear_critical_speed_m_s": self.nonlinear_critical_speed_m_s,
            "nonlinear_critical_bracket_m_s": list(self.nonlinear_bracket_m_s) if self.nonlinear_bracket_m_s else None,
            "ramp_stop_speed_m_s": self.ramp_stop_speed_m_s,
            "limit_cycles": [{"speed_m_s": c.speed_m_s, "amplitude_m": c.amplitude_m, "frequency_hz": c.frequency_hz}
                             for c in self.limit_cycles],
            "branch": [cycle.to_dict() for cycle in self.branch],
            "controllers_on_the_nonlinear_car": [entry.to_dict() for entry in self.comparison],
            "periodic_orbits": [orbit.to_dict() | {"branch": name} for name, branch in self.orbit_branches.items()
                                for orbit in branch],
            "fold_speed_m_s": self.fold_speed_m_s,
            "continuation_stopped": self.continuation_stopped,
            "equivalent_conicity": self.equivalent_conicity,
            "flange_contact_m": self.flange_contact_m, "contact_description": self.contact_description,
        }


def linear_spectral_abscissa(loop_at: Callable[[float], NonlinearLoop], speed_m_s: float) -> float:
    """The largest real part of the eigenvalues of the loop at rest (its Jacobian) at ``speed_m_s``."""
    loop = loop_at(speed_m_s)
    return float(np.max(np.linalg.eigvals(loop.jacobian(0.0, np.zeros(loop.n_states))).real))


def run_loop(loop: NonlinearLoop, duration_s: float, state: np.ndarray, config: HuntingConfig) -> NonlinearRun:
    """``loop`` for ``duration_s`` from ``state``: sampled as the hardware's implementation says when the
    loop has a controller and ``config.sampled``, else continuous."""
    if loop.controller is not None and config.sampled:
        return simulate_nonlinear_sampled(loop, config.hardware.implementation, duration_s, state)
    return simulate_nonlinear(loop, duration_s, state, output_dt_s=OUTPUT_DT_S, method=simulation_method(loop))


def simulation_method(loop: NonlinearLoop) -> str:
    """The integrator of a continuous run: :data:`PASSIVE_METHOD` for the passive car, else the loop's
    default (a controller's realisation may hold poles fast enough to make an explicit method crawl)."""
    return PASSIVE_METHOD if loop.controller is None else DEFAULT_METHOD


def sampled_instability(loop: NonlinearLoop, implementation: DigitalImplementation, speed_m_s: float) -> float:
    """``spectral radius - 1`` of the exact sampled loop of ``loop``'s controller on the linear plant at
    ``speed_m_s`` (positive: unstable), the sampled counterpart of :func:`linear_spectral_abscissa`."""
    from ..controllers import sampled_loop
    from ..dynamics import build_plant

    plant = build_plant(loop.car.vehicle, speed_m_s, loop.plant.sensors, loop.actuator)
    return sampled_loop(loop.controller, implementation, plant).spectral_radius - 1.0


def linear_critical_speed(loop_at: Callable[[float], NonlinearLoop], step_m_s: float = kmh_to_m_s(10.0),
                          instability: Callable[[float], float] | None = None) -> float | None:
    """The lowest speed in :data:`LINEAR_SEARCH_M_S` at which the loop at rest is unstable (Brent's
    method on the first crossing of a grid of ``step_m_s``); ``None`` if it is stable throughout, or
    unstable already at the lowest speed (then no speed is critical: see :func:`linear_spectral_abscissa`).
    ``instability(v)`` (positive: unstable) replaces the largest real part, e.g. :func:`sampled_instability`."""
    from scipy.optimize import brentq

    low, high = LINEAR_SEARCH_M_S
    grid = np.arange(low, high + step_m_s / 2, step_m_s)
    measure = instability or (lambda v: linear_spectral_abscissa(loop_at, v))
    previous = None
    for speed in grid:
        value = measure(speed)
        if value > 0.0:
            if previous is None:
                return None
            return float(brentq(measure, previous, speed, xtol=1e-6))
        previous = speed
    return None


def hunting_steps(config: HuntingConfig) -> int:
    """Progress steps of :func:`run_hunting`."""
    test_speeds = len(config.test_speeds_m_s) if config.test_speeds_m_s is not None else (
        2 if config.controller == "passive" else 1)
    return 1 + len(config.speeds_m_s) + config.bisection_steps + (1 if config.ramp else 0) + (
        len(config.compared) * test_speeds if config.compared else 0) + (
        2 * config.continuation_orbits if config.continuation and config.controller == "passive" else 0)


def _conicity_curve(vehicle: VehicleParameters, car: NonlinearCar) -> dict[str, Any]:
    """The equivalent conicity against amplitude of the car's contact: on real profiles EN 15302's
    (:func:`railcar.vehicle.conicity.en15302_equivalent_conicity`, up to where the tables reach), for the
    two-cone law its first harmonic (the law is analytic; the method says which)."""
    from ..dynamics.contact import equivalent_conicity

    if car.profile is None:
        amplitudes = np.linspace(0.0, vehicle.contact.flange_clearance, 31)
        return {"method": "first harmonic of the two-cone law", "amplitude_m": amplitudes.tolist(),
                "equivalent_conicity": np.atleast_1d(equivalent_conicity(amplitudes, vehicle.gamma,
                                                                         vehicle.contact)).tolist()}
    from ..vehicle.conicity import en15302_equivalent_conicity

    table = car.profile
    amplitudes = np.linspace(0.25e-3, min(8e-3, 0.9 * table.lateral_m[-1]), 32)
    result = en15302_equivalent_conicity(table.lateral_m, 2.0 * table.half_rolling_radius_difference_m, amplitudes,
                                         contact_distance_m=2.0 * vehicle.s, nominal_radius_m=vehicle.r)
    return {"method": "EN 15302 (integration) on " + table.description, "amplitude_m": amplitudes.tolist(),
            "equivalent_conicity": result.equivalent_conicity.tolist()}


@dataclass(frozen=True)
class NonlinearCriticalSearch:
    """The branch down in speed and its bisection (:func:`search_nonlinear_critical`).

    ``critical_speed_m_s`` is the lowest speed at which the car still keeps a limit cycle (a hunting
    motion, :attr:`LimitCycle.hunting`), to ``bracket_m_s``: the car hunts at its upper end and comes
    to rest at its lower end, ``step_m_s / 2**bisection_steps`` wide. Without a bracket: ``None`` when
    the car hunts at no speed of the branch (its critical speed, if any, is above ``to_m_s``), the
    lowest speed of the branch when it still hunts there (its critical speed is at or below it)."""

    hunting_start: np.ndarray
    branch: tuple[LimitCycle, ...]
    states: tuple[np.ndarray, ...]
    critical_speed_m_s: float | None
    bracket_m_s: tuple[float, float] | None


def search_nonlinear_critical(vehicle: VehicleParameters, config: HuntingConfig, controller: Controller | None,
                              progress: Callable[[int], object] | None = None, car: NonlinearCar | None = None
                              ) -> NonlinearCriticalSearch:
    """The nonlinear critical speed of ``vehicle`` with ``controller`` (``None``: the passive car) as
    :func:`run_hunting` finds it (module docstring): the passive car started in the shape of its linear
    hunting mode just into flange contact at ``config.to_m_s`` and run ``settle_s`` (the hunting start);
    from it, each speed of :attr:`HuntingConfig.speeds_m_s` downwards run ``settle_s + measure_s`` through
    :func:`run_loop` (the controller sampled as the hardware's implementation when ``config.sampled``) from
    the final state of the speed above if that one hunted, else from the hunting start; then
    ``bisection_steps`` bisections between the lowest speed of the last run of hunting speeds and the
    one below it, each from the hunting state. Advances ``progress`` once for the start, once per speed
    and once per bisection step."""
    advance = functools.partial(_report, progress, 1)
    car = car if car is not None else NonlinearCar(vehicle)
    limit = config.hardware.implementation.force_limit_n

    def loop_at(speed: float, active: Controller | None = controller) -> NonlinearLoop:
        if active is None:
            return NonlinearLoop(car, speed)
        return NonlinearLoop(car, speed, active, actuator=config.hardware.actuator, force_limit_n=limit)

    # the large disturbance every search starts from: the passive car hunting at the top speed
    hunting_start = simulate_nonlinear(loop_at(config.to_m_s, None), config.settle_s,
                                       hunting_mode_state(vehicle, car, config.to_m_s, config.initial_displacement_m),
                                       output_dt_s=OUTPUT_DT_S, method=PASSIVE_METHOD).final_state
    advance()
    branch: list[LimitCycle] = []
    states: list[np.ndarray] = []
    state = hunting_start
    for speed in config.speeds_m_s:
        run = run_loop(loop_at(float(speed)), config.settle_s + config.measure_s, state, config)
        cycle = measure_motion(run, float(speed), config.measure_s)
        branch.append(cycle)
        states.append(run.final_state)
        state = run.final_state if cycle.hunting else hunting_start
        advance()
    critical, bracket = _nonlinear_critical(branch, states, loop_at, config, advance)
    return NonlinearCriticalSearch(hunting_start, tuple(branch), tuple(states), critical, bracket)


def run_hunting(vehicle: VehicleParameters, config: HuntingConfig | None = None,
                progress: Callable[[int], object] | None = None) -> HuntingResult:
    """The hunting analysis of the module docstring for ``config.controller`` on ``vehicle``."""
    config = config or HuntingConfig()

    car = NonlinearCar(vehicle)
    controller = _design(config.controller, vehicle, config)
    limit = config.hardware.implementation.force_limit_n

    def loop_at(speed: float | Callable[[float], float], active: Controller | None = controller) -> NonlinearLoop:
        if active is None:
            return NonlinearLoop(car, speed)
        return NonlinearLoop(car, speed, active, actuator=config.hardware.actuator, force_limit_n=limit)

    sampled = controller is not None and config.sampled
    instability = None
    if sampled:
        reference = loop_at(config.design_speed_m_s)
        implementation = config.hardware.implementation

        def instability(v: float) -> float:
            return sampled_instability(reference, implementation, v)

    linear = linear_critical_speed(loop_at, instability=instability)
    search = search_nonlinear_critical(vehicle, config, controller, progress, car)
    hunting_start, branch, states = search.hunting_start, list(search.branch), list(search.states)
    critical, bracket = search.critical_speed_m_s, search.bracket_m_s
    # the rest are independent runs: spread over config.workers (or a cluster), each a task
    passive_critical = critical if config.controller == "passive" else None
    speeds = _test_speeds(config, passive_critical)
    starts = {float(v): simulate_nonlinear(NonlinearLoop(car, float(v)), config.settle_s, hunting_start,
                                           output_dt_s=OUTPUT_DT_S, method=PASSIVE_METHOD).final_state
              for v in speeds} if config.compared else {}
    context = _StudyContext(vehicle, config, controller, linear, tuple(branch), tuple(states), hunting_start, starts)
    results = {task: result for task, result in _fan_out(context, progress)}
    ramp_speed, ramp_amplitude, ramp_stop = results.get(("ramp", ""), (None, None, None))
    orbits: dict[str, list[PeriodicOrbit]] = {}
    stopped: dict[str, str] = {}
    for name in CONTINUED_BRANCHES:
        if ("continuation", name) in results:
            orbits[name], stopped[name] = results[("continuation", name)]
    comparison = [entry for name in config.compared for entry in results[("compare", name)]]
    conicity = _conicity_curve(vehicle, car)
    return HuntingResult(vehicle, config, linear, critical, bracket, branch, ramp_speed, ramp_amplitude, ramp_stop,
                         comparison, conicity, orbits, stopped, car.flange_contact_m, contact_description(vehicle, car))


#: The two continued branches of periodic orbits, in the order of the results.
CONTINUED_BRANCHES = ("from the stable cycle", "from the Hopf point")


@dataclass(frozen=True)
class _StudyContext:
    """What every independent run of :func:`run_hunting` needs (sent once to each worker)."""

    vehicle: VehicleParameters
    config: HuntingConfig
    controller: Controller | None
    linear: float | None
    branch: tuple[LimitCycle, ...]
    states: tuple[np.ndarray, ...]
    hunting_start: np.ndarray
    starts: dict[float, np.ndarray]


def _study_tasks(config: HuntingConfig) -> list[tuple[str, str]]:
    """The independent runs, the longest first (a pool of workers then ends them together): the two
    continuations, each compared controller (its design and its runs at every test speed), the ramp."""
    tasks = [("continuation", name) for name in CONTINUED_BRANCHES] if (
        config.continuation and config.controller == "passive") else []
    return tasks + [("compare", name) for name in config.compared] + ([("ramp", "")] if config.ramp else [])


def _task_steps(config: HuntingConfig, task: tuple[str, str], test_speeds: int) -> int:
    """The progress steps (:func:`hunting_steps`) a task stands for."""
    return {"continuation": config.continuation_orbits, "compare": test_speeds, "ramp": 1}[task[0]]


def _fan_out(context: _StudyContext, progress: Callable[[int], object] | None):
    """``(task, result)`` of every task of :func:`_study_tasks`, the progress advanced as each finishes."""
    config = context.config
    tasks = _study_tasks(config)
    for position, result in run_tasks(_study_task, context, tasks, workers=config.workers,
                                      scheduler=config.scheduler):
        _report(progress, _task_steps(config, tasks[position], len(context.starts)))
        yield tasks[position], result


def _study_task(context: _StudyContext, task: tuple[str, str]) -> Any:
    """One independent run of :func:`run_hunting` (module-level: a worker runs it by name)."""
    vehicle, config, controller = context.vehicle, context.config, context.controller
    car = NonlinearCar(vehicle)
    limit = config.hardware.implementation.force_limit_n

    def loop_at(speed: float | Callable[[float], float], active: Controller | None = controller) -> NonlinearLoop:
        if active is None:
            return NonlinearLoop(car, speed)
        return NonlinearLoop(car, speed, active, actuator=config.hardware.actuator, force_limit_n=limit)

    kind, name = task
    if kind == "ramp":
        return _ramp(loop_at, context.hunting_start, config)
    if kind == "compare":
        return _compare_one(vehicle, car, config, name, context.starts)
    if name == CONTINUED_BRANCHES[0]:
        return _continue_branch(loop_at, list(context.branch), list(context.states), config, context.linear, None)
    return _continue_from_hopf(vehicle, car, loop_at, config, context.linear, None)


def contact_description(vehicle: VehicleParameters, car: NonlinearCar) -> str:
    """The car's contact in one sentence (for the tables and the command's text)."""
    contact = vehicle.contact
    common = f"friction {contact.friction_coefficient:g}, creep law {contact.creep_law}"
    if car.profile is not None:
        return (f"real profiles, {car.profile.description}: tabulated rigid contact (flange contact from "
                f"{car.flange_contact_m * 1e3:.2f} mm; beyond {contact.flange_clearance * 1e3:g} mm the rail's "
                f"lateral stiffness {contact.flange_stiffness / 1e6:g} MN/m), {common}")
    return (f"two-cone law: flange clearance {contact.flange_clearance * 1e3:g} mm, flange stiffness "
            f"{contact.flange_stiffness / 1e6:g} MN/m, flange root from {contact.root_start * 1e3:g} mm "
            f"(conicity {vehicle.gamma:g} rising to {contact.root_conicity:g}), {common}")


def _design(name: str, vehicle: VehicleParameters, config: HuntingConfig) -> Controller | None:
    return design_controller(name, vehicle, config.design_speed_m_s, config.hardware)


def _nonlinear_critical(branch: list[LimitCycle], states: list[np.ndarray], loop_at, config: HuntingConfig,
                        advance: Callable[[], None]) -> tuple[float | None, tuple[float, float] | None]:
    """The lowest speed of the branch's last run of hunting speeds, refined by bisection."""
    hunting = [cycle.hunting for cycle in branch]
    if not any(hunting):
        for _ in range(config.bisection_steps):
            advance()
        return None, None
    last = max(k for k, h in enumerate(hunting) if h)
    if last == len(branch) - 1:  # still hunting at the lowest speed: the critical speed is below the range
        for _ in range(config.bisection_steps):
            advance()
        return branch[last].speed_m_s, None
    upper, lower, state = branch[last].speed_m_s, branch[last + 1].speed_m_s, states[last]
    for _ in range(config.bisection_steps):
        middle = 0.5 * (upper + lower)
        run = run_loop(loop_at(middle), config.settle_s + config.measure_s, state, config)
        if measure_motion(run, middle, config.measure_s).hunting:
            upper, state = middle, run.final_state
        else:
            lower = middle
        advance()
    return upper, (lower, upper)


#: Frequencies (Hz) among which the hunting mode of the linear car is looked for.
HUNTING_BAND_HZ = (1.0, 15.0)


def hunting_mode(vehicle: VehicleParameters, car: NonlinearCar, speed_m_s: float, phase: str = "largest"
                 ) -> tuple[complex, np.ndarray]:
    """The least damped mode of :data:`HUNTING_BAND_HZ` of the linear car at ``speed_m_s`` (the linear
    hunting mode): its eigenvalue and its real shape at the instant ``phase`` says: ``largest``, the
    leading wheelset at its largest displacement; ``section``, crossing the track centre moving left."""
    from ..dynamics import build_plant

    values, vectors = np.linalg.eig(build_plant(vehicle, speed_m_s).A)
    frequency = values.imag / (2 * np.pi)
    candidates = np.flatnonzero((frequency >= HUNTING_BAND_HZ[0]) & (frequency <= HUNTING_BAND_HZ[1]))
    if not candidates.size:
        raise AnalysisError(f"no oscillatory mode between {HUNTING_BAND_HZ[0]:g} and {HUNTING_BAND_HZ[1]:g} Hz")
    index = candidates[np.argmax(values.real[candidates])]
    mode = vectors[:, index]
    turn = {"largest": 0.0, "section": -np.pi / 2}[phase]  # x(t) = Re(w e^(j w t)): y_1 = |w_1| cos(...)
    return values[index], np.real(mode * np.exp(1j * (turn - np.angle(mode[car.lateral_dofs[0]]))))


def hunting_mode_state(vehicle: VehicleParameters, car: NonlinearCar, speed_m_s: float,
                       amplitude_m: float | None = None) -> np.ndarray:
    """The car's state in the shape of its linear hunting mode (:func:`hunting_mode`) at its largest
    displacement, scaled so that the largest wheelset displacement is ``amplitude_m`` (default half a
    millimetre into flange contact)."""
    amplitude = amplitude_m if amplitude_m is not None else car.flange_contact_m + 0.5e-3
    _, shape = hunting_mode(vehicle, car, speed_m_s)
    return shape * (amplitude / np.max(np.abs(shape[car.lateral_dofs])))


def _report(progress: Callable[[int], object] | None, count: int) -> None:
    if progress is not None and count > 0:
        progress(count)


def section_state(loop: NonlinearLoop, state: np.ndarray, period_s: float) -> np.ndarray:
    """The state where the leading wheelset next crosses the track centre moving left (the Poincare
    section of :mod:`railcar.evaluation.periodic`), integrating from ``state`` for up to two periods."""
    from scipy.integrate import solve_ivp

    section = loop.car.lateral_dofs[0]

    def crossing(t: float, z: np.ndarray) -> float:
        return z[section]

    crossing.direction = 1.0  # type: ignore[attr-defined]
    solution = solve_ivp(loop.rates, (0.0, 2.0 * period_s), state, method="LSODA", jac=loop.jacobian,
                         rtol=1e-10, atol=loop.absolute_tolerance(1e-10), events=crossing, max_step=period_s / 50)
    later = [z for t, z in zip(solution.t_events[0], solution.y_events[0], strict=True) if t > 1e-6]
    if not later:
        raise AnalysisError("the limit cycle does not cross the track centre: no section state")
    return later[0]


def _continue_branch(loop_at, branch: list[LimitCycle], states: list[np.ndarray], config: HuntingConfig,
                     linear: float | None, progress: Callable[[int], object] | None
                     ) -> tuple[list[PeriodicOrbit], str]:
    """From the stable cycle of the branch at its lowest hunting speed, down to the fold and along the
    unstable cycles to the Hopf point (where their amplitude vanishes)."""
    from ..evaluation.periodic import continue_orbits, shoot_orbit

    hunting = [k for k, cycle in enumerate(branch) if cycle.state == "limit cycle" and cycle.frequency_hz]
    if not hunting:
        _report(progress, config.continuation_orbits)
        return [], "no limit cycle to start from"
    orbit = None
    for start in reversed(hunting):  # the lowest speed first: nearest the fold
        loop = loop_at(branch[start].speed_m_s)
        period = 1.0 / branch[start].frequency_hz
        try:
            orbit = shoot_orbit(loop, section_state(loop, states[start], period), period)
            break
        except AnalysisError:
            continue
    if orbit is None:
        _report(progress, config.continuation_orbits)
        return [], "no orbit found by shooting"
    top = max(config.to_m_s, (linear or 0.0) * 1.05)
    orbits, reason = continue_orbits(loop, orbit, (0.5 * config.from_m_s, top), step=config.continuation_step,
                                     max_orbits=config.continuation_orbits, progress=progress)
    _report(progress, config.continuation_orbits - len(orbits) + 1)
    return orbits, reason


def _continue_from_hopf(vehicle: VehicleParameters, car: NonlinearCar, loop_at, config: HuntingConfig,
                        linear: float | None, progress: Callable[[int], object] | None
                        ) -> tuple[list[PeriodicOrbit], str]:
    """From the small cycle born at the Hopf point (the linear critical speed), along the cycles it
    grows into, down in speed."""
    from ..evaluation.periodic import continue_orbits, orbit_near_hopf

    if linear is None:
        _report(progress, config.continuation_orbits)
        return [], "no Hopf point (no linear critical speed)"
    loop = loop_at(linear)
    try:
        value, shape = hunting_mode(vehicle, car, linear, phase="section")
        orbit = orbit_near_hopf(loop, linear, shape, 2 * np.pi / value.imag)
    except AnalysisError as error:
        _report(progress, config.continuation_orbits)
        return [], f"no orbit near the Hopf point: {error}"
    orbits, reason = continue_orbits(loop, orbit, (0.5 * config.from_m_s, 1.05 * linear),
                                     step=config.continuation_step, max_orbits=config.continuation_orbits,
                                     progress=progress)
    _report(progress, config.continuation_orbits - len(orbits) + 1)
    return orbits, reason


def _ramp(loop_at, initial: np.ndarray, config: HuntingConfig) -> tuple[np.ndarray, np.ndarray, float | None]:
    """The speed falling at ``ramp_deceleration_m_s2`` from the top of the branch: the amplitude of each
    half cycle (peak |y| of the wheelsets) against the speed at its time."""
    top, bottom, rate = config.to_m_s, config.from_m_s, config.ramp_deceleration_m_s2
    start = run_loop(loop_at(top), config.settle_s, initial, config).final_state
    duration = (top - bottom) / rate

    speed = SpeedRamp(top, rate, bottom)  # max(top - rate t, bottom)
    run = run_loop(loop_at(speed), duration, start, config)
    y = np.max(np.abs(run.states[:, run.loop.car.lateral_dofs]), axis=1)
    speeds = np.array([speed(t) for t in run.time])
    # the envelope: the running maximum over each 0.1 s (a half cycle of hunting at 5 Hz)
    width = max(1, round(0.1 / OUTPUT_DT_S))
    count = y.size // width
    envelope = y[:count * width].reshape(count, width).max(axis=1)
    envelope_speed = speeds[:count * width].reshape(count, width).mean(axis=1)
    stopped = np.flatnonzero(envelope < RAMP_STOP_AMPLITUDE_M)
    stop = None
    if stopped.size and np.all(envelope[stopped[0]:] < RAMP_STOP_AMPLITUDE_M):
        stop = float(envelope_speed[stopped[0]])
    return envelope_speed, envelope, stop


def _test_speeds(config: HuntingConfig, passive_critical: float | None) -> Sequence[float]:
    """The speeds the compared controllers are switched on at (:class:`HuntingConfig`)."""
    if config.test_speeds_m_s is not None:
        return config.test_speeds_m_s
    if passive_critical is not None:
        return (1.1 * passive_critical, config.design_speed_m_s)
    return (config.design_speed_m_s,)


def _compare_one(vehicle: VehicleParameters, car: NonlinearCar, config: HuntingConfig, name: str,
                 starts: dict[float, np.ndarray]) -> list[ControllerOnTrack]:
    """Compared controller ``name`` switched on in a hunting car: at each test speed the passive car was
    first brought to its motion there (``starts``: from the hunting start, ``settle_s``), then the
    controller runs."""
    limit = config.hardware.implementation.force_limit_n
    duration = config.settle_s + config.measure_s
    entries: list[ControllerOnTrack] = []
    try:
        controller = _design(name, vehicle, config)
    except RailcarError as error:  # a design that fails is a row of the table, not the end of the study
        return [ControllerOnTrack(name, float(v), False, *([float("nan")] * 7), error=str(error)) for v in starts]
    for speed, start in starts.items():
        loop = (NonlinearLoop(car, speed) if controller is None else
                NonlinearLoop(car, speed, controller, actuator=config.hardware.actuator, force_limit_n=limit))
        run = run_loop(loop, duration, start, config)
        signals = run.signals()
        y = np.abs(signals["y_rel_track"])
        final = float(np.max(y[run.time >= run.time[-1] - config.measure_s]))
        wheel = np.abs(signals["wheel_lateral_force"])
        flange = np.any(signals["flange_force"] != 0.0, axis=1)
        applied = signals["applied_force"]
        at_limit = (np.any(np.abs(signals["commanded_force"]) >= limit, axis=1) if limit is not None
                    else np.zeros(run.time.size, bool))
        entries.append(ControllerOnTrack(
            name, speed, final < REST_AMPLITUDE_M, final, float(np.sum(flange) * OUTPUT_DT_S),
            float(wheel.max()), float(wheel.max() / car.wheel_load_n), float(np.max(np.abs(applied))),
            float(np.sqrt(np.mean(applied**2))), float(np.mean(at_limit))))
    return entries
