"""Every controller on the same real hardware, side by side (``railcar compare``).

For each sensor layout, each controller is designed (the paper's sliding-manifold design on the
ideal plant, as the paper does; the constrained sliding-manifold design, LQG and H-infinity on the
plant with its actuators, whose models they use; skyhook and the passive car need none) and judged
on the plant with the actuators by :func:`railcar.evaluation.practical_figures`: the sampled loop,
the noise-induced force, the margins of the loop as built, the minimum sample rate and the paper's
disturbance with everything present. A sampled loop is stable when its slowest mode decays at
``min_decay_rate_per_s`` or faster (default :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S`);
one that decays more slowly is "too slow". Trade-off curves: displacement against noise-induced
force (the constrained sliding-manifold search's candidates) and against sample rate (every
controller, the continuous loop with the implementation's delay plus half a sample, where the
sampled loop is stable).

And every case rides a track (``track``, default ERRI low) at the same speed: the seeded simulation
through the hardware of :func:`railcar.studies.ride.simulate_ride` (sampled, delayed, noisy,
force-limited) for ``track_duration_s``, whose Wd-weighted floor acceleration gives the Wd
improvement in dB over the passive car in the same seeded run (the passive car always rides, as the
reference, listed or not), with the rms force and the fraction of time at the force limit. The
methods that can be designed for a track are designed for ``design_track`` (default ``ridden``:
the track ridden; ``paper``: the paper's force disturbance), and are judged as so designed on the
paper's disturbance too. :data:`LIMIT_IGNORING_FIGURES` names the figures computed without the force
limit (from the linear loop, continuous or sampled).

And every case rides the same track (the same samples: :class:`SynthesisedTrack` synthesises it once
for the study) on the nonlinear car (:func:`railcar.evaluation.nonlinear_ride.nonlinear_ride`: the
contact law, creep saturation and flange, through the same hardware) for ``nonlinear_duration_s``
(unless ``nonlinear`` is off): the Wd improvement in dB over the passive car on the nonlinear car in
the same run (the passive car always rides, as the reference, listed or not), Wz, the flange contact
by the contact law, the largest ``Y / Q`` against Nadal's limit, the rms force, the fraction of time
at the limit and the run's wall-clock time; a run that fails or leaves the track is a
:class:`~railcar.evaluation.nonlinear_ride.NonlinearRideFailure` saying why. The cases whose sampled
loop is not stable do not ride, by the rule of the linear ride.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..controllers import CONTROLLERS, Controller, case_labels, controller_case, sampled_loop
from ..controllers.base import MIN_DECAY_RATE_PER_S
from ..controllers.sampled import STABLE
from ..controllers.sliding_manifold import disturbance_rms_ratios
from ..dynamics import PAPER_SPEED_M_S, build_plant
from ..errors import ExperimentError, RailcarError
from ..evaluation import DEFAULT_HARDWARE, Hardware, PracticalFigures, practical_figures
from ..evaluation.hardware import LoopPerformance
from ..evaluation.nonlinear_ride import NonlinearRide, NonlinearRideFailure, TrackAlignment, nonlinear_ride
from ..excitation.track import DEFAULT_TRACK
from ..lti import time_grid
from ..units import as_non_negative, as_positive, as_speed, m_s_to_kmh
from ..vehicle import VehicleParameters
from .designs import DESIGN_FOR_RIDDEN, design_case, evaluation_plant, track_designed
from .ride import (
    RideConfig,
    RideSimulation,
    SimulationFailure,
    design_track_of,
    designed_for,
    ride_track,
    simulate_ride,
    track_source,
    wd_improvement_db,
)

__all__ = ["COMPARED", "DEFAULT_NONLINEAR_DURATION_S", "LIMIT_IGNORING_FIGURES", "TRACK_RIDE_FIGURES",
           "ComparisonConfig", "ComparisonEntry", "ComparisonResult", "SynthesisedTrack", "compare_controllers",
           "comparison_steps"]

#: The cases ``railcar compare`` runs by default: every registered method on the paper's two layouts.
COMPARED = case_labels(tuple(CONTROLLERS), ("wheelset", "bogie"))
#: Sample rates of the trade-off against sample rate, Hz.
TRADE_OFF_RATES_HZ = (250.0, 500.0, 1000.0, 2000.0, 5000.0, 10000.0, 20000.0)

#: The figures of the performance run in a row (every figure of :class:`~railcar.evaluation.hardware.LoopPerformance`).
PERFORMANCE_FIGURES = tuple(f.name for f in dataclasses.fields(LoopPerformance))
#: The figures of the ride on the track in a row (``track_ride``): the seeded simulation's
#: (:class:`~railcar.studies.ride.RideSimulation`), the Wd improvement over the passive car and why
#: there is no ride (``note``).
TRACK_RIDE_FIGURES = (*(f.name for f in dataclasses.fields(RideSimulation)), "wd_improvement_db", "note")
#: The figures of a row computed without the force limit: those of the linear loop, the sampled one
#: unsaturated (its verdict, spectral radius, slowest mode, margins, minimum sample rate and the
#: noise-induced force) and the continuous one (its stability and delay margin, the trade-off against
#: sample rate). The paper's disturbance run and the ride on the track have the limit.
LIMIT_IGNORING_FIGURES = ("stable", "sampled_verdict", "sampled_decay_rate_per_s", "slowest_time_constant_s",
                          "continuous_stable", "spectral_radius", "noise_force_rms_n", "delay_margin_s",
                          "delay_margin_samples", "delay_margin_whole_samples", "continuous_delay_margin_s",
                          "disk_margin", "disk_phase_margin_deg", "loop_at_a_time", "min_sample_rate_hz",
                          "rate_trade_off", "nonlinear_ride.sampled_stable")
#: The nonlinear ride's default length, s: after its 1 s of settling, one of EN 12299's 5 s windows
#: (N_MV) and more. Its wall-clock cost, measured on this project's two loaded cores: about its
#: simulated time with the nonlinear car in Python, 3.3 to 6.1 s for 10 s (passive, LQG, skyhook) with
#: the compiled car; so 1 to 2 minutes on the 11 default cases and their passive reference. The
#: nonlinear ride's own default (20 s, three windows) would double that.
DEFAULT_NONLINEAR_DURATION_S = 10.0

Progress = Callable[[int], object]


@dataclass(frozen=True)
class ComparisonConfig:
    """What to compare, on which hardware, at which speed (m/s): ``controllers`` are cases
    (:func:`railcar.controllers.case_labels`; a bare method on its first layout); a sampled loop is
    stable when its slowest mode decays at ``min_decay_rate_per_s`` (1/s) or faster.

    Parameters
    ----------
    speed_m_s : float, optional
        The speed of every design and ride, m/s (finite, positive). Default
        ``PAPER_SPEED_M_S`` (300 km/h).
    controllers : tuple of str, optional
        The cases, as :func:`railcar.controllers.case_labels` takes them (``"lqg@bogie"``,
        ``"passive"``, or a bare method). Default :data:`COMPARED`: every registered method on the
        wheelset and bogie layouts.
    hardware : Hardware, optional
        The actuators and digital implementation every case is judged on
        (:class:`~railcar.evaluation.hardware.Hardware`). Default ``DEFAULT_HARDWARE`` of
        :mod:`railcar.evaluation`.
    duration_s : float, optional
        The length of the run on the paper's disturbance, s (positive). Default 10 s.
    seed : int, optional
        The seed of that run's disturbance and of the track's synthesis (the sensor noise has the
        hardware's own seed). Default 0.
    target_peak_displacement_m : float, optional
        The passive car's peak front wheelset displacement the paper's disturbance is scaled to, m.
        Default 5 mm.
    min_decay_rate_per_s : float, optional
        The slowest decay rate of a stable sampled loop, 1/s (non-negative). Default
        :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S`.
    track : str, optional
        The track every case rides: a spectrum's name or a CSV file
        (:func:`railcar.studies.ride.track_source`). Default ``DEFAULT_TRACK`` (``"erri-low"``).
    track_duration_s : float, optional
        The length of the ride on the track, s (positive). Default 60 s.
    design_track : str, optional
        What the methods that can be designed for a track are designed for: ``"ridden"`` (the
        ``track``), ``"paper"`` (the paper's force disturbance) or a track's name or file. Default
        ``"ridden"``.
    nonlinear : bool, optional
        Whether every case also rides the track on the nonlinear car. Default ``True``.
    nonlinear_duration_s : float, optional
        The length of the nonlinear ride, s (positive). Default
        :data:`DEFAULT_NONLINEAR_DURATION_S` (10 s).

    Raises
    ------
    railcar.errors.SpeedError
        A speed that is not a finite positive number.
    railcar.errors.ControllerSelectionError
        An unknown case.
    railcar.errors.ExperimentError
        A duration that is not positive, a negative decay rate, a ``nonlinear`` that is not a
        bool, a ``track`` that is not a string, a track file that cannot be read or has neither
        known header, or a ``design_track`` that is not a string.
    railcar.errors.DisturbanceError
        An unknown track or design track name, or a track file whose rows are refused.
    """

    speed_m_s: float = PAPER_SPEED_M_S
    controllers: tuple[str, ...] = COMPARED
    hardware: Hardware = DEFAULT_HARDWARE
    duration_s: float = 10.0
    seed: int = 0
    target_peak_displacement_m: float = 5.0e-3
    min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S
    #: the track every case rides (a name or file, :func:`railcar.studies.ride.track_source`) and for how long, s
    track: str = DEFAULT_TRACK
    track_duration_s: float = 60.0
    #: what the methods that can be designed for a track are designed for: ``ridden`` (``track``),
    #: ``paper`` (the paper's force disturbance) or a track's name or file
    design_track: str = DESIGN_FOR_RIDDEN
    #: whether every case also rides the track on the nonlinear car, and for how long, s
    nonlinear: bool = True
    nonlinear_duration_s: float = DEFAULT_NONLINEAR_DURATION_S

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_m_s", as_speed(self.speed_m_s))
        object.__setattr__(self, "min_decay_rate_per_s", as_non_negative(
            "minimum decay rate", self.min_decay_rate_per_s, "1/s", ExperimentError))
        object.__setattr__(self, "duration_s", as_positive("duration", self.duration_s, "s", ExperimentError))
        object.__setattr__(self, "controllers", case_labels(self.controllers))
        object.__setattr__(self, "track_duration_s", as_positive("track duration", self.track_duration_s, "s",
                                                                 ExperimentError))
        if not isinstance(self.nonlinear, bool):
            raise ExperimentError(f"nonlinear must be True or False, got {self.nonlinear!r}")
        object.__setattr__(self, "nonlinear_duration_s", as_positive(
            "nonlinear ride duration", self.nonlinear_duration_s, "s", ExperimentError))
        track_source(self.track)  # an unknown track or a bad file is refused here, and so is the design track:
        _ = self.ride

    @property
    def ride(self) -> RideConfig:
        """The ride on the track as :func:`railcar.studies.ride.simulate_ride` takes it."""
        return RideConfig(track=self.track, speeds_m_s=(self.speed_m_s,), controllers=self.controllers,
                          hardware=self.hardware, duration_s=self.track_duration_s, seed=self.seed,
                          design_track=self.design_track)


@dataclass(frozen=True)
class ComparisonEntry:
    """One case (a controller on one layout): its figures, or why it could not be designed."""

    case: str
    controller_name: str
    layout: str
    controller: Controller | None = field(repr=False)
    figures: PracticalFigures | None = field(repr=False)
    rate_trade_off: list[dict[str, Any]] = field(default_factory=list, repr=False)
    error: str | None = None
    #: what it was designed for (:func:`railcar.studies.ride.designed_for`)
    designed_for: str | None = None
    #: its ride on the track (:data:`TRACK_RIDE_FIGURES`)
    track_ride: dict[str, Any] = field(default_factory=dict)
    #: its ride on the track on the nonlinear car (``None``: not ridden, ``ComparisonConfig.nonlinear``
    #: off), and its Wd improvement over the passive car's on the nonlinear car in the same run, dB
    nonlinear_ride: NonlinearRide | NonlinearRideFailure | None = field(default=None, repr=False)
    nonlinear_wd_improvement_db: float | None = None

    def to_dict(self) -> dict[str, Any]:
        base = {"case": self.case, "controller": self.controller_name, "layout": self.layout,
                "designed_for": self.designed_for}
        if self.figures is None:
            return base | {"stable": False, "designed": False, "error": self.error}
        f = self.figures
        performance = f.performance
        return base | {
            "designed": True,
            "stable": f.sampled_stable,
            "sampled_verdict": f.sampled_verdict,
            "sampled_decay_rate_per_s": f.sampled_decay_rate_per_s,
            "slowest_time_constant_s": f.slowest_time_constant_s,
            "min_decay_rate_per_s": f.min_decay_rate_per_s,
            "continuous_stable": f.continuous_stable,
            "spectral_radius": f.spectral_radius,
        } | {name: getattr(performance, name) if performance is not None else None for name in PERFORMANCE_FIGURES} | {
            "noise_force_rms_n": f.noise_force_rms_n,
            "high_frequency_gain_si": f.high_frequency_gain,
            "delay_margin_s": f.delay_margin_s,
            "delay_margin_samples": f.delay_margin_samples,
            "delay_margin_whole_samples": f.delay_margin_whole_samples,
            "continuous_delay_margin_s": f.continuous_delay_margin_s,
            "disk_margin": f.disk_margin,
            "disk_phase_margin_deg": f.disk_phase_margin_deg,
            "loop_at_a_time": f.loop_at_a_time,
            "min_sample_rate_hz": f.min_sample_rate_hz,
            "controller_order": self.controller.realization.order if self.controller is not None else None,
            "note": f.note,
            "rate_trade_off": self.rate_trade_off,
            "track_ride": self.track_ride,
            "nonlinear_ride": _nonlinear_dict(self.nonlinear_ride, self.nonlinear_wd_improvement_db),
        }


def _nonlinear_dict(ride: NonlinearRide | NonlinearRideFailure | None, wd_improvement_db: float | None = None
                    ) -> dict[str, Any] | None:
    """A nonlinear ride in the JSON: its figures (or why it failed, ``ok`` false), its Wd improvement
    over the passive car on the nonlinear car in dB and whether its ``Y / Q`` is beyond Nadal's limit."""
    if ride is None:
        return None
    if isinstance(ride, NonlinearRideFailure):
        return {"ok": False} | ride.to_dict()
    return {"ok": True} | ride.to_dict() | {"wd_improvement_db": wd_improvement_db,
                                           "beyond_nadal_limit": ride.max_y_over_q > ride.nadal_limit}


@dataclass(frozen=True)
class ComparisonResult:
    """Every case of a comparison judged on the hardware, its ride on the track and on the nonlinear car.

    Made by :func:`compare_controllers`; ``to_dict()`` is ``comparison.json``.

    Parameters
    ----------
    config : ComparisonConfig
        The settings of the comparison.
    vehicle : VehicleParameters
        The vehicle.
    entries : list of ComparisonEntry
        One per case, in the order of ``config.controllers``: its figures, or why it could not be
        designed (:class:`ComparisonEntry`).
    noise_trade_off : dict of str to list of dict
        Per sensor layout, the constrained sliding-manifold search's candidates: ``nu``,
        ``eps_s``, ``sliding_pole_per_s`` (1/s), ``noise_force_rms_n`` (N) and the displacement
        and car acceleration rms ratios to the passive car (dimensionless).
    track_name : str, optional
        The name of the track ridden. Default ``""``.
    passive_track_ride : dict, optional
        The passive car's ride on the track (:data:`TRACK_RIDE_FIGURES`, SI), the reference of
        the Wd improvements. Default empty.
    passive_nonlinear_ride : NonlinearRide or NonlinearRideFailure or None, optional
        The passive car's ride on the nonlinear car, the reference of the nonlinear Wd
        improvements. Default ``None``: ``config.nonlinear`` off.
    """

    config: ComparisonConfig
    vehicle: VehicleParameters
    entries: list[ComparisonEntry]
    noise_trade_off: dict[str, list[dict[str, Any]]]
    #: the track's name and the passive car's ride on it (the reference of the dB)
    track_name: str = ""
    passive_track_ride: dict[str, Any] = field(default_factory=dict)
    #: the passive car's ride on the track on the nonlinear car (the reference of the nonlinear dB;
    #: ``None`` with ``config.nonlinear`` off)
    passive_nonlinear_ride: NonlinearRide | NonlinearRideFailure | None = None

    @property
    def layouts(self) -> tuple[str, ...]:
        """The sensor layouts of the cases, in order (the passive car's alone if it is the only one)."""
        measuring = [e.layout for e in self.entries if CONTROLLERS[e.controller_name].measures] or [
            e.layout for e in self.entries]
        return tuple(dict.fromkeys(measuring))

    def entries_on(self, layout: str) -> list[ComparisonEntry]:
        """The cases on ``layout``, with those that measure nothing (the passive car).

        Parameters
        ----------
        layout : str
            A sensor layout, one of :attr:`layouts`.

        Returns
        -------
        list of ComparisonEntry
            The entries in the order of :attr:`entries`.
        """
        return [e for e in self.entries if e.layout == layout or not CONTROLLERS[e.controller_name].measures]

    def to_dict(self) -> dict[str, Any]:
        """The ``comparison.json`` content.

        Returns
        -------
        dict
            The setting (vehicle, speed in m/s and km/h, hardware, durations in s, seed, track),
            the passive car's rides, ``controllers`` (each entry's ``to_dict()``),
            ``noise_trade_off`` and ``figures_ignoring_force_limit`` (the figures computed without
            the force limit, :data:`LIMIT_IGNORING_FIGURES`); SI units unless a key says otherwise.
        """
        return {"vehicle": self.vehicle.name, "speed_m_s": self.config.speed_m_s,
                "speed_km_h": m_s_to_kmh(self.config.speed_m_s), "hardware": self.config.hardware.to_dict(),
                "duration_s": self.config.duration_s, "seed": self.config.seed,
                "min_decay_rate_per_s": self.config.min_decay_rate_per_s,
                "track": self.track_name, "track_duration_s": self.config.track_duration_s,
                "design_track": self.config.design_track, "passive_track_ride": self.passive_track_ride,
                "nonlinear": self.config.nonlinear, "nonlinear_duration_s": self.config.nonlinear_duration_s,
                "passive_nonlinear_ride": _nonlinear_dict(self.passive_nonlinear_ride, 0.0 if isinstance(
                    self.passive_nonlinear_ride, NonlinearRide) else None),
                "controllers": [entry.to_dict() for entry in self.entries],
                "noise_trade_off": self.noise_trade_off,
                "figures_ignoring_force_limit": [f"controllers[].{name}" for name in LIMIT_IGNORING_FIGURES]
                + ["noise_trade_off"]}


def rate_trade_off(controller: Controller, plant: Any, hardware: Hardware,
                   rates_hz: tuple[float, ...] = TRADE_OFF_RATES_HZ,
                   min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S) -> list[dict[str, Any]]:
    """Front wheelset displacement and car body acceleration rms ratios to the passive car (continuous
    loop behind the implementation's delay plus half a sample) and the sampled loop's verdict at each
    rate (stable: its slowest mode decays at ``min_decay_rate_per_s`` or faster)."""
    points = []
    for rate in rates_hz:
        implementation = hardware.implementation.with_rate(rate)
        loop = sampled_loop(controller, implementation, plant)
        verdict = loop.verdict(min_decay_rate_per_s)
        stable = loop.decays(min_decay_rate_per_s)
        delay = implementation.input_delay_s
        ratios = disturbance_rms_ratios(controller, plant, delay) if stable else {}
        points.append({"sample_rate_hz": rate, "stable": stable, "sampled_verdict": verdict,
                       "slowest_time_constant_s": loop.time_constant_s,
                       "displacement_rms_ratio": ratios.get("y_1"),
                       "car_acceleration_rms_ratio": ratios.get("car_lateral_acceleration")})
    return points


class SynthesisedTrack:
    """The track ridden, synthesised once for a study: ``wheelset_signals`` (of
    :class:`~railcar.excitation.track.TrackIrregularity` or
    :class:`~railcar.excitation.track.MeasuredTrack`) on an even grid from 0 is synthesised once per
    step, speed, delays and derivative, on the grid of ``longest_s`` (the longest ride of the study)
    or the one asked if longer, and each ride takes the start of it: ``dt * arange(n)`` is the first
    ``n`` points of any longer such grid (:func:`railcar.lti.time_grid`). So the linear and the
    nonlinear rides, of the passive car and of every controller, take the same samples of one
    synthesis. Any other time is synthesised as asked. Held by the study, not globally: it goes with
    it. ``syntheses`` counts the track's syntheses."""

    def __init__(self, track: TrackAlignment, longest_s: float = 0.0) -> None:
        self.track = track
        self.longest_s = longest_s
        self.syntheses = 0
        self._grids: dict[tuple[float, float, tuple[float, ...], int], tuple[np.ndarray, np.ndarray]] = {}

    def _synthesis(self, time: np.ndarray, speed_m_s: float, delays_s: Sequence[float], derivative: int
                   ) -> np.ndarray:
        self.syntheses += 1
        return np.asarray(self.track.wheelset_signals(time, speed_m_s, delays_s, derivative), dtype=float)

    def wheelset_signals(self, time_s: np.ndarray, speed_m_s: float, delays_s: Sequence[float],
                         derivative: int = 0) -> np.ndarray:
        """The track's ``wheelset_signals(time_s, speed_m_s, delays_s, derivative)``, from the stored
        synthesis when ``time_s`` is the start of one (class docstring)."""
        time = np.asarray(time_s, dtype=float)
        if not (time.ndim == 1 and time.size > 1 and time[0] == 0.0):
            return self._synthesis(time, speed_m_s, delays_s, derivative)
        key = (float(time[1]), float(speed_m_s), tuple(float(d) for d in delays_s), int(derivative))
        stored = self._grids.get(key)
        if stored is None or stored[0].size < time.size or not np.array_equal(stored[0][:time.size], time):
            grid = time_grid(self.longest_s, key[0]) if self.longest_s > time[-1] else time
            if grid.size < time.size or not np.array_equal(grid[:time.size], time):
                grid = time
            stored = (grid, self._synthesis(grid, speed_m_s, delays_s, derivative))
            self._grids[key] = stored
        return stored[1][:time.size].copy()


def _nonlinear(controller: Controller | None, vehicle: VehicleParameters, track: SynthesisedTrack,
               config: ComparisonConfig) -> NonlinearRide | NonlinearRideFailure:
    """One case's ride on the nonlinear car (``None``: the passive car); an argument the nonlinear
    ride cannot use is this case's failure, not the comparison's."""
    try:
        return nonlinear_ride(controller, vehicle, config.speed_m_s, track, config.hardware,
                              config.nonlinear_duration_s, config.ride.flange_clearance_m)
    except RailcarError as error:
        return NonlinearRideFailure("passive" if controller is None else controller.name, config.speed_m_s,
                                    f"no nonlinear ride: {error}", 0.0)


def _nonlinear_db(passive: NonlinearRide | NonlinearRideFailure | None,
                  ride: NonlinearRide | NonlinearRideFailure | None) -> float | None:
    """The Wd improvement of ``ride`` over the passive car's on the nonlinear car, dB (``None`` when
    either did not ride)."""
    if not (isinstance(passive, NonlinearRide) and isinstance(ride, NonlinearRide)):
        return None
    return wd_improvement_db(passive.car_lateral_acc_weighted_rms_m_s2, ride.car_lateral_acc_weighted_rms_m_s2)


def _track_ride(simulation: RideSimulation | SimulationFailure | None, passive_wd_m_s2: float | None,
                note: str = "") -> dict[str, Any]:
    """A row's ``track_ride``: every one of :data:`TRACK_RIDE_FIGURES` (``None`` where there is none)."""
    figures: dict[str, Any] = dict.fromkeys(TRACK_RIDE_FIGURES)
    if isinstance(simulation, RideSimulation):
        figures |= simulation.to_dict() | {"force_limit_fraction": simulation.force_limit_fraction}
        figures["wd_improvement_db"] = wd_improvement_db(passive_wd_m_s2, simulation.car_lateral_acc_weighted_rms_m_s2)
    elif isinstance(simulation, SimulationFailure):
        note = simulation.error
    figures["note"] = note
    return figures


def compare_controllers(vehicle: VehicleParameters, config: ComparisonConfig | None = None,
                        progress: Progress | None = None) -> ComparisonResult:
    """Design and judge every controller of ``config`` on every layout, and ride each on the track
    and on the nonlinear car (module docstring); ``progress(1)`` after the passive car's ride and its
    nonlinear ride, and after each controller's design, its ride and its nonlinear ride
    (:func:`comparison_steps`).

    A case that cannot be designed (any :class:`~railcar.errors.RailcarError` of its design) is an
    entry saying why, not an error of the comparison; so is a nonlinear ride that fails.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle.
    config : ComparisonConfig or None, optional
        The settings. Default ``None``: ``ComparisonConfig()``.
    progress : callable or None, optional
        Called with 1 after each step. Default ``None``.

    Returns
    -------
    ComparisonResult
        Every case's figures, its ride on the track and on the nonlinear car, and the passive
        car's references.

    Raises
    ------
    railcar.errors.ParameterError
        ``vehicle`` that is not a :class:`~railcar.vehicle.parameters.VehicleParameters`.
    railcar.errors.ExperimentError
        A track or design track file that cannot be read or designed for.
    railcar.errors.DisturbanceError
        A track the synthesis refuses.
    """
    config = config or ComparisonConfig()
    hardware = config.hardware
    ride = config.ride
    spectrum, measured = track_source(ride.track)
    longest = max(config.track_duration_s, config.nonlinear_duration_s if config.nonlinear else 0.0)
    track = SynthesisedTrack(ride_track(ride, spectrum, measured), longest)
    wanted = any(track_designed(label) for label in config.controllers)
    design_track = design_track_of(ride, spectrum, measured) if wanted else None
    passive_run, _ = simulate_ride(None, evaluation_plant("passive", vehicle, config.speed_m_s, hardware), track, ride)
    passive_wd = passive_run.car_lateral_acc_weighted_rms_m_s2 if isinstance(passive_run, RideSimulation) else None
    passive_track_ride = _track_ride(passive_run, passive_wd)
    if progress is not None:
        progress(1)
    passive_nonlinear = _nonlinear(None, vehicle, track, config) if config.nonlinear else None
    if progress is not None and config.nonlinear:
        progress(1)
    case_steps = _CASE_STEPS + (1 if config.nonlinear else 0)
    entries: list[ComparisonEntry] = []
    noise_trade_off: dict[str, list[dict[str, Any]]] = {}
    for label in config.controllers:
        case = controller_case(label)
        name, layout = case.method, case.layout
        actuated = hardware.plant(build_plant(vehicle, config.speed_m_s, layout))
        target = designed_for(label, design_track)
        try:
            controller = design_case(case, vehicle, config.speed_m_s, hardware, design_track)
        except RailcarError as error:
            entries.append(ComparisonEntry(label, name, layout, None, None, error=str(error), designed_for=target))
            if progress is not None:
                progress(case_steps)
            continue
        figures = practical_figures(controller, hardware, plant=actuated, duration_s=config.duration_s,
                                    seed=config.seed, target_peak_displacement_m=config.target_peak_displacement_m,
                                    min_decay_rate_per_s=config.min_decay_rate_per_s)
        trade_off = rate_trade_off(controller, actuated, hardware, min_decay_rate_per_s=config.min_decay_rate_per_s)
        search = getattr(controller, "search", None)
        if search:
            noise_trade_off[layout] = [
                {key: candidate.get(key) for key in ("nu", "eps_s", "sliding_pole_per_s", "noise_force_rms_n",
                                                     "displacement_rms_ratio", "car_acceleration_rms_ratio")}
                for candidate in search["candidates"] if candidate.get("displacement_rms_ratio") is not None]
        if progress is not None:
            progress(1)
        if not case.entry.measures:  # the passive car: the reference run itself
            track_ride = passive_track_ride
        elif figures.sampled_verdict == STABLE:  # the rule of the paper's disturbance run
            simulation, _ = simulate_ride(controller, evaluation_plant(case, vehicle, config.speed_m_s, hardware),
                                          track, ride)
            track_ride = _track_ride(simulation, passive_wd)
        else:
            track_ride = _track_ride(None, passive_wd, f"no ride: the sampled loop is {figures.sampled_verdict}")
        if progress is not None:
            progress(1)
        nonlinear: NonlinearRide | NonlinearRideFailure | None = None
        if config.nonlinear:
            if not case.entry.measures:  # the passive car: the reference run itself
                nonlinear = passive_nonlinear
            elif figures.sampled_verdict == STABLE:  # the rule of the linear ride
                nonlinear = _nonlinear(controller, vehicle, track, config)
            else:
                nonlinear = NonlinearRideFailure(controller.name, config.speed_m_s,
                                                 f"no ride: the sampled loop is {figures.sampled_verdict}", 0.0)
            if progress is not None:
                progress(1)
        entries.append(ComparisonEntry(label, name, layout, controller, figures, trade_off, designed_for=target,
                                       track_ride=track_ride, nonlinear_ride=nonlinear,
                                       nonlinear_wd_improvement_db=_nonlinear_db(passive_nonlinear, nonlinear)))
    return ComparisonResult(config, vehicle, entries, noise_trade_off,
                            spectrum.name if spectrum is not None else measured.name, passive_track_ride,
                            passive_nonlinear)


#: The steps of one case: its design, its ride on the track (and its nonlinear ride, when asked for).
_CASE_STEPS = 2


def comparison_steps(config: ComparisonConfig) -> int:
    """The passive car's ride on the track (and on the nonlinear car), then each case's design, its
    ride (and its nonlinear ride): the ``progress`` steps of :func:`compare_controllers`.

    Parameters
    ----------
    config : ComparisonConfig
        The comparison's settings.

    Returns
    -------
    int
        The number of steps: 1 (2 with ``config.nonlinear``) for the passive car, and 2 (3) per
        case.
    """
    rides = 2 if config.nonlinear else 1
    return rides + (_CASE_STEPS + rides - 1) * len(config.controllers)
