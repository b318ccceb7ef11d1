"""railcar: lateral dynamics and robust active control of a two-bogie railway car.

Implements the system of Cavallo, Natale and Capasso, "Robust output feedback
control for the lateral dynamics of a railway car": the 17-DOF / 34-state linear
lateral model (Section 2), its analysis, and the paper's sliding-manifold output
feedback (Section 3, Theorem 1) as a left matrix fraction and a state-space
realisation, and the paper's experiment (Section 4) with an exact simulation
engine. Units are SI throughout the API (speeds in m/s); the command line
takes km/h.

The package follows the pipeline, each stage importing only from the ones before it:
:mod:`railcar.vehicle` -> :mod:`railcar.dynamics` -> :mod:`railcar.controllers` ->
:mod:`railcar.excitation` -> :mod:`railcar.evaluation` -> :mod:`railcar.studies` ->
:mod:`railcar.output` -> :mod:`railcar.cli`, on the railcar-agnostic :mod:`railcar.lti` and
:mod:`railcar.errors`, :mod:`railcar.units`, :mod:`railcar.files`. The names below are the ones a
user needs; every subpackage lists the rest in its own ``__all__``.

>>> import railcar
>>> vehicle = railcar.VehicleParameters.default()
>>> plant = railcar.build_plant(vehicle, 300 / 3.6, sensors="bogie")
>>> railcar.relative_degree(plant).rho
4
>>> controller = railcar.SlidingManifoldDesigner().design(plant)
>>> controller.rho, controller.order, controller.decentralised
(4, 16, False)
"""

from importlib.metadata import version as _installed_version
from typing import TYPE_CHECKING

from .lazy import lazy_names

#: The installed package's version (its metadata, set in pyproject.toml; ``railcar --version``).
__version__ = _installed_version("railcar")

if TYPE_CHECKING:  # what the names are, for type checkers and editors; at run time they load lazily
    from .controllers import (
        Controller,
        Designer,
        DigitalImplementation,
        PassiveController,
        PassiveDesigner,
        SlidingManifoldController,
        SlidingManifoldDesigner,
        simulate_digital_loop,
    )
    from .dynamics import (
        RailcarPlant,
        analyse_plant,
        analyse_stability,
        build_plant,
        critical_speed,
        invariant_zeros,
        modal_analysis,
        relative_degree,
        wheelset_delays,
    )
    from .errors import RailcarError
    from .excitation import BandLimitedNoise, GustPulse, SineSweep, StepDisturbance, wheelset_signals
    from .lti import LeftMatrixFraction, LinearPlant, StateSpaceRealization, simulate_system, time_grid
    from .output import export_controller, export_plant, write_reproduction
    from .studies import ExperimentConfig, ExperimentResult, run_paper_experiment
    from .units import KMH_PER_M_S
    from .vehicle import VehicleParameters, bundled_vehicle_names, load_vehicle

#: Where each name of the curated API lives. They are imported on first use (PEP 562), so that
#: ``import railcar.cli`` is quick and the command line can catch Ctrl-C from its first moment.
_LOCATIONS: dict[str, str] = {
    "BandLimitedNoise": "excitation",
    "Controller": "controllers",
    "Designer": "controllers",
    "DigitalImplementation": "controllers",
    "ExperimentConfig": "studies",
    "ExperimentResult": "studies",
    "GustPulse": "excitation",
    "KMH_PER_M_S": "units",
    "LeftMatrixFraction": "lti",
    "LinearPlant": "lti",
    "PassiveController": "controllers",
    "PassiveDesigner": "controllers",
    "RailcarError": "errors",
    "RailcarPlant": "dynamics",
    "SineSweep": "excitation",
    "SlidingManifoldController": "controllers",
    "SlidingManifoldDesigner": "controllers",
    "StateSpaceRealization": "lti",
    "StepDisturbance": "excitation",
    "VehicleParameters": "vehicle",
    "analyse_plant": "dynamics",
    "analyse_stability": "dynamics",
    "build_plant": "dynamics",
    "bundled_vehicle_names": "vehicle",
    "critical_speed": "dynamics",
    "export_controller": "output",
    "export_plant": "output",
    "invariant_zeros": "dynamics",
    "load_vehicle": "vehicle",
    "modal_analysis": "dynamics",
    "relative_degree": "dynamics",
    "run_paper_experiment": "studies",
    "simulate_digital_loop": "controllers",
    "simulate_system": "lti",
    "time_grid": "lti",
    "wheelset_delays": "dynamics",
    "wheelset_signals": "excitation",
    "write_reproduction": "output",
}


__all__ = [
    "KMH_PER_M_S",
    "BandLimitedNoise",
    "Controller",
    "Designer",
    "DigitalImplementation",
    "ExperimentConfig",
    "ExperimentResult",
    "GustPulse",
    "LeftMatrixFraction",
    "LinearPlant",
    "PassiveController",
    "PassiveDesigner",
    "RailcarError",
    "RailcarPlant",
    "SineSweep",
    "SlidingManifoldController",
    "SlidingManifoldDesigner",
    "StateSpaceRealization",
    "StepDisturbance",
    "VehicleParameters",
    "analyse_plant",
    "analyse_stability",
    "build_plant",
    "bundled_vehicle_names",
    "critical_speed",
    "export_controller",
    "export_plant",
    "invariant_zeros",
    "load_vehicle",
    "modal_analysis",
    "relative_degree",
    "run_paper_experiment",
    "simulate_digital_loop",
    "simulate_system",
    "time_grid",
    "wheelset_delays",
    "wheelset_signals",
    "write_reproduction",
]

__getattr__, __dir__ = lazy_names(__name__, _LOCATIONS)
