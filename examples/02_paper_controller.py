"""
The paper's controller: designed, exported, closed in python-control
====================================================================

The sliding-manifold output feedback of Theorem 1 (Cavallo, Natale, Capasso), designed for the
default car at 300 km/h on the wheelset sensors (the colocated layout): railcar finds the relative
degree from the Markov parameters, checks every assumption of the theorem, chooses eps and delivers
the controller as a left matrix fraction (equation 15) and a balanced state-space realisation. Here
the realisation is exported to JSON, read back with nothing but ``json`` and numpy, and the loop is
closed in python-control: its poles must be railcar's, and the exported realisation's frequency
response the left fraction's.
"""

# %%
import json
import tempfile
from pathlib import Path

import control
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import linear_sum_assignment

import railcar
from railcar.units import kmh_to_m_s

OUT = Path(tempfile.mkdtemp(prefix="railcar-example-"))

vehicle = railcar.VehicleParameters.default()
plant = railcar.build_plant(vehicle, kmh_to_m_s(300.0), sensors="wheelset")
controller = railcar.SlidingManifoldDesigner().design(plant)
print(f"rho = {controller.rho}, order {controller.order}, eps = {controller.eps:.3g} s, "
      f"decentralised: {controller.decentralised}")
for name, check in controller.assumptions.as_dict().items():
    print(f"  {name}: {'holds' if check['passed'] else 'FAILS'} ({check['reference']})")

# %% [markdown]
# Export, and read back without railcar
# -------------------------------------
# The JSON export holds the realisation ``x_c' = A x_c + B y``, ``u = C x_c + D y`` with the signal
# names and units, and the design's record (eps, eps_0, poles, assumptions).

# %%
path = OUT / "controller.json"
railcar.export_controller(controller, path, "json", plant=plant)
record = json.loads(path.read_text())
exported = control.ss(*(np.array(record[key], dtype=float) for key in "ABCD"))
print(record["input_names"], "->", record["output_names"], "; law:", record["law"].split(";")[0])

# %% [markdown]
# The loop closed in python-control
# ---------------------------------
# The law is written ``u = K y`` (positive feedback); python-control's ``feedback`` forms the loop
# from the plant's control inputs to its measured outputs.

# %%
car = plant.to_statespace(inputs=("control",), outputs="measured")
loop = control.feedback(car, exported, sign=+1)
python_control_poles = loop.poles()
railcar_poles = np.asarray(controller.closed_loop_poles)
distance = np.abs(python_control_poles[:, None] - railcar_poles[None, :]) / np.abs(railcar_poles)[None, :]
rows, columns = linear_sum_assignment(distance)
worst_pole_error = distance[rows, columns].max()
print(f"{loop.nstates} closed-loop poles; largest relative difference from railcar's: {worst_pole_error:.1e}")

# %% [markdown]
# The realisation against the left matrix fraction
# ------------------------------------------------
# ``controller.fraction(s)`` evaluates ``D(eps s)^-1 N(s)`` directly from its polynomial
# coefficients, the map from the sliding variable's input ``-y`` to ``u``; the exported realisation,
# from ``y`` to ``u``, must give its negative at every frequency.

# %%
frequencies_hz = np.logspace(-1, 3, 60)
realised = np.array([exported(2j * np.pi * f) for f in frequencies_hz])
fraction = -np.array([controller.fraction(2j * np.pi * f) for f in frequencies_hz])
fraction_error = np.max(np.abs(realised - fraction) / np.abs(fraction).max(axis=(1, 2))[:, None, None])
print(f"realisation against the fraction: largest relative difference {fraction_error:.1e}")

figure, axis = plt.subplots(figsize=(6, 3.5))
axis.loglog(frequencies_hz, np.abs(realised[:, 0, 0]), label="exported realisation, y_1 to u_1")
axis.loglog(frequencies_hz, np.abs(fraction[:, 0, 0]), "--", label="left fraction, equation (15), negated")
axis.set_xlabel("frequency (Hz)")
axis.set_ylabel("|K| (N/m)")
axis.legend()
figure.tight_layout()
figure.savefig(OUT / "controller_gain.png")

# %% [markdown]
# What this shows, checked
# ------------------------
# Every assumption of Theorem 1 holds; the loop python-control closes has railcar's 42 poles to
# 1e-9 and is stable; the realisation is the fraction to 1e-9 (railcar itself reports its
# realisation's error, ``realization_max_relative_error``, from its own check).

# %%
assert all(check["passed"] for check in controller.assumptions.as_dict().values())
assert loop.nstates == len(railcar_poles) == plant.A.shape[0] + controller.order
assert worst_pole_error < 1e-9
assert python_control_poles.real.max() < 0.0
assert fraction_error < 1e-9
print("checked; files in", OUT)
