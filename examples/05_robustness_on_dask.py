"""
Robustness over uncertain cars on a Dask cluster
================================================

A controller is designed once, on the nominal car, and then runs on cars that differ from it:
passengers, worn wheels, wet rail, aged suspension. ``railcar robustness`` keeps every design fixed
and judges it on many seeded uncertain vehicles (``docs/robustness.md``). Here 40 cars of the
bundled uncertainty model (car mass +-20 %, conicity 0.05 to 0.4, creep -50 % to 0, suspension
+-15 %) at 300 km/h, the passive car against LQG designed for the track on bogie sensors, judged
as built (sampled at 1 kHz, delayed, through the actuators), on a Dask ``LocalCluster`` of two
workers on the loopback interface: the same sweep with ``scheduler="tcp://host:port"`` runs on a
real cluster.
"""

# %%
import dask
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from dask.distributed import LocalCluster

import railcar
from railcar.studies import RobustnessConfig, run_robustness

vehicle = railcar.VehicleParameters.default()
config = dict(samples=40, controllers=("passive", "lqg@bogie"), worst_case=False, critical_speeds=False,
              stability_map=False, eps_margin=False, covariance=False)

# The workers are forked from this process: a script or notebook then needs no ``if __name__ ==
# "__main__"`` guard (Dask's default, spawn, imports the main module again in every worker).
dask.config.set({"distributed.worker.multiprocessing-method": "fork"})
with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                  processes=True) as cluster:
    print("cluster at", cluster.scheduler_address)
    result = run_robustness(vehicle, RobustnessConfig(**config, scheduler=cluster.scheduler_address))

rows = list(result.iter_rows())
for case in config["controllers"]:
    judged = [row for row in rows if row["controller"] == case]
    stable = sum(row["stable"] for row in judged)
    print(f"{case:10s} stable on {stable} of {len(judged)} cars ({100 * stable / len(judged):.0f} %)")

# %% [markdown]
# Stability against conicity
# --------------------------
# The passive car's least damped mode against each car's conicity: above about 0.17 the car hunts
# at 300 km/h; LQG, designed for conicity 0.15, holds most of them.

# %%
figure, axis = plt.subplots(figsize=(6, 3.5))
for case, marker in zip(config["controllers"], "ox", strict=True):
    judged = [row for row in rows if row["controller"] == case]
    axis.plot([row["param_gamma"] for row in judged], [row["max_real_eigenvalue_per_s"] for row in judged],
              marker, label=case)
axis.axhline(0.0, color="k", linewidth=0.8)
axis.set_xlabel("equivalent conicity")
axis.set_ylabel("largest real part of the poles (1/s)")
axis.legend()
figure.tight_layout()

# %% [markdown]
# What this shows, checked
# ------------------------
# Every passive row is recomputed here: the car rebuilt from the row's own parameters, its state
# matrix's eigenvalues by numpy; the largest real part agrees to 1e-8 and so does the verdict.
# Each LQG row's verdict is its sampled loop's: stable exactly when the spectral radius is below one.

# %%
for row in rows:
    if row["controller"] == "passive":
        car = vehicle.replace(**{key.removeprefix("param_"): value for key, value in row.items()
                                 if key.startswith("param_")})
        abscissa = np.linalg.eigvals(railcar.build_plant(car, 300 / 3.6).A).real.max()
        assert abs(abscissa - row["max_real_eigenvalue_per_s"]) < 1e-8 * max(1.0, abs(abscissa))
        assert row["stable"] == (abscissa < 0.0)
    else:
        assert row["stable"] == (row["sampled_spectral_radius"] < 1.0 and row["max_real_eigenvalue_per_s"] < 0.0)
assert len(rows) == 2 * config["samples"]
print("checked")
