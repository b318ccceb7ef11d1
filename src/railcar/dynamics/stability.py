"""Stability of the passive vehicle versus speed and its critical (hunting) speed.

The critical speed is the lowest speed at which the largest real part of the
eigenvalues of A (the spectral abscissa) crosses zero. It is bracketed on a speed grid and then
found by Brent's method on that (continuous) function, so its accuracy does not depend
on the grid step.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import PlausibilityWarning, SpeedError, ValidationError
from ..lti import marginal_tolerance, spectral_abscissa, stability_class
from ..units import as_array, as_callable, as_positive, as_speed, kmh_to_m_s, m_s_to_kmh, shown
from ..vehicle import VehicleParameters
from .analysis import Mode, least_stable_mode
from .plant import build_plant, check_vehicle, warn_if_implausible_speed

__all__ = [
    "DEFAULT_FROM_M_S",
    "DEFAULT_STEP_M_S",
    "DEFAULT_TO_M_S",
    "SEARCH_FLOOR_M_S",
    "CriticalSpeed",
    "StabilityAnalysis",
    "StabilityPoint",
    "analyse_stability",
    "critical_speed",
    "passive_spectral_abscissa",
    "speed_grid",
    "stability_point",
    "stability_sweep",
]

#: Brent's method stops when the speed is known to within this many m/s
#: (absolute) or this relative fraction, whichever is larger.
CRITICAL_SPEED_XTOL = 1.0e-6
CRITICAL_SPEED_RTOL = 1.0e-10
#: Default speed grid of a stability sweep and of the critical-speed search, m/s (50 to 500 km/h
#: in steps of 5 km/h; the grid only brackets the crossing, Brent's method finds it).
DEFAULT_FROM_M_S = kmh_to_m_s(50.0)
DEFAULT_TO_M_S = kmh_to_m_s(500.0)
DEFAULT_STEP_M_S = kmh_to_m_s(5.0)
#: When the vehicle is unstable at the start of the range, the search goes down to this speed
#: (3.6 km/h): below it the creep forces, which scale with 1 / v, are a model of rolling no longer.
SEARCH_FLOOR_M_S = 1.0


def passive_spectral_abscissa(vehicle: VehicleParameters, speed_m_s: float) -> float:
    """Largest real part of the eigenvalues of the passive plant at ``speed_m_s`` (1/s)."""
    return spectral_abscissa(build_plant(vehicle, speed_m_s).A)


@dataclass(frozen=True)
class StabilityPoint:
    """The eigenvalues of the passive plant at one speed, and how close to the axis rounding reaches.

    Parameters
    ----------
    speed_m_s : float
        The speed, m/s.
    eigenvalues : numpy.ndarray
        The eigenvalues of the passive plant's A at that speed, complex, 1/s.
    least_stable : Mode
        Its mode of largest real part (:func:`~railcar.dynamics.least_stable_mode`).
    tolerance : float
        How far from the imaginary axis rounding can place an eigenvalue, 1/s
        (:func:`railcar.lti.marginal_tolerance` of A): a real part within it is ``marginal``.
    """

    speed_m_s: float
    eigenvalues: np.ndarray
    least_stable: Mode
    tolerance: float

    @property
    def spectral_abscissa(self) -> float:
        """Largest real part of the eigenvalues, 1/s."""
        return float(self.least_stable.eigenvalue.real)

    @property
    def state(self) -> str:
        """``stable``, ``marginal`` (within rounding of the axis) or ``unstable``."""
        return stability_class(self.spectral_abscissa, self.tolerance)

    @property
    def unstable(self) -> bool:
        """True when the spectral abscissa (1/s) exceeds the rounding tolerance (:attr:`state` ``unstable``)."""
        return self.state == "unstable"


@dataclass(frozen=True)
class CriticalSpeed:
    """Where the passive vehicle loses stability (a Hopf crossing: hunting).

    ``speed_m_s`` is the lowest speed at which the vehicle is unstable, ``None`` when it is stable
    (or marginal) over the whole range searched, or unstable down to the lowest speed searched
    (``unstable_at_start``). When the vehicle is already unstable at the start of the requested
    range, the search continues below it (down to :data:`SEARCH_FLOOR_M_S`) and
    ``below_range`` says so. ``searched_from_m_s`` is where the search started.

    Parameters
    ----------
    speed_m_s : float or None
        The critical speed, m/s: where the spectral abscissa crosses zero (Brent's method), or
        ``None`` when no crossing was found.
    frequency_hz : float or None
        The frequency of the least stable mode at the critical speed (the hunting frequency), Hz;
        ``None`` without a crossing.
    mode : Mode or None
        The least stable mode at the critical speed; ``None`` without a crossing.
    searched_from_m_s : float
        The lowest speed searched, m/s.
    searched_to_m_s : float
        The highest speed searched, m/s.
    unstable_at_start : bool, optional
        True when the vehicle is unstable down to ``searched_from_m_s``; default False.
    below_range : bool, optional
        True when the critical speed lies below the start of the requested range; default False.
    """

    speed_m_s: float | None
    frequency_hz: float | None
    mode: Mode | None
    searched_from_m_s: float
    searched_to_m_s: float
    unstable_at_start: bool = False
    below_range: bool = False


def grid_count(start: float, stop: float, step: float) -> float:
    """The points of the even grid from ``start`` by ``step`` up to ``stop`` (both ends included when
    ``stop`` is on the step, to a relative 1e-12), computed without building it: a float, ``inf``
    when beyond what a float counts (so that a caller can refuse a grid too large before making it)."""
    ratio = (stop - start) / step
    return math.floor(ratio * (1 + 1e-12)) + 1 if math.isfinite(ratio) else math.inf


def speed_grid(from_m_s: float, to_m_s: float, step_m_s: float) -> np.ndarray:
    """An even speed grid from ``from_m_s`` to ``to_m_s`` inclusive (validated).

    Parameters
    ----------
    from_m_s : float
        The first speed, m/s; finite and positive.
    to_m_s : float
        The last speed, m/s; finite, positive and not below ``from_m_s``.
    step_m_s : float
        The step, m/s; finite and positive.

    Returns
    -------
    numpy.ndarray of shape (n,)
        ``from_m_s, from_m_s + step_m_s, ...``, m/s, ending with ``to_m_s`` (appended when it is
        not on the step, so the last interval can be shorter).

    Raises
    ------
    SpeedError
        If a speed or the step is not finite and positive, or ``to_m_s < from_m_s``.
    """
    start, stop = as_speed(from_m_s), as_speed(to_m_s)
    step = as_positive("speed step", step_m_s, "m/s", SpeedError)
    if stop < start:
        raise SpeedError(f"speed range is empty: from {from_m_s!r} m/s to {to_m_s!r} m/s")
    count = int(grid_count(start, stop, step))
    grid = start + step * np.arange(count)
    return grid if np.isclose(grid[-1], stop) else np.append(grid, stop)


def stability_point(vehicle: VehicleParameters, speed_m_s: float) -> StabilityPoint:
    """The passive plant's eigenvalues, least stable mode and rounding tolerance at one speed."""
    speed = as_speed(speed_m_s)
    plant = build_plant(vehicle, speed)
    return StabilityPoint(speed, np.linalg.eigvals(plant.A), least_stable_mode(plant),
                          marginal_tolerance(plant.A))


def stability_sweep(vehicle: VehicleParameters, speeds_m_s: np.ndarray,
                    progress: Callable[[int], object] | None = None) -> list[StabilityPoint]:
    """Eigenvalues and the least stable mode of the passive plant at each speed.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle (passive: no controller, the paper's ideal actuator, default sensors).
    speeds_m_s : numpy.ndarray of shape (n,)
        The speeds, m/s; a non-empty sequence of finite positive numbers (e.g. :func:`speed_grid`).
    progress : callable or None, optional
        Called as ``progress(1)`` after each speed; ``None`` (default): no report.

    Returns
    -------
    list of StabilityPoint
        One point per speed, in the order of ``speeds_m_s``.

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    ValidationError
        If ``progress`` is neither callable nor ``None``.
    SpeedError
        If ``speeds_m_s`` is not a non-empty one-dimensional array of finite positive speeds.

    Warns
    -----
    PlausibilityWarning
        Once for each end of the range outside :data:`~railcar.dynamics.plant.PLAUSIBLE_SPEED_M_S`.
    """
    check_vehicle(vehicle)
    _check_progress(progress)
    speeds = as_array("speeds", speeds_m_s, SpeedError)
    if speeds.ndim != 1 or speeds.size == 0:
        raise SpeedError(f"speeds must be a non-empty sequence of speeds (m/s), got shape {speeds.shape}")
    for speed in (speeds.min(), speeds.max()):  # each is checked again by build_plant; the range first
        as_speed(speed)
    for end in (speeds.min(), speeds.max()):  # one warning for the range, not one per speed
        warn_if_implausible_speed(float(end))
    points = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)
        for speed in speeds:
            points.append(stability_point(vehicle, speed))
            if progress is not None:
                progress(1)
    return points


def _check_progress(progress: object) -> None:
    if progress is not None:
        as_callable("progress", progress, ValidationError, "a function of the number of speeds done, or None")


def _check_points(points: object) -> list[StabilityPoint]:
    """``points`` as a list, or :class:`~railcar.errors.ValidationError` unless a non-empty sequence of
    :class:`StabilityPoint` (what :func:`stability_sweep` returns)."""
    if isinstance(points, str) or not isinstance(points, Sequence) or not points or not all(
            isinstance(point, StabilityPoint) for point in points):
        raise ValidationError(f"points must be a non-empty list of StabilityPoint (railcar.dynamics.stability_sweep), "
                              f"got {shown(points)}")
    return list(points)


def _crossing(vehicle: VehicleParameters, before: StabilityPoint, after: StabilityPoint) -> float:
    """The speed between a point that is not unstable and an unstable one where instability starts:
    the zero of the spectral abscissa (Brent), or, when the point before is marginal with a
    positive abscissa, where the abscissa leaves the rounding tolerance."""
    if before.spectral_abscissa < 0.0:
        def function(v: float) -> float:
            return passive_spectral_abscissa(vehicle, v)
    else:
        def function(v: float) -> float:
            point = stability_point(vehicle, v)
            return point.spectral_abscissa - point.tolerance
    from scipy.optimize import brentq  # here: a command that never brackets a crossing does not import it

    return float(brentq(function, before.speed_m_s, after.speed_m_s, xtol=CRITICAL_SPEED_XTOL,
                        rtol=CRITICAL_SPEED_RTOL))


def _first_crossing(vehicle: VehicleParameters, points: list[StabilityPoint]) -> float | None:
    for before, after in itertools.pairwise(points):
        if after.unstable and not before.unstable:
            return _crossing(vehicle, before, after)
    return None


def critical_speed(vehicle: VehicleParameters, from_m_s: float = DEFAULT_FROM_M_S,
                   to_m_s: float = DEFAULT_TO_M_S, step_m_s: float = DEFAULT_STEP_M_S,
                   points: list[StabilityPoint] | None = None) -> CriticalSpeed:
    """The lowest speed at which the passive vehicle is unstable.

    The grid (or the given sweep ``points``) only brackets the first change from not unstable to
    unstable (:data:`~railcar.lti.structure.MARGINAL_RTOL`: rounding is never taken for
    instability); Brent's method then finds the crossing. If the vehicle is already unstable at
    ``from_m_s``, the search goes on below it on a grid of the same step from
    :data:`SEARCH_FLOOR_M_S`; if it is unstable there too, the result says ``unstable_at_start``.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle (passive).
    from_m_s : float, optional
        The first speed of the grid, m/s; default :data:`DEFAULT_FROM_M_S` (50 km/h).
    to_m_s : float, optional
        The last speed of the grid, m/s; default :data:`DEFAULT_TO_M_S` (500 km/h).
    step_m_s : float, optional
        The grid step, m/s; default :data:`DEFAULT_STEP_M_S` (5 km/h). It only brackets the
        crossing: the accuracy does not depend on it.
    points : list of StabilityPoint or None, optional
        A sweep already made (:func:`stability_sweep`, increasing speeds) to search instead of the
        grid; ``from_m_s``, ``to_m_s`` and ``step_m_s`` are then not used (except the step of
        ``points`` for a search below their range). ``None`` (default): sweep the grid.

    Returns
    -------
    CriticalSpeed
        The critical speed (m/s) with its mode and frequency (Hz), or ``None`` fields when there is
        no crossing, and the range searched.

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    SpeedError
        If the grid's speeds or step are not finite and positive, or the range is empty.
    ValidationError
        If ``points`` is not a non-empty list of :class:`StabilityPoint`.

    Warns
    -----
    PlausibilityWarning
        If an end of the grid is outside :data:`~railcar.dynamics.plant.PLAUSIBLE_SPEED_M_S`.
    """
    check_vehicle(vehicle)
    if points is None:
        points = stability_sweep(vehicle, speed_grid(from_m_s, to_m_s, step_m_s))
    points = _check_points(points)
    low, high = points[0].speed_m_s, points[-1].speed_m_s
    below = False
    if points[0].unstable:
        step = points[1].speed_m_s - low if len(points) > 1 else DEFAULT_STEP_M_S
        floor = min(SEARCH_FLOOR_M_S, low)
        points = stability_sweep(vehicle, speed_grid(floor, low, step)) if low > floor else points[:1]
        if points[0].unstable:
            return CriticalSpeed(None, None, None, floor, high, unstable_at_start=True)
        low, below = floor, True
    speed = _first_crossing(vehicle, points)
    if speed is None:
        return CriticalSpeed(None, None, None, low, high)
    mode = least_stable_mode(build_plant(vehicle, speed))
    return CriticalSpeed(speed, mode.frequency_hz, mode, low, high, below_range=below)


@dataclass(frozen=True)
class StabilityAnalysis:
    """A stability sweep and the critical speed found on it (``railcar stability``).

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle swept.
    points : list of StabilityPoint
        Its eigenvalues at each speed of the grid (:func:`stability_sweep`).
    critical : CriticalSpeed
        The critical speed found on ``points`` (:func:`critical_speed`).
    """

    vehicle: VehicleParameters = field(repr=False)
    points: list[StabilityPoint] = field(repr=False)
    critical: CriticalSpeed

    def to_dict(self) -> dict[str, Any]:
        critical = self.critical
        rows = [{"speed_m_s": p.speed_m_s, "speed_km_h": m_s_to_kmh(p.speed_m_s),
                 "max_real_eigenvalue_per_s": p.spectral_abscissa, "state": p.state,
                 "least_stable_frequency_hz": p.least_stable.frequency_hz,
                 "least_stable_damping_ratio": p.least_stable.damping_ratio,
                 "least_stable_dofs": p.least_stable.dominant_dofs} for p in self.points]
        return {
            "vehicle": self.vehicle.name,
            "critical_speed_m_s": critical.speed_m_s,
            "critical_speed_km_h": m_s_to_kmh(critical.speed_m_s) if critical.speed_m_s else None,
            "critical_frequency_hz": critical.frequency_hz,
            "critical_mode": critical.mode.dominant_dofs if critical.mode else None,
            "unstable_at_start": critical.unstable_at_start,
            "critical_speed_below_range": critical.below_range,
            "searched_from_m_s": critical.searched_from_m_s,
            "searched_to_m_s": critical.searched_to_m_s,
            "rows": rows,
        }


def analyse_stability(vehicle: VehicleParameters, from_m_s: float = DEFAULT_FROM_M_S,
                      to_m_s: float = DEFAULT_TO_M_S, step_m_s: float = DEFAULT_STEP_M_S,
                      progress: Callable[[int], object] | None = None) -> StabilityAnalysis:
    """The passive vehicle's eigenvalues on a speed grid (m/s) and its critical speed.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle (passive).
    from_m_s : float, optional
        The first speed of the grid, m/s; default :data:`DEFAULT_FROM_M_S` (50 km/h).
    to_m_s : float, optional
        The last speed of the grid, m/s; default :data:`DEFAULT_TO_M_S` (500 km/h).
    step_m_s : float, optional
        The grid step, m/s; default :data:`DEFAULT_STEP_M_S` (5 km/h).
    progress : callable or None, optional
        Called as ``progress(1)`` after each speed of the grid; ``None`` (default): no report.

    Returns
    -------
    StabilityAnalysis
        The sweep on the grid and the critical speed found on it (:func:`critical_speed`).

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    ValidationError
        If ``progress`` is neither callable nor ``None``.
    SpeedError
        If the grid's speeds or step are not finite and positive, or the range is empty.

    Warns
    -----
    PlausibilityWarning
        If an end of the grid is outside :data:`~railcar.dynamics.plant.PLAUSIBLE_SPEED_M_S`.
    """
    check_vehicle(vehicle)
    _check_progress(progress)
    points = stability_sweep(vehicle, speed_grid(from_m_s, to_m_s, step_m_s), progress)
    return StabilityAnalysis(vehicle, points, critical_speed(vehicle, points=points))
