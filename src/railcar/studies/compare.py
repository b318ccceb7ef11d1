"""Every controller on the same real hardware, side by side (``railcar compare``).

For each sensor layout, each controller is designed (the paper's sliding-manifold design on the
ideal plant, as the paper does; the constrained sliding-manifold design, LQG and H-infinity on the
plant with its actuators, whose models they use; skyhook and the passive car need none) and judged
on the plant with the actuators by :func:`railcar.evaluation.practical_figures`: the sampled loop,
the noise-induced force, the margins of the loop as built, the minimum sample rate and the paper's
disturbance with everything present. A sampled loop is stable when its slowest mode decays at
``min_decay_rate_per_s`` or faster (default :data:`~railcar.controllers.base.MIN_DECAY_RATE_PER_S`);
one that decays more slowly is "too slow". Trade-off curves: displacement against noise-induced
force (the constrained sliding-manifold search's candidates) and against sample rate (every
controller, the continuous loop with the implementation's delay plus half a sample, where the
sampled loop is stable).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..controllers import CONTROLLERS, Controller, case_labels, controller_case, sampled_loop
from ..controllers.base import MIN_DECAY_RATE_PER_S
from ..controllers.sliding_manifold import disturbance_rms_ratios
from ..dynamics import PAPER_SPEED_M_S, build_plant
from ..errors import ExperimentError, RailcarError
from ..evaluation import DEFAULT_HARDWARE, Hardware, PracticalFigures, practical_figures
from ..evaluation.hardware import LoopPerformance
from ..units import as_non_negative, as_positive, as_speed, m_s_to_kmh
from ..vehicle import VehicleParameters
from .designs import design_case

__all__ = ["COMPARED", "ComparisonConfig", "ComparisonEntry", "ComparisonResult", "compare_controllers"]

#: The cases ``railcar compare`` runs by default: every registered method on the paper's two layouts.
COMPARED = case_labels(tuple(CONTROLLERS), ("wheelset", "bogie"))
#: Sample rates of the trade-off against sample rate, Hz.
TRADE_OFF_RATES_HZ = (250.0, 500.0, 1000.0, 2000.0, 5000.0, 10000.0, 20000.0)

#: The figures of the performance run in a row (every figure of :class:`~railcar.evaluation.hardware.LoopPerformance`).
PERFORMANCE_FIGURES = tuple(f.name for f in dataclasses.fields(LoopPerformance))

Progress = Callable[[int], object]


@dataclass(frozen=True)
class ComparisonConfig:
    """What to compare, on which hardware, at which speed (m/s): ``controllers`` are cases
    (:func:`railcar.controllers.case_labels`; a bare method on its first layout); a sampled loop is
    stable when its slowest mode decays at ``min_decay_rate_per_s`` (1/s) or faster."""

    speed_m_s: float = PAPER_SPEED_M_S
    controllers: tuple[str, ...] = COMPARED
    hardware: Hardware = DEFAULT_HARDWARE
    duration_s: float = 10.0
    seed: int = 0
    target_peak_displacement_m: float = 5.0e-3
    min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_m_s", as_speed(self.speed_m_s))
        object.__setattr__(self, "min_decay_rate_per_s", as_non_negative(
            "minimum decay rate", self.min_decay_rate_per_s, "1/s", ExperimentError))
        object.__setattr__(self, "duration_s", as_positive("duration", self.duration_s, "s", ExperimentError))
        object.__setattr__(self, "controllers", case_labels(self.controllers))


@dataclass(frozen=True)
class ComparisonEntry:
    """One case (a controller on one layout): its figures, or why it could not be designed."""

    case: str
    controller_name: str
    layout: str
    controller: Controller | None = field(repr=False)
    figures: PracticalFigures | None = field(repr=False)
    rate_trade_off: list[dict[str, Any]] = field(default_factory=list, repr=False)
    error: str | None = None

    def to_dict(self) -> dict[str, Any]:
        base = {"case": self.case, "controller": self.controller_name, "layout": self.layout}
        if self.figures is None:
            return base | {"stable": False, "designed": False, "error": self.error}
        f = self.figures
        performance = f.performance
        return base | {
            "designed": True,
            "stable": f.sampled_stable,
            "sampled_verdict": f.sampled_verdict,
            "sampled_decay_rate_per_s": f.sampled_decay_rate_per_s,
            "slowest_time_constant_s": f.slowest_time_constant_s,
            "min_decay_rate_per_s": f.min_decay_rate_per_s,
            "continuous_stable": f.continuous_stable,
            "spectral_radius": f.spectral_radius,
        } | {name: getattr(performance, name) if performance is not None else None for name in PERFORMANCE_FIGURES} | {
            "noise_force_rms_n": f.noise_force_rms_n,
            "high_frequency_gain_si": f.high_frequency_gain,
            "delay_margin_s": f.delay_margin_s,
            "delay_margin_samples": f.delay_margin_samples,
            "delay_margin_whole_samples": f.delay_margin_whole_samples,
            "continuous_delay_margin_s": f.continuous_delay_margin_s,
            "disk_margin": f.disk_margin,
            "disk_phase_margin_deg": f.disk_phase_margin_deg,
            "loop_at_a_time": f.loop_at_a_time,
            "min_sample_rate_hz": f.min_sample_rate_hz,
            "controller_order": self.controller.realization.order if self.controller is not None else None,
            "note": f.note,
            "rate_trade_off": self.rate_trade_off,
        }


@dataclass(frozen=True)
class ComparisonResult:
    config: ComparisonConfig
    vehicle: VehicleParameters
    entries: list[ComparisonEntry]
    noise_trade_off: dict[str, list[dict[str, Any]]]

    @property
    def layouts(self) -> tuple[str, ...]:
        """The sensor layouts of the cases, in order (the passive car's alone if it is the only one)."""
        measuring = [e.layout for e in self.entries if CONTROLLERS[e.controller_name].measures] or [
            e.layout for e in self.entries]
        return tuple(dict.fromkeys(measuring))

    def entries_on(self, layout: str) -> list[ComparisonEntry]:
        """The cases on ``layout``, with those that measure nothing (the passive car)."""
        return [e for e in self.entries if e.layout == layout or not CONTROLLERS[e.controller_name].measures]

    def to_dict(self) -> dict[str, Any]:
        return {"vehicle": self.vehicle.name, "speed_m_s": self.config.speed_m_s,
                "speed_km_h": m_s_to_kmh(self.config.speed_m_s), "hardware": self.config.hardware.to_dict(),
                "duration_s": self.config.duration_s, "seed": self.config.seed,
                "min_decay_rate_per_s": self.config.min_decay_rate_per_s,
                "controllers": [entry.to_dict() for entry in self.entries],
                "noise_trade_off": self.noise_trade_off}


def rate_trade_off(controller: Controller, plant: Any, hardware: Hardware,
                   rates_hz: tuple[float, ...] = TRADE_OFF_RATES_HZ,
                   min_decay_rate_per_s: float = MIN_DECAY_RATE_PER_S) -> list[dict[str, Any]]:
    """Front wheelset displacement and car body acceleration rms ratios to the passive car (continuous
    loop behind the implementation's delay plus half a sample) and the sampled loop's verdict at each
    rate (stable: its slowest mode decays at ``min_decay_rate_per_s`` or faster)."""
    points = []
    for rate in rates_hz:
        implementation = hardware.implementation.with_rate(rate)
        loop = sampled_loop(controller, implementation, plant)
        verdict = loop.verdict(min_decay_rate_per_s)
        stable = loop.decays(min_decay_rate_per_s)
        delay = (implementation.delay_samples + 0.5) / rate
        ratios = disturbance_rms_ratios(controller, plant, delay) if stable else {}
        points.append({"sample_rate_hz": rate, "stable": stable, "sampled_verdict": verdict,
                       "slowest_time_constant_s": loop.time_constant_s,
                       "displacement_rms_ratio": ratios.get("y_1"),
                       "car_acceleration_rms_ratio": ratios.get("car_lateral_acceleration")})
    return points


def compare_controllers(vehicle: VehicleParameters, config: ComparisonConfig | None = None,
                        progress: Progress | None = None) -> ComparisonResult:
    """Design and judge every controller of ``config`` on every layout (module docstring);
    ``progress(1)`` after each controller."""
    config = config or ComparisonConfig()
    hardware = config.hardware
    entries: list[ComparisonEntry] = []
    noise_trade_off: dict[str, list[dict[str, Any]]] = {}
    for label in config.controllers:
        case = controller_case(label)
        name, layout = case.method, case.layout
        actuated = hardware.plant(build_plant(vehicle, config.speed_m_s, layout))
        try:
            controller = design_case(case, vehicle, config.speed_m_s, hardware)
        except RailcarError as error:
            entries.append(ComparisonEntry(label, name, layout, None, None, error=str(error)))
            if progress is not None:
                progress(1)
            continue
        figures = practical_figures(controller, hardware, plant=actuated, duration_s=config.duration_s,
                                    seed=config.seed, target_peak_displacement_m=config.target_peak_displacement_m,
                                    min_decay_rate_per_s=config.min_decay_rate_per_s)
        entries.append(ComparisonEntry(label, name, layout, controller, figures,
                                       rate_trade_off(controller, actuated, hardware,
                                                      min_decay_rate_per_s=config.min_decay_rate_per_s)))
        search = getattr(controller, "search", None)
        if search:
            noise_trade_off[layout] = [
                {key: candidate.get(key) for key in ("nu", "eps_s", "sliding_pole_per_s", "noise_force_rms_n",
                                                     "displacement_rms_ratio", "car_acceleration_rms_ratio")}
                for candidate in search["candidates"] if candidate.get("displacement_rms_ratio") is not None]
        if progress is not None:
            progress(1)
    return ComparisonResult(config, vehicle, entries, noise_trade_off)


def comparison_steps(config: ComparisonConfig) -> int:
    return len(config.controllers)
