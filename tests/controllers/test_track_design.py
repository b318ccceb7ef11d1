"""The design for the track (railcar.controllers.track_design) against independent computations:
its generalised plant's response against the plant, the track filter, the exact delays and the
comfort weighting multiplied out at each frequency; its structured Riccati solutions against a
plain solve of the whole equations; the separation principle; the force budget met."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import scipy.stats

import railcar
from railcar.controllers.track_design import (
    FORCE_BUDGET_RTOL,
    TrackDesign,
    _estimator,
    _regulator,
    design_for_track,
    force_budget_n,
    track_generalised_plant,
)
from railcar.dynamics import FLOOR_ACCELERATIONS, build_plant, wheelset_delays
from railcar.dynamics.actuator import Actuator
from railcar.dynamics.plant import RELATIVE_DISPLACEMENTS
from railcar.errors import DesignError
from railcar.evaluation.comfort import WEIGHTINGS
from railcar.excitation.track import ERRISpectrum, shaping_filter
from railcar.lti.stochastic import stability_and_covariance

SPEED = 300 / 3.6


@pytest.fixture(scope="module")
def plant():
    return build_plant(railcar.VehicleParameters.default(), SPEED, "wheelset", Actuator())


def _design(**settings) -> TrackDesign:
    return TrackDesign(shaping_filter(ERRISpectrum("low"), low_edge=False),
                       WEIGHTINGS["Wd"].realization(band_limits=False), **settings)


def _response(A, B, C, D, s):
    return C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D


def test_the_generalised_plant_is_the_car_on_the_delayed_track_through_the_weighting(plant):
    design = _design()
    g = track_generalised_plant(plant, design, input_delay_s=0.0)
    filter_ = design.track.temporal_state_space(SPEED)
    delays = np.array(list(wheelset_delays(plant.vehicle, SPEED).values()))
    rows = [list(plant.performance_names).index(name) for name in FLOOR_ACCELERATIONS]
    weighting = design.weighting
    for w in (2 * np.pi * 0.7, 2 * np.pi * 3.0, 2 * np.pi * 8.0):
        s = 1j * w
        track = _response(*filter_, s)[0, 0] * np.exp(-s * delays)  # exact delays
        X_t = np.linalg.solve(s * np.eye(plant.A.shape[0]) - plant.A, plant.B_track)
        floor = (plant.C_performance[rows] @ X_t + plant.D_performance_track[rows]) @ track
        expected = _response(weighting.A, weighting.B, weighting.C, weighting.D, s)[0, 0] * floor
        actual = _response(g.A, g.B_w, g.C_z, np.zeros((g.C_z.shape[0], 1)), s)[:, 0]
        # the Pade cascades hold each delay's phase to 0.05 rad: the error is at most |e^(0.05 j) - 1|
        floors = len(rows)
        assert np.max(np.abs(actual[:floors] - expected)) <= 0.06 * np.max(np.abs(expected))
        relative = [list(plant.performance_names).index(name) for name in RELATIVE_DISPLACEMENTS]
        expected_relative = (plant.C_performance[relative] @ X_t + plant.D_performance_track[relative]) @ track
        scale = design.relative_displacement_scale_m
        assert np.max(np.abs(actual[floors:] * scale - expected_relative)) <= 0.06 * np.max(np.abs(expected_relative))
        X_u = np.linalg.solve(s * np.eye(plant.A.shape[0]) - plant.A, plant.B)
        expected_u = _response(weighting.A, weighting.B, weighting.C, weighting.D, s)[0, 0] * (
            plant.C_performance[rows] @ X_u + plant.D_performance_control[rows])
        np.testing.assert_allclose(_response(g.A, g.B_u, g.C_z, g.D_zu, s)[:floors], expected_u, rtol=1e-8,
                                   atol=1e-10 * np.max(np.abs(expected_u)))
        measured = _response(g.A, g.B_u, g.C_y, np.zeros((4, 4)), s)
        np.testing.assert_allclose(measured, plant.C @ X_u, rtol=1e-8, atol=1e-12 * np.max(np.abs(plant.C @ X_u)))


@pytest.mark.slow
def test_the_structured_solutions_are_those_of_the_whole_equations(plant):
    """On a design light enough for the whole equations (delays held to 3 Hz only), K and L equal
    scipy's solutions of the full regulator and filter equations, balanced."""
    g = track_generalised_plant(plant, _design(highest_rad_s=2 * np.pi * 3.0, rolloff_hz=None), input_delay_s=0.0)
    noise = np.full(4, 1e-6)
    h, weight = 1e-3, 2000.0
    K = _regulator(g, weight)
    L = _estimator(g, noise, h)
    from railcar.lti import balance_state_space

    A_b, B_b, _, scale = balance_state_space(g.A, g.B_u)
    R = g.D_zu.T @ g.D_zu + np.eye(4) / weight**2
    Q_b = (g.C_z * scale).T @ (g.C_z * scale)
    P_b = scipy.linalg.solve_continuous_are(A_b, B_b, Q_b, R, s=(g.C_z * scale).T @ g.D_zu)
    K_full = np.linalg.solve(R, B_b.T @ P_b + g.D_zu.T @ (g.C_z * scale)) / scale
    np.testing.assert_allclose(K, K_full, rtol=1e-5, atol=1e-6 * np.max(np.abs(K_full)))
    A_o, G_o, C_o, scale_o = balance_state_space(g.A, g.B_w, g.C_y / noise[:, None])
    S_b = scipy.linalg.solve_continuous_are(A_o.T, C_o.T, G_o @ G_o.T, np.eye(4) * h)
    L_full = (S_b @ C_o.T / h) * scale_o[:, None] / noise[None, :]
    # The filter minimises the error covariance, so a gain off by delta changes it by delta^2 only:
    # the structured gain must estimate the measured and the weighted outputs at least as well as the
    # plain solve's, and both alike; the gains agree to the plain solve's accuracy on 80 states.
    def error_covariance(gain):
        forcing = np.hstack([g.B_w, gain * (noise * np.sqrt(h))[None, :]])
        return tuple(np.trace(stability_and_covariance(g.A - gain @ g.C_y, forcing, C)[1]) for C in (g.C_y, g.C_z))

    # "no worse" to the accuracy of the covariances themselves (a Lyapunov solution on 80 states: the
    # same loop computed on two machines' BLAS differs by about 1e-7 relative)
    mine, plain = error_covariance(L), error_covariance(L_full)
    for structured, whole in zip(mine, plain, strict=True):
        assert structured <= whole * (1 + 1e-6)
        assert structured == pytest.approx(whole, rel=1e-6)
    np.testing.assert_allclose(L, L_full, rtol=1e-3, atol=1e-6 * np.max(np.abs(L_full)))


@pytest.mark.slow
def test_the_design_meets_its_budget_and_its_loop_has_the_separated_poles(plant):
    noise = np.full(4, 1e-6)
    controller = design_for_track(plant, _design(), noise, 1e-3, 1.5e-3, 10e3)
    record = controller.design
    budget = force_budget_n(10e3, 4)
    assert record["force_budget_rms_n"] == pytest.approx(budget)
    assert budget * (1 - 3 * FORCE_BUDGET_RTOL) <= record["design_force_rms_n"] <= budget
    K, L = controller.matrices["K"], controller.matrices["L"]
    A, B, C = controller.matrices["A"], controller.matrices["B_u"], controller.matrices["C_y"]
    realization = controller.realization  # x_e' = A_c x_e + B_c y, u = C_c x_e
    closed = np.block([[A, B @ realization.C], [realization.B @ C, realization.A]])
    # in [x; x - x_e] the loop is block triangular, [[A - B K, B K], [0, A - L C]]: its poles are the
    # regulator's and the estimator's (the separation principle)
    n = A.shape[0]
    T = np.block([[np.eye(n), np.zeros((n, n))], [np.eye(n), -np.eye(n)]])
    transformed = T @ closed @ np.linalg.inv(T)
    assert np.max(np.abs(transformed[n:, :n])) <= 1e-9 * np.max(np.abs(closed))
    np.testing.assert_allclose(transformed[:n, :n], A - B @ K, rtol=0, atol=1e-9 * np.max(np.abs(closed)))
    np.testing.assert_allclose(transformed[n:, n:], A - L @ C, rtol=0, atol=1e-9 * np.max(np.abs(closed)))
    for part in (A - B @ K, A - L @ C):  # the slowest mode decays within 10 s
        assert np.max(np.linalg.eigvals(part).real) < -0.1


def test_the_force_budget_is_the_gaussian_union_bound():
    budget = force_budget_n(10e3, 4, 0.01)
    per_channel = 2 * scipy.stats.norm.sf(10e3 / budget)
    assert 4 * per_channel == pytest.approx(0.01, rel=1e-9)
    assert force_budget_n(None, 4) is None


def test_bad_designs_are_refused_by_name(plant):
    with pytest.raises(DesignError, match="fraction"):
        _design(limit_fraction=1.5)
    with pytest.raises(DesignError, match="force budget"):
        _design(force_budget_rms_n=-1.0)
    with pytest.raises(DesignError, match="noise"):
        design_for_track(plant, _design(), np.zeros(4), 1e-3, 1.5e-3, 10e3)
    with pytest.raises(DesignError, match="force budget"):
        design_for_track(plant, _design(), np.full(4, 1e-6), 1e-3, 1.5e-3, None)
