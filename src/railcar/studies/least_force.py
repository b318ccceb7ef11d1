"""The least force that stabilises each uncertain car on a track: what any controller needs.

For each car of the uncertainty model's seeded sample (the same cars as ``railcar robustness``'s,
for the same samples, seed and method), :func:`railcar.controllers.track_design.least_stabilising_force`
on the plant with the hardware's actuators at the speed: the rms force below which no linear
time-invariant controller with these sensors, this sensor noise and this input delay keeps that car
stable on the track. Set against the force budget of the hardware (the rms whose Gaussian force sits
at the limit at most 1 % of the time, :func:`~railcar.controllers.track_design.force_budget_n`), it
says on how many cars stability is beyond the hardware for every controller: a controller "stable" on
such a car in the linear judgement is stable only with more force than the actuators can give for
99 % of the time, so the share of cars over the budget bounds the share any controller can be
stable on through the hardware.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..controllers.sampled import sensor_noise_levels
from ..controllers.track_design import LeastStabilisingForce, force_budget_n, least_stabilising_force
from ..dynamics import PAPER_SPEED_M_S, build_plant
from ..errors import DesignError, ExperimentError
from ..evaluation import DEFAULT_HARDWARE, Hardware
from ..excitation.track import DEFAULT_TRACK, track_spectrum
from ..parallel import run_tasks
from ..units import as_integer, as_speed, m_s_to_kmh
from ..vehicle import VehicleParameters, load_uncertainty
from .designs import track_design

__all__ = ["LeastForceConfig", "LeastForceResult", "least_force_over_cars"]


@dataclass(frozen=True)
class LeastForceConfig:
    """Which cars (``samples`` of the uncertainty model ``uncertainty`` by ``method``, ``seed``), on
    which track and layout, at which speed (m/s), on which hardware."""

    samples: int = 1000
    seed: int = 0
    method: str = "latin-hypercube"
    uncertainty: str | None = None
    layout: str = "wheelset"
    track: str = DEFAULT_TRACK
    speed_m_s: float = PAPER_SPEED_M_S
    hardware: Hardware = DEFAULT_HARDWARE
    workers: int = 1

    def __post_init__(self) -> None:
        as_integer("samples", self.samples, minimum=1, error=ExperimentError)
        as_integer("seed", self.seed, minimum=0, error=ExperimentError)
        object.__setattr__(self, "speed_m_s", as_speed(self.speed_m_s))
        if self.hardware.implementation.force_limit_n is None:
            raise ExperimentError("the least force is set against the hardware's force limit: give one")


@dataclass(frozen=True)
class LeastForceResult:
    config: LeastForceConfig
    vehicle: VehicleParameters
    #: the sampled values of each uncertain parameter, one row a car
    changes: list[dict[str, float]]
    forces: list[LeastStabilisingForce | None]
    #: why the least force of a car could not be computed, by its index (e.g. a pole on the
    #: imaginary axis, where the minimum is not attained)
    failures: dict[int, str]
    #: the force budget of the hardware (N rms), and the 5 kN a field-tested active suspension's
    #: actuators carry (issue 21's terms)
    budget_n: float

    @property
    def per_actuator_bounds_n(self) -> np.ndarray:
        """The cars' least forces (N rms per actuator), NaN where it could not be computed."""
        return np.array([np.nan if f is None else f.per_actuator_bound_n for f in self.forces])

    def fraction_over(self, force_n: float) -> float:
        """The share of the cars computed whose least stabilising force exceeds ``force_n`` (N rms
        per actuator)."""
        bounds = self.per_actuator_bounds_n
        bounds = bounds[np.isfinite(bounds)]
        return float(np.mean(bounds > force_n)) if bounds.size else float("nan")

    def to_dict(self) -> dict[str, Any]:
        bounds = self.per_actuator_bounds_n
        bounds = bounds[np.isfinite(bounds)]
        c = self.config
        return {"vehicle": self.vehicle.name, "samples": c.samples, "seed": c.seed, "method": c.method,
                "layout": c.layout, "track": c.track, "speed_km_h": m_s_to_kmh(c.speed_m_s),
                "force_budget_rms_n": self.budget_n, "failures": {str(k): v for k, v in self.failures.items()},
                "fraction_needing_force": float(np.mean(bounds > 0.0)),
                "fraction_over_budget": self.fraction_over(self.budget_n),
                "fraction_over_5_kn": self.fraction_over(5.0e3),
                "percentiles_n": {f"p{p}": float(np.percentile(bounds, p)) for p in (50, 90, 99)},
                "cars": [changes | (force.to_dict() if force is not None else {"error": self.failures[index]})
                         for index, (changes, force) in enumerate(zip(self.changes, self.forces, strict=True))]}


@dataclass(frozen=True)
class _Context:
    config: LeastForceConfig
    vehicles: list[VehicleParameters]


def _least_force_of(context: _Context, index: int) -> LeastStabilisingForce | str:
    config = context.config
    implementation = config.hardware.implementation
    plant = build_plant(context.vehicles[index], config.speed_m_s, config.layout, config.hardware.actuator)
    design = track_design(track_spectrum(config.track))
    delay = implementation.input_delay_s
    try:
        return least_stabilising_force(plant, design, sensor_noise_levels(plant, implementation),
                                       implementation.sample_time, delay)
    except DesignError as error:
        return str(error)


def least_force_over_cars(vehicle: VehicleParameters, config: LeastForceConfig | None = None) -> LeastForceResult:
    """:class:`LeastForceResult` of every car of ``config`` (module docstring), over ``config.workers``
    local processes (the same result with any number)."""
    config = config or LeastForceConfig()
    model = load_uncertainty(config.uncertainty)
    samples = model.sample(vehicle, config.samples, config.seed, config.method)
    vehicles = [samples.vehicle(vehicle, i) for i in range(len(samples))]
    forces: list[LeastStabilisingForce | None] = [None] * len(vehicles)
    failures: dict[int, str] = {}
    for position, force in run_tasks(_least_force_of, _Context(config, vehicles), list(range(len(vehicles))),
                                     workers=config.workers):
        if isinstance(force, str):
            failures[position] = force
        else:
            forces[position] = force
    budget = force_budget_n(config.hardware.implementation.force_limit_n, 4)
    return LeastForceResult(config, vehicle, [samples.changes(i) for i in range(len(samples))], forces,
                            dict(sorted(failures.items())), float(budget))
