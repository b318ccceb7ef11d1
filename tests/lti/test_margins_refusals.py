"""Refusals of railcar.lti.margins: a frequency grid that is not positive, finite and strictly ascending."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.errors import ValidationError
from railcar.lti import delay_margin, disk_margin, loop_at_a_time, scalar_margins


def _loop(w):
    return np.array([[2.0 / ((1j * w) * (1j * w + 1))]])  # L(s) = 2 / (s (s + 1))


GRID = np.logspace(-2, 2, 400)


def test_the_delay_margin_on_an_ascending_grid_is_the_analytic_one():
    # |L(j w_c)| = 1: w_c^4 + w_c^2 = 4, w_c^2 = (sqrt(17) - 1) / 2; tau = (pi / 2 - arctan w_c) / w_c
    crossover = np.sqrt((np.sqrt(17.0) - 1.0) / 2.0)
    tau, where = delay_margin(_loop, GRID)
    assert where == pytest.approx(crossover, rel=1e-9)
    assert tau == pytest.approx((np.pi / 2 - np.arctan(crossover)) / crossover, rel=1e-8)


@pytest.mark.parametrize("grid", [GRID[::-1], np.array([1.0, 2.0, 2.0, 3.0]), np.array([1.0, 3.0, 2.0]),
                                  np.array([1.0, np.inf]), np.array([0.0, 1.0])],
                         ids=["descending", "repeated", "unsorted", "infinite", "zero"])
@pytest.mark.parametrize("margin", [delay_margin, disk_margin, loop_at_a_time,
                                    lambda response, grid: scalar_margins(lambda w: response(w)[0, 0], grid)],
                         ids=["delay", "disk", "loop_at_a_time", "scalar"])
def test_a_grid_that_is_not_strictly_ascending_positive_and_finite_is_refused(margin, grid):
    with pytest.raises(ValidationError, match=r"frequencies"):
        margin(_loop, grid)
