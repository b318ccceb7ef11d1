"""The paper's design procedure (Section 3, Theorem 1) for the MIMO high-order sliding-manifold
output feedback.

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
   the slow ones (:func:`~railcar.controllers.sliding_manifold.eps_scan.eps_for_separation`), or
   half of eps_0 (:func:`~railcar.controllers.sliding_manifold.eps_scan.scan_eps`) when that is smaller.

:meth:`SlidingManifoldDesigner.design` checks every assumption of Theorem 1
(:mod:`~railcar.controllers.sliding_manifold.assumptions`) and the closed loop on the true plant,
and returns a :class:`~railcar.controllers.sliding_manifold.controller.SlidingManifoldController`.
A failed assumption raises its own exception unless ``proceed=True``; the result then carries
the failure in ``warnings``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ...errors import DesignError, UnstableDesignError, ValidationError
from ...lti import Plant, determinant_roots, polynomial_from_roots
from ...lti.structure import SINGULAR_CONDITION, invariant_zeros_of, relative_degree_of
from ...units import as_array, as_integer, as_positive, shown
from ..base import check_plant
from .assumptions import (
    AssumptionCheck,
    AssumptionReport,
    check_closed_loop,
    check_controllable,
    check_hurwitz,
    check_markov_parameter_invertible,
    check_matched_disturbance,
    check_minimum_phase,
    check_observable,
    check_order,
    check_relative_degree,
    raise_for,
)
from .controller import SlidingManifoldController, monic_stack
from .eps_scan import DEFAULT_SEPARATION, EPS_SCAN_UPPER, eps_for_separation, scan_eps

__all__ = [
    "BOUNDARY_LAYERS",
    "DEFAULT_RECOVERY_TIME",
    "DEFAULT_SLIDING_POLE",
    "SlidingManifoldDesigner",
    "boundary_layer_roots",
]

#: Default sliding pole (rad/s), repeated rho times: sigma and its derivatives decay critically
#: damped at this rate. (For the bogie layout this gives a larger eps_0 than a Butterworth pattern.)
DEFAULT_SLIDING_POLE = -10.0
#: Default output recovery time (s): W = -I / recovery_time.
DEFAULT_RECOVERY_TIME = 0.1
#: The patterns of the default boundary-layer roots.
BOUNDARY_LAYERS = ("butterworth", "repeated")


def boundary_layer_roots(nu: int, kind: str = "repeated", bandwidth: float = 1.0) -> np.ndarray:
    """Roots of the default boundary-layer polynomial of degree ``nu`` (in the fast variable p).

    ``repeated``: all at ``-bandwidth``; ``butterworth``: the Butterworth pattern of radius
    ``bandwidth``. The fast closed-loop poles tend to these roots divided by eps.

    Parameters
    ----------
    nu : int
        The degree (the controller order per channel).
    kind : str, optional
        ``"repeated"`` (the default) or ``"butterworth"`` (:data:`BOUNDARY_LAYERS`).
    bandwidth : float, optional
        The roots' radius in ``p = eps s``, dimensionless; default 1.

    Returns
    -------
    numpy.ndarray of shape (nu,)
        The roots, complex, in the fast variable ``p`` (dimensionless).

    Raises
    ------
    DesignError
        When ``bandwidth`` is not a finite positive number or ``kind`` is unknown.
    """
    bandwidth = as_positive("boundary-layer bandwidth", bandwidth, "", DesignError)
    if kind == "repeated":
        return np.full(nu, -bandwidth, dtype=complex)
    if kind == "butterworth":
        angles = np.pi * (2 * np.arange(1, nu + 1) + nu - 1) / (2 * nu)
        return bandwidth * np.exp(1j * angles)
    raise DesignError(f"unknown boundary-layer kind {kind!r}; use one of {', '.join(BOUNDARY_LAYERS)}")


def _real_polynomial(roots: Sequence[complex], what: str) -> np.ndarray:
    try:
        return polynomial_from_roots(roots)
    except ValidationError as error:
        raise DesignError(f"{what}: {error}") from None


@dataclass
class SlidingManifoldDesigner:
    """Tuning of the paper's design procedure; :meth:`design` applies it to a plant.

    Parameters
    ----------
    nu : int or None, optional
        Controller order per channel, ``nu >= rho``; default (``None``) ``rho``.
    rho : int or None, optional
        Design relative degree, at least 1; default (``None``) the plant's. A larger value neglects
        lower Markov parameters that are structurally non-zero but small (reported in
        ``neglected_markov``; the closed loop is still checked on the true plant).
    boundary_layer : str, optional
        ``"butterworth"`` (default) or ``"repeated"`` roots for ``D_k = d_k I``; for the bogie
        layout the Butterworth pattern allows a larger eps_0.
    boundary_layer_bandwidth : float, optional
        Radius of those roots in the fast variable ``p = eps s``, dimensionless; default 1.
    boundary_layer_coefficients : numpy.ndarray of shape (nu + 1, r, r) or None, optional
        Full matrices ``D_0 .. D_nu`` (``r`` the number of inputs) instead of the default, the
        coefficients of ``D(p)`` in the fast variable ``p = eps s`` (condition (10)); ``D_0`` and
        ``D_nu`` must be invertible.
    sliding_poles : sequence of complex or None, optional
        ``rho`` roots of the sliding polynomial for ``N_bar_k = n_k I`` (rad/s, in conjugate pairs);
        default :data:`DEFAULT_SLIDING_POLE` (-10 rad/s) repeated.
    sliding_coefficients : numpy.ndarray of shape (rho, r, r) or None, optional
        Full matrices ``N_bar_0 .. N_bar_(rho-1)`` instead (``N_bar_k`` in s^(k - rho), condition (14)).
    W : numpy.ndarray of shape (r, r) or None, optional
        The Hurwitz matrix of equation (5), 1/s; default (``None``) ``-I / recovery_time``.
    recovery_time : float, optional
        The output recovery time of the default ``W``, s; default :data:`DEFAULT_RECOVERY_TIME` (0.1 s).
    eps : float or None, optional
        The singular-perturbation parameter (s); default (``None``) chosen by the separation rule with
        ``separation``, halved eps_0 when that is smaller.
    separation : float, optional
        How many times faster than the fastest slow pole the fast poles are put when eps is chosen
        (:func:`~railcar.controllers.sliding_manifold.eps_for_separation`), dimensionless; default 10.
    proceed : bool, optional
        Return a design whose assumptions fail (recorded in ``warnings``) instead of raising;
        default ``False``.

    Raises
    ------
    DesignError
        When a scalar setting is not of its kind: ``nu`` or ``rho`` not an integer (``rho`` below 1),
        ``boundary_layer`` unknown, ``boundary_layer_bandwidth``, ``recovery_time``, ``eps`` or
        ``separation`` not a finite positive number, or ``proceed`` not a bool.
    """

    name: ClassVar[str] = "sliding-manifold"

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

    def __post_init__(self) -> None:
        self._check_settings()

    def _check_settings(self) -> None:
        """The scalar settings, or :class:`~railcar.errors.DesignError` naming the one that is not of its
        kind; checked at construction and again by :meth:`design` (the settings may have changed)."""
        error = DesignError
        if self.nu is not None:
            self.nu = as_integer("nu", self.nu, error=error)
        if self.rho is not None:
            self.rho = as_integer("rho", self.rho, minimum=1, error=error)
        if not isinstance(self.boundary_layer, str) or self.boundary_layer not in BOUNDARY_LAYERS:
            raise error(f"unknown boundary-layer kind {self.boundary_layer!r}; use one of {', '.join(BOUNDARY_LAYERS)}")
        self.boundary_layer_bandwidth = as_positive("boundary-layer bandwidth", self.boundary_layer_bandwidth, "",
                                                    error)
        self.recovery_time = as_positive("recovery time", self.recovery_time, "s", error)
        if self.eps is not None:
            self.eps = as_positive("eps", self.eps, "s", error)
        self.separation = as_positive("separation", self.separation, "", error)
        if not isinstance(self.proceed, bool):
            raise error(f"proceed must be True or False, got {shown(self.proceed)}")

    def design(self, plant: Plant) -> SlidingManifoldController:
        """Check Theorem 1's assumptions on ``plant`` and compute the controller.

        Follows the four steps of the module docstring, then checks the closed loop on the true
        plant at the chosen eps.

        Parameters
        ----------
        plant : Plant
            The plant, SI units, with as many measured outputs as inputs (Theorem 1).

        Returns
        -------
        SlidingManifoldController
            The controller at the chosen eps, with its assumption report, the closed-loop check, the
            eps scan when eps was chosen (not given) and, with ``proceed``, the failures in ``warnings``.

        Raises
        ------
        ValidationError
            When ``plant`` is not a plant.
        DesignError
            When a setting is not of its kind (see the class), the plant has not as many outputs as
            inputs, a coefficient array, ``sliding_poles`` or ``W`` has the wrong shape or a complex
            root without its conjugate, or ``D_0`` or ``D_nu`` is singular.
        AssumptionError
            When an assumption of Theorem 1 fails (its own subclass:
            :class:`~railcar.errors.NotControllableError`, :class:`~railcar.errors.NotObservableError`,
            :class:`~railcar.errors.NonMinimumPhaseError`, :class:`~railcar.errors.UnmatchedDisturbanceError`,
            :class:`~railcar.errors.SingularMarkovParameterError`, :class:`~railcar.errors.OrderError`,
            :class:`~railcar.errors.NotHurwitzError`), unless ``proceed``; a relative degree that
            leaves ``H_rho`` undefined, ``nu`` below 1 or a singular ``H_rho`` raise even with ``proceed``.
        UnstableDesignError
            When the closed loop on the plant is unstable at the chosen eps, unless ``proceed``.
        """
        check_plant(plant)
        self._check_settings()
        checks: list[AssumptionCheck] = []
        warnings: list[str] = []

        def record(check: AssumptionCheck, fatal: bool = False) -> None:
            checks.append(check)
            if check.passed:
                return
            if fatal or not self.proceed:
                raise_for(check)
            warnings.append(f"{check.reference} fails: {check.detail}")

        r = plant.B.shape[1]
        if plant.C.shape[0] != r:
            raise DesignError(f"Theorem 1 needs as many outputs as inputs: {plant.C.shape[0]} outputs, "
                              f"{r} inputs")
        record(check_controllable(plant))
        record(check_observable(plant))
        zeros = invariant_zeros_of(plant.A, plant.B, plant.C)
        record(check_minimum_phase(zeros))
        record(check_matched_disturbance(plant))

        rho_given = None if self.rho is None else as_integer("rho", self.rho, minimum=1, error=DesignError)
        degree = relative_degree_of(plant.A, plant.B, plant.C)
        rho, H_rho, lower_norms, check = check_relative_degree(plant, degree, rho_given)
        record(check, fatal=H_rho is None)
        nu = rho if self.nu is None else as_integer("nu", self.nu, error=DesignError)
        record(check_order(nu, rho), fatal=nu < 1)
        invertible = check_markov_parameter_invertible(H_rho, rho)
        record(invertible, fatal=not invertible.passed)

        D = self._boundary_layer_matrices(nu, r)
        record(check_hurwitz("condition_10", determinant_roots(D),
                             "det(D_nu s^nu + ... + D_1 s + D_0)", "condition (10)"))
        if np.linalg.cond(D[0]) > SINGULAR_CONDITION or np.linalg.cond(D[nu]) > SINGULAR_CONDITION:
            raise DesignError("D_0 and D_nu must be invertible (D_0 = N_rho H_rho, and D_nu makes the "
                              "controller's denominator row reduced)")
        N_bar = self._sliding_matrices(rho, r)
        record(check_hurwitz("condition_14", determinant_roots(monic_stack(N_bar)),
                             "det(s^rho I + N_bar_(rho-1) s^(rho-1) + ... + N_bar_0)", "condition (14)"))
        N_rho = D[0] @ np.linalg.inv(H_rho)
        N = np.concatenate([np.einsum("ij,kjl->kil", N_rho, N_bar), N_rho[np.newaxis]], axis=0)
        record(check_hurwitz("condition_11", determinant_roots(N), "det(N_rho s^rho + ... + N_0)",
                             "condition (11)"))
        W = self._W(r)
        record(check_hurwitz("condition_12", np.linalg.eigvals(W), "eigenvalues of W",
                             "condition (12): Re lambda_max(W) < gamma < 0"))

        controller = SlidingManifoldController(
            plant=plant, rho=rho, nu=nu, eps=1.0, H_rho=H_rho, D=D, N_bar=N_bar, N=N, W=W,
            assumptions=AssumptionReport(tuple(checks)), warnings=tuple(warnings),
            plant_zeros=zeros, lower_markov_norms=lower_norms)
        controller = self._with_chosen_eps(controller)
        eps = controller.eps
        stable = check_closed_loop(controller.closed_loop_spectral_abscissa, eps)
        if not stable.passed and not self.proceed:
            raise UnstableDesignError(f"the closed loop is unstable at eps = {eps:.4g}: {stable.detail}")
        # the check (and its warning) is of the eps the controller holds: with_eps keeps it so
        return controller.with_closed_loop_check()

    def _with_chosen_eps(self, controller: SlidingManifoldController) -> SlidingManifoldController:
        """Step 4: the given eps, or the separation rule capped at half of eps_0. The eps scan is
        kept on the result (it does not depend on eps)."""
        if self.eps is not None:
            return controller.with_eps(as_positive("eps", self.eps, "s", DesignError))
        eps = eps_for_separation(controller, self.separation)
        scan = scan_eps(controller, upper=max(eps, EPS_SCAN_UPPER))
        if scan.eps_0 is not None:
            eps = min(eps, scan.eps_0 / 2.0)
        return dataclasses.replace(controller.with_eps(eps), scan=scan)

    # ------------------------------------------------------------------ the matrices
    def _boundary_layer_matrices(self, nu: int, r: int) -> np.ndarray:
        if self.boundary_layer_coefficients is not None:
            D = as_array("boundary_layer_coefficients", self.boundary_layer_coefficients, DesignError)
            if D.shape != (nu + 1, r, r):
                raise DesignError(f"boundary_layer_coefficients must have shape {(nu + 1, r, r)} "
                                  f"(D_0 .. D_nu), got {D.shape}")
            return D.copy()
        d = _real_polynomial(boundary_layer_roots(nu, self.boundary_layer, self.boundary_layer_bandwidth),
                             "boundary-layer roots")
        return d[:, np.newaxis, np.newaxis] * np.eye(r)

    def _sliding_matrices(self, rho: int, r: int) -> np.ndarray:
        if self.sliding_coefficients is not None:
            N_bar = as_array("sliding_coefficients", self.sliding_coefficients, DesignError)
            if N_bar.shape != (rho, r, r):
                raise DesignError(f"sliding_coefficients must have shape {(rho, r, r)} "
                                  f"(N_bar_0 .. N_bar_(rho-1)), got {N_bar.shape}")
            return N_bar.copy()
        poles = (np.full(rho, DEFAULT_SLIDING_POLE, dtype=complex) if self.sliding_poles is None
                 else as_array("sliding_poles", self.sliding_poles, DesignError, complex_values=True))
        if poles.ndim != 1 or len(poles) != rho:
            raise DesignError(f"give rho = {rho} sliding poles, got {poles.size}")
        n = _real_polynomial(poles, "sliding poles")
        return n[:rho, np.newaxis, np.newaxis] * np.eye(r)

    def _W(self, r: int) -> np.ndarray:
        if self.W is not None:
            W = as_array("W", self.W, DesignError)
            if W.shape != (r, r):
                raise DesignError(f"W must be {r}x{r}, got {W.shape}")
            return W.copy()
        recovery_time = as_positive("recovery time", self.recovery_time, "s", DesignError)
        return -np.eye(r) / recovery_time
