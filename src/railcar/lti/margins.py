"""Stability margins of a feedback loop from its frequency response: delay, gain, phase and disk.

Everything takes the return ratio ``L(s)`` in the usual negative-feedback convention, the loop
broken at one point (for a controller ``u = K y`` on a plant ``y = G u``, broken at the plant
input: ``L = -K G``), closed as ``(I + L)^-1``, and the closed loop without the perturbation is
assumed stable.

* Delay margin (the same delay in every channel): ``det(I + e^(-j w tau) L(j w)) = 0`` needs an
  eigenvalue ``mu`` of ``L(j w)`` on the unit circle with ``arg(mu) - w tau = pi``, so
  ``tau = ((arg mu + pi) mod 2 pi) / w`` at each frequency where an eigenvalue's magnitude crosses
  1; the margin is the smallest over all crossings. The sorted eigenvalue magnitudes are
  continuous in w, so each crossing is bracketed on the frequency grid and refined by bisection.
* Disk margin (balanced, skew 0; Seiler, Packard and Gahinet, "An introduction to disk margins",
  IEEE Control Systems 2020): ``alpha = 1 / max_w mu(S - I / 2)`` with ``S = (I + L)^-1`` and the
  structured singular value over independent complex perturbations of the channels, all at once
  (slycot ``ab13md``, an upper bound of mu, so alpha is a guaranteed margin); the gain and phase
  variations it guarantees follow.
* Loop at a time: channel i broken, the others closed; the scalar return ratio is
  ``L_ii - L_i,r (I + L_rr)^-1 L_r,i``, and its gain, phase and delay margins are read off it.
* A sampled loop (period ``h``): the same formulas on its return ratio on the unit circle,
  ``L(e^(j w h))`` for ``0 < w <= pi / h`` (:func:`sampled_frequencies`; beyond the Nyquist
  frequency the response repeats). An extra delay of ``k`` whole samples multiplies the return
  ratio by ``e^(-j w k h)``, so the delay margin ``tau`` (:func:`sampled_delay_margin`) is read off
  the crossings as above; ``k`` extra samples keep the loop stable while ``k h < tau``. One more
  case than in continuous time: an eigenvalue of magnitude 1 or more at the Nyquist frequency,
  where the response is real and the delay turns it by ``w k h`` with no crossing to bracket; the
  delay that turns such an eigenvalue ``mu`` onto the negative real axis,
  ``((arg mu + pi) mod 2 pi) / w``, is taken as a crossing (a conservative bound).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import ValidationError
from ..units import as_array, as_callable, as_integer, as_positive

__all__ = ["DiskMargin", "LoopMargins", "SampledDelayMargin", "cached_response", "delay_margin", "disk_margin",
           "loop_at_a_time", "sampled_delay_margin", "sampled_frequencies", "scalar_margins"]

#: Bisection on the crossing frequency stops at this relative width.
CROSSING_RTOL = 1.0e-10
#: slycot ``ab13md``'s bound on mu exceeds the largest singular value by up to about 1e-6 (relative, seen on
#: railcar's loops); :func:`disk_margin` skips a frequency only when its singular value is this much below.
MU_BOUND_SLACK = 1.0e-4
#: The frequency grid of a sampled loop's margins: from this frequency (rad/s) to the Nyquist
#: frequency, this many points per decade (those of the continuous grid of
#: :mod:`railcar.evaluation.hardware`).
SAMPLED_LOWEST_RAD_S = 1.0e-2
SAMPLED_POINTS_PER_DECADE = 200

LoopResponse = Callable[[float], np.ndarray]


def cached_response(response: LoopResponse) -> LoopResponse:
    """``response`` evaluated once per frequency: the margins read the same grid several times (each
    loop at a time, the delay and the disk margins), and an evaluation solves the loop's equations."""
    as_callable("response", response, what="a function of the frequency (rad/s)")
    values: dict[float, np.ndarray] = {}

    def cached(w: float) -> np.ndarray:
        key = float(w)
        if key not in values:
            values[key] = np.atleast_2d(response(key))
        return values[key]

    return cached


def _checked(response: object, frequencies: object) -> np.ndarray:
    """The frequency grid as a float array, or :class:`~railcar.errors.ValidationError` unless
    ``response`` is callable and the grid a non-empty 1-d array of finite positive frequencies in
    strictly ascending order (the crossings are bracketed between neighbouring points)."""
    as_callable("response", response, what="a function of the frequency (rad/s)")
    grid = as_array("frequencies", frequencies, ndim=1)
    if grid.size == 0:
        raise ValidationError("frequencies must not be empty")
    if np.min(grid) <= 0.0:
        raise ValidationError(f"frequencies must be positive (rad/s), got {float(np.min(grid))!r}")
    steps = np.diff(grid)
    if steps.size and not np.min(steps) > 0.0:
        at = int(np.argmin(steps))
        raise ValidationError(f"frequencies must be strictly ascending (rad/s), got {float(grid[at])!r} then "
                              f"{float(grid[at + 1])!r} at index {at}")
    return grid


def _sorted_magnitudes(response: LoopResponse, w: float) -> np.ndarray:
    return np.sort(np.abs(np.linalg.eigvals(np.atleast_2d(response(w)))))


def _crossings(response: LoopResponse, frequencies: np.ndarray) -> list[float]:
    """Frequencies where one of the sorted eigenvalue magnitudes of ``L(j w)`` crosses 1."""
    magnitudes = np.array([_sorted_magnitudes(response, w) for w in frequencies])
    found = []
    for k in range(magnitudes.shape[1]):
        above = magnitudes[:, k] > 1.0
        for i in np.nonzero(above[1:] != above[:-1])[0]:
            low, high = frequencies[i], frequencies[i + 1]
            low_above = above[i]
            while high / low > 1.0 + CROSSING_RTOL:
                middle = np.sqrt(low * high)
                if (_sorted_magnitudes(response, middle)[k] > 1.0) == low_above:
                    low = middle
                else:
                    high = middle
            found.append(float(np.sqrt(low * high)))
    return sorted(found)


def delay_margin(response: LoopResponse, frequencies: np.ndarray) -> tuple[float, float | None]:
    """``(tau, w_c)``: the smallest delay (s) in all channels that destabilises the loop and the
    frequency (rad/s) of the crossing that sets it; ``(inf, None)`` when no eigenvalue of ``L``
    reaches magnitude 1 on the grid.

    At each frequency where a sorted eigenvalue magnitude of ``L(j w)`` crosses 1 (bracketed on
    the grid, refined by bisection to :data:`CROSSING_RTOL`), ``tau = ((arg mu + pi) mod 2 pi) / w``
    (module docstring).

    Parameters
    ----------
    response : callable
        The return ratio ``w -> L(j w)`` (negative-feedback convention), ``w`` in rad/s, giving a
        square matrix (or a scalar for one channel), dimensionless.
    frequencies : numpy.ndarray of shape (k,)
        The frequency grid, in rad/s, positive and strictly ascending (the crossings are bracketed
        between neighbouring points).

    Returns
    -------
    tau : float
        The delay margin, in s; ``inf`` when no eigenvalue magnitude crosses 1 on the grid.
    frequency : float or None
        The crossing frequency that sets it, in rad/s; ``None`` with ``tau = inf``.

    Raises
    ------
    railcar.errors.ValidationError
        If ``response`` is not callable, or ``frequencies`` is not a non-empty 1-d array of
        finite positive numbers in strictly ascending order.
    """
    frequencies = _checked(response, frequencies)
    best, where = np.inf, None
    for w in _crossings(response, frequencies):
        eigenvalues = np.linalg.eigvals(np.atleast_2d(response(w)))
        mu = eigenvalues[np.argmin(np.abs(np.abs(eigenvalues) - 1.0))]
        tau = float(np.mod(np.angle(mu) + np.pi, 2 * np.pi) / w)
        if tau < best:
            best, where = tau, w
    return best, where


@dataclass(frozen=True)
class DiskMargin:
    """Balanced disk margin ``alpha`` and what it guarantees: gain factors in
    ``[gain_low, gain_high]`` and phase changes up to ``phase_deg``, in every channel at once.

    Balanced (skew 0) disk margin of Seiler, Packard and Gahinet (IEEE Control Systems 2020), as
    :func:`disk_margin` returns it.

    Parameters
    ----------
    alpha : float
        The disk margin ``1 / max_w mu(S - I / 2)``, dimensionless; ``inf`` when ``S - I / 2``
        vanishes on the grid.
    frequency_rad_s : float
        The frequency at which the maximum is reached, in rad/s.
    """

    alpha: float
    frequency_rad_s: float

    @property
    def gain_low(self) -> float:
        """Smallest guaranteed gain factor ``(1 - alpha / 2) / (1 + alpha / 2)``, dimensionless (0 when
        ``alpha >= 2``)."""
        return (1 - self.alpha / 2) / (1 + self.alpha / 2) if self.alpha < 2 else 0.0

    @property
    def gain_high(self) -> float:
        """Largest guaranteed gain factor ``(1 + alpha / 2) / (1 - alpha / 2)``, dimensionless (``inf``
        when ``alpha >= 2``)."""
        return (1 + self.alpha / 2) / (1 - self.alpha / 2) if self.alpha < 2 else np.inf

    @property
    def phase_deg(self) -> float:
        """Guaranteed phase change ``2 arctan(alpha / 2)``, in degrees (one sign or the other)."""
        return float(np.degrees(2 * np.arctan(self.alpha / 2)))


def disk_margin(response: LoopResponse, frequencies: np.ndarray) -> DiskMargin:
    """The balanced disk margin over the frequency grid (rad/s), for independent perturbations of
    every channel at once: ``1 / max_w mu(S - I / 2)`` with the structured singular value over
    diagonal complex scalars (upper bound by slycot ``ab13md``, as python-control's ``disk_margins``);
    for one channel ``mu`` is the magnitude.

    The bound is computed only at the frequencies whose largest singular value of ``S - I / 2``
    can exceed the largest bound found (within :data:`MU_BOUND_SLACK`); the result is the same as
    at every frequency.

    Parameters
    ----------
    response : callable
        The return ratio ``w -> L(j w)`` (negative-feedback convention), ``w`` in rad/s, giving a
        square matrix (or a scalar for one channel), dimensionless.
    frequencies : numpy.ndarray of shape (k,)
        The frequency grid, in rad/s, positive and strictly ascending.

    Returns
    -------
    DiskMargin
        ``alpha`` (dimensionless, ``inf`` when ``S - I / 2`` vanishes on the grid) and the
        frequency (rad/s) that sets it, the first grid point among equal values.

    Raises
    ------
    railcar.errors.ValidationError
        If ``response`` is not callable, or ``frequencies`` is not a non-empty 1-d array of
        finite positive numbers in strictly ascending order.
    """
    import slycot

    frequencies = _checked(response, frequencies)
    matrices = []
    for w in frequencies:
        L = np.atleast_2d(response(w))
        channels = L.shape[0]
        matrices.append(np.linalg.inv(np.eye(channels) + L) - 0.5 * np.eye(channels))
    balanced = np.array(matrices)
    if balanced.shape[1] == 1:
        values = np.abs(balanced[:, 0, 0])
        index = int(np.argmax(values))
        worst = float(values[index])
        return DiskMargin(1.0 / worst if worst > 0 else np.inf, float(frequencies[index]))
    # mu's upper bound is at most the largest singular value (its D scaling at D = I), so a frequency
    # whose singular value is below the largest bound found cannot raise it: the bound is computed
    # from the largest singular value down, and stops there (the result is the same as everywhere).
    channels = balanced.shape[1]
    singular = np.linalg.norm(balanced, 2, axis=(1, 2))
    worst, where = 0.0, 0
    for i in np.argsort(-singular, kind="stable"):
        if singular[i] * (1.0 + MU_BOUND_SLACK) <= worst:
            break
        value = float(slycot.ab13md(np.asfortranarray(balanced[i], dtype=complex), np.ones(channels, dtype=int),
                                    2 * np.ones(channels, dtype=int))[0])
        if value > worst or (value == worst and i < where):  # the lowest frequency of equal values, as before
            worst, where = value, int(i)
    return DiskMargin(1.0 / worst if worst > 0 else np.inf, float(frequencies[where]))


@dataclass(frozen=True)
class LoopMargins:
    """Classical margins of one scalar loop: gain margin (factor; ``inf`` when the phase never
    reaches -180 degrees), phase margin (degrees), delay margin (s), and their frequencies (rad/s).

    Parameters
    ----------
    gain_margin : float
        Gain margin, a dimensionless factor ``1 / |L|`` where the phase crosses -180 degrees (the
        smallest such); ``inf`` when the phase never reaches -180 degrees on the grid.
    gain_crossover_rad_s : float or None
        Frequency where ``|L| = 1`` that sets the phase margin, in rad/s; ``None`` when ``|L|``
        never crosses 1.
    phase_margin_deg : float
        Phase margin, in degrees (the distance of the phase to -180 degrees where ``|L| = 1``);
        ``inf`` when ``|L|`` never crosses 1.
    phase_crossover_rad_s : float or None
        Frequency where the phase crosses -180 degrees that sets the gain margin, in rad/s;
        ``None`` with an infinite gain margin.
    delay_margin_s : float
        Delay margin, in s (:func:`delay_margin`); ``inf`` when ``|L|`` never crosses 1.
    disk : DiskMargin
        The loop's disk margin (:func:`disk_margin`).
    """

    gain_margin: float
    gain_crossover_rad_s: float | None
    phase_margin_deg: float
    phase_crossover_rad_s: float | None
    delay_margin_s: float
    disk: DiskMargin


def scalar_margins(response: Callable[[float], complex], frequencies: np.ndarray) -> LoopMargins:
    """Gain, phase, delay and disk margins of a scalar return ratio on a frequency grid (rad/s).

    The gain margin is read where the imaginary part of ``L`` changes sign with a negative real
    part (interpolated linearly between grid points), the phase and delay margins where ``|L|``
    crosses 1 (bisection, :func:`delay_margin`); the response is evaluated once per frequency.

    Parameters
    ----------
    response : callable
        The scalar return ratio ``w -> L(j w)`` (negative-feedback convention), ``w`` in rad/s,
        giving a complex number (or a 1 x 1 array), dimensionless.
    frequencies : numpy.ndarray of shape (k,)
        The frequency grid, in rad/s, positive and strictly ascending.

    Returns
    -------
    LoopMargins
        The gain margin (factor), phase margin (degrees), delay margin (s), their frequencies
        (rad/s) and the disk margin.

    Raises
    ------
    railcar.errors.ValidationError
        If ``response`` is not callable, or ``frequencies`` is not a non-empty 1-d array of
        finite positive numbers in strictly ascending order.
    """
    frequencies = _checked(response, frequencies)
    matrix = cached_response(lambda w: np.array([[complex(np.squeeze(response(w)))]]))  # the grid is read 4 times
    values = np.array([matrix(w)[0, 0] for w in frequencies])
    # Gain margin: where the phase crosses -180 degrees (the imaginary part changes sign with a
    # negative real part), 1 / |L| there.
    gain_margin, phase_crossover = np.inf, None
    for i in np.nonzero(np.sign(values.imag[1:]) != np.sign(values.imag[:-1]))[0]:
        a, b = values[i], values[i + 1]
        t = a.imag / (a.imag - b.imag) if a.imag != b.imag else 0.0
        point = a + t * (b - a)
        if point.real < 0 and 1.0 / abs(point) < gain_margin:
            gain_margin = float(1.0 / abs(point))
            phase_crossover = float(frequencies[i] * (frequencies[i + 1] / frequencies[i]) ** t)
    tau, _ = delay_margin(matrix, frequencies)
    phase_margin, crossover = np.inf, None
    for w in _crossings(matrix, frequencies):  # |L| = 1: the phase's distance to -180 degrees
        margin = 180.0 - abs(float(np.degrees(np.angle(matrix(w)[0, 0]))))
        if margin < phase_margin:
            phase_margin, crossover = margin, w
    disk = disk_margin(matrix, frequencies)
    return LoopMargins(gain_margin, crossover, phase_margin, phase_crossover, tau, disk)


def loop_at_a_time(response: LoopResponse, frequencies: np.ndarray) -> list[LoopMargins]:
    """The margins of each channel broken alone, the other loops closed.

    Channel ``i``'s scalar return ratio is ``L_ii - L_i,r (I + L_rr)^-1 L_r,i`` (``r`` the other
    channels, module docstring), and its margins are those of :func:`scalar_margins`.

    Parameters
    ----------
    response : callable
        The return ratio ``w -> L(j w)`` (negative-feedback convention), ``w`` in rad/s, giving a
        square matrix, dimensionless.
    frequencies : numpy.ndarray of shape (k,)
        The frequency grid, in rad/s, positive and strictly ascending.

    Returns
    -------
    list of LoopMargins
        One per channel, in the order of the rows of ``L``.

    Raises
    ------
    railcar.errors.ValidationError
        If ``response`` is not callable, or ``frequencies`` is not a non-empty 1-d array of
        finite positive numbers in strictly ascending order.
    """
    frequencies = _checked(response, frequencies)
    response = cached_response(response)  # every channel reads the same grid
    channels = response(float(frequencies[0])).shape[0]
    margins = []
    for i in range(channels):
        rest = [j for j in range(channels) if j != i]

        def channel(w: float, i: int = i, rest: list[int] = rest) -> complex:
            L = np.atleast_2d(response(w))
            if not rest:
                return complex(L[i, i])
            closed = np.linalg.solve(np.eye(len(rest)) + L[np.ix_(rest, rest)], L[np.ix_(rest, [i])])
            return complex(L[i, i] - (L[np.ix_([i], rest)] @ closed)[0, 0])

        margins.append(scalar_margins(channel, frequencies))
    return margins


def sampled_frequencies(sample_time_s: float, lowest_rad_s: float = SAMPLED_LOWEST_RAD_S,
                        per_decade: int = SAMPLED_POINTS_PER_DECADE) -> np.ndarray:
    """A logarithmic grid (rad/s) for a loop sampled every ``sample_time_s`` s: from ``lowest_rad_s``
    to the Nyquist frequency ``pi / sample_time_s`` exactly, ``per_decade`` points per decade."""
    h = as_positive("sample time", sample_time_s, "s")
    lowest = as_positive("lowest frequency", lowest_rad_s, "rad/s")
    per_decade = as_integer("points per decade", per_decade, minimum=1)
    nyquist = np.pi / h
    if not lowest < nyquist:
        raise ValidationError(f"the lowest frequency {lowest:g} rad/s must be below the Nyquist frequency "
                              f"{nyquist:g} rad/s")
    count = int(np.ceil(np.log10(nyquist / lowest) * per_decade)) + 1
    grid = np.logspace(np.log10(lowest), np.log10(nyquist), count)
    grid[-1] = nyquist
    return grid


@dataclass(frozen=True)
class SampledDelayMargin:
    """The delay margin of a loop sampled every ``sample_time_s`` s: the smallest extra delay (s) in
    every channel that destabilises it, ``inf`` when none does, and the frequency (rad/s) that sets it."""

    seconds: float
    sample_time_s: float
    frequency_rad_s: float | None

    @property
    def samples(self) -> float:
        """The margin in samples of the loop's period (a fraction: the samples' worth of delay)."""
        return self.seconds / self.sample_time_s

    @property
    def whole_samples(self) -> int | None:
        """The most whole samples of extra delay the loop keeps stable with (``None``: any number)."""
        return None if not np.isfinite(self.seconds) else max(int(np.ceil(self.samples)) - 1, 0)


def sampled_delay_margin(response: LoopResponse, sample_time_s: float,
                         frequencies: np.ndarray | None = None) -> SampledDelayMargin:
    """The delay margin of a sampled loop from its return ratio on the unit circle
    (``w -> L(e^(j w h))``, on ``frequencies`` up to the Nyquist frequency, default
    :func:`sampled_frequencies`): the crossings as :func:`delay_margin`, and an eigenvalue of
    magnitude 1 or more at the Nyquist frequency (module docstring)."""
    h = as_positive("sample time", sample_time_s, "s")
    nyquist = np.pi / h
    grid = _checked(response, sampled_frequencies(h) if frequencies is None else frequencies)
    if np.max(grid) > nyquist * (1 + 1e-12):
        raise ValidationError(f"a sampled loop's frequencies end at the Nyquist frequency {nyquist:g} rad/s, got "
                              f"{float(np.max(grid)):g} rad/s")
    tau, where = delay_margin(response, grid)
    for mu in np.linalg.eigvals(np.atleast_2d(response(nyquist))):
        if abs(mu) >= 1.0:
            candidate = float(np.mod(np.angle(mu) + np.pi, 2 * np.pi) / nyquist)
            if candidate < tau:
                tau, where = candidate, float(nyquist)
    return SampledDelayMargin(float(tau), h, where)
