"""
A ride on a measured track
==========================

A track recorded as a CSV of ``position_m,alignment_m`` rows rides like any published spectrum:
railcar interpolates it by a cubic spline, feeds it to each wheelset with the exact delay of its
position, and reports the ride at the floor (ISO 2631 Wd, Sperling Wz, EN 12299 N_MV), each
wheelset's clearance to the flange and the force, both from the frequency domain (on the track's own
periodogram) and from a seeded simulation through the hardware (``docs/ride.md``).

``data/track_alignment.csv`` (beside this script) is a stand-in for a measurement: 3 km of one
seeded realisation of the ERRI B176 low-level spectrum, every 0.25 m (its header says so); put a
recorded track of your own in its place. LQG is designed for the spectrum the track belongs to
(ERRI low) and ridden on the file, as a controller designed once rides many tracks.
"""

# %%
import tempfile
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import railcar
from railcar.excitation import MeasuredTrack
from railcar.output import write_ride
from railcar.studies import RideConfig, run_ride

HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
OUT = Path(tempfile.mkdtemp(prefix="railcar-example-"))
TRACK = HERE / "data" / "track_alignment.csv"


def show(path: Path) -> None:
    """Draw a figure file railcar wrote, as it is, in this page or notebook."""
    figure, axis = plt.subplots(figsize=(8, 5))
    axis.imshow(plt.imread(path))
    axis.set_axis_off()
    figure.tight_layout()

track = MeasuredTrack.from_csv(TRACK)
positions = np.asarray(track.positions_m)
print(f"{track.name}: {positions[-1] - positions[0]:.0f} m, alignment rms "
      f"{1e3 * np.std(track.alignment_m):.2f} mm")

# %%
config = RideConfig(track=str(TRACK), controllers=("passive", "lqg@bogie", "skyhook@bogie"), duration_s=30.0,
                    design_track="erri-low")
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    result = run_ride(railcar.VehicleParameters.default(), config)
for warning in caught:
    print("warning:", warning.message)
written = write_ride(result, OUT)
ride = result.to_dict()

# %% [markdown]
# The ride at 300 km/h
# --------------------
# The stationary figures (frequency domain, no force limit) beside the simulation's (30 s through
# the hardware, the 10 kN limit included).

# %%
print(f"{'case':15s} {'Wd, stationary':>15s} {'Wd, simulated':>14s} {'Wz':>5s} {'flange contact':>15s} "
      f"{'force kN':>9s}")
for row in ride["controllers"]:
    simulated = row["simulation"]
    print(f"{row['controller']:15s} {row['car_lateral_acc_weighted_rms_m_s2']:15.3f} "
          f"{simulated['car_lateral_acc_weighted_rms_m_s2']:14.3f} {row['wz_lateral']:5.2f} "
          f"{100 * row['flange_contact_probability']:13.2f} % {row['control_force_rms_n'] / 1e3:9.2f}")
print("written:", ", ".join(path.name for path in written))
show(OUT / "figure_ride_psd.png")

# %% [markdown]
# What this shows, checked
# ------------------------
# On a measured track the frequency-domain ride and the simulation are two independent computations
# (the periodogram through the loop's frequency response; the spline through the sampled loop in
# time): their Wd agree within 10 % for every controller (the simulation has the force limit and
# 27 s of statistics). The passive car's wheelsets reach the flange with a probability that makes
# railcar warn that the linear model has left its range; LQG improves Wd and keeps them off it.

# %%
rows = {row["controller"]: row for row in ride["controllers"]}
for row in rows.values():
    stationary = row["car_lateral_acc_weighted_rms_m_s2"]
    simulated = row["simulation"]["car_lateral_acc_weighted_rms_m_s2"]
    assert abs(simulated - stationary) < 0.10 * stationary, (row["controller"], stationary, simulated)
passive_wd = rows["passive"]["car_lateral_acc_weighted_rms_m_s2"]
assert rows["lqg@bogie"]["car_lateral_acc_weighted_rms_m_s2"] < 0.6 * passive_wd
assert rows["lqg@bogie"]["flange_contact_probability"] < 0.01 < rows["passive"]["flange_contact_probability"]
assert any("left its range" in str(warning.message) for warning in caught)
assert {path.name for path in written} >= {"ride.json", "ride.md"}
print("checked; files in", OUT)
