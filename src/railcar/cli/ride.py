"""``railcar ride``: every controller on an irregular track, comfort, flange clearance and force."""

from __future__ import annotations

import click

from ..errors import ExperimentError
from ..studies import RideConfig, ride_steps, run_ride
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
    speed_list,
    text_cell,
    track_option,
    unit_check,
)

DEFAULTS = RideConfig()
#: A flange clearance below this (0.5 mm) is surely in metres; an rms force above this (500 kN),
#: surely in newtons.
MIN_CLEARANCE_MM = 0.5
MAX_EQUAL_FORCE_KN = 500.0
#: The footnotes of the text table: the figures computed without the force limit, and the simulated ones.
STATIONARY_NOTE = (f"{NO_LIMIT_MARK} computed without the force limit: the stationary ride from the frequency domain, "
                   f"the continuous linear loop (no limit, no sampling, no noise)")
SIMULATED_NOTE = ("; after |: the seeded simulation through the hardware (sampled, delayed, noisy, force-limited), "
                  "Wd dB over the passive car in the same run")


def _output() -> StudyOutput:
    """``--out``: ride.json, ride.md and one step per figure written."""
    from ..output import write_ride
    from ..output.ride import RIDE_FIGURES

    return StudyOutput(len(RIDE_FIGURES), write_ride)


def _band(text: str) -> tuple[float, float]:
    try:
        short, long = (float(p) for p in text.split(":"))
    except ValueError:
        raise ExperimentError(f"--band must be SHORT:LONG wavelengths in m, got {text!r}") from None
    return short, long


@click.command()
@track_option(DEFAULTS.track)
@design_track_option(DEFAULTS.design_track)
@click.option("--speed", type=float, default=None, help=f"speed [km/h]  [default: {kmh(DEFAULTS.speed_m_s)}]")
@click.option("--speeds", default=None, metavar="A:B:STEP",
              help="also ride at these speeds [km/h] (comfort against speed; stationary ride only)")
@controller_options(DEFAULTS.controllers)
@click.option("--band", default=None, metavar="SHORT:LONG",
              help=f"wavelengths of the track [m]  [default: {DEFAULTS.band_wavelengths_m[0]:g}:"
                   f"{DEFAULTS.band_wavelengths_m[1]:g}]")
@click.option("--clearance", "clearance_mm", type=float, default=None,
              callback=unit_check("--clearance", "flange clearance each way", "mm", "no flange clearance", "m", 1e3,
                                  below=MIN_CLEARANCE_MM),
              help=f"flange clearance each way [mm]  [default: {DEFAULTS.flange_clearance_m * 1e3:g}]")
@click.option("--equal-force", "equal_force_kn", type=float, default=None,
              callback=unit_check("--equal-force", "rms control force", "kN", "no control force", "N", 1e-3,
                                  above=MAX_EQUAL_FORCE_KN),
              help="compare the controllers at this rms force [kN]  [default: the smallest designed one]")
@click.option("--duration", type=float, default=None,
              help=f"simulated time [s]  [default: {DEFAULTS.duration_s:g}]")
@click.option("--no-simulation", is_flag=True, default=False, help="the stationary ride only")
@click.option("--seed", type=int, default=None, help="seed of the track and the sensor noise  [default: 0]")
@click.option("--out", "out_dir", default=None, metavar="DIR",
              help="write ride.json, ride.md and the figures here")
@hardware_options
@params_option
@json_option
def ride(track: str | None, design_track: str | None, speed: float | None, speeds: str | None,
         controllers: str | None, sensors: str | None,
         band: str | None,
         clearance_mm: float | None, equal_force_kn: float | None, duration: float | None, no_simulation: bool,
         seed: int | None, out_dir: str | None, vehicle_source: str | None, as_json: bool, **hardware: object) -> None:
    """Ride comfort (Sperling Wz, EN 12299 N_MV, ISO 2631 Wd), wheelset-to-track clearance and control
    force of each controller on an irregular track, on real hardware."""
    if no_simulation:
        not_with("duration", "--duration", "with --no-simulation", "it is the simulated time, and --no-simulation "
                 "simulates nothing")
    main = DEFAULTS.speed_m_s if speed is None else km_h_to_m_s(speed)
    settings = {
        "track": track,
        "design_track": design_track,
        "speeds_m_s": speed_list(main, speeds),
        "controllers": cases_from_options(controllers, sensors, DEFAULTS.controllers),
        "band_wavelengths_m": None if band is None else _band(band),
        "flange_clearance_m": None if clearance_mm is None else clearance_mm * 1e-3,
        "equal_force_n": None if equal_force_kn is None else equal_force_kn * 1e3,
        "duration_s": duration, "seed": seed, "simulate": not no_simulation,
        "hardware": hardware_from_options({key: hardware[key] for key in HARDWARE_OPTIONS}),
    }
    study = run_study("ride", RideConfig, settings, vehicle_source, steps=ride_steps,
                      describe=lambda config: f"{len(config.controllers)} controllers at {len(config.speeds_m_s)} "
                                              f"speeds on {config.track}",
                      run=run_ride, out_dir=out_dir, output=_output, as_json=as_json)
    if study is None:
        return
    config, vehicle, data, written = study.config, study.vehicle, study.data, study.written
    mark = NO_LIMIT_MARK
    click.echo(f"{vehicle.name} on {data['track']} at {kmh(config.speed_m_s)} km/h (wavelengths "
               f"{config.band_wavelengths_m[0]:g} to {config.band_wavelengths_m[1]:g} m), stationary ride{mark}"
               + (f" | {config.duration_s:g} s simulated through the hardware:" if config.simulate else ":"))
    simulated = f" | {'Wd dB':>6} {'F rms':>8} {'at limit':>8}" if config.simulate else ""
    click.echo(f"  {'controller':30} {'stable' + mark:7} {'Wz' + mark:>5} {'N_MV' + mark:>5} {'acc rms' + mark:>8} "
               f"{'Wd rms' + mark:>7} {'y-track' + mark:>8} {'P(flange)' + mark:>10} {'F rms' + mark:>8}{simulated}")

    def simulation_cells(entry, simulated):
        if not simulated:
            return ""
        simulation = entry.get("simulation")
        if not simulation or "error" in simulation:
            return f" | {'-':>6} {'-':>8} {'-':>8}"
        return (f" | {text_cell(entry.get('simulated_wd_improvement_db')):>6} "
                f"{text_cell(simulation['control_force_rms_n'], 1e-3, 'kN'):>8} "
                f"{text_cell(simulation.get('force_limit_fraction'), 100, '%'):>8}")

    def row(entry, simulated=config.simulate):
        if not entry.get("designed"):
            return f"  {entry['controller']:30} not designed: {entry['error']}"
        stable = ("yes" if entry["stable"] else "NO") + ("" if entry.get("sampled_stable") is not False else "*")
        return (f"  {entry['controller']:30} {stable:7} {text_cell(entry['wz_lateral']):>5} "
                f"{text_cell(entry['n_mv']):>5} {text_cell(entry['car_lateral_acc_rms_m_s2']):>8} "
                f"{text_cell(entry['car_lateral_acc_weighted_rms_m_s2']):>7} "
                f"{text_cell(entry['wheelset_track_relative_rms_m'], 1e3, 'mm'):>8} "
                f"{text_cell(entry['flange_contact_probability']):>10} "
                f"{text_cell(entry['control_force_rms_n'], 1e-3, 'kN'):>8}{simulation_cells(entry, simulated)}")

    for entry in data["controllers"]:
        click.echo(row(entry))
    if data["equal_force"]:
        click.echo(f"at equal rms force {data['equal_force_n'] / 1e3:.3g} kN:")
        for entry in data["equal_force"]:
            click.echo(row(entry, simulated=False))
    if any(e.get("sampled_stable") is False for e in data["controllers"] + data["equal_force"]):
        click.echo("  * the sampled loop on this hardware is unstable: the figures are the continuous loop's")
    click.echo(f"  {STATIONARY_NOTE}{SIMULATED_NOTE if config.simulate else ''}")
    if written:
        click.echo(f"wrote {len(written)} files to {out_dir}: {', '.join(path.name for path in written)}")
