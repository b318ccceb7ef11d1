"""``railcar robustness`` run as every study command is (issue 20): its work estimate (memory and
time) checked before the work, a sweep estimated to run longer than ``--max-hours`` refused in one
line, its output no longer interrupted once the sweep has finished, and the metric keys of a row
spelled only where they are defined."""

from __future__ import annotations

import ast
import json
import math
import os
import signal
import sys
from pathlib import Path

import pytest

import railcar
from railcar.cli import main
from railcar.errors import ExperimentError
from railcar.studies.robustness import METRICS, Metric, RobustnessConfig
from tests.cli.refusals import refused

SRC = Path(railcar.__file__).parent
TINY = ["--samples", "2", "--controllers", "passive", "--no-worst-case", "--no-speed-search"]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


class WorkStartedError(ExperimentError):
    """Raised in place of the sweep: the command got past its checks."""


@pytest.fixture
def no_sweep(monkeypatch):
    """The sweep replaced by :class:`WorkStartedError` (one line, exit 2: ``the work started``)."""

    def started(*args, **kwargs):
        raise WorkStartedError("the work started")

    monkeypatch.setattr("railcar.cli.robustness.run_robustness", started)


@pytest.fixture
def one_second_a_sample(monkeypatch):
    """Every sample of every sweep costs 1 s on one process, whatever its controllers; the fixed part
    (designs, searches) nothing: the estimate is then samples / processes seconds, known here."""
    monkeypatch.setattr("railcar.cli.robustness.sample_seconds", lambda config: 1.0)
    monkeypatch.setattr("railcar.cli.robustness.fixed_seconds", lambda config: 0.0)


# --------------------------------------------------------------------------- the time estimate
def test_a_sweep_estimated_above_the_limit_is_refused_with_the_estimate(workdir, capsys, no_sweep,
                                                                       one_second_a_sample):
    from railcar.cli.robustness import DEFAULT_MAX_HOURS

    samples = 20000
    hours = samples * 1.0 / 3600  # 5.56 h on one process, above the default limit
    assert hours > DEFAULT_MAX_HOURS
    err = refused(capsys, workdir, ["robustness", "--samples", str(samples)], f"about {hours:.2g} h",
                  "1 process", f"--max-hours {DEFAULT_MAX_HOURS:g}", f"--max-hours {math.ceil(hours)}",
                  "--samples", "--workers")
    assert "the work started" not in err


def test_max_hours_above_the_estimate_lets_the_sweep_start(workdir, capsys, no_sweep, one_second_a_sample):
    refused(capsys, workdir, ["robustness", "--samples", "20000", "--max-hours", "6"], "the work started")


def test_local_processes_share_the_estimate(workdir, capsys, no_sweep, one_second_a_sample):
    """20000 s of samples on 2 processes: 2.8 h, still above 2 h; below 3 h."""
    refused(capsys, workdir, ["robustness", "--samples", "20000", "--workers", "2", "--max-hours", "2"],
            f"about {20000 / 2 / 3600:.2g} h", "2 processes")
    refused(capsys, workdir, ["robustness", "--samples", "20000", "--workers", "2", "--max-hours", "3"],
            "the work started")


def test_on_a_cluster_the_limit_is_one_workers_time(workdir, capsys, no_sweep, one_second_a_sample):
    refused(capsys, workdir, ["robustness", "--samples", "20000", "--scheduler", "tcp://127.0.0.1:8786"],
            f"about {20000 / 3600:.2g} h", "one worker", "--max-hours")


def _kept_sweep(folder: Path, finished: int) -> None:
    """A sweep folder as run_robustness leaves it: a header line, then one line per finished sample."""
    folder.mkdir()
    lines = [json.dumps({"railcar_robustness": 3, "fingerprint": "0" * 16})]
    lines += [json.dumps({"sample": i, "rows": []}) for i in range(finished)]
    (folder / "samples.jsonl").write_text("\n".join(lines) + "\n")


def test_a_resumed_sweep_is_estimated_on_the_samples_left(workdir, capsys, no_sweep, one_second_a_sample):
    """15000 of 20000 samples kept: 5000 s left (1.4 h), under the limit; the whole sweep is not."""
    _kept_sweep(workdir / "sweep", 15000)
    refused(capsys, workdir, ["robustness", "--samples", "20000", "--out", "sweep", "--resume"], "the work started")
    _kept_sweep(workdir / "other", 10)
    refused(capsys, workdir, ["robustness", "--samples", "20000", "--out", "other", "--resume"],
            f"about {(20000 - 10) / 3600:.2g} h", "left")


@pytest.mark.parametrize("value", ["0", "-1", "nan"])
def test_a_max_hours_that_is_no_duration_is_refused(workdir, capsys, no_sweep, value):
    refused(capsys, workdir, ["robustness", "--max-hours", value], "--max-hours", value)


def test_max_hours_inf_is_no_limit(workdir, capsys, no_sweep, one_second_a_sample):
    refused(capsys, workdir, ["robustness", "--samples", "1000000", "--max-hours", "inf"], "the work started")


def test_the_memory_is_checked_before_the_time(workdir, capsys, no_sweep, one_second_a_sample, monkeypatch):
    monkeypatch.setattr("railcar.memory.available_memory_bytes", lambda: 2**20)
    refused(capsys, workdir, ["robustness", "--samples", "20000"], "of memory", "1 MiB is available")


def test_the_estimate_is_shown_with_the_work_estimate(workdir, capsys, monkeypatch, one_second_a_sample):
    """On a terminal the work estimate is the first line on stderr: vehicles, controllers, speeds,
    processes, the time (2 samples x 1 s) and the memory."""
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["robustness", *TINY, "--json"]) == 0
    first = capsys.readouterr().err.splitlines()[0]
    assert first.startswith("railcar: 2 vehicles x 1 controllers x 1 speeds on 1 process"), first
    assert "about 2 s" in first and "of memory" in first, first


def test_the_default_sweep_is_not_refused():
    """The default (1000 samples, the five default controllers, every search) on one process: the
    measured costs put it at minutes, far below the default limit."""
    from railcar.cli.robustness import DEFAULT_MAX_HOURS, time_estimate_s

    estimate = time_estimate_s(RobustnessConfig())
    assert 60 < estimate < 0.25 * DEFAULT_MAX_HOURS * 3600, estimate


def test_the_per_sample_cost_follows_the_controllers_speeds_and_ride():
    """Against the measured costs of one row (one sample, one controller, one speed), added up here."""
    from railcar.cli.robustness import ROW_SECONDS, UNMEASURED_ROW_SECONDS, sample_seconds

    one = sample_seconds(RobustnessConfig(controllers=("passive", "lqg@wheelset")))
    assert one == pytest.approx(ROW_SECONDS["passive"] + ROW_SECONDS["lqg"])
    three = sample_seconds(RobustnessConfig(controllers=("passive", "lqg@wheelset"),
                                            speeds_m_s=(60.0, 70.0, 80.0)))
    assert three == pytest.approx(3 * one)
    assert sample_seconds(RobustnessConfig(controllers=("passive", "lqg@wheelset"), ride_track="erri-low")) > one
    assert max(ROW_SECONDS.values()) == UNMEASURED_ROW_SECONDS  # a method not measured: the dearest


@pytest.mark.slow
def test_the_measured_cost_of_a_sample_is_of_the_right_size(default_vehicle):
    """The cost of one sample of the default controllers, timed here on this machine (the median of
    5 samples), against the estimate: within a factor of 4 either way (an estimate, on a machine
    whose load varies: the factor is what keeps a busy machine from failing the test, and still
    catches a cost off by an order of magnitude)."""
    import statistics
    import time

    from railcar.cli.robustness import sample_seconds
    from railcar.studies.designs import design_controller
    from railcar.studies.robustness import evaluate_vehicle
    from railcar.vehicle import load_uncertainty

    config = RobustnessConfig()
    controllers = {name: design_controller(name, default_vehicle, config.design_speed_m_s, config.hardware)
                   for name in config.controllers}
    samples = load_uncertainty(None).sample(default_vehicle, 6, 0, config.method)
    evaluate_vehicle(samples.vehicle(default_vehicle, 0), controllers, config)  # caches warm
    times = []
    for index in range(1, 6):
        start = time.process_time()
        evaluate_vehicle(samples.vehicle(default_vehicle, index), controllers, config)
        times.append(time.process_time() - start)
    measured, estimated = statistics.median(times), sample_seconds(config)
    assert measured / 4 < estimated < 4 * measured, (measured, estimated)


# --------------------------------------------------------------------------- the output after the work
def test_a_signal_after_the_sweep_does_not_interrupt_its_output(workdir, capsys, monkeypatch):
    """Once the sweep has finished, only its text is left: a Ctrl-C then no longer gives exit 130 and
    half a table (the command says it finished, as every study command does: run_study)."""
    import railcar.cli.robustness as command

    if not hasattr(signal, "SIGINT"):
        pytest.skip("no SIGINT")
    cell = command.text_cell
    sent = []

    def interrupted_cell(*args, **kwargs):
        if not sent:
            sent.append(True)
            os.kill(os.getpid(), signal.SIGINT)
        return cell(*args, **kwargs)

    monkeypatch.setattr(command, "text_cell", interrupted_cell)
    status = main(["robustness", *TINY])
    captured = capsys.readouterr()
    assert sent and status == 0, captured
    assert "interrupted" not in captured.err
    assert captured.out.splitlines()[-1].lstrip().startswith("passive"), captured.out


# --------------------------------------------------------------------------- the metric keys
def _consumers() -> list[Path]:
    """The modules of the package that read or write a robustness row: studies/robustness.py and every
    module importing from it."""

    def imports_it(path: Path, node: ast.AST) -> bool:
        if not isinstance(node, ast.ImportFrom):
            return False
        module = node.module or ""
        return module.endswith("studies.robustness") or (
            node.level == 1 and module == "robustness" and path.parent.name == "studies")

    found = []
    for path in sorted(SRC.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        if path == SRC / "studies" / "robustness.py" or ("robustness" in text and any(
                imports_it(path, node) for node in ast.walk(ast.parse(text)))):
            found.append(path)
    return found


def metric_literals(source: str, keys: set[str]) -> list[tuple[int, str]]:
    """Each string constant equal to one of ``keys`` (line, key), but for the key given to its
    :class:`Metric` where it is defined (``Metric("key", ...)``) and a setting's own name (a dict key
    whose value is the attribute of that name, ``{"eps_margin": self.eps_margin}``)."""
    tree = ast.parse(source)
    allowed: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == Metric.__name__ \
                and node.args and isinstance(node.args[0], ast.Constant):
            allowed.add(id(node.args[0]))
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values, strict=True):
                if isinstance(key, ast.Constant) and isinstance(value, ast.Attribute) and value.attr == key.value:
                    allowed.add(id(key))
    return [(node.lineno, node.value) for node in ast.walk(tree)
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in keys
            and id(node) not in allowed]


def test_the_literal_scan_finds_a_spelled_key_and_allows_its_definition():
    keys = {"h2_force_rms_n", "eps_margin"}
    source = ('H2_FORCE = Metric("h2_force_rms_n", "N", "force")\n'
              'settings = {"eps_margin": self.eps_margin}\n'
              'value = row.get("h2_force_rms_n")\n'
              'other = {"eps_margin": 1.0}\n'
              'text = f"{row[\'h2_force_rms_n\']:.3g}"\n')
    assert metric_literals(source, keys) == [(3, "h2_force_rms_n"), (4, "eps_margin"), (5, "h2_force_rms_n")]


def test_no_module_spells_a_robustness_metric_key_outside_its_definition():
    """Issue 20: the metric keys were spelled in three places; each is now the ``key`` of its
    :class:`Metric`, and every module reading or writing a row uses the constant."""
    keys = {metric.key for metric in METRICS}
    consumers = _consumers()
    assert {path.relative_to(SRC).as_posix() for path in consumers} >= {
        "studies/robustness.py", "cli/robustness.py", "output/robustness.py"}
    spelled = {path.relative_to(SRC).as_posix(): found for path in consumers
               if (found := metric_literals(path.read_text(encoding="utf-8"), keys))}
    assert spelled == {}
    defined = [node.args[0].value for node in ast.walk(ast.parse((SRC / "studies" / "robustness.py").read_text(
        encoding="utf-8"))) if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        and node.func.id == Metric.__name__]
    assert sorted(defined) == sorted(keys)  # each defined once, where the scan allows it
