"""How much memory this machine has free, and how long a run is estimated to take, so that a run
too large or too long can be refused before it starts."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

__all__ = ["MEMORY_FRACTION", "available_memory_bytes", "check_duration", "check_fits", "format_bytes",
           "format_count", "format_duration", "out_of_memory_as"]

#: A run is refused when its estimate exceeds this fraction of the memory available (the rest: the
#: interpreter, the libraries and the other programs).
MEMORY_FRACTION = 0.8


def available_memory_bytes() -> int | None:
    """Memory available to a new process in bytes (Linux ``MemAvailable``), or ``None`` if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as stream:
            for line in stream:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def format_bytes(size: float) -> str:
    """``3.3 TiB``, ``1.5 GiB``, ``340 MiB``, ``12 KiB``."""
    for unit, scale in (("PiB", 2**50), ("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if size >= scale:
            return f"{size / scale:.3g} {unit}"
    return f"{size:.0f} B"


def format_count(count: float) -> str:
    """``450,001``; a count beyond 10^15 (or not finite) as ``4.5e+17``."""
    if count != count or count in (float("inf"), float("-inf")) or abs(count) >= 1e15:
        return f"{float(count):.3g}"
    return f"{int(count):,}"


def format_duration(seconds: float) -> str:
    """``0.5 s``, ``40 s``, ``12 min``, ``5.6 h``, ``3.1 days``, ``120 days`` (two significant digits, no
    exponent: an estimate)."""

    def digits(value: float) -> str:
        return f"{value:.2g}" if value < 100 else f"{value:.0f}"

    for unit, scale, above in (("days", 86400.0, 2 * 86400.0), ("h", 3600.0, 5400.0), ("min", 60.0, 60.0)):
        if seconds >= above:
            return f"{digits(seconds / scale)} {unit}"
    return f"{digits(seconds)} s"


def check_duration(estimate_s: float, limit_s: float, what: str, error: type[Exception], advice: str = "") -> None:
    """Raise ``error`` when a run estimated at ``estimate_s`` exceeds ``limit_s``, as ``"{what} would take
    about 5.6 h{advice}"``: ``what`` says what would take that long and where (``"the sweep on 1
    process"``), ``advice`` how to run it anyway or shrink it. The refusal of work too long, as
    :func:`check_fits` is of work too large."""
    if not estimate_s <= limit_s:
        raise error(f"{what} would take about {format_duration(estimate_s)}{advice}")


def check_fits(needed_bytes: float, what: str, error: type[Exception], advice: str = "") -> None:
    """Raise ``error`` when ``needed_bytes`` exceeds :data:`MEMORY_FRACTION` of the memory available
    (nothing when the memory available is unknown), as ``"{what}, about 3 GiB of memory, and 2 GiB is
    available{advice}"``: ``what`` says what is too large (``"12 samples of 16 parameters"``),
    ``advice`` how to shrink it (``": give fewer --samples"``). Every refusal of work too large for
    the memory goes through here."""
    available = available_memory_bytes()
    if available is not None and not needed_bytes <= MEMORY_FRACTION * available:
        raise error(f"{what}, about {format_bytes(needed_bytes)} of memory, and {format_bytes(available)} "
                    f"is available{advice}")


@contextlib.contextmanager
def out_of_memory_as(error: type[Exception], message: str) -> Iterator[None]:
    """Allocations in the block that fail (numpy's ``MemoryError``, or its ``ValueError`` for a size it
    cannot even represent) raise ``error(message)`` instead: the fallback of :func:`check_fits` where
    the memory available is not known."""
    try:
        yield
    except (MemoryError, ValueError) as failure:
        if isinstance(failure, ValueError) and "size" not in str(failure).lower():
            raise
        raise error(message) from None
