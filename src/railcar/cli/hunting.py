"""``railcar hunting``: limit cycles of the nonlinear car, its nonlinear critical speed against the
linear one, and every controller switched on in a hunting car."""

from __future__ import annotations

import click

from ..controllers import controller_names_text
from ..dynamics.stability import grid_count
from ..errors import ExperimentError
from ..parallel import check_scheduler_address, check_workers
from ..studies.hunting import HuntingConfig, hunting_steps, run_hunting
from .common import (
    HARDWARE_OPTIONS,
    MAX_SWEEP_SPEEDS,
    StudyOutput,
    cases_from_options,
    comma_list,
    controller_options,
    hardware_from_options,
    hardware_options,
    json_option,
    km_h_to_m_s,
    kmh,
    not_with,
    params_option,
    range_end,
    refuse_count,
    run_study,
    text_cell,
)

DEFAULTS = HuntingConfig()


def _describe(config: HuntingConfig) -> str:
    where = (f", on {config.scheduler}" if config.scheduler is not None
             else f", on {config.workers} processes" if config.workers > 1 else "")
    return f"{len(config.speeds_m_s)} speeds, {config.controller}{where}"


def _output() -> StudyOutput:
    """``--out``: hunting.json, hunting.md and the bifurcation figure, one step."""
    from ..output.hunting import write_hunting

    return StudyOutput(1, write_hunting)


@click.command()
@click.option("--from", "from_kmh", type=float, default=None, help=f"lowest speed [km/h]  [default: "
              f"{kmh(DEFAULTS.from_m_s)}]")
@click.option("--to", "to_kmh", type=float, default=None,
              help=f"highest speed [km/h]  [default: {kmh(DEFAULTS.to_m_s)}]")
@click.option("--step", "step_kmh", type=float, default=None,
              help=f"speed step of the branch [km/h]  [default: {kmh(DEFAULTS.step_m_s)}]")
@click.option("--follow", "controller", default=None, metavar="CONTROLLER",
              help=f"the car whose hunting is followed: passive or one controller "
                   f"({controller_names_text(with_all=False)}; METHOD@LAYOUT for another layout than its first)  "
                   f"[default: {DEFAULTS.controller}]")
@controller_options(DEFAULTS.compared, "controllers switched on in the hunting car ('' for none)")
@click.option("--test-speeds", default=None, metavar="LIST",
              help="speeds of that comparison [km/h]  [default: 1.1 x the passive nonlinear critical speed and "
                   "the design speed]")
@click.option("--design-speed", type=float, default=None,
              help=f"speed the controllers are designed at [km/h]  [default: {kmh(DEFAULTS.design_speed_m_s)}]")
@click.option("--settle", type=float, default=None,
              help=f"time to settle at each speed [s]  [default: {DEFAULTS.settle_s:g}]")
@click.option("--measure", type=float, default=None,
              help=f"time measured after settling [s]  [default: {DEFAULTS.measure_s:g}]")
@click.option("--bisection", type=int, default=None,
              help=f"bisection steps on the nonlinear critical speed  [default: {DEFAULTS.bisection_steps}]")
@click.option("--ramp", "ramp_rate", type=float, default=None,
              help=f"deceleration of the ramp method [m/s^2]  [default: {DEFAULTS.ramp_deceleration_m_s2:g}]")
@click.option("--no-ramp", is_flag=True, default=False, help="leave out the ramp method")
@click.option("--continuous", is_flag=True, default=False,
              help="run the controllers in continuous time (force limit only) instead of as the hardware's "
                   "sampled, delayed, noisy implementation")
@click.option("--no-continuation", is_flag=True, default=False,
              help="leave out the continuation of the periodic orbits (stable and unstable)")
@click.option("--workers", type=int, default=None,
              help="local worker processes the independent runs (the continuations, each compared controller, "
                   "the ramp) are spread over; the results do not depend on it  [default: 1]")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler, tcp://host:port")
@click.option("--out", "out_dir", default=None, metavar="DIR",
              help="write hunting.json, hunting.md and the bifurcation figure here")
@hardware_options
@params_option
@json_option
def hunting(from_kmh: float | None, to_kmh: float | None, step_kmh: float | None, controller: str | None,
            controllers: str | None, sensors: str | None, test_speeds: str | None, design_speed: float | None,
            settle: float | None, measure: float | None, bisection: int | None, ramp_rate: float | None, no_ramp: bool,
            continuous: bool, no_continuation: bool, workers: int | None, scheduler: str | None, out_dir: str | None,
            vehicle_source: str | None, as_json: bool, **hardware: object) -> None:
    """Hunting of the nonlinear car (flange, creep saturation, worn profile): the limit cycles against
    speed, the nonlinear critical speed against the linear one, and each controller on the hunting car."""
    if no_ramp:
        not_with("ramp_rate", "--ramp", "with --no-ramp", "it is the deceleration of the ramp method")
    if workers is not None:
        check_workers(workers, "--workers")
    if scheduler is not None:
        check_scheduler_address(scheduler)

    def speed(value: float | None, option: str, plausible: bool = True) -> float | None:
        return None if value is None else km_h_to_m_s(value, option, plausible)

    def end(value: float | None, option: str) -> float | None:
        return None if value is None else range_end(value, option)

    def speeds(text: str | None) -> tuple[float, ...] | None:
        if text is None:
            return None
        try:
            return tuple(km_h_to_m_s(float(item), "--test-speeds") for item in comma_list(text) or ())
        except ValueError:
            raise ExperimentError(f"--test-speeds must be a comma list of speeds in km/h, got {text!r}") from None

    compared = () if controllers is not None and not controllers.strip() else cases_from_options(
        controllers, sensors, DEFAULTS.compared)
    settings = {
        "from_m_s": end(from_kmh, "--from"), "to_m_s": end(to_kmh, "--to"),
        "step_m_s": speed(step_kmh, "--step", plausible=False),
        "controller": controller, "compared": compared,
        "test_speeds_m_s": speeds(test_speeds), "design_speed_m_s": speed(design_speed, "--design-speed"),
        "settle_s": settle, "measure_s": measure,
        "bisection_steps": bisection, "ramp_deceleration_m_s2": ramp_rate, "ramp": not no_ramp,
        "continuation": not no_continuation, "sampled": not continuous, "workers": workers, "scheduler": scheduler,
        "hardware": hardware_from_options({key: hardware[key] for key in HARDWARE_OPTIONS}),
    }

    def check(config: HuntingConfig) -> None:
        refuse_count(grid_count(config.from_m_s, config.to_m_s, config.step_m_s), MAX_SWEEP_SPEEDS,
                     f"--step {kmh(config.step_m_s)} km/h from {kmh(config.from_m_s)} to {kmh(config.to_m_s)} km/h",
                     "each speed of the branch is a simulation of the nonlinear car: give a larger --step")

    study = run_study("hunting", HuntingConfig, settings, vehicle_source, check=check, steps=hunting_steps,
                      describe=_describe,
                      run=run_hunting, out_dir=out_dir, output=_output, as_json=as_json)
    if study is None:
        return
    config, vehicle, data, written = study.config, study.vehicle, study.data, study.written
    click.echo(f"hunting of {vehicle.name} ({config.controller}), contact: {data['contact_description']}")
    click.echo(f"  linear critical speed     {text_cell(data['linear_critical_speed_m_s'], 3.6)} km/h")
    click.echo(f"  nonlinear critical speed  {text_cell(data['nonlinear_critical_speed_m_s'], 3.6)} km/h")
    if config.ramp:
        click.echo(f"  ramp method: hunting stops at {text_cell(data['ramp_stop_speed_m_s'], 3.6)} km/h")
    if data["periodic_orbits"]:
        unstable = [o for o in data["periodic_orbits"] if not o["stable"]]
        top = f"; unstable cycles up to {max(o['speed_km_h'] for o in unstable):.1f} km/h" if unstable else ""
        stops = ", ".join(f"{k}: {v}" for k, v in data["continuation_stopped"].items())
        click.echo(f"  continuation: {len(data['periodic_orbits'])} periodic orbits, the branch from the stable cycle "
                   f"turns at {text_cell(data['fold_speed_m_s'], 3.6)} km/h{top} (stopped: {stops})")
    for cycle in data["branch"]:
        click.echo(f"  {cycle['speed_km_h']:7.1f} km/h  {cycle['state']:11}  amplitude "
                   f"{text_cell(cycle['amplitude_m'], 1e3, 'mm'):>8}  frequency {text_cell(cycle['frequency_hz'])} Hz"
                   f"  peak Y/Q {text_cell(cycle['peak_y_over_q'])}")
    if data["controllers_on_the_nonlinear_car"]:
        click.echo("controllers switched on in the hunting car:")
        for entry in data["controllers_on_the_nonlinear_car"]:
            if entry["error"]:
                click.echo(f"  {entry['controller']:30} not designed: {entry['error']}")
                continue
            click.echo(f"  {entry['controller']:30} {entry['speed_km_h']:6.1f} km/h  back to rest "
                       f"{'yes' if entry['returns_to_rest'] else 'NO ':3}  flange "
                       f"{text_cell(entry['flange_contact_s'])} s  peak Y/Q {text_cell(entry['peak_y_over_q'])}  "
                       f"peak force {text_cell(entry['peak_force_n'], 1e-3)} kN")
    if written:
        click.echo(f"wrote {len(written)} files to {out_dir}: {', '.join(path.name for path in written)}")
