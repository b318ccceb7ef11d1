"""Issue 21, item 3: the force rate limit and the sensor quantisation of the digital implementation,
both off by default. Each is checked against the test's own recurrence: a rate-limited command
written out sample by sample, readings quantised here as ``q * round(y / q)`` after noise drawn
here from the same seeded generator; and with every option off the run is the run without them."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.controllers import SkyhookDesigner, simulate_digital_loop
from railcar.controllers.sampled import (
    DigitalController,
    DigitalImplementation,
    quantise_readings,
    sensor_resolutions,
)
from railcar.dynamics import build_plant
from railcar.errors import DigitalImplementationError, RailcarError
from railcar.lti import StateSpaceRealization

#: A static gain (no state, so the discretisation is the gain itself): the command is -k y.
STATIC = StateSpaceRealization(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[-2.0e4]]), "-k")
#: A first-order lag with an input of its own for the anti-windup: x' = -a x + b y (+ b_aw (l - c)),
#: u = c_out x; its zero-order hold is Ad = exp(-a h), Bd = b (1 - exp(-a h)) / a (written out below).
A_LAG, B_LAG, C_LAG, B_AW = 20.0, 3.0e4, 1.0, 5.0


def _hand_rate_limited(commands: np.ndarray, force_limit: float | None, rate_step: float, delay: int
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The limited command and the applied one, the test's own recurrence: clip to the force limit,
    then move from the previous limited command by at most ``rate_step``; applied ``delay`` later."""
    previous = 0.0
    limited = np.zeros_like(commands)
    for k, command in enumerate(commands):
        value = command if force_limit is None else min(max(command, -force_limit), force_limit)
        value = previous + min(max(value - previous, -rate_step), rate_step)
        limited[k] = previous = value
    applied = np.concatenate([np.zeros(delay), limited[:len(commands) - delay]])
    return limited, applied


@pytest.mark.parametrize("delay", [0, 1, 2])
def test_a_rate_limited_step_command_is_the_hand_written_recurrence(delay):
    """A step in the measurement asks for -20 kN at once; with a 10 kN force limit and 1 MN/s at
    1 kHz (1 kN a sample) the command ramps by 1 kN a sample to the limit, and is applied ``delay``
    samples later: the test's recurrence, sample for sample."""
    h, rate, limit = 1e-3, 1.0e6, 1.0e4
    implementation = DigitalImplementation(sample_rate_hz=1 / h, delay_samples=delay, force_limit_n=limit,
                                           force_rate_limit_n_per_s=rate)
    controller = DigitalController(STATIC, implementation)
    steps = np.array([0.0] * 3 + [1.0] * 20 + [0.2] * 20 + [-1.0] * 30)
    results = [controller.step(np.array([y])) for y in steps]
    command, limited, applied = (np.array([r[i][0] for r in results]) for i in range(3))
    np.testing.assert_array_equal(command, -2.0e4 * steps)  # before the limits
    expected_limited, expected_applied = _hand_rate_limited(-2.0e4 * steps, limit, rate * h, delay)
    np.testing.assert_allclose(limited, expected_limited, rtol=0, atol=1e-9)  # sums of 1 kN steps
    np.testing.assert_allclose(applied, expected_applied, rtol=0, atol=1e-9)
    assert np.max(np.abs(np.diff(limited))) <= rate * h * (1 + 1e-12)
    assert limited[3 + 9] == pytest.approx(-limit) and limited[3 + 8] == pytest.approx(-9e3)  # ten samples to it


def test_without_a_force_limit_the_rate_limit_alone_acts():
    h, rate = 1e-3, 2.5e5
    implementation = DigitalImplementation(sample_rate_hz=1 / h, delay_samples=1, force_limit_n=None,
                                           force_rate_limit_n_per_s=rate)
    controller = DigitalController(STATIC, implementation)
    steps = np.concatenate([np.ones(100), -np.ones(100)])
    limited = np.array([controller.step(np.array([y]))[1][0] for y in steps])
    expected, _ = _hand_rate_limited(-2.0e4 * steps, None, rate * h, 1)
    np.testing.assert_allclose(limited, expected, rtol=0, atol=1e-8)
    assert limited[79] == pytest.approx(-2.0e4)  # 20 kN at 250 N a sample: 80 samples


def test_the_anti_windup_sees_the_rate_limited_command():
    """The lag with an anti-windup input, ``l`` the command after both limits: below them its state moves
    by ``Bd y``; held, ``x' = -a x + b y + B_aw (l - c x)`` exactly discretised, the test's recurrence."""
    h, rate, limit = 1e-3, 1.0e5, 8.0e3  # 100 N a sample: 80 samples to the limit, the lag asks for it in 20
    lag = StateSpaceRealization(np.array([[-A_LAG]]), np.array([[B_LAG]]), np.array([[C_LAG]]), np.zeros((1, 1)),
                                "lag")
    implementation = DigitalImplementation(sample_rate_hz=1 / h, delay_samples=1, force_limit_n=limit,
                                           force_rate_limit_n_per_s=rate)
    controller = DigitalController(lag, implementation, np.array([[B_AW]]))
    decay = np.exp(-A_LAG * h)
    gain_y = B_LAG * (1 - decay) / A_LAG
    x, previous = 0.0, 0.0
    measured = np.concatenate([np.full(150, 20.0), np.full(250, -20.0)])  # 30 kN asked: beyond the limit
    reached_rate, reached_limit = False, False
    for y in measured:
        command, limited, _ = controller.step(np.array([y]))
        expected_command = C_LAG * x
        expected_limited = min(max(expected_command, -limit), limit)
        expected_limited = previous + min(max(expected_limited - previous, -rate * h), rate * h)
        reached_rate |= abs(expected_limited - previous) == pytest.approx(rate * h)
        reached_limit |= abs(expected_limited) == limit
        assert command[0] == pytest.approx(expected_command, rel=1e-9, abs=1e-6)
        assert limited[0] == pytest.approx(expected_limited, rel=1e-9, abs=1e-6)
        if expected_limited == expected_command:
            x = decay * x + gain_y * y
        else:
            rate_held = A_LAG + B_AW * C_LAG
            held_decay = np.exp(-rate_held * h)
            x = held_decay * x + (1 - held_decay) / rate_held * (B_LAG * y + B_AW * expected_limited)
        previous = expected_limited
    assert reached_rate and reached_limit


def test_quantised_readings_are_q_round_y_over_q():
    readings = np.array([1.26e-6, -3.49e-6, 0.0, 7.0e-4, 2.5e-3])
    steps = np.array([1e-6, 1e-6, 1e-6, 0.0, 2e-3])
    expected = [1e-6 * round(1.26), -1e-6 * 3, 0.0, 7.0e-4, 2e-3 * round(1.25)]  # 0: read exactly
    np.testing.assert_allclose(quantise_readings(readings, steps), expected, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(quantise_readings(readings, np.zeros(5)), readings)


def test_the_resolutions_by_kind_follow_the_noise_option(default_vehicle):
    """One number is the displacement's; angles and velocities scale with it as the default noise does
    (1 um : 10 urad : 0.1 mm/s); a mapping gives them by unit; a sequence one per output."""
    plant = build_plant(default_vehicle, 300 / 3.6, ["y_1", "alpha_b1", "y_1_dot", "alpha_b1_dot"])
    q = 7.63e-7
    np.testing.assert_allclose(sensor_resolutions(plant, DigitalImplementation(sensor_quantisation=q)),
                               [q, 10 * q, 100 * q, 100 * q], rtol=1e-12)
    by_unit = DigitalImplementation(sensor_quantisation={"rad": 2e-6, "m": 1e-6})
    np.testing.assert_array_equal(sensor_resolutions(plant, by_unit), [1e-6, 2e-6, 0.0, 0.0])
    per_output = DigitalImplementation(sensor_quantisation=[1e-6, 2e-6, 3e-6, 4e-6])
    np.testing.assert_array_equal(sensor_resolutions(plant, per_output), [1e-6, 2e-6, 3e-6, 4e-6])
    np.testing.assert_array_equal(sensor_resolutions(plant, DigitalImplementation()), np.zeros(4))
    with pytest.raises(DigitalImplementationError, match="3 sensor quantisation steps for 4"):
        sensor_resolutions(plant, DigitalImplementation(sensor_quantisation=[1e-6] * 3))
    assert hash(by_unit) == hash(DigitalImplementation(sensor_quantisation={"m": 1e-6, "rad": 2e-6}))
    assert by_unit.to_dict()["sensor_quantisation_si"] == {"m": 1e-6, "rad": 2e-6}


@pytest.fixture(scope="module")
def skyhook(default_vehicle):
    plant = build_plant(default_vehicle, 300 / 3.6, "wheelset")
    return SkyhookDesigner().design(plant)


def _disturbance(t: np.ndarray) -> np.ndarray:
    return 3.0e4 * np.column_stack([np.sin(2 * np.pi * f * t) for f in (1.3, 2.1, 3.7, 5.3)])


def test_the_loop_reads_the_noisy_outputs_quantised(skyhook):
    """The commands of the run with a coarse quantisation (50 um on the wheelsets) are those of the
    controller fed ``q * round((C x + n) / q)``, with ``x`` the run's states and ``n`` the noise drawn here
    from the implementation's seeded generator; and they differ from the unquantised run's."""
    q, sigma, seed = 5.0e-5, 2.0e-6, 4
    implementation = DigitalImplementation(sensor_quantisation=q, sensor_noise_rms=sigma, seed=seed,
                                           force_limit_n=None)
    run = simulate_digital_loop(skyhook, 0.3, _disturbance, implementation)
    plant = skyhook.plant
    count = run.time.size
    noise = np.random.default_rng(seed).standard_normal((count, len(plant.output_names))) * sigma
    readings = run.states @ plant.C.T + noise
    quantised = q * np.round(readings / q)
    assert np.max(np.abs(quantised - readings)) > 0.4 * q  # the step matters
    replay = DigitalController(skyhook.realization, implementation)
    commands = np.array([replay.step(y)[0] for y in quantised])
    ran = np.column_stack([run.signal(f"u_cmd_{i}") for i in range(1, 5)])
    np.testing.assert_allclose(ran, commands, rtol=1e-12, atol=1e-9 * np.max(np.abs(commands)))
    exact = simulate_digital_loop(skyhook, 0.3, _disturbance, DigitalImplementation(
        sensor_noise_rms=sigma, seed=seed, force_limit_n=None))
    assert not np.allclose(exact.signal("u_cmd_1"), run.signal("u_cmd_1"), rtol=1e-3, atol=0)


def test_the_loop_applies_the_rate_limited_command(skyhook):
    """A rate limit tight enough to act: every applied force moves by at most rate * h a sample, and
    the applied forces are the test's recurrence (force limit, rate limit, one sample of delay) of the
    commands the controller gives on the run's readings (skyhook has no anti-windup: its commands do
    not depend on the limits)."""
    h, rate = 1e-3, 2.0e4  # 20 N a sample: the free loop moves by up to 80 N
    implementation = DigitalImplementation(force_rate_limit_n_per_s=rate, sensor_noise_rms=0.0)
    run = simulate_digital_loop(skyhook, 0.3, _disturbance, implementation)
    applied = np.column_stack([run.signal(f"u_{i}") for i in range(1, 5)])
    assert np.max(np.abs(np.diff(applied, axis=0))) <= rate * h * (1 + 1e-12)
    free = simulate_digital_loop(skyhook, 0.3, _disturbance, DigitalImplementation(sensor_noise_rms=0.0))
    assert np.max(np.abs(np.diff(free.signal("u_1")))) > 2 * rate * h  # the limit acts
    replay = DigitalController(skyhook.realization, DigitalImplementation(force_limit_n=None, sensor_noise_rms=0.0))
    raw = np.array([replay.step(y)[0] for y in run.states @ skyhook.plant.C.T])
    for i in range(4):
        _, expected = _hand_rate_limited(raw[:, i], 1.0e4, rate * h, 1)
        np.testing.assert_allclose(applied[:, i], expected, rtol=0, atol=1e-9 * np.max(np.abs(raw)))


def test_with_every_option_off_the_run_is_the_run_without_them(skyhook):
    """The options given as None are the options absent, bit for bit, with a noisy, force-limited loop."""
    base = DigitalImplementation(sensor_noise_rms=1e-6, seed=2, force_limit_n=2e3)
    off = DigitalImplementation(sensor_noise_rms=1e-6, seed=2, force_limit_n=2e3, force_rate_limit_n_per_s=None,
                                sensor_quantisation=None, stroke_limit_m=None)
    a = simulate_digital_loop(skyhook, 0.3, _disturbance, base)
    b = simulate_digital_loop(skyhook, 0.3, _disturbance, off)
    assert np.max(np.abs(a.signal("u_cmd_1"))) == 2e3  # the limit acts
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.outputs, b.outputs)
    assert a.output_names == b.output_names


@pytest.mark.parametrize(("settings", "message"), [
    ({"force_rate_limit_n_per_s": 0.0}, "force rate limit .N/s. must be positive, got 0.0"),
    ({"force_rate_limit_n_per_s": -5.0}, "force rate limit .N/s. must be positive, got -5.0"),
    ({"force_rate_limit_n_per_s": float("inf")}, "force rate limit"),
    ({"stroke_limit_m": 0.0}, "actuator stroke limit .m. must be positive, got 0.0"),
    ({"stroke_limit_m": "30 mm"}, "actuator stroke limit"),
    ({"sensor_quantisation": 0.0}, "sensor quantisation .m. must be positive, got 0.0"),
    ({"sensor_quantisation": [1e-6, -1e-6]}, "sensor quantisation must be positive, got -1e-06"),
    ({"sensor_quantisation": []}, "at least one resolution"),
    ({"sensor_quantisation": {"mm": 1e-3}}, "unknown signal kind 'mm'"),
    ({"sensor_quantisation": {"rad": 0.0}}, "quantisation of the rad signals .rad. must be positive, got 0.0"),
])
def test_bad_values_are_refused_by_name(settings, message):
    with pytest.raises(DigitalImplementationError, match=message) as caught:
        DigitalImplementation(**settings)
    assert isinstance(caught.value, RailcarError)


def test_the_options_are_in_the_record():
    data = DigitalImplementation(force_rate_limit_n_per_s=1e6, sensor_quantisation=7.63e-7,
                                 stroke_limit_m=0.03).to_dict()
    assert (data["force_rate_limit_n_per_s"], data["sensor_quantisation_si"], data["stroke_limit_m"]) == (
        1e6, 7.63e-7, 0.03)
    off = DigitalImplementation().to_dict()
    assert off["force_rate_limit_n_per_s"] is off["sensor_quantisation_si"] is off["stroke_limit_m"] is None
