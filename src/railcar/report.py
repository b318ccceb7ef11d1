"""The files of ``railcar reproduce``: Figures 3 to 5 of the paper and more, summary, time series, report.

:func:`write_reproduction` writes every file into a temporary folder next to the destination
and moves them into place only when all are complete, so a failed run leaves the destination
as it was.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .experiment import RUNS, ExperimentResult, summary
from .files import write_text_atomically
from .plant import KMH_PER_M_S
from .plots import plt, save_figure

STYLE = {
    "open_loop": {"color": "0.6", "lw": 0.8, "ls": "-", "label": "open loop (passive)"},
    "colocated": {"color": "C0", "lw": 1.2, "ls": "-", "label": "colocated (wheelset sensors)"},
    "non_colocated": {"color": "C3", "lw": 1.2, "ls": "--", "label": "non-colocated (bogie sensors)"},
}

#: figure file, signal, scale to display unit, axis label with unit, title
FIGURES = (
    ("figure3.png", "y_1", 1e3, "lateral displacement y_1 [mm]",
     "Figure 3: front wheelset lateral displacement (front bogie)"),
    ("figure4.png", "car_lateral_acceleration", 1.0, "lateral acceleration [m/s$^2$]",
     "Figure 4: car body lateral acceleration (centre of gravity)"),
    ("figure5.png", "u_1", 1e-3, "control force u_1 [kN]",
     "Figure 5: control force on the front wheelset (front bogie)"),
    ("figure_car_yaw.png", "car_yaw_acceleration", 1.0, "yaw acceleration [rad/s$^2$]",
     "Car body yaw acceleration"),
    ("figure_car_roll.png", "car_roll_acceleration", 1.0, "roll acceleration [rad/s$^2$]",
     "Car body roll acceleration"),
)

TIMESERIES_SIGNALS = ("y_1", "y_2", "y_3", "y_4", "y_b1", "alpha_b1", "car_lateral_acceleration",
                      "car_yaw_acceleration", "car_roll_acceleration", "u_1", "u_2", "u_3", "u_4")


def figure(result: ExperimentResult, signal: str, scale: float, label: str, title: str):
    """Open loop and both closed loops of one signal. The lower panel zooms on the closed loops;
    for a control force it shows instead what the controller leaves of the disturbance, u + d."""
    time = result.time
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6.4), sharex=True,
                                      gridspec_kw={"height_ratios": [1.2, 1]})
    control = signal.startswith("u_")
    index = int(signal.split("_")[1]) - 1 if control else None
    for run in RUNS:
        if control and run == "open_loop":
            continue
        top.plot(time, result.runs[run].signal(signal) * scale, **STYLE[run])
    if control:
        top.plot(time, -result.disturbance[:, index] * scale, color="k", lw=0.6, ls=":",
                 label=f"minus the disturbance force, -d_{index + 1}")
    for run in ("colocated", "non_colocated"):
        values = result.runs[run].signal(signal)
        if control:
            values = values + result.disturbance[:, index]
        bottom.plot(time, values * scale, **STYLE[run])
    unit = label[label.rindex("["):]
    top.set_ylabel(label)
    bottom.set_ylabel(f"net force u_{index + 1} + d_{index + 1} {unit}" if control else f"closed loops only {unit}")
    bottom.set_xlabel("time [s]")
    top.set_title(f"{title}\n{result.params.name}, {result.config.speed_m_s * KMH_PER_M_S:.0f} km/h, seed "
                  f"{result.config.seed}")
    for axis in (top, bottom):
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def timeseries_csv(result: ExperimentResult) -> str:
    """Time, the four disturbance forces, and the key signals of every run (prefixed by the run)."""
    columns = [result.time] + [result.disturbance[:, k] for k in range(4)]
    header = ["time_s"] + [f"d_{k + 1}_n" for k in range(4)]
    for run in RUNS:
        for signal in TIMESERIES_SIGNALS:
            if signal.startswith("u_") and run == "open_loop":
                continue
            columns.append(result.runs[run].signal(signal))
            header.append(f"{run}.{signal}")
    data = np.column_stack(columns)
    lines = [",".join(header)]
    lines += [",".join(f"{value:.9g}" for value in row) for row in data]
    return "\n".join(lines) + "\n"


def _fmt(value: float | None, digits: int = 4) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def _verdict(condition: bool) -> str:
    return "agrees" if condition else "**does not agree**"


def claims(result: ExperimentResult) -> list[tuple[str, str, str, str]]:
    """The paper's claims checked against this run: (claim, paper, railcar, verdict)."""
    m = {run: result.metrics[run] for run in RUNS}
    disp = {run: m[run]["front_wheelset_peak_displacement_m"] for run in RUNS}
    acc = {run: m[run]["car_peak_lateral_acceleration_m_s2"] for run in RUNS}
    yaw = {run: m[run]["car_peak_yaw_acceleration_rad_s2"] for run in RUNS}
    roll = {run: m[run]["car_peak_roll_acceleration_rad_s2"] for run in RUNS}
    rows = [
        ("open-loop peak front wheelset displacement", "5 mm", f"{disp['open_loop'] * 1e3:.3f} mm",
         "agrees (the disturbance is scaled to it)"),
        ("open-loop peak car body lateral acceleration", "about 0.3 m/s^2", f"{acc['open_loop']:.3f} m/s^2",
         _verdict(0.2 <= acc["open_loop"] <= 0.45)
         + f": {acc['open_loop'] / 0.3:.2f} times 0.3 (criterion: within a factor 1.5). The ratio of car "
         "acceleration to wheelset displacement depends on the disturbance band and on the vehicle, neither "
         "of which the paper gives"),
    ]
    for run in ("colocated", "non_colocated"):
        rows.append((f"{run.replace('_', '-')}: displacement and acceleration well below open loop",
                     "both reduced", f"displacement x{disp[run] / disp['open_loop']:.3g}, "
                     f"acceleration x{acc[run] / acc['open_loop']:.3g}",
                     _verdict(disp[run] < 0.2 * disp["open_loop"] and acc[run] < 0.2 * acc["open_loop"])
                     + " (criterion: below 20 % of open loop)"))
    rows.append(("colocated better than non-colocated in wheelset displacement", "yes",
                 f"{disp['colocated'] * 1e3:.4f} mm vs {disp['non_colocated'] * 1e3:.4f} mm",
                 _verdict(disp["colocated"] < disp["non_colocated"])))
    rows.append(("colocated better than non-colocated in car lateral acceleration", "yes",
                 f"{acc['colocated']:.4g} vs {acc['non_colocated']:.4g} m/s^2",
                 _verdict(acc["colocated"] < acc["non_colocated"])))
    for name, values in (("yaw", yaw), ("roll", roll)):
        ordered = values["colocated"] < values["non_colocated"] < values["open_loop"]
        rows.append((f"the same holds for car {name} acceleration", "yes",
                     f"open {values['open_loop']:.4g}, colocated {values['colocated']:.4g}, "
                     f"non-colocated {values['non_colocated']:.4g} rad/s^2", _verdict(ordered)))
    for run in ("colocated", "non_colocated"):
        rho = m[run]["wheelset_1_correlation_u_minus_d"]
        rows.append((f"{run.replace('_', '-')}: the control force compensates the disturbance",
                     "u shaped like -d", f"correlation(u_1, -d_1) = {rho:.4f}",
                     _verdict(rho is not None and rho > 0.9) + " (criterion: above 0.9)"))
    return rows


def report_markdown(result: ExperimentResult, files: dict[str, str]) -> str:
    """The report: setup, design data, assumption report, metrics, figures and the paper's claims."""
    config, s = result.config, summary(result)
    lines = [f"# Reproduction of Section 4 of Cavallo, Natale and Capasso on {result.params.name}", ""]
    lines += [f"Speed {config.speed_m_s * KMH_PER_M_S:.1f} km/h ({config.speed_m_s:.3f} m/s); {config.duration:g} s "
              f"simulated with a step of {config.dt * 1e3:g} ms, exact discretisation, "
              f"{'first' if config.hold == 'foh' else 'zero'}-order hold on the disturbance; seed {config.seed}.",
              "",
              f"Disturbance: white noise through an analog Butterworth band-pass {config.band_hz[0]:g} to "
              f"{config.band_hz[1]:g} Hz (order {config.filter_order} per edge) on the front wheelset, the same "
              f"force delayed exactly by distance / speed on the others, scaled so that the open-loop peak "
              f"front wheelset displacement is {config.target_peak_displacement_m * 1e3:g} mm: peak "
              f"{s['disturbance']['peak_force_n'] / 1e3:.2f} kN, rms {s['disturbance']['rms_force_n'] / 1e3:.2f} kN.",
              "", "## The paper's claims", "", "| claim | paper | railcar | verdict |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in claims(result)]
    lines += ["", "## Metrics", "", "| metric | open loop | colocated | non-colocated |", "|---|---|---|---|"]
    keys = [("front wheelset peak displacement [mm]", "front_wheelset_peak_displacement_m", 1e3),
            ("front wheelset rms displacement [mm]", "front_wheelset_rms_displacement_m", 1e3),
            ("car lateral acceleration, peak [m/s^2]", "car_peak_lateral_acceleration_m_s2", 1.0),
            ("car lateral acceleration, rms [m/s^2]", "car_rms_lateral_acceleration_m_s2", 1.0),
            ("car lateral acceleration above front bogie, peak [m/s^2]",
             "car_peak_lateral_front_acceleration_m_s2", 1.0),
            ("car lateral acceleration above rear bogie, peak [m/s^2]",
             "car_peak_lateral_rear_acceleration_m_s2", 1.0),
            ("car yaw acceleration, peak [rad/s^2]", "car_peak_yaw_acceleration_rad_s2", 1.0),
            ("car roll acceleration, peak [rad/s^2]", "car_peak_roll_acceleration_rad_s2", 1.0),
            ("peak control force [kN]", "peak_control_force_n", 1e-3),
            ("front wheelset rms control force [kN]", "wheelset_1_rms_control_force_n", 1e-3),
            ("front actuator peak power [kW]", "wheelset_1_peak_actuator_power_w", 1e-3),
            ("front actuator mean absolute power [W]", "wheelset_1_mean_absolute_actuator_power_w", 1.0),
            ("correlation(u_1, -d_1)", "wheelset_1_correlation_u_minus_d", 1.0)]
    for label, key, factor in keys:
        cells = []
        for run in RUNS:
            value = result.metrics[run].values.get(key)
            cells.append(_fmt(None if value is None else value * factor))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines += ["", "## Design data", ""]
    for run in ("colocated", "non_colocated"):
        c = result.controllers[run]
        slow, fast = c.split_poles()
        eps_0 = result.eps_max_stable[run]
        lines += [f"### {run.replace('_', '-')} ({', '.join(c.plant.output_names)})", "",
                  f"rho = {c.rho}, nu = {c.nu}, eps = {c.eps:.4g}, eps_0 = "
                  f"{_fmt(eps_0) if eps_0 is not None else 'none found up to 10 (stable for every eps scanned)'}; "
                  f"controller order {c.controller_order}, {'decentralised' if c.decentralised else 'fully coupled'}; "
                  f"closed-loop largest real part {c.closed_loop_max_real_eigenvalue:.4f} 1/s; slowest pole "
                  f"{np.min(np.abs(slow)):.3g} rad/s, fastest slow {np.max(np.abs(slow)):.3g} rad/s, fast poles "
                  f"{np.min(np.abs(fast)):.3g} to {np.max(np.abs(fast)):.3g} rad/s.", "",
                  f"H_{c.rho} = C A^{c.rho - 1} B:", "", "```",
                  np.array2string(c.H_rho, precision=5, suppress_small=True), "```", "",
                  "| assumption | passed | detail |", "|---|---|---|"]
        lines += [f"| {check.reference} | {'yes' if check.passed else 'NO'} | {check.detail} |"
                  for check in c.assumptions]
        lines.append("")
    lines += ["## Figures", ""]
    for name, caption in files.items():
        lines += [f"![{caption}]({name})", "", f"*{caption}*", ""]
    lines += ["## Files", "", "`summary.json` (metrics), `timeseries.csv` (signals of every run), the figures above.",
              ""]
    return "\n".join(lines)


def write_reproduction(result: ExperimentResult, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write figures, ``summary.json``, ``timeseries.csv`` and ``report.md`` to ``out_dir``, all or none."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".railcar-reproduce-", dir=out))
    try:
        captions: dict[str, str] = {}
        for name, signal, scale, label, title in FIGURES:
            save_figure(figure(result, signal, scale, label, title), staging / name)
            captions[name] = title
        write_text_atomically(staging / "summary.json", json.dumps(_jsonable(summary(result)), indent=1) + "\n")
        write_text_atomically(staging / "timeseries.csv", timeseries_csv(result))
        write_text_atomically(staging / "report.md", report_markdown(result, captions))
        written = []
        for item in sorted(staging.iterdir()):
            target = out / item.name
            os.replace(item, target)
            written.append(target)
        return written
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value
