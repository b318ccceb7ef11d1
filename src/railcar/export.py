"""Export of a plant or a controller to MATLAB ``.mat`` and JSON files, with every name and unit.

Both formats hold the same content: the speed, the vehicle parameters, the
matrices ``A``, ``B`` (control), ``B_disturbance``, ``B_track``, ``C`` (measured),
``C_performance`` and its ``D`` blocks, and the names of states, inputs and
outputs. Files are written atomically: complete or not at all.
"""

from __future__ import annotations

import io
import json
import os
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.io

from .errors import ExportError
from .files import write_bytes_atomically, write_text_atomically
from .plant import SIGNAL_UNITS, RailcarPlant

if TYPE_CHECKING:
    from .design import SlidingManifoldController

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


def _to_mat_value(value: Any) -> Any:
    """JSON-like data to what scipy.io.savemat writes well: arrays, cells of strings, structs."""
    if isinstance(value, dict):
        return {key: _to_mat_value(item) for key, item in value.items()}
    if isinstance(value, list) and value and all(isinstance(item, str) for item in value):
        return np.array(value, dtype=object)
    if isinstance(value, list):
        return np.asarray(value, dtype=float)
    return value


def _mat_bytes(data: dict[str, Any]) -> bytes:
    content = {key: _to_mat_value(value) for key, value in data.items()}
    buffer = io.BytesIO()
    scipy.io.savemat(buffer, content, long_field_names=True, do_compression=True)
    return buffer.getvalue()


def _write(path: str | os.PathLike[str], file_format: str, data: dict[str, Any]) -> None:
    if file_format not in EXPORT_FORMATS:
        raise ExportError(f"unknown export format {file_format!r}; use one of {', '.join(EXPORT_FORMATS)}")
    folder = os.path.dirname(os.fspath(path)) or "."
    if not os.path.isdir(folder):
        raise ExportError(f"cannot write {os.fspath(path)!r}: folder {folder!r} does not exist")
    try:
        if file_format == "json":
            write_text_atomically(path, json.dumps(data, indent=1) + "\n")
        else:
            write_bytes_atomically(path, _mat_bytes(data))
    except OSError as exc:
        raise ExportError(f"cannot write {os.fspath(path)!r}: {exc.strerror or exc}") from None


def export_plant(plant: RailcarPlant, path: str | os.PathLike[str], file_format: str) -> None:
    """Write the plant to ``path`` as ``mat`` or ``json``."""
    _write(path, file_format, plant_to_dict(plant))


def controller_to_dict(controller: SlidingManifoldController, sample_rate_hz: float | None = None,
                       method: str = "zoh") -> dict[str, Any]:
    """The controller as plain data: design matrices, the fraction's coefficients and the
    balanced realisation ``x_c_dot = A x_c + B sigma``, ``u = C x_c + D sigma``; with
    ``sample_rate_hz`` also its discretisation (``zoh`` or ``bilinear``, scipy ``cont2discrete``)."""
    realization = controller.realization
    data: dict[str, Any] = {
        "format": "railcar-controller-1",
        "vehicle": controller.plant.params.name,
        "speed_m_s": controller.plant.speed_m_s,
        "sensor_layout": controller.plant.sensors.name,
        "input_names": [f"sigma_{name}" for name in controller.plant.output_names],
        "output_names": list(controller.plant.input_names),
        "rho": controller.rho, "nu": controller.nu, "eps": controller.eps,
        "H_rho": controller.H_rho.tolist(),
        "D_coefficients": controller.D.tolist(),
        "N_bar_coefficients": controller.N_bar.tolist(),
        "N_coefficients": controller.N.tolist(),
        "W": controller.W.tolist(),
        "fraction": "u(s) = (sum_k D_k (eps s)^k, k >= 1)^-1 (sum_k N_k s^k) sigma(s)",
        "A": realization.A.tolist(), "B": realization.B.tolist(),
        "C": realization.C.tolist(), "D": realization.D.tolist(),
        "realization": realization.method,
    }
    if sample_rate_hz is not None:
        if not (np.isfinite(sample_rate_hz) and sample_rate_hz > 0):
            raise ExportError(f"sample rate must be finite and positive, got {sample_rate_hz!r} Hz")
        if method not in ("zoh", "bilinear"):
            raise ExportError(f"unknown discretisation {method!r}; use 'zoh' or 'bilinear'")
        import scipy.signal

        dt = 1.0 / sample_rate_hz
        Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete(
            (realization.A, realization.B, realization.C, realization.D), dt, method=method)
        data["discrete"] = {"sample_time_s": dt, "method": method, "A": Ad.tolist(), "B": Bd.tolist(),
                            "C": Cd.tolist(), "D": Dd.tolist()}
    return data


def export_controller(controller: SlidingManifoldController, path: str | os.PathLike[str],
                      file_format: str, sample_rate_hz: float | None = None, method: str = "zoh") -> None:
    """Write the controller (and optionally its discretisation) as ``mat`` or ``json``."""
    _write(path, file_format, controller_to_dict(controller, sample_rate_hz, method))
