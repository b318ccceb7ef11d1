"""Passive stability versus speed and the critical speed, against an independent computation."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from railcar.dynamics import build_plant, critical_speed, speed_grid
from railcar.dynamics.assembly import DOF_NAMES, N_DOF
from railcar.errors import SpeedError
from railcar.vehicle import VehicleParameters, bundled_vehicle_names
from tests.helpers import independent_critical_speed_of, pencil_max_real

#: The page that states the default and bundled vehicles' critical speeds
GETTING_STARTED = Path(__file__).resolve().parents[2] / "docs" / "getting-started.md"


@pytest.fixture(scope="module")
def independent_critical_speed(default_vehicle):
    return independent_critical_speed_of(default_vehicle)


def test_default_vehicle_stable_at_300_kmh(default_vehicle):
    assert np.max(np.linalg.eigvals(build_plant(default_vehicle, 300 / 3.6).A).real) < 0


@pytest.mark.slow
def test_critical_speed_matches_independent_bisection(default_vehicle, independent_critical_speed):
    result = critical_speed(default_vehicle)
    assert result.speed_m_s == pytest.approx(independent_critical_speed, rel=1e-6)
    # Lightly damped at 300 km/h, unstable not far above: the regime of the paper's experiment.
    assert 300 / 3.6 < result.speed_m_s < 400 / 3.6
    # A Hopf crossing: an oscillatory bogie/wheelset hunting mode of a few hertz.
    assert 2.0 < result.frequency_hz < 8.0
    assert any(name.startswith(("y_b", "y_1", "y_3")) for name in result.mode.dominant_dofs)
    assert abs(result.mode.eigenvalue.real) < 1e-4


@pytest.mark.slow
def test_critical_speed_does_not_depend_on_the_grid(default_vehicle):
    coarse = critical_speed(default_vehicle, 10.0, 150.0, 35.0).speed_m_s
    fine = critical_speed(default_vehicle, 10.0, 150.0, 1.0).speed_m_s
    assert coarse == pytest.approx(fine, rel=1e-7)


@pytest.mark.slow
def test_critical_speed_stated_in_the_getting_started_page(independent_critical_speed):
    text = GETTING_STARTED.read_text(encoding="utf-8")
    match = re.search(r"passive critical speed of the default vehicle is \*\*([\d.]+) m/s\*\* "
                      r"\(([\d.]+) km/h\)", text)
    assert match, "docs/getting-started.md must state the default vehicle's critical speed"
    stated_m_s, stated_kmh = float(match.group(1)), float(match.group(2))
    assert stated_m_s == pytest.approx(independent_critical_speed, abs=0.01)
    assert stated_kmh == pytest.approx(independent_critical_speed * 3.6, abs=0.1)


@pytest.mark.slow
def test_every_bundled_vehicles_critical_speed_in_the_getting_started_page():
    text = GETTING_STARTED.read_text(encoding="utf-8")
    for name in bundled_vehicle_names():
        match = re.search(rf"\| `{name}` \|[^\n]*\| \*\*([\d.]+) m/s\*\* \(([\d.]+) km/h\) \|", text)
        assert match, f"The table of bundled vehicles (docs/getting-started.md) must give the critical speed of {name}"
        independent = independent_critical_speed_of(VehicleParameters.bundled(name))
        assert float(match.group(1)) == pytest.approx(independent, abs=0.01), name
        assert float(match.group(2)) == pytest.approx(independent * 3.6, abs=0.1), name


def test_no_critical_speed_in_a_stable_range(default_vehicle):
    result = critical_speed(default_vehicle, 10.0, 60.0, 10.0)
    assert result.speed_m_s is None and result.mode is None


def test_unstable_at_the_start_of_the_range_finds_the_crossing_below_it(default_vehicle,
                                                                       independent_critical_speed):
    """Asked from 100 m/s, where the car already hunts, the search goes below and finds the true
    crossing (it once reported the lower bound, 100 m/s, as the critical speed)."""
    result = critical_speed(default_vehicle, 100.0, 120.0, 5.0)
    assert result.below_range and not result.unstable_at_start
    assert result.speed_m_s == pytest.approx(independent_critical_speed, rel=1e-6)


def test_unstable_down_to_the_floor_is_said_plainly(default_vehicle):
    """Without secondary vertical springs nothing holds the car body's roll against gravity: it
    falls over at every speed (a real eigenvalue, car body roll), so there is no critical speed."""
    toppling = default_vehicle.replace(K_bz=0.0)
    result = critical_speed(toppling, 100.0, 120.0, 5.0)
    assert result.unstable_at_start and result.speed_m_s is None and result.mode is None
    assert pencil_max_real(toppling, result.searched_from_m_s) > 1.0  # confirmed by the QZ route


def rigid_lateral_translation():
    state = np.zeros(2 * N_DOF)
    state[[i for i, name in enumerate(DOF_NAMES) if name.startswith("y_")]] = 1.0
    return state


@pytest.mark.slow
def test_a_neutral_drift_is_not_taken_for_instability(default_vehicle):
    """No conicity and no gravitational stiffness: nothing holds the car laterally, so a rigid
    lateral translation is an exact eigenvector of eigenvalue zero (checked below), and rounding
    puts the double eigenvalue at +-1e-6 1/s. That is marginal at every speed, not a critical
    speed of 10 km/h, 0 Hz."""
    neutral = default_vehicle.replace(gamma=0.0, F_u=0.0)
    for speed in (10 / 3.6, 50.0, 140.0):
        A = build_plant(neutral, speed).A
        assert np.max(np.abs(A @ rigid_lateral_translation())) < 1e-14 * np.max(np.abs(A))
    result = critical_speed(neutral, 10 / 3.6, 150.0, 2.5)
    assert result.speed_m_s is None and not result.unstable_at_start


@pytest.mark.parametrize("bad", [(10.0, 5.0, 1.0), (10.0, 20.0, 0.0), (-1.0, 20.0, 1.0)])
def test_speed_grid_rejects_bad_ranges(bad):
    with pytest.raises(SpeedError):
        speed_grid(*bad)
