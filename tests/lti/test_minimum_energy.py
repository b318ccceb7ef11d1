"""The minimum-energy Riccati solution (Q = 0) against the theorem it rests on and scipy's solver."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from railcar.errors import AnalysisError
from railcar.lti.riccati import minimum_energy_riccati, riccati_residual


def _plant(seed: int, decades: float = 3.0) -> tuple[np.ndarray, np.ndarray]:
    """A 12-state plant with two unstable pairs, one unstable real pole and lightly damped stable
    pairs, its states spread over six decades (as a railway model's are)."""
    rng = np.random.default_rng(seed)
    blocks = [np.array([[0.3, 20.0], [-20.0, 0.3]]), np.array([[1.5, 6.0], [-6.0, 1.5]]), np.array([[2.0]]),
              np.array([[-0.05, 30.0], [-30.0, -0.05]]), np.array([[-4.0, 1.0], [-1.0, -4.0]]),
              np.array([[-50.0]]), np.array([[-0.2, 3.0], [-3.0, -0.2]])]
    A = scipy.linalg.block_diag(*blocks)
    V = rng.normal(size=A.shape)
    scale = np.diag(10.0 ** rng.uniform(-decades, decades, A.shape[0]))
    T = scale @ V
    return T @ A @ np.linalg.inv(T), T @ rng.normal(size=(A.shape[0], 3))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_unstable_poles_move_to_their_mirror_images_and_the_stable_ones_stay(seed):
    A, B = _plant(seed)
    P, K = minimum_energy_riccati(A, B)
    poles = np.linalg.eigvals(A)
    expected = np.sort_complex(np.where(poles.real > 0, -poles.conj(), poles))
    closed = np.sort_complex(np.linalg.eigvals(A - B @ K))
    # the poles of a 12-state matrix conditioned like this one are exact to about 1e-8 of their size
    np.testing.assert_allclose(closed, expected, rtol=1e-6, atol=1e-6)
    assert riccati_residual(A, B, np.zeros_like(A), np.eye(3), np.zeros(B.shape), P) < 1e-8
    assert np.min(np.linalg.eigvalsh(0.5 * (P + P.T))) > -1e-9 * np.max(np.abs(P))


def test_it_is_the_limit_of_scipys_solution_as_the_state_cost_vanishes():
    A, B = _plant(3, decades=0.5)
    _, K = minimum_energy_riccati(A, B)
    # scipy's Schur solution with a small state cost: its gain tends to the minimum-energy one as the
    # cost goes to zero (a well-scaled plant, so that a cost small in one state is small in all)
    errors = []
    for cost in (1e-4, 1e-6):
        P = scipy.linalg.solve_continuous_are(A, B, cost * np.eye(A.shape[0]), np.eye(3))
        errors.append(np.linalg.norm(B.T @ P - K) / np.linalg.norm(K))
    assert errors[1] < 1e-3 and errors[1] < errors[0]


def test_a_stable_plant_needs_no_gain_and_an_uncontrollable_unstable_mode_is_refused():
    A = np.diag([-1.0, -2.0])
    _, K = minimum_energy_riccati(A, np.ones((2, 1)))
    assert np.all(K == 0.0)
    with pytest.raises(AnalysisError, match="cannot be controlled"):
        minimum_energy_riccati(np.diag([1.0, -2.0]), np.array([[0.0], [1.0]]))
    with pytest.raises(AnalysisError, match="imaginary axis"):
        minimum_energy_riccati(np.array([[0.0, 1.0], [-1.0, 0.0]]), np.array([[0.0], [1.0]]))
