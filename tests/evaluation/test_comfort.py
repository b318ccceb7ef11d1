"""Comfort weightings and indices against published table values and hand calculations."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.errors import SimulationError
from railcar.evaluation.comfort import (
    WEIGHTINGS,
    continuous_comfort,
    mean_comfort_from_psd,
    mean_comfort_lateral,
    sperling_rms,
    sperling_weighting,
    sperling_wz,
    weight_signal,
)

FREQUENCIES_HZ = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
#: |W| x 1000 at those frequencies, from the ISO 2631-1 tables as transcribed by an independent
#: implementation (and checked there against the standard's formula).
TABLES = {
    "Wd": (853, 1011, 890, 512, 253, 125),
    "Wk": (418, 482, 531, 967, 1036, 768),
    "Wc": (843, 991, 1012, 1024, 891, 512),
}


@pytest.mark.parametrize("name", sorted(TABLES))
def test_weightings_match_the_tables_within_2_percent(name):
    values = WEIGHTINGS[name].magnitude(np.array(FREQUENCIES_HZ))
    assert np.allclose(values, np.array(TABLES[name]) / 1000, rtol=0.02)


def _sine(amplitude, frequency, duration, dt):
    t = np.arange(0.0, duration, dt)
    return amplitude * np.sin(2 * np.pi * frequency * t)


def test_weighting_a_sinusoid_in_time_scales_it_by_the_table_value():
    """2 Hz through Wd: rms A |Wd(2 Hz)| / sqrt 2 with |Wd(2 Hz)| = 0.890 from the table."""
    signal = _sine(0.3, 2.0, 120.0, 1e-3)
    weighted = weight_signal(signal, 1e-3, "Wd")
    steady = weighted[20_000:]  # after the 0.4 Hz high-pass has settled
    assert np.sqrt(np.mean(steady**2)) == pytest.approx(0.3 * 0.890 / np.sqrt(2), rel=0.01)


@pytest.mark.slow
def test_mean_comfort_of_a_sinusoid_by_hand():
    """Five minutes of 0.1 m/s^2 at 2 Hz: every 5 s rms is 0.1 x 0.890 / sqrt 2, N_MV = 6 times it = 0.378."""
    dt = 1e-3
    weighted = weight_signal(_sine(0.1, 2.0, 310.0, dt), dt, "Wd")[int(10 / dt):]
    assert mean_comfort_lateral(weighted, dt) == pytest.approx(0.3776, rel=0.01)
    cc = continuous_comfort(weighted, dt)
    assert len(cc) == len(weighted) - 5000 + 1
    assert np.allclose(cc, 0.1 * 0.890 / np.sqrt(2), rtol=0.01)


def test_sperling_of_a_sinusoid_by_hand():
    """1 Hz, 0.5 m/s^2, lateral: B_w(1) = 0.588 sqrt(1.9735 / 2.85202) = 0.48913, B_s = 1.25 B_w,
    a_w = 0.5 x 0.61141 / sqrt 2 = 0.21617 m/s^2, Wz = 4.42 a_w^0.3 = 2.7916."""
    assert sperling_weighting(np.array([1.0]), "vertical")[0] == pytest.approx(0.48913, rel=1e-4)
    assert sperling_weighting(np.array([1.0]))[0] == pytest.approx(0.61141, rel=1e-4)
    a_w = sperling_rms(_sine(0.5, 1.0, 100.0, 1e-3), 1e-3)
    assert a_w == pytest.approx(0.21617, rel=0.005)
    assert sperling_wz(a_w) == pytest.approx(2.7916, rel=0.005)


@pytest.mark.slow
def test_mean_comfort_from_a_psd_matches_windows_of_a_gaussian_record():
    """A Gaussian record of known PSD (an oscillator, 1.2 Hz, 10 % damping, driven by white noise,
    exactly sampled): N_MV from its 5 s windows over an hour agrees with the PSD formula (the
    windows' spread included) within 3 % (the 95th percentile of 720 windows scatters by about
    1.5 %); without the spread, 6 sigma, it would be a quarter low."""
    from railcar.lti.stochastic import white_noise_discretisation

    omega, zeta, dt = 2 * np.pi * 1.2, 0.1, 0.01
    A = np.array([[0.0, 1.0], [-omega**2, -2 * zeta * omega]])
    B = np.array([[0.0], [omega**2 * 0.05]])
    Phi, Q = white_noise_discretisation(A, B, dt)
    rng = np.random.default_rng(5)
    steps = int(3600 / dt)
    noise = rng.standard_normal((steps, 2)) @ np.linalg.cholesky(Q).T
    x = np.zeros(2)
    record = np.empty(steps)
    for k in range(steps):
        x = Phi @ x + noise[k]
        record[k] = x[0]
    windows = np.sqrt(np.mean(record.reshape(-1, 500) ** 2, axis=1))
    simulated = 6 * np.percentile(windows, 95)
    w = np.geomspace(1e-2, 1e3, 200_001)
    psd = (omega**2 * 0.05) ** 2 / ((omega**2 - w**2) ** 2 + (2 * zeta * omega * w) ** 2) / np.pi
    assert mean_comfort_from_psd(w, psd) == pytest.approx(simulated, rel=0.03)
    assert 6 * np.sqrt(np.trapezoid(psd, w)) < 0.8 * simulated


def test_comfort_needs_a_full_window():
    with pytest.raises(SimulationError, match="5 s window"):
        mean_comfort_lateral(np.zeros(100), 1e-2)
    with pytest.raises(SimulationError, match="5 s window"):
        continuous_comfort(np.zeros(100), 1e-2)
    with pytest.raises(SimulationError, match="lateral' or 'vertical"):
        sperling_weighting(np.array([1.0]), "sideways")


@pytest.mark.parametrize("name", sorted(WEIGHTINGS))
def test_the_realisation_of_a_weighting_is_its_definition(name):
    weighting = WEIGHTINGS[name]
    f = np.geomspace(0.05, 300.0, 40)
    s = 2j * np.pi * f
    full = np.array([weighting.realization().frequency_response(x)[0, 0] for x in s])
    np.testing.assert_allclose(full, weighting.response(f), rtol=1e-10)
    w1, w2 = 2 * np.pi * weighting.f1, 2 * np.pi * weighting.f2
    band_limits = s**2 / (s**2 + w1 * np.sqrt(2) * s + w1**2) * w2**2 / (s**2 + w2 * np.sqrt(2) * s + w2**2)
    bare = np.array([weighting.realization(band_limits=False).frequency_response(x)[0, 0] for x in s])
    np.testing.assert_allclose(bare * band_limits, weighting.response(f), rtol=1e-10)
