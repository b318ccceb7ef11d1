"""``railcar robustness``: fixed controllers over uncertain vehicles and speeds, here or on a cluster.

Before the work (:func:`~railcar.cli.common.run_study`) the sweep's memory is checked and its
computing time estimated (:func:`time_estimate_s`, from the costs measured on this project's
machine: :data:`ROW_SECONDS`); both are the work estimate shown on stderr, and a sweep estimated to
take longer than ``--max-hours`` (:data:`DEFAULT_MAX_HOURS` unless given) is refused in one line.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import click

from ..errors import DisturbanceError, ExperimentError
from ..excitation.track import DEFAULT_TRACK, track_names_text
from ..memory import check_duration, format_bytes, format_count, format_duration
from ..parallel import check_scheduler_address, check_workers
from ..studies.robustness import (
    DEFAULT_ROBUSTNESS_CONTROLLERS,
    MAX_REAL,
    NONLINEAR_BISECTION_STEPS,
    NONLINEAR_RANGE_M_S,
    NONLINEAR_STEP_M_S,
    STORE_NAME,
    RobustnessConfig,
    RobustnessResult,
    check_resumable,
    robustness_steps,
    run_robustness,
)
from ..vehicle.uncertainty import SAMPLING_METHODS
from .common import (
    HARDWARE_OPTIONS,
    MAX_SWEEP_SPEEDS,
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
    range_end,
    refuse_count,
    run_study,
    speed_list,
    text_cell,
)

DEFAULTS = RobustnessConfig()

#: A sweep estimated (:func:`time_estimate_s`) to take longer than this many hours is refused unless
#: ``--max-hours`` allows it: the default sweep takes minutes, and hours are asked for by name.
DEFAULT_MAX_HOURS = 2.0
#: Computing time of one row of the table (one sample, one controller, one speed) on one process, s,
#: by design method: ``time.process_time`` of :func:`~railcar.studies.robustness.evaluate_vehicle`
#: (CPU time, which the other programs of a busy machine do not inflate), the median over 11 samples
#: of the default uncertainty model at 200 and 300 km/h with the default hardware, on the 2-core AMD
#: EPYC this project is developed on, rounded up. A sliding-manifold row is mostly its eps scan.
ROW_SECONDS = {"passive": 0.003, "sliding-manifold": 0.07, "sliding-manifold-constrained": 0.08, "lqg": 0.025,
               "hinf": 0.03, "skyhook": 0.02}
#: The cost of a row of a method not measured here (a new entry of the registry): the dearest measured.
UNMEASURED_ROW_SECONDS = max(ROW_SECONDS.values())
#: What ``--ride`` adds to a row (its ride from the frequency domain, on a stable loop), s, measured
#: as :data:`ROW_SECONDS` (75 to 140 ms).
RIDE_ROW_SECONDS = 0.15
#: Computing time of each controller's design on the nominal vehicle, s, measured as
#: :data:`ROW_SECONDS` where it is more than half a second (H-infinity: 63 s on the wheelset layout,
#: 119 s on the bogie layout; the constrained sliding-manifold search: 2.2 s).
DESIGN_SECONDS = {"hinf": 120.0, "sliding-manifold-constrained": 3.0}
#: The design of any other method, s.
OTHER_DESIGN_SECONDS = 0.5
#: Computing time of each stage after the samples, once per controller, s, measured as
#: :data:`ROW_SECONDS` (the largest over every method of the registry on both layouts, rounded up):
#: the worst-case search (1.6 to 3.7 s), the closed-loop critical speeds, fixed and scheduled (up to
#: 1.0 s), the stability map (0.3 to 0.8 s).
STAGE_SECONDS = {"worst_case": 4.0, "critical_speeds": 1.2, "stability_map": 0.8}
#: A design for the track (``--design-track``, by default) of a method that can be, s, measured as
#: :data:`ROW_SECONDS` (LQG: 3 to 5 s; H-infinity, its force weight searched over up to six
#: syntheses: 7 to 16 s), and its closed-loop critical speed scheduled, designed again at every speed
#: of the search for a method the registry schedules (LQG on the wheelset layout: 194 s, 40 designs,
#: ten of them failing the force budget above 344 km/h). A method not listed:
#: :data:`OTHER_TRACK_DESIGN_SECONDS`.
TRACK_DESIGN_SECONDS = {"lqg": 5.0, "hinf": 20.0}
OTHER_TRACK_DESIGN_SECONDS = 5.0
SCHEDULED_TRACK_SECONDS = 200.0
#: A design over uncertain cars (``--robust-cars``), s: LQG's eight candidates each designed and judged
#: on the cars, measured as :data:`ROW_SECONDS` (17 to 31 s on 5 and 10 cars), rounded up.
ROBUST_DESIGN_SECONDS = 40.0
#: Computing time of the nonlinear critical speed's search (``--nonlinear``) per second of the car
#: simulated, s/s, for the passive car and for a controller run through the hardware (sampled) or
#: continuous: ``time.process_time`` (CPU time) of :func:`~railcar.studies.robustness.nonlinear_critical_speed`
#: over the time it simulates (the hunting start's settling, then settling and measuring at every speed
#: of the range and every bisection step), with the default search (100 to 500 km/h in 20 km/h steps,
#: 5 bisections, 6 + 2 s a speed: 214 s simulated) on samples of the default uncertainty model, on the
#: 2-core machine this project is developed on, rounded up: the passive car 0.0085 (the median of 11
#: samples, 1.6 to 3.1 s a search); LQG on wheelset sensors (the paper's design) through the hardware
#: 0.0165 (the median of 4 samples, 3.2 to 3.7 s); continuous, LQG 0.19 (LSODA: 19.8 s for 102 s
#: simulated on the nominal car).
NONLINEAR_SECONDS_PER_SIMULATED_S = {"passive": 0.01, "sampled": 0.02, "continuous": 0.2}


def _method(label: str) -> str:
    from ..controllers import controller_case

    return controller_case(label).method


def nonlinear_seconds(config: RobustnessConfig) -> float:
    """Computing time of one sample's nonlinear critical speeds (``--nonlinear``), s: for each
    controller the time the search simulates at most (every speed of the range and every bisection step)
    at :data:`NONLINEAR_SECONDS_PER_SIMULATED_S`; 0 without the nonlinear car."""
    if not config.nonlinear:
        return 0.0
    search = config.hunting_config()
    simulated = search.settle_s + (len(search.speeds_m_s) + search.bisection_steps) * (
        search.settle_s + search.measure_s)
    rates = NONLINEAR_SECONDS_PER_SIMULATED_S
    controlled = rates["sampled"] if config.sampled else rates["continuous"]
    return simulated * sum(rates["passive"] if _method(label) == "passive" else controlled
                           for label in config.controllers)


def sample_seconds(config: RobustnessConfig) -> float:
    """Computing time of one sample on one process, s: a row per controller and speed
    (:data:`ROW_SECONDS`, and :data:`RIDE_ROW_SECONDS` more each with ``ride_track``), and with the
    nonlinear car its critical speeds (:func:`nonlinear_seconds`)."""
    ride = RIDE_ROW_SECONDS if config.ride_track is not None else 0.0
    return len(config.speeds_m_s) * sum(ROW_SECONDS.get(_method(label), UNMEASURED_ROW_SECONDS) + ride
                                        for label in config.controllers) + nonlinear_seconds(config)


def fixed_seconds(config: RobustnessConfig) -> float:
    """Computing time of what does not grow with the samples, s: each controller's design
    (:data:`DESIGN_SECONDS`; :data:`TRACK_DESIGN_SECONDS` for a design for the track) and the stages
    after the samples it runs (:data:`STAGE_SECONDS`; :data:`SCHEDULED_TRACK_SECONDS` for the scheduled
    critical speed of a design for the track; :data:`ROBUST_DESIGN_SECONDS` for a design over
    uncertain cars)."""
    from ..controllers import controller_case
    from ..studies.designs import DESIGN_FOR_PAPER, track_designed

    stages = sum(seconds for stage, seconds in STAGE_SECONDS.items() if getattr(config, stage))
    total = 0.0
    for label in config.controllers:
        for_track = config.design_track != DESIGN_FOR_PAPER and track_designed(label)
        method = _method(label)
        total += (TRACK_DESIGN_SECONDS.get(method, OTHER_TRACK_DESIGN_SECONDS) if for_track
                  else DESIGN_SECONDS.get(method, OTHER_DESIGN_SECONDS))
        total += stages
        if for_track and config.critical_speeds and controller_case(label).entry.schedulable:
            total += SCHEDULED_TRACK_SECONDS
        if config.robust_cars and controller_case(label).entry.measures:
            total += ROBUST_DESIGN_SECONDS
    return total


def _processes(config: RobustnessConfig) -> int:
    """The processes the estimate is shared by: the local workers (on a cluster, one worker's time)."""
    return 1 if config.scheduler is not None else config.workers


def time_estimate_s(config: RobustnessConfig, finished: int = 0) -> float:
    """How long the sweep takes, s: ``samples - finished`` samples of :func:`sample_seconds` and the
    :func:`fixed_seconds`, shared by the local processes (with a scheduler: one worker's time). An
    estimate from the costs measured on this project's machine (:data:`ROW_SECONDS`), not a bound: a
    slower or busier machine takes longer."""
    left = max(config.samples - finished, 0)
    return (left * sample_seconds(config) + fixed_seconds(config)) / _processes(config)


def finished_samples(out_dir: str | os.PathLike[str]) -> int:
    """The whole lines after the header of the sweep kept in ``out_dir``: its finished samples, for the
    estimate (the lines themselves are checked when the sweep resumes), counted a block at a time."""
    count = 0
    with open(Path(out_dir) / STORE_NAME, "rb") as stream:
        while block := stream.read(1 << 20):
            count += block.count(b"\n")
    return max(count - 1, 0)  # a last line without its newline is one a killed run was writing


def _nonlinear_search(text: str | None, bisection: int | None) -> dict[str, float | int | None]:
    """The settings of ``--nonlinear-speeds FROM:TO:STEP`` (km/h) and ``--nonlinear-bisection N``, each
    refused in one line naming the option and the value."""
    settings: dict[str, float | int | None] = {"nonlinear_bisection_steps": bisection}
    if bisection is not None and bisection < 0:
        raise ExperimentError(f"--nonlinear-bisection must be a number of bisection steps, 0 or more, got {bisection}")
    if text is None:
        return settings
    try:
        low, high, step = (float(part) for part in text.split(":"))
    except ValueError:
        raise ExperimentError(f"--nonlinear-speeds must be FROM:TO:STEP in km/h, got {text!r}") from None
    low_m_s, high_m_s = range_end(low, "--nonlinear-speeds", text), range_end(high, "--nonlinear-speeds", text)
    step_m_s = km_h_to_m_s(step, "--nonlinear-speeds", plausible=False)
    if high_m_s <= low_m_s:
        raise ExperimentError(f"--nonlinear-speeds {text}: the search runs down from TO to FROM, so TO must be above "
                              "FROM")
    from ..dynamics.stability import grid_count

    refuse_count(grid_count(low_m_s, high_m_s, step_m_s), MAX_SWEEP_SPEEDS, f"--nonlinear-speeds {text}",
                 "each speed is a simulation of every car with every controller: give a larger STEP")
    return settings | {"nonlinear_from_m_s": low_m_s, "nonlinear_to_m_s": high_m_s, "nonlinear_step_m_s": step_m_s}


def _max_hours(context: click.Context, parameter: click.Parameter, value: float | None) -> float | None:
    if value is not None and not value > 0:
        raise ExperimentError(f"--max-hours is the longest a sweep may be estimated to take [h], a positive "
                              f"number (inf: no limit), got {value:g}")
    return value


def _where(config: RobustnessConfig) -> str:
    if config.scheduler is not None:
        return f"on {config.scheduler}"
    return f"on {config.workers} process{'es' if config.workers > 1 else ''}"


def _sweep(config: RobustnessConfig) -> str:
    def plural(count: int, noun: str) -> str:
        return f"{format_count(count)} {noun}{'' if count == 1 else 's'}"

    return (f"{plural(config.samples, 'sample')} x {plural(len(config.controllers), 'controller')} x "
            f"{plural(len(config.speeds_m_s), 'speed')}")


class _WorkEstimate:
    """The sweep's memory and time, checked before the work (:meth:`check`) and shown as the work
    estimate (:meth:`describe`)."""

    def __init__(self, out_dir: str | None, resume: bool, max_hours: float) -> None:
        self.out_dir, self.resume, self.max_hours = out_dir, resume, max_hours
        self.memory_bytes = self.seconds = 0.0
        self.finished = 0

    def check(self, config: RobustnessConfig) -> None:
        """The memory (:meth:`RobustnessConfig.check_memory`), then the time against ``--max-hours``."""
        from ..vehicle import load_uncertainty

        model = load_uncertainty(config.uncertainty)
        in_folder = self.out_dir is not None
        config.check_memory(model, in_folder)
        self.memory_bytes = config.memory_estimate_bytes(model, in_folder)
        self.finished = min(finished_samples(self.out_dir), config.samples) if self.resume and in_folder else 0
        self.seconds = time_estimate_s(config, self.finished)
        left = (f"the {format_count(config.samples - self.finished)} samples left of " if self.resume else "")
        if config.scheduler is not None:
            share, shrink = " (one worker's time: the cluster's workers share it)", "fewer --samples"
        else:
            share, shrink = "", "fewer --samples or more --workers"
        check_duration(self.seconds, self.max_hours * 3600.0, f"{left}the sweep of {_sweep(config)} {_where(config)}",
                       ExperimentError, f", more than --max-hours {self.max_hours:g}{share}: give --max-hours "
                       f"{math.ceil(self.seconds / 3600.0)} to run it, or {shrink}")

    def describe(self, config: RobustnessConfig) -> str:
        left = f" for the {format_count(config.samples - self.finished)} samples left" if self.finished else ""
        return (f"{config.samples} vehicles x {len(config.controllers)} controllers x {len(config.speeds_m_s)} "
                f"speeds {_where(config)}: about {format_duration(self.seconds)}{left} and "
                f"{format_bytes(self.memory_bytes)} of memory")


def _output() -> StudyOutput:
    """``--out``: robustness.csv, .json, .md and one step per figure written."""
    from ..output.robustness import ROBUSTNESS_FIGURES, write_robustness

    return StudyOutput(len(ROBUSTNESS_FIGURES), write_robustness)


def _warn_failed(result: RobustnessResult, config: RobustnessConfig) -> None:
    """One warning line when some samples failed (not all of them: run_robustness refuses a sweep in
    which every sample failed)."""
    failed = result.failed_samples()
    if failed:
        first = min(failed)
        click.echo(f"railcar: warning: {len(failed)} of {config.samples} samples failed and "
                   f"{'is' if len(failed) == 1 else 'are'} left out of the summary (the first, sample {first}: "
                   f"{failed[first]})", err=True)


@click.command()
@click.option("--samples", type=int, default=None, help=f"uncertain vehicles  [default: {DEFAULTS.samples}]")
@click.option("--uncertainty", default=None, metavar="FILE",
              help="uncertainty model (TOML) or a bundled one's name  [default: default]")
@click.option("--method", type=click.Choice(SAMPLING_METHODS), default=None,
              help=f"how to sample  [default: {DEFAULTS.method}]")
@controller_options(DEFAULT_ROBUSTNESS_CONTROLLERS)
@click.option("--speed", type=float, default=None, help=f"design and judging speed [km/h]  "
              f"[default: {kmh(DEFAULTS.design_speed_m_s)}]")
@click.option("--speeds", default=None, metavar="A:B:STEP", help="also judge at these speeds [km/h]")
@click.option("--ride", "ride_track", default=None, metavar="TRACK",
              help=f"also ride each vehicle on this track ({track_names_text(files=False)})")
@design_track_option(DEFAULT_TRACK, ridden=False)
@click.option("--robust-cars", type=int, default=None, metavar="N",
              help="design each controller over N seeded uncertain cars (seed 1, not the sweep's; lqg for a "
                   "track, sliding-manifold-constrained; with --no-speed-search)")
@click.option("--no-worst-case", is_flag=True, default=False, help="skip the worst-case search")
@click.option("--corners", type=int, default=None, help=f"corners the worst-case search tries  "
              f"[default: {DEFAULTS.corners}]")
@click.option("--no-speed-search", is_flag=True, default=False,
              help="skip the closed-loop critical speeds and the stability map")
@click.option("--nonlinear", is_flag=True, default=False,
              help="also each car's nonlinear critical speed with each controller (as railcar hunting finds it: "
                   "started hunting, the speed lowered, then bisection; the controllers through the hardware)")
@click.option("--nonlinear-speeds", default=None, metavar="FROM:TO:STEP",
              help=f"the nonlinear search's range and step [km/h], holding the design speed  [default: "
                   f"{kmh(NONLINEAR_RANGE_M_S[0])}:{kmh(NONLINEAR_RANGE_M_S[1])}:{kmh(NONLINEAR_STEP_M_S)}]")
@click.option("--nonlinear-bisection", type=int, default=None, metavar="N",
              help=f"bisection steps of the nonlinear critical speed (to STEP / 2^N)  "
                   f"[default: {NONLINEAR_BISECTION_STEPS}]")
@click.option("--workers", type=int, default=None, help="local worker processes  [default: 1]")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler, tcp://host:port")
@click.option("--seed", type=int, default=None, help="seed of the samples  [default: 0]")
@click.option("--out", "out_dir", default=None, metavar="DIR",
              help="keep every finished sample in DIR/samples.jsonl and write the table, summary and figures there")
@click.option("--resume", is_flag=True, default=False, help="continue the sweep kept in --out")
@click.option("--max-hours", type=float, default=None, metavar="HOURS", callback=_max_hours,
              help="refuse a sweep whose time estimate (shown on stderr with its memory) is above HOURS; on a "
                   f"cluster, one worker's time; inf: no limit  [default: {DEFAULT_MAX_HOURS:g}]")
@hardware_options
@params_option
@json_option
def robustness(samples: int | None, uncertainty: str | None, method: str | None, controllers: str | None,
               sensors: str | None, speed: float | None, speeds: str | None, ride_track: str | None,
               design_track: str | None, robust_cars: int | None, no_worst_case: bool, corners: int | None,
               no_speed_search: bool, nonlinear: bool, nonlinear_speeds: str | None, nonlinear_bisection: int | None,
               workers: int | None, scheduler: str | None, seed: int | None,
               out_dir: str | None, resume: bool, max_hours: float | None, vehicle_source: str | None,
               as_json: bool, **hardware: object) -> None:
    """Fixed controllers (designed on the nominal vehicle) over uncertain vehicles: stability, sampled
    loop, eps_0, H2 figures, worst case, closed-loop critical speeds; with --nonlinear the nonlinear
    critical speed of each car."""
    if resume and out_dir is None:
        raise click.UsageError("--resume needs --out (the folder of the sweep to continue)")
    if not nonlinear:
        for name, option in (("nonlinear_speeds", "--nonlinear-speeds"),
                             ("nonlinear_bisection", "--nonlinear-bisection")):
            not_with(name, option, "without --nonlinear", "it is a setting of the nonlinear critical speed's search")
    search = _nonlinear_search(nonlinear_speeds, nonlinear_bisection) if nonlinear else {}
    if no_worst_case:
        not_with("corners", "--corners", "with --no-worst-case", "the corners are where the worst-case search "
                 "starts")
    if workers is not None:
        check_workers(workers, "--workers")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    if ride_track is not None:
        from ..excitation.track import track_spectrum

        try:
            track_spectrum(ride_track)
        except DisturbanceError as error:
            raise ExperimentError(f"--ride: {error}") from None
    if resume:
        check_resumable(out_dir)
    main = DEFAULTS.design_speed_m_s if speed is None else km_h_to_m_s(speed)
    settings = {
        "samples": samples, "uncertainty": uncertainty, "method": method, "seed": seed,
        "controllers": cases_from_options(controllers, sensors, DEFAULT_ROBUSTNESS_CONTROLLERS),
        "design_speed_m_s": main, "speeds_m_s": speed_list(main, speeds),
        "ride_track": ride_track, "design_track": design_track, "robust_cars": robust_cars,
        "worst_case": not no_worst_case, "corners": corners,
        "critical_speeds": not no_speed_search, "stability_map": not no_speed_search,
        "nonlinear": nonlinear or None, **search,
        "workers": workers, "scheduler": scheduler,
        "hardware": hardware_from_options({key: hardware[key] for key in HARDWARE_OPTIONS}),
    }
    estimate = _WorkEstimate(out_dir, resume, DEFAULT_MAX_HOURS if max_hours is None else max_hours)
    study = run_study("robustness", RobustnessConfig, settings, vehicle_source, check=estimate.check,
                      steps=robustness_steps, describe=estimate.describe,
                      run=lambda vehicle, config, progress: run_robustness(vehicle, config, out_dir, resume, progress),
                      out_dir=out_dir, output=_output, as_json=as_json, done=_warn_failed)
    if study is None:
        return
    config, vehicle, data, written = study.config, study.vehicle, study.data, study.written
    click.echo(f"{vehicle.name}: {config.samples} vehicles ({config.method}, seed {config.seed}) at "
               f"{kmh(config.speeds_m_s[0])} km/h, controllers designed on the nominal vehicle"
               + (f" ({data['resumed_samples']} resumed)" if data["resumed_samples"] else "") + ":")
    click.echo(f"  {'controller':30} {'stable':>7} {'worst Re':>9} {'searched':>9} {'sampled':>8} "
               f"{'critical [km/h]':>16}")

    from ..output.robustness import critical_speed_text

    for s in data["controllers"]:
        worst_case = s.get("worst_case") or {}
        speeds = s.get("critical_speed") or {}
        critical = critical_speed_text(speeds.get("fixed", speeds))
        click.echo(f"  {s['controller']:30} {text_cell(s['fraction_stable']):>7} "
                   f"{text_cell(s['worst_max_real_eigenvalue']):>9} "
                   f"{text_cell(worst_case.get(MAX_REAL.key)):>9} "
                   f"{text_cell(s.get('fraction_sampled_stable')):>8} {critical:>16}")
    if config.nonlinear:
        _echo_nonlinear(config, data)
    if written:
        click.echo(f"wrote {len(written)} files to {out_dir}: {', '.join(path.name for path in written)}")


def _echo_nonlinear(config: RobustnessConfig, data: dict) -> None:
    """The nonlinear critical speeds' distribution of each controller, in km/h, and the fraction of the
    cars hunting below the design speed."""
    from ..output.robustness import nonlinear_percentile_text

    search = config.hunting_config()
    resolution = kmh(search.step_m_s / 2**search.bisection_steps)
    click.echo(f"nonlinear critical speed [km/h] (searched from {kmh(search.to_m_s)} down to {kmh(search.from_m_s)}, "
               f"to {resolution} km/h), cars hunting below {kmh(config.design_speed_m_s)} km/h:")
    click.echo(f"  {'controller':30} {'p5':>8} {'p50':>8} {'p95':>8} {'below':>7}  outside the range / failed")
    for s in data["controllers"]:
        counts = s.get("nonlinear_critical_status_counts") or {}
        cells = [nonlinear_percentile_text(s, f"p{p}") for p in (5, 50, 95)]
        click.echo(f"  {s['controller']:30} {cells[0]:>8} {cells[1]:>8} {cells[2]:>8} "
                   f"{text_cell(s.get('fraction_nonlinear_hunting_below_design_speed')):>7}  "
                   f"{counts.get('hunting_at_lowest', 0)} at or below, {counts.get('no_hunting', 0)} above, "
                   f"{counts.get('failed', 0)} failed")
