"""The conformance suite of the controller registry, in the manner of scikit-learn's
``check_estimator``: every entry of :data:`railcar.controllers.CONTROLLERS`, on every layout it is
offered on, is designed as a study designs it and held to the contract a study relies on. A new
controller is one module and one entry; it is tested here without touching this file.

Each check compares the controller with something it did not compute itself: its frequency
response with its own realisation evaluated directly, its closed loop's decay with the
eigenvalues of the matrix assembled here from the plant and the realisation, its description
with the plant's signals.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from railcar.cli import main
from railcar.controllers import (
    CONTROLLERS,
    Controller,
    ControllerCase,
    Designer,
    check_plant_fits,
    controller_case,
    resolve_cases,
    sampled_loop,
)
from railcar.controllers.base import MIN_DECAY_RATE_PER_S
from railcar.controllers.registry import CASE_ALIASES, controller_entry
from railcar.dynamics import build_plant
from railcar.dynamics.sensors import NAMED_LAYOUTS
from railcar.errors import ControllerSelectionError, DesignError, NoFeasibleDesignError
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.studies import ComparisonConfig, RideConfig, RobustnessConfig
from railcar.studies.designs import design_case, evaluation_plant
from railcar.studies.hunting import HuntingConfig

SPEED = 300 / 3.6
#: Every case the registry offers.
CASES = [ControllerCase(entry, layout) for entry in CONTROLLERS.values()
         for layout in (entry.layouts if entry.measures else entry.layouts[:1])]
#: Cases whose design is expected to find nothing on the default car at 300 km/h, and why: a test
#: that they say so (with the search's evidence), and a reminder to look again when one designs.
KNOWN_INFEASIBLE = {
    "sliding-manifold-constrained@bogie": "no candidate of the search decays at MIN_DECAY_RATE_PER_S both in "
                                          "continuous time and sampled at 1 kHz with one sample of delay",
}
#: Relative agreement of a controller's frequency response with its realisation evaluated directly:
#: both are exact in exact arithmetic; a backward-stable solve of ``(sI - A) x = B`` is accurate to
#: the condition number of ``sI - A`` times the unit round-off, times a modest growth factor (100
#: covers LU's growth and the frequency response's own evaluation, from a matrix fraction for the
#: sliding-manifold law), with a floor for well-conditioned realisations.
RESPONSE_GROWTH = 100.0
RESPONSE_RTOL_FLOOR = 1e-12
FREQUENCIES_HZ = (0.3, 3.0, 30.0)


def _ids(cases):
    return [case.label if case.entry.measures else case.entry.name for case in cases]


@pytest.fixture(scope="module")
def designs(default_vehicle):
    """Each case designed once, as a study designs it (or the design error it raises)."""
    found = {}
    for case in CASES:
        try:
            found[case.label] = design_case(case, default_vehicle, SPEED, DEFAULT_HARDWARE)
        except DesignError as error:
            found[case.label] = error
    return found


def _designed(designs, case) -> Controller:
    design = designs[case.label]
    if case.label in KNOWN_INFEASIBLE:
        assert isinstance(design, NoFeasibleDesignError), f"{case.label} now designs: update KNOWN_INFEASIBLE"
        pytest.skip(f"{case.label}: {KNOWN_INFEASIBLE[case.label]}")
    assert not isinstance(design, Exception), f"{case.label} could not be designed: {design}"
    return design


# --------------------------------------------------------------------------- the entries
@pytest.mark.parametrize("entry", list(CONTROLLERS.values()), ids=list(CONTROLLERS))
def test_the_entry_says_what_it_is(entry):
    assert entry.designer_class.name == entry.name and entry.summary
    assert entry.layouts and all(layout in NAMED_LAYOUTS for layout in entry.layouts)
    designer = entry.designer()
    assert isinstance(designer, Designer) and designer.name == entry.name
    others = [name for other in CONTROLLERS.values() if other is not entry for name in (other.name, *other.aliases)]
    assert not set((entry.name, *entry.aliases)) & set(others + list(CASE_ALIASES))
    for alias in entry.aliases:
        assert controller_case(alias).entry is entry


@pytest.mark.parametrize("entry", list(CONTROLLERS.values()), ids=list(CONTROLLERS))
def test_the_designer_takes_its_settings_and_the_hardware_and_refuses_others(entry):
    with pytest.raises(DesignError, match="'no_such_setting' does not apply"):
        entry.designer(no_such_setting=1.0)
    designer = entry.designer(DEFAULT_HARDWARE)
    for name in ("actuator", "implementation"):
        if dataclasses.is_dataclass(designer) and name in {f.name for f in dataclasses.fields(designer)}:
            assert getattr(designer, name) == getattr(DEFAULT_HARDWARE, name)
    defaults = entry.designer()
    for setting in entry.settings():  # each setting given its own default gives the same designer
        assert entry.designer(**{setting: getattr(defaults, setting)}) == defaults


RESTRICTED = [entry for entry in CONTROLLERS.values() if entry.measures and set(entry.layouts) != set(NAMED_LAYOUTS)]


@pytest.mark.parametrize("entry", RESTRICTED, ids=[entry.name for entry in RESTRICTED])
def test_a_layout_the_entry_is_not_offered_on_is_refused_by_name(entry):
    other = next(layout for layout in NAMED_LAYOUTS if layout not in entry.layouts)
    with pytest.raises(ControllerSelectionError, match=f"not offered on the {other} sensors"):
        resolve_cases([f"{entry.name}@{other}"])
    with pytest.raises(ControllerSelectionError, match=f"not offered on the {other} sensors"):
        resolve_cases([entry.name], [other])


# --------------------------------------------------------------------------- the designs
@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_the_controller_is_a_controller_of_the_plants_signals(designs, case, default_vehicle):
    controller = _designed(designs, case)
    assert isinstance(controller, Controller) and controller.name == case.method
    plant = evaluation_plant(case, default_vehicle, SPEED, DEFAULT_HARDWARE)
    check_plant_fits(controller, plant)
    assert controller.sensor_layout == case.layout
    realization = controller.realization
    assert realization.B.shape[1] == len(plant.output_names) and realization.C.shape[0] == len(plant.input_names)
    data = json.loads(json.dumps(controller.to_dict()))
    assert data["controller"] == case.method and data["sensor_layout"] == case.layout
    assert data["measured_outputs"] == list(plant.output_names) and data["control_inputs"] == list(plant.input_names)
    assert data["controller_order"] == realization.order
    assert controller_case(case.label) == case


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_the_frequency_response_is_the_realisation(designs, case):
    controller = _designed(designs, case)
    A, B, C, D = (np.asarray(getattr(controller.realization, m), dtype=float) for m in "ABCD")
    for frequency in FREQUENCIES_HZ:
        s = 2j * np.pi * frequency
        resolvent = s * np.eye(A.shape[0]) - A
        direct = D + (C @ np.linalg.solve(resolvent, B) if A.size else 0.0)
        response = controller.frequency_response(s)
        condition = np.linalg.cond(resolvent) if A.size else 1.0
        tolerance = max(RESPONSE_RTOL_FLOOR, RESPONSE_GROWTH * condition * np.finfo(float).eps)
        scale = max(np.linalg.norm(direct, 2), np.finfo(float).tiny)
        assert np.linalg.norm(response - direct, 2) <= tolerance * scale, frequency


def _derivative_order(group: str) -> int:
    return int(group.rsplit("_", 1)[1]) if group.startswith("disturbance_derivative_") else 0


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_the_loop_it_is_designed_for_decays_and_is_the_feedback_of_the_two(designs, case, default_vehicle):
    """On the plant it was designed for: the loop assembled here from the plant's matrices and the
    realisation, and ``closed_loop``, both decay at least at MIN_DECAY_RATE_PER_S; and the response of
    ``closed_loop`` from the disturbance to the measured outputs (its derivative inputs driven by
    ``s^k d``, where the law needs them) is ``(I - G_u K)^-1 G_d`` from the plant's and the controller's
    frequency responses."""
    controller = _designed(designs, case)
    ideal = build_plant(default_vehicle, SPEED, case.layout)
    plant = DEFAULT_HARDWARE.plant(ideal) if case.entry.with_actuators else ideal
    K = controller.realization
    A, B, C, Bd = plant.A, plant.B, plant.C, plant.B_disturbance
    assembled = np.block([[A + B @ K.D @ C, B @ K.C], [K.B @ C, K.A]]) if K.order else A + B @ K.D @ C
    loop = controller.closed_loop(plant)
    for matrix in (assembled, loop.A):
        decay = -float(np.max(np.linalg.eigvals(matrix).real))
        assert decay >= MIN_DECAY_RATE_PER_S, f"{case.label}: slowest mode decays at {decay:.3g}/s"
    groups = [group for group in loop.input_groups if group == "disturbance" or group.startswith(
        "disturbance_derivative_")]
    blocks = {group: loop.matrices((group,), ("measured",))[:4] for group in groups}
    for frequency in FREQUENCIES_HZ:
        s = 2j * np.pi * frequency
        resolvent = s * np.eye(A.shape[0]) - A
        G = C @ np.linalg.solve(resolvent, np.hstack([B, Bd]))
        G_u, G_d = G[:, :B.shape[1]], G[:, B.shape[1]:]
        return_difference = np.eye(G_u.shape[0]) - G_u @ controller.frequency_response(s)
        reference = np.linalg.solve(return_difference, G_d)
        response = sum(s ** _derivative_order(group) * (D_l + C_l @ np.linalg.solve(s * np.eye(A_l.shape[0]) - A_l,
                                                                                   B_l))
                       for group, (A_l, B_l, C_l, D_l) in blocks.items())
        condition = np.linalg.cond(resolvent) + np.linalg.cond(return_difference) + np.linalg.cond(
            s * np.eye(loop.A.shape[0]) - loop.A)
        tolerance = max(RESPONSE_RTOL_FLOOR, RESPONSE_GROWTH * condition * np.finfo(float).eps)
        assert np.linalg.norm(response - reference, 2) <= tolerance * np.linalg.norm(reference, 2), frequency


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_the_design_is_reproducible_and_runs_sampled(designs, case, default_vehicle):
    controller = _designed(designs, case)
    again = design_case(case, default_vehicle, SPEED, DEFAULT_HARDWARE)
    for matrix in "ABCD":
        assert np.array_equal(getattr(controller.realization, matrix), getattr(again.realization, matrix))
    loop = sampled_loop(controller, DEFAULT_HARDWARE.implementation,
                        evaluation_plant(case, default_vehicle, SPEED, DEFAULT_HARDWARE))
    assert np.isfinite(loop.spectral_radius) and np.isfinite(loop.decay_rate_per_s)


@pytest.mark.slow
@pytest.mark.parametrize("label", sorted(KNOWN_INFEASIBLE))
def test_a_case_without_a_design_says_why(designs, label):
    error = designs[label]
    assert isinstance(error, NoFeasibleDesignError) and "candidates" in str(error)


# --------------------------------------------------------------------------- every command reads it
@pytest.mark.parametrize("case", CASES, ids=_ids(CASES))
def test_every_study_takes_every_case(case):
    for config in (ComparisonConfig(controllers=(case.label,)), RideConfig(controllers=(case.label,)),
                   RobustnessConfig(controllers=(case.label,)), HuntingConfig(compared=(case.label,))):
        assert tuple(getattr(config, "compared", None) or config.controllers) == (case.label,)
    assert HuntingConfig(controller=case.label).controller == case.label


@pytest.mark.parametrize("command", ["design", "compare", "ride", "robustness", "hunting"])
def test_every_command_offers_every_entry(command, capsys):
    assert main([command, "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    text = text.replace("- ", "-")  # click wraps long names at their hyphens
    for entry in CONTROLLERS.values():
        assert entry.name in text, (command, entry.name)
    for alias in CASE_ALIASES:
        assert alias in text, (command, alias)


def test_a_case_alias_given_where_a_method_is_asked_is_refused_as_a_case_not_as_unknown():
    with pytest.raises(ControllerSelectionError) as refused:
        controller_entry("colocated")
    message = str(refused.value)
    assert "sliding-manifold@wheelset" in message and "not a design method" in message
    assert "did you mean 'colocated'" not in message
