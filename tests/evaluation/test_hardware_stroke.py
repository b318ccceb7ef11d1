"""Issue 21, item 3: the actuator stroke in the runs through the hardware, and the nonlinear sampled
run with the force rate limit and the quantisation.

The stroke is written out here from the geometry: the actuator spans wheelset i and its bogie frame
at the axle box (x = +l ahead of the bogie centre for the leading wheelset, -l for the trailing one,
h_5 below the bogie's CG); a point (x, 0, z) of a body displaced by y, yawed by alpha and rolled by
theta moves laterally by y + x alpha - z theta (the small rotation about z, then about x), so the
stroke is y_i - (y_b + x alpha_b + h_5 theta_b), read from the run's states by name."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railcar.controllers import DigitalImplementation, SkyhookDesigner
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator
from railcar.evaluation import Hardware, practical_figures
from railcar.evaluation.hardware import actuator_strokes
from railcar.studies.ride import RideConfig, ride_track, simulate_ride, track_source

SPEED_M_S = 300 / 3.6
#: wheelset -> (its bogie, its position ahead of the bogie centre in units of l)
MOUNTS = {1: ("b1", 1.0), 2: ("b1", -1.0), 3: ("b2", 1.0), 4: ("b2", -1.0)}


def strokes_by_hand(plant, states: np.ndarray) -> np.ndarray:
    v = plant.vehicle
    column = {name: states[:, i] for i, name in enumerate(plant.state_names)}
    return np.column_stack([
        column[f"y_{w}"] - (column[f"y_{b}"] + side * v.l * column[f"alpha_{b}"] + v.h_5 * column[f"theta_{b}"])
        for w, (b, side) in MOUNTS.items()])


@pytest.fixture(scope="module", params=[False, True], ids=["reaction off", "reaction on the frame"])
def actuated(request, default_vehicle):
    return build_plant(default_vehicle, SPEED_M_S, "wheelset", Actuator(reaction_on_bogie=request.param))


def test_the_stroke_is_the_wheelset_minus_its_frame_at_the_axle_box(actuated):
    rng = np.random.default_rng(5)
    states = rng.normal(size=(7, len(actuated.state_names))) * 1e-3
    np.testing.assert_allclose(actuator_strokes(actuated, states), strokes_by_hand(actuated, states),
                               rtol=1e-12, atol=1e-18)


@pytest.mark.slow
def test_the_performance_run_reports_the_stroke_against_its_limit(default_vehicle):
    """The paper's disturbance through the hardware: the largest stroke of the run's states, and with
    a limit at 60 % of it the share of samples beyond it (largest over the actuators, as the force's).
    (Skyhook's sampled loop with the reaction on the frame is unstable: the actuator as the paper has it.)"""
    actuated = build_plant(default_vehicle, SPEED_M_S, "wheelset", Actuator())
    skyhook = SkyhookDesigner().design(actuated.with_actuator(None))
    free = practical_figures(skyhook, Hardware(actuated.actuator), plant=actuated, duration_s=1.0, rate_search=False)
    strokes = np.abs(strokes_by_hand(actuated, free.run.states))
    assert free.performance.peak_stroke_m == pytest.approx(np.max(strokes), rel=1e-12)
    assert free.performance.beyond_stroke_limit is False and free.performance.fraction_beyond_stroke_limit == 0.0
    limit = 0.6 * float(np.max(strokes))
    hardware = Hardware(actuated.actuator, DigitalImplementation(stroke_limit_m=limit))
    limited = practical_figures(skyhook, hardware, plant=actuated, duration_s=1.0, rate_search=False)
    np.testing.assert_array_equal(limited.run.states, free.run.states)  # no end stop: the run is the same
    expected = float(np.max(np.mean(strokes > limit, axis=0)))
    assert 0.0 < expected < 1.0
    assert limited.performance.fraction_beyond_stroke_limit == pytest.approx(expected, rel=1e-12)
    assert limited.performance.beyond_stroke_limit is True
    assert limited.to_dict()["hardware"]["stroke_limit_m"] == limit


def test_the_ride_reports_the_stroke_only_with_a_limit(default_vehicle):
    """The ride's simulation through the hardware: with a stroke limit, the largest stroke and the share
    of samples at which any actuator is beyond it (as the force limit's share is counted), marked as
    beyond the hardware; without one, the figures of old."""
    plant = build_plant(default_vehicle, SPEED_M_S, "wheelset", Actuator())
    skyhook = SkyhookDesigner().design(plant.with_actuator(None))
    config = RideConfig(duration_s=0.5)
    track = ride_track(config, *track_source(config.track))
    plain, _ = simulate_ride(skyhook, plant, track, config)
    assert "peak_stroke_m" not in plain.to_dict() and plain.peak_stroke_m is None
    hardware = dataclasses.replace(config.hardware, implementation=DigitalImplementation(stroke_limit_m=1.0))
    wide, _ = simulate_ride(skyhook, plant, track, dataclasses.replace(config, hardware=hardware))
    assert wide.stroke_limit_fraction == 0.0 and wide.beyond_stroke_limit is False
    # the run itself, for the states: the figures above are read from it
    from railcar.controllers import simulate_digital_loop
    from railcar.dynamics import wheelset_delays

    delays = list(wheelset_delays(default_vehicle, SPEED_M_S).values())
    run = simulate_digital_loop(skyhook, 0.5, lambda t: np.zeros((len(t), 4)), hardware.implementation, plant,
                                track=lambda t: track.wheelset_signals(t, SPEED_M_S, delays))
    strokes = np.abs(strokes_by_hand(plant, run.states))
    assert wide.peak_stroke_m == pytest.approx(np.max(strokes), rel=1e-12)
    limit = 0.5 * float(np.max(strokes))
    tight = dataclasses.replace(hardware, implementation=DigitalImplementation(stroke_limit_m=limit))
    narrow, _ = simulate_ride(skyhook, plant, track, dataclasses.replace(config, hardware=tight))
    assert narrow.stroke_limit_fraction == pytest.approx(float(np.mean(np.any(strokes > limit, axis=1))), rel=1e-12)
    assert narrow.beyond_stroke_limit is True
    data = narrow.to_dict()
    assert list(data)[-3:] == ["peak_stroke_m", "stroke_limit_fraction", "beyond_stroke_limit"]
    assert {k: v for k, v in data.items() if "stroke" not in k} == plain.to_dict()  # nothing else changes


@pytest.fixture(scope="module")
def nonlinear_loop(default_vehicle):
    """Skyhook (no anti-windup: its commands do not depend on the limits) on the nonlinear car with
    ideal forces, so that the applied force is the command, delayed."""
    from railcar.dynamics.nonlinear import NonlinearCar
    from railcar.evaluation.nonlinear import NonlinearLoop

    skyhook = SkyhookDesigner().design(build_plant(default_vehicle, 50.0, "wheelset"))
    return NonlinearLoop(NonlinearCar(default_vehicle), 50.0, skyhook, actuator=None)


def _start(loop) -> np.ndarray:
    z = np.zeros(loop.n_states)
    z[loop.car.lateral_dofs[0]] = 2e-3  # the front wheelset 2 mm off centre, on the tread
    return z


def _hand_rate_limited(commands: np.ndarray, force_limit: float, rate_step: float) -> np.ndarray:
    """The applied force of the test's recurrence: clipped, moved by at most ``rate_step`` a sample from
    the one before (zero before the first), applied one sample later."""
    previous, applied = 0.0, np.zeros_like(commands)
    for k, command in enumerate(commands[:-1]):
        value = min(max(command, -force_limit), force_limit)
        previous = previous + min(max(value - previous, -rate_step), rate_step)
        applied[k + 1] = previous
    return applied


@pytest.mark.slow
def test_the_nonlinear_sampled_run_takes_the_python_loop_for_the_new_options(nonlinear_loop, monkeypatch):
    """With a rate limit and a quantisation the compiled run (which has neither) is not taken; the
    Python loop's commands are the controller's on the readings quantised here, and the forces applied
    are those commands through the test's recurrence of the limits. With neither, the compiled run."""
    import railcar.evaluation.nonlinear as nonlinear
    from railcar.controllers.sampled import DigitalController

    assert nonlinear_loop.kernel is not None
    calls = []
    compiled = nonlinear._sampled_compiled
    monkeypatch.setattr(nonlinear, "_sampled_compiled", lambda *a, **k: calls.append(1) or compiled(*a, **k))
    free = nonlinear.simulate_nonlinear_sampled(nonlinear_loop, DigitalImplementation(sensor_noise_rms=0.0), 0.05,
                                                _start(nonlinear_loop))
    assert calls == [1]
    q, rate, h = 2.0e-5, 1.0e4, 1e-3
    assert np.max(np.abs(np.diff(free.applied[:, 0]))) > 2 * rate * h  # the rate limit will act
    options = DigitalImplementation(sensor_noise_rms=0.0, sensor_quantisation=q, force_rate_limit_n_per_s=rate)
    run = nonlinear.simulate_nonlinear_sampled(nonlinear_loop, options, 0.05, _start(nonlinear_loop))
    assert calls == [1]  # not the compiled run
    readings = run.states @ nonlinear_loop.sensor_output.T
    quantised = q * np.round(readings / q)
    assert np.max(np.abs(quantised - readings)) > 0.4 * q
    replay = DigitalController(nonlinear_loop.controller.realization, options)
    expected = np.array([replay.step(y)[0] for y in quantised])
    scale = np.max(np.abs(expected))
    np.testing.assert_allclose(run.commanded, expected, rtol=1e-12, atol=1e-9 * scale)
    for i in range(expected.shape[1]):
        np.testing.assert_allclose(run.applied[:, i], _hand_rate_limited(expected[:, i], 1.0e4, rate * h),
                                   rtol=0, atol=1e-9 * scale)
