"""Disturbance signals on the front wheelset, delayed exactly to the others (Section 4 of the paper).

The paper applies "a band-limited random disturbance" to the front wheelset of the front bogie
and "the same disturbance ... to the other wheelsets considering a time delay corresponding to
the train speed and the wheelset distances". Here every disturbance is a function ``d(t)`` of
continuous time, zero for ``t < 0``, so that wheelset j receives exactly ``d(t - tau_j)`` with
``tau_j = (x_1 - x_j) / v`` (:func:`railcar.dynamics.wheelset_delays`), for any delay, not a delay
rounded to the simulation grid.

:class:`BandLimitedNoise` is white noise through an analog Butterworth band-pass filter, and it
is *evaluated* in continuous time, not interpolated: the noise is a seeded sequence held
constant over each noise interval ``h``, the filter state is known exactly at the interval
boundaries (exact discretisation), and between them ``x(k h + delta) = Phi(delta) x_k +
Gamma(delta) w_k``. Default: 0.5 to 10 Hz, order 2 (a 4th-order band-pass), ``h = 1 ms``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..disturbance_band import DISTURBANCE_BAND_HZ, DISTURBANCE_FILTER_ORDER
from ..errors import DisturbanceError, ValidationError
from ..lti import balance_state_space, discretize
from ..lti.simulation import check_samples_fit
from ..memory import out_of_memory_as
from ..units import as_array, as_callable, as_finite, as_integer, as_non_negative, as_positive, shown

__all__ = [
    "DEFAULT_BAND_HZ",
    "DEFAULT_NOISE_INTERVAL",
    "DEFAULT_ORDER",
    "BandLimitedNoise",
    "Disturbance",
    "GustPulse",
    "SineSweep",
    "StepDisturbance",
    "butterworth_bandpass",
    "check_band",
    "wheelset_signals",
]

#: The paper's band and filter order (:mod:`railcar.disturbance_band`, the one definition).
DEFAULT_BAND_HZ = DISTURBANCE_BAND_HZ
DEFAULT_ORDER = DISTURBANCE_FILTER_ORDER
DEFAULT_NOISE_INTERVAL = 1.0e-3


class Disturbance(Protocol):
    """A lateral force on the front wheelset as a function of time (N), zero before t = 0."""

    def __call__(self, time: np.ndarray) -> np.ndarray: ...


def _times(time: object) -> np.ndarray:
    """``time`` (s) as a float array, or :class:`~railcar.errors.DisturbanceError` naming the bad time
    unless it is a number or an array of numbers without NaN (a disturbance is zero before 0 and
    defined after, so infinities have an answer; a NaN has none)."""
    t = as_array("time", time, DisturbanceError, finite=False)
    if t.size and np.isnan(t.min()):  # min carries a NaN through, without a mask the size of the times
        if t.ndim == 0:
            raise DisturbanceError(f"a disturbance is a function of time, asked for time {float(t)!r} s")
        where = int(np.flatnonzero(np.isnan(t))[0])
        raise DisturbanceError(f"a disturbance is a function of time, asked for time nan s (sample {where} of "
                               f"{t.size})")
    return t


def _set_checked(instance: object, **values: object) -> None:
    """Store validated values on a frozen dataclass."""
    for name, value in values.items():
        object.__setattr__(instance, name, value)


def check_band(band_hz: object, error: type[ValidationError] = DisturbanceError) -> tuple[float, float]:
    """A frequency band ``(low, high)`` in Hz as two floats, or ``error`` unless two finite frequencies
    ``0 < low < high`` (the band of :class:`BandLimitedNoise`, and of a study that makes one).

    Parameters
    ----------
    band_hz : tuple of (float, float)
        The band's lower and upper edge, Hz.
    error : type, optional
        The :class:`~railcar.errors.ValidationError` subclass to raise. Default
        :class:`~railcar.errors.DisturbanceError`.

    Returns
    -------
    tuple of (float, float)
        ``(low, high)``, Hz.

    Raises
    ------
    railcar.errors.DisturbanceError
        (or the given ``error``) ``band_hz`` that is not two finite positive numbers with
        ``low < high``.
    """
    try:
        low, high = band_hz  # type: ignore[misc]
    except (TypeError, ValueError):
        raise error(f"band must be two frequencies (low, high) in Hz, got {shown(band_hz)}") from None
    low = as_positive("lower band edge", low, "Hz", error)
    high = as_positive("upper band edge", high, "Hz", error)
    if not low < high:
        raise error(f"band must be 0 < low < high (Hz), got {band_hz!r}")
    return low, high


def butterworth_bandpass(order: int, low_rad_s: float, high_rad_s: float
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C, D)`` of the analog Butterworth band-pass of ``order`` between the band edges
    (rad/s, -3 dB there), of order ``2 order``: the low-pass prototype's poles
    ``-exp(j pi m / (2 order))``, ``m = 1 - order, 3 - order, ..., order - 1``, mapped by
    ``s -> (s^2 + w0^2) / (s B)`` (``w0^2`` the edges' product, ``B`` their difference), with
    ``order`` zeros at the origin and the gain ``B^order``; the controllable canonical form of its
    polynomials (what scipy's ``butter`` and ``zpk2ss`` give, without importing scipy.signal).

    Parameters
    ----------
    order : int
        The order of the low-pass prototype, at least 1 (the band-pass has ``2 order`` states).
    low_rad_s : float
        Lower band edge (-3 dB), rad/s.
    high_rad_s : float
        Upper band edge (-3 dB), rad/s, above ``low_rad_s``.

    Returns
    -------
    tuple of numpy.ndarray
        ``(A, B, C, D)`` of shapes ``(2 order, 2 order)``, ``(2 order, 1)``, ``(1, 2 order)`` and
        ``(1, 1)``; time in s, unit gain (dimensionless) at the centre frequency ``w0``.
    """
    m = np.arange(1 - order, order, 2)
    prototype = -np.exp(1j * np.pi * m / (2 * order))
    centre_squared, width = low_rad_s * high_rad_s, high_rad_s - low_rad_s
    half = prototype * width / 2
    root = np.sqrt(half**2 - centre_squared)
    poles = np.concatenate([half + root, half - root])
    denominator = np.real(np.poly(poles))  # monic, degree 2 order
    numerator = np.zeros(2 * order + 1)
    numerator[order] = width**order  # B^order s^order
    n = 2 * order
    A = np.zeros((n, n))
    A[0, :] = -denominator[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    C = (numerator[1:] - numerator[0] * denominator[1:])[np.newaxis, :]
    D = np.array([[numerator[0]]])
    return A, B, C, D


@dataclass(frozen=True)
class BandLimitedNoise:
    """Seeded white noise through an analog Butterworth band-pass, exact at any time in [0, duration].

    ``duration`` and ``noise_interval`` (the hold of the noise samples) in s, ``band_hz`` in Hz.

    ``amplitude`` multiplies the filter output (unit-variance noise samples); use
    :meth:`scaled` to change it. Calling the noise at times ``t`` (s, an array or a number) gives
    ``d(t)`` in N: zero before 0, a :class:`~railcar.errors.DisturbanceError` beyond ``duration``.

    Parameters
    ----------
    duration : float
        The length of the realisation, s (positive).
    band_hz : tuple of (float, float), optional
        The band-pass edges (-3 dB), Hz, with ``0 < low < high`` and ``high`` below a quarter of
        the noise rate ``1 / noise_interval``. Default :data:`DEFAULT_BAND_HZ` (0.5 to 10 Hz,
        the paper's).
    order : int, optional
        The order of the Butterworth low-pass prototype, at least 1 (the band-pass is of order
        ``2 order``). Default :data:`DEFAULT_ORDER` (2).
    seed : int, optional
        The seed of the noise samples (numpy's ``default_rng``), at least 0. Default 0.
    noise_interval : float, optional
        How long each noise sample is held, s (positive). Default :data:`DEFAULT_NOISE_INTERVAL`
        (1 ms).
    amplitude : float, optional
        The factor on the filter output, N per unit-variance noise sample (finite, may be
        negative). Default 1.

    Raises
    ------
    railcar.errors.DisturbanceError
        A duration or noise interval that is not positive, an invalid band or one too close to
        the noise rate, an order below 1, a negative seed, a non-finite amplitude, or a
        realisation too long to fit in memory.
    """

    duration: float
    band_hz: tuple[float, float] = DEFAULT_BAND_HZ
    order: int = DEFAULT_ORDER
    seed: int = 0
    noise_interval: float = DEFAULT_NOISE_INTERVAL
    amplitude: float = 1.0
    _filter: tuple = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        duration = as_positive("duration", self.duration, "s", DisturbanceError)
        noise_interval = as_positive("noise interval", self.noise_interval, "s", DisturbanceError)
        low, high = check_band(self.band_hz)
        if high >= 0.25 / noise_interval:
            raise DisturbanceError(f"upper band edge {high} Hz is too close to the noise rate "
                                   f"{1 / noise_interval:g} Hz (keep it below a quarter)")
        order = as_integer("filter order", self.order, minimum=1, error=DisturbanceError)
        seed = as_integer("seed", self.seed, minimum=0, error=DisturbanceError)
        amplitude = as_finite("amplitude", self.amplitude, "", DisturbanceError)
        _set_checked(self, duration=duration, noise_interval=noise_interval, band_hz=(low, high), order=order,
                     seed=seed, amplitude=amplitude)
        A, B, C, D = butterworth_bandpass(order, 2 * np.pi * low, 2 * np.pi * high)
        A, B, C, _ = balance_state_space(A, B, C)
        # the noise samples and the filter state after each: 1 + 2 order floats per sample
        count = check_samples_fit(np.ceil(duration / noise_interval) + 1, np.dtype(float).itemsize * (1 + 2 * order),
                                  f"band-limited noise of {duration:g} s at a noise interval of {noise_interval:g} s",
                                  DisturbanceError, ": shorten the duration or lengthen the noise interval")
        with out_of_memory_as(DisturbanceError, f"band-limited noise of {count} samples ({duration:g} s at a noise "
                              f"interval of {noise_interval:g} s) does not fit in memory"):
            samples = np.random.default_rng(self.seed).standard_normal(count)
            states = np.zeros((count + 1, A.shape[0]))
        phi, gamma = _zoh(A, B, self.noise_interval)
        for k in range(count):
            states[k + 1] = phi @ states[k] + gamma[:, 0] * samples[k]
        object.__setattr__(self, "_filter", (A, B, C, float(D[0, 0]), samples, states))

    def scaled(self, factor: float) -> BandLimitedNoise:
        """The same realisation with its amplitude multiplied by ``factor``.

        Parameters
        ----------
        factor : float
            The factor on ``amplitude``, dimensionless.

        Returns
        -------
        BandLimitedNoise
            The noise of the same duration, band, order, seed and noise interval, amplitude
            ``amplitude * factor``.

        Raises
        ------
        railcar.errors.DisturbanceError
            A ``factor`` that is not a finite real number (a string, a bool, ``None``, NaN), or a
            product ``amplitude * factor`` that is not finite.
        """
        factor = as_finite("scale factor", factor, "", DisturbanceError)
        return BandLimitedNoise(self.duration, self.band_hz, self.order, self.seed, self.noise_interval,
                                self.amplitude * factor)

    def __call__(self, time: np.ndarray) -> np.ndarray:
        """``d(t)``: the filter output at arbitrary times (zero before 0; beyond ``duration`` an error)."""
        A, B, C, D, samples, states = self._filter
        t = np.atleast_1d(_times(time))
        if t.size and t.max() > self.duration * (1 + 1e-12) + 1e-12:
            raise DisturbanceError(f"the noise is defined up to {self.duration} s, asked for {t.max():g} s")
        values = np.zeros(t.shape)
        active = t >= 0
        index = np.minimum(np.floor(t[active] / self.noise_interval).astype(int), len(samples) - 1)
        # floor(t / h) h may exceed t by a rounding error: such an offset is zero.
        offset = np.maximum(t[active] - index * self.noise_interval, 0.0)
        result = np.empty(index.shape)
        # One exponential per distinct offset: delayed copies on an even grid share a few.
        keys = np.round(offset / self.noise_interval * 2**40)
        for key in np.unique(keys):
            chosen = keys == key
            phi, gamma = _zoh(A, B, float(offset[chosen][0]))
            x = states[index[chosen]] @ phi.T + np.outer(samples[index[chosen]], gamma[:, 0])
            result[chosen] = x @ C[0] + D * samples[index[chosen]]
        values[active] = result
        out = self.amplitude * values
        return out if np.ndim(time) else out[0]


def _zoh(A: np.ndarray, B: np.ndarray, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """State map over ``delta`` seconds with the input held: :func:`railcar.lti.discretize`,
    and the identity at ``delta = 0`` (a time exactly on the noise grid)."""
    if delta == 0.0:
        return np.eye(A.shape[0]), np.zeros_like(B)
    step = discretize(A, B, delta, "zoh")
    return step.Phi, step.Gamma_0


@dataclass(frozen=True)
class StepDisturbance:
    """``amplitude`` N from ``start`` s on.

    Calling it at times ``t`` (s) gives ``amplitude`` where ``t >= start``, zero elsewhere, N.

    Parameters
    ----------
    amplitude : float
        The step's height, N (finite).
    start : float, optional
        When the step begins, s (non-negative). Default 0.

    Raises
    ------
    railcar.errors.DisturbanceError
        A non-finite amplitude or a negative start.
    """

    amplitude: float
    start: float = 0.0

    def __post_init__(self) -> None:
        _set_checked(self, amplitude=as_finite("amplitude", self.amplitude, "N", DisturbanceError),
                     start=as_non_negative("start", self.start, "s", DisturbanceError))

    def __call__(self, time: np.ndarray) -> np.ndarray:
        t = _times(time)
        return np.where(t >= self.start, self.amplitude, 0.0) * (t >= 0)


@dataclass(frozen=True)
class SineSweep:
    """A linear sine sweep from ``f0`` to ``f1`` Hz over ``duration`` s (zero outside), amplitude in N.

    Calling it at times ``t`` (s) gives ``amplitude sin(2 pi (f0 t + (f1 - f0) t^2 / (2 duration)))``
    for ``0 <= t <= duration``, zero elsewhere, N.

    Parameters
    ----------
    amplitude : float
        The sine's amplitude, N (finite).
    f0 : float
        The frequency at ``t = 0``, Hz (non-negative).
    f1 : float
        The frequency at ``t = duration``, Hz (non-negative).
    duration : float
        The sweep's length, s (positive).

    Raises
    ------
    railcar.errors.DisturbanceError
        A non-finite amplitude, a negative frequency or a duration that is not positive.
    """

    amplitude: float
    f0: float
    f1: float
    duration: float

    def __post_init__(self) -> None:
        _set_checked(self, amplitude=as_finite("amplitude", self.amplitude, "N", DisturbanceError),
                     f0=as_non_negative("start frequency", self.f0, "Hz", DisturbanceError),
                     f1=as_non_negative("end frequency", self.f1, "Hz", DisturbanceError),
                     duration=as_positive("duration", self.duration, "s", DisturbanceError))

    def __call__(self, time: np.ndarray) -> np.ndarray:
        t = _times(time)
        inside = (t >= 0) & (t <= self.duration)
        phase = 2 * np.pi * (self.f0 * t + 0.5 * (self.f1 - self.f0) / self.duration * t**2)
        return np.where(inside, self.amplitude * np.sin(phase), 0.0)


@dataclass(frozen=True)
class GustPulse:
    """A lateral "1 - cos" pulse of ``length`` s starting at ``start`` s, peak ``amplitude`` N.

    Calling it at times ``t`` (s) gives ``amplitude (1 - cos(2 pi (t - start) / length)) / 2`` for
    ``start <= t <= start + length``, zero elsewhere, N.

    Parameters
    ----------
    amplitude : float
        The pulse's peak, N (finite).
    length : float
        The pulse's duration, s (positive).
    start : float, optional
        When the pulse begins, s (non-negative). Default 0.

    Raises
    ------
    railcar.errors.DisturbanceError
        A non-finite amplitude, a length that is not positive or a negative start.
    """

    amplitude: float
    length: float
    start: float = 0.0

    def __post_init__(self) -> None:
        _set_checked(self, amplitude=as_finite("amplitude", self.amplitude, "N", DisturbanceError),
                     length=as_positive("length", self.length, "s", DisturbanceError),
                     start=as_non_negative("start", self.start, "s", DisturbanceError))

    def __call__(self, time: np.ndarray) -> np.ndarray:
        t = _times(time) - self.start
        inside = (t >= 0) & (t <= self.length)
        return np.where(inside, 0.5 * self.amplitude * (1 - np.cos(2 * np.pi * t / self.length)), 0.0)


def wheelset_signals(disturbance: Disturbance, time: np.ndarray, delays: Mapping[str, float]
                     ) -> np.ndarray:
    """Columns ``d(t - tau_j)`` at the times ``time`` (s) for the wheelsets in ``delays`` (s, in their
    order, :func:`railcar.dynamics.wheelset_delays`).

    Parameters
    ----------
    disturbance : callable
        The force on the front wheelset, ``d(t)`` in N for times in s
        (:class:`~railcar.excitation.forces.Disturbance`).
    time : numpy.ndarray of shape (N,)
        The times, s (no NaN).
    delays : mapping of str to float
        Wheelset name to its delay ``tau_j`` behind the front wheelset, s (non-negative), in the
        order of the columns; not empty.

    Returns
    -------
    numpy.ndarray of shape (N, len(delays))
        Column j is ``d(time - tau_j)``, N (``(N, 4)`` for the car's four wheelsets).

    Raises
    ------
    railcar.errors.DisturbanceError
        A ``disturbance`` that cannot be called, ``delays`` that is not a non-empty mapping or
        holds a negative or non-finite delay, or times that are not numbers or hold a NaN.
    """
    as_callable("disturbance", disturbance, DisturbanceError, "a function of time (s)")
    if not isinstance(delays, Mapping) or not delays:
        raise DisturbanceError(f"delays must map wheelsets to their delays (s), got {shown(delays)}")
    lags = [as_non_negative(f"delay of wheelset {key}", value, "s", DisturbanceError) for key, value in delays.items()]
    time = _times(time)
    return np.column_stack([disturbance(time - delay) for delay in lags])
