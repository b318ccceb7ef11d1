"""The digital controller's anti-windup: nothing below the limit; at the limit an integrator with
back-calculation tracks the limit instead of winding up (its state by hand), and an observer fed
the applied force is the observer of the plant that is really driven."""

import numpy as np
import pytest

from railcar.controllers.sampled import DigitalController, DigitalImplementation
from railcar.errors import DigitalImplementationError
from railcar.lti import StateSpaceRealization

INTEGRATOR = StateSpaceRealization(np.zeros((1, 1)), np.ones((1, 1)), np.array([[100.0]]), np.zeros((1, 1)), "ki / s")


def _run(controller: DigitalController, error: float, steps: int) -> np.ndarray:
    return np.array([controller.step(np.array([error]))[0][0] for _ in range(steps)])


def test_below_the_limit_the_correction_changes_nothing():
    implementation = DigitalImplementation(force_limit_n=1e9, sample_rate_hz=100.0)
    plain = _run(DigitalController(INTEGRATOR, implementation), 1.0, 50)
    corrected = _run(DigitalController(INTEGRATOR, implementation, np.array([[0.01]])), 1.0, 50)
    np.testing.assert_array_equal(plain, corrected)


def test_an_integrator_with_back_calculation_tracks_the_limit():
    """Below the limit x_(k+1) = x_k + h e; at it the controller x' = e + (sat - ki x) / ki, exactly
    discretised: x_(k+1) = exp(-h) x_k + (1 - exp(-h)) (e + limit / ki), so ki x settles at
    limit + ki e instead of growing by ki h e each sample."""
    h, ki, limit, e = 0.01, 100.0, 5.0, 1.0
    implementation = DigitalImplementation(force_limit_n=limit, sample_rate_hz=1 / h, delay_samples=0)
    wound = _run(DigitalController(INTEGRATOR, implementation), e, 500)
    tracked = _run(DigitalController(INTEGRATOR, implementation, np.array([[1 / ki]])), e, 3000)
    assert wound[-1] == pytest.approx(ki * h * e * 499)  # no correction: the command grows without bound
    assert tracked[-1] == pytest.approx(limit + ki * e, rel=1e-9)  # approached by exp(-h k): 1e-13 at 3000
    x = 0.0
    for command in tracked:  # the state by hand
        assert command == pytest.approx(ki * x, rel=1e-12, abs=1e-12)
        held = np.clip(ki * x, -limit, limit)
        x = x + h * e if held == ki * x else np.exp(-h) * x + (1 - np.exp(-h)) * (e + held / ki)


def test_a_gain_of_the_wrong_shape_is_refused():
    with pytest.raises(DigitalImplementationError, match="anti-windup"):
        DigitalController(INTEGRATOR, DigitalImplementation(), np.ones((2, 1)))
