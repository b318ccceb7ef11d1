"""railcar: lateral dynamics and robust active control of a two-bogie railway car.

Implements the system of Cavallo, Natale and Capasso, "Robust output feedback
control for the lateral dynamics of a railway car": the 17-DOF / 34-state linear
lateral model (Section 2), its analysis, and the paper's sliding-manifold output
feedback (Section 3, Theorem 1) as a left matrix fraction and a state-space
realisation, and the paper's experiment (Section 4) with an exact simulation
engine. Units are SI throughout the API (speeds in m/s); the command line
takes km/h.

>>> import railcar
>>> vehicle = railcar.VehicleParameters.default()
>>> plant = railcar.build_plant(vehicle, 300 / 3.6, sensors="bogie")
>>> railcar.relative_degree(plant).rho
4
>>> controller = railcar.SlidingManifoldDesigner().design(plant)
>>> controller.rho, controller.controller_order, controller.decentralised
(4, 16, False)
"""

from .analysis import (
    Mode,
    RelativeDegree,
    controllability_margin,
    invariant_zeros,
    is_controllable,
    is_minimum_phase,
    is_observable,
    least_stable_mode,
    markov_parameters,
    max_real_eigenvalue,
    modal_analysis,
    observability_margin,
    relative_degree,
    relative_degree_of,
    transmission_zeros,
)
from .closed_loop import ClosedLoop, close_loop
from .design import (
    AssumptionCheck,
    AssumptionReport,
    SlidingManifoldController,
    SlidingManifoldDesigner,
    design_sliding_controller,
    eps_for_separation,
    max_stable_eps,
)
from .digital import DigitalImplementation, DigitalImplementationError, simulate_digital_loop
from .disturbances import BandLimitedNoise, GustPulse, SineSweep, StepDisturbance, wheelset_signals
from .errors import (
    AnalysisError,
    AssumptionError,
    DesignError,
    ExportError,
    NonMinimumPhaseError,
    NotControllableError,
    NotHurwitzError,
    NotObservableError,
    OrderError,
    ParameterError,
    RailcarError,
    RelativeDegreeError,
    SensorLayoutError,
    SingularMarkovParameterError,
    SpeedError,
    UnmatchedDisturbanceError,
    UnstableDesignError,
)
from .experiment import ExperimentConfig, ExperimentResult, run_paper_experiment, simulation_loop
from .export import controller_to_dict, export_controller, export_plant, plant_to_dict
from .fraction import FractionError, LeftMatrixFraction, StateSpaceRealization
from .manifold import TimeVaryingManifold, manifold_coefficients
from .metrics import run_metrics
from .model import DOF_NAMES, LateralModel, SuspensionElement, assemble_lateral_model, suspension_elements
from .parameters import PARAMETER_SPECS, VehicleParameters, bundled_vehicle_names, load_vehicle
from .plant import PERFORMANCE_OUTPUTS, STATE_NAMES, LinearPlant, RailcarPlant, build_plant
from .sensors import SensorLayout, sensor_layout
from .simulation import (
    DiscreteSystem,
    SimulationError,
    SimulationResult,
    discretize,
    propagate,
    simulate_linear_system,
    time_grid,
)
from .stability import CriticalSpeed, critical_speed, stability_sweep

__all__ = [
    "DOF_NAMES",
    "PARAMETER_SPECS",
    "PERFORMANCE_OUTPUTS",
    "STATE_NAMES",
    "AnalysisError",
    "AssumptionCheck",
    "AssumptionError",
    "AssumptionReport",
    "BandLimitedNoise",
    "ClosedLoop",
    "CriticalSpeed",
    "DesignError",
    "DigitalImplementation",
    "DigitalImplementationError",
    "DiscreteSystem",
    "ExperimentConfig",
    "ExperimentResult",
    "ExportError",
    "FractionError",
    "GustPulse",
    "LateralModel",
    "LeftMatrixFraction",
    "LinearPlant",
    "Mode",
    "NonMinimumPhaseError",
    "NotControllableError",
    "NotHurwitzError",
    "NotObservableError",
    "OrderError",
    "ParameterError",
    "RailcarError",
    "RailcarPlant",
    "RelativeDegree",
    "RelativeDegreeError",
    "SensorLayout",
    "SensorLayoutError",
    "SimulationError",
    "SimulationResult",
    "SineSweep",
    "SingularMarkovParameterError",
    "SlidingManifoldController",
    "SlidingManifoldDesigner",
    "SpeedError",
    "StateSpaceRealization",
    "StepDisturbance",
    "SuspensionElement",
    "TimeVaryingManifold",
    "UnmatchedDisturbanceError",
    "UnstableDesignError",
    "VehicleParameters",
    "assemble_lateral_model",
    "build_plant",
    "bundled_vehicle_names",
    "close_loop",
    "controllability_margin",
    "controller_to_dict",
    "critical_speed",
    "design_sliding_controller",
    "discretize",
    "eps_for_separation",
    "export_controller",
    "export_plant",
    "invariant_zeros",
    "is_controllable",
    "is_minimum_phase",
    "is_observable",
    "least_stable_mode",
    "load_vehicle",
    "manifold_coefficients",
    "markov_parameters",
    "max_real_eigenvalue",
    "max_stable_eps",
    "modal_analysis",
    "observability_margin",
    "plant_to_dict",
    "propagate",
    "relative_degree",
    "relative_degree_of",
    "run_metrics",
    "run_paper_experiment",
    "sensor_layout",
    "simulate_digital_loop",
    "simulate_linear_system",
    "simulation_loop",
    "stability_sweep",
    "suspension_elements",
    "time_grid",
    "transmission_zeros",
    "wheelset_signals",
]
