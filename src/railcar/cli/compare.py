"""``railcar compare``: every controller on the same real hardware."""

from __future__ import annotations

import click

from ..studies import COMPARED, ComparisonConfig, compare_controllers, comparison_steps
from ..studies.ride import NO_LIMIT_MARK
from .common import (
    HARDWARE_OPTIONS,
    StudyOutput,
    cases_from_options,
    controller_options,
    design_track_option,
    hardware_from_options,
    hardware_options,
    json_option,
    km_h_to_m_s,
    kmh,
    not_with,
    params_option,
    run_study,
    text_cell,
    track_option,
)

DEFAULTS = ComparisonConfig()
#: The sampled loop's verdict in the text table.
VERDICTS = {"stable": "yes", "too slow": "TOO SLOW", "unstable": "NO"}
DEFAULT_OUT = "comparison"
#: The mark of a figure computed without the force limit (the linear loop), and its footnote.
NO_LIMIT = NO_LIMIT_MARK
NO_LIMIT_NOTE = (f"{NO_LIMIT} computed without the force limit: the linear loop (the sampled loop unsaturated: its "
                 f"stability, slowest mode, margins, minimum sample rate and noise-induced force); the others are "
                 f"from seeded runs through the hardware, with the limit")
#: The mark of a ``Y / Q`` beyond Nadal's limit.
BEYOND_NADAL = "!"


def _describe(config: ComparisonConfig) -> str:
    """The work: what each case runs (the nonlinear ride takes about its simulated time)."""
    nonlinear = (f" and {config.nonlinear_duration_s:g} s on the nonlinear car (up to about as long in wall-clock "
                 f"time)"
                 if config.nonlinear else "")
    return (f"{len(config.controllers)} controllers, {config.duration_s:g} s of disturbance, "
            f"{config.track_duration_s:g} s on {config.track}{nonlinear} each")


def _y_over_q_cell(ride: dict) -> str:
    """The largest ``Y / Q``, marked :data:`BEYOND_NADAL` beyond Nadal's limit."""
    return text_cell(ride["max_y_over_q"]) + (BEYOND_NADAL if ride["beyond_nadal_limit"] else "")


def _nonlinear_table(data: dict, config: ComparisonConfig) -> None:
    """The rides on the nonlinear car: the Wd improvement over the passive car on the nonlinear car in
    the same run, Wz, flange contact by the contact law, the largest Y/Q against Nadal's limit, the
    force, the time at the limit and the run time; a failed run says why."""
    passive = data["passive_nonlinear_ride"]
    rides = [passive] + [e["nonlinear_ride"] for e in data["controllers"] if e.get("nonlinear_ride")]
    nadal = next((ride["nadal_limit"] for ride in rides if ride["ok"]), None)
    if passive["ok"]:
        reference = (f"its Wd {text_cell(passive['car_lateral_acc_weighted_rms_m_s2'], 1, ' m/s^2')}, in flange "
                     f"contact {text_cell(passive['wheel_flange_contact_fraction'], 100, ' %')} of the time, "
                     f"max Y/Q {_y_over_q_cell(passive)}")
    else:
        reference = f"which failed: {passive['error']}; no dB"
    click.echo(f"on the nonlinear car on {data['track']} at {kmh(config.speed_m_s)} km/h, "
               f"{config.nonlinear_duration_s:g} s seeded through the hardware (Wd dB over the passive car on the "
               f"nonlinear car in the same run, {reference}):")
    y_over_q = f"Y/Q (Nadal {nadal:.2f})" if nadal is not None else "Y/Q"
    click.echo(f"  {'controller':36} {'Wd dB':>6} {'Wz':>5} {'flange':>7} {y_over_q:>17} {'F rms':>8} "
               f"{'at limit':>8} {'run':>7}")
    for entry in data["controllers"]:
        ride = entry.get("nonlinear_ride")
        if not entry.get("designed") or ride is None:
            continue
        if not ride["ok"]:
            click.echo(f"  {entry['case']:36} failed: {ride['error']}")
            continue
        click.echo(f"  {entry['case']:36} {text_cell(ride['wd_improvement_db']):>6} {text_cell(ride['wz_lateral']):>5} "
                   f"{text_cell(ride['wheel_flange_contact_fraction'], 100, '%'):>7} {_y_over_q_cell(ride):>17} "
                   f"{text_cell(ride['control_force_rms_n'], 1e-3, 'kN'):>8} "
                   f"{text_cell(ride['force_limit_fraction'], 100, '%'):>8} {text_cell(ride['run_time_s'], 1, 's'):>7}")
    rule = next((ride["wheel_flange_contact_rule"] for ride in rides if ride["ok"]), None)
    if rule is not None:
        click.echo(f"  flange: the time in flange contact by the contact law ({rule}); run: wall-clock time")
    if any(ride["ok"] and ride["beyond_nadal_limit"] for ride in rides):
        click.echo(f"  {BEYOND_NADAL} beyond Nadal's flange-climbing limit")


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
@click.option("--seed", type=int, default=None,
              help="seed of the disturbance, the track and the noise  [default: 0]")
@track_option(DEFAULTS.track)
@design_track_option(DEFAULTS.design_track)
@click.option("--track-duration", type=float, default=None,
              help=f"simulated time of the ride on the track [s]  [default: {DEFAULTS.track_duration_s:g}]")
@click.option("--nonlinear-duration", type=float, default=None,
              help=f"simulated time of the ride on the track on the nonlinear car [s] (each costs up to about as "
                   f"long in wall-clock time)  [default: {DEFAULTS.nonlinear_duration_s:g}]")
@click.option("--no-nonlinear", is_flag=True, default=False, help="leave out the rides on the nonlinear car")
@click.option("--out", "out_dir", default=None, metavar="DIR",
              help=f"write comparison.json, comparison.md and the figures here (e.g. {DEFAULT_OUT})")
@hardware_options
@params_option
@json_option
def compare(controllers: str | None, sensors: str | None, speed: float | None, duration: float | None,
            seed: int | None, track: str | None, design_track: str | None, track_duration: float | None,
            nonlinear_duration: float | None, no_nonlinear: bool, out_dir: str | None, vehicle_source: str | None,
            as_json: bool, **hardware: object) -> None:
    """Every controller (the paper's, a constrained sliding-manifold design, LQG, H-infinity, skyhook,
    the passive car) on the same real hardware: sampled, delayed, actuator, noise, force limit; on
    the paper's disturbance and on a track (the Wd improvement over the passive car in dB), on the
    linear plant and on the nonlinear car (flange contact, Y/Q against Nadal's limit)."""
    if no_nonlinear:
        not_with("nonlinear_duration", "--nonlinear-duration", "with --no-nonlinear",
                 "it is the simulated time of the nonlinear rides, and --no-nonlinear rides none")
    settings = {"controllers": cases_from_options(controllers, sensors, COMPARED),
                "speed_m_s": None if speed is None else km_h_to_m_s(speed), "duration_s": duration, "seed": seed,
                "track": track, "design_track": design_track, "track_duration_s": track_duration,
                "nonlinear": not no_nonlinear, "nonlinear_duration_s": nonlinear_duration,
                "hardware": hardware_from_options({key: hardware[key] for key in HARDWARE_OPTIONS})}
    study = run_study("compare", ComparisonConfig, settings, vehicle_source, steps=comparison_steps,
                      describe=_describe,
                      run=compare_controllers, out_dir=out_dir, output=_output, as_json=as_json)
    if study is None:
        return
    config, vehicle, data, written = study.config, study.vehicle, study.data, study.written
    click.echo(f"{vehicle.name} at {kmh(config.speed_m_s)} km/h on real hardware "
               f"({config.hardware.implementation.sample_rate_hz:g} Hz, {config.hardware.implementation.delay_samples} "
               f"samples of delay, actuator {data['hardware'].get('actuator_bandwidth_hz')} Hz):")
    mark = NO_LIMIT
    click.echo(f"  {'controller':36} {'stable' + mark:8} {'slowest' + mark:>8} {'y_1 peak':>9} {'car rms':>8} "
               f"{'F rms':>8} {'at limit':>8} {'noise F' + mark:>8} {'delay m.' + mark:>9} {'(samples)' + mark:>10} "
               f"{'disk' + mark:>5} {'min fs' + mark:>8}")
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
                   f"{text_cell(entry['delay_margin_samples']):>10} {text_cell(entry['disk_margin']):>5} "
                   f"{text_cell(entry['min_sample_rate_hz'], 1, 'Hz'):>8}")
    passive = data["passive_track_ride"]
    click.echo(f"on {data['track']} at {kmh(config.speed_m_s)} km/h, {config.track_duration_s:g} s seeded through the "
               f"hardware (Wd dB over the passive car in the same run, its Wd "
               f"{text_cell(passive['car_lateral_acc_weighted_rms_m_s2'], 1, ' m/s^2')}):")
    click.echo(f"  {'controller':36} {'designed for':24} {'stable' + mark:8} {'Wd dB':>6} {'F rms':>8} "
               f"{'at limit':>8}")
    for entry in data["controllers"]:
        if not entry.get("designed"):
            continue
        ride = entry["track_ride"]
        click.echo(f"  {entry['case']:36} {entry['designed_for'] or '-':24} "
                   f"{VERDICTS.get(entry['sampled_verdict'], 'NO'):8} "
                   f"{text_cell(ride['wd_improvement_db']):>6} "
                   f"{text_cell(ride['control_force_rms_n'], 1e-3, 'kN'):>8} "
                   f"{text_cell(ride['force_limit_fraction'], 100, '%'):>8}"
                   + (f"  {ride['note']}" if ride["note"] else ""))
    if config.nonlinear:
        _nonlinear_table(data, config)
    click.echo(f"  stable: the sampled loop's slowest mode decays at {config.min_decay_rate_per_s:g}/s or faster "
               f"(slowest: its time constant); margins of the loop as built (discretised, delayed, held)")
    click.echo(f"  {NO_LIMIT_NOTE}")
    if written:
        click.echo(f"wrote {len(written)} files to {out_dir}: {', '.join(path.name for path in written)}")
