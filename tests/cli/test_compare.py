"""``railcar compare``: its JSON against the library's figures computed directly, and its files."""

from __future__ import annotations

import json

import pytest

from railcar.cli import main
from railcar.controllers import SkyhookDesigner
from railcar.dynamics import build_plant
from railcar.evaluation import DEFAULT_HARDWARE, practical_figures
from railcar.output import COMPARISON_FILES

REQUIRED = ("layout", "stable", "front_wheelset_peak_displacement_m", "car_rms_lateral_acceleration_m_s2",
            "control_force_rms_n", "noise_force_rms_n", "delay_margin_s", "disk_margin", "min_sample_rate_hz",
            "spectral_radius")
#: Keys added by issue 21 (the hardware as built) and issue 20 (the typed performance); none renamed.
ADDED = ("sampled_verdict", "sampled_decay_rate_per_s", "slowest_time_constant_s", "min_decay_rate_per_s",
         "delay_margin_samples", "delay_margin_whole_samples", "continuous_delay_margin_s", "fraction_at_force_limit")


@pytest.mark.slow
def test_compare_json_equals_the_figures_computed_directly(tmp_path, capsys, default_vehicle):
    out = tmp_path / "out"
    assert main(["compare", "--controllers", "passive,skyhook", "--sensors", "wheelset", "--duration", "2",
                 "--no-nonlinear", "--json", "--out", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert sorted(p.name for p in out.iterdir()) == sorted(COMPARISON_FILES)
    entries = {entry["controller"]: entry for entry in data["controllers"]}
    for entry in entries.values():
        assert all(key in entry for key in REQUIRED + ADDED), sorted(set(REQUIRED + ADDED) - set(entry))
    direct = practical_figures(SkyhookDesigner().design(build_plant(default_vehicle, 300 / 3.6, "wheelset")),
                               DEFAULT_HARDWARE, duration_s=2.0)
    skyhook = entries["skyhook"]
    assert skyhook["stable"] is direct.sampled_stable is True
    assert skyhook["spectral_radius"] == pytest.approx(direct.spectral_radius, rel=1e-12)
    assert skyhook["noise_force_rms_n"] == pytest.approx(direct.noise_force_rms_n, rel=1e-9)
    assert skyhook["delay_margin_s"] == pytest.approx(direct.delay_margin_s, rel=1e-9)
    assert skyhook["front_wheelset_peak_displacement_m"] == pytest.approx(
        direct.performance.front_wheelset_peak_displacement_m, rel=1e-9)
    assert skyhook["sampled_verdict"] == direct.sampled_verdict == "stable"
    assert skyhook["delay_margin_samples"] == pytest.approx(direct.delay_margin_samples, rel=1e-9)
    assert skyhook["slowest_time_constant_s"] == pytest.approx(direct.slowest_time_constant_s, rel=1e-9)
    assert entries["passive"]["control_force_rms_n"] == 0.0
    assert entries["passive"]["front_wheelset_peak_displacement_m"] == pytest.approx(5e-3, rel=1e-6)
    table = (out / "comparison.md").read_text()
    assert "| skyhook@wheelset | yes |" in table
    assert f"{skyhook['front_wheelset_peak_displacement_m'] * 1e3:.3g}" in table
