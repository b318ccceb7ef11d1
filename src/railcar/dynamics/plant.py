"""The plant at a given speed: state-space matrices with named states, inputs and outputs.

Equation (1)-(2) of the paper, ``x_dot = A x + B u + chi``, ``y = C x``, with
``x = [q; q_dot]`` (34 states, :data:`railcar.dynamics.assembly.DOF_NAMES` then their rates)
and three input groups:

* ``u`` (``u_1`` .. ``u_4``): actuator lateral force on each wheelset, N;
* ``d`` (``d_1`` .. ``d_4``): disturbance lateral force on each wheelset, N; it
  enters exactly like ``u`` (a matched disturbance, chi = B d);
* ``y_t`` (``y_t1`` .. ``y_t4``): lateral alignment of the track under each
  wheelset, m; it enters through the yaw creep moment and the gravitational
  stiffness (unmatched).

Outputs: the measured outputs of a :class:`~railcar.dynamics.sensors.SensorLayout`, and
performance outputs (:data:`PERFORMANCE_OUTPUTS`): all 17 displacements, car body
lateral, yaw and roll acceleration at the centre, lateral acceleration above
each bogie, each wheelset's displacement relative to the track, the wheelset
lateral velocities (for the actuator power), and the lateral acceleration an
accelerometer on the floor senses at the front, centre and rear (see
:data:`FLOOR_ACCELERATIONS`).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import PlausibilityWarning, SensorLayoutError, SignalError, ValidationError
from ..lti import NamedSystem
from ..units import as_instance, as_speed, kmh_to_m_s, m_s_to_kmh, shown
from ..vehicle import VehicleParameters
from .actuator import Actuator
from .assembly import (
    DOF_INDEX,
    DOF_NAMES,
    MECHANICAL_STATE_NAMES,
    N_DOF,
    SERIES_STATE_NAMES,
    WHEELSETS,
    LateralModel,
    actuator_force_distribution,
    assemble_lateral_model,
    check_vehicle,
)
from .sensors import DEFAULT_SENSORS, SensorLayout, sensor_layout

__all__ = [
    "APPLIED_FORCES",
    "CONTROL_INPUTS",
    "DISTURBANCE_INPUTS",
    "FLOOR_ACCELERATIONS",
    "PAPER_SPEED_M_S",
    "PERFORMANCE_OUTPUTS",
    "PLAUSIBLE_SPEED_M_S",
    "SIGNAL_UNITS",
    "STATE_NAMES",
    "TRACK_INPUTS",
    "RailcarPlant",
    "build_plant",
    "check_railcar_plant",
    "check_vehicle",
    "warn_if_implausible_speed",
]

STATE_NAMES: tuple[str, ...] = MECHANICAL_STATE_NAMES
CONTROL_INPUTS: tuple[str, ...] = tuple(f"u_{w}" for w in WHEELSETS)
DISTURBANCE_INPUTS: tuple[str, ...] = tuple(f"d_{w}" for w in WHEELSETS)
TRACK_INPUTS: tuple[str, ...] = tuple(f"y_t{w}" for w in WHEELSETS)
INPUT_GROUPS: dict[str, tuple[str, ...]] = {
    "control": CONTROL_INPUTS,
    "disturbance": DISTURBANCE_INPUTS,
    "track": TRACK_INPUTS,
}

CAR_ACCELERATIONS: tuple[str, ...] = (
    "car_lateral_acceleration",
    "car_yaw_acceleration",
    "car_roll_acceleration",
    "car_lateral_acceleration_front",
    "car_lateral_acceleration_rear",
)
RELATIVE_DISPLACEMENTS: tuple[str, ...] = tuple(f"y_{w}_rel_track" for w in WHEELSETS)
WHEELSET_VELOCITIES: tuple[str, ...] = tuple(f"y_{w}_dot" for w in WHEELSETS)
#: Lateral acceleration sensed on the car floor (height ``h_f`` above the car body CG) above the
#: front bogie, at the centre and above the rear bogie (EN 12299's measuring points): the point's
#: acceleration ``y_c_ddot + x alpha_c_ddot - h_f theta_c_ddot`` plus ``g theta_c``, the component
#: of gravity along the rolled floor that an accelerometer fixed to it senses.
FLOOR_ACCELERATIONS: tuple[str, ...] = (
    "floor_lateral_acceleration_front",
    "floor_lateral_acceleration_centre",
    "floor_lateral_acceleration_rear",
)
PERFORMANCE_OUTPUTS: tuple[str, ...] = (DOF_NAMES + CAR_ACCELERATIONS + RELATIVE_DISPLACEMENTS + WHEELSET_VELOCITIES
                                        + FLOOR_ACCELERATIONS)
#: Performance outputs added by actuators: the forces they apply (the inputs are then commands).
APPLIED_FORCES: tuple[str, ...] = tuple(f"f_{w}" for w in WHEELSETS)

#: SI unit of every named signal, for tables, plots and exports.
SIGNAL_UNITS: dict[str, str] = {
    **{name: ("rad" if name.startswith(("alpha", "theta")) else "m") for name in DOF_NAMES},
    **{f"{name}_dot": ("rad/s" if name.startswith(("alpha", "theta")) else "m/s")
       for name in DOF_NAMES},
    **{name: "N" for name in CONTROL_INPUTS + DISTURBANCE_INPUTS + APPLIED_FORCES},
    **{f"{name}_dot": "N/s" for name in APPLIED_FORCES},  # a second-order actuator's states
    **{name: "m" for name in TRACK_INPUTS + RELATIVE_DISPLACEMENTS},
    "car_lateral_acceleration": "m/s^2",
    "car_yaw_acceleration": "rad/s^2",
    "car_roll_acceleration": "rad/s^2",
    "car_lateral_acceleration_front": "m/s^2",
    "car_lateral_acceleration_rear": "m/s^2",
    **{name: "m/s^2" for name in FLOOR_ACCELERATIONS},
    # the strokes of the Maxwell elements
    **{name: "m" for name in SERIES_STATE_NAMES},
}

#: The paper's speed (300 km/h), the default of every command that builds a plant, m/s.
PAPER_SPEED_M_S = kmh_to_m_s(300.0)

#: Speeds the model is meant for, m/s. Above 150 m/s (540 km/h, near the rail speed record) a speed
#: is probably a km/h value given to the m/s API; below 1 m/s the creep forces, which scale with
#: 1 / v, no longer describe rolling.
PLAUSIBLE_SPEED_M_S = (1.0, 150.0)

#: Prefix of the measured outputs in :attr:`RailcarPlant.system`: a sensor and a performance output
#: can name the same DOF (``y_1``), so the measured ones are ``measured_y_1``.
MEASURED_PREFIX = "measured_"


def _input_groups(groups: object, known: Iterable[str]) -> tuple[str, ...]:
    """``groups`` as a tuple, or :class:`~railcar.errors.SignalError` unless it is a non-empty sequence
    of the ``known`` input groups' names."""
    known = sorted(known)
    if isinstance(groups, str) or not isinstance(groups, Sequence) or not groups:
        raise SignalError(f"the input groups must be a non-empty sequence of {known}, got {shown(groups)}")
    for group in groups:
        if not isinstance(group, str) or group not in known:
            raise SignalError(f"unknown input group {group!r}; use {known}")
    return tuple(groups)


@dataclass(frozen=True)
class RailcarPlant:
    """The linear lateral model at one speed with one sensor layout (and optionally actuators).

    Attributes are the state-space matrices (SI units) and the names of their
    rows and columns: ``x_dot = A x + B u + B_disturbance d + B_track y_t``, ``y = C x
    + D_measured_track y_t``. ``D`` of the measured output from ``u`` and ``d`` is zero
    (displacement and velocity sensors); from the track it is ``-1`` for a wheelset's
    displacement relative to the track (``y_<i>_rel_track``), zero otherwise. The
    performance output is
    ``z = C_performance x + D_performance_control u + D_performance_disturbance d
    + D_performance_track y_t``.

    :func:`build_plant` makes one; the constructor takes its fields as they are.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle.
    speed_m_s : float
        The speed of the model, m/s.
    sensors : SensorLayout
        The sensor layout of the measured outputs.
    model : LateralModel
        The second-order matrices of the 17-DOF model (:func:`~railcar.dynamics.assemble_lateral_model`).
    A : numpy.ndarray of shape (n, n)
        The state matrix, 1/s (n = 34, plus one per Maxwell element and the actuator states).
    B : numpy.ndarray of shape (n, 4)
        The input matrix of the actuator forces, N (of the force commands, N, with actuators).
    B_disturbance : numpy.ndarray of shape (n, 4)
        The input matrix of the disturbance forces on the wheelsets, N.
    B_track : numpy.ndarray of shape (n, 4)
        The input matrix of the track's lateral alignment under each wheelset, m.
    C : numpy.ndarray of shape (p, n)
        The measured output matrix (the signals of ``sensors``, m, rad, m/s or rad/s).
    C_performance : numpy.ndarray of shape (n_z, n)
        The performance output matrix (:data:`PERFORMANCE_OUTPUTS`, units in :data:`SIGNAL_UNITS`).
    D_performance_control : numpy.ndarray of shape (n_z, 4)
        The performance feedthrough from ``u`` (the accelerations).
    D_performance_disturbance : numpy.ndarray of shape (n_z, 4)
        The performance feedthrough from ``d``.
    D_performance_track : numpy.ndarray of shape (n_z, 4)
        The performance feedthrough from ``y_t`` (accelerations, displacements relative to the track).
    D_measured_track : numpy.ndarray of shape (p, 4) or None, optional
        The measured feedthrough from ``y_t`` (dimensionless, m/m); ``None`` (default): none.
    state_names : tuple of str, optional
        The names of the ``n`` states; default :data:`STATE_NAMES`.
    input_names : tuple of str, optional
        The names of the control inputs; default ``u_1`` .. ``u_4``.
    disturbance_names : tuple of str, optional
        The names of the disturbance inputs; default ``d_1`` .. ``d_4``.
    track_names : tuple of str, optional
        The names of the track inputs; default ``y_t1`` .. ``y_t4``.
    performance_names : tuple of str, optional
        The names of the performance outputs; default :data:`PERFORMANCE_OUTPUTS` (with actuators
        also the applied forces ``f_1`` .. ``f_4``).
    actuator : Actuator or None, optional
        The actuator model whose states are appended; ``None`` (default): the paper's ideal force.
    """

    vehicle: VehicleParameters
    speed_m_s: float
    sensors: SensorLayout
    model: LateralModel = field(repr=False)
    A: np.ndarray = field(repr=False)
    B: np.ndarray = field(repr=False)
    B_disturbance: np.ndarray = field(repr=False)
    B_track: np.ndarray = field(repr=False)
    C: np.ndarray = field(repr=False)
    C_performance: np.ndarray = field(repr=False)
    D_performance_control: np.ndarray = field(repr=False)
    D_performance_disturbance: np.ndarray = field(repr=False)
    D_performance_track: np.ndarray = field(repr=False)
    D_measured_track: np.ndarray = field(repr=False, default=None)  # type: ignore[assignment]

    state_names: tuple[str, ...] = STATE_NAMES
    input_names: tuple[str, ...] = CONTROL_INPUTS
    disturbance_names: tuple[str, ...] = DISTURBANCE_INPUTS
    track_names: tuple[str, ...] = TRACK_INPUTS
    performance_names: tuple[str, ...] = PERFORMANCE_OUTPUTS
    actuator: Actuator | None = None

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the measured outputs (the sensor layout's signals)."""
        return self.sensors.signals

    @property
    def n_states(self) -> int:
        """Number of states (dimensionless count; 34 for the paper's model)."""
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of control inputs (dimensionless count; 4, one per wheelset)."""
        return self.B.shape[1]

    @property
    def n_outputs(self) -> int:
        """Number of measured outputs (dimensionless count)."""
        return self.C.shape[0]

    @property
    def layout(self) -> str:
        """Name of the sensor layout: ``wheelset``, ``bogie`` or ``custom``."""
        return self.sensors.name

    @cached_property
    def system(self) -> NamedSystem:
        """The plant as a named system: input groups ``control``, ``disturbance``, ``track``;
        output groups ``measured`` (named ``measured_<signal>``) and ``performance``."""
        groups = ("control", "disturbance", "track")
        B = {g: self.input_matrix((g,))[0] for g in groups}
        feedthrough = {("performance", g): self.performance_feedthrough((g,)) for g in groups}
        if self.D_measured_track is not None and np.any(self.D_measured_track):
            feedthrough[("measured", "track")] = self.D_measured_track
        return NamedSystem(
            self.A, B, {"measured": self.C, "performance": self.C_performance}, feedthrough,
            self.state_names, {g: INPUT_GROUPS[g] for g in groups},
            {"measured": tuple(MEASURED_PREFIX + name for name in self.output_names),
             "performance": self.performance_names}, name=f"railcar_{self.sensors.name}")

    def input_matrix(self, groups: Sequence[str] = ("control",)) -> tuple[np.ndarray, tuple[str, ...]]:
        """Columns of B for the chosen input groups (``control``, ``disturbance``, ``track``).

        Parameters
        ----------
        groups : sequence of str, optional
            The input groups, in the order their columns are stacked; default ``("control",)``.

        Returns
        -------
        matrix : numpy.ndarray of shape (n, 4 * len(groups))
            ``[B, B_disturbance, B_track]`` as chosen (per N for the forces, per m for the track).
        names : tuple of str
            The names of its columns (``u_1`` .., ``d_1`` .., ``y_t1`` ..).

        Raises
        ------
        SignalError
            If ``groups`` is empty or a group is not ``control``, ``disturbance`` or ``track``.
        """
        matrices = {"control": self.B, "disturbance": self.B_disturbance, "track": self.B_track}
        groups = _input_groups(groups, matrices)
        return (np.hstack([matrices[g] for g in groups]),
                tuple(name for g in groups for name in INPUT_GROUPS[g]))

    def performance_feedthrough(self, groups: Sequence[str] = ("control",)) -> np.ndarray:
        """Columns of the performance output's D for the chosen input groups.

        Parameters
        ----------
        groups : sequence of str, optional
            The input groups, each ``control``, ``disturbance`` or ``track``, in the order their
            columns are stacked; default ``("control",)``.

        Returns
        -------
        numpy.ndarray of shape (n_z, 4 * len(groups))
            ``[D_performance_control, D_performance_disturbance, D_performance_track]`` as chosen,
            in the units of :data:`SIGNAL_UNITS` per N (forces) or per m (track).

        Raises
        ------
        SignalError
            If ``groups`` is empty or a group is not ``control``, ``disturbance`` or ``track``
            (as :meth:`input_matrix`).
        """
        matrices = {"control": self.D_performance_control,
                    "disturbance": self.D_performance_disturbance,
                    "track": self.D_performance_track}
        return np.hstack([matrices[g] for g in _input_groups(groups, matrices)])

    def with_sensors(self, layout: str | Sequence[str] | SensorLayout) -> RailcarPlant:
        """The same plant with another sensor layout.

        Parameters
        ----------
        layout : str or sequence of str or SensorLayout
            The new layout, as :func:`~railcar.dynamics.sensor_layout` takes it (``"wheelset"``,
            ``"bogie"``, ``"wheelset-relative"``, signal names).

        Returns
        -------
        RailcarPlant
            The plant of the same vehicle, speed and actuator, built again with ``layout``.

        Raises
        ------
        SensorLayoutError
            If ``layout`` is not a known layout or names an unknown signal.
        """
        return build_plant(self.vehicle, self.speed_m_s, layout, self.actuator)

    def with_actuator(self, actuator: Actuator | None) -> RailcarPlant:
        """The same plant with another actuator (``None``: the paper's ideal force).

        Parameters
        ----------
        actuator : Actuator or None
            The actuator model of every wheelset (:class:`~railcar.dynamics.actuator.Actuator`),
            or ``None`` for the ideal force.

        Returns
        -------
        RailcarPlant
            The plant of the same vehicle, speed and sensors, built again with ``actuator``.

        Raises
        ------
        ValidationError
            If ``actuator`` is neither an ``Actuator`` nor ``None``.
        """
        return build_plant(self.vehicle, self.speed_m_s, self.sensors, actuator)

    def to_statespace(self, inputs: Sequence[str] = ("control",), outputs: str = "measured"):
        """A python-control ``StateSpace`` carrying the state, input and output names.

        ``inputs`` is a list of input groups; ``outputs`` is ``measured``,
        ``performance`` or ``all`` (measured outputs first, named ``measured_<signal>``).

        Parameters
        ----------
        inputs : sequence of str, optional
            The input groups (``control``, ``disturbance``, ``track``), in order; default
            ``("control",)``.
        outputs : str, optional
            ``"measured"`` (default; the outputs keep their sensor names), ``"performance"`` or
            ``"all"``.

        Returns
        -------
        control.StateSpace
            The chosen inputs and outputs in SI units (:data:`SIGNAL_UNITS`), with the plant's
            state, input and output names.

        Raises
        ------
        SignalError
            If ``outputs`` is not one of the three choices or an input group is unknown.
        """
        choices = {"measured": ("measured",), "performance": ("performance",), "all": ("measured", "performance")}
        if outputs not in choices:
            raise SignalError(f"outputs must be 'measured', 'performance' or 'all', got {outputs!r}")
        import control

        A, B, C, D, input_names, output_names = self.system.matrices(tuple(inputs), choices[outputs])
        if outputs == "measured":  # alone, the measured outputs keep their sensor names
            output_names = list(self.output_names)
        return control.ss(A, B, C, D, states=list(self.state_names), inputs=input_names,
                          outputs=output_names, name=self.system.name)


def check_railcar_plant(plant: object) -> RailcarPlant:
    """``plant``, or :class:`~railcar.errors.ValidationError` unless it is a :class:`RailcarPlant`."""
    return as_instance("plant", plant, RailcarPlant,  # type: ignore[return-value]
                       "a RailcarPlant (railcar.build_plant(vehicle, speed_m_s))", ValidationError)


#: Why a speed below :data:`PLAUSIBLE_SPEED_M_S` is not one the model is meant for.
SLOW_SPEED_REASON = "the creep forces scale with 1 / v and the linear model does not describe rolling this slowly"


def speed_warning_prefix(speed_m_s: float) -> str:
    """How :func:`warn_if_implausible_speed`'s message for ``speed_m_s`` starts (the command line, which
    says it in its own words, in km/h, drops the library's)."""
    return f"speed {speed_m_s:g} m/s ("


def warn_if_implausible_speed(speed_m_s: float) -> None:
    """A :class:`~railcar.errors.PlausibilityWarning` for a speed outside :data:`PLAUSIBLE_SPEED_M_S`,
    in the words of the Python API (m/s; the command line says it in km/h, naming the option)."""
    low, high = PLAUSIBLE_SPEED_M_S
    subject = f"{speed_warning_prefix(speed_m_s)}{m_s_to_kmh(speed_m_s):g} km/h)"
    if speed_m_s > high:
        warnings.warn(PlausibilityWarning(
            f"{subject} is above {high:g} m/s ({m_s_to_kmh(high):g} km/h), faster than any rail vehicle: the Python "
            f"API takes m/s (is it a km/h value? {speed_m_s:g} km/h is {kmh_to_m_s(speed_m_s):.4g} m/s)"),
            stacklevel=3)
    elif speed_m_s < low:
        warnings.warn(PlausibilityWarning(f"{subject} is below {low:g} m/s: {SLOW_SPEED_REASON}"), stacklevel=3)


def mechanical_state_matrix(model: LateralModel, speed_m_s: float) -> np.ndarray:
    """``A`` of the car alone at ``speed_m_s``: state ``[q; q_dot; z]`` with ``z`` the strokes of the
    Maxwell elements (:class:`~railcar.dynamics.assembly.SeriesDamper`), ``2 N_DOF + n_series`` states:

    ``q_dd = M^-1 (-(K + G K_s G^T) q - C q_dot + G K_s z)``,  ``z_dot = R (G^T q - z)``

    with ``K_s`` the elements' series stiffnesses and ``R`` their rates ``k / c``."""
    inverse_mass = np.diag(1.0 / np.diag(model.mass))
    identity, zeros = np.eye(N_DOF), np.zeros((N_DOF, N_DOF))
    gradients, stiffness, rates = model.series_gradients, model.series_stiffness, model.series_rates
    n_series = model.n_series
    bush = gradients * stiffness  # G K_s
    return np.block([
        [zeros, identity, np.zeros((N_DOF, n_series))],
        [-inverse_mass @ (model.stiffness() + bush @ gradients.T), -inverse_mass @ model.damping(speed_m_s),
         inverse_mass @ bush],
        [rates[:, None] * gradients.T, np.zeros((n_series, N_DOF)), -np.diag(rates)],
    ])


def build_plant(vehicle: VehicleParameters, speed_m_s: float,
                sensors: str | Sequence[str] | SensorLayout = DEFAULT_SENSORS,
                actuator: Actuator | None = None) -> RailcarPlant:
    """The 34-state plant of the paper's equations (1)-(2) at ``speed_m_s``.

    With one more state per Maxwell element when the vehicle has series dampers
    (:func:`mechanical_state_matrix`), or with an :class:`~railcar.dynamics.actuator.Actuator` per
    wheelset the plant with its states appended (inputs the commanded forces, performance outputs
    also the applied forces ``f_1 .. f_4``).

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle (Table 2 of the paper, SI units).
    speed_m_s : float
        The vehicle speed, m/s; finite and positive (the paper's is :data:`PAPER_SPEED_M_S`).
    sensors : str or sequence of str or SensorLayout, optional
        The measured outputs, as :func:`~railcar.dynamics.sensor_layout` takes them; default
        :data:`~railcar.dynamics.sensors.DEFAULT_SENSORS` (``"wheelset"``).
    actuator : Actuator or None, optional
        The actuator model of every wheelset; ``None`` (default): the paper's ideal force.

    Returns
    -------
    RailcarPlant
        The state-space plant with named states, inputs and outputs.

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    SpeedError
        If ``speed_m_s`` is not a finite positive number.
    ValidationError
        If ``actuator`` is neither an ``Actuator`` nor ``None``.
    SensorLayoutError
        If ``sensors`` is not a layout, or names an unknown or repeated signal.

    Warns
    -----
    PlausibilityWarning
        If ``speed_m_s`` is outside :data:`PLAUSIBLE_SPEED_M_S` (1 to 150 m/s: too slow for the creep
        model, or probably a km/h value).
    """
    check_vehicle(vehicle)
    speed = as_speed(speed_m_s)
    if actuator is not None and not isinstance(actuator, Actuator):
        raise ValidationError(f"actuator must be an Actuator or None (the ideal force), got {shown(actuator)}")
    if not isinstance(sensors, str | SensorLayout) and (
            not isinstance(sensors, Iterable) or (isinstance(sensors, np.ndarray) and sensors.ndim == 0)):
        raise SensorLayoutError(f"sensors must be a layout name ('wheelset', 'bogie', ...), a sequence of signal "
                                f"names or a SensorLayout, got {shown(sensors)}")
    warn_if_implausible_speed(speed)
    layout = sensor_layout(sensors)
    model = assemble_lateral_model(vehicle)
    A_mechanical = mechanical_state_matrix(model, speed)
    n_car = A_mechanical.shape[0]
    inverse_mass = np.diag(1.0 / np.diag(model.mass))

    def force_input(distribution: np.ndarray) -> np.ndarray:
        return np.vstack([np.zeros_like(distribution), inverse_mass @ distribution,
                          np.zeros((model.n_series, distribution.shape[1]))])

    r = len(WHEELSETS)
    car_states = model.state_names
    if actuator is None:
        A, B = A_mechanical, force_input(model.actuator_force_input)
        state_names, extra_states = car_states, 0
    else:
        A_a, B_a, C_a = actuator.state_space(r)
        force = force_input(actuator_force_distribution(vehicle, actuator.reaction_on_bogie))
        extra_states = A_a.shape[0]
        A = np.block([[A_mechanical, force @ C_a], [np.zeros((extra_states, n_car)), A_a]])
        B = np.vstack([np.zeros((n_car, r)), B_a])
        state_names = car_states + actuator.state_names(r)

    def padded(matrix: np.ndarray) -> np.ndarray:
        return np.vstack([matrix, np.zeros((extra_states, matrix.shape[1]))])

    B_disturbance = padded(force_input(model.disturbance_force_input))
    B_track = padded(force_input(model.track_input))
    n = A.shape[0]

    performance_names = PERFORMANCE_OUTPUTS + (APPLIED_FORCES if actuator is not None else ())
    n_performance = len(performance_names)
    C_perf = np.zeros((n_performance, n))
    D_control = np.zeros((n_performance, B.shape[1]))
    D_disturbance = np.zeros((n_performance, B.shape[1]))
    D_track = np.zeros((n_performance, B_track.shape[1]))
    row_of = {name: i for i, name in enumerate(performance_names)}
    for name in DOF_NAMES:
        C_perf[row_of[name], DOF_INDEX[name]] = 1.0

    def acceleration(dof: str, weight: float = 1.0) -> tuple[np.ndarray, ...]:
        state_row = N_DOF + DOF_INDEX[dof]
        return (weight * A[state_row], weight * B[state_row], weight * B_disturbance[state_row],
                weight * B_track[state_row])

    def set_row(name: str, *parts: tuple[np.ndarray, ...]) -> None:
        i = row_of[name]
        C_perf[i], D_control[i], D_disturbance[i], D_track[i] = (sum(p[k] for p in parts)
                                                                 for k in range(4))

    set_row("car_lateral_acceleration", acceleration("y_c"))
    set_row("car_yaw_acceleration", acceleration("alpha_c"))
    set_row("car_roll_acceleration", acceleration("theta_c"))
    # A point of the car body at x = +-L (above a bogie centre, at CG height) moves by y_c +- L alpha_c.
    set_row("car_lateral_acceleration_front", acceleration("y_c"), acceleration("alpha_c", vehicle.L))
    set_row("car_lateral_acceleration_rear", acceleration("y_c"), acceleration("alpha_c", -vehicle.L))
    gravity_along_floor = (np.zeros(n), np.zeros(B.shape[1]), np.zeros(B.shape[1]), np.zeros(B_track.shape[1]))
    gravity_along_floor[0][DOF_INDEX["theta_c"]] = vehicle.g
    for name, x_point in zip(FLOOR_ACCELERATIONS, (vehicle.L, 0.0, -vehicle.L), strict=True):
        set_row(name, acceleration("y_c"), acceleration("alpha_c", x_point), acceleration("theta_c", -vehicle.h_f),
                gravity_along_floor)
    for column, w in enumerate(WHEELSETS):
        i = row_of[f"y_{w}_rel_track"]
        C_perf[i, DOF_INDEX[f"y_{w}"]] = 1.0
        D_track[i, column] = -1.0
        C_perf[row_of[f"y_{w}_dot"], N_DOF + DOF_INDEX[f"y_{w}"]] = 1.0
        if actuator is not None:
            C_perf[row_of[APPLIED_FORCES[column]], n_car + column] = 1.0
    C = np.hstack([layout.output_matrix(), np.zeros((len(layout.signals), n - 2 * N_DOF))])
    return RailcarPlant(vehicle=vehicle, speed_m_s=speed, sensors=layout, model=model, A=A, B=B,
                        B_disturbance=B_disturbance, B_track=B_track, C=C,
                        C_performance=C_perf, D_performance_control=D_control,
                        D_performance_disturbance=D_disturbance, D_performance_track=D_track,
                        D_measured_track=layout.track_feedthrough(), state_names=state_names,
                        performance_names=performance_names, actuator=actuator)
