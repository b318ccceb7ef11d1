"""A controller that is its state-space realisation (LQG, H-infinity, skyhook): what they share."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ValidationError
from ..lti import NamedSystem, Plant, StateSpaceRealization
from ..units import as_instance, shown
from .base import check_plant, controller_header, direct_closed_loop

__all__ = ["RealisedController"]


@dataclass(frozen=True)
class RealisedController:
    """``x_c_dot = A x_c + B y``, ``u = C x_c + D y``, designed for ``plant`` by the method ``name``.

    ``design`` holds the design's data (weights, checks) for :meth:`to_dict`, ``matrices`` its
    gains (for checking, not for JSON); ``anti_windup`` (states x commands, or ``None``) how its state
    follows the force limit (:class:`~railcar.controllers.sampled.DigitalController`).

    Parameters
    ----------
    name : str
        The design method (``"lqg"``, ``"hinf"``, ``"skyhook"``, ...).
    plant : Plant
        The plant the controller was designed for, SI units.
    realization : StateSpaceRealization
        The controller's continuous realisation: input the measured outputs y (in the order of
        ``plant.output_names``, their SI units), output the actuator forces u (N); ``A`` in 1/s.
    design : dict, optional
        The design's plain data (weights, checks, search), merged into :meth:`to_dict`; default empty.
    matrices : dict of str to numpy.ndarray, optional
        The design's gains by name (for checking, not for JSON); default empty.
    anti_windup : numpy.ndarray of shape (order, n_commands) or None, optional
        The gain ``B_aw`` by which the controller's state follows the difference between the limited
        and the asked force in a digital implementation (state units per N); ``None`` (the default)
        for none.

    Raises
    ------
    ValidationError
        When ``name`` is not a string, ``plant`` not a plant, ``realization`` not a
        :class:`~railcar.lti.StateSpaceRealization`, or ``anti_windup`` not of shape (controller
        states, commands).
    """

    name: str
    plant: Plant = field(repr=False)
    realization: StateSpaceRealization = field(repr=False)
    design: dict[str, Any] = field(default_factory=dict, repr=False)
    matrices: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    anti_windup: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ValidationError(f"a controller's name is a string, got {shown(self.name)}")
        check_plant(self.plant)
        as_instance("realization", self.realization, StateSpaceRealization, "a StateSpaceRealization")
        if self.anti_windup is not None and np.shape(self.anti_windup) != (self.realization.order,
                                                                           self.realization.n_outputs):
            raise ValidationError(f"the anti-windup gain must be (controller states, commands) = "
                                  f"({self.realization.order}, {self.realization.n_outputs}), got "
                                  f"{np.shape(self.anti_windup)}")

    @property
    def sensor_layout(self) -> str:
        """The design plant's sensor layout name (``plant.layout``)."""
        return self.plant.layout

    def frequency_response(self, s: complex) -> np.ndarray:
        """``K(s)``, from y to u, from the realisation.

        Parameters
        ----------
        s : complex
            The Laplace variable, rad/s (``1j * omega`` on the imaginary axis).

        Returns
        -------
        numpy.ndarray of shape (n_actuators, n_sensors)
            ``C (s I - A)^-1 B + D``, complex: N per unit of each measured output.
        """
        return self.realization.frequency_response(s)

    def closed_loop(self, plant: Plant | None = None) -> NamedSystem:
        """The direct interconnection: the gains are moderate, so nothing is lost to rounding.

        Parameters
        ----------
        plant : Plant or None, optional
            The plant to close the loop on, with the same measured outputs and inputs as the design
            plant; ``None`` (the default) for the design plant.

        Returns
        -------
        NamedSystem
            The loop of :func:`~railcar.controllers.direct_closed_loop`, with the sensor-noise inputs
            ``noise_<sensor>``.

        Raises
        ------
        InterconnectionError
            When ``plant`` is not a plant or does not measure and actuate the design plant's signals.
        """
        return direct_closed_loop(self, plant)

    def to_dict(self) -> dict[str, Any]:
        return controller_header(self) | self.design
