"""The passive vehicle as a controller: ``u = 0``, no states. With it the open loop goes through
the same experiment, report, export and command line as every designed controller."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, ClassVar

import numpy as np

from ..lti import NamedSystem, Plant, StateSpaceRealization, static_gain
from .base import check_plant, controller_header, direct_closed_loop

__all__ = ["PassiveController", "PassiveDesigner"]


@dataclass(frozen=True)
class PassiveController:
    """No control: the realisation is a zero static gain from y to u.

    Parameters
    ----------
    plant : Plant
        The plant (a :class:`~railcar.dynamics.RailcarPlant`, a :class:`~railcar.lti.LinearPlant` or
        anything with the :class:`~railcar.lti.Plant` members), SI units.

    Raises
    ------
    ValidationError
        When ``plant`` is not a plant.
    """

    name: ClassVar[str] = "passive"

    plant: Plant = field(repr=False)

    def __post_init__(self) -> None:
        check_plant(self.plant)

    @property
    def sensor_layout(self) -> str:
        """The plant's sensor layout name (``plant.layout``)."""
        return self.plant.layout

    @cached_property
    def realization(self) -> StateSpaceRealization:
        """The zero static gain from the measured outputs y to the actuator forces u (N), no states."""
        return static_gain(np.zeros((len(self.plant.input_names), len(self.plant.output_names))), "no control, u = 0")

    def frequency_response(self, s: complex) -> np.ndarray:
        """``K(s)``, from y to u: zero at every ``s``.

        Parameters
        ----------
        s : complex
            The Laplace variable, rad/s (``1j * omega`` on the imaginary axis).

        Returns
        -------
        numpy.ndarray of shape (n_actuators, n_sensors)
            Zeros, complex: one row per actuator force, one column per measured output.
        """
        return self.realization.frequency_response(s)

    def closed_loop(self, plant: Plant | None = None) -> NamedSystem:
        """The plant itself (A unchanged), with the output group ``control`` identically zero.

        Parameters
        ----------
        plant : Plant or None, optional
            The plant to close the loop on, with the same measured outputs and inputs as the design
            plant; ``None`` (the default) for the design plant.

        Returns
        -------
        NamedSystem
            The direct interconnection (:func:`~railcar.controllers.direct_closed_loop`), with the
            sensor-noise inputs ``noise_<sensor>``.

        Raises
        ------
        InterconnectionError
            When ``plant`` is not a plant or does not measure and actuate the design plant's signals.
        """
        return direct_closed_loop(self, plant)

    def to_dict(self) -> dict[str, Any]:
        return controller_header(self) | {"description": "the passive vehicle: no actuator force, u = 0"}


@dataclass(frozen=True)
class PassiveDesigner:
    """Designs :class:`PassiveController` for any plant (there is nothing to tune)."""

    name: ClassVar[str] = "passive"

    def design(self, plant: Plant) -> PassiveController:
        """The passive controller of ``plant``.

        Parameters
        ----------
        plant : Plant
            The plant, SI units.

        Returns
        -------
        PassiveController
            ``u = 0`` on ``plant``.

        Raises
        ------
        ValidationError
            When ``plant`` is not a plant.
        """
        return PassiveController(check_plant(plant))
