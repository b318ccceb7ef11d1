"""The simulation engine against python-control and scipy, stiff systems, batches, named results."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.signal

from railcar.controllers import SlidingManifoldDesigner
from railcar.dynamics import build_plant, wheelset_delays
from railcar.errors import SimulationError
from railcar.excitation import BandLimitedNoise, wheelset_signals
from railcar.lti import (
    discretize,
    propagate,
    propagate_systems,
    simulate_linear_system,
    time_grid,
)

SPEED = 300 / 3.6


def relative_difference(a, b):
    return float(np.max(np.max(np.abs(a - b), axis=0) / np.max(np.abs(b), axis=0)))


@pytest.fixture(scope="module")
def bogie_loop(default_vehicle):
    """The 50-state non-colocated closed loop that the experiment simulates."""
    controller = SlidingManifoldDesigner().design(build_plant(default_vehicle, SPEED, "bogie"))
    return controller.closed_loop().matrices(inputs=("disturbance",), outputs=("measured", "control", "performance"))


@pytest.fixture(scope="module")
def disturbance(default_vehicle):
    dt = 1e-4
    t = dt * np.arange(20001)
    noise = BandLimitedNoise(t[-1], seed=2, noise_interval=dt)
    return t, wheelset_signals(noise, t, wheelset_delays(default_vehicle, SPEED)) * 1e4


@pytest.mark.slow
def test_engine_agrees_with_forced_response_and_lsim(bogie_loop, disturbance):
    A, B, C, D, _, _ = bogie_loop
    t, U = disturbance
    ours = simulate_linear_system(A, B, C, D, t, U).outputs
    theirs = control.forced_response(control.ss(A, B, C, D), t, U.T).outputs.T
    _, lsim, _ = scipy.signal.lsim((A, B, C, D), U, t, interp=True)
    assert A.shape == (50, 50)
    assert relative_difference(ours, theirs) < 1e-9
    assert relative_difference(ours, lsim) < 1e-9


def well_conditioned_system(n=30, m=3, p=5, seed=0):
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    A = Q @ np.diag(-rng.uniform(0.5, 50.0, n)) @ Q.T  # normal, so regrouped products round alike
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))


@pytest.mark.slow
def test_chunked_recurrence_equals_the_plain_one():
    """The chunked recurrence only regroups the products of x_(k+1) = Phi x_k + forcing; on a
    well-conditioned system both orders round alike. (On the strongly non-normal bogie loop two
    correct orders differ by about 1e-10, as forced_response and lsim do between themselves.)"""
    A, B, C, D = well_conditioned_system()
    rng = np.random.default_rng(3)
    t = 1e-3 * np.arange(20001)
    U = rng.standard_normal((len(t), 3))
    system = discretize(A, B, t[1] - t[0])
    states, outputs = propagate(system, U, output_matrix=C, feedthrough=D)
    reference = np.zeros_like(states)
    forcing = U[:-1] @ system.Gamma_0.T + U[1:] @ system.Gamma_1.T
    for k in range(len(t) - 1):
        reference[k + 1] = system.Phi @ reference[k] + forcing[k]
    assert relative_difference(states, reference) < 1e-12
    assert relative_difference(outputs, reference @ C.T + U @ D.T) < 1e-12


@pytest.mark.parametrize("hold", ["zoh", "foh"])
@pytest.mark.parametrize("samples", [1, 2, 3, 17, 64, 65, 1000, 4097])
def test_every_grid_and_chunk_length_equals_the_plain_recurrence(hold, samples):
    """Grids shorter than a chunk, a chunk longer than the grid, grids that fill the groups of
    chunks exactly and ones that leave them ragged, batches of signals, a start state: the
    regrouped recurrence gives the plain one's states and outputs in each case."""
    A, B, C, D = well_conditioned_system(n=7, m=2, p=3, seed=4)
    rng = np.random.default_rng(samples)
    system = discretize(A, B, 1e-3, hold)
    U = rng.standard_normal((3, samples, 2))
    x0 = rng.standard_normal((3, 7))
    reference = np.zeros((3, samples, 7))
    reference[:, 0] = x0
    for k in range(samples - 1):
        reference[:, k + 1] = (reference[:, k] @ system.Phi.T + U[:, k] @ system.Gamma_0.T
                               + U[:, k + 1] @ system.Gamma_1.T)
    for chunk_length in (1, 2, 3, 7, 16, 64, 256):
        states, outputs = propagate(system, U, x0=x0, output_matrix=C, feedthrough=D, chunk_length=chunk_length)
        assert relative_difference(states.reshape(-1, 7), reference.reshape(-1, 7)) < 1e-12
        assert relative_difference(outputs.reshape(-1, 3), (reference @ C.T + U @ D.T).reshape(-1, 3)) < 1e-12
        _, single = propagate(system, U[1], x0=x0[1], output_matrix=C, return_states=False,
                              chunk_length=chunk_length, feedthrough=D)
        assert relative_difference(single, outputs[1]) < 1e-12


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_stiff_system_stays_exact(hold):
    """Poles at -1e5 and -1 rad/s with dt = 1e-3: the fast mode is 100 time constants per step, yet
    the step response equals the analytic one at every sample (an explicit integrator would blow up)."""
    A = np.diag([-1e5, -1.0])
    B = np.array([[1e5], [1.0]])
    C = np.eye(2)
    t = time_grid(2.0, 1e-3)
    result = simulate_linear_system(A, B, C, np.zeros((2, 1)), t, np.ones((len(t), 1)), hold=hold)
    expected = np.column_stack([1 - np.exp(-1e5 * t), 1 - np.exp(-t)])
    expected[0] = 0.0  # a constant input is the same under both holds
    assert np.max(np.abs(result.outputs[1:] - expected[1:])) < 1e-12
    assert np.all(np.isfinite(result.states))


def test_first_order_hold_is_exact_for_piecewise_linear_inputs(bogie_loop):
    """With a piecewise-linear input, halving the step must not change the samples."""
    A, B, C, D, _, _ = bogie_loop
    rng = np.random.default_rng(0)
    t = 1e-3 * np.arange(501)
    U = np.cumsum(rng.standard_normal((len(t), 4)), axis=0) * 100
    fine = 5e-4 * np.arange(1001)
    U_fine = np.column_stack([np.interp(fine, t, U[:, k]) for k in range(4)])
    coarse = simulate_linear_system(A, B, C, D, t, U).outputs
    halved = simulate_linear_system(A, B, C, D, fine, U_fine).outputs[::2]
    assert relative_difference(coarse, halved) < 1e-8


def test_batches_of_signals_and_systems_equal_single_runs():
    A, B, C, _D = well_conditioned_system()
    rng = np.random.default_rng(1)
    U = rng.standard_normal((5, 700, 3))
    system = discretize(A, B, 1e-3)
    _, batch = propagate(system, U, output_matrix=C)
    for k in range(5):
        _, single = propagate(system, U[k], output_matrix=C)
        assert relative_difference(batch[k], single) < 1e-12
    other = discretize(A * 1.01, B, 1e-3)
    both = propagate_systems([system, other], U[0], [C, C])
    assert relative_difference(both[1], propagate(other, U[0], output_matrix=C)[1]) < 1e-12


def test_named_results_and_csv(bogie_loop, tmp_path):
    A, B, C, D, inputs, outputs = bogie_loop
    t = time_grid(0.1, 1e-3)
    result = simulate_linear_system(A, B, C, D, t, np.ones((len(t), 4)), output_names=outputs, input_names=inputs)
    assert result.output("u_1").shape == t.shape and result.input("d_1")[0] == 1.0
    result.to_csv(tmp_path / "run.csv", columns=["u_1", "car_lateral_acceleration"])
    lines = (tmp_path / "run.csv").read_text().splitlines()
    assert lines[0] == "time_s,u_1,car_lateral_acceleration" and len(lines) == len(t) + 1
    with pytest.raises(SimulationError, match="no signal"):
        result.signal("nothing")


def test_bad_grids_and_inputs_are_refused():
    A, B, C, D = -np.eye(1), np.eye(1), np.eye(1), np.zeros((1, 1))
    with pytest.raises(SimulationError, match="even"):
        simulate_linear_system(A, B, C, D, np.array([0.0, 0.1, 0.3]), np.zeros((3, 1)))
    for bad in (np.nan, np.inf, -np.inf):
        with pytest.raises(SimulationError, match="non-finite"):
            simulate_linear_system(A, B, C, D, np.array([0.0, 0.1, 0.2]), np.array([[0.0], [bad], [1.0]]))
    with pytest.raises(SimulationError, match="hold"):
        discretize(A, B, 0.1, "cubic")
    with pytest.raises(SimulationError, match="positive"):
        time_grid(-1.0, 0.1)
    for chunk_length, named in ((0, "at least 1, got 0"), (257, "257 must be at most 256"), (2.5, "float 2.5"),
                                (True, "bool True")):
        with pytest.raises(SimulationError, match=f"chunk length .*{named}"):
            propagate(discretize(A, B, 0.1), np.zeros((3, 1)), chunk_length=chunk_length)


def test_propagate_returns_named_states_and_outputs():
    """A typed result where it crosses a module (issue 20): ``Propagation(states, outputs)``, a named
    tuple, so that ``states, outputs = propagate(...)`` still unpacks; each field against scipy's
    dlsim of the same zero-order-hold system, ``None`` where it was not asked for."""
    from railcar.lti import Propagation

    A, B, C, D = well_conditioned_system(n=6, m=2, p=3, seed=5)
    rng = np.random.default_rng(6)
    U = rng.standard_normal((200, 2))
    system = discretize(A, B, 1e-3, "zoh")
    result = propagate(system, U, output_matrix=C, feedthrough=D)
    assert isinstance(result, Propagation) and isinstance(result, tuple) and result._fields == ("states", "outputs")
    _, expected_outputs, expected_states = scipy.signal.dlsim((system.Phi, system.Gamma_0, C, D, 1e-3), U)
    assert relative_difference(result.states, expected_states) < 1e-10
    assert relative_difference(result.outputs, expected_outputs) < 1e-10
    states, outputs = result
    assert states is result.states and outputs is result.outputs
    only_outputs = propagate(system, U, output_matrix=C, return_states=False)
    assert only_outputs.states is None  # and no feedthrough given: C x alone
    assert relative_difference(only_outputs.outputs, expected_outputs - U @ D.T) < 1e-10
    assert propagate(system, U, return_states=False) == Propagation(None, None)
