"""The files of ``railcar robustness``: ``robustness.csv`` (a row per sample, controller and speed,
with the sample's parameters), ``robustness.json`` (the summary), ``robustness.md`` (the table),
and the figures: histograms of the largest closed-loop real part, the stability maps over conicity
and speed, the critical speeds. Each file is written completely or not at all; the sweep's own
``samples.jsonl`` stays beside them (it is what ``--resume`` reads)."""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

import numpy as np
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure

from ..files import staged_folder, write_text
from ..studies.robustness import (
    CRITICAL_SEARCH_M_S,
    EPS_MARGIN,
    H2_FLOOR,
    H2_FORCE,
    H2_WHEELSET,
    MAX_REAL,
    NONLINEAR_CRITICAL,
    Metric,
    RobustnessResult,
)
from ..units import m_s_to_kmh
from .figures import save_figures
from .tables import json_text
from .tables import markdown_cell as cell

__all__ = ["ROBUSTNESS_FIGURES", "ROBUSTNESS_FILES", "robustness_csv", "robustness_markdown", "write_robustness",
           "write_robustness_csv"]


def _text(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _write_csv(result: RobustnessResult, stream: TextIO) -> None:
    columns = result.table_columns()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(columns)
    for row in result.iter_rows():
        writer.writerow([_text(row.get(c)) for c in columns])


def robustness_csv(result: RobustnessResult) -> str:
    """Every row, sorted by sample, in the columns of :meth:`RobustnessResult.table_columns` (floats
    written exactly: ``repr``), as one string (for a large sweep, :func:`write_robustness_csv`)."""
    stream = io.StringIO()
    _write_csv(result, stream)
    return stream.getvalue()


def write_robustness_csv(result: RobustnessResult, path: str | os.PathLike[str]) -> Path:
    """The text of :func:`robustness_csv` written to ``path`` a row at a time (the table is never
    in memory whole), completely or not at all; the path written."""
    target = Path(path)
    with staged_folder(target.parent, "robustness-csv") as staging, open(
            staging / target.name, "w", encoding="utf-8", newline="") as stream:
        _write_csv(result, stream)
    return target


EPS_STATUS_TEXT = {"boundary": "eps_0 found", "stable_throughout": "no eps_0 up to the scan's end (10 s)",
                   "unstable_at_lowest": "unstable already at the scan's start"}


def robustness_markdown(result: RobustnessResult) -> str:
    data = result.to_dict()
    c = result.config
    lines = [f"# Robustness of {data['vehicle']}: {c.samples} vehicles ({c.method}, seed {c.seed})", "",
             f"Uncertainty model {result.model.name!r}: " + ", ".join(
                 f"{p.name} {'same as ' + p.same_as if p.same_as else f'{p.kind} [{p.low:g}, {p.high:g}]'}"
                 for p in result.model.parameters) + ".", "",
             f"Controllers designed on the nominal vehicle at {data['design_speed_km_h']:g} km/h and kept fixed; "
             f"judged at {', '.join(f'{v:g}' for v in data['speeds_km_h'])} km/h with the hardware's actuators. "
             f"Passive critical speed of the nominal vehicle: {cell(data['passive_critical_speed_km_h'], 1, 4)} km/h.",
             "", f"| controller | stable | worst max Re [{MAX_REAL.unit}] | worst case searched [{MAX_REAL.unit}] "
             f"| sampled loop stable | eps_0 / eps (p5) | H2 wheelset [{H2_WHEELSET.unit}] p50 "
             f"| H2 floor [{H2_FLOOR.unit}] p50 | H2 force [{H2_FORCE.unit}] p50 "
             "| critical speed, fixed [km/h] | scheduled [km/h] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in data["controllers"]:
        worst_case = s.get("worst_case") or {}
        critical = s.get("critical_speed") or {}

        def p(metric: Metric, q: str = "p50", summary: dict = s) -> object:
            return (summary.get(metric.percentiles) or {}).get(q)

        fixed_text = critical_speed_text(critical.get("fixed", critical))
        scheduled_text = critical_speed_text(critical.get("scheduled"))
        lines.append(f"| {s['controller']} | {cell(s['fraction_stable'])} | {cell(s['worst_max_real_eigenvalue'])} "
                     f"| {cell(worst_case.get(MAX_REAL.key))} "
                     f"| {cell(s.get('fraction_sampled_stable'))} "
                     f"| {cell(p(EPS_MARGIN, 'p5'))} | {cell(p(H2_WHEELSET))} "
                     f"| {cell(p(H2_FLOOR))} | {cell(p(H2_FORCE))} | {fixed_text} "
                     f"| {scheduled_text} |")
    lines += ["", "H2 figures: stationary rms under independent unit white forces (1 N^2 s) on the four wheelsets. "
              "The worst case searched starts from the corners of the box and the worst samples (Powell's method)."]
    for s in data["controllers"]:
        counts = s.get("eps_scan_status_counts")
        if counts:
            lines += ["", f"eps scan of {s['controller']}: " + ", ".join(
                f"{EPS_STATUS_TEXT.get(status, status)} on {n}" for status, n in counts.items())
                + " samples (eps_0 / eps percentiles over the first)."]
    if len(data["speeds_km_h"]) > 1:
        speeds = data["speeds_km_h"]
        lines += ["", "Fraction stable by speed (continuous loop; sampled loop in brackets):", "",
                  "| controller | " + " | ".join(f"{v:g} km/h" for v in speeds) + " |",
                  "|---|" + "---|" * len(speeds)]
        for s in data["controllers"]:
            cells = []
            for v in speeds:
                entry = s["by_speed_km_h"][f"{v:g}"]
                sampled = entry.get("fraction_sampled_stable")
                cells.append(cell(entry["fraction_stable"]) + (f" ({cell(sampled)})" if sampled is not None else ""))
            lines.append(f"| {s['controller']} | " + " | ".join(cells) + " |")
    if c.nonlinear:
        lines += nonlinear_markdown(result)
    for s in data["controllers"]:
        worst_case = s.get("worst_case")
        if worst_case:
            changed = ", ".join(f"{k} = {v:.4g}" for k, v in worst_case["parameters"].items())
            lines += ["", f"Worst case of {s['controller']}: max Re {worst_case[MAX_REAL.key]:.4g} {MAX_REAL.unit} "
                      f"at {changed}."]
    return "\n".join(lines) + "\n"


def nonlinear_percentile_text(summary: dict, percentile: str) -> str:
    """A percentile of a controller's nonlinear critical speeds in km/h, or where it lies when among the
    cars outside the search range (``< 100``: at or below the lowest speed searched; ``> 500``: above the
    highest)."""
    value = (summary.get(NONLINEAR_CRITICAL.percentiles) or {}).get(percentile)
    if value is not None:
        return f"{m_s_to_kmh(value):.1f}"
    side = (summary.get("nonlinear_percentiles_outside_range") or {}).get(percentile)
    low, high = summary.get("nonlinear_search_range_m_s") or (None, None)
    if side == "below" and low is not None:
        return f"<= {m_s_to_kmh(low):g}"
    if side == "above" and high is not None:
        return f"> {m_s_to_kmh(high):g}"
    return "-"


def nonlinear_markdown(result: RobustnessResult) -> list[str]:
    """The lines of the nonlinear critical speeds' table (``--nonlinear``)."""
    c = result.config
    search = c.hunting_config()
    design = m_s_to_kmh(c.design_speed_m_s)
    lines = ["", f"Nonlinear critical speed (the lowest speed at which the car, started hunting, keeps a limit cycle; "
             f"searched from {m_s_to_kmh(search.to_m_s):g} down to {m_s_to_kmh(search.from_m_s):g} km/h in steps of "
             f"{m_s_to_kmh(search.step_m_s):g} km/h, then {search.bisection_steps} bisection steps, to "
             f"{m_s_to_kmh(search.step_m_s / 2**search.bisection_steps):.3g} km/h; the controllers "
             f"{'through the hardware' if c.sampled else 'continuous, with the force limit'}):", "",
             f"| controller | p5 [km/h] | p50 [km/h] | p95 [km/h] | hunting below {design:g} km/h | at or below the "
             "range | above the range | failed |", "|---|---|---|---|---|---|---|---|"]
    for s in result.to_dict()["controllers"]:
        counts = s.get("nonlinear_critical_status_counts") or {}
        lines.append(f"| {s['controller']} | " + " | ".join(nonlinear_percentile_text(s, f"p{p}") for p in (5, 50, 95))
                     + f" | {cell(s.get('fraction_nonlinear_hunting_below_design_speed'))} "
                     f"| {counts.get('hunting_at_lowest', 0)} | {counts.get('no_hunting', 0)} "
                     f"| {counts.get('failed', 0)} |")
    return lines


def eigenvalue_figure(result: RobustnessResult) -> Figure:
    figure = Figure(figsize=(9.0, 5.0), layout="constrained")
    axes = figure.subplots()
    for k, name in enumerate(result.config.controllers):
        values = result.abscissae(name)
        if values.size:
            axes.hist(values, bins=40, histtype="step", linewidth=1.5, color=f"C{k}",
                      label=f"{name} ({np.mean(values < 0) * 100:.1f} % stable)")
    axes.axvline(0.0, color="k", linestyle=":")
    axes.set_xlabel(f"largest real part of the closed-loop poles [{MAX_REAL.unit}]")
    axes.set_ylabel("vehicles")
    axes.set_title(f"{result.vehicle.name}: {result.config.samples} uncertain vehicles at "
                   f"{m_s_to_kmh(result.config.speeds_m_s[0]):g} km/h")
    axes.legend(fontsize=8)
    axes.grid(True, alpha=0.3)
    return figure


def map_figure(result: RobustnessResult) -> Figure:
    names = [n for n in result.config.controllers if n in result.stability_maps]
    columns = min(3, max(1, len(names)))
    rows = int(np.ceil(len(names) / columns)) or 1
    figure = Figure(figsize=(4.2 * columns, 3.6 * rows), layout="constrained")
    grid = figure.subplots(rows, columns, squeeze=False)
    if result.map_axes is not None:
        conicities, speeds = result.map_axes
        for axes, name in zip(grid.flat, names, strict=False):
            values = result.stability_maps[name]
            limit = max(float(np.max(np.abs(values))), 1e-3)
            mesh = axes.pcolormesh(m_s_to_kmh(1.0) * speeds, conicities, values, cmap="RdBu_r", shading="auto",
                                   norm=TwoSlopeNorm(0.0, -limit, limit))
            if np.min(values) < 0 < np.max(values):
                axes.contour(m_s_to_kmh(1.0) * speeds, conicities, values, levels=[0.0], colors="k")
            axes.plot(m_s_to_kmh(result.config.design_speed_m_s), result.vehicle.gamma, "k*", markersize=9)
            axes.set_title(name, fontsize=9)
            axes.set_xlabel("speed [km/h]")
            axes.set_ylabel("conicity")
            figure.colorbar(mesh, ax=axes, label="max Re [1/s]")
    for axes in list(grid.flat)[len(names):]:
        axes.set_visible(False)
    return figure


def critical_speed_text(entry: dict | None) -> str:
    """A closed-loop critical-speed entry (:func:`~railcar.studies.robustness.closed_loop_critical_speed`,
    or the passive car's) in words: the speed, or how the search ended without one."""
    if not entry:
        return "-"
    for key, words in (("critical_speed_km_h", "{:.4g}"), ("design_fails_at_km_h", "design fails at {:.4g}"),
                       ("unstable_at_km_h", "unstable at {:.4g}"), ("stable_up_to_km_h", "none up to {:.4g}")):
        if entry.get(key) is not None:
            return words.format(entry[key])
    return "-"


def speeds_figure(result: RobustnessResult) -> Figure:
    """Each controller's closed-loop critical speed, fixed and scheduled with speed: hatched where
    the loop is stable up to the search's ceiling, cross-hatched up to where a scheduled design fails,
    dotted where the loop is unstable from the search's lowest speed."""
    figure = Figure(figsize=(8.0, 4.5), layout="constrained")
    axes = figure.subplots()
    names = list(result.config.controllers)
    ceiling = m_s_to_kmh(CRITICAL_SEARCH_M_S[1])
    labelled: set[str] = set()

    def bar(position: float, entry: dict, color: str, label: str) -> None:
        speed = entry.get("critical_speed_km_h")
        fails, unstable = entry.get("design_fails_at_km_h"), entry.get("unstable_at_km_h")
        if speed is not None:
            height, hatch, kind = speed, None, label
        elif fails is not None:
            height, hatch, kind = fails, "xx", f"{label}: design fails"
        elif unstable is not None:
            height, hatch, kind = unstable, "..", f"{label}: unstable from the lowest speed"
        else:
            height, hatch, kind = entry.get("stable_up_to_km_h") or ceiling, "//", f"{label}: none up to the ceiling"
        axes.bar(position, height, 0.4, color=color, hatch=hatch, edgecolor="k" if hatch else color,
                 label=None if kind in labelled else kind)
        labelled.add(kind)

    for k, name in enumerate(names):
        entry = result.critical_speeds.get(name) or {}
        fixed = entry.get("fixed", entry)
        bar(k - 0.2, fixed, "C0", "fixed design")
        if entry.get("scheduled") is not None:
            bar(k + 0.2, entry["scheduled"], "C1", "scheduled with speed")
    axes.axhline(m_s_to_kmh(result.config.design_speed_m_s), color="k", linestyle=":", label="design speed")
    axes.set_xticks(range(len(names)), names, rotation=20, ha="right", fontsize=8)
    axes.set_ylabel("closed-loop critical speed [km/h]")
    axes.set_ylim(0, ceiling * 1.25)
    axes.legend(fontsize=7, ncols=2, loc="upper left")
    axes.grid(True, axis="y", alpha=0.3)
    return figure


#: The sweep's figures: file name -> drawing function.
ROBUSTNESS_FIGURES = {"figure_robustness_eigenvalues.png": eigenvalue_figure, "figure_robustness_map.png": map_figure,
                      "figure_robustness_speeds.png": speeds_figure}
ROBUSTNESS_FILES = ("robustness.csv", "robustness.json", "robustness.md", *ROBUSTNESS_FIGURES)


def write_robustness(result: RobustnessResult, out_dir: str | os.PathLike[str],
                     progress: Callable[[int], object] | None = None) -> list[Path]:
    """Write :data:`ROBUSTNESS_FILES` into ``out_dir`` (the sweep's folder, which keeps its
    ``samples.jsonl``), each completely or not at all."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [write_robustness_csv(result, out / "robustness.csv")]
    for name, text in (("robustness.json", json_text(result.to_dict())),
                       ("robustness.md", robustness_markdown(result))):
        write_text(out / name, text)
        written.append(out / name)
    return written + save_figures(result, ROBUSTNESS_FIGURES, out, progress)
