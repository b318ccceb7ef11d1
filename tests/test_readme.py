"""The README is the front door and docs/getting-started.md the first page of the site: their Python
examples and their ``railcar`` commands must run as written."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: The pages whose examples a newcomer runs first
PAGES = (README, ROOT / "docs" / "getting-started.md")


def _blocks(language: str) -> list[str]:
    pattern = rf"```{language}\n(.*?)```"
    return [block for page in PAGES for block in re.findall(pattern, page.read_text(encoding="utf-8"), flags=re.S)]


@pytest.mark.slow
def test_readme_python_example_runs():
    blocks = _blocks("python")
    assert blocks, "the getting-started page has a Python example"
    for block in blocks:
        exec(compile(block, "getting-started.md", "exec"), {})


def readme_commands():
    commands = []
    for block in _blocks("sh"):
        for line in block.splitlines():
            line = line.split("#", 1)[0].strip()
            if line.startswith("railcar "):
                words = shlex.split(line)[1:]
                commands.append(words[:words.index(">")] if ">" in words else words)  # no shell redirection
    return commands


@pytest.mark.slow
def test_readme_tour_commands_run(tmp_path, monkeypatch, capsys):
    """Every `railcar ...` line of the shell blocks of the README and the getting-started page runs and exits 0."""
    from railcar.cli import main

    monkeypatch.chdir(tmp_path)
    commands = readme_commands()
    assert {command[0] for command in commands} >= {"model", "stability", "export", "design", "reproduce"}
    for command in commands:
        assert main(command) == 0, command
        capsys.readouterr()
