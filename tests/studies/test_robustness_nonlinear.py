"""``railcar robustness --nonlinear`` (issue 22, item 3): each uncertain car's nonlinear critical speed
with each controller, the hunting study's own search; the same rows on one worker, two and a Dask
cluster; a sweep interrupted and resumed gives every sample once and the same summary; the summary's
percentiles and fraction below the design speed against a computation by hand; the default sweep
unchanged."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math

import pytest

from railcar.dynamics.nonlinear import NonlinearCar
from railcar.errors import ExperimentError, StoredResultWarning
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.evaluation.nonlinear import NonlinearLoop, simulate_nonlinear, simulate_nonlinear_sampled
from railcar.output.robustness import robustness_csv
from railcar.studies.designs import design_controller
from railcar.studies.hunting import HuntingConfig, hunting_mode_state, measure_motion, run_hunting
from railcar.studies.ride import design_track_named
from railcar.studies.robustness import (
    NONLINEAR_CRITICAL,
    RobustnessConfig,
    RowTally,
    nonlinear_critical_speed,
    run_robustness,
)
from railcar.units import kmh_to_m_s
from railcar.vehicle import load_uncertainty

QUICK = {"worst_case": False, "critical_speeds": False, "stability_map": False, "covariance": False,
         "eps_margin": False}
#: A short search (160 to 400 km/h in 40 km/h steps, 2 bisections, 2 + 1 s a speed): the same function
#: as the default one, a tenth of its time.
SEARCH = {"nonlinear": True, "nonlinear_from_m_s": kmh_to_m_s(160.0), "nonlinear_to_m_s": kmh_to_m_s(400.0),
          "nonlinear_step_m_s": kmh_to_m_s(40.0), "nonlinear_bisection_steps": 2, "nonlinear_settle_s": 2.0,
          "nonlinear_measure_s": 1.0}
#: LQG as the paper designs it (the design for a track, erri-low by default, fails on the nonlinear car
#: through the hardware: see the report of issue 22)
CONTROLLERS = ("passive", "lqg@wheelset")
CONFIG = RobustnessConfig(samples=2, controllers=CONTROLLERS, design_track="paper", **QUICK, **SEARCH)


def hunting_config(config: RobustnessConfig, controller: str = "passive") -> HuntingConfig:
    """The hunting study's settings for the search of ``config``, written out here."""
    return HuntingConfig(from_m_s=config.nonlinear_from_m_s, to_m_s=config.nonlinear_to_m_s,
                         step_m_s=config.nonlinear_step_m_s, controller=controller, compared=(),
                         design_speed_m_s=config.design_speed_m_s, settle_s=config.nonlinear_settle_s,
                         measure_s=config.nonlinear_measure_s, bisection_steps=config.nonlinear_bisection_steps,
                         ramp=False, continuation=False)


def search_by_hand(vehicle, controller, config: RobustnessConfig) -> tuple[float | None, bool]:
    """The branch down in speed and its bisection of the hunting study's docstring, written again here
    from the simulations: the passive car started in its linear hunting mode at the top speed and
    settled; each speed from the state of the speed above while that one hunts (else from the start);
    bisection between the lowest hunting speed and the one below, from the hunting state. Returns the
    critical speed and whether it is bracketed."""
    car = NonlinearCar(vehicle)
    top, settle, measure = config.nonlinear_to_m_s, config.nonlinear_settle_s, config.nonlinear_measure_s
    start = simulate_nonlinear(NonlinearLoop(car, top), settle, hunting_mode_state(vehicle, car, top),
                               output_dt_s=1e-3, method="RK45").final_state

    def hunts(speed, state):
        loop = NonlinearLoop(car, speed, controller, actuator=DEFAULT_HARDWARE.actuator,
                             force_limit_n=DEFAULT_HARDWARE.implementation.force_limit_n)
        run = simulate_nonlinear_sampled(loop, DEFAULT_HARDWARE.implementation, settle + measure, state)
        return measure_motion(run, speed, measure).hunting, run.final_state

    count = round((config.nonlinear_to_m_s - config.nonlinear_from_m_s) / config.nonlinear_step_m_s)
    speeds = [top - k * config.nonlinear_step_m_s for k in range(count + 1)]
    lowest, below, state, lowest_state = None, None, start, None
    for k, speed in enumerate(speeds):
        hunting, final = hunts(speed, state)
        if hunting:
            lowest, lowest_state = speed, final
            below = speeds[k + 1] if k + 1 < len(speeds) else None
        state = final if hunting else start
    if lowest is None or below is None:
        return lowest, False
    upper, lower, state = lowest, below, lowest_state
    for _ in range(config.nonlinear_bisection_steps):
        middle = 0.5 * (upper + lower)
        hunting, final = hunts(middle, state)
        if hunting:
            upper, state = middle, final
        else:
            lower = middle
    return upper, True


@pytest.fixture(scope="module")
def sweep(default_vehicle):
    return run_robustness(default_vehicle, CONFIG)


def _row(result, sample: int, controller: str) -> dict:
    return next(row for row in result.rows if row["sample"] == sample and row["controller"] == controller)


@pytest.mark.slow
def test_the_passive_cars_critical_speed_is_the_hunting_studys_own(default_vehicle, sweep):
    """Each sample of the sweep run through ``run_hunting`` itself, with the sweep's search settings:
    the same critical speed, bracketed where the study brackets it, and one of them bracketed."""
    samples = load_uncertainty().sample(default_vehicle, CONFIG.samples, CONFIG.seed, CONFIG.method)
    width = CONFIG.nonlinear_step_m_s / 2**CONFIG.nonlinear_bisection_steps
    bracketed = 0
    for index in range(CONFIG.samples):
        row = _row(sweep, index, "passive")
        study = run_hunting(samples.vehicle(default_vehicle, index), hunting_config(CONFIG))
        assert row[NONLINEAR_CRITICAL.key] == study.nonlinear_critical_speed_m_s
        if study.nonlinear_bracket_m_s is not None:
            bracketed += 1
            assert row["nonlinear_critical_status"] == "bracketed"
            low, high = study.nonlinear_bracket_m_s
            assert math.isclose(high - low, width, rel_tol=1e-9)
        else:  # (sample 1, conicity 0.38, still hunts at 160 km/h)
            assert row["nonlinear_critical_status"] == "hunting_at_lowest"
            # the branch's lowest speed, TO - k STEP, is FROM to its rounding
            assert math.isclose(row[NONLINEAR_CRITICAL.key], CONFIG.nonlinear_from_m_s, rel_tol=1e-12)
    assert bracketed >= 1


@pytest.mark.slow
def test_a_controllers_critical_speed_is_the_search_written_again_by_hand(default_vehicle, sweep):
    """The LQG design kept fixed (designed here on the nominal car, as the paper does) on sample 0:
    the row's value is the branch and bisection re-implemented in the test from the simulations."""
    car = load_uncertainty().sample(default_vehicle, CONFIG.samples, CONFIG.seed, CONFIG.method).vehicle(
        default_vehicle, 0)
    lqg = design_controller("lqg@wheelset", default_vehicle, CONFIG.design_speed_m_s, DEFAULT_HARDWARE,
                            design_track_named("paper"))
    expected, bracketed = search_by_hand(car, lqg, CONFIG)
    row = _row(sweep, 0, "lqg@wheelset")
    assert bracketed and row["nonlinear_critical_status"] == "bracketed"
    assert row[NONLINEAR_CRITICAL.key] == expected


@pytest.mark.slow
def test_the_nominal_lqg_car_is_the_hunting_studys_follow_lqg(default_vehicle):
    """The function the rows come from, on the nominal car with the paper's LQG, against
    ``railcar hunting --follow lqg`` (``run_hunting``, which designs that LQG on the car itself)."""
    lqg = design_controller("lqg@wheelset", default_vehicle, CONFIG.design_speed_m_s, DEFAULT_HARDWARE,
                            design_track_named("paper"))
    row = nonlinear_critical_speed(default_vehicle, lqg, CONFIG)
    study = run_hunting(default_vehicle, hunting_config(CONFIG, "lqg@wheelset"))
    assert row[NONLINEAR_CRITICAL.key] == study.nonlinear_critical_speed_m_s
    assert (row["nonlinear_critical_status"] == "bracketed") == (study.nonlinear_bracket_m_s is not None)


# --------------------------------------------------------------------------- where it runs
@pytest.mark.slow
def test_one_worker_two_workers_and_a_dask_cluster_give_the_same_rows(default_vehicle):
    from tests.test_parallel_cluster import local_cluster

    config = RobustnessConfig(samples=4, controllers=CONTROLLERS, design_track="paper", **QUICK, **SEARCH)
    one = run_robustness(default_vehicle, config)
    two = run_robustness(default_vehicle, dataclasses.replace(config, workers=2))
    with local_cluster(2) as cluster:
        dask = run_robustness(default_vehicle, dataclasses.replace(config, scheduler=cluster.scheduler_address))
    assert robustness_csv(one) == robustness_csv(two) == robustness_csv(dask)
    assert one.to_dict() == two.to_dict() == dask.to_dict()
    assert all(row["nonlinear_critical_status"] in ("bracketed", "hunting_at_lowest") for row in one.rows)


# --------------------------------------------------------------------------- resumed
class SweepStoppedError(Exception):
    """Raised by the progress after the first task: a sweep stopped part way."""


@pytest.mark.slow
def test_an_interrupted_sweep_resumed_gives_every_sample_once_and_the_same_summary(default_vehicle, tmp_path):
    config = RobustnessConfig(samples=5, controllers=("passive",), **QUICK, **SEARCH)
    whole = run_robustness(default_vehicle, config, tmp_path / "whole")
    calls = []

    def stop_after_the_first_task(count):
        calls.append(count)
        raise SweepStoppedError

    out = tmp_path / "cut"
    with pytest.raises(SweepStoppedError):
        run_robustness(default_vehicle, config, out, progress=stop_after_the_first_task)
    lines = (out / "samples.jsonl").read_text().splitlines(keepends=True)
    assert len(lines) == 1 + config.chunk_samples  # the header and the first task's samples
    with open(out / "samples.jsonl", "a") as stream:  # and the line a killed run was writing
        stream.write('{"sample": 4, "rows": [{"controller": "pass')
    with pytest.warns(StoredResultWarning, match="cut off"):
        resumed = run_robustness(default_vehicle, config, out, resume=True)
    assert resumed.resumed_samples == config.chunk_samples
    stored = [json.loads(line)["sample"] for line in (out / "samples.jsonl").read_text().splitlines()[1:]]
    assert sorted(stored) == list(range(config.samples))
    assert robustness_csv(resumed) == robustness_csv(whole)
    assert resumed.to_dict()["controllers"] == whole.to_dict()["controllers"]


def test_a_sweep_resumed_with_other_nonlinear_settings_is_refused(default_vehicle, tmp_path):
    linear = RobustnessConfig(samples=1, controllers=("passive",), **QUICK)
    run_robustness(default_vehicle, linear, tmp_path)
    nonlinear = RobustnessConfig(samples=1, controllers=("passive",), **QUICK, **SEARCH)
    other = dataclasses.replace(nonlinear, nonlinear_bisection_steps=3)
    nominal, model = default_vehicle, load_uncertainty()
    prints = {linear.fingerprint(model, nominal), nonlinear.fingerprint(model, nominal),
              other.fingerprint(model, nominal)}
    assert len(prints) == 3
    with pytest.raises(ExperimentError, match="made with other settings"):
        run_robustness(default_vehicle, nonlinear, tmp_path, resume=True)


def test_the_default_sweeps_fingerprint_and_rows_are_what_they_were(default_vehicle):
    """Without ``nonlinear`` the fingerprint is the hash of the settings it hashed before issue 22
    (written out here) and the rows have no nonlinear figure."""
    config = RobustnessConfig(samples=3, controllers=("passive",), **QUICK)
    model = load_uncertainty()
    before = {"samples": 3, "seed": 0, "method": "latin-hypercube", "controllers": ["passive"],
              "speeds_m_s": list(config.speeds_m_s), "design_speed_m_s": config.design_speed_m_s,
              "hardware": config.hardware.to_dict(), "sampled": True, "eps_margin": False, "covariance": False,
              "ride_track": None, "design_track": "erri-low", "robust_cars": 0, "uncertainty": model.to_dict(),
              "vehicle": default_vehicle.as_dict()}
    digest = hashlib.sha256(json.dumps(before, sort_keys=True, default=str).encode()).hexdigest()[:16]
    assert config.fingerprint(model, default_vehicle) == digest
    result = run_robustness(default_vehicle, config)
    assert not any(key.startswith("nonlinear") for row in result.rows for key in row)
    assert not any("nonlinear" in key for key in result.summary("passive"))


# --------------------------------------------------------------------------- the summary
def _percentile_by_hand(ordered: list[float], p: float) -> float:
    """The linear-interpolation percentile of a sorted list (numpy's default, written out)."""
    position = (len(ordered) - 1) * p / 100
    low = math.floor(position)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (position - low)


def test_the_summary_counts_the_cars_outside_the_range_and_below_the_design_speed():
    """Twenty rows by hand: 2 still hunting at the lowest speed, 14 bracketed, 3 hunting nowhere, 1
    failed; p5 then falls among the lowest, p95 among those hunting nowhere, p50 is a speed."""
    config = RobustnessConfig(samples=20, controllers=("passive",), **QUICK, **SEARCH)
    bracketed = [kmh_to_m_s(v) for v in (170, 190, 210, 230, 250, 270, 290, 299, 301, 320, 340, 360, 380, 395)]
    statuses = ["hunting_at_lowest"] * 2 + ["bracketed"] * 14 + ["no_hunting"] * 3 + ["failed"]
    values = [config.nonlinear_from_m_s] * 2 + bracketed + [None] * 4
    rows = [{"sample": k, "controller": "passive", "speed_km_h": 300.0, "stable": False, "max_real_eigenvalue_per_s":
             1.0, "nonlinear_critical_status": status, NONLINEAR_CRITICAL.key: value}
            for k, (status, value) in enumerate(zip(statuses, values, strict=True))]
    summary = RowTally(config, iter(rows)).summary("passive", 300.0)
    assert summary["nonlinear_critical_status_counts"] == {"bracketed": 14, "hunting_at_lowest": 2,
                                                           "no_hunting": 3, "failed": 1}
    ordered = [-math.inf] * 2 + sorted(bracketed) + [math.inf] * 3  # 19 cars judged
    assert (len(ordered) - 1) * 5 / 100 < 1 and (len(ordered) - 1) * 95 / 100 > len(ordered) - 4
    percentiles = summary[NONLINEAR_CRITICAL.percentiles]
    assert percentiles["p5"] is None and percentiles["p95"] is None
    assert summary["nonlinear_percentiles_outside_range"] == {"p5": "below", "p95": "above"}
    assert percentiles["p50"] == pytest.approx(_percentile_by_hand(ordered, 50), rel=1e-12)
    assert percentiles["p50"] == pytest.approx(kmh_to_m_s(299.0))  # the 10th of 19: the 8th bracketed
    below = 2 + sum(v < kmh_to_m_s(300.0) for v in bracketed)  # the lowest two and 8 bracketed below 300 km/h
    assert summary["fraction_nonlinear_hunting_below_design_speed"] == pytest.approx(below / 19)
    assert below == 10


def test_the_time_estimate_counts_the_nonlinear_search():
    from railcar.cli.robustness import NONLINEAR_SECONDS_PER_SIMULATED_S, sample_seconds

    linear = RobustnessConfig(samples=1, controllers=CONTROLLERS)
    nonlinear = RobustnessConfig(samples=1, controllers=CONTROLLERS, nonlinear=True)
    # the default search: 100 to 500 km/h by 20 (21 speeds) and 5 bisections, 8 s each, after a 6 s start
    simulated = 6.0 + (21 + 5) * 8.0
    rates = NONLINEAR_SECONDS_PER_SIMULATED_S
    assert sample_seconds(nonlinear) - sample_seconds(linear) == pytest.approx(
        simulated * (rates["passive"] + rates["sampled"]))
    continuous = RobustnessConfig(samples=1, controllers=CONTROLLERS, nonlinear=True, sampled=False)
    assert sample_seconds(continuous) - sample_seconds(RobustnessConfig(samples=1, controllers=CONTROLLERS,
                                                                        sampled=False)) == pytest.approx(
        simulated * (rates["passive"] + rates["continuous"]))


@pytest.mark.parametrize(("settings", "fragment"), [
    ({"nonlinear_from_m_s": kmh_to_m_s(100.0), "nonlinear_to_m_s": kmh_to_m_s(250.0)}, "must hold the design speed"),
    ({"nonlinear_from_m_s": kmh_to_m_s(300.0)}, "must hold the design speed"),
    ({"nonlinear_to_m_s": kmh_to_m_s(90.0)}, "must be above the lowest"),
    ({"nonlinear_bisection_steps": -1}, "nonlinear bisection steps"),
    ({"nonlinear_step_m_s": 0.0}, "step_m_s"),
    ({"nonlinear_settle_s": -1.0}, "settle_s"),
])
def test_a_search_that_cannot_work_is_refused_before_the_sweep(settings, fragment):
    with pytest.raises(ExperimentError, match=fragment):
        RobustnessConfig(samples=1, controllers=("passive",), nonlinear=True, **settings)
