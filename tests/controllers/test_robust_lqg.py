"""The LQG design for the track over seeded uncertain cars: stable on every one, the best ride of those."""

from __future__ import annotations

import pytest

import railcar
from railcar.controllers.lqg import ROBUST_CANDIDATES, LQGDesigner
from railcar.controllers.robust_cars import design_cars
from railcar.controllers.sampled import DigitalImplementation, sampled_loop
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator
from railcar.errors import DesignError
from railcar.excitation.track import ERRISpectrum
from railcar.studies.designs import track_design

IMPLEMENTATION = DigitalImplementation()


@pytest.mark.slow
def test_the_design_over_cars_is_stable_on_each_and_rides_best_of_those_that_are():
    plant = build_plant(railcar.VehicleParameters.default(), 250 / 3.6, "bogie", Actuator())
    controller = LQGDesigner(implementation=IMPLEMENTATION, design_track=track_design(ERRISpectrum("low")),
                             robust_cars=10).design(plant)
    for car in design_cars(plant, 10):  # checked here, car by car
        assert sampled_loop(controller, IMPLEMENTATION, car).decays()
    candidates = controller.design["robust_search"]["candidates"]
    assert len(candidates) == len(ROBUST_CANDIDATES)
    robust = [c for c in candidates if c.get("stable_design_cars") == 10]
    assert 0 < len(robust) < len(candidates)  # on these cars some candidates are not robust: the search matters
    chosen = min(robust, key=lambda c: c["design_wd_rms_m_s2"])
    assert controller.design["model_error_force_rms_n"] == chosen["model_error_force_rms_n"]
    assert controller.design["relative_displacement_scale_m"] == chosen["relative_displacement_scale_m"]


def test_a_design_over_cars_needs_a_track_and_a_count():
    with pytest.raises(DesignError, match="design_track"):
        LQGDesigner(robust_cars=3)
    with pytest.raises(DesignError, match="robust design cars"):
        LQGDesigner(design_track=track_design(ERRISpectrum("low")), robust_cars=-1)
