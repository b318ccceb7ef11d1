"""The paper's controller: MIMO high-order sliding-manifold output feedback (Section 3, Theorem 1).

The control law (9) is ``eps^nu D_nu u^(nu) + ... + eps D_1 u_dot = N_rho sigma^(rho) + ... + N_0 sigma``
with ``sigma = -y + eta(t)``, i.e. the left matrix fraction (15)
``u(s) = D(eps s)^-1 N(s) sigma(s)``. There is no ``D_0 u`` term on the left: the
controller integrates; ``D_0`` enters through ``N_rho H_rho = D_0`` (assumption (iii)).

:class:`SlidingManifoldDesigner` holds the tuning and follows the paper's four steps:

1. ``D_0 .. D_nu`` with ``det(D_nu s^nu + ... + D_0)`` Hurwitz (condition (10));
   by default ``D_k = d_k I`` from a monic boundary-layer polynomial ``d(p)``;
2. ``N_bar_0 .. N_bar_(rho-1)`` with ``det(s^rho I + N_bar_(rho-1) s^(rho-1) + ... + N_bar_0)``
   Hurwitz (condition (14)); by default ``N_bar_k = n_k I`` from the sliding poles;
3. ``N_rho = D_0 H_rho^-1``, ``N_k = N_rho N_bar_k``;
4. a small ``eps``: given, or the one that separates the fast poles ``separation`` times from
   the slow ones (:func:`eps_for_separation`), or half the largest stable eps
   (:func:`max_stable_eps`) when that is smaller.

Its :meth:`~SlidingManifoldDesigner.design` checks every assumption of Theorem 1
(controllable, observable, (i) minimum phase, (ii) matched disturbance, (iii)
relative degree and invertible ``H_rho``, (10), (11), (14), (12), ``nu >= rho``) and the
closed loop on the true plant, and returns a :class:`SlidingManifoldController`.
A failed assumption raises its own exception unless ``proceed=True``; the result then
carries the failure in ``warnings``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from . import analysis
from .closed_loop import ClosedLoop, close_loop, equivalent_closed_loop_matrix
from .errors import (
    AssumptionError,
    DesignError,
    NonMinimumPhaseError,
    NotControllableError,
    NotHurwitzError,
    NotObservableError,
    OrderError,
    SingularMarkovParameterError,
    UnmatchedDisturbanceError,
    UnstableDesignError,
)
from .fraction import LeftMatrixFraction, StateSpaceRealization, determinant_roots
from .plant import RailcarPlant

#: Default sliding pole (rad/s), repeated rho times: sigma and its derivatives decay critically
#: damped at this rate. (For the bogie layout this gives a larger eps_0 than a Butterworth pattern.)
DEFAULT_SLIDING_POLE = -10.0
#: Default output recovery time (s): W = -I / recovery_time.
DEFAULT_RECOVERY_TIME = 0.1
#: Default separation: the fast poles at least this many times faster than the slow ones.
DEFAULT_SEPARATION = 10.0
#: A disturbance input is matched when its component outside the range of B is below this
#: fraction of its norm (range computed by SVD of the balanced B).
MATCHED_RTOL = 1.0e-9
#: Coefficients below this fraction of the largest are treated as zero when deciding
#: whether the controller is diagonal (decentralised).
DIAGONAL_RTOL = 1.0e-12


# --------------------------------------------------------------------------- polynomials
def polynomial_from_roots(roots: Sequence[complex]) -> np.ndarray:
    """Monic real polynomial with the given roots, ascending coefficients ``c_0 .. c_n = 1``."""
    roots = np.asarray(roots, dtype=complex)
    coefficients = np.poly(roots)[::-1]
    if np.max(np.abs(coefficients.imag)) > 1e-9 * np.max(np.abs(coefficients)):
        raise DesignError(f"poles {list(np.round(roots, 6))} are not closed under conjugation: "
                          "the polynomial would not be real")
    return coefficients.real.copy()


def boundary_layer_roots(nu: int, kind: str = "repeated", bandwidth: float = 1.0) -> np.ndarray:
    """Roots of the default boundary-layer polynomial of degree ``nu`` (in the fast variable p).

    ``repeated``: all at ``-bandwidth``; ``butterworth``: the Butterworth pattern of radius
    ``bandwidth``. The fast closed-loop poles tend to these roots divided by eps.
    """
    if not (np.isfinite(bandwidth) and bandwidth > 0):
        raise DesignError(f"boundary-layer bandwidth must be finite and positive, got {bandwidth!r}")
    if kind == "repeated":
        return np.full(nu, -bandwidth, dtype=complex)
    if kind == "butterworth":
        angles = np.pi * (2 * np.arange(1, nu + 1) + nu - 1) / (2 * nu)
        return bandwidth * np.exp(1j * angles)
    raise DesignError(f"unknown boundary-layer kind {kind!r}; use 'repeated' or 'butterworth'")


def _max_real(values: np.ndarray) -> float:
    return float(np.max(np.real(values))) if len(values) else float("-inf")


def _is_diagonal(matrix: np.ndarray, scale: float) -> bool:
    off = matrix - np.diag(np.diag(matrix))
    return bool(np.max(np.abs(off), initial=0.0) <= DIAGONAL_RTOL * scale)


# --------------------------------------------------------------------------- assumptions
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

    def __iter__(self):
        return iter(self.checks)

    @property
    def passed(self) -> bool:
        return all(check.passed for check in self.checks)

    @property
    def failures(self) -> list[AssumptionCheck]:
        return [check for check in self.checks if not check.passed]

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """Name to ``{"passed", "detail", "reference"}``, for JSON."""
        return {c.name: {"passed": c.passed, "detail": c.detail, "reference": c.reference}
                for c in self.checks}


def _raise_for(check: AssumptionCheck) -> None:
    raise _ERROR_OF_CHECK.get(check.name, AssumptionError)(
        f"{check.reference} fails: {check.detail}", check)


# --------------------------------------------------------------------------- the result
@dataclass(frozen=True)
class SlidingManifoldController:
    """A designed controller (equation (15)) with everything the design computed.

    ``D[k]`` are ``D_0 .. D_nu`` (``D_0`` only enters condition (10) and ``N_rho``),
    ``N_bar[k]`` are ``N_bar_0 .. N_bar_(rho-1)``, ``N[k]`` are ``N_0 .. N_rho``.
    ``lower_markov_norms`` are ``||H_k||`` for ``k < rho``; :attr:`neglected_markov` states their
    size at the boundary-layer frequency ``1 / eps`` relative to the term designed for.
    """

    plant: RailcarPlant = field(repr=False)
    rho: int
    nu: int
    eps: float
    H_rho: np.ndarray = field(repr=False)
    D: np.ndarray = field(repr=False)
    N_bar: np.ndarray = field(repr=False)
    N: np.ndarray = field(repr=False)
    W: np.ndarray = field(repr=False)
    assumptions: AssumptionReport = field(repr=False)
    warnings: tuple[str, ...] = ()
    plant_zeros: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    lower_markov_norms: tuple[float, ...] = ()

    @property
    def neglected_markov(self) -> dict[int, float]:
        """``k -> ||H_k|| (1 / eps)^(rho - k) / ||H_rho||`` for each non-zero lower Markov parameter."""
        scale = np.linalg.norm(self.H_rho, 2)
        return {k: float(norm / self.eps ** (self.rho - k) / scale)
                for k, norm in enumerate(self.lower_markov_norms, start=1) if norm > 0}

    @property
    def n_channels(self) -> int:
        return self.D.shape[1]

    @property
    def controller_order(self) -> int:
        """Order of the realised controller: r nu (8 for nu = 2, 16 for nu = 4 with r = 4)."""
        return self.n_channels * self.nu

    @cached_property
    def fraction(self) -> LeftMatrixFraction:
        """``C(s, eps) = D(eps s)^-1 N(s)``, equation (15): the denominator without D_0."""
        denominator = self.D.copy()
        denominator[0] = 0.0
        return LeftMatrixFraction(denominator, self.N, self.eps)

    @cached_property
    def realization(self) -> StateSpaceRealization:
        """The balanced observer-form realisation of :attr:`fraction`."""
        return self.fraction.realization(balance=True)

    @cached_property
    def closed_loop(self) -> ClosedLoop:
        """The plant in closed loop with the realised controller."""
        return close_loop(self.plant, self.realization)

    @cached_property
    def closed_loop_poles(self) -> np.ndarray:
        """Closed-loop poles on the true plant, from the eps-robust equivalent form
        (:func:`railcar.closed_loop.equivalent_closed_loop_matrix`), sorted by magnitude."""
        plant = self.plant
        A, B, C, _ = analysis.balance_state_space(plant.A, plant.B, plant.C)
        poles = np.linalg.eigvals(equivalent_closed_loop_matrix(A, B, C, self.D, self.N, self.eps))
        return poles[np.argsort(np.abs(poles))]

    @property
    def closed_loop_max_real_eigenvalue(self) -> float:
        """Largest real part of the closed-loop poles (negative when stable), 1/s."""
        return float(np.max(self.closed_loop_poles.real))

    @property
    def closed_loop_stable(self) -> bool:
        return self.closed_loop_max_real_eigenvalue < 0.0

    def split_poles(self) -> tuple[np.ndarray, np.ndarray]:
        """The closed-loop poles split into the n slow and r nu fast ones (by magnitude).

        As eps -> 0 the slow ones tend to :attr:`predicted_slow_poles` and the fast ones to
        :attr:`predicted_fast_poles`.
        """
        n = self.plant.n_states
        return self.closed_loop_poles[:n], self.closed_loop_poles[n:]

    @property
    def time_scale_separation(self) -> float:
        """``min |fast pole| / max |slow pole|`` of the actual closed loop."""
        slow, fast = self.split_poles()
        return float(np.min(np.abs(fast)) / np.max(np.abs(slow)))

    @property
    def predicted_slow_poles(self) -> np.ndarray:
        """The eps -> 0 limit of the slow closed-loop poles: roots of (14) and the plant's zeros."""
        return np.concatenate([self.sliding_roots, self.plant_zeros])

    @property
    def sliding_roots(self) -> np.ndarray:
        """Roots of ``det(s^rho I + N_bar_(rho-1) s^(rho-1) + ... + N_bar_0)``, condition (14)."""
        return determinant_roots(_monic_stack(self.N_bar))

    @property
    def boundary_layer_roots(self) -> np.ndarray:
        """Roots of ``det(D_nu p^nu + ... + D_0)``, condition (10), in the fast variable p = eps s."""
        return determinant_roots(self.D)

    @property
    def predicted_fast_poles(self) -> np.ndarray:
        """The eps -> 0 limit of the fast closed-loop poles: boundary-layer roots / eps."""
        return self.boundary_layer_roots / self.eps

    @property
    def decentralised(self) -> bool:
        """True when every controller matrix (D_k, N_k, W) is diagonal: one loop per channel."""
        scale_D = np.max(np.abs(self.D))
        scale_N = np.max(np.abs(self.N))
        return (all(_is_diagonal(m, scale_D) for m in self.D)
                and all(_is_diagonal(m, scale_N) for m in self.N)
                and _is_diagonal(self.W, np.max(np.abs(self.W))))

    def with_eps(self, eps: float) -> SlidingManifoldController:
        """The same design with another eps (all other matrices unchanged)."""
        return dataclasses.replace(self, eps=_check_eps(eps))


def _monic_stack(N_bar: np.ndarray) -> np.ndarray:
    r = N_bar.shape[1]
    return np.concatenate([N_bar, np.eye(r)[np.newaxis]], axis=0)


def _check_eps(eps: float) -> float:
    try:
        value = float(eps)
    except (TypeError, ValueError):
        raise DesignError(f"eps must be a number, got {eps!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise DesignError(f"eps must be finite and positive, got {eps!r}")
    return value


# --------------------------------------------------------------------------- the designer
@dataclass
class SlidingManifoldDesigner:
    """Tuning of the paper's design procedure; :meth:`design` applies it to a plant.

    Parameters
    ----------
    nu:
        Controller order per channel, ``nu >= rho``; default ``rho``.
    rho:
        Design relative degree; default the plant's. A larger value neglects lower Markov
        parameters that are structurally non-zero but small (reported in
        ``neglected_markov``; the closed loop is still checked on the true plant).
    boundary_layer:
        ``"butterworth"`` (default) or ``"repeated"`` roots for ``D_k = d_k I``; for the bogie
        layout the Butterworth pattern allows a larger eps_0.
    boundary_layer_bandwidth:
        Radius of those roots in the fast variable ``p = eps s``.
    boundary_layer_coefficients:
        Full matrices ``D_0 .. D_nu`` (shape ``(nu + 1, r, r)``) instead of the default.
    sliding_poles:
        ``rho`` roots of the sliding polynomial for ``N_bar_k = n_k I`` (rad/s); default
        :data:`DEFAULT_SLIDING_POLE` repeated.
    sliding_coefficients:
        Full matrices ``N_bar_0 .. N_bar_(rho-1)`` (shape ``(rho, r, r)``) instead.
    W, recovery_time:
        The Hurwitz matrix of equation (5); default ``-I / recovery_time``.
    eps:
        The singular-perturbation parameter; default chosen by
        :func:`eps_for_separation` with ``separation``.
    proceed:
        Return a design whose assumptions fail (recorded in ``warnings``) instead of raising.
    """

    nu: int | None = None
    rho: int | None = None
    boundary_layer: str = "butterworth"
    boundary_layer_bandwidth: float = 1.0
    boundary_layer_coefficients: np.ndarray | None = None
    sliding_poles: Sequence[complex] | None = None
    sliding_coefficients: np.ndarray | None = None
    W: np.ndarray | None = None
    recovery_time: float = DEFAULT_RECOVERY_TIME
    eps: float | None = None
    separation: float = DEFAULT_SEPARATION
    proceed: bool = False

    # ------------------------------------------------------------------ main entry
    def design(self, plant: RailcarPlant) -> SlidingManifoldController:
        """Check Theorem 1's assumptions on ``plant`` and compute the controller."""
        checks: list[AssumptionCheck] = []
        warnings: list[str] = []

        def record(check: AssumptionCheck, fatal: bool = False) -> None:
            checks.append(check)
            if check.passed:
                return
            if fatal or not self.proceed:
                _raise_for(check)
            warnings.append(f"{check.reference} fails: {check.detail}")

        r = plant.n_inputs
        if plant.n_outputs != r:
            raise DesignError(f"Theorem 1 needs as many outputs as inputs: {plant.n_outputs} outputs, "
                              f"{r} inputs")
        record(self._check_controllable(plant))
        record(self._check_observable(plant))
        zeros = analysis.invariant_zeros(plant)
        record(self._check_minimum_phase(zeros))
        record(self._check_matched(plant))

        degree = analysis.relative_degree(plant)
        rho, H_rho, neglected_norms, check = self._relative_degree(plant, degree)
        record(check, fatal=H_rho is None)
        nu = self.nu if self.nu is not None else rho
        record(AssumptionCheck("nu_at_least_rho", nu >= rho, f"nu = {nu}, rho = {rho}",
                               "nu >= rho (Theorem 1)", {"nu": nu, "rho": rho}), fatal=nu < 1)
        condition = analysis.equilibrated_condition_number(H_rho)
        invertible = condition < analysis.SINGULAR_CONDITION
        record(AssumptionCheck(
            "H_rho_invertible", invertible,
            f"H_{rho} = C A^{rho - 1} B has equilibrated condition number {condition:.3g} "
            f"(singular above {analysis.SINGULAR_CONDITION:.0e})",
            "assumption (iii): H_rho invertible", {"condition_number": condition}), fatal=not invertible)

        D = self._boundary_layer_matrices(nu, r)
        roots_10 = determinant_roots(D)
        record(_hurwitz_check("condition_10", roots_10,
                              "det(D_nu s^nu + ... + D_1 s + D_0)", "condition (10)"))
        if np.linalg.cond(D[0]) > analysis.SINGULAR_CONDITION or np.linalg.cond(D[nu]) > analysis.SINGULAR_CONDITION:
            raise DesignError("D_0 and D_nu must be invertible (D_0 = N_rho H_rho, and D_nu makes the "
                              "controller's denominator row reduced)")
        N_bar = self._sliding_matrices(rho, r)
        roots_14 = determinant_roots(_monic_stack(N_bar))
        record(_hurwitz_check("condition_14", roots_14,
                              "det(s^rho I + N_bar_(rho-1) s^(rho-1) + ... + N_bar_0)", "condition (14)"))
        N_rho = D[0] @ np.linalg.inv(H_rho)
        N = np.concatenate([np.einsum("ij,kjl->kil", N_rho, N_bar), N_rho[np.newaxis]], axis=0)
        roots_11 = determinant_roots(N)
        record(_hurwitz_check("condition_11", roots_11, "det(N_rho s^rho + ... + N_0)", "condition (11)"))
        W = self._W(r)
        record(_hurwitz_check("condition_12", np.linalg.eigvals(W), "eigenvalues of W",
                              "condition (12): Re lambda_max(W) < gamma < 0"))

        controller = SlidingManifoldController(
            plant=plant, rho=rho, nu=nu, eps=1.0, H_rho=H_rho, D=D, N_bar=N_bar, N=N, W=W,
            assumptions=AssumptionReport(tuple(checks)), warnings=tuple(warnings),
            plant_zeros=zeros, lower_markov_norms=neglected_norms)
        if self.eps is not None:
            eps = _check_eps(self.eps)
        else:
            eps = eps_for_separation(controller, self.separation)
            largest = max_stable_eps(controller, upper=max(eps, 1.0))
            if largest is not None:
                eps = min(eps, largest / 2.0)
        controller = controller.with_eps(eps)
        margin = controller.closed_loop_max_real_eigenvalue
        stable = AssumptionCheck("closed_loop_stable", margin < 0,
                                 f"largest real part of the closed-loop poles {margin:.6g} 1/s at eps = {eps:.4g}",
                                 "closed loop on the true plant", {"max_real_eigenvalue": margin})
        checks.append(stable)
        controller = dataclasses.replace(controller, assumptions=AssumptionReport(tuple(checks)))
        if not stable.passed:
            if not self.proceed:
                raise UnstableDesignError(f"the closed loop is unstable at eps = {eps:.4g}: {stable.detail}")
            warnings.append(f"closed loop unstable: {stable.detail}")
            controller = dataclasses.replace(controller, warnings=tuple(warnings))
        return controller

    # ------------------------------------------------------------------ the checks
    @staticmethod
    def _check_controllable(plant: RailcarPlant) -> AssumptionCheck:
        return _pbh_check("controllable", *analysis.controllability_margin(plant.A, plant.B),
                          "Theorem 1: completely controllable")

    @staticmethod
    def _check_observable(plant: RailcarPlant) -> AssumptionCheck:
        return _pbh_check("observable", *analysis.observability_margin(plant.A, plant.C),
                          "Theorem 1: completely observable")

    @staticmethod
    def _check_minimum_phase(zeros: np.ndarray) -> AssumptionCheck:
        passed = analysis.in_open_left_half_plane(zeros)
        worst = zeros[np.argmax(zeros.real)] if len(zeros) else None
        detail = (f"{len(zeros)} invariant zeros, largest real part {_max_real(zeros):.6g}"
                  + (f" (zero {worst:.6g})" if worst is not None else ""))
        return AssumptionCheck("minimum_phase", passed, detail, "assumption (i): minimum phase",
                               {"zeros": zeros, "max_real": _max_real(zeros)})

    @staticmethod
    def _check_matched(plant: RailcarPlant) -> AssumptionCheck:
        _, B_b, _, scale = analysis.balance_state_space(plant.A, plant.B, plant.C)
        Bd_b = plant.B_disturbance / scale[:, np.newaxis]
        basis, singular_values, _ = np.linalg.svd(B_b, full_matrices=False)
        basis = basis[:, singular_values > 1e-12 * singular_values[0]]
        outside = Bd_b - basis @ (basis.T @ Bd_b)
        ratio = float(np.linalg.norm(outside) / np.linalg.norm(Bd_b))
        return AssumptionCheck("matched_disturbance", ratio < MATCHED_RTOL,
                               f"part of the disturbance input outside range(B): {ratio:.3g} of its norm",
                               "assumption (ii): matched disturbance chi = B g", {"unmatched_fraction": ratio})

    def _relative_degree(self, plant: RailcarPlant, degree: analysis.RelativeDegree
                         ) -> tuple[int, np.ndarray | None, tuple[float, ...], AssumptionCheck]:
        reference = "assumption (iii): H_k = 0 for k < rho"
        lowest = min(degree.row_degrees)
        rho = self.rho if self.rho is not None else (degree.rho if degree.uniform else max(degree.row_degrees))
        if rho < 1:
            raise DesignError(f"rho must be at least 1, got {rho}")
        parameters, _ = analysis.markov_parameters(plant.A, plant.B, plant.C, rho)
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
        neglect = AssumptionCheck("relative_degree", self.rho is not None, detail, reference,
                                  {"row_degrees": degree.row_degrees, "neglected_norms": norms})
        if self.rho is not None:
            neglect = dataclasses.replace(neglect, detail=detail + "; accepted because rho was given")
        return rho, H_rho, norms, neglect

    # ------------------------------------------------------------------ the matrices
    def _boundary_layer_matrices(self, nu: int, r: int) -> np.ndarray:
        if self.boundary_layer_coefficients is not None:
            D = np.asarray(self.boundary_layer_coefficients, dtype=float)
            if D.shape != (nu + 1, r, r):
                raise DesignError(f"boundary_layer_coefficients must have shape {(nu + 1, r, r)} "
                                  f"(D_0 .. D_nu), got {D.shape}")
            return D.copy()
        d = polynomial_from_roots(boundary_layer_roots(nu, self.boundary_layer, self.boundary_layer_bandwidth))
        return d[:, np.newaxis, np.newaxis] * np.eye(r)

    def _sliding_matrices(self, rho: int, r: int) -> np.ndarray:
        if self.sliding_coefficients is not None:
            N_bar = np.asarray(self.sliding_coefficients, dtype=float)
            if N_bar.shape != (rho, r, r):
                raise DesignError(f"sliding_coefficients must have shape {(rho, r, r)} "
                                  f"(N_bar_0 .. N_bar_(rho-1)), got {N_bar.shape}")
            return N_bar.copy()
        poles = (np.full(rho, DEFAULT_SLIDING_POLE, dtype=complex) if self.sliding_poles is None
                 else np.asarray(self.sliding_poles, dtype=complex))
        if len(poles) != rho:
            raise DesignError(f"give rho = {rho} sliding poles, got {len(poles)}")
        n = polynomial_from_roots(poles)
        return n[:rho, np.newaxis, np.newaxis] * np.eye(r)

    def _W(self, r: int) -> np.ndarray:
        if self.W is not None:
            W = np.asarray(self.W, dtype=float)
            if W.shape != (r, r):
                raise DesignError(f"W must be {r}x{r}, got {W.shape}")
            return W.copy()
        if not (np.isfinite(self.recovery_time) and self.recovery_time > 0):
            raise DesignError(f"recovery_time must be finite and positive, got {self.recovery_time!r}")
        return -np.eye(r) / self.recovery_time


def _pbh_check(name: str, margin: float, where: complex, reference: str) -> AssumptionCheck:
    return AssumptionCheck(name, margin > analysis.PBH_RTOL,
                           f"smallest scaled PBH singular value {margin:.3g} (at lambda = {where:.4g}; "
                           f"threshold {analysis.PBH_RTOL:.0e})", reference, {"pbh_margin": margin})


def _hurwitz_check(name: str, roots: np.ndarray, what: str, reference: str) -> AssumptionCheck:
    passed = bool(len(roots) > 0 and np.all(np.real(roots) < 0))
    detail = f"{what}: {len(roots)} roots, largest real part {_max_real(roots):.6g}"
    return AssumptionCheck(name, passed, detail, reference, {"roots": roots, "max_real": _max_real(roots)})


def design_sliding_controller(plant: RailcarPlant, **tuning: Any) -> SlidingManifoldController:
    """Function form of :class:`SlidingManifoldDesigner`: ``design(plant)`` with the given tuning."""
    return SlidingManifoldDesigner(**tuning).design(plant)


# --------------------------------------------------------------------------- eps
def eps_for_separation(controller: SlidingManifoldController, separation: float = DEFAULT_SEPARATION,
                       include_zeros: bool = True) -> float:
    """The eps that puts the fast poles ``separation`` times beyond the fastest slow pole.

    The eps -> 0 limits are used: fast poles ``boundary-layer roots / eps``, slow poles the
    sliding roots and (with ``include_zeros``) the plant's invariant zeros, so
    ``eps = min |boundary roots| / (separation * max |slow poles|)``.
    """
    if not (np.isfinite(separation) and separation > 0):
        raise DesignError(f"separation must be finite and positive, got {separation!r}")
    slow = controller.predicted_slow_poles if include_zeros else controller.sliding_roots
    fastest_slow = float(np.max(np.abs(slow)))
    slowest_fast = float(np.min(np.abs(controller.boundary_layer_roots)))
    return slowest_fast / (separation * fastest_slow)


#: The scan for the largest stable eps starts here and never goes below it.
EPS_SCAN_LOWEST = 1.0e-9
#: Points per decade of the upward scan, and the relative width at which bisection stops.
EPS_SCAN_PER_DECADE = 6
EPS_BISECTION_RTOL = 1.0e-3


def max_stable_eps(controller: SlidingManifoldController, upper: float = 1.0,
                   lowest: float = EPS_SCAN_LOWEST) -> float | None:
    """eps_0 of Theorem 1: the largest eps such that the closed loop is stable on all of (0, eps_0].

    A geometric scan upward from ``lowest`` finds the first unstable eps (stability need not be
    monotone in eps, so the first loss of stability is what bounds (0, eps_0]); bisection in
    log eps then locates the boundary to :data:`EPS_BISECTION_RTOL`. Returns ``upper`` when the
    loop is stable on the whole scan and ``None`` when it is unstable already at ``lowest``.
    """
    if not controller.with_eps(lowest).closed_loop_stable:
        return None
    decades = np.log10(upper / lowest)
    grid = np.logspace(np.log10(lowest), np.log10(upper), max(2, int(np.ceil(decades * EPS_SCAN_PER_DECADE)) + 1))
    stable_below = grid[0]
    for eps in grid[1:]:
        if not controller.with_eps(eps).closed_loop_stable:
            low, high = stable_below, eps
            while high / low > 1.0 + EPS_BISECTION_RTOL:
                middle = np.sqrt(low * high)
                low, high = (middle, high) if controller.with_eps(middle).closed_loop_stable else (low, middle)
            return float(low)
        stable_below = eps
    return float(upper)
