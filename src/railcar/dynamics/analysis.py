"""Analysis of the railcar plant: modes with their dominant degrees of freedom, and the
structural properties the controller design rests on (invariant zeros, relative degree,
controllability and observability), gathered by :func:`analyse_plant`.

The structural computations themselves are railcar-agnostic (:mod:`railcar.lti.structure`);
this module applies them to the plant from the actuator forces to the measured outputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from ..errors import ValidationError
from ..lti import Plant
from ..lti.structure import (
    PBH_RTOL,
    RelativeDegree,
    controllability_margin,
    in_open_left_half_plane,
    invariant_zeros_of,
    marginal_tolerance,
    observability_margin,
    relative_degree_of,
    stability_class,
)
from ..units import m_s_to_kmh, shown
from .assembly import DOF_NAMES, N_DOF
from .plant import RailcarPlant, check_railcar_plant

__all__ = [
    "Mode",
    "PlantAnalysis",
    "analyse_plant",
    "invariant_zeros",
    "is_controllable",
    "is_minimum_phase",
    "is_observable",
    "least_stable_mode",
    "modal_analysis",
    "relative_degree",
]

#: A DOF is dominant in a mode when it holds at least this share of the mode's kinetic energy.
DOMINANT_SHARE = 0.10


# --------------------------------------------------------------------------- modes
@dataclass(frozen=True)
class Mode:
    """One eigenvalue of A with its frequency, damping ratio and dominant degrees of freedom.

    ``energy_shares`` is the share of each DOF in the mode's mass-weighted
    amplitude ``m_i |phi_i|^2`` (kinetic energy distribution), so that metres
    and radians are compared in joules, not in their own units.

    Parameters
    ----------
    eigenvalue : complex
        The eigenvalue of the plant's A, 1/s.
    frequency_hz : float
        Its damped frequency ``|Im(lambda)| / (2 pi)``, Hz (0 for a real eigenvalue).
    damping_ratio : float
        ``-Re(lambda) / |lambda|``, dimensionless (1 for an eigenvalue at zero).
    energy_shares : dict of str to float
        The share of each degree of freedom (:data:`DOF_NAMES`) in the mode's kinetic energy,
        dimensionless, summing to 1.
    """

    eigenvalue: complex
    frequency_hz: float
    damping_ratio: float
    energy_shares: dict[str, float] = field(repr=False)

    @property
    def dominant_dofs(self) -> list[str]:
        """DOFs holding at least :data:`DOMINANT_SHARE` of the mode's kinetic energy, largest first."""
        ranked = sorted(self.energy_shares.items(), key=lambda item: -item[1])
        return [name for name, share in ranked if share >= DOMINANT_SHARE] or [ranked[0][0]]

    def to_dict(self) -> dict[str, Any]:
        return {"eigenvalue_per_s": [self.eigenvalue.real, self.eigenvalue.imag], "frequency_hz": self.frequency_hz,
                "damping_ratio": self.damping_ratio, "dominant_dofs": self.dominant_dofs}


def _mode_from_eigenpair(eigenvalue: complex, vector: np.ndarray, masses: np.ndarray) -> Mode:
    displacement = vector[:N_DOF]
    weights = masses * np.abs(displacement) ** 2
    total = weights.sum()
    shares = weights / total if total > 0 else np.full(N_DOF, 1.0 / N_DOF)
    magnitude = abs(eigenvalue)
    damping = -eigenvalue.real / magnitude if magnitude > 0 else 1.0
    return Mode(complex(eigenvalue), abs(eigenvalue.imag) / (2 * np.pi), float(damping),
                {name: float(s) for name, s in zip(DOF_NAMES, shares, strict=True)})


def modal_analysis(plant: RailcarPlant) -> list[Mode]:
    """All modes of the plant, sorted by decreasing real part (least stable first).

    There is one mode per state: 34, plus one per Maxwell element when the vehicle has series
    damper stiffness. An oscillatory mode is included twice, once per eigenvalue of its
    conjugate pair (the upper one first). The energy shares are taken from the displacement
    part of each eigenvector.

    Parameters
    ----------
    plant : RailcarPlant
        The plant (:func:`~railcar.dynamics.build_plant`).

    Returns
    -------
    list of Mode
        One :class:`Mode` per eigenvalue of ``plant.A``.

    Raises
    ------
    ValidationError
        If ``plant`` is not a :class:`~railcar.dynamics.RailcarPlant`.
    """
    check_railcar_plant(plant)
    eigenvalues, vectors = scipy.linalg.eig(plant.A)
    masses = np.diag(plant.model.mass)
    modes = [_mode_from_eigenpair(eigenvalues[i], vectors[:, i], masses)
             for i in range(len(eigenvalues))]
    return sorted(modes, key=lambda mode: (-mode.eigenvalue.real, -mode.eigenvalue.imag))


def least_stable_mode(plant: RailcarPlant) -> Mode:
    """The mode with the largest real part (the upper one of a conjugate pair).

    Parameters
    ----------
    plant : RailcarPlant
        The plant (:func:`~railcar.dynamics.build_plant`).

    Returns
    -------
    Mode
        The first mode of :func:`modal_analysis`.

    Raises
    ------
    ValidationError
        If ``plant`` is not a :class:`~railcar.dynamics.RailcarPlant`.
    """
    return modal_analysis(plant)[0]


# --------------------------------------------------------------------------- structure
def _structural(plant: object) -> Plant:
    """``plant``, or :class:`~railcar.errors.ValidationError` unless it is a plant (a
    :class:`RailcarPlant` or any :class:`~railcar.lti.Plant`, such as a :class:`~railcar.lti.LinearPlant`)."""
    if not isinstance(plant, RailcarPlant) and not isinstance(plant, Plant):
        raise ValidationError(f"plant must be a RailcarPlant (railcar.build_plant(vehicle, speed_m_s)) or a "
                              f"LinearPlant, got {shown(plant)}")
    return plant  # type: ignore[return-value]


def invariant_zeros(plant: RailcarPlant) -> np.ndarray:
    """Invariant zeros from the actuator forces to the measured outputs.

    Parameters
    ----------
    plant : RailcarPlant or Plant
        The plant: a :class:`~railcar.dynamics.RailcarPlant` or any :class:`~railcar.lti.Plant`
        (its ``A``, ``B`` and ``C``).

    Returns
    -------
    numpy.ndarray
        The invariant zeros of ``(A, B, C)``, complex, 1/s (:func:`railcar.lti.structure.invariant_zeros_of`).

    Raises
    ------
    ValidationError
        If ``plant`` is not a plant.
    """
    _structural(plant)
    return invariant_zeros_of(plant.A, plant.B, plant.C)


def is_minimum_phase(plant: RailcarPlant) -> bool:
    """True when every invariant zero lies in the open left half plane.

    Parameters
    ----------
    plant : RailcarPlant or Plant
        The plant (its ``A``, ``B`` and ``C``; see :func:`invariant_zeros`).

    Returns
    -------
    bool
        Whether the plant is minimum phase (the paper's assumption on the zeros); a zero within
        rounding of the imaginary axis counts as not in the open left half plane.

    Raises
    ------
    ValidationError
        If ``plant`` is not a plant.
    """
    return in_open_left_half_plane(invariant_zeros(plant))


def relative_degree(plant: RailcarPlant) -> RelativeDegree:
    """Relative degree of the plant from the actuator forces to the measured outputs.

    The paper's assumption (iii): the MIMO relative degree from the Markov parameters
    ``H_k = C A^(k-1) B``, with the scale-aware zero test of :func:`railcar.lti.structure.markov_parameters`.

    Parameters
    ----------
    plant : RailcarPlant or Plant
        The plant (its ``A``, ``B`` and ``C``; see :func:`invariant_zeros`).

    Returns
    -------
    RelativeDegree
        The row degrees, the common ``rho`` (``None`` when the rows disagree), ``H_rho`` in SI units
        and its condition number (:class:`~railcar.lti.structure.RelativeDegree`).

    Raises
    ------
    ValidationError
        If ``plant`` is not a plant.
    RelativeDegreeError
        If an output has all its Markov parameters zero (no input reaches it).
    """
    _structural(plant)
    return relative_degree_of(plant.A, plant.B, plant.C)


def is_controllable(plant: RailcarPlant) -> bool:
    """Scaled PBH controllability of (A, B) (see :data:`railcar.lti.structure.PBH_RTOL`).

    Parameters
    ----------
    plant : RailcarPlant or Plant
        The plant (its ``A`` and ``B``, the actuator forces).

    Returns
    -------
    bool
        Whether the controllability margin (:func:`railcar.lti.structure.controllability_margin`,
        dimensionless) exceeds ``PBH_RTOL``.

    Raises
    ------
    ValidationError
        If ``plant`` is not a plant.
    """
    _structural(plant)
    return controllability_margin(plant.A, plant.B)[0] > PBH_RTOL


def is_observable(plant: RailcarPlant) -> bool:
    """Scaled PBH observability of (A, C) (see :data:`railcar.lti.structure.PBH_RTOL`).

    Parameters
    ----------
    plant : RailcarPlant or Plant
        The plant (its ``A`` and ``C``, the measured outputs).

    Returns
    -------
    bool
        Whether the observability margin (:func:`railcar.lti.structure.observability_margin`,
        dimensionless) exceeds ``PBH_RTOL``.

    Raises
    ------
    ValidationError
        If ``plant`` is not a plant.
    """
    _structural(plant)
    return observability_margin(plant.A, plant.C)[0] > PBH_RTOL


@dataclass(frozen=True)
class PlantAnalysis:
    """Modes, relative degree, invariant zeros and PBH margins of one plant (``railcar model``).

    Parameters
    ----------
    plant : RailcarPlant
        The plant analysed.
    modes : list of Mode
        Its modes, least stable first (:func:`modal_analysis`).
    degree : RelativeDegree
        Its relative degree from the actuator forces to the measured outputs (:func:`relative_degree`).
    zeros : numpy.ndarray
        Its invariant zeros, complex, 1/s (:func:`invariant_zeros`).
    controllability_margin : float
        The scaled PBH controllability margin of ``(A, B)``, dimensionless (0: an uncontrollable mode).
    observability_margin : float
        The scaled PBH observability margin of ``(A, C)``, dimensionless (0: an unobservable mode).
    """

    plant: RailcarPlant = field(repr=False)
    modes: list[Mode] = field(repr=False)
    degree: RelativeDegree = field(repr=False)
    zeros: np.ndarray = field(repr=False)
    controllability_margin: float
    observability_margin: float

    @property
    def least_stable(self) -> Mode:
        """The mode with the largest real part (1/s), the first of :attr:`modes`."""
        return self.modes[0]

    @property
    def least_damped_oscillatory(self) -> Mode | None:
        """The oscillatory mode (positive imaginary part) of smallest damping ratio (dimensionless),
        or ``None`` when no mode oscillates."""
        oscillatory = [m for m in self.modes if m.eigenvalue.imag > 0]
        return min(oscillatory, key=lambda m: m.damping_ratio) if oscillatory else None

    @property
    def minimum_phase(self) -> bool:
        """True when every invariant zero lies in the open left half plane (:func:`is_minimum_phase`)."""
        return in_open_left_half_plane(self.zeros)

    @property
    def controllable(self) -> bool:
        """True when the controllability margin (dimensionless) exceeds ``PBH_RTOL``."""
        return self.controllability_margin > PBH_RTOL

    @property
    def observable(self) -> bool:
        """True when the observability margin (dimensionless) exceeds ``PBH_RTOL``."""
        return self.observability_margin > PBH_RTOL

    def to_dict(self) -> dict[str, Any]:
        """Plain data, each field with its unit in its name (``markov_parameter_si``: H_rho in SI units,
        the measured signal's unit per newton per s^rho)."""
        plant, degree, least = self.plant, self.degree, self.least_stable
        oscillatory = self.least_damped_oscillatory
        condition = degree.condition_number
        return {
            "vehicle": plant.vehicle.name,
            "speed_m_s": plant.speed_m_s,
            "speed_km_h": m_s_to_kmh(plant.speed_m_s),
            "sensors": plant.sensors.name,
            "outputs": list(plant.output_names),
            "n_states": plant.n_states,
            "n_inputs": plant.n_inputs,
            "n_outputs": plant.n_outputs,
            "max_real_eigenvalue_per_s": float(least.eigenvalue.real),
            "stability": stability_class(float(least.eigenvalue.real), marginal_tolerance(plant.A)),
            "stable": stability_class(float(least.eigenvalue.real), marginal_tolerance(plant.A)) == "stable",
            "least_stable_mode": {"frequency_hz": least.frequency_hz, "damping_ratio": least.damping_ratio,
                                  "dominant_dofs": least.dominant_dofs},
            "least_damped_oscillatory_mode": oscillatory.to_dict() if oscillatory else None,
            "relative_degree": degree.rho,
            "row_relative_degrees": list(degree.row_degrees),
            "markov_parameter_si": degree.markov_parameter.tolist() if degree.markov_parameter is not None
            else None,
            "markov_parameter_condition_number": float(condition) if np.isfinite(condition) else None,
            "markov_parameter_invertible": degree.invertible,
            "invariant_zeros_count": len(self.zeros),
            "invariant_zeros_max_real_per_s": float(np.max(self.zeros.real)) if len(self.zeros) else None,
            "minimum_phase": self.minimum_phase,
            "controllable": self.controllable,
            "observable": self.observable,
            "controllability_margin": self.controllability_margin,
            "observability_margin": self.observability_margin,
        }


def analyse_plant(plant: RailcarPlant) -> PlantAnalysis:
    """Everything ``railcar model`` reports about one plant.

    Parameters
    ----------
    plant : RailcarPlant
        The plant (:func:`~railcar.dynamics.build_plant`).

    Returns
    -------
    PlantAnalysis
        Its modes, relative degree, invariant zeros and PBH margins.

    Raises
    ------
    ValidationError
        If ``plant`` is not a :class:`~railcar.dynamics.RailcarPlant`.
    RelativeDegreeError
        If an output has all its Markov parameters zero (no input reaches it).
    """
    check_railcar_plant(plant)
    return PlantAnalysis(plant, modal_analysis(plant), relative_degree(plant), invariant_zeros(plant),
                         controllability_margin(plant.A, plant.B)[0],
                         observability_margin(plant.A, plant.C)[0])
