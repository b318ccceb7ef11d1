"""Controllers on real hardware: the exact sampled loop and the figures, each against a
time-domain simulation of the same loop (a different code path: sample by sample)."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.controllers import (
    ConstrainedSlidingDesigner,
    DigitalImplementation,
    LQGDesigner,
    PassiveDesigner,
    SkyhookDesigner,
    SlidingManifoldDesigner,
    sampled_loop,
    simulate_digital_loop,
)
from railcar.controllers.base import MIN_DECAY_RATE_PER_S
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator
from railcar.errors import NoFeasibleDesignError
from railcar.evaluation import DEFAULT_HARDWARE, loop_response
from railcar.evaluation.hardware import MARGIN_FREQUENCIES, paper_disturbance
from railcar.lti import delay_margin

SPEED = 300 / 3.6

def no_disturbance(t):
    return np.zeros((len(t), 4))


@pytest.fixture(scope="module")
def actuated(default_vehicle):
    return build_plant(default_vehicle, SPEED, "wheelset", Actuator(20.0))


@pytest.mark.slow
@pytest.mark.parametrize("band_hz", [None, 50.0])
def test_noise_force_from_lyapunov_equals_a_long_simulation(actuated, band_hz):
    """The rms force the sensor noise causes, exact from the discrete Lyapunov equation, against the
    rms of a 100 s seeded simulation (1e5 samples): within 3 %."""
    controller = LQGDesigner().design(actuated)
    implementation = DigitalImplementation(1000.0, delay_samples=1, force_limit_n=None, sensor_noise_rms=1e-6,
                                           sensor_noise_band_hz=band_hz, seed=11)
    predicted = sampled_loop(controller, implementation).noise_force_rms()
    run = simulate_digital_loop(controller, 100.0, no_disturbance, implementation)
    settled = run.time > 5.0
    simulated = np.array([np.sqrt(np.mean(run.signal(f"u_{i}")[settled] ** 2)) for i in range(1, 5)])
    assert np.all(np.abs(simulated / predicted - 1) < 0.03), (simulated, predicted)


@pytest.mark.slow
def test_delay_margin_is_confirmed_by_simulation_at_090_and_110(actuated):
    """The loop with the same delay in every channel, simulated at a rate 50 times the margin's
    inverse: at 0.9 times the computed margin the response stays at the noise floor, at 1.1 times
    it grows exponentially (rms over the last quarter against the second)."""
    controller = SkyhookDesigner().design(actuated)
    tau, _ = delay_margin(loop_response(controller, actuated), MARGIN_FREQUENCIES)
    assert 0.01 < tau < 0.2
    rate = 50.0 / tau
    kick = {"sensor_noise_rms": 1e-7, "force_limit_n": None, "discretisation": "tustin", "seed": 5}
    growth = {}
    for factor in (0.9, 1.1):
        implementation = DigitalImplementation(rate, delay_samples=round(factor * 50), **kick)
        y = simulate_digital_loop(controller, 400 * tau, no_disturbance, implementation).signal("y_1")
        n = len(y)
        growth[factor] = np.sqrt(np.mean(y[3 * n // 4:] ** 2)) / np.sqrt(np.mean(y[n // 4:n // 2] ** 2))
    assert growth[0.9] < 2.0  # the noise floor: stable
    assert growth[1.1] > 100.0  # growing exponentially: unstable


@pytest.mark.slow
@pytest.mark.parametrize("rate,delay", [(2000.0, 0), (1000.0, 1)])
def test_sampled_loop_grows_at_the_rate_its_spectral_radius_predicts(default_vehicle, rate, delay):
    """The paper's colocated design sampled too slowly: the time-domain loop grows like rho^k."""
    controller = SlidingManifoldDesigner().design(build_plant(default_vehicle, SPEED, "wheelset"))
    implementation = DigitalImplementation(rate, delay_samples=delay, force_limit_n=None, sensor_noise_rms=1e-12)
    radius = sampled_loop(controller, implementation).spectral_radius
    assert radius > 1.0
    steps = int(np.log(1e-1 / 1e-12) / np.log(radius)) // 2  # well before the loop leaves the linear model
    run = simulate_digital_loop(controller, steps / rate, no_disturbance, implementation)
    force = np.max(np.abs(np.column_stack([run.signal(f"u_{i}") for i in range(1, 5)])), axis=1)
    k = np.arange(len(force))
    window = k > len(k) // 2
    slope = np.polyfit(k[window], np.log(force[window] + 1e-300), 1)[0]
    assert slope == pytest.approx(np.log(radius), rel=0.05)


@pytest.mark.slow
def test_a_stable_sampled_loop_stays_bounded(default_vehicle):
    controller = SlidingManifoldDesigner().design(build_plant(default_vehicle, SPEED, "wheelset"))
    implementation = DigitalImplementation(5000.0, delay_samples=0, force_limit_n=None, sensor_noise_rms=1e-9)
    assert sampled_loop(controller, implementation).stable
    run = simulate_digital_loop(controller, 1.0, no_disturbance, implementation)
    assert np.max(np.abs(run.signal("y_1"))) < 1e-8


@pytest.mark.slow
def test_on_the_bogie_sensors_no_constrained_design_decays_fast_enough(default_vehicle):
    """On the bogie sensors the search's best loop at 1 kHz decayed at 0.0011/s (spectral radius
    0.999999): with MIN_DECAY_RATE_PER_S it finds none, and says how far each stage got."""
    with pytest.raises(NoFeasibleDesignError, match=r"decaying at 0.1/s or faster, 0 sampled at 1000 Hz"):
        ConstrainedSlidingDesigner().design(build_plant(default_vehicle, SPEED, "bogie"))


@pytest.mark.slow
def test_a_sliding_manifold_design_runs_at_1_khz_with_a_sample_of_delay(default_vehicle):
    """Under the default hardware (20 Hz actuator, 1 kHz, one sample of delay, 10 kN, micrometre noise)
    the constrained search finds a design on the wheelset sensors; the time-domain digital loop on the
    paper's disturbance confirms it stays bounded, and it does better than the passive car."""
    hardware = DEFAULT_HARDWARE
    plant = build_plant(default_vehicle, SPEED, "wheelset")
    controller = ConstrainedSlidingDesigner().design(plant)
    assert controller.nu > controller.rho - 1 and controller.search["feasible"] > 0
    actuated = hardware.plant(plant)
    loop = sampled_loop(controller, hardware.implementation, actuated)
    assert loop.decay_rate_per_s >= MIN_DECAY_RATE_PER_S and np.max(loop.noise_force_rms()) <= 1e3
    unit = paper_disturbance(actuated, 5.0, 0)
    forces = lambda t: unit(t) * 2e4  # noqa: E731 (about the paper's 5 mm on the passive car)
    run = simulate_digital_loop(controller, 5.0, forces, hardware.implementation, actuated)
    passive = simulate_digital_loop(PassiveDesigner().design(actuated), 5.0, forces, hardware.implementation)
    controlled, uncontrolled = (np.sqrt(np.mean(r.signal("y_1") ** 2)) for r in (run, passive))
    assert controlled < uncontrolled
