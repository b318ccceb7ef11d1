"""The nonlinear car: the 17 degrees of freedom of the linear model with nonlinear wheel-rail forces.

``M q_dd + C_s q_d + (K_s + K_g) q = sum_w [F_y,w e_y,w + M_z,w e_alpha,w] + E_f f + E_d d``

The suspension matrices ``M``, ``C_s``, ``K_s`` and the gravitational roll terms ``K_g`` are those
of the linear model (:func:`railcar.dynamics.assembly.assemble_lateral_model`); the wheel-rail
forces ``F_y,w`` and moments ``M_z,w`` of each wheelset are :mod:`railcar.dynamics.contact`'s
(profile, creep saturation, flange). With small motion they are the linear model's, so the
Jacobian of :meth:`NonlinearCar.rates` at rest is the linear plant's ``A`` (a test checks it); away
from rest :meth:`NonlinearCar.jacobian` is exact, for the stiff integrators.

State: ``x = [q; q_dot; z]``: the 34 of :data:`railcar.dynamics.plant.STATE_NAMES` and the strokes
``z`` of the Maxwell elements (:class:`~railcar.dynamics.assembly.SeriesDamper`, none in the paper's
model). Each element's force ``F = k (g . q - z)`` passes through its damper, whose full law is
two-stage when a blow-off force ``F_b`` is given: ``F = c_1 z_dot`` up to ``F_b``, then
``F = sign(z_dot) (F_b + c_2 (|z_dot| - F_b / c_1))`` (:func:`damper_stroke_rate` inverts it, so the
stroke's rate is explicit). Below ``F_b`` it is the linear model's element. The speed is an argument of
every evaluation, so that it may change with time (the ramp method).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from ..units import as_array, as_speed, shown
from ..vehicle import VehicleParameters
from .assembly import DOF_INDEX, N_DOF, WHEELSETS, assemble_lateral_model, check_vehicle
from .contact import creep_saturation, flange_force, half_rolling_radius_difference
from .profile_contact import profile_contact, wheelset_forces

__all__ = ["FLANGE_CONTACT_COS", "NonlinearCar", "WheelRailForces", "damper_stroke_rate"]

#: On real profiles a wheel is in flange contact where its contact angle exceeds 45 degrees (the
#: S1002 tread and flange root stay below 20 degrees, its flange is at 60 to 70).
FLANGE_CONTACT_COS = float(np.cos(np.radians(45.0)))


def damper_stroke_rate(force: np.ndarray, damping: np.ndarray, blowoff_force: np.ndarray,
                       blowoff_damping: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The stroke rate ``z_dot`` (m/s) of a two-stage damper carrying ``force`` (N), and ``d z_dot / d F``.

    The inverse of the damper's law (module docstring): ``F / c_1`` up to the blow-off force ``F_b``,
    then ``sign(F) (F_b / c_1 + (|F| - F_b) / c_2)``. ``blowoff_force`` ``inf`` is a single-stage damper.
    Each argument is a number or an array of them (the dampers, broadcast together): the force finite,
    the dampings positive, the blow-off force positive (``inf`` allowed); else
    :class:`~railcar.errors.SimulationError` naming it."""
    arrays = []
    for name, value, unit in (("force", force, "N"), ("damping", damping, "N s/m"),
                              ("blow-off force", blowoff_force, "N"), ("blow-off damping", blowoff_damping, "N s/m")):
        array = as_array(f"the damper {name} [{unit}]", value, SimulationError, finite=name != "blow-off force")
        if name != "force" and not (array.size == 0 or (array.min() > 0.0 and not np.isnan(array).any())):
            raise SimulationError(f"the damper {name} [{unit}] must be positive, got {shown(value)}")
        arrays.append(array)
    try:
        np.broadcast_shapes(*(array.shape for array in arrays))
    except ValueError:
        raise SimulationError(f"the damper force, dampings and blow-off force have shapes that do not fit together: "
                              f"{', '.join(str(array.shape) for array in arrays)}") from None
    return _stroke_rate(*arrays)


def _stroke_rate(force: np.ndarray, damping: np.ndarray, blowoff_force: np.ndarray,
                 blowoff_damping: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`damper_stroke_rate` of arguments known to be right (the car's own, each evaluation)."""
    magnitude = np.abs(force)
    beyond = magnitude > blowoff_force
    first = np.minimum(magnitude, blowoff_force) / damping
    second = np.where(beyond, (magnitude - blowoff_force) / blowoff_damping, 0.0)
    return np.sign(force) * (first + second), np.where(beyond, 1.0 / blowoff_damping, 1.0 / damping)


@dataclass(frozen=True)
class WheelRailForces:
    """The wheel-rail forces on the four wheelsets (arrays of 4, SI).

    The lateral force (creep, gravity and flange), yaw moment, the flange's part, the creep's
    lateral part, the creep saturation factor, and the lateral force on the more loaded side's
    wheel (flange plus half of the rest) for ``Y / Q``. Each field holds one value per wheelset,
    in the order of :data:`~railcar.dynamics.assembly.WHEELSETS`.

    Parameters
    ----------
    lateral_force_n : numpy.ndarray of shape (4,)
        The whole lateral force of the rails on each wheelset (creep, gravitational and flange), N.
    yaw_moment_n_m : numpy.ndarray of shape (4,)
        The yaw moment of the creep forces on each wheelset, N m.
    flange_force_n : numpy.ndarray of shape (4,)
        The flange's part of the lateral force, N (on real profiles also the gravitational force of a
        wheel whose contact angle is a flange's, :data:`FLANGE_CONTACT_COS`).
    creep_lateral_force_n : numpy.ndarray of shape (4,)
        The lateral creep force, N (on real profiles with the spin creep's lateral force: the lateral
        force without the normal forces' gravitational part and the flange).
    saturation : numpy.ndarray of shape (4,)
        The creep saturation factor ``epsilon``, dimensionless (1: Kalker's linear law; on real
        profiles the smaller of the two wheels').
    wheel_lateral_force_n : numpy.ndarray of shape (4,)
        The lateral force on the more loaded wheel, N, the ``Y`` of Nadal's ``Y / Q``.
    """

    lateral_force_n: np.ndarray
    yaw_moment_n_m: np.ndarray
    flange_force_n: np.ndarray
    creep_lateral_force_n: np.ndarray
    saturation: np.ndarray
    wheel_lateral_force_n: np.ndarray


def _speed(speed_m_s: object) -> float:
    """The speed of an evaluation, m/s, or :class:`~railcar.errors.SpeedError` unless finite and positive
    (a float in range passes at once: the integrators evaluate the car tens of thousands of times)."""
    if isinstance(speed_m_s, float) and 0.0 < speed_m_s < math.inf:
        return speed_m_s
    return as_speed(speed_m_s)


def _vector(name: str, value: object, size: int, allow_none: bool = False) -> np.ndarray | None:
    """``value`` as ``size`` finite floats, or :class:`~railcar.errors.SimulationError` naming it (a float
    array of the right shape and finite passes at once, as :func:`_speed`: its dot product with itself
    is finite, which a NaN or an infinity never is; one that overflows goes the exact way)."""
    if value is None and allow_none:
        return None
    if (type(value) is np.ndarray and value.shape == (size,) and value.dtype.kind == "f"
            and math.isfinite(value.dot(value))):
        return value
    array = as_array(name, value, SimulationError)
    if array.shape != (size,):
        raise SimulationError(f"{name} must be {size} numbers, got shape {array.shape}: {shown(value)}")
    return array


class NonlinearCar:
    """The car of ``vehicle`` with its contact parameters ``vehicle.contact``.

    Every evaluation checks its arguments: a state of :attr:`n_states` finite numbers (``q`` and
    ``q_dot``: 17 each), a finite positive speed (m/s), 17 applied forces and 4 track positions (m),
    or it raises :class:`~railcar.errors.SimulationError` (:class:`~railcar.errors.SpeedError`) naming
    the value.

    ``compiled`` (the default, unless the environment variable ``RAILCAR_NUMBA`` is ``0``):
    :meth:`rates`, :meth:`jacobian`, :meth:`rates_and_jacobian` and :meth:`wheel_rail_signals` run the
    compiled kernel of :mod:`railcar.dynamics.kernel` (about a microsecond a call inside the compiled
    integrators, a few from Python); ``compiled=False`` runs the numpy reference below (20 to 140 us),
    which the tests compare the kernel with.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle (Table 2 of the paper, SI units) with its contact parameters ``vehicle.contact``
        (two-cone law or real profiles, creep law, flange).
    compiled : bool or None, optional
        Keyword only. True: run the compiled kernel; False: the numpy reference; ``None`` (default):
        compiled unless the environment variable ``RAILCAR_NUMBA`` is ``0``.

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    """

    def __init__(self, vehicle: VehicleParameters, *, compiled: bool | None = None) -> None:
        self.vehicle = check_vehicle(vehicle)
        self.contact = vehicle.contact
        model = assemble_lateral_model(vehicle)
        self.model = model
        self.inverse_mass = 1.0 / np.diag(model.mass)
        self.stiffness = model.stiffness_suspension + model.stiffness_gravity
        self.damping = model.damping_suspension
        series = model.series
        #: states: the 34 of the paper's model and one stroke per Maxwell element
        self.n_states = len(model.state_names)
        self._series_gradients = model.series_gradients  # G, 17 x n_series
        self._series_stiffness_total = model.series_stiffness  # count k
        self._series_stiffness = np.array([d.series_stiffness for d in series])  # k of one damper
        self._series_damping = np.array([d.damping for d in series])
        self._blowoff_force = np.array([np.inf if d.blowoff_force is None else d.blowoff_force for d in series])
        self._blowoff_damping = np.array([1.0 if d.blowoff_damping is None else d.blowoff_damping for d in series])
        self.lateral_dofs = np.array([DOF_INDEX[f"y_{w}"] for w in WHEELSETS])
        self.yaw_dofs = np.array([DOF_INDEX[f"alpha_{w}"] for w in WHEELSETS])
        #: static vertical load of one wheel, N
        self.wheel_load_n = vehicle.axle_load() / 2.0
        p = vehicle
        # gravitational force per unit of rho: F_u rho / gamma (F_u y for cones)
        self._gravity_per_rho = p.F_u / p.gamma if p.gamma > 0.0 else 0.0
        self._friction_limit = self.contact.friction_coefficient * self.wheel_load_n
        c = self.contact
        #: the tabulated contact of real profiles (``None``: the two-cone law)
        self.profile = profile_contact(vehicle) if c.geometry == "profiles" else None
        #: where the flange meets the rail, m: the two-cone law's clearance, or on real profiles the
        #: smallest displacement at which a wheel's contact angle is a flange's (FLANGE_CONTACT_COS)
        self.flange_contact_m = c.flange_clearance
        if self.profile is not None:
            grid = self.profile.lateral_m
            flanging = (grid > 0.0) & (np.abs(self.profile.cos_left) < FLANGE_CONTACT_COS)
            if np.any(flanging):
                self.flange_contact_m = float(min(grid[flanging].min(), c.flange_clearance))
        # the constants of the force evaluation, once (it runs tens of thousands of times a second)
        self._constants = (p.gamma, c.root_conicity - p.gamma, c.root_start, c.root_width, p.s, p.r, p.f_11, p.f_22,
                           1.0 / self._friction_limit, c.flange_clearance, c.flange_stiffness,
                           self._gravity_per_rho, p.F_u, c.creep_law == "linear")
        #: the compiled kernel's arrays (:func:`railcar.dynamics.kernel.car_data`), None for the numpy reference
        self.kernel: tuple | None = None
        if compiled is None:
            compiled = os.environ.get("RAILCAR_NUMBA", "1").strip() != "0"
        if compiled:
            from .kernel import car_data

            self.kernel = car_data(self)

    @property
    def compiled(self) -> bool:
        """Whether the evaluations run the compiled kernel (:mod:`railcar.dynamics.kernel`)."""
        return self.kernel is not None

    # ------------------------------------------------------------------ the wheel-rail laws
    def _profile_laws(self, q: np.ndarray, q_dot: np.ndarray, speed: float, track: np.ndarray | None,
                      derivatives: bool = True) -> dict[str, np.ndarray]:
        """The forces of :mod:`railcar.dynamics.profile_contact` with their derivatives, and the flange's."""
        p = self.vehicle
        y = q[self.lateral_dofs] - (track if track is not None else 0.0)
        law = wheelset_forces(self.profile, y, q[self.yaw_dofs], q_dot[self.lateral_dofs], q_dot[self.yaw_dofs],
                              speed, p.s, p.r, self._friction_limit, self.contact.creep_law, derivatives)
        flange, flange_slope = flange_force(y, self.contact)
        if not derivatives:
            return {"profile": True, "lateral": law["lateral"], "moment": law["moment"], "flange": flange}
        # on the flange: the backstop, or a wheel whose contact angle is a flange's
        on_flange = (np.abs(law["cos_left"]) < FLANGE_CONTACT_COS) | (np.abs(law["cos_right"]) < FLANGE_CONTACT_COS)
        flange_part = flange + np.where(on_flange, np.where(y > 0.0, law["gravity_left"], law["gravity_right"]), 0.0)
        left = law["wheel_left"] + np.where(y > 0.0, flange, 0.0)
        right = law["wheel_right"] + np.where(y > 0.0, 0.0, flange)
        return law | {"profile": True, "y": y, "flange": flange, "flange_slope": flange_slope,
                      "flange_part": flange_part,
                      "wheel": np.where(np.abs(left) >= np.abs(right), left, right)}

    def _laws(self, q: np.ndarray, q_dot: np.ndarray, speed: float, track: np.ndarray | None):
        if self.profile is not None:
            return self._profile_laws(q, q_dot, speed, track)
        p, contact = self.vehicle, self.contact
        y = q[self.lateral_dofs] - (track if track is not None else 0.0)
        alpha, y_dot, alpha_dot = q[self.yaw_dofs], q_dot[self.lateral_dofs], q_dot[self.yaw_dofs]
        rho, rho_slope = half_rolling_radius_difference(y, p.gamma, contact)
        xi_y = y_dot / speed - alpha
        xi_x = p.s * alpha_dot / speed + rho / p.r
        longitudinal, lateral = p.f_11 * xi_x, p.f_22 * xi_y
        resultant = np.hypot(longitudinal, lateral)
        epsilon, epsilon_slope = creep_saturation(resultant / self._friction_limit, contact.creep_law)
        flange, flange_slope = flange_force(y, contact)
        if self._gravity_per_rho:
            gravity, gravity_slope = -self._gravity_per_rho * rho, -self._gravity_per_rho * rho_slope
        else:
            gravity, gravity_slope = -p.F_u * y, np.full_like(y, -p.F_u)
        return dict(y=y, rho_slope=rho_slope, xi_x=xi_x, xi_y=xi_y, longitudinal=longitudinal, lateral=lateral,
                    resultant=resultant, epsilon=epsilon, epsilon_slope=epsilon_slope, flange=flange,
                    flange_slope=flange_slope, gravity=gravity, gravity_slope=gravity_slope)

    def _state(self, x: object) -> np.ndarray:
        return _vector("state", x, self.n_states)  # type: ignore[return-value]

    @staticmethod
    def _track(track: object) -> np.ndarray | None:
        return _vector("track (the alignment under each wheelset, m)", track, len(WHEELSETS), allow_none=True)

    @staticmethod
    def _dofs(name: str, value: object) -> np.ndarray:
        return _vector(name, value, N_DOF)  # type: ignore[return-value]

    def wheel_rail_forces(self, q: np.ndarray, q_dot: np.ndarray, speed_m_s: float,
                          track: np.ndarray | None = None) -> WheelRailForces:
        """The forces of the module docstring at one state (``track``: the alignment under each wheelset).

        Parameters
        ----------
        q : numpy.ndarray of shape (17,)
            The displacements, m and rad, in the order of :data:`~railcar.dynamics.assembly.DOF_NAMES`.
        q_dot : numpy.ndarray of shape (17,)
            Their rates, m/s and rad/s.
        speed_m_s : float
            The speed, m/s; finite and positive.
        track : numpy.ndarray of shape (4,) or None, optional
            The track's lateral alignment under each wheelset, m; ``None`` (default): straight track.

        Returns
        -------
        WheelRailForces
            The forces (N) and moments (N m) on each wheelset, their parts and the saturation.

        Raises
        ------
        SimulationError
            If ``q``, ``q_dot`` or ``track`` is not that many finite numbers.
        SpeedError
            If ``speed_m_s`` is not a finite positive number.
        """
        law = self._laws(self._dofs("q", q), self._dofs("q_dot", q_dot), _speed(speed_m_s), self._track(track))
        if "profile" in law:
            return WheelRailForces(law["lateral"] + law["flange"], law["moment"], law["flange_part"],
                                   law["lateral"] - law["gravity_left"] - law["gravity_right"], law["saturation"],
                                   law["wheel"])
        creep_lateral, lateral, moment = self._wheelset_forces(law)
        # the flange force acts on one wheel; the creep and gravitational forces are shared equally
        wheel = law["flange"] + 0.5 * (creep_lateral + law["gravity"])
        return WheelRailForces(lateral, moment, law["flange"], creep_lateral, law["epsilon"], wheel)

    def generalised_force(self, q: np.ndarray, q_dot: np.ndarray, speed_m_s: float,
                          track: np.ndarray | None = None) -> np.ndarray:
        """The wheel-rail forces as a 17-vector of generalised forces.

        Parameters
        ----------
        q : numpy.ndarray of shape (17,)
            The displacements, m and rad, in the order of :data:`~railcar.dynamics.assembly.DOF_NAMES`.
        q_dot : numpy.ndarray of shape (17,)
            Their rates, m/s and rad/s.
        speed_m_s : float
            The speed, m/s; finite and positive.
        track : numpy.ndarray of shape (4,) or None, optional
            The track's lateral alignment under each wheelset, m; ``None`` (default): straight track.

        Returns
        -------
        numpy.ndarray of shape (17,)
            The lateral force (N) and yaw moment (N m) of each wheelset at its DOFs, zero elsewhere.

        Raises
        ------
        SimulationError
            If ``q``, ``q_dot`` or ``track`` is not that many finite numbers.
        SpeedError
            If ``speed_m_s`` is not a finite positive number.
        """
        return self._law_force(self._laws(self._dofs("q", q), self._dofs("q_dot", q_dot), _speed(speed_m_s),
                                          self._track(track)))

    def _force_only(self, q: np.ndarray, q_dot: np.ndarray, speed: float, track: np.ndarray | None) -> np.ndarray:
        """:meth:`_law_force` of :meth:`_laws` without the slopes: the same numbers, fewer operations."""
        if self.profile is not None:
            return self._law_force(self._profile_laws(q, q_dot, speed, track, derivatives=False))
        (gamma, rise, root_start, root_width, s, r, f_11, f_22, inverse_limit, clearance, flange_stiffness,
         gravity_per_rho, F_u, linear_law) = self._constants
        y = q[self.lateral_dofs]
        if track is not None:
            y = y - track
        magnitude = np.abs(y)
        inside = np.clip(magnitude - root_start, 0.0, root_width)
        ramp = inside * inside / (2.0 * root_width) + np.maximum(magnitude - root_start - root_width, 0.0)
        rho = gamma * y + rise * np.sign(y) * ramp
        xi_y = q_dot[self.lateral_dofs] / speed - q[self.yaw_dofs]
        xi_x = s * q_dot[self.yaw_dofs] / speed + rho / r
        if linear_law:
            epsilon = 1.0
        else:
            beta = np.hypot(f_11 * xi_x, f_22 * xi_y) * inverse_limit
            capped = np.minimum(beta, 3.0)
            epsilon = (1.0 - capped / 3.0 + capped * capped / 27.0) * (3.0 / np.maximum(beta, 3.0))
        flange = -flange_stiffness * np.sign(y) * np.maximum(magnitude - clearance, 0.0)
        gravity = -gravity_per_rho * rho if gravity_per_rho else -F_u * y
        generalised = np.zeros(N_DOF)
        generalised[self.lateral_dofs] = -2.0 * f_22 * xi_y * epsilon + gravity + flange
        generalised[self.yaw_dofs] = -2.0 * f_11 * s * xi_x * epsilon
        return generalised

    def _series(self, q: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The Maxwell elements' generalised force (17), stroke rates and ``d z_dot / d F`` at ``q``, ``z``."""
        if not z.size:
            return np.zeros(N_DOF), z, z
        compression = self._series_gradients.T @ q - z
        rate, slope = _stroke_rate(self._series_stiffness * compression, self._series_damping,
                                   self._blowoff_force, self._blowoff_damping)
        return -self._series_gradients @ (self._series_stiffness_total * compression), rate, slope

    def rates(self, x: np.ndarray, speed_m_s: float, applied: np.ndarray | None = None,
              track: np.ndarray | None = None) -> np.ndarray:
        """``x_dot`` at state ``x`` and speed, with ``applied`` further generalised forces (17).

        Parameters
        ----------
        x : numpy.ndarray of shape (n_states,)
            The state ``[q; q_dot; z]``: displacements (m, rad), their rates (m/s, rad/s) and the
            Maxwell elements' strokes (m).
        speed_m_s : float
            The speed, m/s; finite and positive.
        applied : numpy.ndarray of shape (17,) or None, optional
            Further generalised forces (actuators, disturbances), N and N m; ``None`` (default): none.
        track : numpy.ndarray of shape (4,) or None, optional
            The track's lateral alignment under each wheelset, m; ``None`` (default): straight track.

        Returns
        -------
        numpy.ndarray of shape (n_states,)
            ``[q_dot; q_dd; z_dot]``: m/s and rad/s, m/s^2 and rad/s^2, m/s.

        Raises
        ------
        SimulationError
            If ``x``, ``applied`` or ``track`` is not that many finite numbers.
        SpeedError
            If ``speed_m_s`` is not a finite positive number.
        """
        x, speed_m_s, track = self._state(x), _speed(speed_m_s), self._track(track)
        if applied is not None:
            applied = self._dofs("applied generalised forces", applied)
        if self.kernel is not None:
            from .kernel import car_rates

            rates = car_rates(self.kernel, x, speed_m_s, _NO_TRACK if track is None else track)
            if applied is not None:
                rates[N_DOF:2 * N_DOF] += self.inverse_mass * applied
            return rates
        q, q_dot, z = x[:N_DOF], x[N_DOF:2 * N_DOF], x[2 * N_DOF:]
        series_force, stroke_rate, _ = self._series(q, z)
        force = (self._force_only(q, q_dot, speed_m_s, track) - self.stiffness @ q - self.damping @ q_dot
                 + series_force)
        if applied is not None:
            force = force + applied
        return np.concatenate([q_dot, self.inverse_mass * force, stroke_rate])

    def wheel_rail_jacobian(self, q: np.ndarray, q_dot: np.ndarray, speed_m_s: float,
                            track: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``d F / d q`` and ``d F / d q_dot`` (17 x 17 each) of :meth:`generalised_force`, exact.

        Parameters
        ----------
        q : numpy.ndarray of shape (17,)
            The displacements, m and rad, in the order of :data:`~railcar.dynamics.assembly.DOF_NAMES`.
        q_dot : numpy.ndarray of shape (17,)
            Their rates, m/s and rad/s.
        speed_m_s : float
            The speed, m/s; finite and positive.
        track : numpy.ndarray of shape (4,) or None, optional
            The track's lateral alignment under each wheelset, m; ``None`` (default): straight track.

        Returns
        -------
        stiffness : numpy.ndarray of shape (17, 17)
            ``d F / d q``: N/m, N/rad, N m/m, N m/rad.
        damping : numpy.ndarray of shape (17, 17)
            ``d F / d q_dot``: N s/m, N s/rad, N m s/m, N m s/rad.

        Raises
        ------
        SimulationError
            If ``q``, ``q_dot`` or ``track`` is not that many finite numbers.
        SpeedError
            If ``speed_m_s`` is not a finite positive number.
        """
        speed_m_s = _speed(speed_m_s)
        law = self._laws(self._dofs("q", q), self._dofs("q_dot", q_dot), speed_m_s, self._track(track))
        return self._law_jacobian(law, speed_m_s)

    def _law_jacobian(self, law: dict[str, np.ndarray], speed_m_s: float) -> tuple[np.ndarray, np.ndarray]:
        if "profile" in law:
            stiffness, damping = np.zeros((N_DOF, N_DOF)), np.zeros((N_DOF, N_DOF))
            y_dofs, a_dofs = self.lateral_dofs, self.yaw_dofs
            lateral, moment = law["d_lateral"], law["d_moment"]
            stiffness[y_dofs, y_dofs] = lateral[:, 0] + law["flange_slope"]
            stiffness[y_dofs, a_dofs] = lateral[:, 1]
            damping[y_dofs, y_dofs] = lateral[:, 2]
            damping[y_dofs, a_dofs] = lateral[:, 3]
            stiffness[a_dofs, y_dofs] = moment[:, 0]
            stiffness[a_dofs, a_dofs] = moment[:, 1]
            damping[a_dofs, y_dofs] = moment[:, 2]
            damping[a_dofs, a_dofs] = moment[:, 3]
            return stiffness, damping
        p = self.vehicle
        epsilon, slope = law["epsilon"], law["epsilon_slope"]
        resultant = law["resultant"]
        moving = resultant > 0.0
        safe = np.where(moving, resultant, 1.0)
        # d beta / d xi (zero at rest, where xi d epsilon vanishes with it)
        dbeta_dxi_x = np.where(moving, p.f_11 * law["longitudinal"] / (safe * self._friction_limit), 0.0)
        dbeta_dxi_y = np.where(moving, p.f_22 * law["lateral"] / (safe * self._friction_limit), 0.0)
        xi_x, xi_y = law["xi_x"], law["xi_y"]
        dFy_dxi_y = -2.0 * p.f_22 * (epsilon + xi_y * slope * dbeta_dxi_y)
        dFy_dxi_x = -2.0 * p.f_22 * xi_y * slope * dbeta_dxi_x
        dM_dxi_x = -2.0 * p.f_11 * p.s * (epsilon + xi_x * slope * dbeta_dxi_x)
        dM_dxi_y = -2.0 * p.f_11 * p.s * xi_x * slope * dbeta_dxi_y
        dxi_x_dy = law["rho_slope"] / p.r
        stiffness, damping = np.zeros((N_DOF, N_DOF)), np.zeros((N_DOF, N_DOF))
        y_dofs, a_dofs = self.lateral_dofs, self.yaw_dofs
        v = speed_m_s
        # xi_y = y_dot / v - alpha;  xi_x = s alpha_dot / v + rho(y) / r
        stiffness[y_dofs, y_dofs] = dFy_dxi_x * dxi_x_dy + law["gravity_slope"] + law["flange_slope"]
        stiffness[y_dofs, a_dofs] = -dFy_dxi_y
        stiffness[a_dofs, y_dofs] = dM_dxi_x * dxi_x_dy
        stiffness[a_dofs, a_dofs] = -dM_dxi_y
        damping[y_dofs, y_dofs] = dFy_dxi_y / v
        damping[y_dofs, a_dofs] = dFy_dxi_x * p.s / v
        damping[a_dofs, y_dofs] = dM_dxi_y / v
        damping[a_dofs, a_dofs] = dM_dxi_x * p.s / v
        return stiffness, damping

    def rates_and_jacobian(self, x: np.ndarray, speed_m_s: float, track: np.ndarray | None = None
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`rates` (no applied force), :meth:`jacobian` and ``d x_dot / d v`` from one evaluation of the laws.

        The forces depend on the rates only through ``q_dot / v``, so
        ``d F / d v = -(d F / d q_dot) q_dot / v``.

        Parameters
        ----------
        x : numpy.ndarray of shape (n_states,)
            The state ``[q; q_dot; z]`` (m, rad; m/s, rad/s; strokes m).
        speed_m_s : float
            The speed ``v``, m/s; finite and positive.
        track : numpy.ndarray of shape (4,) or None, optional
            The track's lateral alignment under each wheelset, m; ``None`` (default): straight track.

        Returns
        -------
        rates : numpy.ndarray of shape (n_states,)
            ``x_dot``, as :meth:`rates` without applied forces.
        jacobian : numpy.ndarray of shape (n_states, n_states)
            ``d x_dot / d x``, as :meth:`jacobian` (SI units of each rate per unit of each state).
        speed_derivative : numpy.ndarray of shape (n_states,)
            ``d x_dot / d v`` (per m/s; non-zero only in the accelerations' rows).

        Raises
        ------
        SimulationError
            If ``x`` or ``track`` is not that many finite numbers.
        SpeedError
            If ``speed_m_s`` is not a finite positive number.
        """
        x, speed_m_s, track = self._state(x), _speed(speed_m_s), self._track(track)
        if self.kernel is not None:
            from .kernel import car_rates_and_jacobian

            return car_rates_and_jacobian(self.kernel, x, speed_m_s, _NO_TRACK if track is None else track)
        q, q_dot, z = x[:N_DOF], x[N_DOF:2 * N_DOF], x[2 * N_DOF:]
        law = self._laws(q, q_dot, speed_m_s, track)
        series_force, stroke_rate, slope = self._series(q, z)
        force = self._law_force(law) - self.stiffness @ q - self.damping @ q_dot + series_force
        dF_dq, dF_dq_dot = self._law_jacobian(law, speed_m_s)
        speed_derivative = np.concatenate([np.zeros(N_DOF), -self.inverse_mass * (dF_dq_dot @ q_dot) / speed_m_s,
                                           np.zeros(z.size)])
        rates = np.concatenate([q_dot, self.inverse_mass * force, stroke_rate])
        return rates, self._assemble_jacobian(dF_dq, dF_dq_dot, slope), speed_derivative

    def _assemble_jacobian(self, dF_dq: np.ndarray, dF_dq_dot: np.ndarray, stroke_slope: np.ndarray) -> np.ndarray:
        """``d x_dot / d x`` from the wheel-rail part and the dampers' ``d z_dot / d F``."""
        n_series = stroke_slope.size
        G, total = self._series_gradients, self._series_stiffness_total
        upper = np.hstack([np.zeros((N_DOF, N_DOF)), np.eye(N_DOF), np.zeros((N_DOF, n_series))])
        lower = self.inverse_mass[:, None] * np.hstack([dF_dq - self.stiffness - (G * total) @ G.T,
                                                        dF_dq_dot - self.damping, G * total])
        if not n_series:
            return np.vstack([upper, lower])
        gain = stroke_slope * self._series_stiffness  # d z_dot / d (g . q - z)
        strokes = np.hstack([gain[:, None] * G.T, np.zeros((n_series, N_DOF)), -np.diag(gain)])
        return np.vstack([upper, lower, strokes])

    def _wheelset_forces(self, law: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each wheelset's lateral creep force, whole lateral force and yaw moment (module docstring)."""
        p = self.vehicle
        creep_lateral = -2.0 * p.f_22 * law["xi_y"] * law["epsilon"]
        return creep_lateral, creep_lateral + law["gravity"] + law["flange"], -2.0 * p.f_11 * p.s * law["xi_x"] * law[
            "epsilon"]

    def _law_force(self, law: dict[str, np.ndarray]) -> np.ndarray:
        if "profile" in law:
            lateral, moment = law["lateral"] + law["flange"], law["moment"]
        else:
            _, lateral, moment = self._wheelset_forces(law)
        generalised = np.zeros(N_DOF)
        generalised[self.lateral_dofs] = lateral
        generalised[self.yaw_dofs] = moment
        return generalised

    def jacobian(self, x: np.ndarray, speed_m_s: float, track: np.ndarray | None = None) -> np.ndarray:
        """``d x_dot / d x`` (:attr:`n_states` square) of :meth:`rates`, exact.

        Parameters
        ----------
        x : numpy.ndarray of shape (n_states,)
            The state ``[q; q_dot; z]`` (m, rad; m/s, rad/s; strokes m).
        speed_m_s : float
            The speed, m/s; finite and positive.
        track : numpy.ndarray of shape (4,) or None, optional
            The track's lateral alignment under each wheelset, m; ``None`` (default): straight track.

        Returns
        -------
        numpy.ndarray of shape (n_states, n_states)
            The Jacobian of :meth:`rates` without applied forces (SI units of each rate per unit of
            each state); at rest on straight track the linear plant's ``A``.

        Raises
        ------
        SimulationError
            If ``x`` or ``track`` is not that many finite numbers.
        SpeedError
            If ``speed_m_s`` is not a finite positive number.
        """
        x, speed_m_s, track = self._state(x), _speed(speed_m_s), self._track(track)
        if self.kernel is not None:
            from .kernel import car_jacobian

            return car_jacobian(self.kernel, x, speed_m_s, _NO_TRACK if track is None else track)
        q, q_dot, z = x[:N_DOF], x[N_DOF:2 * N_DOF], x[2 * N_DOF:]
        dF_dq, dF_dq_dot = self._law_jacobian(self._laws(q, q_dot, speed_m_s, track), speed_m_s)
        _, _, slope = self._series(q, z)
        return self._assemble_jacobian(dF_dq, dF_dq_dot, slope)

    def wheel_rail_signals(self, states: np.ndarray, speeds_m_s: np.ndarray, tracks: np.ndarray | None = None
                           ) -> dict[str, np.ndarray]:
        """:meth:`wheel_rail_forces` at many states at once.

        Parameters
        ----------
        states : numpy.ndarray of shape (k, m)
            One state a row, ``m >= 34``: ``q`` (m, rad) and ``q_dot`` (m/s, rad/s), anything after
            them (strokes, controller states) ignored.
        speeds_m_s : numpy.ndarray of shape (k,)
            The speed of each row, m/s; finite and positive.
        tracks : numpy.ndarray of shape (k, 4) or None, optional
            The track's lateral alignment under each wheelset in each row, m; ``None`` (default):
            straight track.

        Returns
        -------
        dict of str to numpy.ndarray
            Arrays of shape (k, 4), one column per wheelset: ``y_rel_track`` (the wheelset's
            displacement relative to the track, m), ``lateral_force`` (N), ``wheel_lateral_force``
            (N), ``flange_force`` (N) and ``saturation`` (dimensionless), as in :class:`WheelRailForces`.

        Raises
        ------
        SimulationError
            If ``states`` is not a two-dimensional array of numbers with at least 34 columns or has a
            non-finite entry in its first 34, the number of speeds is not the number of rows, a speed
            is not finite and positive, or ``tracks`` is not a ``(k, 4)`` array of finite numbers
            (checked alike with the compiled kernel and without).
        """
        # checked here, before the compiled kernel (which does not check) and the numpy loop alike
        states = np.ascontiguousarray(as_array("states", states, SimulationError, finite=False))
        speeds = np.ascontiguousarray(as_array("speeds", speeds_m_s, SimulationError, finite=False)).reshape(-1)
        count = states.shape[0] if states.ndim else 0
        if states.ndim != 2 or states.shape[1] < 2 * N_DOF or speeds.size != count:
            raise SimulationError(f"wheel_rail_signals needs rows of at least {2 * N_DOF} states and one speed a row, "
                                  f"got states of shape {states.shape} and {speeds.size} speeds")
        if not np.all(np.isfinite(states[:, :2 * N_DOF])):
            row, column = np.argwhere(~np.isfinite(states[:, :2 * N_DOF]))[0]
            raise SimulationError(f"the states must be finite: row {row}, column {column} is "
                                  f"{float(states[row, column])!r}")
        if not (np.all(np.isfinite(speeds)) and np.all(speeds > 0.0)):
            raise SimulationError(f"the speeds must be finite and positive, got {shown(speeds)}")
        if tracks is None:
            track_rows = np.zeros((count, 0))
        else:
            track_rows = np.ascontiguousarray(as_array("tracks (the alignment under each wheelset, m)", tracks,
                                                       SimulationError))
            if track_rows.shape != (count, len(WHEELSETS)):
                raise SimulationError(f"tracks must be one row of {len(WHEELSETS)} alignments (m) per state row, "
                                      f"({count}, {len(WHEELSETS)}), got shape {track_rows.shape}")
        names = ("y_rel_track", "lateral_force", "wheel_lateral_force", "flange_force", "saturation")
        if self.kernel is not None:
            from .kernel import car_signals

            return dict(zip(names, car_signals(self.kernel, states[:, :2 * N_DOF].copy(), speeds, track_rows),
                            strict=True))
        out = {name: np.empty((count, len(WHEELSETS))) for name in names}
        for k in range(count):
            q, q_dot = states[k, :N_DOF], states[k, N_DOF:2 * N_DOF]
            track = track_rows[k] if track_rows.shape[1] else None
            forces = self.wheel_rail_forces(q, q_dot, float(speeds[k]), track)
            out["y_rel_track"][k] = q[self.lateral_dofs] - (track if track is not None else 0.0)
            out["lateral_force"][k] = forces.lateral_force_n
            out["wheel_lateral_force"][k] = forces.wheel_lateral_force_n
            out["flange_force"][k] = forces.flange_force_n
            out["saturation"][k] = forces.saturation
        return out


#: The compiled kernel's "no track" (an empty array: its functions take arrays only).
_NO_TRACK = np.zeros(0)
