"""Export of a plant or a controller to MATLAB ``.mat`` and JSON files, with every name and unit.

A plant file holds the speed, the vehicle parameters, the matrices ``A``, ``B`` (control),
``B_disturbance``, ``B_track``, ``C`` (measured), ``C_performance`` and its ``D`` blocks, and the
names and units of states, inputs and outputs. A controller file holds the controller's
``to_dict()`` and its continuous realisation ``x_c_dot = A x_c + B y``, ``u = C x_c + D y`` (input
the measured outputs, output the actuator forces), optionally with a discretisation. Both
formats hold the same content; files are written completely or not at all (:mod:`railcar.files`),
and JSON can go to standard output (``-``).
"""

from __future__ import annotations

import io
import os
import re
from typing import Any

import numpy as np
import scipy.io

from ..controllers import Controller, DigitalImplementation, check_plant_fits, sampled_loop
from ..controllers.base import check_controller
from ..controllers.sampled import sensor_noise_levels
from ..dynamics import SIGNAL_UNITS, RailcarPlant
from ..dynamics.plant import check_railcar_plant
from ..errors import ExportError
from ..files import STDOUT, write_bytes, write_text
from ..lti import Plant
from ..units import shown
from .tables import json_text, jsonable

__all__ = [
    "DEFAULT_CONTROLLER_FORMAT",
    "EXPORT_FORMATS",
    "controller_to_dict",
    "export_controller",
    "export_plant",
    "plant_to_dict",
]

EXPORT_FORMATS = ("mat", "json")
#: The format of an exported controller when none is named.
DEFAULT_CONTROLLER_FORMAT = "json"

_MATRICES = ("A", "B", "B_disturbance", "B_track", "C", "C_performance", "D_performance_control",
             "D_performance_disturbance", "D_performance_track")


def plant_to_dict(plant: RailcarPlant) -> dict[str, Any]:
    """The plant as plain Python data (lists of floats and strings), for JSON.

    Parameters
    ----------
    plant : RailcarPlant
        The plant (``railcar.build_plant(vehicle, speed_m_s)``).

    Returns
    -------
    dict
        ``format`` (``"railcar-plant-1"``), ``actuator`` (its ``to_dict()`` or ``None``),
        ``vehicle`` (its name), ``speed_m_s`` (m/s), ``sensor_layout``, ``parameters`` (the vehicle's
        SI values, :meth:`~railcar.vehicle.parameters.VehicleParameters.as_dict`), the names of the
        states, inputs, disturbances, track inputs, measured and performance outputs, ``units``
        (signal name to its SI unit) and the matrices ``A``, ``B``, ``B_disturbance``, ``B_track``,
        ``C``, ``C_performance`` and the ``D_performance`` blocks as nested lists (SI).

    Raises
    ------
    railcar.errors.ValidationError
        ``plant`` that is not a :class:`~railcar.dynamics.plant.RailcarPlant`.
    """
    check_railcar_plant(plant)
    names = {
        "state_names": list(plant.state_names),
        "input_names": list(plant.input_names),
        "disturbance_names": list(plant.disturbance_names),
        "track_names": list(plant.track_names),
        "output_names": list(plant.output_names),
        "performance_names": list(plant.performance_names),
    }
    all_signals = [n for group in names.values() for n in group]
    actuator = getattr(plant, "actuator", None)
    return {
        "format": "railcar-plant-1",
        "actuator": actuator.to_dict() if actuator is not None else None,
        "vehicle": plant.vehicle.name,
        "speed_m_s": plant.speed_m_s,
        "sensor_layout": plant.sensors.name,
        "parameters": plant.vehicle.as_dict(),
        **names,
        "units": {name: SIGNAL_UNITS[name] for name in dict.fromkeys(all_signals)},
        **{name: np.asarray(getattr(plant, name)).tolist() for name in _MATRICES},
    }


def controller_to_dict(controller: Controller, implementation: DigitalImplementation | None = None,
                       plant: Plant | None = None) -> dict[str, Any]:
    """The controller's ``to_dict()``, its realisation from y to u with the signal names and units,
    and with an ``implementation`` its discretisation at top level (``Ad, Bd, Cd, Dd``, ``sample_time_s``,
    ``delay_samples``, the discretisation, and the actuator it was checked with), refused
    (:class:`~railcar.errors.ExportError`) when the sampled loop with ``plant`` (default the design
    plant) is unstable.

    Parameters
    ----------
    controller : Controller
        Any controller (what a designer's ``design(plant)`` returns).
    implementation : DigitalImplementation or None, optional
        The digital implementation to discretise the controller with and to check the sampled
        loop for. Default ``None``: the continuous realisation only.
    plant : Plant or None, optional
        The plant to check the sampled loop on; it must measure and actuate the design plant's
        signals. Default ``None``: the controller's design plant.

    Returns
    -------
    dict
        ``format`` (``"railcar-controller-2"``), the controller's ``to_dict()``, ``input_names``
        (the measured outputs y), ``output_names`` (the actuator forces u), ``units`` (SI), the
        realisation ``A``, ``B``, ``C``, ``D`` and the ``law``; with an ``implementation`` also
        ``Ad``, ``Bd``, ``Cd``, ``Dd``, ``sample_time_s`` (s), ``sample_rate_hz`` (Hz),
        ``delay_samples``, the discretisation, the actuator, ``force_limit_n`` (N), the sensor
        noise (rms per measured output in its unit: m, rad, m/s) and the sampled loop's spectral
        radius and decay rate (1/s).

    Raises
    ------
    railcar.errors.ValidationError
        ``controller`` that is not a controller.
    railcar.errors.InterconnectionError
        A ``plant`` that is not a plant, or whose measured outputs or inputs differ from the
        design plant's.
    railcar.errors.DigitalImplementationError
        An ``implementation`` that is not a :class:`~railcar.controllers.sampled.DigitalImplementation`.
    railcar.errors.ExportError
        A sampled loop that is unstable (spectral radius at least 1).
    """
    check_controller(controller)
    if plant is not None:
        check_plant_fits(controller, plant)
    realization = controller.realization
    design_plant = controller.plant
    units = {name: SIGNAL_UNITS.get(name, "") for name in (*design_plant.output_names, *design_plant.input_names)}
    data: dict[str, Any] = {
        "format": "railcar-controller-2",
        **controller.to_dict(),
        "input_names": list(design_plant.output_names),
        "output_names": list(design_plant.input_names),
        "units": units,
        "A": realization.A.tolist(), "B": realization.B.tolist(),
        "C": realization.C.tolist(), "D": realization.D.tolist(),
        "realization_note": realization.method,
        "law": "x_c_dot = A x_c + B y, u = C x_c + D y (continuous); sampled: x_c[k+1] = Ad x_c[k] + Bd y[k], "
               "u[k + delay_samples] = Cd x_c[k] + Dd y[k]",
    }
    if implementation is not None:
        evaluation = design_plant if plant is None else plant
        sampled = sampled_loop(controller, implementation, evaluation)
        if not sampled.stable:
            raise ExportError(
                f"refusing to export the {controller.name} controller sampled at {sampled.sample_rate_hz:g} Hz "
                f"({implementation.discretisation}, {implementation.delay_samples} samples of delay): its sampled loop "
                f"with the plant is unstable (spectral radius {sampled.spectral_radius:.6g} >= 1)")
        actuator = getattr(evaluation, "actuator", None)
        data.update({
            "Ad": sampled.Ad.tolist(), "Bd": sampled.Bd.tolist(), "Cd": sampled.Cd.tolist(), "Dd": sampled.Dd.tolist(),
            "sample_time_s": sampled.sample_time_s, "sample_rate_hz": sampled.sample_rate_hz,
            "delay_samples": implementation.delay_samples, "discretisation": implementation.discretisation,
            "prewarp_hz": implementation.prewarp_hz,
            **(actuator.to_dict() if actuator is not None else {"actuator_order": 0, "actuator_bandwidth_hz": None}),
            "actuator_note": ("tau f_dot = u - f, tau = 1 / (2 pi bandwidth)" if actuator is not None and
                              actuator.order == 1 else "f_dd + 2 zeta w f_dot + w^2 f = w^2 u" if actuator is not None
                              else "ideal: the force is the command"),
            "force_limit_n": implementation.force_limit_n,
            "sensor_noise_rms": dict(zip(evaluation.output_names,
                                         sensor_noise_levels(evaluation, implementation).tolist(), strict=True)),
            "sensor_noise_band_hz": implementation.sensor_noise_band_hz,
            "sensor_noise_note": "white noise of this rms at each sample on each measured output, in its unit "
                                 "(m, rad, m/s): what the sampled loop was checked with",
            "sampled_loop_spectral_radius": sampled.spectral_radius,
            "sampled_loop_decay_rate_per_s": sampled.decay_rate_per_s,
            "sampled_loop_note": "plant (with its actuator) sampled exactly with the command held, this discrete "
                                 "controller, the delay; stable below 1",
        })
    return data


def _mat_field(key: str) -> str:
    """A MATLAB field name: letters, digits and underscores, starting with a letter."""
    name = re.sub(r"\W", "_", key)
    return name if name[:1].isalpha() else f"k_{name}"


def _to_mat_value(value: Any) -> Any:
    """JSON-like data to what scipy.io.savemat writes well: arrays, cells of strings, structs."""
    if isinstance(value, dict):
        return {_mat_field(key): _to_mat_value(item) for key, item in value.items()}
    if isinstance(value, list) and value and all(isinstance(item, str) for item in value):
        return np.array(value, dtype=object)
    if isinstance(value, list):
        try:
            return np.asarray(value, dtype=float)
        except (TypeError, ValueError):  # ragged or mixed lists: a cell array
            return np.array([_to_mat_value(item) for item in value], dtype=object)
    if value is None:
        return np.zeros((0, 0))
    return value


def _mat_bytes(data: dict[str, Any]) -> bytes:
    content = {_mat_field(key): _to_mat_value(value) for key, value in jsonable(data).items()}
    buffer = io.BytesIO()
    scipy.io.savemat(buffer, content, long_field_names=True, do_compression=True)
    return buffer.getvalue()


def _check_destination(path: object, file_format: object) -> None:
    """:class:`~railcar.errors.ExportError` unless ``path`` names a file (a str or os.PathLike, ``-``
    standard output) and ``file_format`` is one of :data:`EXPORT_FORMATS` (checked before the content
    is formed)."""
    if not isinstance(path, str | os.PathLike) or isinstance(os.fspath(path), bytes):
        raise ExportError(f"the export's path must be a file name (a str or os.PathLike, {STDOUT!r} for standard "
                          f"output), got {shown(path)}")
    if not os.fspath(path).strip():
        raise ExportError(f"the export's path is the empty name {os.fspath(path)!r}: give a file name")
    if not isinstance(file_format, str) or file_format not in EXPORT_FORMATS:
        raise ExportError(f"unknown export format {file_format!r}; use one of {', '.join(EXPORT_FORMATS)}")


def _write(path: str | os.PathLike[str], file_format: str, data: dict[str, Any]) -> None:
    """``json`` (also to ``-``, standard output) or ``mat``, through :mod:`railcar.files`."""
    _check_destination(path, file_format)
    if file_format == "json":
        write_text(path, json_text(data))
    else:
        write_bytes(path, _mat_bytes(data))


def export_plant(plant: RailcarPlant, path: str | os.PathLike[str], file_format: str) -> None:
    """Write the plant to ``path`` as ``mat`` or ``json``.

    The content is :func:`plant_to_dict`'s; the file is written completely or not at all.

    Parameters
    ----------
    plant : RailcarPlant
        The plant (``railcar.build_plant(vehicle, speed_m_s)``).
    path : str or os.PathLike
        The file to write; ``"-"`` (JSON only) is standard output.
    file_format : str
        ``"mat"`` or ``"json"`` (:data:`EXPORT_FORMATS`).

    Raises
    ------
    railcar.errors.ValidationError
        ``plant`` that is not a :class:`~railcar.dynamics.plant.RailcarPlant`.
    railcar.errors.ExportError
        ``path`` that is not a file name (or is empty), an unknown ``file_format``, a ``mat`` file
        to standard output, or a destination that cannot be written.
    """
    check_railcar_plant(plant)
    _check_destination(path, file_format)
    _write(path, file_format, plant_to_dict(plant))


def export_controller(controller: Controller, path: str | os.PathLike[str], file_format: str,
                      implementation: DigitalImplementation | None = None, plant: Plant | None = None) -> None:
    """Write any controller (and with an ``implementation`` its checked discretisation) as ``mat`` or ``json``.

    The content is :func:`controller_to_dict`'s; the file is written completely or not at all.

    Parameters
    ----------
    controller : Controller
        Any controller (what a designer's ``design(plant)`` returns).
    path : str or os.PathLike
        The file to write; ``"-"`` (JSON only) is standard output.
    file_format : str
        ``"mat"`` or ``"json"`` (:data:`EXPORT_FORMATS`).
    implementation : DigitalImplementation or None, optional
        The digital implementation to export the discretisation for. Default ``None``: the
        continuous realisation only.
    plant : Plant or None, optional
        The plant the sampled loop is checked on. Default ``None``: the design plant.

    Raises
    ------
    railcar.errors.ValidationError
        ``controller`` that is not a controller.
    railcar.errors.InterconnectionError
        A ``plant`` that is not a plant, or whose measured outputs or inputs differ from the
        design plant's.
    railcar.errors.DigitalImplementationError
        An ``implementation`` that is not a :class:`~railcar.controllers.sampled.DigitalImplementation`.
    railcar.errors.ExportError
        ``path`` that is not a file name (or is empty), an unknown ``file_format``, an unstable
        sampled loop, a ``mat`` file to standard output, or a destination that cannot be written.
    """
    check_controller(controller)
    _check_destination(path, file_format)
    _write(path, file_format, controller_to_dict(controller, implementation, plant))
