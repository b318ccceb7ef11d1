"""The compiled nonlinear car (railcar.dynamics.kernel) against the numpy reference it replaces
(``NonlinearCar(vehicle, compiled=False)``, the code of the equations as they were written first):
rates, exact Jacobian, speed derivative and wheel-rail signals over random states, speeds and tracks,
on both contact geometries, both creep laws, with and without two-stage Maxwell dampers.

Tolerance: 1e-12 of the largest value of each block compared (the displacement rates, the
accelerations, the strokes; each row of a Jacobian). A block's values are sums of terms much larger
than some of them (an acceleration is the difference of suspension and contact forces), and the two
codes add the terms in different orders: their rounding is relative to the terms, not to each sum.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railcar.dynamics.assembly import N_DOF
from railcar.dynamics.nonlinear import NonlinearCar
from railcar.errors import SimulationError
from railcar.vehicle import VehicleParameters
from railcar.vehicle.contact import ContactParameters
from tests.conftest import random_vehicle

#: Relative agreement of the compiled and the numpy code (module docstring).
AGREEMENT = 1e-12


def two_stage_car() -> VehicleParameters:
    """manchester_c0 with two-stage Maxwell yaw and lateral dampers (as tests/dynamics/test_series_dampers.py)."""
    return VehicleParameters.bundled("manchester_c0").replace(
        C_bx=3e5, K_bx_series=1e7, F_bx_blowoff=3e3, C_bx_blowoff=2e4, d_6=1.35, K_by_series=4e6,
        F_by_blowoff=4e3, C_by_blowoff=4e3)


def profile_car() -> VehicleParameters:
    vehicle = VehicleParameters.bundled("mpe2019")
    return dataclasses.replace(vehicle, contact=ContactParameters(geometry="profiles", flange_clearance=9.5e-3))


def linear_creep_car() -> VehicleParameters:
    vehicle = VehicleParameters.default()
    return dataclasses.replace(vehicle, contact=ContactParameters(creep_law="linear", root_conicity=0.25))


CARS = {"two-cone": VehicleParameters.default, "linear creep": linear_creep_car, "maxwell dampers": two_stage_car,
        "profiles": profile_car, "random": lambda: random_vehicle(2)}


@pytest.fixture(scope="module", params=list(CARS))
def cars(request):
    vehicle = CARS[request.param]()
    return NonlinearCar(vehicle), NonlinearCar(vehicle, compiled=False)


def random_states(car: NonlinearCar, seed: int, count: int = 12) -> list[np.ndarray]:
    """States from rest to beyond the flange (wheelset displacements up to 14 mm, past a profile table's
    10 mm), yaw to 3 mrad, rates to 0.2 m/s, strokes to 2 mm (past the blow-off forces)."""
    rng = np.random.default_rng(seed)
    states = []
    for k in range(count):
        size = 14e-3 * (k + 1) / count
        x = np.zeros(car.n_states)
        x[:N_DOF] = rng.uniform(-1, 1, N_DOF) * size
        x[N_DOF:2 * N_DOF] = rng.uniform(-1, 1, N_DOF) * 0.2 * (k + 1) / count
        x[2 * N_DOF:] = rng.uniform(-1, 1, car.n_states - 2 * N_DOF) * 2e-3
        x[car.yaw_dofs] = rng.uniform(-3e-3, 3e-3, 4)
        states.append(x)
    states.append(np.zeros(car.n_states))  # rest: no creep, the saturation's derivative at zero
    return states


def close(compiled: np.ndarray, reference: np.ndarray, blocks: list[slice]) -> bool:
    return all(np.max(np.abs(compiled[b] - reference[b]), initial=0.0)
               <= AGREEMENT * np.max(np.abs(reference[b]), initial=0.0) for b in blocks)


def rate_blocks(car: NonlinearCar) -> list[slice]:
    return [slice(0, N_DOF), slice(N_DOF, 2 * N_DOF), slice(2 * N_DOF, car.n_states)]


def rows_close(compiled: np.ndarray, reference: np.ndarray) -> bool:
    scale = np.max(np.abs(reference), axis=1, keepdims=True)
    return bool(np.all(np.abs(compiled - reference) <= AGREEMENT * scale))


@pytest.mark.parametrize("with_track", [False, True])
def test_rates_jacobian_and_speed_derivative_equal_the_numpy_car(cars, with_track):
    compiled, reference = cars
    assert compiled.compiled and not reference.compiled
    rng = np.random.default_rng(5)
    for x in random_states(compiled, 3):
        speed = float(rng.uniform(15.0, 110.0))
        track = rng.uniform(-3e-3, 3e-3, 4) if with_track else None
        assert close(compiled.rates(x, speed, None, track), reference.rates(x, speed, None, track),
                     rate_blocks(compiled))
        assert rows_close(compiled.jacobian(x, speed, track), reference.jacobian(x, speed, track))
        fast, slow = compiled.rates_and_jacobian(x, speed, track), reference.rates_and_jacobian(x, speed, track)
        assert close(fast[0], slow[0], rate_blocks(compiled))
        assert rows_close(fast[1], slow[1])
        assert close(fast[2], slow[2], rate_blocks(compiled))
        applied = rng.normal(size=N_DOF) * 1e4
        assert close(compiled.rates(x, speed, applied, track), reference.rates(x, speed, applied, track),
                     rate_blocks(compiled))


def test_the_states_reach_every_regime_of_the_laws(cars):
    """The random states are not all on the tread: some in flange contact, some at rest."""
    compiled, _ = cars
    states = random_states(compiled, 3)
    forces = [compiled.wheel_rail_forces(x[:N_DOF], x[N_DOF:2 * N_DOF], 60.0) for x in states]
    assert any(np.any(f.flange_force_n != 0.0) for f in forces)
    assert any(np.all(f.flange_force_n == 0.0) for f in forces)
    if compiled.contact.creep_law != "linear" and compiled.vehicle.f_22 > 1e6:  # a real car's creep (not random's)
        assert any(np.any(f.saturation < 0.5) for f in forces)  # deep in saturation too


def test_wheel_rail_signals_equal_the_forces_state_by_state(cars):
    compiled, reference = cars
    states = np.array(random_states(compiled, 4))
    rng = np.random.default_rng(9)
    speeds = rng.uniform(20.0, 100.0, len(states))
    tracks = rng.uniform(-2e-3, 2e-3, (len(states), 4))
    for track_rows in (None, tracks):
        fast = compiled.wheel_rail_signals(states, speeds, track_rows)
        slow = reference.wheel_rail_signals(states, speeds, track_rows)  # one wheel_rail_forces call a row
        for name in slow:
            assert np.max(np.abs(fast[name] - slow[name])) <= AGREEMENT * max(np.max(np.abs(slow[name])), 1e-300), name


def test_the_compiled_car_refuses_what_the_numpy_car_refuses(default_vehicle):
    car = NonlinearCar(default_vehicle)
    with pytest.raises(SimulationError, match="state"):
        car.rates(np.full(34, np.nan), 60.0)
    with pytest.raises(SimulationError, match="state"):
        car.jacobian(np.zeros(33), 60.0)
    with pytest.raises(SimulationError, match="track"):
        car.rates_and_jacobian(np.zeros(34), 60.0, np.array([np.inf, 0, 0, 0]))
    with pytest.raises(SimulationError, match="rows"):
        car.wheel_rail_signals(np.zeros((3, 34)), np.full(2, 60.0))
    with pytest.raises(SimulationError, match="speeds"):
        car.wheel_rail_signals(np.zeros((2, 34)), np.array([60.0, -1.0]))
