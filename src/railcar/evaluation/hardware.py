"""What a controller does on real hardware: the figures an active-suspension engineer asks for.

For any :class:`~railcar.controllers.Controller`, on the plant with its actuators
(:class:`Hardware`), of the loop as built (the discretised controller with its computation delay,
behind the hold, on the plant with the actuators):

* the sampled loop's spectral radius, its slowest mode's decay rate and time constant, and its
  verdict: ``stable`` when that mode decays at ``min_decay_rate_per_s`` or faster (default
  :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S`), ``too slow`` when it decays more
  slowly, ``unstable`` when it does not decay;
* the rms force the sensor noise alone causes (exact, a discrete Lyapunov equation) and the
  controller's high-frequency gain;
* the margins at the actuators of the sampled loop (:meth:`~railcar.controllers.SampledLoop.loop_response`
  on the unit circle, up to the Nyquist frequency): the delay margin in seconds and in samples,
  the disk margin for all channels at once, and the margins loop at a time; and, named as such,
  the continuous controller's delay margin on the continuous plant (what the loop would tolerate
  were the controller continuous);
* the lowest sample rate at which the loop is stable in that sense;
* the response to the paper's disturbance with the delay, the actuator, the noise and the force
  limit all present, and the force rate limit and the quantisation when they are given (a
  sample-by-sample simulation, :class:`LoopPerformance`), for a stable loop, with the largest
  actuator stroke (:func:`actuator_strokes`) and the share of samples beyond the stroke limit.

The disturbance is the paper's band-limited noise held at :data:`DISTURBANCE_NOISE_INTERVAL_S`
whatever the sample rate (one realisation per seed), and its scale is the one that gives the passive
car the target peak through the same samples of that realisation.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..controllers import Controller, DigitalImplementation, minimum_sample_rate, sampled_loop, simulate_digital_loop
from ..controllers.base import MIN_DECAY_RATE_PER_S, check_controller, check_plant_fits
from ..controllers.sampled import STABLE, TOO_SLOW
from ..dynamics import RailcarPlant, wheelset_delays
from ..dynamics.actuator import Actuator
from ..dynamics.assembly import DOF_NAMES, actuator_force_distribution
from ..errors import DigitalImplementationError, DisturbanceError, InterconnectionError
from ..excitation import BandLimitedNoise, wheelset_signals
from ..lti import SimulationResult, delay_margin, disk_margin, loop_at_a_time
from ..lti.margins import cached_response, sampled_delay_margin, sampled_frequencies
from ..units import as_instance, as_non_negative, as_positive
from .metrics import rms, run_metrics

__all__ = ["DEFAULT_HARDWARE", "Hardware", "LoopPerformance", "PerformanceRun", "PracticalFigures", "actuator_strokes",
           "loop_response", "practical_figures", "stroke_figures"]

#: The frequency grid (rad/s) of the continuous margins: wide enough for the paper's fast poles (2e4 rad/s).
MARGIN_FREQUENCIES = np.logspace(-2, 6, 1601)
#: Loop at a time, every this many points of the margins' grid (four scalar loops, each bisected).
LOOP_AT_A_TIME_STRIDE = 4
#: The hold of the paper's white noise samples (s), whatever the sample rate: the disturbance is
#: one function of time per seed (:class:`~railcar.excitation.BandLimitedNoise`, 0.5 to 10 Hz),
#: sampled by the run at the implementation's rate.
DISTURBANCE_NOISE_INTERVAL_S = 1.0e-3


@dataclass(frozen=True)
class Hardware:
    """The constraints of a real vehicle: the actuators and the digital implementation.

    The actuators (``None``: the paper's ideal force) and the digital implementation (sample
    rate, delay, discretisation, force limit, sensor noise, and the options off by default: force
    rate limit, sensor quantisation, actuator stroke limit).

    Parameters
    ----------
    actuator : Actuator or None, optional
        The actuator model of every wheelset (:class:`~railcar.dynamics.actuator.Actuator`); default
        ``Actuator()``, a 20 Hz first-order actuator; ``None``: the paper's ideal force.
    implementation : DigitalImplementation, optional
        How the controller runs (:class:`~railcar.controllers.DigitalImplementation`); default
        ``DigitalImplementation()``: 1 kHz, one sample of delay, zero-order hold, 10 kN force limit,
        micrometre sensor noise.
    """

    actuator: Actuator | None = field(default_factory=Actuator)
    implementation: DigitalImplementation = field(default_factory=DigitalImplementation)

    def plant(self, plant: RailcarPlant) -> RailcarPlant:
        """``plant`` with these actuators.

        Parameters
        ----------
        plant : RailcarPlant
            The plant (its vehicle, speed and sensors are kept).

        Returns
        -------
        RailcarPlant
            ``plant.with_actuator(actuator)``: the same plant built again with :attr:`actuator`.

        Raises
        ------
        ValidationError
            If :attr:`actuator` is neither an ``Actuator`` nor ``None``.
        """
        return plant.with_actuator(self.actuator)

    def to_dict(self) -> dict[str, Any]:
        actuator = self.actuator.to_dict() if self.actuator is not None else {"actuator_order": 0}
        return actuator | self.implementation.to_dict()


#: Defaults of a real vehicle (docs/hardware.md): a 20 Hz first-order actuator per wheelset, 1 kHz,
#: one sample of computation delay, zero-order hold, 10 kN force limit, micrometre sensor noise.
DEFAULT_HARDWARE = Hardware()


def actuator_strokes(plant: RailcarPlant, states: np.ndarray) -> np.ndarray:
    """The stroke of each actuator (m, ``samples x 4``) at the plant's ``states`` (``samples x`` its
    states): the lateral displacement of wheelset i relative to its bogie frame at the axle box, where
    the actuator is mounted (the wheelset's longitudinal position, axle height ``h_5`` below the bogie's
    CG), ``y_i - (y_b + x_i alpha_b + h_5 theta_b)``. The actuator spans the wheelset and its frame
    whether or not its reaction is modelled on the frame (:mod:`railcar.dynamics.actuator`; the paper's
    force has no reaction, but the actuator is still there): it is the displacement the actuator's
    force works through, the virtual work of ``f_i`` with its reaction on the frame, so it is read off
    :func:`~railcar.dynamics.assembly.actuator_force_distribution` with the reaction (column i is its
    gradient in the DOFs)."""
    states = np.atleast_2d(np.asarray(states, dtype=float))
    positions = [list(plant.state_names).index(name) for name in DOF_NAMES]
    distribution = actuator_force_distribution(plant.vehicle, reaction_on_bogie=True)
    return states[:, positions] @ distribution


def stroke_figures(plant: RailcarPlant, states: np.ndarray, stroke_limit_m: float | None
                   ) -> tuple[float, float | None]:
    """The largest stroke of any actuator over ``states`` (m, :func:`actuator_strokes`) and, with a
    ``stroke_limit_m``, the share of the samples at which an actuator's stroke is beyond it (the
    largest over the actuators; ``None`` without a limit)."""
    strokes = np.abs(actuator_strokes(plant, states))
    peak = float(np.max(strokes)) if strokes.size else 0.0
    if stroke_limit_m is None:
        return peak, None
    return peak, float(np.max(np.mean(strokes > stroke_limit_m, axis=0))) if strokes.size else 0.0


def loop_response(controller: Controller, plant: RailcarPlant):
    """``w -> L(j w) = -K(j w) G(j w)``: the loop broken at the actuator commands.

    Negative-feedback convention, with the controller evaluated as accurately as it allows
    (its ``frequency_response``) and the plant directly (``C (j w I - A)^-1 B``). Nothing is
    checked here: the controller must fit the plant (:func:`railcar.controllers.base.check_plant_fits`).

    Parameters
    ----------
    controller : Controller
        The continuous controller (from the plant's measured outputs to its control inputs).
    plant : RailcarPlant
        The continuous plant (its ``A``, ``B``, ``C``).

    Returns
    -------
    callable
        ``response(w)``: for a frequency ``w`` in rad/s, the return ratio ``L(j w)``, a complex
        ``numpy.ndarray`` of shape (4, 4), dimensionless (N per N).
    """
    A, B, C = plant.A, plant.B, plant.C
    identity = np.eye(A.shape[0])

    def response(w: float) -> np.ndarray:
        s = 1j * w
        G = C @ np.linalg.solve(s * identity - A, B)
        return -controller.frequency_response(s) @ G

    return response


@dataclass(frozen=True)
class LoopPerformance:
    """The run of the paper's disturbance through the loop as built (SI units): the front wheelset's
    peak and rms displacement, the car body's rms and peak lateral acceleration, the rms (largest
    over the actuators) and peak applied force, whether a command reached the force limit and the
    fraction of the samples at which it did (largest over the actuators), and the disturbance's
    scale (N per unit of the noise); the largest actuator stroke (:func:`actuator_strokes`) and,
    with a stroke limit, whether a stroke went beyond it (the run is then beyond the hardware: no end
    stop is modelled) and the fraction of the samples at which it did (largest over the actuators;
    ``False`` and 0 without a limit, as for the force)."""

    front_wheelset_peak_displacement_m: float
    front_wheelset_rms_displacement_m: float
    car_rms_lateral_acceleration_m_s2: float
    car_peak_lateral_acceleration_m_s2: float
    control_force_rms_n: float
    peak_control_force_n: float
    force_limit_reached: bool
    fraction_at_force_limit: float
    disturbance_scale_n: float
    peak_stroke_m: float | None = None
    beyond_stroke_limit: bool = False
    fraction_beyond_stroke_limit: float = 0.0

    def to_dict(self) -> dict[str, float | bool]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class PerformanceRun:
    """What the performance run gave: its figures and the run, or (the loop left the linear model)
    neither and why."""

    performance: LoopPerformance | None
    note: str = ""
    run: SimulationResult | None = field(default=None, repr=False, compare=False)


@dataclass(frozen=True)
class PracticalFigures:
    """The figures of one controller on one set of hardware (SI units; see the module docstring).

    ``sampled_stable`` is the verdict's ``stable`` (``sampled_verdict``: ``stable``, ``too slow`` or
    ``unstable``); ``delay_margin_s``, ``delay_margin_samples``, ``disk_margin`` and
    ``loop_at_a_time`` are the sampled loop's (as built), ``continuous_delay_margin_s`` the
    continuous controller's on the continuous plant. Margins are 0 (delay) and ``None`` (disk) for a
    loop that does not decay; the noise force and the performance only for a stable one.

    Parameters
    ----------
    controller : str
        The controller's name.
    layout : str
        Its sensor layout.
    continuous_stable : bool
        Whether the continuous controller stabilises the continuous plant (with the actuators).
    spectral_radius : float
        The sampled loop's spectral radius, dimensionless (below 1: it decays).
    sampled_stable : bool
        Whether ``sampled_verdict`` is ``stable``.
    noise_force_rms_n : float or None
        The rms force the sensor noise alone causes, the largest over the actuators, N; ``None``
        unless the sampled loop is stable.
    high_frequency_gain : float
        The 2-norm of the controller's response at the Nyquist frequency, N per unit of the measured
        signals (N/m for displacement sensors).
    feedthrough_gain : float
        The 2-norm of the controller's ``D``, in the same units.
    delay_margin_s : float or None
        The sampled loop's delay margin, s: 0 for a loop that does not decay, ``None`` when no
        delay destabilises it.
    delay_margin_frequency_rad_s : float or None
        The frequency that sets it, rad/s; ``None`` without one.
    disk_margin : float or None
        The sampled loop's balanced disk margin ``alpha`` for all channels at once, dimensionless;
        ``None`` for a loop that does not decay (or an infinite margin).
    disk_gain_margin : tuple of float or None
        The gain factors ``(low, high)`` it guarantees, dimensionless (``high`` ``inf`` when
        unbounded); ``None`` with ``disk_margin``.
    disk_phase_margin_deg : float or None
        The phase change it guarantees, degrees; ``None`` with ``disk_margin``.
    loop_at_a_time : list of dict
        One dict per actuator, the others' loops closed: ``gain_margin`` (dimensionless),
        ``phase_margin_deg`` (degrees), ``delay_margin_s`` (s), ``delay_margin_samples`` and
        ``disk_margin`` (dimensionless), each ``None`` when infinite; empty for a loop that does not
        decay.
    min_sample_rate_hz : float or None
        The lowest sample rate from which the loop is stable in the same sense, Hz; ``None`` when it
        was not searched or the loop is not stable at the highest rate scanned.
    performance : LoopPerformance or None
        The run of the paper's disturbance through the loop as built; ``None`` unless the sampled
        loop is stable and the run stays in the linear model (``note`` says why not).
    hardware : dict
        The hardware's settings (``Hardware.to_dict()``), SI units named in the keys.
    sampled_verdict : str, optional
        ``stable`` (default), ``too slow`` or ``unstable`` (module docstring).
    sampled_decay_rate_per_s : float or None, optional
        The sampled loop's slowest decay rate, 1/s (negative: it grows); ``None`` when infinite.
    slowest_time_constant_s : float or None, optional
        Its time constant, s; ``None`` when it does not decay.
    min_decay_rate_per_s : float, optional
        The decay rate required of a stable loop, 1/s; default
        :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S`.
    delay_margin_samples : float or None, optional
        The sampled delay margin in samples, dimensionless (0 for a loop that does not decay).
    delay_margin_whole_samples : int or None, optional
        The most whole samples of extra delay the loop keeps stable with; ``None``: any number.
    continuous_delay_margin_s : float or None, optional
        The continuous controller's delay margin on the continuous plant, s (0 when that loop is
        unstable, ``None`` when infinite).
    continuous_delay_margin_frequency_rad_s : float or None, optional
        The frequency that sets it, rad/s.
    note : str, optional
        Why there is no ``performance`` (empty when there is).
    run : SimulationResult or None, optional
        The performance run's signals (not compared, not in ``to_dict()``); ``None`` without one.
    """

    controller: str
    layout: str
    continuous_stable: bool
    spectral_radius: float
    sampled_stable: bool
    noise_force_rms_n: float | None
    high_frequency_gain: float
    feedthrough_gain: float
    delay_margin_s: float | None
    delay_margin_frequency_rad_s: float | None
    disk_margin: float | None
    disk_gain_margin: tuple[float, float] | None
    disk_phase_margin_deg: float | None
    loop_at_a_time: list[dict[str, float | None]]
    min_sample_rate_hz: float | None
    performance: LoopPerformance | None
    hardware: dict[str, Any]
    sampled_verdict: str = STABLE
    sampled_decay_rate_per_s: float | None = None
    slowest_time_constant_s: float | None = None
    min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S
    delay_margin_samples: float | None = None
    delay_margin_whole_samples: int | None = None
    continuous_delay_margin_s: float | None = None
    continuous_delay_margin_frequency_rad_s: float | None = None
    note: str = ""
    run: SimulationResult | None = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "run"}
        data["performance"] = self.performance.to_dict() if self.performance is not None else None
        data["stable"] = self.sampled_stable
        return data


def _finite(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def practical_figures(controller: Controller, hardware: Hardware = DEFAULT_HARDWARE,
                      plant: RailcarPlant | None = None, duration_s: float = 10.0, seed: int = 0,
                      target_peak_displacement_m: float = 5.0e-3, disturbance_scale_n: float | None = None,
                      rate_search: bool = True, min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S
                      ) -> PracticalFigures:
    """The figures of ``controller`` on ``plant`` (default: its design plant with the hardware's
    actuators).

    The sampled loop is stable when its slowest mode decays at ``min_decay_rate_per_s`` (1/s) or
    faster. ``performance`` runs the paper's disturbance (band-limited, delayed from wheelset to
    wheelset, seed ``seed``) through the digital loop with everything present; its scale is
    ``disturbance_scale_n`` (N per unit of the noise) or, by default, the one that gives the passive
    car ``target_peak_displacement_m`` (the paper's 5 mm) on the same samples of the same
    realisation, so that every controller meets the same force. ``None`` when the sampled loop is
    not stable.

    Parameters
    ----------
    controller : Controller
        The continuous controller (:class:`~railcar.controllers.Controller`).
    hardware : Hardware, optional
        The actuators and the digital implementation; default :data:`DEFAULT_HARDWARE`.
    plant : RailcarPlant or None, optional
        The plant to evaluate on, with its actuators; it must measure and actuate the design
        plant's signals. ``None`` (default): the controller's design plant with ``hardware``'s
        actuators.
    duration_s : float, optional
        The duration of the performance run, s; default 10 s.
    seed : int, optional
        The seed of the disturbance's realisation, 0 or more; default 0.
    target_peak_displacement_m : float, optional
        The passive car's peak front wheelset displacement the disturbance is scaled to, m; default
        5e-3 (the paper's 5 mm). Used when ``disturbance_scale_n`` is ``None``.
    disturbance_scale_n : float or None, optional
        The disturbance's scale, N per unit of the noise; ``None`` (default): from
        ``target_peak_displacement_m``.
    rate_search : bool, optional
        Whether to search the minimum sample rate (:func:`~railcar.controllers.minimum_sample_rate`);
        default True.
    min_decay_rate_per_s : float, optional
        The decay rate the sampled loop must reach to be stable, 1/s, 0 or more; default
        :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S` (0.1 1/s).

    Returns
    -------
    PracticalFigures
        The sampled loop's verdict, noise force, gains, margins, minimum sample rate and
        performance (SI units).

    Raises
    ------
    DigitalImplementationError
        If ``hardware`` is not a :class:`Hardware`, ``min_decay_rate_per_s`` is negative or not
        finite, or the implementation cannot be sampled or discretised as asked
        (:func:`~railcar.controllers.sampled_loop`).
    InterconnectionError
        If ``controller`` is not a controller, or ``plant`` is not a plant or does not measure and
        actuate the design plant's signals.
    SimulationError
        If the sampled loop is stable and ``duration_s`` is not a finite positive number.
    DisturbanceError
        If ``target_peak_displacement_m`` or ``disturbance_scale_n`` (when given) is not a finite
        positive number (checked first, whatever the loop), or the sampled loop is stable and
        ``seed`` is not an integer 0 or more.
    """
    check_controller(controller, InterconnectionError)
    as_instance("hardware", hardware, Hardware, "a railcar.evaluation.Hardware", DigitalImplementationError)
    min_decay_rate_per_s = as_non_negative("minimum decay rate", min_decay_rate_per_s, "1/s",
                                           DigitalImplementationError)
    target_peak_displacement_m = as_positive("target peak displacement", target_peak_displacement_m, "m",
                                             DisturbanceError)
    if disturbance_scale_n is not None:
        disturbance_scale_n = as_positive("disturbance scale", disturbance_scale_n, "N", DisturbanceError)
    evaluation = hardware.plant(controller.plant) if plant is None else check_plant_fits(controller, plant)
    implementation = hardware.implementation
    continuous = controller.closed_loop(evaluation)
    sampled = sampled_loop(controller, implementation, evaluation)
    verdict = sampled.verdict(min_decay_rate_per_s)
    stable = verdict == STABLE
    noise = sampled.noise_force_rms() if stable else None
    nyquist = np.pi * implementation.sample_rate_hz
    high_frequency = float(np.linalg.norm(controller.frequency_response(1j * nyquist), 2))
    feedthrough = float(np.linalg.norm(controller.realization.D, 2))
    if continuous.stable:
        continuous_tau, continuous_crossover = delay_margin(loop_response(controller, evaluation), MARGIN_FREQUENCIES)
    else:
        continuous_tau, continuous_crossover = 0.0, None
    # The margins of the loop as built: the nominal loop must decay (the margins say how far it is from
    # not decaying), however slowly.
    delay, disk, per_loop = None, None, []
    if sampled.stable:
        response = cached_response(sampled.loop_response())  # the delay, disk and per-loop margins share the grid
        frequencies = sampled_frequencies(implementation.sample_time)
        delay = sampled_delay_margin(response, implementation.sample_time, frequencies)
        disk = disk_margin(response, frequencies)
        per_loop = [{"gain_margin": _finite(m.gain_margin), "phase_margin_deg": _finite(m.phase_margin_deg),
                     "delay_margin_s": _finite(m.delay_margin_s),
                     "delay_margin_samples": _finite(m.delay_margin_s / implementation.sample_time),
                     "disk_margin": _finite(m.disk.alpha)}
                    for m in loop_at_a_time(response, frequencies[::LOOP_AT_A_TIME_STRIDE])]
    rate = (minimum_sample_rate(controller, implementation, evaluation, min_decay_rate_per_s=min_decay_rate_per_s)
            if rate_search else None)
    if stable:
        outcome = _performance(controller, evaluation, implementation, duration_s, seed, target_peak_displacement_m,
                               disturbance_scale_n)
    elif verdict == TOO_SLOW:
        outcome = PerformanceRun(None, f"sampled loop too slow: its slowest mode decays at "
                                       f"{sampled.decay_rate_per_s:.3g}/s (time constant {sampled.time_constant_s:.3g} "
                                       f"s), below the {min_decay_rate_per_s:g}/s required")
    else:
        outcome = PerformanceRun(None, f"sampled loop unstable (spectral radius {sampled.spectral_radius:.6g})")
    return PracticalFigures(
        controller=controller.name, layout=controller.sensor_layout, continuous_stable=continuous.stable,
        spectral_radius=sampled.spectral_radius, sampled_stable=stable,
        noise_force_rms_n=float(np.max(noise)) if noise is not None else None,
        high_frequency_gain=high_frequency, feedthrough_gain=feedthrough,
        delay_margin_s=_finite(delay.seconds) if delay is not None else 0.0,
        delay_margin_frequency_rad_s=delay.frequency_rad_s if delay is not None else None,
        disk_margin=_finite(disk.alpha) if disk is not None else None,
        disk_gain_margin=(disk.gain_low, _finite(disk.gain_high) or np.inf) if disk is not None else None,
        disk_phase_margin_deg=disk.phase_deg if disk is not None else None,
        loop_at_a_time=per_loop, min_sample_rate_hz=rate, performance=outcome.performance,
        hardware=hardware.to_dict(), sampled_verdict=verdict,
        sampled_decay_rate_per_s=_finite(sampled.decay_rate_per_s), slowest_time_constant_s=sampled.time_constant_s,
        min_decay_rate_per_s=min_decay_rate_per_s,
        delay_margin_samples=_finite(delay.samples) if delay is not None else 0.0,
        delay_margin_whole_samples=delay.whole_samples if delay is not None else 0,
        continuous_delay_margin_s=_finite(continuous_tau),
        continuous_delay_margin_frequency_rad_s=continuous_crossover, note=outcome.note, run=outcome.run)


def paper_disturbance(plant: RailcarPlant, duration_s: float, seed: int):
    """The paper's unit disturbance as a function of time (N per unit of noise, on four wheelsets):
    one realisation per seed, its white samples held :data:`DISTURBANCE_NOISE_INTERVAL_S`."""
    noise = BandLimitedNoise(duration_s, seed=seed, noise_interval=DISTURBANCE_NOISE_INTERVAL_S)
    delays = wheelset_delays(plant.vehicle, plant.speed_m_s)
    return lambda t: wheelset_signals(noise, t, delays)


def passive_scale(plant: RailcarPlant, duration_s: float, seed: int, target_m: float,
                  sample_time_s: float = DISTURBANCE_NOISE_INTERVAL_S) -> float:
    """The disturbance scale (N per unit) that gives the passive car a peak front wheelset
    displacement of ``target_m``, as in the paper's experiment, on the samples (every
    ``sample_time_s`` s, the disturbance linear between them as the digital run takes it) of the
    realisation :func:`paper_disturbance` gives."""
    from ..controllers import PassiveController
    from ..lti import simulate_system, time_grid

    bare = plant.with_actuator(None)
    time = time_grid(duration_s, sample_time_s)
    unit = paper_disturbance(bare, duration_s, seed)(time)
    run = simulate_system(PassiveController(bare).closed_loop(), time, {"disturbance": unit},
                          outputs=("performance",))
    return target_m / float(np.max(np.abs(run.signal("y_1"))))


def _performance(controller: Controller, plant: RailcarPlant, implementation: DigitalImplementation,
                 duration_s: float, seed: int, target_m: float, scale: float | None) -> PerformanceRun:
    """The paper's disturbance through the digital loop: the scale and the run on the same samples of
    the same realisation."""
    h = implementation.sample_time
    scale = passive_scale(plant, duration_s, seed, target_m, h) if scale is None else scale
    unit = paper_disturbance(plant, duration_s, seed)
    try:
        run = simulate_digital_loop(controller, duration_s, lambda t: unit(t) * scale, implementation, plant)
    except DigitalImplementationError as error:
        return PerformanceRun(None, str(error))
    metrics = run_metrics(run)
    actuators = range(1, plant.B.shape[1] + 1)
    fraction = 0.0
    if implementation.force_limit_n is not None:
        commands = np.column_stack([run.signal(f"u_cmd_{i}") for i in actuators])
        fraction = float(np.max(np.mean(np.abs(commands) >= implementation.force_limit_n, axis=0)))
    peak_stroke, beyond = stroke_figures(plant, run.states, implementation.stroke_limit_m)
    performance = LoopPerformance(
        front_wheelset_peak_displacement_m=metrics["front_wheelset_peak_displacement_m"],
        front_wheelset_rms_displacement_m=metrics["front_wheelset_rms_displacement_m"],
        car_rms_lateral_acceleration_m_s2=metrics["car_rms_lateral_acceleration_m_s2"],
        car_peak_lateral_acceleration_m_s2=metrics["car_peak_lateral_acceleration_m_s2"],
        control_force_rms_n=max(rms(run.signal(f"u_{i}")) for i in actuators),
        peak_control_force_n=metrics["peak_control_force_n"],
        force_limit_reached=fraction > 0.0, fraction_at_force_limit=fraction, disturbance_scale_n=scale,
        peak_stroke_m=peak_stroke, beyond_stroke_limit=bool(beyond), fraction_beyond_stroke_limit=beyond or 0.0)
    return PerformanceRun(performance, "", run)
