"""On a cluster (issue 20): the usable cores counted, a scheduler without workers and a cluster that
loses its workers each one clear :class:`~railcar.errors.ParallelError`, finished results released
(a lost worker costs only the tasks it was running), every stage of a sweep on the workers, and a
sweep whose workers are killed one by one resumed on a new cluster to the uninterrupted table.

Workers are lost as a machine is: the worker process killed (SIGKILL) and its nanny told not to
start another in its place."""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest

from railcar.cli import main
from railcar.errors import ParallelError
from railcar.parallel import check_workers, run_tasks


def local_cluster(workers: int):
    from dask.distributed import LocalCluster

    return LocalCluster(n_workers=workers, processes=True, threads_per_worker=1, host="127.0.0.1",
                        dashboard_address="127.0.0.1:0")


def lose_worker(cluster, name) -> None:
    """Kill worker ``name``'s process and keep its nanny from starting another (a machine lost)."""
    from distributed.core import Status

    nanny = cluster.workers[name]
    nanny.status = Status.closing_gracefully  # on the process's exit the nanny closes instead of restarting
    os.kill(nanny.process.process.pid, signal.SIGKILL)


def logged(folder: str, task: int) -> int:
    """A task that leaves one file per execution in ``folder`` (``task-pid-time``), then takes 0.15 s."""
    Path(folder, f"{task}-{os.getpid()}-{time.monotonic_ns()}").touch()
    time.sleep(0.15)
    return 10 * task


def executions(folder: Path, task: int) -> int:
    return sum(1 for path in folder.iterdir() if path.name.split("-")[0] == str(task))


# --------------------------------------------------------------------------- the cores
def test_the_worker_limit_counts_the_cores_this_process_may_use(monkeypatch):
    """A container limited to one core of a 64-core machine: at most 4 workers, and the error says 1 CPU."""
    monkeypatch.setattr(os, "cpu_count", lambda: 64)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {3}, raising=False)
    assert check_workers(4) == 4
    with pytest.raises(ParallelError, match=r"workers 5 is more than 4 x the 1 CPU this process may use"):
        check_workers(5)
    monkeypatch.delattr(os, "sched_getaffinity", raising=False)  # where the affinity is unknown: every core
    assert check_workers(5) == 5


# --------------------------------------------------------------------------- no workers, lost workers
@pytest.mark.slow
def test_a_scheduler_without_workers_is_said_plainly(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr("railcar.parallel.WORKER_WAIT_S", 1.0, raising=False)
    with local_cluster(0) as cluster:
        address = cluster.scheduler_address
        with pytest.raises(ParallelError, match=f"the Dask scheduler at '{address}' has no workers"):
            list(run_tasks(logged, str(tmp_path), [1, 2], scheduler=address))
        status = main(["robustness", "--samples", "2", "--controllers", "passive", "--no-worst-case",
                       "--no-speed-search", "--quiet", "--scheduler", address])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith("railcar:")]
    assert status == 2 and len(lines) == 1, err
    assert "has no workers" in lines[0] and "cannot write or read" not in err and "Traceback" not in err


@pytest.mark.slow
def test_losing_the_last_worker_is_one_parallel_error_counting_the_finished_tasks(monkeypatch, tmp_path):
    monkeypatch.setattr("railcar.parallel.WORKER_WAIT_S", 1.0, raising=False)
    got = []
    with local_cluster(1) as cluster, pytest.raises(ParallelError) as caught:
        for position, result in run_tasks(logged, str(tmp_path), list(range(20)),
                                          scheduler=cluster.scheduler_address):
            got.append((position, result))
            if len(got) == 3:
                lose_worker(cluster, next(iter(cluster.workers)))
    message = str(caught.value)
    assert "lost its workers" in message and "\n" not in message
    assert f"{len(got)} of 20 tasks finished" in message
    assert all(result == 10 * position for position, result in got)


@pytest.mark.slow
def test_a_lost_worker_costs_only_the_tasks_it_was_running(tmp_path):
    """Results already taken are released at once: none is computed again when a worker is lost, and
    every task's result still comes exactly once."""
    got, before = [], set()
    with local_cluster(2) as cluster:
        for position, result in run_tasks(logged, str(tmp_path), list(range(30)),
                                          scheduler=cluster.scheduler_address):
            got.append((position, result))
            if len(got) == 8:
                before = {p for p, _ in got}
                lose_worker(cluster, next(iter(cluster.workers)))
    assert sorted(p for p, _ in got) == list(range(30))
    assert all(result == 10 * position for position, result in got)
    assert {task: executions(tmp_path, task) for task in sorted(before)} == dict.fromkeys(sorted(before), 1)


# --------------------------------------------------------------------------- every stage on the workers
@pytest.mark.slow
def test_designs_worst_case_and_critical_speeds_run_on_the_workers_with_the_serial_results(default_vehicle,
                                                                                          monkeypatch):
    """Serial, on 2 processes and on a Dask cluster: the same JSON summary. On workers the client
    designs nothing and searches nothing: its own functions for those stages fail if called."""
    from railcar.output.tables import json_text
    from railcar.studies.robustness import RobustnessConfig, run_robustness

    config = RobustnessConfig(samples=6, controllers=("passive", "skyhook@wheelset"), corners=4)
    serial = json_text(run_robustness(default_vehicle, config).to_dict())

    def in_the_client(*args, **kwargs):
        raise AssertionError("run in the client")

    for name in ("design_controller", "_worst_case", "closed_loop_critical_speed", "critical_speed", "stability_map"):
        monkeypatch.setattr(f"railcar.studies.robustness.{name}", in_the_client)
    pooled = json_text(run_robustness(default_vehicle, RobustnessConfig(**{**config.__dict__, "workers": 2})).to_dict())
    with local_cluster(2) as cluster:
        on_dask = json_text(run_robustness(default_vehicle, RobustnessConfig(
            **{**config.__dict__, "scheduler": cluster.scheduler_address})).to_dict())
    assert serial == pooled == on_dask
    data = json.loads(serial)
    assert all(entry["worst_case"] and entry["critical_speed"] for entry in data["controllers"])


# --------------------------------------------------------------------------- the demonstration
SWEEP = ["robustness", "--samples", "60", "--controllers", "passive,sliding-manifold@wheelset", "--no-worst-case",
         "--no-speed-search", "--quiet"]


def _lines(path: Path) -> int:
    try:
        return path.read_text().count("\n")
    except FileNotFoundError:
        return 0


@pytest.mark.slow
def test_a_sweep_whose_workers_are_all_killed_stops_with_one_line_and_resumes_on_a_new_cluster(
        tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("railcar.parallel.WORKER_WAIT_S", 2.0, raising=False)
    killed, fresh = tmp_path / "killed", tmp_path / "fresh"
    store = killed / "samples.jsonl"
    lost = []

    def kill_one_by_one(cluster) -> None:
        deadline = time.monotonic() + 120
        while _lines(store) < 2 and time.monotonic() < deadline:  # the first samples are in
            time.sleep(0.01)
        for name in list(cluster.workers):
            lose_worker(cluster, name)
            lost.append(name)
            time.sleep(0.3)

    with local_cluster(3) as cluster:
        killer = threading.Thread(target=kill_one_by_one, args=(cluster,), daemon=True)
        killer.start()
        status = main([*SWEEP, "--scheduler", cluster.scheduler_address, "--out", str(killed)])
        killer.join(timeout=60)
    captured = capsys.readouterr()
    lines = [line for line in captured.err.splitlines() if line.startswith("railcar:")]
    assert status == 2 and len(lost) == 3, captured.err
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    finished = _lines(store) - 1
    assert 0 < finished < 60
    assert "lost its workers" in lines[0] and f"{finished} finished samples are kept" in lines[0], lines[0]
    assert "--resume" in lines[0]

    with local_cluster(2) as cluster:
        assert main([*SWEEP, "--scheduler", cluster.scheduler_address, "--out", str(killed), "--resume",
                     "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["resumed_samples"] == finished
    samples = [json.loads(line)["sample"] for line in store.read_text().splitlines()[1:]]
    assert sorted(samples) == list(range(60))  # every sample exactly once
    assert main([*SWEEP, "--out", str(fresh)]) == 0
    capsys.readouterr()
    assert (killed / "robustness.csv").read_text() == (fresh / "robustness.csv").read_text()
