"""What every command shares: the vehicle and JSON options, km/h input, JSON output."""

from __future__ import annotations

import math
from typing import Any

import click

from ..errors import ExperimentError, SpeedError
from ..output import json_text
from ..units import as_positive, kmh_to_m_s, m_s_to_kmh
from .session import quiet_option, strict_option

__all__ = ["comma_list", "given", "json_option", "km_h_to_m_s", "kmh", "params_option", "print_json",
           "print_result", "speed_list", "text_cell"]

_params_option = click.option(
    "--params", "vehicle_source", metavar="FILE", default=None,
    help="vehicle parameter file (TOML) or bundled vehicle name; default vehicle otherwise")


def params_option(command):
    """``--params FILE`` and the session options every command has: ``--strict`` and ``--quiet``."""
    return _params_option(strict_option(quiet_option(command)))
json_option = click.option("--json", "as_json", is_flag=True, help="print one JSON object on stdout")


def km_h_to_m_s(speed_kmh: float, option: str = "--speed") -> float:
    """A speed given on the command line (km/h) as m/s, or a one-line error naming the option."""
    try:
        return kmh_to_m_s(as_positive(option, speed_kmh, "km/h", SpeedError))
    except SpeedError:
        raise SpeedError(f"{option} must be a finite positive speed in km/h, got {speed_kmh:g}") from None


def kmh(speed_m_s: float) -> str:
    """A library default in m/s, shown in km/h in the help."""
    return f"{m_s_to_kmh(speed_m_s):g}"


def print_json(data: dict[str, Any]) -> None:
    """Print exactly one JSON object on stdout."""
    click.echo(json_text(data), nl=False)


def print_result(data: dict[str, Any], written: list[Any]) -> None:
    """A study's ``to_dict()`` as one JSON object on stdout, with the files it wrote."""
    print_json(data | {"files": [str(path) for path in written]})


def given(settings: dict[str, Any]) -> dict[str, Any]:
    """The settings the command line gave (the others are ``None``: the library's defaults hold)."""
    return {key: value for key, value in settings.items() if value is not None}


def comma_list(text: str | None) -> tuple[str, ...] | None:
    """``a, b,c`` as ``("a", "b", "c")``: each item stripped, empty ones dropped; ``None`` stays ``None``."""
    if text is None:
        return None
    return tuple(item.strip() for item in text.split(",") if item.strip())


def speed_list(main_m_s: float, text: str | None, option: str = "--speeds") -> tuple[float, ...]:
    """``main_m_s`` first, then the speeds of ``FROM:TO:STEP`` (km/h, both ends included, none
    beyond them) other than it, in m/s."""
    if text is None:
        return (main_m_s,)
    try:
        low, high, step = (float(part) for part in text.split(":"))
    except ValueError:
        raise ExperimentError(f"{option} must be FROM:TO:STEP in km/h, got {text!r}") from None
    low, high, step = (km_h_to_m_s(value, option) for value in (low, high, step))
    if high < low:
        raise ExperimentError(f"{option}: the range {text!r} is empty")
    count = math.floor((high - low) / step * (1 + 1e-12)) + 1
    sweep = (low + k * step for k in range(count))
    return (main_m_s, *[speed for speed in sweep if abs(speed - main_m_s) > 1e-9])


def text_cell(value: float | None, scale: float = 1.0, unit: str = "", digits: int = 3) -> str:
    """A number in a command's text table: scaled, to ``digits`` significant digits, with a unit;
    ``-`` when there is none."""
    return "-" if value is None else f"{value * scale:.{digits}g}{unit}"


def hardware_options(command):
    """The options of a real implementation, every default the library's."""
    from ..controllers import DISCRETISATIONS
    from ..controllers.sampled import DEFAULT_DELAY_SAMPLES, DEFAULT_FORCE_LIMIT_N, DEFAULT_SAMPLE_RATE_HZ
    from ..dynamics.actuator import DEFAULT_ACTUATOR_BANDWIDTH_HZ

    options = [
        click.option("--sample-rate", "sample_rate_hz", type=float, default=None,
                     help=f"controller sample rate [Hz]  [default: {DEFAULT_SAMPLE_RATE_HZ:g}]"),
        click.option("--delay-samples", type=int, default=None,
                     help=f"computation delay [samples]  [default: {DEFAULT_DELAY_SAMPLES}]"),
        click.option("--discretisation", type=click.Choice(DISCRETISATIONS), default=None,
                     help="how the controller is discretised  [default: zoh]"),
        click.option("--actuator-bandwidth", "actuator_bandwidth_hz", type=float, default=None,
                     help=f"actuator bandwidth [Hz]  [default: {DEFAULT_ACTUATOR_BANDWIDTH_HZ:g}]"),
        click.option("--actuator-order", type=click.IntRange(1, 2), default=None,
                     help="actuator order  [default: 1]"),
        click.option("--ideal-actuator", is_flag=True, default=False, help="no actuator dynamics: the paper's force"),
        click.option("--noise", "noise_m", type=float, default=None,
                     help="displacement sensor noise rms [m]; angle and velocity sensors scale with it  "
                          "[default: 1e-6]"),
        click.option("--force-limit", "force_limit_n", type=float, default=None,
                     help=f"actuator force limit [N]; 0: none  [default: {DEFAULT_FORCE_LIMIT_N:g}]"),
    ]
    for option in reversed(options):
        command = option(command)
    return command


HARDWARE_OPTIONS = ("sample_rate_hz", "delay_samples", "discretisation", "actuator_bandwidth_hz", "actuator_order",
                    "ideal_actuator", "noise_m", "force_limit_n")


def hardware_from_options(values: dict[str, Any], actuator_by_default: bool = True):
    """A :class:`~railcar.evaluation.Hardware` from the options given (the library's defaults for the
    rest); without an actuator option the actuator is the default one or, with
    ``actuator_by_default=False``, none."""
    import dataclasses

    from ..controllers import DigitalImplementation
    from ..controllers.sampled import DEFAULT_SENSOR_NOISE_RMS
    from ..dynamics.actuator import Actuator
    from ..evaluation import Hardware

    implementation = DigitalImplementation()
    changes: dict[str, Any] = {}
    for key in ("sample_rate_hz", "delay_samples", "discretisation"):
        if values.get(key) is not None:
            changes[key] = values[key]
    if values.get("force_limit_n") is not None:
        changes["force_limit_n"] = None if values["force_limit_n"] == 0 else values["force_limit_n"]
    if values.get("noise_m") is not None:
        changes["sensor_noise_scale"] = values["noise_m"] / DEFAULT_SENSOR_NOISE_RMS["m"]
    implementation = dataclasses.replace(implementation, **changes)
    actuator_given = values.get("actuator_bandwidth_hz") is not None or values.get("actuator_order") is not None
    if values.get("ideal_actuator"):
        if actuator_given:
            raise click.UsageError("--ideal-actuator contradicts --actuator-bandwidth and --actuator-order")
        actuator = None
    elif actuator_given or actuator_by_default:
        actuator = Actuator()
        actuator = dataclasses.replace(actuator, **{k: v for k, v in (
            ("bandwidth_hz", values.get("actuator_bandwidth_hz")), ("order", values.get("actuator_order")))
            if v is not None})
    else:
        actuator = None
    return Hardware(actuator, implementation)
