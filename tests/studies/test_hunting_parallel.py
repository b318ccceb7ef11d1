"""The hunting study spread over processes and a Dask cluster gives the numbers of one process: its
independent runs (the two continuations, each compared controller, the ramp) are tasks of
railcar.parallel, each computed the same wherever it runs, assembled in the order of the study."""

from __future__ import annotations

import json

import pytest

from railcar.studies.hunting import HuntingConfig, _study_tasks, hunting_steps, run_hunting
from railcar.units import kmh_to_m_s
from railcar.vehicle import VehicleParameters

#: A short study with every kind of task: two continuations (three orbits each), two compared cases at
#: one test speed, the ramp (fast), a sampled controller's runs.
SHORT = dict(from_m_s=kmh_to_m_s(230.0), to_m_s=kmh_to_m_s(300.0), step_m_s=kmh_to_m_s(35.0), settle_s=3.0,
             measure_s=1.0, bisection_steps=1, ramp_deceleration_m_s2=5.0, continuation_orbits=3,
             compared=("passive", "lqg"), test_speeds_m_s=(kmh_to_m_s(300.0),))


@pytest.mark.slow
def test_one_worker_two_workers_and_dask_give_the_same_study():
    from dask.distributed import LocalCluster

    vehicle = VehicleParameters.default()
    steps: list[int] = []
    serial = run_hunting(vehicle, HuntingConfig(**SHORT), progress=steps.append).to_dict()
    assert sum(steps) == hunting_steps(HuntingConfig(**SHORT))  # every task's steps reported once
    pooled = run_hunting(vehicle, HuntingConfig(**SHORT, workers=2)).to_dict()
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster:
        on_dask = run_hunting(vehicle, HuntingConfig(**SHORT, scheduler=cluster.scheduler_address)).to_dict()
    text = json.dumps(serial, sort_keys=True, default=str)
    assert text == json.dumps(pooled, sort_keys=True, default=str) == json.dumps(on_dask, sort_keys=True, default=str)
    assert len(serial["periodic_orbits"]) > 2 and len(serial["controllers_on_the_nonlinear_car"]) == 2
    assert serial["ramp_stop_speed_m_s"] is None or serial["ramp_stop_speed_m_s"] > 0.0


def test_the_tasks_are_the_studys_independent_runs_longest_first():
    tasks = _study_tasks(HuntingConfig(**SHORT))
    assert tasks == [("continuation", "from the stable cycle"), ("continuation", "from the Hopf point"),
                     ("compare", "passive"), ("compare", "lqg@wheelset"), ("ramp", "")]
    assert _study_tasks(HuntingConfig(**SHORT, controller="lqg", continuation=True, ramp=False)) == [
        ("compare", "passive"), ("compare", "lqg@wheelset")]  # no continuation of a controlled car


def test_workers_and_scheduler_are_checked_and_not_part_of_the_results():
    from railcar.errors import ParallelError

    with pytest.raises(ParallelError, match="workers"):
        HuntingConfig(workers=0)
    with pytest.raises(ParallelError, match="not the address of a Dask scheduler"):
        HuntingConfig(scheduler="nowhere")
    assert HuntingConfig(workers=2).to_dict() == HuntingConfig().to_dict()
