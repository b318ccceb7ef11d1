"""
Your own vehicle: modes, critical speed and stability
=====================================================

A vehicle is a TOML file of the paper's Table 2 parameters, each with its unit and its source
(``docs/model.md``). This example reads ``data/my_car.toml`` (beside this script): the default car,
Manchester benchmark vehicle 1 on the paper's 17-DOF model, given yaw dampers of 150 kN s/m per
bogie side, which the benchmark's vehicle 1 does not have. It lists the car's least damped modes at
300 km/h, finds its linear critical (hunting) speed, draws the stability diagram against speed and
checks the critical speed by eigenvalues computed here with numpy.
"""

# %%
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import railcar
from railcar.output import save_figure, stability_figure
from railcar.units import kmh_to_m_s

HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
OUT = Path(tempfile.mkdtemp(prefix="railcar-example-"))


def show(path: Path) -> None:
    """Draw a figure file railcar wrote, as it is, in this page or notebook."""
    figure, axis = plt.subplots(figsize=(8, 5))
    axis.imshow(plt.imread(path))
    axis.set_axis_off()
    figure.tight_layout()

car = railcar.load_vehicle(HERE / "data" / "my_car.toml")
default = railcar.VehicleParameters.default()
print(car.name, "- yaw damping C_bx =", car.C_bx, "N s/m; the default car's:", default.C_bx, "N s/m")

# %% [markdown]
# The modes at 300 km/h
# ---------------------
# The plant's 34 eigenvalues in complex pairs, each with its frequency, damping ratio and the
# degrees of freedom that dominate its shape.

# %%
plant = railcar.build_plant(car, kmh_to_m_s(300.0))
modes = sorted(railcar.modal_analysis(plant), key=lambda mode: mode.damping_ratio)
for mode in modes[:5]:
    print(f"{mode.frequency_hz:6.2f} Hz  damping {100 * mode.damping_ratio:6.2f} %")

# %% [markdown]
# The critical speed
# ------------------
# railcar brackets the speed where the spectral abscissa crosses zero and refines it by Brent's
# method. The yaw dampers raise it, by less than one might hope: the least damped mode at 300 km/h
# is still only about 3 % damped, so yaw dampers alone do not make this car a 300 km/h car.

# %%
critical = railcar.critical_speed(car, kmh_to_m_s(50.0), kmh_to_m_s(500.0))
default_critical = railcar.critical_speed(default, kmh_to_m_s(50.0), kmh_to_m_s(500.0))
print(f"critical speed {3.6 * critical.speed_m_s:.1f} km/h at {critical.frequency_hz:.2f} Hz "
      f"(default car: {3.6 * default_critical.speed_m_s:.1f} km/h)")

# %% [markdown]
# The stability diagram
# ---------------------

# %%
stability = railcar.analyse_stability(car, kmh_to_m_s(50.0), kmh_to_m_s(500.0), kmh_to_m_s(10.0))
figure = stability_figure(stability, title=car.name)
save_figure(figure, OUT / "stability.png")
show(OUT / "stability.png")

# %% [markdown]
# What this shows, checked
# ------------------------
# The spectral abscissa of the plant's state matrix, computed here by numpy, is negative 1 %
# below the critical speed and positive 1 % above it; the least damped mode at 300 km/h is
# damped (the car is stable in service); the yaw dampers raise the critical speed.


# %%
def spectral_abscissa(speed_m_s: float) -> float:
    return float(np.linalg.eigvals(railcar.build_plant(car, speed_m_s).A).real.max())


assert spectral_abscissa(0.99 * critical.speed_m_s) < 0.0 < spectral_abscissa(1.01 * critical.speed_m_s)
assert modes[0].damping_ratio > 0.0
assert critical.speed_m_s > default_critical.speed_m_s
assert (OUT / "stability.png").stat().st_size > 0
print("checked; the figure is in", OUT)
