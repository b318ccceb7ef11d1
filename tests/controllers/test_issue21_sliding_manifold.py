"""Issue 21, defects 8 and 9: the sliding-manifold design's closed-loop verdict is that of the eps it
holds, and its controllability and observability checks do not depend on the units of the states.

References computed here, not by railcar: slycot's staircase form (``ab01nd``) for the order of the
controllable part, the analytic uncontrollable modes of the constructed plants, and the eigenvalues
of the loop assembled from the exported matrices."""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.linalg
import slycot

from railcar.controllers import SlidingManifoldDesigner
from railcar.controllers.sliding_manifold.assumptions import check_controllable, check_observable
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator
from railcar.errors import NotControllableError
from railcar.lti import LinearPlant, balance_state_space
from railcar.output import export_controller

SPEED = 300 / 3.6
#: The hardware of the issue: a 20 Hz actuator of first and of second order.
ACTUATORS = {"first-order": Actuator(20.0, order=1), "second-order": Actuator(20.0, order=2)}
#: The states rescaled in the invariance test: every displacement and velocity from metres (radians)
#: to micrometres (microradians), x' = 1e6 x; the actuator forces stay in newtons.
RESCALE = 1.0e6


def staircase_order(A, B):
    """Order of the controllable part of (A, B) by slycot's staircase algorithm on the balanced system
    with each non-zero input column of unit norm (a zero column stays zero)."""
    A_b, B_b, _, _ = balance_state_space(A, B)
    norms = np.linalg.norm(B_b, axis=0)
    B_b = B_b / np.where(norms > 0, norms, 1.0)
    return slycot.ab01nd(A.shape[0], B.shape[1], A_b.copy(), B_b.copy(), jobz="N", tol=1e-10)[2]


def rescaled(A, B, C, state_names):
    """The same plant with the mechanical states in micrometres: ``x' = T x``."""
    T = np.array([1.0 if name.startswith("f_") else RESCALE for name in state_names])
    return LinearPlant(A * T[:, None] / T[None, :], B * T[:, None], C / T[None, :])


@pytest.fixture(scope="module", params=sorted(ACTUATORS))
def actuated(request, default_vehicle):
    return {layout: build_plant(default_vehicle, SPEED, layout, ACTUATORS[request.param])
            for layout in ("wheelset", "bogie")}


# --------------------------------------------------------------------------- defect 9
@pytest.mark.parametrize("layout", ["wheelset", "bogie"])
def test_the_plant_with_a_20_hz_actuator_is_controllable_and_observable_in_any_units(actuated, layout):
    """The actuator adds states each driven by its own input and has no zeros, so the series connection
    is controllable exactly when the ideal plant is (slycot's staircase: full order); railcar's checks
    agree, on the plant as built and with its states in micrometres. Rescaling the states is a
    similarity, which changes no rank: the verdicts, and the scaled margins themselves, are the same."""
    plant = actuated[layout]
    n = plant.A.shape[0]
    assert staircase_order(plant.A, plant.B) == n and staircase_order(plant.A.T, plant.C.T) == n
    scaled = rescaled(plant.A, plant.B, plant.C, plant.state_names)
    for check in (check_controllable, check_observable):
        original, other = check(plant), check(scaled)
        assert original.passed and other.passed, (original.detail, other.detail)
        assert other.values["pbh_margin"] == pytest.approx(original.values["pbh_margin"], rel=1e-6)


def test_the_paper_design_with_an_actuator_is_not_refused_as_uncontrollable(actuated):
    """The paper's procedure on the plant with the actuator: controllability and observability pass (the
    disturbance is no longer matched, which the design reports and may proceed past)."""
    controller = SlidingManifoldDesigner(eps=1e-3, proceed=True).design(actuated["wheelset"])
    assert controller.assumptions["controllable"].passed and controller.assumptions["observable"].passed
    assert not any("controllable" in warning or "observable" in warning for warning in controller.warnings)


def _undriven_actuator(plant):
    """The plant with the first input column zeroed: its actuator's states are driven by nothing, so
    their modes (-2 pi 20 rad/s for a first-order actuator, the second-order pair otherwise) are
    uncontrollable whatever the tolerance."""
    B = plant.B.copy()
    B[:, 0] = 0.0
    return LinearPlant(plant.A, B, plant.C), plant.state_names


def _duplicated(plant):
    """Two identical cars driven by the same forces and measured summed: every mode is doubled and the
    difference of the two copies is neither controllable nor observable."""
    A = scipy.linalg.block_diag(plant.A, plant.A)
    return LinearPlant(A, np.vstack([plant.B, plant.B]), np.hstack([plant.C, plant.C])), plant.state_names * 2


def test_an_undriven_actuator_is_still_refused(actuated):
    """A genuinely uncontrollable plant: one actuator's states driven by nothing (the reference: slycot's
    staircase finds the controllable part short by the actuator's order), in SI units and rescaled."""
    plant = actuated["wheelset"]
    undriven, names = _undriven_actuator(plant)
    assert staircase_order(undriven.A, undriven.B) == plant.A.shape[0] - plant.actuator.order
    for candidate in (undriven, rescaled(undriven.A, undriven.B, undriven.C, names)):
        check = check_controllable(candidate)
        assert not check.passed, check.detail
        with pytest.raises(NotControllableError):
            SlidingManifoldDesigner(eps=1e-3).design(candidate)


@pytest.mark.slow
def test_two_copies_of_one_car_are_still_refused(actuated):
    """A genuinely uncontrollable and unobservable plant: every mode doubled, the difference of the two
    copies neither driven nor seen (84 states: slow), in SI units and rescaled."""
    plant = actuated["wheelset"]
    n = plant.A.shape[0]
    duplicated, names = _duplicated(plant)
    # the reference: in the coordinates (x_1 + x_2, x_1 - x_2) the difference has no input and no output
    assert np.array_equal(duplicated.B[:n] - duplicated.B[n:], np.zeros_like(plant.B))
    assert np.array_equal(duplicated.C[:, :n], duplicated.C[:, n:])
    for candidate in (duplicated, rescaled(duplicated.A, duplicated.B, duplicated.C, names)):
        assert not check_controllable(candidate).passed and not check_observable(candidate).passed
        with pytest.raises(NotControllableError):
            SlidingManifoldDesigner(eps=1e-3).design(candidate)


def test_the_undriven_actuator_mode_is_the_one_named(default_vehicle):
    """A first-order 20 Hz actuator undriven: the mode reported is its pole, -2 pi 20 rad/s."""
    plant = build_plant(default_vehicle, SPEED, "wheelset", ACTUATORS["first-order"])
    undriven, _ = _undriven_actuator(plant)
    check = check_controllable(undriven)
    assert not check.passed
    assert check.values["where"] == pytest.approx(-2 * np.pi * 20.0, rel=1e-9)


# --------------------------------------------------------------------------- defect 8
def _assembled_max_real(data, plant):
    """Largest real part of the loop assembled here from the exported realisation and the plant:
    x_dot = A x + B u, y = C x, x_c_dot = A_c x_c + B_c y, u = C_c x_c + D_c y."""
    A_c, B_c, C_c, D_c = (np.array(data[key]) for key in "ABCD")
    A, B, C = plant.A, plant.B, plant.C
    loop = np.block([[A + B @ D_c @ C, B @ C_c], [B_c @ C, A_c]])
    return float(np.max(np.linalg.eigvals(loop).real))


def test_the_exported_closed_loop_verdict_is_that_of_the_exported_eps(default_vehicle, tmp_path):
    """The constrained search designs at eps = 1 and moves eps (``with_eps``): the verdict exported must
    be the loop's at the eps exported. On the bogie layout the loop at eps = 1 is stable and unstable
    between eps_0 and about 1e-2; the eps is taken where the scan sees the loop farthest from eps = 1's
    verdict, and both verdicts are judged here from the exported matrices."""
    plant = build_plant(default_vehicle, SPEED, "bogie")
    base = SlidingManifoldDesigner(eps=1.0, proceed=True).design(plant)
    export_controller(base, tmp_path / "at_one.json", "json")
    at_one_data = json.loads((tmp_path / "at_one.json").read_text())
    at_one = _assembled_max_real(at_one_data, plant)
    assert at_one_data["assumptions"]["closed_loop_stable"]["passed"] is bool(at_one < 0)
    opposite = [(eps, abscissa) for eps, abscissa in base.eps_scan.points if (abscissa < 0) != (at_one < 0)]
    assert opposite, "the scan finds no eps at which the loop differs from eps = 1"
    eps, _ = max(opposite, key=lambda point: abs(point[1]))
    export_controller(base.with_eps(eps), tmp_path / "moved.json", "json")
    data = json.loads((tmp_path / "moved.json").read_text())
    assert data["eps_s"] == eps
    max_real = _assembled_max_real(data, plant)
    assert (max_real < 0) != (at_one < 0)  # the two verdicts differ
    verdict = data["assumptions"]["closed_loop_stable"]
    assert verdict["passed"] is bool(max_real < 0)
    assert f"eps = {eps:.4g}" in verdict["detail"]
    assert data["closed_loop_max_real_eigenvalue_per_s"] == pytest.approx(max_real, rel=1e-6)
    unstable_warnings = [warning for warning in data["warnings"] if warning.startswith("closed loop unstable")]
    assert len(unstable_warnings) == (0 if max_real < 0 else 1)
    back = json.loads(json.dumps(base.with_eps(eps).with_eps(1.0).to_dict()["assumptions"]))
    assert back["closed_loop_stable"]["passed"] is bool(at_one < 0)
