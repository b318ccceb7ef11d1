"""The plant at a given speed: state-space matrices with named states, inputs and outputs.

Equation (1)-(2) of the paper, ``x_dot = A x + B u + chi``, ``y = C x``, with
``x = [q; q_dot]`` (34 states, :data:`railcar.model.DOF_NAMES` then their rates)
and three input groups:

* ``u`` (``u_1`` .. ``u_4``): actuator lateral force on each wheelset, N;
* ``d`` (``d_1`` .. ``d_4``): disturbance lateral force on each wheelset, N; it
  enters exactly like ``u`` (a matched disturbance, chi = B d);
* ``y_t`` (``y_t1`` .. ``y_t4``): lateral alignment of the track under each
  wheelset, m; it enters through the yaw creep moment and the gravitational
  stiffness (unmatched).

Outputs: the measured outputs of a :class:`~railcar.sensors.SensorLayout`, and
performance outputs (:data:`PERFORMANCE_OUTPUTS`): all 17 displacements, car body
lateral, yaw and roll acceleration at the centre, lateral acceleration above
each bogie, each wheelset's displacement relative to the track, and the wheelset
lateral velocities (for the actuator power).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import SpeedError
from .model import (
    DOF_INDEX,
    DOF_NAMES,
    N_DOF,
    WHEELSETS,
    LateralModel,
    assemble_lateral_model,
)
from .parameters import VehicleParameters
from .sensors import SensorLayout, sensor_layout

STATE_NAMES: tuple[str, ...] = DOF_NAMES + tuple(f"{name}_dot" for name in DOF_NAMES)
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
PERFORMANCE_OUTPUTS: tuple[str, ...] = DOF_NAMES + CAR_ACCELERATIONS + RELATIVE_DISPLACEMENTS + WHEELSET_VELOCITIES

#: SI unit of every named signal, for tables, plots and exports.
SIGNAL_UNITS: dict[str, str] = {
    **{name: ("rad" if name.startswith(("alpha", "theta")) else "m") for name in DOF_NAMES},
    **{f"{name}_dot": ("rad/s" if name.startswith(("alpha", "theta")) else "m/s")
       for name in DOF_NAMES},
    **{name: "N" for name in CONTROL_INPUTS + DISTURBANCE_INPUTS},
    **{name: "m" for name in TRACK_INPUTS + RELATIVE_DISPLACEMENTS},
    "car_lateral_acceleration": "m/s^2",
    "car_yaw_acceleration": "rad/s^2",
    "car_roll_acceleration": "rad/s^2",
    "car_lateral_acceleration_front": "m/s^2",
    "car_lateral_acceleration_rear": "m/s^2",
}


#: km/h per m/s: the command line, figures and reports speak km/h, the API m/s.
KMH_PER_M_S = 3.6


def check_speed(speed_m_s: float) -> float:
    """Return the speed as a float, or raise :class:`SpeedError` if it is not finite and positive."""
    try:
        speed = float(speed_m_s)
    except (TypeError, ValueError):
        raise SpeedError(f"speed must be a number in m/s, got {speed_m_s!r}") from None
    if not math.isfinite(speed) or speed <= 0.0:
        raise SpeedError(f"speed must be finite and positive, got {speed_m_s!r} m/s")
    return speed


@dataclass(frozen=True)
class RailcarPlant:
    """The linear lateral model at one speed with one sensor layout.

    Attributes are the state-space matrices (SI units) and the names of their
    rows and columns. ``D`` of the measured output is zero (displacement and
    velocity sensors). The performance output is
    ``z = C_performance x + D_performance_control u + D_performance_disturbance d
    + D_performance_track y_t``.
    """

    params: VehicleParameters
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

    state_names: tuple[str, ...] = STATE_NAMES
    input_names: tuple[str, ...] = CONTROL_INPUTS
    disturbance_names: tuple[str, ...] = DISTURBANCE_INPUTS
    track_names: tuple[str, ...] = TRACK_INPUTS
    performance_names: tuple[str, ...] = PERFORMANCE_OUTPUTS

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the measured outputs (the sensor layout's signals)."""
        return self.sensors.signals

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        return self.B.shape[1]

    @property
    def n_outputs(self) -> int:
        return self.C.shape[0]

    def input_matrix(self, groups: Sequence[str] = ("control",)) -> tuple[np.ndarray, tuple[str, ...]]:
        """Columns of B for the chosen input groups (``control``, ``disturbance``, ``track``)."""
        matrices = {"control": self.B, "disturbance": self.B_disturbance, "track": self.B_track}
        for group in groups:
            if group not in matrices:
                raise ValueError(f"unknown input group {group!r}; use {sorted(matrices)}")
        return (np.hstack([matrices[g] for g in groups]),
                tuple(name for g in groups for name in INPUT_GROUPS[g]))

    def performance_feedthrough(self, groups: Sequence[str] = ("control",)) -> np.ndarray:
        """Columns of the performance output's D for the chosen input groups."""
        matrices = {"control": self.D_performance_control,
                    "disturbance": self.D_performance_disturbance,
                    "track": self.D_performance_track}
        return np.hstack([matrices[g] for g in groups])

    def with_sensors(self, layout: str | Sequence[str] | SensorLayout) -> RailcarPlant:
        """The same plant with another sensor layout."""
        return build_plant(self.params, self.speed_m_s, layout)

    def to_statespace(self, inputs: Sequence[str] = ("control",), outputs: str = "measured"):
        """A python-control ``StateSpace`` carrying the state, input and output names.

        ``inputs`` is a list of input groups; ``outputs`` is ``measured``,
        ``performance`` or ``all`` (measured outputs first, named ``measured_<signal>``).
        """
        import control

        B, input_names = self.input_matrix(inputs)
        measured_D = np.zeros((self.n_outputs, B.shape[1]))
        if outputs == "measured":
            C, D, output_names = self.C, measured_D, self.output_names
        elif outputs == "performance":
            C, D = self.C_performance, self.performance_feedthrough(inputs)
            output_names = self.performance_names
        elif outputs == "all":
            C = np.vstack([self.C, self.C_performance])
            D = np.vstack([measured_D, self.performance_feedthrough(inputs)])
            # Measured and performance outputs share DOF names (y_1 ...): keep them distinct.
            output_names = tuple(f"measured_{name}" for name in self.output_names) + self.performance_names
        else:
            raise ValueError(f"outputs must be 'measured', 'performance' or 'all', got {outputs!r}")
        return control.ss(self.A, B, C, D, states=list(self.state_names),
                          inputs=list(input_names), outputs=list(output_names),
                          name=f"railcar_{self.sensors.name}")


def build_plant(params: VehicleParameters, speed_m_s: float,
                sensors: str | Sequence[str] | SensorLayout = "wheelset") -> RailcarPlant:
    """The 34-state plant of the paper's equations (1)-(2) at ``speed_m_s`` (m/s).

    Raises :class:`~railcar.errors.SpeedError` for a speed that is not finite
    and positive, :class:`~railcar.errors.SensorLayoutError` for an unknown layout.
    """
    speed = check_speed(speed_m_s)
    layout = sensor_layout(sensors)
    model = assemble_lateral_model(params)
    inverse_mass = np.diag(1.0 / np.diag(model.mass))
    identity, zeros = np.eye(N_DOF), np.zeros((N_DOF, N_DOF))
    A = np.block([[zeros, identity],
                  [-inverse_mass @ model.stiffness(), -inverse_mass @ model.damping(speed)]])

    def force_input(distribution: np.ndarray) -> np.ndarray:
        return np.vstack([np.zeros_like(distribution), inverse_mass @ distribution])

    B = force_input(model.actuator_force_input)
    B_disturbance = force_input(model.disturbance_force_input)
    B_track = force_input(model.track_input)

    n_performance = len(PERFORMANCE_OUTPUTS)
    C_perf = np.zeros((n_performance, 2 * N_DOF))
    D_control = np.zeros((n_performance, B.shape[1]))
    D_disturbance = np.zeros((n_performance, B.shape[1]))
    D_track = np.zeros((n_performance, B_track.shape[1]))
    row_of = {name: i for i, name in enumerate(PERFORMANCE_OUTPUTS)}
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
    set_row("car_lateral_acceleration_front", acceleration("y_c"), acceleration("alpha_c", params.L))
    set_row("car_lateral_acceleration_rear", acceleration("y_c"), acceleration("alpha_c", -params.L))
    for column, w in enumerate(WHEELSETS):
        i = row_of[f"y_{w}_rel_track"]
        C_perf[i, DOF_INDEX[f"y_{w}"]] = 1.0
        D_track[i, column] = -1.0
        C_perf[row_of[f"y_{w}_dot"], N_DOF + DOF_INDEX[f"y_{w}"]] = 1.0

    return RailcarPlant(params=params, speed_m_s=speed, sensors=layout, model=model, A=A, B=B,
                        B_disturbance=B_disturbance, B_track=B_track, C=layout.output_matrix(),
                        C_performance=C_perf, D_performance_control=D_control,
                        D_performance_disturbance=D_disturbance, D_performance_track=D_track)


@dataclass(frozen=True)
class LinearPlant:
    """Any square LTI plant ``x_dot = A x + B u + B_disturbance d``, ``y = C x``, with the
    interface of :class:`RailcarPlant` that the controller design and the closed loop use.

    For textbook checks of the design (chains of integrators, oscillators). ``B_disturbance``
    defaults to ``B`` (a matched disturbance); there is no track input and no performance output.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    B_disturbance: np.ndarray | None = None
    name: str = "plant"

    def __post_init__(self) -> None:
        A, B, C = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (self.A, self.B, self.C))
        if A.shape[0] != A.shape[1] or B.shape[0] != A.shape[0] or C.shape[1] != A.shape[0]:
            raise ValueError(f"inconsistent shapes A {A.shape}, B {B.shape}, C {C.shape}")
        Bd = B.copy() if self.B_disturbance is None else np.atleast_2d(np.asarray(self.B_disturbance, float))
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", B)
        object.__setattr__(self, "C", C)
        object.__setattr__(self, "B_disturbance", Bd)

    n_states = property(lambda self: self.A.shape[0])
    n_inputs = property(lambda self: self.B.shape[1])
    n_outputs = property(lambda self: self.C.shape[0])
    B_track = property(lambda self: np.zeros((self.A.shape[0], 0)))
    C_performance = property(lambda self: np.zeros((0, self.A.shape[0])))
    D_performance_control = property(lambda self: np.zeros((0, self.B.shape[1])))
    D_performance_disturbance = property(lambda self: np.zeros((0, self.B_disturbance.shape[1])))
    D_performance_track = property(lambda self: np.zeros((0, 0)))
    state_names = property(lambda self: tuple(f"x_{i + 1}" for i in range(self.A.shape[0])))
    input_names = property(lambda self: tuple(f"u_{i + 1}" for i in range(self.B.shape[1])))
    output_names = property(lambda self: tuple(f"y_{i + 1}" for i in range(self.C.shape[0])))
    disturbance_names = property(lambda self: tuple(f"d_{i + 1}" for i in range(self.B_disturbance.shape[1])))
    track_names: tuple[str, ...] = ()
    performance_names: tuple[str, ...] = ()
