"""``railcar ride`` (issue 21, item 5): the text table shows the seeded simulation through the
hardware beside the stationary figures (which ignore the force limit, and are marked so), and the
JSON names the figures that ignore the limit: they are those the limit does not change."""

from __future__ import annotations

import json

import numpy as np
import pytest

from railcar.cli import main
from tests.helpers import table_cell as _cell

RIDE = ["ride", "--controllers", "passive,skyhook", "--sensors", "wheelset", "--duration", "2", "--quiet"]



@pytest.fixture(scope="module")
def rides(tmp_path_factory):
    """The ride with the default 10 kN limit (text, and ride.json) and with a 300 N limit (JSON)."""
    import contextlib
    import io

    out = tmp_path_factory.mktemp("ride") / "out"
    runs = []
    for options in (["--out", str(out)], ["--force-limit", "300", "--json"]):
        stream = io.StringIO()
        with contextlib.redirect_stdout(stream):  # (the passive car's flange warning goes to stderr)
            assert main([*RIDE, *options]) == 0
        runs.append(stream.getvalue())
    return runs[0], json.loads((out / "ride.json").read_text()), json.loads(runs[1]), (out / "ride.md").read_text()


@pytest.mark.slow
def test_the_text_shows_the_simulated_columns(rides):
    text, data, _, _ = rides
    header = next(line for line in text.splitlines() if line.strip().startswith("controller"))
    stationary, simulated = header.split(" | ")
    assert "F rms^" in stationary and "Wd rms^" in stationary and "Wz^" in stationary
    assert simulated.split() == ["Wd", "dB", "F", "rms", "at", "limit"]
    entries = {e["controller"]: e for e in data["controllers"]}
    passive, skyhook = (entries[name]["simulation"] for name in ("passive", "skyhook@wheelset"))
    db = 20 * np.log10(passive["car_lateral_acc_weighted_rms_m_s2"] / skyhook["car_lateral_acc_weighted_rms_m_s2"])
    row = next(line for line in text.splitlines() if line.strip().startswith("skyhook@wheelset"))
    assert row.split(" | ")[1].split() == [_cell(db), _cell(skyhook["control_force_rms_n"], 1e-3, "kN"),
                                           _cell(skyhook["force_limit_fraction"], 100, "%")]
    assert row.split(" | ")[0].split()[-1] == _cell(entries["skyhook@wheelset"]["control_force_rms_n"], 1e-3, "kN")
    assert "^ computed without the force limit" in text


@pytest.mark.slow
def test_the_json_names_the_figures_that_ignore_the_limit_and_the_limit_does_not_change_them(rides):
    _, strong, weak, markdown = rides
    listed = strong["figures_ignoring_force_limit"]
    assert listed == weak["figures_ignoring_force_limit"]
    assert "controllers[].control_force_rms_n" in listed and "controllers[].wz_lateral" in listed
    for path in listed:
        group, key = path.split("[].")
        for a, b in zip(strong[group], weak[group], strict=True):
            assert key in a, path
            assert a[key] == b[key], path
    for group in ("controllers", "equal_force"):
        assert strong[group] and all(f"{group}[].{key}" in listed for key in ("stable", "wz_lateral", "n_mv"))
    # the simulation has the limit, and is not listed: 300 N changes it
    assert not any(path.endswith((".simulation", ".simulated_wd_improvement_db")) for path in listed)
    active = next(e for e in strong["controllers"] if e["controller"] == "skyhook@wheelset")
    limited = next(e for e in weak["controllers"] if e["controller"] == "skyhook@wheelset")
    assert limited["simulation"]["control_force_rms_n"] < active["simulation"]["control_force_rms_n"]
    assert limited["simulated_wd_improvement_db"] != active["simulated_wd_improvement_db"]
    assert "| force rms [kN]^ |" in markdown and "^ Computed without the force limit" in markdown
