"""Benchmark: railcar's simulation engine against python-control and scipy on the same work.

Single case: the 50-state closed loop of the non-colocated design (34 plant states, 16 controller
states, in the eps-robust coordinates railcar simulates), driven by the paper's delayed
band-limited disturbance on four wheelsets, over 1e5 steps of 0.1 ms with a first-order hold.
Outputs: the signals of the paper's figures and comparisons (the 4 measured outputs, the 4
control forces, the 5 car body accelerations: 13); the same run with all 38 outputs (every
displacement too) is reported on the next line. Each tool simulates exactly the same
(A, B, C, D), input and grid; the times are the best of several runs, and the difference is the
largest, over the outputs, of the maximum absolute difference divided by the output's peak.

Batch cases: 1000 disturbance realisations (seeds) for that loop, and 1000 vehicles with
perturbed parameters (+-10 %, uniform) under the nominal controller, over 2000 steps of 1 ms;
``control.forced_response`` runs on a subset in a loop and its time is extrapolated.

Everything runs with the environment as it is (no thread variables set): the BLAS's own thread
count for python-control and scipy, and for railcar's engine whatever it chooses itself (one
thread for its small products, :mod:`railcar.threads`). The header says which BLAS, with how
many threads, and the machine's load. ``--busy`` keeps one core busy with another process for the
whole run (a machine doing something else, as machines are).

The flop floor of the single case: the least flops per step of an exact recurrence (the lifted
form at its best chunk length; about 3,700 for this loop), at the rate of a large one-thread
matrix product on this core. The speed of these shared machines changes by up to two times from
one second to the next, so the engine and that product are timed in turn, round after round
(``FLOOR_ROUNDS`` rounds), and the engine's multiple of the floor is the median over the rounds of
each round's own ratio; the tools are compared in five rounds of their own, in turn.

Run: ``python benchmarks/simulation.py [--busy]`` (about a minute on 2 cores). The last line reads
``ratio_vs_forced_response=<number> max_rel_diff=<number>`` for the single case.
"""

from __future__ import annotations

import subprocess
import sys
import time

import control
import numpy as np
import scipy.signal
from machine import machine_line

from railcar.controllers import SlidingManifoldDesigner
from railcar.dynamics import build_plant, wheelset_delays
from railcar.excitation import BandLimitedNoise, wheelset_signals
from railcar.lti import discretize, propagate, propagate_systems, simulate_linear_system
from railcar.vehicle import PARAMETER_SPECS, VehicleParameters

SPEED = 300 / 3.6
#: Rounds of the engine and the floor's product timed in turn for the engine's multiple of the floor.
FLOOR_ROUNDS = 21


def best_time(function, repeats):
    """The best time of ``repeats`` runs of ``function``, and what it returned."""
    times, values = rounds({"run": function}, repeats)
    return min(times["run"]), values["run"]


def relative_difference(a, b):
    return float(np.max(np.max(np.abs(a - b), axis=0) / np.max(np.abs(b), axis=0)))


CAR_ACCELERATIONS = ("car_lateral_acceleration", "car_yaw_acceleration", "car_roll_acceleration",
                     "car_lateral_acceleration_front", "car_lateral_acceleration_rear")


def loop_matrices(controller, plant=None, all_outputs=False):
    loop = controller.closed_loop(plant)
    A, B, C, D, _, names = loop.matrices(inputs=("disturbance",), outputs=("measured", "control", "performance"))
    if not all_outputs:
        keep = [i for i, name in enumerate(names) if name.startswith(("measured_", "u_")) or name in CAR_ACCELERATIONS]
        C, D = C[keep], D[keep]
    return A, B, C, D


def flop_floor(n: int, m: int, q: int) -> float:
    """Flops per step of an exact recurrence at the engine's accuracy, the least over chunk lengths L
    of the lifted form's ``2 L m q`` (block-Toeplitz) + ``2 n q`` (free response) + ``2 m n`` (chunk
    ends) + ``4 n^2 / L`` (start states)."""
    return min(2 * L * m * q + 2 * n * q + 2 * m * n + 4 * n * n / L for L in range(1, 257))


def large_product_seconds() -> float:
    """One 1000 x 1000 matrix product on one BLAS thread (the most flops a second this core does)."""
    from railcar.threads import one_blas_thread

    a = np.random.default_rng(0).standard_normal((1000, 1000))
    with one_blas_thread():
        start = time.perf_counter()
        a @ a
        return time.perf_counter() - start


def rounds(functions: dict, count: int) -> tuple[dict, dict]:
    """Run each function once a round, in turn, for ``count`` rounds: the times of each, round by
    round, and the last value it returned (see the module docstring for why in turn)."""
    times: dict = {name: [] for name in functions}
    values: dict = {}
    for _ in range(count):
        for name, function in functions.items():
            start = time.perf_counter()
            values[name] = function()
            times[name].append(time.perf_counter() - start)
    return times, values


def main() -> None:
    busy = None
    if "--busy" in sys.argv[1:]:
        busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        print(machine_line() + ("; another process keeps one core busy" if busy else ""))
        run()
    finally:
        if busy is not None:
            busy.kill()
            busy.wait()


def run() -> None:
    vehicle = VehicleParameters.default()
    controller = SlidingManifoldDesigner().design(build_plant(vehicle, SPEED, "bogie"))
    A, B, C, D = loop_matrices(controller)
    delays = wheelset_delays(vehicle, SPEED)

    # ------------------------------------------------------------------ single case
    dt, duration = 1e-4, 10.0
    t = dt * np.arange(round(duration / dt) + 1)
    U = wheelset_signals(BandLimitedNoise(duration, seed=1, noise_interval=dt), t, delays) * 1e4
    print(f"single case: {A.shape[0]} states, {B.shape[1]} inputs, {C.shape[0]} outputs, {len(t) - 1} steps, "
          f"first-order hold")
    system = control.ss(A, B, C, D)
    A38, B38, C38, D38 = loop_matrices(controller, all_outputs=True)
    system38 = control.ss(A38, B38, C38, D38)
    times, values = rounds({
        "railcar": lambda: simulate_linear_system(A, B, C, D, t, U, return_states=False),
        "large product": large_product_seconds,
        "forced_response": lambda: control.forced_response(system, t, U.T),
        "lsim": lambda: scipy.signal.lsim((A, B, C, D), U, t, interp=True),
        "railcar states": lambda: simulate_linear_system(A, B, C, D, t, U, return_states=True),
        "railcar all": lambda: simulate_linear_system(A38, B38, C38, D38, t, U, return_states=False),
        "forced_response all": lambda: control.forced_response(system38, t, U.T),
    }, 5)
    best = {name: min(values) for name, values in times.items()}
    ours, theirs, lsim_outputs = values["railcar"], values["forced_response"], values["lsim"][1]
    railcar_time, forced_time, lsim_time = best["railcar"], best["forced_response"], best["lsim"]
    all_time, forced_all_time = best["railcar all"], best["forced_response all"]
    difference_forced = relative_difference(ours.outputs, theirs.outputs.T)
    difference_lsim = relative_difference(ours.outputs, lsim_outputs)
    difference_all = relative_difference(values["railcar all"].outputs, values["forced_response all"].outputs.T)
    floor_flops = flop_floor(A.shape[0], B.shape[1], C.shape[0])
    steps = len(t) - 1
    # The engine and the product alone, for more rounds (both are short): each round's floor at that
    # round's rate, floor flops x steps / (2e9 flops / product time).
    pairs, _ = rounds({"railcar": lambda: simulate_linear_system(A, B, C, D, t, U, return_states=False),
                       "large product": large_product_seconds}, FLOOR_ROUNDS)
    floor_times = [floor_flops * steps * product / 2e9 for product in pairs["large product"]]
    multiples = [engine / floor for engine, floor in zip(pairs["railcar"], floor_times, strict=True)]
    products = times["large product"] + pairs["large product"]
    rate = 2e9 / min(products)
    print(f"  flop floor: {floor_flops:.0f} flops per step (an exact lifted recurrence at its best chunk), "
          f"{floor_flops * steps / rate * 1e3:.1f} ms at this core's best {rate / 1e9:.1f} GFlop/s "
          f"(one-thread dgemm, 1000 x 1000; {2e9 / max(products) / 1e9:.0f} to "
          f"{rate / 1e9:.0f} over the rounds)")
    print(f"  railcar engine (outputs)           {railcar_time * 1e3:8.1f} ms   "
          f"{np.median(multiples):4.2f} x the floor (median of the rounds; {min(multiples):.2f} to "
          f"{max(multiples):.2f})")
    print(f"  railcar engine (outputs and states) {best['railcar states'] * 1e3:7.1f} ms")
    print(f"  control.forced_response            {forced_time * 1e3:8.1f} ms   ratio {forced_time / railcar_time:6.1f}"
          f"   max rel diff {difference_forced:.2e}")
    print(f"  scipy.signal.lsim (interp=True)    {lsim_time * 1e3:8.1f} ms   ratio {lsim_time / railcar_time:6.1f}"
          f"   max rel diff {difference_lsim:.2e}")
    print(f"  with all {C38.shape[0]} outputs: railcar {all_time * 1e3:.1f} ms, forced_response "
          f"{forced_all_time * 1e3:.1f} ms, ratio {forced_all_time / all_time:.1f}, max rel diff {difference_all:.2e}")

    # ------------------------------------------------------------------ batch of disturbances
    dt_b, steps_b = 1e-3, 2000
    t_b = dt_b * np.arange(steps_b + 1)
    count, subset = 1000, 20
    signals = np.stack([wheelset_signals(BandLimitedNoise(t_b[-1], seed=seed, noise_interval=dt_b), t_b, delays)
                        for seed in range(count)]) * 1e4
    discrete = discretize(A, B, dt_b)
    batch_time, (_, batch_outputs) = best_time(lambda: propagate(discrete, signals, output_matrix=C,
                                                                 return_states=False), 2)
    loop_time, subset_outputs = best_time(
        lambda: [control.forced_response(system, t_b, signals[k].T).outputs.T for k in range(subset)], 1)
    extrapolated = loop_time * count / subset
    difference = max(relative_difference(batch_outputs[k] + signals[k] @ D.T, subset_outputs[k])
                     for k in range(subset))
    print(f"batch of {count} disturbance realisations, {steps_b} steps each:")
    print(f"  railcar (one batched run)          {batch_time:8.2f} s")
    print(f"  forced_response loop ({subset} run, x{count // subset}) {extrapolated:8.2f} s   "
          f"ratio {extrapolated / batch_time:6.1f}   max rel diff {difference:.2e}")

    # ------------------------------------------------------------------ batch of perturbed vehicles
    rng = np.random.default_rng(7)
    perturbable = [spec.name for spec in PARAMETER_SPECS if spec.name not in ("l", "L", "a", "s", "g")]

    def perturbed_vehicle():
        changes = {name: getattr(vehicle, name) * rng.uniform(0.9, 1.1) for name in perturbable}
        return vehicle.replace(**changes)

    vehicles = [perturbed_vehicle() for _ in range(count)]
    U_b = signals[0]

    def railcar_vehicles():
        systems, outputs = [], []
        for v in vehicles:
            A_v, B_v, C_v, _ = loop_matrices(controller, build_plant(v, SPEED, "bogie"))
            systems.append(discretize(A_v, B_v, dt_b))
            outputs.append(C_v)
        return propagate_systems(systems, U_b, outputs)

    vehicles_time, vehicle_outputs = best_time(railcar_vehicles, 1)

    def forced_vehicles():
        out = []
        for v in vehicles[:subset]:
            A_v, B_v, C_v, D_v = loop_matrices(controller, build_plant(v, SPEED, "bogie"))
            out.append(control.forced_response(control.ss(A_v, B_v, C_v, D_v), t_b, U_b.T).outputs.T)
        return out

    forced_vehicle_time, forced_vehicle_outputs = best_time(forced_vehicles, 1)
    extrapolated_vehicles = forced_vehicle_time * count / subset
    difference_vehicles = max(relative_difference(vehicle_outputs[k] + U_b @ D.T, forced_vehicle_outputs[k])
                              for k in range(subset))
    print(f"batch of {count} perturbed vehicles (+-10 %), nominal controller, {steps_b} steps each "
          f"(model assembly and discretisation included):")
    print(f"  railcar                            {vehicles_time:8.2f} s")
    print(f"  forced_response loop ({subset} run, x{count // subset}) {extrapolated_vehicles:8.2f} s   "
          f"ratio {extrapolated_vehicles / vehicles_time:6.1f}   max rel diff {difference_vehicles:.2e}")
    print(f"ratio_vs_forced_response={forced_time / railcar_time:.1f} max_rel_diff={difference_forced:.2e}")


if __name__ == "__main__":
    main()
