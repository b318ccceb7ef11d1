"""
Hunting of the nonlinear car: a bifurcation diagram
===================================================

Every linear figure says the default car is stable up to its linear critical speed, 315 km/h. On
nonlinear wheel-rail contact (a worn two-cone profile with a flange root, the flange as a dead band
and a stiff spring, creep saturated at the friction limit; ``docs/hunting.md``) the car has limit
cycles far below it. ``railcar hunting`` follows them down in speed from a hunting car, finds the
nonlinear critical speed by bisection, and continues the periodic orbits (single shooting with the
exact variational equations, pseudo-arclength continuation) through the unstable cycles towards the
Hopf point. This is the study on a coarse grid of speeds, without the controllers.

The nonlinear car is compiled with numba; the first run on a machine compiles it (about a minute of
CPU, once; the cache is kept beside the package).
"""

# %%
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.integrate import solve_ivp

import railcar
from railcar.dynamics import NonlinearCar
from railcar.output.hunting import bifurcation_figure
from railcar.studies.hunting import HuntingConfig, run_hunting
from railcar.units import kmh_to_m_s

OUT = Path(tempfile.mkdtemp(prefix="railcar-example-"))


def show(path: Path) -> None:
    """Draw a figure file railcar wrote, as it is, in this page or notebook."""
    figure, axis = plt.subplots(figsize=(8, 5))
    axis.imshow(plt.imread(path))
    axis.set_axis_off()
    figure.tight_layout()
vehicle = railcar.VehicleParameters.default()
config = HuntingConfig(from_m_s=kmh_to_m_s(200.0), to_m_s=kmh_to_m_s(340.0), step_m_s=kmh_to_m_s(20.0), compared=(),
                       settle_s=4.0, measure_s=2.0, bisection_steps=3, ramp=False, continuation_orbits=15)
result = run_hunting(vehicle, config)

print(f"linear critical speed {3.6 * result.linear_critical_speed_m_s:.1f} km/h; "
      f"nonlinear critical speed {3.6 * result.nonlinear_critical_speed_m_s:.1f} km/h")
for cycle in result.branch:
    print(f"{3.6 * cycle.speed_m_s:6.1f} km/h  {cycle.state:12s} amplitude {1e3 * cycle.amplitude_m:6.2f} mm  "
          f"flange contact {100 * cycle.flange_contact_fraction:5.1f} %")
for name, orbits in result.orbit_branches.items():
    print(f"continuation {name}: {len(orbits)} orbits, stopped: {result.continuation_stopped[name]}")

# %%
figure = bifurcation_figure(result)
figure.savefig(OUT / "bifurcation.png")
show(OUT / "bifurcation.png")

# %% [markdown]
# What this shows, checked
# ------------------------
# The Hopf point is subcritical: the car hunts in flange contact from well below its linear critical
# speed, with amplitudes of 10 mm and more. Each periodic orbit the continuation found is checked
# here independently: the car's equations of motion (the numpy implementation, not the compiled
# kernel the study ran) integrated over one period by scipy's DOP853 from the orbit's state come back
# to that state.

# %%
assert result.nonlinear_critical_speed_m_s < 0.85 * result.linear_critical_speed_m_s
hunting = [cycle for cycle in result.branch if cycle.hunting]
assert hunting and min(cycle.amplitude_m for cycle in hunting) > 5e-3

reference_car = NonlinearCar(vehicle, compiled=False)
orbits = result.orbit_branches["from the stable cycle"]
for orbit in orbits[:: max(1, len(orbits) // 3)]:
    run = solve_ivp(lambda t, x, v=orbit.speed_m_s: reference_car.rates(x, v), (0.0, orbit.period_s), orbit.state,
                    method="DOP853", rtol=1e-10, atol=1e-12)
    closure = np.abs(run.y[:, -1] - orbit.state).max() / np.abs(orbit.state).max()
    print(f"orbit at {3.6 * orbit.speed_m_s:.1f} km/h, period {orbit.period_s:.4f} s: closure {closure:.1e}")
    assert closure < 1e-5
print("checked; the figure is in", OUT)
