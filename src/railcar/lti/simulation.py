"""Simulation of linear systems with known inputs: exact discretisation and a fast recurrence.

The system ``x_dot = A x + B w``, ``z = C x + D w`` is discretised **once, exactly**, on an
even grid of step ``dt`` (Franklin, Powell, Workman, *Digital Control of Dynamic Systems*,
section 6.3), for inputs held between samples:

* first-order hold (``foh``, default): ``w`` linear between samples,
  ``x_(k+1) = Phi x_k + Gamma_0 w_k + Gamma_1 w_(k+1)``;
* zero-order hold (``zoh``): ``w`` constant over each step,
  ``x_(k+1) = Phi x_k + Gamma w_k``;

with ``Phi``, ``Gamma`` read off one matrix exponential of an augmented matrix. Nothing is
integrated with a step chosen by hope: stiff closed loops (poles at 1e5 rad/s and more) are
exact at any step; only the hold assumption on the inputs is an approximation.

The recurrence is the hot loop, and :func:`propagate` removes it from Python altogether by
*lifting* ("block processing"). A first-order hold is first written in the shifted state
``xi_k = x_k - Gamma_1 w_k``: ``xi_(k+1) = Phi xi_k + Gamma w_k`` with ``Gamma = Phi Gamma_1 +
Gamma_0``, and ``y_k = C xi_k + D' w_k`` with ``D' = D + C Gamma_1``, the form of a zero-order
hold. The grid is cut into K chunks of L samples, and each chunk's outputs follow from its start
state and its own inputs by the block-Toeplitz relation

    y_(c,j) = C Phi^j s_c + sum_(i<j) C Phi^(j-1-i) Gamma w_(c,i) + D' w_(c,j),

so a chunk's outputs are its row ``[s_c, w_c]`` times ``[O; T]``, with ``C Phi^j`` in ``O`` and
the Markov blocks ``C Phi^k Gamma`` in ``T``, in time order; ``T`` is block upper triangular, so
the product is made in two halves that skip its zero block. The chunk starts obey a recurrence
of their own, ``s_(c+1) = Phi^L s_c + Z_c`` (``Z_c`` the chunk's inputs times the last block
row of the lifted input map). The chunks are cut into about sqrt(K) groups of consecutive
chunks, and every group advances by one chunk a step: all groups from rest to their ends
(keeping the ``Z_c``), a short recurrence in ``Phi^(G L)`` for the group starts, then all groups
again from their starts, each step's products giving the outputs of a chunk of every group and
the next starts (the products stay small enough for the cache, the outputs are written once).
States, when asked for, are outputs with ``C = I``. Nothing is approximated: the arithmetic is
that of the plain recurrence, summed in another order. The BLAS runs on one thread for these
products (:mod:`railcar.threads`). ``benchmarks/simulation.py`` compares the engine with
``control.forced_response`` and ``scipy.signal.lsim`` on the same work. Batches of input
signals are more rows of the same products.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import scipy.linalg

from ..errors import SimulationError, ValidationError
from ..files import write_text
from ..memory import check_fits, format_bytes, format_count, out_of_memory_as
from ..threads import one_blas_thread
from ..units import as_array, as_instance, as_integer, as_positive, shown
from .balance import balance_state_space, state_space_arrays
from .named import NamedSystem

__all__ = [
    "HOLDS",
    "DiscreteSystem",
    "Propagation",
    "SimulationResult",
    "check_samples_fit",
    "discretize",
    "even_step",
    "propagate",
    "propagate_systems",
    "simulate_linear_system",
    "simulate_system",
    "time_grid",
    "time_grid_samples",
]

#: The input holds a simulation can assume between samples: first order (inputs linear between
#: samples, the default) and zero order (inputs constant over each step).
HOLDS = ("foh", "zoh")

def check_samples_fit(samples: float, bytes_per_sample: float, what: str,
                      error: type[ValidationError] = SimulationError, advice: str = "") -> int:
    """``samples`` as an int, or ``error`` naming the number of samples and the memory they need when
    that exceeds what :func:`railcar.memory.check_fits` allows (or is not a finite count at all),
    before anything is allocated. ``what`` names the signal, ``advice`` how to shrink it."""
    if not np.isfinite(samples):
        raise error(f"{what} needs more samples than a float can count ({float(samples)!r}){advice}")
    count = int(samples)
    check_fits(float(count) * bytes_per_sample, f"{what} needs {format_count(count)} samples", error, advice)
    return count


@dataclass(frozen=True)
class DiscreteSystem:
    """Exact discretisation of ``x_dot = A x + B w`` on a step ``dt`` for one input hold.

    ``x_(k+1) = Phi x_k + Gamma_0 w_k + Gamma_1 w_(k+1)`` (``Gamma_1 = 0`` for ``zoh``).
    Made by :func:`discretize`; the fields are not checked here.

    Parameters
    ----------
    Phi : numpy.ndarray of shape (n, n)
        State transition matrix ``e^(A dt)``, dimensionless (state units per state units).
    Gamma_0 : numpy.ndarray of shape (n, m)
        Input matrix of ``w_k``, in the units of the states per unit of input (``B`` times s).
    Gamma_1 : numpy.ndarray of shape (n, m)
        Input matrix of ``w_(k+1)``, same units; zero for ``zoh``.
    dt : float
        The step, in s.
    hold : str
        The input hold, ``"foh"`` or ``"zoh"`` (:data:`HOLDS`).
    """

    Phi: np.ndarray
    Gamma_0: np.ndarray
    Gamma_1: np.ndarray
    dt: float
    hold: str

    @property
    def n_states(self) -> int:
        """Number of states ``n`` (the order of Phi), dimensionless."""
        return self.Phi.shape[0]


def discretize(A: np.ndarray, B: np.ndarray, dt: float, hold: str = "foh") -> DiscreteSystem:
    """Exact discretisation on a step ``dt`` (s) by one matrix exponential of an augmented matrix.

    ``zoh``: ``expm([[A, B], [0, 0]] dt) = [[Phi, Gamma], [0, I]]``.
    ``foh``: ``expm([[A dt, B dt, 0], [0, 0, I], [0, 0, 0]])`` has ``Phi``, ``Gamma_0 + Gamma_1``
    and ``Gamma_1 = (1/dt) int_0^dt e^(A (dt - tau)) B tau d tau`` in its first block row.

    A is balanced first by a diagonal similarity of powers of two (exact,
    :func:`~railcar.lti.balance.balance_state_space`), and the result mapped back: scaling and
    squaring is far more accurate on a balanced matrix.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.
    B : numpy.ndarray of shape (n, m)
        Input matrix, in the units of the state derivative per unit of input.
    dt : float
        The step, in s, finite and positive.
    hold : str, optional
        The input hold between samples, ``"foh"`` (the default; inputs linear between samples)
        or ``"zoh"`` (inputs constant over each step).

    Returns
    -------
    DiscreteSystem
        ``Phi``, ``Gamma_0``, ``Gamma_1`` (zero for ``zoh``), ``dt`` and ``hold``.

    Raises
    ------
    railcar.errors.SimulationError
        If ``dt`` is not a finite positive number, ``hold`` is not one of :data:`HOLDS`, ``B`` is
        ``None``, a matrix is not a finite 2-d array of numbers, ``A`` is not square, or ``B``
        has not ``n`` rows.
    """
    dt = as_positive("time step", dt, "s", SimulationError)
    if not isinstance(hold, str) or hold not in HOLDS:
        raise SimulationError(f"unknown input hold {hold!r}; use 'foh' or 'zoh'")
    A, B, _, _ = state_space_arrays(A, B, error=SimulationError)
    if B is None:
        raise SimulationError("discretize needs B, got None")
    n, m = B.shape
    # Balance A by a diagonal similarity of powers of two (exact) before the exponential:
    # scaling and squaring is far more accurate on a balanced matrix; the result is mapped back.
    A, B, _, scale = balance_state_space(A, B)

    def unbalance(phi: np.ndarray, *gammas: np.ndarray) -> tuple[np.ndarray, ...]:
        return (phi * scale[:, np.newaxis] / scale[np.newaxis, :],
                *(gamma * scale[:, np.newaxis] for gamma in gammas))

    if hold == "zoh":
        augmented = np.zeros((n + m, n + m))
        augmented[:n, :n], augmented[:n, n:] = A * dt, B * dt
        with one_blas_thread():
            exponential = scipy.linalg.expm(augmented)
        phi, gamma = unbalance(exponential[:n, :n], exponential[:n, n:])
        return DiscreteSystem(phi, gamma, np.zeros((n, m)), dt, hold)
    augmented = np.zeros((n + 2 * m, n + 2 * m))
    augmented[:n, :n], augmented[:n, n:n + m] = A * dt, B * dt
    augmented[n:n + m, n + m:] = np.eye(m)
    with one_blas_thread():
        exponential = scipy.linalg.expm(augmented)
    gamma_1 = exponential[:n, n + m:]
    phi, gamma_0, gamma_1 = unbalance(exponential[:n, :n], exponential[:n, n:n + m] - gamma_1, gamma_1)
    return DiscreteSystem(phi, gamma_0, gamma_1, dt, hold)


#: Samples per chunk of the lifted recurrence, ``L = sqrt(CHUNK_FACTOR n^2 / (m q))`` within
#: :data:`CHUNK_LENGTH_RANGE`: the block-Toeplitz product costs about ``1.5 L m q`` flops per step,
#: the chunk starts about ``4 n^2 / L`` and each of the ``2 sqrt(N / L)`` steps a few calls. Measured
#: on the 50-state loop with 4 inputs over 1e5 steps: best L 16 to 24 for 13 outputs, 12 for 41 and
#: for 63 (13 outputs and the states); shorter chunks lose 5 to 10 %.
CHUNK_FACTOR = 5.0
CHUNK_LENGTH_RANGE = (12, 64)
#: The longest chunk a caller may ask for: the Toeplitz is ``L m x L q`` (27 MB at 256 samples,
#: 4 inputs and 13 outputs), growing with ``L^2``.
MAX_CHUNK_LENGTH = 256


def default_chunk_length(states: int, inputs: int, outputs: int) -> int:
    """The chunk length :func:`propagate` uses (see :data:`CHUNK_FACTOR`)."""
    low, high = CHUNK_LENGTH_RANGE
    return int(np.clip(round(np.sqrt(CHUNK_FACTOR * states**2 / max(inputs * outputs, 1))), low, high))


class Propagation(NamedTuple):
    """What :func:`propagate` returns: the states and the outputs on the grid, each ``None`` when not
    asked for (a tuple: ``states, outputs = propagate(...)``).

    Parameters
    ----------
    states : numpy.ndarray of shape (N, n) or (S, N, n), or None
        The states on the grid (``S`` signals when the inputs were batched), in the units of the
        states; ``None`` with ``return_states=False``.
    outputs : numpy.ndarray of shape (N, p) or (S, N, p), or None
        ``C x + D w`` on the grid, in the units of the outputs; ``None`` without an output
        matrix.
    """

    #: ``(N, n)``, or ``(S, N, n)`` for ``S`` signals; ``None`` with ``return_states=False``
    states: np.ndarray | None
    #: ``C x + D w``, ``(N, p)`` or ``(S, N, p)``; ``None`` without an output matrix
    outputs: np.ndarray | None


def propagate(system: DiscreteSystem, inputs: np.ndarray, x0: np.ndarray | None = None,
              output_matrix: np.ndarray | None = None, return_states: bool = True,
              chunk_length: int | None = None, feedthrough: np.ndarray | None = None) -> Propagation:
    """States ``(N, n)`` and outputs ``C x + D w`` ``(N, p)`` on the grid for inputs ``(N, m)``.

    ``inputs`` may also be ``(S, N, m)``: ``S`` signals for the same system, computed in the same
    products; results are then ``(S, N, .)``. Returns a :class:`Propagation` ``(states or None,
    outputs or None)``.

    The recurrence is lifted into chunks of samples (module docstring): exact, the arithmetic of
    the plain recurrence summed in another order, with the BLAS on one thread.

    Parameters
    ----------
    system : DiscreteSystem
        The discretised system (:func:`discretize`).
    inputs : numpy.ndarray of shape (N, m) or (S, N, m)
        The input samples on the grid, in the units of the inputs; ``S`` signals for the same
        system. Not checked for finite values.
    x0 : numpy.ndarray of shape (n,) or (S, n), or None, optional
        Initial state, one for all signals or one per signal, in the units of the states;
        ``None`` (the default) starts from rest.
    output_matrix : numpy.ndarray of shape (p, n) or None, optional
        ``C`` of the outputs ``C x + D w``, in the units of the outputs per unit of state;
        ``None`` (the default) forms no outputs.
    return_states : bool, optional
        Whether to return the states; default True.
    chunk_length : int or None, optional
        Samples per chunk of the lifted recurrence, 1 to :data:`MAX_CHUNK_LENGTH`; ``None`` (the
        default) chooses it from the sizes (:data:`CHUNK_FACTOR`, :data:`CHUNK_LENGTH_RANGE`).
    feedthrough : numpy.ndarray of shape (p, m) or None, optional
        ``D`` of the outputs, in the units of the outputs per unit of input; ``None`` (the
        default) is zero. Used only with ``output_matrix``.

    Returns
    -------
    Propagation
        ``(states, outputs)``, each ``None`` when not asked for (both ``None`` with
        ``return_states=False`` and no output matrix).

    Raises
    ------
    railcar.errors.SimulationError
        If ``system`` is not a :class:`DiscreteSystem`, ``inputs`` is not an array of numbers
        of 2 or 3 dimensions with the system's number of inputs and at least one sample,
        ``chunk_length`` is not an integer from 1 to :data:`MAX_CHUNK_LENGTH`, ``x0`` has the
        wrong shape or is not finite, or the output matrix or feedthrough is not a finite
        matrix of the right shape.
    """
    system = as_instance("system", system, DiscreteSystem, "a DiscreteSystem (railcar.lti.discretize)",
                         SimulationError)
    inputs = as_array("inputs", inputs, SimulationError, finite=False)
    if inputs.ndim not in (2, 3):
        raise SimulationError(f"inputs must be (samples, inputs) or (signals, samples, inputs), got shape "
                              f"{inputs.shape}")
    batched = inputs.ndim == 3
    signals = inputs if batched else inputs[np.newaxis]
    S, N, m = signals.shape
    n = system.n_states
    if system.Gamma_0.shape[1] != m:
        raise SimulationError(f"the system has {system.Gamma_0.shape[1]} inputs, the signal {m}")
    if N < 1:
        raise SimulationError("the time grid is empty")
    if chunk_length is not None and as_integer("chunk length", chunk_length, 1, SimulationError) > MAX_CHUNK_LENGTH:
        raise SimulationError(f"chunk length {chunk_length!r} must be at most {MAX_CHUNK_LENGTH} samples")
    if x0 is None:
        starts = np.zeros((S, n))
    else:
        start = as_array("x0", x0, SimulationError)
        if start.shape not in ((n,), (S, n)):
            raise SimulationError(f"x0 must have {n} states (or one row of them per signal), got shape {start.shape}")
        starts = np.array(np.broadcast_to(start, (S, n)))
    rows, feed = [], []
    if return_states:
        rows.append(np.eye(n))
        feed.append(np.zeros((n, m)))
    if output_matrix is not None:
        C = as_array("output matrix", output_matrix, SimulationError, ndim=2)
        if C.shape[1] != n:
            raise SimulationError(f"the output matrix has {C.shape[1]} columns for {n} states")
        D = np.zeros((C.shape[0], m)) if feedthrough is None else as_array("feedthrough", feedthrough,
                                                                          SimulationError, ndim=2)
        if D.shape != (C.shape[0], m):
            raise SimulationError(f"the feedthrough is {D.shape} for {C.shape[0]} outputs and {m} inputs")
        rows.append(C)
        feed.append(D)
    if not rows:
        return Propagation(None, None)
    with one_blas_thread():
        stacked = _lifted_outputs(system.Phi, system.Gamma_0, system.Gamma_1, np.vstack(rows), np.vstack(feed),
                                  signals, starts, chunk_length or default_chunk_length(n, m, sum(map(len, rows))))
    states = stacked[:, :, :n] if return_states else None
    outputs = stacked[:, :, n if return_states else 0:] if output_matrix is not None else None
    if not batched:
        states = None if states is None else states[0]
        outputs = None if outputs is None else outputs[0]
    return Propagation(states, outputs)


def _lifted_blocks(Phi: np.ndarray, G0: np.ndarray, C: np.ndarray, D: np.ndarray, L: int
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lifted matrices of ``x_(k+1) = Phi x_k + G0 w_k``, ``y_k = C x_k + D w_k`` for chunks of
    ``L`` samples: ``outputs`` ``(n + L m, L q)`` = ``[free; Toeplitz]``, the right factor of a
    chunk's row ``[s, w_0, ..., w_(L-1)]`` that gives its outputs ``y_0 .. y_(L-1)`` in time order;
    ``Phi^L``; and ``to_end`` ``(L m, n)`` = ``[(Phi^(L-1-i) G0)^T ...]``, which takes the chunk's
    inputs to their part ``Z`` of the next chunk's start ``Phi^L s + Z``."""
    m, q = G0.shape[1], C.shape[0]
    # C Phi^j and Phi^k G0 by short recurrences (a q x n and an n x m product each).
    output_powers = [C]
    for _ in range(L - 1):
        output_powers.append(output_powers[-1] @ Phi)
    input_powers = [G0]
    for _ in range(L - 1):
        input_powers.append(Phi @ input_powers[-1])
    # Block (i, j) of the Toeplitz is the Markov block C Phi^(j-1-i) G0 for i < j, the
    # feedthrough for i = j, zero below: all gathered from one stack by an index array.
    stack = np.zeros((L + 1, m, q))
    if np.any(D):
        stack[1] = D.T
    for k in range(L - 1):
        stack[k + 2] = (output_powers[k] @ G0).T
    lag = np.arange(L)[np.newaxis, :] - np.arange(L)[:, np.newaxis]  # j - i
    toeplitz = stack[np.where(lag >= 0, lag + 1, 0)].transpose(0, 2, 1, 3).reshape(L * m, L * q)
    outputs = np.vstack([np.concatenate([power.T for power in output_powers], axis=1), toeplitz])
    to_end = np.vstack([input_powers[L - 1 - i].T for i in range(L)])
    return outputs, np.linalg.matrix_power(Phi, L), to_end


def _lifted_outputs(Phi: np.ndarray, G0: np.ndarray, G1: np.ndarray, C: np.ndarray, D: np.ndarray,
                    signals: np.ndarray, starts: np.ndarray, L: int) -> np.ndarray:
    """Outputs ``(S, N, q)`` of ``x_(k+1) = Phi x_k + G0 w_k + G1 w_(k+1)``, ``y_k = C x_k + D w_k``
    by lifting into chunks of ``L`` samples (module docstring).

    A first-order hold is run in the shifted state ``xi_k = x_k - G1 w_k``, for which
    ``xi_(k+1) = Phi xi_k + (Phi G1 + G0) w_k`` and ``y_k = C xi_k + (D + C G1) w_k``: the form of a
    zero-order hold, one block-Toeplitz product fewer, the same outputs.

    Each signal's chunks are cut into ``H`` groups of ``G`` consecutive chunks (``G, H`` about
    ``sqrt(K)``); a step advances every group of every signal by one chunk. Three passes: every
    group from rest to its end (``G`` steps, keeping each chunk's own contribution ``Z_c`` to the
    next start); the group starts from those ends (:func:`_start_states`, a recurrence in
    ``Phi^(G L)``); every group again from its start, each step's products giving the outputs of
    one chunk of every group, written in place, and the next starts ``Phi^L s_c + Z_c``. The
    products stay small enough for the cache; the outputs are written once."""
    if np.any(G1):
        starts = starts - signals[:, 0] @ G1.T
        G0, D = Phi @ G1 + G0, D + C @ G1
    S, N, m = signals.shape
    n, q = Phi.shape[0], C.shape[0]
    L = max(1, min(L, N))
    K = -(-N // L)
    G = int(np.ceil(np.sqrt(K)))  # chunks per group: the steps of the first and last pass
    H = -(-K // G)  # groups per signal
    rows, total = S * H, G * H * L
    padded = np.empty((S, total, m))
    padded[:, :N] = signals
    padded[:, N:] = 0.0
    chunk_inputs = padded.reshape(rows, G, L * m)  # row s H + h, block i: chunk h G + i of signal s
    lifted, Psi, to_end = _lifted_blocks(Phi, G0, C, D, L)
    psi_t = np.ascontiguousarray(Psi.T)
    # A chunk's first half of outputs needs only its start and first half of inputs (the Toeplitz
    # is block upper triangular): one product for those, one for the rest.
    half = L // 2
    first_half = np.ascontiguousarray(lifted[:n + half * m, :half * q])
    second_half = np.ascontiguousarray(lifted[:, half * q:])
    own_ends = np.empty((G, rows, n))  # Z of the step's chunk of every group
    state, product = np.zeros((rows, n)), np.empty((rows, n))
    for i in range(G):
        np.matmul(chunk_inputs[:, i], to_end, out=own_ends[i])
        np.matmul(state, psi_t, out=product)
        np.add(product, own_ends[i], out=state)
    group_starts = _start_states(np.linalg.matrix_power(Psi, G), state.reshape(S, H, n), starts)
    outputs = np.empty((rows, G, L * q))
    work = np.empty((rows, n + L * m))  # [chunk start, chunk inputs] of the step's chunks
    state = group_starts.reshape(rows, n).copy()
    for i in range(G):
        work[:, :n] = state
        work[:, n:] = chunk_inputs[:, i]
        chunk_outputs = outputs[:, i]
        np.matmul(work[:, :n + half * m], first_half, out=chunk_outputs[:, :half * q])
        np.matmul(work, second_half, out=chunk_outputs[:, half * q:])
        np.matmul(state, psi_t, out=product)
        np.add(product, own_ends[i], out=state)
    return outputs.reshape(S, total, q)[:, :N]


def _start_states(Psi: np.ndarray, inputs: np.ndarray, first: np.ndarray) -> np.ndarray:
    """``s_0 = first``, ``s_(c+1) = Psi s_c + inputs_c``: the states ``s_0 .. s_(K-1)``, ``(S, K, n)``,
    by a plain loop (it runs over the groups of chunks, about ``sqrt(N / L)`` of them)."""
    S, K, n = inputs.shape
    out = np.empty((S, K, n))
    state, product = first.copy(), np.empty_like(first)
    psi_t = np.ascontiguousarray(Psi.T)
    for c in range(K):
        out[:, c] = state
        np.matmul(state, psi_t, out=product)
        np.add(product, inputs[:, c], out=state)
    return out


def propagate_systems(systems: Sequence[DiscreteSystem], inputs: np.ndarray,
                      output_matrices: Sequence[np.ndarray] | np.ndarray | None = None,
                      x0: np.ndarray | None = None) -> np.ndarray:
    """Outputs (or states, without ``output_matrices``) of many systems on one grid, ``(S, N, .)``.

    ``inputs`` is ``(N, m)`` (the same signal for every system) or ``(S, N, m)``;
    ``output_matrices`` one matrix for all systems or one per system. Each system runs through
    the lifted recurrence of :func:`propagate`; different systems share no products.

    Parameters
    ----------
    systems : sequence of DiscreteSystem
        The discretised systems (:func:`discretize`), ``S`` of them, with the same numbers of
        inputs (and of states without ``output_matrices``).
    inputs : numpy.ndarray of shape (N, m) or (S, N, m)
        The input samples, the same for every system or one signal per system, in the units of
        the inputs.
    output_matrices : numpy.ndarray of shape (p, n), sequence of numpy.ndarray, or None, optional
        ``C`` of the outputs ``C x`` (no feedthrough), one 2-d array for all systems or one per
        system (an entry ``None`` gives that system's states); ``None`` (the default) gives the
        states of every system.
    x0 : numpy.ndarray of shape (n,) or None, optional
        Initial state of every system, in the units of the states; ``None`` (the default) starts
        from rest.

    Returns
    -------
    numpy.ndarray of shape (S, N, p)
        The outputs (or the states, ``p = n``) of each system, stacked.

    Raises
    ------
    railcar.errors.SimulationError
        If ``systems`` is not a non-empty sequence, ``inputs`` is not an array of numbers of
        shape ``(N, m)`` or ``(S, N, m)``, ``output_matrices`` is neither a matrix nor one per
        system, :func:`propagate` refuses a system, its signal or its output matrix, or the
        systems give different numbers of states (outputs) and cannot be stacked.
    """
    if isinstance(systems, DiscreteSystem) or not isinstance(systems, Sequence) or not systems:
        raise SimulationError(f"systems must be a non-empty sequence of DiscreteSystem, got {shown(systems)}")
    inputs = as_array("inputs", inputs, SimulationError, finite=False)
    if inputs.ndim not in (2, 3) or (inputs.ndim == 3 and len(inputs) != len(systems)):
        raise SimulationError(f"inputs must be (samples, inputs) or one such signal per system ({len(systems)}), "
                              f"got shape {inputs.shape}")
    if output_matrices is None:
        matrices: list[np.ndarray | None] = [None] * len(systems)
    elif isinstance(output_matrices, np.ndarray) and output_matrices.ndim == 2:
        matrices = [output_matrices] * len(systems)
    elif isinstance(output_matrices, Sequence) and not isinstance(output_matrices, str):
        matrices = list(output_matrices)
    else:
        raise SimulationError(f"output_matrices must be a matrix or one per system, got {shown(output_matrices)}")
    if len(matrices) != len(systems):
        raise SimulationError(f"{len(matrices)} output matrices for {len(systems)} systems")
    results = []
    for index, (system, C) in enumerate(zip(systems, matrices, strict=True)):
        signal = inputs if inputs.ndim == 2 else inputs[index]
        states, outputs = propagate(system, signal, x0, output_matrix=C, return_states=C is None)
        results.append(states if C is None else outputs)
        if results[-1].shape[1] != results[0].shape[1]:
            first, this = ("states" if matrices[i] is None else "outputs" for i in (0, index))
            raise SimulationError(f"the systems must give as many columns each to be stacked: system 0 gives "
                                  f"{results[0].shape[1]} {first}, system {index} {results[-1].shape[1]} {this}")
    return np.stack(results)


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class SimulationResult:
    """A simulated response on an even grid, with named signals (python-control's
    ``TimeResponseData`` in spirit): ``time`` (N,), ``states`` (N, n), ``outputs`` (N, p),
    ``inputs`` (N, m).

    Made by :func:`simulate_linear_system` and :func:`simulate_system`; the fields are not
    checked here.

    Parameters
    ----------
    time : numpy.ndarray of shape (N,)
        The even time grid, in s.
    states : numpy.ndarray of shape (N, n)
        The states on the grid, in SI units of the states; ``(N, 0)`` when not kept.
    outputs : numpy.ndarray of shape (N, p)
        The outputs ``C x + D w`` on the grid, in SI units of the outputs.
    inputs : numpy.ndarray of shape (N, m)
        The inputs on the grid, in SI units of the inputs.
    state_names : tuple of str, optional
        One name per state column; default ``()``.
    output_names : tuple of str, optional
        One name per output column; default ``()``.
    input_names : tuple of str, optional
        One name per input column; default ``()``.
    hold : str, optional
        The input hold the simulation assumed, ``"foh"`` (the default) or ``"zoh"``.
    """

    time: np.ndarray
    states: np.ndarray = field(repr=False)
    outputs: np.ndarray = field(repr=False)
    inputs: np.ndarray = field(repr=False)
    state_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()
    hold: str = "foh"

    def output(self, name: str) -> np.ndarray:
        """An output by name.

        Parameters
        ----------
        name : str
            One of ``output_names``.

        Returns
        -------
        numpy.ndarray of shape (N,)
            The output on the grid, in its SI unit (a view of ``outputs``).

        Raises
        ------
        railcar.errors.SimulationError
            If no output has that name.
        """
        return self.outputs[:, _index(self.output_names, name, "output")]

    def state(self, name: str) -> np.ndarray:
        """A state by name.

        Parameters
        ----------
        name : str
            One of ``state_names``.

        Returns
        -------
        numpy.ndarray of shape (N,)
            The state on the grid, in its SI unit (a view of ``states``).

        Raises
        ------
        railcar.errors.SimulationError
            If no state has that name (none has when the states were not kept).
        """
        return self.states[:, _index(self.state_names, name, "state")]

    def input(self, name: str) -> np.ndarray:
        """An input by name.

        Parameters
        ----------
        name : str
            One of ``input_names``.

        Returns
        -------
        numpy.ndarray of shape (N,)
            The input on the grid, in its SI unit (a view of ``inputs``).

        Raises
        ------
        railcar.errors.SimulationError
            If no input has that name.
        """
        return self.inputs[:, _index(self.input_names, name, "input")]

    def signal(self, name: str) -> np.ndarray:
        """An output, input or state by name (in that order of precedence).

        Parameters
        ----------
        name : str
            The name of an output, an input or a state.

        Returns
        -------
        numpy.ndarray of shape (N,)
            The signal on the grid, in its SI unit (a view of the result's array).

        Raises
        ------
        railcar.errors.SimulationError
            If no output, input or state has that name.
        """
        for names, values in ((self.output_names, self.outputs), (self.input_names, self.inputs),
                              (self.state_names, self.states)):
            if name in names:
                return values[:, names.index(name)]
        raise SimulationError(f"no signal named {name!r} in this result")

    def to_csv_text(self, columns: Sequence[str] | None = None) -> str:
        """CSV text: a ``time_s`` column, then the named columns (default: outputs and inputs).

        Values are written with 10 significant digits, in SI units.

        Parameters
        ----------
        columns : sequence of str or None, optional
            Names of the signals to write (as :meth:`signal`), in order; ``None`` (the default)
            writes every output, then every input.

        Returns
        -------
        str
            The CSV text, a header row then one row per time sample, ``\\n`` line ends.

        Raises
        ------
        railcar.errors.SimulationError
            If a column names no output, input or state.
        """
        names = list(columns) if columns is not None else list(self.output_names) + list(self.input_names)
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["time_s", *names])
        data = np.column_stack([self.time] + [self.signal(name) for name in names])
        writer.writerows([f"{value:.10g}" for value in row] for row in data)
        return buffer.getvalue()

    def to_csv(self, path: str | os.PathLike[str], columns: Sequence[str] | None = None) -> None:
        """Write :meth:`to_csv_text` to ``path`` atomically.

        Through ``railcar.files.write_text``: a regular file is replaced whole or not at all,
        and ``-`` is standard output.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write, or ``"-"`` for standard output.
        columns : sequence of str or None, optional
            The signals to write, as :meth:`to_csv_text`; ``None`` (the default) writes every
            output, then every input.

        Raises
        ------
        railcar.errors.SimulationError
            If a column names no output, input or state.
        railcar.errors.ExportError
            If ``path`` is a folder, its folder does not exist, or the file cannot be written.
        """
        write_text(path, self.to_csv_text(columns))


def _index(names: Sequence[str], name: str, kind: str) -> int:
    try:
        return list(names).index(name)
    except ValueError:
        raise SimulationError(f"no {kind} named {name!r}") from None


#: A grid is even when no sample is further than this fraction of a step from ``t_0 + k dt``: the
#: rounding of ``k dt`` itself is about ``eps t`` (1e-9 of a step at t = 10 s, dt = 1 us), far below.
EVEN_GRID_RTOL = 1.0e-6


def even_step(time: np.ndarray) -> float:
    """The step of an even grid, or :class:`~railcar.errors.SimulationError` (the deviation of every
    sample from ``t_0 + k dt`` is judged relative to the step, :data:`EVEN_GRID_RTOL`)."""
    time = as_array("time", time, SimulationError)
    if time.ndim != 1 or len(time) < 2:
        raise SimulationError(f"the time grid must be one-dimensional with at least two points, got shape "
                              f"{time.shape}")
    dt = float((time[-1] - time[0]) / (len(time) - 1))
    if not dt > 0:
        raise SimulationError("the time grid must increase")
    offsets = np.arange(len(time), dtype=float)  # |t_k - (t_0 + k dt)|, in one buffer
    offsets *= dt
    offsets += time[0]
    np.subtract(time, offsets, out=offsets)
    deviation = float(np.max(np.abs(offsets, out=offsets)))
    if deviation > EVEN_GRID_RTOL * dt:
        raise SimulationError(f"the time grid must be even: a sample is {deviation / dt:.3g} steps from its place")
    return dt


def _grid_steps(duration: object, dt: object, error: type[ValidationError], step: str) -> tuple[float, float]:
    """``(duration, dt)`` in s, or ``error`` unless both are finite and positive and ``dt`` at most
    ``duration``."""
    duration = as_positive("duration", duration, "s", error)
    dt = as_positive(step, dt, "s", error)
    if dt > duration:
        raise error(f"{step} {dt!r} s must be at most the duration {duration!r} s")
    return duration, dt


def _grid_count(duration: float, dt: float) -> float:
    """The points of ``0, dt, ..., duration`` (the last at or just below ``duration``, a step short by
    rounding only still counted): a float, ``inf`` beyond what a float counts."""
    return float(np.floor(duration / dt + 1e-9) + 1)


def time_grid_samples(duration: float, dt: float, error: type[ValidationError] = SimulationError,
                      step: str = "time step") -> int:
    """The number of points of :func:`time_grid` ``(duration, dt)``, without making it (checked as it
    checks; ``error`` and ``step``, the name of ``dt``, for a caller's own words): the one formula of
    every time grid railcar simulates on.

    The count is ``floor(duration / dt + 1e-9) + 1``: a last step short of ``duration`` by rounding
    only is still counted.

    Parameters
    ----------
    duration : float
        The grid's last time, in s, finite and positive.
    dt : float
        The step, in s, finite, positive and at most ``duration``.
    error : type of railcar.errors.ValidationError, optional
        The exception class raised for a bad grid; default
        :class:`~railcar.errors.SimulationError`.
    step : str, optional
        The name of ``dt`` in error messages (e.g. a command-line option); default
        ``"time step"``.

    Returns
    -------
    int
        The number of points of the grid ``0, dt, ..., duration``.

    Raises
    ------
    railcar.errors.SimulationError
        Or ``error`` when given: if ``duration`` or ``dt`` is not a finite positive number, ``dt``
        exceeds ``duration``, or the count exceeds what a float can count.
    """
    duration, dt = _grid_steps(duration, dt, error, step)
    count = _grid_count(duration, dt)
    if not math.isfinite(count):
        raise error(f"a time grid of {duration:g} s in steps of {dt:g} s needs more samples than a float can count "
                    f"({count!r})")
    return int(count)


def time_grid(duration: float, dt: float, error: type[ValidationError] = SimulationError,
              step: str = "time step") -> np.ndarray:
    """An even grid ``0, dt, ..., duration`` in s (the last point at or just below ``duration``;
    :func:`time_grid_samples` points).

    Raises :class:`~railcar.errors.SimulationError` (or ``error``) before allocating a grid that would
    not fit in the memory available (:func:`check_samples_fit`).

    Parameters
    ----------
    duration : float
        The grid's last time, in s, finite and positive.
    dt : float
        The step, in s, finite, positive and at most ``duration``.
    error : type of railcar.errors.ValidationError, optional
        The exception class raised for a bad grid; default
        :class:`~railcar.errors.SimulationError`.
    step : str, optional
        The name of ``dt`` in error messages (e.g. a command-line option); default
        ``"time step"``.

    Returns
    -------
    numpy.ndarray of shape (N,)
        The times ``k dt``, ``k = 0 .. N - 1``, in s, with ``N`` = :func:`time_grid_samples`.

    Raises
    ------
    railcar.errors.SimulationError
        Or ``error`` when given: if ``duration`` or ``dt`` is not a finite positive number, ``dt``
        exceeds ``duration``, or the grid would not fit in the memory available (checked before
        allocating, or an allocation that fails).
    """
    duration, dt = _grid_steps(duration, dt, error, step)
    count = check_samples_fit(_grid_count(duration, dt), np.dtype(float).itemsize,
                              f"a time grid of {duration:g} s in steps of {dt:g} s", error,
                              ": shorten the duration or raise the time step")
    with out_of_memory_as(error, f"a time grid of {count} samples ({duration:g} s in steps of {dt:g} s) "
                          f"does not fit in memory ({format_bytes(8.0 * count)}): shorten the duration or raise the "
                          "time step"):
        return dt * np.arange(count)


def simulate_linear_system(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, time: np.ndarray,
                           inputs: np.ndarray, x0: np.ndarray | None = None, hold: str = "foh",
                           state_names: Sequence[str] = (), output_names: Sequence[str] = (),
                           input_names: Sequence[str] = (), return_states: bool = True) -> SimulationResult:
    """Simulate ``x_dot = A x + B w``, ``z = C x + D w`` on an even grid ``time`` (s), exactly for the hold.

    ``inputs`` has shape ``(N, m)`` with ``N = len(time)``. With ``return_states=False`` the
    result's ``states`` is empty (shape ``(N, 0)``) and only the outputs are formed.

    The system is discretised once, exactly (:func:`discretize`), and run by :func:`propagate`.

    Parameters
    ----------
    A : numpy.ndarray of shape (n, n)
        State matrix, in 1/s.
    B : numpy.ndarray of shape (n, m)
        Input matrix, in the units of the state derivative per unit of input.
    C : numpy.ndarray of shape (p, n)
        Output matrix, in the units of the outputs per unit of state.
    D : numpy.ndarray of shape (p, m)
        Feedthrough, in the units of the outputs per unit of input.
    time : numpy.ndarray of shape (N,)
        The even, increasing time grid, in s, at least two points (evenness judged relative to
        the step, ``EVEN_GRID_RTOL``).
    inputs : numpy.ndarray of shape (N, m)
        The input samples on the grid, in the units of the inputs, finite.
    x0 : numpy.ndarray of shape (n,) or None, optional
        Initial state at ``time[0]``, in the units of the states; ``None`` (the default) starts
        from rest.
    hold : str, optional
        The input hold between samples, ``"foh"`` (the default) or ``"zoh"``.
    state_names : sequence of str, optional
        Names of the states for the result, ``n`` of them or none; default ``()``.
    output_names : sequence of str, optional
        Names of the outputs for the result, ``p`` of them or none; default ``()``.
    input_names : sequence of str, optional
        Names of the inputs for the result, ``m`` of them or none; default ``()``.
    return_states : bool, optional
        Whether to keep the states; default True. Without them the result has no states and no
        state names.

    Returns
    -------
    SimulationResult
        The grid, the states, the outputs ``C x + D w``, the inputs, their names and the hold.

    Raises
    ------
    railcar.errors.SimulationError
        If ``time`` is not a finite 1-d array of at least two increasing, evenly spaced points,
        ``hold`` is not one of :data:`HOLDS`, a matrix is ``None``, not a finite 2-d array or of
        a shape that does not fit, a name list is not a sequence of names or not empty and not one
        name a signal, ``inputs`` is not ``(N, m)`` or has non-finite values, or ``x0`` has the
        wrong shape or is not finite.
    """
    time = as_array("time", time, SimulationError)
    if time.ndim != 1:
        raise SimulationError(f"the time grid must be one-dimensional, got shape {time.shape}")
    if not isinstance(hold, str) or hold not in HOLDS:
        raise SimulationError(f"unknown input hold {hold!r}; use 'foh' or 'zoh'")
    A, B, C, D = state_space_arrays(A, B, C, D, error=SimulationError)
    if B is None or C is None or D is None:
        raise SimulationError("simulate_linear_system needs the matrices A, B, C and D, got None")
    names = {}
    for label, value, count in (("state names", state_names, A.shape[0]), ("output names", output_names, C.shape[0]),
                                ("input names", input_names, B.shape[1])):
        if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
            raise SimulationError(f"{label} must be a sequence of names, got {shown(value)}")
        names[label] = tuple(value)
        if names[label] and len(names[label]) != count:  # none, or one a signal
            raise SimulationError(f"{len(names[label])} {label} for {count} {label.split()[0]}s "
                                  f"of the system: give one a signal or none, got {shown(names[label])}")
    inputs = np.atleast_2d(as_array("inputs", inputs, SimulationError, finite=False))
    if inputs.ndim != 2 or inputs.shape[1] != B.shape[1]:
        raise SimulationError(f"inputs must be (samples, {B.shape[1]}), got shape {inputs.shape}")
    if inputs.shape[0] != len(time):
        raise SimulationError(f"{inputs.shape[0]} input samples for {len(time)} times")
    dt = even_step(time)
    # min and max carry a NaN through and show an infinity: all finite without a mask the inputs' size
    if inputs.size and not (np.isfinite(inputs.min()) and np.isfinite(inputs.max())):
        raise SimulationError("the inputs contain non-finite values")
    system = discretize(A, B, dt, hold)
    states, outputs = propagate(system, inputs, x0, output_matrix=C, return_states=return_states, feedthrough=D)
    if states is None:
        states, names["state names"] = np.zeros((len(time), 0)), ()
    return SimulationResult(time, states, outputs, inputs, names["state names"], names["output names"],
                            names["input names"], hold)


def simulate_system(system: NamedSystem, time: np.ndarray, inputs: Mapping[str, np.ndarray],
                    outputs: Sequence[str] | None = None, hold: str = "foh") -> SimulationResult:
    """Simulate a :class:`~railcar.lti.named.NamedSystem` from rest on an even grid.

    ``inputs`` maps input groups to signals ``(N, width)``; the groups given are the system's
    inputs (others are zero and left out). ``outputs`` are output groups (default: all). The
    result names its outputs and inputs after the system's signals; states are not kept.

    Parameters
    ----------
    system : NamedSystem
        The system, in SI units.
    time : numpy.ndarray of shape (N,)
        The even, increasing time grid, in s, at least two points.
    inputs : mapping of str to numpy.ndarray of shape (N, width)
        Signals of the input groups, one column per name of the group, in the units of the
        inputs; groups not given are zero.
    outputs : sequence of str or None, optional
        The output groups to compute, in order; ``None`` (the default) computes all of them.
    hold : str, optional
        The input hold between samples, ``"foh"`` (the default) or ``"zoh"``.

    Returns
    -------
    SimulationResult
        The grid, the outputs and inputs with the system's signal names, and no states.

    Raises
    ------
    railcar.errors.SimulationError
        If ``system`` is not a :class:`~railcar.lti.named.NamedSystem`, ``inputs`` is not a
        mapping, ``outputs`` is not a sequence of groups, an input signal is not an array of
        shape ``(N, width)`` or has non-finite values, or :func:`simulate_linear_system` refuses
        the grid or the hold.
    railcar.errors.SignalError
        If an input or output group is not a group of the system.
    """
    system = as_instance("system", system, NamedSystem, "a NamedSystem", SimulationError)
    if not isinstance(inputs, Mapping):
        raise SimulationError(f"inputs must map input groups to signals, got {shown(inputs)}")
    if outputs is not None and (isinstance(outputs, str) or not isinstance(outputs, Sequence)):
        raise SimulationError(f"outputs must be a sequence of output groups, got {shown(outputs)}")
    time = as_array("time", time, SimulationError)
    if time.ndim != 1:
        raise SimulationError(f"the time grid must be one-dimensional, got shape {time.shape}")
    groups = tuple(inputs)
    names = tuple(outputs) if outputs is not None else system.output_groups
    A, B, C, D, input_names, output_names = system.matrices(groups, names)
    signals = []
    for g in groups:
        signal = as_array(f"input {g!r}", inputs[g], SimulationError, finite=False)
        width = len(system.input_names[g])
        if signal.shape != (len(time), width):
            raise SimulationError(f"input {g!r} must be (samples, {width}) = ({len(time)}, {width}), got shape "
                                  f"{signal.shape}")
        signals.append(signal)
    signal = np.hstack(signals) if groups else np.zeros((len(time), 0))
    return simulate_linear_system(A, B, C, D, time, signal, hold=hold, output_names=output_names,
                                  input_names=input_names, return_states=False)
