"""Linear systems, railcar-agnostic: balancing, structure (zeros, Markov parameters, PBH),
polynomial matrices and left matrix fractions, named state-space systems, output feedback,
exact discretisation and simulation.

Nothing here knows about railway vehicles; every function is tested on textbook systems.
"""

from .balance import balance_state_space, balance_system_matrix
from .fraction import LeftMatrixFraction
from .interconnect import NOISE_GROUP, feedback
from .margins import DiskMargin, LoopMargins, delay_margin, disk_margin, loop_at_a_time, scalar_margins
from .named import NamedSystem
from .plant import LinearPlant, Plant
from .polynomial import determinant_roots, polynomial_from_roots
from .reduction import BalancedTruncation, balanced_truncation
from .simulation import (
    HOLDS,
    DiscreteSystem,
    Propagation,
    SimulationResult,
    discretize,
    propagate,
    propagate_systems,
    simulate_linear_system,
    simulate_system,
    time_grid,
    time_grid_samples,
)
from .statespace import StateSpaceRealization, static_gain
from .structure import (
    RelativeDegree,
    controllability_margin,
    equilibrated_condition_number,
    in_open_left_half_plane,
    invariant_zeros_of,
    marginal_tolerance,
    markov_parameters,
    observability_margin,
    relative_degree_of,
    spectral_abscissa,
    stability_class,
)

__all__ = [
    "HOLDS",
    "NOISE_GROUP",
    "BalancedTruncation",
    "DiscreteSystem",
    "DiskMargin",
    "LeftMatrixFraction",
    "LinearPlant",
    "LoopMargins",
    "NamedSystem",
    "Plant",
    "Propagation",
    "RelativeDegree",
    "SimulationResult",
    "StateSpaceRealization",
    "balance_state_space",
    "balance_system_matrix",
    "balanced_truncation",
    "controllability_margin",
    "delay_margin",
    "determinant_roots",
    "discretize",
    "disk_margin",
    "equilibrated_condition_number",
    "feedback",
    "in_open_left_half_plane",
    "invariant_zeros_of",
    "loop_at_a_time",
    "marginal_tolerance",
    "markov_parameters",
    "observability_margin",
    "polynomial_from_roots",
    "propagate",
    "propagate_systems",
    "relative_degree_of",
    "scalar_margins",
    "simulate_linear_system",
    "simulate_system",
    "spectral_abscissa",
    "stability_class",
    "static_gain",
    "time_grid",
    "time_grid_samples",
]
