"""The stationary ride of a closed loop on an irregular track, without simulation.

The track under wheelset j is the alignment at wheelset 1 delayed by ``tau_j`` (distance / speed),
so in the frequency domain the four track inputs are ``d(w) = [e^(-j w tau_j)]`` times one signal
of the temporal PSD ``G_t(w) = S(w / v) / v`` (m^2/(rad/s), ``S`` the spatial PSD inside the stated
band of wavelengths, zero outside). For a loop ``u = K(s) y`` on the plant,

    u = (I - K G_yu)^-1 K G_yt d,    z = G_zt d + G_zu u,

evaluated exactly at each frequency (the plant by a linear solve, the controller by its own
``frequency_response``: the left matrix fraction of a sliding-manifold design, not its
ill-conditioned realisation), and every output's PSD is ``|z(w)|^2 G_t(w)``: the delays are exact,
not Pade approximations. Variances are integrals of the PSDs over the band (trapezoidal rule on a
log grid fine enough for the lightly damped hunting mode, :data:`RIDE_POINTS`; on a measured
track's periodogram, on its own bins).

From them, at each floor point (:data:`railcar.dynamics.plant.FLOOR_ACCELERATIONS`): the rms and
the Wd-weighted rms lateral acceleration, Sperling's Wz and the lateral part of EN 12299's N_MV;
at each wheelset the rms displacement relative to the track and the probability that it exceeds
the flange clearance (the relative displacement is Gaussian, zero-mean:
``P(|y| > c) = erfc(c / (sigma sqrt 2))``); the rms control force.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import scipy.special

from ..controllers import Controller, ScaledController
from ..dynamics import FLOOR_ACCELERATIONS, RailcarPlant, wheelset_delays
from ..dynamics.plant import APPLIED_FORCES, RELATIVE_DISPLACEMENTS
from ..errors import SimulationError
from ..excitation.track import BAND_EDGE_RTOL, DEFAULT_BAND_WAVELENGTHS_M, TrackSpectrum
from ..units import as_positive
from .comfort import WEIGHTINGS, mean_comfort_from_psd, sperling_weighting, sperling_wz

__all__ = [
    "DEFAULT_FLANGE_CLEARANCE_M",
    "RIDE_POINTS",
    "RideFigures",
    "RideResponse",
    "TrackLoop",
    "force_rms",
    "gaussian_exceedance",
    "ride_frequencies",
    "ride_response",
    "track_input_psd",
    "track_loop",
]

#: Lateral play of a wheelset between the flanges on straight track, each way (m): 5 to 10 mm for
#: standard gauge and new profiles; 5 mm is the cautious end.
DEFAULT_FLANGE_CLEARANCE_M = 5.0e-3
#: Frequencies of the ride's log grid over the band: at 300 km/h the hunting mode's half-power
#: width (2.4 % damping at 5 Hz) spans some 40 points.
RIDE_POINTS = 3000
#: Frequencies per batched linear solve of the plant's response (bounds the memory).
FREQUENCY_BLOCK = 256


def ride_frequencies(speed_m_s: float, band_wavelengths_m: tuple[float, float] = DEFAULT_BAND_WAVELENGTHS_M,
                     points: int = RIDE_POINTS, spectrum: TrackSpectrum | None = None) -> np.ndarray:
    """The grid (rad/s) that a band of wavelengths excites at ``speed_m_s``, ``w = 2 pi v / lambda``:
    a log grid of ``points``, or the spectrum's own points where it has them (a measured track's
    periodogram: its power sits on those points, and only there)."""
    short, long = band_wavelengths_m
    v = as_positive("speed", speed_m_s, "m/s", SimulationError)
    own = getattr(spectrum, "own_grid_rad_m", None)
    if own is not None:
        own = np.asarray(own)
        inside = (own >= 2 * np.pi / long * (1 - BAND_EDGE_RTOL)) & (own <= 2 * np.pi / short * (1 + BAND_EDGE_RTOL))
        return v * own[inside]
    return np.geomspace(2 * np.pi * v / long, 2 * np.pi * v / short, points)


def track_input_psd(spectrum: TrackSpectrum, speed_m_s: float, frequencies_rad_s: np.ndarray) -> np.ndarray:
    """``G_t(w) = S(w / v) / v``, m^2/(rad/s): the temporal PSD of the alignment under one wheelset."""
    v = as_positive("speed", speed_m_s, "m/s", SimulationError)
    return spectrum(np.asarray(frequencies_rad_s) / v) / v


def gaussian_exceedance(rms: np.ndarray | float, threshold: float) -> np.ndarray | float:
    """``P(|x| > threshold)`` of a zero-mean Gaussian of standard deviation ``rms``."""
    rms = np.asarray(rms, dtype=float)
    with np.errstate(divide="ignore"):
        return scipy.special.erfc(threshold / (np.sqrt(2.0) * rms))


def _plant_responses(plant: RailcarPlant, frequencies: np.ndarray, delays: np.ndarray):
    system = plant.system
    A = system.A
    n = A.shape[0]
    B_u, B_t = system.B["control"], system.B["track"]
    inputs = np.concatenate([B_u, B_t], axis=1)
    X = np.empty((len(frequencies), n, inputs.shape[1]), dtype=complex)
    identity = np.eye(n)
    for start in range(0, len(frequencies), FREQUENCY_BLOCK):  # (s I - A)^-1 [B_u, B_t], a block at a time
        s = 1j * frequencies[start:start + FREQUENCY_BLOCK]
        X[start:start + len(s)] = np.linalg.solve(s[:, None, None] * identity - A, inputs)
    r = B_u.shape[1]
    X_u, X_t = X[:, :, :r], X[:, :, r:]
    shift = np.exp(-1j * np.outer(frequencies, delays))  # (nf, 4)
    x_t = (X_t @ shift[:, :, None])[:, :, 0]
    C_y, C_z = system.C["measured"], system.C["performance"]
    G_yu = C_y @ X_u
    g_yt = x_t @ C_y.T + shift @ system.feedthrough("measured", "track").T
    G_zu = C_z @ X_u + system.feedthrough("performance", "control")
    g_zt = x_t @ C_z.T + shift @ system.feedthrough("performance", "track").T
    return G_yu, g_yt, G_zu, g_zt


@dataclass(frozen=True)
class RideFigures:
    """The ride's headline figures: the worst floor point and wheelset of a :class:`RideResponse` (SI
    units; ``nan`` for an unstable loop), under the names ``railcar ride --json`` prints."""

    stable: bool
    #: Sperling's lateral Wz
    wz_lateral: float
    #: the lateral part of EN 12299's N_MV
    n_mv: float
    car_lateral_acc_rms_m_s2: float
    #: ISO 2631's Wd-weighted rms
    car_lateral_acc_weighted_rms_m_s2: float
    wheelset_track_relative_rms_m: float
    flange_contact_probability: float
    #: the largest rms control force (0 for the passive car)
    control_force_rms_n: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class RideResponse:
    """The PSDs and rms values of one loop on one track (SI units; see the module docstring).

    For an unstable loop (``stable`` False) every rms value, probability and comfort figure is
    ``nan``.

    Parameters
    ----------
    controller : str
        The loop's name (the controller's, or ``"passive"``).
    speed_m_s : float
        The speed, m/s.
    stable : bool
        Whether the closed loop is stable.
    frequencies_rad_s : numpy.ndarray of shape (n,)
        The frequency grid, rad/s.
    track_psd : numpy.ndarray of shape (n,)
        The temporal PSD of the alignment under one wheelset on that grid, m^2/(rad/s).
    output_psd : dict of str to numpy.ndarray
        The one-sided PSD of each performance output and control input on the grid, by name, in
        (its unit, :data:`~railcar.dynamics.plant.SIGNAL_UNITS`)^2/(rad/s).
    floor_rms_m_s2 : dict of str to float
        The rms lateral acceleration at each floor point
        (:data:`~railcar.dynamics.plant.FLOOR_ACCELERATIONS`), m/s^2.
    floor_wd_rms_m_s2 : dict of str to float
        The Wd-weighted rms lateral acceleration at each floor point, m/s^2.
    floor_sperling_rms_m_s2 : dict of str to float
        The Sperling-weighted rms lateral acceleration at each floor point, m/s^2.
    floor_wz : dict of str to float
        Sperling's ``Wz`` at each floor point, dimensionless.
    floor_n_mv : dict of str to float
        The lateral part of EN 12299's ``N_MV`` at each floor point, dimensionless.
    relative_rms_m : dict of str to float
        The rms displacement of each wheelset relative to the track (``y_<i>_rel_track``), m.
    flange_probability : dict of str to float
        The probability that each wheelset's relative displacement exceeds ``flange_clearance_m``,
        dimensionless.
    control_force_rms_n : dict of str to float
        The rms control force of each actuator (the applied force with actuators, the command
        without), N; empty for the passive car.
    flange_clearance_m : float
        The flange clearance of ``flange_probability``, m.
    """

    controller: str
    speed_m_s: float
    stable: bool
    frequencies_rad_s: np.ndarray = field(repr=False)
    track_psd: np.ndarray = field(repr=False)
    output_psd: dict[str, np.ndarray] = field(repr=False)
    floor_rms_m_s2: dict[str, float]
    floor_wd_rms_m_s2: dict[str, float]
    floor_sperling_rms_m_s2: dict[str, float]
    floor_wz: dict[str, float]
    floor_n_mv: dict[str, float]
    relative_rms_m: dict[str, float]
    flange_probability: dict[str, float]
    control_force_rms_n: dict[str, float]
    flange_clearance_m: float

    @property
    def figures(self) -> RideFigures:
        """The worst floor point and wheelset (:class:`RideFigures`)."""
        return RideFigures(
            stable=self.stable, wz_lateral=max(self.floor_wz.values()), n_mv=max(self.floor_n_mv.values()),
            car_lateral_acc_rms_m_s2=max(self.floor_rms_m_s2.values()),
            car_lateral_acc_weighted_rms_m_s2=max(self.floor_wd_rms_m_s2.values()),
            wheelset_track_relative_rms_m=max(self.relative_rms_m.values()),
            flange_contact_probability=max(self.flange_probability.values()),
            control_force_rms_n=max(self.control_force_rms_n.values()) if self.control_force_rms_n else 0.0)

    def summary(self) -> dict[str, Any]:
        """:attr:`figures` by name, as ``railcar ride --json`` prints them.

        Returns
        -------
        dict of str to object
            The fields of :class:`RideFigures` (``stable``, ``wz_lateral``, ``n_mv``, the worst floor
            point's rms and Wd-weighted rms in m/s^2, the worst wheelset's relative rms in m and
            flange contact probability, the largest rms control force in N).
        """
        return self.figures.to_dict()

    def to_dict(self) -> dict[str, Any]:
        return {"controller": self.controller, "speed_m_s": self.speed_m_s} | self.summary() | {
            "flange_clearance_m": self.flange_clearance_m,
            "floor_points": {name: {"rms_m_s2": self.floor_rms_m_s2[name], "wd_rms_m_s2": self.floor_wd_rms_m_s2[name],
                                    "sperling_weighted_rms_m_s2": self.floor_sperling_rms_m_s2[name],
                                    "wz": self.floor_wz[name], "n_mv": self.floor_n_mv[name]}
                             for name in self.floor_rms_m_s2},
            "wheelsets": {name: {"relative_rms_m": self.relative_rms_m[name],
                                 "flange_contact_probability": self.flange_probability[name]}
                          for name in self.relative_rms_m},
            "control_force_rms_per_wheelset_n": self.control_force_rms_n,
        }


def _force_names(plant: RailcarPlant) -> Sequence[str]:
    return APPLIED_FORCES if plant.actuator is not None else ()


@dataclass(frozen=True)
class TrackLoop:
    """The frequency responses one ride needs, computed once: the plant's (``G_yu``, ``g_yt``,
    ``G_zu``, ``g_zt``, the track terms already summed over the delayed wheelsets) and the
    controller's ``K(j w)``; :meth:`responses` closes the loop for any output gain g (``u = g K y``).

    :func:`track_loop` makes one. ``p`` is the number of measured outputs, ``n_z`` of performance
    outputs; the track terms are per metre of the alignment at wheelset 1.

    Parameters
    ----------
    frequencies_rad_s : numpy.ndarray of shape (n,)
        The frequency grid, rad/s.
    K : numpy.ndarray of shape (n, 4, p) or None
        The controller's complex response at each frequency (N per unit of the measured signals);
        ``None`` for the passive car.
    G_yu : numpy.ndarray of shape (n, p, 4)
        The plant's response from the control inputs to the measured outputs (their units per N).
    g_yt : numpy.ndarray of shape (n, p)
        From the track to the measured outputs (their units per m).
    G_zu : numpy.ndarray of shape (n, n_z, 4)
        From the control inputs to the performance outputs (their units per N).
    g_zt : numpy.ndarray of shape (n, n_z)
        From the track to the performance outputs (their units per m).
    """

    frequencies_rad_s: np.ndarray
    K: np.ndarray | None
    G_yu: np.ndarray
    g_yt: np.ndarray
    G_zu: np.ndarray
    g_zt: np.ndarray

    def responses(self, gain: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """``(z, u)`` per unit of the track at wheelset 1, ``(frequencies, outputs)``.

        ``u = (I - g K G_yu)^-1 g K g_yt`` and ``z = g_zt + G_zu u`` at each frequency.

        Parameters
        ----------
        gain : float, optional
            The gain ``g`` on the controller, dimensionless; default 1.

        Returns
        -------
        z : numpy.ndarray of shape (n, n_z)
            The performance outputs, complex, per m of track (their units per m).
        u : numpy.ndarray of shape (n, 4)
            The control inputs, complex, N per m of track; zeros for the passive car.
        """
        if self.K is None:
            return self.g_zt, np.zeros((len(self.frequencies_rad_s), self.G_zu.shape[2]), dtype=complex)
        K = gain * self.K
        loop = np.eye(K.shape[1])[None] - K @ self.G_yu
        u = np.linalg.solve(loop, K @ self.g_yt[:, :, None])[:, :, 0]
        return self.g_zt + (self.G_zu @ u[:, :, None])[:, :, 0], u


def track_loop(controller: Controller | None, plant: RailcarPlant, frequencies_rad_s: np.ndarray) -> TrackLoop:
    """The :class:`TrackLoop` of ``controller`` (``None``: the passive car) on ``plant``.

    The track enters under each wheelset delayed by :func:`~railcar.dynamics.wheelset_delays` at the
    plant's speed, exactly (``e^(-j w tau)``).

    Parameters
    ----------
    controller : Controller or None
        The controller (its ``frequency_response``); ``None``: the passive car.
    plant : RailcarPlant
        The plant (its measured and performance outputs, control and track inputs).
    frequencies_rad_s : numpy.ndarray of shape (n,)
        The frequency grid, rad/s (:func:`ride_frequencies`).

    Returns
    -------
    TrackLoop
        The plant's and the controller's responses on the grid.
    """
    delays = np.array(list(wheelset_delays(plant.vehicle, plant.speed_m_s).values()))
    G_yu, g_yt, G_zu, g_zt = _plant_responses(plant, frequencies_rad_s, delays)
    K = None if controller is None else np.array([controller.frequency_response(1j * w) for w in frequencies_rad_s])
    return TrackLoop(frequencies_rad_s, K, G_yu, g_yt, G_zu, g_zt)


def force_rms(loop: TrackLoop, plant: RailcarPlant, track_psd: np.ndarray, gain: float = 1.0) -> float:
    """The largest rms control force (applied force with actuators, command without) at gain g, N."""
    z, u = loop.responses(gain)
    if plant.actuator is not None:
        rows = [list(plant.performance_names).index(n) for n in APPLIED_FORCES]
        forces = z[:, rows]
    else:
        forces = u
    return float(np.sqrt(np.max(np.trapezoid(np.abs(forces) ** 2 * track_psd[:, None], loop.frequencies_rad_s,
                                             axis=0))))


def ride_response(controller: Controller | None, plant: RailcarPlant, spectrum: TrackSpectrum,
                  band_wavelengths_m: tuple[float, float] = DEFAULT_BAND_WAVELENGTHS_M,
                  flange_clearance_m: float = DEFAULT_FLANGE_CLEARANCE_M, points: int = RIDE_POINTS,
                  name: str | None = None, loop: TrackLoop | None = None, gain: float = 1.0) -> RideResponse:
    """The stationary ride of ``u = g K(s) y`` (``controller``, ``gain``; ``None``: the passive car) on
    ``plant`` driven by ``spectrum`` over the band (module docstring); ``loop`` is a precomputed
    :func:`track_loop` on the same grid. The loop's stability is that of
    ``controller.closed_loop(plant)`` (with the gain); an unstable loop has no stationary ride
    (``stable`` False, every value ``nan``).

    Parameters
    ----------
    controller : Controller or None
        The controller; ``None``: the passive car.
    plant : RailcarPlant
        The plant at its speed (with its actuators, if any).
    spectrum : TrackSpectrum
        The spatial PSD of the lateral alignment, m^2/(rad/m) of rad/m
        (:class:`~railcar.excitation.track.TrackSpectrum`).
    band_wavelengths_m : tuple of float, optional
        ``(shortest, longest)`` wavelength of the band, m; default
        :data:`~railcar.excitation.track.DEFAULT_BAND_WAVELENGTHS_M` (3 to 150 m).
    flange_clearance_m : float, optional
        The clearance of the flange contact probability, m, positive; default
        :data:`DEFAULT_FLANGE_CLEARANCE_M` (5 mm).
    points : int, optional
        The points of the log frequency grid (unless the spectrum has its own); default
        :data:`RIDE_POINTS`.
    name : str or None, optional
        The loop's name in the result; ``None`` (default): the controller's, or ``"passive"``.
    loop : TrackLoop or None, optional
        A precomputed :func:`track_loop` of the same controller and plant (its grid is used, not
        ``band_wavelengths_m`` and ``points``); ``None`` (default): computed here.
    gain : float, optional
        The gain ``g`` on the controller, dimensionless; default 1.

    Returns
    -------
    RideResponse
        The PSDs and the rms values, probabilities and comfort figures (SI units).

    Raises
    ------
    SimulationError
        If ``flange_clearance_m`` is not a finite positive number.
    """
    clearance = as_positive("flange clearance", flange_clearance_m, "m", SimulationError)
    speed = plant.speed_m_s
    frequencies = (ride_frequencies(speed, band_wavelengths_m, points, spectrum) if loop is None
                   else loop.frequencies_rad_s)
    track = track_input_psd(spectrum, speed, frequencies)
    label = name or (controller.name if controller is not None else "passive")
    if controller is not None:
        stable = (ScaledController(controller, gain) if gain != 1.0 else controller).closed_loop(plant).stable
    else:
        stable = bool(np.max(np.linalg.eigvals(plant.A).real) < 0)
    loop = loop or track_loop(controller, plant, frequencies)
    z, u = loop.responses(gain)
    names = list(plant.performance_names)
    psd = {n: np.abs(z[:, i]) ** 2 * track for i, n in enumerate(names)}
    for i, n in enumerate(plant.input_names):
        psd[n] = np.abs(u[:, i]) ** 2 * track
    hz = frequencies / (2 * np.pi)
    wd = WEIGHTINGS["Wd"].magnitude(hz) ** 2
    sperling = sperling_weighting(hz, "lateral") ** 2
    nan = float("nan")

    def rms(values: np.ndarray) -> float:
        return float(np.sqrt(np.trapezoid(values, frequencies))) if stable else nan

    floor_rms = {n: rms(psd[n]) for n in FLOOR_ACCELERATIONS}
    floor_wd = {n: rms(psd[n] * wd) for n in FLOOR_ACCELERATIONS}
    floor_sperling = {n: rms(psd[n] * sperling) for n in FLOOR_ACCELERATIONS}
    relative = {n: rms(psd[n]) for n in RELATIVE_DISPLACEMENTS}
    forces = _force_names(plant) or tuple(plant.input_names)
    return RideResponse(
        controller=label, speed_m_s=speed, stable=stable, frequencies_rad_s=frequencies, track_psd=track,
        output_psd=psd, floor_rms_m_s2=floor_rms, floor_wd_rms_m_s2=floor_wd,
        floor_sperling_rms_m_s2=floor_sperling,
        floor_wz={n: float(sperling_wz(v)) for n, v in floor_sperling.items()},
        floor_n_mv={n: mean_comfort_from_psd(frequencies, psd[n] * wd) if stable else nan for n in FLOOR_ACCELERATIONS},
        relative_rms_m=relative,
        flange_probability={n: float(gaussian_exceedance(v, clearance)) for n, v in relative.items()},
        control_force_rms_n={n: rms(psd[n]) for n in forces} if controller is not None else {},
        flange_clearance_m=clearance)
