"""railcar.excitation.track: a derivative order that is not an integer 0 or more."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.errors import DisturbanceError
from railcar.excitation.track import MeasuredTrack, TrackIrregularity, track_spectrum

POSITIONS = np.arange(20.0)


@pytest.fixture(scope="module", params=["synthesised", "measured"])
def track(request):
    if request.param == "synthesised":
        return TrackIrregularity(track_spectrum("erri-low"))
    return MeasuredTrack(tuple(POSITIONS), tuple(1e-3 * np.sin(POSITIONS)))


@pytest.mark.parametrize("order", [-1, 1.0, "1", True, None])
def test_a_derivative_order_that_is_not_an_integer_0_or_more_is_refused(track, order):
    with pytest.raises(DisturbanceError, match=r"derivative"):
        track.value(np.array([1.0, 2.0]), order)
    with pytest.raises(DisturbanceError, match=r"derivative"):
        track.wheelset_signals(np.array([0.0, 0.1]), 10.0, [0.0, 0.5], order)


def test_the_first_derivative_of_the_synthesised_track_is_its_slope():
    # a central difference of the alignment against the exact term-by-term derivative
    track = TrackIrregularity(track_spectrum("erri-low"))
    x, h = np.array([3.0, 7.0]), 1e-4
    slope = (track.value(x + h) - track.value(x - h)) / (2 * h)
    np.testing.assert_allclose(track.value(x, 1), slope, rtol=1e-5)
