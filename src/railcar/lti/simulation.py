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
    """

    Phi: np.ndarray
    Gamma_0: np.ndarray
    Gamma_1: np.ndarray
    dt: float
    hold: str

    @property
    def n_states(self) -> int:
        return self.Phi.shape[0]


def discretize(A: np.ndarray, B: np.ndarray, dt: float, hold: str = "foh") -> DiscreteSystem:
    """Exact discretisation on a step ``dt`` (s) by one matrix exponential of an augmented matrix.

    ``zoh``: ``expm([[A, B], [0, 0]] dt) = [[Phi, Gamma], [0, I]]``.
    ``foh``: ``expm([[A dt, B dt, 0], [0, 0, I], [0, 0, 0]])`` has ``Phi``, ``Gamma_0 + Gamma_1``
    and ``Gamma_1 = (1/dt) int_0^dt e^(A (dt - tau)) B tau d tau`` in its first block row.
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
    asked for (a tuple: ``states, outputs = propagate(...)``)."""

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
    return np.stack(results)


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class SimulationResult:
    """A simulated response on an even grid, with named signals (python-control's
    ``TimeResponseData`` in spirit): ``time`` (N,), ``states`` (N, n), ``outputs`` (N, p),
    ``inputs`` (N, m)."""

    time: np.ndarray
    states: np.ndarray = field(repr=False)
    outputs: np.ndarray = field(repr=False)
    inputs: np.ndarray = field(repr=False)
    state_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()
    hold: str = "foh"

    def output(self, name: str) -> np.ndarray:
        return self.outputs[:, _index(self.output_names, name, "output")]

    def state(self, name: str) -> np.ndarray:
        return self.states[:, _index(self.state_names, name, "state")]

    def input(self, name: str) -> np.ndarray:
        return self.inputs[:, _index(self.input_names, name, "input")]

    def signal(self, name: str) -> np.ndarray:
        """An output, input or state by name (in that order of precedence)."""
        for names, values in ((self.output_names, self.outputs), (self.input_names, self.inputs),
                              (self.state_names, self.states)):
            if name in names:
                return values[:, names.index(name)]
        raise SimulationError(f"no signal named {name!r} in this result")

    def to_csv_text(self, columns: Sequence[str] | None = None) -> str:
        """CSV text: a ``time_s`` column, then the named columns (default: outputs and inputs)."""
        names = list(columns) if columns is not None else list(self.output_names) + list(self.input_names)
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(["time_s", *names])
        data = np.column_stack([self.time] + [self.signal(name) for name in names])
        writer.writerows([f"{value:.10g}" for value in row] for row in data)
        return buffer.getvalue()

    def to_csv(self, path: str | os.PathLike[str], columns: Sequence[str] | None = None) -> None:
        """Write :meth:`to_csv_text` to ``path`` atomically."""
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
    every time grid railcar simulates on."""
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
    not fit in the memory available (:func:`check_samples_fit`)."""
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
    for label, value in (("state names", state_names), ("output names", output_names), ("input names", input_names)):
        if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
            raise SimulationError(f"{label} must be a sequence of names, got {shown(value)}")
        names[label] = tuple(value)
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
