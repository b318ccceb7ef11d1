"""The paper's disturbance band (Section 4): white noise through an analog Butterworth band-pass
from 0.5 to 10 Hz of order 2 (a 4th-order band-pass).

One definition for the two stages that use it: :mod:`railcar.excitation` forms the disturbance
signal with it (:data:`~railcar.excitation.DEFAULT_BAND_HZ`, :data:`~railcar.excitation.DEFAULT_ORDER`
are these objects), and :mod:`railcar.controllers` weighs a design's cost and its estimator's noise
with it, below :mod:`railcar.excitation` in the pipeline; so the band lives here, under both, and
imports nothing.
"""

from __future__ import annotations

__all__ = ["DISTURBANCE_BANDWIDTH_HZ", "DISTURBANCE_BAND_HZ", "DISTURBANCE_FILTER_ORDER"]

#: The band of the paper's random disturbance on the front wheelset, Hz (low, high).
DISTURBANCE_BAND_HZ: tuple[float, float] = (0.5, 10.0)
#: Its width, Hz: a white noise standing for a force of a given rms over the band spreads its
#: intensity over this (the estimators' process noise).
DISTURBANCE_BANDWIDTH_HZ = DISTURBANCE_BAND_HZ[1] - DISTURBANCE_BAND_HZ[0]
#: The order of its Butterworth band-pass prototype (the band-pass has twice the order).
DISTURBANCE_FILTER_ORDER = 2
