"""``railcar compare`` on the nonlinear car (issue 21, item 6): every case rides the same seeded track on
the nonlinear car through the hardware, its Wd improvement in dB over the passive car on the nonlinear
car in the same run; the track is synthesised once for the study, and the steps stay true."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.controllers import SkyhookDesigner
from railcar.dynamics import build_plant
from railcar.errors import ExperimentError
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.evaluation.nonlinear_ride import NonlinearRide, NonlinearRideFailure, nonlinear_ride
from railcar.excitation.track import DEFAULT_BAND_WAVELENGTHS_M, TrackIrregularity, track_spectrum
from railcar.lti import time_grid
from railcar.studies import ComparisonConfig, compare_controllers, comparison_steps
from railcar.studies import compare as compare_module
from railcar.studies.compare import SynthesisedTrack
from railcar.studies.ride import RideConfig, simulate_ride

SPEED = 300 / 3.6
DISTURBANCE_S = 0.5
#: The linear ride shorter than the nonlinear one: the linear rides take the start of the synthesis
#: made for the longer nonlinear ride.
TRACK_S = 1.0
NONLINEAR_S = 2.0


def _wd(ride):
    return ride.car_lateral_acc_weighted_rms_m_s2


def _erri_low():
    return TrackIrregularity(track_spectrum("erri-low"), DEFAULT_BAND_WAVELENGTHS_M, seed=0)


@pytest.mark.slow
def test_the_nonlinear_db_is_that_of_two_nonlinear_rides_the_test_runs_itself(default_vehicle):
    """The passive car is not listed: it still rides the nonlinear car, as the reference. The test makes
    its own track (ERRI low, seed 0) and skyhook, runs ``nonlinear_ride`` for both and takes 20 log10 of
    the two Wd figures itself; the linear ride, on the start of the same synthesis, is the ride's
    simulation on the test's own track."""
    result = compare_controllers(default_vehicle, ComparisonConfig(
        controllers=("skyhook@wheelset",), duration_s=DISTURBANCE_S, track_duration_s=TRACK_S,
        nonlinear_duration_s=NONLINEAR_S))
    data = result.to_dict()
    assert [e["case"] for e in data["controllers"]] == ["skyhook@wheelset"]  # the reference is not a row

    track = _erri_low()
    bare = build_plant(default_vehicle, SPEED, "wheelset")
    skyhook = SkyhookDesigner().design(bare)
    passive = nonlinear_ride(None, default_vehicle, SPEED, track, DEFAULT_HARDWARE, NONLINEAR_S)
    active = nonlinear_ride(skyhook, default_vehicle, SPEED, track, DEFAULT_HARDWARE, NONLINEAR_S)
    assert isinstance(passive, NonlinearRide) and isinstance(active, NonlinearRide)

    entry = result.entries[0]
    assert isinstance(entry.nonlinear_ride, NonlinearRide) and isinstance(result.passive_nonlinear_ride, NonlinearRide)
    # the same inputs, the same deterministic integrator: equal but for the last digits
    expected_db = 20.0 * np.log10(_wd(passive) / _wd(active))
    assert entry.nonlinear_wd_improvement_db == pytest.approx(expected_db, rel=1e-9)
    row = data["controllers"][0]["nonlinear_ride"]
    assert row["ok"] is True and row["wd_improvement_db"] == pytest.approx(expected_db, rel=1e-9)
    assert row["car_lateral_acc_weighted_rms_m_s2"] == pytest.approx(_wd(active), rel=1e-9)
    assert row["wz_lateral"] == pytest.approx(active.wz_lateral, rel=1e-9)
    assert row["max_y_over_q"] == pytest.approx(active.max_y_over_q, rel=1e-9)
    assert row["wheel_flange_contact_fraction"] == pytest.approx(active.wheel_flange_contact_fraction, abs=1e-9)
    assert row["control_force_rms_n"] == pytest.approx(active.control_force_rms_n, rel=1e-9)
    tan_flange = np.tan(np.radians(70.0))  # Nadal, docs/references.md section 5: a 70 degree flange, mu 0.36
    assert row["beyond_nadal_limit"] is bool(active.max_y_over_q > (tan_flange - 0.36) / (1 + 0.36 * tan_flange))
    reference = data["passive_nonlinear_ride"]
    assert reference["car_lateral_acc_weighted_rms_m_s2"] == pytest.approx(_wd(passive), rel=1e-9)
    assert reference["wd_improvement_db"] == 0.0
    assert data["nonlinear"] is True and data["nonlinear_duration_s"] == NONLINEAR_S

    linear_passive, _ = simulate_ride(None, bare, track, RideConfig(duration_s=TRACK_S, seed=0))
    linear_skyhook, _ = simulate_ride(skyhook, build_plant(default_vehicle, SPEED, "wheelset",
                                                           DEFAULT_HARDWARE.actuator),
                                      track, RideConfig(duration_s=TRACK_S, seed=0))
    assert data["passive_track_ride"]["car_lateral_acc_weighted_rms_m_s2"] == pytest.approx(
        _wd(linear_passive), rel=1e-12)
    assert data["controllers"][0]["track_ride"]["car_lateral_acc_weighted_rms_m_s2"] == pytest.approx(
        _wd(linear_skyhook), rel=1e-12)


def test_the_track_is_synthesised_once_and_each_ride_takes_the_start_of_it():
    """Four rides at one step (the linear and the nonlinear, passive and controlled) cost one
    synthesis, on the longest grid; each gets what the track gives on its own grid."""
    track = TrackIrregularity(track_spectrum("erri-low"), DEFAULT_BAND_WAVELENGTHS_M, components=100, seed=0)
    # the same sums of cosines, the grid cut into other blocks of the matrix product: they differ in
    # rounding alone (a few units in the last place of the track's rms)
    atol = 1e-12 * track.rms_m()

    def same(a, b):
        np.testing.assert_allclose(a, b, rtol=0, atol=atol)
        return True

    study = SynthesisedTrack(track, longest_s=0.4)
    delays = [0.0, 0.03, 0.2, 0.23]
    for duration in (0.2, 0.4, 0.2, 0.1):
        grid = time_grid(duration, 1e-4)
        assert same(study.wheelset_signals(grid, SPEED, delays), track.wheelset_signals(grid, SPEED, delays))
    assert study.syntheses == 1
    # another step, another speed or a grid not from 0: synthesised as asked
    study.wheelset_signals(time_grid(0.2, 5e-5), SPEED, delays)
    study.wheelset_signals(time_grid(0.2, 1e-4), 70.0, delays)
    shifted = time_grid(0.2, 1e-4) + 0.05
    assert np.array_equal(study.wheelset_signals(shifted, SPEED, delays),
                          track.wheelset_signals(shifted, SPEED, delays))  # as asked
    assert study.syntheses == 4
    # longer than the longest: synthesised on the longer grid, which then serves the shorter
    longer = time_grid(0.6, 1e-4)
    assert np.array_equal(study.wheelset_signals(longer, SPEED, delays), track.wheelset_signals(longer, SPEED, delays))
    middle = time_grid(0.5, 1e-4)
    assert same(study.wheelset_signals(middle, SPEED, delays), track.wheelset_signals(middle, SPEED, delays))
    assert study.syntheses == 5


def test_the_steps_are_those_the_study_reports(default_vehicle, monkeypatch):
    """``comparison_steps`` counts the ``progress`` of the run, with and without the nonlinear rides
    (the nonlinear ride and the linear ones replaced by instant stand-ins: only the counting is judged)."""

    def failing(controller, vehicle, speed, *args, **kwargs):
        return NonlinearRideFailure("passive" if controller is None else controller.name, speed, "stand-in", 0.0)

    monkeypatch.setattr(compare_module, "nonlinear_ride", failing)
    monkeypatch.setattr(compare_module, "simulate_ride", lambda *args: (None, None))
    monkeypatch.setattr(compare_module, "practical_figures", _practical_stand_in)
    monkeypatch.setattr(compare_module, "rate_trade_off", lambda *args, **kwargs: [])
    for nonlinear in (True, False):
        config = ComparisonConfig(controllers=("passive", "skyhook@wheelset", "skyhook@bogie"), nonlinear=nonlinear,
                                  track_duration_s=0.1, nonlinear_duration_s=0.1)
        steps = []
        result = compare_controllers(default_vehicle, config, progress=steps.append)
        assert sum(steps) == comparison_steps(config) == (2 + 3 * 3 if nonlinear else 1 + 2 * 3)
        rides = [entry.nonlinear_ride for entry in result.entries]
        if nonlinear:
            assert rides[0] is result.passive_nonlinear_ride  # the passive row is the reference run
            assert all(isinstance(ride, NonlinearRideFailure) and ride.error == "stand-in" for ride in rides)
        else:
            assert rides == [None] * 3 and result.passive_nonlinear_ride is None


def _practical_stand_in(controller, hardware, **kwargs):
    class Figures:
        sampled_verdict = "stable"

    return Figures()


def test_a_bad_nonlinear_duration_is_refused_before_any_work():
    with pytest.raises(ExperimentError, match="nonlinear ride duration"):
        ComparisonConfig(nonlinear_duration_s=0.0)
    with pytest.raises(ExperimentError, match="nonlinear must be True or False"):
        ComparisonConfig(nonlinear="yes")
