"""Stability of the passive vehicle versus speed and its critical (hunting) speed.

The critical speed is the lowest speed at which the largest real part of the
eigenvalues of A crosses zero. It is bracketed on a speed grid and then found
by Brent's method on that (continuous) function, so its accuracy does not depend
on the grid step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .analysis import Mode, least_stable_mode, max_real_eigenvalue
from .errors import SpeedError
from .parameters import VehicleParameters
from .plant import build_plant, check_speed

#: Brent's method stops when the speed is known to within this many m/s
#: (absolute) or this relative fraction, whichever is larger.
CRITICAL_SPEED_XTOL = 1.0e-6
CRITICAL_SPEED_RTOL = 1.0e-10


def max_real_part_at(params: VehicleParameters, speed_m_s: float) -> float:
    """Largest real part of the eigenvalues of the passive plant at ``speed_m_s`` (1/s)."""
    return max_real_eigenvalue(build_plant(params, speed_m_s).A)


@dataclass(frozen=True)
class StabilityPoint:
    """The eigenvalues of the passive plant at one speed."""

    speed_m_s: float
    eigenvalues: np.ndarray
    least_stable: Mode

    @property
    def max_real_eigenvalue(self) -> float:
        return float(self.least_stable.eigenvalue.real)


@dataclass(frozen=True)
class CriticalSpeed:
    """Where the passive vehicle loses stability (a Hopf crossing: hunting).

    ``speed_m_s`` is ``None`` when the vehicle is stable over the whole range
    searched; ``frequency_hz`` and ``mode`` then describe nothing and are ``None``.
    """

    speed_m_s: float | None
    frequency_hz: float | None
    mode: Mode | None
    searched_from_m_s: float
    searched_to_m_s: float


def speed_grid(from_m_s: float, to_m_s: float, step_m_s: float) -> np.ndarray:
    """An even speed grid from ``from_m_s`` to ``to_m_s`` inclusive (validated)."""
    start, stop = check_speed(from_m_s), check_speed(to_m_s)
    if not np.isfinite(step_m_s) or step_m_s <= 0:
        raise SpeedError(f"speed step must be finite and positive, got {step_m_s!r}")
    if stop < start:
        raise SpeedError(f"speed range is empty: from {from_m_s!r} m/s to {to_m_s!r} m/s")
    count = int(np.floor((stop - start) / step_m_s + 1e-9)) + 1
    grid = start + step_m_s * np.arange(count)
    return grid if np.isclose(grid[-1], stop) else np.append(grid, stop)


def stability_sweep(params: VehicleParameters, speeds_m_s: np.ndarray) -> list[StabilityPoint]:
    """Eigenvalues and the least stable mode of the passive plant at each speed."""
    points = []
    for speed in speeds_m_s:
        plant = build_plant(params, float(speed))
        points.append(StabilityPoint(float(speed), np.linalg.eigvals(plant.A),
                                     least_stable_mode(plant)))
    return points


def critical_speed(params: VehicleParameters, from_m_s: float = 10.0, to_m_s: float = 150.0,
                   step_m_s: float = 2.5, points: list[StabilityPoint] | None = None
                   ) -> CriticalSpeed:
    """The lowest speed in the range at which the passive vehicle becomes unstable.

    The grid (or the given sweep ``points``) only brackets the first sign change
    of the largest real eigenvalue; Brent's method then finds the crossing. If the
    vehicle is already unstable at ``from_m_s``, that speed is reported as critical.
    """
    if points is None:
        points = stability_sweep(params, speed_grid(from_m_s, to_m_s, step_m_s))
    margins = [point.max_real_eigenvalue for point in points]
    low, high = points[0].speed_m_s, points[-1].speed_m_s
    if margins[0] >= 0.0:
        mode = points[0].least_stable
        return CriticalSpeed(low, mode.frequency_hz, mode, low, high)
    for before, after, margin in zip(points[:-1], points[1:], margins[1:], strict=True):
        if margin >= 0.0:
            speed = brentq(lambda v: max_real_part_at(params, v), before.speed_m_s, after.speed_m_s,
                           xtol=CRITICAL_SPEED_XTOL, rtol=CRITICAL_SPEED_RTOL)
            mode = least_stable_mode(build_plant(params, speed))
            return CriticalSpeed(float(speed), mode.frequency_hz, mode, low, high)
    return CriticalSpeed(None, None, None, low, high)
