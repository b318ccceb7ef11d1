"""What every command shares: the vehicle and JSON options, km/h input, JSON output, and the run of a
study (:func:`run_study`)."""

from __future__ import annotations

import contextlib
import math
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import click

from ..errors import DigitalImplementationError, ExperimentError, PlausibilityWarning, SpeedError
from ..memory import format_count
from ..output import json_text
from ..units import as_positive, kmh_to_m_s, m_s_to_kmh
from .session import Progress, finished, quiet_option, strict_option

__all__ = ["MAX_SWEEP_SPEEDS", "RANGE_END_FACTOR", "Study", "StudyOutput", "cases_from_options", "comma_list",
           "controller_options", "default_actuator", "design_track_option", "given", "given_on_command_line",
           "json_option", "km_h_to_m_s", "kmh", "not_with", "params_option", "print_json", "print_result",
           "range_end", "refuse_count", "run_study", "speed_list", "text_cell", "track_option", "unit_check",
           "warn_if_implausible_kmh"]

#: A speed range whose end is above this many times the fastest plausible speed
#: (:data:`railcar.dynamics.plant.PLAUSIBLE_SPEED_M_S`: 2 x 540 = 1080 km/h) is refused: it is surely
#: not a speed in km/h (between the two it is one warning line, an error with ``--strict``).
RANGE_END_FACTOR = 2.0
#: The most speeds a ``FROM:TO:STEP`` sweep (``--speeds``) or a branch of speeds may hold: each is a
#: full evaluation of every controller.
MAX_SWEEP_SPEEDS = 1000

_params_option = click.option(
    "--params", "vehicle_source", metavar="FILE", default=None,
    help="vehicle parameter file (TOML) or bundled vehicle name; default vehicle otherwise")


def params_option(command):
    """``--params FILE`` and the session options every command has: ``--strict`` and ``--quiet``."""
    return _params_option(strict_option(quiet_option(command)))
json_option = click.option("--json", "as_json", is_flag=True, help="print one JSON object on stdout")


def km_h_to_m_s(speed_kmh: float, option: str = "--speed", plausible: bool = True) -> float:
    """A speed given on the command line (km/h) as m/s, or a one-line error naming the option; one
    warning line, naming the option and the km/h typed, when it is outside the speeds the model is
    meant for (:func:`warn_if_implausible_kmh`; an error with ``--strict``). ``plausible=False`` for a
    speed step, which is no vehicle's speed."""
    try:
        speed = kmh_to_m_s(as_positive(option, speed_kmh, "km/h", SpeedError))
    except SpeedError:
        raise SpeedError(f"{option} must be a finite positive speed in km/h, got {speed_kmh:g}") from None
    if plausible:
        warn_if_implausible_kmh(speed_kmh, speed, option)
    return speed


def warn_if_implausible_kmh(speed_kmh: float, speed_m_s: float, option: str, within: str | None = None) -> None:
    """The command line's :class:`~railcar.errors.PlausibilityWarning` for ``option``'s speed outside
    :data:`~railcar.dynamics.plant.PLAUSIBLE_SPEED_M_S`: in km/h, the unit typed, naming the option
    (``within``: the whole value the speed is part of, ``FROM:TO:STEP``); the library's warning of the
    same speed, in the m/s of the Python API, is then left out."""
    from ..dynamics.plant import PLAUSIBLE_SPEED_M_S, SLOW_SPEED_REASON, speed_warning_prefix

    low, high = PLAUSIBLE_SPEED_M_S
    subject = f"{option} {within}: {speed_kmh:g} km/h" if within else f"{option} {speed_kmh:g} km/h"
    if speed_m_s > high:
        text = f"{subject} is above {kmh(high)} km/h, faster than any rail vehicle"
    elif speed_m_s < low:
        text = f"{subject} is below {kmh(low)} km/h ({low:g} m/s): {SLOW_SPEED_REASON}"
    else:
        return
    warnings.warn(PlausibilityWarning(text), stacklevel=2)
    warnings.filterwarnings("ignore", re.escape(speed_warning_prefix(speed_m_s)), PlausibilityWarning)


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


@dataclass(frozen=True)
class StudyOutput:
    """What a study command writes with ``--out``: ``steps`` more steps of progress (one per figure or
    file written) and ``write(result, out_dir, progress)``; with ``alongside`` (a context manager
    factory, entered with the progress before the study runs) ``write(result, out_dir, progress,
    value)`` with the value it gave (the drawer that imports matplotlib while the study runs)."""

    steps: int
    write: Callable[..., list[Any]]
    alongside: Callable[[], contextlib.AbstractContextManager[Any]] | None = None


@dataclass(frozen=True)
class Study:
    """A study :func:`run_study` ran: its configuration, vehicle, result, the result's ``to_dict()``
    and the files written (none without ``--out``)."""

    config: Any
    vehicle: Any
    result: Any
    data: dict[str, Any]
    written: list[Any]


def run_study(command: str, make_config: Callable[..., Any], settings: dict[str, Any], vehicle_source: str | None,
              *, steps: Callable[[Any], int], describe: Callable[[Any], str], run: Callable[[Any, Any, Any], Any],
              out_dir: str | None = None, output: Callable[[], StudyOutput] | None = None, as_json: bool = False,
              check: Callable[[Any], object] | None = None, done: Callable[[Any, Any], object] | None = None
              ) -> Study | None:
    """What every study command does, in one order: the configuration ``make_config(**given(settings))``
    (``check(config)`` for what the command refuses before any work), the vehicle of ``--params``, the
    progress (``command``, ``describe(config)``, ``steps(config)`` steps and, with ``--out``, those of
    ``output()``), ``run(vehicle, config, progress)``, the files written to ``out_dir``, then
    ``done(result, config)`` (a warning, say) and the result's ``to_dict()``. From then on the command has
    finished: only its output is left, and a signal no longer interrupts it
    (:func:`~railcar.cli.session.finished`). With ``--json`` the ``to_dict()`` and the files are printed
    as one JSON object and ``None`` returned; otherwise the :class:`Study`, for the command's text."""
    from ..vehicle import load_vehicle

    config = make_config(**given(settings))
    if check is not None:
        check(config)
    vehicle = load_vehicle(vehicle_source)
    total = steps(config)
    writing = output() if out_dir is not None and output is not None else None
    if writing is not None:
        total += writing.steps
    with contextlib.ExitStack() as stack:
        progress = stack.enter_context(Progress(total, command, describe(config)))
        companion = () if writing is None or writing.alongside is None else (
            stack.enter_context(writing.alongside()),)
        result = run(vehicle, config, progress)
        written = [] if writing is None else writing.write(result, out_dir, progress, *companion)
    if done is not None:
        done(result, config)
    data = result.to_dict()
    finished()
    if as_json:
        print_result(data, written)
        return None
    return Study(config, vehicle, result, data, written)


def comma_list(text: str | None) -> tuple[str, ...] | None:
    """``a, b,c`` as ``("a", "b", "c")``: each item stripped, empty ones dropped; ``None`` stays ``None``."""
    if text is None:
        return None
    return tuple(item.strip() for item in text.split(",") if item.strip())


def controller_options(default: tuple[str, ...], what: str = "controllers"):
    """``--controllers LIST`` and ``--sensors LAYOUTS``: the one vocabulary of every command that takes
    controllers (:mod:`railcar.controllers.registry`); ``default`` is the command's cases."""
    from ..controllers import controller_names_text
    from ..dynamics.sensors import NAMED_LAYOUTS

    def decorate(command):
        command = click.option(
            "--sensors", default=None, metavar="LAYOUTS",
            help=f"comma list of sensor layouts each method is designed on where it is offered "
                 f"({', '.join(NAMED_LAYOUTS)})  [default: each method's first]")(command)
        return click.option(
            "--controllers", default=None, metavar="LIST",
            help=f"comma list of the {what}: {controller_names_text()}; METHOD@LAYOUT names one layout  "
                 f"[default: {','.join(default)}]")(command)

    return decorate


def track_option(default: str):
    """``--track NAME|FILE``: the track a command rides (``default`` its default), the one help of every
    command that rides one."""
    from ..excitation.track import track_names_text

    return click.option("--track", default=None, metavar="NAME|FILE",
                        help=f"the track: {track_names_text()}  [default: {default}]")


def design_track_option(default: str, ridden: bool = True):
    """``--design-track``: what the methods that can be designed for a track
    (:func:`railcar.studies.designs.track_designed`, named in the help) are designed for: a track's
    name or file, ``paper`` (the paper's force disturbance) and, where the command rides a track
    (``ridden``), ``ridden``; ``default`` its default."""
    from ..controllers import CONTROLLERS
    from ..excitation.track import track_names_text
    from ..studies.designs import DESIGN_FOR_PAPER, DESIGN_FOR_RIDDEN, DESIGN_TRACK_SETTING

    methods = ", ".join(name for name, entry in CONTROLLERS.items() if DESIGN_TRACK_SETTING in entry.settings())
    choices = f"{DESIGN_FOR_RIDDEN} (the track ridden), " if ridden else ""
    return click.option(
        "--design-track", default=None, metavar=f"NAME|FILE|{DESIGN_FOR_RIDDEN + '|' if ridden else ''}"
                                                f"{DESIGN_FOR_PAPER}",
        help=f"what the designs that can be designed for a track ({methods}) are designed for: {choices}"
             f"{DESIGN_FOR_PAPER} (the paper's force disturbance, as the others are), or a track "
             f"({track_names_text()})  [default: {default}]")


def layout_options(command):
    """``--sensors LAYOUT`` (a named layout) and ``--signals LIST`` (measured signals of one's own): the
    one meaning of ``--sensors`` in every command (a layout, never a list of signals)."""
    from ..dynamics.sensors import NAMED_LAYOUTS

    command = click.option("--signals", default=None, metavar="LIST",
                           help="measure these signals instead of a layout: a comma list of DOF names, _dot for a "
                                "velocity, y_<i>_rel_track relative to the track, e.g. y_b1,alpha_b1")(command)
    return click.option("--sensors", default=None, metavar="LAYOUT",
                        help=f"sensor layout: {', '.join(NAMED_LAYOUTS)}  [default: wheelset]")(command)


def measured_signals(sensors: str | None, signals: str | None, default: str | None = None) -> str:
    """What ``build_plant`` measures for ``--sensors`` / ``--signals`` (one of them; ``default``, or the
    default layout, for neither); a list given to ``--sensors`` is refused with the option it belongs to."""
    from ..dynamics.sensors import DEFAULT_SENSORS, NAMED_LAYOUTS
    from ..errors import SensorLayoutError

    if signals is not None:
        not_with("sensors", "--sensors", "with --signals", "--signals is the custom layout")
        return signals
    if sensors is not None and sensors.strip() not in NAMED_LAYOUTS:
        hint = " (a list of signals is --signals)" if "," in sensors else ""
        raise SensorLayoutError(f"unknown sensor layout {sensors!r}; use {', '.join(NAMED_LAYOUTS)}{hint}")
    return sensors.strip() if sensors is not None else default or DEFAULT_SENSORS


def cases_from_options(controllers: str | None, sensors: str | None, default: tuple[str, ...]
                       ) -> tuple[str, ...] | None:
    """The case labels of ``--controllers`` and ``--sensors`` (``None`` when neither is given: the
    study's default holds). ``--sensors`` alone puts the default's methods on those layouts."""
    from ..controllers import case_labels, controller_case

    if controllers is None and sensors is None:
        return None
    names = comma_list(controllers) if controllers is not None else tuple(
        dict.fromkeys(controller_case(label).method for label in default))
    return case_labels(names or (), comma_list(sensors))


def range_end(speed_kmh: float, option: str, within: str | None = None) -> float:
    """The end of a speed range given on the command line (km/h) as m/s: refused above
    :data:`RANGE_END_FACTOR` x the fastest plausible speed (surely not km/h), one plausibility warning
    above the fastest plausible speed (an error with ``--strict``), before any work. ``within`` names
    the whole value when the speed is part of one (``FROM:TO:STEP``)."""
    from ..dynamics.plant import PLAUSIBLE_SPEED_M_S

    speed = km_h_to_m_s(speed_kmh, option, plausible=False)
    fastest = PLAUSIBLE_SPEED_M_S[1]
    if speed > RANGE_END_FACTOR * fastest:
        subject = f"{option} {within}: {speed_kmh:g} km/h" if within else f"{option} {speed_kmh:g} km/h"
        raise SpeedError(f"{subject} is above {kmh(RANGE_END_FACTOR * fastest)} km/h, "
                         f"{RANGE_END_FACTOR:g} x the fastest plausible speed ({kmh(fastest)} km/h): the speeds "
                         "are in km/h")
    warn_if_implausible_kmh(speed_kmh, speed, option, within)
    return speed


def refuse_count(count: float, limit: int, subject: str, reason: str) -> None:
    """An :class:`~railcar.errors.ExperimentError` when ``count`` speeds exceed ``limit``: ``subject``
    (``"--speeds 200:300:1e-9"``) gives ``count`` speeds, and why ``limit`` is enough."""
    if count > limit:
        raise ExperimentError(f"{subject} gives {format_count(count)} speeds: at most {format_count(limit)} "
                              f"({reason})")


def speed_list(main_m_s: float, text: str | None, option: str = "--speeds") -> tuple[float, ...]:
    """``main_m_s`` first, then the speeds of ``FROM:TO:STEP`` (km/h, both ends included, none
    beyond them) other than it, in m/s; at most :data:`MAX_SWEEP_SPEEDS` of them."""
    if text is None:
        return (main_m_s,)
    try:
        low, high, step = (float(part) for part in text.split(":"))
    except ValueError:
        raise ExperimentError(f"{option} must be FROM:TO:STEP in km/h, got {text!r}") from None
    low, high = range_end(low, option, text), range_end(high, option, text)
    step = km_h_to_m_s(step, option, plausible=False)
    if high < low:
        raise ExperimentError(f"{option}: the range {text!r} is empty")
    from ..dynamics.stability import grid_count

    count = grid_count(low, high, step)
    refuse_count(count, MAX_SWEEP_SPEEDS, f"{option} {text}", "each speed is a full evaluation of every controller: "
                 "give a larger STEP")
    count = int(count)
    sweep = (low + k * step for k in range(count))
    return (main_m_s, *[speed for speed in sweep if abs(speed - main_m_s) > 1e-9])


def unit_check(option: str, quantity: str, unit: str, nothing: str, other_unit: str, factor: float,
               below: float | None = None, above: float | None = None, error: type[Exception] = ExperimentError,
               positive: bool = False):
    """A click callback refusing a value of ``option`` (``quantity`` in ``unit``) that is surely in
    ``other_unit``, or outside what the command takes: a positive value below ``below`` or above
    ``above`` (``nothing`` says what it is not). The one-line message names the unit and, when the
    value x ``factor`` is one the command takes, that value (the option as it was meant); otherwise
    what the option takes. Zero, negative and non-finite values are left to the library's own checks,
    or with ``positive`` refused here alike, naming the option."""

    def takes() -> str:
        if below is not None and above is not None:
            return f"; {option} takes {below:g} to {above:g} {unit}"
        if below is not None:
            return f"; {option} takes {below:g} {unit} or more"
        return "" if above is None else f"; {option} takes at most {above:g} {unit}"

    def check(context: click.Context, parameter: click.Parameter, value: float | None) -> float | None:
        if value is None:
            return value
        if not (math.isfinite(value) and value > 0):
            if not positive:
                return value
            raise error(f"{option} is the {quantity} [{unit}]: {value:g} {unit} is {nothing}{takes()}")
        if below is not None and value < below:
            bound = f"below {below:g} {unit}"
        elif above is not None and value > above:
            bound = f"above {above:g} {unit}"
        else:
            return value
        meant = value * factor
        if (below is None or meant >= below) and (above is None or meant <= above):
            hint = f"; is it in {other_unit}? {value:g} {other_unit} is {option} {meant:g}"
        else:
            hint = takes()
        raise error(f"{option} is the {quantity} [{unit}]: {value:g} {unit} ({bound}) is {nothing}{hint}")

    return check


def given_on_command_line(name: str) -> bool:
    """Whether the parameter ``name`` of the running command was given (not its default)."""
    from click.core import ParameterSource

    source = click.get_current_context().get_parameter_source(name)
    return source is not None and source not in (ParameterSource.DEFAULT, ParameterSource.DEFAULT_MAP)


def not_with(name: str, option: str, other: str, reason: str) -> None:
    """A one-line error when ``option`` (the parameter ``name``) was given although ``other`` (``"with
    --no-ramp"``, ``"without --export"``) makes it pointless; ``reason`` says why."""
    if given_on_command_line(name):
        raise click.UsageError(f"{option} does not apply {other}: {reason}")


def text_cell(value: float | None, scale: float = 1.0, unit: str = "", digits: int = 3) -> str:
    """A number in a command's text table: scaled, to ``digits`` significant digits, with a unit;
    ``-`` when there is none."""
    return "-" if value is None else f"{value * scale:.{digits}g}{unit}"


#: Sensor noise above this (1 mm rms) is surely not in metres; a force limit below this (100 N),
#: other than 0 (no limit), surely not in newtons.
MAX_NOISE_M = 1e-3
MIN_FORCE_LIMIT_N = 100.0
#: A displacement sensor's resolution above 1 mm is surely not in metres (it would be coarser than the
#: flange clearance's fifth).
MAX_QUANTISATION_M = 1e-3
#: A force rate above this (kN/s: 100 kN a millisecond) is surely not in kN/s; a stroke below 1 mm
#: surely not in mm (it is in m), above 500 mm no lateral actuator's.
MAX_FORCE_RATE_KN_S = 1.0e5
STROKE_LIMIT_RANGE_MM = (1.0, 500.0)


def default_actuator():
    """The actuator of every command that runs a controller on hardware when no actuator option is given
    (``--ideal-actuator``: none): the library's default :class:`~railcar.dynamics.actuator.Actuator`,
    whose bandwidth and order the help of those options shows. The one definition: every command
    resolves its hardware with :func:`hardware_from_options`."""
    from ..dynamics.actuator import Actuator

    return Actuator()


def hardware_options(command):
    """The options of a real implementation, every default the library's (the help shows them)."""
    from ..controllers import DISCRETISATIONS, DigitalImplementation
    from ..controllers.sampled import DEFAULT_SENSOR_NOISE_RMS

    implementation, actuator = DigitalImplementation(), default_actuator()
    options = [
        click.option("--sample-rate", "sample_rate_hz", type=float, default=None,
                     help=f"controller sample rate [Hz]  [default: {implementation.sample_rate_hz:g}]"),
        click.option("--delay-samples", type=int, default=None,
                     help=f"computation delay [samples]  [default: {implementation.delay_samples}]"),
        click.option("--discretisation", type=click.Choice(DISCRETISATIONS), default=None,
                     help=f"how the controller is discretised  [default: {implementation.discretisation}]"),
        click.option("--actuator-bandwidth", "actuator_bandwidth_hz", type=float, default=None,
                     help=f"actuator bandwidth [Hz]  [default: {actuator.bandwidth_hz:g}]"),
        click.option("--actuator-order", type=click.IntRange(1, 2), default=None,
                     help=f"actuator order  [default: {actuator.order}]"),
        click.option("--ideal-actuator", is_flag=True, default=False,
                     help="no actuator dynamics: the paper's force (the default is the actuator of "
                          "--actuator-bandwidth and --actuator-order)"),
        click.option("--noise", "noise_m", type=float, default=None, callback=unit_check(
                         "--noise", "displacement sensor noise rms", "m", "no sensor's noise", "um", 1e-6,
                         above=MAX_NOISE_M, error=DigitalImplementationError),
                     help=f"displacement sensor noise rms [m]; angle and velocity sensors scale with it  "
                          f"[default: {DEFAULT_SENSOR_NOISE_RMS['m'] * implementation.sensor_noise_scale:g}]"),
        click.option("--force-limit", "force_limit_n", type=float, default=None, callback=unit_check(
                         "--force-limit", "actuator force limit", "N", "no actuator's force (0: no limit)", "kN",
                         1e3, below=MIN_FORCE_LIMIT_N, error=DigitalImplementationError),
                     help=f"actuator force limit [N]; 0: none  [default: {implementation.force_limit_n:g}]"),
        click.option("--force-rate-limit", "force_rate_limit_kn_s", type=float, default=None, metavar="KN_PER_S",
                     callback=unit_check("--force-rate-limit", "actuator force rate limit", "kN/s",
                                         "no actuator's force rate", "N/s", 1e-3, above=MAX_FORCE_RATE_KN_S,
                                         error=DigitalImplementationError, positive=True),
                     help="how fast each commanded force may change [kN/s], after the force limit  "
                          "[default: no limit]"),
        click.option("--quantisation", "quantisation_m", type=float, default=None, metavar="M",
                     callback=unit_check("--quantisation", "displacement sensor resolution", "m",
                                         "no sensor's resolution", "um", 1e-6, above=MAX_QUANTISATION_M,
                                         error=DigitalImplementationError, positive=True),
                     help="displacement sensor resolution [m]: each reading q*round(y/q) after the noise; angle "
                          "and velocity sensors scale with it as --noise does  [default: none]"),
        click.option("--stroke-limit", "stroke_limit_mm", type=float, default=None, metavar="MM",
                     callback=unit_check("--stroke-limit", "actuator stroke", "mm", "no lateral actuator's stroke",
                                         "m", 1e3, below=STROKE_LIMIT_RANGE_MM[0], above=STROKE_LIMIT_RANGE_MM[1],
                                         error=DigitalImplementationError, positive=True),
                     help="actuator stroke, wheelset relative to its bogie frame [mm]: no end stop, the runs "
                          "through the hardware report the samples beyond it  [default: none]"),
    ]
    for option in reversed(options):
        command = option(command)
    return command


HARDWARE_OPTIONS = ("sample_rate_hz", "delay_samples", "discretisation", "actuator_bandwidth_hz", "actuator_order",
                    "ideal_actuator", "noise_m", "force_limit_n", "force_rate_limit_kn_s", "quantisation_m",
                    "stroke_limit_mm")


def hardware_from_options(values: dict[str, Any]):
    """A :class:`~railcar.evaluation.Hardware` from the options given (the library's defaults for the
    rest, those the help shows): without an actuator option the actuator is :func:`default_actuator`,
    with ``--ideal-actuator`` none."""
    import dataclasses

    from ..controllers import DigitalImplementation
    from ..controllers.sampled import DEFAULT_SENSOR_NOISE_RMS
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
    if values.get("force_rate_limit_kn_s") is not None:
        changes["force_rate_limit_n_per_s"] = values["force_rate_limit_kn_s"] * 1e3
    if values.get("quantisation_m") is not None:  # one number: the displacement's, the others scaled with it
        changes["sensor_quantisation"] = values["quantisation_m"]
    if values.get("stroke_limit_mm") is not None:
        changes["stroke_limit_m"] = values["stroke_limit_mm"] * 1e-3
    implementation = dataclasses.replace(implementation, **changes)
    actuator_given = values.get("actuator_bandwidth_hz") is not None or values.get("actuator_order") is not None
    if values.get("ideal_actuator"):
        if actuator_given:
            raise click.UsageError("--ideal-actuator contradicts --actuator-bandwidth and --actuator-order")
        actuator = None
    else:
        actuator = dataclasses.replace(default_actuator(), **{k: v for k, v in (
            ("bandwidth_hz", values.get("actuator_bandwidth_hz")), ("order", values.get("actuator_order")))
            if v is not None})
    return Hardware(actuator, implementation)
