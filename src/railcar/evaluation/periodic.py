"""Periodic orbits of the nonlinear loop: single shooting, Floquet multipliers, and their
continuation in speed by pseudo-arclength (stable and unstable limit cycles alike).

An orbit is ``(z0, T, v)``: a state on the Poincare section ``y_1 = 0`` (the leading wheelset
crossing the track centre), its period and the speed. Shooting solves

    z(T; z0, v) - z0 = 0,   y_1(z0) = 0,   tau . (u - u_predicted) = 0

by Newton's method with the exact derivatives of the flow: the monodromy matrix ``Phi(T)`` and
``dz(T)/dv`` from the variational equations ``Phi_dot = J Phi``, ``psi_dot = J psi + df/dv``
integrated with the orbit (the vector field is continuous at the flange, its Jacobian jumps: the
variational equations hold as they are). The eigenvalues of ``Phi(T)`` are the Floquet
multipliers; the orbit is stable when all but the trivial one (1, along the flow) lie inside the
unit circle. The unknowns are scaled (:data:`SCALES`) so that the arclength measures
displacements, rates, period and speed alike.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..dynamics.assembly import N_DOF
from ..errors import AnalysisError
from ..units import m_s_to_kmh
from .nonlinear import NonlinearLoop

__all__ = ["PeriodicOrbit", "continue_orbits", "orbit_near_hopf", "shoot_orbit"]

#: Scale of each kind of unknown in the arclength and the Newton norm: 10 mm, 0.3 m/s, 0.2 s, 10 m/s;
#: actuator and controller states by a newton-metre-free 1.
SCALES = {"displacement": 1e-2, "rate": 0.3, "period": 0.2, "speed": 10.0, "other": 1.0}
#: Newton converges when the scaled correction is below this: 0.1 um, 0.03 um/s; the integration's
#: own error (:data:`SHOOTING_RTOL`) keeps the corrections from falling much below 1e-8.
NEWTON_TOLERANCE = 1e-7
NEWTON_ITERATIONS = 8
#: A continuation step is accepted only if the branch turned by less than 45 degrees over it and the
#: corrector stayed within twice the step of the last orbit (no jump to another part of a branch).
MIN_TANGENT_COSINE = np.cos(np.pi / 4)
#: The step grows after easy corrections up to this multiple of the one asked for.
MAX_STEP_GROWTH = 3.0
#: Newton iterations allowed to a continuation step before it is shortened.
CONTINUATION_ITERATIONS = 5
#: Integration tolerance of the shooting (the monodromy matrix is part of the state).
SHOOTING_RTOL = 1e-8


@dataclass(frozen=True)
class PeriodicOrbit:
    """One periodic orbit: its section state, period, speed, Floquet multipliers and amplitude.

    Parameters
    ----------
    state : numpy.ndarray of shape (n_states,)
        The loop's state where the orbit crosses the section ``y_1 = 0`` (SI units: m, rad, m/s,
        rad/s; actuator forces N).
    period_s : float
        The period, s.
    speed_m_s : float
        The speed, m/s.
    multipliers : numpy.ndarray of shape (n_states,)
        The Floquet multipliers, the eigenvalues of the monodromy matrix, complex, dimensionless.
    amplitude_m : float
        The largest lateral displacement of any wheelset over the orbit, m.
    """

    state: np.ndarray = field(repr=False)
    period_s: float
    speed_m_s: float
    multipliers: np.ndarray = field(repr=False)
    amplitude_m: float

    @property
    def frequency_hz(self) -> float:
        """The orbit's frequency ``1 / period_s``, Hz."""
        return 1.0 / self.period_s

    @property
    def stable(self) -> bool:
        """All multipliers but the one nearest 1 inside the unit circle."""
        moduli = np.abs(self.multipliers)
        trivial = np.argmin(np.abs(self.multipliers - 1.0))
        return bool(np.all(np.delete(moduli, trivial) < 1.0))

    @property
    def largest_multiplier(self) -> float:
        """The largest modulus of the multipliers but the trivial one (nearest 1), dimensionless: below
        1 the orbit is stable."""
        trivial = np.argmin(np.abs(self.multipliers - 1.0))
        return float(np.max(np.delete(np.abs(self.multipliers), trivial)))

    def to_dict(self) -> dict[str, Any]:
        return {"speed_m_s": self.speed_m_s, "speed_km_h": m_s_to_kmh(self.speed_m_s), "amplitude_m": self.amplitude_m,
                "frequency_hz": self.frequency_hz, "stable": self.stable,
                "largest_floquet_multiplier": self.largest_multiplier}


def _scales(loop: NonlinearLoop) -> np.ndarray:
    n = loop.n_states
    scale = np.full(n + 2, SCALES["other"])
    scale[:N_DOF] = SCALES["displacement"]
    scale[N_DOF:2 * N_DOF] = SCALES["rate"]
    scale[2 * N_DOF:loop.car.n_states] = SCALES["displacement"]  # the damper strokes
    scale[n], scale[n + 1] = SCALES["period"], SCALES["speed"]
    return scale


def _flow(loop: NonlinearLoop, z0: np.ndarray, period: float, speed: float, samples: int = 400):
    """``z(T)``, ``Phi(T)``, ``dz(T)/dv`` and the orbit's wheelset displacements at ``samples`` times."""
    n = loop.n_states
    times = np.linspace(0.0, period, samples)
    if loop.kernel is not None:  # scipy's DOP853 on the same equations, compiled (railcar.dynamics.compiled_loop)
        from ..dynamics.compiled_loop import dop853_coefficients, dop853_variational

        if not (np.all(np.isfinite(z0)) and np.isfinite(period) and period > 0.0 and np.isfinite(speed)
                and speed > 0.0):
            raise AnalysisError(f"the shooting integration failed: a state, period ({period!r} s) or speed "
                                f"({speed!r} m/s) that is not finite and positive")
        end, displacements, status = dop853_variational(
            loop.kernel, np.array([speed, 0.0, speed]), np.ascontiguousarray(z0, dtype=float), float(period), times,
            SHOOTING_RTOL, SHOOTING_RTOL * 1e-3, np.asarray(loop.car.lateral_dofs, dtype=np.int64),
            dop853_coefficients())
        if status != 0:
            raise AnalysisError("the shooting integration failed: Required step size is less than spacing between "
                                "numbers.")
        return end[:n], end[n:n + n * n].reshape(n, n), end[n + n * n:], displacements
    from scipy.integrate import solve_ivp

    def rates(t: float, w: np.ndarray) -> np.ndarray:
        z = w[:n]
        phi = w[n:n + n * n].reshape(n, n)
        psi = w[n + n * n:]
        z_dot, jacobian, speed_derivative = loop.rates_jacobian_and_speed_derivative(t, z, speed)
        return np.concatenate([z_dot, (jacobian @ phi).ravel(), jacobian @ psi + speed_derivative])

    start = np.concatenate([z0, np.eye(n).ravel(), np.zeros(n)])
    solution = solve_ivp(rates, (0.0, period), start, method="DOP853", t_eval=times, rtol=SHOOTING_RTOL,
                         atol=SHOOTING_RTOL * 1e-3)
    if not solution.success:
        raise AnalysisError(f"the shooting integration failed: {solution.message}")
    end = solution.y[:, -1]
    displacements = solution.y[loop.car.lateral_dofs]
    return end[:n], end[n:n + n * n].reshape(n, n), end[n + n * n:], displacements


def _residual_and_jacobian(loop: NonlinearLoop, unknowns: np.ndarray, tangent: np.ndarray | None,
                           predicted: np.ndarray | None, scale: np.ndarray):
    n = loop.n_states
    z0, period, speed = unknowns[:n], unknowns[n], unknowns[n + 1]
    end, monodromy, speed_derivative, displacements = _flow(loop, z0, period, speed)
    section = loop.car.lateral_dofs[0]
    residual = [end - z0, [z0[section]]]
    jacobian = np.zeros((n + 2, n + 2))
    jacobian[:n, :n] = monodromy - np.eye(n)
    jacobian[:n, n] = loop.rates_at_speed(period, end, speed)
    jacobian[:n, n + 1] = speed_derivative
    jacobian[n, section] = 1.0
    if tangent is not None:
        residual.append([tangent @ ((unknowns - predicted) / scale)])
        jacobian[n + 1] = tangent / scale
    return np.concatenate(residual), jacobian, monodromy, displacements


def _newton(loop: NonlinearLoop, unknowns: np.ndarray, scale: np.ndarray, tangent: np.ndarray | None = None,
            predicted: np.ndarray | None = None, iterations: int = NEWTON_ITERATIONS):
    """Newton's method on the shooting equations (the speed fixed when ``tangent`` is None): the
    solution, its monodromy matrix, wheelset displacements, the equations' Jacobian, the iterations."""
    n = loop.n_states
    for iteration in range(1, iterations + 1):
        residual, jacobian, monodromy, displacements = _residual_and_jacobian(loop, unknowns, tangent, predicted,
                                                                              scale)
        if tangent is None:  # the speed is fixed: drop its column and the arclength row
            step = np.linalg.lstsq(jacobian[:n + 1, :n + 1] * scale[:n + 1], -residual, rcond=None)[0] * scale[:n + 1]
            step = np.append(step, 0.0)
        else:
            step = np.linalg.solve(jacobian * scale, -residual) * scale
        unknowns = unknowns + step
        if not np.all(np.isfinite(unknowns)) or unknowns[n] <= 0.0:
            raise AnalysisError("the shooting diverged")
        if np.max(np.abs(step / scale)) < NEWTON_TOLERANCE:
            # the last correction is below the tolerance: its flow's derivatives are the orbit's
            return unknowns, monodromy, displacements, jacobian, iteration
    raise AnalysisError(f"the shooting did not converge in {iterations} Newton iterations")


def _orbit(loop: NonlinearLoop, unknowns: np.ndarray, monodromy: np.ndarray, displacements: np.ndarray
           ) -> PeriodicOrbit:
    n = loop.n_states
    return PeriodicOrbit(unknowns[:n].copy(), float(unknowns[n]), float(unknowns[n + 1]),
                         np.linalg.eigvals(monodromy), float(np.max(np.abs(displacements))))


def shoot_orbit(loop: NonlinearLoop, state: np.ndarray, period_s: float) -> PeriodicOrbit:
    """The periodic orbit of ``loop`` (at its constant speed) near ``state`` and ``period_s``.

    Corrected by Newton with the speed fixed; ``state`` should lie on or near the section ``y_1 = 0``
    (:func:`railcar.studies.hunting.section_state` finds such a state on a simulated cycle).

    Parameters
    ----------
    loop : NonlinearLoop
        The loop, at a constant speed (its speed at ``t = 0`` is used).
    state : numpy.ndarray of shape (n_states,)
        The guess of the loop's state on the section (SI units).
    period_s : float
        The guess of the period, s.

    Returns
    -------
    PeriodicOrbit
        The corrected orbit with its Floquet multipliers.

    Raises
    ------
    AnalysisError
        If the shooting integration fails, Newton diverges (a non-finite state or a period not
        positive) or does not converge in :data:`NEWTON_ITERATIONS` iterations.
    """
    speed = float(loop.speed(0.0))
    z0 = np.asarray(state, dtype=float).copy()
    unknowns = np.concatenate([z0, [period_s, speed]])
    corrected, monodromy, displacements, _, _ = _newton(loop, unknowns, _scales(loop))
    return _orbit(loop, corrected, monodromy, displacements)


def orbit_near_hopf(loop: NonlinearLoop, hopf_speed_m_s: float, mode_state: np.ndarray, period_s: float,
                    amplitude_m: float = 3e-4) -> PeriodicOrbit:
    """The small periodic orbit born at a Hopf point: the guess is the critical mode ``mode_state`` (on
    the section, moving left) scaled to ``amplitude_m`` at ``hopf_speed_m_s``; Newton then solves for the
    state, the period and the speed with the leading wheelset's section velocity held at the guess's
    (near a Hopf point the speed is a regular function of the amplitude, the amplitude is not of it)."""
    n = loop.n_states
    section = loop.car.lateral_dofs[0]
    state = np.zeros(n)
    state[:mode_state.size] = mode_state * (amplitude_m / np.max(np.abs(mode_state[loop.car.lateral_dofs])))
    state[section] = 0.0
    guess = np.concatenate([state, [period_s, hopf_speed_m_s]])
    hold = np.zeros(n + 2)
    hold[N_DOF + section] = 1.0  # the row tau . (u - guess) / scale = 0 holds y_1_dot
    corrected, monodromy, displacements, _, _ = _newton(loop, guess, _scales(loop), hold, guess)
    return _orbit(loop, corrected, monodromy, displacements)


def continue_orbits(loop: NonlinearLoop, orbit: PeriodicOrbit, speed_range_m_s: tuple[float, float],
                    step: float = 0.05, max_orbits: int = 60, min_amplitude_m: float = 2e-4,
                    direction: float = -1.0, progress: Callable[[int], object] | None = None
                    ) -> tuple[list[PeriodicOrbit], str]:
    """Follow the branch of ``orbit`` by pseudo-arclength continuation (scaled step ``step``, adapted).

    First towards decreasing speed when ``direction`` is -1, until the speed leaves
    ``speed_range_m_s``, the amplitude falls below ``min_amplitude_m`` (the branch ends at a Hopf
    point there) or ``max_orbits`` orbits (the speed is an unknown: ``loop``'s own is not used).
    A step that fails is halved down to a 64th of ``step``, then leaps two steps once; the step
    grows after easy corrections up to :data:`MAX_STEP_GROWTH` times ``step``.

    Parameters
    ----------
    loop : NonlinearLoop
        The loop (its speed is replaced by the continuation's).
    orbit : PeriodicOrbit
        The orbit the branch starts from (:func:`shoot_orbit`).
    speed_range_m_s : tuple of float
        ``(low, high)``, m/s: the continuation ends at the first orbit outside it.
    step : float, optional
        The arclength step in the scaled unknowns (:data:`SCALES`), dimensionless; default 0.05.
    max_orbits : int, optional
        The most orbits on the branch, the first included; default 60.
    min_amplitude_m : float, optional
        The amplitude below which the branch is taken to end at a Hopf point, m; default 2e-4.
    direction : float, optional
        Its sign chooses the first direction: negative (default -1) towards decreasing speed,
        positive towards increasing speed.
    progress : callable or None, optional
        Called as ``progress(1)`` after each orbit found; ``None`` (default): no report.

    Returns
    -------
    orbits : list of PeriodicOrbit
        The orbits of the branch, ``orbit`` first.
    reason : str
        Why the continuation ended: ``"orbits"`` (``max_orbits`` reached), ``"hopf"``,
        ``"speed range"`` or ``"no convergence"``.

    Raises
    ------
    AnalysisError
        If the shooting integration fails at ``orbit`` itself.
    """
    n = loop.n_states
    scale = _scales(loop)
    unknowns = np.concatenate([orbit.state, [orbit.period_s, orbit.speed_m_s]])
    _, jacobian, _, _ = _residual_and_jacobian(loop, unknowns, None, None, scale)
    tangent = _null_vector(jacobian[:n + 1] * scale)
    if tangent[-1] * direction < 0:
        tangent = -tangent
    orbits = [orbit]
    low, high = speed_range_m_s
    size = step
    reason, leaped = "orbits", False
    while len(orbits) < max_orbits:
        predicted = unknowns + size * tangent * scale
        try:
            corrected, monodromy, displacements, jacobian, iterations = _newton(
                loop, predicted, scale, tangent, predicted, CONTINUATION_ITERATIONS)
        except AnalysisError:
            size, leaped, failure = _shorter(size, step, leaped)
            if failure:
                reason = failure
                break
            continue
        new_tangent = _null_vector(jacobian[:n + 1] * scale)
        if new_tangent @ tangent < 0:
            new_tangent = -new_tangent
        distance = np.linalg.norm((corrected - unknowns) / scale)
        # a leap over a grazing contact may turn the branch at its corner: only its distance is checked
        if distance > 2.0 * size or (new_tangent @ tangent < MIN_TANGENT_COSINE and not leaped):
            # the corrector landed elsewhere on the branch (or on another one): step shorter
            size, leaped, failure = _shorter(size, step, leaped)
            if failure:
                reason = failure
                break
            continue
        new = _orbit(loop, corrected, monodromy, displacements)
        unknowns, tangent, leaped = corrected, new_tangent, False
        orbits.append(new)
        if progress is not None:
            progress(1)
        if new.amplitude_m < min_amplitude_m:
            reason = "hopf"
            break
        if not low <= new.speed_m_s <= high:
            reason = "speed range"
            break
        # an easy correction lengthens the next step, a hard one shortens it (never below the floor)
        size = min(size * (1.5 if iterations <= 3 else 1.2 if iterations <= 4 else 0.8), MAX_STEP_GROWTH * step)
    return orbits, reason


def _shorter(size: float, step: float, leaped: bool) -> tuple[float, bool, str]:
    """The next step after a failed one: half as long, down to a 64th of ``step``; there, once, a leap of
    two steps (a grazing contact with the flange, where the flow is only once differentiable, stops
    Newton on short steps and not on a step over it); after that the continuation ends."""
    if size / 2.0 >= step / 64:
        return size / 2.0, leaped, ""
    if not leaped:
        return 2.0 * step, True, ""
    return size, leaped, "no convergence"


def _null_vector(matrix: np.ndarray) -> np.ndarray:
    """The unit vector spanning the null space of a full-row-rank (n-1) x n matrix."""
    _, _, vt = np.linalg.svd(matrix)
    return vt[-1] / np.linalg.norm(vt[-1])
