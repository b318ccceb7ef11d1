"""``railcar compare``: every controller on the same real hardware."""

from __future__ import annotations

import click

from ..studies import COMPARED, ComparisonConfig, compare_controllers, comparison_steps
from .common import (
    HARDWARE_OPTIONS,
    StudyOutput,
    cases_from_options,
    controller_options,
    hardware_from_options,
    hardware_options,
    json_option,
    km_h_to_m_s,
    kmh,
    params_option,
    run_study,
    text_cell,
)

DEFAULTS = ComparisonConfig()
#: The sampled loop's verdict in the text table.
VERDICTS = {"stable": "yes", "too slow": "TOO SLOW", "unstable": "NO"}
DEFAULT_OUT = "comparison"


def _output() -> StudyOutput:
    """``--out``: comparison.json, comparison.md and one step per figure written."""
    from ..output import write_comparison
    from ..output.comparison import COMPARISON_FIGURES

    return StudyOutput(len(COMPARISON_FIGURES), write_comparison)


@click.command()
@controller_options(COMPARED)
@click.option("--speed", type=float, default=None, help=f"speed [km/h]  [default: {kmh(DEFAULTS.speed_m_s)}]")
@click.option("--duration", type=float, default=None,
              help=f"simulated time of the disturbance run [s]  [default: {DEFAULTS.duration_s:g}]")
@click.option("--seed", type=int, default=None, help="seed of the disturbance and the noise  [default: 0]")
@click.option("--out", "out_dir", default=None, metavar="DIR",
              help=f"write comparison.json, comparison.md and the figures here (e.g. {DEFAULT_OUT})")
@hardware_options
@params_option
@json_option
def compare(controllers: str | None, sensors: str | None, speed: float | None, duration: float | None,
            seed: int | None, out_dir: str | None, vehicle_source: str | None, as_json: bool, **hardware: object
            ) -> None:
    """Every controller (the paper's, a constrained sliding-manifold design, LQG, H-infinity, skyhook,
    the passive car) on the same real hardware: sampled, delayed, actuator, noise, force limit."""
    settings = {"controllers": cases_from_options(controllers, sensors, COMPARED),
             "speed_m_s": None if speed is None else km_h_to_m_s(speed), "duration_s": duration, "seed": seed,
             "hardware": hardware_from_options({key: hardware[key] for key in HARDWARE_OPTIONS})}
    study = run_study("compare", ComparisonConfig, settings, vehicle_source, steps=comparison_steps,
                      describe=lambda config: f"{len(config.controllers)} controllers, "
                                              f"{config.duration_s:g} s of disturbance each",
                      run=compare_controllers, out_dir=out_dir, output=_output, as_json=as_json)
    if study is None:
        return
    config, vehicle, data, written = study.config, study.vehicle, study.data, study.written
    click.echo(f"{vehicle.name} at {kmh(config.speed_m_s)} km/h on real hardware "
               f"({config.hardware.implementation.sample_rate_hz:g} Hz, {config.hardware.implementation.delay_samples} "
               f"samples of delay, actuator {data['hardware'].get('actuator_bandwidth_hz')} Hz):")
    click.echo(f"  {'controller':36} {'stable':8} {'slowest':>8} {'y_1 peak':>9} {'car rms':>8} {'F rms':>8} "
               f"{'at limit':>8} {'noise F':>8} {'delay m.':>9} {'(samples)':>9} {'disk':>5} {'min fs':>8}")
    for entry in data["controllers"]:
        if not entry.get("designed"):
            click.echo(f"  {entry['case']:36} not designed: {entry['error']}")
            continue

        click.echo(f"  {entry['case']:36} {VERDICTS.get(entry['sampled_verdict'], 'NO'):8} "
                   f"{text_cell(entry['slowest_time_constant_s'], 1, 's'):>8} "
                   f"{text_cell(entry['front_wheelset_peak_displacement_m'], 1e3, 'mm'):>9} "
                   f"{text_cell(entry['car_rms_lateral_acceleration_m_s2']):>8} "
                   f"{text_cell(entry['control_force_rms_n'], 1e-3, 'kN'):>8} "
                   f"{text_cell(entry['fraction_at_force_limit'], 100, '%'):>8} "
                   f"{text_cell(entry['noise_force_rms_n'], 1, 'N'):>8} "
                   f"{text_cell(entry['delay_margin_s'], 1e3, 'ms'):>9} "
                   f"{text_cell(entry['delay_margin_samples']):>9} {text_cell(entry['disk_margin']):>5} "
                   f"{text_cell(entry['min_sample_rate_hz'], 1, 'Hz'):>8}")
    click.echo(f"  stable: the sampled loop's slowest mode decays at {config.min_decay_rate_per_s:g}/s or faster "
               f"(slowest: its time constant); margins of the loop as built (discretised, delayed, held)")
    if written:
        click.echo(f"wrote {len(written)} files to {out_dir}: {', '.join(path.name for path in written)}")
