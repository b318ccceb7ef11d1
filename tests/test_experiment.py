"""The paper's experiment: the reproduction's results, its files, and all-or-nothing output."""

from __future__ import annotations

import json

import numpy as np
import pytest

from railcar.cli import main
from railcar.experiment import ExperimentConfig, run_paper_experiment, summary
from railcar.report import FIGURES, write_reproduction


@pytest.fixture(scope="module")
def experiment(default_vehicle):
    return run_paper_experiment(default_vehicle)


def test_open_loop_is_scaled_to_5_mm(experiment):
    assert experiment.metrics["open_loop"]["front_wheelset_peak_displacement_m"] == pytest.approx(5e-3, rel=1e-9)
    # The disturbance is a force on the front wheelset, delayed exactly to the others.
    assert experiment.disturbance.shape == (len(experiment.time), 4)


def test_closed_loops_stable_and_far_below_open_loop(experiment):
    open_loop = experiment.metrics["open_loop"]
    for run in ("colocated", "non_colocated"):
        assert experiment.controllers[run].closed_loop_stable
        metrics = experiment.metrics[run]
        assert metrics["front_wheelset_peak_displacement_m"] < 0.2 * open_loop["front_wheelset_peak_displacement_m"]
        assert metrics["car_peak_lateral_acceleration_m_s2"] < 0.2 * open_loop["car_peak_lateral_acceleration_m_s2"]
        # The force cancels the matched disturbance: u close to -d.
        assert metrics["wheelset_1_correlation_u_minus_d"] > 0.9


def test_colocated_better_than_non_colocated_as_the_paper_reports(experiment):
    colocated, non_colocated = experiment.metrics["colocated"], experiment.metrics["non_colocated"]
    for key in ("front_wheelset_peak_displacement_m", "car_peak_lateral_acceleration_m_s2",
                "car_peak_yaw_acceleration_rad_s2", "car_peak_roll_acceleration_rad_s2"):
        assert colocated[key] < non_colocated[key], key


def test_summary_has_the_documented_keys(experiment):
    data = summary(experiment)
    assert data["speed_m_s"] == pytest.approx(300 / 3.6) and data["seed"] == 0
    for run in ("open_loop", "colocated", "non_colocated"):
        for key in ("front_wheelset_peak_displacement_m", "car_peak_lateral_acceleration_m_s2",
                    "car_rms_lateral_acceleration_m_s2", "peak_control_force_n", "closed_loop_max_real_eigenvalue"):
            assert key in data[run]
    assert data["open_loop"]["peak_control_force_n"] is None
    assert data["colocated"]["eps"] > 0 and data["non_colocated"]["eps"] > 0
    json.dumps(data)  # serialisable


def test_seed_changes_the_disturbance_and_is_reproducible(default_vehicle):
    config = ExperimentConfig(seed=3, duration=2.0)
    first, second = run_paper_experiment(default_vehicle, config), run_paper_experiment(default_vehicle, config)
    assert np.array_equal(first.disturbance, second.disturbance)
    other = run_paper_experiment(default_vehicle, ExperimentConfig(seed=4, duration=2.0))
    assert not np.array_equal(first.disturbance, other.disturbance)


def test_reproduce_writes_complete_files(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["reproduce", "--out", str(out), "--duration", "3"]) == 0
    names = sorted(path.name for path in out.iterdir())
    assert names == sorted([f[0] for f in FIGURES] + ["report.md", "summary.json", "timeseries.csv"])
    for figure in FIGURES:
        assert (out / figure[0]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text()
    for section in ("## The paper's claims", "## Metrics", "## Design data", "figure3.png", "condition (10)"):
        assert section in report
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time_s" and "colocated.u_1" in header and "open_loop.y_1" in header
    assert len((out / "timeseries.csv").read_text().splitlines()) == 3001 + 1
    assert json.loads((out / "summary.json").read_text())["open_loop"]["front_wheelset_peak_displacement_m"] > 0
    assert "wrote 8 files" in capsys.readouterr().out


def test_a_failed_reproduction_leaves_the_destination_untouched(tmp_path, default_vehicle, monkeypatch):
    result = run_paper_experiment(default_vehicle, ExperimentConfig(duration=1.0))
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("old")
    calls = []

    def failing_save(figure, path):
        calls.append(path)
        if len(calls) == 3:
            raise OSError("disk full")
        figure.savefig(path)

    monkeypatch.setattr("railcar.report.save_figure", failing_save)
    with pytest.raises(OSError):
        write_reproduction(result, out)
    assert [p.name for p in out.iterdir()] == ["summary.json"]
    assert (out / "summary.json").read_text() == "old"


def test_reproduce_rejects_bad_requests(capsys):
    assert main(["reproduce", "--speed", "-5"]) == 2
    assert "--speed" in capsys.readouterr().err
    assert main(["reproduce", "--speed", "400", "--out", "/nonexistent-dir-for-railcar/x"]) == 2
    assert "unstable" in capsys.readouterr().err
