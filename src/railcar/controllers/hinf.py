"""An H-infinity baseline on python-control (``control.hinfsyn``, slycot ``sb10ad``).

The generalised plant has constant weights, stated here and in ``docs/hardware.md``, so the
controller has the plant's order:

* exogenous inputs: the disturbance forces on the four wheelsets in units of
  :data:`DEFAULT_DISTURBANCE_RMS_N` (the paper's disturbance, about 1.5 kN rms) and the sensor
  noise of each measured signal in units of its rms: the noise the sampled loop is judged with
  (:func:`railcar.controllers.sampled.sensor_noise_levels` of the implementation, through
  :func:`railcar.controllers.lqg.estimator_noise`: 1 um on a displacement, 10 urad on an angle,
  0.1 mm/s on a velocity by default);
* regulated outputs: the four wheelset displacements per 1 mm, the car body's lateral
  acceleration per 0.1 m/s^2 and the four forces per 10 kN (the force limit), the same scales as
  the LQG baseline's Bryson weights; the force weight rises by a factor 100 above
  :data:`DEFAULT_ROLLOFF_HZ` (``W_u(s) = (1 / 10 kN) (s / w_r + 1) / (s / (100 w_r) + 1)``), so that
  the controller rolls off well below the Nyquist frequency of a 1 kHz implementation (without
  it the optimal controller's bandwidth is hundreds of hertz and its sampled loop is unstable);
* measurement: the sensors plus their noise, each per its noise rms.

The synthesis minimises the worst-case gain from those inputs to those outputs. Its inputs and
outputs are scaled to order one, its states by a diagonal similarity (:data:`STATE_SCALINGS`), and
the controller is mapped back to SI units. slycot's gamma iteration is sensitive to that scaling:
with a second-order actuator it returned gamma = 0.050 on the bogie sensors (plant balanced in SI
units, 1 um on every sensor) and gamma = 0.016 on the wheelset sensors (states in engineering units
alone) for controllers whose closed loops have norms 2.45 and 9.68. So every synthesis is checked:
the closed loop ``F_l(P, K)`` is formed here and its norm computed (slycot ``ab13dd``); a synthesis
whose loop is unstable or whose norm exceeds gamma is discarded and the next scaling tried, and when
none achieves its gamma the design is a :class:`~railcar.errors.DesignError` saying what each gave.
The test also checks the achieved norm against a frequency sweep.

With ``design_track`` (a :class:`~railcar.controllers.track_design.TrackDesign`) the design is for
that track instead (:mod:`railcar.controllers.hinf_track`): the generalised plant of the H2 design
for the track (the track's white noise, the estimator's model-error force and the sensor noise in;
the weighted floor accelerations, the relative wheelset displacements and the rolled-off forces out;
the hardware's input delay), the
track's model reduced by balanced truncation, the force weight chosen to meet the force budget; the
constant weights above then do not apply.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import DesignError
from ..lti import Plant, StateSpaceRealization, balance_state_space
from ..units import as_integer, as_positive, shown
from .base import check_plant
from .hinf_track import ACHIEVED_NORM_RTOL, TRACK_MODEL_ORDER, closed_loop_norm, design_hinf_for_track
from .lqg import (
    DEFAULT_ACCELERATION_SCALE_M_S2,
    DEFAULT_DISPLACEMENT_SCALE_M,
    DEFAULT_DISTURBANCE_RMS_N,
    DEFAULT_FORCE_SCALE_N,
    DEFAULT_SAMPLE_TIME_S,
    REGULATED,
    engineering_scales,
    estimator_noise,
)
from .realised import RealisedController
from .sampled import DigitalImplementation
from .track_design import TrackDesign

__all__ = ["ACHIEVED_NORM_RTOL", "DEFAULT_ROLLOFF_HZ", "STATE_SCALINGS", "HinfDesigner", "generalised_plant",
           "state_scale"]

#: Above this frequency the force weight rises (by :data:`ROLLOFF_RISE` at high frequency), Hz.
DEFAULT_ROLLOFF_HZ = 20.0
ROLLOFF_RISE = 100.0
# How far the closed loop's norm may exceed slycot's gamma, ACHIEVED_NORM_RTOL, and the check itself
# (closed_loop_norm: the loop formed, ab13dd) are shared with the design for the track (hinf_track):
# a synthesis that achieves gamma agrees with it to far better than 1e-3 (1e-6 in the tests); the
# failure seen was a factor of 49.

#: The diagonal similarities ``x = T x_s`` of the plant's states tried in turn (:func:`state_scale`):
#: engineering units (:func:`railcar.controllers.lqg.engineering_scales`, about a millimetre and a
#: kilonewton) then balanced (LAPACK ``gebal``, powers of two); engineering units alone; the SI
#: plant balanced. The first achieved its gamma on both layouts with first- and second-order actuators.
STATE_SCALINGS = ("engineering units, balanced", "engineering units", "balanced")


def state_scale(plant: Plant, scaling: str = STATE_SCALINGS[0]) -> np.ndarray:
    """The diagonal ``T`` of the similarity ``x = T x_s`` named ``scaling`` (:data:`STATE_SCALINGS`)."""
    if scaling not in STATE_SCALINGS:
        raise DesignError(f"unknown state scaling {scaling!r}; use one of {', '.join(STATE_SCALINGS)}")
    units = engineering_scales(plant.state_names) if scaling.startswith("engineering") else np.ones(plant.A.shape[0])
    if scaling == "engineering units":
        return units
    return units * balance_state_space(plant.A * units[None, :] / units[:, None])[3]


@dataclass
class HinfDesigner:
    """Settings of the H-infinity baseline (module docstring).

    ``implementation`` is the hardware whose sensor noise the design weighs (``None``: the default
    implementation's); ``sensor_noise_rms`` (``None``: the implementation's, per signal) puts one
    noise rms on every sensor. ``design_track`` designs for a track instead (module docstring), its
    track model reduced to ``track_model_order`` states.

    Parameters
    ----------
    displacement_scale_m : float, optional
        The wheelset displacement that weighs one in the regulated outputs, m; default 1 mm.
    acceleration_scale_m_s2 : float, optional
        The car body lateral acceleration that weighs one, m/s^2; default 0.1 m/s^2.
    force_scale_n : float, optional
        The actuator force that weighs one below the roll-off, N; default 10 kN (the force limit).
    disturbance_rms_n : float, optional
        The disturbance force on each wheelset per unit exogenous input, N rms; default 1.5 kN (the
        paper's disturbance).
    sensor_noise_rms : float or None, optional
        One noise rms on every sensor, in each sensor's SI unit (m, rad, m/s, rad/s); ``None`` (the
        default): the implementation's, per signal.
    rolloff_hz : float or None, optional
        The frequency above which the force weight rises (by 100 at high frequency), Hz; default
        20 Hz; ``None``: a constant force weight, no roll-off.
    implementation : DigitalImplementation or None, optional
        The hardware whose sensor noise is weighed (and, for a track, whose delay and force limit);
        ``None`` (the default): the default implementation's.
    design_track : TrackDesign or None, optional
        A track to design for instead (:class:`~railcar.controllers.track_design.TrackDesign`); the
        weights above then do not apply. ``None`` (the default): the constant-weight design.
    track_model_order : int, optional
        The number of states of the track's reduced model in a design for the track (at least 1);
        default :data:`railcar.controllers.hinf_track.TRACK_MODEL_ORDER`.

    Raises
    ------
    DesignError
        When a scale, ``disturbance_rms_n``, ``sensor_noise_rms`` or ``rolloff_hz`` (unless ``None``)
        is not a finite positive number, ``implementation`` is not a
        :class:`~railcar.controllers.DigitalImplementation` or ``None``, ``design_track`` not a
        ``TrackDesign`` or ``None``, or ``track_model_order`` not an integer of at least 1.
    """

    name: ClassVar[str] = "hinf"

    displacement_scale_m: float = DEFAULT_DISPLACEMENT_SCALE_M
    acceleration_scale_m_s2: float = DEFAULT_ACCELERATION_SCALE_M_S2
    force_scale_n: float = DEFAULT_FORCE_SCALE_N
    disturbance_rms_n: float = DEFAULT_DISTURBANCE_RMS_N
    sensor_noise_rms: float | None = None
    rolloff_hz: float | None = DEFAULT_ROLLOFF_HZ
    implementation: DigitalImplementation | None = None
    #: a design for the track instead (:mod:`railcar.controllers.hinf_track`): the track's white noise
    #: and the implementation's noise, delay and force limit; the weights above then do not apply
    design_track: TrackDesign | None = None
    #: the order of the track's reduced model in a design for the track
    track_model_order: int = TRACK_MODEL_ORDER

    def __post_init__(self) -> None:
        self._check_settings()

    def _check_settings(self) -> None:
        """Every setting finite and positive (``rolloff_hz`` may be ``None``: no roll-off;
        ``sensor_noise_rms`` may be ``None``: the implementation's), ``implementation`` a
        :class:`~railcar.controllers.DigitalImplementation` or ``None``, or
        :class:`~railcar.errors.DesignError` naming it; checked at construction and again by
        :meth:`design` (the settings may have been changed since)."""
        for name in ("displacement_scale_m", "acceleration_scale_m_s2", "force_scale_n", "disturbance_rms_n"):
            setattr(self, name, as_positive(name, getattr(self, name), "", DesignError))
        if self.sensor_noise_rms is not None:
            self.sensor_noise_rms = as_positive("sensor_noise_rms", self.sensor_noise_rms, "", DesignError)
        if self.rolloff_hz is not None:
            self.rolloff_hz = as_positive("rolloff_hz", self.rolloff_hz, "Hz", DesignError)
        if self.implementation is not None and not isinstance(self.implementation, DigitalImplementation):
            raise DesignError(f"implementation must be a DigitalImplementation or None, got "
                              f"{shown(self.implementation)}")
        if self.design_track is not None and not isinstance(self.design_track, TrackDesign):
            raise DesignError(f"design_track must be a TrackDesign (railcar.studies.track_design) or None, got "
                              f"{shown(self.design_track)}")
        self.track_model_order = as_integer("track_model_order", self.track_model_order, minimum=1,
                                            error=DesignError)

    def noise_levels(self, plant: Plant) -> np.ndarray:
        """The noise rms of each measured signal the design weighs (module docstring).

        Parameters
        ----------
        plant : Plant
            The plant whose measured outputs are weighed.

        Returns
        -------
        numpy.ndarray of shape (n_sensors,)
            The noise rms of each measured output, in its SI unit: ``sensor_noise_rms`` on every
            sensor when given, otherwise the implementation's
            (:func:`railcar.controllers.sampled.sensor_noise_levels`).

        Raises
        ------
        DesignError
            When a sensor has no noise (the design would trust it infinitely).
        DigitalImplementationError
            When the implementation's noise levels are not one per measured output.
        """
        return estimator_noise(plant, self.implementation, self.sensor_noise_rms, DEFAULT_SAMPLE_TIME_S)[0]

    def design(self, plant: Plant) -> RealisedController:
        """The H-infinity controller of ``plant`` (module docstring).

        Each state scaling of :data:`STATE_SCALINGS` is tried in turn until a synthesis achieves its
        gamma; with ``design_track`` the design for the track is made instead.

        Parameters
        ----------
        plant : Plant
            The plant (with its actuators, where they are modelled), SI units.

        Returns
        -------
        RealisedController
            The controller, of the generalised plant's order; its ``design`` holds the weights, the
            noise levels, gamma, the achieved norm, the state scaling used and every synthesis tried.

        Raises
        ------
        ValidationError
            When ``plant`` is not a plant.
        DesignError
            When a setting is not of its kind (see the class), a sensor has no noise, no scaling gives
            a synthesis whose closed loop is stable and achieves gamma, or the design for the track
            fails.
        """
        check_plant(plant)
        self._check_settings()
        if self.design_track is not None:
            return self._design_for_track(plant)
        r, p = plant.B.shape[1], plant.C.shape[0]
        attempts = []
        for scaling in STATE_SCALINGS:
            P, scale_u, scale_y = generalised_plant(plant, self, scaling)
            try:
                K, closed, gamma, achieved = _synthesis(P, p, r)
            except DesignError as error:
                attempts.append(f"{scaling}: {error}")
                continue
            attempts.append(f"{scaling}: gamma {gamma:.4g}, closed loop "
                            f"{'unstable' if not np.isfinite(achieved) else 'norm ' + format(achieved, '.4g')}")
            if achieved <= gamma * (1 + ACHIEVED_NORM_RTOL):
                break
        else:
            raise DesignError(f"the H-infinity synthesis does not achieve the norm slycot reports with any "
                              f"scaling of the states ({'; '.join(attempts)})")
        # K maps the scaled measurements y / scale_y to the scaled forces u / scale_u.
        realization = StateSpaceRealization(np.asarray(K.A), np.asarray(K.B) / scale_y[None, :],
                                            np.asarray(K.C) * scale_u, np.asarray(K.D) * scale_u / scale_y[None, :],
                                            "H-infinity, constant weights (python-control hinfsyn, slycot sb10ad)")
        design = {"regulated": list(REGULATED) + [f"u_{i + 1}" for i in range(r)],
                  "displacement_scale_m": self.displacement_scale_m,
                  "acceleration_scale_m_s2": self.acceleration_scale_m_s2, "force_scale_n": self.force_scale_n,
                  "disturbance_rms_n": self.disturbance_rms_n,
                  "sensor_noise_rms_si": dict(zip(plant.output_names, map(float, scale_y), strict=True)),
                  "rolloff_hz": self.rolloff_hz, "gamma": float(gamma), "achieved_norm": float(achieved),
                  "state_scaling": scaling, "syntheses": attempts}
        return RealisedController(self.name, plant, realization, design,
                                  {"generalised_plant_A": np.asarray(P.A), "closed_loop_A": np.asarray(closed.A)})

    def _design_for_track(self, plant: Plant) -> RealisedController:
        """:func:`~railcar.controllers.hinf_track.design_hinf_for_track` on this designer's hardware: the
        sensor noise it is designed for, the computation delay plus half a sample of hold as the input
        delay, the force limit for the budget."""
        implementation = self.implementation or DigitalImplementation()
        noise_rms, interval_s = estimator_noise(plant, self.implementation, self.sensor_noise_rms,
                                                DEFAULT_SAMPLE_TIME_S)
        return design_hinf_for_track(plant, self.design_track, noise_rms, interval_s, implementation.input_delay_s,
                                     implementation.force_limit_n, self.name, self.track_model_order)


def _synthesis(P, nmeas: int, ncon: int):
    """``control.hinfsyn`` on ``P``; returns the controller, the closed loop formed here
    (``F_l(P, K)``), slycot's gamma and the closed loop's norm (slycot ``ab13dd``; infinite when it is
    unstable). A failure of the synthesis itself is a :class:`~railcar.errors.DesignError`."""
    import control

    try:
        K, _, gamma, _ = control.hinfsyn(P, nmeas, ncon)
        closed, achieved = closed_loop_norm(P, K, ncon, nmeas)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as error:
        raise DesignError(f"the H-infinity synthesis failed: {' '.join(str(error).split())}") from None
    return K, closed, float(gamma), achieved


def generalised_plant(plant: Plant, settings: HinfDesigner, scaling: str = STATE_SCALINGS[0]):
    """The weighted generalised plant, its states scaled by ``scaling`` (:func:`state_scale`); returns
    it, the scale of the forces (N per unit) and those of the measurements (their noise rms, SI per unit)."""
    import control

    names = tuple(getattr(plant, "performance_names", ()))
    r, p = plant.B.shape[1], plant.C.shape[0]
    scale_u = settings.force_scale_n
    scale_y = settings.noise_levels(plant)
    T = state_scale(plant, scaling)  # x = T x_s
    A, B, C = plant.A * T[None, :] / T[:, None], plant.B / T[:, None], plant.C * T[None, :]
    Bd = plant.B_disturbance / T[:, None]
    if set(REGULATED) <= set(names):
        rows = [names.index(name) for name in REGULATED]
        weights = np.array([settings.displacement_scale_m] * 4 + [settings.acceleration_scale_m_s2])[:, None]
        Cz = plant.C_performance[rows] * T[None, :] / weights
        Dzu = plant.D_performance_control[rows] / weights
        Dzd = plant.D_performance_disturbance[rows] / weights
    else:
        Cz, Dzu, Dzd = C / settings.displacement_scale_m, np.zeros((p, r)), np.zeros((p, Bd.shape[1]))
    m_d = Bd.shape[1]
    n = A.shape[0]
    # The force weight, per channel W_u(s) = k (s + a) / (s + b): 1 / force scale at low frequency,
    # ROLLOFF_RISE times that at high frequency; states x_w_dot = -b x_w + u_s scale_u.
    if settings.rolloff_hz is not None:
        a = 2 * np.pi * settings.rolloff_hz
        b = ROLLOFF_RISE * a
        k = b / (a * settings.force_scale_n)
        A_w, B_w, C_w, D_w = -b * np.eye(r), np.eye(r) * scale_u, k * (a - b) * np.eye(r), k * scale_u * np.eye(r)
    else:
        A_w, B_w = np.zeros((0, 0)), np.zeros((0, r))
        C_w, D_w = np.zeros((r, 0)), np.eye(r) * scale_u / settings.force_scale_n
    nw = A_w.shape[0]
    A_full = np.block([[A, np.zeros((n, nw))], [np.zeros((nw, n)), A_w]])
    B1 = np.vstack([np.hstack([Bd * settings.disturbance_rms_n, np.zeros((n, p))]), np.zeros((nw, m_d + p))])
    B2 = np.vstack([B * scale_u, B_w])
    C1 = np.block([[Cz, np.zeros((Cz.shape[0], nw))], [np.zeros((r, n)), C_w]])
    D11 = np.vstack([np.hstack([Dzd * settings.disturbance_rms_n, np.zeros((Cz.shape[0], p))]),
                     np.zeros((r, m_d + p))])
    D12 = np.vstack([Dzu * scale_u, D_w])
    C2 = np.hstack([C / scale_y[:, None], np.zeros((p, nw))])
    D21 = np.hstack([np.zeros((p, m_d)), np.eye(p)])  # each sensor's noise, per its own rms
    D22 = np.zeros((p, r))
    P = control.ss(A_full, np.hstack([B1, B2]), np.vstack([C1, C2]), np.block([[D11, D12], [D21, D22]]))
    return P, scale_u, scale_y
