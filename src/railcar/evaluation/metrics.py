"""Performance metrics of a simulated run: displacements, car body accelerations, control effort.

Every metric is computed from the named signals of a :class:`~railcar.lti.SimulationResult`
(performance outputs of the plant, control forces ``u_i``, disturbance inputs ``d_i``), so the
same code scores the passive vehicle and every controller on the same disturbance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..dynamics import WHEELSETS
from ..lti import SimulationResult

__all__ = ["RunMetrics", "correlation", "fraction_at_limit", "peak", "ratios", "rms", "run_metrics", "sliding_mean"]

CAR_SIGNALS = {
    "lateral": "car_lateral_acceleration",
    "yaw": "car_yaw_acceleration",
    "roll": "car_roll_acceleration",
    "lateral_front": "car_lateral_acceleration_front",
    "lateral_rear": "car_lateral_acceleration_rear",
}


def peak(signal: np.ndarray) -> float:
    """Largest absolute value.

    Parameters
    ----------
    signal : numpy.ndarray
        The samples, in any unit (non-empty).

    Returns
    -------
    float
        ``max |signal|``, in the unit of ``signal``.
    """
    return float(np.max(np.abs(signal)))


def rms(signal: np.ndarray) -> float:
    """Root mean square over the whole record.

    Parameters
    ----------
    signal : numpy.ndarray
        The samples, in any unit (equally spaced: each sample weighs the same).

    Returns
    -------
    float
        ``sqrt(mean(signal^2))``, in the unit of ``signal``.
    """
    return float(np.sqrt(np.mean(np.square(signal))))


def fraction_at_limit(commanded: np.ndarray, limit: float) -> float:
    """The share of the samples (rows of ``commanded``, one column an actuator) at which any
    commanded force reached ``limit``."""
    return float(np.mean(np.any(np.abs(np.asarray(commanded)) >= limit, axis=1)))


def sliding_mean(values: np.ndarray, samples: int) -> np.ndarray:
    """The mean over every run of ``samples`` consecutive rows of ``values`` (full windows only: one
    row per window end, ``len(values) - samples + 1`` rows), from a cumulative sum. Its square root of
    ``values**2`` is a sliding rms (EN 12299's continuous comfort, EN 14363's 100 m Sum Y)."""
    values = np.asarray(values, dtype=float)
    cumulative = np.concatenate([np.zeros((1, *values.shape[1:])), np.cumsum(values, axis=0)])
    return (cumulative[samples:] - cumulative[:-samples]) / samples


def correlation(a: np.ndarray, b: np.ndarray) -> float | None:
    """Pearson correlation coefficient, ``None`` when either signal is constant.

    Parameters
    ----------
    a : numpy.ndarray of shape (n,)
        The first signal, in any unit.
    b : numpy.ndarray of shape (n,)
        The second signal, on the same samples, in any unit.

    Returns
    -------
    float or None
        The correlation coefficient, dimensionless, in ``[-1, 1]``; ``None`` when either signal is
        constant.
    """
    a, b = a - a.mean(), b - b.mean()
    denominator = np.sqrt(np.sum(a * a) * np.sum(b * b))
    return float(np.sum(a * b) / denominator) if denominator > 0 else None


@dataclass(frozen=True)
class RunMetrics:
    """Metrics of one run; ``as_dict`` gives the flat JSON form used in ``summary.json``.

    ``metrics[key]`` reads one metric.

    Parameters
    ----------
    values : dict of str to object
        The metrics by name, each name ending with its SI unit (``_m``, ``_m_s2``, ``_rad_s2``,
        ``_n``, ``_w``); the correlations are dimensionless floats or ``None``.
    """

    values: dict[str, Any]

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    def as_dict(self) -> dict[str, Any]:
        """The metrics as a plain dict (a copy of :attr:`values`).

        Returns
        -------
        dict of str to object
            Metric name (with its unit) to value.
        """
        return dict(self.values)


def run_metrics(result: SimulationResult) -> RunMetrics:
    """Peak and rms of wheelset displacement (absolute and relative to the track), car body
    accelerations, control force, actuator power ``u_i y_i_dot`` and the correlation of ``u_i``
    with ``-d_i`` (``None`` when the force is constant, as for the passive vehicle).

    Parameters
    ----------
    result : SimulationResult
        A simulated run (:class:`~railcar.lti.SimulationResult`) with the plant's performance outputs
        (``y_i``, ``y_i_rel_track``, ``y_i_dot``, the car body accelerations), the control forces
        ``u_i`` and the disturbance inputs ``d_i``.

    Returns
    -------
    RunMetrics
        The metrics, each named with its unit: displacements m, accelerations m/s^2 or rad/s^2,
        forces N, powers W, correlations dimensionless.

    Raises
    ------
    SimulationError
        If ``result`` lacks one of those signals.
    """
    values: dict[str, Any] = {}
    y1 = result.signal("y_1")
    values["front_wheelset_peak_displacement_m"] = peak(y1)
    values["front_wheelset_rms_displacement_m"] = rms(y1)
    for w in WHEELSETS:
        values[f"wheelset_{w}_peak_displacement_m"] = peak(result.signal(f"y_{w}"))
        values[f"wheelset_{w}_rms_displacement_m"] = rms(result.signal(f"y_{w}"))
        values[f"wheelset_{w}_peak_displacement_rel_track_m"] = peak(result.signal(f"y_{w}_rel_track"))
    for key, name in CAR_SIGNALS.items():
        unit = "rad_s2" if key in ("yaw", "roll") else "m_s2"
        values[f"car_peak_{key}_acceleration_{unit}"] = peak(result.signal(name))
        values[f"car_rms_{key}_acceleration_{unit}"] = rms(result.signal(name))
    forces = [result.signal(f"u_{w}") for w in WHEELSETS]
    values["peak_control_force_n"] = max(peak(f) for f in forces)
    for w, force in zip(WHEELSETS, forces, strict=True):
        power = force * result.signal(f"y_{w}_dot")
        values[f"wheelset_{w}_peak_control_force_n"] = peak(force)
        values[f"wheelset_{w}_rms_control_force_n"] = rms(force)
        values[f"wheelset_{w}_peak_actuator_power_w"] = peak(power)
        values[f"wheelset_{w}_mean_absolute_actuator_power_w"] = float(np.mean(np.abs(power)))
        values[f"wheelset_{w}_correlation_u_minus_d"] = correlation(force, -result.signal(f"d_{w}"))
    return RunMetrics(values)


def ratios(controlled: RunMetrics, reference: RunMetrics) -> dict[str, float]:
    """Closed-loop to open-loop ratios of every metric both runs have (and that is non-zero).

    Parameters
    ----------
    controlled : RunMetrics
        The metrics of the controlled run.
    reference : RunMetrics
        The metrics of the reference (passive) run.

    Returns
    -------
    dict of str to float
        ``controlled[key] / reference[key]``, dimensionless, for every key whose values are floats in
        both and non-zero in ``reference`` (the ``None`` correlations are left out).
    """
    out = {}
    for key, value in controlled.values.items():
        base = reference.values.get(key)
        if isinstance(value, float) and isinstance(base, float) and base != 0.0:
            out[key] = value / base
    return out
