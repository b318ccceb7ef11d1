"""railcar.studies.ride: one speed given as a number, a track that is not a name, a vehicle that is not one."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.errors import ExperimentError, ParameterError, SpeedError
from railcar.studies.ride import RideConfig, run_ride, track_source


@pytest.mark.parametrize("speed", [83.0, 83, np.float64(83.0), np.array(83.0)])
def test_one_speed_given_as_a_number_is_a_one_speed_ride(speed):
    config = RideConfig(speeds_m_s=speed)
    assert config.speeds_m_s == (83.0,) and config.speed_m_s == 83.0
    assert config == RideConfig(speeds_m_s=(83.0,))


def test_speeds_given_as_an_array_are_a_tuple_of_floats():
    assert RideConfig(speeds_m_s=np.array([83.0, 50.0])).speeds_m_s == (83.0, 50.0)


@pytest.mark.parametrize(("speeds", "error"), [((), ExperimentError), (np.array([]), ExperimentError),
                                               ("83", SpeedError), (True, SpeedError), (-1.0, SpeedError),
                                               (None, SpeedError), ((83.0, float("nan")), SpeedError)])
def test_bad_speeds_are_refused_by_name(speeds, error):
    with pytest.raises(error, match=r"speed"):
        RideConfig(speeds_m_s=speeds)


@pytest.mark.parametrize("track", [3, None, 3.0, ["erri-low"]])
def test_a_track_that_is_not_a_name_or_a_file_is_refused_by_the_config(track):
    with pytest.raises(ExperimentError, match=r"track") as caught:
        RideConfig(track=track)
    assert repr(track) in str(caught.value)
    with pytest.raises(ExperimentError, match=r"track"):
        track_source(track)


@pytest.mark.parametrize("vehicle", ["x", None, 3])
def test_a_vehicle_that_is_not_one_is_refused_up_front(vehicle):
    with pytest.raises(ParameterError, match=r"vehicle must be a VehicleParameters"):
        run_ride(vehicle, RideConfig(controllers=("passive",), simulate=False, points=50))
