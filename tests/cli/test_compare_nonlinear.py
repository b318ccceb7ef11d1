"""``railcar compare --nonlinear-duration --no-nonlinear`` (issue 21, item 6): the rides on the
nonlinear car in the text, comparison.md and comparison.json; skipped with ``--no-nonlinear``; a case
whose nonlinear ride fails shows why."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

import railcar.studies.compare
from railcar.cli import main
from railcar.evaluation.nonlinear_ride import NonlinearRideFailure, nadal_limit
from tests.cli.refusals import refused
from tests.helpers import table_cell as _cell

CHEAP = ["compare", "--controllers", "passive,skyhook", "--sensors", "wheelset", "--duration", "0.2",
         "--track-duration", "0.5", "--quiet"]



def _run(argv):
    stream = io.StringIO()
    with contextlib.redirect_stdout(stream):
        assert main(argv) == 0
    return stream.getvalue()


def test_nonlinear_duration_with_no_nonlinear_is_refused_in_one_line(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(capsys, tmp_path, ["compare", "--no-nonlinear", "--nonlinear-duration", "5"],
            "--nonlinear-duration does not apply with --no-nonlinear")


def test_a_bad_nonlinear_duration_is_refused_in_one_line(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(capsys, tmp_path, ["compare", "--nonlinear-duration", "0"], "nonlinear ride duration")


def test_the_help_says_the_options(capsys):
    assert main(["compare", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "--nonlinear-duration FLOAT" in text and "[default: 10]" in text
    assert "--no-nonlinear leave out the rides on the nonlinear car" in text


@pytest.mark.slow
def test_no_nonlinear_rides_no_nonlinear_car(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("nonlinear_ride was called with --no-nonlinear")

    monkeypatch.setattr(railcar.studies.compare, "nonlinear_ride", never)
    data = json.loads(_run([*CHEAP, "--no-nonlinear", "--json"]))
    assert data["nonlinear"] is False and data["passive_nonlinear_ride"] is None
    assert all(entry["nonlinear_ride"] is None for entry in data["controllers"])
    assert "on the nonlinear car" not in _run([*CHEAP, "--no-nonlinear"])


@pytest.mark.slow
def test_a_case_whose_nonlinear_ride_fails_shows_why(monkeypatch, tmp_path):
    """skyhook's nonlinear ride replaced by a failure; the passive car's is the real one (short)."""
    real = railcar.studies.compare.nonlinear_ride
    why = "the nonlinear ride left the track: a wheelset more than 50 mm off it at t = 0.2 s"

    def failing_for_controllers(controller, vehicle, speed, *args, **kwargs):
        if controller is None:
            return real(controller, vehicle, speed, *args, **kwargs)
        return NonlinearRideFailure(controller.name, speed, why, 0.25)

    monkeypatch.setattr(railcar.studies.compare, "nonlinear_ride", failing_for_controllers)
    out = tmp_path / "out"
    text = _run([*CHEAP, "--nonlinear-duration", "0.3", "--out", str(out)])
    lines = text.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("on the nonlinear car on erri-low"))
    row = next(line for line in lines[start:] if line.strip().startswith("skyhook@wheelset"))
    assert row.split(None, 1) == ["skyhook@wheelset", f"failed: {why}"]
    passive = next(line for line in lines[start:] if line.strip().startswith("passive"))
    assert passive.split()[1] == "0"  # the reference ran
    data = json.loads((out / "comparison.json").read_text())
    skyhook = next(e for e in data["controllers"] if e["case"] == "skyhook@wheelset")
    assert skyhook["nonlinear_ride"] == {"ok": False, "controller": "skyhook", "speed_m_s": pytest.approx(300 / 3.6),
                                         "error": why, "run_time_s": 0.25}
    assert skyhook["track_ride"]["wd_improvement_db"] is not None  # the linear ride is not touched
    assert f"| skyhook@wheelset | | | | | | | 0.25 | failed: {why} |" in (out / "comparison.md").read_text()


@pytest.mark.slow
def test_the_nonlinear_ride_is_in_the_text_the_markdown_and_the_json(tmp_path):
    out = tmp_path / "out"
    text = _run([*CHEAP, "--nonlinear-duration", "1", "--out", str(out)])
    data = json.loads((out / "comparison.json").read_text())
    markdown = (out / "comparison.md").read_text()
    assert data["nonlinear"] is True and data["nonlinear_duration_s"] == 1.0
    reference = data["passive_nonlinear_ride"]
    skyhook = next(e for e in data["controllers"] if e["case"] == "skyhook@wheelset")["nonlinear_ride"]
    passive = next(e for e in data["controllers"] if e["case"] == "passive")["nonlinear_ride"]
    assert passive == reference and reference["ok"] and skyhook["ok"]
    db = 20 * np.log10(reference["car_lateral_acc_weighted_rms_m_s2"] / skyhook["car_lateral_acc_weighted_rms_m_s2"])
    assert skyhook["wd_improvement_db"] == pytest.approx(db, rel=1e-12) and reference["wd_improvement_db"] == 0
    limit = float((np.tan(np.radians(70)) - 0.36) / (1 + 0.36 * np.tan(np.radians(70))))  # Nadal, 70 deg, mu 0.36
    assert skyhook["nadal_limit"] == pytest.approx(limit, rel=1e-12) == nadal_limit()
    for ride in (skyhook, reference):
        assert ride["beyond_nadal_limit"] is (ride["max_y_over_q"] > limit)
    assert "controllers[].nonlinear_ride.sampled_stable" in data["figures_ignoring_force_limit"]

    lines = text.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("on the nonlinear car on erri-low at 300 km/h, "
                                                                      "1 s seeded through the hardware"))
    assert "Wd dB over the passive car on the nonlinear car in the same run" in lines[start]
    assert f"its Wd {_cell(reference['car_lateral_acc_weighted_rms_m_s2'])} m/s^2" in lines[start]
    assert lines[start + 1].split() == ["controller", "Wd", "dB", "Wz", "flange", "Y/Q", "(Nadal", f"{limit:.2f})",
                                        "F", "rms", "at", "limit", "run"]

    def y_over_q(ride, flag):
        return _cell(ride["max_y_over_q"]) + (flag if ride["max_y_over_q"] > limit else "")

    row = next(line for line in lines[start:] if line.strip().startswith("skyhook@wheelset"))
    assert row.split() == ["skyhook@wheelset", _cell(db), _cell(skyhook["wz_lateral"]),
                           _cell(skyhook["wheel_flange_contact_fraction"], 100, "%"), y_over_q(skyhook, "!"),
                           _cell(skyhook["control_force_rms_n"], 1e-3, "kN"),
                           _cell(skyhook["force_limit_fraction"], 100, "%"), _cell(skyhook["run_time_s"], 1, "s")]

    assert "## On the nonlinear car: erri-low, 300 km/h, 1 s" in markdown
    assert f"| max Y/Q (Nadal's limit {limit:.2f}) |" in markdown

    def md_y_over_q(ride):
        return f"**{_cell(ride['max_y_over_q'])}!**" if ride["max_y_over_q"] > limit else _cell(ride["max_y_over_q"])

    assert (f"| skyhook@wheelset | {_cell(db)} | {_cell(skyhook['wz_lateral'])} "
            f"| {_cell(skyhook['wheel_flange_contact_fraction'], 100)} | {md_y_over_q(skyhook)} "
            f"| {_cell(skyhook['control_force_rms_n'], 1e-3)} | {_cell(skyhook['force_limit_fraction'], 100)} "
            f"| {_cell(skyhook['run_time_s'])} | |") in markdown
    assert (f"| passive | 0 | {_cell(reference['wz_lateral'])} "
            f"| {_cell(reference['wheel_flange_contact_fraction'], 100)} | {md_y_over_q(reference)} | 0 | - "
            f"| {_cell(reference['run_time_s'])} | |") in markdown
