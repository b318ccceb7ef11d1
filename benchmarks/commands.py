"""Benchmark: how long railcar's commands take, against the time Python needs to import numpy and
scipy.linalg (what any numerical command pays before its own work).

Each command runs as a new process, as a user runs it, with the environment as it is. The
reference is ``python -c "import numpy, scipy.linalg"``. The speed of these shared machines changes
by up to two times from one second to the next, so each command runs right after a run of the
reference, round after round (``REPEATS`` rounds), and its figure is the median over the rounds of
its time divided by the reference's just before. railcar's modules are compiled to bytecode first, as
an installed package's are (an editable install under ``PYTHONDONTWRITEBYTECODE`` would compile
them on every start). ``railcar reproduce`` writes into a temporary folder. Run:
``python benchmarks/commands.py`` (about a minute). The last line reads ``model_ratio=<n>
design_ratio=<n> reproduce_ratio=<n>`` (goals: 2, 2.5 and 5).
"""

from __future__ import annotations

import compileall
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from machine import load_average

REPEATS = 5


def railcar_command() -> list[str]:
    found = shutil.which("railcar", path=os.path.dirname(sys.executable)) or shutil.which("railcar")
    return [found] if found else [sys.executable, "-m", "railcar"]


def elapsed(command: list[str], cwd: str) -> float:
    """The wall-clock time of running ``command`` once."""
    start = time.perf_counter()
    subprocess.run(command, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def compile_railcar() -> str:
    """Compile railcar's modules to bytecode where they have none (what ``pip install`` does)."""
    import railcar

    folder = os.path.dirname(railcar.__file__)
    compileall.compile_dir(folder, quiet=1)
    return folder


def main() -> None:
    railcar = railcar_command()
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset (the BLAS's default)")
    package = compile_railcar()
    print(f"cores: {os.cpu_count()}, load average {load_average():.2f}, OPENBLAS_NUM_THREADS {threads}; "
          f"{REPEATS} rounds, railcar's bytecode compiled in {package}")
    reference_command = [sys.executable, "-c", "import numpy, scipy.linalg"]
    with tempfile.TemporaryDirectory() as folder:
        cases = {
            "model": lambda k: [*railcar, "model", "--json"],
            "design": lambda k: [*railcar, "design", "--json"],
            "reproduce": lambda k: [*railcar, "reproduce", "--out", os.path.join(folder, f"run{k}"), "--quiet"],
        }
        references, times = {name: [] for name in cases}, {name: [] for name in cases}
        for k in range(REPEATS):
            for name, command in cases.items():  # each command right after its own reference
                references[name].append(elapsed(reference_command, folder))
                times[name].append(elapsed(command(k), folder))
        every_reference = [value for values in references.values() for value in values]
        print(f"{'import numpy, scipy.linalg':28} {statistics.median(every_reference):7.3f} s (median; "
              f"{min(every_reference):.3f} to {max(every_reference):.3f})")
        ratios = {}
        for name, values in times.items():
            ratios[name] = statistics.median([value / reference for value, reference in zip(values, references[name],
                                                                                              strict=True)])
            print(f"railcar {name:20} {statistics.median(values):7.3f} s  {ratios[name]:5.2f} x the import "
                  f"(median of the rounds' ratios)")
    print(" ".join(f"{name}_ratio={ratio:.2f}" for name, ratio in ratios.items()))


if __name__ == "__main__":
    main()
