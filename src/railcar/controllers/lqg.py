"""A plain LQG baseline on python-control: LQR (``control.lqr``) on a performance output, a
Kalman filter (``control.lqe``) for the disturbance forces and the sensor noise.

The regulator minimises ``integral z' Q z + u' R u`` with ``z`` the four wheelset lateral
displacements and the car body's lateral acceleration (Bryson's rule: each divided by what is
acceptable, :data:`DEFAULT_DISPLACEMENT_SCALE_M` and :data:`DEFAULT_ACCELERATION_SCALE_M_S2`) and
``u`` the forces divided by the force limit; the acceleration depends on ``u`` directly, which gives
the cross term ``N``. The estimator takes the disturbance forces as white process noise of
intensity ``rms^2 / (2 band)`` (their rms spread over the paper's 0.5 to 10 Hz band) and the
sensor noise as white measurement noise of intensity ``sigma_i^2 h``: samples of variance
``sigma_i^2`` every ``h`` seconds, ``sigma_i`` the noise of measured signal ``i`` the sampled loop is
judged with (:func:`railcar.controllers.sampled.sensor_noise_levels` of the implementation: 1 um on a
displacement, 10 urad on an angle, 0.1 mm/s on a velocity by default) and ``h`` its sample time.
The controller is ``x_e_dot = (A - B K - L C) x_e + L y``, ``u = -K x_e``; by the separation
principle its closed loop on the design plant has exactly the regulator's and the estimator's poles
(tested).

Both Riccati equations are solved in engineering units (:func:`engineering_scales`: lengths and
angles in about a millimetre and a milliradian, forces in about a kilonewton, powers of two so
that the change of units and its undoing are exact in floating point). In SI units the plant with a
second-order actuator spans 1e-4 to 1e7 in its state matrix and the force states' cost is 1e-10 of
the displacements': the Hamiltonian's eigenvalue split fails ("poor scaling"), in engineering units
it does not.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ..disturbance_band import DISTURBANCE_BANDWIDTH_HZ
from ..dynamics.plant import SIGNAL_UNITS
from ..errors import DesignError, NoFeasibleDesignError
from ..lti import Plant, StateSpaceRealization
from ..units import as_integer, as_positive, shown
from .base import check_plant
from .realised import RealisedController
from .robust_cars import design_cars, stable_on
from .sampled import DigitalImplementation, sensor_noise_levels
from .track_design import TrackDesign, design_for_track, track_figures, track_generalised_plant

__all__ = ["ENGINEERING_UNITS", "LQGDesigner", "engineering_scales", "estimator_noise"]

#: Bryson's scales of the regulator: a wheelset displacement of 1 mm, a car body lateral
#: acceleration of 0.1 m/s^2 (a tenth of a comfortable ride's limit), the force limit of 10 kN.
DEFAULT_DISPLACEMENT_SCALE_M = 1.0e-3
DEFAULT_ACCELERATION_SCALE_M_S2 = 0.1
DEFAULT_FORCE_SCALE_N = 10.0e3
#: The estimator's process noise: the paper's disturbance (about 1.5 kN rms per wheelset over 0.5 to
#: 10 Hz); its measurement noise is the implementation's (:func:`estimator_noise`).
DEFAULT_DISTURBANCE_RMS_N = 1.5e3
#: The interval of the sensor noise's samples without an implementation (the default one's), s.
DEFAULT_SAMPLE_TIME_S = 1.0e-3
#: The designs a design over uncertain cars chooses among: (the estimator's model-error force, N rms;
#: the wheelsets' relative-displacement scale, m), the default design's first.
ROBUST_CANDIDATES = tuple((force, scale) for force in (1.5e3, 0.5e3, 4.0e3, 10.0e3) for scale in (2.0e-3, 1.0e-3))
#: Performance outputs the regulator weighs, with their scale.
REGULATED = ("y_1", "y_2", "y_3", "y_4", "car_lateral_acceleration")
#: SI value of the engineering unit a signal of each SI unit is counted in for the Riccati equations
#: and the H-infinity synthesis: 2^-10 (about a millimetre, a milliradian, per second alike) and 2^10
#: (about a kilonewton). Powers of two: scaling and unscaling change no bit of a mantissa.
ENGINEERING_UNITS = {"m": 2.0**-10, "rad": 2.0**-10, "m/s": 2.0**-10, "rad/s": 2.0**-10,
                     "N": 2.0**10, "N/s": 2.0**10}


def engineering_scales(names: Sequence[str]) -> np.ndarray:
    """The SI value of one engineering unit (:data:`ENGINEERING_UNITS`) of each named signal, by its
    SI unit (:data:`railcar.dynamics.SIGNAL_UNITS`); 1 for a signal of no known unit (a textbook
    plant's ``x_1``), which is left as it is."""
    return np.array([ENGINEERING_UNITS.get(SIGNAL_UNITS.get(name, ""), 1.0) for name in names], dtype=float)


def estimator_noise(plant: Plant, implementation: DigitalImplementation | None, sensor_noise_rms: float | None,
                    sample_time_s: float) -> tuple[np.ndarray, float]:
    """The noise rms of each measured signal an estimator is designed for, and the interval of its
    samples (s): those of ``implementation`` (:func:`~railcar.controllers.sampled.sensor_noise_levels`,
    the noise its sampled loop is judged with, and its sample time), or without one those of the
    default implementation at ``sample_time_s``; ``sensor_noise_rms`` (not ``None``) on every sensor
    instead. :class:`~railcar.errors.DesignError` when a sensor has no noise (an estimator would trust
    it infinitely) or ``sample_time_s`` contradicts the implementation's."""
    if implementation is None:
        implementation = DigitalImplementation(sample_rate_hz=1.0 / sample_time_s)
    elif sample_time_s != DEFAULT_SAMPLE_TIME_S and sample_time_s != implementation.sample_time:
        raise DesignError(f"sample_time_s {sample_time_s:g} s contradicts the implementation's sample time "
                          f"{implementation.sample_time:g} s; give one of them")
    if sensor_noise_rms is not None:
        levels = np.full(len(plant.output_names), float(sensor_noise_rms))
    else:
        levels = sensor_noise_levels(plant, implementation)
    silent = [name for name, level in zip(plant.output_names, levels, strict=True) if not level > 0]
    if silent:
        raise DesignError(f"the estimator needs sensor noise, and the implementation gives none on {', '.join(silent)}"
                          f"; give the designer's sensor_noise_rms")
    return np.asarray(levels, dtype=float), implementation.sample_time


def _relative_residual(terms: tuple[np.ndarray, np.ndarray, np.ndarray], scale: np.ndarray) -> float:
    """``||M + M' - G + H|| / (2 ||M|| + ||G|| + ||H||)`` of a Riccati equation's terms ``(M, G, H)``
    after the congruence ``X -> diag(scale) X diag(scale)`` (engineering units)."""
    M, G, H = (term * np.outer(scale, scale) for term in terms)
    residual = M + M.T - G + H
    total = 2 * np.linalg.norm(M) + np.linalg.norm(G) + np.linalg.norm(H)
    return float(np.linalg.norm(residual) / max(total, 1e-300))


@dataclass
class LQGDesigner:
    """Settings of the LQG baseline (module docstring).

    ``aggressiveness`` multiplies the force scale (10: forces a hundred times as cheap in the cost).
    ``implementation`` is the hardware the estimator is designed for (its sensor noise per signal and
    its sample time; ``None``: the default implementation's noise sampled every ``sample_time_s``,
    which is otherwise the implementation's); ``sensor_noise_rms`` (``None``: the implementation's,
    per signal) puts one noise rms on every sensor.

    Parameters
    ----------
    displacement_scale_m : float, optional
        Bryson's scale of each wheelset displacement, m; default 1 mm.
    acceleration_scale_m_s2 : float, optional
        Bryson's scale of the car body lateral acceleration, m/s^2; default 0.1 m/s^2.
    force_scale_n : float, optional
        Bryson's scale of each actuator force, N; default 10 kN (the force limit).
    aggressiveness : float, optional
        The factor on ``force_scale_n``, dimensionless; default 1.
    disturbance_rms_n : float, optional
        The rms of the disturbance force on each wheelset the estimator expects (spread over the
        paper's 0.5 to 10 Hz band), N; default 1.5 kN.
    sensor_noise_rms : float or None, optional
        One noise rms on every sensor, in each sensor's SI unit (m, rad, m/s, rad/s); ``None`` (the
        default): the implementation's, per signal.
    sample_time_s : float, optional
        The interval of the sensor noise's samples without an implementation, s; default 1 ms. With
        an implementation it must be left at the default or equal the implementation's sample time.
    implementation : DigitalImplementation or None, optional
        The hardware the estimator is designed for (and, for a track, whose delay and force limit);
        ``None`` (the default): the default implementation at ``sample_time_s``.
    design_track : TrackDesign or None, optional
        A track to design for instead (:class:`~railcar.controllers.track_design.TrackDesign`):
        H2 on the car on that track; the weights above then do not apply. ``None`` (the default): the
        LQG design of the module docstring.
    robust_cars : int, optional
        With ``design_track``, how many seeded uncertain cars the design must also be stable on,
        sampled (0 or more; default 0).

    Raises
    ------
    DesignError
        When a scale, ``aggressiveness``, ``disturbance_rms_n``, ``sample_time_s`` or
        ``sensor_noise_rms`` (unless ``None``) is not a finite positive number, ``implementation`` is not
        a :class:`~railcar.controllers.DigitalImplementation` or ``None``, ``robust_cars`` is not an
        integer of at least 0, or ``robust_cars`` is given without ``design_track``.
    """

    name: ClassVar[str] = "lqg"

    displacement_scale_m: float = DEFAULT_DISPLACEMENT_SCALE_M
    acceleration_scale_m_s2: float = DEFAULT_ACCELERATION_SCALE_M_S2
    force_scale_n: float = DEFAULT_FORCE_SCALE_N
    aggressiveness: float = 1.0
    disturbance_rms_n: float = DEFAULT_DISTURBANCE_RMS_N
    sensor_noise_rms: float | None = None
    sample_time_s: float = DEFAULT_SAMPLE_TIME_S
    implementation: DigitalImplementation | None = None
    #: a design for the track instead (:mod:`railcar.controllers.track_design`): H2 on the car on that
    #: track, for the implementation's noise, delay and force limit; the weights above then do not apply
    design_track: TrackDesign | None = None
    #: with a design track, the design must also be stable, sampled, on this many seeded uncertain cars
    #: (:mod:`railcar.controllers.robust_cars`): the best-riding of :data:`ROBUST_CANDIDATES` that is
    #: stable on them all
    robust_cars: int = 0

    def __post_init__(self) -> None:
        self._check_settings()

    def _check_settings(self) -> None:
        """Every setting finite and positive (``sensor_noise_rms`` may be ``None``), ``implementation``
        a :class:`~railcar.controllers.DigitalImplementation` or ``None``, or
        :class:`~railcar.errors.DesignError` naming it; checked at construction and again by :meth:`design`."""
        for name in ("displacement_scale_m", "acceleration_scale_m_s2", "force_scale_n", "aggressiveness",
                     "disturbance_rms_n", "sample_time_s"):
            setattr(self, name, as_positive(name, getattr(self, name), "", DesignError))
        if self.sensor_noise_rms is not None:
            self.sensor_noise_rms = as_positive("sensor_noise_rms", self.sensor_noise_rms, "", DesignError)
        if self.implementation is not None and not isinstance(self.implementation, DigitalImplementation):
            raise DesignError(f"implementation must be a DigitalImplementation or None, got "
                              f"{shown(self.implementation)}")
        self.robust_cars = as_integer("robust design cars", self.robust_cars, minimum=0, error=DesignError)
        if self.robust_cars and self.design_track is None:
            raise DesignError("a design over uncertain cars is a design for a track: give design_track too")

    def _weights(self, plant: Plant) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        names = tuple(getattr(plant, "performance_names", ()))
        scales = {"y_1": self.displacement_scale_m, "y_2": self.displacement_scale_m,
                  "y_3": self.displacement_scale_m, "y_4": self.displacement_scale_m,
                  "car_lateral_acceleration": self.acceleration_scale_m_s2}
        if set(REGULATED) <= set(names):
            rows = [names.index(name) for name in REGULATED]
            Cz = plant.C_performance[rows] / np.array([scales[n] for n in REGULATED])[:, None]
            Dz = plant.D_performance_control[rows] / np.array([scales[n] for n in REGULATED])[:, None]
        else:  # a plant without performance outputs: weigh the measured outputs
            Cz, Dz = plant.C / self.displacement_scale_m, np.zeros((plant.C.shape[0], plant.B.shape[1]))
        R_u = np.eye(plant.B.shape[1]) / (self.aggressiveness * self.force_scale_n) ** 2
        return Cz.T @ Cz, Dz.T @ Dz + R_u, Cz.T @ Dz

    def _design_for_track(self, plant: Plant) -> RealisedController:
        """:func:`~railcar.controllers.track_design.design_for_track` on this designer's hardware: the
        sensor noise it estimates with, the computation delay plus half a sample of hold as the input
        delay, the force limit for the budget."""
        if not isinstance(self.design_track, TrackDesign):
            raise DesignError(f"design_track must be a TrackDesign (railcar.studies.track_design) or None, got "
                              f"{shown(self.design_track)}")
        implementation = self.implementation or DigitalImplementation()
        noise_rms, interval_s = estimator_noise(plant, self.implementation, self.sensor_noise_rms, self.sample_time_s)
        input_delay_s = implementation.input_delay_s

        def design(track: TrackDesign) -> RealisedController:
            return design_for_track(plant, track, noise_rms, interval_s, input_delay_s,
                                    implementation.force_limit_n, self.name)

        if not self.robust_cars:
            return design(self.design_track)
        return self._robust_design(plant, design, implementation, noise_rms, interval_s, input_delay_s)

    def _robust_design(self, plant: Plant, design: Callable[[TrackDesign], RealisedController],
                       implementation: DigitalImplementation, noise_rms: np.ndarray, interval_s: float,
                       input_delay_s: float) -> RealisedController:
        """The design over :attr:`robust_cars` cars: each of :data:`ROBUST_CANDIDATES` (the model-error
        force of the estimator and the wheelsets' relative-displacement scale: what trades the nominal
        ride for robustness) designed for the track, kept when its sampled loop decays on every design
        car, the best ride (the worst floor point's weighted rms on the design model) chosen;
        :class:`~railcar.errors.NoFeasibleDesignError` with each candidate's count when none is kept."""
        cars = design_cars(plant, self.robust_cars)
        g = track_generalised_plant(plant, self.design_track, input_delay_s)
        record: list[dict[str, Any]] = []
        best: tuple[float, RealisedController] | None = None
        for model_error_n, relative_m in ROBUST_CANDIDATES:
            entry: dict[str, Any] = {"model_error_force_rms_n": model_error_n, "relative_displacement_scale_m":
                                     relative_m}
            record.append(entry)
            track = dataclasses.replace(self.design_track, model_error_force_rms_n=model_error_n,
                                        relative_displacement_scale_m=relative_m)
            try:
                candidate = design(track)
            except DesignError as error:
                entry["failed"] = str(error)
                continue
            entry["stable_design_cars"] = stable_on(candidate, implementation, cars)
            figures = track_figures(g, candidate.realization, noise_rms, interval_s)
            entry["design_wd_rms_m_s2"] = figures.floor_weighted_rms_m_s2 if figures is not None else None
            if entry["stable_design_cars"] == len(cars) and figures is not None and (
                    best is None or figures.floor_weighted_rms_m_s2 < best[0]):
                best = (figures.floor_weighted_rms_m_s2, candidate)
        counts = [e.get("stable_design_cars", 0) for e in record]
        if best is None:
            raise NoFeasibleDesignError(
                f"no LQG design for the track is stable, sampled, on all {len(cars)} design cars: "
                f"{len(record)} candidates (model-error force, relative-displacement scale), the best stable on "
                f"{max(counts)}", record)
        chosen = best[1]
        search = {"robust_cars": len(cars), "candidates": record}
        return dataclasses.replace(chosen, design=chosen.design | {"robust_search": search})

    def design(self, plant: Plant) -> RealisedController:
        """The LQG controller of ``plant`` (module docstring), or with ``design_track`` the H2 design
        for the track.

        Parameters
        ----------
        plant : Plant
            The plant (with its actuators, where they are modelled), SI units.

        Returns
        -------
        RealisedController
            ``x_e_dot = (A - B K - L C) x_e + L y``, ``u = -K x_e``; its ``design`` holds the weights,
            the noise levels, the Riccati residuals and the largest real parts of the regulator's and
            estimator's poles, its ``matrices`` the gains and covariances (``K``, ``L``, ``P``, ``Q``,
            ``R``, ``N``, ``W``, ``V``, ...).

        Raises
        ------
        ValidationError
            When ``plant`` is not a plant.
        DesignError
            When a setting is not of its kind (see the class), a sensor has no noise, ``sample_time_s``
            contradicts the implementation's, a Riccati equation cannot be solved, or the design for
            the track fails.
        NoFeasibleDesignError
            With ``robust_cars``, when no candidate design is stable, sampled, on every design car.
        """
        import control

        check_plant(plant)
        self._check_settings()
        if self.design_track is not None:
            return self._design_for_track(plant)
        A, B, C, Bd = plant.A, plant.B, plant.C, plant.B_disturbance
        Q, R, N = self._weights(plant)
        noise_rms, noise_interval_s = estimator_noise(plant, self.implementation, self.sensor_noise_rms,
                                                      self.sample_time_s)
        W = np.eye(Bd.shape[1]) * self.disturbance_rms_n**2 / (2 * DISTURBANCE_BANDWIDTH_HZ)
        covariance = np.diag(noise_rms**2)  # of one sample of the sensor noise
        V = covariance * noise_interval_s
        # Both Riccati equations are solved in engineering units, x = S x_s, u = S_u u_s, y = S_y y_s,
        # d = S_d d_s (module docstring), and mapped back: K = S_u K_s S^-1, L = S L_s S_y^-1, P = S^-1 P_s S^-1.
        S = engineering_scales(plant.state_names)
        S_u = engineering_scales(plant.input_names)
        S_y = engineering_scales(plant.output_names)
        S_d = engineering_scales(getattr(plant, "disturbance_names", ("",) * Bd.shape[1]))
        A_s = A * S[None, :] / S[:, None]
        B_s, C_s, Bd_s = B * S_u[None, :] / S[:, None], C * S[None, :] / S_y[:, None], Bd * S_d[None, :] / S[:, None]
        try:
            K_s, P_s, regulator_poles = control.lqr(A_s, B_s, Q * np.outer(S, S), R * np.outer(S_u, S_u),
                                                    N * np.outer(S, S_u))
            L_s, E_s, estimator_poles = control.lqe(A_s, Bd_s, C_s, W / np.outer(S_d, S_d), V / np.outer(S_y, S_y))
        except (ValueError, np.linalg.LinAlgError, ArithmeticError, UserWarning) as error:
            # python-control raises slycot's "may be inaccurate" result warnings as errors
            raise DesignError(f"the LQG design failed: {' '.join(str(error).split())}") from None
        K = np.asarray(K_s) * S_u[:, None] / S[None, :]
        L = np.asarray(L_s) * S[:, None] / S_y[None, :]
        P = np.asarray(P_s) / np.outer(S, S)
        E = np.asarray(E_s) * np.outer(S, S)  # the estimation error's covariance
        realization = StateSpaceRealization(A - B @ K - L @ C, L, -K, np.zeros((B.shape[1], C.shape[0])),
                                            "LQG: Kalman filter and LQR state feedback (python-control lqe, lqr)")
        # The residuals of both Riccati equations in engineering units (in SI the entries of a
        # second-order actuator's states outweigh the others by 1e12), relative to their terms.
        regulator_terms = (A.T @ P, (P @ B + N) @ np.linalg.solve(R, B.T @ P + N.T), Q)
        estimator_terms = (A @ E, E @ C.T @ np.linalg.solve(V, C @ E), Bd @ W @ Bd.T)
        design = {"regulated": list(REGULATED), "displacement_scale_m": self.displacement_scale_m,
                  "acceleration_scale_m_s2": self.acceleration_scale_m_s2,
                  "force_scale_n": self.force_scale_n * self.aggressiveness,
                  "disturbance_rms_n": self.disturbance_rms_n,
                  "sensor_noise_rms_si": dict(zip(plant.output_names, map(float, noise_rms), strict=True)),
                  "noise_sample_time_s": noise_interval_s,
                  "riccati_relative_residual": _relative_residual(regulator_terms, S),
                  "estimator_riccati_relative_residual": _relative_residual(estimator_terms, 1.0 / S),
                  "regulator_max_real_pole_per_s": float(np.max(np.real(regulator_poles))),
                  "estimator_max_real_pole_per_s": float(np.max(np.real(estimator_poles)))}
        return RealisedController(self.name, plant, realization, design,
                                  {"K": K, "L": L, "P": P, "Q": Q, "R": R, "N": N, "W": W, "V": V,
                                   "measurement_noise_covariance": covariance, "estimation_error_covariance": E,
                                   "regulator_poles": np.asarray(regulator_poles),
                                   "estimator_poles": np.asarray(estimator_poles)})
