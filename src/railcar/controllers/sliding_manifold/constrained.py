"""A sliding-manifold design that can be built: the freedom Theorem 1 leaves, searched under the
constraints of real hardware.

The theorem fixes the structure of the law (9) and leaves the controller order ``nu >= rho``, the
small parameter eps, the sliding poles and the boundary layer free. :class:`ConstrainedSlidingDesigner`
designs on the plant *with its actuators* (so the relative degree it sees includes them; the
disturbance is then no longer matched, assumption (ii) fails and is recorded, not refused) and
searches a documented grid:

* ``nu`` from ``rho`` to ``rho + 2``: with ``nu > rho`` the controller rolls off above ``1 / eps``
  (a strictly proper law, no ``O(eps^-nu)`` feedthrough to amplify sensor noise);
* eps from 1e-4 to 0.3 s (15 values, logarithmic);
* the sliding poles repeated at -2, -5, -10 or -20 rad/s.

A candidate must have a continuous loop on the plant with the actuators and an exact sampled loop
(the implementation's rate, delay and discretisation) that both decay at least at
:data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S`, and a noise-induced rms force
(discrete Lyapunov) within ``noise_force_limit_n``. Among those it minimises the cost: the rms of
the front wheelset's displacement under the paper's disturbance relative to the passive car's,
evaluated on the continuous loop with the implementation's delay and half a sample for the hold
(``exp(-s (d + 1/2) h)``), the wheelset delays exact in the frequency domain, over the paper's
band (a 4th-order Butterworth band-pass from 0.5 to 10 Hz, as :mod:`railcar.excitation`). When no
candidate meets the constraints it raises :class:`~railcar.errors.DesignError` with the evidence:
the smallest sampled spectral radius and the smallest noise force found.

With ``design_track`` (a :class:`~railcar.controllers.track_design.TrackDesign`) the search is for
the track instead: the cost is the worst floor point's weighted rms acceleration relative to the
passive car's on the track's generalised plant (:func:`~railcar.controllers.track_design.track_figures`:
the hardware's input delay and the wheelset gaps as Pade cascades), and a candidate must also keep
its rms force, the track's and the sampled sensor noise's together (the root of the sum of their
squares, each the largest actuator's), within the force budget
(:func:`~railcar.controllers.track_design.force_budget_n` of the force limit). With ``robust_cars``
N > 0 a candidate must also decay as fast, sampled, on each of N seeded uncertain cars
(:mod:`railcar.controllers.robust_cars`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ...disturbance_band import DISTURBANCE_BAND_HZ, DISTURBANCE_FILTER_ORDER
from ...dynamics import RailcarPlant, wheelset_delays
from ...dynamics.actuator import Actuator
from ...errors import DesignError, NoFeasibleDesignError
from ...lti import Plant
from ...units import as_finite, as_integer, as_positive, shown
from ..base import MIN_DECAY_RATE_PER_S
from ..robust_cars import DESIGN_CARS_SEED, design_cars, stable_on
from ..sampled import DigitalImplementation, sampled_loop
from ..track_design import TrackDesign, force_budget_n, track_figures, track_generalised_plant
from .controller import SlidingManifoldController
from .designer import SlidingManifoldDesigner

__all__ = ["ConstrainedSlidingController", "ConstrainedSlidingDesigner", "disturbance_rms_ratio",
           "disturbance_rms_ratios"]

#: The search grid (module docstring).
NU_EXTRA = (0, 1, 2)
EPS_GRID_S = tuple(np.logspace(-4, np.log10(0.3), 15))
SLIDING_POLES = (-2.0, -5.0, -10.0, -20.0)
#: The noise-induced rms force allowed by default: a tenth of the default force limit.
DEFAULT_NOISE_FORCE_LIMIT_N = 1.0e3
#: Frequencies of the cost's integral, rad/s (the band and two decades around it).
COST_FREQUENCIES = 2 * np.pi * np.logspace(np.log10(0.05), 2, 400)


def _disturbance_spectrum(frequencies: np.ndarray) -> np.ndarray:
    """``|F(j w)|^2`` of the paper's band-pass (:mod:`railcar.disturbance_band`, the band
    :mod:`railcar.excitation` forms the disturbance with; the white noise's constant drops out of the
    ratio)."""
    import scipy.signal

    b, a = scipy.signal.butter(DISTURBANCE_FILTER_ORDER, [2 * np.pi * f for f in DISTURBANCE_BAND_HZ],
                               btype="bandpass", analog=True)
    _, response = scipy.signal.freqs(b, a, frequencies)
    return np.abs(response) ** 2


def disturbance_rms_ratios(controller: Any, plant: Plant, delay_s: float,
                           outputs: tuple[str, ...] = ("y_1", "car_lateral_acceleration"),
                           frequencies: np.ndarray = COST_FREQUENCIES) -> dict[str, float]:
    """rms of each of ``outputs`` under the paper's delayed band-limited disturbance, closed loop (the
    controller behind a pure delay ``delay_s``) over the passive car, from one sweep of the frequency
    responses (the wheelset delays exact as phase factors)."""
    from scipy.integrate import trapezoid

    names = list(plant.performance_names)
    rows = [names.index(output) for output in outputs]
    A, B, Bd, C = plant.A, plant.B, plant.B_disturbance, plant.C
    Cz, Dzu, Dzd = plant.C_performance[rows], plant.D_performance_control[rows], plant.D_performance_disturbance[rows]
    delays = np.array(list(wheelset_delays(plant.vehicle, plant.speed_m_s).values()))
    identity = np.eye(A.shape[0])
    spectrum = _disturbance_spectrum(frequencies)
    closed, passive = np.zeros((len(frequencies), len(rows))), np.zeros((len(frequencies), len(rows)))
    for i, w in enumerate(frequencies):
        s = 1j * w
        phases = np.exp(-s * delays)
        solved = np.linalg.solve(s * identity - A, np.hstack([B, Bd @ phases[:, None]]))
        G_yu, g_yd = C @ solved[:, :-1], C @ solved[:, -1]
        G_zu, g_zd = Cz @ solved[:, :-1] + Dzu, Cz @ solved[:, -1] + Dzd @ phases
        K = np.exp(-s * delay_s) * controller.frequency_response(s)
        u = np.linalg.solve(np.eye(K.shape[0]) - K @ G_yu, K @ g_yd)
        closed[i] = np.abs(g_zd + G_zu @ u) ** 2
        passive[i] = np.abs(g_zd) ** 2
    return {output: float(np.sqrt(trapezoid(closed[:, k] * spectrum, frequencies)
                                  / trapezoid(passive[:, k] * spectrum, frequencies)))
            for k, output in enumerate(outputs)}


def disturbance_rms_ratio(controller: Any, plant: Plant, delay_s: float, output: str = "y_1") -> float:
    """One output of :func:`disturbance_rms_ratios`."""
    return disturbance_rms_ratios(controller, plant, delay_s, (output,))[output]


@dataclass(frozen=True)
class ConstrainedSlidingController(SlidingManifoldController):
    """The sliding-manifold law that :class:`ConstrainedSlidingDesigner` chose: the paper's law and
    realisation, named for the method that designed it (its ``search`` holds the candidates)."""

    name: ClassVar[str] = "sliding-manifold-constrained"


@dataclass
class ConstrainedSlidingDesigner:
    """The constrained search of the module docstring; ``actuator`` (``None``: ideal) and
    ``implementation`` are the hardware it designs for.

    Parameters
    ----------
    actuator : Actuator or None, optional
        The actuator the plant is designed with (:class:`~railcar.dynamics.actuator.Actuator`, its
        defaults by default); ``None``: the ideal force. Not added to a plant that already has one.
    implementation : DigitalImplementation, optional
        The digital implementation every candidate's sampled loop is checked with (rate, delay,
        discretisation, sensor noise, force limit); default ``DigitalImplementation()``.
    noise_force_limit_n : float, optional
        The largest rms force, N, the sensor noise alone may cause on any actuator; default 1 kN (a
        tenth of the default force limit).
    nu_extra : tuple of int, optional
        The controller orders searched, as ``nu - rho`` (each 0 or more); default ``(0, 1, 2)``.
    eps_grid_s : tuple of float, optional
        The eps searched, s (each positive); default 15 values from 1e-4 to 0.3 s, logarithmic.
    sliding_poles : tuple of float, optional
        The sliding poles searched, rad/s, each repeated ``rho`` times; default ``(-2, -5, -10, -20)``.
    design_track : TrackDesign or None, optional
        The track the search is for (:class:`~railcar.controllers.track_design.TrackDesign`);
        ``None`` (the default): the paper's force disturbance.
    robust_cars : int, optional
        How many seeded uncertain cars every candidate must also be stable on, sampled (0 or more);
        default 0.

    Raises
    ------
    DesignError
        When ``actuator`` is not an :class:`~railcar.dynamics.actuator.Actuator` or ``None``,
        ``implementation`` not a :class:`~railcar.controllers.DigitalImplementation`,
        ``noise_force_limit_n`` not a finite positive number, a grid empty or not a sequence of
        numbers of its kind (``nu_extra`` integers of at least 0, ``eps_grid_s`` positive,
        ``sliding_poles`` finite), ``design_track`` not a ``TrackDesign`` or ``None``, or
        ``robust_cars`` not an integer of at least 0.
    """

    name: ClassVar[str] = "sliding-manifold-constrained"

    actuator: Actuator | None = field(default_factory=Actuator)
    implementation: DigitalImplementation = field(default_factory=DigitalImplementation)
    noise_force_limit_n: float = DEFAULT_NOISE_FORCE_LIMIT_N
    nu_extra: tuple[int, ...] = NU_EXTRA
    eps_grid_s: tuple[float, ...] = EPS_GRID_S
    sliding_poles: tuple[float, ...] = SLIDING_POLES
    #: the track the search is for (``None``: the paper's force disturbance)
    design_track: TrackDesign | None = None
    #: how many seeded uncertain cars every candidate must also be stable on, sampled
    robust_cars: int = 0

    def __post_init__(self) -> None:
        if self.actuator is not None and not isinstance(self.actuator, Actuator):
            raise DesignError(f"actuator must be an Actuator or None (the ideal force), got {shown(self.actuator)}")
        if not isinstance(self.implementation, DigitalImplementation):
            raise DesignError(f"implementation must be a DigitalImplementation, got {shown(self.implementation)}")
        self.noise_force_limit_n = as_positive("noise force limit", self.noise_force_limit_n, "N", DesignError)
        self.nu_extra = tuple(as_integer("nu_extra", value, minimum=0, error=DesignError)
                              for value in self._grid("nu_extra", self.nu_extra))
        self.eps_grid_s = tuple(as_positive("eps", value, "s", DesignError)
                                for value in self._grid("eps_grid_s", self.eps_grid_s))
        self.sliding_poles = tuple(as_finite("sliding pole", value, "rad/s", DesignError)
                                   for value in self._grid("sliding_poles", self.sliding_poles))
        if self.design_track is not None and not isinstance(self.design_track, TrackDesign):
            raise DesignError(f"design_track must be a TrackDesign or None, got {shown(self.design_track)}")
        self.robust_cars = as_integer("robust design cars", self.robust_cars, minimum=0, error=DesignError)

    @staticmethod
    def _grid(name: str, values: object) -> tuple:
        if isinstance(values, str) or not isinstance(values, tuple | list | np.ndarray) or len(values) == 0:
            raise DesignError(f"{name} must be a non-empty sequence of numbers, got {shown(values)}")
        return tuple(values)

    def _track(self, plant: RailcarPlant, delay: float) -> dict[str, Any] | None:
        """What the search for the track needs once: the generalised plant, the passive car's
        figures on it, the force budget."""
        if self.design_track is None:
            return None
        budget = self.design_track.force_budget_rms_n or force_budget_n(
            self.implementation.force_limit_n, plant.B.shape[1], self.design_track.limit_fraction)
        if budget is None:
            raise DesignError("a search for the track needs a force budget: give one, or a hardware force limit")
        g = track_generalised_plant(plant, self.design_track, delay)
        passive = track_figures(g, None)
        if passive is None:
            raise DesignError("the passive car is unstable on the track's design model: a comfort ratio to it "
                              "has no meaning")
        return {"plant": g, "passive": passive, "budget_n": budget}

    def _cost(self, candidate: SlidingManifoldController, plant: RailcarPlant, delay: float, noise_n: float,
              track: dict[str, Any] | None, cars: tuple[RailcarPlant, ...], entry: dict[str, Any]) -> float | None:
        """The candidate's cost (module docstring), its figures in ``entry``; ``None`` when it fails a
        constraint of the track or of the uncertain cars."""
        ratios = disturbance_rms_ratios(candidate, plant, delay)
        entry["displacement_rms_ratio"] = ratios["y_1"]
        entry["car_acceleration_rms_ratio"] = ratios["car_lateral_acceleration"]
        cost = ratios["y_1"]
        if track is not None:
            figures = track_figures(track["plant"], candidate.realization)
            if figures is None:
                entry["track_stable"] = False
                return None
            force = float(np.hypot(figures.force_rms_n, noise_n))
            entry["track_wd_ratio"] = figures.floor_weighted_rms_m_s2 / track["passive"].floor_weighted_rms_m_s2
            entry["track_force_rms_n"] = force
            entry["track_force_budget_n"] = track["budget_n"]
            if force > track["budget_n"]:
                return None
            cost = entry["track_wd_ratio"]
        if cars:
            entry["stable_design_cars"] = stable_on(candidate, self.implementation, cars)
            if entry["stable_design_cars"] < len(cars):
                return None
        return cost

    def design(self, plant: Plant) -> ConstrainedSlidingController:
        """The best candidate of the search on ``plant`` (module docstring).

        Parameters
        ----------
        plant : Plant
            A :class:`~railcar.dynamics.RailcarPlant`, SI units; ``actuator`` is added to it unless
            it has one already.

        Returns
        -------
        ConstrainedSlidingController
            The chosen sliding-manifold law; its ``search`` holds the summary, the chosen cost
            (``chosen_displacement_rms_ratio``) and every candidate with its figures.

        Raises
        ------
        DesignError
            When ``plant`` is not a ``RailcarPlant``, the paper's design cannot be made on it at all
            (for example no uniform relative degree), or, with ``design_track``, there is no force
            budget or the passive car is unstable on the track's design model.
        NoFeasibleDesignError
            When no candidate meets the constraints; it holds every candidate with its figures.
        """
        if not isinstance(plant, RailcarPlant):
            raise DesignError(f"the constrained sliding-manifold design needs a RailcarPlant (railcar.build_plant("
                              f"vehicle, speed_m_s)), got {shown(plant)}")
        if self.actuator is not None and getattr(plant, "actuator", None) is None:
            plant = plant.with_actuator(self.actuator)
        delay = self.implementation.input_delay_s
        track = self._track(plant, delay)
        cars = design_cars(plant, self.robust_cars, DESIGN_CARS_SEED)
        record: list[dict[str, Any]] = []
        best: tuple[float, SlidingManifoldController] | None = None
        rho = SlidingManifoldDesigner(eps=1.0, proceed=True).design(plant).rho
        for extra in self.nu_extra:
            for pole in self.sliding_poles:
                designer = SlidingManifoldDesigner(nu=rho + extra, sliding_poles=[pole] * rho, eps=1.0, proceed=True)
                try:
                    base = designer.design(plant)
                except DesignError as error:
                    record.append({"nu": rho + extra, "sliding_pole_per_s": pole, "failed": str(error)})
                    continue
                for eps in self.eps_grid_s:
                    candidate = base.with_eps(eps)
                    decay = -candidate.closed_loop_spectral_abscissa
                    entry: dict[str, Any] = {"nu": candidate.nu, "sliding_pole_per_s": pole, "eps_s": float(eps),
                                             "continuous_stable": candidate.closed_loop_stable,
                                             "continuous_decay_rate_per_s": decay}
                    if decay >= MIN_DECAY_RATE_PER_S:
                        sampled = sampled_loop(candidate, self.implementation, plant)
                        entry["spectral_radius"] = sampled.spectral_radius
                        entry["sampled_decay_rate_per_s"] = sampled.decay_rate_per_s
                        if sampled.decay_rate_per_s >= MIN_DECAY_RATE_PER_S:
                            noise = float(np.max(sampled.noise_force_rms()))
                            entry["noise_force_rms_n"] = noise
                            if noise <= self.noise_force_limit_n:
                                cost = self._cost(candidate, plant, delay, noise, track, cars, entry)
                                entry["feasible"] = cost is not None
                                if cost is not None and np.isfinite(cost) and (best is None or cost < best[0]):
                                    best = (cost, candidate)
                    record.append(entry)
        summary = _summary(record, self)
        if best is None:
            raise NoFeasibleDesignError(
                f"no sliding-manifold design meets the constraints on this plant: {summary['evidence']}", record)
        cost, chosen = best
        fields = {f.name: getattr(chosen, f.name) for f in dataclasses.fields(chosen) if f.init}
        return ConstrainedSlidingController(**fields | {"search": summary | {"chosen_displacement_rms_ratio": cost,
                                                                             "candidates": record}})


def _summary(record: list[dict[str, Any]], designer: ConstrainedSlidingDesigner) -> dict[str, Any]:
    radii = [e["spectral_radius"] for e in record if "spectral_radius" in e]
    noises = [e["noise_force_rms_n"] for e in record if "noise_force_rms_n" in e]
    within_noise = [e for e in record if "displacement_rms_ratio" in e]
    feasible = [e for e in record if e.get("feasible")]
    evidence = (f"{len(record)} candidates (nu = rho .. rho + {max(designer.nu_extra)}, {len(designer.eps_grid_s)} "
                f"eps from {min(designer.eps_grid_s):.1e} to {max(designer.eps_grid_s):.2g} s, sliding poles "
                f"{', '.join(f'{p:g}' for p in designer.sliding_poles)} rad/s); "
                f"{sum(e.get('continuous_stable', False) for e in record)} stable in continuous time, "
                f"{len(radii)} decaying at {MIN_DECAY_RATE_PER_S:g}/s or faster, "
                f"{len(noises)} sampled at {designer.implementation.sample_rate_hz:g} Hz with "
                f"{designer.implementation.delay_samples} samples of delay decaying as fast (smallest spectral radius "
                f"{min(radii) if radii else float('nan'):.4g}), {len(within_noise)} within the noise force "
                f"{designer.noise_force_limit_n:g} N (smallest {min(noises) if noises else float('nan'):.4g} N)")
    if designer.design_track is not None:
        forces = [e["track_force_rms_n"] for e in within_noise if "track_force_rms_n" in e]
        within = [e for e in within_noise
                  if "track_force_rms_n" in e and e["track_force_rms_n"] <= e["track_force_budget_n"]]
        evidence += (f"; on the {designer.design_track.track.name} track {len(within)} within the force budget "
                     f"(smallest force {min(forces) if forces else float('nan'):.4g} N rms)")
    if designer.robust_cars:
        counts = [e["stable_design_cars"] for e in within_noise if "stable_design_cars" in e]
        evidence += (f"; {sum(c == designer.robust_cars for c in counts)} stable, sampled, on all "
                     f"{designer.robust_cars} design cars (the best on {max(counts) if counts else 0})")
    return {"constraints": {"noise_force_limit_n": designer.noise_force_limit_n,
                            "design_track": designer.design_track.to_dict() if designer.design_track else None,
                            "robust_cars": designer.robust_cars,
                            "implementation": designer.implementation.to_dict(),
                            "actuator": designer.actuator.to_dict() if designer.actuator else None},
            "evidence": evidence, "feasible": len(feasible)}
