"""Benchmark: how long railcar's commands take, against the time Python needs to import numpy and
scipy.linalg (what any numerical command pays before its own work).

Each command runs as a new process, as a user runs it, with the environment as it is; the figure
is the median of ``REPEATS`` wall-clock times; the reference is ``python -c "import numpy,
scipy.linalg"`` measured the same way in the same run. ``railcar reproduce`` writes into a
temporary folder. Run: ``python benchmarks/commands.py`` (about a minute). The last line reads
``model_ratio=<n> design_ratio=<n> reproduce_ratio=<n>`` (goals: 2, 2.5 and 5).
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from machine import load_average

REPEATS = 3


def railcar_command() -> list[str]:
    found = shutil.which("railcar", path=os.path.dirname(sys.executable)) or shutil.which("railcar")
    return [found] if found else [sys.executable, "-m", "railcar"]


def median_time(commands: list[list[str]], cwd: str) -> float:
    """The median wall-clock time of running each command once (one per repeat)."""
    times = []
    for command in commands:
        start = time.perf_counter()
        subprocess.run(command, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    railcar = railcar_command()
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset (the BLAS's default)")
    print(f"cores: {os.cpu_count()}, load average {load_average():.2f}, OPENBLAS_NUM_THREADS {threads}; "
          f"median of {REPEATS} runs each")
    with tempfile.TemporaryDirectory() as folder:
        reference = median_time([[sys.executable, "-c", "import numpy, scipy.linalg"]] * REPEATS, folder)
        cases = {  # each reproduction writes a new folder
            "model": [[*railcar, "model", "--json"]] * REPEATS,
            "design": [[*railcar, "design", "--json"]] * REPEATS,
            "reproduce": [[*railcar, "reproduce", "--out", os.path.join(folder, f"run{k}"), "--quiet"]
                          for k in range(REPEATS)],
        }
        print(f"{'import numpy, scipy.linalg':28} {reference:7.3f} s")
        ratios = {}
        for name, commands in cases.items():
            elapsed = median_time(commands, folder)
            ratios[name] = elapsed / reference
            print(f"railcar {name:20} {elapsed:7.3f} s  {ratios[name]:5.1f} x the import")
    print(" ".join(f"{name}_ratio={ratio:.2f}" for name, ratio in ratios.items()))


if __name__ == "__main__":
    main()
