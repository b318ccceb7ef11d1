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
    """A state-space realisation ``(A, B, C, D)`` with a note on how it was obtained.

    ``x_dot = A x + B w``, ``z = C x + D w``; the matrices are stored as float arrays.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s (SI units of the states).
    B : numpy.ndarray of shape (n, m)
        Input matrix, in the units of the state derivative per unit of input.
    C : numpy.ndarray of shape (p, n)
        Output matrix, in the units of the outputs per unit of state.
    D : numpy.ndarray of shape (p, m)
        Feedthrough, in the units of the outputs per unit of input.
    method : str, optional
        How the realisation was obtained (e.g. ``"observer form of the left fraction in p = tau s"``);
        default ``""``.

    Raises
    ------
    railcar.errors.FractionError
        If a matrix is not a finite 2-d array of numbers or the shapes are inconsistent
        (``A`` not square, ``B``, ``C`` or ``D`` not fitting ``n``, ``m`` and ``p``).
    """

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
        """Number of states ``n`` (the order of A), dimensionless."""
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of inputs ``m`` (the columns of B), dimensionless."""
        return self.B.shape[1]

    @property
    def n_outputs(self) -> int:
        """Number of outputs ``p`` (the rows of C), dimensionless."""
        return self.C.shape[0]

    def frequency_response(self, s: complex) -> np.ndarray:
        """``C (sI - A)^-1 B + D`` at one complex frequency.

        Parameters
        ----------
        s : complex
            Complex frequency, in 1/s (``j omega`` with ``omega`` in rad/s on the imaginary axis).

        Returns
        -------
        numpy.ndarray of shape (p, m)
            The complex transfer matrix at ``s``, in the units of the outputs per unit of input;
            ``D`` itself (as complex) without states.
        """
        n = self.A.shape[0]
        if n == 0:
            return self.D.astype(complex)
        return self.C @ np.linalg.solve(s * np.eye(n) - self.A, self.B) + self.D

    def poles(self) -> np.ndarray:
        """Eigenvalues of A.

        Returns
        -------
        numpy.ndarray of shape (n,)
            The poles, complex, in 1/s (imaginary parts in rad/s); empty without states.
        """
        return np.linalg.eigvals(self.A) if self.order else np.zeros(0, dtype=complex)

    def negated_input(self) -> StateSpaceRealization:
        """The same system driven by ``-w``: B and D change sign.

        Returns
        -------
        StateSpaceRealization
            ``(A, -B, C, -D)`` with the same ``method``.
        """
        return StateSpaceRealization(self.A, -self.B, self.C, -self.D, self.method)

    def to_statespace(self, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None,
                      name: str | None = None):
        """A python-control ``StateSpace`` with the given signal names.

        Parameters
        ----------
        inputs : sequence of str or None, optional
            Names of the ``m`` inputs; ``None`` (the default) lets python-control number them.
        outputs : sequence of str or None, optional
            Names of the ``p`` outputs; ``None`` (the default) lets python-control number them.
        name : str or None, optional
            Name of the system; ``None`` (the default) lets python-control choose one.

        Returns
        -------
        control.StateSpace
            ``control.ss(A, B, C, D)`` with those names.
        """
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
    """A realisation without states: ``z = D w``.

    Parameters
    ----------
    D : numpy.ndarray of shape (p, m)
        The gain, in the units of the outputs per unit of input; a scalar or a vector is
        taken as a ``(1, 1)`` or ``(1, m)`` matrix.
    method : str, optional
        Note of how the realisation was obtained; default ``"static gain"``.

    Returns
    -------
    StateSpaceRealization
        Order 0: ``A`` is ``(0, 0)``, ``B`` ``(0, m)``, ``C`` ``(p, 0)`` and ``D`` the gain.

    Raises
    ------
    railcar.errors.FractionError
        If ``D`` is not a finite array of numbers or has more than 2 dimensions.
    """
    D = as_array("D", D, FractionError)
    if D.ndim > 2:
        raise FractionError(f"a static gain is a matrix, got shape {D.shape}")
    D = np.atleast_2d(D)
    return StateSpaceRealization(np.zeros((0, 0)), np.zeros((0, D.shape[1])), np.zeros((D.shape[0], 0)), D,
                                 method)
