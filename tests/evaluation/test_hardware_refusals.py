"""Refusals of railcar.evaluation.hardware.practical_figures: checked up front, before any analysis."""

from __future__ import annotations

import math

import pytest

from railcar.controllers import PassiveController
from railcar.dynamics import build_plant
from railcar.errors import DigitalImplementationError, DisturbanceError, InterconnectionError
from railcar.evaluation import DEFAULT_HARDWARE, practical_figures


@pytest.fixture(scope="module")
def passive(default_vehicle):
    return PassiveController(build_plant(default_vehicle, 83.0, "wheelset"))


@pytest.mark.parametrize("controller", ["x", None, 3.0])
def test_a_controller_that_is_not_one_is_an_interconnection_error(controller):
    with pytest.raises(InterconnectionError, match=r"controller must be a controller"):
        practical_figures(controller)


@pytest.mark.parametrize("hardware", ["x", None, DEFAULT_HARDWARE.implementation])
def test_hardware_that_is_not_a_hardware_is_refused_by_name(passive, hardware):
    with pytest.raises(DigitalImplementationError, match=r"hardware must be a railcar.evaluation.Hardware"):
        practical_figures(passive, hardware)


@pytest.mark.parametrize("target", [-5.0e-3, 0.0, math.nan, math.inf, "5 mm"])
def test_a_target_displacement_that_is_not_a_finite_positive_length_is_refused(passive, target):
    with pytest.raises(DisturbanceError, match=r"target peak displacement"):
        practical_figures(passive, DEFAULT_HARDWARE, duration_s=0.2, rate_search=False,
                          target_peak_displacement_m=target)


@pytest.mark.parametrize("scale", [math.nan, -1.0, 0.0, math.inf, "1"])
def test_a_disturbance_scale_that_is_not_a_finite_positive_force_is_an_error_not_a_note(passive, scale):
    with pytest.raises(DisturbanceError, match=r"disturbance scale"):
        practical_figures(passive, DEFAULT_HARDWARE, duration_s=0.2, rate_search=False, disturbance_scale_n=scale)
