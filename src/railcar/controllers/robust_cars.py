"""The seeded uncertain cars a robust design is designed over, and the test it must pass on each.

A design "over N cars" must give a sampled loop that decays at
:data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S` or faster on each of N cars drawn from the
uncertainty model (:mod:`railcar.vehicle.uncertainty`; Latin hypercube, seed
:data:`DESIGN_CARS_SEED`), each at the design plant's speed with its sensors and actuators. The seed
differs from ``railcar robustness``'s default (0), so that the 1000 cars a design is judged on are
not the cars it was designed over.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..dynamics import RailcarPlant, build_plant
from ..errors import DesignError
from ..units import as_integer
from ..vehicle import load_uncertainty
from .base import MIN_DECAY_RATE_PER_S
from .sampled import DigitalImplementation, sampled_loop

__all__ = ["DESIGN_CARS_SEED", "design_cars", "stable_on"]

#: The seed of the cars a robust design is designed over (``railcar robustness`` judges on seed 0).
DESIGN_CARS_SEED = 1


def design_cars(plant: RailcarPlant, count: int, seed: int = DESIGN_CARS_SEED, uncertainty: str | None = None
                ) -> tuple[RailcarPlant, ...]:
    """``count`` seeded uncertain cars of ``plant``'s vehicle as plants like ``plant`` (its speed,
    sensors and actuator); none for ``count`` 0."""
    count = as_integer("robust design cars", count, minimum=0, error=DesignError)
    if count == 0:
        return ()
    if not isinstance(plant, RailcarPlant):
        raise DesignError("a design over uncertain cars needs a RailcarPlant (railcar.build_plant), "
                          f"got {type(plant).__name__}")
    samples = load_uncertainty(uncertainty).sample(plant.vehicle, count, seed, "latin-hypercube")
    return tuple(build_plant(samples.vehicle(plant.vehicle, i), plant.speed_m_s, plant.sensors, plant.actuator)
                 for i in range(count))


def stable_on(controller: object, implementation: DigitalImplementation, plants: Sequence[RailcarPlant],
              min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S) -> int:
    """How many of ``plants`` the sampled loop of ``controller`` (on ``implementation``) decays on
    at ``min_decay_rate_per_s`` or faster, stopping at the first that it does not."""
    for count, plant in enumerate(plants):
        if not sampled_loop(controller, implementation, plant).decays(min_decay_rate_per_s):
            return count
    return len(plants)
