"""The client's memory of a robustness sweep (issue 20, "On a cluster"): with a folder, the summaries
are streamed from ``samples.jsonl`` instead of a list of every row, and give exactly what the rows
held in memory give; without one, the memory check says to keep the rows in a folder. The metrics
of a row are named once, with their units."""

from __future__ import annotations

import csv
import gc
import io
import json
import re
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

import railcar.studies.robustness as robustness
from railcar.cli import main
from railcar.controllers.base import MIN_DECAY_RATE_PER_S
from railcar.errors import ExperimentError
from railcar.output.robustness import robustness_csv, robustness_markdown, write_robustness
from railcar.output.tables import json_text
from railcar.studies.robustness import RobustnessConfig, run_robustness
from railcar.units import m_s_to_kmh

QUICK = {"worst_case": False, "critical_speeds": False, "stability_map": False}
#: Conicity down to -0.1: some samples cannot be built, so the table has failed samples too.
PARTLY_NEGATIVE_CONICITY = '[uncertainty]\nname = "partly"\n[parameters]\ngamma = { interval = [-0.1, 0.3] }\n'


def reference_summary(rows: list[dict], controller: str, speed_km_h: float) -> dict:
    """The summary of one controller at one speed computed directly from the list of every row (what
    the summaries were before they were streamed)."""
    mine = [r for r in rows if r["controller"] == controller and r["speed_km_h"] == speed_km_h]
    judged = [r for r in mine if r.get("stable") is not None]
    worst = max(judged, key=lambda r: r["max_real_eigenvalue_per_s"]) if judged else None
    out = {"samples": len(mine), "fraction_stable": sum(bool(r["stable"]) for r in judged) / len(judged) if judged
           else None, "worst_max_real_eigenvalue": worst["max_real_eigenvalue_per_s"] if worst else None,
           "worst_sample": worst["sample"] if worst else None, "failed_samples": len(mine) - len(judged)}
    keys = {k for r in judged for k in r if not k.startswith("param_")} - {
        "sample", "controller", "speed_km_h", "stable", "max_real_eigenvalue_per_s", "eps_scan_status", "error"}
    for key in keys:
        values = [r[key] for r in judged if r.get(key) is not None]
        if values:
            out[f"{key}_percentiles"] = {f"p{p}": float(np.percentile(values, p)) for p in (5, 50, 95)}
    statuses = [r["eps_scan_status"] for r in judged if r.get("eps_scan_status") is not None]
    if statuses:
        out["eps_scan_status_counts"] = {s: statuses.count(s) for s in sorted(set(statuses))}
    if "sampled_spectral_radius_percentiles" in out:
        # sampled-stable means decaying at MIN_DECAY_RATE_PER_S or faster at the sweep's 1 kHz: rho <= e^(-0.1 h)
        fast_enough = np.exp(-MIN_DECAY_RATE_PER_S * 1e-3)
        out["fraction_sampled_stable"] = sum(r["sampled_spectral_radius"] <= fast_enough for r in judged) / len(judged)
    return out


def rows_of(table: str) -> list[dict]:
    """The CSV's rows with their values read back (numbers, flags, empty cells as None)."""
    def value(text: str):
        if text == "":
            return None
        if text in ("true", "false"):
            return text == "true"
        try:
            return int(text)
        except ValueError:
            try:
                return float(text)
            except ValueError:
                return text

    return [{k: value(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(table))]


@pytest.fixture(scope="module")
def both(default_vehicle, tmp_path_factory):
    """The same sweep (3 controllers, 2 speeds, some samples failing) in memory and in a folder."""
    folder = tmp_path_factory.mktemp("sweep")
    uncertainty = folder / "partly.toml"
    uncertainty.write_text(PARTLY_NEGATIVE_CONICITY)
    config = RobustnessConfig(samples=16, controllers=("passive", "colocated", "skyhook"),
                              speeds_m_s=(250 / 3.6, 300 / 3.6), uncertainty=str(uncertainty), **QUICK)
    in_memory = run_robustness(default_vehicle, config)
    in_folder = run_robustness(default_vehicle, config, folder / "out")
    return in_memory, in_folder, folder / "out"


def test_a_sweep_kept_in_a_folder_gives_the_table_and_summary_of_one_kept_in_memory(both):
    in_memory, in_folder, _ = both
    table = robustness_csv(in_memory)
    assert robustness_csv(in_folder) == table
    assert json_text(in_folder.to_dict()) == json_text(in_memory.to_dict())
    assert robustness_markdown(in_folder) == robustness_markdown(in_memory)
    assert in_folder.failed_samples() == in_memory.failed_samples() != {}


def test_the_streamed_summaries_are_what_the_rows_give(both):
    """Every summary of the folder's sweep against the one computed from its CSV's rows."""
    _, in_folder, _ = both
    rows = rows_of(robustness_csv(in_folder))
    for name in in_folder.config.controllers:
        summary = in_folder.summary(name)
        for speed in in_folder.config.speeds_m_s:
            entry = summary["by_speed_km_h"][f"{m_s_to_kmh(speed):g}"]
            expected = reference_summary(rows, name, m_s_to_kmh(speed))
            assert entry == expected, (name, speed)


def test_the_files_written_from_the_folder_are_the_files_from_memory(both, tmp_path):
    in_memory, in_folder, folder = both
    write_robustness(in_folder, folder)
    write_robustness(in_memory, tmp_path)
    for name in ("robustness.csv", "robustness.json", "robustness.md"):
        assert (folder / name).read_bytes() == (tmp_path / name).read_bytes(), name


def test_without_a_folder_the_memory_check_says_to_give_one(default_vehicle, tmp_path, monkeypatch, capsys):
    """1000 rows held in memory do not fit in 1 MiB; kept in a folder, they do (the check passes and
    the sweep starts)."""
    class StartedError(Exception):
        pass

    def started(*args, **kwargs):
        raise StartedError

    monkeypatch.setattr("railcar.memory.available_memory_bytes", lambda: 2**20)
    monkeypatch.setattr("railcar.studies.robustness.run_tasks", started)
    config = RobustnessConfig(samples=1000, controllers=("passive",), **QUICK)
    with pytest.raises(ExperimentError, match=r"1,000 rows .* give fewer --samples, or --out"):
        run_robustness(default_vehicle, config)
    with pytest.raises(StartedError):
        run_robustness(default_vehicle, config, tmp_path / "sweep")
    assert main(["robustness", "--samples", "1000", "--controllers", "passive", "--no-worst-case",
                 "--no-speed-search"]) == 2
    assert "--out" in capsys.readouterr().err


CHEAP = {"controllers": ("passive", "skyhook"), "covariance": False, "sampled": False, "eps_margin": False, **QUICK}


def _traced(work) -> tuple[object, float, float]:
    """``work()``, the bytes still allocated after it (what it returned kept) and at its peak (tracemalloc)."""
    gc.collect()
    tracemalloc.start()
    try:
        start = tracemalloc.get_traced_memory()[0]
        value = work()
        gc.collect()
        current, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return value, current - start, peak - start


def _memory(vehicle, samples: int, folder: Path | None) -> tuple[float, float]:
    """Bytes the result of a sweep of ``samples`` keeps, and (in a folder) the peak of summarising
    its store again and writing its table."""
    from railcar.output.robustness import write_robustness_csv
    from railcar.studies.robustness import RowTally

    config = RobustnessConfig(samples=samples, **CHEAP)
    result, retained, _ = _traced(lambda: run_robustness(vehicle, config, folder))
    if folder is None:
        return retained, 0.0

    def summarise_and_write():
        tally = RowTally(config, result.table.iter_rows())
        result.to_dict()
        write_robustness_csv(result, folder / "robustness.csv")
        return tally

    _, _, peak = _traced(summarise_and_write)
    return retained, peak


@pytest.mark.slow
def test_with_a_folder_the_memory_per_row_is_a_few_numbers(default_vehicle, tmp_path):
    """Kept in a folder, a row costs the client a few 8-byte numbers once the sweep is done, and
    about as much while the summaries are read from the store and the table is written; held in
    memory, its dict (more than ten times that). (While the sweep runs the client also holds the
    sample table, 2 x 8 bytes per parameter and sample, as before.)"""
    run_robustness(default_vehicle, RobustnessConfig(samples=2, **CHEAP), tmp_path / "warm-up")  # imports, caches
    small, large = 60, 300
    rows = 2 * (large - small)
    kept = [_memory(default_vehicle, n, tmp_path / f"folder{n}") for n in (small, large)]
    held = [_memory(default_vehicle, n, None) for n in (small, large)]
    kept_retained, kept_peak = ((b - a) / rows for a, b in zip(*kept, strict=True))
    held_retained = (held[1][0] - held[0][0]) / rows
    assert kept_retained < 100, kept_retained
    assert kept_peak < 150, kept_peak
    assert held_retained > 10 * kept_retained, (held_retained, kept_retained)
    assert (tmp_path / f"folder{large}" / "robustness.csv").read_text().count("\n") == 1 + 2 * large


# --------------------------------------------------------------------------- the metric names
def test_every_metric_of_a_row_is_named_once_with_its_unit(both):
    from railcar.studies.robustness import METRICS, Metric

    in_memory, _, _ = both
    names = {metric.key for metric in METRICS}
    assert all(isinstance(metric, Metric) and isinstance(metric.unit, str) for metric in METRICS)
    described = {"sample", "controller", "speed_km_h", "stable", "error", "eps_scan_status"}
    for row in in_memory.rows:
        assert set(row) - described - {k for k in row if k.startswith("param_")} <= names, row
    for entry in in_memory.to_dict()["controllers"]:
        assert {k.removesuffix("_percentiles") for k in entry if k.endswith("_percentiles")} <= names
    header = robustness_markdown(in_memory).splitlines()[6]
    for metric in METRICS:
        if metric.key.startswith("h2_"):
            assert f"[{metric.unit}]" in header, (metric, header)
    sources = [Path(robustness.__file__).read_text(), Path(robustness.__file__).parents[1].joinpath(
        "output", "robustness.py").read_text()]
    for metric in METRICS:  # spelled once, where it is defined (a setting's own name, "eps_margin": self..., aside)
        spelled = sum(len(re.findall(rf"[\"']{re.escape(metric.key)}[\"'](?!: self\.)", text)) for text in sources)
        assert spelled == 1, (metric.key, spelled)
    assert json.loads(json_text({"units": {m.key: m.unit for m in METRICS}}))  # plain strings
