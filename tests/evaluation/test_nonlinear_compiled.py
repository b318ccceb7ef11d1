"""The compiled loop and its integrators (railcar.dynamics.compiled_loop) against what they replace:
the loop on the numpy car (``NonlinearCar(vehicle, compiled=False)``: the loop's own numpy code) and
scipy's ``solve_ivp`` (RK45, DOP853) run on its rates, the algorithms the compiled integrators write
out step for step.

Tolerances: the rates and Jacobians to 1e-12 of each block's largest value (as
tests/dynamics/test_kernel.py says why). The integrations to 1e-9 of the largest state: the same
steps (the same number of evaluations is checked) on rates that differ by rounding, over spans where
the motion does not amplify it; on a hunting car in flange contact a perturbation of 1e-14 of the
start grows to 3e-4 in 0.5 s under scipy's RK45 itself (the step-size control meets the contact's
kinks; on the tables, every 50 um), so those runs are compared over 0.05 s (0.01 s on
the tables).
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from railcar.dynamics.assembly import N_DOF
from railcar.dynamics.nonlinear import NonlinearCar
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.evaluation.nonlinear import (
    HELD_METHOD,
    NonlinearLoop,
    SpeedRamp,
    simulate_nonlinear,
    simulate_nonlinear_sampled,
)
from railcar.studies.designs import design_controller
from railcar.vehicle import VehicleParameters
from tests.dynamics.test_kernel import AGREEMENT, profile_car, rows_close, two_stage_car

SPEED_M_S = 80.0
#: Agreement of the compiled integrators with scipy's on the same equations (module docstring).
INTEGRATION_AGREEMENT = 1e-9


@pytest.fixture(scope="module")
def vehicle():
    return VehicleParameters.default()


@pytest.fixture(scope="module")
def lqg(vehicle):
    return design_controller("lqg", vehicle, SPEED_M_S, DEFAULT_HARDWARE)


@pytest.fixture(scope="module")
def pair(vehicle):
    return NonlinearCar(vehicle), NonlinearCar(vehicle, compiled=False)


def loops(pair, controller=None, **options):
    return tuple(NonlinearLoop(car, SPEED_M_S, controller, **options) if controller is not None
                 else NonlinearLoop(car, SPEED_M_S) for car in pair)


def flanging_state(car: NonlinearCar, n: int, seed: int = 3, size: float = 9e-3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    z = np.zeros(n)
    z[:N_DOF] = rng.uniform(-1, 1, N_DOF) * size
    z[car.lateral_dofs[0]] = car.contact.flange_clearance + 1e-3
    z[N_DOF:2 * N_DOF] = rng.uniform(-1, 1, N_DOF) * 0.1
    z[2 * N_DOF:] = rng.uniform(-1, 1, n - 2 * N_DOF) * 1e-3
    return z


def blocks_close(a: np.ndarray, b: np.ndarray, edges: list[int], tolerance: float = AGREEMENT) -> bool:
    return all(np.max(np.abs(a[lo:hi] - b[lo:hi]), initial=0.0) <= tolerance * np.max(np.abs(b[lo:hi]), initial=0.0)
               for lo, hi in itertools.pairwise(edges))


def loop_edges(loop: NonlinearLoop) -> list[int]:
    return [0, N_DOF, 2 * N_DOF, loop.car.n_states, loop._n_plant, loop.n_states]


@pytest.mark.parametrize("case", ["passive", "actuators", "ideal forces", "no limit"])
def test_loop_rates_and_jacobians_equal_the_numpy_loop(pair, lqg, case):
    options = {"passive": None, "actuators": {"actuator": DEFAULT_HARDWARE.actuator, "force_limit_n": 2e3},
               "ideal forces": {"actuator": None, "force_limit_n": 2e3}, "no limit": {}}[case]
    fast, slow = loops(pair, None if options is None else lqg, **(options or {}))
    assert fast.kernel is not None and slow.kernel is None
    rng = np.random.default_rng(21)
    at_limit = 0
    for k in range(8):
        z = flanging_state(fast.car, fast.n_states, seed=k, size=2e-3 * (k + 1))
        z[fast.car.n_states:] = rng.normal(size=fast.n_states - fast.car.n_states) * 1e3 * (k + 1)
        speed = float(rng.uniform(20.0, 100.0))
        edges = loop_edges(fast)
        assert blocks_close(fast.rates_at_speed(0.0, z, speed), slow.rates_at_speed(0.0, z, speed), edges)
        assert rows_close(fast.jacobian_at_speed(0.0, z, speed), slow.jacobian_at_speed(0.0, z, speed))
        for a, b in zip(fast.rates_jacobian_and_speed_derivative(0.0, z, speed),
                        slow.rates_jacobian_and_speed_derivative(0.0, z, speed), strict=True):
            assert blocks_close(a, b, edges) if a.ndim == 1 else rows_close(a, b)
        if fast.controller is not None:
            command = fast.commanded_force(0.0, z)
            at_limit += int(np.any(np.abs(command) >= 2e3))
            held = rng.normal(size=4) * 1e3
            plant = z[:fast._n_plant]
            assert blocks_close(fast.held_rates(0.0, plant, held), slow.held_rates(0.0, plant, held), edges[:-1])
            assert rows_close(fast.held_jacobian(0.0, plant), slow.held_jacobian(0.0, plant))
    if case in ("actuators", "ideal forces"):
        assert at_limit  # some states hold channels at the limit: the limit's slope is checked


def test_a_loop_the_kernel_does_not_know_runs_the_numpy_way(pair):
    car = pair[0]
    assert NonlinearLoop(car, lambda t: 80.0).kernel is None  # a speed that is no SpeedRamp
    assert NonlinearLoop(car, 80.0, track=lambda t: np.zeros(4)).kernel is None
    assert NonlinearLoop(car, 80.0, disturbance=lambda t: np.zeros(4)).kernel is None
    assert NonlinearLoop(car, SpeedRamp(80.0, 0.5, 60.0)).kernel is not None


def test_speed_ramp_is_the_ramp_it_says():
    ramp = SpeedRamp(100.0, 0.5, 60.0)
    assert ramp(0.0) == 100.0 and ramp(10.0) == 95.0 and ramp(200.0) == 60.0
    assert np.array_equal(ramp.at(np.array([0.0, 10.0, 200.0])), [100.0, 95.0, 60.0])
    assert SpeedRamp(70.0)(1e9) == 70.0


def scipy_rk45(loop: NonlinearLoop, duration: float, z0: np.ndarray, rtol: float = 1e-6):
    """What simulate_nonlinear did with method RK45: solve_ivp on the loop's rates."""
    count = max(1, round(duration / 1e-3))
    times = np.arange(count + 1) * (duration / count)
    return solve_ivp(loop.rates, (0.0, duration), z0, method="RK45", t_eval=times, rtol=rtol,
                     atol=loop.absolute_tolerance(rtol), max_step=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("case", ["tread, 2 s", "flange, 0.05 s", "ramp, 0.05 s", "maxwell dampers, 1 s",
                                  "profiles, 0.01 s"])
def test_compiled_rk45_is_scipys_rk45(vehicle, case):
    source = {"maxwell dampers, 1 s": two_stage_car, "profiles, 0.01 s": profile_car}.get(case, lambda: vehicle)()
    car, reference = NonlinearCar(source), NonlinearCar(source, compiled=False)
    on_tread = case.split(",")[0] in ("tread", "maxwell dampers")
    # on the tread: 50 m/s, below the nonlinear critical speed, from a millimetre (the motion dies out)
    speed = SpeedRamp(90.0, 2.0, 85.0) if case.startswith("ramp") else 50.0 if on_tread else SPEED_M_S
    fast, slow = NonlinearLoop(car, speed), NonlinearLoop(reference, speed)
    duration = float(case.split(", ")[1][:-2])
    z0 = flanging_state(car, car.n_states)
    if on_tread:
        z0 = flanging_state(car, car.n_states, size=1e-3) * 0.1
        z0[car.lateral_dofs[0]] = 1e-3
    run = simulate_nonlinear(fast, duration, z0, method="RK45")
    expected = scipy_rk45(slow, duration, z0)
    assert np.array_equal(run.time, expected.t)
    assert run.rhs_evaluations == expected.nfev  # the same steps
    scale = np.max(np.abs(expected.y), axis=1)
    assert np.max(np.abs(run.states - expected.y.T) / np.maximum(scale, 1e-300)) <= INTEGRATION_AGREEMENT


@pytest.mark.slow
@pytest.mark.parametrize("delay", [0, 1, 2])
def test_compiled_sampled_run_is_the_python_loop_of_samples(vehicle, lqg, delay):
    """The whole sampled run in one compiled call against the sample-by-sample loop of
    simulate_nonlinear_sampled on the numpy car (DigitalController.step, then scipy's RK45 per period)."""
    implementation = dataclasses.replace(DEFAULT_HARDWARE.implementation, delay_samples=delay, force_limit_n=4e3)
    fast, slow = loops((NonlinearCar(vehicle), NonlinearCar(vehicle, compiled=False)), lqg,
                       actuator=DEFAULT_HARDWARE.actuator)
    z0 = flanging_state(fast.car, fast.car.n_states)
    run = simulate_nonlinear_sampled(fast, implementation, 0.2, z0)
    expected = simulate_nonlinear_sampled(slow, implementation, 0.2, z0)
    assert HELD_METHOD == "RK45" and run.rhs_evaluations == expected.rhs_evaluations
    assert np.max(np.abs(expected.commanded)) > 4e3  # the limit acts
    for name in ("states", "commanded", "applied"):
        a, b = getattr(run, name), getattr(expected, name)
        assert np.max(np.abs(a - b)) <= INTEGRATION_AGREEMENT * np.max(np.abs(b)), name


@pytest.mark.slow
def test_compiled_shooting_flow_is_scipys_dop853(vehicle):
    """One flow of the shooting (the orbit, its monodromy matrix, the speed derivative, the wheelset
    displacements at 400 times) against scipy's DOP853 on the numpy loop, as periodic._flow runs it, over
    5 ms from flange contact (module docstring: by 10 ms a perturbation of 1e-14 of the start gives
    scipy itself 3e-7 in the monodromy matrix)."""
    from railcar.evaluation.periodic import _flow

    fast, slow = (NonlinearLoop(car, SPEED_M_S) for car in (NonlinearCar(vehicle),
                                                             NonlinearCar(vehicle, compiled=False)))
    z0 = flanging_state(fast.car, fast.n_states)
    for a, b in zip(_flow(fast, z0, 5e-3, SPEED_M_S), _flow(slow, z0, 5e-3, SPEED_M_S), strict=True):
        assert np.max(np.abs(a - b)) <= INTEGRATION_AGREEMENT * np.max(np.abs(b))
