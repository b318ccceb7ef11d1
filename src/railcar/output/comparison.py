"""The files of ``railcar compare``, written all or none: ``comparison.json``, ``comparison.md``
(the table) and three figures (trade-offs, controller gains, time histories)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from ..controllers.sampled import STABLE, TOO_SLOW
from ..files import staged_folder, write_text
from ..studies import ComparisonResult
from .figures import comparison_bode_figure, comparison_time_figure, comparison_trade_off_figure, save_figures
from .tables import json_text
from .tables import markdown_cell as cell

__all__ = ["COMPARISON_FIGURES", "COMPARISON_FILES", "comparison_markdown", "write_comparison"]

#: The comparison's figures: file name -> drawing function.
COMPARISON_FIGURES = {"figure_trade_off.png": comparison_trade_off_figure,
                      "figure_controllers.png": comparison_bode_figure, "figure_time.png": comparison_time_figure}
COMPARISON_FILES = ("comparison.json", "comparison.md", *COMPARISON_FIGURES)


def _verdict_cell(verdict: str) -> str:
    """The sampled loop's verdict in the table: ``yes``, ``too slow`` or ``**no**`` (unstable)."""
    return {STABLE: "yes", TOO_SLOW: "**too slow**"}.get(verdict, "**no**")


def comparison_markdown(result: ComparisonResult) -> str:
    """The comparison as a markdown table, one row per case (a controller on its layout)."""
    hardware = result.config.hardware.to_dict()
    lines = [f"# Controllers on real hardware: {result.vehicle.name}, "
             f"{result.config.speed_m_s * 3.6:.0f} km/h", "",
             f"Actuator order {hardware['actuator_order']}, bandwidth {hardware.get('actuator_bandwidth_hz')} Hz; "
             f"{hardware['sample_rate_hz']:g} Hz, {hardware['delay_samples']} samples of delay, "
             f"{hardware['discretisation']}; force limit {hardware['force_limit_n']} N; sensor noise "
             f"{hardware['sensor_noise_rms_si'] or 'default (1 um, 10 urad, 0.1 mm/s)'} rms. The paper's disturbance "
             f"(scaled to 5 mm on the passive car) with the same noise for every controller. The sampled loop is "
             f"stable when its slowest mode decays at {result.config.min_decay_rate_per_s:g}/s or faster (too slow: "
             f"it decays more slowly); its margins are those of the loop as built (the discretised controller with its "
             f"delay, behind the hold, on the plant with the actuators), the continuous controller's delay margin "
             f"beside them.", "",
             "| controller | sampled loop stable | spectral radius | slowest mode [s] | front wheelset peak [mm] "
             "| car rms acceleration [m/s^2] | force rms [kN] | time at force limit [%] | noise-induced force rms [N] "
             "| delay margin as built [ms] | delay margin as built [samples] | continuous delay margin [ms] "
             "| disk margin as built | minimum sample rate [Hz] |", "|---" * 14 + "|"]
    for entry in result.entries:
        data = entry.to_dict()
        if not data.get("designed"):
            lines.append(f"| {entry.case} | not designed: {data['error']} |"
                         + " |" * 12)
            continue
        cells = [_verdict_cell(data["sampled_verdict"]), cell(data["spectral_radius"], 1, 10),
                 cell(data["slowest_time_constant_s"]),
                 cell(data["front_wheelset_peak_displacement_m"], 1e3),
                 cell(data["car_rms_lateral_acceleration_m_s2"]),
                 cell(data["control_force_rms_n"], 1e-3), cell(data["fraction_at_force_limit"], 100.0),
                 cell(data["noise_force_rms_n"]),
                 cell(data["delay_margin_s"], 1e3), cell(data["delay_margin_samples"]),
                 cell(data["continuous_delay_margin_s"], 1e3), cell(data["disk_margin"]),
                 cell(data["min_sample_rate_hz"])]
        lines.append(f"| {entry.case} | " + " | ".join(cells) + " |")
    lines += ["", "![trade-offs](figure_trade_off.png)", "", "![controller gains](figure_controllers.png)", "",
              "![time histories](figure_time.png)", ""]
    return "\n".join(lines)


def write_comparison(result: ComparisonResult, out_dir: str | os.PathLike[str],
                     progress: Callable[[int], object] | None = None) -> list[Path]:
    """Write :data:`COMPARISON_FILES` to ``out_dir``, all or none."""
    with staged_folder(out_dir, "railcar-compare") as staging:
        write_text(staging / "comparison.json", json_text(result.to_dict()))
        write_text(staging / "comparison.md", comparison_markdown(result))
        save_figures(result, COMPARISON_FIGURES, staging, progress)
    return staging.written
