"""
Controllers compared on the real hardware
=========================================

No controller runs as designed: it is sampled, delayed by its computation, drives its actuator,
reads noisy sensors and saturates at the actuator's force limit. railcar judges every controller
so (``docs/hardware.md``): here the passive car, LQG designed for the track on both sensor
layouts and a skyhook damper on the bogie sensors, on the default hardware (1 kHz, one sample of
delay, zero-order hold, a 20 Hz actuator on each wheelset, 10 kN, micrometre noise), each ridden
30 s on ERRI low track at 300 km/h through that hardware. This is ``railcar compare`` cut short
(the command rides 60 s, every controller, and on the nonlinear car too).
"""

# %%
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import railcar
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.studies import ComparisonConfig, compare_controllers

OUT = Path(tempfile.mkdtemp(prefix="railcar-example-"))

print("hardware:", DEFAULT_HARDWARE.to_dict())
config = ComparisonConfig(controllers=("passive", "lqg@wheelset", "lqg@bogie", "skyhook@bogie"),
                          duration_s=3.0, track_duration_s=30.0, nonlinear=False)
result = compare_controllers(railcar.VehicleParameters.default(), config)
table = result.to_dict()

# %% [markdown]
# The ride through the hardware
# -----------------------------
# For every case: whether its sampled loop is stable (with a decay rate), its delay margin as built,
# the floor's Wd-weighted lateral acceleration, its improvement over the passive car in the same
# seeded run, the rms force and the fraction of time at the 10 kN limit.

# %%
passive_wd = table["passive_track_ride"]["car_lateral_acc_weighted_rms_m_s2"]
print(f"{'case':15s} {'stable':>6s} {'delay margin':>12s} {'Wd m/s^2':>9s} {'dB':>6s} {'force kN':>9s} "
      f"{'at limit':>8s}")
for row in table["controllers"]:
    ride = row["track_ride"]
    margin = "-" if row["delay_margin_s"] is None else f"{1e3 * row['delay_margin_s']:.1f} ms"
    at_limit = "-" if ride["force_limit_fraction"] is None else f"{100 * ride['force_limit_fraction']:.2f} %"
    print(f"{row['case']:15s} {row['stable']!s:>6s} {margin:>12s} {ride['car_lateral_acc_weighted_rms_m_s2']:9.3f} "
          f"{ride['wd_improvement_db']:6.2f} {ride['control_force_rms_n'] / 1e3:9.2f} {at_limit:>8s}")

figure, (db_axis, force_axis) = plt.subplots(1, 2, figsize=(8, 3.2))
cases = [row["case"] for row in table["controllers"]]
db_axis.bar(cases, [row["track_ride"]["wd_improvement_db"] for row in table["controllers"]])
db_axis.set_ylabel("Wd improvement over passive (dB)")
force_axis.bar(cases, [row["track_ride"]["control_force_rms_n"] / 1e3 for row in table["controllers"]])
force_axis.axhline(DEFAULT_HARDWARE.implementation.force_limit_n / 1e3, color="k", linestyle="--",
                   label="force limit")
force_axis.set_ylabel("rms force per actuator (kN)")
force_axis.legend()
for axis in (db_axis, force_axis):
    axis.tick_params(axis="x", rotation=30)
figure.tight_layout()
figure.savefig(OUT / "comparison.png")

# %% [markdown]
# What this shows, checked
# ------------------------
# Each dB figure is 20 log10 of the ratio of two Wd rms values of the same run, recomputed here; every
# controller's sampled loop is stable; LQG designed for the track improves the ride on both layouts
# within the actuators' force, at the limit less than 1 % of the time.

# %%
for row in table["controllers"]:
    ride = row["track_ride"]
    expected_db = 20.0 * np.log10(passive_wd / ride["car_lateral_acc_weighted_rms_m_s2"])
    assert abs(ride["wd_improvement_db"] - expected_db) < 1e-9
    assert row["stable"]
lqg_rows = [row for row in table["controllers"] if row["controller"] == "lqg"]
assert len(lqg_rows) == 2
for row in lqg_rows:
    assert row["track_ride"]["wd_improvement_db"] > 3.0
    assert row["track_ride"]["control_force_rms_n"] < 5.0e3
    assert row["track_ride"]["force_limit_fraction"] < 0.01
print("checked; the figure is in", OUT)
