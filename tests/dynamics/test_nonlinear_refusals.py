"""railcar.dynamics.nonlinear.NonlinearCar.wheel_rail_signals refuses alike, compiled or not."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.dynamics.nonlinear import NonlinearCar
from railcar.errors import SimulationError


@pytest.fixture(scope="module", params=[True, False], ids=["compiled", "numpy"])
def car(request, default_vehicle):
    return NonlinearCar(default_vehicle, compiled=request.param)


SPEEDS = np.array([83.0, 83.0])


@pytest.mark.parametrize("tracks", [np.zeros(3), np.zeros((2, 3)), np.zeros((3, 4)), np.full((2, 4), "a"),
                                    np.full((2, 4), np.nan)],
                         ids=["three", "two-by-three", "three-rows", "strings", "nan"])
def test_tracks_of_the_wrong_size_or_kind_are_refused(car, tracks):
    with pytest.raises(SimulationError, match=r"track"):
        car.wheel_rail_signals(np.zeros((2, 34)), SPEEDS, tracks)


@pytest.mark.parametrize("column", [0, 9, 33])
def test_non_finite_states_are_refused_compiled_or_not(car, column):
    states = np.zeros((2, 34))
    states[1, column] = np.nan
    with pytest.raises(SimulationError, match=r"states"):
        car.wheel_rail_signals(states, SPEEDS)


def test_non_numeric_states_are_refused(car):
    with pytest.raises(SimulationError, match=r"states"):
        car.wheel_rail_signals(np.full((2, 34), "a"), SPEEDS)


def test_columns_after_the_car_are_ignored_even_when_not_finite(car):
    # strokes or controller states after the 34 of the car are documented as ignored; at rest on straight
    # track every wheelset is centred: no displacement, no force, full (unsaturated) creep
    states = np.zeros((2, 36))
    states[:, 34:] = np.nan
    signals = car.wheel_rail_signals(states, SPEEDS)
    np.testing.assert_array_equal(signals["y_rel_track"], 0.0)
    np.testing.assert_array_equal(signals["lateral_force"], 0.0)
    np.testing.assert_array_equal(signals["saturation"], 1.0)
