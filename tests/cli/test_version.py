"""``railcar --version`` reports the installed package's version (its metadata), the one pyproject.toml sets."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from importlib.metadata import version
from pathlib import Path

import railcar

PYPROJECT = Path(__file__).resolve().parents[2] / "pyproject.toml"


def test_version_is_the_package_metadata_and_pyproject():
    declared = tomllib.loads(PYPROJECT.read_text())["project"]["version"]
    assert version("railcar") == declared
    assert railcar.__version__ == declared
    shown = subprocess.run([sys.executable, "-m", "railcar.cli", "--version"], capture_output=True, text=True,
                           check=True)
    assert shown.stdout.strip() == f"railcar, version {declared}"
