"""Every figure railcar draws: the passive stability versus speed, and the time histories of the
paper's experiment (Figures 3 to 5 and the car's yaw and roll).

Figures are made with matplotlib's object interface (``matplotlib.figure.Figure``), never with
``pyplot``: nothing here selects a backend or keeps global state, so importing railcar changes
nothing in a notebook, and no screen is needed. :func:`save_figure` writes completely or not at all.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

from ..errors import ExportError
from ..files import write_bytes
from ..units import m_s_to_kmh
from .traces import ExperimentTraces, experiment_traces

if TYPE_CHECKING:  # (not imported here: a drawing process draws without the model, output.background)
    from ..dynamics import StabilityAnalysis
    from ..files import StagedFolder
    from ..studies import ComparisonResult, ExperimentResult

__all__ = [
    "FIGURE_FORMATS",
    "comparison_bode_figure",
    "comparison_time_figure",
    "comparison_trade_off_figure",
    "experiment_figure",
    "run_style",
    "save_figure",
    "save_figures",
    "stability_figure",
]

#: File formats :func:`save_figure` writes (by suffix).
FIGURE_FORMATS = ("png", "pdf", "svg")
FIGURE_DPI = 150
#: zlib level of PNG files: 1 encodes a figure in a fifth less time than the default 6, for files
#: a fifth larger (the pixels are the same).
PNG_COMPRESS_LEVEL = 1

#: Fixed margins of the experiment's figures (fractions of the figure): they fit its labels, and
#: cost nothing, where a tight layout costs a third of the figure's drawing time.
EXPERIMENT_MARGINS = {"left": 0.095, "right": 0.985, "top": 0.905, "bottom": 0.08, "hspace": 0.1}

_COLOURS = ("C0", "C3", "C2", "C1", "C4", "C5", "C6", "C8", "C9")


def figure_format(path: str | os.PathLike[str]) -> str:
    """The format a figure path asks for, or :class:`~railcar.errors.ExportError` for an unknown suffix."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FIGURE_FORMATS:
        raise ExportError(f"cannot write a figure to {os.fspath(path)!r}: use a file name ending in "
                          f"{', '.join('.' + f for f in FIGURE_FORMATS)}")
    return suffix


def save_figures(result: object, figures: Mapping[str, Callable[[Any], Figure]], folder: Path | StagedFolder,
                 progress: Callable[[int], object] | None = None) -> list[Path]:
    """Draw each of ``figures`` (file name -> its drawing function of ``result``) into ``folder`` (a
    directory, or the staging folder of files written all or none), each file complete or absent,
    with ``progress(1)`` after each; the paths written."""
    written = []
    for name, draw in figures.items():
        path = folder / name
        save_figure(draw(result), path)
        written.append(path)
        if progress is not None:
            progress(1)
    return written


def save_figure(figure: Figure, path: str | os.PathLike[str], tight: bool = True) -> None:
    """Save a figure to ``path`` completely or not at all; the format follows the suffix.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure to save (at 150 dpi).
    path : str or os.PathLike
        The file to write, ending in ``.png``, ``.pdf`` or ``.svg`` (:data:`FIGURE_FORMATS`).
    tight : bool, optional
        Crop to what is drawn (one more layout pass); off for figures with fixed margins.
        Default ``True``.

    Raises
    ------
    railcar.errors.ExportError
        A suffix that is not one of :data:`FIGURE_FORMATS`, or a destination that cannot be
        written.
    """
    file_format = figure_format(path)
    buffer = io.BytesIO()
    options = {"pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL}} if file_format == "png" else {}
    figure.savefig(buffer, format=file_format, dpi=FIGURE_DPI, bbox_inches="tight" if tight else None, **options)
    write_bytes(path, buffer.getvalue())


# --------------------------------------------------------------------------- stability
def stability_figure(analysis: StabilityAnalysis, title: str | None = None) -> Figure:
    """Eigenvalues versus speed (root locus coloured by speed) and the largest real part versus speed.

    The root locus shows the eigenvalues with ``|Re| < 60`` 1/s (the creep-damped modes lie far to
    the left), their frequency in Hz against their real part in 1/s, speeds in km/h; the critical
    speed, when there is one, is marked on the right.

    Parameters
    ----------
    analysis : StabilityAnalysis
        The passive car's eigenvalues over a speed sweep
        (:class:`~railcar.dynamics.stability.StabilityAnalysis`).
    title : str or None, optional
        The figure's title. Default ``None``: "passive stability of" the vehicle's name.

    Returns
    -------
    matplotlib.figure.Figure
        The two-panel figure.
    """
    points, critical = analysis.points, analysis.critical
    speeds = m_s_to_kmh(np.array([p.speed_m_s for p in points]))
    figure = Figure(figsize=(12, 4.8))
    locus, margin = figure.subplots(1, 2)
    for point in points:
        upper = point.eigenvalues[point.eigenvalues.imag >= 0]
        keep = np.abs(upper.real) < 60.0  # the creep-damped modes lie far to the left
        scatter = locus.scatter(upper.real[keep], upper.imag[keep] / (2 * np.pi),
                                c=np.full(keep.sum(), m_s_to_kmh(point.speed_m_s)), s=6,
                                cmap="viridis", vmin=speeds.min(), vmax=speeds.max())
    figure.colorbar(scatter, ax=locus, label="speed [km/h]")
    locus.axvline(0.0, color="k", lw=0.8)
    locus.set_xlabel("real part [1/s]")
    locus.set_ylabel("frequency (imaginary part / 2 pi) [Hz]")
    locus.set_title("eigenvalues versus speed (|Re| < 60 1/s)")
    locus.grid(True, alpha=0.3)

    margin.plot(speeds, [p.spectral_abscissa for p in points], "o-", ms=3, label="largest real part")
    margin.axhline(0.0, color="k", lw=0.8)
    if critical.speed_m_s is not None:
        margin.axvline(m_s_to_kmh(critical.speed_m_s), color="C3", ls="--",
                       label=f"critical speed {m_s_to_kmh(critical.speed_m_s):.1f} km/h, "
                             f"{critical.frequency_hz:.2f} Hz")
    margin.set_xlabel("speed [km/h]")
    margin.set_ylabel("largest real part of the eigenvalues [1/s]")
    margin.set_title("stability margin versus speed")
    margin.grid(True, alpha=0.3)
    margin.legend(loc="best")
    figure.suptitle(title or f"passive stability of {analysis.vehicle.name}")
    return figure


# --------------------------------------------------------------------------- the experiment
def run_style(traces: ExperimentTraces, run: str) -> dict[str, object]:
    """Line style of a run: the reference run thin and grey, the others in colour, alternately dashed."""
    if run == traces.reference_run:
        return {"color": "0.6", "lw": 0.8, "ls": "-", "label": traces.run_labels[run]}
    index = [r for r in traces.run_names if r != traces.reference_run].index(run)
    return {"color": _COLOURS[index % len(_COLOURS)], "lw": 1.2, "ls": "-" if index % 2 == 0 else "--",
            "label": traces.run_labels[run]}


def experiment_figure(result: ExperimentResult | ExperimentTraces, signal: str, scale: float, label: str,
                      title: str) -> Figure:
    """Every run of one signal of an experiment (or of its traces, :mod:`railcar.output.traces`). The
    lower panel zooms on the runs other than the reference; for a control force it shows instead
    what each controller leaves of the disturbance, u + d.

    Parameters
    ----------
    result : ExperimentResult or ExperimentTraces
        What :func:`railcar.studies.paper.run_paper_experiment` returns, or its traces
        (:class:`~railcar.output.traces.ExperimentTraces`, holding ``signal``).
    signal : str
        The output to draw (``"y_1"``, ``"car_lateral_acceleration"``, ...); a name starting
        with ``u_`` (``u_1`` to ``u_4``) is a control force, drawn with minus the disturbance.
    scale : float
        The factor from the signal's SI unit to the unit shown (1e3 for m to mm, 1e-3 for N to
        kN).
    label : str
        The vertical axis's label, ending with the unit shown in brackets (``"... [mm]"``); the
        lower panel repeats that unit.
    title : str
        The figure's title; the vehicle, the speed (km/h) and the seed are added below it.

    Returns
    -------
    matplotlib.figure.Figure
        The two-panel figure, with the fixed margins of :data:`EXPERIMENT_MARGINS`.
    """
    traces = result if isinstance(result, ExperimentTraces) else experiment_traces(result, (signal,))
    time = traces.time
    figure = Figure(figsize=(10, 6.4))
    top, bottom = figure.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [1.2, 1]})
    control = signal.startswith("u_")
    index = int(signal.split("_")[1]) - 1 if control else None
    for run in traces.run_names:
        top.plot(time, traces.signal(run, signal) * scale, **run_style(traces, run))
    if control:
        top.plot(time, -traces.disturbance[:, index] * scale, color="k", lw=0.6, ls=":",
                 label=f"minus the disturbance force, -d_{index + 1}")
    for run in traces.run_names:
        if run == traces.reference_run:
            continue
        values = traces.signal(run, signal)
        if control:
            values = values + traces.disturbance[:, index]
        bottom.plot(time, values * scale, **run_style(traces, run))
    unit = label[label.rindex("["):]
    top.set_ylabel(label)
    bottom.set_ylabel(f"net force u_{index + 1} + d_{index + 1} {unit}" if control
                      else f"without the reference run {unit}")
    bottom.set_xlabel("time [s]")
    top.set_title(f"{title}\n{traces.vehicle_name}, {m_s_to_kmh(traces.speed_m_s):.0f} km/h, seed {traces.seed}")
    for axis in (top, bottom):
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize=8)
    figure.subplots_adjust(**EXPERIMENT_MARGINS)
    return figure


# --------------------------------------------------------------------------- the comparison
def comparison_trade_off_figure(result: ComparisonResult) -> Figure:
    """Per layout: rms front wheelset displacement (filled) and car body acceleration (open), relative
    to the passive car, against the rms force the sensor noise causes (the constrained sliding-manifold
    search's candidates, and each controller), and against the sample rate."""
    layouts = result.layouts
    figure = Figure(figsize=(12, 4.8 * len(layouts)))
    axes = figure.subplots(len(layouts), 2, squeeze=False)
    for row, layout in enumerate(layouts):
        noise_axis, rate_axis = axes[row]
        points = result.noise_trade_off.get(layout, [])
        if points:
            noise = [max(p["noise_force_rms_n"], 1e-3) for p in points]
            noise_axis.scatter(noise, [p["displacement_rms_ratio"] for p in points], s=10, color="0.6",
                               label="sliding-manifold candidates: displacement")
            noise_axis.scatter(noise, [p["car_acceleration_rms_ratio"] for p in points], s=10, facecolors="none",
                               edgecolors="0.6", label="sliding-manifold candidates: car acceleration")
        passive = next((e.figures.performance for e in result.entries_on(layout)
                        if e.controller_name == "passive" and e.figures and e.figures.performance), None)
        for index, entry in enumerate(result.entries_on(layout)):
            colour = _COLOURS[index % len(_COLOURS)]
            f = entry.figures
            if f is not None and f.performance and passive:
                x = [max(f.noise_force_rms_n or 0.0, 1e-3)]
                noise_axis.scatter(x, [f.performance.front_wheelset_rms_displacement_m
                                       / passive.front_wheelset_rms_displacement_m], s=50, color=colour,
                                   marker="D", label=entry.controller_name)
                noise_axis.scatter(x, [f.performance.car_rms_lateral_acceleration_m_s2
                                       / passive.car_rms_lateral_acceleration_m_s2], s=50, facecolors="none",
                                   edgecolors=colour, marker="D")
            stable_points = [p for p in entry.rate_trade_off if p["displacement_rms_ratio"] is not None]
            rates = [p["sample_rate_hz"] for p in stable_points]
            if rates:
                rate_axis.plot(rates, [p["displacement_rms_ratio"] for p in stable_points], "o-", color=colour, ms=4,
                               label=f"{entry.controller_name}: displacement")
                rate_axis.plot(rates, [p["car_acceleration_rms_ratio"] for p in stable_points], "o--", color=colour,
                               ms=4, mfc="none", label=f"{entry.controller_name}: car acceleration")
        noise_axis.set_xscale("log")
        noise_axis.set_xlabel("rms force caused by the sensor noise [N]")
        noise_axis.set_ylabel("rms / passive (filled: front wheelset, open: car body)")
        noise_axis.set_title(f"{layout} sensors: performance against noise-induced force")
        rate_axis.set_xscale("log")
        rate_axis.set_xlabel("sample rate [Hz] (missing: sampled loop unstable)")
        rate_axis.set_ylabel("rms / passive (solid: front wheelset, dashed: car body)")
        rate_axis.set_title(f"{layout} sensors: performance against sample rate")
        for axis in (noise_axis, rate_axis):
            axis.grid(True, alpha=0.3, which="both")
            axis.legend(fontsize=6, loc="best")
    figure.suptitle(f"{result.vehicle.name}, {m_s_to_kmh(result.config.speed_m_s):.0f} km/h: trade-offs")
    figure.tight_layout()
    return figure


def comparison_bode_figure(result: ComparisonResult) -> Figure:
    """Largest singular value of each controller's K(j w) from the sensors to the forces."""
    layouts = result.layouts
    frequencies_hz = np.logspace(-1, 4, 300)
    figure = Figure(figsize=(10, 4.2 * len(layouts)))
    axes = figure.subplots(len(layouts), 1, squeeze=False)
    for row, layout in enumerate(layouts):
        axis = axes[row][0]
        for index, entry in enumerate(result.entries_on(layout)):
            if entry.controller is None or entry.controller_name == "passive":
                continue
            gains = [np.linalg.norm(entry.controller.frequency_response(2j * np.pi * f), 2) for f in frequencies_hz]
            axis.loglog(frequencies_hz, gains, color=_COLOURS[index % len(_COLOURS)], label=entry.controller_name)
        nyquist = result.config.hardware.implementation.sample_rate_hz / 2
        axis.axvline(nyquist, color="k", ls=":", lw=0.8, label=f"Nyquist frequency ({nyquist:g} Hz)")
        axis.set_xlabel("frequency [Hz]")
        axis.set_ylabel("largest singular value of K [N per sensor unit]")
        axis.set_title(f"{layout} sensors: controller gain")
        axis.grid(True, alpha=0.3, which="both")
        axis.legend(fontsize=7, loc="best")
    figure.tight_layout()
    return figure


def comparison_time_figure(result: ComparisonResult) -> Figure:
    """The front wheelset's displacement and force under the same disturbance and the same noise,
    every controller whose sampled loop is stable, digital loop with everything present."""
    layouts = result.layouts
    figure = Figure(figsize=(11, 5.2 * len(layouts)))
    axes = figure.subplots(2 * len(layouts), 1, squeeze=False, sharex=True)
    for row, layout in enumerate(layouts):
        displacement_axis, force_axis = axes[2 * row][0], axes[2 * row + 1][0]
        for index, entry in enumerate(result.entries_on(layout)):
            run = entry.figures.run if entry.figures is not None else None
            if run is None:
                continue
            style = {"color": "0.6" if entry.controller_name == "passive" else _COLOURS[index % len(_COLOURS)],
                     "lw": 0.8, "label": entry.controller_name}
            displacement_axis.plot(run.time, run.signal("y_1") * 1e3, **style)
            force_axis.plot(run.time, run.signal("u_1") * 1e-3, **style)
        displacement_axis.set_ylabel("y_1 [mm]")
        displacement_axis.set_title(f"{layout} sensors: front wheelset on the paper's disturbance, real hardware")
        force_axis.set_ylabel("force command u_1 [kN]")
        for axis in (displacement_axis, force_axis):
            axis.grid(True, alpha=0.3)
            axis.legend(fontsize=7, loc="upper right")
    axes[-1][0].set_xlabel("time [s]")
    figure.tight_layout()
    return figure
