"""The nonlinear ride: its small-amplitude limit against the linear ride on the same seeded track
(exact with Kalker's linear creep law, first order in the amplitude with the saturation), Y/Q and
the flange contact re-derived from the run's wheel-rail forces and the static load, the floor
acceleration against a finite difference of the floor velocity, a diverging run as a result, and
bad arguments refused."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import railcar.studies.ride as linear_ride_module
from railcar.controllers import DigitalImplementation, ScaledController
from railcar.dynamics import FLOOR_ACCELERATIONS, PAPER_SPEED_M_S
from railcar.errors import ParameterError, RailcarError, SimulationError, SpeedError
from railcar.evaluation import DEFAULT_HARDWARE, Hardware
from railcar.evaluation.nonlinear_ride import (
    NonlinearRide,
    NonlinearRideFailure,
    floor_accelerations,
    nadal_limit,
    nonlinear_ride,
)
from railcar.excitation.track import TrackIrregularity, track_spectrum
from railcar.studies.designs import design_case, evaluation_plant
from railcar.vehicle import VehicleParameters, load_vehicle

SPEED = PAPER_SPEED_M_S
#: Short rides: the figures are compared on the same seeded track, so a few seconds suffice.
SHORT_S = 3.0
#: With Kalker's linear creep law the nonlinear car at small amplitude is the linear plant (its
#: Jacobian at rest is the plant's A; the two-cone root begins at 5 mm and the flange at 7.5 mm,
#: far beyond the ~50 um of a track scaled by 0.01), so only the integrators' error separates the
#: two runs: LSODA at rtol 1e-6 (absolute 1 nm, 2e-5 of the relative displacement's rms), over the
#: hundred-odd cycles of the lightly damped modes in 3 s; 1e-3 is that budget with a margin of ten.
EXACT_LIMIT_RTOL = 1e-3
#: With the Shen-Hedrick-Elkins law the creep forces are scaled by ``1 - beta / 3 + beta^2 / 27``,
#: ``beta`` the resultant over mu Q: the departure from the linear car is first order in the track's
#: amplitude, so a tenth of the amplitude gives a tenth of the difference. The second-order term is
#: ``beta / 9`` of the first (below 1e-3 here) and the integrators' error below 1e-4 of the
#: figures (:data:`EXACT_LIMIT_RTOL`'s runs): 10 % leaves a wide margin on the ratio of ten.
FIRST_ORDER_RTOL = 0.10
FIGURES = ("car_lateral_acc_weighted_rms_m_s2", "wheelset_track_relative_rms_m", "control_force_rms_n")


class ScaledTrack:
    """A track's alignment times ``scale`` (the same seeded realisation)."""

    def __init__(self, track: TrackIrregularity, scale: float) -> None:
        self.track, self.scale = track, scale

    def wheelset_signals(self, time_s, speed_m_s, delays_s):
        return self.scale * self.track.wheelset_signals(time_s, speed_m_s, delays_s)


@pytest.fixture(scope="module")
def vehicle() -> VehicleParameters:
    return VehicleParameters.default()


@pytest.fixture(scope="module")
def linear_creep_vehicle(vehicle) -> VehicleParameters:
    return dataclasses.replace(vehicle, contact=dataclasses.replace(vehicle.contact, creep_law="linear"))


@pytest.fixture(scope="module")
def erri_low() -> TrackIrregularity:
    return TrackIrregularity(track_spectrum("erri-low"), seed=0)


def _controller(name: str, vehicle: VehicleParameters):
    return None if name == "passive" else design_case(name, vehicle, SPEED, DEFAULT_HARDWARE)


#: The default hardware without sensor noise: the noise does not scale with the track, so a run
#: whose figures are to scale with the track has none.
NOISELESS = Hardware(DEFAULT_HARDWARE.actuator, DigitalImplementation(sensor_noise_rms=0.0))


def _linear_ride(name: str, controller, vehicle: VehicleParameters, track, hardware: Hardware = DEFAULT_HARDWARE
                 ) -> object:
    """The linear ride's seeded simulation (railcar.studies.ride) of the same track and hardware."""
    simulate = linear_ride_module.simulate_ride
    plant = evaluation_plant(name, vehicle, SPEED, hardware)
    figures, _ = simulate(controller, plant, track, linear_ride_module.RideConfig(duration_s=SHORT_S,
                                                                                  hardware=hardware))
    return figures


def _relative_differences(nonlinear: NonlinearRide, linear: object) -> dict[str, float]:
    return {name: (getattr(nonlinear, name) - getattr(linear, name)) / getattr(linear, name) for name in FIGURES
            if getattr(linear, name)}


# ---------------------------------------------------------------------------------- small amplitude
@pytest.mark.slow
@pytest.mark.parametrize("name", ["passive", "lqg@wheelset"])
def test_small_amplitude_with_the_linear_creep_law_is_the_linear_ride(name, linear_creep_vehicle, erri_low):
    controller = _controller(name, linear_creep_vehicle)
    track = ScaledTrack(erri_low, 0.01)
    linear = _linear_ride(name, controller, linear_creep_vehicle, track)
    ride = nonlinear_ride(controller, linear_creep_vehicle, SPEED, track, duration_s=SHORT_S)
    assert isinstance(ride, NonlinearRide)
    assert ride.min_creep_saturation == 1.0 and ride.wheel_flange_contact_fraction == 0.0
    differences = _relative_differences(ride, linear)
    assert len(differences) == (2 if name == "passive" else 3)
    assert max(abs(d) for d in differences.values()) <= EXACT_LIMIT_RTOL, differences
    assert ride.settling_s == pytest.approx(linear.settling_s)
    assert ride.flange_contact_fraction == linear.flange_contact_fraction == 0.0
    if controller is not None:
        assert ride.force_limit_fraction == linear.force_limit_fraction == 0.0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["passive", "lqg@wheelset"])
def test_small_amplitude_with_saturation_departs_at_first_order(name, vehicle, erri_low):
    """The default car (Shen-Hedrick-Elkins): the difference from the linear ride falls tenfold with a
    tenth of the track (:data:`FIRST_ORDER_RTOL`), without sensor noise (:data:`NOISELESS`); the
    passive car's run at a thousandth needs the tighter integrator (at rtol 1e-6 its absolute
    tolerance, 1 nm, is 2e-3 of its 0.5 um)."""
    controller = _controller(name, vehicle)
    differences = []
    for scale, rtol in ((1e-2, 1e-6), (1e-3, 1e-8)):
        track = ScaledTrack(erri_low, scale)
        ride = nonlinear_ride(controller, vehicle, SPEED, track, NOISELESS, duration_s=SHORT_S, rtol=rtol)
        assert isinstance(ride, NonlinearRide) and ride.min_creep_saturation < 1.0
        differences.append(_relative_differences(ride, _linear_ride(name, controller, vehicle, track, NOISELESS)))
    assert differences[0].keys() == differences[1].keys()
    for figure in differences[0]:
        assert abs(differences[0][figure]) < 0.05  # near the linear ride at a hundredth already
        assert differences[0][figure] / differences[1][figure] == pytest.approx(10.0, rel=FIRST_ORDER_RTOL), figure


# ---------------------------------------------------------------------------------- full amplitude
@pytest.fixture(scope="module")
def passive_ride(vehicle, erri_low) -> NonlinearRide:
    ride = nonlinear_ride(None, vehicle, SPEED, erri_low, duration_s=2.0, keep_run=True)
    assert isinstance(ride, NonlinearRide)
    return ride


@pytest.fixture(scope="module")
def lqg_ride(vehicle, erri_low) -> NonlinearRide:
    ride = nonlinear_ride(_controller("lqg@wheelset", vehicle), vehicle, SPEED, erri_low, duration_s=1.0,
                          keep_run=True)
    assert isinstance(ride, NonlinearRide)
    return ride


def _settle(ride: NonlinearRide) -> int:
    return round(min(5.0, 0.1 * ride.duration_s) / ride.time_step_s)


@pytest.mark.slow
@pytest.mark.parametrize("which", ["passive_ride", "lqg_ride"])
def test_y_over_q_from_the_forces_and_the_static_load(which, request, vehicle):
    ride = request.getfixturevalue(which)
    signals = ride.run.signals()
    settle = _settle(ride)
    # two-cone contact: the flange force on one wheel, the creep and gravitational forces shared
    wheel_y = 0.5 * (signals["lateral_force"] + signals["flange_force"])[settle:]
    static_wheel_load = 0.5 * (vehicle.M_c / 4 + vehicle.M_b / 2 + vehicle.M_a) * vehicle.g
    assert ride.wheel_load_n == pytest.approx(static_wheel_load, rel=1e-12)
    assert ride.max_y_over_q == pytest.approx(np.max(np.abs(wheel_y)) / static_wheel_load, rel=1e-12)
    # Nadal, 70 degrees and mu 0.36: 1.2 in docs/references.md, section 5
    assert ride.nadal_limit == pytest.approx(1.2, abs=5e-3)
    # the flange contact by the contact law: where the flange force is not zero
    assert ride.wheel_flange_contact_fraction == pytest.approx(
        np.mean(np.any(signals["flange_force"][settle:] != 0.0, axis=1)), abs=1e-12)
    relative = signals["y_rel_track"][settle:]
    assert ride.wheelset_track_relative_max_m == pytest.approx(np.max(np.abs(relative)), rel=1e-12)
    assert ride.flange_contact_fraction == pytest.approx(np.max(np.mean(np.abs(relative) > 5e-3, axis=0)), abs=1e-12)


@pytest.mark.slow
def test_the_passive_car_hunts_on_erri_low_at_300_km_h(passive_ride):
    """Not a tuned value: the nonlinear car's documented hunting above its 226 km/h ramp speed
    (docs/hunting.md) shows as flange contact and Y/Q beyond Nadal's limit."""
    assert passive_ride.wheel_flange_contact_fraction > 0.1
    assert passive_ride.max_y_over_q > passive_ride.nadal_limit


@pytest.mark.slow
def test_profile_contact_flanging_by_contact_angle(erri_low):
    """On S1002 / UIC60 a wheel is on its flange where the contact law says so: its flange part is the
    normal force's lateral component there (not zero), and zero on the tread."""
    vehicle = load_vehicle("mpe2019")
    ride = nonlinear_ride(None, vehicle, SPEED, erri_low, duration_s=1.0, keep_run=True)
    assert isinstance(ride, NonlinearRide) and "contact angle" in ride.wheel_flange_contact_rule
    signals = ride.run.signals()
    settle = _settle(ride)
    expected = np.mean(np.any(signals["flange_force"][settle:] != 0.0, axis=1))
    assert 0.0 < expected < 1.0
    assert ride.wheel_flange_contact_fraction == pytest.approx(expected, abs=1e-12)


def _floor_velocity_derivative(ride: NonlinearRide, vehicle: VehicleParameters) -> dict[str, np.ndarray]:
    """The floor's acceleration by a fourth-order central difference of its velocity
    ``y_c_dot + x alpha_c_dot - h_f theta_c_dot`` (from the states), plus ``g theta_c``."""
    from railcar.dynamics.assembly import DOF_INDEX, N_DOF

    states, h = ride.run.states, ride.time_step_s
    rate = {dof: states[:, N_DOF + DOF_INDEX[dof]] for dof in ("y_c", "alpha_c", "theta_c")}
    out = {}
    for name, x in zip(FLOOR_ACCELERATIONS, (vehicle.L, 0.0, -vehicle.L), strict=True):
        velocity = rate["y_c"] + x * rate["alpha_c"] - vehicle.h_f * rate["theta_c"]
        derivative = (velocity[:-4] - 8 * velocity[1:-3] + 8 * velocity[3:-1] - velocity[4:]) / (12 * h)
        out[name] = derivative + vehicle.g * states[2:-2, DOF_INDEX["theta_c"]]
    return out


#: The finite difference's error: ``(w h)^4 / 30`` of a component at ``w`` (3e-4 at 30 Hz, the top
#: of the track's band at 300 km/h, 1 ms), and the stored states' own error (rtol 1e-6 on the
#: velocity, divided by the step: 1e-3 of the acceleration's rms at most); the actuators' first-order
#: lag keeps the controlled car's acceleration continuous across the held samples.
FINITE_DIFFERENCE_RTOL = 3e-3


@pytest.mark.slow
@pytest.mark.parametrize("which", ["passive_ride", "lqg_ride"])
def test_floor_acceleration_is_the_derivative_of_the_floor_velocity(which, request, vehicle):
    ride = request.getfixturevalue(which)
    accelerations = floor_accelerations(ride.run)
    derivatives = _floor_velocity_derivative(ride, vehicle)
    for name in FLOOR_ACCELERATIONS:
        computed, expected = accelerations[name][2:-2], derivatives[name]
        scale = np.sqrt(np.mean(expected**2))
        assert scale > 0.01  # a real motion (m/s^2), not rest
        assert np.sqrt(np.mean((computed - expected) ** 2)) <= FINITE_DIFFERENCE_RTOL * scale, name


@pytest.mark.slow
def test_a_diverging_run_is_a_result(vehicle, erri_low):
    """An LQG with its output reversed and no force limit pushes the wheelsets off the track."""
    controller = ScaledController(_controller("lqg@wheelset", vehicle), -20.0)
    hardware = Hardware(DEFAULT_HARDWARE.actuator, DigitalImplementation(force_limit_n=None))
    ride = nonlinear_ride(controller, vehicle, SPEED, erri_low, hardware, duration_s=1.0)
    assert isinstance(ride, NonlinearRideFailure) and not ride.ok
    assert ride.to_dict()["error"] == ride.error and ("left the track" in ride.error or "failed" in ride.error)


# ---------------------------------------------------------------------------------- arguments
def test_nadal_limit_by_its_formula():
    for angle, friction in ((70.0, 0.36), (60.0, 0.3), (75.0, 0.0)):
        slope = math.tan(math.radians(angle))
        assert nadal_limit(angle, friction) == pytest.approx((slope - friction) / (1 + friction * slope), rel=1e-14)
    assert nadal_limit(75.0, 0.0) == pytest.approx(math.tan(math.radians(75.0)))


@pytest.mark.parametrize(("change", "error", "words"), [
    ({"speed_m_s": -1.0}, SpeedError, "speed"),
    ({"vehicle": "default"}, ParameterError, "vehicle"),
    ({"track": "erri-low"}, SimulationError, "track"),
    ({"hardware": None}, SimulationError, "hardware"),
    ({"duration_s": 0.0}, SimulationError, "duration"),
    ({"duration_s": 1e-3}, SimulationError, "duration"),
    ({"flange_clearance_m": -5e-3}, SimulationError, "flange clearance"),
    ({"nadal_flange_angle_deg": 90.0}, SimulationError, "flange angle"),
    ({"nadal_friction": -0.1}, SimulationError, "friction"),
    ({"rtol": 0.0}, SimulationError, "tolerance"),
    ({"controller": "lqg"}, SimulationError, "controller"),
])
def test_bad_arguments_are_refused(change, error, words, vehicle, erri_low):
    arguments = {"controller": None, "vehicle": vehicle, "speed_m_s": SPEED, "track": erri_low} | change
    with pytest.raises(error, match=words) as raised:
        nonlinear_ride(**arguments)
    assert isinstance(raised.value, RailcarError)
