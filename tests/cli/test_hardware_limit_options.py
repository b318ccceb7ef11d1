"""Issue 21, item 3: ``--force-rate-limit KN_PER_S``, ``--quantisation M`` and ``--stroke-limit MM``,
the hardware options of every command that runs a controller on hardware: the units converted to SI,
bad values refused in one line (exit 2) naming the option and the value."""

from __future__ import annotations

import json

import pytest

from railcar.cli import main
from railcar.cli.common import HARDWARE_OPTIONS, hardware_from_options
from railcar.controllers import DigitalImplementation
from tests.cli.refusals import refused


def test_the_options_give_the_implementation_in_si():
    values = dict.fromkeys(HARDWARE_OPTIONS) | {"force_rate_limit_kn_s": 800.0, "quantisation_m": 7.63e-7,
                                                "stroke_limit_mm": 30.0}
    implementation = hardware_from_options(values).implementation
    assert implementation.force_rate_limit_n_per_s == pytest.approx(8.0e5, rel=1e-15)
    assert implementation.sensor_quantisation == 7.63e-7
    assert implementation.stroke_limit_m == pytest.approx(0.03, rel=1e-15)
    assert hardware_from_options(dict.fromkeys(HARDWARE_OPTIONS)).implementation == DigitalImplementation()


def test_ride_records_the_options_in_its_hardware(capsys):
    assert main(["ride", "--controllers", "passive", "--no-simulation", "--json", "--force-rate-limit", "800",
                 "--quantisation", "7.63e-7", "--stroke-limit", "30"]) == 0
    hardware = json.loads(capsys.readouterr().out)["hardware"]
    assert hardware["force_rate_limit_n_per_s"] == pytest.approx(8.0e5)
    assert hardware["sensor_quantisation_si"] == 7.63e-7
    assert hardware["stroke_limit_m"] == pytest.approx(0.03)


@pytest.mark.parametrize(("argv", "fragments"), [
    (["--force-rate-limit", "0"], ("--force-rate-limit", "0 kN/s")),
    (["--force-rate-limit", "-100"], ("--force-rate-limit", "-100 kN/s")),
    (["--force-rate-limit", "8e8"], ("--force-rate-limit", "8e+08 kN/s", "above")),
    (["--quantisation", "0"], ("--quantisation", "0 m")),
    (["--quantisation", "0.76"], ("--quantisation", "0.76 m", "um", "7.6e-07")),
    (["--stroke-limit", "0.03"], ("--stroke-limit", "0.03 mm", "is it in m?", "--stroke-limit 30")),
    (["--stroke-limit", "-30"], ("--stroke-limit", "-30 mm")),
    (["--stroke-limit", "nan"], ("--stroke-limit", "nan mm")),
])
def test_bad_values_are_refused_in_one_line(capsys, tmp_path, monkeypatch, argv, fragments):
    monkeypatch.chdir(tmp_path)
    refused(capsys, tmp_path, ["ride", "--controllers", "passive", "--no-simulation", *argv], *fragments)
