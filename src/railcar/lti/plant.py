"""What a controller design needs of a plant, and a plain LTI plant that offers it.

A :class:`Plant` is square-or-not ``x_dot = A x + B u + B_disturbance d``, ``y = C x`` with
named signals and its :class:`~railcar.lti.named.NamedSystem` (input groups ``control`` and
``disturbance``, and any others; output group ``measured``, and any others). The railcar's
34-state plant (:class:`railcar.dynamics.plant.RailcarPlant`) is one; :class:`LinearPlant` is
any textbook system, for checking a design where the answer is known in closed form.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import SignalError
from .named import NamedSystem

__all__ = ["LinearPlant", "Plant", "numbered"]


@runtime_checkable
class Plant(Protocol):
    """The interface of a plant that controller designs, closed loops and studies use.

    ``x_dot = A x + B u + B_disturbance d``, ``y = C x``, in SI units. A protocol: a class offering
    these attributes and properties is a plant (``isinstance`` checks them at run time); no one
    constructs it.

    Attributes
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.
    B : numpy.ndarray of shape (n, m)
        Control input matrix, in the units of the state derivative per unit of control.
    C : numpy.ndarray of shape (p, n)
        Measured output matrix, in the units of the measurements per unit of state.
    B_disturbance : numpy.ndarray of shape (n, q)
        Disturbance input matrix, in the units of the state derivative per unit of disturbance.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    B_disturbance: np.ndarray

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the ``n`` states, in the order of A's rows."""
        ...

    @property
    def input_names(self) -> tuple[str, ...]:
        """Names of the ``m`` control inputs, in the order of B's columns."""
        ...

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the ``p`` measured outputs, in the order of C's rows."""
        ...

    @property
    def layout(self) -> str:
        """Name of the sensor layout (which outputs are measured)."""
        ...

    @property
    def system(self) -> NamedSystem:
        """The plant as a :class:`~railcar.lti.named.NamedSystem`: input groups ``control`` and
        ``disturbance`` (and any others), output group ``measured`` (and any others)."""
        ...


def numbered(prefix: str, count: int) -> tuple[str, ...]:
    """``prefix_1 .. prefix_count``."""
    return tuple(f"{prefix}_{i + 1}" for i in range(count))


@dataclass(frozen=True)
class LinearPlant:
    """Any LTI plant ``x_dot = A x + B u + B_disturbance d``, ``y = C x``.

    ``B_disturbance`` defaults to ``B`` (a matched disturbance). Signals are numbered:
    states ``x_1 ..``, inputs ``u_1 ..``, outputs ``y_1 ..``, disturbances ``d_1 ..``.
    The matrices are stored as float arrays of at least 2 dimensions.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s (SI units of the states).
    B : numpy.ndarray of shape (n, m)
        Control input matrix, in the units of the state derivative per unit of control.
    C : numpy.ndarray of shape (p, n)
        Measured output matrix, in the units of the measurements per unit of state.
    B_disturbance : numpy.ndarray of shape (n, q) or None, optional
        Disturbance input matrix, in the units of the state derivative per unit of disturbance;
        ``None`` (the default) is a copy of ``B``.
    name : str, optional
        Name of the plant (of its :attr:`system`); default ``"plant"``.

    Raises
    ------
    railcar.errors.SignalError
        If a matrix is not an array of numbers or has non-finite entries, or the shapes are
        inconsistent (``A`` not square, ``B``, ``C`` or ``B_disturbance`` not fitting its states).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    B_disturbance: np.ndarray | None = None
    name: str = "plant"

    def __post_init__(self) -> None:
        try:
            A, B, C = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (self.A, self.B, self.C))
            Bd = B.copy() if self.B_disturbance is None else np.atleast_2d(np.asarray(self.B_disturbance, float))
        except (TypeError, ValueError):
            raise SignalError("plant matrices must be arrays of numbers") from None
        if (A.shape[0] != A.shape[1] or B.shape[0] != A.shape[0] or C.shape[1] != A.shape[0]
                or Bd.shape[0] != A.shape[0]):
            raise SignalError(f"inconsistent shapes A {A.shape}, B {B.shape}, C {C.shape}, "
                              f"B_disturbance {Bd.shape}")
        for label, value in (("A", A), ("B", B), ("C", C), ("B_disturbance", Bd)):
            if not np.all(np.isfinite(value)):
                raise SignalError(f"plant matrix {label} has non-finite entries")
            object.__setattr__(self, label, value)

    @property
    def n_states(self) -> int:
        """Number of states ``n``, dimensionless."""
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of control inputs ``m``, dimensionless."""
        return self.B.shape[1]

    @property
    def n_outputs(self) -> int:
        """Number of measured outputs ``p``, dimensionless."""
        return self.C.shape[0]

    @property
    def state_names(self) -> tuple[str, ...]:
        """``("x_1", ..., "x_n")``."""
        return numbered("x", self.n_states)

    @property
    def input_names(self) -> tuple[str, ...]:
        """``("u_1", ..., "u_m")``."""
        return numbered("u", self.n_inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        """``("y_1", ..., "y_p")``."""
        return numbered("y", self.n_outputs)

    @property
    def disturbance_names(self) -> tuple[str, ...]:
        """``("d_1", ..., "d_q")``, one per column of ``B_disturbance``."""
        return numbered("d", self.B_disturbance.shape[1])

    @property
    def layout(self) -> str:
        """Name of the sensor layout: always ``"outputs"`` (every output of C is measured)."""
        return "outputs"

    @cached_property
    def system(self) -> NamedSystem:
        """Input groups ``control`` and ``disturbance``, output group ``measured``.

        The plant as a :class:`~railcar.lti.named.NamedSystem` named ``name``, without
        feedthrough; computed once.
        """
        return NamedSystem(self.A, {"control": self.B, "disturbance": self.B_disturbance},
                           {"measured": self.C}, {}, self.state_names,
                           {"control": self.input_names, "disturbance": self.disturbance_names},
                           {"measured": self.output_names}, name=self.name)
