"""The files of ``railcar compare``, written all or none: ``comparison.json``, ``comparison.md``
(the tables: on the paper's disturbance, on the track, and on the track on the nonlinear car) and
three figures (trade-offs, controller gains, time histories). A figure computed without the force limit is marked
(:data:`railcar.studies.ride.NO_LIMIT_MARK`) and footnoted."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from ..controllers.sampled import STABLE, TOO_SLOW
from ..files import staged_folder, write_text
from ..studies import ComparisonResult
from ..studies.designs import DESIGN_FOR_PAPER, DESIGN_FOR_RIDDEN
from ..studies.ride import NO_LIMIT_MARK
from .figures import comparison_bode_figure, comparison_time_figure, comparison_trade_off_figure, save_figures
from .tables import json_text
from .tables import markdown_cell as cell

__all__ = ["COMPARISON_FIGURES", "COMPARISON_FILES", "comparison_markdown", "write_comparison"]

#: The mark of a figure computed without the force limit (the linear loop), and its footnote.
NO_LIMIT = NO_LIMIT_MARK
NO_LIMIT_NOTE = (f"{NO_LIMIT} Computed without the force limit: from the linear loop (the sampled loop unsaturated: "
                 f"its stability, spectral radius, slowest mode, margins, minimum sample rate and noise-induced force; "
                 f"the continuous controller's delay margin). The other figures are from seeded runs through the "
                 f"hardware, with the limit (`figures_ignoring_force_limit` in comparison.json lists them).")

#: The comparison's figures: file name -> drawing function.
COMPARISON_FIGURES = {"figure_trade_off.png": comparison_trade_off_figure,
                      "figure_controllers.png": comparison_bode_figure, "figure_time.png": comparison_time_figure}
COMPARISON_FILES = ("comparison.json", "comparison.md", *COMPARISON_FIGURES)


def _verdict_cell(verdict: str) -> str:
    """The sampled loop's verdict in the table: ``yes``, ``too slow`` or ``**no**`` (unstable)."""
    return {STABLE: "yes", TOO_SLOW: "**too slow**"}.get(verdict, "**no**")


def comparison_markdown(result: ComparisonResult) -> str:
    """The comparison as a markdown table, one row per case (a controller on its layout).

    The first table is on the paper's disturbance through the hardware; then the ride on the track,
    and with ``config.nonlinear`` the ride on the nonlinear car; figures computed without the force
    limit are marked and footnoted (:data:`NO_LIMIT_NOTE`), and the three figures of
    :data:`COMPARISON_FIGURES` are linked.

    Parameters
    ----------
    result : ComparisonResult
        What :func:`railcar.studies.compare.compare_controllers` returns.

    Returns
    -------
    str
        The markdown document (SI figures in the units of the column headings: mm, kN, ms, m/s^2,
        Hz, % of the time).
    """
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
             f"| controller | sampled loop stable{NO_LIMIT} | spectral radius{NO_LIMIT} | slowest mode [s]{NO_LIMIT} "
             f"| front wheelset peak [mm] | car rms acceleration [m/s^2] | force rms [kN] | time at force limit [%] "
             f"| noise-induced force rms [N]{NO_LIMIT} | delay margin as built [ms]{NO_LIMIT} "
             f"| delay margin as built [samples]{NO_LIMIT} | continuous delay margin [ms]{NO_LIMIT} "
             f"| disk margin as built{NO_LIMIT} | minimum sample rate [Hz]{NO_LIMIT} |", "|---" * 14 + "|"]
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
    lines += ["", *_track_table(result)]
    if result.config.nonlinear:
        lines += ["", *_nonlinear_table(result)]
    lines += ["", NO_LIMIT_NOTE]
    lines += ["", "![trade-offs](figure_trade_off.png)", "", "![controller gains](figure_controllers.png)", "",
              "![time histories](figure_time.png)", ""]
    return "\n".join(lines)


def _design_target(design_track: str) -> str:
    """What ``design_track`` designs for, in words."""
    return {DESIGN_FOR_RIDDEN: "the track ridden", DESIGN_FOR_PAPER: "the paper's force disturbance"}.get(
        design_track, f"the track {design_track}")


def _track_table(result: ComparisonResult) -> list[str]:
    """The ride of every case on the track through the hardware: what it was designed for, the sampled
    loop's verdict, the Wd improvement over the passive car in the same seeded run, the rms force and
    the time at the force limit."""
    data = result.to_dict()
    c = result.config
    passive = data["passive_track_ride"]
    lines = [f"## On the track: {data['track']}, {c.speed_m_s * 3.6:.0f} km/h, {c.track_duration_s:g} s", "",
             f"The seeded simulation through the hardware (sampled, delayed, noisy, force-limited; seed {c.seed}), "
             f"the passive car in the same run as the reference (Wd-weighted floor acceleration "
             f"{cell(passive['car_lateral_acc_weighted_rms_m_s2'])} m/s^2): Wd improvement = 20 log10(Wd passive / "
             f"Wd). The methods that can be designed for a track are designed for {_design_target(c.design_track)}, "
             f"and judged as so designed on the paper's disturbance too.", "",
             f"| controller | designed for | sampled loop stable{NO_LIMIT} | Wd improvement [dB] | force rms [kN] "
             f"| time at force limit [%] | Wd rms [m/s^2] | note |", "|---" * 8 + "|"]
    for entry in data["controllers"]:
        if not entry.get("designed"):
            lines.append(f"| {entry['case']} | {entry['designed_for'] or '-'} | not designed |" + " |" * 5)
            continue
        ride = entry["track_ride"]
        lines.append(f"| {entry['case']} | {entry['designed_for'] or '-'} | {_verdict_cell(entry['sampled_verdict'])} "
                     f"| {cell(ride['wd_improvement_db'])} | {cell(ride['control_force_rms_n'], 1e-3)} "
                     f"| {cell(ride['force_limit_fraction'], 100.0)} "
                     f"| {cell(ride['car_lateral_acc_weighted_rms_m_s2'])} | {ride['note'] or ''} |")
    return lines


#: The mark of a ``Y / Q`` beyond Nadal's limit.
BEYOND_NADAL = "!"


def _y_over_q_cell(ride: dict) -> str:
    """The largest ``Y / Q``, in bold and marked :data:`BEYOND_NADAL` beyond Nadal's limit."""
    value = cell(ride["max_y_over_q"])
    return f"**{value}{BEYOND_NADAL}**" if ride["beyond_nadal_limit"] else value


def _nonlinear_table(result: ComparisonResult) -> list[str]:
    """The ride of every case on the track on the nonlinear car through the hardware: the Wd
    improvement over the passive car on the nonlinear car in the same run, Wz, the flange contact by
    the contact law, the largest Y/Q against Nadal's limit, the rms force, the time at the force limit
    and the run time; a failed run says why."""
    data = result.to_dict()
    c = result.config
    passive = data["passive_nonlinear_ride"]
    rides = [passive] + [e["nonlinear_ride"] for e in data["controllers"] if e.get("nonlinear_ride")]
    ran = [ride for ride in rides if ride["ok"]]
    nadal = f" (Nadal's limit {ran[0]['nadal_limit']:.2f})" if ran else ""
    if passive["ok"]:
        reference = (f"the passive car on the nonlinear car in the same run is the reference (Wd-weighted floor "
                     f"acceleration {cell(passive['car_lateral_acc_weighted_rms_m_s2'])} m/s^2, in flange contact "
                     f"{cell(passive['wheel_flange_contact_fraction'], 100.0)} % of the time, max Y/Q "
                     f"{_y_over_q_cell(passive)} against Nadal's limit {cell(passive['nadal_limit'])}): Wd improvement "
                     f"= 20 log10(Wd passive / Wd)")
    else:
        reference = f"the passive car's ride on the nonlinear car failed ({passive['error']}): no Wd improvement"
    lines = [f"## On the nonlinear car: {data['track']}, {c.speed_m_s * 3.6:.0f} km/h, {c.nonlinear_duration_s:g} s",
             "", f"The same seeded track on the nonlinear car (the contact law, creep saturation and the flange) "
             f"through the same hardware; {reference}. Flange contact: the share of the time in flange contact by "
             f"the contact law" + (f" ({ran[0]['wheel_flange_contact_rule']})" if ran else "")
             + f". Y/Q: the largest lateral force over the static wheel load of any wheel; "
             f"{BEYOND_NADAL} (in bold) beyond Nadal's flange-climbing limit. Run time: wall-clock.", "",
             f"| controller | Wd improvement [dB] | Wz | flange contact [% of time] | max Y/Q{nadal} | force rms [kN] "
             f"| time at force limit [%] | run time [s] | note |", "|---" * 9 + "|"]
    for entry in data["controllers"]:
        ride = entry.get("nonlinear_ride")
        if not entry.get("designed"):
            lines.append(f"| {entry['case']} | not designed |" + " |" * 7)
            continue
        if ride is None:
            continue
        if not ride["ok"]:
            lines.append(f"| {entry['case']} |" + " |" * 6 + f" {cell(ride['run_time_s'])} | failed: {ride['error']} |")
            continue
        lines.append(f"| {entry['case']} | {cell(ride['wd_improvement_db'])} | {cell(ride['wz_lateral'])} "
                     f"| {cell(ride['wheel_flange_contact_fraction'], 100.0)} | {_y_over_q_cell(ride)} "
                     f"| {cell(ride['control_force_rms_n'], 1e-3)} | {cell(ride['force_limit_fraction'], 100.0)} "
                     f"| {cell(ride['run_time_s'])} | |")
    return lines


def write_comparison(result: ComparisonResult, out_dir: str | os.PathLike[str],
                     progress: Callable[[int], object] | None = None) -> list[Path]:
    """Write :data:`COMPARISON_FILES` to ``out_dir``, all or none.

    Parameters
    ----------
    result : ComparisonResult
        What :func:`railcar.studies.compare.compare_controllers` returns.
    out_dir : str or os.PathLike
        The folder to write into; made if it does not exist (and removed again if the writing
        fails).
    progress : callable or None, optional
        Called with 1 after each figure is drawn. Default ``None``: no progress.

    Returns
    -------
    list of pathlib.Path
        The files written, in ``out_dir``.

    Raises
    ------
    railcar.errors.ExportError
        A file that cannot be written.
    """
    with staged_folder(out_dir, "railcar-compare") as staging:
        write_text(staging / "comparison.json", json_text(result.to_dict()))
        write_text(staging / "comparison.md", comparison_markdown(result))
        save_figures(result, COMPARISON_FIGURES, staging, progress)
    return staging.written
