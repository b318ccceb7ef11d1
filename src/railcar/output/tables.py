"""Tables of a study's results as text: JSON (``summary.json``, the ``--json`` output of every
command) and the CSV of the experiment's time series."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

import numpy as np

from ..dynamics import SIGNAL_UNITS

if TYPE_CHECKING:
    from ..studies import ExperimentResult

__all__ = ["TIMESERIES_SIGNALS", "json_text", "jsonable", "timeseries_csv", "unit_suffix"]

#: Signals of every run written to ``timeseries.csv``.
TIMESERIES_SIGNALS = ("y_1", "y_2", "y_3", "y_4", "y_b1", "alpha_b1", "car_lateral_acceleration",
                      "car_yaw_acceleration", "car_roll_acceleration", "u_1", "u_2", "u_3", "u_4")
#: Significant digits of the CSV values (float64 is exact to about 16; 9 is far beyond any plot).
CSV_DIGITS = 9


def jsonable(value: Any) -> Any:
    """Plain JSON data: numpy scalars as Python numbers, tuples as lists, non-finite floats as ``None``.

    Dicts (their keys made strings), lists, tuples and numpy arrays are converted item by item;
    anything else is returned as it is.

    Parameters
    ----------
    value : object
        The data to convert (units unchanged).

    Returns
    -------
    object
        The converted data: dicts, lists, Python numbers, strings, bools and ``None``.
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return jsonable(value.item())
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def json_text(data: dict[str, Any]) -> str:
    """One JSON object, indented, with a final newline (no NaN or infinity: those are ``null``).

    Parameters
    ----------
    data : dict
        The object to write, converted by :func:`jsonable`.

    Returns
    -------
    str
        The JSON text.
    """
    return json.dumps(jsonable(data), indent=1, allow_nan=False) + "\n"


def markdown_cell(value: object, scale: float = 1.0, digits: int = 3) -> str:
    """A value in a markdown table: ``-`` for none (or a non-finite number), ``yes`` / ``**no**``
    for a flag, else the number scaled to ``digits`` significant digits."""
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "**no**"
    return f"{float(value) * scale:.{digits}g}"


def unit_suffix(unit: str) -> str:
    """A unit as it ends a field name: ``m/s^2`` -> ``m_s2``, ``N`` -> ``n``, ``rad`` -> ``rad``."""
    return unit.replace("/", "_").replace("^", "").replace(" ", "_").lower()


def timeseries_csv(result: ExperimentResult) -> str:
    """Time, the four disturbance forces, and the key signals of every run: columns
    ``<run>.<signal>_<unit>`` (``colocated.u_1_n``, ``open_loop.car_lateral_acceleration_m_s2``).

    Parameters
    ----------
    result : ExperimentResult
        What :func:`railcar.studies.paper.run_paper_experiment` returns.

    Returns
    -------
    str
        The CSV text: a header line, then one line per time step; ``time_s`` (s), ``d_1_n`` to
        ``d_4_n`` (N) and the :data:`TIMESERIES_SIGNALS` of every run in their SI units, to
        :data:`CSV_DIGITS` significant digits.
    """
    columns = [result.time] + [result.disturbance[:, k] for k in range(result.disturbance.shape[1])]
    header = ["time_s"] + [f"d_{k + 1}_n" for k in range(result.disturbance.shape[1])]
    for run in result.run_names:
        for signal in TIMESERIES_SIGNALS:
            columns.append(result.runs[run].signal(signal))
            header.append(f"{run}.{signal}_{unit_suffix(SIGNAL_UNITS[signal])}")
    data = np.column_stack(columns)
    # One printf-style pass over every value (the same digits as formatting each one with
    # f"{value:.9g}", in half the time).
    row = ",".join([f"%.{CSV_DIGITS}g"] * data.shape[1])
    body = "\n".join([row] * data.shape[0]) % tuple(data.ravel().tolist()) if data.size else ""
    return ",".join(header) + "\n" + (body + "\n" if body else "")
