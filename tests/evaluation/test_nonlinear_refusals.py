"""Refusals of railcar.evaluation.nonlinear.NonlinearLoop's settings."""

from __future__ import annotations

import math

import pytest

from railcar.dynamics.nonlinear import NonlinearCar
from railcar.errors import SimulationError
from railcar.evaluation.nonlinear import NonlinearLoop


@pytest.fixture(scope="module")
def car(default_vehicle):
    return NonlinearCar(default_vehicle)


@pytest.mark.parametrize("limit", ["abc", True, math.nan, math.inf, -1.0, 0.0, [1.0]])
def test_a_force_limit_that_is_not_a_finite_positive_number_is_refused(car, limit):
    with pytest.raises(SimulationError, match=r"force limit"):
        NonlinearLoop(car, 83.0, force_limit_n=limit)


def test_a_finite_positive_force_limit_is_kept_as_a_float(car):
    assert NonlinearLoop(car, 83.0, force_limit_n=10_000).force_limit_n == 10_000.0
    assert NonlinearLoop(car, 83.0).force_limit_n is None
