"""Track alignment spectra, their synthesis and their shaping filters, against published values
(docs/references.md, section 3, cross-checked by a second source) and against their own definitions."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from railcar.errors import DisturbanceError
from railcar.excitation.track import (
    ChineseSpectrum,
    ERRISpectrum,
    FRASpectrum,
    MeasuredTrack,
    TabulatedSpectrum,
    TrackIrregularity,
    shaping_filter,
    track_spectrum,
)


@pytest.mark.parametrize("cycles_m,expected", [(0.02, 2.3194e-4), (0.1, 6.1608e-6), (0.2, 7.333e-7)])
def test_erri_high_matches_the_tabulated_values(cycles_m, expected):
    """2 pi S in m^2 per cycle/m, as a commercial simulation package's manual tabulates it."""
    value = 2 * np.pi * ERRISpectrum("high")(np.array([2 * np.pi * cycles_m]))[0]
    assert value == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("level,rms_mm", [("low", 2.08), ("high", 3.53)])
def test_erri_rms_over_3_to_150_m(level, rms_mm):
    spectrum = ERRISpectrum(level)
    variance, _ = scipy.integrate.quad(lambda w: spectrum(np.array([w]))[0], 2 * np.pi / 150, 2 * np.pi / 3)
    assert np.sqrt(variance) * 1e3 == pytest.approx(rms_mm, rel=0.01)
    assert TrackIrregularity(spectrum).rms_m() * 1e3 == pytest.approx(rms_mm, rel=0.01)


def test_fra_class_6_by_hand():
    """k A Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)) at 0.1 rad/m, A = 0.0339 cm^2 rad/m = 3.39e-6 m^2 rad/m."""
    by_hand = 0.25 * 3.39e-6 * 0.8245**2 / (0.1**2 * (0.1**2 + 0.8245**2))
    assert FRASpectrum(6)(np.array([0.1]))[0] == pytest.approx(by_hand, rel=1e-12)
    assert FRASpectrum(1)(np.array([0.1]))[0] / FRASpectrum(6)(np.array([0.1]))[0] == pytest.approx(3.3634 / 0.0339)


def test_chinese_pieces_meet_at_their_breakpoints():
    """The published piecewise fit (TB/T 3352-2014) is continuous to within 3 % at its breakpoints:
    a check of the transcribed constants, which were fitted independently per piece."""
    spectrum = ChineseSpectrum()
    for k, n in enumerate(spectrum.BREAKS):
        left = spectrum.A[k] / n ** spectrum.K[k]
        right = spectrum.A[k + 1] / n ** spectrum.K[k + 1]
        assert left == pytest.approx(right, rel=0.03)
    # units: mm^2/(cycle/m) at n = 0.1 cycle/m -> m^2/(rad/m)
    expected = 1.1047e-2 / 0.1**1.5354 * 1e-6 / (2 * np.pi)
    assert spectrum(np.array([2 * np.pi * 0.1]))[0] == pytest.approx(expected, rel=1e-12)


@pytest.mark.slow
def test_synthesis_has_the_spectrum_inside_its_band():
    """Welch's PSD of a 36 km synthesis (0.5 m grid, 1200 m Hann segments, half overlapping: some
    60 averages, about 13 % scatter per bin) averaged over bands of a ratio 1.35 (at least 3 bins
    each) matches the spectrum within 8 %."""
    spectrum = ERRISpectrum("low")
    track = TrackIrregularity(spectrum, seed=7)
    step = 0.5
    x = np.arange(0.0, 36_000.0, step)
    f, S = scipy.signal.welch(track.value(x), fs=1 / step, nperseg=int(1200 / step))
    omega, estimate = 2 * np.pi * f, S / (2 * np.pi)
    low, high = track.band_rad_m
    edges = np.geomspace(low * 1.3, high / 1.3, 14)
    for a, b in itertools.pairwise(edges):
        inside = (omega >= a) & (omega < b)
        assert inside.sum() >= 3
        ratio = estimate[inside].mean() / spectrum(omega[inside]).mean()
        assert ratio == pytest.approx(1.0, abs=0.08), (a, b)


@pytest.mark.slow
def test_synthesis_is_seeded_and_its_derivatives_are_exact():
    spectrum = track_spectrum("erri-high")
    one, again, other = (TrackIrregularity(spectrum, components=400, seed=s) for s in (1, 1, 2))
    x = np.linspace(0.0, 500.0, 2001)
    assert np.array_equal(one.value(x), again.value(x)) and not np.allclose(one.value(x), other.value(x))
    h = 1e-3
    for order in (1, 2, 3):
        difference = (one.value(x + h, order - 1) - one.value(x - h, order - 1)) / (2 * h)
        assert np.max(np.abs(one.value(x, order) - difference)) <= 1e-5 * np.max(np.abs(difference))
    speed, delays = 80.0, [0.0, 0.1]
    time = np.linspace(0.0, 2.0, 101)
    rates = one.wheelset_signals(time, speed, delays, derivative=1)
    assert np.allclose(rates[:, 1], speed * one.value(speed * (time - 0.1), 1))


def test_measured_track_from_a_csv(tmp_path):
    x = np.arange(0.0, 400.0, 0.5)
    y = 1e-3 * np.sin(2 * np.pi * x / 40.0)
    path = tmp_path / "track.csv"
    path.write_text("position_m,alignment_m\n" + "\n".join(f"{a},{b}" for a, b in zip(x, y, strict=True)))
    track = MeasuredTrack.from_csv(path)
    probe = np.linspace(10.0, 390.0, 50)
    assert np.allclose(track.value(probe), 1e-3 * np.sin(2 * np.pi * probe / 40.0), atol=1e-8)
    slope = 1e-3 * 2 * np.pi / 40.0 * np.cos(2 * np.pi * probe / 40.0)
    assert np.allclose(track.value(probe, 1), slope, atol=1e-3 * np.max(np.abs(slope)))
    assert track.value(np.array([-5.0, 500.0])).tolist() == [0.0, 0.0]  # off the measured stretch


@pytest.mark.parametrize("name,exact,limit_db", [("erri-low", True, 0.3), ("erri-high", True, 0.3),
                                                  ("fra-1", True, 0.3), ("fra-6", True, 0.3), ("china", False, 1.0)])
@pytest.mark.slow
def test_shaping_filters_and_their_stated_error(name, exact, limit_db):
    spectrum = track_spectrum(name)
    shaped = shaping_filter(spectrum)
    assert shaped.exact == exact and shaped.max_error_db <= limit_db
    low, high = shaped.band_rad_m
    grid = np.geomspace(low, high, 999)
    error = 10 * np.log10(shaped.psd(grid) / spectrum(grid))
    assert np.max(np.abs(error)) <= shaped.max_error_db + 0.05  # the stated error is the error
    assert shaped.relative_degree >= 3 and np.all(shaped.poles.real < 0)
    # in time at a speed: H_t(s) = H_x(s / v) / sqrt(v), one-sided PSD S(w / v) / v
    speed = 83.0
    A, B, C, D = shaped.temporal_state_space(speed)
    for w in (3.0, 30.0, 150.0):
        H = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
        assert abs(H[0, 0]) ** 2 / np.pi == pytest.approx(shaped.psd(np.array([w / speed]))[0] / speed, rel=1e-9)


def test_a_table_is_interpolated_log_log(tmp_path):
    table = TabulatedSpectrum((0.1, 1.0), (1e-4, 1e-8))
    assert table(np.array([np.sqrt(0.1)]))[0] == pytest.approx(1e-6)
    assert table(np.array([0.05, 2.0])).tolist() == [0.0, 0.0]
    path = tmp_path / "spectrum.csv"
    path.write_text("spatial_frequency_rad_m,psd_m2_per_rad_m\n0.1,1e-4\n1.0,1e-8\n")
    assert TabulatedSpectrum.from_csv(path)(np.array([0.3]))[0] == pytest.approx(table(np.array([0.3]))[0])


@pytest.mark.parametrize("make,match", [
    (lambda: track_spectrum("erri-medium"), "unknown track"),
    (lambda: FRASpectrum(7), "1 to 6"),
    (lambda: TrackIrregularity(ERRISpectrum(), band_wavelengths_m=(150.0, 3.0)), "shorter wavelength first"),
    (lambda: TabulatedSpectrum((0.1, 1.0), (1e-4, -1.0)), "positive"),
    (lambda: TabulatedSpectrum((1.0, 0.1), (1e-4, 1e-5)), "increase"),
    (lambda: ERRISpectrum("medium"), "low' or 'high"),
])
def test_bad_track_input_says_what_is_wrong(make, match):
    with pytest.raises(DisturbanceError, match=match):
        make()


def test_bad_track_files_say_where(tmp_path):
    missing = tmp_path / "missing.csv"
    with pytest.raises(DisturbanceError, match="not found"):
        MeasuredTrack.from_csv(missing)
    bad = tmp_path / "bad.csv"
    bad.write_text("position_m,alignment_m\n0,0\n1,x\n2,0\n3,0\n")
    with pytest.raises(DisturbanceError, match="line 3"):
        MeasuredTrack.from_csv(bad)


# --------------------------------------------------------------------------- a measured track's periodogram
def _multisine(length_m: float = 2000.0, step_m: float = 0.25):
    x = np.arange(0.0, length_m, step_m)
    wavelengths, amplitudes = np.array([7.0, 16.0, 42.0]), np.array([0.4e-3, 0.8e-3, 1.5e-3])
    y = sum(a * np.sin(2 * np.pi * x / w + k) for k, (a, w) in enumerate(zip(amplitudes, wavelengths, strict=True)))
    return MeasuredTrack(tuple(x), tuple(y)), x, y


def test_the_periodogram_holds_the_mean_square_of_the_stretch_exactly():
    """Parseval: over every bin but the mean (band from the Nyquist wavelength to the whole length),
    the periodogram's rectangle sum is the variance of the samples it was taken from."""
    from railcar.excitation.track import PERIODOGRAM_STEP_M

    track, x, _ = _multisine(length_m=2001.0)  # no line on a bin: leakage everywhere
    spectrum = track.periodogram((2 * PERIODOGRAM_STEP_M, len(x) * PERIODOGRAM_STEP_M))
    omega, S = spectrum.own_grid_rad_m, np.asarray(spectrum.psd_m2_per_rad_m)
    spacing = 2 * np.pi / (len(x) * PERIODOGRAM_STEP_M)
    assert np.allclose(np.diff(omega), spacing, rtol=1e-9)
    samples = track.value(x[0] + PERIODOGRAM_STEP_M * np.arange(len(x)))
    assert np.sum(S) * spacing == pytest.approx(np.var(samples), rel=1e-9)


def test_a_line_of_the_track_stays_on_its_bin():
    """A wavelength that fits the stretch a whole number of times puts all its power on one bin (the
    others fit too: a line off the grid leaks amplitude into every bin, falling only as 1/distance)."""
    track, _, _ = _multisine(length_m=2016.0)  # 2016 m = 288 x 7 m = 126 x 16 m = 48 x 42 m
    spectrum = track.periodogram((10.0, 30.0))
    omega, S = spectrum.own_grid_rad_m, np.asarray(spectrum.psd_m2_per_rad_m)
    spacing = omega[1] - omega[0]
    line = int(np.argmin(np.abs(omega - 2 * np.pi / 16.0)))
    assert S[line] * spacing == pytest.approx(0.8e-3**2 / 2, rel=1e-3)  # the mean square of the sine
    assert np.sum(np.delete(S, line)) * spacing < 1e-3 * S[line] * spacing


def test_more_bins_than_kept_are_merged_with_their_power(monkeypatch):
    from railcar.excitation import track as module

    track, _, _ = _multisine()
    full = track.periodogram((3.0, 150.0))
    monkeypatch.setattr(module, "MAX_PERIODOGRAM_POINTS", 50)
    merged = track.periodogram((3.0, 150.0))
    assert len(merged.own_grid_rad_m) <= 50
    group = int(np.ceil(len(full.own_grid_rad_m) / 50))
    kept = len(full.own_grid_rad_m) // group * group
    spacing = full.own_grid_rad_m[1] - full.own_grid_rad_m[0]
    assert np.sum(merged.psd_m2_per_rad_m) * group * spacing == pytest.approx(
        np.sum(full.psd_m2_per_rad_m[:kept]) * spacing, rel=1e-12)


def test_a_stretch_shorter_than_the_band_is_refused_by_name():
    track = MeasuredTrack((0.0, 1.0, 2.0, 3.0, 4.0), (0.0, 1e-3, 0.0, -1e-3, 0.0), name="short")
    with pytest.raises(DisturbanceError, match=r"'short' .* holds no wavelength of the band 3 to 150 m"):
        track.periodogram((3.0, 150.0))


@pytest.mark.parametrize("name,limit_db", [("erri-low", 0.3), ("fra-6", 1.0),
                                            pytest.param("china", 1.3, marks=pytest.mark.slow)])
def test_the_design_filter_has_no_zero_at_the_origin_and_the_spectrum_in_the_band(name, limit_db):
    spectrum = track_spectrum(name)
    full, design = shaping_filter(spectrum), shaping_filter(spectrum, low_edge=False)
    assert not np.any(np.abs(design.zeros) == 0.0) and np.all(design.poles.real < 0)
    assert not design.exact and design.relative_degree >= 3
    low, high = design.band_rad_m
    grid = np.geomspace(low, high, 999)
    error = 10 * np.log10(design.psd(grid) / spectrum(grid))
    assert np.max(np.abs(error)) <= limit_db and design.max_error_db == pytest.approx(np.max(np.abs(error)), abs=0.05)
    # the low edge's factor s^2 / (s^2 + sqrt2 a s + a^2) is 1 - O((a / w)^2) at the band's top
    a = low / 2.0
    top = np.array([high])
    assert design.psd(top)[0] / full.psd(top)[0] == pytest.approx(1.0, abs=4 * (a / high) ** 2)
