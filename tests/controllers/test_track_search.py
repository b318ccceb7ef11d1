"""The constrained sliding-manifold search for the track, over uncertain cars, and the figures it
ranks its candidates by."""

from __future__ import annotations

import numpy as np
import pytest

import railcar
from railcar.controllers.robust_cars import DESIGN_CARS_SEED, design_cars
from railcar.controllers.sampled import DigitalImplementation, sampled_loop
from railcar.controllers.sliding_manifold import ConstrainedSlidingDesigner, SlidingManifoldDesigner
from railcar.controllers.track_design import TrackDesign, force_budget_n, track_figures, track_generalised_plant
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator
from railcar.errors import DesignError, NoFeasibleDesignError
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.evaluation.ride import ride_response
from railcar.excitation.track import ERRISpectrum, shaping_filter
from railcar.studies.designs import design_case, track_design
from railcar.vehicle import load_uncertainty

SPEED = 300 / 3.6
NOMINAL = railcar.VehicleParameters.default()
IMPLEMENTATION = DigitalImplementation()
DELAY = (IMPLEMENTATION.delay_samples + 0.5) * IMPLEMENTATION.sample_time


@pytest.fixture(scope="module")
def design():
    return track_design(ERRISpectrum("low"))


@pytest.mark.slow
def test_the_figures_on_the_design_model_are_the_frequency_domain_ride(design):
    """track_figures (Pade cascades, Lyapunov) against ride_response (exact delays, the PSD
    integrated over the track's band): the passive car and a track LQG, the design model given the
    band's low edge too so that both see the same track."""
    plant = build_plant(NOMINAL, SPEED, "wheelset", Actuator())
    banded = TrackDesign(shaping_filter(ERRISpectrum("low")), design.weighting)
    g = track_generalised_plant(plant, banded, DELAY)
    passive = track_figures(g, None)
    ride = ride_response(None, build_plant(NOMINAL, SPEED, "wheelset"), ERRISpectrum("low"))
    # the design filter has no low band edge and Pade gaps: 1 % on the passive car's Wd
    assert passive.floor_weighted_rms_m_s2 == pytest.approx(max(ride.floor_wd_rms_m_s2.values()), rel=0.01)
    assert passive.force_rms_n == 0.0
    lqg = design_case("lqg@wheelset", NOMINAL, SPEED, DEFAULT_HARDWARE, design)
    figures = track_figures(g, lqg.realization)
    ride = ride_response(lqg, plant, ERRISpectrum("low"))
    wd, force = max(ride.floor_wd_rms_m_s2.values()), max(ride.control_force_rms_n.values())
    # The filter's Butterworth edges sit at half and twice the band's frequencies (EDGE_FACTOR), so it
    # passes wavelengths the ride cuts off: more Wd and more force, never less (measured 4 % and 6 %:
    # the force answers the short wavelengths more than the comfort does).
    assert wd <= figures.floor_weighted_rms_m_s2 <= 1.05 * wd
    assert force <= figures.force_rms_n <= 1.08 * force


def test_an_unstable_loop_has_no_figures(design):
    plant = build_plant(NOMINAL.replace(gamma=0.3), SPEED, "wheelset", Actuator())
    assert np.max(np.linalg.eigvals(plant.A).real) > 0
    assert track_figures(track_generalised_plant(plant, design, DELAY), None) is None


def test_the_design_cars_are_seeded_and_not_the_robustness_sweeps():
    plant = build_plant(NOMINAL, SPEED, "wheelset", Actuator())
    cars = design_cars(plant, 3)
    again = design_cars(plant, 3)
    sweep = load_uncertainty().sample(NOMINAL, 3, 0, "latin-hypercube")
    assert [c.vehicle.gamma for c in cars] == [c.vehicle.gamma for c in again]
    assert all(c.vehicle.gamma != sweep.vehicle(NOMINAL, i).gamma for i, c in enumerate(cars))
    assert all((c.speed_m_s, c.sensors, c.actuator) == (plant.speed_m_s, plant.sensors, plant.actuator) for c in cars)
    assert DESIGN_CARS_SEED != 0 and design_cars(plant, 0) == ()
    with pytest.raises(DesignError, match="robust design cars"):
        design_cars(plant, -1)


@pytest.mark.slow
def test_the_search_for_the_track_chooses_the_best_ride_within_the_budget(design):
    plant = build_plant(NOMINAL, SPEED, "wheelset-relative", Actuator())
    controller = ConstrainedSlidingDesigner(design_track=design).design(plant)
    feasible = [c for c in controller.search["candidates"] if c.get("feasible")]
    budget = force_budget_n(IMPLEMENTATION.force_limit_n, 4)
    assert feasible and all(c["track_force_rms_n"] <= budget for c in feasible)
    assert controller.search["chosen_displacement_rms_ratio"] == min(c["track_wd_ratio"] for c in feasible)
    # checked here, not by the search: its force (the track's from the frequency-domain ride, with
    # the gaps exact; the sensor noise's from the sampled loop) is in the budget, to the 6 % that the
    # design model's long wavelengths add (test above)
    ride = ride_response(controller, plant, ERRISpectrum("low"))
    noise = np.max(sampled_loop(controller, IMPLEMENTATION, plant).noise_force_rms())
    assert np.hypot(max(ride.control_force_rms_n.values()), noise) <= 1.06 * budget


@pytest.mark.slow
def test_over_uncertain_cars_every_candidate_is_counted_on_them_and_none_unstable_on_one_is_chosen(design):
    plant = build_plant(NOMINAL, SPEED, "wheelset-relative", Actuator())
    cars = design_cars(plant, 5)
    try:
        controller = ConstrainedSlidingDesigner(design_track=design, robust_cars=5).design(plant)
    except NoFeasibleDesignError as error:
        assert "stable, sampled, on all 5 design cars" in str(error)
        candidates, controller = error.search, None
    else:
        candidates = controller.search["candidates"]
    counted = [c for c in candidates if "stable_design_cars" in c]
    assert counted
    base = {}
    for entry in counted[:4]:  # the count, redone here for each candidate from the loop on each car
        key = (entry["nu"], entry["sliding_pole_per_s"])
        if key not in base:
            rho = SlidingManifoldDesigner(eps=1.0, proceed=True).design(plant).rho
            base[key] = SlidingManifoldDesigner(nu=key[0], sliding_poles=[key[1]] * rho, eps=1.0,
                                                proceed=True).design(plant)
        candidate = base[key].with_eps(entry["eps_s"])
        decays = [sampled_loop(candidate, IMPLEMENTATION, car).decays() for car in cars]
        expected = decays.index(False) if False in decays else 5
        assert entry["stable_design_cars"] == expected
        assert entry["feasible"] == (expected == 5 and entry["track_force_rms_n"] <= designer_budget())
    if controller is not None:
        assert all(sampled_loop(controller, IMPLEMENTATION, car).decays() for car in cars)


def designer_budget() -> float:
    return force_budget_n(IMPLEMENTATION.force_limit_n, 4)


@pytest.mark.slow
def test_on_the_absolute_wheelset_displacements_no_candidate_is_in_the_budget(design):
    """The paper's law regulates the wheelsets' absolute displacement to zero, against the track that
    moves them: every sampled-stable candidate needs several times the budget."""
    plant = build_plant(NOMINAL, SPEED, "wheelset", Actuator())
    with pytest.raises(NoFeasibleDesignError, match="0 within the force budget") as caught:
        ConstrainedSlidingDesigner(design_track=design).design(plant)
    forces = [c["track_force_rms_n"] for c in caught.value.search if "track_force_rms_n" in c]
    assert forces and min(forces) > 3 * force_budget_n(IMPLEMENTATION.force_limit_n, 4)
