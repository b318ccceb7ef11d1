"""Benchmark: uncertain vehicles evaluated per second, railcar's sweep against a plain python-control loop.

The work per vehicle: the default uncertainty model's sample; for each fixed controller (the passive
car, the paper's colocated design, LQG and skyhook, designed on the nominal vehicle at 300 km/h)
the closed loop on the sample's plant with the default actuators, its largest real pole, and the
H2 figures (rms of the wheelsets, the floor points and the actuator forces under unit white forces,
by Lyapunov).

* railcar: ``run_robustness`` with the sampled-loop, eps_0, worst-case and speed figures off, on 1
  process and on 2 (the time includes the designs and starting the worker processes);
* the plain loop: the same plants (railcar's ``build_plant``, once per vehicle and actuator
  variant), then for each controller python-control's ``ss`` of plant and controller, ``feedback``
  (positive sign, u = K y, the controller padded to the plant's disturbance inputs and performance
  outputs), ``poles()`` and ``lyap``, and the figures from the covariance, in a Python loop; the
  designs are made before its clock starts.

The plain loop's figures are compared with railcar's table for the same samples (the largest
relative difference is printed): both compute the same thing. The BLAS runs on one thread in both
(threadpoolctl, as railcar's sweep does per task): the work is many small matrices. Run:
``python benchmarks/robustness.py`` (about half a minute). The last line reads
``vehicles_per_s_1_process=<n> vehicles_per_s_2_processes=<n> plain_vehicles_per_s=<n> ratio_2_processes_vs_plain=<n>``.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.linalg
from machine import machine_line
from threadpoolctl import threadpool_limits

from railcar.dynamics import FLOOR_ACCELERATIONS
from railcar.dynamics.plant import APPLIED_FORCES
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.studies import design_controller
from railcar.studies.designs import evaluation_plant
from railcar.studies.robustness import RobustnessConfig, run_robustness
from railcar.vehicle import VehicleParameters, load_uncertainty

SPEED = 300 / 3.6
CONTROLLERS = ("passive", "colocated", "lqg", "skyhook")
SWEEP_SAMPLES = 2000
PLAIN_SAMPLES = 100
FIGURES = ("max_real_eigenvalue_per_s", "h2_wheelset_rms_m", "h2_floor_acc_rms_m_s2", "h2_force_rms_n")


def sweep(vehicle: VehicleParameters, samples: int, workers: int) -> tuple[float, list[dict]]:
    config = RobustnessConfig(samples=samples, seed=0, controllers=CONTROLLERS, sampled=False, eps_margin=False,
                              worst_case=False, critical_speeds=False, stability_map=False, workers=workers)
    start = time.perf_counter()
    result = run_robustness(vehicle, config)
    return samples / (time.perf_counter() - start), result.rows


def plain_figures(control, plant, controller) -> dict[str, float]:
    """One closed loop, python-control only: its largest real pole and the H2 figures."""
    names = list(plant.performance_names)
    groups = {"h2_wheelset_rms_m": [f"y_{w}" for w in "1234"], "h2_floor_acc_rms_m_s2": list(FLOOR_ACCELERATIONS)}
    if controller is not None:
        groups["h2_force_rms_n"] = list(APPLIED_FORCES)
    rows = [names.index(n) for group in groups.values() for n in group]
    n_u, n_d, n_y, n_z = plant.B.shape[1], plant.B_disturbance.shape[1], plant.C.shape[0], len(rows)
    D = np.zeros((n_y + n_z, n_u + n_d))
    D[n_y:, :n_u] = plant.D_performance_control[rows]
    D[n_y:, n_u:] = plant.D_performance_disturbance[rows]
    G = control.ss(plant.A, np.hstack([plant.B, plant.B_disturbance]),
                   np.vstack([plant.C, plant.C_performance[rows]]), D)
    if controller is None:
        loop = control.ss(G.A, G.B[:, n_u:], G.C[n_y:], G.D[n_y:, n_u:])
    else:
        r = controller.realization
        K = control.ss(r.A, np.hstack([r.B, np.zeros((r.A.shape[0], n_z))]),
                       np.vstack([r.C, np.zeros((n_d, r.A.shape[0]))]),
                       np.block([[r.D, np.zeros((n_u, n_z))], [np.zeros((n_d, n_y + n_z))]]))
        closed = control.feedback(G, K, sign=1)
        loop = control.ss(closed.A, closed.B[:, n_u:], closed.C[n_y:], closed.D[n_y:, n_u:])
    figures = {"max_real_eigenvalue_per_s": float(np.max(loop.poles().real))}
    if figures["max_real_eigenvalue_per_s"] < 0:
        # Balanced first (a diagonal similarity), as a careful user would: on the raw loop, whose
        # states span twelve decades, lyap's answer can be wrong by orders of magnitude.
        _, (scale, _) = scipy.linalg.matrix_balance(loop.A, permute=False, separate=True)
        A, B, C = loop.A * scale / scale[:, None], loop.B / scale[:, None], loop.C * scale
        P = control.lyap(A, B @ B.T)
        variances = np.diag(C @ P @ C.T)
        start = 0
        for key, group in groups.items():
            figures[key] = float(np.sqrt(np.max(variances[start:start + len(group)])))
            start += len(group)
        figures.setdefault("h2_force_rms_n", 0.0)
    return figures


def plain(vehicle: VehicleParameters, samples: int, of: int) -> tuple[float, dict[tuple[int, str], dict[str, float]]]:
    """The first ``samples`` of the sweep's ``of`` (a Latin hypercube depends on its size)."""
    import control  # here: the sweep's worker processes need not import it

    drawn = load_uncertainty().sample(vehicle, of, seed=0)
    controllers = {name: design_controller(name, vehicle, SPEED, DEFAULT_HARDWARE) for name in CONTROLLERS}
    found = {}
    start = time.perf_counter()
    for index in range(samples):
        sample = drawn.vehicle(vehicle, index)
        plants = {}
        for name, controller in controllers.items():
            variant = (controller is None, getattr(controller, "sensor_layout", None))
            if variant not in plants:
                plants[variant] = evaluation_plant(name, sample, SPEED, DEFAULT_HARDWARE)
            found[index, name] = plain_figures(control, plants[variant], controller)
    return samples / (time.perf_counter() - start), found


def largest_difference(rows: list[dict], reference: dict[tuple[int, str], dict[str, float]]) -> float:
    worst = 0.0
    for row in rows:
        expected = reference.get((row["sample"], row["controller"]))
        if expected is None:
            continue
        for key in FIGURES:
            if key in expected:
                a, b = row[key], expected[key]
                worst = max(worst, abs(a - b) / max(abs(b), 1e-300))
    return worst


def main() -> None:
    vehicle = VehicleParameters.default()
    print(f"{machine_line()}; "
          "every figure below on 1 BLAS thread per process")
    with threadpool_limits(limits=1):
        plain_rate, reference = plain(vehicle, PLAIN_SAMPLES, SWEEP_SAMPLES)
        one, rows = sweep(vehicle, SWEEP_SAMPLES, 1)
    two, rows_two = sweep(vehicle, SWEEP_SAMPLES, 2)
    same = all(a == b for a, b in zip(sorted(rows, key=lambda r: (r["sample"], r["controller"])),
                                      sorted(rows_two, key=lambda r: (r["sample"], r["controller"])), strict=True))
    print(f"railcar, 1 process:   {one:8.1f} vehicles/s ({len(CONTROLLERS)} controllers each, "
          f"{SWEEP_SAMPLES} vehicles)")
    print(f"railcar, 2 processes: {two:8.1f} vehicles/s (table identical to 1 process: {same})")
    print(f"python-control loop:  {plain_rate:8.1f} vehicles/s ({PLAIN_SAMPLES} vehicles); largest relative "
          f"difference of its figures from railcar's: {largest_difference(rows, reference):.1e}")
    print(f"vehicles_per_s_1_process={one:.1f} vehicles_per_s_2_processes={two:.1f} "
          f"plain_vehicles_per_s={plain_rate:.1f} ratio_2_processes_vs_plain={two / plain_rate:.1f}")


if __name__ == "__main__":
    main()
