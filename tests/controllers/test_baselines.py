"""The baselines on python-control: LQG (Riccati residual, separation principle), H-infinity (the
achieved norm against slycot's gamma), skyhook (its transfer function), each on the railcar."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.optimize

from railcar.controllers import HinfDesigner, LQGDesigner, SkyhookDesigner, direct_closed_loop
from railcar.controllers.hinf import generalised_plant
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator
from railcar.errors import DesignError

SPEED = 300 / 3.6


@pytest.fixture(scope="module", params=["wheelset", "bogie"])
def plant(request, default_vehicle):
    return build_plant(default_vehicle, SPEED, request.param)


def matching_error(a, b):
    cost = np.abs(a[:, None] - b[None, :]) / np.maximum(1.0, np.abs(b))[None, :]
    rows, cols = scipy.optimize.linear_sum_assignment(cost)
    return float(cost[rows, cols].max())


def test_lqr_gain_solves_the_riccati_equation(plant):
    controller = LQGDesigner().design(plant)
    m = controller.matrices
    A, B, P, Q, R, N = plant.A, plant.B, m["P"], m["Q"], m["R"], m["N"]
    residual = A.T @ P + P @ A - (P @ B + N) @ np.linalg.solve(R, B.T @ P + N.T) + Q
    scale = np.linalg.norm(A.T @ P) + np.linalg.norm(Q)
    assert np.linalg.norm(residual) < 1e-8 * scale
    assert np.allclose(m["K"], np.linalg.solve(R, B.T @ P + N.T), rtol=1e-6, atol=1e-9 * np.abs(m["K"]).max())
    assert np.all(np.linalg.eigvalsh(0.5 * (P + P.T)) > -1e-9 * np.abs(P).max())  # P symmetric positive semidefinite


def test_lqg_closed_loop_poles_are_the_regulator_and_estimator_poles(plant):
    """Separation principle, on the direct interconnection: eig(A - B K) and eig(A - L C)."""
    controller = LQGDesigner().design(plant)
    K, L = controller.matrices["K"], controller.matrices["L"]
    expected = np.concatenate([np.linalg.eigvals(plant.A - plant.B @ K), np.linalg.eigvals(plant.A - L @ plant.C)])
    assert matching_error(direct_closed_loop(controller).poles(), expected) < 1e-6


@pytest.mark.slow
def test_hinf_achieves_the_norm_slycot_reports(default_vehicle):
    """||F_l(P, K)||_inf from a frequency sweep of the closed loop equals gamma (slycot's) to the
    grid's resolution and never exceeds it."""
    plant = build_plant(default_vehicle, SPEED, "wheelset")
    designer = HinfDesigner()
    controller = designer.design(plant)
    P, scale_u, scale_y = generalised_plant(plant, designer)
    # The controller back in the synthesis's scaled units, closed around the generalised plant.
    real = controller.realization
    K = control.ss(real.A, real.B * scale_y, real.C / scale_u, real.D * scale_y / scale_u)
    closed = P.lft(K, nu=4, ny=4)
    assert np.max(np.linalg.eigvals(closed.A).real) < 0
    frequencies = np.logspace(-2, 5, 3000)
    peak = max(np.linalg.norm(closed(1j * w), 2) for w in frequencies)
    gamma = controller.design["gamma"]
    assert peak <= gamma * (1 + 1e-6)
    assert peak > 0.95 * gamma  # close to the optimum slycot iterated to


def test_skyhook_is_a_damper_on_the_actuator_points(default_vehicle):
    velocities = build_plant(default_vehicle, SPEED, "y_1_dot,y_2_dot,y_3_dot,y_4_dot")
    assert np.allclose(SkyhookDesigner(damping_n_s_m=3e4).design(velocities).frequency_response(5j), -3e4 * np.eye(4))
    bogie = build_plant(default_vehicle, SPEED, "bogie")
    controller = SkyhookDesigner(damping_n_s_m=3e4, differentiator_hz=40.0).design(bogie)
    s, corner, l = 3j, 2 * np.pi * 40.0, default_vehicle.l
    kinematics = np.array([[1, l, 0, 0], [1, -l, 0, 0], [0, 0, 1, l], [0, 0, 1, -l]])  # y_b + x alpha_b
    expected = -3e4 * s * corner / (s + corner) * kinematics
    assert np.allclose(controller.frequency_response(s), expected, rtol=1e-12)
    with pytest.raises(DesignError, match="skyhook damper needs"):
        SkyhookDesigner().design(build_plant(default_vehicle, SPEED, "y_c,alpha_c,theta_c,y_b1"))


@pytest.mark.slow
def test_baselines_design_on_the_plant_with_actuators(default_vehicle):
    plant = build_plant(default_vehicle, SPEED, "wheelset", Actuator(20.0))
    for designer in (LQGDesigner(), HinfDesigner()):
        controller = designer.design(plant)
        assert controller.realization.order >= plant.A.shape[0] and direct_closed_loop(controller).stable


# --------------------------------------------------------------------------- issue 21, defects 3 and 4
#: Bryson's scales and the estimator's noise as docs/hardware.md states them, written out here.
BRYSON_DISPLACEMENT_M, BRYSON_ACCELERATION_M_S2, BRYSON_FORCE_N = 1e-3, 0.1, 10e3
DISTURBANCE_RMS_N, DISTURBANCE_BAND_HZ = 1.5e3, (0.5, 10.0)
#: Agreement of two solutions of the same Riccati equations in two sets of units (mm and kN in
#: powers of ten here, powers of two in railcar), compared in mm and kN relative to the largest gain
#: (in SI the gains of a second-order actuator's force-rate states, zero in exact arithmetic, are
#: round-off times 1e6 and would dominate): both solves are backward stable and the equations'
#: condition in those units about 1e6, so 1e-6 of the largest gain (measured: 1e-7 to 1e-9).
INDEPENDENT_GAIN_RTOL = 1e-6


def _unit_in_mm_and_kn(name: str) -> float:
    """SI value of the engineering unit of a state, input or output, from its name alone: forces (and
    a second-order actuator's force rates, ``f_i_dot``) in kN, every length and angle in mm and mrad."""
    return 1e3 if name.startswith(("f_", "u_", "d_")) else 1e-3


def independent_lqg(plant, noise_rms, sample_time_s):
    """LQR and Kalman gains of the documented LQG problem, solved by python-control on the plant in mm,
    mrad and kN (scales chosen here, from the signal names), in those units, and a function taking SI
    gains ``(K, L)`` to them."""
    names = plant.performance_names
    rows = [names.index(n) for n in ("y_1", "y_2", "y_3", "y_4", "car_lateral_acceleration")]
    weight = np.array([BRYSON_DISPLACEMENT_M] * 4 + [BRYSON_ACCELERATION_M_S2])[:, None]
    Cz, Dz = plant.C_performance[rows] / weight, plant.D_performance_control[rows] / weight
    Q, R, N = Cz.T @ Cz, Dz.T @ Dz + np.eye(4) / BRYSON_FORCE_N**2, Cz.T @ Dz
    S = np.array([_unit_in_mm_and_kn(n) for n in plant.state_names])
    S_u = np.full(plant.B.shape[1], 1e3)
    S_y = np.array([_unit_in_mm_and_kn(n) for n in plant.output_names])
    A = plant.A * S[None, :] / S[:, None]
    B, C = plant.B * S_u[None, :] / S[:, None], plant.C * S[None, :] / S_y[:, None]
    Bd = plant.B_disturbance * 1e3 / S[:, None]
    K, _, _ = control.lqr(A, B, Q * np.outer(S, S), R * np.outer(S_u, S_u), N * np.outer(S, S_u))
    W = np.eye(4) * (DISTURBANCE_RMS_N / 1e3) ** 2 / (2 * (DISTURBANCE_BAND_HZ[1] - DISTURBANCE_BAND_HZ[0]))
    V = np.diag(np.asarray(noise_rms) ** 2) * sample_time_s / np.outer(S_y, S_y)
    L, _, _ = control.lqe(A, Bd, C, W, V)

    def in_mm_and_kn(K_si, L_si):
        return K_si * S[None, :] / S_u[:, None], L_si * S_y[None, :] / S[:, None]

    return np.asarray(K), np.asarray(L), in_mm_and_kn


def _relative(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def gain_errors(controller, plant, noise_rms, sample_time_s):
    """The relative differences of the design's K and L from :func:`independent_lqg`'s, in mm and kN."""
    K, L, in_mm_and_kn = independent_lqg(plant, noise_rms, sample_time_s)
    K_design, L_design = in_mm_and_kn(controller.matrices["K"], controller.matrices["L"])
    return _relative(K_design, K), _relative(L_design, L)


@pytest.mark.parametrize("layout", ["wheelset", "bogie"])
def test_lqg_designs_with_a_second_order_actuator_as_python_control_does_in_mm_and_kn(default_vehicle, layout):
    """Defect 3: with a second-order actuator the SI (balanced) Riccati solve failed ("poor scaling");
    the design now equals python-control's on the plant in mm and kN, and its loop is stable."""
    plant = build_plant(default_vehicle, SPEED, layout, Actuator(order=2))
    controller = LQGDesigner().design(plant)
    assert direct_closed_loop(controller).stable
    noise = [{"y": 1e-6, "a": 1e-5}[name[0]] for name in plant.output_names]  # 1 um, 10 urad: docs/hardware.md
    assert max(gain_errors(controller, plant, noise, 1e-3)) < INDEPENDENT_GAIN_RTOL
    closed = np.block([[plant.A, plant.B @ controller.realization.C],
                       [controller.realization.B @ plant.C, controller.realization.A]])
    assert np.max(np.linalg.eigvals(closed).real) < 0


def test_the_lqg_estimator_is_designed_for_the_noise_the_loop_is_judged_with(default_vehicle):
    """Defect 4: the Kalman filter's measurement covariance is diag(sigma_i^2) of the implementation's
    noise per measured signal (sensor_noise_levels, the sampled loop's), its intensity that times the
    sample time; the bogie's angle sensors get 10 urad, not 1 um."""
    import dataclasses

    from railcar.controllers.sampled import sensor_noise_levels
    from railcar.evaluation import DEFAULT_HARDWARE
    from railcar.studies.designs import design_case, evaluation_plant

    for hardware in (DEFAULT_HARDWARE, dataclasses.replace(DEFAULT_HARDWARE, implementation=dataclasses.replace(
            DEFAULT_HARDWARE.implementation, sample_rate_hz=2500.0, sensor_noise_scale=3.0))):
        controller = design_case("lqg@bogie", default_vehicle, SPEED, hardware)
        judged = evaluation_plant("lqg@bogie", default_vehicle, SPEED, hardware)
        sigma = sensor_noise_levels(judged, hardware.implementation)
        assert judged.output_names == ("y_b1", "alpha_b1", "y_b2", "alpha_b2")
        expected_sigma = hardware.implementation.sensor_noise_scale * np.array([1e-6, 1e-5, 1e-6, 1e-5])
        assert np.allclose(sigma, expected_sigma, rtol=1e-15)  # docs/hardware.md's noise model
        errors = gain_errors(controller, controller.plant, sigma, 1.0 / hardware.implementation.sample_rate_hz)
        assert max(errors) < INDEPENDENT_GAIN_RTOL
        m = controller.matrices
        assert np.array_equal(m["measurement_noise_covariance"], np.diag(sigma**2))
        assert np.allclose(m["V"], np.diag(sigma**2) / hardware.implementation.sample_rate_hz, rtol=1e-15)


def test_the_bogie_lqg_designed_for_the_real_noise_makes_less_noise_force(default_vehicle):
    """Defect 4: designed for 1 um on every sensor the bogie LQG trusts its angle sensors ten times too
    much; designed for the loop's noise it makes less force from that noise (sampled loop, exact
    discrete Lyapunov), as a Kalman filter that weighs each sensor by its real noise must."""
    from railcar.controllers import sampled_loop
    from railcar.evaluation import DEFAULT_HARDWARE
    from railcar.studies.designs import design_case

    plant = build_plant(default_vehicle, SPEED, "bogie", DEFAULT_HARDWARE.actuator)
    implementation = DEFAULT_HARDWARE.implementation
    forces = {}
    for label, controller in (("real", design_case("lqg@bogie", default_vehicle, SPEED, DEFAULT_HARDWARE)),
                              ("1 um", LQGDesigner(sensor_noise_rms=1e-6).design(plant))):
        loop = sampled_loop(controller, implementation, plant)
        assert loop.stable
        forces[label] = float(np.max(loop.noise_force_rms()))
    assert forces["real"] < forces["1 um"]


def test_the_estimator_noise_settings_are_checked(default_vehicle):
    from railcar.controllers import DigitalImplementation

    plant = build_plant(default_vehicle, SPEED, "bogie")
    with pytest.raises(DesignError, match="sensor_noise_rms"):
        LQGDesigner(sensor_noise_rms=-1.0)
    with pytest.raises(DesignError, match="implementation must be a DigitalImplementation"):
        HinfDesigner(implementation="1 kHz")
    with pytest.raises(DesignError, match="gives none on y_b1, alpha_b1, y_b2, alpha_b2"):
        LQGDesigner(implementation=DigitalImplementation(sensor_noise_rms=0.0)).design(plant)
    with pytest.raises(DesignError, match="contradicts the implementation's sample time"):
        LQGDesigner(sample_time_s=2e-3, implementation=DigitalImplementation(sample_rate_hz=2500.0)).design(plant)


#: The force weight's corner and rise (docs/hardware.md: rising 100 times above 20 Hz).
ROLLOFF_HZ, ROLLOFF_RISE = 20.0, 100.0
#: slycot's gamma iteration on two scalings of one problem ends at gammas equal to 3e-8 (measured)
#: and at most 3e-5 apart across the scalings railcar tries; the central controllers there respond
#: alike to 1e-6 (measured). 1e-3 and 1e-4 leave that room and catch the failure seen (a factor of 49).
HINF_GAMMA_RTOL, HINF_RESPONSE_RTOL = 1e-3, 1e-4


def documented_hinf_plant(plant, noise_rms):
    """The documented H-infinity generalised plant, built here: exogenous inputs the disturbance per
    1.5 kN and each sensor's noise per its rms, regulated outputs the wheelset displacements per 1 mm,
    the car's lateral acceleration per 0.1 m/s^2 and the forces through ``W_u(s) = (1 / 10 kN)
    (s / w_r + 1) / (s / (100 w_r) + 1)``; states in mm, mrad and kN (powers of ten) and then balanced
    with slycot ``tb01id`` (railcar uses LAPACK ``gebal`` on A in powers of two). Forces in kN, each
    measurement per its noise rms."""
    import slycot

    names = plant.performance_names
    rows = [names.index(n) for n in ("y_1", "y_2", "y_3", "y_4", "car_lateral_acceleration")]
    weight = np.array([BRYSON_DISPLACEMENT_M] * 4 + [BRYSON_ACCELERATION_M_S2])[:, None]
    S, kn = np.array([_unit_in_mm_and_kn(n) for n in plant.state_names]), 1e3
    noise = np.asarray(noise_rms, dtype=float)
    A = plant.A * S[None, :] / S[:, None]
    B, Bd = plant.B * kn / S[:, None], plant.B_disturbance * DISTURBANCE_RMS_N / S[:, None]
    Cz, C = plant.C_performance[rows] * S[None, :] / weight, plant.C * S[None, :] / noise[:, None]
    Dzu = plant.D_performance_control[rows] * kn / weight
    Dzd = plant.D_performance_disturbance[rows] * DISTURBANCE_RMS_N / weight
    n, r, p, zeros = A.shape[0], B.shape[1], C.shape[0], np.zeros
    corner = 2 * np.pi * ROLLOFF_HZ
    high = ROLLOFF_RISE * corner
    gain = kn / BRYSON_FORCE_N * high / corner  # W_u(s) u = gain (s + corner) / (s + high) u_kn
    A_full = np.block([[A, zeros((n, r))], [zeros((r, n)), -high * np.eye(r)]])
    B_full = np.block([[Bd, zeros((n, p)), B], [zeros((r, 4 + p)), np.eye(r)]])
    C_full = np.block([[Cz, zeros((5, r))], [zeros((r, n)), gain * (corner - high) * np.eye(r)], [C, zeros((p, r))]])
    D_full = np.block([[Dzd, zeros((5, p)), Dzu], [zeros((r, 4 + p)), gain * np.eye(r)],
                       [zeros((p, 4)), np.eye(p), zeros((p, r))]])
    balanced = slycot.tb01id(A_full.shape[0], B_full.shape[1], C_full.shape[0], 10.0, A_full.copy(), B_full.copy(),
                             C_full.copy(), job="A")
    return control.ss(balanced[1], balanced[2], balanced[3], D_full), kn, noise


@pytest.mark.slow
@pytest.mark.parametrize("layout", ["wheelset", "bogie"])
def test_hinf_with_a_second_order_actuator_achieves_the_norm_of_an_independent_synthesis(default_vehicle, layout):
    """Defect 3 for H-infinity, and defect 4's noise weight: with a second-order actuator slycot
    returned gamma 0.050 on the bogie sensors for a loop of norm 2.45 (SI balanced plant). The design
    now equals an independent synthesis on the documented plant built here (the loop's noise per
    signal, mm and kN, another balancing): the same gamma, the same controller, and on that plant the
    controller's closed loop is stable with a frequency-sweep peak at gamma."""
    plant = build_plant(default_vehicle, SPEED, layout, Actuator(order=2))
    controller = HinfDesigner().design(plant)
    assert direct_closed_loop(controller).stable
    noise = [{"y": 1e-6, "a": 1e-5}[name[0]] for name in plant.output_names]  # 1 um, 10 urad: docs/hardware.md
    P, scale_u, scale_y = documented_hinf_plant(plant, noise)
    K, _, gamma, _ = control.hinfsyn(P, 4, 4)
    assert controller.design["gamma"] == pytest.approx(gamma, rel=HINF_GAMMA_RTOL)
    real = controller.realization
    ours = control.ss(real.A, real.B * scale_y[None, :], real.C / scale_u, real.D * scale_y[None, :] / scale_u)
    closed = P.lft(ours, nu=4, ny=4)
    assert np.max(np.linalg.eigvals(closed.A).real) < 0
    peak = max(np.linalg.norm(closed(1j * w), 2) for w in np.logspace(-2, 5, 2000))
    assert 0.95 * gamma < peak <= gamma * (1 + HINF_GAMMA_RTOL)
    for f in (0.3, 3.0, 30.0, 300.0):  # the controller itself, in SI
        s = 2j * np.pi * f
        independent = (K(s) * scale_u) / scale_y[None, :]
        assert np.linalg.norm(real.frequency_response(s) - independent, 2) <= HINF_RESPONSE_RTOL * np.linalg.norm(
            independent, 2)
