"""``railcar compare --track --design-track --track-duration`` (issue 21, item 5): the ride on the
track in the text, comparison.md and comparison.json; LQG designed for the track by default, for the
paper's force disturbance with ``--design-track paper``."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from railcar.cli import main
from tests.helpers import table_cell as _cell

COMPARE = ["compare", "--controllers", "passive,lqg", "--sensors", "wheelset", "--duration", "0.5",
           "--track-duration", "2", "--quiet"]



def test_compare_rides_the_tracks_of_ride_with_the_same_help(capsys):
    """The one vocabulary: --track and --design-track read as in railcar ride."""
    helps = {}
    for command in ("compare", "ride"):
        assert main([command, "--help"]) == 0
        text = " ".join(capsys.readouterr().out.split())
        helps[command] = text
        assert "--track NAME|FILE the track: erri-low, erri-high" in text
        assert "--design-track NAME|FILE|ridden|paper" in text and "[default: ridden]" in text
    assert "--track-duration" in helps["compare"]
    for option in ("--track NAME|FILE", "--design-track NAME|FILE|ridden|paper"):
        start = [helps[c].index(option) for c in helps]
        assert len({helps[c][i:i + 300].split(" --")[0] for c, i in zip(helps, start, strict=True)}) == 1, option


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    """passive and LQG, designed for the track (the default) with the text and the files; and with
    --design-track paper (JSON). The nonlinear rides: tests/cli/test_compare_nonlinear.py."""
    out = tmp_path_factory.mktemp("compare") / "out"
    runs = []
    for options in (["--out", str(out)], ["--design-track", "paper", "--json"]):
        options = [*options, "--no-nonlinear"]
        stream = io.StringIO()
        with contextlib.redirect_stdout(stream):
            assert main([*COMPARE, *options]) == 0
        runs.append(stream.getvalue())
    return runs[0], json.loads((out / "comparison.json").read_text()), json.loads(runs[1]), \
        (out / "comparison.md").read_text()


@pytest.mark.slow
def test_design_track_paper_and_the_default_give_different_lqg_controllers_and_say_so(compared):
    _, track, paper, _ = compared
    lqg = {data["design_track"]: next(e for e in data["controllers"] if e["case"] == "lqg@wheelset")
           for data in (track, paper)}
    assert lqg["ridden"]["designed_for"] == "erri-low (design)"
    assert lqg["paper"]["designed_for"] == "paper force disturbance"
    assert lqg["ridden"]["controller_order"] != lqg["paper"]["controller_order"]
    assert lqg["ridden"]["spectral_radius"] != lqg["paper"]["spectral_radius"]
    # the passive car is the same reference in both: the same seeded run
    assert track["passive_track_ride"] == paper["passive_track_ride"]


@pytest.mark.slow
def test_the_track_ride_is_in_the_text_the_markdown_and_the_json(compared):
    text, data, _, markdown = compared
    passive_wd = data["passive_track_ride"]["car_lateral_acc_weighted_rms_m_s2"]
    lqg = next(e for e in data["controllers"] if e["case"] == "lqg@wheelset")
    ride = lqg["track_ride"]
    db = 20 * np.log10(passive_wd / ride["car_lateral_acc_weighted_rms_m_s2"])
    assert ride["wd_improvement_db"] == pytest.approx(db, rel=1e-12)
    passive = next(e for e in data["controllers"] if e["case"] == "passive")
    assert passive["track_ride"] == data["passive_track_ride"] and passive["track_ride"]["wd_improvement_db"] == 0
    lines = text.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("on erri-low at 300 km/h, 2 s seeded"))
    assert lines[start + 1].split() == ["controller", "designed", "for", "stable^", "Wd", "dB", "F", "rms", "at",
                                        "limit"]
    row = next(line for line in lines[start:] if line.strip().startswith("lqg@wheelset"))
    assert row.split() == ["lqg@wheelset", "erri-low", "(design)", "yes", _cell(db),
                           _cell(ride["control_force_rms_n"], 1e-3, "kN"),
                           _cell(ride["force_limit_fraction"], 100, "%")]
    assert "noise F^" in text and "^ computed without the force limit" in text
    assert (f"| lqg@wheelset | erri-low (design) | yes | {_cell(db)} | {_cell(ride['control_force_rms_n'], 1e-3)} "
            f"| {_cell(ride['force_limit_fraction'], 100)} |") in markdown
    assert "| noise-induced force rms [N]^ |" in markdown and "^ Computed without the force limit" in markdown
    assert "controllers[].noise_force_rms_n" in data["figures_ignoring_force_limit"]
