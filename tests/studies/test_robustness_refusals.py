"""railcar.studies.robustness.RobustnessConfig: one speed given as a number."""

from __future__ import annotations

import pytest

from railcar.errors import ExperimentError, SpeedError
from railcar.studies.robustness import RobustnessConfig

QUICK = {"samples": 1, "controllers": ("passive",), "design_track": "paper"}


def test_one_speed_given_as_a_number_is_a_one_speed_sweep():
    config = RobustnessConfig(speeds_m_s=83.0, **QUICK)
    assert config.speeds_m_s == (83.0,)
    assert config == RobustnessConfig(speeds_m_s=(83.0,), **QUICK)


@pytest.mark.parametrize(("speeds", "error"), [((), ExperimentError), ("83", SpeedError), (0.0, SpeedError)])
def test_bad_speeds_are_refused_by_name(speeds, error):
    with pytest.raises(error, match=r"speed"):
        RobustnessConfig(speeds_m_s=speeds, **QUICK)
