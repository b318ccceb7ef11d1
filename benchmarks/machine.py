"""What every benchmark prints first: the machine's cores and load, and the BLAS with its threads.

The benchmarks import it as a sibling script (``python benchmarks/<name>.py`` puts this folder
on the path). ``commands.py`` measures new processes, so it reports the thread variable the
processes inherit instead of the BLAS loaded here.
"""

from __future__ import annotations

import os


def load_average() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def machine_line() -> str:
    """``cores: 2, load average 0.31, BLAS as installed: [('openblas', 2)]``."""
    import numpy  # noqa: F401 (the BLAS must be loaded for threadpoolctl to see it)
    from threadpoolctl import threadpool_info

    blas = sorted({(pool["internal_api"], pool["num_threads"]) for pool in threadpool_info()
                   if pool["user_api"] == "blas"})
    return f"cores: {os.cpu_count()}, load average {load_average():.2f}, BLAS as installed: {blas}"
