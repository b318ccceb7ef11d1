"""railcar.excitation.forces.BandLimitedNoise.scaled: a factor that is not a finite number."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railcar.errors import DisturbanceError
from railcar.excitation import BandLimitedNoise


@pytest.mark.parametrize("factor", ["x", None, True, math.nan, math.inf, [2.0]])
def test_a_factor_that_is_not_a_finite_number_is_refused_by_name(factor):
    with pytest.raises(DisturbanceError, match=r"factor"):
        BandLimitedNoise(1.0).scaled(factor)


def test_the_scaled_noise_is_the_same_realisation_times_the_factor():
    noise = BandLimitedNoise(1.0, seed=3)
    t = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose(noise.scaled(-2.5)(t), -2.5 * noise(t), rtol=1e-12, atol=0.0)
