"""Issue 20, item 1: copies made one.

a. The paper's disturbance band is one object, below both stages that use it (the excitation's
   disturbance signal and the constrained sliding-manifold design's cost, the LQG estimator's noise).
b. Every time grid railcar simulates on is :func:`railcar.lti.time_grid`'s (one formula).
c. The study commands (compare, ride, hunting, reproduce) run through one helper,
   :func:`railcar.cli.common.run_study`, and print and write exactly what the library's own sequence
   gives.
"""

from __future__ import annotations

import contextlib
import io
import json
import math

import numpy as np
import pytest

from railcar.cli import main
from railcar.controllers import DigitalImplementation, PassiveController, simulate_digital_loop
from railcar.dynamics import build_plant
from railcar.errors import DigitalImplementationError, ExperimentError, ModelRangeWarning, SimulationError
from railcar.lti import time_grid
from railcar.studies import ExperimentConfig
from railcar.vehicle import VehicleParameters

VEHICLE = VehicleParameters.default()


# --------------------------------------------------------------------------- a. the disturbance band
def test_the_disturbance_band_is_one_object_for_the_excitation_and_the_controllers():
    from railcar import excitation
    from railcar.controllers.sliding_manifold import constrained
    from railcar.excitation import forces

    assert constrained.DISTURBANCE_BAND_HZ is excitation.DEFAULT_BAND_HZ is forces.DEFAULT_BAND_HZ
    from railcar.disturbance_band import DISTURBANCE_BAND_HZ, DISTURBANCE_FILTER_ORDER

    assert excitation.DEFAULT_BAND_HZ is DISTURBANCE_BAND_HZ and constrained.DISTURBANCE_BAND_HZ is DISTURBANCE_BAND_HZ
    assert excitation.DEFAULT_ORDER == constrained.DISTURBANCE_FILTER_ORDER == DISTURBANCE_FILTER_ORDER
    assert DISTURBANCE_BAND_HZ == (0.5, 10.0) and DISTURBANCE_FILTER_ORDER == 2  # the paper's Section 4


def test_the_lqg_estimator_spreads_the_noise_over_that_band():
    from railcar.controllers import lqg
    from railcar.excitation import DEFAULT_BAND_HZ

    width = DEFAULT_BAND_HZ[1] - DEFAULT_BAND_HZ[0]
    assert width == lqg.DISTURBANCE_BANDWIDTH_HZ
    assert not hasattr(lqg, "DISTURBANCE_BAND_HZ") or lqg.DISTURBANCE_BAND_HZ is DEFAULT_BAND_HZ


def test_the_constrained_design_weighs_the_spectrum_of_the_noise_the_experiment_makes():
    """The cost's |F(jw)|^2 against the excitation's own band-pass filter (its state space, evaluated
    here), up to the white noise's constant."""
    from railcar.controllers.sliding_manifold.constrained import _disturbance_spectrum
    from railcar.excitation import DEFAULT_BAND_HZ, DEFAULT_ORDER
    from railcar.excitation.forces import butterworth_bandpass

    A, B, C, D = butterworth_bandpass(DEFAULT_ORDER, *(2 * np.pi * f for f in DEFAULT_BAND_HZ))
    w = 2 * np.pi * np.logspace(-1, 2, 40)
    response = np.array([(C @ np.linalg.solve(1j * x * np.eye(len(A)) - A, B) + D)[0, 0] for x in w])
    ratio = _disturbance_spectrum(w) / np.abs(response) ** 2
    assert np.allclose(ratio, ratio[0], rtol=1e-9)


# --------------------------------------------------------------------------- b. one time grid
GRIDS = [(10.0, 1e-3), (0.3, 0.1), (1.0, 0.3), (2.5e-3, 1e-3), (1.0, 1.0 / 3.0), (0.05, 1e-3), (7.0, 7.0)]


@pytest.mark.parametrize("duration,dt", GRIDS)
def test_the_grid_count_is_the_grid_of_time_grid(duration, dt):
    from railcar.lti import time_grid_samples

    assert time_grid_samples(duration, dt) == len(time_grid(duration, dt))
    assert ExperimentConfig(duration=duration, dt=dt).samples == len(time_grid(duration, dt))


@pytest.mark.parametrize("duration,rate", [(0.05, 1000.0), (0.03, 300.0), (0.0125, 400.0), (0.01, 100.0)])
def test_a_digital_simulation_runs_on_the_grid_of_time_grid(duration, rate):
    controller = PassiveController(build_plant(VEHICLE, 80.0))
    implementation = DigitalImplementation(sample_rate_hz=rate)
    run = simulate_digital_loop(controller, duration, lambda t: np.zeros((len(t), 4)), implementation)
    assert np.array_equal(run.time, time_grid(duration, implementation.sample_time))


def test_a_digital_simulation_shorter_than_a_sample_is_refused_as_time_grid_refuses_it():
    """It once ran one sample (t = 0) and answered; a grid refuses a step beyond its duration."""
    with pytest.raises(SimulationError, match="must be at most the duration"):
        time_grid(0.5e-3, 1e-3)
    controller = PassiveController(build_plant(VEHICLE, 80.0))
    with pytest.raises(DigitalImplementationError, match=r"sample time 0\.001 s must be at most the duration 0\.0005"):
        simulate_digital_loop(controller, 0.5e-3, lambda t: np.zeros((len(t), 4)))


def test_the_experiment_refuses_what_time_grid_refuses_in_its_own_error():
    with pytest.raises(ExperimentError, match=r"time step 2\.0 s must be at most the duration 1\.0 s"):
        ExperimentConfig(duration=1.0, dt=2.0)
    with pytest.raises(ExperimentError, match="more samples than a float can count"):
        ExperimentConfig(duration=1e300, dt=1e-300)


def test_the_nonlinear_span_is_time_grid_when_the_duration_is_whole_steps():
    """simulate_nonlinear integrates a span and ends exactly at its duration (a grid of its own, the
    step adjusted); on a duration of whole steps that grid is time_grid's."""
    from railcar.dynamics import NonlinearCar
    from railcar.evaluation import NonlinearLoop, simulate_nonlinear

    run = simulate_nonlinear(NonlinearLoop(NonlinearCar(VEHICLE), 80.0), 0.02, output_dt_s=1e-3)
    assert np.allclose(run.time, time_grid(0.02, 1e-3), rtol=0, atol=1e-15)
    assert run.time[-1] == 0.02


# --------------------------------------------------------------------------- c. one command body
COMMANDS = {
    "compare": (["compare", "--controllers", "passive", "--duration", "0.5", "--no-nonlinear"], "ComparisonConfig"),
    "ride": (["ride", "--controllers", "none", "--no-simulation"], "RideConfig"),
    "hunting": (["hunting", "--from", "290", "--to", "300", "--step", "10", "--controllers", "", "--no-ramp",
                 "--no-continuation", "--bisection", "0", "--settle", "0.5", "--measure", "0.5"], "HuntingConfig"),
    "reproduce": (["reproduce", "--duration", "0.2"], "ExperimentConfig"),
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_study_command_runs_through_the_one_helper(command, monkeypatch, tmp_path):
    import importlib

    module = importlib.import_module(f"railcar.cli.{command}")
    calls = []

    def spy(name, make_config, settings, vehicle_source, **options):
        calls.append((name, make_config.__name__, vehicle_source, options))
        return None  # as when it printed the JSON: the command has nothing left to do

    monkeypatch.setattr(module, "run_study", spy)
    monkeypatch.chdir(tmp_path)
    argv, config = COMMANDS[command]
    assert main([*argv, "--json", "--quiet"]) == 0
    assert [(name, kind, source) for name, kind, source, _ in calls] == [(command, config, None)]
    assert calls[0][3]["as_json"] is True and callable(calls[0][3]["run"]) and callable(calls[0][3]["steps"])
    assert not list(tmp_path.iterdir())  # the helper writes, the command itself nothing


def _cli(argv: list[str]) -> str:
    stream = io.StringIO()
    with contextlib.redirect_stdout(stream):
        assert main(argv) == 0
    return stream.getvalue()


def _same_files(cli_dir, library_dir, names):
    assert sorted(p.name for p in cli_dir.iterdir()) == sorted(names) == sorted(p.name for p in library_dir.iterdir())
    for name in names:
        assert (cli_dir / name).read_bytes() == (library_dir / name).read_bytes(), name


def _library_json(result, written, library_dir, cli_dir) -> str:
    """What the command printed before the helper: ``to_dict()`` and the files, one JSON object."""
    from railcar.output import json_text

    text = json_text(result.to_dict() | {"files": [str(path) for path in written]})
    return text.replace(str(library_dir), str(cli_dir))


def _command_writes_what_the_library_gives(tmp_path, command, result, write, files):
    """``railcar COMMAND --json --out`` prints the library's ``result`` and writes its files, byte for byte."""
    cli_dir, library_dir = tmp_path / "cli", tmp_path / "library"
    out = _cli([*COMMANDS[command][0], "--json", "--quiet", "--out", str(cli_dir)])
    written = write(result, library_dir)
    assert out == _library_json(result, written, library_dir, cli_dir)
    _same_files(cli_dir, library_dir, files)


@pytest.mark.slow
def test_compare_prints_and_writes_what_the_library_gives(tmp_path):
    from railcar.output import write_comparison
    from railcar.output.comparison import COMPARISON_FILES
    from railcar.studies import ComparisonConfig, compare_controllers

    # (the nonlinear ride's wall-clock run times differ from run to run; it is checked in
    # tests/studies/test_compare_nonlinear.py)
    result = compare_controllers(VEHICLE, ComparisonConfig(controllers=("passive",), duration_s=0.5, nonlinear=False))
    _command_writes_what_the_library_gives(tmp_path, "compare", result, write_comparison, COMPARISON_FILES)


@pytest.mark.slow
def test_ride_prints_and_writes_what_the_library_gives(tmp_path):
    from railcar.output import write_ride
    from railcar.output.ride import RIDE_FILES
    from railcar.studies import RideConfig, run_ride

    with pytest.warns(ModelRangeWarning):  # (the passive car at 300 km/h on erri-low: the command says it too)
        result = run_ride(VEHICLE, RideConfig(controllers=("passive",), simulate=False))
    _command_writes_what_the_library_gives(tmp_path, "ride", result, write_ride, RIDE_FILES)


@pytest.mark.slow
def test_hunting_prints_and_writes_what_the_library_gives(tmp_path):
    from railcar.output.hunting import HUNTING_FILES, write_hunting
    from railcar.studies.hunting import HuntingConfig, run_hunting

    result = run_hunting(VEHICLE, HuntingConfig(from_m_s=290 / 3.6, to_m_s=300 / 3.6, step_m_s=10 / 3.6, compared=(),
                                                ramp=False, continuation=False, bisection_steps=0, settle_s=0.5,
                                                measure_s=0.5))
    _command_writes_what_the_library_gives(tmp_path, "hunting", result, write_hunting, HUNTING_FILES)


@pytest.mark.slow
@pytest.mark.parametrize("as_json", [True, False])
def test_reproduce_prints_and_writes_what_the_library_gives(tmp_path, as_json):
    from railcar.output import REPRODUCTION_FILES, write_reproduction
    from railcar.studies import run_paper_experiment

    cli_dir, library_dir = tmp_path / "cli", tmp_path / "library"
    out = _cli([*COMMANDS["reproduce"][0], "--quiet", "--out", str(cli_dir), *(["--json"] if as_json else [])])
    config = ExperimentConfig(duration=0.2)
    result = run_paper_experiment(VEHICLE, config)
    written = write_reproduction(result, library_dir)
    if as_json:
        assert out == _library_json(result, written, library_dir, cli_dir)
    else:  # the summary's lines, from the same figures
        data = result.to_dict()
        lines = out.splitlines()
        assert lines[0] == f"reproduced Section 4 on {VEHICLE.name} at 300 km/h, seed 0:"
        assert len(lines) == 2 + len(data["runs"])
        for line, (run, entry) in zip(lines[1:], data["runs"].items(), strict=False):
            assert line.split()[0] == run
            assert f"{entry['front_wheelset_peak_displacement_m'] * 1e3:8.4f} mm" in line
        assert lines[-1] == (f"wrote {len(written)} files to {cli_dir}: "
                             f"{', '.join(path.name for path in written)}")
    _same_files(cli_dir, library_dir, REPRODUCTION_FILES)
    assert json.loads((cli_dir / "summary.json").read_text())["duration_s"] == 0.2
    assert not math.isnan(json.loads((cli_dir / "summary.json").read_text())["disturbance"]["peak_force_n"])
