"""``railcar stability``: passive stability versus speed and the critical speed."""

from __future__ import annotations

import click

from ..dynamics import analyse_stability, speed_grid
from ..dynamics.stability import DEFAULT_FROM_M_S, DEFAULT_STEP_M_S, DEFAULT_TO_M_S
from ..errors import SpeedError
from ..vehicle import load_vehicle
from .common import json_option, km_h_to_m_s, kmh, params_option, print_json
from .session import Progress


@click.command()
@click.option("--from", "from_kmh", type=float, default=None,
              help=f"lowest speed [km/h]  [default: {kmh(DEFAULT_FROM_M_S)}]")
@click.option("--to", "to_kmh", type=float, default=None,
              help=f"highest speed [km/h]  [default: {kmh(DEFAULT_TO_M_S)}]")
@click.option("--step", "step_kmh", type=float, default=None,
              help=f"grid step [km/h]  [default: {kmh(DEFAULT_STEP_M_S)}]")
@click.option("--plot", "plot_path", metavar="FILE", default=None,
              help="write eigenvalues and largest real part versus speed (PNG, PDF or SVG)")
@params_option
@json_option
def stability(from_kmh: float | None, to_kmh: float | None, step_kmh: float | None, plot_path: str | None,
              vehicle_source: str | None, as_json: bool) -> None:
    """Passive stability versus speed and the critical (hunting) speed."""
    vehicle = load_vehicle(vehicle_source)
    low = DEFAULT_FROM_M_S if from_kmh is None else km_h_to_m_s(from_kmh, "--from")
    high = DEFAULT_TO_M_S if to_kmh is None else km_h_to_m_s(to_kmh, "--to")
    step = DEFAULT_STEP_M_S if step_kmh is None else km_h_to_m_s(step_kmh, "--step")
    if high < low:
        raise SpeedError(f"speed range is empty: --from {kmh(low)} km/h is above --to {kmh(high)} km/h")
    if plot_path is not None:
        from ..output.figures import figure_format

        figure_format(plot_path)  # refuse a bad file name before the work
    count = len(speed_grid(low, high, step))
    with Progress(count, "speeds", f"{count} speeds from {kmh(low)} to {kmh(high)} km/h") as progress:
        analysis = analyse_stability(vehicle, low, high, step, progress)
    if plot_path is not None:
        from ..output import save_figure, stability_figure

        save_figure(stability_figure(analysis), plot_path)
    data = analysis.to_dict()
    if as_json:
        print_json(data)
        return
    critical = analysis.critical
    if critical.unstable_at_start:
        click.echo(f"{vehicle.name}: unstable over the whole range, from {kmh(critical.searched_from_m_s)} "
                   f"to {kmh(high)} km/h (no critical speed)")
    elif critical.speed_m_s is None:
        click.echo(f"{vehicle.name}: stable from {kmh(low)} to {kmh(high)} km/h (no critical speed)")
    else:
        where = f", below the range asked for (from {kmh(low)} km/h)" if critical.below_range else ""
        click.echo(f"{vehicle.name}: critical speed {critical.speed_m_s:.3f} m/s "
                   f"({data['critical_speed_km_h']:.1f} km/h), {critical.frequency_hz:.3f} Hz, "
                   f"mode {', '.join(critical.mode.dominant_dofs)}{where}")
    click.echo(f"{'km/h':>8} {'max Re [1/s]':>13} {'f [Hz]':>8} {'zeta':>8}  {'state':8}  dominant DOFs")
    for row in data["rows"]:
        click.echo(f"{row['speed_km_h']:8.1f} {row['max_real_eigenvalue_per_s']:13.4f} "
                   f"{row['least_stable_frequency_hz']:8.3f} {row['least_stable_damping_ratio']:8.4f}  "
                   f"{row['state']:8}  {', '.join(row['least_stable_dofs'])}")
    if plot_path is not None:
        click.echo(f"wrote {plot_path}")
