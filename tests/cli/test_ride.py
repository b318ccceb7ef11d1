"""``railcar ride``: its JSON against an independent frequency-domain computation with python-control
(its own weighting, spectrum, delays and loop closure), its files, and its errors."""

from __future__ import annotations

import contextlib
import io
import json

import control
import numpy as np
import pytest
import scipy.special

from railcar.cli import main
from railcar.controllers import LQGDesigner
from railcar.dynamics import build_plant
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.output import RIDE_FILES

REQUIRED = ("wz_lateral", "n_mv", "car_lateral_acc_rms_m_s2", "car_lateral_acc_weighted_rms_m_s2",
            "wheelset_track_relative_rms_m", "flange_contact_probability", "control_force_rms_n")
SPEED = 300 / 3.6
FLOOR = ("floor_lateral_acceleration_front", "floor_lateral_acceleration_centre", "floor_lateral_acceleration_rear")
RELATIVE = tuple(f"y_{w}_rel_track" for w in "1234")


def _wd(f):
    """ISO 2631-1 Wd, written out again here: band limits 0.4 and 100 Hz, transition at 2 Hz, Q 0.63."""
    s = 2j * np.pi * f
    w1, w2, w3 = 2 * np.pi * 0.4, 2 * np.pi * 100.0, 2 * np.pi * 2.0
    q = 1 / np.sqrt(2)
    return np.abs(s**2 / (s**2 + w1 / q * s + w1**2) * w2**2 / (s**2 + w2 / q * s + w2**2)
                  * w3 * (s + w3) / (s**2 + w3 / 0.63 * s + w3**2))


def _erri_low_temporal(w):
    omega = w / SPEED
    return 2.119e-7 * 0.8246**2 / ((omega**2 + 0.0206**2) * (omega**2 + 0.8246**2)) / SPEED


def independent_ride(vehicle, controller=None, actuated=None):
    """rms values by python-control's frequency responses, closed at each frequency here."""
    plant = actuated or build_plant(vehicle, SPEED, "wheelset")
    names = list(plant.performance_names)
    rows = [names.index(n) for n in FLOOR + RELATIVE]
    forces = [names.index(f"f_{w}") for w in "1234"] if controller is not None else []
    C = np.vstack([plant.C, plant.C_performance[rows + forces]])
    feedthrough = np.hstack([plant.D_performance_control, plant.D_performance_track])
    D = np.vstack([np.zeros((4, 8)), feedthrough[rows + forces]])
    system = control.ss(plant.A, np.hstack([plant.B, plant.B_track]), C, D)
    w = np.geomspace(2 * np.pi * SPEED / 150, 2 * np.pi * SPEED / 3, 4000)
    x = np.array([vehicle.L + vehicle.l, vehicle.L - vehicle.l, -vehicle.L + vehicle.l, -vehicle.L - vehicle.l])
    delays = (x[0] - x) / SPEED
    response = system(1j * w)  # (outputs, inputs, frequencies)
    K = control.ss(*(getattr(controller.realization, m) for m in "ABCD")) if controller is not None else None
    z = np.empty((len(w), C.shape[0] - 4), dtype=complex)
    for k, omega in enumerate(w):
        G = response[:, :, k]
        d = np.exp(-1j * omega * delays)
        y_t, z_t = G[:4, 4:] @ d, G[4:, 4:] @ d
        if K is None:
            z[k] = z_t
            continue
        Kj = K(1j * omega)
        u = np.linalg.solve(np.eye(4) - Kj @ G[:4, :4], Kj @ y_t)
        z[k] = z_t + G[4:, :4] @ u
    psd = np.abs(z) ** 2 * _erri_low_temporal(w)[:, None]
    floor = psd[:, :3]
    result = {
        "car_lateral_acc_rms_m_s2": np.sqrt(np.trapezoid(floor, w, axis=0)).max(),
        "car_lateral_acc_weighted_rms_m_s2": np.sqrt(np.trapezoid(floor * _wd(w / (2 * np.pi))[:, None] ** 2, w,
                                                                  axis=0)).max(),
        "wheelset_track_relative_rms_m": np.sqrt(np.trapezoid(psd[:, 3:7], w, axis=0)).max(),
    }
    if forces:
        result["control_force_rms_n"] = np.sqrt(np.trapezoid(psd[:, 7:], w, axis=0)).max()
    return result


@pytest.fixture(scope="module")
def ride_json(tmp_path_factory):
    """One run of the command (the module fixture cannot use capsys): passive, LQG and skyhook."""
    out = tmp_path_factory.mktemp("ride") / "out"
    stream = io.StringIO()
    with contextlib.redirect_stdout(stream):
        status = main(["ride", "--controllers", "none,lqg,skyhook", "--no-simulation", "--json", "--out", str(out)])
    assert status == 0
    return json.loads(stream.getvalue()), out


@pytest.mark.slow
def test_ride_json_equals_an_independent_computation(ride_json, default_vehicle):
    data, _ = ride_json
    entries = {e["controller"]: e for e in data["controllers"]}
    for entry in entries.values():
        assert all(key in entry for key in REQUIRED), sorted(set(REQUIRED) - set(entry))
    passive = independent_ride(default_vehicle)
    for key, value in passive.items():
        assert entries["passive"][key] == pytest.approx(value, rel=2e-3), key
    assert entries["passive"]["control_force_rms_n"] == 0.0
    actuated = DEFAULT_HARDWARE.plant(build_plant(default_vehicle, SPEED, "wheelset"))
    # ride designs LQG for the track it rides by default (--design-track ridden)
    from railcar.excitation.track import track_spectrum
    from railcar.studies.designs import track_design

    designer = LQGDesigner(implementation=DEFAULT_HARDWARE.implementation,
                           design_track=track_design(track_spectrum("erri-low")))
    assert entries["lqg@wheelset"]["designed_for"] == "erri-low (design)"
    lqg = independent_ride(default_vehicle, designer.design(actuated), actuated)
    for key, value in lqg.items():
        assert entries["lqg@wheelset"][key] == pytest.approx(value, rel=2e-3), key
    for entry in entries.values():  # the flange probability is that of a Gaussian of the rms shown
        sigma = entry["wheelset_track_relative_rms_m"]
        assert entry["flange_contact_probability"] == pytest.approx(
            scipy.special.erfc(data["flange_clearance_m"] / (np.sqrt(2) * sigma)), rel=1e-9)


@pytest.mark.slow
def test_ride_compares_at_equal_force_and_writes_its_files(ride_json):
    data, out = ride_json
    assert sorted(p.name for p in out.iterdir()) == sorted(RIDE_FILES)
    written = json.loads((out / "ride.json").read_text())
    assert written["controllers"] == data["controllers"]
    designed = {e["controller"]: e["control_force_rms_n"] for e in data["controllers"] if e["controller"] != "passive"}
    assert data["equal_force_n"] == pytest.approx(min(designed.values()))
    for entry in data["equal_force"]:
        assert entry["control_force_rms_n"] == pytest.approx(data["equal_force_n"], rel=3e-3)
    gains = {e["controller"]: e["output_gain"] for e in data["equal_force"]}
    weakest = min(designed, key=designed.get)
    assert gains[weakest] == pytest.approx(1.0, rel=3e-3) and gains["lqg@wheelset"] < 1.0
    markdown = (out / "ride.md").read_text()
    assert "| lqg@wheelset |" in markdown and "equal rms control force" in markdown


@pytest.mark.parametrize("args,message", [
    (["--track", "erri-medium"], "unknown track 'erri-medium'"),
    (["--speed", "-3"], "--speed must be a finite positive speed"),
    (["--speeds", "100:50:10"], "is empty"),
    (["--speeds", "100-200"], "FROM:TO:STEP"),
    (["--band", "3"], "SHORT:LONG"),
    (["--band", "150:3"], "shorter wavelength first"),
    (["--controllers", "colocated,magic"], "unknown controller 'magic'"),
    (["--clearance", "0"], "flange clearance"),
])
def test_bad_ride_input_is_one_line(capsys, args, message):
    assert main(["ride", "--no-simulation", *args]) == 2
    captured = capsys.readouterr()
    assert message in captured.err and captured.err.count("\n") == 1 and "Traceback" not in captured.err


@pytest.mark.slow
def test_a_measured_track_file_rides(tmp_path, capsys):
    track = tmp_path / "measured.csv"
    x = np.arange(0.0, 3000.0, 0.25)
    rng = np.random.default_rng(0)
    y = np.convolve(rng.standard_normal(len(x)), np.ones(40) / 40, mode="same") * 2e-3
    track.write_text("position_m,alignment_m\n" + "\n".join(f"{a:.2f},{b:.6e}" for a, b in zip(x, y, strict=True)))
    assert main(["ride", "--track", str(track), "--controllers", "none", "--duration", "6", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    passive = data["controllers"][0]
    assert data["track"] == "measured" and passive["stable"]
    simulated = passive["simulation"]["car_lateral_acc_rms_m_s2"]
    assert simulated > 0 and passive["car_lateral_acc_rms_m_s2"] > 0
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n0,0\n")
    assert main(["ride", "--track", str(bad), "--no-simulation"]) == 2
    assert "must start with the header position_m,alignment_m" in capsys.readouterr().err


#: The figures of a ride's seeded simulation in ``railcar ride --json``, in their order (the keys the
#: command has always written): every simulation has them, and the active controllers with a force
#: limit also the share of time at the limit.
SIMULATION_KEYS = ("duration_s", "time_step_s", "settling_s", "car_lateral_acc_rms_m_s2",
                   "car_lateral_acc_weighted_rms_m_s2", "wz_lateral", "n_mv", "wheelset_track_relative_rms_m",
                   "flange_contact_fraction", "control_force_rms_n")


def test_a_ride_simulation_is_a_typed_record_with_the_json_keys_of_old():
    """Issue 20: results crossing a module as typed objects. ``RideEntry.simulation`` is a frozen
    :class:`~railcar.studies.ride.RideSimulation` whose ``to_dict()`` gives exactly the keys above;
    the share of time at the force limit only where there is one; a failed run only its error."""
    import dataclasses

    from railcar.studies.ride import RideSimulation, SimulationFailure

    figures = dict(zip(SIMULATION_KEYS, (60.0, 1e-3, 5.0, 0.3, 0.2, 2.5, None, 2e-3, 0.01, 0.0), strict=True))
    passive = RideSimulation(**figures)
    assert tuple(passive.to_dict()) == SIMULATION_KEYS and passive.to_dict() == figures
    limited = RideSimulation(**figures, force_limit_fraction=0.25)
    assert limited.to_dict() == figures | {"force_limit_fraction": 0.25}
    assert list(limited.to_dict())[-1] == "force_limit_fraction"
    with pytest.raises(dataclasses.FrozenInstanceError):
        passive.n_mv = 1.0
    assert SimulationFailure("the force limit was reached").to_dict() == {"error": "the force limit was reached"}


@pytest.mark.slow
def test_ride_json_holds_each_simulation_as_before(capsys):
    """The simulation of each controller in ``railcar ride --json``: the keys above (the passive car
    in continuous time at 1 ms, skyhook at the hardware's 1 kHz with the share at its force limit),
    the settling time min(5 s, 0.1 x duration), and no simulation for a design the sampled loop
    cannot run (the paper's, at 1 kHz)."""
    from railcar.studies.ride import RideSimulation

    assert main(["ride", "--controllers", "passive,colocated,skyhook", "--duration", "8", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    entries = {e["controller"]: e for e in data["controllers"]}
    passive, skyhook = entries["passive"]["simulation"], entries["skyhook@wheelset"]["simulation"]
    assert tuple(passive) == SIMULATION_KEYS
    assert tuple(skyhook) == (*SIMULATION_KEYS, "force_limit_fraction")
    assert passive["time_step_s"] == 1e-3
    assert skyhook["time_step_s"] == pytest.approx(1 / DEFAULT_HARDWARE.implementation.sample_rate_hz, rel=1e-12)
    assert passive["settling_s"] == pytest.approx(min(5.0, 0.1 * 8)) and passive["duration_s"] == 8.0
    assert passive["control_force_rms_n"] == 0.0 and 0.0 <= skyhook["force_limit_fraction"] <= 1.0
    assert entries["sliding-manifold@wheelset"]["simulation"] is None
    assert entries["sliding-manifold@wheelset"]["sampled_stable"] is False
    assert RideSimulation(**passive).to_dict() == passive  # the JSON is the record's, field for field


def test_the_ride_figures_are_a_typed_record_with_the_json_keys_of_old(default_vehicle):
    """``RideResponse.figures``: the worst floor point and wheelset as a frozen record (issue 20), each
    the largest of the per-point values, written out here; ``summary()`` (in ``railcar ride --json``
    and read by the robustness sweep) is its ``to_dict()``, under the keys it always had."""
    import dataclasses

    from railcar.evaluation.ride import RideFigures, ride_response
    from railcar.excitation.track import track_spectrum

    plant = build_plant(default_vehicle, 200 / 3.6, "wheelset")
    response = ride_response(None, plant, track_spectrum("erri-low"))
    figures = response.figures
    assert isinstance(figures, RideFigures) and figures.stable
    assert figures.wz_lateral == max(response.floor_wz.values())
    assert figures.n_mv == max(response.floor_n_mv.values())
    assert figures.car_lateral_acc_rms_m_s2 == max(response.floor_rms_m_s2.values())
    assert figures.car_lateral_acc_weighted_rms_m_s2 == max(response.floor_wd_rms_m_s2.values())
    assert figures.wheelset_track_relative_rms_m == max(response.relative_rms_m.values())
    assert figures.flange_contact_probability == max(response.flange_probability.values())
    assert figures.control_force_rms_n == 0.0  # the passive car
    assert tuple(response.summary()) == ("stable", "wz_lateral", "n_mv", "car_lateral_acc_rms_m_s2",
                                         "car_lateral_acc_weighted_rms_m_s2", "wheelset_track_relative_rms_m",
                                         "flange_contact_probability", "control_force_rms_n")
    assert response.summary() == dataclasses.asdict(figures)
    with pytest.raises(dataclasses.FrozenInstanceError):
        figures.n_mv = 0.0
