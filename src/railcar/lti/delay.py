"""A pure time delay as a rational state-space model: a cascade of equal Pade sections.

``e^(-s tau)`` is approximated by ``N`` sections ``P_m(s tau / N)`` in series, each the [m/m] Pade
approximant of its share of the delay (python-control's :func:`control.pade`). One high-order
approximant of the whole delay has coefficients over many decades and an ill-conditioned
realisation; a cascade of low-order sections has neither, and its error is that of one section at
``w tau / N``, times ``N``. :func:`delay_sections` chooses ``N`` so that the phase error stays within
:data:`DELAY_PHASE_TOLERANCE_RAD` up to a stated frequency; the magnitude of an all-pass Pade section
is exactly one at every frequency.
"""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from ..units import as_integer, as_non_negative, as_positive
from .statespace import StateSpaceRealization, series

__all__ = ["DELAY_PHASE_TOLERANCE_RAD", "PADE_SECTION_ORDER", "delay_phase_error", "delay_sections", "pade_delay"]

#: Order m of each Pade section: [2/2] has a phase error of about ``(w t)^5 / 720`` at ``w t``,
#: 1.4e-3 rad at one radian.
PADE_SECTION_ORDER = 2
#: The largest phase error of the whole cascade (rad) at the highest frequency it must hold:
#: 0.05 rad is 2.9 degrees, below what a loop's margins or a ride's spectrum would notice.
DELAY_PHASE_TOLERANCE_RAD = 0.05
#: The largest share of ``w tau`` one section may carry before its error is even computed (rad).
MAX_SECTION_PHASE_RAD = 2.0
#: Frequencies (evenly spaced up to the highest) on which a cascade's phase error is checked.
CHECK_POINTS = 64


def pade_delay(delay_s: float, sections: int = 1, order: int = PADE_SECTION_ORDER) -> StateSpaceRealization:
    """The realisation (``sections * order`` states, one input, one output) of ``sections`` [order/order]
    Pade approximants of ``delay_s / sections`` in series; a zero delay is the unit gain, no state."""
    delay = as_non_negative("delay", delay_s, "s", SimulationError)
    sections = as_integer("Pade sections", sections, 1, SimulationError)
    order = as_integer("Pade order", order, 1, SimulationError)
    if delay == 0.0:
        return StateSpaceRealization(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)),
                                     "no delay")
    import control

    numerator, denominator = control.pade(delay / sections, order)
    system = control.ss(control.tf(numerator, denominator))
    section = StateSpaceRealization(*(np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D)),
                                    "Pade section")
    cascade = section
    for _ in range(sections - 1):
        cascade = series(cascade, section)
    return StateSpaceRealization(cascade.A, cascade.B, cascade.C, cascade.D,
                                 f"{sections} x [{order}/{order}] Pade of {delay:.6g} s")


def delay_phase_error(realization: StateSpaceRealization, delay_s: float, frequency_rad_s: float) -> float:
    """``|angle(H(j w) e^(j w tau))|``: the phase error of an approximation of ``e^(-s tau)`` at ``w``, rad."""
    w = as_non_negative("frequency", frequency_rad_s, "rad/s", SimulationError)
    value = realization.frequency_response(1j * w)[0, 0]
    return float(abs(np.angle(value * np.exp(1j * w * delay_s))))


def delay_sections(delay_s: float, highest_rad_s: float, order: int = PADE_SECTION_ORDER,
                   tolerance_rad: float = DELAY_PHASE_TOLERANCE_RAD) -> int:
    """The fewest sections whose cascade keeps the phase error within ``tolerance_rad`` on
    ``[0, highest_rad_s]`` (the error grows with frequency below the first section's resonance, so
    the highest frequency decides)."""
    delay = as_non_negative("delay", delay_s, "s", SimulationError)
    highest = as_positive("highest frequency", highest_rad_s, "rad/s", SimulationError)
    tolerance = as_positive("phase tolerance", tolerance_rad, "rad", SimulationError)
    if delay == 0.0:
        return 1
    # A section's phase saturates at -order pi; below MAX_SECTION_PHASE_RAD a wrapped angle cannot
    # pass for a small error, and the error is checked on a grid up to the highest frequency.
    sections = max(1, int(np.ceil(highest * delay / MAX_SECTION_PHASE_RAD)))
    grid = np.linspace(0.0, highest, CHECK_POINTS)[1:]

    def error(count: int) -> float:
        realization = pade_delay(delay, count, order)
        return max(delay_phase_error(realization, delay, w) for w in grid)

    while error(sections) > tolerance:
        sections += 1
        if sections > 1000:
            raise SimulationError(f"a delay of {delay:g} s needs more than 1000 Pade sections to hold to "
                                  f"{highest:g} rad/s: lower the frequency or raise the tolerance")
    return sections
