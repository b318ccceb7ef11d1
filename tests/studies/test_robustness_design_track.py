"""``railcar robustness`` judges the designs the other commands make: for the track by default."""

from __future__ import annotations

import pytest

import railcar
from railcar.cli import main
from railcar.cli.robustness import (
    DESIGN_SECONDS,
    OTHER_DESIGN_SECONDS,
    ROBUST_DESIGN_SECONDS,
    SCHEDULED_TRACK_SECONDS,
    TRACK_DESIGN_SECONDS,
    fixed_seconds,
)
from railcar.controllers.track_design import TrackDesign
from railcar.errors import RailcarError
from railcar.excitation.track import DEFAULT_TRACK
from railcar.studies import robustness as robustness_study
from railcar.studies.robustness import RobustnessConfig, run_robustness
from tests.cli.refusals import refused


def test_the_default_design_track_is_the_one_every_command_rides():
    assert RobustnessConfig().design_track == DEFAULT_TRACK


def test_an_unknown_design_track_is_refused_before_the_sweep(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(RailcarError, match="nowhere"):
        RobustnessConfig(design_track="nowhere")
    refused(capsys, tmp_path, ["robustness", "--samples", "2", "--design-track", "nowhere"], "nowhere")


@pytest.mark.parametrize(("design_track", "expected"), [(DEFAULT_TRACK, TrackDesign), ("paper", type(None))])
def test_the_designs_are_made_for_the_design_track(monkeypatch, design_track, expected):
    seen = {}
    real = robustness_study.design_controller

    def recording(name, vehicle, speed, hardware, design=None, robust_cars=0):
        seen[name] = design
        return real(name, vehicle, speed, hardware, None)  # quick: the paper's design whatever asked

    monkeypatch.setattr(robustness_study, "design_controller", recording)
    config = RobustnessConfig(samples=1, controllers=("passive", "lqg@wheelset"), worst_case=False,
                              critical_speeds=False, stability_map=False, design_track=design_track)
    run_robustness(railcar.VehicleParameters.default(), config)
    assert isinstance(seen["lqg@wheelset"], expected)
    assert isinstance(seen["passive"], expected)  # told, though the passive car designs nothing


def test_the_time_estimate_counts_the_design_for_the_track_and_its_schedule():
    paper = RobustnessConfig(controllers=("lqg@wheelset",), design_track="paper")
    track = RobustnessConfig(controllers=("lqg@wheelset",))
    assert fixed_seconds(track) - fixed_seconds(paper) == pytest.approx(
        TRACK_DESIGN_SECONDS["lqg"] - OTHER_DESIGN_SECONDS + SCHEDULED_TRACK_SECONDS)
    hinf_paper = RobustnessConfig(controllers=("hinf@wheelset",), design_track="paper")
    hinf_track = RobustnessConfig(controllers=("hinf@wheelset",))
    assert fixed_seconds(hinf_track) - fixed_seconds(hinf_paper) == pytest.approx(
        TRACK_DESIGN_SECONDS["hinf"] - DESIGN_SECONDS["hinf"])  # not scheduled with speed: no schedule
    skyhook = RobustnessConfig(controllers=("skyhook@wheelset",))  # cannot be designed for a track
    assert fixed_seconds(skyhook) == fixed_seconds(RobustnessConfig(controllers=("skyhook@wheelset",),
                                                                    design_track="paper"))


def test_the_cli_passes_the_design_track(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    given = {}

    def started(vehicle, config, *args, **kwargs):
        given["design_track"] = config.design_track
        raise RailcarError("stop here")

    monkeypatch.setattr("railcar.cli.robustness.run_robustness", started)
    assert main(["robustness", "--samples", "2", "--design-track", "paper", "--quiet"]) == 2
    assert given["design_track"] == "paper"


# --------------------------------------------------------------------------- designs over uncertain cars
def test_designs_over_cars_are_refused_with_the_speed_search_and_for_a_method_that_cannot(tmp_path, capsys,
                                                                                         monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(RailcarError, match="--no-speed-search"):
        RobustnessConfig(robust_cars=3)
    refused(capsys, tmp_path, ["robustness", "--samples", "2", "--robust-cars", "3"], "--no-speed-search")
    with pytest.raises(RailcarError, match="cannot be designed over uncertain cars"):
        robustness_study.design_controller("skyhook@wheelset", railcar.VehicleParameters.default(), 300 / 3.6,
                                           robustness_study.DEFAULT_HARDWARE, None, 3)


def test_the_designs_are_made_over_the_cars_asked_for(monkeypatch):
    seen = {}

    def recording(name, vehicle, speed, hardware, design=None, robust_cars=0):
        seen[name] = robust_cars
        raise RailcarError("stop here")

    monkeypatch.setattr(robustness_study, "design_controller", recording)
    config = RobustnessConfig(samples=1, controllers=("lqg@wheelset",), worst_case=False, critical_speeds=False,
                              stability_map=False, robust_cars=4)
    with pytest.raises(RailcarError, match="stop here"):
        run_robustness(railcar.VehicleParameters.default(), config)
    assert seen == {"lqg@wheelset": 4}
    without = RobustnessConfig(controllers=("lqg@wheelset",), critical_speeds=False)
    over = RobustnessConfig(controllers=("lqg@wheelset",), critical_speeds=False, robust_cars=4)
    assert fixed_seconds(over) - fixed_seconds(without) == pytest.approx(ROBUST_DESIGN_SECONDS)
