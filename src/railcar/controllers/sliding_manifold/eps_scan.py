"""The search for eps: the separation rule, and eps_0 of Theorem 1 with the evidence behind it.

Theorem 1 guarantees a stable closed loop for every eps in ``(0, eps_0]``; it does not give
eps_0. :func:`scan_eps` finds it on the true plant: a geometric scan upward from a tiny eps,
then bisection at the first loss of stability. The result says which of three things happened:
the boundary was found, no instability was found up to the top of the scan, or the loop is
unstable already at the bottom (eps -> 0 does not stabilise it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import DesignError
from ...lti import Plant
from ...lti.balance import balance_state_space
from ...units import as_positive, shown
from ..base import check_plant_fits
from .loop import equivalent_closed_loop_matrix

if TYPE_CHECKING:
    from .controller import SlidingManifoldController

__all__ = [
    "DEFAULT_SEPARATION",
    "EPS_SCAN_LOWEST",
    "EPS_SCAN_UPPER",
    "EpsScan",
    "eps_for_separation",
    "scan_eps",
]

#: Default separation: the fast poles at least this many times faster than the slow ones.
DEFAULT_SEPARATION = 10.0
#: The scan for the largest stable eps starts here and never goes below it.
EPS_SCAN_LOWEST = 1.0e-9
#: ... and goes up to here (or to the eps asked about, when that is larger).
EPS_SCAN_UPPER = 10.0
#: Points per decade of the upward scan, and the relative width at which bisection stops.
EPS_SCAN_PER_DECADE = 6
EPS_BISECTION_RTOL = 1.0e-3

BOUNDARY = "boundary"
STABLE_THROUGHOUT = "stable_throughout"
UNSTABLE_AT_LOWEST = "unstable_at_lowest"


def eps_for_separation(controller: SlidingManifoldController, separation: float = DEFAULT_SEPARATION,
                       include_zeros: bool = True) -> float:
    """The eps that puts the fast poles ``separation`` times beyond the fastest slow pole.

    The eps -> 0 limits are used: fast poles ``boundary-layer roots / eps``, slow poles the
    sliding roots and (with ``include_zeros``) the plant's invariant zeros, so
    ``eps = min |boundary roots| / (separation * max |slow poles|)``.
    """
    separation = as_positive("separation", separation, "", DesignError)
    slow = controller.predicted_slow_poles if include_zeros else controller.sliding_roots
    fastest_slow = float(np.max(np.abs(slow)))
    slowest_fast = float(np.min(np.abs(controller.boundary_layer_roots)))
    return slowest_fast / (separation * fastest_slow)


@dataclass(frozen=True)
class EpsScan:
    """The result of :func:`scan_eps`.

    ``status`` is ``"boundary"`` (eps_0 found: stable on all of (0, eps_0], unstable just above),
    ``"stable_throughout"`` (no instability found from ``lowest`` up to ``upper``; ``eps_0`` is
    ``None``: it is above ``upper`` or does not exist) or ``"unstable_at_lowest"`` (unstable already
    at ``lowest``; ``eps_0`` is ``None``). ``points`` are the eps evaluated, with the closed-loop
    spectral abscissa at each (1/s), in the order evaluated.

    Parameters
    ----------
    status : str
        What the scan found: ``"boundary"``, ``"stable_throughout"`` or ``"unstable_at_lowest"``.
    eps_0 : float or None
        The largest eps with the loop stable on all of (0, eps_0], s (the last stable eps of the
        bisection); ``None`` unless ``status`` is ``"boundary"``.
    lowest : float
        The smallest eps scanned, s.
    upper : float
        The largest eps scanned, s.
    points : tuple of tuple of float
        ``(eps, spectral abscissa)`` pairs, s and 1/s, in the order evaluated.
    """

    status: str
    eps_0: float | None
    lowest: float
    upper: float
    points: tuple[tuple[float, float], ...]

    @property
    def stable_throughout(self) -> bool:
        """Whether no instability was found from ``lowest`` up to ``upper`` (``status`` ``"stable_throughout"``)."""
        return self.status == STABLE_THROUGHOUT

    def allows(self, eps: float) -> bool:
        """True when the scan shows the loop stable on all of (0, eps] (within its range).

        Parameters
        ----------
        eps : float
            The singular-perturbation parameter asked about, s (not checked).

        Returns
        -------
        bool
            ``False`` when the loop is unstable at ``lowest``; ``eps <= upper`` when it is stable
            throughout; otherwise ``eps <= eps_0``.
        """
        if self.status == UNSTABLE_AT_LOWEST:
            return False
        if self.status == STABLE_THROUGHOUT:
            return eps <= self.upper
        return eps <= self.eps_0

    @property
    def note(self) -> str:
        """One sentence saying what was found."""
        if self.status == BOUNDARY:
            return f"stable for every eps in (0, {self.eps_0:.4g}], unstable just above"
        if self.status == STABLE_THROUGHOUT:
            return f"no instability found for eps from {self.lowest:.0e} up to {self.upper:g}"
        return f"unstable already at eps = {self.lowest:.0e}: eps -> 0 does not stabilise the loop"

    def to_dict(self) -> dict[str, Any]:
        return {"status": self.status, "eps_0_s": self.eps_0, "lowest_s": self.lowest, "upper_s": self.upper,
                "note": self.note,
                "points": [{"eps_s": eps, "max_real_eigenvalue_per_s": abscissa} for eps, abscissa in self.points]}


def scan_eps(controller: SlidingManifoldController, upper: float = EPS_SCAN_UPPER,
             lowest: float = EPS_SCAN_LOWEST, plant: Plant | None = None) -> EpsScan:
    """eps_0 of Theorem 1: the largest eps such that the closed loop is stable on all of (0, eps_0].

    A geometric scan upward from ``lowest`` (:data:`EPS_SCAN_PER_DECADE` points per decade) finds
    the first unstable eps (stability need not be monotone in eps, so the first loss of stability
    is what bounds (0, eps_0]); bisection in log eps then locates the boundary to
    :data:`EPS_BISECTION_RTOL`. ``upper`` and ``lowest`` are in s (eps is the time scale of the fast
    variable ``p = eps s``). Stability is judged on the eps-robust closed-loop poles, with the
    design plant or, given, another ``plant`` of the same signals (an uncertain vehicle).

    Parameters
    ----------
    controller : SlidingManifoldController
        The sliding-manifold controller; only its ``D`` and ``N`` are used (its own eps is not).
    upper : float, optional
        The largest eps scanned, s; default :data:`EPS_SCAN_UPPER` (10 s).
    lowest : float, optional
        The smallest eps scanned, s, below ``upper``; default :data:`EPS_SCAN_LOWEST` (1e-9 s).
    plant : Plant or None, optional
        Another plant with the design plant's measured outputs and inputs (an uncertain vehicle);
        ``None`` (the default) for the design plant.

    Returns
    -------
    EpsScan
        What was found (``status``), ``eps_0`` (s) when a boundary was found, and every eps evaluated
        with its closed-loop spectral abscissa (1/s).

    Raises
    ------
    DesignError
        When ``controller`` is not a :class:`~railcar.controllers.SlidingManifoldController`, or
        ``lowest`` or ``upper`` is not a finite positive number, or ``upper`` is not above ``lowest``.
    InterconnectionError
        When ``plant`` is not a plant or does not measure and actuate the design plant's signals.
    """
    from .controller import SlidingManifoldController  # here: the controller module imports this one

    if not isinstance(controller, SlidingManifoldController):
        raise DesignError(f"the eps scan needs a SlidingManifoldController (railcar.SlidingManifoldDesigner()"
                          f".design(plant)), got {shown(controller)}")
    if plant is not None:
        check_plant_fits(controller, plant)
    lowest = as_positive("lowest eps", lowest, "s", DesignError)
    upper = as_positive("upper eps", upper, "s", DesignError)
    if upper <= lowest:
        raise DesignError(f"the eps scan needs lowest < upper, got {lowest!r} and {upper!r}")
    points: list[tuple[float, float]] = []
    if plant is not None:
        A, B, C, _ = balance_state_space(plant.A, plant.B, plant.C)

    def stable(eps: float) -> bool:
        if plant is None:
            abscissa = controller.with_eps(eps).closed_loop_spectral_abscissa
        else:
            closed = equivalent_closed_loop_matrix(A, B, C, controller.D, controller.N, eps)
            abscissa = float(np.max(np.linalg.eigvals(closed).real))
        points.append((float(eps), abscissa))
        return abscissa < 0.0

    if not stable(lowest):
        return EpsScan(UNSTABLE_AT_LOWEST, None, lowest, upper, tuple(points))
    decades = np.log10(upper / lowest)
    grid = np.logspace(np.log10(lowest), np.log10(upper), max(2, int(np.ceil(decades * EPS_SCAN_PER_DECADE)) + 1))
    stable_below = grid[0]
    for eps in grid[1:]:
        if not stable(eps):
            low, high = stable_below, eps
            while high / low > 1.0 + EPS_BISECTION_RTOL:
                middle = np.sqrt(low * high)
                low, high = (middle, high) if stable(middle) else (low, middle)
            return EpsScan(BOUNDARY, float(low), lowest, upper, tuple(points))
        stable_below = eps
    return EpsScan(STABLE_THROUGHOUT, None, lowest, upper, tuple(points))
