"""The Pade delay cascade against the exact delay and the [2/2] formula; the checked Riccati solver
against scipy on a well-scaled system, its invariance to a badly scaled one, and its refusal of a
system with no stabilising solution."""

import numpy as np
import pytest
import scipy.linalg

from railcar.errors import AnalysisError, SimulationError
from railcar.lti.delay import DELAY_PHASE_TOLERANCE_RAD, delay_phase_error, delay_sections, pade_delay
from railcar.lti.riccati import RICCATI_RESIDUAL_RTOL, riccati_residual, stabilising_riccati
from railcar.lti.statespace import StateSpaceRealization, series


def test_one_section_is_the_textbook_2_2_pade_approximant():
    tau = 0.03
    realization = pade_delay(tau, 1, 2)
    for w in (1.0, 30.0, 300.0):
        s = 1j * w
        textbook = (1 - s * tau / 2 + (s * tau) ** 2 / 12) / (1 + s * tau / 2 + (s * tau) ** 2 / 12)
        assert realization.frequency_response(s)[0, 0] == pytest.approx(textbook, rel=1e-12)


@pytest.mark.parametrize("tau", [0.0307, 0.197, 0.26])
def test_the_chosen_cascade_holds_the_delay_to_its_tolerance_and_is_all_pass(tau):
    highest = 2 * np.pi * 20.0
    sections = delay_sections(tau, highest)
    cascade = pade_delay(tau, sections)
    assert cascade.A.shape == (2 * sections, 2 * sections)
    for w in np.linspace(0.5, highest, 200):
        value = cascade.frequency_response(1j * w)[0, 0]
        assert abs(value) == pytest.approx(1.0, abs=1e-12)
        assert abs(np.angle(value * np.exp(1j * w * tau))) <= DELAY_PHASE_TOLERANCE_RAD
    if sections > int(np.ceil(highest * tau / 2.0)):  # more than the floor: one fewer must fail
        fewer = pade_delay(tau, sections - 1)
        assert max(delay_phase_error(fewer, tau, w) for w in np.linspace(0.5, highest, 200)) > \
            DELAY_PHASE_TOLERANCE_RAD
    assert np.max(np.linalg.eigvals(cascade.A).real) < 0


def test_a_zero_delay_is_a_unit_gain_and_bad_delays_are_refused():
    unit = pade_delay(0.0)
    assert unit.A.shape == (0, 0) and unit.D[0, 0] == 1.0
    with pytest.raises(SimulationError, match="delay"):
        pade_delay(-1.0)
    with pytest.raises(SimulationError, match="sections"):
        pade_delay(0.1, 0)


def _random_stable(n, m, seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) - 3 * np.sqrt(n) * np.eye(n)
    return A, rng.standard_normal((n, m))


def test_it_agrees_with_scipy_where_scipy_alone_is_reliable():
    A, B = _random_stable(8, 2, 1)
    Q, R, S = np.eye(8), np.diag([1.0, 2.0]), 0.1 * np.ones((8, 2))
    P, K = stabilising_riccati(A, B, Q, R, S)
    reference = scipy.linalg.solve_continuous_are(A, B, Q, R, s=S)
    np.testing.assert_allclose(P, reference, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(K, np.linalg.solve(R, B.T @ reference + S.T), rtol=1e-9, atol=1e-12)
    assert riccati_residual(A, B, Q, R, S, P) < RICCATI_RESIDUAL_RTOL


def test_the_solution_transforms_with_a_badly_scaled_state():
    A, B = _random_stable(8, 2, 2)
    Q, R = np.eye(8), np.eye(2)
    P, K = stabilising_riccati(A, B, Q, R)
    T = np.diag(10.0 ** np.linspace(-6, 6, 8))  # x = T x_s: states from micrometres to megametres
    Ti = np.linalg.inv(T)
    P_s, K_s = stabilising_riccati(Ti @ A @ T, Ti @ B, T.T @ Q @ T, R)
    np.testing.assert_allclose(K_s, K @ T, rtol=1e-7)
    np.testing.assert_allclose(P_s, T.T @ P @ T, rtol=1e-7)


def test_an_unstable_mode_the_input_cannot_reach_is_refused():
    A = np.diag([1.0, -2.0])
    B = np.array([[0.0], [1.0]])
    with pytest.raises(AnalysisError, match="no stabilising solution"):
        stabilising_riccati(A, B, np.eye(2), np.eye(1), what="test equation")


def test_a_series_connection_is_the_product_of_the_responses():
    rng = np.random.default_rng(3)
    first = StateSpaceRealization(-np.eye(3) + 0.1 * rng.standard_normal((3, 3)), rng.standard_normal((3, 2)),
                                  rng.standard_normal((2, 3)), rng.standard_normal((2, 2)), "first")
    second = StateSpaceRealization(-2 * np.eye(2), rng.standard_normal((2, 2)), rng.standard_normal((1, 2)),
                                   rng.standard_normal((1, 2)), "second")
    joined = series(first, second)
    assert joined.A.shape == (5, 5)
    for s in (0.3j, 2.0j, 1.0 + 5.0j):
        np.testing.assert_allclose(joined.frequency_response(s),
                                   second.frequency_response(s) @ first.frequency_response(s), rtol=1e-12)
