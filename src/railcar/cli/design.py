"""``railcar design``: design a controller for one sensor layout, describe it, optionally export it."""

from __future__ import annotations

import dataclasses
import numbers
from typing import Any

import click

from ..controllers import DEFAULT_CONTROLLER, ControllerEntry, controller_case, controller_names_text
from ..controllers.sliding_manifold.designer import BOUNDARY_LAYERS
from ..dynamics import PAPER_SPEED_M_S, build_plant
from ..errors import ControllerSelectionError, DesignError
from ..evaluation import practical_figures
from ..excitation.track import DEFAULT_TRACK
from ..output.export import DEFAULT_CONTROLLER_FORMAT, EXPORT_FORMATS, export_controller
from ..vehicle import load_vehicle
from .common import (
    HARDWARE_OPTIONS,
    design_track_option,
    given,
    hardware_from_options,
    hardware_options,
    json_option,
    km_h_to_m_s,
    kmh,
    layout_options,
    measured_signals,
    not_with,
    params_option,
    print_json,
    unit_check,
)

#: A boundary-layer time constant above this (1 s) is surely not in seconds.
MAX_EPS_S = 1.0


def _parse_poles(text: str | None) -> list[complex] | None:
    if text is None:
        return None
    try:
        return [complex(part.strip().replace(" ", "")) for part in text.split(",") if part.strip()]
    except ValueError:
        raise click.BadParameter(f"cannot read {text!r} as a comma list of numbers such as "
                                 f"-10,-12 or -5+3j,-5-3j", param_hint="--sliding-poles") from None


def _designer(entry: ControllerEntry, settings: dict[str, Any], hardware: Any):
    """The design method with the settings the user gave (and only those), for ``hardware``."""
    for key in settings:
        if key not in entry.settings():
            option = "--" + key.replace("_", "-")
            raise DesignError(f"option {option} does not apply to the {entry.name} controller")
    return entry.designer(hardware, **settings)


def _designed_for_hardware(entry: ControllerEntry) -> bool:
    """Whether the method's designer takes the hardware's implementation (the constrained search designs
    for its sample rate, delay and discretisation): then it is always designed, judged and exported on
    the hardware of the options."""
    return dataclasses.is_dataclass(entry.designer_class) and any(
        field.name == "implementation" for field in dataclasses.fields(entry.designer_class))


def _design_track(case: Any, design_track: str | None) -> tuple[Any, str | None]:
    """The :class:`~railcar.controllers.track_design.TrackDesign` the case is designed for (``None``:
    the paper's force disturbance) and what ``designed_for`` says (``None`` for the passive car).
    ``--design-track`` is refused for a method that cannot be designed for a track."""
    from ..studies.designs import DESIGN_FOR_RIDDEN, track_designed
    from ..studies.ride import design_track_named, designed_for

    if not track_designed(case):
        not_with("design_track", "--design-track", f"to the {case.method} controller", "it is designed for the "
                 "paper's force disturbance only (railcar design --help names the methods designed for a track)")
        return None, designed_for(case.label, None)
    name = DEFAULT_TRACK if design_track is None else design_track
    if name == DESIGN_FOR_RIDDEN:
        raise click.UsageError(f"--design-track {DESIGN_FOR_RIDDEN} does not apply to railcar design: it rides no "
                               f"track; give a track's name or file, or paper")
    design = design_track_named(name)
    return design, designed_for(case.label, design)


def _recording(controller: Any, target: str | None) -> Any:
    """``controller`` with what it was designed for in its ``to_dict()`` (and so in its export), where
    its design data is a dict it carries (a realised controller: LQG, H-infinity)."""
    design = getattr(controller, "design", None)
    if target is None or not dataclasses.is_dataclass(controller) or not isinstance(design, dict):
        return controller
    return dataclasses.replace(controller, design=design | {"designed_for": target})


def _describe(data: dict[str, Any]) -> list[str]:
    lines = [f"{data['controller']} controller for {data['vehicle']} at {kmh(data['speed_m_s'])} km/h, sensors "
             f"{data['sensor_layout']} ({', '.join(data['measured_outputs'])})"]
    header = {"controller", "vehicle", "speed_m_s", "sensor_layout", "measured_outputs", "control_inputs"}
    for key, value in data.items():
        if key in header:
            continue
        if isinstance(value, (str, bool)) or value is None:
            lines.append(f"  {key}: {value}")
        elif isinstance(value, numbers.Real):
            lines.append(f"  {key}: {value:.6g}")
    assumptions = data.get("assumptions", {})
    if assumptions:
        lines.append("  assumptions:")
        lines += [f"    {'pass' if check['passed'] else 'FAIL'}  {name}: {check['detail']}"
                  for name, check in assumptions.items()]
    lines += [f"  warning: {warning}" for warning in data.get("warnings", [])]
    return lines


@click.command()
@click.option("--controllers", "method", default=DEFAULT_CONTROLLER, show_default=True, metavar="CONTROLLER",
              help=f"the controller to design, one of {controller_names_text(with_all=False)} (METHOD@LAYOUT "
                   f"names its layout)")
@click.option("--speed", type=float, default=None, help=f"speed [km/h]  [default: {kmh(PAPER_SPEED_M_S)}]")
@layout_options
@click.option("--eps", type=float, default=None, help="sliding manifold: singular-perturbation parameter [s] "
              "(default: chosen)", callback=unit_check("--eps", "boundary-layer time constant", "s",
                                                       "no boundary-layer time constant", "us", 1e-6, above=MAX_EPS_S,
                                                       error=DesignError))
@click.option("--nu", type=int, default=None, help="sliding manifold: controller order per channel (default rho)")
@click.option("--rho", type=int, default=None,
              help="sliding manifold: design relative degree (default the plant's; larger neglects small "
                   "Markov parameters)")
@click.option("--sliding-poles", "sliding_poles", default=None, metavar="LIST",
              help="sliding manifold: rho sliding poles in rad/s, e.g. --sliding-poles=-10,-12 (default all -10)")
@click.option("--boundary-layer", type=click.Choice(BOUNDARY_LAYERS), default=None,
              help=f"sliding manifold: boundary-layer polynomial roots in p = eps s (default {BOUNDARY_LAYERS[0]})")
@click.option("--proceed", is_flag=True, default=None,
              help="sliding manifold: design even if an assumption fails (reported as warnings)")
@click.option("--export", "export_path", metavar="FILE", default=None, help="write the controller to FILE")
@click.option("--format", "file_format", type=click.Choice(EXPORT_FORMATS), default=DEFAULT_CONTROLLER_FORMAT,
              show_default=True)
@design_track_option(DEFAULT_TRACK, ridden=False)
@click.option("--robust-cars", type=int, default=None, metavar="N",
              help="design over N seeded uncertain cars (the default uncertainty model, seed 1; railcar "
                   "robustness judges on seed 0): stable, sampled, on every one (lqg for a track, "
                   "sliding-manifold-constrained)")
@hardware_options
@click.option("--hardware", "check_hardware", is_flag=True, default=False,
              help="judge the design on real hardware (the defaults of the hardware options)")
@params_option
@json_option
def design(method: str, speed: float | None, sensors: str | None, signals: str | None, eps: float | None,
           nu: int | None, rho: int | None, sliding_poles: str | None, boundary_layer: str | None,
           proceed: bool | None, export_path: str | None, file_format: str, design_track: str | None,
           robust_cars: int | None, check_hardware: bool, vehicle_source: str | None, as_json: bool,
           **hardware: object) -> None:
    """Design a controller (by default the paper's sliding-manifold output feedback, Theorem 1).

    With any hardware option (or --hardware) the design is judged on the sampled loop with the
    actuator of the actuator options (their defaults unless --ideal-actuator), as every command
    runs it, and an export holds the discretised controller: refused when its sampled loop is
    unstable. A method designed for the hardware (sliding-manifold-constrained) always is, and is
    judged and exported on the hardware it was designed for. Methods that model the actuators (lqg,
    hinf, sliding-manifold-constrained) are designed on the plant with them; the others on the
    ideal plant, unless an actuator option is given. A method that can be designed for a track (the
    help of --design-track names them) is designed for --design-track (by default the track railcar
    compare rides, so that the export is the controller compare judges; paper: the paper's force
    disturbance) on the hardware of the options, and judged and exported on it."""
    if export_path is None:
        not_with("file_format", "--format", "without --export", "it is the format of the file --export writes")
    hardware_given = {key: hardware[key] for key in HARDWARE_OPTIONS}
    actuator_given = hardware_given["actuator_bandwidth_hz"] is not None or hardware_given["actuator_order"] is not None
    speed_m_s = PAPER_SPEED_M_S if speed is None else km_h_to_m_s(speed)
    measured_signals(sensors, signals)  # one of them, --sensors a named layout
    if "," in method:
        raise ControllerSelectionError(f"railcar design makes one controller; got {method!r} (compare several with "
                                       f"railcar compare)")
    case = controller_case(method, sensors)  # (a layout named in METHOD@LAYOUT wins over --sensors)
    if signals is not None and not case.entry.custom_signals:
        raise ControllerSelectionError(f"the {case.method} controller is not designed on custom signals")
    track, target = _design_track(case, design_track)
    use_hardware = (check_hardware or _designed_for_hardware(case.entry) or track is not None
                    or any(value is not None and value is not False for value in hardware_given.values()))
    plant = build_plant(load_vehicle(vehicle_source), speed_m_s, signals if signals is not None else case.layout)
    constraints = hardware_from_options(hardware_given) if use_hardware else None
    on_actuators = constraints is not None and (actuator_given or case.entry.with_actuators)
    design_plant = constraints.plant(plant) if on_actuators else plant
    settings = {"eps": eps, "nu": nu, "rho": rho, "sliding_poles": _parse_poles(sliding_poles),
                "boundary_layer": boundary_layer, "proceed": proceed, "design_track": track,
                "robust_cars": robust_cars}
    designer = _designer(case.entry, given(settings), constraints)
    controller = _recording(designer.design(design_plant), target)
    data = controller.to_dict() | ({"designed_for": target} if target is not None else {})
    if export_path is not None:  # first: an unstable sampled loop is refused before any other work
        implementation = constraints.implementation if constraints is not None else None
        export_controller(controller, export_path, file_format, implementation,
                          constraints.plant(plant) if constraints is not None else None)
    if constraints is not None:
        figures = practical_figures(controller, constraints, plant=constraints.plant(plant))
        data["hardware"] = figures.to_dict()
    if as_json:
        print_json(data)
        return
    for line in _describe(data):
        click.echo(line)
    if "hardware" in data:
        f = data["hardware"]
        click.echo(f"  on real hardware: sampled loop {'stable' if f['sampled_stable'] else 'UNSTABLE'} (spectral "
                   f"radius {f['spectral_radius']:.6g}), noise force {f['noise_force_rms_n']} N rms, delay margin "
                   f"{f['delay_margin_s']} s, disk margin {f['disk_margin']}, minimum sample rate "
                   f"{f['min_sample_rate_hz']} Hz")
    if export_path is not None:
        click.echo(f"wrote {export_path}")
