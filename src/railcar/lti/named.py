"""A state-space system whose inputs and outputs come in named groups.

``x_dot = A x + sum_g B[g] w_g``, ``z_o = C[o] x + sum_g D[(o, g)] w_g``: a plant has the input
groups ``control`` and ``disturbance`` and the output group ``measured`` (and whatever else it
offers, such as a track input or performance outputs); a closed loop adds the output group
``control`` and the input group ``sensor_noise``. Every signal has a name, so that a simulation
result, a table or a python-control ``StateSpace`` made from it can be indexed by name
(python-control's ``InputOutputSystem`` labels in spirit).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import SignalError
from ..units import as_array, shown
from .structure import spectral_abscissa

__all__ = ["NamedSystem"]


@dataclass(frozen=True)
class NamedSystem:
    """State-space matrices by input and output group, with the names of every signal.

    ``B[g]`` has a column per name in ``input_names[g]``, ``C[o]`` a row per name in
    ``output_names[o]``; a feedthrough ``D[(o, g)]`` that is not given is zero.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix of ``x_dot = A x + sum_g B[g] w_g``, in 1/s (SI units of the states).
    B : mapping of str to numpy.ndarray of shape (n, m_g)
        Input matrix of each input group ``g``, in the units of the state derivative per unit
        of the group's inputs (SI).
    C : mapping of str to numpy.ndarray of shape (p_o, n)
        Output matrix of each output group ``o``, in the units of the outputs per unit of state.
    D : mapping of (str, str) to numpy.ndarray of shape (p_o, m_g)
        Feedthrough keyed by ``(output group, input group)``; a pair not given is zero.
    state_names : sequence of str
        One name per state (``n`` of them).
    input_names : mapping of str to sequence of str
        The signal names of each input group, one per column of ``B[g]``.
    output_names : mapping of str to sequence of str
        The signal names of each output group, one per row of ``C[o]``.
    name : str, optional
        Name of the system (in error messages and python-control); default ``"system"``.

    Raises
    ------
    railcar.errors.SignalError
        If ``A`` is not a finite square matrix with one state name per state, ``B``, ``C``,
        ``D``, ``input_names`` or ``output_names`` is not a mapping, a matrix group has no
        names or a matrix is not finite, a ``D`` key is not an ``(output, input)`` pair of
        known groups, or a matrix's shape does not fit the states and names.
    """

    A: np.ndarray = field(repr=False)
    B: Mapping[str, np.ndarray] = field(repr=False)
    C: Mapping[str, np.ndarray] = field(repr=False)
    D: Mapping[tuple[str, str], np.ndarray] = field(repr=False)
    state_names: tuple[str, ...]
    input_names: Mapping[str, tuple[str, ...]]
    output_names: Mapping[str, tuple[str, ...]]
    name: str = "system"

    def __post_init__(self) -> None:
        self._check_kinds()
        n = self.A.shape[0]
        if self.A.shape != (n, n) or len(self.state_names) != n:
            raise SignalError(f"A is {self.A.shape} for {len(self.state_names)} state names")
        for group, matrix in self.B.items():
            if matrix.shape != (n, len(self.input_names[group])):
                raise SignalError(f"input group {group!r}: B is {matrix.shape} for {n} states and "
                                  f"{len(self.input_names[group])} names")
        for group, matrix in self.C.items():
            if matrix.shape != (len(self.output_names[group]), n):
                raise SignalError(f"output group {group!r}: C is {matrix.shape} for "
                                  f"{len(self.output_names[group])} names and {n} states")
        for (out, into), matrix in self.D.items():
            self._check_groups((into,), (out,))
            if matrix.shape != (len(self.output_names[out]), len(self.input_names[into])):
                raise SignalError(f"feedthrough ({out!r}, {into!r}) has shape {matrix.shape}")

    def _check_kinds(self) -> None:
        """:class:`~railcar.errors.SignalError` unless A is a matrix, B, C and D map groups to matrices
        and every group has its names; the matrices are stored as float arrays."""
        object.__setattr__(self, "A", as_array("A", self.A, SignalError, ndim=2))
        for label, names in (("state names", self.state_names),):
            if isinstance(names, str) or not isinstance(names, Sequence):
                raise SignalError(f"{label} must be a sequence of names, got {shown(names)}")
        for label, mapping in (("B", self.B), ("C", self.C), ("D", self.D), ("input names", self.input_names),
                               ("output names", self.output_names)):
            if not isinstance(mapping, Mapping):
                raise SignalError(f"{label} must map signal groups to {'names' if 'names' in label else 'matrices'}, "
                                  f"got {shown(mapping)}")
        for label, matrices, names in (("B", self.B, self.input_names), ("C", self.C, self.output_names)):
            checked = {}
            for group, matrix in matrices.items():
                if group not in names:
                    raise SignalError(f"{label} has the group {group!r}, which has no names")
                if isinstance(names[group], str) or not isinstance(names[group], Sequence):
                    raise SignalError(f"the names of group {group!r} must be a sequence, got {shown(names[group])}")
                checked[group] = as_array(f"{label}[{group!r}]", matrix, SignalError, ndim=2)
            object.__setattr__(self, label, checked)
        feedthrough = {}
        for key, matrix in self.D.items():
            if not (isinstance(key, tuple) and len(key) == 2):
                raise SignalError(f"D must be keyed by (output group, input group), got the key {key!r}")
            feedthrough[key] = as_array(f"D[{key!r}]", matrix, SignalError, ndim=2)
        object.__setattr__(self, "D", feedthrough)

    # ----------------------------------------------------------------- size and stability
    @property
    def n_states(self) -> int:
        """Number of states ``n`` (the order of A), dimensionless."""
        return self.A.shape[0]

    def poles(self) -> np.ndarray:
        """Eigenvalues of A.

        Returns
        -------
        numpy.ndarray of shape (n,)
            The poles, complex, in 1/s (imaginary parts in rad/s); empty without states.
        """
        return np.linalg.eigvals(self.A) if self.n_states else np.zeros(0, dtype=complex)

    @property
    def spectral_abscissa(self) -> float:
        """Largest real part of the poles, 1/s."""
        return spectral_abscissa(self.A)

    @property
    def stable(self) -> bool:
        """True when the spectral abscissa is below zero (every pole strictly in the left half plane)."""
        return self.spectral_abscissa < 0.0

    # ----------------------------------------------------------------- groups
    @property
    def input_groups(self) -> tuple[str, ...]:
        """Names of the input groups, in the order of ``B``."""
        return tuple(self.B)

    @property
    def output_groups(self) -> tuple[str, ...]:
        """Names of the output groups, in the order of ``C``."""
        return tuple(self.C)

    def _check_groups(self, inputs: Sequence[str], outputs: Sequence[str]) -> None:
        for group in (*inputs, *outputs):
            if not isinstance(group, str):
                raise SignalError(f"a signal group is named by a string, got {shown(group)}")
        for group in inputs:
            if group not in self.B:
                raise SignalError(f"unknown input group {group!r}; {self.name} has {sorted(self.B)}")
        for group in outputs:
            if group not in self.C:
                raise SignalError(f"unknown output group {group!r}; {self.name} has {sorted(self.C)}")

    def feedthrough(self, output_group: str, input_group: str) -> np.ndarray:
        """``D[(output_group, input_group)]``, zero when not given.

        Parameters
        ----------
        output_group : str
            Name of an output group of the system.
        input_group : str
            Name of an input group of the system.

        Returns
        -------
        numpy.ndarray of shape (p_o, m_g)
            The feedthrough, in the units of the outputs per unit of input; zeros when not given.

        Raises
        ------
        railcar.errors.SignalError
            If a group name is not a string or is not a group of the system.
        """
        self._check_groups((input_group,), (output_group,))
        return self.D.get((output_group, input_group),
                          np.zeros((len(self.output_names[output_group]), len(self.input_names[input_group]))))

    def matrices(self, inputs: Sequence[str], outputs: Sequence[str]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[str], list[str]]:
        """``(A, B, C, D, input names, output names)`` for chosen input and output groups, in order.

        Parameters
        ----------
        inputs : sequence of str
            The input groups, whose ``B`` blocks are stacked side by side in this order.
        outputs : sequence of str
            The output groups, whose ``C`` blocks are stacked one below the other in this order.

        Returns
        -------
        A : numpy.ndarray of shape (n, n)
            The state matrix (the stored array itself, not a copy), in 1/s.
        B : numpy.ndarray of shape (n, m)
            ``[B[g_1], B[g_2], ...]``; ``(n, 0)`` without inputs.
        C : numpy.ndarray of shape (p, n)
            ``[C[o_1]; C[o_2]; ...]``; ``(0, n)`` without outputs.
        D : numpy.ndarray of shape (p, m)
            The feedthrough blocks in the same order, zero where not given.
        input_names : list of str
            The names of the ``m`` inputs, group by group.
        output_names : list of str
            The names of the ``p`` outputs, group by group.

        Raises
        ------
        railcar.errors.SignalError
            If a group name is not a string or is not a group of the system.
        """
        self._check_groups(inputs, outputs)
        n = self.n_states
        B = np.hstack([self.B[g] for g in inputs]) if inputs else np.zeros((n, 0))
        C = np.vstack([self.C[o] for o in outputs]) if outputs else np.zeros((0, n))
        D = np.zeros((C.shape[0], B.shape[1]))
        row = 0
        for o in outputs:
            column = 0
            for g in inputs:
                block = self.feedthrough(o, g)
                D[row:row + block.shape[0], column:column + block.shape[1]] = block
                column += block.shape[1]
            row += len(self.output_names[o])
        input_names = [name for g in inputs for name in self.input_names[g]]
        output_names = [name for o in outputs for name in self.output_names[o]]
        return self.A, B, C, D, input_names, output_names

    def to_statespace(self, inputs: Sequence[str], outputs: Sequence[str]):
        """A python-control ``StateSpace`` of the chosen input and output groups, with names.

        Parameters
        ----------
        inputs : sequence of str
            The input groups, in order (as :meth:`matrices`).
        outputs : sequence of str
            The output groups, in order (as :meth:`matrices`).

        Returns
        -------
        control.StateSpace
            The system of :meth:`matrices`, named ``name``, with the state, input and output
            names as its signal labels.

        Raises
        ------
        railcar.errors.SignalError
            If a group name is not a string or is not a group of the system.
        """
        import control

        A, B, C, D, input_names, output_names = self.matrices(inputs, outputs)
        return control.ss(A, B, C, D, states=list(self.state_names), inputs=input_names,
                          outputs=output_names, name=self.name)
