"""``railcar robustness --nonlinear`` on the command line (issue 22, item 3): its options refused in
one line when they cannot work, and a short sweep's table and JSON holding each car's nonlinear
critical speed."""

from __future__ import annotations

import json

import pytest

from railcar.cli import main
from railcar.studies.robustness import NONLINEAR_CRITICAL
from tests.cli.refusals import refused

TINY = ["--samples", "2", "--controllers", "passive", "--no-worst-case", "--no-speed-search"]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize(("options", "fragments"), [
    (["--nonlinear-speeds", "100:500:20"], ("--nonlinear-speeds does not apply without --nonlinear",)),
    (["--nonlinear-bisection", "3"], ("--nonlinear-bisection does not apply without --nonlinear",)),
    (["--nonlinear", "--nonlinear-speeds", "400:200:20"], ("--nonlinear-speeds 400:200:20", "TO must be above")),
    (["--nonlinear", "--nonlinear-speeds", "100-500"], ("--nonlinear-speeds must be FROM:TO:STEP", "'100-500'")),
    (["--nonlinear", "--nonlinear-speeds", "100:500:0"], ("--nonlinear-speeds", "positive")),
    (["--nonlinear", "--nonlinear-speeds", "100:500:1e-6"], ("--nonlinear-speeds 100:500:1e-6 gives",)),
    (["--nonlinear", "--nonlinear-speeds", "100:250:10"], ("must hold the design speed 300 km/h",)),
    (["--nonlinear", "--nonlinear-speeds", "300:400:10"], ("must hold the design speed 300 km/h",)),
    (["--nonlinear", "--nonlinear-bisection", "-1"], ("--nonlinear-bisection", "got -1")),
])
def test_a_nonlinear_search_that_cannot_work_is_refused_in_one_line(workdir, capsys, options, fragments):
    refused(capsys, workdir, ["robustness", *TINY, *options], *fragments)


@pytest.mark.slow
def test_resuming_a_linear_sweep_with_nonlinear_is_refused(workdir, capsys):
    assert main(["robustness", *TINY, "--quiet", "--out", "sweep"]) == 0
    capsys.readouterr()
    refused(capsys, workdir, ["robustness", *TINY, "--nonlinear", "--out", "sweep", "--resume"],
            "made with other settings")


@pytest.mark.slow
def test_a_short_nonlinear_sweep_reports_each_cars_critical_speed(workdir, capsys):
    argv = ["robustness", *TINY, "--nonlinear", "--nonlinear-speeds", "200:400:100", "--nonlinear-bisection", "1",
            "--quiet"]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    passive = data["controllers"][0]
    counts = passive["nonlinear_critical_status_counts"]
    assert sum(counts.values()) == 2
    assert set(passive[NONLINEAR_CRITICAL.percentiles]) == {"p5", "p50", "p95"}
    assert 0.0 <= passive["fraction_nonlinear_hunting_below_design_speed"] <= 1.0
    assert main([*argv, "--out", "sweep"]) == 0
    text = capsys.readouterr().out
    assert "nonlinear critical speed [km/h] (searched from 400 down to 200, to 50 km/h)" in text
    header = (workdir / "sweep" / "robustness.csv").read_text().splitlines()[0].split(",")
    assert NONLINEAR_CRITICAL.key in header and "nonlinear_critical_status" in header
    assert "Nonlinear critical speed" in (workdir / "sweep" / "robustness.md").read_text()
