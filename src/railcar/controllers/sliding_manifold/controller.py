"""A designed sliding-manifold controller (equation (15) of the paper) with everything its design
computed: the coefficient matrices, the assumption report, the left matrix fraction and its
realisation, the closed-loop poles on the true plant and eps_0."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, ClassVar

import numpy as np

from ...errors import DesignError
from ...lti import LeftMatrixFraction, NamedSystem, Plant, StateSpaceRealization, determinant_roots
from ...lti.balance import balance_state_space
from ...units import as_positive
from ..base import check_plant_fits, controller_header
from .assumptions import CLOSED_LOOP_CHECK, UNSTABLE_WARNING, AssumptionReport, check_closed_loop
from .eps_scan import EPS_SCAN_UPPER, EpsScan, scan_eps
from .loop import equivalent_closed_loop, equivalent_closed_loop_matrix

__all__ = ["REALIZATION_CHECK_FREQUENCIES", "SlidingManifoldController"]

#: Coefficients below this fraction of the largest are treated as zero when deciding
#: whether the controller is diagonal (decentralised).
DIAGONAL_RTOL = 1.0e-12
#: Frequencies (rad/s) at which the realisation is checked against direct evaluation of the fraction.
REALIZATION_CHECK_FREQUENCIES = np.logspace(-2, 4, 50)


def _is_diagonal(matrix: np.ndarray, scale: float) -> bool:
    off = matrix - np.diag(np.diag(matrix))
    return bool(np.max(np.abs(off), initial=0.0) <= DIAGONAL_RTOL * scale)


def monic_stack(N_bar: np.ndarray) -> np.ndarray:
    """``N_bar_0 .. N_bar_(rho-1)`` with the identity appended: the coefficients of condition (14)."""
    r = N_bar.shape[1]
    return np.concatenate([N_bar, np.eye(r)[np.newaxis]], axis=0)


def _complex_list(values: np.ndarray) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in values]


@dataclass(frozen=True)
class SlidingManifoldController:
    """A designed controller (equation (15)) with everything the design computed.

    ``D[k]`` are ``D_0 .. D_nu`` (``D_0`` only enters condition (10) and ``N_rho``),
    ``N_bar[k]`` are ``N_bar_0 .. N_bar_(rho-1)``, ``N[k]`` are ``N_0 .. N_rho``.
    ``lower_markov_norms`` are ``||H_k||`` for ``k < rho``; :attr:`neglected_markov` states their
    size at the boundary-layer frequency ``1 / eps`` relative to the term designed for.

    As a :class:`~railcar.controllers.Controller`, its input is the measured output y (the law
    acts on ``sigma = -y``, equation (5) with ``eta = 0``) and its output the actuator forces u.

    Made by :meth:`SlidingManifoldDesigner.design
    <railcar.controllers.sliding_manifold.designer.SlidingManifoldDesigner.design>`;
    the fields are not checked here. ``r`` below is the number of channels (inputs = outputs).

    Parameters
    ----------
    plant : Plant
        The plant the controller was designed for, SI units.
    rho : int
        The design relative degree.
    nu : int
        The controller order per channel, ``nu >= rho``.
    eps : float
        The singular-perturbation parameter, s (the time scale of the fast variable ``p = eps s``).
    H_rho : numpy.ndarray of shape (r, r)
        The first non-zero Markov parameter ``C A^(rho-1) B`` of the plant, SI units of the signals
        (output unit per N s^rho).
    D : numpy.ndarray of shape (nu + 1, r, r)
        ``D_0 .. D_nu``, the coefficients of the boundary-layer polynomial in ``p`` (condition (10)).
    N_bar : numpy.ndarray of shape (rho, r, r)
        ``N_bar_0 .. N_bar_(rho-1)``, the coefficients of the sliding polynomial (condition (14)).
    N : numpy.ndarray of shape (rho + 1, r, r)
        ``N_0 .. N_rho`` of the numerator ``N(s)``, ``N_rho = D_0 H_rho^-1``, ``N_k = N_rho N_bar_k``
        (SI units of the signals).
    W : numpy.ndarray of shape (r, r)
        The Hurwitz matrix of equation (5), 1/s.
    assumptions : AssumptionReport
        The checks of Theorem 1's assumptions (and of the closed loop on the true plant).
    warnings : tuple of str, optional
        The failures a design told to proceed passed over; default none.
    plant_zeros : numpy.ndarray, optional
        The plant's invariant zeros, 1/s, complex; default none.
    lower_markov_norms : tuple of float, optional
        ``||H_k||`` for ``k = 1 .. rho - 1`` (SI units of the signals); default none.
    scan : EpsScan or None, optional
        The eps scan, when it has been made (:attr:`eps_scan` makes it on first use); default ``None``.
    search : dict or None, optional
        The record of a constrained search that chose this design (plain data, exported as ``search``);
        default ``None``.
    """

    name: ClassVar[str] = "sliding-manifold"

    plant: Plant = field(repr=False)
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
    scan: EpsScan | None = field(default=None, repr=False, compare=False)
    search: dict[str, Any] | None = field(default=None, repr=False, compare=False)

    # ------------------------------------------------------------------ the Controller interface
    @property
    def sensor_layout(self) -> str:
        """The design plant's sensor layout name (``plant.layout``)."""
        return self.plant.layout

    @cached_property
    def realization(self) -> StateSpaceRealization:
        """From the measured outputs y to the forces u: :attr:`sigma_realization` driven by ``sigma = -y``."""
        return self.sigma_realization.negated_input()

    def frequency_response(self, s: complex) -> np.ndarray:
        """``K(s) = -D(eps s)^-1 N(s)`` by direct evaluation of the fraction (15).

        Accurate where any state-space form would cancel its ``O(eps^-nu)`` feedthrough.

        Parameters
        ----------
        s : complex
            The Laplace variable, rad/s (``1j * omega`` on the imaginary axis).

        Returns
        -------
        numpy.ndarray of shape (r, r)
            ``K(s)`` from y to u, complex: N per unit of each measured output.
        """
        return -self.fraction(s)

    def closed_loop(self, plant: Plant | None = None) -> NamedSystem:
        """The loop with ``plant`` (default: the design plant) in the eps-robust coordinates of
        :func:`~railcar.controllers.sliding_manifold.loop.equivalent_closed_loop`.

        Parameters
        ----------
        plant : Plant or None, optional
            A plant with the design plant's measured outputs and inputs; ``None`` (the default) for
            the design plant.

        Returns
        -------
        NamedSystem
            The closed loop of ``plant`` with ``D(eps s)^-1 N(s)`` acting on ``sigma = -y``.

        Raises
        ------
        InterconnectionError
            When ``plant`` is not a plant or does not measure and actuate the design plant's signals.
        """
        plant = self.plant if plant is None else check_plant_fits(self, plant)
        return equivalent_closed_loop(plant.system, self.D, self.N, self.eps)

    def to_dict(self) -> dict[str, Any]:
        """The design as plain data: the header of every controller, then rho, nu, eps, eps_0, the
        poles, the assumption report and the realisation check. Every field carries its unit in its
        name (``_s``, ``_per_s``, ``_rad_s``; ``_si``: SI units of the signals; ``_in_p``: the fast
        variable p = eps s, no unit); complex values are ``[real, imaginary]``."""
        slow, fast = self.split_poles()
        scan = self.eps_scan
        return controller_header(self) | {
            "rho": self.rho,
            "nu": self.nu,
            "eps_s": self.eps,
            "eps_0_s": scan.eps_0,
            "eps_0_note": scan.note,
            "eps_scan": scan.to_dict(),
            "closed_loop_max_real_eigenvalue_per_s": self.closed_loop_spectral_abscissa,
            "time_scale_separation": self.time_scale_separation,
            "decentralised": self.decentralised,
            "slow_pole_magnitudes_rad_s": [float(np.min(np.abs(slow))), float(np.max(np.abs(slow)))],
            "fast_pole_magnitudes_rad_s": [float(np.min(np.abs(fast))), float(np.max(np.abs(fast)))],
            "H_rho_si": self.H_rho.tolist(),
            "W_per_s": self.W.tolist(),
            "fraction": {"form": "u(s) = (sum_k D_k (eps s)^k, k >= 1)^-1 (sum_k N_k s^k) sigma(s), sigma = -y",
                         "D_coefficients": self.D.tolist(), "N_bar_coefficients": self.N_bar.tolist(),
                         "N_coefficients_si": self.N.tolist()},
            "sliding_roots_per_s": _complex_list(self.sliding_roots),
            "boundary_layer_roots_in_p": _complex_list(self.boundary_layer_roots),
            "slow_poles_per_s": _complex_list(slow),
            "fast_poles_per_s": _complex_list(fast),
            "realization": self.sigma_realization.method,
            "realization_max_relative_error": self.realization_error(),
            "neglected_markov": {str(k): v for k, v in self.neglected_markov.items()},
            "assumptions": self.assumptions.as_dict(),
            "warnings": list(self.warnings),
        } | ({"search": self.search} if self.search is not None else {})

    # ------------------------------------------------------------------ sizes
    @property
    def n_channels(self) -> int:
        """The number of channels ``r`` (inputs, equal to the measured outputs)."""
        return self.D.shape[1]

    @property
    def order(self) -> int:
        """Order of the realised controller: r nu (8 for nu = 2, 16 for nu = 4 with r = 4)."""
        return self.n_channels * self.nu

    # ------------------------------------------------------------------ the fraction and its realisation
    @cached_property
    def fraction(self) -> LeftMatrixFraction:
        """``C(s, eps) = D(eps s)^-1 N(s)`` from sigma to u, equation (15): the denominator without D_0."""
        denominator = self.D.copy()
        denominator[0] = 0.0
        return LeftMatrixFraction(denominator, self.N, self.eps)

    @cached_property
    def sigma_realization(self) -> StateSpaceRealization:
        """The balanced observer-form realisation of :attr:`fraction` (input sigma)."""
        return self.fraction.realization(balance=True)

    def realization_error(self, frequencies: np.ndarray = REALIZATION_CHECK_FREQUENCIES) -> float:
        """Largest relative 2-norm difference between :attr:`sigma_realization` and direct evaluation of
        :attr:`fraction` over ``frequencies`` (rad/s).

        Parameters
        ----------
        frequencies : numpy.ndarray, optional
            The angular frequencies checked, rad/s (positive); default
            :data:`REALIZATION_CHECK_FREQUENCIES` (50 from 0.01 to 10^4 rad/s).

        Returns
        -------
        float
            ``max ||R(jw) - C(jw)||_2 / ||C(jw)||_2`` over ``frequencies``, dimensionless.
        """
        realization, fraction = self.sigma_realization, self.fraction
        return max(float(np.linalg.norm(realization.frequency_response(1j * w) - fraction(1j * w), 2)
                         / np.linalg.norm(fraction(1j * w), 2)) for w in frequencies)

    # ------------------------------------------------------------------ closed loop
    @cached_property
    def closed_loop_poles(self) -> np.ndarray:
        """Closed-loop poles on the design plant (1/s), from the eps-robust equivalent form, sorted by magnitude."""
        A, B, C, _ = balance_state_space(self.plant.A, self.plant.B, self.plant.C)
        poles = np.linalg.eigvals(equivalent_closed_loop_matrix(A, B, C, self.D, self.N, self.eps))
        return poles[np.argsort(np.abs(poles))]

    @property
    def closed_loop_spectral_abscissa(self) -> float:
        """Largest real part of the closed-loop poles (negative when stable), 1/s."""
        return float(np.max(self.closed_loop_poles.real))

    @property
    def closed_loop_stable(self) -> bool:
        """Whether the closed loop on the design plant is stable (spectral abscissa below 0 1/s)."""
        return self.closed_loop_spectral_abscissa < 0.0

    def split_poles(self) -> tuple[np.ndarray, np.ndarray]:
        """The closed-loop poles split into the n slow and r nu fast ones (by magnitude).

        As eps -> 0 the slow ones tend to :attr:`predicted_slow_poles` and the fast ones to
        :attr:`predicted_fast_poles`.

        Returns
        -------
        slow : numpy.ndarray of shape (n,)
            The ``n`` (plant order) poles of smallest magnitude, 1/s, complex.
        fast : numpy.ndarray of shape (r nu,)
            The others, 1/s, complex; both sorted by magnitude.
        """
        n = self.plant.A.shape[0]
        return self.closed_loop_poles[:n], self.closed_loop_poles[n:]

    @property
    def time_scale_separation(self) -> float:
        """``min |fast pole| / max |slow pole|`` of the actual closed loop, dimensionless."""
        slow, fast = self.split_poles()
        return float(np.min(np.abs(fast)) / np.max(np.abs(slow)))

    @property
    def eps_scan(self) -> EpsScan:
        """eps_0 of Theorem 1 (:func:`~railcar.controllers.sliding_manifold.eps_scan.scan_eps` up to
        ``max(10, eps)``); computed once, and kept by :meth:`with_eps` (it does not depend on eps)."""
        if self.scan is None:
            object.__setattr__(self, "scan", scan_eps(self, upper=max(EPS_SCAN_UPPER, self.eps)))
        return self.scan

    # ------------------------------------------------------------------ the eps -> 0 limits
    @property
    def predicted_slow_poles(self) -> np.ndarray:
        """The eps -> 0 limit of the slow closed-loop poles (1/s): roots of (14) and the plant's zeros."""
        return np.concatenate([self.sliding_roots, self.plant_zeros])

    @property
    def sliding_roots(self) -> np.ndarray:
        """Roots of ``det(s^rho I + N_bar_(rho-1) s^(rho-1) + ... + N_bar_0)``, condition (14), 1/s."""
        return determinant_roots(monic_stack(self.N_bar))

    @property
    def boundary_layer_roots(self) -> np.ndarray:
        """Roots of ``det(D_nu p^nu + ... + D_0)``, condition (10), in the fast variable p = eps s."""
        return determinant_roots(self.D)

    @property
    def predicted_fast_poles(self) -> np.ndarray:
        """The eps -> 0 limit of the fast closed-loop poles (1/s): boundary-layer roots / eps."""
        return self.boundary_layer_roots / self.eps

    @property
    def neglected_markov(self) -> dict[int, float]:
        """``k -> ||H_k|| (1 / eps)^(rho - k) / ||H_rho||`` (dimensionless) for each non-zero lower Markov parameter."""
        scale = np.linalg.norm(self.H_rho, 2)
        return {k: float(norm / self.eps ** (self.rho - k) / scale)
                for k, norm in enumerate(self.lower_markov_norms, start=1) if norm > 0}

    @property
    def decentralised(self) -> bool:
        """True when every controller matrix (D_k, N_k, W) is diagonal: one loop per channel."""
        scale_D = np.max(np.abs(self.D))
        scale_N = np.max(np.abs(self.N))
        return (all(_is_diagonal(m, scale_D) for m in self.D)
                and all(_is_diagonal(m, scale_N) for m in self.N)
                and _is_diagonal(self.W, np.max(np.abs(self.W))))

    def with_eps(self, eps: float) -> SlidingManifoldController:
        """The same design with another eps (all other matrices, and the eps scan, unchanged).

        A check of the closed loop in :attr:`assumptions` (and its warning) is made again at the new
        eps: what the design reports, and an export holds, is the loop of the eps it holds.

        Parameters
        ----------
        eps : float
            The new singular-perturbation parameter, s.

        Returns
        -------
        SlidingManifoldController
            A copy at ``eps``.

        Raises
        ------
        DesignError
            When ``eps`` is not a finite positive number.
        """
        moved = dataclasses.replace(self, eps=as_positive("eps", eps, "s", DesignError))
        if any(check.name == CLOSED_LOOP_CHECK for check in self.assumptions):
            return moved.with_closed_loop_check()
        return moved

    def with_closed_loop_check(self) -> SlidingManifoldController:
        """The controller with the check of its closed loop on the true plant at its own eps.

        The check goes in :attr:`assumptions` (in place of any earlier one) and, when that loop is
        unstable, the warning saying so in :attr:`warnings` (in place of any earlier one).

        Returns
        -------
        SlidingManifoldController
            A copy with that check and warning (its closed-loop poles kept: the loop is the same).
        """
        check = check_closed_loop(self.closed_loop_spectral_abscissa, self.eps)
        warnings = tuple(warning for warning in self.warnings if not warning.startswith(UNSTABLE_WARNING))
        if not check.passed:
            warnings += (f"{UNSTABLE_WARNING}{check.detail}",)
        checked = dataclasses.replace(self, assumptions=self.assumptions.replaced(check), warnings=warnings)
        checked.__dict__["closed_loop_poles"] = self.closed_loop_poles  # the same loop: its poles are kept
        return checked
