"""The least stabilising force over uncertain cars: the robustness sweep's cars, any number of workers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import railcar
from railcar.controllers.sampled import sensor_noise_levels
from railcar.controllers.track_design import least_stabilising_force
from railcar.dynamics import build_plant
from railcar.errors import ExperimentError
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.excitation.track import ERRISpectrum
from railcar.studies.designs import track_design
from railcar.studies.least_force import LeastForceConfig, least_force_over_cars
from railcar.vehicle import load_uncertainty

NOMINAL = railcar.VehicleParameters.default()


@pytest.fixture(scope="module")
def result():
    return least_force_over_cars(NOMINAL, LeastForceConfig(samples=4, seed=3))


@pytest.mark.slow
def test_each_car_is_the_robustness_sweeps_car_with_its_least_force(result):
    cars = load_uncertainty().sample(NOMINAL, 4, 3, "latin-hypercube")  # the sweep's sampling
    implementation = DEFAULT_HARDWARE.implementation
    for index in range(4):
        assert result.changes[index] == cars.changes(index)
        plant = build_plant(cars.vehicle(NOMINAL, index), 300 / 3.6, "wheelset", DEFAULT_HARDWARE.actuator)
        expected = least_stabilising_force(plant, track_design(ERRISpectrum("low")),
                                           sensor_noise_levels(plant, implementation), implementation.sample_time,
                                           1.5 * implementation.sample_time)
        # The sweep's tasks run on one BLAS thread, this call on the machine's: another summation
        # order, which the inverse of the antistable block's Lyapunov solution amplifies (measured
        # 2.6e-6 between one and two threads): 1e-5.
        got = result.forces[index]
        assert got.unstable_modes == expected.unstable_modes
        assert got.per_actuator_bound_n == pytest.approx(expected.per_actuator_bound_n, rel=1e-5, abs=1e-9)
        assert got.largest_actuator_n == pytest.approx(expected.largest_actuator_n, rel=1e-5, abs=1e-9)


@pytest.mark.slow
def test_the_shares_are_counted_from_the_cars(result):
    bounds = [force.per_actuator_bound_n for force in result.forces]
    data = result.to_dict()
    assert data["fraction_over_budget"] == sum(b > result.budget_n for b in bounds) / 4
    assert data["fraction_needing_force"] == sum(b > 0 for b in bounds) / 4
    assert result.budget_n == pytest.approx(10e3 / 3.0233414, rel=1e-6)  # Phi^-1(1 - 0.01 / 8), tables


@pytest.mark.slow
def test_two_workers_give_the_same_cars(result):
    other = least_force_over_cars(NOMINAL, LeastForceConfig(samples=4, seed=3, workers=2))
    np.testing.assert_array_equal(other.per_actuator_bounds_n, result.per_actuator_bounds_n)


def test_hardware_without_a_force_limit_is_refused():
    implementation = dataclasses.replace(DEFAULT_HARDWARE.implementation, force_limit_n=None)
    with pytest.raises(ExperimentError, match="force limit"):
        LeastForceConfig(hardware=dataclasses.replace(DEFAULT_HARDWARE, implementation=implementation))
