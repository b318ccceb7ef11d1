"""Issue 21, defect 6 in the studies: a sampled loop is stable only when its slowest mode decays at
MIN_DECAY_RATE_PER_S or faster, in ``railcar compare`` (its rows and its trade-off against the
sample rate) and in the robustness sweep's fraction of sampled-stable vehicles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railcar.controllers import DigitalImplementation, PassiveDesigner, SkyhookDesigner
from railcar.controllers.base import MIN_DECAY_RATE_PER_S
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator
from railcar.evaluation import DEFAULT_HARDWARE, Hardware, practical_figures
from railcar.studies.compare import ComparisonEntry, rate_trade_off
from railcar.studies.robustness import RobustnessConfig, RowTally
from railcar.units import m_s_to_kmh

SPEED = 300 / 3.6


@pytest.fixture(scope="module")
def actuated(default_vehicle):
    return build_plant(default_vehicle, SPEED, "wheelset", Actuator(20.0))


def slowest_decay(plant) -> float:
    """The passive car's slowest decay rate (1/s), from the plant's eigenvalues."""
    return -float(np.max(np.linalg.eigvals(plant.A).real))


def test_a_too_slow_loop_is_not_stable_in_the_comparison(actuated):
    """The passive car with a decay limit above its slowest pole's: the row says "too slow", not
    stable, with the time constant; the keys of ``railcar compare --json`` are all still there."""
    decay = slowest_decay(actuated)
    passive = PassiveDesigner().design(actuated)
    figures = practical_figures(passive, DEFAULT_HARDWARE, plant=actuated, duration_s=0.2, rate_search=False,
                                min_decay_rate_per_s=1.5 * decay)
    row = ComparisonEntry("passive", "passive", "wheelset", passive, figures).to_dict()
    assert row["stable"] is False and row["sampled_verdict"] == "too slow"
    assert row["slowest_time_constant_s"] == pytest.approx(1.0 / decay, rel=1e-9)
    assert row["sampled_decay_rate_per_s"] == pytest.approx(decay, rel=1e-9)
    assert row["min_decay_rate_per_s"] == 1.5 * decay
    for key in ("front_wheelset_peak_displacement_m", "front_wheelset_rms_displacement_m",
                "car_rms_lateral_acceleration_m_s2", "control_force_rms_n", "peak_control_force_n",
                "force_limit_reached", "fraction_at_force_limit", "noise_force_rms_n", "delay_margin_s",
                "delay_margin_samples", "continuous_delay_margin_s", "disk_margin", "disk_phase_margin_deg",
                "loop_at_a_time", "min_sample_rate_hz", "spectral_radius", "continuous_stable", "note"):
        assert key in row, key
    assert row["front_wheelset_peak_displacement_m"] is None  # no performance run for a loop that is not stable


def test_the_rate_trade_off_asks_for_the_decay(actuated):
    """Skyhook's sampled loop at 1 kHz decays at -ln(rho) / h; with a limit above that rate the trade-off
    calls it not stable and gives no ratios, with one below it stable."""
    from railcar.controllers import sampled_loop

    skyhook = SkyhookDesigner().design(actuated.with_actuator(None))
    radius = sampled_loop(skyhook, DEFAULT_HARDWARE.implementation, actuated).spectral_radius
    decay = -math.log(radius) * 1000.0
    for factor, stable in ((0.9, True), (1.1, False)):
        points = rate_trade_off(skyhook, actuated, DEFAULT_HARDWARE, rates_hz=(1000.0,),
                                min_decay_rate_per_s=factor * decay)
        assert points[0]["stable"] is stable
        assert (points[0]["displacement_rms_ratio"] is not None) is stable


def test_the_robustness_sweep_counts_a_too_slow_sampled_loop_as_not_stable():
    """Rows with sampled spectral radii at 1 kHz: 0.99 (decays at 10/s), exp(-0.1 h) (exactly the
    limit), 0.999999 (0.001/s: too slow) and 1.01 (unstable): half are sampled-stable."""
    config = RobustnessConfig(samples=4, controllers=("skyhook",), worst_case=False, critical_speeds=False,
                              stability_map=False,
                              hardware=Hardware(implementation=DigitalImplementation(1000.0)))
    speed, name = m_s_to_kmh(config.speeds_m_s[0]), config.controllers[0]
    radii = [0.99, math.exp(-MIN_DECAY_RATE_PER_S * 1e-3), 0.999999, 1.01]
    decays = [-math.log(r) * 1000.0 for r in radii]
    assert [d >= MIN_DECAY_RATE_PER_S * (1 - 1e-12) for d in decays] == [True, True, False, False]
    rows = [{"sample": i, "controller": name, "speed_km_h": speed, "stable": True,
             "max_real_eigenvalue_per_s": -1.0, "sampled_spectral_radius": r} for i, r in enumerate(radii)]
    summary = RowTally(config, iter(rows)).summary(name, speed)
    assert summary["fraction_sampled_stable"] == 0.5
