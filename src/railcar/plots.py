"""Figures (matplotlib, no screen needed), written atomically as PNG or PDF."""

from __future__ import annotations

import io
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from .files import write_bytes_atomically
from .plant import KMH_PER_M_S
from .stability import CriticalSpeed, StabilityPoint


def save_figure(figure: plt.Figure, path: str | os.PathLike[str]) -> None:
    """Save a figure to ``path`` completely or not at all; the format follows the suffix."""
    suffix = Path(path).suffix.lower().lstrip(".") or "png"
    buffer = io.BytesIO()
    figure.savefig(buffer, format=suffix, dpi=150, bbox_inches="tight")
    plt.close(figure)
    write_bytes_atomically(path, buffer.getvalue())


def plot_stability(points: list[StabilityPoint], critical: CriticalSpeed, title: str) -> plt.Figure:
    """Eigenvalues versus speed (root locus coloured by speed) and the largest real part versus speed."""
    speeds = np.array([p.speed_m_s for p in points]) * KMH_PER_M_S
    figure, (locus, margin) = plt.subplots(1, 2, figsize=(12, 4.8))
    for point in points:
        upper = point.eigenvalues[point.eigenvalues.imag >= 0]
        keep = np.abs(upper.real) < 60.0  # the creep-damped modes lie far to the left
        scatter = locus.scatter(upper.real[keep], upper.imag[keep] / (2 * np.pi),
                                c=np.full(keep.sum(), point.speed_m_s * KMH_PER_M_S), s=6,
                                cmap="viridis", vmin=speeds.min(), vmax=speeds.max())
    figure.colorbar(scatter, ax=locus, label="speed [km/h]")
    locus.axvline(0.0, color="k", lw=0.8)
    locus.set_xlabel("real part [1/s]")
    locus.set_ylabel("frequency (imaginary part / 2 pi) [Hz]")
    locus.set_title("eigenvalues versus speed (|Re| < 60 1/s)")
    locus.grid(True, alpha=0.3)

    margin.plot(speeds, [p.max_real_eigenvalue for p in points], "o-", ms=3,
                label="largest real part")
    margin.axhline(0.0, color="k", lw=0.8)
    if critical.speed_m_s is not None:
        margin.axvline(critical.speed_m_s * KMH_PER_M_S, color="C3", ls="--",
                       label=f"critical speed {critical.speed_m_s * KMH_PER_M_S:.1f} km/h, "
                             f"{critical.frequency_hz:.2f} Hz")
    margin.set_xlabel("speed [km/h]")
    margin.set_ylabel("largest real part of the eigenvalues [1/s]")
    margin.set_title("stability margin versus speed")
    margin.grid(True, alpha=0.3)
    margin.legend(loc="best")
    figure.suptitle(title)
    return figure
