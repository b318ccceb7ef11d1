"""Export of a plant to MATLAB ``.mat`` and JSON files, with every name and unit.

Both formats hold the same content: the speed, the vehicle parameters, the
matrices ``A``, ``B`` (control), ``B_disturbance``, ``B_track``, ``C`` (measured),
``C_performance`` and its ``D`` blocks, and the names of states, inputs and
outputs. Files are written atomically: complete or not at all.
"""

from __future__ import annotations

import io
import json
import os
from typing import Any

import numpy as np
import scipy.io

from .errors import ExportError
from .files import write_bytes_atomically, write_text_atomically
from .plant import SIGNAL_UNITS, RailcarPlant

EXPORT_FORMATS = ("mat", "json")

_MATRICES = ("A", "B", "B_disturbance", "B_track", "C", "C_performance", "D_performance_control",
             "D_performance_disturbance", "D_performance_track")


def plant_to_dict(plant: RailcarPlant) -> dict[str, Any]:
    """The plant as plain Python data (lists of floats and strings), for JSON."""
    names = {
        "state_names": list(plant.state_names),
        "input_names": list(plant.input_names),
        "disturbance_names": list(plant.disturbance_names),
        "track_names": list(plant.track_names),
        "output_names": list(plant.output_names),
        "performance_names": list(plant.performance_names),
    }
    all_signals = [n for group in names.values() for n in group]
    return {
        "format": "railcar-plant-1",
        "vehicle": plant.params.name,
        "speed_m_s": plant.speed_m_s,
        "sensor_layout": plant.sensors.name,
        "parameters": plant.params.as_dict(),
        **names,
        "units": {name: SIGNAL_UNITS[name] for name in dict.fromkeys(all_signals)},
        **{name: np.asarray(getattr(plant, name)).tolist() for name in _MATRICES},
    }


def plant_to_json(plant: RailcarPlant) -> str:
    """JSON text of :func:`plant_to_dict`."""
    return json.dumps(plant_to_dict(plant), indent=1)


def _mat_bytes(plant: RailcarPlant) -> bytes:
    data = plant_to_dict(plant)
    content: dict[str, Any] = {name: np.asarray(getattr(plant, name)) for name in _MATRICES}
    for key in ("state_names", "input_names", "disturbance_names", "track_names", "output_names",
                "performance_names"):
        content[key] = np.array(data[key], dtype=object)
    content["speed_m_s"] = plant.speed_m_s
    content["vehicle"] = plant.params.name
    content["sensor_layout"] = plant.sensors.name
    content["parameters"] = {k: float(v) for k, v in data["parameters"].items()}
    buffer = io.BytesIO()
    scipy.io.savemat(buffer, content, long_field_names=True, do_compression=True)
    return buffer.getvalue()


def export_plant(plant: RailcarPlant, path: str | os.PathLike[str], file_format: str) -> None:
    """Write the plant to ``path`` as ``mat`` or ``json``."""
    if file_format not in EXPORT_FORMATS:
        raise ExportError(f"unknown export format {file_format!r}; use one of {', '.join(EXPORT_FORMATS)}")
    folder = os.path.dirname(os.fspath(path)) or "."
    if not os.path.isdir(folder):
        raise ExportError(f"cannot write {os.fspath(path)!r}: folder {folder!r} does not exist")
    try:
        if file_format == "json":
            write_text_atomically(path, plant_to_json(plant) + "\n")
        else:
            write_bytes_atomically(path, _mat_bytes(plant))
    except OSError as exc:
        raise ExportError(f"cannot write {os.fspath(path)!r}: {exc.strerror or exc}") from None
