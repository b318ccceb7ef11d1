"""Benchmark: the compiled nonlinear car against its numpy version and scipy's integrators, in one run.

Four measurements, each the compiled path (:mod:`railcar.dynamics.kernel`,
:mod:`railcar.dynamics.compiled_loop`) against the numpy reference (``NonlinearCar(vehicle,
compiled=False)``, the code before the kernel) and scipy's ``solve_ivp`` on the numpy rates:

* **the rates**: one evaluation of ``NonlinearCar.rates`` and of ``rates_and_jacobian`` from Python
  (the best of many calls), the default car at a state in flange contact, and the cost of one
  evaluation inside the compiled integrator (an 8 s run's time over its evaluations);
* **a run**: 8 s of the passive car hunting at 360 km/h (the branch's first speed): the compiled RK45
  against scipy's RK45 and LSODA (the study's integrator before) on the numpy rates, and the largest
  difference of the cycle's amplitude;
* **one periodic orbit by shooting** at 300 km/h (``shoot_orbit`` from the section state of a
  settled cycle): compiled against scipy's DOP853 on the numpy rates (the numpy version), and the
  difference of the orbits' amplitude, period and largest Floquet multiplier;
* **the study**: ``railcar hunting`` with its defaults as a new process (its imports and the compiled
  functions' cache included), on 1 process and on 2 (``--workers 2``), against the numpy version
  (``RAILCAR_NUMBA=0``). The numpy version of the default study takes 10 to 30 minutes, so it runs the
  issue's shortened study (``SHORT``) unless ``--full`` is given, and that shortened study is timed
  compiled too; the ratios are of like with like.

Everything runs on one BLAS thread (``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1`` for the processes,
threadpoolctl here): the work is small matrices. The header says the cores and the load (these shared
machines' speed changes from minute to minute: times are pessimistic under load; CPU times are given
beside the wall times). The compiled functions must be in numba's cache (a first run compiles them,
about a minute of CPU; this script warms it first and says how long that took).

Run: ``python benchmarks/hunting.py [--full]`` (about 3 minutes; with ``--full`` 15 to 30 more).
The last line reads ``rates_ratio=<n> run_ratio_vs_lsoda=<n> shooting_ratio=<n> study_short_ratio=<n>
study_default_s=<n> study_default_2_workers_s=<n>`` (and ``study_default_ratio=<n>`` with ``--full``).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time

import numpy as np
from machine import machine_line
from threadpoolctl import threadpool_limits

from railcar.dynamics.nonlinear import NonlinearCar
from railcar.evaluation.nonlinear import NonlinearLoop, simulate_nonlinear
from railcar.evaluation.periodic import shoot_orbit
from railcar.studies.hunting import hunting_mode_state, measure_motion, section_state
from railcar.vehicle import VehicleParameters

#: The issue's shortened study (51 s of CPU before the kernel).
SHORT = ["--from", "220", "--to", "320", "--step", "20", "--settle", "4", "--measure", "2", "--bisection", "3",
         "--no-continuation"]
THREADS = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def best(function, repeats: int) -> float:
    """The best time of ``repeats`` calls of ``function`` (s)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def timed(function):
    """``(wall s, CPU s, value)`` of one call."""
    wall, cpu = time.perf_counter(), time.process_time()
    value = function()
    return time.perf_counter() - wall, time.process_time() - cpu, value


def study(args: list[str], compiled: bool) -> tuple[float, float, dict]:
    """``railcar hunting ARGS --json --quiet`` as a new process: wall and CPU seconds, its JSON."""
    env = os.environ | THREADS | {"RAILCAR_NUMBA": "1" if compiled else "0"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "railcar.cli", "hunting", *args, "--json", "--quiet"], env=env,
                          capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), json.loads(done.stdout)


def same_study(a: dict, b: dict) -> str:
    """The studies' largest differences: critical speeds (km/h) and branch amplitudes (relative)."""
    speeds = max(abs((a[k] or 0.0) - (b[k] or 0.0)) * 3.6 for k in (
        "linear_critical_speed_m_s", "nonlinear_critical_speed_m_s", "ramp_stop_speed_m_s"))
    amplitudes = max((abs(x["amplitude_m"] - y["amplitude_m"]) / x["amplitude_m"]
                      for x, y in zip(a["branch"], b["branch"], strict=True) if x["state"] != "rest"), default=0.0)
    return f"critical speeds within {speeds:.3f} km/h, amplitudes within {amplitudes:.1e}"


def main() -> None:
    full = "--full" in sys.argv[1:]
    os.environ.update(THREADS)
    print(f"{machine_line()}; every figure below on 1 BLAS thread per process ({', '.join(THREADS)} = 1)")
    vehicle = VehicleParameters.default()
    fast, slow = NonlinearCar(vehicle, compiled=True), NonlinearCar(vehicle, compiled=False)
    warm, warm_cpu, _ = timed(lambda: (fast.rates(np.zeros(34), 80.0), simulate_nonlinear(
        NonlinearLoop(fast, 80.0), 0.01, None, method="RK45"), shoot_warm(fast)))
    print(f"compiled functions loaded (or compiled into numba's cache) in {warm:.1f} s ({warm_cpu:.1f} s CPU)")
    with threadpool_limits(limits=1):
        top = 100.0
        x = hunting_mode_state(vehicle, fast, top)
        per_call = {name: best(lambda car=car: car.rates(x, top), 2000) for name, car in (("compiled", fast),
                                                                                      ("numpy", slow))}
        jac_call = {name: best(lambda car=car: car.rates_and_jacobian(x, top), 500) for name, car in (
            ("compiled", fast), ("numpy", slow))}
        runs = {}
        for name, car, method in (("compiled RK45", fast, "RK45"), ("scipy RK45", slow, "RK45"),
                                  ("scipy LSODA", slow, "LSODA")):
            runs[name] = timed(lambda car=car, method=method: simulate_nonlinear(
                NonlinearLoop(car, top), 8.0, x, method=method))
        inside = runs["compiled RK45"][1] / runs["compiled RK45"][2].rhs_evaluations
        amplitude = {name: float(np.max(np.abs(run[2].states[-2000:][:, fast.lateral_dofs]))) for name, run in
                     runs.items()}
        print(f"rates: compiled {per_call['compiled'] * 1e6:.1f} us a call from Python ({inside * 1e6:.2f} us an "
              f"evaluation inside the compiled RK45), numpy {per_call['numpy'] * 1e6:.1f} us: "
              f"{per_call['numpy'] / per_call['compiled']:.1f} x; rates and Jacobian: compiled "
              f"{jac_call['compiled'] * 1e6:.1f} us, numpy {jac_call['numpy'] * 1e6:.1f} us: "
              f"{jac_call['numpy'] / jac_call['compiled']:.1f} x")
        for name, (wall, cpu, run) in runs.items():
            print(f"8 s at 360 km/h, {name:13}: {wall:6.2f} s ({cpu:6.2f} s CPU), {run.rhs_evaluations} evaluations, "
                  f"amplitude {amplitude[name] * 1e3:.4f} mm")
        run_ratio = runs["scipy LSODA"][0] / runs["compiled RK45"][0]
        print(f"  compiled RK45 against scipy RK45 {runs['scipy RK45'][0] / runs['compiled RK45'][0]:.0f} x, against "
              f"scipy LSODA {run_ratio:.0f} x")
        speed = 300 / 3.6
        settled = simulate_nonlinear(NonlinearLoop(fast, speed), 6.0, hunting_mode_state(vehicle, fast, speed),
                                     method="RK45")
        period = 1.0 / measure_motion(settled, speed, 1.0).frequency_hz
        orbits = {}
        for name, car in (("compiled", fast), ("numpy (scipy DOP853)", slow)):
            loop = NonlinearLoop(car, speed)
            start = section_state(loop, settled.final_state, period)
            orbits[name] = timed(lambda loop=loop, start=start: shoot_orbit(loop, start, period))
        (cw, cc, co), (nw, nc, no) = orbits.values()
        shooting_ratio = nw / cw
        print(f"one orbit by shooting at 300 km/h: compiled {cw:.2f} s ({cc:.2f} s CPU), numpy {nw:.1f} s "
              f"({nc:.1f} s CPU): {shooting_ratio:.0f} x; amplitude {co.amplitude_m * 1e3:.5f} / "
              f"{no.amplitude_m * 1e3:.5f} mm, period {co.period_s:.6f} / {no.period_s:.6f} s, largest multiplier "
              f"{co.largest_multiplier:.6f} / {no.largest_multiplier:.6f}")
    short_fast, short_slow = study(SHORT, True), study(SHORT, False)
    short_ratio = short_slow[0] / short_fast[0]
    print(f"shortened study ({' '.join(SHORT)}): compiled {short_fast[0]:.1f} s ({short_fast[1]:.1f} s CPU), numpy "
          f"{short_slow[0]:.1f} s ({short_slow[1]:.1f} s CPU): {short_ratio:.1f} x; "
          f"{same_study(short_slow[2], short_fast[2])}")
    default_one, default_two = study([], True), study(["--workers", "2"], True)
    identical = default_one[2] == default_two[2]
    print(f"default study: compiled {default_one[0]:.1f} s ({default_one[1]:.1f} s CPU) on 1 process, "
          f"{default_two[0]:.1f} s ({default_two[1]:.1f} s CPU) on 2 (identical JSON: {identical})")
    tail = ""
    if full:
        default_slow = study([], False)
        print(f"default study, numpy: {default_slow[0]:.0f} s ({default_slow[1]:.0f} s CPU): "
              f"{default_slow[0] / default_one[0]:.1f} x the compiled; {same_study(default_slow[2], default_one[2])}")
        tail = f" study_default_ratio={default_slow[0] / default_one[0]:.1f}"
    print(f"rates_ratio={per_call['numpy'] / per_call['compiled']:.1f} run_ratio_vs_lsoda={run_ratio:.1f} "
          f"shooting_ratio={shooting_ratio:.1f} study_short_ratio={short_ratio:.1f} "
          f"study_default_s={default_one[0]:.1f} study_default_2_workers_s={default_two[0]:.1f}{tail}")


def shoot_warm(car: NonlinearCar) -> None:
    """One short flow of the shooting's integrator (its compiled function into memory)."""
    from railcar.evaluation.periodic import _flow

    z = np.zeros(car.n_states)
    z[car.lateral_dofs[0]] = 1e-3
    _flow(NonlinearLoop(car, 80.0), z, 0.01, 80.0)


if __name__ == "__main__":
    main()
