"""The ride of the nonlinear car on an irregular track, passive or with a controller through the hardware.

The figures of the linear ride's seeded simulation (:func:`railcar.studies.ride.simulate_ride`), on the
nonlinear car (:class:`~railcar.dynamics.nonlinear.NonlinearCar`: profile or two-cone contact, creep
saturation, flange) instead of the linear plant, and what only the nonlinear car has: the wheels'
flange contact by the contact law and the largest ``Y / Q`` against Nadal's limit.

* The run. The car starts from rest on ``track`` (its alignment under each wheelset, the wheelsets
  delayed by :func:`railcar.dynamics.wheelset_delays`), sampled at the run's step and linear between
  the samples, as the linear ride takes it (its first-order hold); no force disturbance. The passive
  car through :func:`~railcar.evaluation.nonlinear.simulate_nonlinear` (output every
  :data:`PASSIVE_OUTPUT_STEP_S`), a controller through
  :func:`~railcar.evaluation.nonlinear.simulate_nonlinear_sampled` with ``hardware``: its actuators,
  sampled at its rate, its delay, its sensor noise, its force limit. The first
  ``min(5 s, duration / 10)`` (the start from rest) are dropped, as the linear ride drops them.
* The floor's lateral acceleration at EN 12299's three points (:data:`railcar.dynamics.FLOOR_ACCELERATIONS`,
  as :func:`railcar.dynamics.build_plant` forms them): ``y_c_dd + x alpha_c_dd - h_f theta_c_dd +
  g theta_c`` at ``x = L, 0, -L``, the accelerations from the car's own rates at each stored state
  (with the applied forces). Figures: the worst point's rms and Wd-weighted rms (ISO 2631 / EN 12299
  Wd, :func:`~railcar.evaluation.comfort.weight_signal`), Sperling's Wz
  (:func:`~railcar.evaluation.comfort.sperling_wz`) and the lateral N_MV of 5 s windows.
* The wheelsets relative to the track: the worst wheelset's rms and the largest magnitude; the
  fraction of samples at which the worst wheelset is beyond ``flange_clearance_m`` (the linear
  ride's definition, :data:`~railcar.evaluation.ride.DEFAULT_FLANGE_CLEARANCE_M` by default), and the
  fraction of samples at which any wheel is in flange contact by the contact law: on real profiles a
  contact angle above 45 degrees (:data:`~railcar.dynamics.nonlinear.FLANGE_CONTACT_COS`, from the
  tabulated contact at the wheelset's displacement), on the two-cone pair the flange spring engaged
  (beyond the vehicle's ``contact.flange_clearance``).
* ``Y / Q``: ``Y`` the lateral force on a wheelset's more loaded wheel (the flange force plus half of
  the creep and gravitational forces, :attr:`~railcar.dynamics.nonlinear.WheelRailForces.wheel_lateral_force_n`),
  ``Q`` the static wheel load, half the axle load ``(M_c / 4 + M_b / 2 + M_a) g``: the model has no
  vertical dynamics and its normal loads stay static (no load transfer between the wheels is
  modelled, :mod:`railcar.dynamics.profile_contact`), so ``Q`` is the static load. The largest
  ``|Y| / Q`` of any wheel after the settling, against Nadal's flange-climbing limit
  ``(tan delta - mu) / (1 + mu tan delta)`` (Nadal; docs/references.md, section 5: 1.2 for a
  70 degree flange and mu 0.36, the defaults here; 0.8 is the usual acceptance limit,
  :data:`railcar.evaluation.guidance.NADAL_LIMIT`).
* A controller's rms applied force (the worst actuator) and the fraction of samples at which a
  commanded force reached the implementation's force limit.

A run that fails (the integrator stops, a state becomes infinite) or leaves the track (a wheelset
:data:`~railcar.controllers.sampled.WHEELSET_DIVERGENCE_M` off it) is a :class:`NonlinearRideFailure`
saying so, not an exception; an argument that cannot be used raises a
:class:`~railcar.errors.RailcarError` naming it.
"""

from __future__ import annotations

import math
import time as clock
from dataclasses import dataclass, field, fields
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..controllers import Controller, PassiveController, sampled_loop
from ..controllers.base import check_controller
from ..controllers.sampled import WHEELSET_DIVERGENCE_M
from ..dynamics import FLOOR_ACCELERATIONS, wheelset_delays
from ..dynamics.assembly import DOF_INDEX, N_DOF, check_vehicle
from ..dynamics.nonlinear import FLANGE_CONTACT_COS, NonlinearCar
from ..errors import RailcarError, SimulationError
from ..lti import time_grid
from ..units import as_instance, as_positive, as_speed, shown
from ..vehicle import VehicleParameters
from .comfort import floor_comfort, settling_samples
from .hardware import DEFAULT_HARDWARE, Hardware
from .metrics import fraction_at_limit, rms
from .nonlinear import DEFAULT_RTOL, NonlinearLoop, NonlinearRun, simulate_nonlinear, simulate_nonlinear_sampled
from .ride import DEFAULT_FLANGE_CLEARANCE_M

__all__ = [
    "DEFAULT_DURATION_S",
    "NADAL_FLANGE_ANGLE_DEG",
    "NADAL_FRICTION",
    "PASSIVE_OUTPUT_STEP_S",
    "NonlinearRide",
    "NonlinearRideFailure",
    "TrackAlignment",
    "floor_accelerations",
    "nadal_limit",
    "nonlinear_ride",
]

#: The ride's default length, s: after the 2 s of settling, three of EN 12299's 5 s windows.
DEFAULT_DURATION_S = 20.0
#: The passive car's output step, s: the linear ride's (``PASSIVE_SIMULATION_STEP_S`` of
#: :mod:`railcar.studies.ride`), so that the two are weighted and counted on the same samples.
PASSIVE_OUTPUT_STEP_S = 1.0e-3
#: Nadal's flange angle (degrees) and flange friction coefficient: docs/references.md, section 5
#: (a 70 degree flange, mu 0.36, which give the 1.2 quoted there).
NADAL_FLANGE_ANGLE_DEG = 70.0
NADAL_FRICTION = 0.36


@runtime_checkable
class TrackAlignment(Protocol):
    """A track to ride on: :class:`~railcar.excitation.track.TrackIrregularity`,
    :class:`~railcar.excitation.track.MeasuredTrack` or anything with their ``wheelset_signals``."""

    def wheelset_signals(self, time_s: np.ndarray, speed_m_s: float, delays_s: list[float]) -> np.ndarray:
        """The alignment under each wheelset at ``time_s`` (``(N, 4)``, m)."""


def nadal_limit(flange_angle_deg: float = NADAL_FLANGE_ANGLE_DEG, friction: float = NADAL_FRICTION) -> float:
    """Nadal's limit ``Y / Q = (tan delta - mu) / (1 + mu tan delta)`` of a flange at ``flange_angle_deg``
    (strictly between 0 and 90) with flange friction ``friction`` (non-negative): docs/references.md,
    section 5 (1.2 at 70 degrees and 0.36). Raises :class:`~railcar.errors.SimulationError` naming a
    bad value."""
    angle = as_positive("Nadal flange angle", flange_angle_deg, "deg", SimulationError)
    if not angle < 90.0:
        raise SimulationError(f"the Nadal flange angle must be below 90 deg, got {angle!r} deg")
    if not (isinstance(friction, int | float) and math.isfinite(friction) and friction >= 0.0):
        raise SimulationError(f"the Nadal flange friction coefficient must be finite and non-negative, "
                              f"got {shown(friction)}")
    slope = math.tan(math.radians(angle))
    return (slope - friction) / (1.0 + friction * slope)


@dataclass(frozen=True)
class NonlinearRide:
    """The figures of one nonlinear ride (module docstring), SI units, after the settling.

    ``car_lateral_acc_rms_m_s2`` and ``car_lateral_acc_weighted_rms_m_s2`` (Wd), ``wz_lateral`` and
    ``n_mv`` (``None`` when less than a 5 s window is left): the worst floor point's.
    ``wheelset_track_relative_rms_m`` and ``_max_m``: the worst wheelset's. ``flange_contact_fraction``:
    the worst wheelset's share of samples beyond ``flange_clearance_m`` (the linear ride's figure);
    ``wheel_flange_contact_fraction``: the share of samples at which any wheel is in flange contact by
    the contact law (``wheel_flange_contact_rule`` says which). ``max_y_over_q``: the largest
    ``|Y| / Q`` of any wheel, ``Q`` = ``wheel_load_n`` (``wheel_load_kind``: the static load), against
    ``nadal_limit`` (of ``nadal_flange_angle_deg`` and ``nadal_friction``). ``min_creep_saturation``:
    the smallest Shen-Hedrick-Elkins factor (1: Kalker's linear force). ``control_force_rms_n``: the
    worst actuator's rms applied force (0 for the passive car); ``force_limit_fraction``: the share of
    samples at which a commanded force reached the limit (a controller with a limit only);
    ``sampled_stable``: whether the linear sampled loop is stable (``None`` for the passive car).
    ``run_time_s``: the wall-clock time of the simulation and of the signals the figures are formed
    from (the wheel-rail forces and floor accelerations at each sample); ``simulation_time_s`` the
    simulation's alone; ``rhs_evaluations`` its evaluations of the car's rates. ``run``: the
    simulation, when asked for (``keep_run``).

    Parameters
    ----------
    controller : str
        The controller's name (``"passive"`` for the passive car).
    speed_m_s : float
        The speed, m/s.
    duration_s : float
        The ride's duration, s.
    time_step_s : float
        The step of the samples the figures are formed on, s (the passive output step or the
        implementation's sample period).
    settling_s : float
        The start dropped before the figures, s.
    car_lateral_acc_rms_m_s2 : float
        The worst floor point's rms lateral acceleration, m/s^2.
    car_lateral_acc_weighted_rms_m_s2 : float
        The worst floor point's Wd-weighted rms lateral acceleration, m/s^2.
    wz_lateral : float
        The worst floor point's Sperling ride index ``Wz``, dimensionless.
    n_mv : float or None
        The worst floor point's lateral EN 12299 mean comfort, dimensionless; ``None`` when less
        than a 5 s window is left.
    wheelset_track_relative_rms_m : float
        The worst wheelset's rms displacement relative to the track, m.
    wheelset_track_relative_max_m : float
        The largest magnitude of any wheelset's displacement relative to the track, m.
    flange_clearance_m : float
        The clearance of ``flange_contact_fraction``, m.
    flange_contact_fraction : float
        The worst wheelset's share of samples beyond ``flange_clearance_m``, dimensionless.
    wheel_flange_contact_fraction : float
        The share of samples at which any wheel is in flange contact by the contact law,
        dimensionless.
    wheel_flange_contact_rule : str
        The rule of ``wheel_flange_contact_fraction``, in words.
    max_y_over_q : float
        The largest ``|Y| / Q`` of any wheel, dimensionless.
    wheel_load_n : float
        ``Q``, the static wheel load, N.
    wheel_load_kind : str
        What ``Q`` is, in words (the static load).
    nadal_limit : float
        Nadal's limit of ``Y / Q``, dimensionless (:func:`~railcar.evaluation.nonlinear_ride.nadal_limit`).
    nadal_flange_angle_deg : float
        The flange angle of ``nadal_limit``, degrees.
    nadal_friction : float
        The flange friction coefficient of ``nadal_limit``, dimensionless.
    min_creep_saturation : float
        The smallest creep saturation factor, dimensionless (1: Kalker's linear force).
    control_force_rms_n : float
        The worst actuator's rms applied force, N (0 for the passive car).
    force_limit_fraction : float or None
        The share of samples at which a commanded force reached the limit, dimensionless; ``None``
        for the passive car or without a limit.
    sampled_stable : bool or None
        Whether the linear sampled loop is stable; ``None`` for the passive car.
    run_time_s : float
        The wall-clock time of the simulation and of the signals the figures are formed from, s.
    simulation_time_s : float
        The wall-clock time of the simulation alone, s.
    rhs_evaluations : int
        The simulation's evaluations of the car's rates (dimensionless count).
    run : NonlinearRun or None, optional
        The simulation with ``keep_run``; ``None`` (default) otherwise (not compared).
    """

    controller: str
    speed_m_s: float
    duration_s: float
    time_step_s: float
    settling_s: float
    car_lateral_acc_rms_m_s2: float
    car_lateral_acc_weighted_rms_m_s2: float
    wz_lateral: float
    n_mv: float | None
    wheelset_track_relative_rms_m: float
    wheelset_track_relative_max_m: float
    flange_clearance_m: float
    flange_contact_fraction: float
    wheel_flange_contact_fraction: float
    wheel_flange_contact_rule: str
    max_y_over_q: float
    wheel_load_n: float
    wheel_load_kind: str
    nadal_limit: float
    nadal_flange_angle_deg: float
    nadal_friction: float
    min_creep_saturation: float
    control_force_rms_n: float
    force_limit_fraction: float | None
    sampled_stable: bool | None
    run_time_s: float
    simulation_time_s: float
    rhs_evaluations: int
    run: NonlinearRun | None = field(default=None, repr=False, compare=False)

    @property
    def ok(self) -> bool:
        """A ride that ran (a :class:`NonlinearRideFailure` is not)."""
        return True

    @property
    def y_over_q_ratio(self) -> float:
        """``max_y_over_q`` over Nadal's limit (above 1: beyond it)."""
        return self.max_y_over_q / self.nadal_limit

    def to_dict(self) -> dict[str, Any]:
        """The figures by name, in the order above (without the run)."""
        return {item.name: getattr(self, item.name) for item in fields(self) if item.name != "run"}


@dataclass(frozen=True)
class NonlinearRideFailure:
    """A nonlinear ride that failed or left the track: why (``error``), and how long it ran.

    Parameters
    ----------
    controller : str
        The controller's name (``"passive"`` for the passive car).
    speed_m_s : float
        The speed, m/s.
    error : str
        Why the ride failed: the integrator's or the simulation's message, or where a wheelset left
        the track.
    run_time_s : float
        The wall-clock time until it failed, s.
    """

    controller: str
    speed_m_s: float
    error: str
    run_time_s: float

    @property
    def ok(self) -> bool:
        """False: the ride did not run to the end (a :class:`NonlinearRide` is ``True``)."""
        return False

    def to_dict(self) -> dict[str, Any]:
        return {"controller": self.controller, "speed_m_s": self.speed_m_s, "error": self.error,
                "run_time_s": self.run_time_s}


class _SampledTrack:
    """``track(t)`` of the loop: the alignment ``values`` (``N x 4``) sampled every ``step`` s from 0,
    linear between the samples (the linear ride's first-order hold), the end intervals' lines beyond
    the ends (the integrators stay within the run; evaluated some ten times a sample, so plain)."""

    def __init__(self, step: float, values: np.ndarray) -> None:
        self.rate, self.values, self.last = 1.0 / step, values, values.shape[0] - 2
        self.slopes = np.diff(values, axis=0)

    def __call__(self, t: float) -> np.ndarray:
        position = t * self.rate
        k = int(position)
        if k < 0:
            k = 0
        elif k > self.last:
            k = self.last
        return self.values[k] + (position - k) * self.slopes[k]


def floor_accelerations(run: NonlinearRun) -> dict[str, np.ndarray]:
    """The floor's lateral acceleration at the three points of :data:`~railcar.dynamics.FLOOR_ACCELERATIONS`
    at each sample of ``run`` (m/s^2): ``y_c_dd + x alpha_c_dd - h_f theta_c_dd + g theta_c`` at
    ``x = L, 0, -L`` (the linear plant's rows, :func:`railcar.dynamics.build_plant`), with the
    accelerations of the car's rates at the stored state, track and applied forces."""
    loop, car = run.loop, run.loop.car
    vehicle = car.vehicle
    n_car = car.n_states
    rows = [DOF_INDEX[name] for name in ("y_c", "alpha_c", "theta_c")]
    accelerations = np.empty((run.time.size, 3))
    for k, (t, z) in enumerate(zip(run.time, run.states, strict=True)):
        track = loop._track(t)
        rates = car.rates(z[:n_car], loop.speed(t), None, track)[N_DOF:2 * N_DOF]
        if loop.controller is not None:  # the force each actuator applies (a sampled run stores it)
            force = run.applied[k] if run.applied is not None else loop.applied_force(t, z)
            rates = rates + loop.force_input @ force
        accelerations[k] = rates[rows]
    y_dd, alpha_dd, theta_dd = accelerations.T
    roll = run.states[:, DOF_INDEX["theta_c"]]
    return {name: y_dd + x * alpha_dd - vehicle.h_f * theta_dd + vehicle.g * roll
            for name, x in zip(FLOOR_ACCELERATIONS, (vehicle.L, 0.0, -vehicle.L), strict=True)}


def _wheel_flange_contact(car: NonlinearCar, relative: np.ndarray) -> tuple[np.ndarray, str]:
    """Whether any wheel is in flange contact at each sample (``relative``: time x 4 wheelset
    displacements from the track, m), and the rule used (module docstring)."""
    profile = car.profile
    if profile is None:
        clearance = car.contact.flange_clearance
        return (np.any(np.abs(relative) > clearance, axis=1),
                f"two-cone flange spring engaged: |y - y_t| > {clearance * 1e3:g} mm")
    grid = profile.lateral_m
    flanging = np.zeros(relative.shape, dtype=bool)
    for cosines in (profile.cos_left, profile.cos_right):
        flanging |= np.abs(np.interp(relative, grid, cosines)) < FLANGE_CONTACT_COS
    flanging |= np.abs(relative) > min(car.contact.flange_clearance, float(np.max(np.abs(grid))))
    return (np.any(flanging, axis=1),
            f"contact angle above {math.degrees(math.acos(FLANGE_CONTACT_COS)):g} deg on the "
            f"{car.contact.wheel_profile} / {car.contact.rail_profile} profiles")


def _controller_name(controller: Controller | None) -> str:
    return "passive" if controller is None else str(getattr(controller, "name", type(controller).__name__))


def nonlinear_ride(controller: Controller | None, vehicle: VehicleParameters, speed_m_s: float,
                   track: TrackAlignment, hardware: Hardware = DEFAULT_HARDWARE,
                   duration_s: float = DEFAULT_DURATION_S, flange_clearance_m: float = DEFAULT_FLANGE_CLEARANCE_M,
                   *, nadal_flange_angle_deg: float = NADAL_FLANGE_ANGLE_DEG, nadal_friction: float = NADAL_FRICTION,
                   rtol: float = DEFAULT_RTOL, keep_run: bool = False) -> NonlinearRide | NonlinearRideFailure:
    """``controller`` ridden on the nonlinear car of ``vehicle`` on ``track`` through ``hardware``.

    ``controller`` (``None`` or a :class:`~railcar.controllers.PassiveController`: the passive car)
    ridden on the nonlinear car of ``vehicle`` at ``speed_m_s`` (m/s) on ``track`` for ``duration_s``
    through ``hardware`` (module docstring). The controller runs as ``hardware.implementation`` says, on
    ``hardware.actuator``; it reads the sensors of the plant it was designed for. ``rtol``: the
    integrators' relative tolerance (their absolute ones scale with it,
    :data:`~railcar.evaluation.nonlinear.ABSOLUTE_TOLERANCES`); ``keep_run``: keep the simulation in the
    result (:attr:`NonlinearRide.run`, some megabytes).

    Parameters
    ----------
    controller : Controller or None
        The controller (:class:`~railcar.controllers.Controller`); ``None`` or a ``PassiveController``:
        the passive car.
    vehicle : VehicleParameters
        The vehicle, with its contact parameters.
    speed_m_s : float
        The speed, m/s; finite and positive.
    track : TrackAlignment
        The track (:class:`~railcar.excitation.track.TrackIrregularity`,
        :class:`~railcar.excitation.track.MeasuredTrack` or anything with their ``wheelset_signals``).
    hardware : Hardware, optional
        The actuators and the digital implementation of a controller; default :data:`DEFAULT_HARDWARE`
        (not used by the passive car).
    duration_s : float, optional
        The ride's duration, s, at least three steps; default :data:`DEFAULT_DURATION_S` (20 s).
    flange_clearance_m : float, optional
        The clearance of the linear ride's flange contact figure, m, positive; default
        :data:`~railcar.evaluation.ride.DEFAULT_FLANGE_CLEARANCE_M`.
    nadal_flange_angle_deg : float, optional
        Keyword only. The flange angle of Nadal's limit, degrees, strictly between 0 and 90; default
        :data:`NADAL_FLANGE_ANGLE_DEG` (70).
    nadal_friction : float, optional
        Keyword only. The flange friction coefficient of Nadal's limit, dimensionless, 0 or more;
        default :data:`NADAL_FRICTION` (0.36).
    rtol : float, optional
        Keyword only. The integrators' relative tolerance, dimensionless, positive; default
        :data:`~railcar.evaluation.nonlinear.DEFAULT_RTOL` (1e-6).
    keep_run : bool, optional
        Keyword only. Whether to keep the simulation in the result; default False.

    Returns
    -------
    NonlinearRide or NonlinearRideFailure
        The ride's figures (SI units), or a :class:`NonlinearRideFailure` for a run that failed or
        left the track.

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    SpeedError
        If ``speed_m_s`` is not a finite positive number.
    SimulationError
        If any other argument cannot be used: ``track`` without ``wheelset_signals`` or giving other
        than one finite row of four alignments a sample, ``hardware`` not a :class:`Hardware`, a
        duration, clearance, Nadal angle or friction or ``rtol`` out of range, ``controller`` not a
        controller or not designed for a railcar plant.
    DigitalImplementationError
        If the controller cannot be sampled as ``hardware.implementation`` says (checked by
        :func:`~railcar.controllers.sampled_loop` before the run).
    """
    vehicle = check_vehicle(vehicle)
    speed = as_speed(speed_m_s)
    if not isinstance(track, TrackAlignment):
        raise SimulationError(f"track must be a TrackIrregularity or MeasuredTrack (anything with "
                              f"wheelset_signals(time_s, speed_m_s, delays_s)), got {shown(track)}")
    as_instance("hardware", hardware, Hardware, "a railcar.evaluation.Hardware", SimulationError)
    duration = as_positive("nonlinear ride duration", duration_s, "s", SimulationError)
    clearance = as_positive("flange clearance", flange_clearance_m, "m", SimulationError)
    limit_y_over_q = nadal_limit(nadal_flange_angle_deg, nadal_friction)
    rtol = as_positive("integrator relative tolerance", rtol, "", SimulationError)
    if controller is not None and isinstance(controller, PassiveController):
        controller = None
    if controller is not None:
        check_controller(controller, SimulationError)
    implementation = hardware.implementation
    dt = PASSIVE_OUTPUT_STEP_S if controller is None else implementation.sample_time
    grid = time_grid(duration, dt, SimulationError)
    if grid.size < 3:
        raise SimulationError(f"the nonlinear ride duration {duration!r} s is shorter than three steps of {dt:g} s")
    delays = list(wheelset_delays(vehicle, speed).values())
    alignment = np.asarray(track.wheelset_signals(grid, speed, delays), dtype=float)
    if alignment.shape != (grid.size, len(delays)) or not np.all(np.isfinite(alignment)):
        raise SimulationError(f"track.wheelset_signals must give {grid.size} finite rows of {len(delays)} "
                              f"alignments (m), got shape {alignment.shape}")
    car = NonlinearCar(vehicle)
    loop = NonlinearLoop(car, speed, controller, actuator=hardware.actuator if controller is not None else None,
                         track=_SampledTrack(dt, alignment))
    name = _controller_name(controller)
    sampled_stable = None if controller is None else bool(sampled_loop(controller, implementation, loop.plant).stable)
    started = clock.perf_counter()
    try:
        if controller is None:
            run = simulate_nonlinear(loop, float(grid[-1]), output_dt_s=dt, rtol=rtol)
        else:
            run = simulate_nonlinear_sampled(loop, implementation, duration, rtol=rtol)
        simulation_time = clock.perf_counter() - started
        signals = run.signals()
        floor = floor_accelerations(run)
    except (RailcarError, FloatingPointError, np.linalg.LinAlgError) as error:
        return NonlinearRideFailure(name, speed, f"the nonlinear ride failed: {error}", clock.perf_counter() - started)
    run_time = clock.perf_counter() - started
    relative = signals["y_rel_track"]
    worst = float(np.max(np.abs(relative)))
    if not math.isfinite(worst) or worst > WHEELSET_DIVERGENCE_M:
        index = int(np.argmax(~np.isfinite(relative).all(axis=1) | (np.abs(relative) > WHEELSET_DIVERGENCE_M).any(
            axis=1)))
        return NonlinearRideFailure(name, speed, f"the nonlinear ride left the track: a wheelset more than "
                                    f"{WHEELSET_DIVERGENCE_M * 1e3:g} mm off it at t = {run.time[index]:.4g} s",
                                    run_time)
    return _figures(name, run, signals, floor, speed, duration, dt, clearance, limit_y_over_q,
                    nadal_flange_angle_deg, nadal_friction, implementation.force_limit_n if controller else None,
                    sampled_stable, run_time, simulation_time, keep_run)


def _figures(name: str, run: NonlinearRun, signals: dict[str, np.ndarray], floor: dict[str, np.ndarray],
             speed: float, duration: float, dt: float, clearance: float, limit_y_over_q: float, angle: float,
             friction: float, force_limit: float | None, sampled_stable: bool | None, run_time: float,
             simulation_time: float, keep_run: bool) -> NonlinearRide:
    """The figures of the module docstring from a run that stayed on the track."""
    car = run.loop.car
    settle = settling_samples(duration, dt)
    comfort = floor_comfort({n: x[settle:] for n, x in floor.items()}, dt)
    relative = signals["y_rel_track"][settle:]
    contact, rule = _wheel_flange_contact(car, relative)
    wheel_load = car.wheel_load_n
    controlled = run.loop.controller is not None
    at_limit = None
    if controlled and force_limit is not None and run.commanded is not None:
        at_limit = fraction_at_limit(run.commanded[settle:], force_limit)
    return NonlinearRide(
        controller=name, speed_m_s=speed, duration_s=duration, time_step_s=dt, settling_s=settle * dt,
        car_lateral_acc_rms_m_s2=comfort.acceleration_rms_m_s2,
        car_lateral_acc_weighted_rms_m_s2=comfort.weighted_rms_m_s2, wz_lateral=comfort.wz_lateral,
        n_mv=comfort.n_mv,
        wheelset_track_relative_rms_m=max(rms(relative[:, j]) for j in range(relative.shape[1])),
        wheelset_track_relative_max_m=float(np.max(np.abs(relative))),
        flange_clearance_m=clearance,
        flange_contact_fraction=float(np.max(np.mean(np.abs(relative) > clearance, axis=0))),
        wheel_flange_contact_fraction=float(np.mean(contact)), wheel_flange_contact_rule=rule,
        max_y_over_q=float(np.max(np.abs(signals["wheel_lateral_force"][settle:])) / wheel_load),
        wheel_load_n=wheel_load, wheel_load_kind="static wheel load (half the axle load; no vertical dynamics)",
        nadal_limit=limit_y_over_q, nadal_flange_angle_deg=float(angle), nadal_friction=float(friction),
        min_creep_saturation=float(np.min(signals["saturation"][settle:])),
        control_force_rms_n=(max(rms(signals["applied_force"][settle:, j]) for j in range(4)) if controlled else 0.0),
        force_limit_fraction=at_limit, sampled_stable=sampled_stable, run_time_s=run_time,
        simulation_time_s=simulation_time, rhs_evaluations=int(run.rhs_evaluations), run=run if keep_run else None)
