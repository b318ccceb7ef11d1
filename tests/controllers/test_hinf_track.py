"""The H-infinity design for the track (railcar.controllers.hinf_track) against independent
computations: the reduced track model against the full one and the balanced-truncation bound from
Gramians solved here; the closed loop on the full, unreduced generalised plant assembled here, its
norm from a frequency sweep; the rms force from a Lyapunov equation solved here against the Gaussian
budget; the sampled loop; the ride against the passive car's."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
import scipy.stats

import railcar
from railcar.controllers import HinfDesigner, sampled_loop
from railcar.controllers.hinf_track import FULL_PLANT_NORM_RTOL, TRACK_MODEL_ORDER, reduced_track_plant
from railcar.controllers.track_design import track_figures, track_generalised_plant
from railcar.dynamics import build_plant
from railcar.errors import DesignError
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.excitation.track import ERRISpectrum
from railcar.studies.designs import design_case, track_design

SPEED = 300 / 3.6
IMPLEMENTATION = DEFAULT_HARDWARE.implementation
#: the default hardware's input delay: one sample of computation plus half a sample of hold
INPUT_DELAY_S = (IMPLEMENTATION.delay_samples + 0.5) * IMPLEMENTATION.sample_time
NOISE_RMS = {"wheelset": np.full(4, 1e-6), "bogie": np.array([1e-6, 1e-5, 1e-6, 1e-5])}  # 1 um, 10 urad


@pytest.fixture(scope="module")
def track():
    return track_design(ERRISpectrum("low"))


def _plant(layout):
    return DEFAULT_HARDWARE.plant(build_plant(railcar.VehicleParameters.default(), SPEED, layout))


def _hankel_values(A, B, C):
    """Hankel singular values from the Cholesky factors of the two Gramians (python-control ``gram``,
    Hammarling's method) of a diagonally scaled copy (the raw matrices span 1e-1 to 1e7): the
    singular values of ``L_o^T L_c``. Not from the Gramians themselves: the 23 equal Pade sections make
    A's eigenvectors condition 1e16, and scipy's Bartels-Stewart Gramians (relative residual 1e-12)
    give the second Hankel value as 2.6e-3 where it is 1.3e-3."""
    import control

    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A_s, B_s, C_s = A * scale[None, :] / scale[:, None], B / scale[:, None], C * scale[None, :]
    b, c = np.max(np.abs(B_s)), np.max(np.abs(C_s))
    system = control.ss(A_s, B_s / b, C_s / c, np.zeros((C.shape[0], B.shape[1])))
    L_c, L_o = control.gram(system, "cf"), control.gram(system, "of")  # upper triangular, X = L^T L
    return np.linalg.svd(L_o @ L_c.T, compute_uv=False) * b * c


def _response(A, B, C, s):
    return C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B)


def test_the_reduced_track_is_within_the_balanced_truncation_bound(track):
    plant = _plant("wheelset")
    g = track_generalised_plant(plant, track, INPUT_DELAY_S)
    reduced, reduction = reduced_track_plant(g, plant, TRACK_MODEL_ORDER)
    t = g.track_states
    A_t, B_t = g.A[np.ix_(t, t)], g.B_w[t]
    # the alignments, from the plant's track input: A[plant, track] = B_track C_t
    C_t = scipy.linalg.lstsq(plant.B_track, g.A[np.ix_(np.arange(plant.A.shape[0]), t)])[0]
    hankel = _hankel_values(A_t, B_t, C_t)
    # the Hankel values the reduction used are those of the full block (to the Gramians' accuracy: the
    # largest ones to 1e-6, relative to the first)
    np.testing.assert_allclose(reduction.hankel_values[:TRACK_MODEL_ORDER], hankel[:TRACK_MODEL_ORDER], rtol=0,
                               atol=1e-6 * hankel[0])
    bound = 2 * np.sum(hankel[TRACK_MODEL_ORDER:])
    r = reduction.realization
    assert r.order == TRACK_MODEL_ORDER and np.max(np.linalg.eigvals(r.A).real) < 0
    frequencies = np.logspace(-2, 3, 400) * 2 * np.pi
    errors = [np.linalg.norm(_response(A_t, B_t, C_t, 1j * w) - _response(r.A, r.B, r.C, 1j * w), 2)
              for w in frequencies]
    peak = max(np.linalg.norm(_response(A_t, B_t, C_t, 1j * w), 2) for w in frequencies)
    assert max(errors) <= bound * (1 + 1e-6)
    assert bound <= 0.01 * peak  # the order kept is accurate to 1 % of the track's gain
    # the reduced generalised plant is the full one with that track: its measurements differ by the
    # car's response to the alignments' error
    for w in (2 * np.pi * 1.0, 2 * np.pi * 5.0):
        full = _response(g.A, g.B_w, g.C_y, 1j * w)
        small = _response(reduced.A, reduced.B_w, reduced.C_y, 1j * w)
        car = plant.C @ np.linalg.solve(1j * w * np.eye(plant.A.shape[0]) - plant.A, plant.B_track)
        alignment_error = _response(A_t, B_t, C_t, 1j * w) - _response(r.A, r.B, r.C, 1j * w)
        np.testing.assert_allclose(full - small, car @ alignment_error, rtol=1e-6,
                                   atol=1e-9 * np.max(np.abs(full)))


@pytest.fixture(scope="module", params=["wheelset", "bogie"])
def designed(request, track):
    plant = _plant(request.param)
    controller = HinfDesigner(implementation=IMPLEMENTATION, design_track=track).design(plant)
    return request.param, plant, controller


def _closed_loop(g, controller, noise_rms, force_weight_n, model_error=False):
    """The loop of the controller on the full generalised plant, assembled here: inputs the track's
    white noise, with ``model_error`` the model-error forces on the wheelsets (1.5 kN rms spread
    white over 0.5 to 10 Hz: 1.5 kN / sqrt(2 * 9.5 Hz) per unit) and each sensor's unit noise times
    sigma sqrt(h); outputs the weighted floor accelerations and relative displacements, the rolled-off
    forces over the force weight, the forces."""
    real = controller.realization
    k = real.order
    white = np.diag(noise_rms * np.sqrt(IMPLEMENTATION.sample_time))
    B_w = np.hstack([g.B_w, g.B_f * 1.5e3 / np.sqrt(2 * 9.5)]) if model_error else g.B_w
    A = np.block([[g.A + g.B_u @ real.D @ g.C_y, g.B_u @ real.C], [real.B @ g.C_y, real.A]])
    B = np.block([[B_w, g.B_u @ real.D @ white], [np.zeros((k, B_w.shape[1])), real.B @ white]])
    C_u, D_u = np.hstack([real.D @ g.C_y, real.C]), np.hstack([np.zeros((4, B_w.shape[1])), real.D @ white])
    C_z = np.vstack([np.hstack([g.C_z, np.zeros((g.C_z.shape[0], k))]) + g.D_zu @ C_u,
                     (np.hstack([g.C_r, np.zeros((4, k))]) + g.D_r @ C_u) / force_weight_n])
    D_z = np.vstack([g.D_zu @ D_u, g.D_r @ D_u / force_weight_n])
    return A, B, C_z, D_z, C_u, D_u


@pytest.mark.slow
def test_the_loop_on_the_full_plant_is_stable_and_has_the_norm_reported(designed, track):
    layout, plant, controller = designed
    record = controller.design
    g = track_generalised_plant(plant, track, INPUT_DELAY_S)
    assert record["generalised_plant_states"] == g.n_states  # the full plant, not the reduced one
    A, B, C_z, D_z, _, _ = _closed_loop(g, controller, NOISE_RMS[layout], record["force_weight_n"], model_error=True)
    assert np.max(np.linalg.eigvals(A).real) < 0
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A_b, B_b, C_b = A * scale[None, :] / scale[:, None], B / scale[:, None], C_z * scale[None, :]

    def gain(w):
        return np.linalg.norm(C_b @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A_b, B_b) + D_z, 2)

    frequencies = np.logspace(-2, 4, 1500) * 2 * np.pi
    gains = np.array([gain(w) for w in frequencies])
    i = int(np.argmax(gains))  # refine around the grid's peak
    fine = np.linspace(frequencies[max(i - 1, 0)], frequencies[min(i + 1, len(frequencies) - 1)], 200)
    peak = max(gains[i], max(gain(w) for w in fine))
    achieved = record["achieved_norm_full_plant"]
    assert peak <= achieved * (1 + 1e-6)
    assert peak >= achieved * (1 - 1e-3)  # ab13dd's peak is on the sweep's curve
    assert achieved <= record["gamma"] * (1 + FULL_PLANT_NORM_RTOL)
    assert record["achieved_norm"] <= record["gamma"] * (1 + 1e-3)  # on the reduced plant it was synthesised on


@pytest.mark.slow
def test_the_rms_force_is_within_the_gaussian_budget(designed, track):
    layout, plant, controller = designed
    g = track_generalised_plant(plant, track, INPUT_DELAY_S)
    A, B, _, _, C_u, D_u = _closed_loop(g, controller, NOISE_RMS[layout], controller.design["force_weight_n"])
    assert not np.any(D_u)  # a strictly proper controller: no white noise straight to the force
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A_b, B_b, C_b = A * scale[None, :] / scale[:, None], B / scale[:, None], C_u * scale[None, :]
    P = scipy.linalg.solve_continuous_lyapunov(A_b, -B_b @ B_b.T)
    force_rms = np.sqrt(np.diag(C_b @ P @ C_b.T))
    # the rms at which a Gaussian force on any of 4 channels exceeds 10 kN at most 1 % of the time
    budget = IMPLEMENTATION.force_limit_n / scipy.stats.norm.isf(0.01 / (2 * 4))
    assert np.max(force_rms) <= budget * (1 + 1e-6)
    assert np.max(force_rms) >= 0.8 * budget  # the search used the budget, not a fraction of it


@pytest.mark.slow
def test_the_sampled_loop_is_stable_and_rides_better_than_the_passive_car(designed, track):
    layout, plant, controller = designed
    assert sampled_loop(controller, IMPLEMENTATION, plant).decays()
    g = track_generalised_plant(plant, track, INPUT_DELAY_S)
    noise = NOISE_RMS[layout]
    mine = track_figures(g, controller.realization, noise, IMPLEMENTATION.sample_time)
    passive = track_figures(g, None)
    print(f"{layout}: Wd rms passive {passive.floor_weighted_rms_m_s2:.4f}, H-infinity for the track "
          f"{mine.floor_weighted_rms_m_s2:.4f} m/s^2 at {mine.force_rms_n:.0f} N rms")
    assert mine.floor_weighted_rms_m_s2 < 0.6 * passive.floor_weighted_rms_m_s2  # over 4 dB better
    assert mine.force_rms_n <= controller.design["force_budget_rms_n"] * (1 + 1e-9)


def test_bad_settings_are_refused_by_name(track):
    with pytest.raises(DesignError, match="design_track must be a TrackDesign"):
        HinfDesigner(design_track="erri-low")
    with pytest.raises(DesignError, match="track_model_order"):
        HinfDesigner(design_track=track, track_model_order=0)
    designer = HinfDesigner(design_track=track)
    designer.design_track = 3.0  # changed after construction: checked again before the synthesis
    with pytest.raises(DesignError, match="design_track"):
        designer.design(_plant("wheelset"))
    with pytest.raises(DesignError, match="cannot be designed over uncertain cars"):
        design_case("hinf@wheelset", railcar.VehicleParameters.default(), SPEED, DEFAULT_HARDWARE, track,
                    robust_cars=3)
