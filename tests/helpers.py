"""Helpers shared by several test modules."""

from __future__ import annotations

import numpy as np

FREQUENCIES = np.logspace(-2, 4, 60)


def frequency_response_error(realization, fraction, frequencies=FREQUENCIES) -> float:
    """Largest relative 2-norm difference between a realisation and direct evaluation of its fraction."""
    return max(np.linalg.norm(realization.frequency_response(1j * w) - fraction(1j * w), 2)
               / np.linalg.norm(fraction(1j * w), 2) for w in frequencies)
