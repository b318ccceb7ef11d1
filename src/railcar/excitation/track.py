"""Track alignment irregularity: spectra, their time-domain synthesis, their shaping filters.

A real vehicle is driven by the track: the lateral alignment ``y_t(x)`` of the rails enters each
wheelset through the creep forces and the gravitational stiffness (the plant's input group
``track``). Spectra are one-sided spatial PSDs ``S(Omega)`` in m^2/(rad/m) of the spatial
frequency ``Omega`` in rad/m (``shared/docs/references.md``, section 3):

* ERRI B176 / ORE B176 (the German high-speed low and high levels):
  ``S = A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))``;
* US FRA classes 1 to 6: ``S = k A Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))``, ``k = 0.25``,
  ``A`` in cm^2 rad/m (converted to SI); the ``1 / Omega^2`` makes the rms depend on the longest
  wavelength kept, so the band is always stated;
* the Chinese high-speed ballastless track (TB/T 3352-2014): ``S(n) = A / n^k`` piecewise in the
  spatial frequency ``n = Omega / (2 pi)`` (cycles/m), in mm^2/(cycle/m);
* a user table of ``(Omega, S)`` (log-log interpolation), and a measured track (a CSV of position
  and alignment).

:class:`TrackIrregularity` synthesises one track from a spectrum as a seeded sum of cosines over a
stated band, ``y(x) = sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k x + phi_k)``; its value and its
derivatives are exact at any position, so every wheelset sees exactly ``y_t(v (t - tau_j))`` and
the control law gets exact derivatives when it needs them. :func:`shaping_filter` gives a rational
filter whose output, driven by white noise, has the spectrum: exact for ERRI (the spectrum is
rational), a least-squares fit otherwise, with its error over the band stated.
"""

from __future__ import annotations

import csv
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, ClassVar, Protocol

import numpy as np

from ..errors import DisturbanceError
from ..units import as_array, as_callable, as_integer, as_positive, shown

__all__ = [
    "DEFAULT_BAND_WAVELENGTHS_M",
    "DEFAULT_TRACK",
    "TRACK_SPECTRA",
    "ChineseSpectrum",
    "ERRISpectrum",
    "FRASpectrum",
    "MeasuredTrack",
    "PeriodogramSpectrum",
    "ShapingFilter",
    "TabulatedSpectrum",
    "TrackIrregularity",
    "TrackSpectrum",
    "shaping_filter",
    "track_names_text",
    "track_spectrum",
    "track_spectrum_names",
]

#: The wavelengths a synthesis covers by default, m (3 to 150 m: what a passenger car responds to,
#: and the band of the published rms values of docs/references.md, section 3).
DEFAULT_BAND_WAVELENGTHS_M = (3.0, 150.0)
#: Cosines of a synthesis per default (log-spaced in spatial frequency).
DEFAULT_COMPONENTS = 2000
#: The grid a measured track's periodogram samples its spline on, m (12 points per 3 m wavelength).
PERIODOGRAM_STEP_M = 0.25
#: A measured track's periodogram keeps at most this many bins in the band (more are merged: a
#: 100 km stretch has some 33000 bins from 3 to 150 m).
MAX_PERIODOGRAM_POINTS = 8000
#: A bin on an edge of the band is inside it (the edge and the bin differ only by rounding).
BAND_EDGE_RTOL = 1e-9


class TrackSpectrum(Protocol):
    """A one-sided spatial PSD of the lateral alignment, m^2/(rad/m), of ``Omega`` in rad/m."""

    name: str

    def __call__(self, spatial_frequency_rad_m: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class ERRISpectrum:
    """ERRI B176 lateral alignment, ``level`` ``low`` or ``high`` (docs/references.md, section 3).

    ``S = A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))`` in m^2/(rad/m) of ``Omega``
    in rad/m, with ``A`` of the level (``A_M_RAD``, m rad), ``Omega_c`` = ``OMEGA_C`` and
    ``Omega_r`` = ``OMEGA_R`` (rad/m); its ``name`` is ``erri-<level>``.

    Parameters
    ----------
    level : str, optional
        ``"low"`` (a well-kept high-speed line) or ``"high"``. Default ``"low"``.

    Raises
    ------
    railcar.errors.DisturbanceError
        ``level`` that is neither ``"low"`` nor ``"high"``.
    """

    level: str = "low"
    name: str = field(init=False)

    A_M_RAD: ClassVar[dict[str, float]] = {"low": 2.119e-7, "high": 6.125e-7}
    OMEGA_C = 0.8246
    OMEGA_R = 0.0206

    def __post_init__(self) -> None:
        if not isinstance(self.level, str) or self.level not in self.A_M_RAD:
            raise DisturbanceError(f"ERRI level must be 'low' or 'high', got {self.level!r}")
        object.__setattr__(self, "name", f"erri-{self.level}")

    def __call__(self, spatial_frequency_rad_m: np.ndarray) -> np.ndarray:
        w = np.asarray(spatial_frequency_rad_m, dtype=float)
        A, c, r = self.A_M_RAD[self.level], self.OMEGA_C, self.OMEGA_R
        return A * c**2 / ((w**2 + r**2) * (w**2 + c**2))


@dataclass(frozen=True)
class FRASpectrum:
    """US FRA lateral alignment of track class 1 (worst) to 6 (best), docs/references.md, section 3
    (marked there as unverified but for class 6).

    ``S = k A Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))`` in m^2/(rad/m) of ``Omega`` in rad/m,
    with ``k`` = ``K`` = 0.25, ``A`` of the class (``A_CM2_RAD_M``, cm^2 rad/m, converted to SI)
    and ``Omega_c`` = ``OMEGA_C`` (rad/m); its ``name`` is ``fra-<class>``.

    Parameters
    ----------
    track_class : int, optional
        The FRA track class, 1 to 6. Default 6.

    Raises
    ------
    railcar.errors.DisturbanceError
        ``track_class`` that is not an integer from 1 to 6.
    """

    track_class: int = 6
    name: str = field(init=False)

    A_CM2_RAD_M: ClassVar[dict[int, float]] = {1: 3.3634, 2: 1.2107, 3: 0.4128, 4: 0.3027, 5: 0.0762, 6: 0.0339}
    OMEGA_C = 0.8245
    K = 0.25

    def __post_init__(self) -> None:
        value = as_integer("FRA track class", self.track_class, minimum=1, error=DisturbanceError)
        if value not in self.A_CM2_RAD_M:
            raise DisturbanceError(f"FRA track class must be 1 to 6, got {value}")
        object.__setattr__(self, "track_class", value)
        object.__setattr__(self, "name", f"fra-{value}")

    def __call__(self, spatial_frequency_rad_m: np.ndarray) -> np.ndarray:
        w = np.asarray(spatial_frequency_rad_m, dtype=float)
        A = self.A_CM2_RAD_M[self.track_class] * 1e-4  # cm^2 rad/m -> m^2 rad/m
        c = self.OMEGA_C
        return self.K * A * c**2 / (w**2 * (w**2 + c**2))


@dataclass(frozen=True)
class ChineseSpectrum:
    """Chinese high-speed ballastless track alignment (TB/T 3352-2014, docs/references.md, section 3,
    marked there as unverified): ``S(n) = A / n^k`` in mm^2/(cycle/m), n in cycles/m.

    ``A`` and ``k`` are piecewise, with breaks at ``BREAKS`` (cycles/m); called with ``Omega`` in
    rad/m it returns the PSD converted to m^2/(rad/m). The published range is ``VALID_CYCLES_M``
    (0.005 to 0.5 cycles/m).

    Parameters
    ----------
    name : str, optional
        The spectrum's name. Default ``"china"``.
    """

    name: str = "china"

    BREAKS = (0.045, 0.1234)
    A = (3.9513e-3, 1.1047e-2, 7.5633e-4)
    K = (1.8670, 1.5354, 2.8171)
    VALID_CYCLES_M = (0.005, 0.5)

    def __call__(self, spatial_frequency_rad_m: np.ndarray) -> np.ndarray:
        n = np.asarray(spatial_frequency_rad_m, dtype=float) / (2 * np.pi)
        piece = np.searchsorted(self.BREAKS, n)
        A, k = np.asarray(self.A)[piece], np.asarray(self.K)[piece]
        per_cycle_mm2 = A / n**k
        return per_cycle_mm2 * 1e-6 / (2 * np.pi)  # mm^2/(cycle/m) -> m^2/(rad/m)


@dataclass(frozen=True)
class TabulatedSpectrum:
    """A user's table of ``(Omega [rad/m], S [m^2/(rad/m)])``, interpolated log-log (zero outside).

    Parameters
    ----------
    spatial_frequency_rad_m : tuple of float
        The table's spatial frequencies ``Omega``, rad/m: finite, positive and increasing, at
        least two.
    psd_m2_per_rad_m : tuple of float
        The one-sided PSD at each frequency, m^2/(rad/m): finite and positive, as many as the
        frequencies.
    name : str, optional
        The spectrum's name. Default ``"table"``.

    Raises
    ------
    railcar.errors.DisturbanceError
        Columns that are not numbers, not one-dimensional of the same length with at least two
        rows, not finite and positive, or frequencies that do not increase.
    """

    spatial_frequency_rad_m: tuple[float, ...]
    psd_m2_per_rad_m: tuple[float, ...]
    name: str = "table"

    def __post_init__(self) -> None:
        w = as_array("spectrum table frequencies", self.spatial_frequency_rad_m, DisturbanceError, finite=False)
        s = as_array("spectrum table PSD values", self.psd_m2_per_rad_m, DisturbanceError, finite=False)
        if w.ndim != 1 or w.shape != s.shape or len(w) < 2:
            raise DisturbanceError("a spectrum table needs two columns of the same length, at least two rows")
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(s)) and np.all(w > 0) and np.all(s > 0)):
            raise DisturbanceError("a spectrum table's frequencies and PSD values must be finite and positive")
        if np.any(np.diff(w) <= 0):
            raise DisturbanceError("a spectrum table's frequencies must increase")

    @classmethod
    def from_csv(cls, path: str | os.PathLike[str]) -> TabulatedSpectrum:
        """Read ``spatial_frequency_rad_m,psd_m2_per_rad_m`` rows (a header line is skipped).

        Blank lines and lines starting with ``#`` are skipped too.

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file (UTF-8): rad/m in the first column, m^2/(rad/m) in the second.

        Returns
        -------
        TabulatedSpectrum
            The table, named by the file's stem.

        Raises
        ------
        railcar.errors.DisturbanceError
            A file that does not exist or cannot be read, a line (but the first) that is not two
            finite numbers, fewer than two rows, or a table the class refuses.
        """
        rows = _read_csv(path, 2)
        return cls(tuple(r[0] for r in rows), tuple(r[1] for r in rows), name=Path(path).stem)

    def __call__(self, spatial_frequency_rad_m: np.ndarray) -> np.ndarray:
        w = np.asarray(spatial_frequency_rad_m, dtype=float)
        table_w, table_s = np.log(self.spatial_frequency_rad_m), np.log(self.psd_m2_per_rad_m)
        inside = (w >= self.spatial_frequency_rad_m[0]) & (w <= self.spatial_frequency_rad_m[-1])
        out = np.zeros_like(w)
        out[inside] = np.exp(np.interp(np.log(w[inside]), table_w, table_s))
        return out


@dataclass(frozen=True)
class PeriodogramSpectrum(TabulatedSpectrum):
    """The periodogram of one measured stretch (:meth:`MeasuredTrack.periodogram`): a table whose
    points are the stretch's own frequencies, to be integrated on them (:attr:`own_grid_rad_m`)."""

    @property
    def own_grid_rad_m(self) -> np.ndarray:
        """The stretch's own spatial frequencies, rad/m: the points to integrate the periodogram on."""
        return np.asarray(self.spatial_frequency_rad_m)


def _read_csv(path: str | os.PathLike[str], columns: int) -> list[list[float]]:
    try:
        with open(path, encoding="utf-8", newline="") as stream:
            raw = list(csv.reader(stream))
    except FileNotFoundError:
        raise DisturbanceError(f"track file not found: {os.fspath(path)!r}") from None
    except (OSError, UnicodeDecodeError) as error:
        raise DisturbanceError(f"cannot read track file {os.fspath(path)!r}: {error}") from None
    rows = []
    for number, row in enumerate(raw, start=1):
        if not row or row[0].strip().startswith("#"):
            continue
        try:
            values = [float(cell) for cell in row[:columns]]
        except ValueError:
            if number == 1:
                continue  # a header
            raise DisturbanceError(f"{os.fspath(path)!r}, line {number}: {row!r} is not {columns} numbers") from None
        if len(values) != columns or not all(np.isfinite(values)):
            raise DisturbanceError(f"{os.fspath(path)!r}, line {number}: expected {columns} finite numbers")
        rows.append(values)
    if len(rows) < 2:
        raise DisturbanceError(f"{os.fspath(path)!r} holds fewer than two rows of data")
    return rows


#: The bundled track spectra by name (docs/references.md, section 3), in the order help and errors list
#: them: a new spectrum is one entry here, a zero-argument factory whose spectrum's ``name`` is its key
#: (a lower-case name without surrounding blanks, as :func:`track_spectrum` looks it up). The ERRI
#: levels and the FRA classes are those the classes' own tables hold, so a level or class added there
#: is bundled too.
TRACK_SPECTRA: dict[str, Callable[[], TrackSpectrum]] = {
    **{f"erri-{level}": partial(ERRISpectrum, level) for level in ERRISpectrum.A_M_RAD},
    **{f"fra-{track_class}": partial(FRASpectrum, track_class) for track_class in sorted(FRASpectrum.A_CM2_RAD_M)},
    "china": ChineseSpectrum,
}

#: The track every study rides, and designs for, by default (``railcar ride``, ``compare``, ``design``,
#: ``robustness``): ERRI B176's low irregularity, a well-kept high-speed line (docs/references.md, section 3).
DEFAULT_TRACK = "erri-low"

#: Consecutive numbered names (``fra-1``, ``fra-2``, ...) are listed as a range ``fra-1 .. fra-6`` from
#: this many on (two are listed one by one).
_RANGE_FROM = 3
_NUMBERED = re.compile(r"(?P<stem>.*\D)(?P<number>\d+)")


def track_spectrum_names() -> tuple[str, ...]:
    """The names of the bundled track spectra (:data:`TRACK_SPECTRA`, docs/references.md, section 3).

    Returns
    -------
    tuple of str
        The names, in the order of :data:`TRACK_SPECTRA`.
    """
    return tuple(TRACK_SPECTRA)


def _name_items(names: Sequence[str]) -> list[str]:
    """``names`` with each run of at least :data:`_RANGE_FROM` consecutive numbered names of one stem
    (``fra-1``, ``fra-2``, ``fra-3``) shown as a range (``fra-1 .. fra-3``)."""
    items: list[str] = []
    run: list[str] = []  # the numbered names of one stem with consecutive numbers, in the registry's order

    def close() -> None:
        items.extend([f"{run[0]} .. {run[-1]}"] if len(run) >= _RANGE_FROM else run)
        run.clear()

    for name in names:
        match = _NUMBERED.fullmatch(name)
        last = _NUMBERED.fullmatch(run[-1]) if run else None
        if not (match and last and match["stem"] == last["stem"] and int(match["number"]) == int(last["number"]) + 1):
            close()
        if match:
            run.append(name)
        else:
            items.append(name)
    close()
    return items


def track_names_text(files: bool = True) -> str:
    """The bundled track spectra for help and error messages, from :data:`TRACK_SPECTRA`
    (docs/references.md, section 3): ``"erri-low, erri-high, fra-1 .. fra-6, china, or a CSV file"``,
    consecutive numbered names as a range; ``files=False`` leaves out the CSV file
    (``"erri-low, erri-high, fra-1 .. fra-6, china"``).

    Parameters
    ----------
    files : bool, optional
        End the list with "or a CSV file". Default ``True``.

    Returns
    -------
    str
        The names, comma separated.
    """
    items = _name_items(track_spectrum_names())
    if not files:
        return ", ".join(items)
    items.append("a CSV file")
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])}{',' if len(items) > 2 else ''} or {items[-1]}"


def track_spectrum(name: str | os.PathLike[str]) -> TrackSpectrum:
    """A bundled spectrum by its name in :data:`TRACK_SPECTRA` (blanks around it and letter case do not
    matter; the names: :func:`track_names_text`, docs/references.md, section 3), else a CSV table's
    path (:meth:`TabulatedSpectrum.from_csv`).

    Parameters
    ----------
    name : str or os.PathLike
        A bundled spectrum's name (``"erri-low"``, ``"fra-6"``, ``"china"``, ...) or the path of an
        existing CSV spectrum table.

    Returns
    -------
    TrackSpectrum
        The spectrum: a callable of the spatial frequency (rad/m) giving the one-sided PSD,
        m^2/(rad/m), with a ``name``.

    Raises
    ------
    railcar.errors.DisturbanceError
        ``name`` that is not a str or path, names neither a bundled spectrum nor an existing
        file, or a table that cannot be read (:meth:`TabulatedSpectrum.from_csv`).
    """
    if not isinstance(name, str | os.PathLike):
        raise DisturbanceError(f"a track is named by a string (or a CSV file's path), got {shown(name)}")
    name = os.fspath(name)
    factory = TRACK_SPECTRA.get(name.strip().lower())
    if factory is not None:
        return factory()
    if Path(name).exists():
        return TabulatedSpectrum.from_csv(name)
    raise DisturbanceError(f"unknown track {name!r}: use {track_names_text()} (a spectrum table or a measured track)")


def _wavelength_band(band_wavelengths_m: object) -> tuple[float, float]:
    """``(short, long)`` in m, or :class:`~railcar.errors.DisturbanceError` unless two positive
    wavelengths, the shorter first."""
    try:
        short, long = band_wavelengths_m  # type: ignore[misc]
    except (TypeError, ValueError):
        raise DisturbanceError(f"the band must be two wavelengths (short, long) in m, got {shown(band_wavelengths_m)}"
                               ) from None
    short = as_positive("wavelength", short, "m", DisturbanceError)
    long = as_positive("wavelength", long, "m", DisturbanceError)
    if not short < long:
        raise DisturbanceError(f"the band needs the shorter wavelength first, got {band_wavelengths_m!r}")
    return short, long


def _spectrum_values(spectrum: object, grid: np.ndarray) -> np.ndarray:
    """``spectrum(grid)``, or :class:`~railcar.errors.DisturbanceError` unless the spectrum is a function
    giving one finite, non-negative PSD value per frequency."""
    as_callable("spectrum", spectrum, DisturbanceError, "a track spectrum (railcar.excitation.track_spectrum)")
    name = getattr(spectrum, "name", "track")
    values = as_array(f"the {name} spectrum's values", spectrum(grid), DisturbanceError, finite=False)
    if values.shape != grid.shape:
        raise DisturbanceError(f"the {name} spectrum gave shape {values.shape} for {grid.shape} frequencies")
    return values


# --------------------------------------------------------------------------- synthesis
@dataclass(frozen=True)
class TrackIrregularity:
    """One seeded realisation of a spectrum: ``y(x) = sum_k a_k cos(Omega_k x + phi_k)`` over the band
    of wavelengths ``band_wavelengths_m`` (``components`` cosines, log-spaced; amplitudes
    ``sqrt(2 S dOmega)`` so that the rms is the spectrum's over the band).

    Construction sets ``frequencies`` (the ``Omega_k``, rad/m), ``amplitudes`` (the ``a_k``, m)
    and ``phases`` (the ``phi_k``, rad, uniform on [0, 2 pi) from the seed).

    Parameters
    ----------
    spectrum : TrackSpectrum
        The one-sided spatial PSD, m^2/(rad/m), of the spatial frequency in rad/m (for example
        :func:`track_spectrum`'s); finite and non-negative over the band.
    band_wavelengths_m : tuple of (float, float), optional
        The shortest and longest wavelength kept, m, the shorter first. Default
        :data:`DEFAULT_BAND_WAVELENGTHS_M` (3 to 150 m).
    components : int, optional
        The number of cosines, at least 2. Default :data:`DEFAULT_COMPONENTS` (2000).
    seed : int, optional
        The seed of the phases (numpy's ``default_rng``), at least 0. Default 0.

    Raises
    ------
    railcar.errors.DisturbanceError
        A band that is not two positive wavelengths, the shorter first, ``components`` below 2, a
        negative seed, or a spectrum that is not a function giving finite, non-negative values
        over the band.
    """

    spectrum: TrackSpectrum
    band_wavelengths_m: tuple[float, float] = DEFAULT_BAND_WAVELENGTHS_M
    components: int = DEFAULT_COMPONENTS
    seed: int = 0
    frequencies: np.ndarray = field(init=False, repr=False)
    amplitudes: np.ndarray = field(init=False, repr=False)
    phases: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        short, long = _wavelength_band(self.band_wavelengths_m)
        count = as_integer("components", self.components, minimum=2, error=DisturbanceError)
        seed = as_integer("seed", self.seed, minimum=0, error=DisturbanceError)
        edges = np.geomspace(2 * np.pi / long, 2 * np.pi / short, count + 1)
        centres = np.sqrt(edges[:-1] * edges[1:])
        object.__setattr__(self, "frequencies", centres)
        psd = _spectrum_values(self.spectrum, centres)
        if not (np.all(np.isfinite(psd)) and np.all(psd >= 0)):
            raise DisturbanceError(f"the {getattr(self.spectrum, 'name', 'track')} spectrum is not finite and "
                                   f"non-negative over the band {short:g} to {long:g} m")
        object.__setattr__(self, "amplitudes", np.sqrt(2 * psd * np.diff(edges)))
        object.__setattr__(self, "phases", np.random.default_rng(seed).uniform(0, 2 * np.pi, count))
        object.__setattr__(self, "band_wavelengths_m", (short, long))

    @property
    def band_rad_m(self) -> tuple[float, float]:
        """The band as spatial frequencies ``(2 pi / long, 2 pi / short)``, rad/m."""
        return 2 * np.pi / self.band_wavelengths_m[1], 2 * np.pi / self.band_wavelengths_m[0]

    def rms_m(self) -> float:
        """The rms the synthesis holds, ``sqrt(sum a_k^2 / 2)`` (m).

        Returns
        -------
        float
            The rms alignment over the band, m.
        """
        return float(np.sqrt(np.sum(self.amplitudes**2) / 2))

    def value(self, position_m: np.ndarray, derivative: int = 0) -> np.ndarray:
        """``d^k y / dx^k`` at the positions (m): exact, term by term.

        Parameters
        ----------
        position_m : numpy.ndarray or float
            The positions along the track, m.
        derivative : int, optional
            The order ``k`` of the spatial derivative, an integer 0 or more. Default 0: the
            alignment itself.

        Returns
        -------
        numpy.ndarray or float
            The alignment's ``k``-th derivative at each position, m/m^k (m for ``k = 0``), of the
            shape of ``position_m`` (a float for a scalar position).

        Raises
        ------
        railcar.errors.DisturbanceError
            A ``derivative`` that is not an integer 0 or more.
        """
        derivative = as_integer("derivative order", derivative, minimum=0, error=DisturbanceError)
        x = np.atleast_1d(np.asarray(position_m, dtype=float))
        out = np.zeros_like(x)
        scale = self.amplitudes * self.frequencies**derivative
        shift = self.phases + derivative * np.pi / 2  # d/dx cos(w x + p) = w cos(w x + p + pi/2)
        for start in range(0, len(x), 4096):  # in blocks: components x positions at most 8e6 values
            block = x[start:start + 4096]
            out[start:start + 4096] = np.cos(np.outer(block, self.frequencies) + shift) @ scale
        return out if np.ndim(position_m) else out[0]

    def wheelset_signals(self, time_s: np.ndarray, speed_m_s: float, delays_s: Sequence[float],
                         derivative: int = 0) -> np.ndarray:
        """``d^k/dt^k y_t(v (t - tau_j))`` for each wheelset j, ``(N, len(delays))``: the time derivative
        is ``v^k`` times the spatial one.

        Parameters
        ----------
        time_s : numpy.ndarray of shape (N,)
            The times, s.
        speed_m_s : float
            The vehicle's speed ``v``, m/s (positive).
        delays_s : sequence of float
            Each wheelset's delay ``tau_j`` behind the front wheelset, s
            (:func:`railcar.dynamics.wheelset_delays`), in the order of the columns.
        derivative : int, optional
            The order ``k`` of the time derivative. Default 0: the alignment itself.

        Returns
        -------
        numpy.ndarray of shape (N, len(delays_s))
            Column j is the alignment under wheelset j (m) or its ``k``-th time derivative
            (m/s^k).

        Raises
        ------
        railcar.errors.DisturbanceError
            A speed that is not a finite positive number, or a ``derivative`` that is not an
            integer 0 or more.
        """
        speed = as_positive("speed", speed_m_s, "m/s", DisturbanceError)
        derivative = as_integer("derivative order", derivative, minimum=0, error=DisturbanceError)
        t = np.asarray(time_s, dtype=float)
        return np.column_stack([speed**derivative * self.value(speed * (t - tau), derivative) for tau in delays_s])


@dataclass(frozen=True)
class MeasuredTrack:
    """A measured alignment, ``(position [m], alignment [m])`` rows, as a cubic spline: its value and
    derivatives are those of the spline (zero alignment outside the measured stretch).

    Parameters
    ----------
    positions_m : tuple of float
        The measured positions along the track, m: finite and increasing, at least four.
    alignment_m : tuple of float
        The lateral alignment at each position, m: finite, as many as the positions.
    name : str, optional
        The track's name. Default ``"measured"``.

    Raises
    ------
    railcar.errors.DisturbanceError
        Columns that are not finite numbers, not one-dimensional of the same length, fewer than
        four rows, or positions that do not increase.
    """

    positions_m: tuple[float, ...]
    alignment_m: tuple[float, ...]
    name: str = "measured"

    def __post_init__(self) -> None:
        x = as_array("measured track positions", self.positions_m, DisturbanceError)
        y = as_array("measured track alignment", self.alignment_m, DisturbanceError)
        if x.ndim != 1 or x.shape != y.shape or len(x) < 4 or np.any(np.diff(x) <= 0):
            raise DisturbanceError("a measured track needs at least four rows with increasing positions")
        import scipy.interpolate

        object.__setattr__(self, "_spline", scipy.interpolate.CubicSpline(x, y, extrapolate=False))

    @classmethod
    def from_csv(cls, path: str | os.PathLike[str]) -> MeasuredTrack:
        """Read ``position_m,alignment_m`` rows (a header line, blank lines and ``#`` lines are skipped).

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file (UTF-8): the position in m in the first column, the alignment in m in
            the second.

        Returns
        -------
        MeasuredTrack
            The track, named by the file's stem.

        Raises
        ------
        railcar.errors.DisturbanceError
            A file that does not exist or cannot be read, a line (but the first) that is not two
            finite numbers, fewer than two rows, or rows the class refuses.
        """
        rows = _read_csv(path, 2)
        return cls(tuple(r[0] for r in rows), tuple(r[1] for r in rows), name=Path(path).stem)

    def value(self, position_m: np.ndarray, derivative: int = 0) -> np.ndarray:
        """The spline's ``d^k y / dx^k`` at the positions (m), zero outside the measured stretch.

        Parameters
        ----------
        position_m : numpy.ndarray or float
            The positions along the track, m (those of ``positions_m``, not shifted to start at 0).
        derivative : int, optional
            The order ``k`` of the spatial derivative, non-negative (above 3 the cubic spline's
            derivatives are zero). Default 0.

        Returns
        -------
        numpy.ndarray
            The alignment's ``k``-th derivative at each position, m/m^k (m for ``k = 0``), of the
            shape of ``position_m``.

        Raises
        ------
        railcar.errors.DisturbanceError
            A ``derivative`` that is not an integer 0 or more.
        """
        derivative = as_integer("derivative order", derivative, minimum=0, error=DisturbanceError)
        values = self._spline(np.asarray(position_m, dtype=float), derivative)  # type: ignore[attr-defined]
        return np.nan_to_num(values, nan=0.0)

    def periodogram(self, band_wavelengths_m: tuple[float, float] = DEFAULT_BAND_WAVELENGTHS_M,
                    step_m: float = PERIODOGRAM_STEP_M) -> PeriodogramSpectrum:
        """The one-sided spatial PSD of the whole stretch (mean removed, no window, no averaging) at
        its own frequencies ``k 2 pi / length`` inside the band: integrated on those points it holds
        the stretch's mean square in the band exactly (Parseval), and a narrow line stays on its own
        bin, where an averaged (Welch) estimate would spread it over its segments' resolution.
        More than :data:`MAX_PERIODOGRAM_POINTS` bins are merged in groups (power kept). A stretch
        shorter than the band's longest wavelength is refused (:class:`~railcar.errors.DisturbanceError`
        naming both): its spectrum would miss the band's long waves, which carry most of the alignment.

        Parameters
        ----------
        band_wavelengths_m : tuple of (float, float), optional
            The shortest and longest wavelength kept, m, the shorter first. Default
            :data:`DEFAULT_BAND_WAVELENGTHS_M` (3 to 150 m).
        step_m : float, optional
            The grid the spline is sampled on, m (positive). Default :data:`PERIODOGRAM_STEP_M`
            (0.25 m).

        Returns
        -------
        PeriodogramSpectrum
            The periodogram, one-sided, m^2/(rad/m) at the stretch's frequencies in rad/m, named
            as the track.

        Raises
        ------
        railcar.errors.DisturbanceError
            An invalid band or step, a stretch that holds no wavelength of the band, or one
            shorter than the band's longest wavelength.
        """
        import scipy.signal

        short, long = _wavelength_band(band_wavelengths_m)
        step = as_positive("periodogram step", step_m, "m", DisturbanceError)
        count = int(np.floor((self.positions_m[-1] - self.positions_m[0]) / step * (1 + 1e-12))) + 1
        x = self.positions_m[0] + step * np.arange(count)  # both ends: N points for N steps of record
        f, P = scipy.signal.periodogram(self.value(x), fs=1.0 / step, window="boxcar", detrend="constant",
                                        scaling="density")
        omega, S = 2 * np.pi * f, P / (2 * np.pi)  # cycles/m -> rad/m
        keep = (omega >= 2 * np.pi / long * (1 - BAND_EDGE_RTOL)) & (omega <= 2 * np.pi / short * (1 + BAND_EDGE_RTOL))
        omega, S = omega[keep], S[keep]
        longest = count * step  # the wavelength of the first bin: the longest the stretch holds
        group = int(np.ceil(len(omega) / MAX_PERIODOGRAM_POINTS)) if len(omega) else 1
        if group > 1:
            kept = len(omega) // group * group
            omega, S = (values[:kept].reshape(-1, group).mean(axis=1) for values in (omega, S))
        length = self.positions_m[-1] - self.positions_m[0]
        if len(omega) < 2 or not np.any(S > 0):
            raise DisturbanceError(f"the measured track {self.name!r} ({length:g} m) holds no wavelength of the band "
                                   f"{short:g} to {long:g} m")
        if long > longest * (1 + BAND_EDGE_RTOL):
            # its spectrum would be zero from there to the band's end: a ride on it misses the long waves
            raise DisturbanceError(f"the measured track {self.name!r} ({length:g} m) is shorter than the band "
                                   f"{short:g} to {long:g} m reaches: it holds no wavelength above {longest:g} m; "
                                   f"give a stretch of at least {long:g} m or a band up to {longest:g} m")
        floor = np.finfo(float).tiny  # (an exactly zero bin: a table must be positive)
        return PeriodogramSpectrum(tuple(omega), tuple(np.maximum(S, floor)), name=self.name)

    def wheelset_signals(self, time_s: np.ndarray, speed_m_s: float, delays_s: Sequence[float],
                         derivative: int = 0) -> np.ndarray:
        """``d^k/dt^k y(x_0 + v (t - tau_j))`` for each wheelset j: the car enters the stretch at its
        first position ``x_0`` at ``t = 0``; the time derivative is ``v^k`` times the spatial one.

        Parameters
        ----------
        time_s : numpy.ndarray of shape (N,)
            The times, s.
        speed_m_s : float
            The vehicle's speed ``v``, m/s (positive).
        delays_s : sequence of float
            Each wheelset's delay ``tau_j`` behind the front wheelset, s
            (:func:`railcar.dynamics.wheelset_delays`), in the order of the columns.
        derivative : int, optional
            The order ``k`` of the time derivative, non-negative (see :meth:`value`). Default 0:
            the alignment itself.

        Returns
        -------
        numpy.ndarray of shape (N, len(delays_s))
            Column j is the alignment under wheelset j (m) or its ``k``-th time derivative
            (m/s^k); zero outside the measured stretch.

        Raises
        ------
        railcar.errors.DisturbanceError
            A speed that is not a finite positive number, or a ``derivative`` that is not an
            integer 0 or more.
        """
        speed = as_positive("speed", speed_m_s, "m/s", DisturbanceError)
        derivative = as_integer("derivative order", derivative, minimum=0, error=DisturbanceError)
        t = np.asarray(time_s, dtype=float)
        start = self.positions_m[0]
        return np.column_stack([speed**derivative * self.value(start + speed * (t - tau), derivative)
                                for tau in delays_s])


# --------------------------------------------------------------------------- shaping filters
#: The band edges of a shaping filter: second-order Butterworth high- and low-pass sections at half
#: the band's lowest and twice its highest spatial frequency (at most 0.26 dB at the band's ends),
#: so that the filtered track has finite variance and derivatives and matches the spectrum inside.
EDGE_FACTOR = 2.0
#: Poles of the rational fit of a spectrum that is not rational (zeros: one fewer).
DEFAULT_FIT_ORDER = 4


@dataclass(frozen=True)
class ShapingFilter:
    """``H(s) = gain * prod(s - z) / prod(s - p)`` in the spatial Laplace variable (rad/m), driven by
    unit white noise in space: its output's one-sided PSD is ``|H(j Omega)|^2 / pi``.
    ``max_error_db``/``rms_error_db`` compare that with the spectrum over ``band_rad_m``; ``exact``
    says whether the filter is the spectrum itself (times the band edges) or a fit.

    Made by :func:`shaping_filter`.

    Parameters
    ----------
    name : str
        The spectrum's name (``"<name> (design)"`` for a filter without its low edge).
    zeros : numpy.ndarray of shape (zeros,)
        The zeros ``z``, complex, rad/m.
    poles : numpy.ndarray of shape (poles,)
        The poles ``p``, complex, rad/m (at least as many as the zeros).
    gain : float
        The gain of ``H``, in the unit that makes the output's PSD m^2/(rad/m) for unit white
        noise in space.
    band_rad_m : tuple of (float, float)
        The band the error is stated over, lowest and highest spatial frequency, rad/m.
    max_error_db : float
        The largest error of the filter's PSD against the spectrum over the band, dB.
    rms_error_db : float
        The rms error over the band, dB.
    exact : bool
        True when the filter is the spectrum itself times the band edges (ERRI, FRA), False for
        a fit or a filter without its low edge.
    """

    name: str
    zeros: np.ndarray
    poles: np.ndarray
    gain: float
    band_rad_m: tuple[float, float]
    max_error_db: float
    rms_error_db: float
    exact: bool

    @property
    def relative_degree(self) -> int:
        """Poles minus zeros: the filtered track has finite-variance derivatives up to one less."""
        return len(self.poles) - len(self.zeros)

    def response(self, spatial_frequency_rad_m: np.ndarray) -> np.ndarray:
        """The frequency response ``H(j Omega)``.

        Parameters
        ----------
        spatial_frequency_rad_m : numpy.ndarray
            The spatial frequencies ``Omega``, rad/m.

        Returns
        -------
        numpy.ndarray
            ``H(j Omega)``, complex, of the shape of ``spatial_frequency_rad_m``.
        """
        s = 1j * np.asarray(spatial_frequency_rad_m, dtype=float)
        return self.gain * np.prod(s[..., None] - self.zeros, axis=-1) / np.prod(s[..., None] - self.poles, axis=-1)

    def psd(self, spatial_frequency_rad_m: np.ndarray) -> np.ndarray:
        """The output's one-sided PSD ``|H(j Omega)|^2 / pi`` for unit white noise in space.

        Parameters
        ----------
        spatial_frequency_rad_m : numpy.ndarray
            The spatial frequencies ``Omega``, rad/m.

        Returns
        -------
        numpy.ndarray
            The PSD, m^2/(rad/m), of the shape of ``spatial_frequency_rad_m``.
        """
        return np.abs(self.response(spatial_frequency_rad_m)) ** 2 / np.pi

    def temporal_state_space(self, speed_m_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` in time at ``speed_m_s``, driven by unit white noise in time (two-sided
        intensity 1): its output has the temporal one-sided PSD ``S(Omega = w / v) / v`` in
        m^2/(rad/s). (``s_x = s_t / v``; so ``H_t(s) = H_x(s / v) / sqrt(v)``: zeros and poles scale
        by v and the gain by ``v^(poles - zeros) / sqrt(v)``.)

        Parameters
        ----------
        speed_m_s : float
            The vehicle's speed ``v``, m/s (positive).

        Returns
        -------
        tuple of numpy.ndarray
            ``(A, B, C, D)``, real, of shapes ``(n, n)``, ``(n, 1)``, ``(1, n)`` and ``(1, 1)`` with
            ``n`` the number of poles; time in s, the output the alignment in m.

        Raises
        ------
        railcar.errors.DisturbanceError
            A speed that is not a finite positive number.
        """
        import scipy.signal

        v = as_positive("speed", speed_m_s, "m/s", DisturbanceError)
        A, B, C, D = scipy.signal.zpk2ss(self.zeros * v, self.poles * v, self.gain)
        scale = v ** self.relative_degree / np.sqrt(v)
        return np.real(A), np.real(B) * scale, np.real(C), np.real(D) * scale

    def to_dict(self) -> dict[str, Any]:
        """The filter as JSON-ready data.

        Returns
        -------
        dict
            ``name``, ``exact``, ``zeros_rad_m`` and ``poles_rad_m`` (``[real, imaginary]`` pairs,
            rad/m), ``gain``, ``band_rad_m`` (rad/m), ``max_error_db`` and ``rms_error_db`` (dB).
        """
        return {"name": self.name, "exact": self.exact, "zeros_rad_m": [[z.real, z.imag] for z in self.zeros],
                "poles_rad_m": [[p.real, p.imag] for p in self.poles], "gain": self.gain,
                "band_rad_m": list(self.band_rad_m), "max_error_db": self.max_error_db,
                "rms_error_db": self.rms_error_db}


def _butterworth_edges(low: float, high: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Zeros, poles and gain of ``s^2 / (s^2 + sqrt2 a s + a^2) * b^2 / (s^2 + sqrt2 b s + b^2)``
    with ``a = low / EDGE_FACTOR``, ``b = high * EDGE_FACTOR``."""
    a, b = low / EDGE_FACTOR, high * EDGE_FACTOR
    unit = np.exp(1j * np.array([3, 5]) * np.pi / 4)  # the roots of s^2 + sqrt2 s + 1
    return np.zeros(2, dtype=complex), np.concatenate([a * unit, b * unit]), b**2


def shaping_filter(spectrum: TrackSpectrum, band_wavelengths_m: tuple[float, float] = DEFAULT_BAND_WAVELENGTHS_M,
                   order: int = DEFAULT_FIT_ORDER, low_edge: bool = True) -> ShapingFilter:
    """A rational filter with the spectrum over the band, times the band edges (:data:`EDGE_FACTOR`).

    ERRI (``A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))``, core
    ``sqrt(pi A) Omega_c / ((s + Omega_r)(s + Omega_c))``) and FRA (core
    ``sqrt(pi k A) Omega_c / (s (s + Omega_c))``, its pole at zero cancelled by the high-pass) are
    rational and exact. The others get a core of ``order`` real poles and ``order - 1`` real zeros
    fitted by least squares to the log of the spectrum divided by the edges (scipy
    ``least_squares``), so the error stated is the fit's.

    ``low_edge=False`` gives the filter a design for the track uses
    (:mod:`railcar.controllers.track_design`): the low edge's zeros at ``s = 0`` would put a pole of
    its Kalman filter at the origin (a mode that never decays), so the edge's two poles and its zeros
    at the origin are replaced by a real pole at the edge for each zero at the origin the core needs
    (FRA's ``1 / s``: none for the others). The high-frequency behaviour is unchanged, and the error
    stated is against the spectrum over the band as before (``exact`` False: below the band the
    filter is flat where the spectrum's synthesis has no power).

    Parameters
    ----------
    spectrum : TrackSpectrum
        The one-sided spatial PSD, m^2/(rad/m), of the spatial frequency in rad/m; positive and
        finite over the band.
    band_wavelengths_m : tuple of (float, float), optional
        The shortest and longest wavelength of the band, m, the shorter first. Default
        :data:`DEFAULT_BAND_WAVELENGTHS_M` (3 to 150 m).
    order : int, optional
        The number of real poles of a fitted core (``order - 1`` zeros), at least 1; ERRI and FRA
        do not read it. Default :data:`DEFAULT_FIT_ORDER` (4).
    low_edge : bool, optional
        Keep the low band edge's high-pass; ``False`` gives the design filter described above.
        Default ``True``.

    Returns
    -------
    ShapingFilter
        The filter, its error against the spectrum over the band (dB) and whether it is exact.

    Raises
    ------
    railcar.errors.DisturbanceError
        A band that is not two positive wavelengths, the shorter first, an order below 1, or a
        spectrum that is not a function giving positive, finite values over the band.
    """
    short, long = _wavelength_band(band_wavelengths_m)
    order = as_integer("fit order", order, minimum=1, error=DisturbanceError)
    low, high = 2 * np.pi / long, 2 * np.pi / short
    grid = np.geomspace(low, high, 400)
    target = _spectrum_values(spectrum, grid)
    name = getattr(spectrum, "name", "track")
    if np.any(target <= 0) or not np.all(np.isfinite(target)):
        raise DisturbanceError(f"the {name} spectrum is not positive and finite over the band "
                               f"{short:g} to {long:g} m: choose a band inside the spectrum's range")
    edge_zeros, edge_poles, edge_gain = _butterworth_edges(low, high)
    edges = ShapingFilter("edges", edge_zeros, edge_poles, edge_gain, (low, high), 0.0, 0.0, True)
    exact = isinstance(spectrum, ERRISpectrum | FRASpectrum)
    if isinstance(spectrum, ERRISpectrum):
        A = spectrum.A_M_RAD[spectrum.level]
        core_poles = np.array([-spectrum.OMEGA_R, -spectrum.OMEGA_C], dtype=complex)
        core_gain = float(np.sqrt(np.pi * A) * spectrum.OMEGA_C)
        zeros, poles = edge_zeros, np.concatenate([core_poles, edge_poles])
    elif isinstance(spectrum, FRASpectrum):
        A = spectrum.A_CM2_RAD_M[spectrum.track_class] * 1e-4
        core_gain = float(np.sqrt(np.pi * spectrum.K * A) * spectrum.OMEGA_C)
        zeros, poles = edge_zeros[1:], np.concatenate([[-spectrum.OMEGA_C], edge_poles]).astype(complex)
    else:
        wanted = np.log(target) - np.log(np.abs(edges.response(grid)) ** 2)  # the core carries the 1 / pi

        def core_log_psd(params: np.ndarray) -> np.ndarray:
            s = 1j * grid
            log_gain, log_zeros, log_poles = params[0], params[1:order], params[order:]
            H = np.exp(log_gain) * np.prod(s[:, None] + np.exp(log_zeros), axis=1) / np.prod(
                s[:, None] + np.exp(log_poles), axis=1)
            return np.log(np.abs(H) ** 2 / np.pi)

        import scipy.optimize

        fit = None
        for below in (1.0, 10.0, 100.0):  # the first pole at, or a decade or two below, the band
            corners = np.log(np.geomspace(low / below, high, 2 * order - 1))
            start = np.concatenate([[0.0], corners[1::2], corners[0::2]])
            start[0] = 0.5 * np.mean(wanted - core_log_psd(start))
            trial = scipy.optimize.least_squares(lambda p: core_log_psd(p) - wanted, start)
            if fit is None or trial.cost < fit.cost:
                fit = trial
        core_gain = float(np.exp(fit.x[0]))
        zeros = np.concatenate([edge_zeros, -np.exp(fit.x[1:order])]).astype(complex)
        poles = np.concatenate([edge_poles, -np.exp(fit.x[order:])]).astype(complex)
    gain = core_gain * edge_gain
    if not low_edge:
        zeros, poles = _without_low_edge(zeros, poles, low)
        exact = False
        name = f"{name} (design)"
    shaped = ShapingFilter(name, zeros, poles, gain, (low, high), 0.0, 0.0, exact)
    error = _error_db(shaped.psd(grid), target)
    return ShapingFilter(name, zeros, poles, gain, (low, high), float(np.max(np.abs(error))),
                         float(np.sqrt(np.mean(error**2))), exact)


def _without_low_edge(zeros: np.ndarray, poles: np.ndarray, low: float) -> tuple[np.ndarray, np.ndarray]:
    """The low edge's two poles (at ``low / EDGE_FACTOR``) and the zeros at the origin removed, a
    real pole at ``-low / EDGE_FACTOR`` added for each zero at the origin the core keeps (2 minus
    their count): the gain and the high-frequency asymptote unchanged."""
    edge = low / EDGE_FACTOR
    at_origin = np.abs(zeros) == 0.0
    low_edge = np.isclose(np.abs(poles), edge, rtol=1e-12) & (np.abs(poles.imag) > 0)
    if np.count_nonzero(low_edge) != 2:
        raise DisturbanceError(f"the shaping filter's low edge at {edge:.4g} rad/m is not among its poles")
    added = np.full(2 - np.count_nonzero(at_origin), -edge, dtype=complex)
    return zeros[~at_origin], np.concatenate([poles[~low_edge], added])


def _error_db(model: np.ndarray, target: np.ndarray) -> np.ndarray:
    return 10 * np.log10(model / target)
