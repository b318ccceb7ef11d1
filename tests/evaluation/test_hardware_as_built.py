"""The hardware as built (issue 21, defects 2, 5 and 6; issue 20's typed results): the disturbance of
the performance run, the margins of the sampled loop that runs, and a decay required of "stable".

Each figure is checked against something railcar does not compute for it: the passive car's peak
by scipy's ``lsim`` on the same disturbance; the sampled delay margin by closing the sampled loop,
built here from scipy's matrix exponential and ``cont2discrete``, with whole samples of extra
delay; the sampled disk margin by python-control's ``disk_margins`` on the loop discretised by
python-control; the slowest mode by the plant's own eigenvalues."""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from railcar.controllers import (
    DigitalImplementation,
    PassiveDesigner,
    SkyhookDesigner,
    SlidingManifoldDesigner,
    minimum_sample_rate,
    sampled_loop,
)
from railcar.controllers.base import MIN_DECAY_RATE_PER_S
from railcar.dynamics import build_plant, wheelset_delays
from railcar.dynamics.actuator import Actuator
from railcar.evaluation import DEFAULT_HARDWARE, Hardware, practical_figures
from railcar.evaluation.hardware import LoopPerformance
from railcar.excitation import BandLimitedNoise, wheelset_signals
from railcar.lti.margins import sampled_frequencies

SPEED = 300 / 3.6
#: The paper's target: the passive car's front wheelset peaks at 5 mm.
TARGET_M = 5.0e-3
#: The passive car's peak from scipy's exact first-order-hold simulation and from railcar's digital
#: loop on the same samples of the same disturbance: two exact discretisations of the same system,
#: so they agree to rounding; 1e-6 leaves room for the matrix exponentials' rounding only.
PEAK_RTOL = 1.0e-6


@pytest.fixture(scope="module")
def wheelset_plant(default_vehicle):
    return build_plant(default_vehicle, SPEED, "wheelset")


@pytest.fixture(scope="module")
def actuated(wheelset_plant):
    return wheelset_plant.with_actuator(Actuator(20.0))


# --------------------------------------------------------------------------- defect 2: the disturbance
@pytest.mark.slow
@pytest.mark.parametrize("rate_hz", [500.0, 1000.0, 2500.0])
def test_the_passive_car_peaks_at_the_target_at_every_sample_rate(default_vehicle, wheelset_plant, rate_hz):
    """At 2.5 kHz the passive car peaked at 1.47 mm, not 5 mm (the scale drawn at 1 ms, the run at the
    sample interval). Now the run through the digital loop peaks at the target at 500 Hz, 1 kHz and
    2.5 kHz, and scipy's lsim of the passive car on the disturbance built here (the paper's band-limited
    noise held at 1 ms, delayed from wheelset to wheelset, sampled at the rate) times the reported scale
    peaks at the target too."""
    duration = 4.0
    hardware = Hardware(implementation=DigitalImplementation(rate_hz))
    passive = PassiveDesigner().design(wheelset_plant)
    figures = practical_figures(passive, hardware, duration_s=duration, seed=3, rate_search=False)
    performance = figures.performance
    assert isinstance(performance, LoopPerformance)
    assert performance.front_wheelset_peak_displacement_m == pytest.approx(TARGET_M, rel=PEAK_RTOL)

    h = 1.0 / rate_hz
    time = h * np.arange(math.floor(duration / h + 1e-9) + 1)
    noise = BandLimitedNoise(duration, seed=3, noise_interval=1.0e-3)
    forces = wheelset_signals(noise, time, wheelset_delays(default_vehicle, SPEED))
    y_1 = list(wheelset_plant.performance_names).index("y_1")
    system = scipy.signal.StateSpace(wheelset_plant.A, wheelset_plant.B_disturbance,
                                     wheelset_plant.C_performance[[y_1]],
                                     wheelset_plant.D_performance_disturbance[[y_1]])
    _, y, _ = scipy.signal.lsim(system, forces * performance.disturbance_scale_n, time, interp=True)
    assert np.max(np.abs(y)) == pytest.approx(TARGET_M, rel=PEAK_RTOL)


# --------------------------------------------------------------------------- issue 20: typed results
@pytest.mark.slow
def test_the_performance_is_a_typed_result_with_the_fraction_of_time_at_the_limit(actuated):
    """``LoopPerformance`` holds the figures the dict held (same keys in ``to_dict``) and the fraction
    of the samples at which an actuator's command is at the force limit, counted here from the run."""
    skyhook = SkyhookDesigner().design(actuated.with_actuator(None))
    free = practical_figures(skyhook, Hardware(implementation=DigitalImplementation(force_limit_n=None)),
                             plant=actuated, duration_s=2.0, rate_search=False)
    assert free.performance.fraction_at_force_limit == 0.0 and free.performance.force_limit_reached is False
    limit = 0.3 * free.performance.peak_control_force_n
    limited = practical_figures(skyhook, Hardware(implementation=DigitalImplementation(force_limit_n=limit)),
                                plant=actuated, duration_s=2.0, rate_search=False)
    commands = np.column_stack([limited.run.signal(f"u_cmd_{i}") for i in range(1, 5)])
    at_limit = np.max(np.mean(np.abs(commands) >= limit, axis=0))
    assert 0.0 < at_limit < 1.0
    assert limited.performance.fraction_at_force_limit == at_limit
    assert limited.performance.force_limit_reached is True
    assert dataclasses.is_dataclass(limited.performance)
    with pytest.raises(dataclasses.FrozenInstanceError):
        limited.performance.fraction_at_force_limit = 0.0  # type: ignore[misc]
    data = limited.to_dict()["performance"]
    assert set(data) >= {"front_wheelset_peak_displacement_m", "front_wheelset_rms_displacement_m",
                         "car_rms_lateral_acceleration_m_s2", "car_peak_lateral_acceleration_m_s2",
                         "control_force_rms_n", "peak_control_force_n", "force_limit_reached",
                         "disturbance_scale_n", "fraction_at_force_limit"}
    applied = np.column_stack([limited.run.signal(f"u_{i}") for i in range(1, 5)])
    assert data["control_force_rms_n"] == pytest.approx(np.max(np.sqrt(np.mean(applied**2, axis=0))), rel=1e-12)


# --------------------------------------------------------------------------- defect 5: margins as built
def sampled_radius(plant, realization, implementation: DigitalImplementation, delay_samples: int) -> float:
    """The spectral radius of the sampled loop built here: the plant's input held over a sample
    (scipy ``expm`` of the augmented matrix), the controller by scipy ``cont2discrete`` (zero-order
    hold or Tustin), and ``delay_samples`` commands in flight."""
    h = implementation.sample_time
    n, r = plant.A.shape[0], plant.B.shape[1]
    exponential = scipy.linalg.expm(np.block([[plant.A, plant.B], [np.zeros((r, n + r))]]) * h)
    Phi, Gamma = exponential[:n, :n], exponential[:n, n:]
    method = {"zoh": "zoh", "tustin": "bilinear"}[implementation.discretisation]
    if realization.order:
        Ad, Bd, Cd, Dd = scipy.signal.cont2discrete((realization.A, realization.B, realization.C, realization.D), h,
                                                    method=method)[:4]
    else:
        Ad, Bd, Cd, Dd = np.zeros((0, 0)), np.zeros((0, plant.C.shape[0])), np.zeros((r, 0)), realization.D
    nc, d, C = Ad.shape[0], delay_samples, plant.C
    size = n + nc + d * r
    M = np.zeros((size, size))
    M[n:n + nc, :n], M[n:n + nc, n:n + nc] = Bd @ C, Ad
    if d == 0:
        M[:n, :n], M[:n, n:n + nc] = Phi + Gamma @ Dd @ C, Gamma @ Cd
    else:
        first = n + nc  # the command computed this sample, applied d samples later
        M[:n, :n], M[:n, size - r:] = Phi, Gamma
        M[first:first + r, :n], M[first:first + r, n:n + nc] = Dd @ C, Cd
        for j in range(1, d):
            M[first + j * r:first + (j + 1) * r, first + (j - 1) * r:first + j * r] = np.eye(r)
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def check_delay_margin_by_closing_the_loop(figures, plant, realization, implementation) -> None:
    """The reported margin in samples m: with ceil(m) - 1 extra samples the loop is stable, with
    ceil(m) it is not."""
    margin = figures.delay_margin_samples
    assert figures.delay_margin_s == pytest.approx(margin * implementation.sample_time, rel=1e-12)
    below = math.ceil(margin) - 1
    assert figures.delay_margin_whole_samples == below
    d = implementation.delay_samples
    assert sampled_radius(plant, realization, implementation, d + below) < 1.0
    assert sampled_radius(plant, realization, implementation, d + below + 1) > 1.0


@pytest.mark.slow
@pytest.mark.parametrize("implementation", [DigitalImplementation(1000.0),
                                            DigitalImplementation(500.0, delay_samples=2, discretisation="tustin")],
                         ids=["1kHz-zoh-1", "500Hz-tustin-2"])
def test_the_sampled_delay_margin_is_confirmed_by_closing_the_loop(actuated, implementation):
    skyhook = SkyhookDesigner().design(actuated.with_actuator(None))
    figures = practical_figures(skyhook, Hardware(implementation=implementation), plant=actuated, duration_s=0.5,
                                rate_search=False)
    assert figures.sampled_verdict == "stable"
    check_delay_margin_by_closing_the_loop(figures, actuated, skyhook.realization, implementation)
    assert figures.continuous_delay_margin_s is not None  # kept, and named as the continuous controller's


@pytest.mark.slow
def test_the_constrained_wheelset_design_reports_its_margins_as_built(default_vehicle, wheelset_plant):
    """The constrained wheelset design was reported at 13.7 ms (its continuous controller's margin) and
    is stable to 50 ms as built: the headline margin is now the sampled loop's, confirmed by closing it."""
    from railcar.controllers import ConstrainedSlidingDesigner

    controller = ConstrainedSlidingDesigner().design(wheelset_plant)
    plant = DEFAULT_HARDWARE.plant(wheelset_plant)
    figures = practical_figures(controller, DEFAULT_HARDWARE, plant=plant, duration_s=0.5, rate_search=False)
    check_delay_margin_by_closing_the_loop(figures, plant, controller.realization, DEFAULT_HARDWARE.implementation)
    assert figures.continuous_delay_margin_s < 0.5 * figures.delay_margin_s


@pytest.mark.slow
def test_the_sampled_disk_margin_equals_python_controls_on_the_discretised_loop(actuated):
    """The loop broken at the actuators, discretised by python-control (zero-order hold of plant and
    controller, the computation delay as z^-d): its disk margin by ``control.disk_margins`` on the
    same grid, against the reported one."""
    skyhook = SkyhookDesigner().design(actuated.with_actuator(None))
    implementation = DigitalImplementation(1000.0, delay_samples=1)
    figures = practical_figures(skyhook, Hardware(implementation=implementation), plant=actuated, duration_s=0.5,
                                rate_search=False)
    h, r = implementation.sample_time, actuated.B.shape[1]
    plant = control.c2d(control.ss(actuated.A, actuated.B, actuated.C, 0), h, "zoh")
    real = skyhook.realization
    controller = control.c2d(control.ss(real.A, real.B, real.C, real.D), h, "zoh")
    delay = control.ss(np.zeros((r, r)), np.eye(r), np.eye(r), np.zeros((r, r)), h)  # z^-1 on every channel
    loop = -(delay * controller * plant)
    # python-control evaluates a state-space response by Laub's method (slycot tb05ad), which on this loop
    # as built (metres against newtons) is off by 100 % at 0.3 rad/s; a diagonal similarity (scipy's
    # matrix_balance) leaves the transfer function as it is and brings it to 1e-7.
    _, T = scipy.linalg.matrix_balance(loop.A, permute=False, separate=False)
    T_inv = np.linalg.inv(T)
    loop = control.ss(T_inv @ loop.A @ T, T_inv @ loop.B, loop.C @ T, loop.D, h)
    frequencies = sampled_frequencies(h)
    alpha, _, _ = control.disk_margins(loop, frequencies)
    assert figures.disk_margin == pytest.approx(alpha, rel=1e-5)  # the response to 1e-7 (above), mu to its solver
    # the loop response railcar evaluates is python-control's at z = exp(j w h)
    response = sampled_loop(skyhook, implementation, actuated).loop_response()
    for w in (0.3, 30.0, 3000.0):
        expected = loop(np.exp(1j * w * h))
        assert np.max(np.abs(response(w) - expected)) < 1e-6 * np.max(np.abs(expected))


# --------------------------------------------------------------------------- defect 6: decay required
def test_a_loop_decaying_slower_than_the_limit_is_too_slow_not_stable(wheelset_plant):
    """The passive car's sampled loop decays exactly at its slowest pole's rate (exp(A h) maps s to
    exp(s h)): with the limit just above that rate it is too slow (not stable, no figures run), just
    below it stable, and its slowest mode's time constant is 1 / that rate."""
    plant = wheelset_plant.with_actuator(Actuator(20.0))
    decay = -float(np.max(np.linalg.eigvals(plant.A).real))
    assert decay > 0.0
    passive = PassiveDesigner().design(plant)
    slow = practical_figures(passive, DEFAULT_HARDWARE, plant=plant, duration_s=0.2, rate_search=False,
                             min_decay_rate_per_s=1.01 * decay)
    assert slow.sampled_verdict == "too slow" and slow.sampled_stable is False and slow.to_dict()["stable"] is False
    assert slow.performance is None and "too slow" in slow.note
    assert slow.sampled_decay_rate_per_s == pytest.approx(decay, rel=1e-9)
    assert slow.slowest_time_constant_s == pytest.approx(1.0 / decay, rel=1e-9)
    fine = practical_figures(passive, DEFAULT_HARDWARE, plant=plant, duration_s=0.2, rate_search=False,
                             min_decay_rate_per_s=0.99 * decay)
    assert fine.sampled_verdict == "stable" and fine.sampled_stable is True and fine.performance is not None
    assert fine.to_dict()["min_decay_rate_per_s"] == 0.99 * decay


def test_the_default_decay_limit_is_the_one_the_search_uses(wheelset_plant):
    import inspect

    default = inspect.signature(practical_figures).parameters["min_decay_rate_per_s"].default
    assert default == MIN_DECAY_RATE_PER_S == 0.1


def test_the_minimum_sample_rate_asks_for_the_decay(wheelset_plant):
    """The passive car decays at its slowest pole's rate at every sample rate: a limit below it leaves
    the lowest rate scanned, a limit above it no rate."""
    plant = wheelset_plant.with_actuator(Actuator(20.0))
    decay = -float(np.max(np.linalg.eigvals(plant.A).real))
    passive = PassiveDesigner().design(plant)
    assert minimum_sample_rate(passive, plant=plant, lowest_hz=10.0, highest_hz=1e4,
                               min_decay_rate_per_s=0.99 * decay) == pytest.approx(10.0)
    assert minimum_sample_rate(passive, plant=plant, lowest_hz=10.0, highest_hz=1e4,
                               min_decay_rate_per_s=1.01 * decay) is None


def test_the_sampled_loop_says_stable_too_slow_or_unstable(wheelset_plant):
    """The verdicts and the time constant of :class:`SampledLoop` against its spectral radius."""
    plant = wheelset_plant.with_actuator(Actuator(20.0))
    passive = sampled_loop(PassiveDesigner().design(plant), DigitalImplementation(1000.0), plant)
    rate = -math.log(passive.spectral_radius) * 1000.0
    assert passive.verdict(0.5 * rate) == "stable" and passive.verdict(2.0 * rate) == "too slow"
    assert passive.time_constant_s == pytest.approx(1.0 / rate, rel=1e-12)
    paper = SlidingManifoldDesigner().design(wheelset_plant)
    unstable = sampled_loop(paper, DigitalImplementation(1000.0), plant)
    assert unstable.spectral_radius > 1.0 and unstable.verdict() == "unstable" and unstable.time_constant_s is None


@pytest.mark.slow
def test_the_bogie_loop_at_spectral_radius_0_999998921_is_too_slow(default_vehicle):
    """The bogie loop the constrained search chose before it asked for the decay (nu = 7, sliding poles
    at -20 rad/s, eps = 0.0305 s): spectral radius 0.999998921 at 1 kHz, a slowest mode of
    1 / (-ln(0.999998921) * 1000) = 927 s. It was "stable"; it is too slow."""
    plant = DEFAULT_HARDWARE.plant(build_plant(default_vehicle, SPEED, "bogie"))
    base = SlidingManifoldDesigner(nu=7, sliding_poles=[-20.0] * 5, eps=1.0, proceed=True).design(plant)
    controller = base.with_eps(0.030454960396664742)
    figures = practical_figures(controller, DEFAULT_HARDWARE, plant=plant, duration_s=0.5, rate_search=False)
    assert figures.spectral_radius == pytest.approx(0.999998921, abs=2e-9)
    assert figures.sampled_verdict == "too slow" and not figures.sampled_stable and figures.performance is None
    expected = 1.0 / (-math.log(figures.spectral_radius) * 1000.0)
    assert 900.0 < expected < 950.0
    assert figures.slowest_time_constant_s == pytest.approx(expected, rel=1e-9)
