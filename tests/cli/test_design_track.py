"""``railcar design --design-track`` (issue 21, item 2): the methods that can be designed for a track
are designed for ERRI low by default (the track ``railcar compare`` rides, so that the export is the
controller compare judges), ``paper`` gives the paper-disturbance design, and a method that cannot be
designed for a track refuses the option."""

from __future__ import annotations

import json

import numpy as np
import pytest

from railcar.cli import main
from railcar.controllers import LQGDesigner
from railcar.dynamics import build_plant
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.excitation.track import track_spectrum
from railcar.studies import ComparisonConfig
from railcar.studies.designs import track_design
from tests.cli.refusals import refused

SPEED = 300 / 3.6


@pytest.mark.parametrize("method", ["skyhook", "sliding-manifold", "passive"])
def test_design_track_is_refused_for_a_method_that_cannot_take_it(method, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(capsys, tmp_path, ["design", "--controllers", method, "--design-track", "erri-low"],
            f"--design-track does not apply to the {method} controller")


def test_design_rides_no_track_so_ridden_is_refused(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(capsys, tmp_path, ["design", "--controllers", "lqg", "--design-track", "ridden"],
            "--design-track ridden", "paper")


def test_the_default_design_track_is_the_track_compare_rides(capsys):
    assert main(["design", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert f"[default: {ComparisonConfig().track}]" in text and "NAME|FILE|paper" in text


def _export(tmp_path, name, *options):
    path = tmp_path / f"{name}.json"
    assert main(["design", "--controllers", "lqg", "--quiet", *options, "--export", str(path)]) == 0
    return json.loads(path.read_text())


@pytest.mark.slow
def test_paper_and_the_default_give_different_lqg_controllers_and_say_so(tmp_path, capsys, default_vehicle):
    """Both designed on the default hardware (LQG designs for the implementation's noise, on the plant
    with the actuators), as compare designs them: the default for ERRI low (compare's default track),
    ``--design-track paper`` for the paper's force disturbance; each equal to the designer run here."""
    default = _export(tmp_path, "default")
    paper = _export(tmp_path, "paper", "--design-track", "paper")
    capsys.readouterr()
    assert default["designed_for"] == "erri-low (design)" and default["design_track"] == "erri-low (design)"
    assert paper["designed_for"] == "paper force disturbance" and "design_track" not in paper
    assert np.shape(default["A"]) != np.shape(paper["A"])  # the track design carries the track's filter

    actuated = DEFAULT_HARDWARE.plant(build_plant(default_vehicle, SPEED, "wheelset"))
    implementation = DEFAULT_HARDWARE.implementation
    for data, designer in ((default, LQGDesigner(implementation=implementation, design_track=track_design(
            track_spectrum(ComparisonConfig().track)))), (paper, LQGDesigner(implementation=implementation))):
        designed = designer.design(actuated)
        for matrix in "ABCD":
            assert np.array_equal(np.array(data[matrix]), getattr(designed.realization, matrix)), matrix
        assert data["sample_rate_hz"] == implementation.sample_rate_hz  # exported as built


def test_robust_cars_are_refused_for_a_method_that_cannot_and_without_a_track(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(capsys, tmp_path, ["design", "--controllers", "skyhook", "--robust-cars", "3"],
            "--robust-cars does not apply to the skyhook controller")
    refused(capsys, tmp_path, ["design", "--controllers", "lqg", "--design-track", "paper", "--robust-cars", "3"],
            "design_track")
