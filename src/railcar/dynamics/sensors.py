"""Sensor layouts: which displacements or velocities the controller measures.

Two layouts come from the paper (Section 4): ``wheelset`` measures the four
wheelset lateral displacements (colocated with the actuators) and ``bogie``
measures the lateral displacement and yaw of each bogie (non-colocated);
``wheelset-relative`` measures each wheelset's displacement relative to the track
(``y_i - y_ti``, what a gauge-referenced sensor sees, with a feedthrough from the
track input). Any other layout is a list of DOF names (see
:data:`railcar.dynamics.DOF_NAMES`), each optionally suffixed ``_dot`` for the
velocity, or ``y_<i>_rel_track`` for a wheelset relative to the track.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import SensorLayoutError
from ..units import shown
from .assembly import DOF_INDEX, DOF_NAMES, N_DOF, WHEELSETS

__all__ = ["DEFAULT_SENSORS", "NAMED_LAYOUTS", "SensorLayout", "sensor_layout"]

NAMED_LAYOUTS: dict[str, tuple[str, ...]] = {
    "wheelset": ("y_1", "y_2", "y_3", "y_4"),
    "bogie": ("y_b1", "alpha_b1", "y_b2", "alpha_b2"),
    "wheelset-relative": tuple(f"y_{w}_rel_track" for w in WHEELSETS),
}

#: The layout of every plant when none is named: the paper's colocated wheelset sensors.
DEFAULT_SENSORS = "wheelset"

VELOCITY_SUFFIX = "_dot"
RELATIVE_SUFFIX = "_rel_track"


@dataclass(frozen=True)
class SensorLayout:
    """A named list of measured signals: DOF names, ``_dot`` for velocities.

    Parameters
    ----------
    name : str
        The layout's name: ``"wheelset"``, ``"bogie"``, ``"wheelset-relative"`` or ``"custom"``.
    signals : sequence of str
        The measured signals, distinct: DOF names (:data:`~railcar.dynamics.assembly.DOF_NAMES`; m or
        rad), each optionally suffixed ``_dot`` (m/s or rad/s), or ``y_<i>_rel_track`` (m); stored as a
        tuple.

    Raises
    ------
    SensorLayoutError
        If ``name`` is not a string, or ``signals`` is not a non-empty sequence of distinct known
        signal names.
    """

    name: str
    signals: tuple[str, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise SensorLayoutError(f"a sensor layout's name must be a string, got {shown(self.name)}")
        object.__setattr__(self, "signals", _checked_signals(self.signals))

    def output_matrix(self) -> np.ndarray:
        """The selection matrix C (outputs x 34 states) for the state ``[q; q_dot]``.

        A relative-to-track signal selects the wheelset's displacement; the track's part is
        :meth:`track_feedthrough`.

        Returns
        -------
        numpy.ndarray of shape (len(signals), 34)
            One row per signal with a single 1 (dimensionless), in the order of ``signals``.
        """
        matrix = np.zeros((len(self.signals), 2 * N_DOF))
        for row, signal in enumerate(self.signals):
            if signal.endswith(VELOCITY_SUFFIX):
                matrix[row, N_DOF + DOF_INDEX[signal[: -len(VELOCITY_SUFFIX)]]] = 1.0
            elif signal.endswith(RELATIVE_SUFFIX):
                matrix[row, DOF_INDEX[signal[: -len(RELATIVE_SUFFIX)]]] = 1.0
            else:
                matrix[row, DOF_INDEX[signal]] = 1.0
        return matrix

    def track_feedthrough(self) -> np.ndarray:
        """``D`` from the track inputs ``y_t1 .. y_t4`` (outputs x 4).

        Returns
        -------
        numpy.ndarray of shape (len(signals), 4)
            ``-1`` (dimensionless, m/m) where a signal is a wheelset's displacement relative to the
            track, in that wheelset's column; zero elsewhere.
        """
        matrix = np.zeros((len(self.signals), len(WHEELSETS)))
        for row, signal in enumerate(self.signals):
            if signal.endswith(RELATIVE_SUFFIX):
                matrix[row, WHEELSETS.index(signal[len("y_"): -len(RELATIVE_SUFFIX)])] = -1.0
        return matrix


def _known_signals() -> list[str]:
    return (list(DOF_NAMES) + [name + VELOCITY_SUFFIX for name in DOF_NAMES]
            + [f"y_{w}{RELATIVE_SUFFIX}" for w in WHEELSETS])


def _checked_signals(signals: object) -> tuple[str, ...]:
    """``signals`` as a tuple of measured signal names, or :class:`~railcar.errors.SensorLayoutError`
    naming the first that is not a known, distinct name (a string)."""
    if isinstance(signals, str | bytes) or not isinstance(signals, Iterable) or (
            isinstance(signals, np.ndarray) and signals.ndim != 1):
        raise SensorLayoutError(f"a sensor layout's signals must be a sequence of signal names, got {shown(signals)}")
    signals = list(signals)
    for signal in signals:
        if not isinstance(signal, str):
            raise SensorLayoutError(f"a measured signal is named by a string, got {shown(signal)}")
    if not signals:
        raise SensorLayoutError("a sensor layout needs at least one measured signal")
    known = _known_signals()
    for signal in signals:
        if signal not in known:
            hint = difflib.get_close_matches(signal, known, n=1)
            suggestion = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise SensorLayoutError(f"unknown measured signal {signal!r}{suggestion}")
    if len(set(signals)) != len(signals):
        duplicate = next(s for s in signals if signals.count(s) > 1)
        raise SensorLayoutError(f"measured signal {duplicate!r} appears twice in the sensor layout")
    return tuple(signals)


def sensor_layout(layout: str | Sequence[str] | SensorLayout) -> SensorLayout:
    """Resolve ``'wheelset'``, ``'bogie'``, a comma-separated string or a list of signal names.

    Parameters
    ----------
    layout : str or sequence of str or SensorLayout
        A named layout (``"wheelset"``, ``"bogie"``, ``"wheelset-relative"``), a comma-separated
        string of signal names such as ``"y_b1,alpha_b1"``, a sequence of signal names, or a
        :class:`SensorLayout` (returned as it is).

    Returns
    -------
    SensorLayout
        The named layout, or a ``"custom"`` one of the given signals.

    Raises
    ------
    SensorLayoutError
        If ``layout`` is an unknown name, not a string or sequence, or names an unknown or
        repeated signal.
    """
    if isinstance(layout, SensorLayout):
        return layout
    if isinstance(layout, str):
        key = layout.strip()
        if key in NAMED_LAYOUTS:
            return SensorLayout(key, NAMED_LAYOUTS[key])
        signals = [part.strip() for part in key.split(",") if part.strip()]
        if len(signals) == 1 and signals[0] not in _known_signals():
            raise SensorLayoutError(
                f"unknown sensor layout {layout!r}: use 'wheelset', 'bogie', 'wheelset-relative' or a comma-separated "
                f"list of DOF names such as 'y_b1,alpha_b1'")
    elif isinstance(layout, bytes) or not isinstance(layout, Iterable) or (
            isinstance(layout, np.ndarray) and layout.ndim != 1):
        raise SensorLayoutError(f"a sensor layout is a name ('wheelset', 'bogie', 'wheelset-relative'), a "
                                f"comma-separated string or a sequence of signal names, got {shown(layout)}")
    else:
        signals = [part.strip() if isinstance(part, str) else part for part in layout]
    return SensorLayout("custom", _checked_signals(signals))
