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

The recurrence is the hot loop. :func:`propagate` splits the grid into ``K`` chunks of ``L``
steps and advances all chunks together, so each step is one matrix-matrix product (BLAS 3)
instead of ``K`` matrix-vector products driven from Python:

1. the chunk-end responses from rest are one product ``Z = [Phi^(L-1-j) Gamma]_j  W`` of the
   stacked input blocks;
2. the chunk start states follow sequentially, ``s_(c+1) = Phi^L s_c + Z_c`` (K small steps);
3. all chunks are advanced from their true starts, one product per step
   ``[x_(j+1); y_j] = [[Phi, Gamma_0, Gamma_1], [C, D, 0]] [x_j; w_j; w_(j+1)]`` that gives the
   next states and the outputs at once; the chunk columns are split between two threads.

The arithmetic is that of the plain recurrence regrouped; ``benchmarks/simulation.py`` compares
it with ``control.forced_response`` and ``scipy.signal.lsim`` on the same work. Batches of input
signals for one system are more columns of the same products; batches of systems use stacked
products.
"""

from __future__ import annotations

import csv
import io
import itertools
import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from threadpoolctl import ThreadpoolController

from .errors import RailcarError
from .files import write_text_atomically

HOLDS = ("foh", "zoh")

#: Below this many chunk columns per thread the recurrence runs in one thread.
MIN_COLUMNS_PER_THREAD = 64
#: Threads that share the recurrence's columns (the machines this runs on have 2 cores).
RECURRENCE_THREADS = 2

_POOL: ThreadPoolExecutor | None = None
_BLAS: ThreadpoolController | None = None


def _pool_and_blas() -> tuple[ThreadPoolExecutor, ThreadpoolController]:
    """A process-wide worker pool and BLAS controller, made once (both are costly to make)."""
    global _POOL, _BLAS
    if _POOL is None:
        _POOL = ThreadPoolExecutor(max_workers=RECURRENCE_THREADS, thread_name_prefix="railcar-recurrence")
        _BLAS = ThreadpoolController()
    return _POOL, _BLAS


class SimulationError(RailcarError, ValueError):
    """A simulation that cannot be run as asked (grid, shapes, hold)."""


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
    """Exact discretisation by one matrix exponential of an augmented matrix.

    ``zoh``: ``expm([[A, B], [0, 0]] dt) = [[Phi, Gamma], [0, I]]``.
    ``foh``: ``expm([[A dt, B dt, 0], [0, 0, I], [0, 0, 0]])`` has ``Phi``, ``Gamma_0 + Gamma_1``
    and ``Gamma_1 = (1/dt) int_0^dt e^(A (dt - tau)) B tau d tau`` in its first block row.
    """
    if not (np.isfinite(dt) and dt > 0):
        raise SimulationError(f"time step must be finite and positive, got {dt!r}")
    if hold not in HOLDS:
        raise SimulationError(f"unknown input hold {hold!r}; use 'foh' or 'zoh'")
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    n, m = B.shape
    # Balance A by a diagonal similarity of powers of two (exact) before the exponential:
    # scaling and squaring is far more accurate on a balanced matrix; the result is mapped back.
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A = A * scale[np.newaxis, :] / scale[:, np.newaxis]
    B = B / scale[:, np.newaxis]

    def unbalance(phi: np.ndarray, *gammas: np.ndarray) -> tuple[np.ndarray, ...]:
        return (phi * scale[:, np.newaxis] / scale[np.newaxis, :],
                *(gamma * scale[:, np.newaxis] for gamma in gammas))

    if hold == "zoh":
        augmented = np.zeros((n + m, n + m))
        augmented[:n, :n], augmented[:n, n:] = A * dt, B * dt
        exponential = scipy.linalg.expm(augmented)
        phi, gamma = unbalance(exponential[:n, :n], exponential[:n, n:])
        return DiscreteSystem(phi, gamma, np.zeros((n, m)), dt, hold)
    augmented = np.zeros((n + 2 * m, n + 2 * m))
    augmented[:n, :n], augmented[:n, n:n + m] = A * dt, B * dt
    augmented[n:n + m, n + m:] = np.eye(m)
    exponential = scipy.linalg.expm(augmented)
    gamma_1 = exponential[:n, n + m:]
    phi, gamma_0, gamma_1 = unbalance(exponential[:n, :n], exponential[:n, n:n + m] - gamma_1, gamma_1)
    return DiscreteSystem(phi, gamma_0, gamma_1, dt, hold)


#: Columns (chunks times signals) that one step of the recurrence should advance: wide enough
#: for BLAS to run near its peak and for two threads to share, yet leaving the sequential
#: start-state pass (one small product per chunk) cheap. Measured on 2 cores, 50 states.
TARGET_COLUMNS = 800


def default_chunk_length(samples: int, signals: int = 1) -> int:
    """Chunk length L such that about :data:`TARGET_COLUMNS` columns advance per step."""
    chunks = max(1, TARGET_COLUMNS // max(1, signals))
    return max(1, -(-samples // chunks))


def propagate(system: DiscreteSystem, inputs: np.ndarray, x0: np.ndarray | None = None,
              output_matrix: np.ndarray | None = None, return_states: bool = True,
              chunk_length: int | None = None, feedthrough: np.ndarray | None = None
              ) -> tuple[np.ndarray | None, np.ndarray | None]:
    """States ``(N, n)`` and outputs ``C x + D w`` ``(N, p)`` on the grid for inputs ``(N, m)``.

    ``inputs`` may also be ``(S, N, m)``: ``S`` signals for the same system, advanced in the
    same products; results are then ``(S, N, .)``. Outputs are formed inside the loop (p is
    usually much smaller than n); states are put into time order only when ``return_states``.
    Returns ``(states or None, outputs or None)``.
    """
    inputs = np.asarray(inputs, dtype=float)
    batched = inputs.ndim == 3
    signals = inputs if batched else inputs[np.newaxis]
    S, N, m = signals.shape
    n = system.n_states
    if system.Gamma_0.shape[1] != m:
        raise SimulationError(f"the system has {system.Gamma_0.shape[1]} inputs, the signal {m}")
    if N < 1:
        raise SimulationError("the time grid is empty")
    starts = np.zeros((S, n)) if x0 is None else np.broadcast_to(np.asarray(x0, dtype=float), (S, n))
    C = None if output_matrix is None else np.asfortranarray(output_matrix, dtype=float)
    D = None if feedthrough is None or C is None or not np.any(feedthrough) else np.asarray(feedthrough, float)
    # K chunks of L steps cover the N output times 0 .. N - 1 (chunk c, step j is time c L + j);
    # steps past the grid see zero input and, by causality, change nothing before them.
    L = max(1, min(chunk_length or default_chunk_length(N, S), N))
    K = -(-N // L)
    total = K * L
    padded = np.zeros((S, total + 1, m))
    padded[:, :N] = signals
    # Inputs of step j of chunk c (times cL + j and cL + j + 1), laid out (L, K S, 2m) so that
    # pairs[j].T is a Fortran-ordered (2m, K S) block that BLAS takes without a copy;
    # column index c * S + signal.
    pairs = np.empty((L, K * S, 2 * m))
    for part, offset in ((slice(0, m), 0), (slice(m, 2 * m), 1)):
        block = padded[:, offset:offset + total].reshape(S, K, L, m)
        pairs[:, :, part] = block.transpose(2, 1, 0, 3).reshape(L, K * S, m)
    gamma = np.hstack([system.Gamma_0, system.Gamma_1])
    # 1. chunk-end responses from rest: Z = sum_j Phi^(L-1-j) Gamma pairs_j.
    weights = np.empty((n, L, 2 * m))
    power_gamma = gamma.copy()
    for j in range(L - 1, -1, -1):
        weights[:, j, :] = power_gamma
        power_gamma = system.Phi @ power_gamma
    from_rest = weights.reshape(n, L * 2 * m) @ pairs.transpose(0, 2, 1).reshape(L * 2 * m, K * S)
    # 2. chunk start states, sequentially.
    phi_L = np.linalg.matrix_power(system.Phi, L)
    chunk_starts = np.empty((n, K * S))
    state = starts.T.copy()
    for c in range(K):
        chunk_starts[:, c * S:(c + 1) * S] = state
        state = phi_L @ state + from_rest[:, c * S:(c + 1) * S]
    # 3. all chunks from their true starts, one product per step:
    #    [x_(j+1); y_j] = [[Phi, Gamma_0, Gamma_1], [C, D, 0]] [x_j; w_j; w_(j+1)].
    p = 0 if C is None else C.shape[0]
    stacked = np.zeros((n + p, n + 2 * m))
    stacked[:n, :n], stacked[:n, n:] = system.Phi, gamma
    if C is not None:
        stacked[n:, :n] = C
        if D is not None:
            stacked[n:, n:n + m] = D
    state_chunks = np.empty((L, K * S, n)) if return_states else None
    output_chunks = np.empty((L, K * S, p)) if C is not None else None
    columns = K * S
    parts = min(RECURRENCE_THREADS, max(1, columns // MIN_COLUMNS_PER_THREAD))
    edges = np.linspace(0, columns, parts + 1).astype(int)
    blocks = [slice(int(a), int(b)) for a, b in itertools.pairwise(edges)]

    def advance(block: slice) -> None:
        width = block.stop - block.start
        operand = np.empty((n + 2 * m, width))
        operand[:n] = chunk_starts[:, block]
        result = np.empty((n + p, width))
        for j in range(L):
            if state_chunks is not None:
                state_chunks[j, block] = operand[:n].T
            operand[n:] = pairs[j, block].T
            np.matmul(stacked, operand, out=result)
            operand[:n] = result[:n]
            if output_chunks is not None:
                output_chunks[j, block] = result[n:].T

    if len(blocks) == 1:
        advance(blocks[0])
    else:
        # The chunks are independent in this pass: each thread advances its own columns with
        # single-threaded BLAS (matmul releases the GIL), rather than one thread calling a
        # multi-threaded BLAS on products too small to split well.
        pool, blas = _pool_and_blas()
        with blas.limit(limits=1, user_api="blas"):
            list(pool.map(advance, blocks))

    def time_ordered(chunks: np.ndarray, width: int) -> np.ndarray:
        # One copy from chunk order into time order; the padding past N stays out of view.
        result = np.empty((S, total, width))
        result.reshape(S, K, L, width)[...] = chunks.reshape(L, K, S, width).transpose(2, 1, 0, 3)
        result = result[:, :N]
        return result if batched else result[0]

    states = time_ordered(state_chunks, n) if state_chunks is not None else None
    outputs = time_ordered(output_chunks, C.shape[0]) if output_chunks is not None else None
    return states, outputs


def propagate_systems(systems: Sequence[DiscreteSystem], inputs: np.ndarray,
                      output_matrices: Sequence[np.ndarray] | np.ndarray | None = None,
                      x0: np.ndarray | None = None) -> np.ndarray:
    """Outputs (or states, without ``output_matrices``) of many systems on one grid, ``(S, N, .)``.

    ``inputs`` is ``(N, m)`` (the same signal for every system) or ``(S, N, m)``. Each system runs
    through the chunked recurrence of :func:`propagate`; different systems share no products.
    """
    inputs = np.asarray(inputs, dtype=float)
    results = []
    for index, system in enumerate(systems):
        signal = inputs if inputs.ndim == 2 else inputs[index]
        C = None
        if output_matrices is not None:
            C = output_matrices[index] if np.ndim(output_matrices) == 3 or isinstance(output_matrices, list) \
                else output_matrices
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
        write_text_atomically(path, self.to_csv_text(columns))


def _index(names: Sequence[str], name: str, kind: str) -> int:
    try:
        return list(names).index(name)
    except ValueError:
        raise SimulationError(f"no {kind} named {name!r}") from None


def time_grid(duration: float, dt: float) -> np.ndarray:
    """An even grid ``0, dt, ..., duration`` (the last point at or just below ``duration``)."""
    if not (np.isfinite(duration) and duration > 0):
        raise SimulationError(f"duration must be finite and positive, got {duration!r}")
    if not (np.isfinite(dt) and 0 < dt <= duration):
        raise SimulationError(f"time step must be positive and at most the duration, got {dt!r}")
    count = int(np.floor(duration / dt + 1e-9)) + 1
    return dt * np.arange(count)


def simulate_linear_system(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, time: np.ndarray,
                           inputs: np.ndarray, x0: np.ndarray | None = None, hold: str = "foh",
                           state_names: Sequence[str] = (), output_names: Sequence[str] = (),
                           input_names: Sequence[str] = (), return_states: bool = True) -> SimulationResult:
    """Simulate ``x_dot = A x + B w``, ``z = C x + D w`` on an even grid, exactly for the hold.

    ``inputs`` has shape ``(N, m)`` with ``N = len(time)``. With ``return_states=False`` the
    result's ``states`` is empty (shape ``(N, 0)``) and only the outputs are formed.
    """
    time = np.asarray(time, dtype=float)
    inputs = np.atleast_2d(np.asarray(inputs, dtype=float))
    if inputs.shape[0] != len(time):
        raise SimulationError(f"{inputs.shape[0]} input samples for {len(time)} times")
    steps = np.diff(time)
    if len(time) < 2 or not np.allclose(steps, steps[0], rtol=1e-9, atol=0):
        raise SimulationError("the time grid must be even and have at least two points")
    if not np.all(np.isfinite(inputs)):
        raise SimulationError("the inputs contain non-finite values")
    system = discretize(A, B, float(steps[0]), hold)
    states, outputs = propagate(system, inputs, x0, output_matrix=np.asarray(C, dtype=float),
                                return_states=return_states, feedthrough=np.asarray(D, dtype=float))
    if states is None:
        states, state_names = np.zeros((len(time), 0)), ()
    return SimulationResult(time, states, outputs, inputs, tuple(state_names), tuple(output_names),
                            tuple(input_names), hold)
