"""Refusals of railcar.dynamics.plant: unknown input groups are refused alike by every accessor."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.dynamics import build_plant
from railcar.errors import SignalError


@pytest.fixture(scope="module")
def plant(default_vehicle):
    return build_plant(default_vehicle, 83.0, "wheelset")


@pytest.mark.parametrize("method", ["input_matrix", "performance_feedthrough"])
@pytest.mark.parametrize("groups", [("bogus",), ("control", "bogus"), (["control"],), ()],
                         ids=["unknown", "unknown-second", "unhashable", "none"])
def test_an_unknown_input_group_is_a_signal_error(plant, method, groups):
    with pytest.raises(SignalError, match=r"input group"):
        getattr(plant, method)(groups)


def test_the_known_groups_still_stack(plant):
    # the columns are those of the plant's own matrices, side by side in the order asked
    both = plant.performance_feedthrough(("track", "control"))
    np.testing.assert_array_equal(both, np.hstack([plant.D_performance_track, plant.D_performance_control]))
    matrix, names = plant.input_matrix(("disturbance",))
    np.testing.assert_array_equal(matrix, plant.B_disturbance)
    assert names == ("d_1", "d_2", "d_3", "d_4")
