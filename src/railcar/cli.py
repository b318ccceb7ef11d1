"""The ``railcar`` command line. Speeds are km/h here, m/s in the Python API.

Every command takes ``--params FILE`` (a TOML vehicle, or the name of a bundled
one; the default vehicle otherwise). With ``--json`` a command prints exactly one
JSON object on stdout. Any invalid input prints one line ``railcar: error: ...``
on stderr and exits with status 2, without a traceback.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import click
import numpy as np

from .analysis import (
    PBH_RTOL,
    controllability_margin,
    in_open_left_half_plane,
    invariant_zeros,
    least_stable_mode,
    modal_analysis,
    observability_margin,
    relative_degree,
)
from .errors import RailcarError, SpeedError
from .export import EXPORT_FORMATS, export_controller, export_plant
from .parameters import load_vehicle
from .plant import KMH_PER_M_S, build_plant
from .stability import critical_speed, speed_grid, stability_sweep

EXIT_USAGE = 2


def _speed_m_s(speed_kmh: float, option: str = "--speed") -> float:
    if not np.isfinite(speed_kmh) or speed_kmh <= 0.0:
        raise SpeedError(f"{option} must be a finite positive speed in km/h, got {speed_kmh:g}")
    return speed_kmh / KMH_PER_M_S


def _emit_json(payload: dict[str, Any]) -> None:
    click.echo(json.dumps(payload, indent=1, allow_nan=False))


def _finite_or_none(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


params_option = click.option(
    "--params", "params", metavar="FILE", default=None,
    help="vehicle parameter file (TOML) or bundled vehicle name; default vehicle otherwise")
json_option = click.option("--json", "as_json", is_flag=True, help="print one JSON object on stdout")


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="railcar")
def cli() -> None:
    """Lateral dynamics and robust active control of a two-bogie railway car."""


@cli.command()
@click.option("--speed", type=float, default=300.0, show_default=True, help="speed [km/h]")
@click.option("--sensors", default="wheelset", show_default=True,
              help="wheelset, bogie, or a comma list of DOF names (suffix _dot for velocities)")
@params_option
@json_option
def model(speed: float, sensors: str, params: str | None, as_json: bool) -> None:
    """The 34-state plant at one speed: modes, relative degree, zeros, controllability."""
    vehicle = load_vehicle(params)
    plant = build_plant(vehicle, _speed_m_s(speed), sensors)
    degree = relative_degree(plant)
    zeros = invariant_zeros(plant)
    least = least_stable_mode(plant)
    ctrb, _ = controllability_margin(plant.A, plant.B)
    obsv, _ = observability_margin(plant.A, plant.C)
    oscillatory = [m for m in modal_analysis(plant) if m.eigenvalue.imag > 0]
    payload = {
        "vehicle": vehicle.name,
        "speed_m_s": plant.speed_m_s,
        "speed_km_h": speed,
        "sensors": plant.sensors.name,
        "outputs": list(plant.output_names),
        "n_states": plant.n_states,
        "n_inputs": plant.n_inputs,
        "n_outputs": plant.n_outputs,
        "max_real_eigenvalue": float(least.eigenvalue.real),
        "stable": bool(least.eigenvalue.real < 0),
        "least_stable_mode": {"frequency_hz": least.frequency_hz, "damping_ratio": least.damping_ratio,
                              "dominant_dofs": least.dominant_dofs},
        "least_damped_oscillatory_mode": _mode_json(min(oscillatory, key=lambda m: m.damping_ratio))
        if oscillatory else None,
        "relative_degree": degree.rho,
        "row_relative_degrees": list(degree.row_degrees),
        "markov_parameter": degree.markov_parameter.tolist() if degree.markov_parameter is not None
        else None,
        "markov_parameter_condition_number": _finite_or_none(degree.condition_number),
        "markov_parameter_invertible": degree.invertible,
        "invariant_zeros_count": len(zeros),
        "invariant_zeros_max_real": float(np.max(zeros.real)) if len(zeros) else None,
        "minimum_phase": in_open_left_half_plane(zeros),
        "controllable": ctrb > PBH_RTOL,
        "observable": obsv > PBH_RTOL,
        "controllability_margin": ctrb,
        "observability_margin": obsv,
    }
    if as_json:
        _emit_json(payload)
        return
    click.echo(f"vehicle {vehicle.name} at {speed:g} km/h ({plant.speed_m_s:.3f} m/s), "
               f"sensors {plant.sensors.name}: {', '.join(plant.output_names)}")
    click.echo(f"  states {plant.n_states}, inputs {plant.n_inputs}, outputs {plant.n_outputs}")
    click.echo(f"  largest real eigenvalue {payload['max_real_eigenvalue']:.4f} 1/s "
               f"({'stable' if payload['stable'] else 'UNSTABLE'}); least stable mode "
               f"{least.frequency_hz:.3f} Hz, damping {least.damping_ratio:.3f}, "
               f"{', '.join(least.dominant_dofs)}")
    if payload["least_damped_oscillatory_mode"]:
        m = payload["least_damped_oscillatory_mode"]
        click.echo(f"  least damped oscillatory mode {m['frequency_hz']:.3f} Hz, damping "
                   f"{m['damping_ratio']:.4f}, {', '.join(m['dominant_dofs'])}")
    if degree.uniform:
        click.echo(f"  relative degree rho = {degree.rho}, H_rho (condition {degree.condition_number:.3g}):")
        click.echo("    " + np.array2string(degree.markov_parameter, precision=5).replace("\n", "\n    "))
    else:
        click.echo(f"  non-uniform relative degree: rows {list(degree.row_degrees)}")
    click.echo(f"  {len(zeros)} invariant zeros, largest real part "
               f"{payload['invariant_zeros_max_real']}: "
               f"{'minimum phase' if payload['minimum_phase'] else 'NOT minimum phase'}")
    click.echo(f"  controllable {payload['controllable']} (PBH margin {ctrb:.2e}), "
               f"observable {payload['observable']} (PBH margin {obsv:.2e})")


def _mode_json(mode) -> dict[str, Any]:
    return {"eigenvalue": [mode.eigenvalue.real, mode.eigenvalue.imag], "frequency_hz": mode.frequency_hz,
            "damping_ratio": mode.damping_ratio, "dominant_dofs": mode.dominant_dofs}


@cli.command()
@click.option("--from", "from_kmh", type=float, default=50.0, show_default=True, help="lowest speed [km/h]")
@click.option("--to", "to_kmh", type=float, default=500.0, show_default=True, help="highest speed [km/h]")
@click.option("--step", "step_kmh", type=float, default=5.0, show_default=True, help="grid step [km/h]")
@click.option("--plot", "plot_path", metavar="FILE", default=None,
              help="write eigenvalues and largest real part versus speed (PNG or PDF)")
@params_option
@json_option
def stability(from_kmh: float, to_kmh: float, step_kmh: float, plot_path: str | None,
              params: str | None, as_json: bool) -> None:
    """Passive stability versus speed and the critical (hunting) speed."""
    vehicle = load_vehicle(params)
    if to_kmh < from_kmh:
        raise SpeedError(f"speed range is empty: --from {from_kmh:g} km/h is above --to {to_kmh:g} km/h")
    grid = speed_grid(_speed_m_s(from_kmh, "--from"), _speed_m_s(to_kmh, "--to"),
                      _speed_m_s(step_kmh, "--step"))
    points = stability_sweep(vehicle, grid)
    critical = critical_speed(vehicle, points=points)
    if plot_path is not None:
        from .plots import plot_stability, save_figure

        save_figure(plot_stability(points, critical, f"passive stability of {vehicle.name}"), plot_path)
    rows = [{"speed_m_s": p.speed_m_s, "speed_km_h": p.speed_m_s * KMH_PER_M_S,
             "max_real_eigenvalue": p.max_real_eigenvalue,
             "least_stable_frequency_hz": p.least_stable.frequency_hz,
             "least_stable_damping_ratio": p.least_stable.damping_ratio,
             "least_stable_dofs": p.least_stable.dominant_dofs} for p in points]
    payload = {
        "vehicle": vehicle.name,
        "critical_speed_m_s": critical.speed_m_s,
        "critical_speed_km_h": critical.speed_m_s * KMH_PER_M_S if critical.speed_m_s else None,
        "critical_frequency_hz": critical.frequency_hz,
        "critical_mode": critical.mode.dominant_dofs if critical.mode else None,
        "rows": rows,
    }
    if as_json:
        _emit_json(payload)
        return
    if critical.speed_m_s is None:
        click.echo(f"{vehicle.name}: stable from {from_kmh:g} to {to_kmh:g} km/h (no critical speed)")
    else:
        click.echo(f"{vehicle.name}: critical speed {critical.speed_m_s:.3f} m/s "
                   f"({critical.speed_m_s * KMH_PER_M_S:.1f} km/h), {critical.frequency_hz:.3f} Hz, "
                   f"mode {', '.join(critical.mode.dominant_dofs)}")
    click.echo(f"{'km/h':>8} {'max Re [1/s]':>13} {'f [Hz]':>8} {'zeta':>8}  dominant DOFs")
    for row in rows:
        click.echo(f"{row['speed_km_h']:8.1f} {row['max_real_eigenvalue']:13.4f} "
                   f"{row['least_stable_frequency_hz']:8.3f} {row['least_stable_damping_ratio']:8.4f}  "
                   f"{', '.join(row['least_stable_dofs'])}")
    if plot_path is not None:
        click.echo(f"wrote {plot_path}")


@cli.command()
@click.option("--speed", type=float, default=300.0, show_default=True, help="speed [km/h]")
@click.option("--sensors", default="wheelset", show_default=True, help="wheelset, bogie or a comma list")
@click.option("--format", "file_format", type=click.Choice(EXPORT_FORMATS), required=True)
@click.argument("file", type=click.Path(dir_okay=False))
@params_option
def export(speed: float, sensors: str, file_format: str, file: str, params: str | None) -> None:
    """Write the plant (matrices and names) to FILE as MATLAB .mat or JSON."""
    plant = build_plant(load_vehicle(params), _speed_m_s(speed), sensors)
    export_plant(plant, file, file_format)
    click.echo(f"wrote {file} ({file_format}, {plant.n_states} states, sensors {plant.sensors.name})",
               err=True)


def _parse_poles(text: str | None) -> list[complex] | None:
    if text is None:
        return None
    try:
        return [complex(part.strip().replace(" ", "")) for part in text.split(",") if part.strip()]
    except ValueError:
        raise click.BadParameter(f"cannot read {text!r} as a comma list of numbers such as "
                                 f"-10,-12 or -5+3j,-5-3j", param_hint="--sliding-poles") from None


def _complex_list(values: np.ndarray) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in values]


@cli.command()
@click.option("--speed", type=float, default=300.0, show_default=True, help="speed [km/h]")
@click.option("--sensors", default="wheelset", show_default=True, help="wheelset, bogie or a comma list")
@click.option("--eps", type=float, default=None, help="singular-perturbation parameter (default: chosen)")
@click.option("--nu", type=int, default=None, help="controller order per channel (default rho)")
@click.option("--rho", type=int, default=None,
              help="design relative degree (default the plant's; larger neglects small Markov parameters)")
@click.option("--sliding-poles", "sliding_poles", default=None, metavar="LIST",
              help="rho sliding poles in rad/s, e.g. --sliding-poles=-10,-12 (default all -10)")
@click.option("--boundary-layer", type=click.Choice(["repeated", "butterworth"]), default="butterworth",
              show_default=True, help="boundary-layer polynomial roots (in p = eps s)")
@click.option("--proceed", is_flag=True, help="design even if an assumption fails (reported as warnings)")
@click.option("--export", "export_path", metavar="FILE", default=None, help="write the controller to FILE")
@click.option("--format", "file_format", type=click.Choice(EXPORT_FORMATS), default="json", show_default=True)
@click.option("--sample-rate", type=float, default=None, help="also export a discretisation at this rate [Hz]")
@params_option
@json_option
def design(speed: float, sensors: str, eps: float | None, nu: int | None, rho: int | None,
           sliding_poles: str | None, boundary_layer: str, proceed: bool, export_path: str | None,
           file_format: str, sample_rate: float | None, params: str | None, as_json: bool) -> None:
    """Design the paper's sliding-manifold output feedback (Theorem 1) for one sensor layout."""
    from .design import SlidingManifoldDesigner, max_stable_eps

    plant = build_plant(load_vehicle(params), _speed_m_s(speed), sensors)
    designer = SlidingManifoldDesigner(nu=nu, rho=rho, sliding_poles=_parse_poles(sliding_poles),
                                       boundary_layer=boundary_layer, eps=eps, proceed=proceed)
    controller = designer.design(plant)
    scan_upper = 10.0
    eps_0 = max_stable_eps(controller, upper=scan_upper)
    slow, fast = controller.split_poles()
    frequencies = np.logspace(-2, 4, 50)
    realization_error = max(
        float(np.linalg.norm(controller.realization.frequency_response(1j * w) - controller.fraction(1j * w), 2)
              / np.linalg.norm(controller.fraction(1j * w), 2)) for w in frequencies)
    payload = {
        "vehicle": plant.params.name,
        "speed_m_s": plant.speed_m_s,
        "sensors": plant.sensors.name,
        "outputs": list(plant.output_names),
        "rho": controller.rho,
        "nu": controller.nu,
        "eps": controller.eps,
        "eps_max_stable": eps_0 if eps_0 is not None and eps_0 < scan_upper else None,
        "eps_max_stable_note": ("stable for every eps scanned up to 10" if eps_0 == scan_upper else
                                "unstable as eps -> 0" if eps_0 is None else
                                "largest eps with the closed loop stable on all of (0, eps]"),
        "controller_order": controller.controller_order,
        "closed_loop_order": plant.n_states + controller.controller_order,
        "closed_loop_max_real_eigenvalue": controller.closed_loop_max_real_eigenvalue,
        "time_scale_separation": controller.time_scale_separation,
        "decentralised": controller.decentralised,
        "H_rho": controller.H_rho.tolist(),
        "sliding_roots": _complex_list(controller.sliding_roots),
        "boundary_layer_roots": _complex_list(controller.boundary_layer_roots),
        "slow_poles": _complex_list(slow),
        "fast_poles": _complex_list(fast),
        "realization": controller.realization.method,
        "realization_max_relative_error": realization_error,
        "neglected_markov": {str(k): v for k, v in controller.neglected_markov.items()},
        "assumptions": controller.assumptions.as_dict(),
        "warnings": list(controller.warnings),
    }
    if export_path is not None:
        export_controller(controller, export_path, file_format, sample_rate)
    if as_json:
        _emit_json(payload)
        return
    click.echo(f"sliding-manifold controller for {plant.params.name} at {speed:g} km/h, sensors "
               f"{plant.sensors.name} ({', '.join(plant.output_names)})")
    click.echo(f"  rho = {controller.rho}, nu = {controller.nu}, eps = {controller.eps:.4g}, "
               f"controller order {controller.controller_order}, "
               f"{'decentralised' if controller.decentralised else 'fully coupled'}")
    click.echo(f"  closed loop: largest real part {payload['closed_loop_max_real_eigenvalue']:.4f} 1/s, "
               f"fast/slow separation {controller.time_scale_separation:.3g}; eps_0 = "
               f"{payload['eps_max_stable'] if payload['eps_max_stable'] is not None else '-'} "
               f"({payload['eps_max_stable_note']})")
    click.echo(f"  realisation: {controller.realization.method}; largest relative error against "
               f"D(eps s)^-1 N(s) at 50 frequencies {realization_error:.2e}")
    click.echo("  assumptions:")
    for name, check in payload["assumptions"].items():
        click.echo(f"    {'pass' if check['passed'] else 'FAIL'}  {name}: {check['detail']}")
    for warning in controller.warnings:
        click.echo(f"  warning: {warning}")
    if export_path is not None:
        click.echo(f"wrote {export_path}")


@cli.command()
@click.option("--out", "out_dir", default="reproduction", show_default=True, metavar="DIR",
              help="folder for the figures, summary.json, timeseries.csv and report.md")
@click.option("--speed", type=float, default=300.0, show_default=True, help="speed [km/h]")
@click.option("--seed", type=int, default=0, show_default=True, help="seed of the random disturbance")
@click.option("--duration", type=float, default=10.0, show_default=True, help="simulated time [s]")
@click.option("--dt", type=float, default=1e-3, show_default=True, help="time step [s]")
@click.option("--band", nargs=2, type=float, default=(0.5, 10.0), show_default=True, metavar="LOW HIGH",
              help="disturbance band [Hz]")
@click.option("--target-mm", type=float, default=5.0, show_default=True,
              help="open-loop peak front wheelset displacement the disturbance is scaled to [mm]")
@params_option
@json_option
def reproduce(out_dir: str, speed: float, seed: int, duration: float, dt: float, band: tuple[float, float],
              target_mm: float, params: str | None, as_json: bool) -> None:
    """The paper's experiment (Section 4): Figures 3 to 5, summary, time series and report."""
    from .experiment import ExperimentConfig, run_paper_experiment, summary
    from .report import write_reproduction

    config = ExperimentConfig(speed_m_s=_speed_m_s(speed), seed=seed, duration=duration, dt=dt,
                              band_hz=(band[0], band[1]), target_peak_displacement_m=target_mm * 1e-3)
    result = run_paper_experiment(load_vehicle(params), config)
    written = write_reproduction(result, out_dir)
    data = summary(result)
    if as_json:
        _emit_json({key: data[key] for key in ("speed_m_s", "seed")}
                   | {run: {k: v for k, v in data[run].items() if k != "metrics"}
                      for run in ("open_loop", "colocated", "non_colocated")}
                   | {"files": [str(path) for path in written]})
        return
    click.echo(f"reproduced Section 4 on {result.params.name} at {speed:g} km/h, seed {seed}:")
    for run in ("open_loop", "colocated", "non_colocated"):
        entry = data[run]
        force = entry["peak_control_force_n"]
        click.echo(f"  {run:14s} front wheelset peak {entry['front_wheelset_peak_displacement_m'] * 1e3:8.4f} mm, "
                   f"car lateral acceleration peak {entry['car_peak_lateral_acceleration_m_s2']:.4f} m/s^2 "
                   f"(rms {entry['car_rms_lateral_acceleration_m_s2']:.4f})"
                   + (f", peak force {force / 1e3:.2f} kN" if force is not None else ""))
    click.echo(f"wrote {len(written)} files to {out_dir}: {', '.join(path.name for path in written)}")


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the command, turning every input error into one line and exit status 2."""
    try:
        cli.main(args=argv, prog_name="railcar", standalone_mode=False)
    except RailcarError as error:
        click.echo(f"railcar: error: {error}", err=True)
        return EXIT_USAGE
    except click.exceptions.Abort:
        click.echo("railcar: aborted", err=True)
        return 1
    except click.ClickException as error:
        click.echo(f"railcar: error: {error.format_message()}", err=True)
        return EXIT_USAGE
    except OSError as error:
        where = f" {error.filename!r}" if getattr(error, "filename", None) else ""
        click.echo(f"railcar: error: cannot write or read{where}: {error.strerror or error}", err=True)
        return EXIT_USAGE
    return 0


if __name__ == "__main__":
    sys.exit(main())
