"""The seam every controller goes through: the :class:`Designer` and :class:`Controller`
protocols, and what all controllers share.

A designer holds the settings of a design method (in its constructor and nowhere else) and
turns a plant into a controller; a controller is a linear output feedback from the measured
outputs y to the actuator forces u, with a continuous realisation, a closed loop with any plant
of the same signals, and a plain-data description. The experiment, the report, the export and
the command line use nothing else, so a new controller is one module.
"""

from __future__ import annotations

import inspect
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..errors import InterconnectionError, ValidationError
from ..lti import NamedSystem, Plant, StateSpaceRealization, feedback
from ..units import shown

__all__ = [
    "MIN_DECAY_RATE_PER_S",
    "Controller",
    "Designer",
    "check_controller",
    "check_plant",
    "check_plant_fits",
    "controller_header",
    "direct_closed_loop",
]

#: The slowest decay a closed loop may have and be called stable, 1/s: an e-fold decay within 10 s.
#: A loop that needs longer keeps a disturbance over kilometres of track at speed, and is one
#: parameter change away from instability (a spectral radius of 0.999999 at 1 kHz decays in 1000 s).
MIN_DECAY_RATE_PER_S = 0.1

#: What :func:`check_plant` and :func:`check_controller` look for (without computing any property).
PLANT_MEMBERS = ("A", "B", "C", "B_disturbance", "input_names", "output_names", "system")
CONTROLLER_MEMBERS = ("name", "plant", "realization", "frequency_response", "closed_loop")


def _has_members(value: object, names: tuple[str, ...]) -> bool:
    missing = object()
    return all(inspect.getattr_static(value, name, missing) is not missing for name in names)


def check_plant(plant: object, error: type[ValidationError] = ValidationError) -> Plant:
    """``plant``, or ``error`` unless it is a plant (a :class:`~railcar.dynamics.RailcarPlant`, a
    :class:`~railcar.lti.LinearPlant` or anything else with the :class:`~railcar.lti.Plant` members)."""
    if not _has_members(plant, PLANT_MEMBERS):
        raise error(f"plant must be a RailcarPlant (railcar.build_plant(vehicle, speed_m_s)) or a LinearPlant, "
                    f"got {shown(plant)}")
    return plant  # type: ignore[return-value]


def check_controller(controller: object, error: type[ValidationError] = ValidationError) -> Controller:
    """``controller``, or ``error`` unless it is a controller (what a designer's ``design(plant)``
    returns: it has the :class:`Controller` members)."""
    if not _has_members(controller, CONTROLLER_MEMBERS):
        raise error(f"controller must be a controller (what a designer's design(plant) returns, such as "
                    f"railcar.SlidingManifoldDesigner().design(plant)), got {shown(controller)}")
    return controller  # type: ignore[return-value]


@runtime_checkable
class Controller(Protocol):
    """A linear output feedback ``u = K(s) y`` designed for one plant.

    ``name`` is the design method (``passive``, ``sliding-manifold``, ...); ``plant`` the plant it
    was designed for; ``realization`` its continuous state-space form, input the measured outputs
    y (in the order of ``plant.output_names``), output the actuator forces u. ``closed_loop(plant)``
    is the loop with ``plant`` (default the design plant) as a
    :class:`~railcar.lti.NamedSystem` with at least the input group ``disturbance`` and the output
    groups ``measured``, ``control`` and the plant's others; ``frequency_response(s)`` is ``K(s)``;
    ``to_dict()`` is plain data for JSON.
    """

    name: str

    @property
    def plant(self) -> Plant:
        """The plant the controller was designed for."""
        ...

    @property
    def sensor_layout(self) -> str:
        """The name of the sensor layout it measures (the design plant's)."""
        ...

    @property
    def realization(self) -> StateSpaceRealization:
        """Its continuous state-space form: input y (SI units of the sensors), output u (N)."""
        ...

    def closed_loop(self, plant: Plant | None = None) -> NamedSystem:
        """The loop with ``plant``.

        Parameters
        ----------
        plant : Plant or None, optional
            A plant with the design plant's measured outputs and inputs; ``None`` (the default) for
            the design plant.

        Returns
        -------
        NamedSystem
            The closed loop, with at least the input group ``disturbance`` and the output groups
            ``measured``, ``control`` and the plant's others.
        """
        ...

    def frequency_response(self, s: complex) -> np.ndarray:
        """``K(s)``, from y to u, evaluated as accurately as the controller allows.

        Parameters
        ----------
        s : complex
            The Laplace variable, rad/s (``1j * omega`` on the imaginary axis).

        Returns
        -------
        numpy.ndarray of shape (n_actuators, n_sensors)
            ``K(s)``, complex: N per unit of each measured output.
        """
        ...

    def to_dict(self) -> dict[str, Any]: ...


@runtime_checkable
class Designer(Protocol):
    """A design method: its settings, and ``design(plant) -> Controller``."""

    name: str

    def design(self, plant: Plant) -> Controller:
        """The controller this method designs for ``plant``.

        Parameters
        ----------
        plant : Plant
            The plant, SI units.

        Returns
        -------
        Controller
            The designed controller.
        """
        ...


def check_plant_fits(controller: Controller, plant: Plant) -> Plant:
    """``plant``, or :class:`~railcar.errors.InterconnectionError` unless it measures and actuates
    the same signals as the plant the controller was designed for.

    Parameters
    ----------
    controller : Controller
        The controller (what a designer's ``design(plant)`` returns).
    plant : Plant
        The plant to check.

    Returns
    -------
    Plant
        ``plant`` itself.

    Raises
    ------
    InterconnectionError
        When ``controller`` is not a controller, ``plant`` not a plant, or the plant's measured
        outputs or inputs (names, in order) differ from the design plant's.
    """
    check_controller(controller, InterconnectionError)
    check_plant(plant, InterconnectionError)
    design = controller.plant
    if tuple(plant.output_names) != tuple(design.output_names) or tuple(plant.input_names) != tuple(
            design.input_names):
        raise InterconnectionError(
            f"the {controller.name} controller was designed for sensors {list(design.output_names)} and inputs "
            f"{list(design.input_names)}; this plant has {list(plant.output_names)} and {list(plant.input_names)}")
    return plant


def direct_closed_loop(controller: Controller, plant: Plant | None = None) -> NamedSystem:
    """The direct interconnection (:func:`railcar.lti.feedback`) of ``plant`` (default the design
    plant) with the controller's realisation; its sensor-noise inputs are ``noise_<sensor>``.

    Parameters
    ----------
    controller : Controller
        The controller; its ``realization`` is closed around the plant.
    plant : Plant or None, optional
        A plant with the design plant's measured outputs and inputs; ``None`` (the default) for the
        design plant.

    Returns
    -------
    NamedSystem
        The closed loop named ``<method>_closed_loop``: state ``[x; x_c]``, the plant's input groups
        other than ``control`` plus the group ``sensor_noise`` (one input per sensor, in its unit), the
        plant's output groups plus ``control`` (the actuator forces, N).

    Raises
    ------
    InterconnectionError
        When ``controller`` is not a controller, or ``plant`` is not a plant or does not fit (see
        :func:`check_plant_fits`).
    """
    check_controller(controller, InterconnectionError)
    plant = controller.plant if plant is None else check_plant_fits(controller, plant)
    return feedback(plant.system, controller.realization,
                    noise_names=tuple(f"noise_{name}" for name in plant.output_names),
                    name=f"{controller.name}_closed_loop")


def controller_header(controller: Controller) -> dict[str, Any]:
    """The part of ``to_dict()`` every controller shares: method, design point, signals, order.

    Parameters
    ----------
    controller : Controller
        The controller.

    Returns
    -------
    dict
        ``controller`` (the method name), ``vehicle`` (the design plant's vehicle name, or ``None``),
        ``speed_m_s`` (its design speed, m/s, or ``None``), ``sensor_layout``, ``measured_outputs``
        and ``control_inputs`` (lists of names), and ``controller_order`` (the realisation's number of
        states).

    Raises
    ------
    ValidationError
        When ``controller`` is not a controller.
    """
    check_controller(controller)
    plant = controller.plant
    vehicle = getattr(plant, "vehicle", None)
    speed = getattr(plant, "speed_m_s", None)
    return {
        "controller": controller.name,
        "vehicle": vehicle.name if vehicle is not None else None,
        "speed_m_s": speed,
        "sensor_layout": controller.sensor_layout,
        "measured_outputs": list(plant.output_names),
        "control_inputs": list(plant.input_names),
        "controller_order": controller.realization.order,
    }
