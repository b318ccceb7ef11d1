"""The files of ``railcar reproduce``, written all or none: figures 3 to 5 and more,
``summary.json``, ``timeseries.csv`` and ``report.md``.

Every file goes into a hidden staging folder inside the destination and is moved into place only
when all are complete (:func:`railcar.files.staged_folder`), so a failed run leaves the destination
as it was.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from pathlib import Path

from ..files import staged_folder, write_text
from ..studies import ExperimentResult
from .background import FigureDrawer, FigureJob, NamedFigure
from .report import report_markdown
from .tables import json_text, timeseries_csv
from .traces import experiment_traces

__all__ = ["EXPERIMENT_FIGURES", "REPRODUCTION_FILES", "write_reproduction"]

#: file name, signal, scale to the display unit, axis label with unit, title
EXPERIMENT_FIGURES = (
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

#: Every file :func:`write_reproduction` writes.
REPRODUCTION_FILES = tuple(sorted([f[0] for f in EXPERIMENT_FIGURES] + ["report.md", "summary.json",
                                                                        "timeseries.csv"]))


def write_reproduction(result: ExperimentResult, out_dir: str | os.PathLike[str],
                       progress: Callable[[int], object] | None = None,
                       drawer: FigureDrawer | None = None) -> list[Path]:
    """Write figures, ``summary.json``, ``timeseries.csv`` and ``report.md`` to ``out_dir``, all or none;
    ``progress(1)`` after each file. The figures are drawn by ``drawer`` (started before the result
    was computed, so that matplotlib was imported beside the computation), or by one started now.

    Parameters
    ----------
    result : ExperimentResult
        What :func:`railcar.studies.paper.run_paper_experiment` returns.
    out_dir : str or os.PathLike
        The folder to write :data:`REPRODUCTION_FILES` into; made if it does not exist (and
        removed again if the writing fails).
    progress : callable or None, optional
        Called with 1 after each file. Default ``None``: no progress.
    drawer : FigureDrawer or None, optional
        The figure drawer (:class:`~railcar.output.background.FigureDrawer`) to draw the figures
        with. Default ``None``: one is started for this call and stopped after it.

    Returns
    -------
    list of pathlib.Path
        The files written, in ``out_dir``.

    Raises
    ------
    railcar.errors.ExportError
        A file that cannot be written.
    """
    def advance() -> None:
        if progress is not None:
            progress(1)

    with contextlib.ExitStack() as stack:
        if drawer is None:
            drawer = stack.enter_context(FigureDrawer())
        staging = stack.enter_context(staged_folder(out_dir, "railcar-reproduce"))
        # the control-force figures (which also draw the disturbance) take longest: handed over first
        specs = sorted(EXPERIMENT_FIGURES, key=lambda spec: not spec[1].startswith("u_"))
        traces = experiment_traces(result, [spec[1] for spec in specs])  # plain data: see output.traces
        jobs = [FigureJob(staging / name, NamedFigure("experiment_figure", (traces, signal, scale, label, title)),
                          tight=False) for name, signal, scale, label, title in specs]
        captions = {name: title for name, _, _, _, title in EXPERIMENT_FIGURES}
        with drawer.drawing(jobs, progress):  # other processes draw the figures meanwhile
            write_text(staging / "summary.json", json_text(result.to_dict()))
            advance()
            write_text(staging / "timeseries.csv", timeseries_csv(result))
            advance()
            write_text(staging / "report.md", report_markdown(result, captions))
            advance()
    return staging.written
