"""LQG designed for the track, switched on in a hunting car: its commands held at the force limit.

The defect: the digital controller held its anti-windup correction ``B_aw (limited - command)`` over
the sample period (forward Euler on the loop ``B_aw C``). The design's observer has the input delay's
Pade (about 2000 1/s) and the roll-off weight (6283 1/s) in its model, so with every channel at the
limit the held controller's state grew by 5.07 a sample while the continuous one (the estimator,
``exp((A - L C) h)``, radius 0.99923) decays: from the hunting car the command overflowed, the run
stopped ("step size less than spacing", t = 0.435 s) and every ``robustness --nonlinear`` row of lqg
said ``failed``. Each held set's step is now the exact discretisation of the controller with those
channels held (:attr:`railcar.controllers.sampled.DigitalController.steps`).

References the code does not compute: scipy's ``solve_ivp`` on the continuous held controller; the
estimator's matrices of the design, discretised here with ``scipy.linalg.expm``; the numpy car
(``NonlinearCar(compiled=False)``, scipy's RK45 per period through ``DigitalController.step``) against
the compiled loop of the search.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from railcar.controllers.sampled import DigitalController, DigitalImplementation
from railcar.dynamics.nonlinear import NonlinearCar
from railcar.evaluation.nonlinear import NonlinearLoop, simulate_nonlinear_sampled
from railcar.lti import StateSpaceRealization
from railcar.studies.designs import design_controller
from railcar.studies.hunting import measure_motion, search_nonlinear_critical
from railcar.studies.ride import design_track_named
from railcar.studies.robustness import RobustnessConfig, nonlinear_critical_speed
from railcar.vehicle import VehicleParameters

#: One step of the controller against an integration to rtol 1e-12: agreement to 1e-9 of the state
#: (the matrix exponential and the integrator's own error, far below any difference of method).
STEP_AGREEMENT = 1e-9
#: The compiled and the numpy car agree on a limit cycle's amplitude to 1 %: the passive hunting start
#: they are switched on in differs by 0.5 % between them (6 s of flange contact amplify rounding).
AMPLITUDE_AGREEMENT = 0.01


def _controller(seed: int = 1) -> tuple[StateSpaceRealization, np.ndarray]:
    """A stable coupled controller (6 states, 3 sensors, 2 commands) with a fast anti-windup loop."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(6, 6)) * 300.0
    A -= (np.max(np.linalg.eigvals(A).real) + 50.0) * np.eye(6)
    realization = StateSpaceRealization(A, rng.normal(size=(6, 3)), rng.normal(size=(2, 6)),
                                        rng.normal(size=(2, 3)) * 0.1, "test controller")
    return realization, rng.normal(size=(6, 2)) * 2000.0


def test_each_held_set_steps_as_the_continuous_controller_with_those_channels_held():
    """x' = A x + B y + B_aw,S (limited_S - C_S x - D_S y), y and limited held over the period."""
    realization, gain = _controller()
    h = 1e-3
    rng = np.random.default_rng(2)
    seen = set()
    for _ in range(40):
        x0, sensed = rng.normal(size=6), rng.normal(size=3)
        command = realization.C @ x0 + realization.D @ sensed
        limit = float(np.sort(np.abs(command))[rng.integers(0, 2)] * 0.999)  # one or both channels held
        implementation = DigitalImplementation(sample_rate_hz=1 / h, delay_samples=0, force_limit_n=limit)
        digital = DigitalController(realization, implementation, gain)
        digital.state = x0.copy()
        _, limited, _ = digital.step(sensed)
        held = limited != command
        seen.add(tuple(held))
        B_aw = gain[:, held]

        def rates(t, x, held=held, B_aw=B_aw, limited=limited, sensed=sensed):
            own = realization.C[held] @ x + realization.D[held] @ sensed
            return realization.A @ x + realization.B @ sensed + B_aw @ (limited[held] - own)

        expected = solve_ivp(rates, (0.0, h), x0, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
        assert np.max(np.abs(digital.state - expected)) <= STEP_AGREEMENT * np.max(np.abs(expected))
    assert {(True, False), (False, True), (True, True)} <= seen


@pytest.fixture(scope="module")
def vehicle():
    return VehicleParameters.default()


@pytest.fixture(scope="module")
def config():
    return RobustnessConfig(nonlinear=True)


@pytest.fixture(scope="module")
def lqg_for_the_track(vehicle, config):
    return design_controller("lqg@wheelset", vehicle, config.design_speed_m_s, config.hardware,
                             design_track_named(config.design_track))


def test_lqg_for_the_track_at_the_limit_is_its_estimator_driven_by_the_applied_force(lqg_for_the_track, config):
    """Every channel held: x_(k+1) = exp((A - L C) h) x_k + int_0^h exp((A - L C) s) ds (L y_k + B_u limited_k),
    from the design's own A, L, C_y, B_u, K; a state giving 20 kN and more on each channel."""
    m = lqg_for_the_track.matrices
    implementation = config.hardware.implementation
    h, limit = implementation.sample_time, implementation.force_limit_n
    A_e = m["A"] - m["L"] @ m["C_y"]
    n, p, r = A_e.shape[0], m["L"].shape[1], m["B_u"].shape[1]
    M = np.zeros((n + p + r, n + p + r))
    M[:n, :n], M[:n, n:n + p], M[:n, n + p:] = A_e, m["L"], m["B_u"]
    E = scipy.linalg.expm(M * h)
    rng = np.random.default_rng(0)
    x0 = np.linalg.lstsq(-m["K"], rng.choice([-1.0, 1.0], r) * rng.uniform(2.0, 5.0, r) * limit, rcond=None)[0]
    sensed = rng.normal(size=p) * 1e-3
    digital = DigitalController(lqg_for_the_track.realization, implementation, lqg_for_the_track.anti_windup)
    digital.state = x0.copy()
    command, limited, _ = digital.step(sensed)
    assert np.all(np.abs(command) > 2.0 * limit)
    expected = E[:n, :n] @ x0 + E[:n, n:n + p] @ sensed + E[:n, n + p:] @ limited
    assert np.max(np.abs(digital.state - expected)) <= STEP_AGREEMENT * np.max(np.abs(expected))
    held_radius = np.max(np.abs(np.linalg.eigvals(digital.steps[0][-1])))
    assert held_radius == pytest.approx(np.max(np.abs(np.linalg.eigvals(E[:n, :n]))), rel=1e-9)
    assert held_radius < 1.0


@pytest.mark.slow
def test_from_the_hunting_car_the_compiled_and_the_numpy_car_reach_the_same_motion(vehicle, config,
                                                                                  lqg_for_the_track):
    """At 500 km/h (the top of the search) LQG cannot hold the hunting car with 10 kN: a limit cycle in
    flange contact; at 300 km/h it brings it to rest. The compiled loop and the numpy car say the same."""
    from railcar.evaluation.nonlinear import simulate_nonlinear
    from railcar.studies.hunting import OUTPUT_DT_S, PASSIVE_METHOD, hunting_mode_state

    search = config.hunting_config()
    hardware = search.hardware
    motions = {}
    for compiled in (True, False):
        car = NonlinearCar(vehicle, compiled=compiled)
        start = simulate_nonlinear(NonlinearLoop(car, search.to_m_s), search.settle_s,
                                   hunting_mode_state(vehicle, car, search.to_m_s), output_dt_s=OUTPUT_DT_S,
                                   method=PASSIVE_METHOD).final_state
        for speed in (search.to_m_s, config.design_speed_m_s):
            loop = NonlinearLoop(car, speed, lqg_for_the_track, actuator=hardware.actuator,
                                 force_limit_n=hardware.implementation.force_limit_n)
            run = simulate_nonlinear_sampled(loop, hardware.implementation, search.settle_s + search.measure_s, start)
            motions[compiled, speed] = measure_motion(run, speed, search.measure_s)
    top, design = search.to_m_s, config.design_speed_m_s
    assert motions[True, top].hunting and motions[False, top].hunting
    assert motions[True, top].flange_contact_fraction > 0.5 and motions[False, top].flange_contact_fraction > 0.5
    assert motions[True, top].amplitude_m == pytest.approx(motions[False, top].amplitude_m, rel=AMPLITUDE_AGREEMENT)
    assert motions[True, design].state == motions[False, design].state == "rest"


@pytest.mark.slow
def test_the_robustness_row_of_lqg_for_the_track_is_a_critical_speed_the_numpy_car_confirms(
        vehicle, config, lqg_for_the_track):
    """The row is a result, not ``failed``; the branch's last hunting speed and the one below it, run
    again on the numpy car from the states the search started them from, hunt and come to rest."""
    row = nonlinear_critical_speed(vehicle, lqg_for_the_track, config)
    assert row["nonlinear_critical_status"] == "bracketed" and "nonlinear_error" not in row
    found = search_nonlinear_critical(vehicle, config.hunting_config(), lqg_for_the_track)
    assert row["nonlinear_critical_speed_m_s"] == found.critical_speed_m_s
    last = max(k for k, cycle in enumerate(found.branch) if cycle.hunting)
    assert 0 < last < len(found.branch) - 1
    search = config.hunting_config()
    hardware = search.hardware
    car = NonlinearCar(vehicle, compiled=False)
    for k, hunting in ((last, True), (last + 1, False)):
        speed = found.branch[k].speed_m_s
        loop = NonlinearLoop(car, speed, lqg_for_the_track, actuator=hardware.actuator,
                             force_limit_n=hardware.implementation.force_limit_n)
        run = simulate_nonlinear_sampled(loop, hardware.implementation, search.settle_s + search.measure_s,
                                         found.states[k - 1])
        assert measure_motion(run, speed, search.measure_s).hunting is hunting
