"""``railcar compare`` on a track (issue 21, item 5): every case rides the track through the hardware,
its Wd improvement in dB over the passive car in the same seeded run; the figures that ignore the
force limit are named, and they are those the limit does not change."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railcar.controllers import SkyhookDesigner
from railcar.dynamics import build_plant
from railcar.errors import DisturbanceError, ExperimentError
from railcar.evaluation import DEFAULT_HARDWARE, Hardware
from railcar.excitation.track import DEFAULT_BAND_WAVELENGTHS_M, TrackIrregularity, track_spectrum
from railcar.studies import ComparisonConfig, compare_controllers, comparison_steps
from railcar.studies.ride import RideConfig, simulate_ride

SPEED = 300 / 3.6
#: Short runs: the dB is the same figure of the same seeded run whatever its length.
TRACK_S = 3.0
DISTURBANCE_S = 0.5
NONLINEAR_S = 1.0


def _at(row, path):
    """The value at a dotted ``path`` of the JSON (``nonlinear_ride.sampled_stable``)."""
    for key in path.split("."):
        assert key in row, path
        row = row[key]
    return row


def _wd(simulation):
    return simulation.car_lateral_acc_weighted_rms_m_s2


@pytest.mark.slow
def test_the_db_is_that_of_the_passive_car_and_the_controller_in_the_same_seeded_run(default_vehicle):
    """The passive car is not listed: it still rides, as the reference. The test makes its own track
    (ERRI low, seed 0), its own plants and skyhook, runs the ride's simulation for both and takes
    20 log10 of the two Wd figures itself."""
    result = compare_controllers(default_vehicle, ComparisonConfig(
        controllers=("skyhook@wheelset",), duration_s=DISTURBANCE_S, track_duration_s=TRACK_S, nonlinear=False))
    data = result.to_dict()
    assert [e["case"] for e in data["controllers"]] == ["skyhook@wheelset"]  # the reference is not a row

    track = TrackIrregularity(track_spectrum("erri-low"), DEFAULT_BAND_WAVELENGTHS_M, seed=0)
    ride = RideConfig(track="erri-low", duration_s=TRACK_S, seed=0, hardware=DEFAULT_HARDWARE)
    bare = build_plant(default_vehicle, SPEED, "wheelset")
    actuated = build_plant(default_vehicle, SPEED, "wheelset", DEFAULT_HARDWARE.actuator)
    passive, _ = simulate_ride(None, bare, track, ride)
    skyhook, stable = simulate_ride(SkyhookDesigner().design(bare), actuated, track, ride)
    assert stable is True

    expected_db = 20.0 * np.log10(_wd(passive) / _wd(skyhook))
    row = data["controllers"][0]["track_ride"]
    assert row["wd_improvement_db"] == pytest.approx(expected_db, rel=1e-12)
    assert row["car_lateral_acc_weighted_rms_m_s2"] == pytest.approx(_wd(skyhook), rel=1e-12)
    assert row["control_force_rms_n"] == pytest.approx(skyhook.control_force_rms_n, rel=1e-12)
    assert row["force_limit_fraction"] == pytest.approx(skyhook.force_limit_fraction, rel=1e-12)
    assert data["passive_track_ride"]["car_lateral_acc_weighted_rms_m_s2"] == pytest.approx(_wd(passive), rel=1e-12)
    assert data["controllers"][0]["designed_for"] == "paper force disturbance"  # skyhook has no track design
    assert data["track"] == "erri-low" and data["track_duration_s"] == TRACK_S


@pytest.mark.slow
def test_the_figures_it_says_ignore_the_limit_are_those_the_limit_does_not_change(default_vehicle):
    """Skyhook (designed without the limit) on 10 kN and on 300 N: every figure listed in
    ``figures_ignoring_force_limit`` is the same; the runs through the hardware (on the linear plant
    and on the nonlinear car) are not."""
    results = []
    for limit in (10e3, 300.0):
        hardware = Hardware(DEFAULT_HARDWARE.actuator,
                            dataclasses.replace(DEFAULT_HARDWARE.implementation, force_limit_n=limit))
        results.append(compare_controllers(default_vehicle, ComparisonConfig(
            controllers=("skyhook@wheelset",), duration_s=DISTURBANCE_S, track_duration_s=TRACK_S,
            nonlinear_duration_s=NONLINEAR_S, hardware=hardware)).to_dict())
    listed = results[0]["figures_ignoring_force_limit"]
    assert listed == results[1]["figures_ignoring_force_limit"]
    assert "controllers[].noise_force_rms_n" in listed and "controllers[].rate_trade_off" in listed
    rows = [r["controllers"][0] for r in results]
    for path in listed:
        if path.startswith("controllers[]."):
            key = path.removeprefix("controllers[].")
            assert _at(rows[0], key) == _at(rows[1], key), key
        else:
            assert results[0][path] == results[1][path], path
    assert "controllers[].nonlinear_ride.sampled_stable" in listed
    # what the limit does change is not listed: the paper's disturbance run and the rides on the track
    for key in ("control_force_rms_n", "fraction_at_force_limit", "track_ride"):
        assert f"controllers[].{key}" not in listed
        assert rows[0][key] != rows[1][key], key
    for key in ("car_lateral_acc_weighted_rms_m_s2", "control_force_rms_n", "force_limit_fraction"):
        assert f"controllers[].nonlinear_ride.{key}" not in listed
        assert rows[0]["nonlinear_ride"][key] != rows[1]["nonlinear_ride"][key], key


def test_a_bad_track_or_design_track_is_refused_before_any_work():
    with pytest.raises(DisturbanceError, match="unknown track 'erri-medium'"):
        ComparisonConfig(track="erri-medium")
    with pytest.raises(DisturbanceError, match="unknown track 'nowhere'"):
        ComparisonConfig(design_track="nowhere")
    with pytest.raises(ExperimentError, match="track duration"):
        ComparisonConfig(track_duration_s=0.0)


def test_the_passive_ride_and_each_case_are_steps():
    """The passive car's ride and its nonlinear ride, then each case's design, ride and nonlinear ride;
    without the nonlinear rides, one step fewer for each."""
    assert comparison_steps(ComparisonConfig(controllers=("passive", "skyhook"))) == 2 + 3 * 2
    assert comparison_steps(ComparisonConfig(controllers=("passive", "skyhook"), nonlinear=False)) == 1 + 2 * 2
