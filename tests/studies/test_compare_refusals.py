"""railcar.studies.compare.ComparisonConfig: a track that is not a name or a file."""

from __future__ import annotations

import pytest

from railcar.errors import ExperimentError
from railcar.studies.compare import ComparisonConfig


@pytest.mark.parametrize("track", [3, None, b"erri-low"])
def test_a_track_that_is_not_a_name_or_a_file_is_refused_by_name(track):
    with pytest.raises(ExperimentError, match=r"track") as caught:
        ComparisonConfig(track=track)
    assert repr(track) in str(caught.value)
