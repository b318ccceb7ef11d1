"""What the experiment's figures plot, as plain arrays and strings.

:class:`ExperimentTraces` holds the time histories of the signals a figure draws, the runs'
labels and the title's facts, and nothing of the model: a drawing process forked before the
model was imported (:mod:`railcar.output.background`) receives it without importing the
controllers, the plant or scipy.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..studies import ExperimentResult

__all__ = ["ExperimentTraces", "experiment_traces", "run_label"]


def run_label(result: ExperimentResult, run: str) -> str:
    """``<run> (<method>, <layout> sensors)``."""
    controller = result.controllers[run]
    return f"{run.replace('_', ' ')} ({controller.name}, {controller.sensor_layout} sensors)"


@dataclass(frozen=True)
class ExperimentTraces:
    """Signals of every run of an experiment on its time grid, the disturbance, the runs' labels
    (reference run first or wherever :attr:`run_names` puts it), and the vehicle, speed (m/s) and
    seed the figures' titles give."""

    time: np.ndarray
    disturbance: np.ndarray
    signals: dict[str, dict[str, np.ndarray]]
    run_names: tuple[str, ...]
    run_labels: dict[str, str]
    reference_run: str
    vehicle_name: str
    speed_m_s: float
    seed: int

    def signal(self, run: str, name: str) -> np.ndarray:
        return self.signals[run][name]


def experiment_traces(result: ExperimentResult, signals: Iterable[str]) -> ExperimentTraces:
    """The traces of ``signals`` (output names) of every run of ``result``."""
    names = tuple(signals)
    return ExperimentTraces(
        time=result.time, disturbance=result.disturbance,
        signals={run: {name: result.runs[run].signal(name) for name in names} for run in result.run_names},
        run_names=tuple(result.run_names), run_labels={run: run_label(result, run) for run in result.run_names},
        reference_run=result.config.reference_run, vehicle_name=result.vehicle.name,
        speed_m_s=float(result.config.speed_m_s), seed=int(result.config.seed))
