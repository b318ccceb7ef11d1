"""Issue 21, defects 1 and 7: every command runs its controllers with the actuator its help shows, the
same in every command, and ``railcar design`` of the constrained sliding-manifold search searches,
judges and exports on the hardware the user gives.

The expected actuator is read from each command's ``--help``; the exported controller is checked
against its own matrices, discretised and closed here with numpy and scipy."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

import railcar.cli.compare
import railcar.cli.design
import railcar.cli.hunting
import railcar.cli.ride
import railcar.cli.robustness
from railcar.cli import main
from railcar.dynamics import build_plant
from railcar.dynamics.actuator import Actuator

COMMANDS = ("design", "compare", "ride", "robustness", "hunting")
#: Hardware options without an actuator option (design also has --hardware): each must run the
#: actuator of the help.
WITHOUT_ACTUATOR_OPTION = (["--sample-rate", "2000"], ["--discretisation", "tustin"], ["--force-limit", "5000"])


class ResolvedHardwareError(Exception):
    """Raised by the stand-ins below with the hardware a command resolved, before any study runs."""

    def __init__(self, hardware, design_plant=None):
        super().__init__("resolved")
        self.hardware, self.design_plant = hardware, design_plant


@pytest.fixture
def resolve(monkeypatch, capsys):
    """``resolve(command, *options)``: the :class:`ResolvedHardwareError` of the command, with the
    Hardware it runs with (and for design the plant its controller was designed on), raised by the
    stand-ins of the study runners (of the judging for design)."""

    def study(command, make_config, settings, *args, **kwargs):
        raise ResolvedHardwareError(settings["hardware"])

    def robustness(vehicle, config, *args, **kwargs):
        raise ResolvedHardwareError(config.hardware)

    def practical_figures(controller, hardware, plant=None):
        raise ResolvedHardwareError(hardware, controller.plant)

    for module in (railcar.cli.compare, railcar.cli.ride, railcar.cli.hunting):
        monkeypatch.setattr(module, "run_study", study)
    monkeypatch.setattr(railcar.cli.robustness, "run_robustness", robustness)
    monkeypatch.setattr(railcar.cli.design, "practical_figures", practical_figures)

    def run(command, *options):
        extra = ["--controllers", "skyhook"] if command == "design" else []
        with pytest.raises(ResolvedHardwareError) as resolved:
            main([command, *extra, *options, "--quiet"])
        capsys.readouterr()
        return resolved.value

    return run


_HELP: dict[str, str] = {}


def help_actuator(command, capsys):
    """The actuator ``command --help`` says it uses by default: the defaults of --actuator-bandwidth and
    --actuator-order (each command's help read once)."""
    if command not in _HELP:
        assert main([command, "--help"]) == 0
        _HELP[command] = " ".join(capsys.readouterr().out.split())
    text = _HELP[command]
    bandwidth = re.search(r"--actuator-bandwidth FLOAT actuator bandwidth \[Hz\] \[default: ([0-9.eE+-]+)\]", text)
    order = re.search(r"--actuator-order INTEGER RANGE actuator order \[default: (\d)\]", text)
    assert bandwidth and order, command
    return float(bandwidth.group(1)), int(order.group(1))


def test_every_command_shows_the_same_default_actuator(capsys):
    defaults = {command: help_actuator(command, capsys) for command in COMMANDS}
    assert len(set(defaults.values())) == 1, defaults
    assert defaults["design"] == (20.0, 1)  # the hardware: a 20 Hz first-order actuator


def _actuator_of(hardware):
    actuator = hardware.actuator
    return None if actuator is None else (actuator.bandwidth_hz, actuator.order)


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("options", WITHOUT_ACTUATOR_OPTION, ids=lambda options: options[0])
def test_a_hardware_option_alone_runs_the_actuator_of_the_help(command, options, resolve, capsys):
    expected = help_actuator(command, capsys)
    assert _actuator_of(resolve(command, *options).hardware) == expected


@pytest.mark.parametrize("command", COMMANDS)
def test_one_actuator_option_keeps_the_default_of_the_other_and_ideal_means_none(command, resolve, capsys):
    bandwidth, order = help_actuator(command, capsys)
    assert _actuator_of(resolve(command, "--actuator-order", "2").hardware) == (bandwidth, 2)
    assert _actuator_of(resolve(command, "--actuator-bandwidth", "35").hardware) == (35.0, order)
    assert resolve(command, "--ideal-actuator").hardware.actuator is None


@pytest.mark.parametrize("command", ["compare", "ride", "robustness", "hunting"])
def test_no_hardware_option_runs_the_actuator_of_the_help(command, resolve, capsys):
    assert _actuator_of(resolve(command).hardware) == help_actuator(command, capsys)


def test_design_with_hardware_judges_on_the_default_actuator(resolve, capsys):
    """``--hardware`` alone: judged with the actuator of the help; skyhook, which does not model the
    actuators, designed on the ideal plant."""
    resolved = resolve("design", "--hardware")
    assert _actuator_of(resolved.hardware) == help_actuator("design", capsys)
    assert resolved.design_plant.actuator is None


@pytest.mark.slow
def test_design_with_hardware_designs_on_the_plant_its_method_models(resolve, capsys):
    """``--hardware`` alone: judged with the actuator of the help. A method that models the actuators
    (lqg) is designed on the plant with them, as compare designs it; the paper's law on the ideal plant."""
    expected = help_actuator("design", capsys)
    with pytest.raises(ResolvedHardwareError) as lqg:
        main(["design", "--controllers", "lqg", "--hardware", "--quiet"])
    assert lqg.value.design_plant.actuator == Actuator(*expected)
    with pytest.raises(ResolvedHardwareError) as ideal:
        main(["design", "--controllers", "lqg", "--ideal-actuator", "--quiet"])
    assert ideal.value.design_plant.actuator is None and ideal.value.hardware.actuator is None


# --------------------------------------------------------------------------- defect 1
def _tustin(A, B, C, D, h):
    """The bilinear (Tustin) discretisation of a continuous realisation, by scipy."""
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete((A, B, C, D), h, method="bilinear")
    return Ad, Bd, Cd, Dd


def _discrete_response(Ad, Bd, Cd, Dd, z):
    return Cd @ np.linalg.solve(z * np.eye(Ad.shape[0]) - Ad, Bd) + Dd


def _sampled_spectral_radius(plant, Ad, Bd, Cd, Dd, h, delay):
    """The loop of the plant sampled exactly with the command held and the discrete controller, the
    command applied ``delay`` samples after the measurement it is computed from (one sample here)."""
    assert delay == 1
    n, r = plant.A.shape[0], plant.B.shape[1]
    exponential = scipy.linalg.expm(np.block([[plant.A, plant.B], [np.zeros((r, n + r))]]) * h)
    Phi, Gamma = exponential[:n, :n], exponential[:n, n:]
    nc = Ad.shape[0]
    M = np.zeros((n + nc + r, n + nc + r))  # x, x_c, the command computed one sample earlier
    M[:n, :n], M[:n, n + nc:] = Phi, Gamma
    M[n:n + nc, :n], M[n:n + nc, n:n + nc] = Bd @ plant.C, Ad
    M[n + nc:, :n], M[n + nc:, n:n + nc] = Dd @ plant.C, Cd
    return float(np.max(np.abs(np.linalg.eigvals(M))))


@pytest.mark.slow
def test_the_constrained_search_designs_judges_and_exports_on_the_hardware_given(tmp_path, capsys,
                                                                                    default_vehicle):
    """The issue's case: Tustin at 1 kHz (the rest the defaults of the help, so a 20 Hz first-order
    actuator). The export records that hardware; its discrete controller is the Tustin discretisation
    of its continuous one; its sampled loop, closed here, is stable and is the loop the search recorded
    for the candidate it chose (a search on other hardware would have recorded another radius). The
    search for the paper's disturbance, the issue's case (for the track none is in the force budget:
    tests/controllers/test_track_search.py)."""
    path = tmp_path / "constrained.json"
    status = main(["design", "--controllers", "sliding-manifold-constrained", "--discretisation", "tustin",
                   "--design-track", "paper", "--export", str(path), "--json", "--quiet"])
    assert status == 0
    capsys.readouterr()
    data = json.loads(path.read_text())
    bandwidth, order = help_actuator("design", capsys)
    assert data["discretisation"] == "tustin" and data["sample_rate_hz"] == 1000.0 and data["delay_samples"] == 1
    assert (data["actuator_bandwidth_hz"], data["actuator_order"]) == (bandwidth, order)
    searched = data["search"]["constraints"]
    assert searched["implementation"]["discretisation"] == "tustin"
    assert searched["implementation"]["sample_rate_hz"] == 1000.0
    assert (searched["actuator"]["actuator_bandwidth_hz"], searched["actuator"]["actuator_order"]) == (bandwidth, order)
    h = data["sample_time_s"]
    continuous = [np.array(data[key]) for key in "ABCD"]
    Ad, Bd, Cd, Dd = (np.array(data[key]) for key in ("Ad", "Bd", "Cd", "Dd"))
    reference = _tustin(*continuous, h)
    for frequency in (0.5, 5.0, 50.0):
        z = np.exp(2j * np.pi * frequency * h)
        expected = _discrete_response(*reference, z)
        assert np.linalg.norm(_discrete_response(Ad, Bd, Cd, Dd, z) - expected, 2) <= 1e-6 * np.linalg.norm(
            expected, 2), frequency
    plant = build_plant(default_vehicle, data["speed_m_s"], data["sensor_layout"], Actuator(bandwidth, order))
    radius = _sampled_spectral_radius(plant, Ad, Bd, Cd, Dd, h, data["delay_samples"])
    assert radius < 1.0
    assert radius == pytest.approx(data["sampled_loop_spectral_radius"], rel=1e-9)
    chosen = [entry for entry in data["search"]["candidates"]
              if entry.get("eps_s") == data["eps_s"] and entry.get("nu") == data["nu"]
              and entry.get("displacement_rms_ratio") == data["search"]["chosen_displacement_rms_ratio"]]
    assert len(chosen) == 1
    assert chosen[0]["spectral_radius"] == pytest.approx(radius, rel=1e-9)
    # the closed-loop verdict exported is the continuous loop's at the exported eps (defect 8)
    A, B, C = plant.A, plant.B, plant.C
    A_c, B_c, C_c, D_c = continuous
    max_real = float(np.max(np.linalg.eigvals(np.block([[A + B @ D_c @ C, B @ C_c], [B_c @ C, A_c]])).real))
    assert data["assumptions"]["closed_loop_stable"]["passed"] is bool(max_real < 0)
    assert f"eps = {data['eps_s']:.4g}" in data["assumptions"]["closed_loop_stable"]["detail"]
