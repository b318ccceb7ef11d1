"""Refusals of railcar.lti.simulation: systems that do not stack, names that do not fit the system."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.errors import SimulationError
from railcar.lti import discretize, propagate_systems, simulate_linear_system


def _system(states):
    return discretize(-np.eye(states), np.ones((states, 1)), 0.01)


def test_systems_of_different_state_counts_are_refused_by_name():
    with pytest.raises(SimulationError, match=r"states") as caught:
        propagate_systems([_system(2), _system(3)], np.zeros((5, 1)))
    assert "2" in str(caught.value) and "3" in str(caught.value)


def test_systems_of_different_output_counts_are_refused_by_name():
    with pytest.raises(SimulationError, match=r"outputs"):
        propagate_systems([_system(2), _system(3)], np.zeros((5, 1)), [np.ones((1, 2)), np.ones((2, 3))])


def test_systems_of_the_same_output_count_still_stack():
    # the outputs C x of x_dot = -x + w from rest with w = 1: x(t) = 1 - e^-t (exact for foh and a step
    # held at 1), summed over the states by C = ones
    time = 0.01 * np.arange(5)
    outputs = propagate_systems([_system(2), _system(3)], np.ones((5, 1)), [np.ones((1, 2)), np.ones((1, 3))])
    assert outputs.shape == (2, 5, 1)
    np.testing.assert_allclose(outputs[0, :, 0], 2 * (1 - np.exp(-time)), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(outputs[1, :, 0], 3 * (1 - np.exp(-time)), rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize(("keyword", "names"), [("output_names", ("a", "b")), ("input_names", ("u", "v")),
                                                ("state_names", ("x", "y"))])
def test_more_names_than_signals_are_refused_at_construction(keyword, names):
    time = 0.01 * np.arange(5)
    with pytest.raises(SimulationError, match=r"2 .*names? for 1"):
        simulate_linear_system(-np.eye(1), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), time,
                               np.zeros((5, 1)), **{keyword: names})


def test_no_names_and_the_right_count_are_accepted():
    time = 0.01 * np.arange(5)
    result = simulate_linear_system(-np.eye(1), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), time,
                                    np.ones((5, 1)), output_names=("a",))
    np.testing.assert_allclose(result.signal("a"), 1 - np.exp(-time), rtol=1e-9, atol=1e-15)
    unnamed = simulate_linear_system(-np.eye(1), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), time,
                                     np.ones((5, 1)))
    assert unnamed.output_names == ()
