"""The markdown report of the paper's experiment: the setting, the paper's claims checked, the
metrics of every run, each controller's design data and assumption report, and the figures."""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..studies import ExperimentResult, paper_claims
from ..units import m_s_to_kmh

__all__ = ["REPORT_METRICS", "controller_markdown", "report_markdown"]

#: Rows of the metrics table: label with display unit, metric key, scale to the display unit.
REPORT_METRICS = (
    ("front wheelset peak displacement [mm]", "front_wheelset_peak_displacement_m", 1e3),
    ("front wheelset rms displacement [mm]", "front_wheelset_rms_displacement_m", 1e3),
    ("car lateral acceleration, peak [m/s^2]", "car_peak_lateral_acceleration_m_s2", 1.0),
    ("car lateral acceleration, rms [m/s^2]", "car_rms_lateral_acceleration_m_s2", 1.0),
    ("car lateral acceleration above front bogie, peak [m/s^2]", "car_peak_lateral_front_acceleration_m_s2", 1.0),
    ("car lateral acceleration above rear bogie, peak [m/s^2]", "car_peak_lateral_rear_acceleration_m_s2", 1.0),
    ("car yaw acceleration, peak [rad/s^2]", "car_peak_yaw_acceleration_rad_s2", 1.0),
    ("car roll acceleration, peak [rad/s^2]", "car_peak_roll_acceleration_rad_s2", 1.0),
    ("peak control force [kN]", "peak_control_force_n", 1e-3),
    ("front wheelset rms control force [kN]", "wheelset_1_rms_control_force_n", 1e-3),
    ("front actuator peak power [kW]", "wheelset_1_peak_actuator_power_w", 1e-3),
    ("front actuator mean absolute power [W]", "wheelset_1_mean_absolute_actuator_power_w", 1.0),
    ("correlation(u_1, -d_1)", "wheelset_1_correlation_u_minus_d", 1.0),
)


def _fmt(value: Any, digits: int = 4) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, numbers.Real):
        return f"{value:.{digits}g}"
    if isinstance(value, list):
        return ", ".join(_fmt(item, digits) for item in value)
    return str(value)


def _is_matrix(value: Any) -> bool:
    return (isinstance(value, list) and len(value) > 0 and all(isinstance(row, list) for row in value)
            and all(isinstance(x, numbers.Real) for row in value for x in row))


def _is_assumption_report(value: Any) -> bool:
    return (isinstance(value, Mapping) and len(value) > 0
            and all(isinstance(v, Mapping) and "passed" in v for v in value.values()))


def _is_short_list(value: Any) -> bool:
    return isinstance(value, list) and len(value) <= 4 and all(isinstance(x, numbers.Real) for x in value)


def controller_markdown(data: Mapping[str, Any]) -> list[str]:
    """A controller's ``to_dict()`` as markdown: its scalar entries as a table, its matrices as
    blocks, its assumption report (if it has one) as a table. Longer lists are left to summary.json."""
    scalars = [(key, value) for key, value in data.items()
               if value is None or isinstance(value, (str, numbers.Real)) or _is_short_list(value)]
    lines = ["| quantity | value |", "|---|---|"]
    lines += [f"| {key} | {_fmt(value)} |" for key, value in scalars]
    lines.append("")
    for key, value in data.items():
        if _is_matrix(value):
            lines += [f"{key}:", "", "```", np.array2string(np.array(value), precision=5, suppress_small=True),
                      "```", ""]
    for value in data.values():
        if _is_assumption_report(value):
            lines += ["| assumption | passed | detail |", "|---|---|---|"]
            lines += [f"| {check.get('reference', name)} | {'yes' if check['passed'] else 'NO'} | "
                      f"{check.get('detail', '')} |" for name, check in value.items()]
            lines.append("")
    return lines


def report_markdown(result: ExperimentResult, figures: Mapping[str, str]) -> str:
    """The report; ``figures`` maps each figure's file name to its caption.

    The setting, the paper's claims checked (:func:`railcar.studies.paper.paper_claims`), the
    metrics of every run (:data:`REPORT_METRICS`), each controller's design data and assumption
    report, and the figures.

    Parameters
    ----------
    result : ExperimentResult
        What :func:`railcar.studies.paper.run_paper_experiment` returns.
    figures : mapping of str to str
        Each figure's file name (relative to the report) to its caption, in the order shown.

    Returns
    -------
    str
        The markdown document.
    """
    config, summary = result.config, result.to_dict()
    runs = result.run_names
    lines = [f"# Reproduction of Section 4 of Cavallo, Natale and Capasso on {result.vehicle.name}", ""]
    lines += [f"Speed {m_s_to_kmh(config.speed_m_s):.1f} km/h ({config.speed_m_s:.3f} m/s); {config.duration:g} s "
              f"simulated with a step of {config.dt * 1e3:g} ms, exact discretisation, "
              f"{'first' if config.hold == 'foh' else 'zero'}-order hold on the disturbance; seed {config.seed}.",
              "",
              f"Disturbance: white noise through an analog Butterworth band-pass {config.band_hz[0]:g} to "
              f"{config.band_hz[1]:g} Hz (order {config.filter_order} per edge) on the front wheelset, the same "
              f"force delayed exactly by distance / speed on the others, scaled so that the passive car's peak "
              f"front wheelset displacement is {config.target_peak_displacement_m * 1e3:g} mm: peak "
              f"{summary['disturbance']['peak_force_n'] / 1e3:.2f} kN, "
              f"rms {summary['disturbance']['rms_force_n'] / 1e3:.2f} kN.", ""]
    claims = paper_claims(result)
    if claims:
        lines += ["## The paper's claims", "", "| claim | paper | railcar | verdict |", "|---|---|---|---|"]
        lines += [f"| {c.claim} | {c.paper} | {c.railcar} | {c.verdict} |" for c in claims]
        lines.append("")
    lines += ["## Metrics", "", "| metric | " + " | ".join(run.replace("_", " ") for run in runs) + " |",
              "|---|" + "---|" * len(runs)]
    for label, key, factor in REPORT_METRICS:
        cells = []
        for run in runs:
            value = result.metrics[run].values.get(key)
            cells.append(_fmt(None if value is None else value * factor))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines += ["", "## Controllers", ""]
    for run in runs:
        controller = result.controllers[run]
        lines += [f"### {run.replace('_', ' ')}: {controller.name} on {controller.sensor_layout} sensors "
                  f"({', '.join(controller.plant.output_names)})", "",
                  f"Closed-loop largest real part {result.closed_loop_spectral_abscissa(run):.4f} 1/s.", ""]
        lines += controller_markdown(summary["runs"][run]["controller"])
    lines += ["## Figures", ""]
    for name, caption in figures.items():
        lines += [f"![{caption}]({name})", "", f"*{caption}*", ""]
    lines += ["## Files", "", "`summary.json` (metrics and controllers), `timeseries.csv` (signals of every run), "
              "the figures above.", ""]
    return "\n".join(lines)
