"""The ride study: speeds, the hardware's verdict, the simulation's counts, the figures."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.errors import ExperimentError, ModelRangeWarning
from railcar.output.ride import ride_equal_force_figure, ride_markdown, ride_psd_figure, ride_speed_figure
from railcar.studies import RideConfig, run_ride


@pytest.fixture(scope="module")
def result(default_vehicle):
    config = RideConfig(track="erri-high", speeds_m_s=(300 / 3.6, 200 / 3.6), controllers=("none", "colocated",
                                                                                           "skyhook"),
                        duration_s=12.0)
    with pytest.warns(ModelRangeWarning, match="passive at 300 km/h"):  # ERRI high at 300 km/h reaches the flange
        return run_ride(default_vehicle, config)


@pytest.mark.slow
def test_every_speed_and_controller_rides(result):
    data = result.to_dict()
    cases = ["passive", "sliding-manifold@wheelset", "skyhook@wheelset"]
    assert [e["controller"] for e in data["controllers"]] == cases
    assert [e["controller"] for e in data["speed_sweep"]] == cases
    assert all(e["speed_km_h"] == pytest.approx(200.0) for e in data["speed_sweep"])
    passive = {round(e["speed_km_h"]): e for e in data["controllers"] + data["speed_sweep"]
               if e["controller"] == "passive"}
    # near the critical speed (315 km/h) the hunting mode is lightly damped: the ride is far worse
    assert passive[300]["wz_lateral"] > passive[200]["wz_lateral"]


@pytest.mark.slow
def test_the_hardware_decides_what_is_simulated(result):
    entries = {e["controller"]: e for e in result.to_dict()["controllers"]}
    paper = entries["sliding-manifold@wheelset"]
    assert paper["stable"] and paper["sampled_stable"] is False
    assert paper["simulation"] is None  # the paper's design cannot run at 1 kHz
    skyhook = entries["skyhook@wheelset"]["simulation"]
    assert skyhook["duration_s"] == 12.0 and skyhook["time_step_s"] == pytest.approx(1e-3)
    assert 0.0 <= skyhook["flange_contact_fraction"] <= 1.0 and skyhook["n_mv"] > 0
    assert skyhook["control_force_rms_n"] > 0 and "force_limit_fraction" in skyhook
    # a 12 s record is one realisation: within a factor of two of the stationary ride
    stationary = entries["skyhook@wheelset"]["car_lateral_acc_weighted_rms_m_s2"]
    assert 0.5 < skyhook["car_lateral_acc_weighted_rms_m_s2"] / stationary < 2.0


@pytest.mark.slow
def test_figures_and_tables_draw(result):
    for draw in (ride_psd_figure, ride_speed_figure, ride_equal_force_figure):
        figure = draw(result)
        assert figure.axes and all(np.isfinite(line.get_ydata()).all() for ax in figure.axes for line in ax.lines
                                   if len(line.get_ydata()))
    text = ride_markdown(result)
    assert "## Against speed" in text and "sampled loop unstable" in text and "0.55 m below the car body CG" in text


def test_bad_configurations_are_refused():
    with pytest.raises(ExperimentError, match="at least one speed"):
        RideConfig(speeds_m_s=())
    with pytest.raises(ExperimentError, match="unknown controller"):
        RideConfig(controllers=("sliding",))
    with pytest.raises(ExperimentError, match="equal rms force"):
        RideConfig(equal_force_n=-1.0)


@pytest.mark.slow
def test_a_narrowband_measured_track_rides_as_its_lines_do(default_vehicle, tmp_path):
    """Five sinusoids of 8 to 120 m (one, 16 m, on the 4.3 Hz resonance at 250 km/h) over 5 km: the
    stationary rms floor acceleration is the sum over the lines of ``a^2 |H(w)|^2 / 2``, with H
    evaluated at each line's own frequency. A Welch estimate (150 m segments) spread the 16 m line
    over its neighbours and gave 17 to 21 % less. Tolerance 2 %: the stretch's frequency resolution
    (2 pi v / 5000 m = 0.087 rad/s) against the resonance's half-power half-width (about 1 rad/s):
    the ~10 % of a line's power that leaks beyond the next bins sees |H|^2 change by a few per cent."""
    from railcar.dynamics import FLOOR_ACCELERATIONS, build_plant
    from railcar.evaluation.ride import track_loop

    speed = 250 / 3.6
    wavelengths = np.array([8.0, 16.0, 30.0, 60.0, 120.0])
    amplitudes = np.array([0.15, 0.25, 0.5, 0.75, 1.0]) * 1e-3  # inside the linear range: no flange contact
    x = np.arange(0.0, 5000.0, 0.25)
    y = sum(a * np.sin(2 * np.pi * x / w + k) for k, (a, w) in enumerate(zip(amplitudes, wavelengths, strict=True)))
    path = tmp_path / "narrowband.csv"
    path.write_text("position_m,alignment_m\n" + "\n".join(f"{p:.2f},{v:.9e}" for p, v in zip(x, y, strict=True)))
    result = run_ride(default_vehicle, RideConfig(track=str(path), speeds_m_s=(speed,), controllers=("passive",),
                                                  simulate=False))
    response = result.entries[0].response
    plant = build_plant(default_vehicle, speed, "wheelset")
    z, _ = track_loop(None, plant, 2 * np.pi * speed / wavelengths).responses()
    names = list(plant.performance_names)
    for name in FLOOR_ACCELERATIONS:
        exact = np.sqrt(np.sum(amplitudes**2 * np.abs(z[:, names.index(name)]) ** 2 / 2))
        assert response.floor_rms_m_s2[name] == pytest.approx(exact, rel=0.02), name


@pytest.mark.slow
def test_a_ride_beyond_the_linear_range_says_so(default_vehicle):
    """FRA class 5 at 250 km/h: the passive car's wheelsets reach the 5 mm clearance about half the
    time (the issue's 0.49): a ModelRangeWarning and a line in the result; none on ERRI low at
    160 km/h (probability 0.001)."""
    rough = RideConfig(track="fra-5", speeds_m_s=(250 / 3.6,), controllers=("passive",), simulate=False)
    with pytest.warns(ModelRangeWarning, match=r"passive at 250 km/h: a wheelset reaches the flange clearance "
                                               r"\(5 mm\) with probability 0\.\d"):
        result = run_ride(default_vehicle, rough)
    (entry,) = result.entries
    probability = max(entry.response.flange_probability.values())
    assert probability > 0.1 and result.to_dict()["model_range_warnings"] == list(result.model_range_warnings)
    smooth = run_ride(default_vehicle, RideConfig(track="erri-low", speeds_m_s=(160 / 3.6,), controllers=("passive",),
                                                  simulate=False))
    assert smooth.model_range_warnings == ()


def test_a_track_no_rational_filter_fits_is_refused_for_a_track_design_by_name(default_vehicle, tmp_path):
    """A stretch of a few lines has empty periodogram bins: no shaping filter has its spectrum, so a
    design for it (LQG, ``design_track`` ridden by default) is refused with the way out, and the
    passive car alone rides it without asking for one."""
    x = np.arange(0.0, 2000.0, 0.25)
    path = tmp_path / "lines.csv"
    path.write_text("position_m,alignment_m\n" + "\n".join(f"{p:.2f},{1e-4 * np.sin(2 * np.pi * p / 40.0):.9e}"
                                                          for p in x))
    with pytest.raises(ExperimentError, match=r"cannot design for the track .*--design-track paper"):
        run_ride(default_vehicle, RideConfig(track=str(path), speeds_m_s=(250 / 3.6,),
                                             controllers=("passive", "lqg@wheelset"), simulate=False))
    assert run_ride(default_vehicle, RideConfig(track=str(path), speeds_m_s=(250 / 3.6,), controllers=("passive",),
                                                simulate=False)).entries
