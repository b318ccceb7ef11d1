"""How a study designs the controller of a case at a speed on the hardware, and the plant it
judges it on.

The cases come from the one registry, :data:`railcar.controllers.CONTROLLERS`: a study keeps the
labels of :func:`railcar.controllers.case_labels` (``passive``, ``sliding-manifold@wheelset``,
``lqg@bogie``, ...). A method marked ``with_actuators`` is designed on the plant with the
hardware's actuators, the others on the ideal plant (the paper's design as the paper does);
every active controller is judged on the plant with the hardware's actuators, the passive car
on the bare plant.
"""

from __future__ import annotations

from ..controllers import Controller, ControllerCase, controller_case
from ..controllers.track_design import TrackDesign
from ..dynamics import build_plant
from ..dynamics.plant import RailcarPlant
from ..errors import DesignError
from ..evaluation import Hardware
from ..evaluation.comfort import WEIGHTINGS
from ..excitation.track import DEFAULT_BAND_WAVELENGTHS_M, MeasuredTrack, TrackSpectrum, shaping_filter
from ..vehicle import VehicleParameters

__all__ = [
    "DESIGN_FOR_PAPER",
    "DESIGN_FOR_RIDDEN",
    "DESIGN_TRACK_SETTING",
    "ROBUST_CARS_SETTING",
    "design_case",
    "design_controller",
    "evaluation_plant",
    "robust_methods",
    "track_design",
    "track_designed",
]

#: The designer setting that takes a :class:`~railcar.controllers.track_design.TrackDesign`: a method
#: whose designer has it is designed for the track when a study is given one; the others are designed
#: for the paper's force disturbance as before, and say so (:func:`track_designed`).
DESIGN_TRACK_SETTING = "design_track"
#: The designer setting that designs over that many seeded uncertain cars.
ROBUST_CARS_SETTING = "robust_cars"
#: What a study's ``design_track`` may say besides a track's name or file: the paper's force
#: disturbance (Section 4), or the track the study rides.
DESIGN_FOR_PAPER = "paper"
DESIGN_FOR_RIDDEN = "ridden"


def track_design(source: TrackSpectrum | MeasuredTrack,
                 band_wavelengths_m: tuple[float, float] = DEFAULT_BAND_WAVELENGTHS_M) -> TrackDesign:
    """What a design for the track ``source`` (a spectrum, or a measured track by its periodogram) is
    designed for: its shaping filter without the low edge (:func:`railcar.excitation.shaping_filter`,
    ``low_edge=False``) and ISO 2631-1's Wd without its band limits on the floor accelerations.

    Parameters
    ----------
    source : TrackSpectrum or MeasuredTrack
        The track: a spectrum (m^2/(rad/m) of rad/m) or a measured alignment.
    band_wavelengths_m : tuple of (float, float), optional
        The band of the shaping filter (and of a measured track's periodogram), shortest and
        longest wavelength, m. Default :data:`~railcar.excitation.track.DEFAULT_BAND_WAVELENGTHS_M`
        (3 to 150 m).

    Returns
    -------
    TrackDesign
        The shaping filter, the Wd weighting's realisation and its name ``"Wd"``
        (:class:`~railcar.controllers.track_design.TrackDesign`).

    Raises
    ------
    railcar.errors.DisturbanceError
        A band or spectrum the shaping filter refuses, or a measured track too short for the band.
    """
    spectrum = source.periodogram(band_wavelengths_m) if isinstance(source, MeasuredTrack) else source
    return TrackDesign(shaping_filter(spectrum, band_wavelengths_m, low_edge=False),
                       WEIGHTINGS["Wd"].realization(band_limits=False), "Wd")


def track_designed(name: str | ControllerCase) -> bool:
    """Whether case ``name``'s method can be designed for the track.

    Parameters
    ----------
    name : str or ControllerCase
        A case label (``"lqg@bogie"``) or a resolved case.

    Returns
    -------
    bool
        True when the method's designer takes :data:`DESIGN_TRACK_SETTING`.

    Raises
    ------
    railcar.errors.ControllerSelectionError
        An unknown case label.
    """
    return DESIGN_TRACK_SETTING in _case(name).entry.settings()


def _case(name: str | ControllerCase) -> ControllerCase:
    return name if isinstance(name, ControllerCase) else controller_case(name)


def evaluation_plant(name: str | ControllerCase, vehicle: VehicleParameters, speed_m_s: float, hardware: Hardware
                     ) -> RailcarPlant:
    """The plant a study judges case ``name`` on: with the hardware's actuators (bare for the
    passive car), with the case's sensors.

    Parameters
    ----------
    name : str or ControllerCase
        A case label (``"lqg@bogie"``, ``"passive"``) or a resolved case.
    vehicle : VehicleParameters
        The vehicle.
    speed_m_s : float
        The speed, m/s (finite, positive).
    hardware : Hardware
        The hardware whose actuators the plant has
        (:class:`~railcar.evaluation.hardware.Hardware`).

    Returns
    -------
    RailcarPlant
        The plant at ``speed_m_s`` measuring the case's sensor layout.

    Raises
    ------
    railcar.errors.ControllerSelectionError
        An unknown case label.
    railcar.errors.ParameterError
        ``vehicle`` that is not a :class:`~railcar.vehicle.parameters.VehicleParameters`.
    railcar.errors.SpeedError
        A speed that is not a finite positive number.
    """
    case = _case(name)
    return build_plant(vehicle, speed_m_s, case.layout, hardware.actuator if case.entry.measures else None)


def design_case(name: str | ControllerCase, vehicle: VehicleParameters, speed_m_s: float, hardware: Hardware,
                design_track: TrackDesign | None = None, robust_cars: int = 0) -> Controller:
    """The controller of case ``name`` designed for ``vehicle`` at ``speed_m_s`` on ``hardware``
    (the passive car's is :class:`~railcar.controllers.PassiveController`); with ``design_track``,
    a method that can (:func:`track_designed`) is designed for that track; with ``robust_cars`` N > 0,
    over N seeded uncertain cars (:mod:`railcar.controllers.robust_cars`), which a method that cannot
    refuses (:class:`~railcar.errors.DesignError`).

    A method marked ``with_actuators`` is designed on the plant with the hardware's actuators, the
    others on the ideal plant.

    Parameters
    ----------
    name : str or ControllerCase
        A case label (``"lqg@bogie"``, ``"passive"``) or a resolved case.
    vehicle : VehicleParameters
        The vehicle.
    speed_m_s : float
        The design speed, m/s (finite, positive).
    hardware : Hardware
        The hardware the controller is designed for
        (:class:`~railcar.evaluation.hardware.Hardware`).
    design_track : TrackDesign or None, optional
        The track a method that can is designed for (:func:`track_design`). Default ``None``:
        the paper's force disturbance.
    robust_cars : int, optional
        Design over this many seeded uncertain cars; 0 (the default) designs on the nominal car.

    Returns
    -------
    Controller
        The designed controller.

    Raises
    ------
    railcar.errors.ControllerSelectionError
        An unknown case label.
    railcar.errors.ParameterError
        ``vehicle`` that is not a :class:`~railcar.vehicle.parameters.VehicleParameters`.
    railcar.errors.SpeedError
        A speed that is not a finite positive number.
    railcar.errors.DesignError
        ``robust_cars`` for a method that cannot be designed over uncertain cars, or a design
        that fails (its own subclass, such as an :class:`~railcar.errors.AssumptionError`).
    """
    case = _case(name)
    ideal = build_plant(vehicle, speed_m_s, case.layout)
    design_plant = hardware.plant(ideal) if case.entry.with_actuators else ideal
    settings: dict[str, object] = (
        {DESIGN_TRACK_SETTING: design_track} if design_track is not None and track_designed(case) else {})
    if robust_cars:
        if ROBUST_CARS_SETTING not in case.entry.settings():
            raise DesignError(f"the {case.method} controller cannot be designed over uncertain cars (robust cars "
                              f"{robust_cars}); those that can: {', '.join(robust_methods())}")
        settings[ROBUST_CARS_SETTING] = robust_cars
    return case.entry.designer(hardware, **settings).design(design_plant)


def robust_methods() -> tuple[str, ...]:
    """The methods of the registry that can be designed over uncertain cars.

    Returns
    -------
    tuple of str
        The method names whose designer takes :data:`ROBUST_CARS_SETTING`, in the registry's order.
    """
    from ..controllers import CONTROLLERS

    return tuple(name for name, entry in CONTROLLERS.items() if ROBUST_CARS_SETTING in entry.settings())


def design_controller(name: str | ControllerCase, vehicle: VehicleParameters, speed_m_s: float, hardware: Hardware,
                      design_track: TrackDesign | None = None, robust_cars: int = 0) -> Controller | None:
    """:func:`design_case`, ``None`` for the passive car (a study then runs the bare plant).

    Parameters
    ----------
    name : str or ControllerCase
        A case label (``"lqg@bogie"``, ``"passive"``) or a resolved case.
    vehicle : VehicleParameters
        The vehicle.
    speed_m_s : float
        The design speed, m/s (finite, positive).
    hardware : Hardware
        The hardware the controller is designed for
        (:class:`~railcar.evaluation.hardware.Hardware`).
    design_track : TrackDesign or None, optional
        The track a method that can is designed for (:func:`track_design`). Default ``None``:
        the paper's force disturbance.
    robust_cars : int, optional
        Design over this many seeded uncertain cars; 0 (the default) designs on the nominal car.

    Returns
    -------
    Controller or None
        The designed controller, or ``None`` for a case that measures nothing (the passive car).

    Raises
    ------
    railcar.errors.ControllerSelectionError
        An unknown case label.
    railcar.errors.ParameterError
        ``vehicle`` that is not a :class:`~railcar.vehicle.parameters.VehicleParameters`.
    railcar.errors.SpeedError
        A speed that is not a finite positive number.
    railcar.errors.DesignError
        As :func:`design_case`.
    """
    case = _case(name)
    return design_case(case, vehicle, speed_m_s, hardware, design_track, robust_cars) if case.entry.measures else None
