"""Assembly of the 17-DOF lateral model (Section 2 of the paper) from suspension elements.

Frame and sign conventions (right-handed, see ``docs/model.md``): x points in the
direction of travel, y to the left, z up. A rigid body with lateral displacement
``y``, yaw ``alpha`` (positive turning the front to the left) and roll ``theta``
(positive about x) moves a point at body coordinates (x_p, y_p, z_p) by

* laterally      ``y + x_p alpha - z_p theta``
* longitudinally ``-y_p alpha``
* vertically     ``y_p theta``.

The front bogie is at x = +L, the rear at x = -L; wheelset 1 is the leading
wheelset at x = L + l, then 2 at L - l, 3 at -L + l, 4 at -L - l.

Every spring and damper is an element between an attachment point on two bodies
in one direction; its elongation is ``g . q`` with a constant gradient ``g``, so
it adds ``k g g^T`` to the stiffness matrix (``c g g^T`` to the damping matrix):
the suspension matrices are symmetric positive semidefinite by construction.

The wheel-rail terms are added separately and are not symmetric (Kalker's
linear theory as in the paper, with f_11 and f_22 in place of F_0):

* lateral creep force on wheelset i:  ``-2 f_22 (y_i_dot / v - alpha_i)``
* yaw creep moment:                   ``-2 f_11 s (s alpha_i_dot / v + gamma (y_i - y_t_i) / r)``
* gravitational stiffness:            ``-F_u (y_i - y_t_i)``

and the paper's gravitational roll terms (car roll ``M_c g / 2 (2 y_c - y_b1 - y_b2)``,
bogie roll ``M_c g / 2 (y_c +- L alpha_c - y_b) + M_b g / 2 (2 y_b - y_w,front - y_w,rear)``, the
``+- L alpha_c`` added to the print so that a rigid yaw of the whole vehicle rolls nothing).

The equations of motion are

    M q_dd + (C_s + C_v / v) q_d + (K_s + K_wr + K_g) q = E_u u + E_d d + E_t y_t - G F_series

with ``u`` the actuator force on each wheelset, ``d`` a disturbance force in
the same place (matched, the paper's chi = B g) and ``y_t`` the track's lateral
alignment under each wheelset.

A damper given a series stiffness (``K_bx_series`` for the yaw dampers, ``K_by_series`` for the
secondary lateral dampers) is a *Maxwell element*: the damper ``c`` in series with its bush ``k``.
Its elongation ``e = g . q`` is shared between the bush and the damper's stroke ``z``; one force
``F = k (e - z) = c z_dot`` passes through both, so each adds one first-order state

    z_dot = (k / c) (g . q - z),      generalised force  -g k (g . q - z),

(:class:`SeriesDamper`; ``G`` holds the gradients, ``F_series`` the forces). Dampers whose gradients
are equal or opposite (the left and right yaw dampers of a bogie, whose elongations are ``+e`` and
``-e``; the secondary lateral dampers at one longitudinal position, which the lateral model cannot
tell apart) and whose coefficients are equal move as one: they are lumped into one element of
``n`` dampers, whose state is the stroke of the first (the others' are ``+-z``). Without lumping the
model would carry modes of the sum of their strokes that no force reaches (uncontrollable, at
``-k / c``), which the lateral model cannot excite. Without a series stiffness the damper is the
paper's rigidly attached one, in ``C_s``, and the model has exactly the paper's 34 states.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..errors import ParameterError, ValidationError
from ..units import as_array, as_instance, as_integer, as_speed, shown
from ..vehicle import VehicleParameters

#: Degrees of freedom in the order of the paper's Table 1.
DOF_NAMES: tuple[str, ...] = (
    "y_c", "alpha_c", "theta_c",
    "y_b1", "alpha_b1", "theta_b1",
    "y_b2", "alpha_b2", "theta_b2",
    "y_1", "alpha_1", "y_2", "alpha_2",
    "y_3", "alpha_3", "y_4", "alpha_4",
)
DOF_INDEX: dict[str, int] = {name: i for i, name in enumerate(DOF_NAMES)}
N_DOF = len(DOF_NAMES)

#: Human-readable meaning and SI unit of each degree of freedom.
DOF_DESCRIPTIONS: dict[str, tuple[str, str]] = {
    "y_c": ("car body lateral displacement", "m"),
    "alpha_c": ("car body yaw", "rad"),
    "theta_c": ("car body roll", "rad"),
    "y_b1": ("front bogie lateral displacement", "m"),
    "alpha_b1": ("front bogie yaw", "rad"),
    "theta_b1": ("front bogie roll", "rad"),
    "y_b2": ("rear bogie lateral displacement", "m"),
    "alpha_b2": ("rear bogie yaw", "rad"),
    "theta_b2": ("rear bogie roll", "rad"),
    "y_1": ("wheelset 1 (leading, front bogie) lateral displacement", "m"),
    "alpha_1": ("wheelset 1 yaw", "rad"),
    "y_2": ("wheelset 2 (trailing, front bogie) lateral displacement", "m"),
    "alpha_2": ("wheelset 2 yaw", "rad"),
    "y_3": ("wheelset 3 (leading, rear bogie) lateral displacement", "m"),
    "alpha_3": ("wheelset 3 yaw", "rad"),
    "y_4": ("wheelset 4 (trailing, rear bogie) lateral displacement", "m"),
    "alpha_4": ("wheelset 4 yaw", "rad"),
}

WHEELSETS: tuple[str, ...] = ("1", "2", "3", "4")
BOGIES: tuple[str, ...] = ("b1", "b2")
#: Wheelsets carried by each bogie, leading one first.
BOGIE_WHEELSETS: dict[str, tuple[str, str]] = {"b1": ("1", "2"), "b2": ("3", "4")}


@dataclass(frozen=True)
class Body:
    """A rigid body of the model: its DOF names and its CG's longitudinal position in the car."""

    name: str
    lateral: str
    yaw: str
    roll: str | None
    x_position: float


def check_vehicle(vehicle: object) -> VehicleParameters:
    """``vehicle``, or :class:`~railcar.errors.ParameterError` unless it is a
    :class:`~railcar.vehicle.VehicleParameters`."""
    return as_instance("vehicle", vehicle, VehicleParameters,  # type: ignore[return-value]
                       "a VehicleParameters (railcar.VehicleParameters.default(), railcar.load_vehicle(...))",
                       ParameterError)


def vehicle_bodies(vehicle: VehicleParameters) -> dict[str, Body]:
    """The car body, the two bogies and the four wheelsets, with their positions."""
    return _bodies(check_vehicle(vehicle))


def _bodies(vehicle: Any) -> dict[str, Body]:
    """:func:`vehicle_bodies` of a vehicle, or of the stand-in of :func:`_suspension_basis`."""
    L, l = vehicle.L, vehicle.l
    bodies = {
        "car": Body("car", "y_c", "alpha_c", "theta_c", 0.0),
        "b1": Body("b1", "y_b1", "alpha_b1", "theta_b1", L),
        "b2": Body("b2", "y_b2", "alpha_b2", "theta_b2", -L),
    }
    for bogie, (front, rear) in BOGIE_WHEELSETS.items():
        x_bogie = bodies[bogie].x_position
        bodies[front] = Body(front, f"y_{front}", f"alpha_{front}", None, x_bogie + l)
        bodies[rear] = Body(rear, f"y_{rear}", f"alpha_{rear}", None, x_bogie - l)
    return bodies


def wheelset_positions(vehicle: VehicleParameters) -> dict[str, float]:
    """Longitudinal position of each wheelset in the car frame (x forward), in m.

    Wheelset 1 leads at ``L + l``, then 2 at ``L - l``, 3 at ``-L + l`` and 4 at ``-L - l``
    (see the module docstring).

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle (its half bogie spacing ``L`` and half wheelbase ``l``, m).

    Returns
    -------
    dict of str to float
        The x coordinate of each wheelset's centre, m, keyed by :data:`WHEELSETS` (``"1"`` to ``"4"``).

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    """
    bodies = vehicle_bodies(vehicle)
    return {w: bodies[w].x_position for w in WHEELSETS}


def wheelset_delays(vehicle: VehicleParameters, speed_m_s: float) -> dict[str, float]:
    """Time after wheelset 1 at which each wheelset passes the same point of track, in s.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle (its wheelset positions, :func:`wheelset_positions`).
    speed_m_s : float
        The vehicle speed, m/s; finite and positive.

    Returns
    -------
    dict of str to float
        The delay of each wheelset behind wheelset 1, s, keyed by :data:`WHEELSETS` (``0`` for ``"1"``).

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    SpeedError
        If ``speed_m_s`` is not a finite positive number.
    """
    positions = wheelset_positions(vehicle)
    speed = as_speed(speed_m_s)
    return {w: (positions["1"] - positions[w]) / speed for w in WHEELSETS}


def point_gradient(body: Body, point: tuple[float, float, float], direction: str) -> np.ndarray:
    """Gradient of the displacement of a body-fixed point in one direction w.r.t. q (``point`` in the
    body's coordinates, m; ``direction`` ``'x'``, ``'y'`` or ``'z'``)."""
    as_instance("body", body, Body, "a Body (railcar.dynamics.assembly.vehicle_bodies(vehicle)[name])")
    for dof in (body.lateral, body.yaw, body.roll):
        if dof is not None and dof not in DOF_INDEX:
            raise ValidationError(f"body {body.name!r} names the degree of freedom {dof!r}, which is not one of "
                                  f"the model's ({', '.join(DOF_NAMES)})")
    coordinates = as_array("point", point, ValidationError)
    if coordinates.shape != (3,):
        raise ValidationError(f"point must be the three coordinates (x, y, z) of a point of the body in m, got "
                              f"{shown(point)}")
    return _point_gradient(body, tuple(coordinates), direction)


def _point_gradient(body: Body, point: tuple[float, float, float], direction: str) -> np.ndarray:
    """:func:`point_gradient` of arguments known to be right (the model's own bodies and points)."""
    x_p, y_p, z_p = point
    gradient = np.zeros(N_DOF)
    if direction == "y":
        gradient[DOF_INDEX[body.lateral]] = 1.0
        gradient[DOF_INDEX[body.yaw]] = x_p
        if body.roll is not None:
            gradient[DOF_INDEX[body.roll]] = -z_p
    elif direction == "x":
        gradient[DOF_INDEX[body.yaw]] = -y_p
    elif direction == "z":
        if body.roll is not None:
            gradient[DOF_INDEX[body.roll]] = y_p
    else:
        raise ValidationError(f"direction must be 'x', 'y' or 'z', got {direction!r}")
    return gradient


@dataclass(frozen=True)
class SuspensionElement:
    """A linear spring or damper between two body-fixed points, acting in one direction.

    ``point_a`` and ``point_b`` are in the local coordinates of ``body_a`` and
    ``body_b`` (x forward, y left, z up from the body's CG). ``coefficient``
    is the stiffness (N/m) or damping (N s/m), taken from the parameter
    ``parameter``.

    Parameters
    ----------
    name : str
        What the element is, e.g. ``"primary 1 left lateral spring"``.
    kind : str
        ``"spring"`` or ``"damper"``.
    direction : str
        The direction it acts in: ``"x"``, ``"y"`` or ``"z"``.
    body_a : str
        The first body it joins: ``"car"``, ``"b1"``, ``"b2"`` or a wheelset ``"1"`` to ``"4"``.
    point_a : tuple of float
        Its attachment point on ``body_a``, ``(x, y, z)`` in the body's coordinates, m.
    body_b : str
        The second body it joins (same names as ``body_a``).
    point_b : tuple of float
        Its attachment point on ``body_b``, ``(x, y, z)`` in the body's coordinates, m.
    parameter : str
        The vehicle parameter of its coefficient, e.g. ``"K_y"`` (Table 2).
    coefficient : float
        Its stiffness, N/m, or damping, N s/m (the value of ``parameter``).
    series_parameter : str or None, optional
        The parameter of the damper's series (bush) stiffness when it can be a Maxwell element
        (``"K_by_series"``, ``"K_bx_series"``); ``None`` (default) otherwise.
    """

    name: str
    kind: str  # "spring" or "damper"
    direction: str
    body_a: str
    point_a: tuple[float, float, float]
    body_b: str
    point_b: tuple[float, float, float]
    parameter: str
    coefficient: float
    #: the parameter of the damper's series (bush) stiffness, when it is a Maxwell element
    series_parameter: str | None = None

    def elongation_gradient(self, bodies: dict[str, Body]) -> np.ndarray:
        """``g`` such that the element's elongation is ``g . q``.

        Parameters
        ----------
        bodies : dict of str to Body
            The model's bodies by name, as :func:`vehicle_bodies` gives them; must contain
            ``body_a`` and ``body_b``.

        Returns
        -------
        numpy.ndarray of shape (17,)
            The gradient in the order of :data:`DOF_NAMES`: dimensionless (m/m) for the
            displacements, m/rad for the yaw and roll angles.

        Raises
        ------
        ValidationError
            If ``bodies`` is not a mapping, lacks ``body_a`` or ``body_b``, or a body names an
            unknown degree of freedom, or the element's point or direction is not valid.
        """
        if not isinstance(bodies, Mapping):
            raise ValidationError(f"bodies must map body names to Bodies (railcar.dynamics.assembly.vehicle_bodies"
                                  f"(vehicle)), got {shown(bodies)}")
        for name in (self.body_a, self.body_b):
            if not isinstance(bodies.get(name), Body):
                raise ValidationError(f"bodies has no Body {name!r}, which the element {self.name!r} joins: "
                                      f"got {shown(bodies)}")
        return (point_gradient(bodies[self.body_a], self.point_a, self.direction)
                - point_gradient(bodies[self.body_b], self.point_b, self.direction))

    def _gradient(self, bodies: dict[str, Body]) -> np.ndarray:
        """:meth:`elongation_gradient` of the model's own bodies."""
        return (_point_gradient(bodies[self.body_a], self.point_a, self.direction)
                - _point_gradient(bodies[self.body_b], self.point_b, self.direction))


def suspension_elements(vehicle: VehicleParameters) -> list[SuspensionElement]:
    """Every primary and secondary spring and damper of the car, as the paper's equations count them.

    Per bogie: four primary axle boxes (lateral K_y, C_y; longitudinal K_x at
    +-d_1, C_x at +-d_2; vertical K_z at +-d_1, C_z at +-d_2); four secondary
    lateral springs K_by and dampers C_by at x = +-a (heights h_1 / h_2 and
    h_3 / h_4); four secondary vertical springs K_bz at +-d_3 and dampers C_bz
    at +-d_4; two secondary longitudinal springs K_bx at +-d_5 and two yaw dampers C_bx at +-d_6
    (``d_5`` when ``d_6`` is not given). The secondary lateral and yaw dampers name their series
    stiffness (``K_by_series``, ``K_bx_series``): :func:`series_dampers` makes Maxwell elements of them
    when it is given.

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle: its geometry places the elements, its coefficients are their stiffness (N/m)
        and damping (N s/m).

    Returns
    -------
    list of SuspensionElement
        The elements, bogie by bogie (front first): primary, secondary lateral and vertical,
        secondary longitudinal and yaw dampers.

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    """
    return _elements(check_vehicle(vehicle))


def _elements(vehicle: Any) -> list[SuspensionElement]:
    """:func:`suspension_elements` of a vehicle, or of the stand-in of :func:`_suspension_basis`."""
    p = vehicle
    elements: list[SuspensionElement] = []

    def add(name: str, kind: str, direction: str, body_a: str, point_a: tuple[float, float, float],
            body_b: str, point_b: tuple[float, float, float], parameter: str, series: str | None = None) -> None:
        elements.append(SuspensionElement(name, kind, direction, body_a, point_a, body_b, point_b,
                                          parameter, getattr(p, parameter), series))

    for bogie, x_bogie in (("b1", p.L), ("b2", -p.L)):
        for wheelset, x_local in zip(BOGIE_WHEELSETS[bogie], (p.l, -p.l), strict=True):
            for side, sign in (("left", 1.0), ("right", -1.0)):
                tag = f"primary {wheelset} {side}"
                # Wheelset attachment at the axle, bogie attachment h_5 below the bogie CG.
                add(f"{tag} lateral spring", "spring", "y", wheelset, (0.0, sign * p.d_1, 0.0),
                    bogie, (x_local, sign * p.d_1, -p.h_5), "K_y")
                add(f"{tag} lateral damper", "damper", "y", wheelset, (0.0, sign * p.d_2, 0.0),
                    bogie, (x_local, sign * p.d_2, -p.h_5), "C_y")
                add(f"{tag} longitudinal spring", "spring", "x", wheelset, (0.0, sign * p.d_1, 0.0),
                    bogie, (x_local, sign * p.d_1, -p.h_5), "K_x")
                add(f"{tag} longitudinal damper", "damper", "x", wheelset, (0.0, sign * p.d_2, 0.0),
                    bogie, (x_local, sign * p.d_2, -p.h_5), "C_x")
                add(f"{tag} vertical spring", "spring", "z", wheelset, (0.0, sign * p.d_1, 0.0),
                    bogie, (x_local, sign * p.d_1, -p.h_5), "K_z")
                add(f"{tag} vertical damper", "damper", "z", wheelset, (0.0, sign * p.d_2, 0.0),
                    bogie, (x_local, sign * p.d_2, -p.h_5), "C_z")
        for x_local, position in ((p.a, "fore"), (-p.a, "aft")):
            for side, sign in (("left", 1.0), ("right", -1.0)):
                tag = f"secondary {bogie} {position} {side}"
                add(f"{tag} lateral spring", "spring", "y", "car",
                    (x_bogie + x_local, sign * p.d_3, -p.h_1), bogie, (x_local, sign * p.d_3, p.h_2),
                    "K_by")
                add(f"{tag} lateral damper", "damper", "y", "car",
                    (x_bogie + x_local, sign * p.d_3, -p.h_3), bogie, (x_local, sign * p.d_3, p.h_4),
                    "C_by", "K_by_series")
                add(f"{tag} vertical spring", "spring", "z", "car",
                    (x_bogie + x_local, sign * p.d_3, -p.h_1), bogie, (x_local, sign * p.d_3, p.h_2),
                    "K_bz")
                add(f"{tag} vertical damper", "damper", "z", "car",
                    (x_bogie + x_local, sign * p.d_4, -p.h_3), bogie, (x_local, sign * p.d_4, p.h_4),
                    "C_bz")
        for side, sign in (("left", 1.0), ("right", -1.0)):
            tag = f"secondary {bogie} {side}"
            add(f"{tag} longitudinal spring", "spring", "x", "car", (x_bogie, sign * p.d_5, -p.h_1),
                bogie, (0.0, sign * p.d_5, p.h_2), "K_bx")
            add(f"{tag} yaw damper", "damper", "x", "car", (x_bogie, sign * p.yaw_damper_arm, -p.h_1),
                bogie, (0.0, sign * p.yaw_damper_arm, p.h_2), "C_bx", "K_bx_series")
    return elements


#: Blow-off parameters of each damper coefficient (nonlinear car only).
BLOWOFF_PARAMETERS: dict[str, tuple[str, str]] = {"C_bx": ("F_bx_blowoff", "C_bx_blowoff"),
                                                  "C_by": ("F_by_blowoff", "C_by_blowoff")}
#: Short names of the damper groups, for the names of their stroke states.
SERIES_DAMPER_KINDS: dict[str, str] = {"C_bx": "yaw_damper", "C_by": "lateral_damper"}
#: The rates of the DOFs are named ``<dof>_dot``; ``[q; q_dot]`` is the paper's 34-state vector.
MECHANICAL_STATE_NAMES: tuple[str, ...] = DOF_NAMES + tuple(f"{name}_dot" for name in DOF_NAMES)
#: At most this many Maxwell elements of one kind on one bogie (two longitudinal positions, +-a).
MAX_SERIES_PER_BOGIE = 2


def series_damper_name(parameter: str, bogie: str, index: int | None = None) -> str:
    """``yaw_damper_b1`` (or ``..._2``, the ``index``-th of its kind on the bogie when there are more):
    ``parameter`` a damper that can be a Maxwell element (:data:`SERIES_DAMPER_KINDS`), ``bogie`` one of
    :data:`BOGIES`."""
    if not isinstance(parameter, str) or parameter not in SERIES_DAMPER_KINDS:
        raise ValidationError(f"a series damper is one of {', '.join(map(repr, SERIES_DAMPER_KINDS))}, got "
                              f"{shown(parameter)}")
    if not isinstance(bogie, str) or bogie not in BOGIES:
        raise ValidationError(f"bogie must be one of {', '.join(map(repr, BOGIES))}, got {shown(bogie)}")
    if index is not None:
        as_integer("series damper index", index, minimum=1)
    return f"{SERIES_DAMPER_KINDS[parameter]}_{bogie}" + ("" if index is None else f"_{index}")


#: Every name a Maxwell element's stroke state can have (:attr:`SeriesDamper.state_name`).
SERIES_STATE_NAMES: tuple[str, ...] = tuple(
    f"{series_damper_name(parameter, bogie, index)}_stroke" for parameter in SERIES_DAMPER_KINDS
    for bogie in BOGIES for index in (None, *range(1, MAX_SERIES_PER_BOGIE + 1)))
#: Two gradients are parallel when their difference (or sum) is below this fraction of their size:
#: the gradients are sums of lever arms of order 1 m computed in a few operations, so equal ones agree
#: to rounding (1e-16) and different ones differ by a lever arm.
PARALLEL_TOLERANCE = 1e-12


@dataclass(frozen=True)
class SeriesDamper:
    """``count`` identical Maxwell elements (damper ``damping`` in series with bush ``series_stiffness``,
    each per damper) that move as one, with elongation ``gradient . q`` of the first (see the module
    docstring). ``blowoff_force`` and ``blowoff_damping`` give the second stage of a two-stage damper
    (the nonlinear car; ``None``: single stage); the linear model uses the first stage."""

    name: str
    gradient: np.ndarray
    count: int
    damping: float
    series_stiffness: float
    blowoff_force: float | None
    blowoff_damping: float | None
    members: tuple[str, ...]

    @property
    def rate(self) -> float:
        """``k / c`` of one damper, 1/s: the inverse of the element's relaxation time."""
        return self.series_stiffness / self.damping

    @property
    def state_name(self) -> str:
        """Name of the element's state: the stroke of its first damper, m."""
        return f"{self.name}_stroke"


def series_dampers(vehicle: VehicleParameters) -> tuple[SeriesDamper, ...]:
    """The Maxwell elements of ``vehicle``, lumped where they move as one (module docstring), in a fixed
    order: the groups in the order of :func:`suspension_elements`, the front bogie's first."""
    bodies = vehicle_bodies(vehicle)
    groups: list[dict[str, Any]] = []
    for element in _elements(vehicle):
        if element.series_parameter is None or getattr(vehicle, element.series_parameter) is None:
            continue
        if element.coefficient == 0.0:  # no damper: no force, nothing in series with it
            continue
        gradient = element._gradient(bodies)
        size = np.linalg.norm(gradient)
        for group in groups:
            if group["parameter"] != element.parameter:
                continue
            reference = group["gradient"]
            if min(np.linalg.norm(gradient - reference), np.linalg.norm(gradient + reference)) <= (
                    PARALLEL_TOLERANCE * size):
                group["members"].append(element.name)
                break
        else:
            bogie = element.name.split()[1]
            groups.append({"parameter": element.parameter, "gradient": gradient, "members": [element.name],
                           "bogie": bogie})
    per_bogie: dict[tuple[str, str], int] = {}
    dampers = []
    for group in groups:
        key = (group["parameter"], group["bogie"])
        per_bogie[key] = per_bogie.get(key, 0) + 1
        parameter = group["parameter"]
        force_name, blowoff_name = BLOWOFF_PARAMETERS[parameter]
        series_name = SERIES_PARAMETERS[parameter]
        several = sum(1 for g in groups if (g["parameter"], g["bogie"]) == key) > 1
        name = series_damper_name(parameter, group["bogie"], per_bogie[key] if several else None)
        gradient = group["gradient"].copy()
        gradient.setflags(write=False)
        dampers.append(SeriesDamper(name, gradient, len(group["members"]), getattr(vehicle, parameter),
                                    getattr(vehicle, series_name), getattr(vehicle, force_name),
                                    getattr(vehicle, blowoff_name), tuple(group["members"])))
    return tuple(dampers)


@dataclass(frozen=True)
class LateralModel:
    """Second-order matrices of the 17-DOF model, independent of speed except through ``1 / v``.

    ``M q_dd + (damping_suspension + damping_creep_per_speed / v) q_d
    + (stiffness_suspension + stiffness_wheel_rail + stiffness_gravity) q
    = actuator_force_input u + disturbance_force_input d + track_input y_t``.

    ``stiffness_wheel_rail`` holds the creep coupling and the gravitational stiffness F_u
    (forces relative to the track); ``stiffness_gravity`` the paper's gravitational roll terms.
    With Maxwell elements (``series``) the right-hand side also has ``- G F_series`` (module
    docstring, :attr:`series_gradients`).

    The matrices are in the order of :data:`DOF_NAMES`, in SI units: rows and columns of the
    lateral displacements in m and N, of the yaw and roll angles in rad and N m.

    Parameters
    ----------
    mass : numpy.ndarray of shape (17, 17)
        The diagonal mass matrix ``M``: masses, kg, and inertias, kg m^2.
    stiffness_suspension : numpy.ndarray of shape (17, 17)
        The suspension stiffness ``K_s`` (symmetric; N/m, N/rad, N m/m, N m/rad).
    damping_suspension : numpy.ndarray of shape (17, 17)
        The suspension damping ``C_s`` of the rigidly attached dampers (symmetric; N s/m and the
        corresponding angular units).
    stiffness_wheel_rail : numpy.ndarray of shape (17, 17)
        The creep coupling and gravitational stiffness ``K_wr`` (not symmetric; N/m, N/rad, N m/m).
    damping_creep_per_speed : numpy.ndarray of shape (17, 17)
        ``C_v``: the creep damping times the speed (N, N m; divided by the speed in m/s it is a
        damping in N s/m, N m s/rad).
    stiffness_gravity : numpy.ndarray of shape (17, 17)
        The paper's gravitational roll terms ``K_g`` (N m/m, N m/rad).
    actuator_force_input : numpy.ndarray of shape (17, 4)
        ``E_u``: the generalised forces of the four actuator forces, one per wheelset
        (dimensionless: N per N).
    disturbance_force_input : numpy.ndarray of shape (17, 4)
        ``E_d``: the generalised forces of the four disturbance forces, at the actuators
        (dimensionless: N per N).
    track_input : numpy.ndarray of shape (17, 4)
        ``E_t``: the generalised forces of the track's lateral alignment under each wheelset
        (N/m on the lateral rows, N m/m on the yaw rows).
    series : tuple of SeriesDamper, optional
        The Maxwell elements, each with one state; ``()`` (default) is the paper's 34-state model.
    """

    mass: np.ndarray
    stiffness_suspension: np.ndarray
    damping_suspension: np.ndarray
    stiffness_wheel_rail: np.ndarray
    damping_creep_per_speed: np.ndarray
    stiffness_gravity: np.ndarray
    actuator_force_input: np.ndarray
    disturbance_force_input: np.ndarray
    track_input: np.ndarray
    #: the Maxwell elements, each with one state (none: the paper's model)
    series: tuple[SeriesDamper, ...] = ()

    @property
    def n_series(self) -> int:
        """Number of Maxwell-element states (dimensionless count; 0 for the paper's model)."""
        return len(self.series)

    @property
    def state_names(self) -> tuple[str, ...]:
        """The car's states: ``[q; q_dot]`` (:data:`MECHANICAL_STATE_NAMES`) and the strokes of its
        Maxwell elements."""
        return MECHANICAL_STATE_NAMES + tuple(damper.state_name for damper in self.series)

    @property
    def series_gradients(self) -> np.ndarray:
        """``G`` (17 x n_series): the elongation gradient of each Maxwell element's first damper
        (dimensionless for the displacements, m/rad for the angles)."""
        if not self.series:
            return np.zeros((N_DOF, 0))
        return np.column_stack([d.gradient for d in self.series])

    @property
    def series_stiffness(self) -> np.ndarray:
        """The series stiffness of each element, all its dampers together (``count k``), N/m."""
        return np.array([d.count * d.series_stiffness for d in self.series])

    @property
    def series_rates(self) -> np.ndarray:
        """``k / c`` of each element, 1/s."""
        return np.array([d.rate for d in self.series])

    def damping(self, speed_m_s: float) -> np.ndarray:
        """Total damping matrix at ``speed_m_s``: suspension plus creep, ``C_s + C_v / v``.

        Parameters
        ----------
        speed_m_s : float
            The vehicle speed ``v``, m/s; finite and positive.

        Returns
        -------
        numpy.ndarray of shape (17, 17)
            The damping matrix (N s/m, N s/rad, N m s/m, N m s/rad), in the order of :data:`DOF_NAMES`.

        Raises
        ------
        SpeedError
            If ``speed_m_s`` is not a finite positive number.
        """
        return self.damping_suspension + self.damping_creep_per_speed / as_speed(speed_m_s)

    def stiffness(self) -> np.ndarray:
        """Total stiffness matrix: suspension, wheel-rail and gravity roll terms (not symmetric).

        Returns
        -------
        numpy.ndarray of shape (17, 17)
            ``K_s + K_wr + K_g`` (N/m, N/rad, N m/m, N m/rad), in the order of :data:`DOF_NAMES`.
        """
        return self.stiffness_suspension + self.stiffness_wheel_rail + self.stiffness_gravity


def mass_matrix(vehicle: VehicleParameters) -> np.ndarray:
    """Diagonal mass matrix in the order of :data:`DOF_NAMES`."""
    p = check_vehicle(vehicle)
    diagonal = {"y_c": p.M_c, "alpha_c": p.J_zc, "theta_c": p.J_xc}
    for bogie in BOGIES:
        diagonal.update({f"y_{bogie}": p.M_b, f"alpha_{bogie}": p.J_zb, f"theta_{bogie}": p.J_xb})
    for w in WHEELSETS:
        diagonal.update({f"y_{w}": p.M_a, f"alpha_{w}": p.J_s})
    return np.diag([diagonal[name] for name in DOF_NAMES])


#: The vehicle parameters that place the suspension elements (the rest are coefficients).
GEOMETRY_PARAMETERS = ("L", "l", "a", "d_1", "d_2", "d_3", "d_4", "d_5", "yaw_damper_arm", "h_1", "h_2", "h_3",
                       "h_4", "h_5")
#: Coefficients of the springs, and of every element.
SPRING_PARAMETERS = ("K_x", "K_y", "K_z", "K_bx", "K_by", "K_bz")
SUSPENSION_COEFFICIENTS = (*SPRING_PARAMETERS, "C_x", "C_y", "C_z", "C_bx", "C_by", "C_bz")


@functools.lru_cache(maxsize=256)
def _suspension_basis(geometry: tuple[float, ...]) -> dict[str, np.ndarray]:
    """``sum g g^T`` over the elements of each coefficient, for one geometry: the suspension matrices
    are linear in the coefficients, so a sweep over stiffness and damping reuses the geometry's."""
    # The elements read only the geometry and (here unused) the coefficients: a stand-in is enough.
    probe: Any = SimpleNamespace(**dict(zip(GEOMETRY_PARAMETERS, geometry, strict=True)),
                                 **{name: 1.0 for name in SUSPENSION_COEFFICIENTS},
                                 K_bx_series=None, K_by_series=None)
    bodies = _bodies(probe)
    basis: dict[str, np.ndarray] = {}
    for element in _elements(probe):
        gradient = element._gradient(bodies)
        basis.setdefault(element.parameter, np.zeros((N_DOF, N_DOF)))
        basis[element.parameter] += np.outer(gradient, gradient)
    for matrix in basis.values():
        matrix.setflags(write=False)
    return basis


#: The series stiffness of each damper coefficient that can be a Maxwell element.
SERIES_PARAMETERS: dict[str, str] = {"C_bx": "K_bx_series", "C_by": "K_by_series"}


def suspension_matrices(vehicle: VehicleParameters) -> tuple[np.ndarray, np.ndarray]:
    """Suspension stiffness and damping matrices, each a sum of ``k g g^T`` over the elements
    (grouped by coefficient: ``sum_k k sum_(elements of k) g g^T``), without the dampers that are
    Maxwell elements (:func:`series_dampers`: they have states of their own)."""
    check_vehicle(vehicle)
    basis = _suspension_basis(tuple(getattr(vehicle, name) for name in GEOMETRY_PARAMETERS))
    stiffness = np.zeros((N_DOF, N_DOF))
    damping = np.zeros((N_DOF, N_DOF))
    for parameter, matrix in basis.items():
        if parameter in SERIES_PARAMETERS and getattr(vehicle, SERIES_PARAMETERS[parameter]) is not None:
            continue
        target = stiffness if parameter in SPRING_PARAMETERS else damping
        target += getattr(vehicle, parameter) * matrix
    return stiffness, damping


def assemble_lateral_model(vehicle: VehicleParameters) -> LateralModel:
    """All matrices of the 17-DOF model for one vehicle (see the module docstring).

    Parameters
    ----------
    vehicle : VehicleParameters
        The vehicle (Table 2 of the paper, SI units).

    Returns
    -------
    LateralModel
        The mass, suspension, wheel-rail and gravity matrices, the input matrices and the
        Maxwell elements of ``vehicle``.

    Raises
    ------
    ParameterError
        If ``vehicle`` is not a :class:`~railcar.vehicle.VehicleParameters`.
    """
    p = check_vehicle(vehicle)
    stiffness_suspension, damping_suspension = suspension_matrices(p)
    stiffness_wheel_rail = np.zeros((N_DOF, N_DOF))
    damping_creep_per_speed = np.zeros((N_DOF, N_DOF))
    stiffness_gravity = np.zeros((N_DOF, N_DOF))
    actuator = np.zeros((N_DOF, len(WHEELSETS)))
    track = np.zeros((N_DOF, len(WHEELSETS)))
    yaw_creep_stiffness = 2.0 * p.f_11 * p.s * p.gamma / p.r
    for column, w in enumerate(WHEELSETS):
        y, alpha = DOF_INDEX[f"y_{w}"], DOF_INDEX[f"alpha_{w}"]
        damping_creep_per_speed[y, y] = 2.0 * p.f_22
        stiffness_wheel_rail[y, alpha] = -2.0 * p.f_22
        damping_creep_per_speed[alpha, alpha] = 2.0 * p.f_11 * p.s**2
        stiffness_wheel_rail[alpha, y] = yaw_creep_stiffness
        stiffness_wheel_rail[y, y] = p.F_u
        actuator[y, column] = 1.0
        track[y, column] = p.F_u
        track[alpha, column] = yaw_creep_stiffness

    car_weight_per_bogie = p.M_c * p.g / 2.0
    bogie_weight_per_wheelset = p.M_b * p.g / 2.0
    theta_c, y_c = DOF_INDEX["theta_c"], DOF_INDEX["y_c"]
    stiffness_gravity[theta_c, y_c] += 2.0 * car_weight_per_bogie
    alpha_c = DOF_INDEX["alpha_c"]
    bodies = vehicle_bodies(p)
    for bogie in BOGIES:
        theta_b, y_b = DOF_INDEX[f"theta_{bogie}"], DOF_INDEX[f"y_{bogie}"]
        stiffness_gravity[theta_c, y_b] -= car_weight_per_bogie
        # The car's lateral displacement above the bogie centre is y_c + x_bogie alpha_c (the print
        # has y_c alone, which would make a rigid yaw of the whole vehicle roll the bogies).
        stiffness_gravity[theta_b, y_c] += car_weight_per_bogie
        stiffness_gravity[theta_b, alpha_c] += car_weight_per_bogie * bodies[bogie].x_position
        stiffness_gravity[theta_b, y_b] += -car_weight_per_bogie + 2.0 * bogie_weight_per_wheelset
        for w in BOGIE_WHEELSETS[bogie]:
            stiffness_gravity[theta_b, DOF_INDEX[f"y_{w}"]] -= bogie_weight_per_wheelset

    return LateralModel(
        mass=mass_matrix(p),
        stiffness_suspension=stiffness_suspension,
        damping_suspension=damping_suspension,
        stiffness_wheel_rail=stiffness_wheel_rail,
        damping_creep_per_speed=damping_creep_per_speed,
        stiffness_gravity=stiffness_gravity,
        actuator_force_input=actuator,
        disturbance_force_input=actuator.copy(),
        track_input=track,
        series=series_dampers(p),
    )


def actuator_force_distribution(vehicle: VehicleParameters, reaction_on_bogie: bool = False) -> np.ndarray:
    """Generalised forces (17 x 4) of the four actuator forces ``f_i``: ``+f_i`` laterally on wheelset i,
    and with ``reaction_on_bogie`` also ``-f_i`` on its bogie frame at the axle box (the wheelset's
    longitudinal position, axle height ``h_5`` below the bogie CG), so that it yaws and rolls the frame."""
    bodies = vehicle_bodies(vehicle)
    if not isinstance(reaction_on_bogie, bool | np.bool_):
        raise ValidationError(f"reaction_on_bogie must be True or False, got {shown(reaction_on_bogie)}")
    distribution = np.zeros((N_DOF, len(WHEELSETS)))
    for column, w in enumerate(WHEELSETS):
        distribution[DOF_INDEX[f"y_{w}"], column] = 1.0
        if reaction_on_bogie:
            bogie = next(b for b, pair in BOGIE_WHEELSETS.items() if w in pair)
            x_local = bodies[w].x_position - bodies[bogie].x_position
            distribution[:, column] -= _point_gradient(bodies[bogie], (x_local, 0.0, -vehicle.h_5), "y")
    return distribution
