"""railcar.lti.fraction where G(s) = 0: the evaluation condition without a division warning."""

from __future__ import annotations

import math

import numpy as np

from railcar.lti.fraction import LeftMatrixFraction


def test_the_evaluation_condition_at_a_zero_of_g_is_infinite():
    # G(s) = s / (1 + s): D_inf = 1, G(0) = 0, so ||D_inf|| / ||G(0)|| is 1 / 0 = inf (every digit of the
    # state-space form's value cancels there); no warning (the suite turns warnings into errors).
    fraction = LeftMatrixFraction(np.array([[[1.0]], [[1.0]]]), np.array([[[0.0]], [[1.0]]]))
    assert math.isinf(fraction.evaluation_condition(0.0))
    # and elsewhere the ratio is |1 + j w| / |j w| at s = j w (here w = 1: sqrt(2))
    assert math.isclose(fraction.evaluation_condition(1j), math.sqrt(2.0), rel_tol=1e-12)


def test_a_strictly_proper_fraction_at_a_zero_of_g_needs_no_cancellation():
    # G(s) = s / (1 + s)^2: D_inf = 0, nothing to cancel; 0 / 0 is taken as 0, not NaN
    fraction = LeftMatrixFraction(np.array([[[1.0]], [[2.0]], [[1.0]]]), np.array([[[0.0]], [[1.0]]]))
    assert fraction.evaluation_condition(0.0) == 0.0
