"""The assumptions of the paper's Theorem 1, each a named check with its numbers.

Controllable and observable (the PBH test on a scaled pencil, :mod:`.pbh`: its verdict does not
depend on the units of the states and inputs), (i) minimum phase, (ii) a matched disturbance
``chi = B g``, (iii) a uniform relative degree rho with ``H_k = 0`` for ``k < rho`` and an
invertible ``H_rho``, ``nu >= rho``, and the Hurwitz conditions (10), (11), (14) and (12) on
the design polynomials and W. A failed check raises its own exception
(:func:`raise_for`) unless the designer is told to proceed.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import (
    AssumptionError,
    DesignError,
    NonMinimumPhaseError,
    NotControllableError,
    NotHurwitzError,
    NotObservableError,
    OrderError,
    SingularMarkovParameterError,
    UnmatchedDisturbanceError,
)
from ...lti import Plant
from ...lti.balance import balance_state_space
from ...lti.structure import (
    SINGULAR_CONDITION,
    RelativeDegree,
    equilibrated_condition_number,
    in_open_left_half_plane,
    markov_parameters,
)
from .pbh import SCALED_PBH_RTOL, scaled_controllability_margin, scaled_observability_margin

__all__ = [
    "CLOSED_LOOP_CHECK",
    "MATCHED_RTOL",
    "UNSTABLE_WARNING",
    "AssumptionCheck",
    "AssumptionReport",
    "check_closed_loop",
    "check_controllable",
    "check_hurwitz",
    "check_markov_parameter_invertible",
    "check_matched_disturbance",
    "check_minimum_phase",
    "check_observable",
    "check_order",
    "check_relative_degree",
    "raise_for",
]

#: A disturbance input is matched when its component outside the range of B is below this
#: fraction of its norm (range computed by SVD of the balanced B).
MATCHED_RTOL = 1.0e-9
#: Singular values of the balanced B below this fraction of the largest do not span its range.
RANGE_RTOL = 1.0e-12
#: The name of the check of the closed loop on the true plant, and the start of the warning a design
#: that proceeds past an unstable one carries: both are of the eps the controller holds.
CLOSED_LOOP_CHECK = "closed_loop_stable"
UNSTABLE_WARNING = "closed loop unstable: "


@dataclass(frozen=True)
class AssumptionCheck:
    """One named assumption of Theorem 1: passed or not, with its numbers."""

    name: str
    passed: bool
    detail: str
    reference: str
    values: dict[str, Any] = field(default_factory=dict, repr=False)


_ERROR_OF_CHECK: dict[str, type[AssumptionError]] = {
    "controllable": NotControllableError,
    "observable": NotObservableError,
    "minimum_phase": NonMinimumPhaseError,
    "matched_disturbance": UnmatchedDisturbanceError,
    "relative_degree": SingularMarkovParameterError,
    "H_rho_invertible": SingularMarkovParameterError,
    "nu_at_least_rho": OrderError,
    "condition_10": NotHurwitzError,
    "condition_11": NotHurwitzError,
    "condition_14": NotHurwitzError,
    "condition_12": NotHurwitzError,
}


@dataclass(frozen=True)
class AssumptionReport:
    """The assumption checks of one design, in the order they were made."""

    checks: tuple[AssumptionCheck, ...]

    def __getitem__(self, name: str) -> AssumptionCheck:
        for check in self.checks:
            if check.name == name:
                return check
        raise KeyError(name)

    def __iter__(self) -> Iterator[AssumptionCheck]:
        return iter(self.checks)

    @property
    def passed(self) -> bool:
        return all(check.passed for check in self.checks)

    @property
    def failures(self) -> list[AssumptionCheck]:
        return [check for check in self.checks if not check.passed]

    def replaced(self, check: AssumptionCheck) -> AssumptionReport:
        """The report with the check of ``check``'s name replaced by it (appended when there is none)."""
        names = [known.name for known in self.checks]
        if check.name not in names:
            return AssumptionReport((*self.checks, check))
        return AssumptionReport(tuple(check if known.name == check.name else known for known in self.checks))

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """Name to ``{"passed", "detail", "reference"}``, for JSON."""
        return {c.name: {"passed": c.passed, "detail": c.detail, "reference": c.reference}
                for c in self.checks}


def raise_for(check: AssumptionCheck) -> None:
    """Raise the exception of a failed check (:class:`AssumptionError` or one of its subclasses)."""
    raise _ERROR_OF_CHECK.get(check.name, AssumptionError)(f"{check.reference} fails: {check.detail}", check)


def _largest_real_part(values: np.ndarray) -> float:
    return float(np.max(np.real(values))) if len(values) else float("-inf")


def _pbh_check(name: str, margin: float, where: complex, reference: str, pencil: str) -> AssumptionCheck:
    return AssumptionCheck(name, margin > SCALED_PBH_RTOL,
                           f"smallest singular value ratio of the scaled PBH pencil {pencil} {margin:.3g} (at lambda "
                           f"= {where:.4g}; threshold {SCALED_PBH_RTOL:.0e})", reference,
                           {"pbh_margin": margin, "where": where})


def check_controllable(plant: Plant) -> AssumptionCheck:
    """Theorem 1: (A, B) completely controllable (PBH on the scaled pencil, :mod:`.pbh`)."""
    return _pbh_check("controllable", *scaled_controllability_margin(plant.A, plant.B),
                      "Theorem 1: completely controllable", "[lambda I - A, B]")


def check_observable(plant: Plant) -> AssumptionCheck:
    """Theorem 1: (A, C) completely observable (PBH on the scaled pencil, :mod:`.pbh`)."""
    return _pbh_check("observable", *scaled_observability_margin(plant.A, plant.C),
                      "Theorem 1: completely observable", "[lambda I - A; C]")


def check_minimum_phase(zeros: np.ndarray) -> AssumptionCheck:
    """Assumption (i): every invariant zero in the open left half plane."""
    passed = in_open_left_half_plane(zeros)
    worst = zeros[np.argmax(zeros.real)] if len(zeros) else None
    detail = (f"{len(zeros)} invariant zeros, largest real part {_largest_real_part(zeros):.6g}"
              + (f" (zero {worst:.6g})" if worst is not None else ""))
    return AssumptionCheck("minimum_phase", passed, detail, "assumption (i): minimum phase",
                           {"zeros": zeros, "largest_real_part": _largest_real_part(zeros)})


def check_matched_disturbance(plant: Plant) -> AssumptionCheck:
    """Assumption (ii): the disturbance input lies in the range of B."""
    _, B_b, _, scale = balance_state_space(plant.A, plant.B)
    Bd_b = plant.B_disturbance / scale[:, np.newaxis]
    basis, singular_values, _ = np.linalg.svd(B_b, full_matrices=False)
    basis = basis[:, singular_values > RANGE_RTOL * singular_values[0]]
    outside = Bd_b - basis @ (basis.T @ Bd_b)
    ratio = float(np.linalg.norm(outside) / np.linalg.norm(Bd_b))
    return AssumptionCheck("matched_disturbance", ratio < MATCHED_RTOL,
                           f"part of the disturbance input outside range(B): {ratio:.3g} of its norm",
                           "assumption (ii): matched disturbance chi = B g", {"unmatched_fraction": ratio})


def check_relative_degree(plant: Plant, degree: RelativeDegree, rho_given: int | None
                          ) -> tuple[int, np.ndarray | None, tuple[float, ...], AssumptionCheck]:
    """Assumption (iii), first half: ``H_k = 0`` for ``k < rho``.

    Returns the design rho (the plant's, or ``rho_given``), H_rho (``None`` when rho is below a
    row's degree, so that H_rho has zero rows), the norms of the lower Markov parameters, and
    the check. A ``rho_given`` above the plant's neglects the lower Markov parameters and passes,
    saying so; without it, a non-uniform relative degree fails.
    """
    reference = "assumption (iii): H_k = 0 for k < rho"
    lowest = min(degree.row_degrees)
    rho = rho_given if rho_given is not None else (degree.rho if degree.uniform else max(degree.row_degrees))
    if rho < 1:
        raise DesignError(f"rho must be at least 1, got {rho}")
    parameters, _ = markov_parameters(plant.A, plant.B, plant.C, rho)
    H_rho = parameters[rho - 1]
    if rho < max(degree.row_degrees):
        detail = (f"rho = {rho} is below the relative degree of rows {list(degree.row_degrees)}: "
                  f"H_{rho} has zero rows")
        return rho, None, (), AssumptionCheck("relative_degree", False, detail, reference,
                                              {"row_degrees": degree.row_degrees})
    norms = tuple(float(np.linalg.norm(parameters[k], 2)) for k in range(rho - 1))
    if degree.uniform and rho == degree.rho:
        detail = f"rho = {rho} for every output (H_k = 0 for k < {rho} to rounding)"
        return rho, H_rho, norms, AssumptionCheck("relative_degree", True, detail, reference,
                                                  {"row_degrees": degree.row_degrees})
    detail = (f"design rho = {rho} but the plant's rows reach non-zero Markov parameters at "
              f"k = {list(degree.row_degrees)}: H_{lowest} .. H_{rho - 1} are neglected "
              f"(norms {', '.join(f'{x:.3g}' for x in norms[lowest - 1:])})")
    neglect = AssumptionCheck("relative_degree", rho_given is not None, detail, reference,
                              {"row_degrees": degree.row_degrees, "neglected_norms": norms})
    if rho_given is not None:
        neglect = dataclasses.replace(neglect, detail=detail + "; accepted because rho was given")
    return rho, H_rho, norms, neglect


def check_order(nu: int, rho: int) -> AssumptionCheck:
    """Theorem 1: ``nu >= rho`` (the controller is proper)."""
    return AssumptionCheck("nu_at_least_rho", nu >= rho, f"nu = {nu}, rho = {rho}", "nu >= rho (Theorem 1)",
                           {"nu": nu, "rho": rho})


def check_markov_parameter_invertible(H_rho: np.ndarray, rho: int) -> AssumptionCheck:
    """Assumption (iii), second half: H_rho invertible (equilibrated condition number)."""
    condition = equilibrated_condition_number(H_rho)
    return AssumptionCheck(
        "H_rho_invertible", condition < SINGULAR_CONDITION,
        f"H_{rho} = C A^{rho - 1} B has equilibrated condition number {condition:.3g} "
        f"(singular above {SINGULAR_CONDITION:.0e})",
        "assumption (iii): H_rho invertible", {"condition_number": condition})


def check_closed_loop(max_real_eigenvalue: float, eps: float) -> AssumptionCheck:
    """The closed loop on the true plant at ``eps``: every pole in the open left half plane."""
    return AssumptionCheck(CLOSED_LOOP_CHECK, max_real_eigenvalue < 0,
                           f"largest real part of the closed-loop poles {max_real_eigenvalue:.6g} 1/s at eps = "
                           f"{eps:.4g}", "closed loop on the true plant", {"max_real_eigenvalue": max_real_eigenvalue})


def check_hurwitz(name: str, roots: np.ndarray, what: str, reference: str) -> AssumptionCheck:
    """Every root in the open left half plane (conditions (10), (11), (14), (12))."""
    passed = bool(len(roots) > 0 and np.all(np.real(roots) < 0))
    detail = f"{what}: {len(roots)} roots, largest real part {_largest_real_part(roots):.6g}"
    return AssumptionCheck(name, passed, detail, reference,
                           {"roots": roots, "largest_real_part": _largest_real_part(roots)})
