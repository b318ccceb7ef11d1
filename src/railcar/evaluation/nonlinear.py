"""Time simulation of the nonlinear car, passive or with any controller in the loop.

The loop is :class:`~railcar.dynamics.nonlinear.NonlinearCar` with, optionally, a
:class:`~railcar.controllers.Controller` reading its sensors (``plant.C`` of the plant the
controller was designed for, the same signals) through the controller's continuous realisation,
a force limit on the commanded forces, and the plant's actuators (their linear dynamics). The
state is ``z = [x (34); actuator states; controller states]``. A stiff integrator (scipy's
``solve_ivp``, Radau by default) is given the exact Jacobian of the whole loop, the force limit's
included, so that a controller's fast poles cost no small explicit steps. The speed may change
with time (the ramp method), and disturbance forces and the track's alignment enter as
functions of time.

On the compiled car (:class:`~railcar.dynamics.nonlinear.NonlinearCar`'s default) a loop without a
disturbance or a track, at a constant speed or a :class:`SpeedRamp`, runs compiled
(:mod:`railcar.dynamics.compiled_loop`): its rates and Jacobians, :func:`simulate_nonlinear` with
``method="RK45"`` (scipy's algorithm, no Python call a step) and :func:`simulate_nonlinear_sampled`
(the whole run in one call); any other loop, or another method, runs as before (scipy's integrators
calling the car, compiled or not, once an evaluation).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..controllers import Controller, DigitalImplementation
from ..dynamics import build_plant
from ..dynamics.actuator import Actuator
from ..dynamics.assembly import N_DOF, actuator_force_distribution
from ..dynamics.nonlinear import NonlinearCar
from ..errors import SimulationError
from ..lti import time_grid
from ..units import as_array, as_positive, as_speed

__all__ = ["NonlinearLoop", "NonlinearRun", "SpeedRamp", "simulate_nonlinear", "simulate_nonlinear_sampled"]

#: Relative tolerance of the integrator; the absolute tolerances are :data:`ABSOLUTE_TOLERANCES`
#: times it: displacements to a nanometre, rates to 10 nm/s, forces to a millinewton at rtol 1e-6.
DEFAULT_RTOL = 1e-6
ABSOLUTE_TOLERANCES = {"displacement": 1e-3, "rate": 1e-2, "force": 1e3, "controller": 1e-3}
#: Longest step (s): a twentieth of a 5 Hz hunting cycle, so that no flange contact is stepped over.
DEFAULT_MAX_STEP_S = 0.01

#: scipy's LSODA: Adams steps where the loop is not stiff, BDF with the exact Jacobian where it is;
#: on the passive car three times faster than Radau at the same tolerance (``method`` chooses).
DEFAULT_METHOD = "LSODA"

#: Between the samples of a digital controller the car and its actuators are not stiff (the
#: controller's fast poles are in its exact discretisation): an explicit Runge-Kutta pair with
#: error control, one step per sample period as a rule, costs a third of LSODA's evaluations.
HELD_METHOD = "RK45"

SpeedLike = float | Callable[[float], float]

#: scipy's methods that take a Jacobian.
_IMPLICIT_METHODS = ("Radau", "BDF", "LSODA")

#: scipy's message when RK45's step falls below its smallest (the compiled RK45 stops where scipy's does).
_TOO_SMALL = "Required step size is less than spacing between numbers."


class SpeedRamp:
    """The speed ``max(start - deceleration t, floor)`` (m/s; ``deceleration`` 0: ``start`` throughout), a
    function of time the compiled loop knows (:mod:`railcar.dynamics.compiled_loop`): a loop at any
    other function of time runs the numpy way, one Python call an evaluation."""

    def __init__(self, start_m_s: float, deceleration_m_s2: float = 0.0, floor_m_s: float | None = None) -> None:
        self.start = as_speed(start_m_s)
        if not (isinstance(deceleration_m_s2, int | float) and math.isfinite(deceleration_m_s2)
                and deceleration_m_s2 >= 0.0):
            raise SimulationError(f"the deceleration must be finite and not negative, got {deceleration_m_s2!r} m/s^2")
        self.deceleration = float(deceleration_m_s2)
        self.floor = self.start if floor_m_s is None else as_speed(floor_m_s)
        #: the three numbers of the compiled loop's speed
        self.numbers = np.array([self.start, self.deceleration, self.floor])

    def __call__(self, t: float) -> float:
        if self.deceleration == 0.0:
            return self.start
        return max(self.start - self.deceleration * t, self.floor)

    def at(self, times: np.ndarray) -> np.ndarray:
        """The speed at each of ``times``, the numbers :meth:`__call__` gives one by one."""
        times = np.asarray(times, dtype=float)
        if self.deceleration == 0.0:
            return np.full(times.shape, self.start)
        return np.maximum(self.start - self.deceleration * times, self.floor)


def _speed(value: object) -> float:
    """A speed of an evaluation (m/s): a positive finite float at once, anything else checked."""
    if isinstance(value, float) and 0.0 < value < math.inf:
        return value
    return as_speed(value)


class NonlinearLoop:
    """The nonlinear car in a loop: a speed, a controller, actuators, a force limit, a disturbance, a track.

    The nonlinear car at ``speed`` (m/s, or a function of time) with ``controller`` (``None``: the
    passive car) and ``actuator`` (``"design"``: those of the plant the controller was designed for;
    ``None``: ideal forces), the commanded forces clipped at ``force_limit_n``
    (``None``: no limit), driven by ``disturbance(t)`` (the four wheelset forces, N) and
    ``track(t)`` (the alignment under the four wheelsets, m). The state ``z`` is the car's
    ``car.n_states``, then the actuators', then the controller's (their names: ``state_names``).

    Parameters
    ----------
    car : NonlinearCar
        The nonlinear car (:class:`~railcar.dynamics.nonlinear.NonlinearCar`).
    speed : float or callable
        The speed, m/s, finite and positive, or a function of time ``speed(t)`` (t in s) giving it
        (a :class:`SpeedRamp` runs compiled).
    controller : Controller or None, optional
        The continuous controller, designed for a railcar plant of the same sensors; it reads
        ``plant.C`` of a plant built again for ``car``'s vehicle. ``None`` (default): the passive car
        (``actuator`` and ``force_limit_n`` are then not used).
    actuator : Actuator or str or None, optional
        The actuator model of every wheelset; a string (default ``"design"``): those of the plant the
        controller was designed for; ``None``: ideal forces.
    force_limit_n : float or None, optional
        The limit each commanded force is clipped at, N, positive; ``None`` (default): no limit.
    disturbance : callable or None, optional
        ``disturbance(t)``: the four lateral disturbance forces on the wheelsets at time ``t`` (s), N;
        ``None`` (default): none.
    track : callable or None, optional
        ``track(t)``: the track's lateral alignment under the four wheelsets at time ``t`` (s), m;
        ``None`` (default): straight track.

    Raises
    ------
    SpeedError
        If ``speed`` is a number that is not finite and positive.
    SimulationError
        If ``force_limit_n`` is not ``None`` or a finite positive number (a string, a bool, NaN,
        infinity), or ``controller`` was not designed for a railcar plant (or for one with fewer
        states than the car).
    """

    def __init__(self, car: NonlinearCar, speed: SpeedLike, controller: Controller | None = None,
                 actuator: Actuator | str | None = "design", force_limit_n: float | None = None,
                 disturbance: Callable[[float], np.ndarray] | None = None,
                 track: Callable[[float], np.ndarray] | None = None) -> None:
        self.car = car
        self.speed = speed if callable(speed) else SpeedRamp(as_speed(speed))
        self.controller = controller
        self.disturbance, self.track = disturbance, track
        self.force_limit_n = (None if force_limit_n is None
                              else as_positive("force limit", force_limit_n, "N", SimulationError))
        model = car.model
        self.disturbance_input = car.inverse_mass[:, None] * model.disturbance_force_input
        self.kernel: tuple | None = None
        if controller is None:
            self.actuator, self.n_actuator, self.n_controller = None, 0, 0
            self.state_names = model.state_names
            self._n_plant = car.n_states
            self.kernel = self._kernel_data()
            return
        plant = controller.plant
        if getattr(plant, "vehicle", None) is None or plant.n_states < car.n_states:
            raise SimulationError(f"the {controller.name} controller was not designed for a railcar plant")
        self.actuator = plant.actuator if isinstance(actuator, str) else actuator
        self.plant = build_plant(car.vehicle, plant.speed_m_s, plant.sensors, self.actuator)
        realization = controller.realization
        self.A_c, self.B_c, self.C_c, self.D_c = realization.A, realization.B, realization.C, realization.D
        self.n_actuator = self.plant.n_states - car.n_states
        self.n_controller = realization.order
        self.sensor_output = self.plant.C  # over [x; actuator states]
        self.sensor_track = self.plant.D_measured_track if self.plant.D_measured_track is not None and np.any(
            self.plant.D_measured_track) else None
        reaction = self.actuator.reaction_on_bogie if self.actuator is not None else False
        self.force_input = car.inverse_mass[:, None] * actuator_force_distribution(car.vehicle, reaction)
        if self.actuator is not None:
            self.A_a, self.B_a, self.C_a = self.actuator.state_space(len(plant.input_names))
        n_x = car.n_states + self.n_actuator
        # the commanded force u = C_c x_c + D_c C x = command @ z
        self.command = np.hstack([self.D_c @ self.sensor_output, self.C_c])
        self.state_names = self.plant.state_names + tuple(f"controller_{i + 1}" for i in range(self.n_controller))
        self._n_plant = n_x
        self.kernel = self._kernel_data()

    def _kernel_data(self) -> tuple | None:
        """The compiled loop's arrays (:mod:`railcar.dynamics.compiled_loop`), or None when the loop runs the
        numpy way: a car built with ``compiled=False``, a disturbance or a track (functions of time), a
        speed that is no :class:`SpeedRamp`, or a controller whose sensors see the track."""
        if (self.car.kernel is None or self.disturbance is not None or self.track is not None
                or not isinstance(self.speed, SpeedRamp)):
            return None
        n_car, n_plant = self.car.n_states, self._n_plant
        sizes = np.array([n_car, n_plant, self.n_states, self.controller is not None, self.actuator is not None],
                         dtype=np.int64)
        if self.controller is None:
            empty = np.zeros((0, 0))
            return (self.car.kernel, sizes, empty, empty, empty, empty, np.zeros((N_DOF, 0)), empty, empty, empty,
                    np.array([np.inf]))
        if self.sensor_track is not None:
            return None
        r = self.force_input.shape[1]
        A_a, B_a, C_a = ((self.A_a, self.B_a, self.C_a) if self.actuator is not None
                         else (np.zeros((0, 0)), np.zeros((0, r)), np.zeros((r, 0))))
        limit = np.inf if self.force_limit_n is None else float(self.force_limit_n)
        arrays = (self.command, A_a, B_a, C_a, self.force_input, self.A_c, self.B_c, self.sensor_output)
        return (self.car.kernel, sizes, *(np.ascontiguousarray(a, dtype=float) for a in arrays), np.array([limit]))

    def _speed_numbers(self, speed: float | None = None) -> np.ndarray:
        """The compiled loop's speed: :attr:`speed`'s three numbers, or a constant ``speed``."""
        if speed is None:
            return self.speed.numbers  # type: ignore[attr-defined]
        return np.array([speed, 0.0, speed])

    @property
    def n_states(self) -> int:
        """Number of the loop's states: the car's, the actuators' and the controller's (dimensionless count)."""
        return self.car.n_states + self.n_actuator + self.n_controller

    # ------------------------------------------------------------------ signals
    def _track(self, t: float) -> np.ndarray | None:
        return None if self.track is None else np.asarray(self.track(t), dtype=float)

    def commanded_force(self, t: float, z: np.ndarray) -> np.ndarray:
        """The controller's command before the force limit (zeros for the passive car).

        Parameters
        ----------
        t : float
            The time, s (for the track, when the sensors see it).
        z : numpy.ndarray of shape (n_states,)
            The loop's state (not checked here).

        Returns
        -------
        numpy.ndarray of shape (4,)
            The commanded force of each actuator, N: ``C_c x_c + D_c y`` with ``y`` the measured outputs.
        """
        if self.controller is None:
            return np.zeros(4)
        command = self.command @ z
        track = self._track(t)
        if self.sensor_track is not None and track is not None:
            command = command + self.D_c @ (self.sensor_track @ track)
        return command

    def applied_force(self, t: float, z: np.ndarray) -> np.ndarray:
        """The force each actuator applies to its wheelset (after the limit and the actuator's dynamics).

        Parameters
        ----------
        t : float
            The time, s.
        z : numpy.ndarray of shape (n_states,)
            The loop's state (not checked here).

        Returns
        -------
        numpy.ndarray of shape (4,)
            The applied force of each actuator, N: the actuator's output with actuators, else the
            commanded force clipped at ``force_limit_n``; zeros for the passive car.
        """
        if self.controller is None:
            return np.zeros(4)
        if self.actuator is not None:
            return self.C_a @ z[self.car.n_states:self._n_plant]
        return self._limited(self.commanded_force(t, z))

    def _limited(self, command: np.ndarray) -> np.ndarray:
        return command if self.force_limit_n is None else np.clip(command, -self.force_limit_n, self.force_limit_n)

    def rates(self, t: float, z: np.ndarray) -> np.ndarray:
        """``z_dot`` at time ``t``.

        Parameters
        ----------
        t : float
            The time, s (the speed is ``speed(t)``).
        z : numpy.ndarray of shape (n_states,)
            The loop's state.

        Returns
        -------
        numpy.ndarray of shape (n_states,)
            The rates of the loop's states, in their SI units per s.

        Raises
        ------
        SimulationError
            If ``z`` is not the loop's state (finite numbers of the right size; the numpy way checks
            the car's part), or the track is not four finite numbers.
        SpeedError
            If the speed at ``t`` is not a finite positive number.
        """
        return self.rates_at_speed(t, z, self.speed(t))

    def rates_at_speed(self, t: float, z: np.ndarray, speed: float) -> np.ndarray:
        """``z_dot`` at time ``t`` with the speed given (for derivatives with respect to it).

        Parameters
        ----------
        t : float
            The time, s.
        z : numpy.ndarray of shape (n_states,)
            The loop's state.
        speed : float
            The speed, m/s, used instead of ``speed(t)``.

        Returns
        -------
        numpy.ndarray of shape (n_states,)
            The rates of the loop's states, in their SI units per s.

        Raises
        ------
        SimulationError
            If ``z`` is not the loop's state (finite numbers of the right size; the numpy way checks
            the car's part), or the track is not four finite numbers.
        SpeedError
            If ``speed`` is not a finite positive number.
        """
        if self.kernel is not None:
            from ..dynamics.compiled_loop import loop_rates

            return loop_rates(self.kernel, float(t), self._loop_state(z), self._speed_numbers(_speed(speed)))
        track = self._track(t)
        return self._loop_rates(t, z, self.car.rates(z[:self.car.n_states], speed, None, track), track)

    def jacobian(self, t: float, z: np.ndarray) -> np.ndarray:
        """``d z_dot / d z`` at time ``t``, exact.

        The force limit's slope is included (zero for a clipped command).

        Parameters
        ----------
        t : float
            The time, s (the speed is ``speed(t)``).
        z : numpy.ndarray of shape (n_states,)
            The loop's state.

        Returns
        -------
        numpy.ndarray of shape (n_states, n_states)
            The Jacobian of :meth:`rates` (SI units of each rate per unit of each state).

        Raises
        ------
        SimulationError
            If ``z`` is not the loop's state, or the track is not four finite numbers.
        SpeedError
            If the speed at ``t`` is not a finite positive number.
        """
        return self.jacobian_at_speed(t, z, self.speed(t))

    def jacobian_at_speed(self, t: float, z: np.ndarray, speed: float) -> np.ndarray:
        """``d z_dot / d z`` at time ``t`` with the speed given.

        Parameters
        ----------
        t : float
            The time, s.
        z : numpy.ndarray of shape (n_states,)
            The loop's state.
        speed : float
            The speed, m/s, used instead of ``speed(t)``.

        Returns
        -------
        numpy.ndarray of shape (n_states, n_states)
            The Jacobian of :meth:`rates_at_speed` (SI units of each rate per unit of each state).

        Raises
        ------
        SimulationError
            If ``z`` is not the loop's state, or the track is not four finite numbers.
        SpeedError
            If ``speed`` is not a finite positive number.
        """
        if self.kernel is not None:
            from ..dynamics.compiled_loop import loop_jacobian

            return loop_jacobian(self.kernel, float(t), self._loop_state(z), self._speed_numbers(_speed(speed)))
        return self._loop_jacobian(t, z, self.car.jacobian(z[:self.car.n_states], speed, self._track(t)))

    def rates_jacobian_and_speed_derivative(self, t: float, z: np.ndarray, speed: float
                                            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``z_dot``, ``d z_dot / d z`` and ``d z_dot / d v`` from one evaluation of the car's laws.

        Parameters
        ----------
        t : float
            The time, s.
        z : numpy.ndarray of shape (n_states,)
            The loop's state.
        speed : float
            The speed ``v``, m/s.

        Returns
        -------
        rates : numpy.ndarray of shape (n_states,)
            ``z_dot``, as :meth:`rates_at_speed`.
        jacobian : numpy.ndarray of shape (n_states, n_states)
            ``d z_dot / d z``, as :meth:`jacobian_at_speed`.
        speed_derivative : numpy.ndarray of shape (n_states,)
            ``d z_dot / d v`` (per m/s; zero outside the car's accelerations).

        Raises
        ------
        SimulationError
            If ``z`` is not the loop's state, or the track is not four finite numbers.
        SpeedError
            If ``speed`` is not a finite positive number.
        """
        if self.kernel is not None:
            from ..dynamics.compiled_loop import loop_rates_jacobian_and_speed

            return loop_rates_jacobian_and_speed(self.kernel, float(t), self._loop_state(z),
                                                 self._speed_numbers(_speed(speed)))
        track = self._track(t)
        car_rates, car_jacobian, car_speed = self.car.rates_and_jacobian(z[:self.car.n_states], speed, track)
        speed_derivative = np.zeros(self.n_states)
        speed_derivative[:self.car.n_states] = car_speed
        return (self._loop_rates(t, z, car_rates, track), self._loop_jacobian(t, z, car_jacobian),
                speed_derivative)

    def _loop_state(self, z: object, size: int | None = None) -> np.ndarray:
        """``z`` as the compiled loop takes it: ``size`` (default :attr:`n_states`) finite floats, or
        :class:`~railcar.errors.SimulationError` naming it."""
        size = self.n_states if size is None else size
        if (type(z) is np.ndarray and z.shape == (size,) and z.dtype == np.float64 and z.flags.c_contiguous
                and math.isfinite(z.dot(z))):
            return z
        array = as_array("the loop's state", z, SimulationError)
        if array.shape != (size,):
            raise SimulationError(f"the loop's state must be {size} numbers, got shape {array.shape}")
        return np.ascontiguousarray(array)

    def _loop_rates(self, t: float, z: np.ndarray, rates: np.ndarray, track: np.ndarray | None) -> np.ndarray:
        """The car's own ``rates`` (no applied force) completed with the disturbance and the control loop."""
        if self.controller is None:
            return self._plant_rates(t, z, rates, None)
        plant = self._plant_rates(t, z[:self._n_plant], rates, self._limited(self.commanded_force(t, z)))
        measured = self.sensor_output @ z[:self._n_plant]
        if self.sensor_track is not None and track is not None:
            measured = measured + self.sensor_track @ track
        return np.concatenate([plant, self.A_c @ z[self._n_plant:] + self.B_c @ measured])

    def _loop_jacobian(self, t: float, z: np.ndarray, car_jacobian: np.ndarray) -> np.ndarray:
        if self.controller is None:
            return car_jacobian
        n, n_x, n_p = self.n_states, self.car.n_states, self._n_plant
        jacobian = np.zeros((n, n))
        jacobian[:n_p, :n_p] = self._plant_jacobian(car_jacobian)
        command = self.commanded_force(t, z)
        passing = np.ones(4) if self.force_limit_n is None else (np.abs(command) < self.force_limit_n).astype(float)
        limited_slope = passing[:, None] * self.command  # d (limited command) / d z
        if self.actuator is not None:
            jacobian[n_x:n_p, :] += self.B_a @ limited_slope
        else:
            jacobian[N_DOF:2 * N_DOF, :] += self.force_input @ limited_slope
        jacobian[n_p:, :n_p] = self.B_c @ self.sensor_output
        jacobian[n_p:, n_p:] += self.A_c
        return jacobian

    def _plant_rates(self, t: float, z_plant: np.ndarray, rates: np.ndarray, command: np.ndarray | None
                     ) -> np.ndarray:
        """The car's own ``rates`` with the disturbance, and with the limited ``command`` through the
        actuators (their states appended) or applied directly."""
        if self.disturbance is not None:
            rates[N_DOF:2 * N_DOF] += self.disturbance_input @ np.asarray(self.disturbance(t), dtype=float)
        if command is None:
            return rates
        if self.actuator is None:
            rates[N_DOF:2 * N_DOF] += self.force_input @ command
            return rates
        x_a = z_plant[self.car.n_states:self._n_plant]
        rates[N_DOF:2 * N_DOF] += self.force_input @ (self.C_a @ x_a)
        return np.concatenate([rates, self.A_a @ x_a + self.B_a @ command])

    def _plant_jacobian(self, car_jacobian: np.ndarray) -> np.ndarray:
        """``d (_plant_rates) / d z_plant`` with the command held."""
        if self.actuator is None:
            return car_jacobian
        n_x, n_p = self.car.n_states, self._n_plant
        jacobian = np.zeros((n_p, n_p))
        jacobian[:n_x, :n_x] = car_jacobian
        jacobian[N_DOF:2 * N_DOF, n_x:] = self.force_input @ self.C_a
        jacobian[n_x:, n_x:] = self.A_a
        return jacobian

    # ------------------------------------------------------------------ the plant alone, command held
    def held_rates(self, t: float, z_plant: np.ndarray, command: np.ndarray) -> np.ndarray:
        """Rates of the car and its actuators (``[x; actuator states]``) with the limited ``command`` held.

        A sampled controller's zero-order hold (a loop with a controller): the command is applied
        as given, the caller having limited it.

        Parameters
        ----------
        t : float
            The time, s (the speed is ``speed(t)``).
        z_plant : numpy.ndarray of shape (n_plant,)
            The state of the car and its actuators (the loop's state without the controller's).
        command : numpy.ndarray of shape (4,)
            The commanded force of each actuator held over the sample, N.

        Returns
        -------
        numpy.ndarray of shape (n_plant,)
            The rates of ``z_plant``, in their SI units per s.

        Raises
        ------
        SimulationError
            If ``z_plant`` is not the plant's state (finite numbers of the right size; the numpy way
            checks the car's part), or the track is not four finite numbers.
        SpeedError
            If the speed at ``t`` is not a finite positive number.
        """
        if self.kernel is not None:
            from ..dynamics.compiled_loop import held_rates

            return held_rates(self.kernel, float(t), self._loop_state(z_plant, self._n_plant), self._speed_numbers(),
                              np.ascontiguousarray(command, dtype=float))
        track = self._track(t)
        return self._plant_rates(t, z_plant, self.car.rates(z_plant[:self.car.n_states], self.speed(t), None, track),
                                  command)

    def held_jacobian(self, t: float, z_plant: np.ndarray) -> np.ndarray:
        """``d (held_rates) / d z_plant``.

        Parameters
        ----------
        t : float
            The time, s (the speed is ``speed(t)``).
        z_plant : numpy.ndarray of shape (n_plant,)
            The state of the car and its actuators.

        Returns
        -------
        numpy.ndarray of shape (n_plant, n_plant)
            The Jacobian of :meth:`held_rates` with the command held (SI units of each rate per unit
            of each state).

        Raises
        ------
        SimulationError
            If the car's part of ``z_plant`` is not finite numbers of the right size, or the track is
            not four finite numbers.
        SpeedError
            If the speed at ``t`` is not a finite positive number.
        """
        return self._plant_jacobian(self.car.jacobian(z_plant[:self.car.n_states], self.speed(t),
                                                    self._track(t)))

    def absolute_tolerance(self, rtol: float) -> np.ndarray:
        """The integrator's absolute tolerance of each state: :data:`ABSOLUTE_TOLERANCES` times ``rtol``.

        Parameters
        ----------
        rtol : float
            The integrator's relative tolerance, dimensionless (not checked here).

        Returns
        -------
        numpy.ndarray of shape (n_states,)
            ``1e-3 rtol`` m (rad) for the displacements and damper strokes, ``1e-2 rtol`` m/s (rad/s)
            for the rates, ``1e3 rtol`` N (N/s) for the actuator states, ``1e-3 rtol`` for the
            controller's.
        """
        tolerance = np.empty(self.n_states)
        tolerance[:N_DOF] = ABSOLUTE_TOLERANCES["displacement"] * rtol
        tolerance[N_DOF:2 * N_DOF] = ABSOLUTE_TOLERANCES["rate"] * rtol
        n_car = self.car.n_states
        tolerance[2 * N_DOF:n_car] = ABSOLUTE_TOLERANCES["displacement"] * rtol  # damper strokes
        tolerance[n_car:self._n_plant] = ABSOLUTE_TOLERANCES["force"] * rtol
        tolerance[n_car + self.n_actuator:] = ABSOLUTE_TOLERANCES["controller"] * rtol
        return tolerance


@dataclass
class NonlinearRun:
    """A nonlinear simulation: time (s), the loop's states at those times, and named signals.

    A sampled run holds the plant's states only, and the commanded and applied forces it computed.

    Parameters
    ----------
    time : numpy.ndarray of shape (k,)
        The output times, s.
    states : numpy.ndarray of shape (k, n)
        The states at those times, one row each: the loop's (``loop.n_states``), or for a sampled run
        the car's and its actuators' (SI units: m, rad, m/s, rad/s, N).
    loop : NonlinearLoop
        The loop simulated.
    rhs_evaluations : int, optional
        How many times the rates were evaluated (dimensionless count); default 0.
    commanded : numpy.ndarray of shape (k, 4) or None, optional
        The commanded forces of a sampled run, N; ``None`` (default): computed from the states.
    applied : numpy.ndarray of shape (k, 4) or None, optional
        The applied forces of a sampled run, N; ``None`` (default): computed from the states.
    """

    time: np.ndarray
    states: np.ndarray
    loop: NonlinearLoop = field(repr=False)
    rhs_evaluations: int = 0
    commanded: np.ndarray | None = field(default=None, repr=False)
    applied: np.ndarray | None = field(default=None, repr=False)

    @property
    def final_state(self) -> np.ndarray:
        """The last row of :attr:`states`: the state at the end of the run (SI units)."""
        return self.states[-1]

    def signals(self) -> dict[str, np.ndarray]:
        """The run's wheel-rail signals, speeds and forces, in SI units.

        Wheelset displacements relative to the track, lateral and Y forces, flange forces, speeds,
        commanded and applied forces: arrays (time x 4; the speed: time) in SI units.

        Returns
        -------
        dict of str to numpy.ndarray
            Arrays of shape (k, 4), one column per wheelset: ``y_rel_track`` (m), ``lateral_force``,
            ``wheel_lateral_force``, ``flange_force`` (N), ``saturation`` (dimensionless;
            :meth:`NonlinearCar.wheel_rail_signals <railcar.dynamics.nonlinear.NonlinearCar.wheel_rail_signals>`),
            ``commanded_force`` and ``applied_force`` (N; zeros for the passive car); and ``speed``, of
            shape (k,), m/s.

        Raises
        ------
        SimulationError
            If a speed of the run is not finite and positive.
        """
        loop, car = self.loop, self.loop.car
        count = self.time.size
        speed = (loop.speed.at(self.time) if isinstance(loop.speed, SpeedRamp)
                 else np.array([loop.speed(t) for t in self.time], dtype=float))
        tracks = None if loop.track is None else np.array([loop._track(t) for t in self.time]).reshape(count, 4)
        out = car.wheel_rail_signals(self.states, speed, tracks)
        if self.commanded is not None:
            out["commanded_force"], out["applied_force"] = self.commanded, self.applied
        elif loop.controller is None:
            out["commanded_force"], out["applied_force"] = np.zeros((count, 4)), np.zeros((count, 4))
        else:
            out["commanded_force"] = np.empty((count, 4))
            out["applied_force"] = np.empty((count, 4))
            for k, (t, z) in enumerate(zip(self.time, self.states, strict=True)):
                out["commanded_force"][k] = loop.commanded_force(t, z)
                out["applied_force"][k] = loop.applied_force(t, z)
        return out | {"speed": speed}

    def to_dict(self) -> dict[str, Any]:
        return {"duration_s": float(self.time[-1] - self.time[0]), "samples": int(self.time.size),
                "rhs_evaluations": self.rhs_evaluations}


def _start(loop: NonlinearLoop, initial_state: np.ndarray | None, size: int) -> np.ndarray:
    """The first ``size`` states of a run from ``initial_state``: the car's 34, the plant's (with the
    actuators) or the whole loop's, the rest at rest; default rest."""
    start = np.zeros(size)
    if initial_state is None:
        return start
    initial = np.asarray(initial_state, dtype=float).ravel()
    if initial.size not in (2 * N_DOF, loop.car.n_states, loop._n_plant, loop.n_states):
        raise SimulationError(f"the initial state has {initial.size} values; the loop has {loop.n_states} "
                              f"(or give the car's {loop.car.n_states})")
    count = min(initial.size, size)
    start[:count] = initial[:count]
    return start


def simulate_nonlinear(loop: NonlinearLoop, duration_s: float, initial_state: np.ndarray | None = None,
                       output_dt_s: float = 1e-3, rtol: float = DEFAULT_RTOL, method: str = DEFAULT_METHOD,
                       max_step_s: float = DEFAULT_MAX_STEP_S, start_s: float = 0.0) -> NonlinearRun:
    """Integrate ``loop`` for ``duration_s`` from ``initial_state``, output every ``output_dt_s``.

    The initial state defaults to rest; a 34-vector is the car's state with the actuators and the
    controller at rest. Scipy's ``solve_ivp`` integrates, given the loop's exact Jacobian for the
    implicit methods; ``method="RK45"`` on a compiled loop runs scipy's algorithm compiled (module
    docstring).

    Parameters
    ----------
    loop : NonlinearLoop
        The loop to integrate.
    duration_s : float
        The time integrated, s; finite and positive.
    initial_state : numpy.ndarray or None, optional
        The state at ``start_s``: the car's 34 (``[q; q_dot]``), the car's with its damper strokes,
        the plant's (with the actuator states) or the whole loop's, the rest at rest (SI units);
        ``None`` (default): rest.
    output_dt_s : float, optional
        The output step, s, positive; default 1e-3. The grid ends exactly at the duration, its step
        ``duration_s / round(duration_s / output_dt_s)`` (one step for a shorter duration).
    rtol : float, optional
        The integrator's relative tolerance, dimensionless; default :data:`DEFAULT_RTOL` (1e-6);
        the absolute ones follow (:meth:`NonlinearLoop.absolute_tolerance`).
    method : str, optional
        Scipy's integration method (``"LSODA"``, ``"Radau"``, ``"BDF"``, ``"RK45"``, ...); default
        :data:`DEFAULT_METHOD` (``"LSODA"``).
    max_step_s : float, optional
        The longest step, s, positive; default :data:`DEFAULT_MAX_STEP_S` (0.01 s).
    start_s : float, optional
        The time of ``initial_state``, s; default 0 (the speed, disturbance and track are functions
        of this time).

    Returns
    -------
    NonlinearRun
        The output times (s) and the loop's states at them, with the count of rate evaluations.

    Raises
    ------
    SimulationError
        If ``duration_s``, ``output_dt_s`` or (compiled RK45) ``max_step_s`` is not positive, the
        initial state has a size the loop does not take or is not finite, or the integrator fails.
    """
    from scipy.integrate import solve_ivp

    duration_s = as_positive("duration", duration_s, "s", SimulationError)
    if not output_dt_s > 0.0:
        raise SimulationError(f"the output step must be positive, got {output_dt_s!r} s")
    z0 = _start(loop, initial_state, loop.n_states)
    # Not railcar.lti.time_grid: this grid is the span integrated, so it ends exactly at the duration
    # (a step of duration / count near output_dt_s; a duration shorter than the step is one step).
    count = max(1, round(duration_s / output_dt_s))
    times = start_s + np.arange(count + 1) * (duration_s / count)
    if method == "RK45" and loop.kernel is not None:  # scipy's RK45, compiled: the same numbers, no call a step
        from ..dynamics.compiled_loop import rk45, rk45_coefficients

        if not np.all(np.isfinite(z0)):
            raise SimulationError("the initial state must be finite")
        states, _, evaluations, status = rk45(loop.kernel, loop._speed_numbers(), np.zeros(0), False, times[0],
                                              times[-1], z0, times, rtol, loop.absolute_tolerance(rtol),
                                              as_positive("the longest step", max_step_s, "s", SimulationError),
                                              0.0, rk45_coefficients())
        if status != 0:
            raise SimulationError(f"the nonlinear simulation failed: {_TOO_SMALL}")
        return NonlinearRun(times, states, loop, rhs_evaluations=int(evaluations))
    # the Jacobian for the methods that use it only (scipy warns that the explicit ones ignore it, even None)
    jacobian = {"jac": loop.jacobian} if method in _IMPLICIT_METHODS else {}
    solution = solve_ivp(loop.rates, (times[0], times[-1]), z0, method=method, t_eval=times, rtol=rtol,
                         atol=loop.absolute_tolerance(rtol), max_step=max_step_s, **jacobian)
    if not solution.success:
        raise SimulationError(f"the nonlinear simulation failed at t = {solution.t[-1]:.4g} s: {solution.message}")
    return NonlinearRun(solution.t, solution.y.T, loop, rhs_evaluations=int(solution.nfev))


def simulate_nonlinear_sampled(loop: NonlinearLoop, implementation: DigitalImplementation, duration_s: float,
                               initial_state: np.ndarray | None = None, rtol: float = DEFAULT_RTOL
                               ) -> NonlinearRun:
    """The nonlinear car with ``loop``'s controller run as ``implementation`` says.

    Sampled at its rate with its sensor noise, discretised its way, the command delayed by its
    samples and limited to its force limit, held between samples (as
    :func:`railcar.controllers.simulate_digital_loop` does for the linear plant). The controller
    runs discretised, exactly as on the vehicle; between samples the car and its actuators, whose
    fastest modes (a few hundred 1/s) are slow against the sample period, are integrated by
    :data:`HELD_METHOD` with its error control, usually one step per period. The loop's own force
    limit is not used: the implementation's is.

    With the implementation's force rate limit or sensor quantisation, the readings are quantised
    after the noise (:func:`~railcar.controllers.sampled.quantise_readings`) and the command rate
    limited by :meth:`DigitalController.step <railcar.controllers.sampled.DigitalController.step>`
    itself: the run takes this loop in Python, not the compiled one (which has neither).

    Parameters
    ----------
    loop : NonlinearLoop
        The loop, with a controller.
    implementation : DigitalImplementation
        The sample rate, delay, discretisation, force limit, sensor noise and options
        (:class:`~railcar.controllers.DigitalImplementation`).
    duration_s : float
        The time simulated, s; finite, positive and at least one sample period.
    initial_state : numpy.ndarray or None, optional
        The state at 0: the car's 34 (``[q; q_dot]``), the car's with its damper strokes or the
        plant's (with the actuator states), the rest at rest (SI units; a whole loop's state is
        accepted, its controller part not used); ``None`` (default): rest.
    rtol : float, optional
        The relative tolerance of the integration between samples, dimensionless; default
        :data:`DEFAULT_RTOL` (1e-6).

    Returns
    -------
    NonlinearRun
        The sample times (s), the plant's states at them and the commanded and applied forces (N).

    Raises
    ------
    SimulationError
        If ``loop`` has no controller, ``duration_s`` is not a finite positive number of at least
        one sample period, the initial state has a size the loop does not take or is not finite, or
        the integration fails or diverges.
    DigitalImplementationError
        If the controller cannot be discretised as ``implementation`` says, or the sensor noise
        levels or quantisation steps are not one per measured output.
    """
    from scipy.integrate import solve_ivp

    from ..controllers.sampled import DigitalController, quantise_readings, sensor_noise_samples, sensor_resolutions

    if loop.controller is None:
        raise SimulationError("a sampled run needs a controller")
    h = implementation.sample_time
    time = time_grid(duration_s, h)  # (which checks the duration)
    count = time.size
    n_p, r = loop._n_plant, len(loop.plant.input_names)
    z = _start(loop, initial_state, n_p)
    digital = DigitalController(loop.controller.realization, implementation,
                                getattr(loop.controller, "anti_windup", None))
    noise = sensor_noise_samples(loop.plant, implementation, count)
    states, commanded, applied = np.zeros((count, n_p)), np.zeros((count, r)), np.zeros((count, r))
    tolerance = loop.absolute_tolerance(rtol)[:n_p]
    evaluations = 0
    resolutions = sensor_resolutions(loop.plant, implementation)
    quantised = bool(np.any(resolutions > 0.0))
    compiled_has_it = not quantised and implementation.force_rate_limit_n_per_s is None
    if loop.kernel is not None and HELD_METHOD == "RK45" and compiled_has_it:
        return _sampled_compiled(loop, digital, time, z, noise, tolerance, rtol)  # one compiled call, same numbers
    for k in range(count):
        states[k] = z
        sensed = loop.sensor_output @ z + noise[k]
        track = loop._track(time[k])
        if loop.sensor_track is not None and track is not None:
            sensed = sensed + loop.sensor_track @ track
        if quantised:
            sensed = quantise_readings(sensed, resolutions)
        commanded[k], _, u = digital.step(sensed)
        applied[k] = u if loop.actuator is None else loop.C_a @ z[loop.car.n_states:]
        if k + 1 == count:
            break
        solution = solve_ivp(lambda t, w, u=u: loop.held_rates(t, w, u), (time[k], time[k + 1]), z,
                             method=HELD_METHOD, first_step=time[k + 1] - time[k], rtol=rtol, atol=tolerance)
        if not solution.success:
            raise SimulationError(f"the sampled nonlinear simulation failed at t = {time[k]:.4g} s: "
                                  f"{solution.message}")
        evaluations += int(solution.nfev)
        z = solution.y[:, -1]
        if not np.all(np.isfinite(z)):
            raise SimulationError(f"the sampled nonlinear simulation diverged at t = {time[k]:.4g} s")
    return NonlinearRun(time, states, loop, evaluations, commanded, applied)


def _sampled_compiled(loop: NonlinearLoop, digital: Any, time: np.ndarray, z: np.ndarray, noise: np.ndarray,
                      tolerance: np.ndarray, rtol: float) -> NonlinearRun:
    """:func:`simulate_nonlinear_sampled` by :func:`railcar.dynamics.compiled_loop.sampled_run`: ``digital``'s
    discretised matrices, limit and delay, the same steps as the loop above."""
    from ..dynamics.compiled_loop import rk45_coefficients, sampled_run

    r = digital.Cd.shape[0]
    limit = np.inf if digital.limit is None else float(digital.limit)
    if not np.all(np.isfinite(z)):
        raise SimulationError("the initial state must be finite")
    states, commanded, applied, evaluations, failed, status = sampled_run(
        loop.kernel, loop._speed_numbers(), time, np.ascontiguousarray(z, dtype=float),
        np.ascontiguousarray(noise, dtype=float).reshape(time.size, -1),
        *(np.ascontiguousarray(a, dtype=float) for a in (*digital.steps, digital.Cd, digital.Dd)),
        limit, len(digital.pending), rtol, tolerance, rk45_coefficients())
    if failed >= 0:
        what = _TOO_SMALL if status == -1 else "diverged"
        if status == -1:
            raise SimulationError(f"the sampled nonlinear simulation failed at t = {time[failed]:.4g} s: {what}")
        raise SimulationError(f"the sampled nonlinear simulation diverged at t = {time[failed]:.4g} s")
    return NonlinearRun(time, states, loop, int(evaluations), commanded.reshape(-1, r), applied.reshape(-1, r))
