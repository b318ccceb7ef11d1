"""Any controller as it runs on a real vehicle: sampled, delayed, saturated, with noisy sensors.

A continuous design assumes an ideal actuator, a controller computed in no time and noise-free
sensors. :class:`DigitalImplementation` holds what a real one has (defaults and their reasons in
``docs/hardware.md``): a sample rate, a computation delay of whole samples (default one: the force
computed from the sample taken at ``k`` is applied at ``k + 1``), the discretisation of the
controller (zero-order hold, Tustin with optional prewarping, or matched poles and zeros), a force
limit and seeded sensor noise per measured output (white at the sample rate, or band-limited by a
first-order filter). The actuator's own dynamics are part of the plant
(:class:`~railcar.dynamics.actuator.Actuator`). Three limits of the hardware are options, all off by
default: a force rate limit (the commanded force may change by at most ``rate * h`` per sample,
:class:`DigitalController`), the sensors' quantisation (each reading ``q * round(y / q)``, after the
noise, :func:`quantise_readings`) and the actuator's stroke (not modelled as an end stop: the runs
through the hardware report how far the stroke goes beyond it, :mod:`railcar.evaluation.hardware`).

* :func:`sampled_loop` is the exact discrete closed loop: the plant sampled exactly with its input
  held (as a DAC does), the discrete controller, the delay states and the noise filter. Its
  spectral radius ``rho`` gives the slowest mode's decay rate ``-ln(rho) / h``; the loop is
  ``stable`` when that rate is at least
  :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S` (``SampledLoop.verdict``), ``too slow``
  when it decays more slowly, ``unstable`` when it does not decay. Its stationary covariance (a
  discrete Lyapunov equation) gives the rms force that the sensor noise alone causes, and
  ``SampledLoop.loop_response`` its return ratio at the actuators on the unit circle (the margins
  of the loop as built, :mod:`railcar.lti.margins`).
* :func:`minimum_sample_rate` is the lowest rate from which the sampled loop is stable (optionally:
  decays at a given rate) on every rate scanned above it.
* :func:`simulate_digital_loop` runs the same loop sample by sample with the disturbance, the force
  limit and, when they are given, the force rate limit and the quantisation (the nonlinearities the
  exact loop above leaves out), and stops when the loop leaves the linear model.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg

from ..errors import DigitalImplementationError
from ..lti import Plant, SimulationResult, StateSpaceRealization, balance_state_space, discretize
from ..lti.simulation import check_samples_fit, time_grid, time_grid_samples
from ..units import as_array, as_callable, as_integer, as_non_negative, as_positive, shown
from .base import MIN_DECAY_RATE_PER_S, Controller, check_controller, check_plant_fits

__all__ = [
    "DEFAULT_DELAY_SAMPLES",
    "DEFAULT_FORCE_LIMIT_N",
    "DEFAULT_SAMPLE_RATE_HZ",
    "DEFAULT_SENSOR_NOISE_RMS",
    "DISCRETISATIONS",
    "SAMPLED_VERDICTS",
    "STABLE",
    "TOO_SLOW",
    "UNSTABLE",
    "DigitalController",
    "DigitalImplementation",
    "SampledLoop",
    "discretise_controller",
    "minimum_sample_rate",
    "quantise_readings",
    "sampled_loop",
    "sensor_noise_levels",
    "sensor_noise_samples",
    "sensor_resolutions",
    "simulate_digital_loop",
]

#: Discretisations of a controller.
DISCRETISATIONS = ("zoh", "tustin", "matched")
#: Defaults of a real implementation (docs/hardware.md gives the reasons).
DEFAULT_SAMPLE_RATE_HZ = 1000.0
DEFAULT_DELAY_SAMPLES = 1
DEFAULT_FORCE_LIMIT_N = 10.0e3
#: Sensor noise rms by the unit of the measured signal (displacement, angle, velocity, rate).
DEFAULT_SENSOR_NOISE_RMS = {"m": 1.0e-6, "rad": 1.0e-5, "m/s": 1.0e-4, "rad/s": 1.0e-4}
#: The digital simulation stops when a wheelset is this far off the track centre (m): ten times
#: the flange clearance, far outside the linear model; other plants use the growth factor.
WHEELSET_DIVERGENCE_M = 0.1
DIVERGENCE_GROWTH = 1.0e4
#: What a sampled loop is (:meth:`SampledLoop.verdict`): its slowest mode decays at the required rate or
#: faster, decays more slowly, or does not decay.
STABLE, TOO_SLOW, UNSTABLE = "stable", "too slow", "unstable"
SAMPLED_VERDICTS = (STABLE, TOO_SLOW, UNSTABLE)
#: Coefficients of a channel below this fraction of the controller's largest are taken as zero when
#: deciding whether the controller is decentralised (matched discretisation works channel by channel).
DECENTRALISED_RTOL = 1.0e-12


@dataclass(frozen=True)
class DigitalImplementation:
    """How a controller runs: sampled, delayed, discretised, force-limited, with noisy sensors.

    Sample rate (Hz), computation delay (samples), discretisation (``zoh``, ``tustin``,
    ``matched``; ``prewarp_hz`` for Tustin), force limit (N, ``None``: none), sensor noise rms per
    measured output (in its unit; a scalar applies to all; ``None``: the defaults of
    :data:`DEFAULT_SENSOR_NOISE_RMS` times ``sensor_noise_scale``; 0: no noise), its band (Hz, a
    first-order low-pass; ``None``: white at the sample rate) and the noise seed. The defaults and
    their reasons are in ``docs/hardware.md``.

    The options of the hardware as built, each ``None`` (off) by default:

    * ``force_rate_limit_n_per_s``: how fast (N/s) the commanded force of each actuator may change:
      at most ``rate * h`` per sample (:class:`DigitalController`);
    * ``sensor_quantisation``: the resolution of each reading (:func:`sensor_resolutions`), as the
      noise is given: a mapping from the signal's unit (``m``, ``rad``, ``m/s``, ``rad/s``) to its
      resolution (kinds left out are read exactly), one resolution per measured output, or one number,
      the displacement resolution (m), the angles' and velocities' scaled with it as the default noise
      levels are (10 urad, 0.1 mm/s and 0.1 mrad/s per um, as the ``--noise`` option scales the noise);
    * ``stroke_limit_m``: the actuator's stroke (m), the relative lateral displacement it spans
      between the wheelset and its bogie frame; no end stop is modelled: the runs through the hardware
      report the largest stroke and the share of samples beyond this
      (:func:`railcar.evaluation.hardware.actuator_strokes`).

    Parameters
    ----------
    sample_rate_hz : float, optional
        The controller's sample rate, Hz; default 1000 Hz.
    delay_samples : int, optional
        The computation delay, whole samples (0 or more): the force computed from the sample taken at
        ``k`` is applied at ``k + delay_samples``; default 1.
    discretisation : str, optional
        How the continuous controller is discretised, one of :data:`DISCRETISATIONS`: ``"zoh"`` (the
        default), ``"tustin"`` or ``"matched"`` (poles and zeros, for a decentralised controller only).
    prewarp_hz : float or None, optional
        For Tustin, the frequency (Hz, below the Nyquist frequency) at which the discrete controller's
        response matches the continuous one; ``None`` (the default): no prewarping.
    force_limit_n : float or None, optional
        The largest force of each actuator, N; default 10 kN; ``None``: no limit.
    sensor_noise_rms : float or sequence of float or None, optional
        The rms of the noise of each measured output, in its SI unit (m, rad, m/s, rad/s); one number
        applies to all, a sequence has one per measured output; 0 is no noise. ``None`` (the default):
        :data:`DEFAULT_SENSOR_NOISE_RMS` by each signal's unit, times ``sensor_noise_scale``.
    sensor_noise_band_hz : float or None, optional
        The corner of the first-order low-pass the noise goes through, Hz (its stationary rms kept);
        ``None`` (the default): white at the sample rate.
    sensor_noise_scale : float, optional
        The factor on the default noise levels (used when ``sensor_noise_rms`` is ``None``),
        dimensionless, 0 or more; default 1.
    seed : int, optional
        The seed of the sensor noise (0 or more); default 0.
    force_rate_limit_n_per_s : float or None, optional
        The largest rate of change of each commanded force, N/s; ``None`` (the default): no rate limit.
    sensor_quantisation : float or sequence of float or mapping of str to float or None, optional
        The readings' resolution, as described above: one number (the displacement resolution, m), one
        per measured output (each in its unit), or by unit; ``None`` (the default): read exactly.
    stroke_limit_m : float or None, optional
        The actuator's stroke, m (reported against, not enforced); ``None`` (the default): none.

    Raises
    ------
    DigitalImplementationError
        When a rate, limit, band, scale or resolution is not a finite positive (non-negative for the
        noise and its scale) number, ``delay_samples`` or ``seed`` not an integer of at least 0,
        ``discretisation`` unknown, ``prewarp_hz`` not below the Nyquist frequency, or
        ``sensor_quantisation`` an empty sequence or a mapping with an unknown unit.
    """

    sample_rate_hz: float = DEFAULT_SAMPLE_RATE_HZ
    delay_samples: int = DEFAULT_DELAY_SAMPLES
    discretisation: str = "zoh"
    prewarp_hz: float | None = None
    force_limit_n: float | None = DEFAULT_FORCE_LIMIT_N
    sensor_noise_rms: float | Sequence[float] | None = None
    sensor_noise_band_hz: float | None = None
    sensor_noise_scale: float = 1.0
    seed: int = 0
    force_rate_limit_n_per_s: float | None = None
    sensor_quantisation: float | Sequence[float] | Mapping[str, float] | None = None
    stroke_limit_m: float | None = None

    def __post_init__(self) -> None:
        error = DigitalImplementationError
        checked: dict[str, Any] = {
            "sample_rate_hz": as_positive("sample rate", self.sample_rate_hz, "Hz", error),
            "delay_samples": as_integer("computation delay", self.delay_samples, minimum=0, error=error),
            "seed": as_integer("seed", self.seed, minimum=0, error=error),
            "sensor_noise_scale": as_non_negative("sensor noise scale", self.sensor_noise_scale, "", error)}
        if self.discretisation not in DISCRETISATIONS:
            raise error(f"unknown discretisation {self.discretisation!r}; use one of {', '.join(DISCRETISATIONS)}")
        for name, unit in (("prewarp_hz", "Hz"), ("force_limit_n", "N"), ("sensor_noise_band_hz", "Hz")):
            if getattr(self, name) is not None:
                checked[name] = as_positive(name.rsplit("_", 1)[0].replace("_", " "), getattr(self, name), unit, error)
        if self.force_rate_limit_n_per_s is not None:
            checked["force_rate_limit_n_per_s"] = as_positive("force rate limit", self.force_rate_limit_n_per_s,
                                                              "N/s", error)
        if self.stroke_limit_m is not None:
            checked["stroke_limit_m"] = as_positive("actuator stroke limit", self.stroke_limit_m, "m", error)
        if self.sensor_quantisation is not None:
            checked["sensor_quantisation"] = _checked_quantisation(self.sensor_quantisation)
        if checked.get("prewarp_hz") is not None and checked["prewarp_hz"] >= checked["sample_rate_hz"] / 2:
            raise error(f"prewarp frequency {checked['prewarp_hz']:g} Hz must be below the Nyquist frequency")
        noise = self.sensor_noise_rms
        if isinstance(noise, Sequence) and not isinstance(noise, str):
            checked["sensor_noise_rms"] = tuple(as_non_negative("sensor noise rms", v, "", error) for v in noise)
        elif noise is not None:
            checked["sensor_noise_rms"] = as_non_negative("sensor noise rms", noise, "", error)
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @property
    def sample_time(self) -> float:
        """Sample period, s."""
        return 1.0 / self.sample_rate_hz

    @property
    def input_delay_s(self) -> float:
        """The delay a continuous design sees between a measurement and its force, s: the computation
        delay (``delay_samples``) plus half a sample, the zero-order hold's average delay."""
        return (self.delay_samples + 0.5) * self.sample_time

    def with_rate(self, sample_rate_hz: float) -> DigitalImplementation:
        """The same implementation at another sample rate (Hz), the delay kept in samples.

        Parameters
        ----------
        sample_rate_hz : float
            The new sample rate, Hz.

        Returns
        -------
        DigitalImplementation
            A copy with ``sample_rate_hz`` replaced and every other setting (the delay in samples,
            the noise, the limits) kept.

        Raises
        ------
        DigitalImplementationError
            When ``sample_rate_hz`` is not a finite positive number, or puts ``prewarp_hz`` at or above
            the Nyquist frequency.
        """
        return dataclasses.replace(self, sample_rate_hz=sample_rate_hz)

    def to_dict(self) -> dict[str, Any]:
        noise = self.sensor_noise_rms
        return {"sample_rate_hz": self.sample_rate_hz, "sample_time_s": self.sample_time,
                "delay_samples": self.delay_samples, "discretisation": self.discretisation,
                "prewarp_hz": self.prewarp_hz, "force_limit_n": self.force_limit_n,
                "sensor_noise_rms_si": list(noise) if isinstance(noise, tuple) else noise,
                "sensor_noise_band_hz": self.sensor_noise_band_hz, "sensor_noise_scale": self.sensor_noise_scale,
                "seed": self.seed, "force_rate_limit_n_per_s": self.force_rate_limit_n_per_s,
                "sensor_quantisation_si": _quantisation_data(self.sensor_quantisation),
                "stroke_limit_m": self.stroke_limit_m}


def _checked_quantisation(quantisation: object) -> float | tuple[float, ...] | tuple[tuple[str, float], ...]:
    """``sensor_quantisation`` validated: a positive number, a tuple of positive numbers (one per measured
    output), or a mapping from the units of :data:`DEFAULT_SENSOR_NOISE_RMS` to positive resolutions
    (kept as ``(unit, resolution)`` pairs in that order, so that the implementation stays hashable)."""
    error = DigitalImplementationError
    if isinstance(quantisation, Mapping):
        unknown = [key for key in quantisation if key not in DEFAULT_SENSOR_NOISE_RMS]
        if unknown:
            raise error(f"sensor quantisation for unknown signal kind {unknown[0]!r}: give it by unit "
                        f"({', '.join(DEFAULT_SENSOR_NOISE_RMS)})")
        return tuple((unit, as_positive(f"sensor quantisation of the {unit} signals", quantisation[unit], unit, error))
                     for unit in DEFAULT_SENSOR_NOISE_RMS if unit in quantisation)
    if isinstance(quantisation, Sequence) and not isinstance(quantisation, str):
        if not quantisation:
            raise error("sensor quantisation: give at least one resolution (None: no quantisation)")
        return tuple(as_positive("sensor quantisation", value, "", error) for value in quantisation)
    return as_positive("sensor quantisation", quantisation, "m", error)


def _quantisation_data(quantisation: float | tuple | None) -> float | list[float] | dict[str, float] | None:
    """``sensor_quantisation`` as JSON: a number, a list per measured output, or a dict by unit."""
    if isinstance(quantisation, tuple):
        if quantisation and isinstance(quantisation[0], tuple):
            return dict(quantisation)
        return list(quantisation)
    return quantisation


def sensor_noise_levels(plant: Plant, implementation: DigitalImplementation) -> np.ndarray:
    """Noise rms of each measured output, in its unit."""
    p = len(plant.output_names)
    noise = implementation.sensor_noise_rms
    if noise is None:
        from ..dynamics import SIGNAL_UNITS

        return implementation.sensor_noise_scale * np.array(
            [DEFAULT_SENSOR_NOISE_RMS[SIGNAL_UNITS.get(name, "m")] for name in plant.output_names])
    levels = np.broadcast_to(np.asarray(noise, dtype=float), (p,)) if np.ndim(noise) == 0 else np.asarray(noise)
    if levels.shape != (p,):
        raise DigitalImplementationError(f"{len(levels)} sensor noise levels for {p} measured outputs")
    return np.array(levels, dtype=float)


def sensor_resolutions(plant: Plant, implementation: DigitalImplementation) -> np.ndarray:
    """The quantisation step of each measured output, in its unit (0: read exactly), from the
    implementation's ``sensor_quantisation`` (see :class:`DigitalImplementation`): all 0 when it is
    ``None``; by the unit of each signal for a mapping; one number scaled by kind as the default noise
    levels are (``q * DEFAULT_SENSOR_NOISE_RMS[unit] / DEFAULT_SENSOR_NOISE_RMS["m"]``)."""
    from ..dynamics import SIGNAL_UNITS

    p = len(plant.output_names)
    quantisation = implementation.sensor_quantisation
    units = [SIGNAL_UNITS.get(name, "m") for name in plant.output_names]
    if quantisation is None:
        return np.zeros(p)
    if isinstance(quantisation, tuple) and quantisation and isinstance(quantisation[0], tuple):
        by_unit = dict(quantisation)
        return np.array([by_unit.get(unit, 0.0) for unit in units], dtype=float)
    if isinstance(quantisation, tuple):
        if len(quantisation) != p:
            raise DigitalImplementationError(f"{len(quantisation)} sensor quantisation steps for {p} measured outputs")
        return np.array(quantisation, dtype=float)
    return np.array([quantisation * DEFAULT_SENSOR_NOISE_RMS[unit] / DEFAULT_SENSOR_NOISE_RMS["m"] for unit in units])


def quantise_readings(readings: np.ndarray, resolutions: np.ndarray) -> np.ndarray:
    """Each reading as the converter gives it, ``q * round(y / q)`` (to the nearest step, ties to
    even), where its step ``q`` is positive; unchanged where it is 0."""
    readings = np.asarray(readings, dtype=float)
    steps = np.asarray(resolutions, dtype=float)
    quantised = steps > 0.0
    if not np.any(quantised):
        return readings
    safe = np.where(quantised, steps, 1.0)
    return np.where(quantised, safe * np.round(readings / safe), readings)


# --------------------------------------------------------------------------- discretisation
def sensor_noise_samples(plant: Plant, implementation: DigitalImplementation, count: int) -> np.ndarray:
    """The seeded sensor noise at ``count`` samples (``count x outputs``): white at the sample rate, or
    through a first-order low-pass of the implementation's band (its stationary rms the same)."""
    sigma = sensor_noise_levels(plant, implementation)
    white = np.random.default_rng(implementation.seed).standard_normal((count, sigma.size))
    if implementation.sensor_noise_band_hz is None:
        return white * sigma
    a = np.exp(-2.0 * np.pi * implementation.sensor_noise_band_hz * implementation.sample_time)
    noise = np.empty_like(white)
    state = np.zeros(sigma.size)
    for k in range(count):
        noise[k] = state
        state = a * state + np.sqrt(1.0 - a * a) * sigma * white[k]
    return noise


def _decentralised(realization: StateSpaceRealization) -> bool:
    """True when every off-diagonal channel vanishes (at three frequencies, relative to the largest)."""
    if realization.n_inputs != realization.n_outputs:
        return False
    for w in (0.1, 10.0, 1000.0):
        response = np.abs(realization.frequency_response(1j * w))
        off = response - np.diag(np.diag(response))
        if np.max(off) > DECENTRALISED_RTOL * max(np.max(response), 1e-300):
            return False
    return True


def _matched_siso(A: np.ndarray, b: np.ndarray, c: np.ndarray, d: float, h: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Matched poles and zeros of one channel: z = exp(s h) for every pole and finite zero, zeros
    at infinity to z = -1 except one, and the gain matched at DC (or, when the response vanishes or is
    infinite there, at a thousandth of the Nyquist frequency)."""
    import scipy.signal
    import slycot

    if A.shape[0]:  # the channel's own minimal realisation: no cancelled pole-zero pairs to map apart
        A, B_min, C_min, order = slycot.tb01pd(A.shape[0], 1, 1, A.copy(), b[:, None].copy(), c[None, :].copy(),
                                               job="M", equil="S", tol=1e-10)[:4]
        A, b, c = A[:order, :order], B_min[:order, 0], C_min[0, :order]
    num, den = scipy.signal.ss2tf(A, b[:, None], c[None, :], np.array([[d]]))
    zeros, poles, gain = scipy.signal.tf2zpk(num[0], den)
    zeros_d, poles_d = np.exp(zeros * h), np.exp(poles * h)
    missing = len(poles) - len(zeros)
    zeros_d = np.concatenate([zeros_d, -np.ones(max(missing - 1, 0))])
    # The gain is matched at DC, or where neither response vanishes (a zero or pole at s = 0).
    nyquist = np.pi / h
    for w in (0.0, 1e-3 * nyquist, 1e-2 * nyquist, 1e-1 * nyquist):
        s, z = 1j * w, np.exp(1j * w * h)
        if np.min(np.abs(s - poles), initial=np.inf) > 0 and np.min(np.abs(z - poles_d), initial=np.inf) > 0:
            continuous = gain * np.prod(s - zeros) / np.prod(s - poles)
            discrete = np.prod(z - zeros_d) / np.prod(z - poles_d)
            if abs(continuous) > 0 and abs(discrete) > 0:
                break
    k = continuous / discrete
    Ad, Bd, Cd, Dd = scipy.signal.zpk2ss(zeros_d, poles_d, float(np.real(k)))
    return Ad, Bd, Cd, Dd


def discretise_controller(realization: StateSpaceRealization, implementation: DigitalImplementation
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(Ad, Bd, Cd, Dd)`` of a continuous controller at the implementation's rate and method.

    ``zoh`` and Tustin come from scipy ``cont2discrete``; Tustin with ``prewarp_hz`` matches the
    frequency response at that frequency (the bilinear map with the period ``2 tan(w h / 2) / w``).
    ``matched`` maps each channel's poles and zeros by ``z = exp(s h)``; it needs a decentralised
    controller (one channel per sensor-actuator pair) and raises otherwise.
    """
    import scipy.signal  # here, not at import: a sweep's workers start without it

    h = implementation.sample_time
    system = (realization.A, realization.B, realization.C, realization.D)
    if realization.order == 0:
        return np.zeros((0, 0)), np.zeros((0, realization.n_inputs)), np.zeros((realization.n_outputs, 0)), \
            realization.D.copy()
    if implementation.discretisation == "zoh":
        return scipy.signal.cont2discrete(system, h, method="zoh")[:4]
    if implementation.discretisation == "tustin":
        period = h
        if implementation.prewarp_hz is not None:
            w = 2 * np.pi * implementation.prewarp_hz
            period = 2.0 * np.tan(w * h / 2.0) / w
        return scipy.signal.cont2discrete(system, period, method="bilinear")[:4]
    if not _decentralised(realization):
        raise DigitalImplementationError("matched poles and zeros work channel by channel, and this controller "
                                         "couples its channels: use zoh or tustin")
    blocks = [_matched_siso(realization.A, realization.B[:, i], realization.C[i], realization.D[i, i], h)
              for i in range(realization.n_outputs)]
    Ad = scipy.linalg.block_diag(*[b[0] for b in blocks])
    Bd = scipy.linalg.block_diag(*[b[1] for b in blocks])
    Cd = scipy.linalg.block_diag(*[b[2] for b in blocks])
    Dd = np.diag([float(b[3][0, 0]) for b in blocks])
    return Ad, Bd, Cd, Dd


class DigitalController:
    """A controller as the vehicle's computer runs it, one sample at a time: discretised as the
    implementation says, its command limited to the force limit and delayed by the implementation's
    samples (zero before the first arrives).

    ``anti_windup`` (states x commands, or ``None``) is the controller's answer to the limit: in
    continuous time its state moves by ``B_aw (limited - command)`` besides ``B y`` (for an
    observer-based controller, ``B_aw`` is its model's input matrix, so that the observer is driven
    by the force that is applied, not the one asked for, and an unstable controller cannot wind up
    while the command is held at the limit). Below the limit it changes nothing. In a sample where
    the channels ``S`` are held (``limited != command``) the controller is, until the next sample,
    ``x' = (A - B_aw,S C_S) x + (B - B_aw,S D_S) y + B_aw,S limited_S``, with ``y`` and ``limited``
    held: with ``zoh`` its step is that system's exact discretisation (:attr:`steps`, one per set of
    held channels; for the observer-based controller with every channel held, the estimator
    ``exp((A - L C) h)`` driven by the applied force). Holding the correction ``B_aw (limited -
    command)`` of the sample's start over the period instead (as ``tustin`` and ``matched`` do, whose
    states are not the continuous controller's) is forward Euler on the loop ``B_aw C_S``: when that
    loop is fast against the sample rate (an observer whose model has the input delay's Pade and a
    roll-off weight, poles of 2000 and 6000 1/s, at 1 kHz) the held controller grows without bound
    (by 5 a sample for LQG designed for the track) while the continuous one decays.

    With the implementation's ``force_rate_limit_n_per_s`` the limited command moves from the one
    before it by at most ``rate * h`` a sample (the first from zero, the force before the loop
    starts). It acts after the force limit, so that the slew is that between forces the actuator can
    give (limited the other way round, a command held beyond the limit would wind the rate limiter up
    and leave the limit late), and before the delay line, which only shifts the sequence in time: the
    applied forces are the same as had it acted after it, and the command entering the line is the
    one that will be applied, so the anti-windup sees it at once (``limited`` is then the command
    after both limits)."""

    def __init__(self, realization: StateSpaceRealization, implementation: DigitalImplementation,
                 anti_windup: np.ndarray | None = None) -> None:
        self.anti_windup = None
        if anti_windup is not None:
            correction = as_array("anti-windup gain", anti_windup, DigitalImplementationError, ndim=2)
            if correction.shape != (realization.order, realization.n_outputs):
                raise DigitalImplementationError(
                    f"the anti-windup gain must be (controller states, commands) = "
                    f"({realization.order}, {realization.n_outputs}), got {correction.shape}")
            p = realization.n_inputs
            extended = StateSpaceRealization(realization.A, np.hstack([realization.B, correction]), realization.C,
                                             np.hstack([realization.D, np.zeros((realization.n_outputs,
                                                                                 realization.n_outputs))]),
                                             realization.method)
            self.Ad, Bd, self.Cd, Dd = discretise_controller(extended, implementation)
            self.Bd, self.anti_windup, self.Dd = Bd[:, :p], Bd[:, p:], Dd[:, :p]
        else:
            self.Ad, self.Bd, self.Cd, self.Dd = discretise_controller(realization, implementation)
        #: the state's step for each set of held channels (index: the bits of the held channels),
        #: ``x_(k+1) = Ad[S] x_k + Bd[S] y_k + H[S] limited_k`` (class docstring; ``H[0]`` is zero)
        self.steps = self._steps(realization, implementation, anti_windup)
        self.limit = implementation.force_limit_n
        rate = implementation.force_rate_limit_n_per_s
        #: the most the command may change in one sample (N), ``None``: no rate limit
        self.rate_step = None if rate is None else rate * implementation.sample_time
        self.previous = np.zeros(realization.n_outputs)
        self.state = np.zeros(self.Ad.shape[0])
        self.pending = [np.zeros(realization.n_outputs) for _ in range(implementation.delay_samples)]

    def step(self, sensed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """From this sample's measurement: the command before the limits, after them (the force limit,
        then the rate limit), and the command applied now (the limited command of ``delay`` samples
        ago)."""
        command = self.Cd @ self.state + self.Dd @ sensed
        limited = command if self.limit is None else np.clip(command, -self.limit, self.limit)
        if self.rate_step is not None:
            limited = np.clip(limited, self.previous - self.rate_step, self.previous + self.rate_step)
            self.previous = limited
        held = held_channels(command, limited) if self.steps[0].shape[0] > 1 else 0
        if held:
            Ad, Bd, H = (step[held] for step in self.steps)
            self.state = Ad @ self.state + Bd @ sensed + H @ limited
        else:
            self.state = self.Ad @ self.state + self.Bd @ sensed
        self.pending.append(limited)
        return command, limited, self.pending.pop(0)

    def _steps(self, realization: StateSpaceRealization, implementation: DigitalImplementation,
               anti_windup: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:attr:`steps`: without an anti-windup one, the controller's own; with ``zoh``, for each set
        ``S`` of held channels the exact discretisation of the controller with those channels held
        (class docstring); with ``tustin`` or ``matched`` the correction of the sample's start held."""
        n, p, r = self.Ad.shape[0], self.Bd.shape[1], self.Cd.shape[0]
        if self.anti_windup is None:
            return self.Ad[None], self.Bd[None], np.zeros((1, n, r))
        count = 1 << r
        Ad, Bd, H = np.empty((count, n, n)), np.empty((count, n, p)), np.zeros((count, n, r))
        Ad[0], Bd[0] = self.Ad, self.Bd
        for held in range(1, count):
            S = np.array([(held >> i) & 1 for i in range(r)], dtype=float)
            if implementation.discretisation == "zoh":
                B_aw = np.asarray(anti_windup, dtype=float) * S[None, :]
                M = np.zeros((n + p + r, n + p + r))
                M[:n, :n] = realization.A - B_aw @ realization.C
                M[:n, n:n + p] = realization.B - B_aw @ realization.D
                M[:n, n + p:] = B_aw
                E = scipy.linalg.expm(M * implementation.sample_time)
                Ad[held], Bd[held], H[held] = E[:n, :n], E[:n, n:n + p], E[:n, n + p:]
            else:
                correction = self.anti_windup * S[None, :]
                Ad[held] = self.Ad - correction @ self.Cd
                Bd[held] = self.Bd - correction @ self.Dd
                H[held] = correction
        return Ad, Bd, H


def held_channels(command: np.ndarray, limited: np.ndarray) -> int:
    """The channels whose command the limits changed, as the bits of an index of
    :attr:`DigitalController.steps` (0: none)."""
    return sum(1 << i for i in range(command.size) if limited[i] != command[i])


# --------------------------------------------------------------------------- the exact sampled loop
@dataclass(frozen=True)
class SampledLoop:
    """The exact discrete closed loop of a plant and a digital controller.

    State ``X = [x; x_c; z_1 .. z_d; e]``: the plant (with its actuators), the controller, the
    ``d`` delayed commands and the noise filter (when the noise is band-limited). Driven by unit
    white noise samples ``w`` (one per sensor): ``X_(k+1) = M X_k + G w_k``; the commanded force is
    ``u_k = C_u X_k + D_u w_k``. ``Phi``, ``Gamma`` and ``C_measured`` are the plant sampled with
    its input held (``x_(k+1) = Phi x_k + Gamma u_k``, ``y_k = C_measured x_k``).

    Built by :func:`sampled_loop`; its fields are not checked.

    Parameters
    ----------
    implementation : DigitalImplementation
        The implementation the loop is sampled with (rate, delay, noise).
    Ad : numpy.ndarray of shape (n_c, n_c)
        The discretised controller's state matrix, dimensionless (one sample step).
    Bd : numpy.ndarray of shape (n_c, n_sensors)
        The discretised controller's input matrix.
    Cd : numpy.ndarray of shape (n_actuators, n_c)
        The discretised controller's output matrix.
    Dd : numpy.ndarray of shape (n_actuators, n_sensors)
        The discretised controller's feedthrough, N per unit of each measured output.
    M : numpy.ndarray of shape (n_X, n_X)
        The loop's state transition over one sample, ``X_(k+1) = M X_k + G w_k``.
    G : numpy.ndarray of shape (n_X, n_sensors)
        The loop's input matrix of the unit white noise samples ``w``.
    C_u : numpy.ndarray of shape (n_actuators, n_X)
        The commanded forces (N) from the loop's state.
    D_u : numpy.ndarray of shape (n_actuators, n_sensors)
        The commanded forces (N) from the unit white noise samples.
    noise_rms : numpy.ndarray of shape (n_sensors,)
        The sensor noise rms of each measured output, in its SI unit.
    Phi : numpy.ndarray of shape (n, n)
        The plant's state transition over one sample, its input held.
    Gamma : numpy.ndarray of shape (n, n_actuators)
        The plant's input matrix over one sample, its input (N) held.
    C_measured : numpy.ndarray of shape (n_sensors, n)
        The plant's measured outputs from its state.
    """

    implementation: DigitalImplementation
    Ad: np.ndarray = field(repr=False)
    Bd: np.ndarray = field(repr=False)
    Cd: np.ndarray = field(repr=False)
    Dd: np.ndarray = field(repr=False)
    M: np.ndarray = field(repr=False)
    G: np.ndarray = field(repr=False)
    C_u: np.ndarray = field(repr=False)
    D_u: np.ndarray = field(repr=False)
    noise_rms: np.ndarray = field(repr=False)
    Phi: np.ndarray = field(repr=False)
    Gamma: np.ndarray = field(repr=False)
    C_measured: np.ndarray = field(repr=False)

    @property
    def sample_rate_hz(self) -> float:
        """The implementation's sample rate, Hz."""
        return self.implementation.sample_rate_hz

    @property
    def sample_time_s(self) -> float:
        """The sample period ``h``, s."""
        return self.implementation.sample_time

    @property
    def nyquist_rad_s(self) -> float:
        """The Nyquist frequency, rad/s: the loop's frequency response repeats beyond it."""
        return float(np.pi / self.sample_time_s)

    @property
    def spectral_radius(self) -> float:
        """Largest magnitude of the eigenvalues of ``M``, dimensionless (0 for a loop without states)."""
        return float(np.max(np.abs(np.linalg.eigvals(self.M)))) if self.M.size else 0.0

    @property
    def stable(self) -> bool:
        """Spectral radius below 1: the loop decays, however slowly (:meth:`verdict` asks for a rate)."""
        return self.spectral_radius < 1.0

    @property
    def decay_rate_per_s(self) -> float:
        """``-ln(spectral radius) / h``: the slowest mode's decay rate in 1/s (negative: it grows;
        infinite for a spectral radius of 0)."""
        radius = self.spectral_radius
        return float("inf") if radius == 0.0 else float(-np.log(radius) / self.sample_time_s)

    @property
    def time_constant_s(self) -> float | None:
        """The slowest mode's time constant ``1 / decay rate`` (s; 0 for a loop without modes), ``None``
        when it does not decay."""
        rate = self.decay_rate_per_s
        return None if not rate > 0.0 else 1.0 / rate

    def decays(self, min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S) -> bool:
        """Whether the slowest mode decays at ``min_decay_rate_per_s`` (1/s) or faster.

        Parameters
        ----------
        min_decay_rate_per_s : float, optional
            The required decay rate, 1/s, 0 or more; default
            :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S` (0.1 1/s).

        Returns
        -------
        bool
            ``True`` when :meth:`verdict` is :data:`STABLE`.

        Raises
        ------
        DigitalImplementationError
            When ``min_decay_rate_per_s`` is not a finite number of at least 0.
        """
        return self.verdict(min_decay_rate_per_s) == STABLE

    def verdict(self, min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S) -> str:
        """What the loop is: stable at the required decay rate, too slow, or unstable.

        Parameters
        ----------
        min_decay_rate_per_s : float, optional
            The required decay rate, 1/s, 0 or more; default
            :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S` (0.1 1/s).

        Returns
        -------
        str
            :data:`STABLE` when the slowest mode decays at ``min_decay_rate_per_s`` or faster,
            :data:`TOO_SLOW` when it decays more slowly, :data:`UNSTABLE` when it does not decay
            (spectral radius 1 or more).

        Raises
        ------
        DigitalImplementationError
            When ``min_decay_rate_per_s`` is not a finite number of at least 0.
        """
        limit = as_non_negative("minimum decay rate", min_decay_rate_per_s, "1/s", DigitalImplementationError)
        if not self.stable:
            return UNSTABLE
        return STABLE if self.decay_rate_per_s >= limit else TOO_SLOW

    def loop_response(self) -> Callable[[float], np.ndarray]:
        """``w -> L(e^(j w h)) = -z^-d K_d(z) G_d(z)``: the return ratio of the loop as built.

        Broken at the actuator commands (negative-feedback convention, as
        :func:`railcar.evaluation.loop_response` for the continuous loop), for ``0 < w <=`` the
        Nyquist frequency (rad/s). ``G_d(z) = C (z I - Phi)^-1 Gamma`` is the plant with its
        actuators behind the hold and the sampler (exact: the continuous plant's response with the
        hold's and every alias's), ``K_d(z) = C_d (z I - A_d)^-1 B_d + D_d`` the discretised
        controller that runs, ``z^-d`` the computation delay.

        Returns
        -------
        callable
            ``response(w)``: for an angular frequency ``w`` (rad/s) the return ratio, a complex
            ``numpy.ndarray`` of shape (n_actuators, n_actuators), dimensionless (N per N).
        """
        d = self.implementation.delay_samples
        h = self.sample_time_s
        plant_identity, controller_identity = np.eye(self.Phi.shape[0]), np.eye(self.Ad.shape[0])

        def response(w: float) -> np.ndarray:
            z = np.exp(1j * w * h)
            plant = self.C_measured @ np.linalg.solve(z * plant_identity - self.Phi, self.Gamma)
            controller = self.Dd + (self.Cd @ np.linalg.solve(z * controller_identity - self.Ad, self.Bd)
                                    if self.Ad.size else 0.0)
            return -(z ** -d) * (controller @ plant)

        return response

    def noise_force_rms(self) -> np.ndarray:
        """Stationary rms of each commanded force caused by the sensor noise alone (N).

        From the discrete Lyapunov equation ``P = M P M^T + G G^T``, solved on the balanced loop.

        Returns
        -------
        numpy.ndarray of shape (n_actuators,)
            The rms of each commanded force, N; infinite when the loop is not stable (spectral
            radius 1 or more).
        """
        if not self.stable:
            return np.full(self.C_u.shape[0], np.inf)
        # Solved on the balanced loop (metres, radians, newtons and controller states differ by ten
        # orders of magnitude; unbalanced, the solver's residual is 1e-3), then mapped back.
        M, G, _, scale = balance_state_space(self.M, self.G)
        P = scipy.linalg.solve_discrete_lyapunov(M, G @ G.T) * np.outer(scale, scale)
        variance = np.einsum("ij,jk,ik->i", self.C_u, P, self.C_u) + np.sum(self.D_u**2, axis=1)
        return np.sqrt(np.maximum(variance, 0.0))


def _implementation(implementation: object) -> DigitalImplementation:
    """``implementation``, the default one for ``None``, or
    :class:`~railcar.errors.DigitalImplementationError` unless it is a :class:`DigitalImplementation`."""
    if implementation is None:
        return DigitalImplementation()
    if not isinstance(implementation, DigitalImplementation):
        raise DigitalImplementationError(f"implementation must be a DigitalImplementation or None (the default "
                                         f"one), got {shown(implementation)}")
    return implementation


def sampled_loop(controller: Controller, implementation: DigitalImplementation | None = None,
                 plant: Plant | None = None) -> SampledLoop:
    """The exact sampled closed loop of ``controller`` on ``plant`` (default its design plant).

    The plant sampled exactly with its input held (as a DAC does), the discretised controller, the
    delay states and the noise filter (module docstring).

    Parameters
    ----------
    controller : Controller
        The continuous controller; its ``realization`` is discretised as ``implementation`` says.
    implementation : DigitalImplementation or None, optional
        The sample rate, delay, discretisation and sensor noise; ``None`` (the default) for
        ``DigitalImplementation()``.
    plant : Plant or None, optional
        A plant with the design plant's measured outputs and inputs (with its actuators, if any);
        ``None`` (the default) for the design plant.

    Returns
    -------
    SampledLoop
        The loop's matrices, with its stability, decay rate, noise force and return ratio.

    Raises
    ------
    DigitalImplementationError
        When ``controller`` is not a controller or ``implementation`` not a
        :class:`DigitalImplementation`, the matched discretisation is asked for a controller that
        couples its channels, or the number of sensor noise levels is not that of the measured outputs.
    InterconnectionError
        When ``plant`` is not a plant or does not measure and actuate the design plant's signals.
    """
    check_controller(controller, DigitalImplementationError)
    implementation = _implementation(implementation)
    plant = controller.plant if plant is None else check_plant_fits(controller, plant)
    Ad, Bd, Cd, Dd = discretise_controller(controller.realization, implementation)
    h = implementation.sample_time
    held = discretize(plant.A, plant.B, h, "zoh")
    Phi, Gamma, C = held.Phi, held.Gamma_0, plant.C
    n, nc, r, p = Phi.shape[0], Ad.shape[0], Gamma.shape[1], C.shape[0]
    d = implementation.delay_samples
    sigma = sensor_noise_levels(plant, implementation)
    band = implementation.sensor_noise_band_hz
    ne = p if band is not None else 0
    size = n + nc + d * r + ne
    M = np.zeros((size, size))
    G = np.zeros((size, p))
    xs, cs, es = slice(0, n), slice(n, n + nc), slice(n + nc + d * r, size)

    def z(j: int) -> slice:  # the j-th delayed command, j = 1 .. d
        start = n + nc + (j - 1) * r
        return slice(start, start + r)

    # The measurement: y_k = C x_k + n_k, with n_k = e_k (band-limited) or sigma w_k (white).
    measured_x = C
    noise_state = np.eye(p) if ne else None
    noise_direct = np.zeros((p, p)) if ne else np.diag(sigma)
    M[cs, xs] = Bd @ measured_x
    M[cs, cs] = Ad
    if ne:
        M[cs, es] = Bd @ noise_state
    G[cs] = Bd @ noise_direct
    command_x, command_c = Dd @ measured_x, Cd  # v_k = Cd x_c + Dd y_k
    if d == 0:
        M[xs, xs] = Phi + Gamma @ command_x
        M[xs, cs] = Gamma @ command_c
        if ne:
            M[xs, es] = Gamma @ Dd @ noise_state
        G[xs] = Gamma @ Dd @ noise_direct
        C_u = np.zeros((r, size))
        C_u[:, xs], C_u[:, cs] = command_x, command_c
        if ne:
            C_u[:, es] = Dd @ noise_state
        D_u = Dd @ noise_direct
    else:
        M[xs, xs] = Phi
        M[xs, z(d)] = Gamma
        M[z(1), xs], M[z(1), cs] = command_x, command_c
        if ne:
            M[z(1), es] = Dd @ noise_state
        G[z(1)] = Dd @ noise_direct
        for j in range(1, d):
            M[z(j + 1), z(j)] = np.eye(r)
        C_u = np.zeros((r, size))
        C_u[:, z(d)] = np.eye(r)
        D_u = np.zeros((r, p))
    if ne:
        a = np.exp(-2.0 * np.pi * band * h)
        M[es, es] = a * np.eye(p)
        G[es] = np.diag(sigma * np.sqrt(1.0 - a * a))
    return SampledLoop(implementation, Ad, Bd, Cd, Dd, M, G, C_u, D_u, sigma, Phi, Gamma, C)


#: The sample rates :func:`minimum_sample_rate` scans: per decade, and the relative width at which
#: its bisection stops.
RATE_SCAN_PER_DECADE = 8
RATE_BISECTION_RTOL = 1.0e-3


def minimum_sample_rate(controller: Controller, implementation: DigitalImplementation | None = None,
                        plant: Plant | None = None, lowest_hz: float = 10.0, highest_hz: float = 1.0e7,
                        min_decay_rate_per_s: float | None = None) -> float | None:
    """The lowest sample rate (Hz) from which the sampled loop is stable at every rate scanned above it.

    The rates up to ``highest_hz`` are scanned at :data:`RATE_SCAN_PER_DECADE` per decade, then bisected to a relative
    width of :data:`RATE_BISECTION_RTOL`. Stable: a spectral radius below 1, or with
    ``min_decay_rate_per_s`` (1/s) a slowest mode decaying at that rate or faster
    (:meth:`SampledLoop.verdict`). The delay stays the same number of samples.

    Parameters
    ----------
    controller : Controller
        The continuous controller.
    implementation : DigitalImplementation or None, optional
        The implementation whose sample rate is varied (everything else kept,
        :meth:`DigitalImplementation.with_rate`); ``None`` (the default) for ``DigitalImplementation()``.
    plant : Plant or None, optional
        A plant with the design plant's measured outputs and inputs; ``None`` (the default) for the
        design plant.
    lowest_hz : float, optional
        The lowest rate scanned, Hz; default 10 Hz.
    highest_hz : float, optional
        The highest rate scanned, Hz, above ``lowest_hz``; default 10 MHz.
    min_decay_rate_per_s : float or None, optional
        The decay rate the loop must reach, 1/s, 0 or more; ``None`` (the default): any decay (a
        spectral radius below 1).

    Returns
    -------
    float or None
        The lowest rate, Hz, from which the loop is stable at every rate scanned (``lowest_hz`` when
        it is stable at all of them); ``None`` when it is not stable at ``highest_hz``.

    Raises
    ------
    DigitalImplementationError
        When ``controller`` is not a controller or ``implementation`` not a
        :class:`DigitalImplementation`, ``lowest_hz`` or ``highest_hz`` is not a finite positive number,
        ``lowest_hz`` is not below ``highest_hz``, ``min_decay_rate_per_s`` is negative or not finite, or
        a rate scanned cannot be sampled (see :func:`sampled_loop` and
        :meth:`DigitalImplementation.with_rate`).
    InterconnectionError
        When ``plant`` is not a plant or does not measure and actuate the design plant's signals.
    """
    check_controller(controller, DigitalImplementationError)
    implementation = _implementation(implementation)
    if plant is not None:
        check_plant_fits(controller, plant)
    lowest_hz = as_positive("lowest sample rate", lowest_hz, "Hz", DigitalImplementationError)
    highest_hz = as_positive("highest sample rate", highest_hz, "Hz", DigitalImplementationError)
    if not lowest_hz < highest_hz:
        raise DigitalImplementationError(f"the scan needs the lowest sample rate below the highest, got {lowest_hz:g} "
                                         f"and {highest_hz:g} Hz")
    if min_decay_rate_per_s is not None:
        min_decay_rate_per_s = as_non_negative("minimum decay rate", min_decay_rate_per_s, "1/s",
                                               DigitalImplementationError)

    def stable(rate: float) -> bool:
        loop = sampled_loop(controller, implementation.with_rate(rate), plant)
        return loop.stable if min_decay_rate_per_s is None else loop.decays(min_decay_rate_per_s)

    rates = np.logspace(np.log10(lowest_hz), np.log10(highest_hz),
                        int(np.ceil(np.log10(highest_hz / lowest_hz) * RATE_SCAN_PER_DECADE)) + 1)
    flags = [stable(rate) for rate in rates]
    if not flags[-1]:
        return None
    first = len(flags) - 1
    while first > 0 and flags[first - 1]:
        first -= 1
    if first == 0:
        return float(rates[0])
    low, high = rates[first - 1], rates[first]
    while high / low > 1.0 + RATE_BISECTION_RTOL:
        middle = np.sqrt(low * high)
        low, high = (low, middle) if stable(middle) else (middle, high)
    return float(high)


# --------------------------------------------------------------------------- time-domain simulation
def simulate_digital_loop(controller: Controller, duration: float, disturbance: Callable[[np.ndarray], np.ndarray],
                          implementation: DigitalImplementation | None = None, plant: Plant | None = None,
                          track: Callable[[np.ndarray], np.ndarray] | None = None) -> SimulationResult:
    """The sampled loop of ``controller`` on ``plant`` (default its design plant), sample by sample.

    The plant runs in continuous time, advanced exactly over each period with the force held
    (zero-order hold) and the disturbance linear between samples (first-order hold). The controller
    sees the sampled outputs plus the seeded noise, quantised when the implementation says so
    (:func:`quantise_readings`, after the noise), its command is limited to the force limit (and
    the rate limit, :class:`DigitalController`) and delayed by the implementation's samples.
    ``disturbance(t)`` gives the ``(N, 4)`` wheelset forces at the sample times (s), ``track(t)``
    (optional) the track under each wheelset (m, linear between samples like the forces; sensors
    relative to the track see it directly).

    Parameters
    ----------
    controller : Controller
        The continuous controller, discretised as ``implementation`` says (with its ``anti_windup``
        gain, if it has one).
    duration : float
        The length of the run, s.
    disturbance : callable
        ``disturbance(t)``: for the sample times ``t`` (s, shape (N,)) the disturbance forces, N, a
        ``numpy.ndarray`` of shape (N, n_disturbance) (the four wheelset forces for a railcar).
    implementation : DigitalImplementation or None, optional
        The sample rate, delay, discretisation, limits, noise and quantisation; ``None`` (the default)
        for ``DigitalImplementation()``.
    plant : Plant or None, optional
        A plant with the design plant's measured outputs and inputs; ``None`` (the default) for the
        design plant.
    track : callable or None, optional
        ``track(t)``: the track under each wheelset at the sample times, m, shape (N, n_track) (the
        plant must have a ``track`` input group); ``None`` (the default): a straight track.

    Returns
    -------
    SimulationResult
        The sample times (s); the plant's states; as outputs every output group of the plant but the
        measured one, then the command ``u_cmd_i`` as the computer sends it (N, after the force limit
        and the rate limit, before the delay: at the force limit it is the limit) and the applied
        command ``u_i`` (N); as inputs the disturbance forces (N); hold ``"zoh"``.

    Raises
    ------
    DigitalImplementationError
        When the loop leaves the linear model: for a railcar, a wheelset :data:`WHEELSET_DIVERGENCE_M`
        off the track centre; for another plant, a state grown by :data:`DIVERGENCE_GROWTH` over its
        largest value in the first tenth of the run (or a state not finite). Also when
        ``controller`` is not a controller, ``implementation`` not a :class:`DigitalImplementation`,
        ``duration`` not a finite positive number or too long for the memory at this rate,
        ``disturbance`` or ``track`` not callable or giving an array of the wrong shape or with a
        non-finite entry, or the implementation does not fit the controller and plant (see
        :func:`sampled_loop`).
    InterconnectionError
        When ``plant`` is not a plant or does not measure and actuate the design plant's signals.
    """
    error = DigitalImplementationError
    check_controller(controller, error)
    implementation = _implementation(implementation)
    plant = controller.plant if plant is None else check_plant_fits(controller, plant)
    duration = as_positive("duration", duration, "s", error)
    as_callable("disturbance", disturbance, error, "a function of the sample times (s) giving the wheelset forces")
    if track is not None:
        as_callable("track", track, error, "a function of the sample times (s) giving the track under each wheelset")
    h = implementation.sample_time
    n, r = plant.A.shape[0], plant.B.shape[1]
    # the states, the commands, the forces, the track and every output, in floats, per sample
    per_sample = 8 * (2 * n + 6 * r + sum(len(names) for names in plant.system.output_names.values()))
    count = check_samples_fit(time_grid_samples(duration, h, error, "sample time"), per_sample,
                              f"a digital simulation of {duration:g} s at {implementation.sample_rate_hz:g} Hz", error,
                              ": shorten the duration or lower the sample rate")
    time = time_grid(duration, h, error, "sample time")
    system = plant.system
    forces = as_array("disturbance forces", disturbance(time), error)
    width = system.B["disturbance"].shape[1]
    if forces.shape != (count, width):
        raise error(f"disturbance(t) must give ({count}, {width}) forces at the {count} sample times, got shape "
                    f"{forces.shape}")
    track_inputs = None
    if track is not None:
        track_inputs = as_array("track alignment", track(time), error)
        if "track" not in system.B or track_inputs.shape != (count, system.B["track"].shape[1]):
            raise error(f"track(t) must give the track under each wheelset at the {count} sample times, got shape "
                        f"{track_inputs.shape}")
        rolling = discretize(plant.A, system.B["track"], h, "foh")
        sensed_track = system.feedthrough("measured", "track")
    held = discretize(plant.A, plant.B, h, "zoh")
    linear = discretize(plant.A, plant.B_disturbance, h, "foh")
    digital = DigitalController(controller.realization, implementation, getattr(controller, "anti_windup", None))
    noise = sensor_noise_samples(plant, implementation, count)
    resolutions = sensor_resolutions(plant, implementation)
    quantised = bool(np.any(resolutions > 0.0))
    d = implementation.delay_samples
    wheelset_rows = [i for i, name in enumerate(system.output_names.get("performance", ()))
                     if name in ("y_1", "y_2", "y_3", "y_4")]
    C_wheelsets = system.C["performance"][wheelset_rows] if wheelset_rows else None
    x = np.zeros(n)
    commanded, applied, states = np.zeros((count, r)), np.zeros((count, r)), np.zeros((count, n))
    reference = 0.0
    for k in range(count):
        states[k] = x
        sensed = plant.C @ x + noise[k]
        if track_inputs is not None:
            sensed = sensed + sensed_track @ track_inputs[k]
        if quantised:
            sensed = quantise_readings(sensed, resolutions)
        _, commanded[k], u = digital.step(sensed)
        applied[k] = u
        if k + 1 < count:
            x = held.Phi @ x + held.Gamma_0 @ u + linear.Gamma_0 @ forces[k] + linear.Gamma_1 @ forces[k + 1]
            if track_inputs is not None:
                x = x + rolling.Gamma_0 @ track_inputs[k] + rolling.Gamma_1 @ track_inputs[k + 1]
        size = float(np.max(np.abs(x)))
        if k < count // 10:
            reference = max(reference, size)
        if C_wheelsets is not None:  # a railcar: the physical bound
            diverged = float(np.max(np.abs(C_wheelsets @ x))) > WHEELSET_DIVERGENCE_M
        else:  # any other plant: growth over its own early motion
            diverged = k >= count // 10 and size > DIVERGENCE_GROWTH * max(reference, 1e-300)
        if not np.isfinite(size) or diverged:
            raise DigitalImplementationError(
                f"the sampled loop diverges at t = {time[k]:.4g} s (sample rate {implementation.sample_rate_hz:g} Hz, "
                f"{d} samples of delay): it has left the linear model")
    groups = [o for o in system.output_groups if o != "measured"]
    outputs = np.hstack([states @ system.C[o].T + applied @ system.feedthrough(o, "control").T
                         + forces @ system.feedthrough(o, "disturbance").T
                         + (track_inputs @ system.feedthrough(o, "track").T if track_inputs is not None else 0.0)
                         for o in groups] + [commanded, applied])
    names = (tuple(name for o in groups for name in system.output_names[o])
             + tuple(f"u_cmd_{i + 1}" for i in range(r)) + tuple(plant.input_names))
    return SimulationResult(time, states, outputs, forces, tuple(plant.state_names), names,
                            tuple(system.input_names["disturbance"]), "zoh")
