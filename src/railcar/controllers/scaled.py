"""A controller with its output scaled, ``u = g K(s) y``: the one-parameter family in which any two
controllers can be compared at the same control force (``railcar ride``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..lti import NamedSystem, Plant, StateSpaceRealization
from ..units import as_finite
from .base import Controller, check_controller, check_plant_fits, direct_closed_loop
from .sliding_manifold import SlidingManifoldController
from .sliding_manifold.loop import equivalent_closed_loop

__all__ = ["ScaledController"]


@dataclass(frozen=True)
class ScaledController:
    """``u = output_gain * K(s) y`` of the controller ``base``.

    Its closed loop is the base's kind: the eps-robust loop with the numerator ``g N(s)`` for a
    sliding-manifold design (exact, as for the design itself), the direct interconnection otherwise.

    Parameters
    ----------
    base : Controller
        The controller whose output is scaled (any designer's ``design(plant)``).
    output_gain : float
        The factor ``g`` on the control force, dimensionless (1 is ``base`` itself, 0 the passive
        vehicle, negative reverses the force).

    Raises
    ------
    ValidationError
        When ``base`` is not a controller or ``output_gain`` is not a finite number.
    """

    base: Controller = field(repr=False)
    output_gain: float

    def __post_init__(self) -> None:
        check_controller(self.base)
        object.__setattr__(self, "output_gain", as_finite("output gain", self.output_gain))

    @property
    def name(self) -> str:
        """The base's design method name (``base.name``)."""
        return self.base.name

    @property
    def plant(self) -> Plant:
        """The base's design plant (``base.plant``)."""
        return self.base.plant

    @property
    def sensor_layout(self) -> str:
        """The base's sensor layout name (``base.sensor_layout``)."""
        return self.base.sensor_layout

    @property
    def realization(self) -> StateSpaceRealization:
        """The base's realisation with ``C`` and ``D`` multiplied by ``output_gain`` (output u in N)."""
        r = self.base.realization
        return StateSpaceRealization(r.A, r.B, self.output_gain * r.C, self.output_gain * r.D,
                                     f"{r.method}, output scaled by {self.output_gain:.6g}")

    def frequency_response(self, s: complex) -> np.ndarray:
        """``g K(s)``, from y to u.

        Parameters
        ----------
        s : complex
            The Laplace variable, rad/s (``1j * omega`` on the imaginary axis).

        Returns
        -------
        numpy.ndarray of shape (n_actuators, n_sensors)
            ``output_gain`` times the base's ``frequency_response(s)``, complex, N per unit of each
            measured output.
        """
        return self.output_gain * self.base.frequency_response(s)

    def closed_loop(self, plant: Plant | None = None) -> NamedSystem:
        """The loop of ``plant`` with ``g K(s)``, of the base's kind.

        Parameters
        ----------
        plant : Plant or None, optional
            The plant to close the loop on, with the same measured outputs and inputs as the design
            plant; ``None`` (the default) for the design plant.

        Returns
        -------
        NamedSystem
            For a :class:`~railcar.controllers.SlidingManifoldController` base the eps-robust loop
            (:func:`railcar.controllers.sliding_manifold.equivalent_closed_loop`) of ``D(s)`` and ``g N(s)``
            at the base's eps; otherwise the direct interconnection
            (:func:`~railcar.controllers.direct_closed_loop`).

        Raises
        ------
        InterconnectionError
            When ``plant`` is not a plant or does not measure and actuate the design plant's signals.
        """
        if isinstance(self.base, SlidingManifoldController):
            plant = self.plant if plant is None else check_plant_fits(self, plant)
            return equivalent_closed_loop(plant.system, self.base.D, self.output_gain * self.base.N, self.base.eps)
        return direct_closed_loop(self, plant)

    def to_dict(self) -> dict[str, Any]:
        return self.base.to_dict() | {"output_gain": self.output_gain}
