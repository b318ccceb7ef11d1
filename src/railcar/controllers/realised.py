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
    """``x_c_dot = A x_c + B y``, ``u = C x_c + D y``, designed for ``plant`` by the method ``name``;
    ``design`` holds the design's data (weights, checks) for :meth:`to_dict`, ``matrices`` its
    gains (for checking, not for JSON); ``anti_windup`` (states x commands, or ``None``) how its state
    follows the force limit (:class:`~railcar.controllers.sampled.DigitalController`)."""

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
        return self.plant.layout

    def frequency_response(self, s: complex) -> np.ndarray:
        return self.realization.frequency_response(s)

    def closed_loop(self, plant: Plant | None = None) -> NamedSystem:
        """The direct interconnection: the gains are moderate, so nothing is lost to rounding."""
        return direct_closed_loop(self, plant)

    def to_dict(self) -> dict[str, Any]:
        return controller_header(self) | self.design
