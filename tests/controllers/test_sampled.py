"""The digital implementation: sampling, saturation, actuator lag and sensor noise."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.controllers import DigitalImplementation, SlidingManifoldDesigner, sampled_loop, simulate_digital_loop
from railcar.dynamics import build_plant, wheelset_delays
from railcar.dynamics.actuator import Actuator
from railcar.errors import DigitalImplementationError
from railcar.excitation import BandLimitedNoise, wheelset_signals
from railcar.lti import simulate_system

SPEED = 300 / 3.6
DURATION = 0.5


@pytest.fixture(scope="module")
def setup(default_vehicle):
    controller = SlidingManifoldDesigner().design(build_plant(default_vehicle, SPEED, "wheelset"))
    noise = BandLimitedNoise(DURATION, seed=0, noise_interval=1e-5)
    delays = wheelset_delays(default_vehicle, SPEED)
    return controller, (lambda t: wheelset_signals(noise, t, delays) * 1e4)


#: The paper's ideal digital controller: no computation delay, no force limit, no noise.
IDEAL = {"delay_samples": 0, "force_limit_n": None, "sensor_noise_rms": 0.0}


def digital(setup, actuator=None, **settings):
    controller, disturbance = setup
    plant = controller.plant.with_actuator(actuator) if actuator is not None else None
    return simulate_digital_loop(controller, DURATION, disturbance, DigitalImplementation(**(IDEAL | settings)),
                                 plant=plant)


@pytest.mark.slow
def test_sampled_loop_tends_to_the_continuous_one(setup):
    controller, disturbance = setup
    t = 1e-5 * np.arange(round(DURATION / 1e-5) + 1)
    continuous = simulate_system(controller.closed_loop(), t, {"disturbance": disturbance(t)}).signal("y_1")
    errors = []
    for rate in (2.5e4, 5e4):  # both divide the 1e5 Hz reference grid
        result = digital(setup, sample_rate_hz=rate)
        step = round(1e5 / rate)
        reference = continuous[::step][:len(result.time)]
        errors.append(np.max(np.abs(result.signal("y_1") - reference)) / np.max(np.abs(reference)))
    # A zero-order hold is a first-order approximation: doubling the rate halves the error.
    assert 1.6 < errors[0] / errors[1] < 2.5


@pytest.mark.slow
def test_too_slow_a_sample_rate_is_reported(setup):
    with pytest.raises(DigitalImplementationError, match="diverges"):
        digital(setup, sample_rate_hz=1000.0)


@pytest.mark.slow
def test_saturation_limits_the_force(setup):
    free = digital(setup, sample_rate_hz=2e4)
    limit = 0.5 * np.max(np.abs(free.signal("u_1")))
    limited = digital(setup, sample_rate_hz=2e4, force_limit_n=limit)
    assert np.max(np.abs(limited.signal("u_1"))) <= limit * (1 + 1e-12)
    assert np.max(np.abs(limited.signal("u_cmd_1"))) <= limit * (1 + 1e-12)
    assert np.max(np.abs(limited.signal("y_1"))) > np.max(np.abs(free.signal("y_1")))


@pytest.mark.slow
def test_actuator_lag(setup):
    ideal = digital(setup, sample_rate_hz=2e4)
    fast = digital(setup, sample_rate_hz=2e4, actuator=Actuator(bandwidth_hz=1 / (2 * np.pi * 1e-7)))
    # A lag 500 times shorter than the sample period changes nothing visible...
    assert np.max(np.abs(fast.signal("y_1") - ideal.signal("y_1"))) < 1e-2 * np.max(np.abs(ideal.signal("y_1")))
    # ... and a longer one is exactly the first-order response tau f_dot = u_cmd - f to the held
    # command: f_(k+1) = a f_k + (1 - a) u_cmd,k with a = exp(-h / tau), for every sample.
    tau, h = 2e-4, 1 / 2e4
    slow = digital(setup, sample_rate_hz=2e4, actuator=Actuator(bandwidth_hz=1 / (2 * np.pi * tau)))
    applied, commanded = slow.signal("f_1"), slow.signal("u_1")
    a = np.exp(-h / tau)
    predicted = a * applied[:-1] + (1 - a) * commanded[:-1]
    assert np.max(np.abs(applied[1:] - predicted)) < 1e-9 * np.max(np.abs(applied))
    assert np.max(np.abs(applied - commanded)) > 0.01 * np.max(np.abs(commanded))  # the lag is visible


@pytest.mark.slow
def test_sensor_noise_is_seeded(setup):
    a = digital(setup, sample_rate_hz=2e4, sensor_noise_rms=1e-6, seed=1)
    b = digital(setup, sample_rate_hz=2e4, sensor_noise_rms=1e-6, seed=1)
    c = digital(setup, sample_rate_hz=2e4, sensor_noise_rms=1e-6, seed=2)
    assert np.array_equal(a.signal("u_1"), b.signal("u_1"))
    assert not np.array_equal(a.signal("u_1"), c.signal("u_1"))


@pytest.mark.parametrize("settings", [{"sample_rate_hz": 0.0}, {"sample_rate_hz": 1e3, "force_limit_n": -1.0},
                                      {"delay_samples": -1}, {"delay_samples": 0.5}, {"discretisation": "foh"},
                                      {"prewarp_hz": 600.0}, {"sensor_noise_rms": "1e-6"}])
def test_bad_settings_are_refused(settings):
    with pytest.raises(DigitalImplementationError):
        DigitalImplementation(**settings)


@pytest.mark.slow
@pytest.mark.parametrize("rate,stable", [(2000.0, False), (5000.0, True)])
def test_sampled_loop_spectral_radius_agrees_with_the_digital_simulation(setup, rate, stable):
    """The exported sampled controller's check (eigenvalues of the exact discrete loop) against the
    sample-by-sample simulation of the same loop: diverging where the spectral radius is above 1."""
    controller, _ = setup
    sampled = sampled_loop(controller, DigitalImplementation(rate, **IDEAL))
    assert sampled.stable is stable
    quiet = lambda t: np.zeros((len(t), 4))  # noqa: E731
    kick = DigitalImplementation(sample_rate_hz=rate, **(IDEAL | {"sensor_noise_rms": 1e-9, "seed": 3}))
    if stable:
        result = simulate_digital_loop(controller, 2.0, quiet, kick)
        assert np.max(np.abs(result.signal("y_1")[-100:])) < 1e-6
    else:
        with pytest.raises(DigitalImplementationError, match="diverges"):
            simulate_digital_loop(controller, 20.0, quiet, kick)


@pytest.mark.slow
def test_tustin_with_prewarping_matches_the_continuous_response_at_its_frequency(setup):
    """The prewarped bilinear map is exact at the prewarp frequency (and only there)."""
    from railcar.controllers import SkyhookDesigner
    from railcar.controllers.sampled import discretise_controller

    controller = SkyhookDesigner().design(setup[0].plant)
    real = controller.realization
    implementation = DigitalImplementation(1000.0, discretisation="tustin", prewarp_hz=80.0)
    Ad, Bd, Cd, Dd = discretise_controller(real, implementation)
    w, h = 2 * np.pi * 80.0, 1e-3
    z = np.exp(1j * w * h)
    discrete = Cd @ np.linalg.solve(z * np.eye(Ad.shape[0]) - Ad, Bd) + Dd
    assert np.allclose(discrete, real.frequency_response(1j * w), rtol=1e-9)
    plain = discretise_controller(real, DigitalImplementation(1000.0, discretisation="tustin"))
    away = plain[2] @ np.linalg.solve(z * np.eye(Ad.shape[0]) - plain[0], plain[1]) + plain[3]
    assert not np.allclose(away, real.frequency_response(1j * w), rtol=1e-3)


def test_matched_poles_and_zeros_channel_by_channel(setup, default_vehicle):
    from railcar.controllers import LQGDesigner, SkyhookDesigner
    from railcar.controllers.sampled import discretise_controller

    controller = SkyhookDesigner().design(setup[0].plant)
    matched = DigitalImplementation(1000.0, discretisation="matched")
    Ad, Bd, Cd, Dd = discretise_controller(controller.realization, matched)
    poles = np.linalg.eigvals(Ad)
    assert np.allclose(np.sort(poles.real), np.exp(-2 * np.pi * 50.0 * 1e-3), rtol=1e-9)  # z = exp(s h)
    z = np.exp(1j * 2 * np.pi * 1.0 * 1e-3)  # at 1 Hz the matched controller equals the continuous one
    discrete = Cd @ np.linalg.solve(z * np.eye(Ad.shape[0]) - Ad, Bd) + Dd
    assert np.allclose(discrete, controller.realization.frequency_response(2j * np.pi), rtol=2e-2)
    coupled = LQGDesigner().design(build_plant(default_vehicle, SPEED, "bogie"))
    with pytest.raises(DigitalImplementationError, match="couples its channels"):
        discretise_controller(coupled.realization, DigitalImplementation(1000.0, discretisation="matched"))


@pytest.mark.slow
def test_an_exported_sampled_controller_closes_the_loop_from_the_file_alone(tmp_path, capsys, default_vehicle):
    """From `railcar design --export` and `railcar export`, with numpy only: the same spectral radius."""
    import json

    from railcar.cli import main

    assert main(["design", "--controllers", "lqg", "--actuator-bandwidth", "20", "--export",
                 str(tmp_path / "c.json")]) == 0
    capsys.readouterr()
    data = json.loads((tmp_path / "c.json").read_text())
    plant = build_plant(default_vehicle, SPEED, "wheelset", Actuator(20.0))
    h, d = data["sample_time_s"], data["delay_samples"]
    import scipy.linalg

    n, r = plant.A.shape[0], 4
    exponential = scipy.linalg.expm(np.block([[plant.A, plant.B], [np.zeros((r, n + r))]]) * h)
    Phi, Gamma = exponential[:n, :n], exponential[:n, n:]
    Ad, Bd, Cd, Dd = (np.array(data[k]) for k in ("Ad", "Bd", "Cd", "Dd"))
    nc = Ad.shape[0]
    assert d == 1 and data["actuator_order"] == 1 and data["actuator_bandwidth_hz"] == 20.0
    M = np.zeros((n + nc + r, n + nc + r))  # x, x_c, the command computed one sample earlier
    M[:n, :n], M[:n, n + nc:] = Phi, Gamma
    M[n:n + nc, :n], M[n:n + nc, n:n + nc] = Bd @ plant.C, Ad
    M[n + nc:, :n], M[n + nc:, n:n + nc] = Dd @ plant.C, Cd
    assert np.max(np.abs(np.linalg.eigvals(M))) == pytest.approx(data["sampled_loop_spectral_radius"], rel=1e-9)


@pytest.mark.parametrize(("rate_hz", "delay_samples"), [(1000.0, 1), (2500.0, 3), (500.0, 0)])
def test_the_input_delay_is_the_mean_lag_of_a_delayed_held_ramp(rate_hz, delay_samples):
    """A ramp sampled every h, delayed ``delay_samples`` samples and held lags the ramp, on average
    over a period, by the delay a continuous design is given (``input_delay_s``)."""
    implementation = DigitalImplementation(sample_rate_hz=rate_hz, delay_samples=delay_samples)
    h = 1.0 / rate_hz
    t = 10 * h + (np.arange(100_000) + 0.5) * (10 * h / 100_000)  # ten whole periods, at the midpoints of a fine grid
    held = (np.floor(t / h) - delay_samples) * h  # the ramp's sample, d samples old, held over the period
    assert np.mean(t - held) == pytest.approx(implementation.input_delay_s, rel=1e-4)
