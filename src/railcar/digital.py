"""A digital implementation of a controller: sampling, actuator saturation and lag, sensor noise.

What an engineer needs to know before building the paper's controller: the continuous design
assumes an ideal actuator and noise-free sensors, and its fast poles (about 1 / eps rad/s) set
the sample rate it needs. :func:`simulate_digital_loop` runs the plant in continuous time and
the controller at its own sample rate:

* the plant (with an optional first-order actuator lag ``tau f_dot = u_cmd - f`` as extra states)
  is advanced exactly over each sample period, the command held constant (zero-order hold, as a
  DAC does) and the disturbance linear between samples (first-order hold);
* the controller realisation is discretised with a zero-order hold on its input ``sigma``
  (scipy ``cont2discrete``), fed the sampled outputs plus seeded white sensor noise;
* the command is limited to ``+- force_limit`` before it reaches the actuator.

Everything is linear between samples except the saturation, so the loop runs sample by sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.signal

from .errors import RailcarError
from .fraction import StateSpaceRealization
from .simulation import SimulationResult, discretize


class DigitalImplementationError(RailcarError, ValueError):
    """Settings of a digital implementation that cannot be simulated."""


@dataclass(frozen=True)
class DigitalImplementation:
    """Sample rate (Hz), actuator force limit (N, ``None``: none), actuator time constant (s,
    ``None``: ideal), sensor noise rms per measured output (in its unit; a scalar applies to all),
    and the noise seed."""

    sample_rate_hz: float
    force_limit_n: float | None = None
    actuator_time_constant_s: float | None = None
    sensor_noise_rms: float | Sequence[float] = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.sample_rate_hz) and self.sample_rate_hz > 0):
            raise DigitalImplementationError(f"sample rate must be positive, got {self.sample_rate_hz!r} Hz")
        if self.force_limit_n is not None and not (np.isfinite(self.force_limit_n) and self.force_limit_n > 0):
            raise DigitalImplementationError(f"force limit must be positive, got {self.force_limit_n!r} N")
        tau = self.actuator_time_constant_s
        if tau is not None and not (np.isfinite(tau) and tau > 0):
            raise DigitalImplementationError(f"actuator time constant must be positive, got {tau!r} s")
        if np.any(np.asarray(self.sensor_noise_rms, dtype=float) < 0):
            raise DigitalImplementationError("sensor noise rms must not be negative")

    @property
    def sample_time(self) -> float:
        return 1.0 / self.sample_rate_hz


def simulate_digital_loop(plant, controller: StateSpaceRealization, duration: float,
                          disturbance, implementation: DigitalImplementation) -> SimulationResult:
    """Sampled-data closed loop of ``plant`` and ``controller`` (input ``sigma = -y``, output u).

    ``disturbance(t)`` returns the ``(N, 4)`` wheelset forces at the sample times ``t`` (for
    example :func:`railcar.disturbances.wheelset_signals` of a disturbance). Returns the sample
    times, the performance outputs, the commanded ``u_cmd_i``, the applied forces ``u_i`` and the
    disturbance inputs.
    """
    h = implementation.sample_time
    count = int(np.floor(duration / h + 1e-9)) + 1
    time = h * np.arange(count)
    forces = np.asarray(disturbance(time), dtype=float)
    n, r = plant.n_states, plant.n_inputs
    tau = implementation.actuator_time_constant_s
    # Plant, with the actuator lag states appended when there is a lag.
    if tau is None:
        A, B_command, B_force = plant.A, plant.B, plant.B_disturbance
    else:
        A = np.block([[plant.A, plant.B], [np.zeros((r, n)), -np.eye(r) / tau]])
        B_command = np.vstack([np.zeros((n, r)), np.eye(r) / tau])
        B_force = np.vstack([plant.B_disturbance, np.zeros((r, plant.B_disturbance.shape[1]))])
    held = discretize(A, B_command, h, "zoh")
    linear = discretize(A, B_force, h, "foh")
    phi_c, gamma_c, C_c, D_c, _ = scipy.signal.cont2discrete(
        (controller.A, controller.B, controller.C, controller.D), h, method="zoh")
    noise_rms = np.broadcast_to(np.asarray(implementation.sensor_noise_rms, dtype=float), (plant.n_outputs,))
    noise = np.random.default_rng(implementation.seed).standard_normal((count, plant.n_outputs)) * noise_rms
    limit = implementation.force_limit_n
    x = np.zeros(A.shape[0])
    x_c = np.zeros(controller.A.shape[0])
    commanded = np.zeros((count, r))
    applied = np.zeros((count, r))
    states = np.zeros((count, n))
    for k in range(count):
        states[k] = x[:n]
        sigma = -(plant.C @ x[:n] + noise[k])
        u = C_c @ x_c + D_c @ sigma
        if limit is not None:
            u = np.clip(u, -limit, limit)
        commanded[k] = u
        applied[k] = u if tau is None else x[n:]
        x_c = phi_c @ x_c + gamma_c @ sigma
        if k + 1 < count:
            x = held.Phi @ x + held.Gamma_0 @ u + linear.Gamma_0 @ forces[k] + linear.Gamma_1 @ forces[k + 1]
        if not np.all(np.isfinite(x)) or np.max(np.abs(x[:n])) > 1e6:
            raise DigitalImplementationError(
                f"the sampled loop diverges at t = {time[k]:.4g} s (sample rate {implementation.sample_rate_hz:g} Hz): "
                "the controller's fast poles need a higher rate")
    performance = (states @ plant.C_performance.T + applied @ plant.D_performance_control.T
                   + forces @ plant.D_performance_disturbance.T)
    outputs = np.hstack([performance, commanded, applied])
    names = (tuple(plant.performance_names) + tuple(f"u_cmd_{i + 1}" for i in range(r))
             + tuple(plant.input_names))
    return SimulationResult(time, states, outputs, forces, tuple(plant.state_names), names,
                            tuple(plant.disturbance_names), "zoh")
