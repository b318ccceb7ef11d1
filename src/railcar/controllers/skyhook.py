"""A decentralised skyhook-like damper: each actuator pushes against the absolute lateral velocity
of the point it acts on, ``u_i = -c v_i``.

The velocity comes from the measured outputs: directly when the layout measures the four wheelset
velocities (``y_i_dot``); from the wheelset displacements (layout ``wheelset``) through a
band-limited differentiator ``s w_f / (s + w_f)``; from the bogie frame's lateral displacement and
yaw (layout ``bogie``) as the frame's velocity above each wheelset, ``y_b + x_i alpha_b`` (the
frame taken rigid) through the same differentiator. Other layouts raise
:class:`~railcar.errors.DesignError`. The default damping is ten times the Manchester vehicle's
primary lateral damping of a wheelset (two 2 kN s/m axle-box dampers): 40 kN s/m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import DesignError
from ..lti import Plant, StateSpaceRealization
from ..units import as_positive
from .base import check_plant
from .realised import RealisedController

__all__ = ["SkyhookDesigner"]

DEFAULT_SKYHOOK_DAMPING = 40.0e3
#: Corner of the band-limited differentiator, Hz: above the car's modes and hunting (up to about
#: 10 Hz), below the Nyquist frequency of a 1 kHz implementation.
DEFAULT_DIFFERENTIATOR_HZ = 50.0
WHEELSETS = ("1", "2", "3", "4")


def _kinematics(plant: Plant) -> tuple[np.ndarray, bool]:
    """``T`` with the actuator points' lateral displacements (or velocities) ``= T y``, and whether
    ``y`` are already velocities."""
    names = list(plant.output_names)
    velocities = [f"y_{w}_dot" for w in WHEELSETS]
    displacements = [f"y_{w}" for w in WHEELSETS]
    for wanted, is_velocity in ((velocities, True), (displacements, False)):
        if set(wanted) <= set(names):
            T = np.zeros((4, len(names)))
            for row, name in enumerate(wanted):
                T[row, names.index(name)] = 1.0
            return T, is_velocity
    vehicle = getattr(plant, "vehicle", None)
    frame = {"1": "b1", "2": "b1", "3": "b2", "4": "b2"}
    if vehicle is not None and all(f"y_{b}" in names and f"alpha_{b}" in names for b in ("b1", "b2")):
        T = np.zeros((4, len(names)))
        for row, w in enumerate(WHEELSETS):
            x_local = vehicle.l if w in ("1", "3") else -vehicle.l
            T[row, names.index(f"y_{frame[w]}")] = 1.0
            T[row, names.index(f"alpha_{frame[w]}")] = x_local
        return T, False
    raise DesignError(f"the skyhook damper needs the four wheelset velocities or displacements, or the bogie "
                      f"frames' lateral displacement and yaw; the sensors are {names}")


@dataclass
class SkyhookDesigner:
    """Damping ``c`` (N s/m) and the differentiator's corner (Hz).

    Parameters
    ----------
    damping_n_s_m : float, optional
        The damping ``c`` of each actuator against the absolute lateral velocity of its point, N s/m;
        default 40 kN s/m (ten times the Manchester vehicle's primary lateral damping of a wheelset).
    differentiator_hz : float, optional
        The corner ``w_f / (2 pi)`` of the band-limited differentiator ``s w_f / (s + w_f)``, Hz, used
        when the layout measures displacements; default 50 Hz (above the car's modes and hunting,
        below the Nyquist frequency of a 1 kHz implementation).

    Raises
    ------
    DesignError
        When ``damping_n_s_m`` or ``differentiator_hz`` is not a finite positive number.
    """

    name: ClassVar[str] = "skyhook"

    damping_n_s_m: float = DEFAULT_SKYHOOK_DAMPING
    differentiator_hz: float = DEFAULT_DIFFERENTIATOR_HZ

    def __post_init__(self) -> None:
        self.damping_n_s_m = as_positive("skyhook damping", self.damping_n_s_m, "N s/m", DesignError)
        self.differentiator_hz = as_positive("differentiator corner", self.differentiator_hz, "Hz", DesignError)

    def design(self, plant: Plant) -> RealisedController:
        """The skyhook damper ``u_i = -c v_i`` on ``plant``'s sensors (see the module docstring).

        Parameters
        ----------
        plant : Plant
            The plant, SI units; its sensors must include the four wheelset velocities ``y_i_dot``
            (m/s), the four wheelset displacements ``y_i`` (m), or both bogie frames' lateral
            displacement and yaw ``y_b1``, ``alpha_b1``, ``y_b2``, ``alpha_b2`` (m, rad; the plant
            must then have a ``vehicle`` for the half wheelbase ``l``).

        Returns
        -------
        RealisedController
            The damper: a static gain ``-c T`` on measured velocities, otherwise a first-order
            band-limited differentiator per actuator (four states); its ``design`` holds
            ``damping_n_s_m``, ``differentiator_hz`` (``None`` for measured velocities) and
            ``velocity_from``.

        Raises
        ------
        ValidationError
            When ``plant`` is not a plant.
        DesignError
            When the settings were changed to values that are not finite and positive, or the
            sensors give none of the velocities above.
        """
        check_plant(plant)
        c = as_positive("skyhook damping", self.damping_n_s_m, "N s/m", DesignError)
        corner = 2 * np.pi * as_positive("differentiator corner", self.differentiator_hz, "Hz", DesignError)
        T, is_velocity = _kinematics(plant)
        r, p = T.shape
        if is_velocity:
            realization = StateSpaceRealization(np.zeros((0, 0)), np.zeros((0, p)), np.zeros((r, 0)), -c * T,
                                                "skyhook: u = -c v on the measured velocities")
        else:
            # v = w_f (T y - x_f), x_f_dot = w_f (T y - x_f): the band-limited derivative of T y.
            realization = StateSpaceRealization(-corner * np.eye(r), corner * T, c * corner * np.eye(r),
                                                -c * corner * T,
                                                "skyhook: u = -c s w_f / (s + w_f) of the actuator points' positions")
        design = {"damping_n_s_m": c, "differentiator_hz": None if is_velocity else self.differentiator_hz,
                  "velocity_from": "measured velocities" if is_velocity else "band-limited derivative"}
        return RealisedController(self.name, plant, realization, design)
