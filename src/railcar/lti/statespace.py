"""A state-space realisation ``x_dot = A x + B w``, ``z = C x + D w`` with the note of how it
was obtained, evaluated directly at complex frequencies."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import FractionError
from ..units import as_array

__all__ = ["StateSpaceRealization", "static_gain"]


@dataclass(frozen=True)
class StateSpaceRealization:
    """A state-space realisation ``(A, B, C, D)`` with a note on how it was obtained."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    method: str = ""

    def __post_init__(self) -> None:
        for name in ("A", "B", "C", "D"):
            as_array(name, getattr(self, name), FractionError, ndim=2)
        A, B, C, D = (np.asarray(m, dtype=float) for m in (self.A, self.B, self.C, self.D))
        n = A.shape[0]
        if A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n or D.shape != (C.shape[0], B.shape[1]):
            raise FractionError(f"inconsistent realisation shapes A {A.shape}, B {B.shape}, C {C.shape}, "
                                f"D {D.shape}")
        for name, value in (("A", A), ("B", B), ("C", C), ("D", D)):
            object.__setattr__(self, name, value)

    @property
    def order(self) -> int:
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        return self.B.shape[1]

    @property
    def n_outputs(self) -> int:
        return self.C.shape[0]

    def frequency_response(self, s: complex) -> np.ndarray:
        """``C (sI - A)^-1 B + D`` at one complex frequency."""
        n = self.A.shape[0]
        if n == 0:
            return self.D.astype(complex)
        return self.C @ np.linalg.solve(s * np.eye(n) - self.A, self.B) + self.D

    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.A) if self.order else np.zeros(0, dtype=complex)

    def negated_input(self) -> StateSpaceRealization:
        """The same system driven by ``-w``: B and D change sign."""
        return StateSpaceRealization(self.A, -self.B, self.C, -self.D, self.method)

    def to_statespace(self, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None,
                      name: str | None = None):
        """A python-control ``StateSpace`` with the given signal names."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, inputs=inputs, outputs=outputs, name=name)


def series(first: StateSpaceRealization, second: StateSpaceRealization, method: str | None = None
           ) -> StateSpaceRealization:
    """``second`` driven by ``first``'s output, state ``[x_first; x_second]``:
    ``A = [[A_1, 0], [B_2 C_1, A_2]]``, ``B = [B_1; B_2 D_1]``, ``C = [D_2 C_1, C_2]``, ``D = D_2 D_1``."""
    n1, n2 = first.order, second.order
    A = np.block([[first.A, np.zeros((n1, n2))], [second.B @ first.C, second.A]])
    return StateSpaceRealization(A, np.vstack([first.B, second.B @ first.D]),
                                 np.hstack([second.D @ first.C, second.C]), second.D @ first.D,
                                 method or f"{second.method} after {first.method}")


def static_gain(D: np.ndarray, method: str = "static gain") -> StateSpaceRealization:
    """A realisation without states: ``z = D w``."""
    D = as_array("D", D, FractionError)
    if D.ndim > 2:
        raise FractionError(f"a static gain is a matrix, got shape {D.shape}")
    D = np.atleast_2d(D)
    return StateSpaceRealization(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D,
                                 method)
