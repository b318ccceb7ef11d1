"""Interrupts: SIGTERM and Ctrl-C stop a reproduction, leave no hidden staging folder and no partial
file, keep what the destination held, and exit 128 + the signal number."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.slow


def start_reproduction(out):
    """A reproduction long enough (about 7 s on the 2-core machine) for every delay below to fall inside it."""
    return subprocess.Popen([sys.executable, "-m", "railcar.cli", "reproduce", "--duration", "200", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_staging(out, process, timeout=120.0):
    """Until the run is writing its files (its hidden staging folder exists)."""
    start = time.monotonic()
    while time.monotonic() - start < timeout:
        if any(path.name.startswith(".railcar-reproduce-") for path in out.iterdir()):
            return
        assert process.poll() is None, process.communicate()
        time.sleep(0.01)
    raise AssertionError("the reproduction never started writing")


@pytest.mark.parametrize("signal_number,status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_while_writing_cleans_up(tmp_path, signal_number, status):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("old")
    process = start_reproduction(out)
    wait_for_staging(out, process)
    process.send_signal(signal_number)
    _, err = process.communicate(timeout=60)
    assert process.returncode == status, err
    assert "Traceback" not in err and err.strip().endswith(f"interrupted ({signal.Signals(signal_number).name})")
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]  # no hidden folder, nothing new
    assert (out / "summary.json").read_text() == "old"


def test_ctrl_c_at_any_moment_stops_the_run(tmp_path):
    """Ctrl-C once finished the run in 2 of 16 tries (an exception raised inside a finaliser is
    ignored by Python); a pending interrupt is now raised again at the next step, and one that
    arrives while the program is still importing is recorded (:mod:`railcar.cli.launch`)."""
    for attempt, delay in enumerate((0.1, 0.3, 0.5, 1.5, 2.5, 3.5)):
        out = tmp_path / f"out{attempt}"
        out.mkdir()
        process = start_reproduction(out)
        time.sleep(delay)
        process.send_signal(signal.SIGINT)
        process.communicate(timeout=60)
        # 130, or, in the first hundredths of a second before railcar's first line runs (Python's own
        # start-up), killed by SIGINT, which a shell reports as 130 too; never 0.
        assert process.returncode in (130, -signal.SIGINT), (delay, process.returncode)
        assert not any(path.name.startswith(".") for path in out.iterdir())
        assert not [p for p in os.listdir(out) if p.endswith(".part")]


def test_the_program_starts_before_the_heavy_imports():
    """``railcar`` starts in railcar.cli.launch; importing it (and the package) loads no numpy, so the
    signal recorder is in place before the long imports begin."""
    code = ("import sys, railcar.cli.launch; "
            "print(sorted(m for m in ('numpy', 'scipy', 'matplotlib') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"
