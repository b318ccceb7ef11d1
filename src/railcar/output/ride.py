"""The files of ``railcar ride``, written all or none: ``ride.json``, ``ride.md`` (the tables) and
the figures: floor acceleration and wheelset-to-track PSDs (passive against every controller),
comfort against speed, and the ride at equal rms control force."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..evaluation.ride import RideFigures
from ..files import staged_folder, write_text
from ..studies.ride import NO_LIMIT_MARK, RideEntry, RideResult
from ..units import m_s_to_kmh
from .figures import save_figures
from .tables import json_text
from .tables import markdown_cell as cell

__all__ = ["RIDE_FIGURES", "RIDE_FILES", "ride_equal_force_figure", "ride_markdown", "ride_psd_figure",
           "ride_speed_figure", "write_ride"]

#: The floor point and wheelset the PSD figure shows.
PSD_FLOOR_POINT = "floor_lateral_acceleration_front"
PSD_WHEELSET = "y_1_rel_track"
_COLOURS = ("k", "C0", "C3", "C2", "C1", "C4", "C5", "C6", "C8", "C9")
#: The footnote of the figures marked :data:`~railcar.studies.ride.NO_LIMIT_MARK`.
NO_LIMIT_NOTE = (f"{NO_LIMIT_MARK} Computed without the force limit: the stationary ride from the frequency domain "
                 f"(the continuous linear loop, without the limit, the sampling and the noise) and the sampled loop's "
                 f"stability (the linear loop, unsaturated). The seeded simulation's figures are through the hardware, "
                 f"with the limit (`figures_ignoring_force_limit` in ride.json lists the others).")


def _table(entries: list[dict], with_simulation: bool) -> list[str]:
    m = NO_LIMIT_MARK
    header = (f"| controller | gain | stable (continuous / sampled){m} | Wz{m} | N_MV (lateral){m} "
              f"| floor rms [m/s^2]{m} | Wd rms [m/s^2]{m} | wheelset-track rms [mm]{m} | P(flange){m} "
              f"| force rms [kN]{m} |")
    lines = [header, "|" + "---|" * (header.count("|") - 1)]
    for e in entries:
        if not e.get("designed"):
            lines.append(f"| {e['controller']} | - | not designed: {e.get('error')} | | | | | | | |")
            continue
        stable = f"{cell(e['stable'])} / {cell(e.get('sampled_stable'))}"
        lines.append(f"| {e['controller']} | {cell(e['output_gain'])} | {stable} | {cell(e['wz_lateral'])} "
                     f"| {cell(e['n_mv'])} | {cell(e['car_lateral_acc_rms_m_s2'])} "
                     f"| {cell(e['car_lateral_acc_weighted_rms_m_s2'])} "
                     f"| {cell(e['wheelset_track_relative_rms_m'], 1e3)} | {cell(e['flange_contact_probability'])} "
                     f"| {cell(e['control_force_rms_n'], 1e-3)} |")
    if with_simulation:
        lines += ["", "Seeded simulation on the synthesised track (the active controllers through their digital "
                  "implementation):", "",
                  "| controller | designed for | Wz | N_MV (5 s windows) | floor rms [m/s^2] | Wd rms [m/s^2] "
                  "| Wd improvement [dB] | wheelset-track rms [mm] "
                  "| flange contact fraction | force rms [kN] | time at the force limit |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for e in entries:
            s = e.get("simulation")
            designed_for = e.get("designed_for") or "-"
            if not s:
                reason = "sampled loop unstable" if e.get("sampled_stable") is False else "none"
                lines.append(f"| {e['controller']} | {designed_for} | {reason} | | | | | | | | |")
                continue
            if "error" in s:
                lines.append(f"| {e['controller']} | {designed_for} | {s['error']} | | | | | | | | |")
                continue
            lines.append(f"| {e['controller']} | {designed_for} | {cell(s['wz_lateral'])} | {cell(s['n_mv'])} "
                         f"| {cell(s['car_lateral_acc_rms_m_s2'])} | {cell(s['car_lateral_acc_weighted_rms_m_s2'])} "
                         f"| {cell(e.get('simulated_wd_improvement_db'))} "
                         f"| {cell(s['wheelset_track_relative_rms_m'], 1e3)} | {cell(s['flange_contact_fraction'])} "
                         f"| {cell(s['control_force_rms_n'], 1e-3)} | {cell(s.get('force_limit_fraction'))} |")
    return lines


def ride_markdown(result: RideResult) -> str:
    """The ride as markdown: the stationary ride per controller, the simulation, the equal-force
    comparison and the speed sweep.

    Parameters
    ----------
    result : RideResult
        What :func:`railcar.studies.ride.run_ride` returns.

    Returns
    -------
    str
        The markdown document, ending with a newline (figures in the units of the column
        headings: mm, kN, m/s^2, km/h).
    """
    data = result.to_dict()
    c = result.config
    h_f = result.vehicle.h_f
    floor = (f"{abs(h_f):g} m {'above' if h_f >= 0 else 'below'} the car body CG" if result.vehicle.floor_height_given
             else "not given in the vehicle file: taken at the car body CG height")
    lines = [f"# Ride of {result.vehicle.name} on {result.track_name} at {m_s_to_kmh(c.speed_m_s):g} km/h", "",
             f"Track: {result.track_name}, wavelengths {c.band_wavelengths_m[0]:g} to {c.band_wavelengths_m[1]:g} m. "
             f"Floor: {floor}. Flange clearance {c.flange_clearance_m * 1e3:g} mm. Hardware: "
             f"{c.hardware.implementation.sample_rate_hz:g} Hz, {c.hardware.implementation.delay_samples} samples of "
             f"delay, force limit {c.hardware.implementation.force_limit_n} N.", "",
             "Stationary ride from the frequency domain (wheelset delays exact), worst floor point and wheelset: "
             "the continuous linear loop, **without the force limit, the sampling and the sensor noise** (the "
             "seeded simulation below has them). N_MV is the lateral part only (the model has no vertical or "
             "longitudinal motion).", ""]
    lines += _table(data["controllers"], c.simulate)
    lines += ["", NO_LIMIT_NOTE]
    if data["equal_force"]:
        lines += ["", f"## At equal rms control force ({cell(data['equal_force_n'], 1e-3)} kN)", "",
                  "Each controller's output scaled by the gain shown (u = g K(s) y).", ""]
        lines += _table(data["equal_force"], False)
    if data["speed_sweep"]:
        m = NO_LIMIT_MARK
        lines += ["", "## Against speed", "", f"Stationary ride{m}.", "",
                  f"| speed [km/h] | controller | stable{m} | Wz{m} | N_MV{m} | force rms [kN]{m} |",
                  "|---|---|---|---|---|---|"]
        order = {name: k for k, name in enumerate(c.controllers)}
        rows = sorted(data["controllers"] + data["speed_sweep"], key=lambda e: (e["speed_m_s"], order[e["controller"]]))
        for e in rows:
            lines.append(f"| {e['speed_km_h']:.4g} | {e['controller']} | {cell(e.get('stable'))} "
                         f"| {cell(e.get('wz_lateral'))} | {cell(e.get('n_mv'))} "
                         f"| {cell(e.get('control_force_rms_n'), 1e-3)} |")
    return "\n".join(lines) + "\n"


def _stable(entries: list[RideEntry]) -> list[RideEntry]:
    return [e for e in entries if e.response is not None and e.response.stable]


def ride_psd_figure(result: RideResult) -> Figure:
    """PSDs at the main speed: front floor lateral acceleration (Wd-weighted dashed) and the front
    wheelset's displacement relative to the track, the passive car against every stable loop."""
    from ..evaluation.comfort import WEIGHTINGS

    figure = Figure(figsize=(9.0, 7.0), layout="constrained")
    top, bottom = figure.subplots(2, 1, sharex=True)
    for k, entry in enumerate(_stable(result.at(result.config.speed_m_s))):
        r = entry.response
        hz = r.frequencies_rad_s / (2 * np.pi)
        per_hz = 2 * np.pi  # m^2/(rad/s) -> per Hz
        colour = _COLOURS[k % len(_COLOURS)]
        top.loglog(hz, r.output_psd[PSD_FLOOR_POINT] * per_hz, color=colour, label=entry.name)
        top.loglog(hz, r.output_psd[PSD_FLOOR_POINT] * per_hz * WEIGHTINGS["Wd"].magnitude(hz) ** 2, color=colour,
                   linestyle="--", linewidth=0.8)
        bottom.loglog(hz, r.output_psd[PSD_WHEELSET] * per_hz * 1e6, color=colour, label=entry.name)
    top.set_ylabel("front floor lateral acc. PSD [(m/s$^2$)$^2$/Hz]")
    top.set_title(f"{result.vehicle.name}, {result.track_name}, {m_s_to_kmh(result.config.speed_m_s):g} km/h "
                  "(dashed: Wd-weighted)")
    bottom.set_ylabel("front wheelset to track PSD [mm$^2$/Hz]")
    bottom.set_xlabel("frequency [Hz]")
    for axes in (top, bottom):
        axes.grid(True, which="both", alpha=0.3)
    top.legend(fontsize=8, ncol=2)
    return figure


def ride_speed_figure(result: RideResult) -> Figure:
    """Wz and N_MV (lateral) against speed, per controller (stable loops)."""
    figure = Figure(figsize=(9.0, 6.5), layout="constrained")
    top, bottom = figure.subplots(2, 1, sharex=True)
    for k, name in enumerate(result.config.controllers):
        points = sorted((e.speed_m_s, e.response) for e in result.entries
                        if e.name == name and e.response is not None and e.response.stable)
        if not points:
            continue
        speeds = np.array([m_s_to_kmh(v) for v, _ in points])
        figures = [r.figures for _, r in points]
        style = {"color": _COLOURS[k % len(_COLOURS)], "marker": "o", "label": name}
        top.plot(speeds, [f.wz_lateral for f in figures], **style)
        bottom.plot(speeds, [f.n_mv for f in figures], **style)
    top.set_ylabel("Sperling Wz (lateral)")
    bottom.set_ylabel("EN 12299 N_MV (lateral part)")
    bottom.set_xlabel("speed [km/h]")
    top.set_title(f"{result.vehicle.name} on {result.track_name}: comfort against speed")
    for axes in (top, bottom):
        axes.grid(True, alpha=0.3)
    top.legend(fontsize=8, ncol=2)
    return figure


def ride_equal_force_figure(result: RideResult) -> Figure:
    """Wd-weighted floor acceleration and flange-contact probability of every controller at its
    designed gain and at the common rms force."""
    figure = Figure(figsize=(9.0, 5.0), layout="constrained")
    left, right = figure.subplots(1, 2)
    designed = {e.name: e for e in _stable(result.at(result.config.speed_m_s)) if e.name != "passive"}
    equal = {e.name: e for e in _stable(result.equal_force)}
    names = [n for n in designed if n in equal]
    x = np.arange(len(names))
    shown: tuple[tuple[Axes, Callable[[RideFigures], float], str], ...] = (
        (left, lambda f: f.car_lateral_acc_weighted_rms_m_s2, "Wd-weighted floor acc. rms [m/s$^2$]"),
        (right, lambda f: f.flange_contact_probability, "P(|wheelset - track| > clearance)"))
    for axes, figure_of, label in shown:
        axes.bar(x - 0.2, [figure_of(designed[n].response.figures) for n in names], 0.4, label="designed gain")
        axes.bar(x + 0.2, [figure_of(equal[n].response.figures) for n in names], 0.4,
                 label=f"equal force {result.equal_force_n / 1e3:.3g} kN" if result.equal_force_n else "equal force")
        axes.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
        axes.set_ylabel(label)
        axes.grid(True, axis="y", alpha=0.3)
    passive = next((e for e in result.at(result.config.speed_m_s) if e.name == "passive" and e.response), None)
    if passive is not None and passive.response.stable:
        left.axhline(passive.response.figures.car_lateral_acc_weighted_rms_m_s2, color="k", linestyle=":",
                     label="passive")
        right.axhline(passive.response.figures.flange_contact_probability, color="k", linestyle=":")
    left.legend(fontsize=8)
    return figure


#: The ride's figures: file name -> drawing function.
RIDE_FIGURES = {"figure_ride_psd.png": ride_psd_figure, "figure_ride_speed.png": ride_speed_figure,
                "figure_ride_equal_force.png": ride_equal_force_figure}
RIDE_FILES = ("ride.json", "ride.md", *RIDE_FIGURES)


def write_ride(result: RideResult, out_dir: str | os.PathLike[str],
               progress: Callable[[int], object] | None = None) -> list[Path]:
    """Write :data:`RIDE_FILES` to ``out_dir``, all or none.

    Parameters
    ----------
    result : RideResult
        What :func:`railcar.studies.ride.run_ride` returns.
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
    with staged_folder(out_dir, "railcar-ride") as staging:
        write_text(staging / "ride.json", json_text(result.to_dict()))
        write_text(staging / "ride.md", ride_markdown(result))
        save_figures(result, RIDE_FIGURES, staging, progress)
    return staging.written
