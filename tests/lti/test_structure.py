"""Structure of textbook systems: relative degree, invariant zeros, PBH, against known answers and slycot."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from railcar.errors import RelativeDegreeError
from railcar.lti import (
    controllability_margin,
    invariant_zeros_of,
    observability_margin,
    relative_degree_of,
    spectral_abscissa,
)
from tests.helpers import staircase_controllable_order


def chain_of_integrators(n, scaling=None):
    A = np.diag(np.ones(n - 1), 1)
    B = np.zeros((n, 1))
    B[-1] = 1.0
    C = np.zeros((1, n))
    C[0, 0] = 1.0
    if scaling is not None:
        T = np.diag(scaling)
        A, B, C = np.linalg.solve(T, A @ T), np.linalg.solve(T, B), C @ T
    return A, B, C


@pytest.mark.parametrize("scaling", [None, 10.0 ** np.arange(0, 25, 5)])
def test_chain_of_integrators_relative_degree(scaling):
    A, B, C = chain_of_integrators(5, scaling)
    degree = relative_degree_of(A, B, C).require()
    assert degree.rho == 5
    assert np.isclose(degree.markov_parameter[0, 0], 1.0, rtol=1e-12)


def test_non_uniform_relative_degree_is_reported():
    A, B, _ = chain_of_integrators(3)
    A = scipy.linalg.block_diag(A, A)
    B = scipy.linalg.block_diag(B, B)
    C = np.zeros((2, 6))
    C[0, 0] = 1.0  # rho 3
    C[1, 4] = 1.0  # rho 2
    degree = relative_degree_of(A, B, C)
    assert not degree.uniform and degree.row_degrees == (3, 2)
    with pytest.raises(RelativeDegreeError, match="non-uniform"):
        degree.require()


def test_invariant_zeros_of_a_known_system():
    # G(s) = (s - 1) / ((s + 2)(s + 3)) in controllable canonical form.
    A = np.array([[0.0, 1.0], [-6.0, -5.0]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[-1.0, 1.0]])
    assert np.allclose(invariant_zeros_of(A, B, C), [1.0])


@pytest.mark.parametrize("sensors", ["wheelset", "bogie"])
def test_invariant_zeros_agree_with_python_control(sensors):
    """slycot called directly gives python-control's zeros of the same (balanced) plant."""
    import control

    from railcar.dynamics import build_plant
    from railcar.lti import balance_state_space
    from railcar.vehicle import VehicleParameters

    plant = build_plant(VehicleParameters.default(), 300 / 3.6, sensors)
    zeros = invariant_zeros_of(plant.A, plant.B, plant.C)
    A_b, B_b, C_b, _ = balance_state_space(plant.A, plant.B, plant.C)
    reference = control.ss(A_b, B_b, C_b, np.zeros((4, 4))).zeros()
    assert len(zeros) == len(reference) > 0
    for ours, theirs in zip(sorted(zeros, key=lambda z: (round(z.real, 6), round(z.imag, 6))),
                            sorted(reference, key=lambda z: (round(z.real, 6), round(z.imag, 6))), strict=True):
        assert abs(ours - theirs) <= 1e-9 * max(1.0, abs(theirs))


def test_pbh_finds_an_uncontrollable_mode():
    # Two identical modes driven by one input: the difference is uncontrollable.
    A = np.diag([-1.0, -1.0, -5.0])
    B = np.array([[1.0], [1.0], [1.0]])
    margin, where = controllability_margin(A, B)
    assert margin < 1e-14 and np.isclose(where, -1.0)
    assert staircase_controllable_order(A, B) == 2
    C = np.array([[1.0, 1.0, 0.0]])
    assert observability_margin(A, C)[0] < 1e-14


def test_spectral_abscissa_of_a_known_matrix():
    A = np.array([[-1.0, 5.0], [-5.0, -1.0]])  # eigenvalues -1 +- 5j
    assert spectral_abscissa(A) == pytest.approx(-1.0, rel=1e-12)
    assert spectral_abscissa(np.diag([-3.0, 0.5])) == pytest.approx(0.5, rel=1e-12)
