"""Scores of a controller: the metrics of a simulated run (wheelset displacements, car body
accelerations, control effort), its figures on real hardware (sampled loop, noise force,
margins, minimum sample rate, performance with everything present), ride comfort (ISO 2631,
EN 12299, Sperling) and its stationary ride on an irregular track; the nonlinear car in a loop
(continuous or sampled) and its periodic orbits."""

from .comfort import (
    WEIGHTINGS,
    FrequencyWeighting,
    continuous_comfort,
    mean_comfort_from_psd,
    mean_comfort_lateral,
    sperling_rms,
    sperling_wz,
    weight_signal,
)
from .hardware import DEFAULT_HARDWARE, Hardware, PracticalFigures, loop_response, practical_figures
from .metrics import RunMetrics, correlation, peak, ratios, rms, run_metrics
from .nonlinear import NonlinearLoop, NonlinearRun, simulate_nonlinear, simulate_nonlinear_sampled
from .nonlinear_ride import NonlinearRide, NonlinearRideFailure, nonlinear_ride
from .periodic import PeriodicOrbit, continue_orbits, shoot_orbit
from .ride import DEFAULT_FLANGE_CLEARANCE_M, RideResponse, TrackLoop, ride_response, track_loop

__all__ = [
    "DEFAULT_FLANGE_CLEARANCE_M",
    "DEFAULT_HARDWARE",
    "WEIGHTINGS",
    "FrequencyWeighting",
    "Hardware",
    "NonlinearLoop",
    "NonlinearRide",
    "NonlinearRideFailure",
    "NonlinearRun",
    "PeriodicOrbit",
    "PracticalFigures",
    "RideResponse",
    "RunMetrics",
    "TrackLoop",
    "continue_orbits",
    "continuous_comfort",
    "correlation",
    "loop_response",
    "mean_comfort_from_psd",
    "mean_comfort_lateral",
    "nonlinear_ride",
    "peak",
    "practical_figures",
    "ratios",
    "ride_response",
    "rms",
    "run_metrics",
    "shoot_orbit",
    "simulate_nonlinear",
    "simulate_nonlinear_sampled",
    "sperling_rms",
    "sperling_wz",
    "track_loop",
    "weight_signal",
]
