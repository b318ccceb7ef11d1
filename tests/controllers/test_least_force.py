"""The least force that stabilises a car on a track, against a closed form and other controllers."""

from __future__ import annotations

import numpy as np
import pytest

import railcar
from railcar.controllers.sampled import DigitalImplementation, sensor_noise_levels
from railcar.controllers.track_design import (
    GeneralisedPlant,
    TrackDesign,
    _least_force,
    design_for_track,
    least_stabilising_force,
)
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator
from railcar.errors import DesignError
from railcar.evaluation.ride import ride_response
from railcar.excitation.track import ERRISpectrum
from railcar.studies.designs import track_design

SPEED = 300 / 3.6
IMPLEMENTATION = DigitalImplementation()
INPUT_DELAY = (IMPLEMENTATION.delay_samples + 0.5) * IMPLEMENTATION.sample_time


def _scalar(a: float, noise_rms: float, h: float) -> GeneralisedPlant:
    """``x' = a x + u + w`` (w unit white noise), ``y = x + v``: no track states, no weighting."""
    one, empty = np.ones((1, 1)), np.zeros(0, dtype=int)
    return GeneralisedPlant(a * one, one, np.zeros((1, 1)), one, np.zeros((0, 1)), np.zeros((0, 1)), one,
                            np.zeros((1, 1)), one, np.array([0]), empty, empty, ())


@pytest.mark.parametrize(("a", "noise_rms"), [(2.0, 1e-6), (2.0, 0.3), (0.5, 1.0)])
def test_a_scalar_unstable_plant_needs_the_closed_form_force(a, noise_rms):
    h = 1e-3
    r = noise_rms ** 2 * h  # the measurement noise's intensity, white at the sample rate
    # min E[u^2] = K^2 var(x_e) with K = 2a (the mirror pole) and the Kalman filter's innovation of
    # intensity r driving x_e through L = S / r: var(x_e) = L^2 r / (2 a), S = r (a + sqrt(a^2 + 1 / r))
    S = r * (a + np.sqrt(a ** 2 + 1.0 / r))
    expected = np.sqrt(2 * a * S ** 2 / r)
    result = _least_force(_scalar(a, noise_rms, h), np.array([noise_rms]), h)
    assert result.unstable_modes == 1
    assert result.per_actuator_bound_n == pytest.approx(expected, rel=1e-9)
    assert result.largest_actuator_n == pytest.approx(expected, rel=1e-9)
    if noise_rms < 1e-3:  # perfect measurement: 2 a q
        assert result.per_actuator_bound_n == pytest.approx(np.sqrt(2 * a), rel=1e-3)


@pytest.fixture(scope="module")
def design() -> TrackDesign:
    return track_design(ERRISpectrum("low"))


def _plant(gamma: float, layout: str = "wheelset"):
    return build_plant(railcar.VehicleParameters.default().replace(gamma=gamma), SPEED, layout, Actuator())


def test_a_car_stable_without_control_needs_no_force(design):
    plant = _plant(0.1)
    assert np.max(np.linalg.eigvals(plant.A).real) < 0  # the premise
    result = least_stabilising_force(plant, design, sensor_noise_levels(plant, IMPLEMENTATION),
                                     IMPLEMENTATION.sample_time, INPUT_DELAY)
    assert (result.per_actuator_bound_n, result.largest_actuator_n, result.unstable_modes) == (0.0, 0.0, 0)


@pytest.mark.slow
@pytest.mark.parametrize("layout", ["wheelset", "bogie"])
def test_every_other_controller_that_stabilises_the_car_uses_at_least_the_least_force(design, layout):
    plant = _plant(0.25, layout)
    noise = sensor_noise_levels(plant, IMPLEMENTATION)
    least = least_stabilising_force(plant, design, noise, IMPLEMENTATION.sample_time, INPUT_DELAY)
    assert least.unstable_modes > 0 and least.per_actuator_bound_n > 0
    forces = []
    for budget in (8e3, 20e3):  # H2 designs for the track on this car, which weigh comfort too
        controller = design_for_track(plant, TrackDesign(design.track, design.weighting, force_budget_rms_n=budget),
                                      noise, IMPLEMENTATION.sample_time, INPUT_DELAY, None)
        ride = ride_response(controller, plant, ERRISpectrum("low"))  # exact delays, frequency domain
        assert ride.stable
        forces.append(max(ride.control_force_rms_n.values()))
        assert controller.design["design_force_rms_n"] >= least.per_actuator_bound_n
    # the frequency-domain ride has the gaps exact where the bound has Pade cascades (0.05 rad of phase):
    # allow 2 %
    assert min(forces) >= 0.98 * least.per_actuator_bound_n


def test_a_bad_noise_vector_is_refused(design):
    plant = _plant(0.25)
    with pytest.raises(DesignError, match="noise rms"):
        least_stabilising_force(plant, design, np.ones(3), IMPLEMENTATION.sample_time, INPUT_DELAY)
