"""The nonlinear car and its loop compiled (numba): rates, exact Jacobians and wheel-rail signals.

The same equations as the numpy reference (:class:`railcar.dynamics.nonlinear.NonlinearCar` built with
``compiled=False``, and :class:`railcar.evaluation.nonlinear.NonlinearLoop` on it), written out per
wheelset and per wheel in scalar arithmetic so that numba compiles them into one machine-code call
of about a microsecond (the numpy version takes 20 to 140 us on four-element arrays). Tests compare
the two over random states, speeds, tracks, both contact geometries, with and without Maxwell
series dampers and controllers (``tests/dynamics/test_kernel.py``).

Everything a call needs is packed once into tuples of arrays (:func:`car_data`, and
``loop_data`` in :mod:`railcar.evaluation.nonlinear`), whose layout the ``CAR_*`` and ``LOOP_*``
positions below name; the tuple's types never change, so each function is compiled once for every
car and every loop. Compiled functions are cached on disk (numba's ``cache=True``: in the
``__pycache__`` folder beside this file, or under ``NUMBA_CACHE_DIR`` when that is set), so a new
process loads them in well under a second instead of compiling them again.

Equations (per wheelset ``w``; :mod:`railcar.dynamics.nonlinear`, :mod:`railcar.dynamics.contact`,
:mod:`railcar.dynamics.profile_contact`): creepages ``xi_y = y_dot / v - alpha``, ``xi_x = s alpha_dot /
v + rho(y) / r``; the two-cone law ``F_y = -2 f_22 xi_y eps + g(y) + F_flange(y)``, ``M_z = -2 f_11 s
xi_x eps``; on tabulated profiles the sum over the two wheels of ``(eps_i f_22,i (-xi_y) + a_i) c_i +
g_i`` and ``-s xi_x sum_i eps_i f_11,i``, with the tables interpolated linearly.
"""

from __future__ import annotations

import math
import os

import numba
import numpy as np

__all__ = ["CAR_PARAMETERS", "KERNEL_CACHE", "car_data", "car_jacobian", "car_rates", "car_rates_and_jacobian",
           "car_signals"]

#: Compiled functions are cached on disk (numba's cache: beside this file, or under NUMBA_CACHE_DIR).
KERNEL_CACHE = os.environ.get("RAILCAR_NUMBA_CACHE", "1") != "0"


def jit(function=None, *, inline: bool = False):
    """numba's ``njit`` with the disk cache (:data:`KERNEL_CACHE`); no fast-math: the results must equal
    the numpy reference's to rounding. ``inline``: compiled into each caller (the helpers that take the
    tuples of arrays: a call of a compiled function counts the references of every array it is passed)."""
    options = {"cache": KERNEL_CACHE, "nogil": True, "error_model": "numpy"}
    if inline:
        options["inline"] = "always"
    if function is None:
        return lambda f: numba.njit(**options)(f)
    return numba.njit(**options)(function)


N_DOF = 17
# positions in the car tuple of car_data
CAR_INVERSE_MASS, CAR_STIFFNESS, CAR_DAMPING, CAR_GRADIENTS, CAR_GRADIENTS_TOTAL = 0, 1, 2, 3, 4
CAR_SERIES_STIFFNESS, CAR_SERIES_DAMPING, CAR_BLOWOFF_FORCE, CAR_BLOWOFF_DAMPING = 5, 6, 7, 8
CAR_LATERAL, CAR_YAW, CAR_SCALARS, CAR_GRID, CAR_STACKED, CAR_SLOPES = 9, 10, 11, 12, 13, 14
#: The names of the car tuple's scalars (its ``CAR_SCALARS`` array), in order.
CAR_PARAMETERS = ("profiles", "gamma", "rise", "root_start", "root_width", "s", "r", "f_11", "f_22",
                  "friction_limit", "flange_clearance", "flange_stiffness", "gravity_per_rho", "F_u", "linear_law",
                  "wheel_load", "flange_contact_cos")
(P_PROFILES, P_GAMMA, P_RISE, P_ROOT_START, P_ROOT_WIDTH, P_S, P_R, P_F11, P_F22, P_LIMIT, P_CLEARANCE,
 P_FLANGE_STIFFNESS, P_GRAVITY_PER_RHO, P_FU, P_LINEAR, P_WHEEL_LOAD, P_FLANGE_COS) = range(len(CAR_PARAMETERS))


def car_data(car) -> tuple:
    """The tuple of arrays the compiled functions read for ``car`` (a :class:`NonlinearCar`)."""
    from .nonlinear import FLANGE_CONTACT_COS

    p, c = car.vehicle, car.contact
    scalars = np.zeros(len(CAR_PARAMETERS))
    values = {"profiles": 1.0 if car.profile is not None else 0.0, "gamma": p.gamma,
              "rise": c.root_conicity - p.gamma, "root_start": c.root_start, "root_width": c.root_width, "s": p.s,
              "r": p.r, "f_11": p.f_11, "f_22": p.f_22, "friction_limit": car._friction_limit,
              "flange_clearance": c.flange_clearance, "flange_stiffness": c.flange_stiffness,
              "gravity_per_rho": car._gravity_per_rho, "F_u": p.F_u, "linear_law": float(c.creep_law == "linear"),
              "wheel_load": car.wheel_load_n, "flange_contact_cos": FLANGE_CONTACT_COS}
    for k, name in enumerate(CAR_PARAMETERS):
        scalars[k] = values[name]
    if car.profile is not None:
        from .profile_contact import _stacked

        stacked, slopes = _stacked(car.profile)
        grid = np.ascontiguousarray(car.profile.lateral_m, dtype=float)
    else:
        grid, stacked, slopes = np.zeros(2), np.zeros((13, 2)), np.zeros((13, 1))
    gradients = np.ascontiguousarray(car._series_gradients, dtype=float).reshape(N_DOF, -1)
    return (np.ascontiguousarray(car.inverse_mass, dtype=float), np.ascontiguousarray(car.stiffness, dtype=float),
            np.ascontiguousarray(car.damping, dtype=float), gradients,
            np.ascontiguousarray(gradients * car._series_stiffness_total), np.array(car._series_stiffness, float),
            np.array(car._series_damping, float), np.array(car._blowoff_force, float),
            np.array(car._blowoff_damping, float), np.asarray(car.lateral_dofs, dtype=np.int64),
            np.asarray(car.yaw_dofs, dtype=np.int64), scalars, grid, np.ascontiguousarray(stacked, dtype=float),
            np.ascontiguousarray(slopes, dtype=float))


@jit
def _saturation(beta, linear):
    """Shen-Hedrick-Elkins ``epsilon(beta)`` and its slope (:func:`railcar.dynamics.contact.creep_saturation`)."""
    if linear:
        return 1.0, 0.0
    capped = min(beta, 3.0)
    beyond = max(beta, 3.0)
    factor = (1.0 - capped / 3.0 + capped * capped / 27.0) * (3.0 / beyond)
    if beta > 3.0:
        return factor, -1.0 / (beyond * beyond)
    return factor, -1.0 / 3.0 + 2.0 * capped / 27.0


@jit
def _flange(y, clearance, stiffness):
    """The flange's force and slope (:func:`railcar.dynamics.contact.flange_force`)."""
    excess = abs(y) - clearance
    if excess > 0.0:
        return -stiffness * np.sign(y) * excess, -stiffness
    return 0.0, 0.0


@jit
def _two_cone(P, y, alpha, y_dot, alpha_dot, v, out, d, want):
    """The two-cone law of one wheelset: ``out`` = (F_y, M_z, flange, creep lateral, epsilon, wheel Y) and,
    with ``want``, ``d`` (2 x 4) = d (F_y, M_z) / d (y, alpha, y_dot, alpha_dot)."""
    gamma, rise, start, width = P[P_GAMMA], P[P_RISE], P[P_ROOT_START], P[P_ROOT_WIDTH]
    s, r, f_11, f_22, limit = P[P_S], P[P_R], P[P_F11], P[P_F22], P[P_LIMIT]
    excess = abs(y) - start
    inside = min(max(excess, 0.0), width)
    ramp = inside * inside / (2.0 * width) + max(excess - width, 0.0)
    rho = gamma * y + rise * np.sign(y) * ramp
    rho_slope = gamma + rise * (inside / width)
    xi_y = y_dot / v - alpha
    xi_x = s * alpha_dot / v + rho / r
    longitudinal, lateral = f_11 * xi_x, f_22 * xi_y
    resultant = math.hypot(longitudinal, lateral)
    epsilon, epsilon_slope = _saturation(resultant / limit, P[P_LINEAR] != 0.0)
    flange, flange_slope = _flange(y, P[P_CLEARANCE], P[P_FLANGE_STIFFNESS])
    if P[P_GRAVITY_PER_RHO] != 0.0:
        gravity, gravity_slope = -P[P_GRAVITY_PER_RHO] * rho, -P[P_GRAVITY_PER_RHO] * rho_slope
    else:
        gravity, gravity_slope = -P[P_FU] * y, -P[P_FU]
    creep_lateral = -2.0 * f_22 * xi_y * epsilon
    out[0] = creep_lateral + gravity + flange
    out[1] = -2.0 * f_11 * s * xi_x * epsilon
    out[2] = flange
    out[3] = creep_lateral
    out[4] = epsilon
    out[5] = flange + 0.5 * (creep_lateral + gravity)
    if not want:
        return
    if resultant > 0.0:
        dbeta_dxi_x = f_11 * longitudinal / (resultant * limit)
        dbeta_dxi_y = f_22 * lateral / (resultant * limit)
    else:
        dbeta_dxi_x = dbeta_dxi_y = 0.0
    dFy_dxi_y = -2.0 * f_22 * (epsilon + xi_y * epsilon_slope * dbeta_dxi_y)
    dFy_dxi_x = -2.0 * f_22 * xi_y * epsilon_slope * dbeta_dxi_x
    dM_dxi_x = -2.0 * f_11 * s * (epsilon + xi_x * epsilon_slope * dbeta_dxi_x)
    dM_dxi_y = -2.0 * f_11 * s * xi_x * epsilon_slope * dbeta_dxi_y
    dxi_x_dy = rho_slope / r
    d[0, 0] = dFy_dxi_x * dxi_x_dy + gravity_slope + flange_slope
    d[0, 1] = -dFy_dxi_y
    d[0, 2] = dFy_dxi_y / v
    d[0, 3] = dFy_dxi_x * s / v
    d[1, 0] = dM_dxi_x * dxi_x_dy
    d[1, 1] = -dM_dxi_y
    d[1, 2] = dM_dxi_y / v
    d[1, 3] = dM_dxi_x * s / v


@jit
def _profiles(P, grid, stacked, slopes, y, alpha, y_dot, alpha_dot, v, out, d, want):
    """The tabulated law of one wheelset (:func:`railcar.dynamics.profile_contact.wheelset_forces` and
    the flange of :meth:`NonlinearCar._profile_laws`): ``out`` and ``d`` as :func:`_two_cone`'s."""
    s, r = P[P_S], P[P_R]
    count = grid.size
    clipped = min(max(y, grid[0]), grid[count - 1])
    index = min(np.searchsorted(grid, clipped, side="right") - 1, count - 2)
    offset = clipped - grid[index]
    inside = y > grid[0] and y < grid[count - 1]
    rho = stacked[0, index] + offset * slopes[0, index]
    rho_y = slopes[0, index] if inside else 0.0
    xi_y = y_dot / v - alpha
    xi_x = s * alpha_dot / v + rho / r
    per_load = P[P_LIMIT] / P[P_WHEEL_LOAD]
    lateral = 0.0
    moment = 0.0
    epsilons = np.empty(2)
    wheel = np.empty(2)
    coses = np.empty(2)
    gravities = np.empty(2)
    for side in range(2):
        row = 1 + 6 * side
        f_11 = stacked[row, index] + offset * slopes[row, index]
        f_22 = stacked[row + 1, index] + offset * slopes[row + 1, index]
        cos = stacked[row + 2, index] + offset * slopes[row + 2, index]
        spin = stacked[row + 3, index] + offset * slopes[row + 3, index]
        gravity = stacked[row + 4, index] + offset * slopes[row + 4, index]
        normal = stacked[row + 5, index] + offset * slopes[row + 5, index]
        creep_lateral = -f_22 * xi_y
        creep_longitudinal = f_11 * xi_x
        resultant = math.sqrt(creep_lateral * creep_lateral + creep_longitudinal * creep_longitudinal)
        limit = per_load * normal
        beta = resultant / limit
        epsilon, epsilon_slope = _saturation(beta, P[P_LINEAR] != 0.0)
        force = (epsilon * creep_lateral + spin) * cos + gravity
        lateral += force
        moment += epsilon * creep_longitudinal
        epsilons[side], wheel[side], coses[side], gravities[side] = epsilon, force, cos, gravity
        if not want:
            continue
        if inside:
            f_11_y, f_22_y = slopes[row, index], slopes[row + 1, index]
            cos_y, spin_y = slopes[row + 2, index], slopes[row + 3, index]
            gravity_y, normal_y = slopes[row + 4, index], slopes[row + 5, index]
        else:
            f_11_y = f_22_y = cos_y = spin_y = gravity_y = normal_y = 0.0
        # d (creep lateral, creep longitudinal) / d (y, alpha, y_dot, alpha_dot)
        dl0, dl1, dl2, dl3 = -f_22_y * xi_y, f_22, -f_22 / v, 0.0
        dg0, dg1, dg2, dg3 = f_11 * (rho_y / r) + f_11_y * xi_x, 0.0, 0.0, f_11 * (s / v)
        if resultant > 0.0:
            e0 = (creep_lateral * dl0 + creep_longitudinal * dg0) / resultant / limit
            e1 = (creep_lateral * dl1 + creep_longitudinal * dg1) / resultant / limit
            e2 = (creep_lateral * dl2 + creep_longitudinal * dg2) / resultant / limit
            e3 = (creep_lateral * dl3 + creep_longitudinal * dg3) / resultant / limit
        else:
            e0 = e1 = e2 = e3 = 0.0
        e0 -= beta * normal_y / normal
        e0, e1, e2, e3 = epsilon_slope * e0, epsilon_slope * e1, epsilon_slope * e2, epsilon_slope * e3
        lateral_cos = creep_lateral * cos
        d[0, 0] += (e0 * lateral_cos + epsilon * dl0 * cos + (epsilon * creep_lateral + spin) * cos_y
                    + spin_y * cos + gravity_y)
        d[0, 1] += e1 * lateral_cos + epsilon * dl1 * cos
        d[0, 2] += e2 * lateral_cos + epsilon * dl2 * cos
        d[0, 3] += e3 * lateral_cos + epsilon * dl3 * cos
        d[1, 0] += -s * (e0 * creep_longitudinal + epsilon * dg0)
        d[1, 1] += -s * (e1 * creep_longitudinal + epsilon * dg1)
        d[1, 2] += -s * (e2 * creep_longitudinal + epsilon * dg2)
        d[1, 3] += -s * (e3 * creep_longitudinal + epsilon * dg3)
    flange, flange_slope = _flange(y, P[P_CLEARANCE], P[P_FLANGE_STIFFNESS])
    if want:
        d[0, 0] += flange_slope
    out[0] = lateral + flange
    out[1] = -s * moment
    on_flange = abs(coses[0]) < P[P_FLANGE_COS] or abs(coses[1]) < P[P_FLANGE_COS]
    out[2] = flange + ((gravities[0] if y > 0.0 else gravities[1]) if on_flange else 0.0)
    out[3] = lateral - gravities[0] - gravities[1]
    out[4] = min(epsilons[0], epsilons[1])
    left = wheel[0] + (flange if y > 0.0 else 0.0)
    right = wheel[1] + (0.0 if y > 0.0 else flange)
    out[5] = left if abs(left) >= abs(right) else right


@jit(inline=True)
def _wheelset(car, w, q, q_dot, v, track, out, d, want):
    """One wheelset's laws (either geometry) at the car's state."""
    P = car[CAR_SCALARS]
    i, j = car[CAR_LATERAL][w], car[CAR_YAW][w]
    y = q[i] - track[w] if track.size else q[i]
    if want:
        d[:, :] = 0.0
    if P[P_PROFILES] != 0.0:
        _profiles(P, car[CAR_GRID], car[CAR_STACKED], car[CAR_SLOPES], y, q[j], q_dot[i], q_dot[j], v, out, d, want)
    else:
        _two_cone(P, y, q[j], q_dot[i], q_dot[j], v, out, d, want)
    return y


@jit(inline=True)
def _subtract_suspension(K, C, q, q_dot, force):
    """``force -= K q + C q_dot``: the suspension's and gravity's forces on the DOFs."""
    for i in range(N_DOF):
        total = 0.0
        for k in range(N_DOF):
            total += K[i, k] * q[k]
        damping = 0.0
        for k in range(N_DOF):
            damping += C[i, k] * q_dot[k]
        force[i] = force[i] - total - damping


@jit
def car_rates(car, x, v, track):
    """``x_dot`` of :meth:`NonlinearCar.rates` (no applied force; ``track`` empty: none)."""
    n = x.size
    q, q_dot, z = x[:N_DOF], x[N_DOF:2 * N_DOF], x[2 * N_DOF:]
    inverse_mass, K, C = car[CAR_INVERSE_MASS], car[CAR_STIFFNESS], car[CAR_DAMPING]
    force = np.zeros(N_DOF)
    out = np.empty(6)
    d = np.empty((2, 4))
    for w in range(4):
        _wheelset(car, w, q, q_dot, v, track, out, d, False)
        force[car[CAR_LATERAL][w]] = out[0]
        force[car[CAR_YAW][w]] = out[1]
    rates = np.empty(n)
    _subtract_suspension(K, C, q, q_dot, force)
    _series_rates(car, q, z, force, rates)
    for i in range(N_DOF):
        rates[i] = q_dot[i]
        rates[N_DOF + i] = inverse_mass[i] * force[i]
    return rates


@jit(inline=True)
def _series_rates(car, q, z, force, rates):
    """The Maxwell elements: their generalised force added to ``force``, their stroke rates into ``rates``;
    returns ``d z_dot / d (g . q - z)`` of each (:func:`railcar.dynamics.nonlinear.damper_stroke_rate`)."""
    count = z.size
    gain = np.empty(count)
    if count == 0:
        return gain
    G, G_total = car[CAR_GRADIENTS], car[CAR_GRADIENTS_TOTAL]
    k_one, c_1 = car[CAR_SERIES_STIFFNESS], car[CAR_SERIES_DAMPING]
    blowoff, c_2 = car[CAR_BLOWOFF_FORCE], car[CAR_BLOWOFF_DAMPING]
    compression = np.empty(count)
    for e in range(count):
        total = 0.0
        for k in range(N_DOF):
            total += G[k, e] * q[k]
        compression[e] = total - z[e]
        f = k_one[e] * compression[e]
        magnitude = abs(f)
        first = min(magnitude, blowoff[e]) / c_1[e]
        if magnitude > blowoff[e]:
            rates[2 * N_DOF + e] = np.sign(f) * (first + (magnitude - blowoff[e]) / c_2[e])
            gain[e] = k_one[e] / c_2[e]
        else:
            rates[2 * N_DOF + e] = np.sign(f) * first
            gain[e] = k_one[e] / c_1[e]
    for i in range(N_DOF):
        total = 0.0
        for e in range(count):
            total += G_total[i, e] * compression[e]
        force[i] -= total
    return gain


@jit
def car_rates_and_jacobian(car, x, v, track):
    """:meth:`NonlinearCar.rates_and_jacobian`: ``x_dot``, ``d x_dot / d x`` and ``d x_dot / d v``."""
    n = x.size
    n_series = n - 2 * N_DOF
    q, q_dot, z = x[:N_DOF], x[N_DOF:2 * N_DOF], x[2 * N_DOF:]
    inverse_mass, K, C = car[CAR_INVERSE_MASS], car[CAR_STIFFNESS], car[CAR_DAMPING]
    G, G_total = car[CAR_GRADIENTS], car[CAR_GRADIENTS_TOTAL]
    lateral, yaw = car[CAR_LATERAL], car[CAR_YAW]
    force = np.zeros(N_DOF)
    dF_dq = np.zeros((N_DOF, N_DOF))
    dF_dq_dot = np.zeros((N_DOF, N_DOF))
    out = np.empty(6)
    d = np.empty((2, 4))
    for w in range(4):
        _wheelset(car, w, q, q_dot, v, track, out, d, True)
        i, j = lateral[w], yaw[w]
        force[i], force[j] = out[0], out[1]
        for row, dof in ((0, i), (1, j)):
            dF_dq[dof, i] = d[row, 0]
            dF_dq[dof, j] = d[row, 1]
            dF_dq_dot[dof, i] = d[row, 2]
            dF_dq_dot[dof, j] = d[row, 3]
    _subtract_suspension(K, C, q, q_dot, force)
    rates = np.empty(n)
    gain = _series_rates(car, q, z, force, rates)
    jacobian = np.zeros((n, n))
    speed = np.zeros(n)
    for i in range(N_DOF):
        rates[i] = q_dot[i]
        rates[N_DOF + i] = inverse_mass[i] * force[i]
        jacobian[i, N_DOF + i] = 1.0
        m = inverse_mass[i]
        along = 0.0
        for k in range(N_DOF):
            series = 0.0
            for e in range(n_series):
                series += G_total[i, e] * G[k, e]
            jacobian[N_DOF + i, k] = m * (dF_dq[i, k] - K[i, k] - series)
            jacobian[N_DOF + i, N_DOF + k] = m * (dF_dq_dot[i, k] - C[i, k])
            along += dF_dq_dot[i, k] * q_dot[k]
        for e in range(n_series):
            jacobian[N_DOF + i, 2 * N_DOF + e] = m * G_total[i, e]
        speed[N_DOF + i] = -m * along / v
    for e in range(n_series):
        for k in range(N_DOF):
            jacobian[2 * N_DOF + e, k] = gain[e] * G[k, e]
        jacobian[2 * N_DOF + e, 2 * N_DOF + e] = -gain[e]
    return rates, jacobian, speed


@jit
def car_jacobian(car, x, v, track):
    """``d x_dot / d x`` of :meth:`NonlinearCar.jacobian`."""
    return car_rates_and_jacobian(car, x, v, track)[1]


@jit
def car_signals(car, states, speeds, tracks):
    """The wheel-rail figures of :meth:`NonlinearCar.wheel_rail_forces` at many states (rows of ``states``,
    at ``speeds``; ``tracks`` rows of 4, or no columns for none): arrays (rows x 4) of the displacement
    relative to the track, the lateral force, the wheel's lateral force, the flange force and the
    creep saturation."""
    count = states.shape[0]
    y_rel = np.empty((count, 4))
    lateral = np.empty((count, 4))
    wheel = np.empty((count, 4))
    flange = np.empty((count, 4))
    saturation = np.empty((count, 4))
    out = np.empty(6)
    d = np.empty((2, 4))
    for k in range(count):
        x = states[k]
        track = tracks[k]
        for w in range(4):
            y = _wheelset(car, w, x[:N_DOF], x[N_DOF:2 * N_DOF], speeds[k], track, out, d, False)
            y_rel[k, w] = y
            lateral[k, w], flange[k, w], saturation[k, w], wheel[k, w] = out[0], out[2], out[4], out[5]
    return y_rel, lateral, wheel, flange, saturation
