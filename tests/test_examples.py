"""Every example of the gallery (``examples/NN_*.py``) runs as a script from another folder, asserts
what it shows (an example whose checks fail exits non-zero), writes nothing beside itself, and opens
as a notebook (jupytext's percent format: markdown cells and code cells)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import jupytext
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCRIPTS = sorted(EXAMPLES.glob("[0-9][0-9]_*.py"))
#: What the issue asks of an example on this machine, s (a first run also compiles the nonlinear car).
EXAMPLE_BUDGET_S = 60.0


def _listing(folder: Path) -> set[Path]:
    return {path for path in folder.rglob("*") if "__pycache__" not in path.parts}


def test_there_are_at_least_six_examples():
    assert len(SCRIPTS) >= 6, SCRIPTS


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda path: path.stem)
def test_the_example_opens_as_a_notebook(script):
    notebook = jupytext.read(script, fmt="py:percent")
    kinds = [cell.cell_type for cell in notebook.cells]
    assert kinds.count("markdown") >= 1 and kinds.count("code") >= 2, kinds


@pytest.mark.slow
@pytest.mark.parametrize("script", SCRIPTS, ids=lambda path: path.stem)
def test_the_example_runs_from_another_folder_and_asserts_what_it_shows(script, tmp_path):
    before = _listing(EXAMPLES)
    environment = os.environ | {"TMPDIR": str(tmp_path), "MPLBACKEND": "Agg"}
    started = time.perf_counter()
    run = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=environment, capture_output=True,
                         text=True, timeout=10 * EXAMPLE_BUDGET_S)
    elapsed = time.perf_counter() - started
    assert run.returncode == 0, run.stderr[-3000:]
    assert "checked" in run.stdout.splitlines()[-1]
    assert _listing(EXAMPLES) == before, "the example wrote beside itself"
    print(f"{script.stem}: {elapsed:.1f} s")
