"""How the controllers ride on a real track (``railcar ride``).

The track drives the car through the creep forces (an unmatched input, unlike the paper's force).
For each speed and controller: the stationary ride from the frequency domain
(:func:`railcar.evaluation.ride.ride_response`, delays exact), on the plant with the hardware's
actuators; at the first speed also a seeded simulation on an irregularity synthesised from the
same spectrum (sum of cosines over the same band): the passive car in continuous time, every
active controller through its digital implementation (sampled, delayed, noisy, force-limited),
which counts the flange contacts and gives EN 12299's N_MV from 5 s windows. And at the first
speed, every active controller again with its output scaled to the same rms control force
(:class:`railcar.controllers.ScaledController`), so that they are compared at equal effort.

Controllers: the cases of the registry (:mod:`railcar.controllers.registry`), by label;
``sliding-manifold@wheelset-relative`` regulates the wheelset displacements relative to the track
(what a gauge-referenced sensor measures).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from ..controllers import (
    Controller,
    PassiveController,
    ScaledController,
    case_labels,
    controller_case,
    sampled_loop,
    simulate_digital_loop,
)
from ..controllers.track_design import TrackDesign
from ..dynamics import FLOOR_ACCELERATIONS, PAPER_SPEED_M_S, wheelset_delays
from ..dynamics.assembly import check_vehicle
from ..dynamics.plant import RELATIVE_DISPLACEMENTS, RailcarPlant
from ..errors import DigitalImplementationError, DisturbanceError, ExperimentError, ModelRangeWarning, RailcarError
from ..evaluation import DEFAULT_HARDWARE, Hardware
from ..evaluation.comfort import floor_comfort, settling_samples
from ..evaluation.hardware import actuator_strokes
from ..evaluation.metrics import fraction_at_limit, rms
from ..evaluation.ride import (
    DEFAULT_FLANGE_CLEARANCE_M,
    RIDE_POINTS,
    RideFigures,
    RideResponse,
    force_rms,
    ride_frequencies,
    ride_response,
    track_input_psd,
    track_loop,
)
from ..excitation.track import (
    DEFAULT_BAND_WAVELENGTHS_M,
    DEFAULT_TRACK,
    MeasuredTrack,
    TabulatedSpectrum,
    TrackIrregularity,
    TrackSpectrum,
    track_spectrum,
)
from ..lti import simulate_system, time_grid
from ..units import as_instance, as_positive, as_speed, m_s_to_kmh, shown
from ..vehicle import VehicleParameters
from .designs import (
    DESIGN_FOR_PAPER,
    DESIGN_FOR_RIDDEN,
    design_controller,
    evaluation_plant,
    track_design,
    track_designed,
)

__all__ = ["LIMIT_IGNORING_FIGURES", "NO_LIMIT_MARK", "RideConfig", "RideEntry", "RideResult", "RideSimulation",
           "SimulationFailure", "design_track_named", "design_track_of", "designed_for", "equal_force_gain",
           "ride_steps", "ride_track", "run_ride", "simulate_ride", "track_source", "wd_improvement_db"]

#: The time step of the passive car's continuous simulation, s.
PASSIVE_SIMULATION_STEP_S = 1.0e-3
#: A ride whose wheelsets reach the flange clearance more often than this is outside the linear
#: model's range (1 %: the clearance is 2.6 standard deviations of the relative displacement).
FLANGE_WARNING_PROBABILITY = 0.01
#: Relative tolerance of the equal-force search on the rms control force.
EQUAL_FORCE_RTOL = 1.0e-3
#: The scale factors the equal-force search may use.
EQUAL_FORCE_GAIN_RANGE = (1.0e-3, 1.0e3)
#: What a controller not designed for a track is designed for (``designed_for``).
PAPER_FORCE_DISTURBANCE = "paper force disturbance"

Progress = Callable[[int], object]


def speed_tuple(speeds_m_s: object) -> tuple[float, ...]:
    """Speeds (m/s) as a tuple of floats: a sequence (or array) of them, or a single number as the one
    speed; :class:`~railcar.errors.SpeedError` for a speed that is not a finite positive number (a
    string or ``None`` included), :class:`~railcar.errors.ExperimentError` for none at all."""
    if (isinstance(speeds_m_s, str | bytes) or not isinstance(speeds_m_s, Iterable)
            or (isinstance(speeds_m_s, np.ndarray) and speeds_m_s.ndim == 0)):
        return (as_speed(speeds_m_s),)
    speeds = tuple(as_speed(v) for v in speeds_m_s)
    if not speeds:
        raise ExperimentError("give at least one speed")
    return speeds


def check_track_name(track: object) -> str:
    """``track``, or :class:`~railcar.errors.ExperimentError` unless it is a string (a spectrum's name
    or a CSV file's path, :func:`track_source`)."""
    if not isinstance(track, str):
        raise ExperimentError(f"the track must be a spectrum's name or a CSV file's path (a string), got "
                              f"{shown(track)}")
    return track


@dataclass(frozen=True)
class RideConfig:
    """What to ride on, how fast (m/s; the first speed is the main one), with which controllers.

    Parameters
    ----------
    track : str, optional
        The track: a spectrum's name or a CSV file (:func:`track_source`; read by
        :func:`run_ride`). Default ``DEFAULT_TRACK`` (``"erri-low"``).
    speeds_m_s : tuple of float or float, optional
        The speeds, m/s (finite, positive), at least one; the first is the main one (the
        simulation and the equal-force comparison). A single number is the one speed (stored as a
        tuple of one, :func:`speed_tuple`). Default ``(PAPER_SPEED_M_S,)`` (300 km/h).
    controllers : tuple of str, optional
        The cases, as :func:`railcar.controllers.case_labels` takes them. Default the passive car
        and the sliding-manifold design on wheelset and on bogie sensors.
    hardware : Hardware, optional
        The actuators and digital implementation
        (:class:`~railcar.evaluation.hardware.Hardware`). Default ``DEFAULT_HARDWARE`` of
        :mod:`railcar.evaluation`.
    band_wavelengths_m : tuple of (float, float), optional
        The track's band, shortest and longest wavelength, m. Default
        :data:`~railcar.excitation.track.DEFAULT_BAND_WAVELENGTHS_M` (3 to 150 m).
    flange_clearance_m : float, optional
        The wheelset-to-track displacement at which the flange meets the rail, m (positive).
        Default ``DEFAULT_FLANGE_CLEARANCE_M`` of :mod:`railcar.evaluation.ride` (5 mm).
    duration_s : float, optional
        The length of the seeded simulation, s (positive). Default 60 s.
    seed : int, optional
        The seed of the track's synthesis (the sensor noise has the hardware's own seed). Default 0.
    simulate : bool, optional
        Whether to run the seeded simulation at the main speed. Default ``True``.
    equal_force_n : float or None, optional
        The rms control force of the equal-force comparison, N (positive). Default ``None``: the
        smallest of the stable active controllers' at the main speed.
    points : int, optional
        The number of frequencies of the stationary ride. Default ``RIDE_POINTS`` of
        :mod:`railcar.evaluation.ride` (3000).
    design_track : str, optional
        What the designs that can be designed for a track are designed for: ``"ridden"`` (the
        track ridden), ``"paper"`` (the paper's force disturbance) or a track's name or file.
        Default ``"ridden"``.

    Raises
    ------
    railcar.errors.SpeedError
        A speed that is not a finite positive number.
    railcar.errors.ControllerSelectionError
        An unknown case.
    railcar.errors.ExperimentError
        No speed, a duration, flange clearance or equal force that is not positive, a ``track``
        or ``design_track`` that is not a string, or a design track file that cannot be read or
        has neither known header.
    railcar.errors.DisturbanceError
        An unknown design track name, or a design track file whose rows are refused.
    """

    track: str = DEFAULT_TRACK
    speeds_m_s: tuple[float, ...] = (PAPER_SPEED_M_S,)
    controllers: tuple[str, ...] = ("passive", "sliding-manifold@wheelset", "sliding-manifold@bogie")
    hardware: Hardware = DEFAULT_HARDWARE
    band_wavelengths_m: tuple[float, float] = DEFAULT_BAND_WAVELENGTHS_M
    flange_clearance_m: float = DEFAULT_FLANGE_CLEARANCE_M
    duration_s: float = 60.0
    seed: int = 0
    simulate: bool = True
    equal_force_n: float | None = None
    points: int = RIDE_POINTS
    #: what the designs that can be designed for a track are designed for: ``ridden`` (the track
    #: ridden), ``paper`` (the paper's force disturbance, as the other designs are), or a track's name
    #: or file (:func:`track_source`)
    design_track: str = DESIGN_FOR_RIDDEN

    def __post_init__(self) -> None:
        object.__setattr__(self, "speeds_m_s", speed_tuple(self.speeds_m_s))
        check_track_name(self.track)
        object.__setattr__(self, "controllers", case_labels(self.controllers))
        object.__setattr__(self, "duration_s", as_positive("duration", self.duration_s, "s", ExperimentError))
        as_positive("flange clearance", self.flange_clearance_m, "m", ExperimentError)
        if self.equal_force_n is not None:
            as_positive("equal rms force", self.equal_force_n, "N", ExperimentError)
        if not isinstance(self.design_track, str):
            raise ExperimentError(f"the design track is a name or a file, got {self.design_track!r}")
        if self.design_track not in (DESIGN_FOR_PAPER, DESIGN_FOR_RIDDEN):
            track_source(self.design_track)  # an unknown name or a bad file is refused here

    @property
    def speed_m_s(self) -> float:
        """The main speed, the first of ``speeds_m_s``, m/s."""
        return self.speeds_m_s[0]


@dataclass(frozen=True)
class RideSimulation:
    """The figures of one seeded simulation (:func:`simulate_ride`), after the start from rest: the worst
    floor point and wheelset, SI units. ``n_mv`` is ``None`` when less than one 5 s window is left;
    ``force_limit_fraction`` (the share of samples at which a commanded force reached the limit) is
    there only for an active controller with a force limit. With a stroke limit, for an active
    controller, ``peak_stroke_m`` (the largest actuator stroke, wheelset relative to its bogie frame,
    :func:`~railcar.evaluation.hardware.actuator_strokes`), ``stroke_limit_fraction`` (the share of
    samples at which a stroke is beyond the limit, over the same samples as the force limit's) and
    ``beyond_stroke_limit`` (whether any is: the run is then beyond the hardware, no end stop being
    modelled)."""

    duration_s: float
    time_step_s: float
    settling_s: float
    car_lateral_acc_rms_m_s2: float
    car_lateral_acc_weighted_rms_m_s2: float
    wz_lateral: float
    n_mv: float | None
    wheelset_track_relative_rms_m: float
    flange_contact_fraction: float
    control_force_rms_n: float
    force_limit_fraction: float | None = None
    peak_stroke_m: float | None = None
    stroke_limit_fraction: float | None = None
    beyond_stroke_limit: bool | None = None

    def to_dict(self) -> dict[str, Any]:
        """The figures by name, in the order above (``force_limit_fraction`` and the stroke's only where
        there are some)."""
        data = {item.name: getattr(self, item.name) for item in fields(self)}
        for name in ("force_limit_fraction", "peak_stroke_m", "stroke_limit_fraction", "beyond_stroke_limit"):
            if data[name] is None:
                del data[name]
        return data


@dataclass(frozen=True)
class SimulationFailure:
    """A simulation the digital implementation refused to run (its error)."""

    error: str

    def to_dict(self) -> dict[str, Any]:
        return {"error": self.error}


@dataclass(frozen=True)
class RideEntry:
    """One controller at one speed: its stationary ride, a simulation, or why it has none."""

    name: str
    speed_m_s: float
    response: RideResponse | None = field(repr=False)
    simulation: RideSimulation | SimulationFailure | None = None
    sampled_stable: bool | None = None
    error: str | None = None
    output_gain: float = 1.0
    controller: Controller | None = field(default=None, repr=False)
    #: the disturbance the controller was designed for: a track's name, or the paper's force
    designed_for: str | None = None

    def to_dict(self) -> dict[str, Any]:
        base = {"controller": self.name, "speed_m_s": self.speed_m_s, "speed_km_h": m_s_to_kmh(self.speed_m_s),
                "output_gain": self.output_gain, "sampled_stable": self.sampled_stable,
                "designed_for": self.designed_for}
        if self.response is None:
            return base | {"stable": False, "designed": False, "error": self.error}
        simulation = None if self.simulation is None else self.simulation.to_dict()
        data = base | {"designed": True} | self.response.to_dict() | {"simulation": simulation}
        data["controller"] = self.name
        return {key: (None if isinstance(value, float) and not np.isfinite(value) else value)
                for key, value in data.items()}


def wd_improvement_db(passive_wd_m_s2: float | None, wd_m_s2: float | None) -> float | None:
    """The Wd improvement over the passive car, dB: ``20 log10(Wd_passive / Wd)`` of two Wd-weighted
    rms floor accelerations (``None`` when either is missing or zero)."""
    return float(20 * np.log10(passive_wd_m_s2 / wd_m_s2)) if passive_wd_m_s2 and wd_m_s2 else None


def _with_improvement(entries: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Each simulation's Wd improvement over the passive car's in the same seeded run, dB
    (:func:`wd_improvement_db`): the figure a field test reports, through the hardware."""
    passive = next((e.get("simulation") for e in entries if e["controller"] == "passive"), None)
    reference = passive.get("car_lateral_acc_weighted_rms_m_s2") if isinstance(passive, dict) else None
    for entry in entries:
        simulation = entry.get("simulation")
        value = simulation.get("car_lateral_acc_weighted_rms_m_s2") if isinstance(simulation, dict) else None
        entry["simulated_wd_improvement_db"] = wd_improvement_db(reference, value)
    return entries


#: The figures of an entry of ``railcar ride --json`` (``controllers``, ``equal_force``, ``speed_sweep``)
#: computed without the force limit: the stationary ride from the frequency domain (the continuous
#: linear loop: no limit, no sampling, no noise) and the sampled loop's verdict (the linear loop,
#: unsaturated). Only ``simulation`` and ``simulated_wd_improvement_db`` (the seeded run through the
#: hardware) have the limit.
LIMIT_IGNORING_FIGURES = ("stable", "sampled_stable",
                          *(item.name for item in fields(RideFigures) if item.name != "stable"),
                          "floor_points", "wheelsets", "control_force_rms_per_wheelset_n")
#: The mark of a figure computed without the force limit in the text and markdown tables of ``ride``
#: and ``compare`` (a footnote says what it means).
NO_LIMIT_MARK = "^"


@dataclass(frozen=True)
class RideResult:
    """Every controller's ride at every speed, and at equal rms control force.

    Made by :func:`run_ride`; ``to_dict()`` is ``ride.json``.

    Parameters
    ----------
    config : RideConfig
        The settings of the ride.
    vehicle : VehicleParameters
        The vehicle.
    track_name : str
        The name of the track ridden.
    entries : list of RideEntry
        One per controller and speed, speed by speed (:class:`RideEntry`): its stationary ride, its
        simulation at the main speed, or why it has none.
    equal_force : list of RideEntry
        At the main speed, each stable active controller with its output scaled to the rms force
        ``equal_force_n``.
    equal_force_n : float or None
        The rms control force of the equal-force comparison, N (``None``: no comparison).
    model_range_warnings : tuple of str, optional
        One line per ride whose wheelsets reach the flange more often than
        :data:`FLANGE_WARNING_PROBABILITY` (the linear model has left its range). Default ``()``.
    """

    config: RideConfig
    vehicle: VehicleParameters
    track_name: str
    entries: list[RideEntry]
    equal_force: list[RideEntry]
    equal_force_n: float | None
    #: where the linear model has left its range (see :data:`FLANGE_WARNING_PROBABILITY`)
    model_range_warnings: tuple[str, ...] = ()

    def at(self, speed_m_s: float) -> list[RideEntry]:
        """The entries at one speed.

        Parameters
        ----------
        speed_m_s : float
            One of ``config.speeds_m_s``, m/s (compared exactly).

        Returns
        -------
        list of RideEntry
            The entries at that speed, in the order of ``config.controllers``.
        """
        return [e for e in self.entries if e.speed_m_s == speed_m_s]

    def to_dict(self) -> dict[str, Any]:
        """The ``ride.json`` content.

        Returns
        -------
        dict
            The setting (vehicle, track, speeds in m/s and km/h, band in m, flange clearance, floor
            height, hardware, duration, seed), ``controllers`` (the main speed's entries with
            their simulated Wd improvement in dB), ``speed_sweep`` (the other speeds' entries),
            ``equal_force_n`` (N) and ``equal_force``, ``model_range_warnings`` and
            ``figures_ignoring_force_limit`` (:data:`LIMIT_IGNORING_FIGURES`); SI units unless a
            key says otherwise.
        """
        c = self.config
        return {"vehicle": self.vehicle.name, "track": self.track_name, "speed_m_s": c.speed_m_s,
                "speed_km_h": m_s_to_kmh(c.speed_m_s), "speeds_km_h": [m_s_to_kmh(v) for v in c.speeds_m_s],
                "band_wavelengths_m": list(c.band_wavelengths_m), "flange_clearance_m": c.flange_clearance_m,
                "floor_height_m": self.vehicle.h_f, "floor_height_given": self.vehicle.floor_height_given,
                "hardware": c.hardware.to_dict(), "duration_s": c.duration_s, "seed": c.seed,
                "controllers": _with_improvement([e.to_dict() for e in self.at(c.speed_m_s)]),
                "speed_sweep": [e.to_dict() for e in self.entries if e.speed_m_s != c.speed_m_s],
                "equal_force_n": self.equal_force_n,
                "equal_force": [e.to_dict() for e in self.equal_force],
                "model_range_warnings": list(self.model_range_warnings),
                "figures_ignoring_force_limit": [f"{group}[].{name}" for group in ("controllers", "equal_force",
                                                                                  "speed_sweep")
                                                 for name in LIMIT_IGNORING_FIGURES]}


#: The header of a measured track file and of a spectrum table file.
MEASURED_TRACK_HEADER = ("position_m", "alignment_m")
SPECTRUM_TABLE_HEADER = ("spatial_frequency_rad_m", "psd_m2_per_rad_m")


def track_source(name: str) -> tuple[TrackSpectrum | None, MeasuredTrack | None]:
    """A spectrum by name, or a CSV file told apart by its header line: ``position_m,alignment_m``
    (a measured track) or ``spatial_frequency_rad_m,psd_m2_per_rad_m`` (a spectrum table); a ``name``
    that is not a string is an :class:`~railcar.errors.ExperimentError`."""
    from pathlib import Path

    if not Path(check_track_name(name)).is_file():
        return track_spectrum(name), None
    try:
        with open(name, encoding="utf-8") as stream:
            header = tuple(cell.strip() for cell in stream.readline().split(","))[:2]
    except (OSError, UnicodeDecodeError) as error:
        raise ExperimentError(f"cannot read track file {name!r}: {error}") from None
    if header == MEASURED_TRACK_HEADER:
        return None, MeasuredTrack.from_csv(name)
    if header == SPECTRUM_TABLE_HEADER:
        return TabulatedSpectrum.from_csv(name), None
    raise ExperimentError(f"track file {name!r} must start with the header {','.join(MEASURED_TRACK_HEADER)} "
                          f"(a measured track) or {','.join(SPECTRUM_TABLE_HEADER)} (a spectrum table), "
                          f"not {','.join(header)!r}")


def _design(name: str, vehicle: VehicleParameters, speed: float, hardware: Hardware,
            design: TrackDesign | None = None) -> tuple[Controller | None, RailcarPlant]:
    return (design_controller(name, vehicle, speed, hardware, design),
            evaluation_plant(name, vehicle, speed, hardware))


def designed_for(name: str, design: TrackDesign | None) -> str | None:
    """What case ``name`` is designed for when a study designs with ``design``: the track's name for a
    method designed for it (:func:`~railcar.studies.designs.track_designed`), else the paper's force
    disturbance; ``None`` for the passive car (designed for nothing)."""
    if not controller_case(name).entry.measures:
        return None
    return design.track.name if design is not None and track_designed(name) else PAPER_FORCE_DISTURBANCE


def _track_design(name: str, source: TrackSpectrum | MeasuredTrack, band_wavelengths_m: tuple[float, float]
                  ) -> TrackDesign:
    try:
        return track_design(source, band_wavelengths_m)
    except DisturbanceError as error:
        raise ExperimentError(f"cannot design for the track {name!r} ({error}); give --design-track paper, or a "
                              f"spectrum to design for") from None


def design_track_named(name: str, band_wavelengths_m: tuple[float, float] = DEFAULT_BAND_WAVELENGTHS_M
                       ) -> TrackDesign | None:
    """The :class:`~railcar.controllers.track_design.TrackDesign` of a track's name or file
    (:func:`track_source`; ``paper``, :data:`~railcar.studies.designs.DESIGN_FOR_PAPER`: ``None``, the
    paper's force disturbance)."""
    if name == DESIGN_FOR_PAPER:
        return None
    spectrum, measured = track_source(name)
    return _track_design(name, measured if measured is not None else spectrum, band_wavelengths_m)


def design_track_of(config: RideConfig, spectrum: TrackSpectrum | None, measured: MeasuredTrack | None
                    ) -> TrackDesign | None:
    """The :class:`~railcar.controllers.track_design.TrackDesign` of ``config.design_track`` (``None``:
    the paper's disturbance); ``spectrum`` and ``measured`` are ``config.track``'s (:func:`track_source`)."""
    if config.design_track != DESIGN_FOR_RIDDEN:
        return design_track_named(config.design_track, config.band_wavelengths_m)
    return _track_design(config.track, measured if measured is not None else spectrum, config.band_wavelengths_m)


def ride_track(config: RideConfig, spectrum: TrackSpectrum | None, measured: MeasuredTrack | None
               ) -> TrackIrregularity | MeasuredTrack:
    """The track the seeded simulation rides: the measured one, or one synthesised from ``spectrum``
    with ``config.seed``."""
    return measured or TrackIrregularity(spectrum, config.band_wavelengths_m, seed=config.seed)


def simulate_ride(controller: Controller | None, plant: RailcarPlant, track: TrackIrregularity | MeasuredTrack,
                  config: RideConfig) -> tuple[RideSimulation | SimulationFailure | None, bool | None]:
    """The seeded simulation on ``track`` for ``config.duration_s`` through the hardware of
    ``config``: the passive car (``controller`` ``None``, on the bare ``plant``) in continuous time,
    an active controller through its digital implementation (sampled, delayed, noisy, force-limited;
    rate-limited and quantised when the hardware says so), with its actuators' strokes against the
    hardware's stroke limit when it has one.
    Returns (its figures, or why it failed, or ``None`` for an unstable sampled loop; whether the
    sampled loop is stable, ``None`` for the passive car)."""
    speed = plant.speed_m_s
    delays = list(wheelset_delays(plant.vehicle, speed).values())
    implementation = config.hardware.implementation
    if controller is None:
        dt = PASSIVE_SIMULATION_STEP_S
        time = time_grid(config.duration_s, dt)
        signals = track.wheelset_signals(time, speed, delays)
        run = simulate_system(PassiveController(plant).closed_loop(), time, {"track": signals},
                              outputs=("performance",))
        forces: list[np.ndarray] = []
        stable = None
    else:
        stable = sampled_loop(controller, implementation, plant).stable
        if not stable:
            return None, False
        dt = implementation.sample_time
        try:
            run = simulate_digital_loop(controller, config.duration_s, lambda t: np.zeros((len(t), 4)),
                                        implementation, plant,
                                        track=lambda t: track.wheelset_signals(t, speed, delays))
        except DigitalImplementationError as error:
            return SimulationFailure(str(error)), True
        forces = [run.signal(f"f_{i}") if plant.actuator is not None else run.signal(f"u_{i}") for i in range(1, 5)]
    settle = settling_samples(config.duration_s, dt)  # the start from rest
    comfort = floor_comfort({n: run.signal(n)[settle:] for n in FLOOR_ACCELERATIONS}, dt)
    relative = {n: run.signal(n)[settle:] for n in RELATIVE_DISPLACEMENTS}
    clearance = config.flange_clearance_m
    limit = implementation.force_limit_n
    at_limit = None
    if controller is not None and limit is not None:
        commanded = np.column_stack([run.signal(f"u_cmd_{i}") for i in range(1, 5)])
        at_limit = fraction_at_limit(commanded, limit)
    peak_stroke, beyond_stroke = None, None
    if controller is not None and implementation.stroke_limit_m is not None:
        strokes = np.abs(actuator_strokes(plant, run.states))
        peak_stroke = float(np.max(strokes))
        beyond_stroke = float(np.mean(np.any(strokes > implementation.stroke_limit_m, axis=1)))
    figures = RideSimulation(
        duration_s=config.duration_s, time_step_s=dt, settling_s=settle * dt,
        car_lateral_acc_rms_m_s2=comfort.acceleration_rms_m_s2,
        car_lateral_acc_weighted_rms_m_s2=comfort.weighted_rms_m_s2, wz_lateral=comfort.wz_lateral,
        n_mv=comfort.n_mv,
        wheelset_track_relative_rms_m=max(rms(x) for x in relative.values()),
        flange_contact_fraction=max(float(np.mean(np.abs(x) > clearance)) for x in relative.values()),
        control_force_rms_n=max((rms(f[settle:]) for f in forces), default=0.0),
        force_limit_fraction=at_limit, peak_stroke_m=peak_stroke, stroke_limit_fraction=beyond_stroke,
        beyond_stroke_limit=None if beyond_stroke is None else beyond_stroke > 0.0)
    return figures, stable


def _force_rms(response: RideResponse) -> float:
    return max(response.control_force_rms_n.values()) if response.control_force_rms_n else 0.0


def equal_force_gain(controller: Controller, plant: RailcarPlant, spectrum: TrackSpectrum, target_n: float,
                     config: RideConfig) -> float:
    """The output gain g of ``g K(s)`` whose stationary rms control force is ``target_n`` (bisection
    on log g within :data:`EQUAL_FORCE_GAIN_RANGE`; the force grows with g)."""
    frequencies = ride_frequencies(plant.speed_m_s, config.band_wavelengths_m, config.points, spectrum)
    loop = track_loop(controller, plant, frequencies)
    track = track_input_psd(spectrum, plant.speed_m_s, frequencies)
    low, high = EQUAL_FORCE_GAIN_RANGE
    if force_rms(loop, plant, track, high) < target_n:
        return high
    if force_rms(loop, plant, track, low) > target_n:
        return low
    while high / low > 1.0 + EQUAL_FORCE_RTOL:
        middle = np.sqrt(low * high)
        low, high = (middle, high) if force_rms(loop, plant, track, middle) < target_n else (low, middle)
    return float(np.sqrt(low * high))


def run_ride(vehicle: VehicleParameters, config: RideConfig | None = None, progress: Progress | None = None
             ) -> RideResult:
    """Every controller of ``config`` at every speed (module docstring); ``progress(1)`` per step.

    A controller that cannot be designed (any :class:`~railcar.errors.RailcarError` of its design)
    is an entry saying why, not an error of the ride. Rides whose wheelsets reach the flange more
    often than :data:`FLANGE_WARNING_PROBABILITY` are also issued as a
    :class:`~railcar.errors.ModelRangeWarning`.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle.
    config : RideConfig or None, optional
        The settings. Default ``None``: ``RideConfig()``.
    progress : callable or None, optional
        Called with 1 after each controller at each speed and each equal-force ride. Default
        ``None``.

    Returns
    -------
    RideResult
        Every entry, the equal-force entries and the model-range warnings.

    Raises
    ------
    railcar.errors.ParameterError
        ``vehicle`` that is not a :class:`~railcar.vehicle.parameters.VehicleParameters` (refused
        before anything is designed, as :func:`railcar.studies.compare.compare_controllers` does).
    railcar.errors.ExperimentError
        ``config`` that is not a :class:`RideConfig`, or a track or design track file that cannot
        be read, has neither known header, or cannot be designed for.
    railcar.errors.DisturbanceError
        An unknown track, a track file whose rows are refused, or a track the synthesis or the
        periodogram refuses.
    """
    vehicle = check_vehicle(vehicle)
    config = RideConfig() if config is None else as_instance("config", config, RideConfig, "a RideConfig",
                                                             ExperimentError)
    spectrum, measured = track_source(config.track)
    wanted = any(track_designed(name) for name in config.controllers)
    design = design_track_of(config, spectrum, measured) if wanted else None
    ride_spectrum = spectrum
    entries: list[RideEntry] = []
    main: dict[str, tuple[Controller, RailcarPlant]] = {}
    for speed in config.speeds_m_s:
        if measured is not None and ride_spectrum is None:
            ride_spectrum = measured.periodogram(config.band_wavelengths_m)
        track = ride_track(config, spectrum, measured)
        for name in config.controllers:
            try:
                controller, plant = _design(name, vehicle, speed, config.hardware, design)
            except RailcarError as error:
                entries.append(RideEntry(name, speed, None, error=str(error)))
                if progress is not None:
                    progress(1)
                continue
            response = ride_response(controller, plant, ride_spectrum, config.band_wavelengths_m,
                                     config.flange_clearance_m, config.points, name=name)
            simulation, sampled = None, None
            if speed == config.speed_m_s and config.simulate and response.stable:
                simulation, sampled = simulate_ride(controller, plant, track, config)
            elif controller is not None and speed == config.speed_m_s:
                sampled = sampled_loop(controller, config.hardware.implementation, plant).stable
            entries.append(RideEntry(name, speed, response, simulation, sampled, controller=controller,
                                     designed_for=designed_for(name, design)))
            if controller is not None and speed == config.speed_m_s and response.stable:
                main[name] = (controller, plant)
            if progress is not None:
                progress(1)
    equal: list[RideEntry] = []
    target = config.equal_force_n
    if target is None:
        forces = [_force_rms(e.response) for e in entries
                  if e.speed_m_s == config.speed_m_s and e.name in main and e.response is not None]
        target = min(forces) if forces else None
    if target is not None:
        for name, (controller, plant) in main.items():
            gain = equal_force_gain(controller, plant, ride_spectrum, target, config)
            scaled = ScaledController(controller, gain)
            response = ride_response(controller, plant, ride_spectrum, config.band_wavelengths_m,
                                     config.flange_clearance_m, config.points, name=name, gain=gain)
            sampled = sampled_loop(scaled, config.hardware.implementation, plant).stable
            equal.append(RideEntry(name, config.speed_m_s, response, None, sampled, output_gain=gain,
                                   controller=scaled))
            if progress is not None:
                progress(1)
    return RideResult(config, vehicle, spectrum.name if spectrum is not None else measured.name, entries, equal,
                      target, _model_range(entries, config))


def _model_range(entries: list[RideEntry], config: RideConfig) -> tuple[str, ...]:
    """One line for each ride whose wheelsets reach the flange more often than
    :data:`FLANGE_WARNING_PROBABILITY`, also issued as a :class:`~railcar.errors.ModelRangeWarning`:
    there the linear model (constant conicity, no flange) no longer describes the car."""
    lines = []
    for entry in entries:
        response = entry.response
        if response is None or not response.stable:
            continue
        probability = max(response.flange_probability.values())
        if probability > FLANGE_WARNING_PROBABILITY:
            lines.append(f"{entry.name} at {m_s_to_kmh(entry.speed_m_s):g} km/h: a wheelset reaches the flange "
                         f"clearance ({config.flange_clearance_m * 1e3:g} mm) with probability {probability:.2g}")
    if lines:
        warnings.warn(f"the linear model has left its range (constant conicity, no flange contact) in "
                      f"{len(lines)} ride{'s' if len(lines) > 1 else ''}: {'; '.join(lines[:3])}"
                      f"{'; ...' if len(lines) > 3 else ''}; the nonlinear car (railcar hunting) has the flange",
                      ModelRangeWarning, stacklevel=3)
    return tuple(lines)


def ride_steps(config: RideConfig) -> int:
    """The ``progress`` steps of :func:`run_ride`: one per controller and speed, one per active
    controller for the equal-force ride.

    An active controller that cannot be designed or whose stationary ride is unstable has no
    equal-force ride, and reports one step fewer.

    Parameters
    ----------
    config : RideConfig
        The ride's settings.

    Returns
    -------
    int
        ``len(speeds_m_s) * len(controllers)`` plus the number of controllers other than
        ``passive``.
    """
    active = sum(1 for name in config.controllers if name != "passive")
    return len(config.speeds_m_s) * len(config.controllers) + active
