"""Ride comfort: the ISO 2631-1 frequency weightings, EN 12299 comfort, the Sperling ride index.

Every weighting is its analog definition (ISO 2631-1 / ISO 8041, docs/references.md, section 4),
``H(s) = K H_h H_l H_t H_s`` with ``s = j 2 pi f``:

* high-pass ``s^2 / (s^2 + w_1 / Q_1 s + w_1^2)`` and low-pass ``w_2^2 / (s^2 + w_2 / Q_2 s + w_2^2)``
  (the band limits, ``Q_1 = Q_2 = 1 / sqrt 2``);
* acceleration-velocity transition ``(w_4^2 / w_3) (s + w_3) / (s^2 + w_4 / Q_4 s + w_4^2)``;
* upward step ``(s^2 + w_5 / Q_5 s + w_5^2) / (s^2 + w_6 / Q_6 s + w_6^2)`` (Wk and Wb only).

It is applied exactly: on a PSD as ``|H(j w)|^2``, on a signal by multiplying its Fourier transform
(zero-padded, so without the bilinear transform's warping of the 100 Hz band limit).

EN 12299 (standard method): the continuous comfort ``Cc_y(t)`` is the rms of the Wd-weighted
lateral floor acceleration over the last 5 s; the mean comfort
``N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2)`` takes the 95th percentile of the 5 s rms values of
each direction (Wd for x and y, Wb for z). railcar's model is lateral: the longitudinal and vertical
terms are absent, so its ``N_MV`` is the lateral part ``6 a_YP95`` (a lower bound of the whole).

Sperling (rms form, docs/references.md, section 4): ``Wz = 4.42 a_w^0.3`` with ``a_w`` the rms of the
acceleration weighted by ``B_s = 1.25 B_w`` (lateral; ``B_w`` vertical), a in m/s^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from ..lti import StateSpaceRealization
from ..units import as_positive, shown
from .metrics import rms, sliding_mean

__all__ = [
    "EN12299_WINDOW_S",
    "SETTLING_FRACTION",
    "SETTLING_MAX_S",
    "WEIGHTINGS",
    "FloorComfort",
    "FrequencyWeighting",
    "continuous_comfort",
    "floor_comfort",
    "mean_comfort_from_psd",
    "mean_comfort_lateral",
    "settling_samples",
    "sperling_rms",
    "sperling_weighting",
    "sperling_wz",
    "weight_signal",
    "weighted_rms_from_psd",
]

#: EN 12299's rms window for the continuous comfort and the mean comfort, s.
EN12299_WINDOW_S = 5.0
#: EN 12299's percentile of the 5 s rms values.
P95 = 0.95
#: Sperling's lateral weighting is 1.25 times the vertical one.
SPERLING_LATERAL_FACTOR = 1.25


@dataclass(frozen=True)
class FrequencyWeighting:
    """One ISO 2631-1 / ISO 8041 weighting by its corner frequencies (Hz) and quality factors.

    ``H(s) = K H_h H_l H_t H_s`` (module docstring): band limits ``f1``, ``f2``, the
    acceleration-velocity transition ``f3``, ``f4``, ``Q4`` and the upward step ``f5``, ``Q5``,
    ``f6``, ``Q6`` (left out when ``f5`` or ``f6`` is infinite). The weighting maps an
    acceleration to a weighted acceleration: its gain is dimensionless.

    Parameters
    ----------
    name : str
        The weighting's name, e.g. ``"Wd"``.
    f1 : float
        The high-pass band limit, Hz.
    f2 : float
        The low-pass band limit, Hz.
    f3 : float
        The transition's zero, Hz.
    f4 : float
        The transition's pole pair, Hz.
    Q4 : float
        The transition's quality factor, dimensionless.
    f5 : float, optional
        The upward step's zero pair, Hz; default ``inf`` (no step).
    Q5 : float, optional
        Its quality factor, dimensionless; default 1.
    f6 : float, optional
        The upward step's pole pair, Hz; default ``inf`` (no step).
    Q6 : float, optional
        Its quality factor, dimensionless; default 1.
    K : float, optional
        The gain, dimensionless; default 1.
    Q1 : float, optional
        The high-pass quality factor, dimensionless; default ``1 / sqrt(2)``.
    Q2 : float, optional
        The low-pass quality factor, dimensionless; default ``1 / sqrt(2)``.
    """

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    Q4: float
    f5: float = np.inf
    Q5: float = 1.0
    f6: float = np.inf
    Q6: float = 1.0
    K: float = 1.0
    Q1: float = 1.0 / np.sqrt(2.0)
    Q2: float = 1.0 / np.sqrt(2.0)

    def response(self, frequency_hz: np.ndarray) -> np.ndarray:
        """``H(j 2 pi f)`` (complex) at the frequencies (Hz).

        Parameters
        ----------
        frequency_hz : numpy.ndarray
            The frequencies, Hz (any shape; a float is a 0-d array).

        Returns
        -------
        numpy.ndarray
            The complex response, dimensionless, of the shape of ``frequency_hz``.
        """
        s = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
        w1, w2, w3, w4 = (2 * np.pi * f for f in (self.f1, self.f2, self.f3, self.f4))
        H = s**2 / (s**2 + w1 / self.Q1 * s + w1**2)
        H = H * w2**2 / (s**2 + w2 / self.Q2 * s + w2**2)
        H = H * (w4**2 / w3) * (s + w3) / (s**2 + w4 / self.Q4 * s + w4**2)
        if np.isfinite(self.f5) and np.isfinite(self.f6):
            w5, w6 = 2 * np.pi * self.f5, 2 * np.pi * self.f6
            H = H * (s**2 + w5 / self.Q5 * s + w5**2) / (s**2 + w6 / self.Q6 * s + w6**2)
        return self.K * H

    def magnitude(self, frequency_hz: np.ndarray) -> np.ndarray:
        """``|H(j 2 pi f)|`` at the frequencies (Hz).

        Parameters
        ----------
        frequency_hz : numpy.ndarray
            The frequencies, Hz (any shape).

        Returns
        -------
        numpy.ndarray
            The gain of :meth:`response`, dimensionless, of the shape of ``frequency_hz``.
        """
        return np.abs(self.response(frequency_hz))

    def realization(self, band_limits: bool = True) -> StateSpaceRealization:
        """A state-space realisation of ``H(s)`` (s in rad/s).

        scipy's controllable canonical form of the product of the factors. ``band_limits=False``
        leaves out the high- and low-pass band limits: what a design that weighs the floor
        acceleration needs (the high-pass's zeros at the origin would give its regulator a pole
        there; the 100 Hz low-pass is beyond any actuator).

        Parameters
        ----------
        band_limits : bool, optional
            Whether to include the high- and low-pass band limits; default True.

        Returns
        -------
        StateSpaceRealization
            One input (an acceleration, m/s^2) and one output (the weighted acceleration, m/s^2), time
            in s (:class:`~railcar.lti.StateSpaceRealization`).
        """
        import scipy.signal

        w1, w2, w3, w4 = (2 * np.pi * f for f in (self.f1, self.f2, self.f3, self.f4))
        numerator, denominator = self.K * (w4**2 / w3) * np.array([1.0, w3]), np.array([1.0, w4 / self.Q4, w4**2])
        if np.isfinite(self.f5) and np.isfinite(self.f6):
            w5, w6 = 2 * np.pi * self.f5, 2 * np.pi * self.f6
            numerator = np.polymul(numerator, [1.0, w5 / self.Q5, w5**2])
            denominator = np.polymul(denominator, [1.0, w6 / self.Q6, w6**2])
        if band_limits:
            numerator = np.polymul(numerator, [w2**2, 0.0, 0.0])
            denominator = np.polymul(np.polymul(denominator, [1.0, w1 / self.Q1, w1**2]), [1.0, w2 / self.Q2, w2**2])
        A, B, C, D = scipy.signal.tf2ss(numerator, denominator)
        return StateSpaceRealization(A, B, C, D,
                                     f"ISO 2631-1 {self.name}{'' if band_limits else ' without its band limits'}")


#: The weightings of ISO 2631-1 (Wd: x, y seated and standing; Wk: z; Wc: backrest x) and Wb
#: (vertical, EN 12299 / ISO 2631-4), with the ISO 8041 quality factors for Wb (Q4 0.55, Q5 0.9,
#: Q6 0.95; some EN 12299 implementations use 0.63, 0.8, 0.8: up to 12 % apart at 16 Hz).
WEIGHTINGS: dict[str, FrequencyWeighting] = {
    "Wd": FrequencyWeighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63),
    "Wk": FrequencyWeighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wc": FrequencyWeighting("Wc", 0.4, 100.0, 8.0, 8.0, 0.63),
    "Wb": FrequencyWeighting("Wb", 0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, K=1.024),
}


def sperling_weighting(frequency_hz: np.ndarray, direction: str = "lateral") -> np.ndarray:
    """Sperling's ``B_w(f)`` (vertical) or ``B_s = 1.25 B_w`` (lateral), f in Hz."""
    if direction not in ("lateral", "vertical"):
        raise SimulationError(f"Sperling direction must be 'lateral' or 'vertical', got {direction!r}")
    f = np.asarray(frequency_hz, dtype=float)
    vertical = 0.588 * np.sqrt((1.911 * f**2 + (0.25 * f**2) ** 2)
                               / ((1 - 0.277 * f**2) ** 2 + (1.563 * f - 0.0368 * f**3) ** 2))
    return vertical * (SPERLING_LATERAL_FACTOR if direction == "lateral" else 1.0)


def sperling_wz(weighted_rms_m_s2: float | np.ndarray) -> float | np.ndarray:
    """``Wz = 4.42 a_w^0.3`` of a Sperling-weighted rms acceleration (m/s^2).

    Parameters
    ----------
    weighted_rms_m_s2 : float or numpy.ndarray
        The Sperling-weighted rms acceleration ``a_w``, m/s^2 (:func:`sperling_rms`).

    Returns
    -------
    float or numpy.ndarray
        The ride index ``Wz``, dimensionless, of the shape of ``weighted_rms_m_s2`` (a
        ``numpy.float64`` for a number).
    """
    return 4.42 * np.asarray(weighted_rms_m_s2, dtype=float) ** 0.3


def weighted_rms_from_psd(frequencies_rad_s: np.ndarray, psd: np.ndarray, weight: np.ndarray | None = None
                          ) -> float:
    """``sqrt(int |W|^2 G dw)`` of a one-sided acceleration PSD ``G`` (units^2/(rad/s)) sampled on
    ``frequencies_rad_s``; ``weight`` is ``|W|`` on the same grid (none: unweighted)."""
    psd = np.asarray(psd, dtype=float)
    weighted = psd if weight is None else psd * np.asarray(weight, dtype=float) ** 2
    return float(np.sqrt(np.trapezoid(weighted, np.asarray(frequencies_rad_s, dtype=float))))


def weight_signal(signal: np.ndarray, dt: float, weighting: FrequencyWeighting | str = "Wd") -> np.ndarray:
    """The signal (sampled every ``dt`` s, along axis 0) through the weighting.

    Applied exactly in the frequency domain on a zero-padded transform (twice the length: no
    wrap-around of the weighting's impulse response into the start).

    Parameters
    ----------
    signal : numpy.ndarray
        The acceleration, m/s^2, sampled along axis 0 (further axes are separate signals).
    dt : float
        The sampling interval, s; positive.
    weighting : FrequencyWeighting or str, optional
        The weighting or its name in :data:`WEIGHTINGS` (``"Wd"``, ``"Wk"``, ``"Wc"``, ``"Wb"``);
        default ``"Wd"`` (lateral).

    Returns
    -------
    numpy.ndarray
        The weighted acceleration, m/s^2, of the shape of ``signal``.

    Raises
    ------
    SimulationError
        If ``dt`` is not a finite positive number, or ``weighting`` is neither a
        :class:`FrequencyWeighting` nor the name of one in :data:`WEIGHTINGS`.
    """
    if isinstance(weighting, str) and weighting in WEIGHTINGS:
        w = WEIGHTINGS[weighting]
    elif isinstance(weighting, FrequencyWeighting):
        w = weighting
    else:
        raise SimulationError(f"unknown weighting {shown(weighting)}: give a FrequencyWeighting or one of "
                              f"{', '.join(WEIGHTINGS)}")
    dt = as_positive("time step", dt, "s", SimulationError)
    x = np.asarray(signal, dtype=float)
    count = x.shape[0]
    size = 2 * count
    spectrum = np.fft.rfft(x, n=size, axis=0)
    response = w.response(np.fft.rfftfreq(size, dt))
    shape = (len(response),) + (1,) * (x.ndim - 1)
    return np.fft.irfft(spectrum * response.reshape(shape), n=size, axis=0)[:count]


def sperling_rms(signal: np.ndarray, dt: float, direction: str = "lateral") -> float:
    """The rms of an acceleration weighted by Sperling's ``B_s`` (lateral) or ``B_w`` (vertical).

    The acceleration is sampled every ``dt`` s; the weighting is applied to the magnitude of its
    zero-padded transform (the weighting has no phase of its own; the rms needs none).

    Parameters
    ----------
    signal : numpy.ndarray of shape (n,)
        The acceleration, m/s^2.
    dt : float
        The sampling interval, s; positive.
    direction : str, optional
        ``"lateral"`` (default; ``B_s = 1.25 B_w``) or ``"vertical"`` (``B_w``).

    Returns
    -------
    float
        The Sperling-weighted rms acceleration ``a_w``, m/s^2 (:func:`sperling_wz` makes ``Wz`` of it).

    Raises
    ------
    SimulationError
        If ``dt`` is not a finite positive number, or ``direction`` is neither ``"lateral"`` nor
        ``"vertical"``.
    """
    dt = as_positive("time step", dt, "s", SimulationError)
    x = np.asarray(signal, dtype=float)
    size = 2 * len(x)
    weighted = np.fft.irfft(np.fft.rfft(x, n=size) * sperling_weighting(np.fft.rfftfreq(size, dt), direction),
                            n=size)[:len(x)]
    return float(np.sqrt(np.mean(weighted**2)))


def mean_comfort_from_psd(frequencies_rad_s: np.ndarray, weighted_psd: np.ndarray,
                          window_s: float = EN12299_WINDOW_S) -> float:
    """The lateral ``N_MV = 6 a_P95`` of a stationary Gaussian acceleration of Wd-weighted PSD ``G``.

    A window's mean square has mean ``sigma^2 = int G dw`` and, for windows long against the
    correlation time, variance ``(2 pi / T) int G^2 dw`` (Parseval on ``(2 / T) int R^2 dtau``);
    it is distributed as a scaled chi-square of as many degrees of freedom as match those two
    moments (Satterthwaite), whose 95th percentile gives ``a_P95``.

    Parameters
    ----------
    frequencies_rad_s : numpy.ndarray of shape (n,)
        The frequency grid, rad/s, increasing.
    weighted_psd : numpy.ndarray of shape (n,)
        The one-sided PSD ``G`` of the Wd-weighted lateral acceleration on that grid,
        (m/s^2)^2/(rad/s).
    window_s : float, optional
        The rms window ``T``, s, finite and positive; default :data:`EN12299_WINDOW_S` (5 s).

    Returns
    -------
    float
        The lateral mean comfort ``N_MV``, dimensionless; 0 for a PSD of no power.

    Raises
    ------
    SimulationError
        If ``window_s`` is not a finite positive number.
    """
    window_s = as_positive("rms window", window_s, "s", SimulationError)
    w = np.asarray(frequencies_rad_s, dtype=float)
    G = np.asarray(weighted_psd, dtype=float)
    mean_square = np.trapezoid(G, w)
    variance = 2 * np.pi / window_s * np.trapezoid(G**2, w)
    if not mean_square > 0:
        return 0.0
    dof = 2 * mean_square**2 / variance
    import scipy.stats

    return float(6.0 * np.sqrt(mean_square * scipy.stats.chi2.ppf(P95, dof) / dof))


def continuous_comfort(weighted: np.ndarray, dt: float, window_s: float = EN12299_WINDOW_S) -> np.ndarray:
    """EN 12299's ``Cc(t)``: the rms of a weighted acceleration over the last ``window_s`` seconds.

    Parameters
    ----------
    weighted : numpy.ndarray of shape (n,)
        The Wd-weighted acceleration, m/s^2 (:func:`weight_signal`).
    dt : float
        The sampling interval, s; positive.
    window_s : float, optional
        The rms window, s; default :data:`EN12299_WINDOW_S` (5 s).

    Returns
    -------
    numpy.ndarray
        The continuous comfort, m/s^2, at every sample from the first full window on
        (``n - round(window_s / dt) + 1`` values).

    Raises
    ------
    SimulationError
        If ``dt`` is not a finite positive number, or the signal is shorter than one window.
    """
    dt = as_positive("time step", dt, "s", SimulationError)
    length = round(window_s / dt)
    x = np.asarray(weighted, dtype=float)
    if length < 1 or len(x) < length:
        raise SimulationError(f"continuous comfort needs at least one {window_s:g} s window of signal, "
                              f"got {len(x) * dt:g} s")
    return np.sqrt(np.maximum(sliding_mean(x * x, length), 0.0))


def mean_comfort_lateral(weighted_lateral: np.ndarray, dt: float, window_s: float = EN12299_WINDOW_S) -> float:
    """The lateral part of EN 12299's ``N_MV``: ``6 a_YP95``.

    ``a_YP95`` is the 95th percentile of the rms values of the Wd-weighted lateral acceleration
    over consecutive ``window_s`` windows (the standard takes sixty of them, 5 min; shorter
    records give fewer windows; a part window at the end is left out).

    Parameters
    ----------
    weighted_lateral : numpy.ndarray of shape (n,)
        The Wd-weighted lateral floor acceleration, m/s^2 (:func:`weight_signal`).
    dt : float
        The sampling interval, s; positive.
    window_s : float, optional
        The rms window, s; default :data:`EN12299_WINDOW_S` (5 s).

    Returns
    -------
    float
        The lateral mean comfort ``N_MV``, dimensionless.

    Raises
    ------
    SimulationError
        If ``dt`` is not a finite positive number, or the signal is shorter than one window.
    """
    dt = as_positive("time step", dt, "s", SimulationError)
    length = round(window_s / dt)
    x = np.asarray(weighted_lateral, dtype=float)
    windows = len(x) // max(length, 1)
    if length < 1 or windows < 1:
        raise SimulationError(f"N_MV needs at least one {window_s:g} s window of signal, got {len(x) * dt:g} s")
    values = np.sqrt(np.mean(x[:windows * length].reshape(windows, length) ** 2, axis=1))
    return float(6.0 * np.percentile(values, 95))


#: A simulated ride starts from rest: its first ``min(SETTLING_MAX_S, SETTLING_FRACTION * duration)``
#: are dropped before its figures are formed (the linear ride and the nonlinear one alike).
SETTLING_MAX_S = 5.0
SETTLING_FRACTION = 0.1


def settling_samples(duration_s: float, dt: float) -> int:
    """The samples a simulated ride of ``duration_s`` sampled every ``dt`` drops from its start."""
    return int(min(SETTLING_MAX_S, SETTLING_FRACTION * duration_s) / dt)


@dataclass(frozen=True)
class FloorComfort:
    """The worst floor point's figures of a simulated ride (SI): rms and Wd-weighted rms lateral
    acceleration, Sperling's Wz, and EN 12299's lateral N_MV (``None`` with less than one window)."""

    acceleration_rms_m_s2: float
    weighted_rms_m_s2: float
    wz_lateral: float
    n_mv: float | None


def floor_comfort(floor_accelerations: dict[str, np.ndarray], dt: float) -> FloorComfort:
    """:class:`FloorComfort` of the floor points' lateral accelerations (after the settling), each
    weighted by Wd (:func:`weight_signal`) and by Sperling's weighting, the worst point's each."""
    floor = {name: np.asarray(x, dtype=float) for name, x in floor_accelerations.items()}
    weighted = {name: weight_signal(x, dt, "Wd") for name, x in floor.items()}
    long_enough = min(len(x) for x in floor.values()) * dt >= EN12299_WINDOW_S
    return FloorComfort(
        acceleration_rms_m_s2=max(rms(x) for x in floor.values()),
        weighted_rms_m_s2=max(rms(x) for x in weighted.values()),
        wz_lateral=float(max(sperling_wz(sperling_rms(x, dt)) for x in floor.values())),
        n_mv=max(mean_comfort_lateral(x, dt) for x in weighted.values()) if long_enough else None)
