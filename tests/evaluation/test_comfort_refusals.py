"""Refusals of railcar.evaluation.comfort: an unknown weighting, a window that is not positive."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.stats

from railcar.errors import SimulationError
from railcar.evaluation.comfort import WEIGHTINGS, mean_comfort_from_psd, weight_signal


@pytest.mark.parametrize("weighting", ["Wx", "wd", 3, None])
def test_an_unknown_weighting_is_refused_by_name_with_the_known_ones(weighting):
    with pytest.raises(SimulationError, match=r"weighting") as caught:
        weight_signal(np.zeros(16), 0.01, weighting)
    for name in WEIGHTINGS:
        assert name in str(caught.value)


def test_a_weighting_by_name_is_the_weighting_itself():
    signal = np.random.default_rng(1).normal(size=64)
    np.testing.assert_array_equal(weight_signal(signal, 0.01, "Wk"), weight_signal(signal, 0.01, WEIGHTINGS["Wk"]))


@pytest.mark.parametrize("window", [0, 0.0, -5.0, math.nan, math.inf, "5", True])
def test_a_window_that_is_not_a_finite_positive_number_is_refused(window):
    w = np.linspace(0.1, 100.0, 200)
    with pytest.raises(SimulationError, match=r"window"):
        mean_comfort_from_psd(w, np.ones_like(w), window)


def test_the_mean_comfort_of_a_flat_psd_is_the_satterthwaite_percentile():
    # G = 1 on [0.1, 100] rad/s: sigma^2 = 99.9, variance (2 pi / T) 99.9, dof = 2 sigma^4 / variance = T 99.9 / pi
    w = np.linspace(0.1, 100.0, 200)
    window = 5.0
    mean_square = 99.9
    dof = window * mean_square / np.pi
    expected = 6.0 * math.sqrt(mean_square * scipy.stats.chi2.ppf(0.95, dof) / dof)
    assert mean_comfort_from_psd(w, np.ones_like(w), window) == pytest.approx(expected, rel=1e-9)
