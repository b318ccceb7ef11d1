"""Robustness sweeps: values against python-control, the same table everywhere it runs, and a killed
sweep that resumes without repeating or losing a sample."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import control
import numpy as np
import pytest
import scipy.linalg

from railcar.cli import main
from railcar.dynamics import build_plant, critical_speed
from railcar.errors import ExperimentError, ParallelError
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.output.robustness import robustness_csv
from railcar.studies import design_controller
from railcar.studies.ride import design_track_named
from railcar.studies.robustness import RobustnessConfig, closed_loop_critical_speed, evaluate_vehicle, run_robustness
from railcar.units import kmh_to_m_s
from railcar.vehicle import load_uncertainty

SPEED = 300 / 3.6
QUICK = {"worst_case": False, "critical_speeds": False, "stability_map": False}


@pytest.fixture(scope="module")
def small(default_vehicle):
    config = RobustnessConfig(samples=12, controllers=("passive", "colocated", "lqg"), corners=8, **{
        "critical_speeds": False, "stability_map": False})
    return run_robustness(default_vehicle, config)


@pytest.mark.slow
def test_rows_agree_with_python_control(small, default_vehicle):
    """Sample 5's LQG loop closed here (u = K y) on python-control's systems: its poles and its
    Lyapunov covariance (control.lyap) give the row's max real part and H2 figures."""
    model = load_uncertainty()
    samples = model.sample(default_vehicle, 12, seed=0)
    vehicle = samples.vehicle(default_vehicle, 5)
    plant = build_plant(vehicle, SPEED, "wheelset", DEFAULT_HARDWARE.actuator)
    # designed as the sweep designs it: for its design track (erri-low by default)
    lqg = design_controller("lqg", default_vehicle, SPEED, DEFAULT_HARDWARE,
                            design_track_named(small.config.design_track))
    names = list(plant.performance_names)
    rows = [names.index(f"y_{w}") for w in "1234"] + [names.index(f"f_{w}") for w in "1234"]
    G = control.ss(plant.A, np.hstack([plant.B, plant.B_disturbance]), np.vstack([plant.C, plant.C_performance[rows]]),
                   0)
    K = control.ss(lqg.realization.A, lqg.realization.B, lqg.realization.C, lqg.realization.D)
    # close u = K y on python-control's matrices: x' = A x + B_u (K y) + B_d d
    A, B, C = G.A, G.B, G.C
    n, nc = A.shape[0], K.A.shape[0]
    Ay = C[:4]
    closed = np.block([[A + B[:, :4] @ K.D @ Ay, B[:, :4] @ K.C], [K.B @ Ay, K.A]])
    B_d = np.vstack([B[:, 4:], np.zeros((nc, 4))])
    row = next(r for r in small.rows if r["sample"] == 5 and r["controller"] == "lqg@wheelset")
    assert row["max_real_eigenvalue_per_s"] == pytest.approx(float(np.max(control.ss(closed, B_d, np.eye(n + nc), 0)
                                                                           .poles().real)), rel=1e-9)
    # python-control's Lyapunov solver (slycot sb03md) on the loop balanced by a diagonal similarity:
    # unbalanced, the SI-scaled loop gives residuals of order one and a 2e-5 error in the rms.
    _, (scale, _) = scipy.linalg.matrix_balance(closed, permute=False, separate=True)
    closed_b, B_b = closed * scale[None, :] / scale[:, None], B_d / scale[:, None]
    P = control.lyap(closed_b, B_b @ B_b.T) * np.outer(scale, scale)
    out = np.hstack([C[4:], np.zeros((8, nc))])
    variances = np.einsum("ij,jk,ik->i", out, P, out)
    assert row["h2_wheelset_rms_m"] == pytest.approx(np.sqrt(variances[:4].max()), rel=1e-7)
    assert row["h2_force_rms_n"] == pytest.approx(np.sqrt(variances[4:].max()), rel=1e-7)
    passive = next(r for r in small.rows if r["sample"] == 5 and r["controller"] == "passive")
    bare = build_plant(vehicle, SPEED, "wheelset")
    assert passive["max_real_eigenvalue_per_s"] == pytest.approx(float(np.max(np.linalg.eigvals(bare.A).real)),
                                                                 rel=1e-9)
    assert passive["param_gamma"] == pytest.approx(vehicle.gamma)


@pytest.mark.slow
def test_summary_is_what_the_table_says(small):
    data = small.to_dict()
    for summary in data["controllers"]:
        rows = [r for r in small.rows if r["controller"] == summary["controller"]]
        assert summary["fraction_stable"] == pytest.approx(np.mean([r["stable"] for r in rows]))
        assert summary["worst_max_real_eigenvalue"] == max(r["max_real_eigenvalue_per_s"] for r in rows)
        h2 = sorted(r["h2_wheelset_rms_m"] for r in rows if r["stable"])
        if h2:  # (the passive car may be stable on none of the 12)
            assert summary["h2_wheelset_rms_m_percentiles"]["p50"] == pytest.approx(float(np.median(h2)), rel=1e-12)
        else:
            assert "h2_wheelset_rms_m_percentiles" not in summary
    colocated = next(s for s in data["controllers"] if s["controller"] == "sliding-manifold@wheelset")
    scans = [r for r in small.rows if r["controller"] == "sliding-manifold@wheelset"]
    assert sum(colocated["eps_scan_status_counts"].values()) == len(scans)
    assert colocated["eps_scan_status_counts"].get("boundary", 0) == sum(r["eps_0_s"] is not None for r in scans)
    margins = [r["eps_margin"] for r in scans if r["eps_0_s"] is not None]
    assert colocated["eps_margin_percentiles"]["p5"] == pytest.approx(float(np.percentile(margins, 5)), rel=1e-12)
    assert data["samples"] == 12 and data["seed"] == 0


@pytest.mark.slow
def test_the_worst_case_search_is_at_least_the_worst_sample_and_is_what_it_says(small, default_vehicle):
    for name in ("passive", "sliding-manifold@wheelset", "lqg@wheelset"):
        found = small.worst_case[name]
        sampled_worst = max(r["max_real_eigenvalue_per_s"] for r in small.rows if r["controller"] == name)
        assert found["max_real_eigenvalue_per_s"] >= sampled_worst - 1e-12
    worst = small.worst_case["passive"]
    vehicle = default_vehicle.replace(**worst["parameters"])
    assert 0.05 - 1e-12 <= vehicle.gamma <= 0.4 + 1e-12
    assert float(np.max(np.linalg.eigvals(build_plant(vehicle, SPEED, "wheelset").A).real)) == pytest.approx(
        worst["max_real_eigenvalue_per_s"], rel=1e-9)


@pytest.mark.slow
def test_closed_loop_critical_speed_flips_stability_where_it_says(default_vehicle):
    skyhook = design_controller("skyhook", default_vehicle, SPEED, DEFAULT_HARDWARE)
    found = closed_loop_critical_speed("skyhook", default_vehicle, DEFAULT_HARDWARE, skyhook)["critical_speed_km_h"]
    assert 320 < found < 500  # the skyhook damper raises the hunting speed above the passive 315 km/h
    for offset, stable in ((-1.0, True), (1.0, False)):
        plant = build_plant(default_vehicle, kmh_to_m_s(found + offset), "wheelset", DEFAULT_HARDWARE.actuator)
        assert skyhook.closed_loop(plant).stable is stable
    passive = run_robustness(default_vehicle, RobustnessConfig(samples=1, controllers=("passive",), worst_case=False,
                                                               stability_map=False))
    assert passive.critical_speeds["passive"]["critical_speed_km_h"] == pytest.approx(
        critical_speed(default_vehicle).speed_m_s * 3.6)


@pytest.mark.slow
def test_the_same_seed_gives_the_same_table_here_on_processes_and_on_dask(default_vehicle):
    from dask.distributed import LocalCluster

    config = RobustnessConfig(samples=30, controllers=("passive", "non-colocated", "lqg"), **QUICK)
    serial = robustness_csv(run_robustness(default_vehicle, config))
    pooled = robustness_csv(run_robustness(default_vehicle, RobustnessConfig(**{**config.__dict__, "workers": 2})))
    # the dashboard on a free loopback port: the default 8787 may be another cluster's
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster:
        on_dask = robustness_csv(run_robustness(default_vehicle, RobustnessConfig(
            **{**config.__dict__, "scheduler": cluster.scheduler_address})))
    assert serial == pooled == on_dask
    assert serial.count("\n") == 1 + 30 * 3


@pytest.mark.slow
def test_a_killed_sweep_resumes_without_repeating_or_losing_a_sample(tmp_path, capsys):
    arguments = ["robustness", "--samples", "150", "--controllers", "passive,colocated", "--no-worst-case",
                 "--no-speed-search", "--quiet"]
    killed, fresh = tmp_path / "killed", tmp_path / "fresh"
    process = subprocess.Popen([sys.executable, "-m", "railcar.cli", *arguments, "--out", str(killed)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    store = killed / "samples.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if store.exists() and store.read_text().count("\n") >= 31:  # the header and 30 samples
            break
        assert process.poll() is None, "the sweep ended before it could be killed"
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    before = store.read_text()
    finished = before.count("\n") - 1
    assert 30 <= finished < 150
    with open(store, "a") as stream:  # as if the kill came in the middle of a line
        stream.write('{"sample": 999, "rows": [{"contr')
    assert main([*arguments, "--out", str(killed), "--resume", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["resumed_samples"] == finished  # nothing finished was done again
    after = store.read_text()
    assert after.startswith(before)  # what had finished is kept as it was, the broken line dropped
    indices = [json.loads(line)["sample"] for line in after.splitlines()[1:]]
    assert sorted(indices) == list(range(150))  # nothing lost, nothing twice
    assert main([*arguments, "--out", str(fresh)]) == 0
    capsys.readouterr()
    assert (killed / "robustness.csv").read_text() == (fresh / "robustness.csv").read_text()


def test_a_sweep_folder_is_not_overwritten_or_mixed(tmp_path, capsys, default_vehicle):
    out = tmp_path / "sweep"
    config = RobustnessConfig(samples=2, controllers=("passive",), **QUICK)
    run_robustness(default_vehicle, config, out)
    with pytest.raises(ExperimentError, match="already holds a sweep"):
        run_robustness(default_vehicle, config, out)
    with pytest.raises(ExperimentError, match="other settings"):
        run_robustness(default_vehicle, RobustnessConfig(samples=3, controllers=("passive",), **QUICK), out,
                       resume=True)
    assert main(["robustness", "--resume", "--samples", "2"]) == 2
    assert "--resume needs --out" in capsys.readouterr().err


@pytest.mark.slow
def test_an_unreachable_scheduler_is_one_clear_error(default_vehicle):
    pytest.importorskip("dask.distributed")
    config = RobustnessConfig(samples=2, controllers=("passive",), scheduler="tcp://127.0.0.1:9", **QUICK)
    with pytest.raises(ParallelError, match="cannot reach the Dask scheduler"):
        run_robustness(default_vehicle, config)


@pytest.mark.slow
def test_cli_json_has_what_the_issue_asks(capsys):
    assert main(["robustness", "--samples", "8", "--controllers", "passive,colocated", "--corners", "4",
                 "--no-speed-search", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["samples"] == 8 and data["seed"] == 0
    entries = {entry["controller"]: entry for entry in data["controllers"]}
    for entry in entries.values():
        for key in ("fraction_stable", "worst_max_real_eigenvalue", "worst_case", "critical_speed"):
            assert key in entry, key
    colocated = entries["sliding-manifold@wheelset"]["h2_wheelset_rms_m_percentiles"]  # H2 figures of the stable loops
    assert colocated["p5"] <= colocated["p50"] <= colocated["p95"]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["non-colocated", "sliding-manifold-constrained"])
def test_eps_scan_of_the_nominal_vehicle_is_the_designs_own(name, default_vehicle):
    """On the nominal vehicle the row's eps scan runs on the plant the design was made for (the
    constrained design's includes the actuators), so it finds the design's own eps_0 and status."""
    controller = design_controller(name, default_vehicle, SPEED, DEFAULT_HARDWARE)
    config = RobustnessConfig(samples=1, controllers=(name,), worst_case=False, critical_speeds=False,
                              stability_map=False)
    row = evaluate_vehicle(default_vehicle, {name: controller}, config)[0]
    assert row["eps_scan_status"] == controller.eps_scan.status
    assert row["eps_0_s"] == controller.eps_scan.eps_0


def test_every_ending_of_the_critical_speed_search_is_said_in_words():
    """The table, the command's summary and the figure read the same entries; none of the ways a
    search ends (a speed, stable to the ceiling, unstable from the start, a failed design) is
    mistaken for another."""
    from railcar.output.robustness import critical_speed_text

    assert critical_speed_text({"critical_speed_km_h": 315.19}) == "315.2"
    assert critical_speed_text({"critical_speed_km_h": None, "stable_up_to_km_h": 540.0}) == "none up to 540"
    assert critical_speed_text({"critical_speed_km_h": None, "unstable_at_km_h": 50.0}) == "unstable at 50"
    assert critical_speed_text({"critical_speed_km_h": None, "design_fails_at_km_h": 422.4}) == "design fails at 422.4"
    assert critical_speed_text(None) == "-"
