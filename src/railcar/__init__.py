"""railcar: lateral dynamics and robust active control of a two-bogie railway car.

Implements the system of Cavallo, Natale and Capasso, "Robust output feedback
control for the lateral dynamics of a railway car": the 17-DOF / 34-state linear
lateral model (Section 2) and its analysis. Units are SI throughout the API
(speeds in m/s); the command line takes km/h.

>>> import railcar
>>> vehicle = railcar.VehicleParameters.default()
>>> plant = railcar.build_plant(vehicle, 300 / 3.6, sensors="bogie")
>>> railcar.relative_degree(plant).rho
4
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
from .errors import (
    AnalysisError,
    ExportError,
    ParameterError,
    RailcarError,
    RelativeDegreeError,
    SensorLayoutError,
    SpeedError,
)
from .export import export_plant, plant_to_dict
from .model import DOF_NAMES, LateralModel, SuspensionElement, assemble_lateral_model, suspension_elements
from .parameters import PARAMETER_SPECS, VehicleParameters, bundled_vehicle_names, load_vehicle
from .plant import PERFORMANCE_OUTPUTS, STATE_NAMES, RailcarPlant, build_plant
from .sensors import SensorLayout, sensor_layout
from .stability import CriticalSpeed, critical_speed, stability_sweep

__all__ = [
    "DOF_NAMES", "PARAMETER_SPECS", "PERFORMANCE_OUTPUTS", "STATE_NAMES",
    "AnalysisError", "CriticalSpeed", "ExportError", "LateralModel", "Mode", "ParameterError",
    "RailcarError", "RailcarPlant", "RelativeDegree", "RelativeDegreeError", "SensorLayout",
    "SensorLayoutError", "SpeedError", "SuspensionElement", "VehicleParameters",
    "assemble_lateral_model", "build_plant", "bundled_vehicle_names", "controllability_margin",
    "critical_speed", "export_plant", "invariant_zeros", "is_controllable", "is_minimum_phase",
    "is_observable", "least_stable_mode", "load_vehicle", "markov_parameters", "max_real_eigenvalue",
    "modal_analysis", "observability_margin", "plant_to_dict", "relative_degree", "relative_degree_of",
    "sensor_layout", "stability_sweep", "suspension_elements", "transmission_zeros",
]
