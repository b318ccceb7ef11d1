"""Robustness over uncertain vehicles and speeds (``railcar robustness``).

Every controller is designed once, on the nominal vehicle at the design speed, and kept fixed; each
seeded sample of the uncertainty model (:mod:`railcar.vehicle.uncertainty`) is then a vehicle in
service, on which each controller is judged at each speed of the sweep:

* ``stable`` and ``max_real_eigenvalue_per_s``: the continuous closed loop with the hardware's
  actuators (the eps-robust loop for a sliding-manifold design);
* ``sampled_spectral_radius``: the loop through the digital implementation (active controllers);
* ``eps_0_s`` and ``eps_margin`` (sliding-manifold designs): Theorem 1's eps_0 on the sample's
  design plant (ideal for the paper's designs, with the actuators for the constrained one), and its
  ratio to the design's eps (below one: the design's eps is already too large), with
  ``eps_scan_status`` (``boundary``; ``stable_throughout``: no eps_0 up to the scan's upper end;
  ``unstable_at_lowest``);
* H2 figures without simulation: the stationary rms of the wheelset displacements, the floor
  lateral acceleration and the force when every wheelset takes an independent unit white force
  (two-sided intensity 1 N^2 s), from the Lyapunov equation of the closed loop;
* with ``ride_track``: the ride on that track (:func:`railcar.evaluation.ride.ride_response`);
* with ``nonlinear`` (on the rows of the first speed: it does not depend on the judging speed):
  ``nonlinear_critical_speed_m_s``, the sample's nonlinear critical speed with the controller, found
  as ``railcar hunting`` finds it (:func:`railcar.studies.hunting.search_nonlinear_critical`, the same
  function): the passive car started hunting at the top of the search range, the speed lowered in
  steps (each from the state of the speed above while that one hunts), the controller run through the
  hardware (sampled, delayed, noisy, limited; ``sampled=False``: continuous with the force limit),
  then a bisection between the lowest hunting speed and the one below it: the lowest speed at which
  the car keeps a limit cycle, to within ``nonlinear_step_m_s / 2**nonlinear_bisection_steps`` (the
  car hunts at the value and comes to rest that much below it). ``nonlinear_critical_status`` says
  ``bracketed``; ``hunting_at_lowest`` (the car still hunts at the lowest speed of the range: its
  critical speed is at or below it, the value); ``no_hunting`` (it hunts at no speed of the range: the
  value is ``None``); ``failed`` (the simulation could not be run; ``nonlinear_error`` says why).
  Summarised by its percentiles (those that fall among the cars outside the range are ``None`` and
  said) and the fraction of cars that hunt below the design speed (the fleet engineer's "how many of
  our worn cars hunt below the line speed?").

Then, at the first speed: a worst-case search per controller (the corners of the uncertainty box,
then Powell's method on the largest closed-loop real part from the three worst points found), and
on the nominal vehicle each controller's closed-loop critical speed against the passive one, for
the design kept fixed and for a design scheduled with speed, and a stability map over conicity
and speed.

Every stage runs here, on local processes or on a Dask cluster (:mod:`railcar.parallel`): the
designs (one task per controller), the samples (:data:`CHUNK_SAMPLES` per task), then the
worst-case searches, the critical speeds (fixed and scheduled apart) and the stability maps (one
task each per controller). Each finished sample is appended to ``samples.jsonl`` in the output
folder, so a killed sweep, or one whose cluster lost its workers, resumes where it stopped
(``resume=True``) and repeats and loses nothing that had finished.

Memory of the client. With an output folder the rows are not kept: the summaries come from one
pass over the store in sample order (:class:`RowTally`), which keeps of each row only the figures
whose percentiles it reports (at most ``len(PERCENTILE_METRICS)``; three for the passive car with
the H2 figures) and, at the first speed, its largest real part and its sample's number, 8 bytes
each, and of each sample the place of its line in the store (8 bytes): at most
:data:`FOLDER_ROW_BYTES` a row. The table is written by another pass, a row at a time. The sample
table itself (its values and its points of the unit cube, 2 x 8 bytes per parameter and sample)
stays. Without a folder every row is kept as a dict (about 1.4 KiB; :data:`ROW_BYTES` with its
share of the rest), and the memory check says to give a folder for a sweep too large for that.
"""

from __future__ import annotations

import hashlib
import heapq
import json
import os
import secrets
import warnings
from array import array
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.optimize

from ..controllers import (
    Controller,
    PassiveController,
    SlidingManifoldController,
    case_labels,
    controller_case,
    sampled_loop,
    scan_eps,
)
from ..controllers.track_design import TrackDesign
from ..dynamics import FLOOR_ACCELERATIONS, PAPER_SPEED_M_S, build_plant, critical_speed
from ..dynamics.plant import APPLIED_FORCES, PLAUSIBLE_SPEED_M_S, RailcarPlant
from ..errors import DesignError, ExperimentError, RailcarError, StoredResultWarning
from ..evaluation import DEFAULT_HARDWARE, Hardware
from ..excitation.track import DEFAULT_TRACK
from ..lti.stochastic import stability_and_covariance
from ..memory import check_fits, format_count
from ..parallel import check_scheduler_address, check_workers, run_tasks
from ..units import as_integer, as_speed, kmh_to_m_s, m_s_to_kmh
from ..vehicle import SampleSet, UncertaintyModel, VehicleParameters, load_uncertainty
from .designs import design_controller, evaluation_plant
from .hunting import HuntingConfig, search_nonlinear_critical
from .ride import design_track_named, speed_tuple

__all__ = [
    "DEFAULT_ROBUSTNESS_CONTROLLERS",
    "H2_METRICS",
    "MAX_REAL",
    "METRICS",
    "NONLINEAR_CRITICAL",
    "PERCENTILE_METRICS",
    "RIDE_METRICS",
    "Metric",
    "RobustnessConfig",
    "RobustnessResult",
    "RowTally",
    "SweepStore",
    "closed_loop_critical_speed",
    "evaluate_vehicle",
    "nonlinear_critical_speed",
    "robustness_steps",
    "run_robustness",
    "stability_map",
]

#: The controllers judged by default: the paper's two designs, the baselines that design quickly.
DEFAULT_ROBUSTNESS_CONTROLLERS = ("passive", "sliding-manifold@wheelset", "sliding-manifold@bogie", "lqg@wheelset",
                                  "skyhook@wheelset")
#: Samples per task sent to a worker (amortises the round trip; small enough to resume finely).
CHUNK_SAMPLES = 10
#: Samples per task with the nonlinear critical speeds (each a few seconds a controller): small enough
#: for the workers to end together and a resumed sweep to lose little.
NONLINEAR_CHUNK_SAMPLES = 2
#: The nonlinear critical speed's search range and resolution by default (m/s): from 100 to 500 km/h in
#: steps of 20 km/h, then 5 bisection steps (to 0.625 km/h). The range holds the passive car from the
#: most worn profiles of the default uncertainty model (conicity 0.4) to the least (0.05), and the
#: controllers' critical speeds set by their force limit; a car outside it is said, not guessed.
NONLINEAR_RANGE_M_S = (kmh_to_m_s(100.0), kmh_to_m_s(500.0))
NONLINEAR_STEP_M_S = kmh_to_m_s(20.0)
NONLINEAR_BISECTION_STEPS = 5
#: Stand-ins of the cars outside the search range in the percentiles (m/s): so far outside any speed that
#: a percentile interpolated with one of them is outside the range too, and said to be (not a number).
_BELOW_RANGE, _ABOVE_RANGE = -1e300, 1e300
#: A percentile interpolated between speeds of the range may round a few ulps past its end: still inside.
_RANGE_ROUNDING = 1e-9
#: Speeds of the closed-loop critical-speed search, m/s: a grid, then Brent's method, up to the
#: fastest plausible speed (above it the plant warns that the speed is probably km/h).
CRITICAL_SEARCH_M_S = (kmh_to_m_s(50.0), PLAUSIBLE_SPEED_M_S[1])
CRITICAL_GRID_STEP_M_S = kmh_to_m_s(20.0)
#: Evaluations of Powell's method per start of the worst-case search, and the starts.
WORST_CASE_EVALUATIONS = 300
WORST_CASE_STARTS = 3
#: Corners of the uncertainty box tried first by the worst-case search.
DEFAULT_CORNERS = 256
#: Percentiles reported for every metric.
PERCENTILES = (5, 50, 95)
STORE_NAME = "samples.jsonl"
#: Digits of a stored speed (km/h) compared on resume: JSON keeps a float's shortest repr exactly, so
#: this only absorbs the km/h conversion's rounding.
STORE_SPEED_DIGITS = 9
STORE_FORMAT = 3
#: Memory of one row of the table (controller, speed, sample) held in memory: a dict of about 25
#: numbers (measured at about 1.4 KiB) and its share of the summaries and the files written.
ROW_BYTES = 2048

Progress = Callable[[int], object]


@dataclass(frozen=True)
class Metric:
    """A figure of a row of the table: its key (in the row, the CSV's column, and the summary's
    ``<key>_percentiles``), its unit (SI; ``""`` for a pure number) and what it is."""

    key: str
    unit: str
    meaning: str

    @property
    def percentiles(self) -> str:
        """The summary's key of this figure's percentiles."""
        return f"{self.key}_percentiles"


MAX_REAL = Metric("max_real_eigenvalue_per_s", "1/s", "largest real part of the continuous closed loop's poles")
SAMPLED_RADIUS = Metric("sampled_spectral_radius", "", "spectral radius of the loop through the digital "
                        "implementation (below one: stable)")
EPS_0 = Metric("eps_0_s", "s", "Theorem 1's eps_0 on the sample's design plant")
EPS_MARGIN = Metric("eps_margin", "", "eps_0 over the design's eps (below one: the design's eps is too large)")
H2_WHEELSET = Metric("h2_wheelset_rms_m", "m", "largest stationary rms displacement of the wheelsets under unit "
                     "white forces (1 N^2 s) on every wheelset")
H2_FLOOR = Metric("h2_floor_acc_rms_m_s2", "m/s^2", "largest stationary rms lateral acceleration of the floor "
                  "points under the same forces")
H2_FORCE = Metric("h2_force_rms_n", "N", "largest stationary rms control force under the same forces")
RIDE_WZ = Metric("ride_wz_lateral", "", "ride: Sperling's lateral Wz at the worst floor point")
RIDE_N_MV = Metric("ride_n_mv", "", "ride: the comfort index N_MV at the worst floor point")
RIDE_RELATIVE = Metric("ride_wheelset_track_relative_rms_m", "m", "ride: largest rms wheelset displacement "
                       "relative to the track")
RIDE_FLANGE = Metric("ride_flange_contact_probability", "", "ride: largest probability of flange contact")
RIDE_FORCE = Metric("ride_control_force_rms_n", "N", "ride: largest rms control force")
NONLINEAR_CRITICAL = Metric("nonlinear_critical_speed_m_s", "m/s", "the lowest speed at which the nonlinear car, "
                            "started hunting, keeps a limit cycle (the module docstring)")
#: The H2 figures, from the closed loop's Lyapunov equation.
H2_METRICS = (H2_WHEELSET, H2_FLOOR, H2_FORCE)
#: The ride figures (``ride_<key>`` for each ``<key>`` of
#: :meth:`railcar.evaluation.ride.RideResponse.summary` taken).
RIDE_METRICS = (RIDE_WZ, RIDE_N_MV, RIDE_RELATIVE, RIDE_FLANGE, RIDE_FORCE)
#: The figures summarised by their percentiles, in the summary's order.
PERCENTILE_METRICS = (SAMPLED_RADIUS, EPS_0, EPS_MARGIN, *H2_METRICS, *RIDE_METRICS)
#: Every figure of a row.
METRICS = (MAX_REAL, *PERCENTILE_METRICS, NONLINEAR_CRITICAL)
#: Memory of one row of a sweep kept in a folder, at most: its figures for the percentiles, its
#: largest real part and its sample's number (8 bytes each), and its share of its sample's place in
#: the store (8 bytes); with the nonlinear car, its nonlinear critical speed (8 bytes) more.
FOLDER_ROW_BYTES = 8 * (len(PERCENTILE_METRICS) + 3)
NONLINEAR_ROW_BYTES = 8
#: What ``nonlinear_critical_status`` may say (the module docstring).
NONLINEAR_STATUSES = ("bracketed", "hunting_at_lowest", "no_hunting", "failed")


@dataclass(frozen=True)
class RobustnessConfig:
    """What to sweep (SI; speeds in m/s) and where to run it.

    Parameters
    ----------
    samples : int, optional
        The number of seeded uncertain vehicles, at least 1. Default 1000.
    seed : int, optional
        The seed of the samples, at least 0. Default 0.
    method : str, optional
        The sampling method, ``"latin-hypercube"`` or ``"monte-carlo"``
        (:meth:`~railcar.vehicle.uncertainty.UncertaintyModel.sample`, which checks it). Default
        ``"latin-hypercube"``.
    uncertainty : str or None, optional
        The uncertainty model: a bundled model's name or a TOML file
        (:func:`~railcar.vehicle.uncertainty.load_uncertainty`, read by :func:`run_robustness`).
        Default ``None``: the bundled default.
    controllers : tuple of str, optional
        The cases, as :func:`railcar.controllers.case_labels` takes them. Default
        :data:`DEFAULT_ROBUSTNESS_CONTROLLERS`.
    speeds_m_s : tuple of float or float, optional
        The speeds every sample is judged at, m/s (finite, positive), at least one; the first is
        the one of the worst-case search and the nonlinear critical speeds. A single number is the
        one speed (stored as a tuple of one, :func:`railcar.studies.ride.speed_tuple`). Default
        ``(PAPER_SPEED_M_S,)`` (300 km/h).
    design_speed_m_s : float, optional
        The speed the controllers are designed at, on the nominal vehicle, m/s (finite, positive).
        Default ``PAPER_SPEED_M_S``.
    hardware : Hardware, optional
        The actuators and digital implementation (:class:`~railcar.evaluation.hardware.Hardware`).
        Default ``DEFAULT_HARDWARE`` of :mod:`railcar.evaluation`.
    sampled : bool, optional
        Judge each active controller's loop through the digital implementation
        (``sampled_spectral_radius``), and run the nonlinear search through the hardware (else
        continuous with the force limit). Default ``True``.
    eps_margin : bool, optional
        Scan Theorem 1's eps_0 of each sample for the sliding-manifold designs (``eps_0_s``,
        ``eps_margin``). Default ``True``.
    covariance : bool, optional
        Compute the H2 figures (:data:`H2_METRICS`) from the closed loop's Lyapunov equation.
        Default ``True``.
    ride_track : str or None, optional
        A track spectrum's name or spectrum table file
        (:func:`~railcar.excitation.track.track_spectrum`) to judge each sample's ride on
        (:data:`RIDE_METRICS`). Default ``None``: no ride.
    design_track : str, optional
        What the methods that can be designed for a track are designed for: a track's name or
        file, or ``"paper"`` (:func:`railcar.studies.ride.design_track_named`). Default
        ``DEFAULT_TRACK`` (``"erri-low"``).
    robust_cars : int, optional
        Design each controller over this many seeded uncertain cars (seed 1, not the sweep's);
        not with ``critical_speeds``. Default 0: on the nominal car.
    worst_case : bool, optional
        Search each controller's worst case at the first speed. Default ``True``.
    corners : int, optional
        The corners of the uncertainty box the worst-case search tries first, at least 1. Default
        :data:`DEFAULT_CORNERS` (256).
    critical_speeds : bool, optional
        Find each controller's closed-loop critical speed on the nominal vehicle, designed once and
        scheduled with speed. Default ``True``.
    stability_map : bool, optional
        Map each controller's stability over conicity and speed on the nominal vehicle. Default
        ``True``.
    nonlinear : bool, optional
        Find each sample's nonlinear critical speed with each controller (the module
        docstring). Default ``False``.
    nonlinear_from_m_s : float, optional
        The lowest speed of that search, m/s, below ``design_speed_m_s``. Default
        ``NONLINEAR_RANGE_M_S[0]`` (100 km/h).
    nonlinear_to_m_s : float, optional
        The highest speed of the search, where the car starts hunting, m/s, at least
        ``design_speed_m_s``. Default ``NONLINEAR_RANGE_M_S[1]`` (500 km/h).
    nonlinear_step_m_s : float, optional
        The step the speed is lowered by, m/s (positive). Default ``NONLINEAR_STEP_M_S``
        (20 km/h).
    nonlinear_bisection_steps : int, optional
        The bisections after the steps, at least 0. Default ``NONLINEAR_BISECTION_STEPS`` (5).
    nonlinear_settle_s : float, optional
        How long each speed is run before it is measured, s (positive). Default
        ``HuntingConfig.settle_s`` (6 s).
    nonlinear_measure_s : float, optional
        How long each speed is measured, s (positive). Default ``HuntingConfig.measure_s`` (2 s).
    workers : int, optional
        Local worker processes, at least 1 (:func:`railcar.parallel.check_workers`). Default 1.
    scheduler : str or None, optional
        A Dask scheduler's address (``tcp://host:port``) to run on instead. Default ``None``:
        here.

    Raises
    ------
    railcar.errors.ExperimentError
        ``samples``, ``seed``, ``workers``, ``corners``, ``robust_cars`` or the bisection steps out
        of range or not integers, ``robust_cars`` with ``critical_speeds``, no speed, a design
        track that cannot be read or designed for, or (with ``nonlinear``) a search range, step or
        time that is not positive, or a range that does not hold the design speed above its
        lowest speed.
    railcar.errors.ParallelError
        More workers than this machine can usefully run, or a scheduler address of the wrong form.
    railcar.errors.DisturbanceError
        An unknown ride or design track name.
    railcar.errors.SpeedError
        A speed that is not a finite positive number.
    railcar.errors.ControllerSelectionError
        An unknown case.
    """

    samples: int = 1000
    seed: int = 0
    method: str = "latin-hypercube"
    uncertainty: str | None = None
    controllers: tuple[str, ...] = DEFAULT_ROBUSTNESS_CONTROLLERS
    speeds_m_s: tuple[float, ...] = (PAPER_SPEED_M_S,)
    design_speed_m_s: float = PAPER_SPEED_M_S
    hardware: Hardware = DEFAULT_HARDWARE
    sampled: bool = True
    eps_margin: bool = True
    covariance: bool = True
    ride_track: str | None = None
    #: what the methods that can be designed for a track are designed for: a track's name or file, or
    #: ``paper`` (:func:`railcar.studies.ride.design_track_named`)
    design_track: str = DEFAULT_TRACK
    #: design each controller over this many seeded uncertain cars (seed 1, not the sweep's:
    #: :mod:`railcar.controllers.robust_cars`); not with the closed-loop critical speeds, whose
    #: designs at every speed would each search over the cars
    robust_cars: int = 0
    worst_case: bool = True
    corners: int = DEFAULT_CORNERS
    critical_speeds: bool = True
    stability_map: bool = True
    #: each sample's nonlinear critical speed with each controller (the module docstring), searched from
    #: ``nonlinear_to_m_s`` down to ``nonlinear_from_m_s`` in steps of ``nonlinear_step_m_s``, each speed
    #: ``nonlinear_settle_s`` then measured ``nonlinear_measure_s`` (:class:`~railcar.studies.hunting.HuntingConfig`),
    #: then ``nonlinear_bisection_steps`` bisections
    nonlinear: bool = False
    nonlinear_from_m_s: float = NONLINEAR_RANGE_M_S[0]
    nonlinear_to_m_s: float = NONLINEAR_RANGE_M_S[1]
    nonlinear_step_m_s: float = NONLINEAR_STEP_M_S
    nonlinear_bisection_steps: int = NONLINEAR_BISECTION_STEPS
    nonlinear_settle_s: float = HuntingConfig.settle_s
    nonlinear_measure_s: float = HuntingConfig.measure_s
    workers: int = 1
    scheduler: str | None = None

    def __post_init__(self) -> None:
        as_integer("samples", self.samples, minimum=1, error=ExperimentError)
        as_integer("seed", self.seed, minimum=0, error=ExperimentError)
        as_integer("workers", self.workers, minimum=1, error=ExperimentError)
        check_workers(self.workers)
        if self.scheduler is not None:
            check_scheduler_address(self.scheduler)
        as_integer("corners", self.corners, minimum=1, error=ExperimentError)
        if self.ride_track is not None:
            from ..excitation.track import track_spectrum

            track_spectrum(self.ride_track)  # an unknown track is refused before the sweep, not in every sample
        design_track_named(self.design_track)  # an unknown track or a bad file is refused here
        as_integer("robust design cars", self.robust_cars, minimum=0, error=ExperimentError)
        if self.robust_cars and self.critical_speeds:
            raise ExperimentError(f"designs over {self.robust_cars} uncertain cars are not designed again at every "
                                  f"speed of the critical-speed search: give --no-speed-search too")
        object.__setattr__(self, "speeds_m_s", speed_tuple(self.speeds_m_s))
        object.__setattr__(self, "design_speed_m_s", as_speed(self.design_speed_m_s))
        object.__setattr__(self, "controllers", case_labels(self.controllers))
        if self.nonlinear:
            as_integer("nonlinear bisection steps", self.nonlinear_bisection_steps, minimum=0, error=ExperimentError)
            search = self.hunting_config()  # refuses a bad range, step or time in one line
            if not search.from_m_s < self.design_speed_m_s <= search.to_m_s:
                raise ExperimentError(
                    f"the nonlinear search from {m_s_to_kmh(search.from_m_s):g} to {m_s_to_kmh(search.to_m_s):g} km/h "
                    f"must hold the design speed {m_s_to_kmh(self.design_speed_m_s):g} km/h above its lowest speed: "
                    "else which cars hunt below it is not known")

    def hunting_config(self) -> HuntingConfig:
        """The settings of the nonlinear critical speed's search
        (:func:`~railcar.studies.hunting.search_nonlinear_critical`): the hunting study's, with this
        sweep's range, hardware and design speed, and nothing but the search.

        Returns
        -------
        HuntingConfig
            The search's settings (:class:`~railcar.studies.hunting.HuntingConfig`): the range,
            step and design speed in m/s, the settling and measuring times in s, the bisection
            steps, the hardware and ``sampled``; no compared runs, ramp or continuation.

        Raises
        ------
        railcar.errors.ExperimentError
            A range, step or time that is not positive, a highest speed not above the lowest, or
            negative bisection steps.
        """
        return HuntingConfig(from_m_s=self.nonlinear_from_m_s, to_m_s=self.nonlinear_to_m_s,
                             step_m_s=self.nonlinear_step_m_s, design_speed_m_s=self.design_speed_m_s,
                             hardware=self.hardware, settle_s=self.nonlinear_settle_s,
                             measure_s=self.nonlinear_measure_s, bisection_steps=self.nonlinear_bisection_steps,
                             sampled=self.sampled, compared=(), ramp=False, continuation=False)

    @property
    def chunk_samples(self) -> int:
        """Samples per task (:data:`CHUNK_SAMPLES`; :data:`NONLINEAR_CHUNK_SAMPLES` with the nonlinear car)."""
        return NONLINEAR_CHUNK_SAMPLES if self.nonlinear else CHUNK_SAMPLES

    def rows(self) -> int:
        """Rows of the table: one per sample, controller and speed.

        Returns
        -------
        int
            ``samples * len(controllers) * len(speeds_m_s)``.
        """
        return self.samples * len(self.controllers) * len(self.speeds_m_s)

    def memory_estimate_bytes(self, model: UncertaintyModel, in_folder: bool = False) -> float:
        """Memory the sweep needs in this process: the sample table (its values and its points of the
        unit cube, 8 bytes each) and the rows (:data:`ROW_BYTES` each held in memory,
        :data:`FOLDER_ROW_BYTES` each kept in a folder, ``in_folder``).

        With ``nonlinear``, each row takes :data:`NONLINEAR_ROW_BYTES` more.

        Parameters
        ----------
        model : UncertaintyModel
            The uncertainty model sampled (its number of parameters sizes the sample table).
        in_folder : bool, optional
            Whether the rows are kept in the sweep's folder rather than in memory. Default
            ``False``.

        Returns
        -------
        float
            The estimate, bytes.
        """
        row_bytes = (FOLDER_ROW_BYTES if in_folder else ROW_BYTES) + (NONLINEAR_ROW_BYTES if self.nonlinear else 0)
        return 2.0 * self.samples * len(model.names) * 8 + float(self.rows()) * row_bytes

    def check_memory(self, model: UncertaintyModel, in_folder: bool = False) -> None:
        """:class:`~railcar.errors.ExperimentError` when the sweep cannot fit in the memory available,
        its rows held in memory or, ``in_folder``, kept in the sweep's folder.

        Parameters
        ----------
        model : UncertaintyModel
            The uncertainty model sampled.
        in_folder : bool, optional
            Whether the rows are kept in the sweep's folder rather than in memory. Default
            ``False``.

        Raises
        ------
        railcar.errors.ExperimentError
            :meth:`memory_estimate_bytes` exceeds the share of the available memory a study may
            use (:func:`railcar.memory.check_fits`); the message says how to shrink the sweep.
        """
        def plural(count: int, noun: str) -> str:
            return f"{count} {noun}{'' if count == 1 else 's'}"

        advice = ": give fewer --samples" if in_folder else (
            ": give fewer --samples, or --out DIR to keep the rows in DIR/samples.jsonl instead of in memory")
        check_fits(self.memory_estimate_bytes(model, in_folder),
                   f"{format_count(self.samples)} samples of {plural(len(model.names), 'parameter')} and their "
                   f"{format_count(self.rows())} rows ({plural(len(self.controllers), 'controller')} x "
                   f"{plural(len(self.speeds_m_s), 'speed')} each)", ExperimentError, advice)

    def fingerprint(self, model: UncertaintyModel, nominal: VehicleParameters) -> str:
        """What the per-sample results depend on (not where they run): a resumed sweep must match.

        Parameters
        ----------
        model : UncertaintyModel
            The uncertainty model sampled.
        nominal : VehicleParameters
            The nominal vehicle the samples are drawn around.

        Returns
        -------
        str
            The first 16 hexadecimal digits of the SHA-256 of the settings, the model and the
            vehicle's values (not the workers, the scheduler, the worst-case search and its
            corners, the critical speeds or the stability maps; the nonlinear search only when
            ``nonlinear`` is on).
        """
        relevant = {"samples": self.samples, "seed": self.seed, "method": self.method,
                    "controllers": list(self.controllers), "speeds_m_s": list(self.speeds_m_s),
                    "design_speed_m_s": self.design_speed_m_s, "hardware": self.hardware.to_dict(),
                    "sampled": self.sampled, "eps_margin": self.eps_margin, "covariance": self.covariance,
                    "ride_track": self.ride_track, "design_track": self.design_track, "robust_cars": self.robust_cars,
                    "uncertainty": model.to_dict(),
                    "vehicle": nominal.as_dict()}
        if self.nonlinear:  # (a sweep without it keeps the fingerprint it had before)
            relevant["nonlinear"] = self.hunting_config().to_dict()
        return hashlib.sha256(json.dumps(relevant, sort_keys=True, default=str).encode()).hexdigest()[:16]


# --------------------------------------------------------------------------- one vehicle
def _loop_matrix(controller: Controller | None, plant: RailcarPlant):
    return (PassiveController(plant) if controller is None else controller).closed_loop(plant)


def _h2_rows(loop, plant: RailcarPlant, active: bool) -> tuple[np.ndarray, dict[str, slice]]:
    """The outputs of the H2 figures (wheelsets, floor points, forces) as rows of one matrix."""
    performance = list(loop.output_names["performance"])
    C = loop.C["performance"]
    groups = {H2_WHEELSET.key: [C[performance.index(f"y_{w}")] for w in "1234"],
              H2_FLOOR.key: [C[performance.index(n)] for n in FLOOR_ACCELERATIONS]}
    if active:
        groups[H2_FORCE.key] = ([C[performance.index(n)] for n in APPLIED_FORCES] if plant.actuator is not None
                                else list(loop.C["control"]))
    rows, where, start = [], {}, 0
    for key, group in groups.items():
        rows.extend(group)
        where[key] = slice(start, start + len(group))
        start += len(group)
    return np.array(rows), where


def evaluate_vehicle(vehicle: VehicleParameters, controllers: dict[str, Controller | None], config: RobustnessConfig
                     ) -> list[dict[str, Any]]:
    """One vehicle: a row per controller and speed (module docstring)."""
    rows = []
    spectrum = None
    if config.ride_track is not None:
        from ..excitation.track import track_spectrum

        spectrum = track_spectrum(config.ride_track)
    for speed in config.speeds_m_s:
        plants: dict[tuple[str, bool], RailcarPlant] = {}  # one plant per sensor layout, bare or actuated
        for name, controller in controllers.items():
            key = (controller_case(name).layout, controller is None)
            if key not in plants:
                plants[key] = evaluation_plant(name, vehicle, speed, config.hardware)
            plant = plants[key]
            loop = _loop_matrix(controller, plant)
            if config.covariance:  # one Schur form gives both the poles' real parts and the covariance
                outputs, where = _h2_rows(loop, plant, controller is not None)
                abscissa, covariance = stability_and_covariance(loop.A, loop.B["disturbance"], outputs)
            else:
                abscissa, covariance = loop.spectral_abscissa, None
            row: dict[str, Any] = {"controller": name, "speed_km_h": m_s_to_kmh(speed),
                                   "stable": bool(abscissa < 0.0), MAX_REAL.key: float(abscissa)}
            if config.sampled and controller is not None:
                row[SAMPLED_RADIUS.key] = float(sampled_loop(controller, config.hardware.implementation,
                                                             plant).spectral_radius)
            if config.eps_margin and isinstance(controller, SlidingManifoldController):
                case = controller_case(name)
                ideal = build_plant(vehicle, speed, case.layout)  # the scan runs on the plant the design was made for
                scan = scan_eps(controller, plant=config.hardware.plant(ideal) if case.entry.with_actuators else ideal)
                row["eps_scan_status"] = scan.status
                row[EPS_0.key] = scan.eps_0
                row[EPS_MARGIN.key] = None if scan.eps_0 is None else scan.eps_0 / controller.eps
            if config.covariance:
                variances = np.diag(covariance) if covariance is not None else None
                for metric in H2_METRICS:
                    if metric is H2_FORCE and controller is None:
                        row[metric.key] = 0.0 if variances is not None else None
                    elif variances is not None:
                        row[metric.key] = float(np.sqrt(np.max(variances[where[metric.key]])))
                    else:
                        row[metric.key] = None
            if spectrum is not None:
                from ..evaluation.ride import ride_response

                summary = ride_response(controller, plant, spectrum, points=600).summary() if row["stable"] else {}
                for metric in RIDE_METRICS:
                    row[metric.key] = summary.get(metric.key.removeprefix("ride_"))
            rows.append(row)
    if config.nonlinear:  # on the first speed's rows, which come first, in the order of the controllers
        for row, controller in zip(rows, controllers.values(), strict=False):
            row.update(nonlinear_critical_speed(vehicle, controller, config))
    return rows


def nonlinear_critical_speed(vehicle: VehicleParameters, controller: Controller | None, config: RobustnessConfig
                             ) -> dict[str, Any]:
    """The nonlinear critical speed of ``vehicle`` with ``controller`` (``None``: passive) as a row's
    figures: :data:`NONLINEAR_CRITICAL` and ``nonlinear_critical_status`` (the module docstring), and
    ``nonlinear_error`` when the simulation failed (the sample's other figures are kept)."""
    try:
        found = search_nonlinear_critical(vehicle, config.hunting_config(), controller)
    except RailcarError as error:
        return {NONLINEAR_CRITICAL.key: None, "nonlinear_critical_status": "failed",
                "nonlinear_error": " ".join(str(error).split())}
    if found.critical_speed_m_s is None:
        status = "no_hunting"
    else:
        status = "bracketed" if found.bracket_m_s is not None else "hunting_at_lowest"
    return {NONLINEAR_CRITICAL.key: found.critical_speed_m_s, "nonlinear_critical_status": status}


@dataclass(frozen=True)
class _Context:
    nominal: VehicleParameters
    samples: SampleSet
    controllers: dict[str, Controller | None]
    config: RobustnessConfig


def _evaluate_chunk(context: _Context, indices: Sequence[int]) -> list[tuple[int, list[dict[str, Any]]]]:
    out = []
    for index in indices:
        values = context.samples.changes(index)
        try:
            rows = evaluate_vehicle(context.samples.vehicle(context.nominal, index), context.controllers,
                                    context.config)
        except RailcarError as error:  # a sample outside what the model can build: say so, keep going
            rows = [{"controller": name, "speed_km_h": m_s_to_kmh(v), "stable": None, "error": str(error)}
                    for v in context.config.speeds_m_s for name in context.controllers]
        out.append((index, [{"sample": index} | row | {f"param_{k}": v for k, v in values.items()} for row in rows]))
    return out


# --------------------------------------------------------------------------- the store
class SweepStore:
    """``samples.jsonl``: a header line (format and fingerprint), then one line per finished sample
    (``{"sample": i, "rows": [...]}``), appended and flushed as each finishes.

    On resume every line is checked: a JSON object for a sample of the sweep, not seen before, whose
    rows are that sample's, one for each of ``expected`` (controller, speed in km/h). A line that is
    not (a line cut off by a kill, or damaged) is left out, its sample evaluated again, and said in
    a :class:`~railcar.errors.StoredResultWarning`; the good lines after it are kept.

    The rows are not kept in memory: the store remembers where each sample's line starts (8 bytes a
    sample) and reads the line again when asked (:meth:`rows`, :meth:`iter_rows`). The file is read
    line by line, never whole."""

    def __init__(self, folder: str | os.PathLike[str], fingerprint: str, resume: bool,
                 expected: Sequence[tuple[str, float]] = (), samples: int | None = None) -> None:
        self.folder = Path(folder)
        self.path = self.folder / STORE_NAME
        self.fingerprint = fingerprint
        self.expected = {(name, round(float(speed), STORE_SPEED_DIGITS)) for name, speed in expected}
        self.samples = samples
        self._offsets = array("q")  # per sample, where its line starts in the file (-1: not finished)
        self._finished = 0
        self.rejected: list[str] = []
        if resume:
            check_resumable(self.folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        if self.path.exists():
            if not resume:
                raise ExperimentError(f"{os.fspath(self.folder)!r} already holds a sweep ({STORE_NAME}): resume it "
                                      "with --resume, or give another --out")
            self._read()
        else:
            with open(self.path, "w", encoding="utf-8") as stream:
                stream.write(json.dumps({"railcar_robustness": STORE_FORMAT, "fingerprint": fingerprint}) + "\n")

    def __len__(self) -> int:
        """The samples finished."""
        return self._finished

    def __contains__(self, index: object) -> bool:
        return isinstance(index, int) and 0 <= index < len(self._offsets) and self._offsets[index] >= 0

    def indices(self) -> Iterator[int]:
        """The finished samples, in order."""
        return (index for index, offset in enumerate(self._offsets) if offset >= 0)

    def _place(self, index: int, offset: int) -> None:
        if index >= len(self._offsets):
            self._offsets.extend([-1] * (index + 1 - len(self._offsets)))
        if self._offsets[index] < 0:
            self._finished += 1
        self._offsets[index] = offset

    def rows(self, index: int) -> list[dict[str, Any]]:
        """The rows of finished sample ``index``, read from the file."""
        with open(self.path, "rb") as stream:
            return self._rows_at(stream, index)

    def _rows_at(self, stream: Any, index: int) -> list[dict[str, Any]]:
        stream.seek(self._offsets[index])
        return json.loads(stream.readline())["rows"]

    def iter_rows(self) -> Iterator[dict[str, Any]]:
        """Every finished row, by sample (a pass over the file: one sample's line in memory at a time)."""
        with open(self.path, "rb") as stream:
            for index in self.indices():
                yield from self._rows_at(stream, index)

    def _problem(self, line: str) -> int | str:
        """The line's sample, or what is wrong with it."""
        if not line.endswith("\n"):
            return "cut off (the line a killed run was writing)"
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            return "not JSON"
        if not isinstance(entry, dict) or not isinstance(entry.get("rows"), list):
            return "not a sample's line ({\"sample\": i, \"rows\": [...]})"
        index = entry.get("sample")
        if isinstance(index, bool) or not isinstance(index, int) or index < 0 or (
                self.samples is not None and index >= self.samples):
            return f"sample {index!r} is not one of this sweep's"
        if index in self:
            return f"sample {index} a second time"
        rows = entry["rows"]
        try:
            found = [(row["controller"], round(float(row["speed_km_h"]), STORE_SPEED_DIGITS)) for row in rows
                     if "stable" in row]
            others = sorted({row["sample"] for row in rows} - {index})
        except (KeyError, TypeError, ValueError):
            return f"sample {index}: a row without its controller, speed, sample or stability"
        if others:
            return f"sample {index}: rows of sample {others[0]}"
        if len(found) != len(rows) or len(set(found)) != len(found) or (self.expected and set(found) != self.expected):
            return (f"sample {index}: {len(rows)} rows, not one for each of the {len(self.expected)} controllers and "
                    f"speeds")
        return index

    def _read(self) -> None:
        """Check every line (class docstring), one at a time; rewrite the file without the bad ones."""
        bad: list[tuple[int, int]] = []  # (offset, length) of each line left out
        with open(self.path, "rb") as stream:
            first = stream.readline()
            try:
                header = json.loads(first)
            except (UnicodeDecodeError, json.JSONDecodeError):
                raise ExperimentError(f"{os.fspath(self.path)!r} is not a railcar sweep") from None
            if not isinstance(header, dict) or header.get("railcar_robustness") != STORE_FORMAT or header.get(
                    "fingerprint") != self.fingerprint:
                raise ExperimentError(f"the sweep in {os.fspath(self.folder)!r} was made with other settings "
                                      "(vehicle, uncertainty, samples, seed, controllers, speeds or hardware): give "
                                      "another --out")
            offset = len(first)
            for number, raw in enumerate(stream, start=2):
                try:
                    found = self._problem(raw.decode("utf-8"))
                except UnicodeDecodeError:
                    found = "not text (UTF-8)"
                if isinstance(found, str):
                    self.rejected.append(f"line {number}: {found}")
                    bad.append((offset, len(raw)))
                else:
                    self._place(found, offset)
                offset += len(raw)
        if bad:
            self._rewrite_without(bad)
            shown = "; ".join(self.rejected[:3]) + ("; ..." if len(self.rejected) > 3 else "")
            plural = len(self.rejected) > 1
            warnings.warn(f"{len(self.rejected)} line{'s' if plural else ''} of {os.fspath(self.path)!r}"
                          f" could not be used and {'are' if plural else 'is'} evaluated again "
                          f"({shown})", StoredResultWarning, stacklevel=3)

    def _rewrite_without(self, bad: list[tuple[int, int]]) -> None:
        """The file again without the lines at ``bad`` (offset, length), all or nothing: the good
        lines, in their order, copied one at a time to a temporary file renamed over it."""
        temporary = self.folder / f".{STORE_NAME}.{secrets.token_hex(6)}.part"
        starts = np.array([start for start, _ in bad], dtype=np.int64)
        removed = np.cumsum([length for _, length in bad], dtype=np.int64)
        try:
            with open(self.path, "rb") as source, open(temporary, "wb") as target:
                offset, skip = 0, {start for start, _ in bad}
                for raw in source:
                    if offset not in skip:
                        target.write(raw)
                    offset += len(raw)
            os.replace(temporary, self.path)
        except BaseException:
            if temporary.exists():
                temporary.unlink()
            raise
        offsets = np.frombuffer(self._offsets, dtype=np.int64).copy()
        kept = offsets >= 0
        before = np.searchsorted(starts, offsets[kept])  # the bad lines ahead of each good one
        offsets[kept] -= np.concatenate([[0], removed])[before]
        self._offsets = array("q", offsets.tobytes())

    def append(self, index: int, rows: list[dict[str, Any]]) -> None:
        """Sample ``index``'s rows, as one line at the end of the file, flushed."""
        line = (json.dumps({"sample": index, "rows": rows}) + "\n").encode("utf-8")
        with open(self.path, "ab") as stream:
            offset = stream.seek(0, os.SEEK_END)
            stream.write(line)
            stream.flush()
        self._place(index, offset)


class _RowsInMemory:
    """The rows of a sweep without a folder: every sample's, held (the counterpart of :class:`SweepStore`)."""

    def __init__(self) -> None:
        self._rows: dict[int, list[dict[str, Any]]] = {}

    def __len__(self) -> int:
        return len(self._rows)

    def __contains__(self, index: object) -> bool:
        return index in self._rows

    def append(self, index: int, rows: list[dict[str, Any]]) -> None:
        self._rows[index] = rows

    def iter_rows(self) -> Iterator[dict[str, Any]]:
        for index in sorted(self._rows):
            yield from self._rows[index]


def check_resumable(folder: str | os.PathLike[str]) -> None:
    """:class:`~railcar.errors.ExperimentError` unless ``folder`` holds a sweep to resume."""
    if not (Path(folder) / STORE_NAME).is_file():
        raise ExperimentError(f"--resume: no sweep in {os.fspath(folder)!r} to resume")


# --------------------------------------------------------------------------- speeds and maps
def _abscissa(controller: Controller | None, name: str, vehicle: VehicleParameters, speed: float,
              hardware: Hardware) -> float:
    return _loop_matrix(controller, evaluation_plant(name, vehicle, speed, hardware)).spectral_abscissa


def closed_loop_critical_speed(name: str, vehicle: VehicleParameters, hardware: Hardware,
                               controller: Controller | None = None, scheduled: bool = False,
                               design_track: TrackDesign | None = None) -> dict[str, Any]:
    """The lowest speed at which the closed loop loses stability, for ``controller`` kept fixed or,
    ``scheduled``, designed again at every speed of the search: a grid of
    :data:`CRITICAL_GRID_STEP_M_S` over :data:`CRITICAL_SEARCH_M_S`, then Brent's method (fixed) or a
    bisection on the sign (scheduled, :func:`_bisect`) between the last stable and the first unstable
    speed.

    A scheduled design that fails at a speed (:class:`~railcar.errors.DesignError`) says nothing about
    stability: the speed and the error are recorded and the search goes on (the grid with its next
    speed, the bisection with a neighbouring one). The entry holds ``critical_speed_km_h`` (``None``
    when there is none) and ``critical_bracket_km_h`` (the stable and the unstable speed it lies
    between), or why there is none: ``unstable_at_km_h`` (the lowest speed judged is unstable),
    ``stable_up_to_km_h`` (stable at every speed judged, up to this one) or ``design_fails_at_km_h``
    (no speed of the grid could be designed); and ``design_failures``, each ``{"speed_km_h", "error"}``
    in the order met, apart from the critical speed. A scheduled design is made for ``design_track``
    where its method can be (:func:`~railcar.studies.designs.design_controller`)."""
    low, high = CRITICAL_SEARCH_M_S
    failures: list[dict[str, Any]] = []

    def abscissa(speed: float) -> float:
        design = design_controller(name, vehicle, speed, hardware, design_track) if scheduled else controller
        return _abscissa(design, name, vehicle, speed, hardware)

    def judged(speed: float) -> float | None:
        """The loop's largest real part at ``speed``, ``None`` (recorded) where the design fails."""
        try:
            return abscissa(speed)
        except DesignError as error:
            if not scheduled:
                raise
            failures.append({"speed_km_h": m_s_to_kmh(float(speed)), "error": " ".join(str(error).split())})
            return None

    grid = np.linspace(low, high, int(np.ceil((high - low) / CRITICAL_GRID_STEP_M_S)) + 1)
    entry: dict[str, Any] = {"critical_speed_km_h": None, "scheduled": scheduled}
    stable_speed = None  # the highest speed judged stable so far
    for speed in grid:
        value = judged(float(speed))
        if value is None:
            continue
        if value >= 0:
            if stable_speed is None:
                entry["unstable_at_km_h"] = m_s_to_kmh(float(speed))
            elif scheduled:
                crossing, bracket = _bisect(judged, stable_speed, float(speed))
                entry["critical_speed_km_h"] = m_s_to_kmh(crossing)
                entry["critical_bracket_km_h"] = [m_s_to_kmh(bracket[0]), m_s_to_kmh(bracket[1])]
            else:
                crossing = scipy.optimize.brentq(abscissa, stable_speed, speed, xtol=1e-3)
                entry["critical_speed_km_h"] = m_s_to_kmh(float(crossing))
                entry["critical_bracket_km_h"] = [m_s_to_kmh(stable_speed), m_s_to_kmh(float(speed))]
            break
        stable_speed = float(speed)
    else:
        if stable_speed is not None:
            entry["stable_up_to_km_h"] = m_s_to_kmh(stable_speed)
        else:
            entry["design_fails_at_km_h"] = m_s_to_kmh(float(grid[0]))
    entry["design_failures"] = failures
    return entry


#: Speeds a bisection tries when its design fails at the midpoint, in eighths of its bracket from the midpoint.
BISECTION_RETRY_EIGHTHS = (1, -1, 2, -2, 3, -3)


def _bisect(function: Callable[[float], float | None], low: float, high: float, tolerance: float = 0.05
            ) -> tuple[float, tuple[float, float]]:
    """Bisection on the sign between a stable ``low`` and an unstable ``high`` (a scheduled design's
    abscissa is not continuous in speed), to ``tolerance`` m/s; returns the crossing and its bracket.
    ``function`` gives ``None`` where the design fails: the bisection then tries the speeds
    :data:`BISECTION_RETRY_EIGHTHS` of the bracket from the midpoint, and when every one fails it stops
    with the bracket it has."""
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        for speed in [middle] + [middle + k * (high - low) / 8 for k in BISECTION_RETRY_EIGHTHS]:
            value = function(speed)
            if value is not None:
                break
        else:
            break  # no speed tried in the bracket could be designed: it is as narrow as it gets
        low, high = (speed, high) if value < 0 else (low, speed)
    return 0.5 * (low + high), (low, high)


def stability_map(name: str, controller: Controller | None, nominal: VehicleParameters, hardware: Hardware,
                  conicities: np.ndarray, speeds_m_s: np.ndarray) -> np.ndarray:
    """The largest closed-loop real part (1/s) over conicity (rows) and speed (columns)."""
    out = np.empty((len(conicities), len(speeds_m_s)))
    for i, gamma in enumerate(conicities):
        vehicle = nominal.replace(gamma=float(gamma))
        for j, speed in enumerate(speeds_m_s):
            out[i, j] = _abscissa(controller, name, vehicle, float(speed), hardware)
    return out


def _worst_case(name: str, controller: Controller | None, model: UncertaintyModel, nominal: VehicleParameters,
                config: RobustnessConfig, starts: list[np.ndarray]) -> dict[str, Any]:
    speed = config.speeds_m_s[0]

    def objective(unit: np.ndarray) -> float:
        unit = np.clip(unit, 0.0, 1.0)
        values = dict(zip(model.names, model.values_at(nominal, unit), strict=True))
        try:
            return _abscissa(controller, name, nominal.replace(**values), speed, config.hardware)
        except RailcarError:
            return -np.inf

    corners = model.corners(seed=config.seed, limit=config.corners)
    scores = [(objective(c), c) for c in corners] + [(objective(s), s) for s in starts]
    scores.sort(key=lambda item: -item[0])
    best_value, best_point = scores[0]
    for _, point in scores[:WORST_CASE_STARTS]:
        fit = scipy.optimize.minimize(lambda u: -objective(u), point, method="Powell",
                                      bounds=[(0.0, 1.0)] * len(point),
                                      options={"maxfev": WORST_CASE_EVALUATIONS, "xtol": 1e-3})
        if -fit.fun > best_value:
            best_value, best_point = float(-fit.fun), np.clip(fit.x, 0.0, 1.0)
    values = model.values_at(nominal, best_point)
    return {MAX_REAL.key: float(best_value), "stable": bool(best_value < 0),
            "parameters": {k: float(v) for k, v in zip(model.names, values, strict=True)},
            "corners_tried": len(corners)}


# --------------------------------------------------------------------------- the summaries
class _Tally:
    """One controller at one speed, as the rows pass by sample: counts, the worst row, and the
    figures whose percentiles are reported (8 bytes each). A row's sampled loop is stable when its
    spectral radius is at most ``stable_radius``: its slowest mode decays at the required rate
    (``exp(-MIN_DECAY_RATE_PER_S h)``, :class:`RowTally`) or faster."""

    def __init__(self, first_speed: bool, stable_radius: float = 1.0, config: RobustnessConfig | None = None) -> None:
        self.stable_radius = stable_radius
        # With the nonlinear car (at the first speed): every judged row's critical speed, the cars outside the
        # search range as _BELOW_RANGE or _ABOVE_RANGE, and the counts of each status.
        self.nonlinear = config if config is not None and config.nonlinear and first_speed else None
        self.critical = array("d")
        self.nonlinear_statuses: dict[str, int] = {}
        self.rows = self.judged = self.stable = self.sampled_stable = 0
        self.worst: float | None = None
        self.worst_sample: int | None = None
        self.values: dict[str, array] = {metric.key: array("d") for metric in PERCENTILE_METRICS}
        self.statuses: dict[str, int] = {}
        # At the first speed: every judged row's largest real part and sample (histogram, worst-case starts).
        self.abscissae: array | None = array("d") if first_speed else None
        self.samples: array | None = array("q") if first_speed else None

    def add(self, row: dict[str, Any]) -> None:
        self.rows += 1
        if row.get("stable") is None:
            return
        self.judged += 1
        self.stable += bool(row["stable"])
        value = row[MAX_REAL.key]
        if self.worst is None or value > self.worst:  # the first of equal values, as max() keeps
            self.worst, self.worst_sample = value, row["sample"]
        for key, values in self.values.items():
            if row.get(key) is not None:
                values.append(row[key])
        if row.get("eps_scan_status") is not None:
            self.statuses[row["eps_scan_status"]] = self.statuses.get(row["eps_scan_status"], 0) + 1
        radius = row.get(SAMPLED_RADIUS.key)
        if radius is not None and radius < 1 and radius <= self.stable_radius:
            self.sampled_stable += 1
        if self.abscissae is not None and self.samples is not None:
            self.abscissae.append(value)
            self.samples.append(row["sample"])
        if self.nonlinear is not None and row.get("nonlinear_critical_status") is not None:
            status = row["nonlinear_critical_status"]
            self.nonlinear_statuses[status] = self.nonlinear_statuses.get(status, 0) + 1
            stand_in = {"hunting_at_lowest": _BELOW_RANGE, "no_hunting": _ABOVE_RANGE}
            if status in stand_in:
                self.critical.append(stand_in[status])
            elif status == "bracketed":
                self.critical.append(row[NONLINEAR_CRITICAL.key])

    def summary(self) -> dict[str, Any]:
        judged = self.judged
        entry: dict[str, Any] = {
            "samples": self.rows, "fraction_stable": self.stable / judged if judged else None,
            "worst_max_real_eigenvalue": self.worst, "worst_sample": self.worst_sample,
            "failed_samples": self.rows - judged,
        }
        for metric in PERCENTILE_METRICS:
            values = np.frombuffer(self.values[metric.key], dtype=float) if self.values[metric.key] else None
            if values is not None:
                entry[metric.percentiles] = {f"p{p}": float(np.percentile(values, p)) for p in PERCENTILES}
        if self.statuses:  # eps_0's percentiles are over the samples where the scan found it
            entry["eps_scan_status_counts"] = {status: self.statuses[status] for status in sorted(self.statuses)}
        if SAMPLED_RADIUS.percentiles in entry:
            entry["fraction_sampled_stable"] = self.sampled_stable / judged
        if self.nonlinear is not None:
            entry.update(self._nonlinear_summary())
        return entry

    def _nonlinear_summary(self) -> dict[str, Any]:
        """The nonlinear critical speeds' percentiles (``None`` for one that falls among the cars
        outside the search range, and said in ``nonlinear_percentiles_outside_range``), the counts of
        each status, and the fraction of the cars judged (not failed) that hunt below the design speed:
        those whose critical speed is below it, with those still hunting at the lowest speed of the
        range (below the design speed, :class:`RobustnessConfig`)."""
        config = self.nonlinear
        assert config is not None
        low, high = config.nonlinear_from_m_s, config.nonlinear_to_m_s
        values = np.frombuffer(self.critical, dtype=float) if self.critical else np.empty(0)
        counts = {status: self.nonlinear_statuses[status] for status in NONLINEAR_STATUSES
                  if status in self.nonlinear_statuses}
        entry: dict[str, Any] = {"nonlinear_critical_status_counts": counts}
        percentiles: dict[str, float | None] = {}
        outside: dict[str, str] = {}
        for p in PERCENTILES:
            value = float(np.percentile(values, p)) if values.size else None
            if value is not None and not low * (1 - _RANGE_ROUNDING) <= value <= high * (1 + _RANGE_ROUNDING):
                outside[f"p{p}"] = "below" if value < low else "above"
                value = None
            percentiles[f"p{p}"] = value
        entry[NONLINEAR_CRITICAL.percentiles] = percentiles
        entry["nonlinear_percentiles_outside_range"] = outside
        entry["nonlinear_search_range_m_s"] = [low, high]
        below = int(np.sum(values < config.design_speed_m_s))
        entry["fraction_nonlinear_hunting_below_design_speed"] = below / values.size if values.size else None
        return entry


class RowTally:
    """What the summaries need of the table, from one pass over its rows in sample order: per
    controller and speed the counts, the worst row, the figures of :data:`PERCENTILE_METRICS`
    (8 bytes each) and, at the first speed, every judged row's largest real part; the table's
    columns; the failed samples and their errors."""

    def __init__(self, config: RobustnessConfig, rows: Iterator[dict[str, Any]]) -> None:
        from ..controllers.base import MIN_DECAY_RATE_PER_S

        first = m_s_to_kmh(config.speeds_m_s[0])
        # A sampled loop is stable when it decays at MIN_DECAY_RATE_PER_S or faster: -ln(rho) / h >= that rate.
        stable_radius = float(np.exp(-MIN_DECAY_RATE_PER_S * config.hardware.implementation.sample_time))
        self.tallies = {(name, m_s_to_kmh(speed)): _Tally(m_s_to_kmh(speed) == first, stable_radius, config)
                        for speed in config.speeds_m_s for name in config.controllers}
        columns: dict[str, None] = {}
        self.failed: dict[int, str] = {}
        for row in rows:
            for key in row:
                if key not in columns:
                    columns[key] = None
            if "error" in row:
                self.failed[row["sample"]] = row["error"]
            tally = self.tallies.get((row["controller"], row["speed_km_h"]))
            if tally is not None:
                tally.add(row)
        self.columns = list(columns)

    def summary(self, controller: str, speed_km_h: float) -> dict[str, Any]:
        return self.tallies[(controller, speed_km_h)].summary()

    def abscissae(self, controller: str, speed_km_h: float) -> tuple[np.ndarray, np.ndarray]:
        """The largest real part (1/s) of every judged row of ``controller`` at the first speed, and
        its sample, by sample."""
        tally = self.tallies[(controller, speed_km_h)]
        if tally.abscissae is None or tally.samples is None:
            raise ExperimentError(f"only the first speed's largest real parts are kept, not {speed_km_h:g} km/h's")
        return (np.frombuffer(tally.abscissae, dtype=float) if tally.abscissae else np.empty(0),
                np.frombuffer(tally.samples, dtype=np.int64) if tally.samples else np.empty(0, dtype=np.int64))


# --------------------------------------------------------------------------- the sweep
@dataclass(frozen=True)
class RobustnessResult:
    """The sweep: its settings, the table of rows (held in memory, or read again from the sweep's
    ``samples.jsonl`` on each pass) and what one pass over it found (:class:`RowTally`), the worst
    cases, critical speeds and stability maps.

    Made by :func:`run_robustness`.

    Parameters
    ----------
    config : RobustnessConfig
        The sweep's settings.
    vehicle : VehicleParameters
        The nominal vehicle.
    model : UncertaintyModel
        The uncertainty model sampled.
    table : SweepStore or _RowsInMemory
        The rows: the sweep's store (:class:`SweepStore`) or, without an output folder, the rows
        held in memory. A row holds the sample, the controller, the speed (km/h), the figures of
        :data:`METRICS` (SI) and the sample's parameters (``param_<name>``).
    tally : RowTally
        What one pass over the rows found: the summaries, the first speed's largest real parts,
        the columns and the failed samples.
    worst_case : dict of str to dict, optional
        Per controller, its worst-case search at the first speed. Default empty.
    critical_speeds : dict of str to dict, optional
        Per controller, its critical speed on the nominal vehicle: ``critical_speed_km_h`` (km/h)
        and, for an active controller, the searches ``fixed`` (designed once) and ``scheduled``
        (designed again at every speed, for a method that can be) of
        :func:`closed_loop_critical_speed`. Default empty.
    stability_maps : dict of str to numpy.ndarray, optional
        Per controller, the largest closed-loop real part (1/s) over the conicities and speeds of
        ``map_axes``. Default empty.
    map_axes : tuple of numpy.ndarray or None, optional
        The stability maps' conicities (dimensionless) and speeds (m/s). Default ``None``: no map.
    resumed_samples : int, optional
        The samples found finished in the store when the sweep was resumed. Default 0.
    """

    config: RobustnessConfig
    vehicle: VehicleParameters
    model: UncertaintyModel
    table: SweepStore | _RowsInMemory = field(repr=False)
    tally: RowTally = field(repr=False)
    worst_case: dict[str, dict[str, Any]] = field(default_factory=dict)
    critical_speeds: dict[str, dict[str, Any]] = field(default_factory=dict)
    stability_maps: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    map_axes: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    resumed_samples: int = 0

    def iter_rows(self) -> Iterator[dict[str, Any]]:
        """Every row, by sample (from the store: one sample's rows in memory at a time).

        Returns
        -------
        iterator of dict
            The rows: sample, controller, speed (km/h) and the figures of :data:`METRICS` (SI),
            or a failed sample's ``error``, and the sample's parameters (``param_<name>``, SI).
        """
        return self.table.iter_rows()

    @property
    def rows(self) -> list[dict[str, Any]]:
        """Every row, by sample, in a list (about 1.4 KiB a row: for a large sweep kept in a folder,
        :meth:`iter_rows`)."""
        return list(self.iter_rows())

    def failed_samples(self) -> dict[int, str]:
        """The samples that could not be evaluated, each with its error.

        Returns
        -------
        dict of int to str
            Sample number to its error message.
        """
        return dict(self.tally.failed)

    def rows_for(self, controller: str, speed_km_h: float | None = None) -> list[dict[str, Any]]:
        """The rows of one controller at one speed, by sample.

        Parameters
        ----------
        controller : str
            A case label of ``config.controllers``.
        speed_km_h : float or None, optional
            The speed, km/h, as the rows hold it (compared exactly). Default ``None``: the first
            speed.

        Returns
        -------
        list of dict
            The rows (see :meth:`iter_rows`).
        """
        speed = m_s_to_kmh(self.config.speeds_m_s[0]) if speed_km_h is None else speed_km_h
        return [r for r in self.iter_rows() if r["controller"] == controller and r["speed_km_h"] == speed]

    def abscissae(self, controller: str) -> np.ndarray:
        """The largest closed-loop real part (1/s) of every judged sample of ``controller`` at the
        first speed, by sample.

        Parameters
        ----------
        controller : str
            A case label of ``config.controllers``.

        Returns
        -------
        numpy.ndarray of shape (judged,)
            The largest real parts, 1/s (the failed samples left out).
        """
        return self.tally.abscissae(controller, m_s_to_kmh(self.config.speeds_m_s[0]))[0]

    def summary(self, controller: str) -> dict[str, Any]:
        """One controller's summary: at the first speed, by speed, its worst case and critical speed.

        Parameters
        ----------
        controller : str
            A case label of ``config.controllers``.

        Returns
        -------
        dict
            ``controller``, the first speed's summary (counts, the worst row and the percentiles
            of :data:`PERCENTILE_METRICS`, SI), ``by_speed_km_h`` (each speed's summary keyed by
            its km/h), ``worst_case`` and ``critical_speed`` (``None`` when not searched).
        """
        out: dict[str, Any] = {}
        for speed in self.config.speeds_m_s:
            out[f"{m_s_to_kmh(speed):g}"] = self.tally.summary(controller, m_s_to_kmh(speed))
        first = out[f"{m_s_to_kmh(self.config.speeds_m_s[0]):g}"]
        return {"controller": controller, **first, "by_speed_km_h": out,
                "worst_case": self.worst_case.get(controller), "critical_speed": self.critical_speeds.get(controller)}

    def to_dict(self) -> dict[str, Any]:
        """The sweep's summary as JSON-ready data.

        Returns
        -------
        dict
            The setting (vehicle, uncertainty model, samples, seed, method, speeds and design
            speed in km/h, design track, robust cars, hardware), ``resumed_samples``,
            ``passive_critical_speed_km_h`` and ``controllers`` (each :meth:`summary`).
        """
        c = self.config
        return {"vehicle": self.vehicle.name, "uncertainty": self.model.to_dict(), "samples": c.samples,
                "seed": c.seed, "method": c.method, "speeds_km_h": [m_s_to_kmh(v) for v in c.speeds_m_s],
                "design_speed_km_h": m_s_to_kmh(c.design_speed_m_s), "design_track": c.design_track,
                "robust_cars": c.robust_cars, "hardware": c.hardware.to_dict(),
                "resumed_samples": self.resumed_samples,
                "passive_critical_speed_km_h": self.critical_speeds.get("passive", {}).get("critical_speed_km_h"),
                "controllers": [self.summary(name) for name in c.controllers]}

    def table_columns(self) -> list[str]:
        """The table's columns: every key of the rows, in the order they first appear.

        Returns
        -------
        list of str
            The column names.
        """
        return list(self.tally.columns)


def robustness_steps(config: RobustnessConfig) -> int:
    """The ``progress`` steps of :func:`run_robustness`: one per task of samples, then one per
    controller for each of the worst-case search, the critical speeds and the stability map asked
    for.

    Parameters
    ----------
    config : RobustnessConfig
        The sweep's settings.

    Returns
    -------
    int
        ``ceil(samples / chunk_samples)`` plus ``len(controllers)`` times the number of
        ``worst_case``, ``critical_speeds`` and ``stability_map`` that are on.
    """
    return int(np.ceil(config.samples / config.chunk_samples)) + len(config.controllers) * (
        int(config.worst_case) + int(config.critical_speeds) + int(config.stability_map))


@dataclass(frozen=True)
class _DesignContext:
    vehicle: VehicleParameters
    speed_m_s: float
    hardware: Hardware
    design_track: TrackDesign | None = None
    robust_cars: int = 0


def _design(context: _DesignContext, name: str) -> Controller | None:
    """One controller designed on the nominal vehicle at the design speed (a task)."""
    return design_controller(name, context.vehicle, context.speed_m_s, context.hardware, context.design_track,
                             context.robust_cars)


@dataclass(frozen=True)
class _StageContext:
    nominal: VehicleParameters
    model: UncertaintyModel
    config: RobustnessConfig
    controllers: dict[str, Controller | None]
    map_axes: tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class _Stage:
    """A task after the samples: ``kind`` (``worst_case``, ``passive`` critical speed, ``fixed`` or
    ``scheduled`` closed-loop critical speed, ``map``) for controller ``name``."""

    kind: str
    name: str
    starts: tuple[np.ndarray, ...] = ()


def _run_stage(context: _StageContext, stage: _Stage) -> Any:
    controller = context.controllers[stage.name]
    hardware = context.config.hardware
    if stage.kind == "worst_case":
        return _worst_case(stage.name, controller, context.model, context.nominal, context.config, list(stage.starts))
    if stage.kind == "passive":
        found = critical_speed(context.nominal)
        return {"critical_speed_km_h": None if found.speed_m_s is None else m_s_to_kmh(found.speed_m_s)}
    if stage.kind == "fixed":
        return closed_loop_critical_speed(stage.name, context.nominal, hardware, controller)
    if stage.kind == "scheduled":
        return closed_loop_critical_speed(stage.name, context.nominal, hardware, scheduled=True,
                                          design_track=design_track_named(context.config.design_track))
    conicities, speeds = context.map_axes
    return stability_map(stage.name, controller, context.nominal, hardware, conicities, speeds)


def _stages(config: RobustnessConfig, controllers: dict[str, Controller | None],
            starts: dict[str, tuple[np.ndarray, ...]]) -> list[_Stage]:
    """The tasks after the samples, the longest first: worst cases, scheduled critical speeds, maps,
    then the fixed critical speeds."""
    stages = []
    if config.worst_case:
        stages += [_Stage("worst_case", name, starts[name]) for name in controllers]
    if config.critical_speeds:
        stages += [_Stage("scheduled", name) for name, controller in controllers.items()
                   if controller is not None and controller_case(name).entry.schedulable]
    if config.stability_map:
        stages += [_Stage("map", name) for name in controllers]
    if config.critical_speeds:
        stages += [_Stage("passive" if controller is None else "fixed", name)
                   for name, controller in controllers.items()]
    return stages


def _where_kept(store: SweepStore | None, out_dir: str | os.PathLike[str] | None, resume: bool) -> str:
    """What became of the finished samples when the cluster is lost: kept in the store, or lost without one."""
    if store is not None:
        return (f"the {len(store)} finished samples are kept in {os.fspath(store.path)!r}: run the command again with "
                "--resume to continue")
    if out_dir is not None:
        again = " with --resume" if resume else ""
        return f"no sample of this run had finished (run it again{again} when the cluster has workers)"
    return "without --out nothing is kept (give --out DIR to keep the finished samples and resume)"


def run_robustness(vehicle: VehicleParameters, config: RobustnessConfig | None = None,
                   out_dir: str | os.PathLike[str] | None = None, resume: bool = False,
                   progress: Progress | None = None) -> RobustnessResult:
    """The sweep of the module docstring; with ``out_dir`` every finished sample is kept in its
    ``samples.jsonl`` (``resume`` continues one), and the summaries are read from it (the module
    docstring says what memory a row still takes).

    A sample the model cannot build (any :class:`~railcar.errors.RailcarError`) is a failed
    sample, kept with its error (:meth:`RobustnessResult.failed_samples`), not an error of the
    sweep, unless every sample fails.

    Parameters
    ----------
    vehicle : VehicleParameters
        The nominal vehicle: the controllers are designed on it, the samples drawn around it.
    config : RobustnessConfig or None, optional
        The settings. Default ``None``: ``RobustnessConfig()``.
    out_dir : str or os.PathLike or None, optional
        The folder whose ``samples.jsonl`` keeps every finished sample; made if it does not exist.
        Default ``None``: the rows are held in memory and nothing is kept.
    resume : bool, optional
        Continue the sweep stored in ``out_dir`` (its fingerprint must match). Default ``False``.
    progress : callable or None, optional
        Called with the number of steps done as the work advances (:func:`robustness_steps` in
        all). Default ``None``.

    Returns
    -------
    RobustnessResult
        The table of rows, its summaries, the worst cases, critical speeds and stability maps.

    Raises
    ------
    railcar.errors.UncertaintyError
        An uncertainty model that cannot be read, an unknown sampling method, or a model that
        does not fit the vehicle (:meth:`~railcar.vehicle.uncertainty.UncertaintyModel.sample`).
    railcar.errors.ExperimentError
        A sweep too large for the memory, ``resume`` without a stored sweep in ``out_dir``, a
        folder that already holds a sweep without ``resume``, a stored sweep of other settings,
        a design track that cannot be designed for, or every sample failing.
    railcar.errors.DesignError
        A controller that cannot be designed on the nominal vehicle.
    railcar.errors.ParallelError
        A cluster that cannot be reached or loses its workers (the message says where the
        finished samples are kept).
    """
    config = config or RobustnessConfig()
    model = load_uncertainty(config.uncertainty)
    config.check_memory(model, in_folder=out_dir is not None)
    if out_dir is not None and resume:
        check_resumable(out_dir)
    samples = model.sample(vehicle, config.samples, config.seed, config.method)
    store: SweepStore | None = None

    def on_workers(function: Callable[[Any, Any], Any], context: Any, tasks: Sequence[Any]) -> Iterator[Any]:
        """Every stage's tasks where the sweep runs; a lost cluster says where the store is (once it is open)."""
        return run_tasks(function, context, tasks, config.workers, config.scheduler,
                         lambda: _where_kept(store, out_dir, resume))

    designs = dict(on_workers(_design, _DesignContext(vehicle, config.design_speed_m_s, config.hardware,
                                                                 design_track_named(config.design_track),
                                                                 config.robust_cars),
                              config.controllers))
    controllers = {name: designs[k] for k, name in enumerate(config.controllers)}
    expected = [(name, m_s_to_kmh(speed)) for speed in config.speeds_m_s for name in config.controllers]
    store = (SweepStore(out_dir, config.fingerprint(model, vehicle), resume, expected, config.samples)
             if out_dir is not None else None)
    table: SweepStore | _RowsInMemory = store if store is not None else _RowsInMemory()
    resumed = len(table)
    todo = [i for i in range(config.samples) if i not in table]
    chunk = config.chunk_samples
    chunks = [todo[k:k + chunk] for k in range(0, len(todo), chunk)]
    if progress is not None and resumed:
        progress(int(np.ceil(resumed / chunk)))
    context = _Context(vehicle, samples, controllers, config)
    for _, results in on_workers(_evaluate_chunk, context, chunks):
        for index, rows in results:
            table.append(index, rows)
        if progress is not None:
            progress(1)
    tally = RowTally(config, table.iter_rows())
    if len(table) and len(tally.failed) == len(table):
        first = min(tally.failed)
        raise ExperimentError(f"all {len(tally.failed)} samples failed: the first, sample {first}: "
                              f"{tally.failed[first]}")
    first_speed = m_s_to_kmh(config.speeds_m_s[0])
    starts = {}
    for name in controllers:
        values, indices = tally.abscissae(name, first_speed)
        worst = heapq.nsmallest(WORST_CASE_STARTS, range(len(values)), key=lambda k, v=values: -v[k])
        starts[name] = tuple(samples.unit[int(indices[k])] for k in worst)
    axes = (np.linspace(0.05, 0.4, 15), np.linspace(kmh_to_m_s(100.0), kmh_to_m_s(500.0), 17))
    stages = _stages(config, controllers, starts)
    found: dict[tuple[str, str], Any] = {}
    parts = {name: sum(stage.name == name and stage.kind in ("passive", "fixed", "scheduled") for stage in stages)
             for name in controllers}
    for position, value in on_workers(_run_stage, _StageContext(vehicle, model, config, controllers, axes), stages):
        stage = stages[position]
        found[(stage.kind, stage.name)] = value
        if stage.kind in ("passive", "fixed", "scheduled"):
            parts[stage.name] -= 1
            if parts[stage.name]:
                continue  # the controller's critical speeds are one step
        if progress is not None:
            progress(1)
    worst_case = {name: found[("worst_case", name)] for name in controllers if ("worst_case", name) in found}
    critical: dict[str, dict[str, Any]] = {}
    for name in controllers:
        if ("passive", name) in found:
            critical[name] = found[("passive", name)]
        elif ("fixed", name) in found:
            critical[name] = {"fixed": found[("fixed", name)]}
            if ("scheduled", name) in found:
                critical[name]["scheduled"] = found[("scheduled", name)]
            critical[name]["critical_speed_km_h"] = critical[name]["fixed"]["critical_speed_km_h"]
    maps = {name: found[("map", name)] for name in controllers if ("map", name) in found}
    return RobustnessResult(config, vehicle, model, table, tally, worst_case, critical, maps,
                            axes if config.stability_map else None, resumed)
