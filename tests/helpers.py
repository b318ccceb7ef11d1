"""Helpers shared by several test modules."""

from __future__ import annotations

import numpy as np
import scipy.linalg
import slycot

from railcar.dynamics.assembly import N_DOF, assemble_lateral_model
from railcar.lti import balance_state_space

FREQUENCIES = np.logspace(-2, 4, 60)


def frequency_response_error(realization, fraction, frequencies=FREQUENCIES) -> float:
    """Largest relative 2-norm difference between a realisation and direct evaluation of its fraction."""
    return max(np.linalg.norm(realization.frequency_response(1j * w) - fraction(1j * w), 2)
               / np.linalg.norm(fraction(1j * w), 2) for w in frequencies)


def staircase_controllable_order(A, B):
    """Order of the controllable part by slycot's staircase algorithm (ab01nd), balanced system."""
    A_b, B_b, _, _ = balance_state_space(A, B, np.zeros((1, A.shape[0])))
    B_b = B_b / np.linalg.norm(B_b, axis=0)
    result = slycot.ab01nd(A.shape[0], B.shape[1], A_b.copy(), B_b.copy(), jobz="N", tol=1e-10)
    return result[2]


def pencil(vehicle, speed):
    """``(left, right)`` of the generalised eigenproblem of the second-order matrices (QZ, M never
    inverted, A never formed), with one descriptor row per Maxwell damper taken one by one from the
    element list (not lumped as railcar lumps them): ``c_j z_j_dot = k_j (g_j . q - z_j)``."""
    from railcar.dynamics.assembly import suspension_elements, vehicle_bodies

    model = assemble_lateral_model(vehicle)
    bodies = vehicle_bodies(vehicle)
    maxwell = [(e.coefficient, getattr(vehicle, e.series_parameter), e.elongation_gradient(bodies))
               for e in suspension_elements(vehicle)
               if e.series_parameter and getattr(vehicle, e.series_parameter) is not None and e.coefficient > 0]
    m = len(maxwell)
    zeros, identity = np.zeros((N_DOF, N_DOF)), np.eye(N_DOF)
    stiffness = model.stiffness() + sum((k * np.outer(g, g) for _, k, g in maxwell), np.zeros((N_DOF, N_DOF)))
    coupling = np.column_stack([k * g for _, k, g in maxwell]) if m else np.zeros((N_DOF, 0))
    left = np.block([[zeros, identity, np.zeros((N_DOF, m))],
                     [-stiffness, -model.damping(speed), coupling],
                     [coupling.T, np.zeros((m, N_DOF)), -np.diag([k for _, k, _ in maxwell]).reshape(m, m)]])
    right = scipy.linalg.block_diag(identity, model.mass, np.diag([c for c, _, _ in maxwell]).reshape(m, m))
    return left, right


def pencil_max_real(vehicle, speed):
    """Largest real part of the eigenvalues of :func:`pencil`."""
    return np.max(scipy.linalg.eigvals(*pencil(vehicle, speed)).real)


def pencil_least_stable(vehicle, speed):
    """The eigenvalue of :func:`pencil` with the largest real part (upper of a pair)."""
    values = scipy.linalg.eigvals(*pencil(vehicle, speed))
    return values[np.lexsort((-values.imag, -values.real))[0]]


def bisect_crossing(vehicle, low, high, iterations=60):
    for _ in range(iterations):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if pencil_max_real(vehicle, middle) < 0 else (low, middle)
    return 0.5 * (low + high)


def independent_critical_speed_of(vehicle, low=20.0, high=140.0, points=49):
    """The first crossing on a grid of its own (unrelated to railcar's), refined by plain bisection
    of :func:`pencil_max_real`: an independent route to the critical speed, m/s."""
    grid = np.linspace(low, high, points)
    signs = [pencil_max_real(vehicle, v) >= 0 for v in grid]
    first = signs.index(True)
    return bisect_crossing(vehicle, grid[first - 1], grid[first])


def rosenbrock_zeros(A, B, C):
    """Finite generalised eigenvalues of the Rosenbrock pencil, by scipy's QZ (no slycot)."""
    A_b, B_b, C_b, _ = balance_state_space(A, B, C)
    n, m = A.shape[0], B.shape[1]
    pencil = np.block([[A_b, B_b], [-C_b, np.zeros((C.shape[0], m))]])
    E = scipy.linalg.block_diag(np.eye(n), np.zeros((m, m)))
    alpha, beta = scipy.linalg.eigvals(pencil, E, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-9 * np.abs(alpha)
    return alpha[finite] / beta[finite]


def kinematic_swing(lateral_m, delta_r_m, start_m: float, e0_r0: float, span_m: float, rtol: float, atol: float):
    """The wheelset's kinematic oscillation ``y'' = -delta_r(y) / (2 e0 r0)`` (delta_r linear between
    the table's points) released at rest at ``start_m``, integrated independently of railcar (scipy's
    DOP853) over ``span_m`` of track: ``(distance to the far turning point, that point, distance to
    the last return to rest at the start side)``."""
    from scipy.integrate import solve_ivp

    def slope_change(_x: float, state: np.ndarray) -> list[float]:
        return [state[1], -np.interp(state[0], lateral_m, delta_r_m) / (2.0 * e0_r0)]

    def at_far(_x: float, state: np.ndarray) -> float:
        return state[1]

    def at_start(_x: float, state: np.ndarray) -> float:
        return state[1]

    at_far.direction, at_start.direction = -1, 1
    run = solve_ivp(slope_change, [0.0, span_m], [start_m, 0.0], events=(at_far, at_start), method="DOP853",
                    rtol=rtol, atol=atol)
    assert run.success
    return float(run.t_events[0][0]), float(run.y_events[0][0][0]), float(run.t_events[1][-1])


def table_cell(value: float, scale: float = 1.0, unit: str = "") -> str:
    """A number as railcar's text tables print it: three significant digits, then its unit."""
    return f"{value * scale:.3g}{unit}"
