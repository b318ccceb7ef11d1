"""Vehicle parameters: every symbol of Table 2 of the paper, in SI units, validated.

The paper (Cavallo, Natale, Capasso, Table 2) names the parameters of the
17-DOF lateral model but gives no values. :class:`VehicleParameters` holds one
complete, validated set; it is frozen, so a plant built from it cannot change
behind the caller's back. Use :meth:`VehicleParameters.replace` to derive a
modified vehicle.

Symbols follow the paper, with three renamings to avoid ambiguity: the paper's
bogie mass ``M`` is ``M_b``, its bogie roll and yaw inertias ``J_x`` and ``J_z``
are ``J_xb`` and ``J_zb``. The paper's single creep coefficient ``F_0`` is split
into the longitudinal and lateral Kalker coefficients ``f_11`` and ``f_22``
(the paper's model is the case ``f_11 = f_22 = F_0``).

Stiffness and damping values are *per element* as the paper's equations count
them (see ``docs/model.md``): primary values per axle box, secondary lateral and
vertical values per spring position (four per bogie), secondary longitudinal
values per spring (two per bogie).

TOML files hold one table ``[vehicle]`` (``name``, ``description``) and one
table ``[parameters]``, whose entries are either a bare number in the SI unit of
:data:`PARAMETER_SPECS` or an inline table ``{ value = ..., unit = "...",
source = "..." }``; a stated unit must be the SI unit exactly (no conversion
is attempted, so a mistaken unit is an error, never a silent rescaling).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import numbers
import os
import tomllib
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import ParameterError, PlausibilityWarning
from ..files import write_text
from ..units import shown, unwrap_scalar
from .contact import ContactParameters, contact_from_table
from .entries import entry_value

#: The rule a parameter's value must satisfy, by kind.
_POSITIVE = "positive"
_NON_NEGATIVE = "non_negative"
_ANY_FINITE = "any_finite"


@dataclass(frozen=True)
class ParameterSpec:
    """Name, SI unit, admissible rule, plausible range and meaning of one vehicle parameter.

    ``rule`` is what the value must satisfy (an error otherwise); ``plausible`` is the range a
    passenger car's value lies in, wide around the published sets of ``docs/references.md``
    (Manchester benchmark vehicle 1, the high-speed cars of section 1.2 and 1.3, the Cooperrider
    car): outside it the value is accepted with a :class:`~railcar.errors.PlausibilityWarning`.

    Parameters
    ----------
    name : str
        The parameter's symbol, as a field of :class:`VehicleParameters` (``M_c``, ``K_by``, ...).
    unit : str
        Its SI unit, exactly as a TOML file must state it (``"kg"``, ``"N s/m"``; ``"1"`` for a
        dimensionless value).
    rule : str
        What the value must satisfy: ``"positive"``, ``"non_negative"`` or ``"any_finite"``; a value
        that breaks it is a :class:`~railcar.errors.ParameterError`.
    description : str
        The parameter's meaning, quoted in error messages and in written TOML files.
    plausible : tuple of (float, float)
        The lowest and highest plausible value of a passenger car, in ``unit``.
    """

    name: str
    unit: str
    rule: str
    description: str
    plausible: tuple[float, float]


#: Where the plausible ranges come from (docs/references.md, sections 1 and 2): the span of
#: the published values, widened by about a factor 3 each way (a factor 5 to 10 for stiffness
#: and damping, which vary most between designs), and rounded.
PLAUSIBLE_RANGE_SOURCE = ("published passenger-car sets (Manchester benchmark vehicle 1, MPE 2019 and a 300 km/h "
                          "car, the Cooperrider car; docs/references.md, section 1), widened")

PARAMETER_SPECS: tuple[ParameterSpec, ...] = (
    # masses and inertias: published 28 to 44 t car bodies, 2.4 to 3.5 t bogies, 1.0 to 2.4 t wheelsets
    ParameterSpec("M_c", "kg", _POSITIVE, "car body mass", (5e3, 1.5e5)),
    ParameterSpec("M_b", "kg", _POSITIVE, "bogie frame mass (paper: M)", (500.0, 1.5e4)),
    ParameterSpec("M_a", "kg", _POSITIVE, "wheelset mass", (300.0, 6e3)),
    ParameterSpec("J_xc", "kg m^2", _POSITIVE, "car body roll inertia", (1e4, 5e5)),
    ParameterSpec("J_zc", "kg m^2", _POSITIVE, "car body yaw inertia", (1e5, 1e7)),
    ParameterSpec("J_xb", "kg m^2", _POSITIVE, "bogie frame roll inertia (paper: J_x)", (300.0, 1e4)),
    ParameterSpec("J_zb", "kg m^2", _POSITIVE, "bogie frame yaw inertia (paper: J_z)", (500.0, 3e4)),
    ParameterSpec("J_s", "kg m^2", _POSITIVE, "wheelset yaw inertia", (100.0, 5e3)),
    # primary suspension per axle box: published 3.6 to 85 MN/m longitudinal, 1.8 to 15 MN/m lateral
    ParameterSpec("K_x", "N/m", _NON_NEGATIVE, "primary longitudinal stiffness, per axle box", (0.0, 5e8)),
    ParameterSpec("K_y", "N/m", _NON_NEGATIVE, "primary lateral stiffness, per axle box", (0.0, 1e8)),
    ParameterSpec("K_z", "N/m", _NON_NEGATIVE, "primary vertical stiffness, per axle box", (0.0, 1e8)),
    ParameterSpec("C_x", "N s/m", _NON_NEGATIVE, "primary longitudinal damping, per axle box", (0.0, 5e5)),
    ParameterSpec("C_y", "N s/m", _NON_NEGATIVE, "primary lateral damping, per axle box", (0.0, 5e5)),
    ParameterSpec("C_z", "N s/m", _NON_NEGATIVE, "primary vertical damping, per axle box", (0.0, 5e5)),
    # secondary suspension: published 0.16 to 0.6 MN/m stiffness, 10 to 55 kN s/m lateral damping,
    # yaw dampers up to 360 kN s/m
    ParameterSpec("K_bx", "N/m", _NON_NEGATIVE, "secondary longitudinal stiffness, per spring (two per bogie)",
                  (0.0, 1e8)),
    ParameterSpec("K_by", "N/m", _NON_NEGATIVE, "secondary lateral stiffness, per spring (four per bogie)",
                  (0.0, 1e7)),
    ParameterSpec("K_bz", "N/m", _NON_NEGATIVE, "secondary vertical stiffness, per spring (four per bogie)",
                  (0.0, 1e7)),
    ParameterSpec("C_bx", "N s/m", _NON_NEGATIVE,
                  "secondary longitudinal (yaw) damping, per damper (two per bogie)", (0.0, 5e6)),
    ParameterSpec("C_by", "N s/m", _NON_NEGATIVE, "secondary lateral damping, per damper (four per bogie)",
                  (0.0, 1e6)),
    ParameterSpec("C_bz", "N s/m", _NON_NEGATIVE, "secondary vertical damping, per damper (four per bogie)",
                  (0.0, 1e6)),
    # wheel-rail: published radii 0.425 to 0.46 m; conicity 0.05 to 0.4; Kalker coefficients about 1e7 N
    ParameterSpec("r", "m", _POSITIVE, "wheel rolling radius", (0.2, 0.8)),
    ParameterSpec("gamma", "1", _NON_NEGATIVE, "equivalent conicity", (0.0, 0.8)),
    ParameterSpec("f_11", "N", _NON_NEGATIVE, "longitudinal Kalker creep coefficient, per wheel", (1e5, 1e8)),
    ParameterSpec("f_22", "N", _NON_NEGATIVE, "lateral Kalker creep coefficient, per wheel", (1e5, 1e8)),
    # heights: published 0.85 to 0.97 m (car), 0.04 to 0.23 m (bogie)
    ParameterSpec("h_1", "m", _ANY_FINITE, "height of car body CG above the secondary springs", (-1.0, 3.0)),
    ParameterSpec("h_2", "m", _ANY_FINITE, "height of the secondary springs above the bogie CG", (-1.0, 1.5)),
    ParameterSpec("h_3", "m", _ANY_FINITE, "height of car body CG above the secondary lateral dampers",
                  (-1.0, 3.0)),
    ParameterSpec("h_4", "m", _ANY_FINITE, "height of the secondary lateral dampers above the bogie CG",
                  (-1.0, 1.5)),
    ParameterSpec("h_5", "m", _ANY_FINITE, "height of the bogie CG above the primary suspension (axle level)",
                  (-1.0, 1.5)),
    # lateral arms: published 1.0 to 1.35 m
    ParameterSpec("d_1", "m", _NON_NEGATIVE,
                  "half lateral spacing of the primary springs (vertical and longitudinal)", (0.2, 2.0)),
    ParameterSpec("d_2", "m", _NON_NEGATIVE,
                  "half lateral spacing of the primary dampers (vertical and longitudinal)", (0.2, 2.0)),
    ParameterSpec("d_3", "m", _NON_NEGATIVE, "half lateral spacing of the secondary vertical springs",
                  (0.2, 2.0)),
    ParameterSpec("d_4", "m", _NON_NEGATIVE, "half lateral spacing of the secondary vertical dampers",
                  (0.2, 2.0)),
    ParameterSpec("d_5", "m", _NON_NEGATIVE,
                  "half lateral spacing of the secondary longitudinal springs and dampers", (0.2, 2.0)),
    # longitudinal geometry: published half wheelbase 1.25 to 1.28 m, half bogie spacing 8.75 to 9.5 m;
    # half contact spacing 0.7465 to 0.75 m (standard gauge; metre and broad gauges within the range)
    ParameterSpec("a", "m", _NON_NEGATIVE, "half longitudinal spacing of the secondary lateral springs on a bogie",
                  (0.0, 3.0)),
    ParameterSpec("s", "m", _POSITIVE, "half distance between the wheel-rail contact points", (0.4, 1.0)),
    ParameterSpec("l", "m", _POSITIVE, "half wheelbase of a bogie", (0.5, 3.0)),
    ParameterSpec("L", "m", _POSITIVE, "half distance between the bogie centres", (2.0, 20.0)),
    ParameterSpec("g", "m/s^2", _POSITIVE, "gravitational acceleration", (9.7, 9.9)),
    # derived when not given: W gamma / s, about 2e4 N/m for the published cars
    ParameterSpec("F_u", "N/m", _NON_NEGATIVE,
                  "gravitational lateral stiffness, per wheelset (W gamma / s when not given)", (0.0, 5e5)),
    # where the ride is felt: published floors are 0.3 to 0.8 m below the car body CG
    ParameterSpec("h_f", "m", _ANY_FINITE,
                  "height of the car floor above the car body CG, negative below it (0 when not given)", (-1.5, 1.0)),
    # the suspension elements of a real high-speed car (optional; without them the model is the paper's):
    # published yaw dampers 0.17 to 0.36 MN s/m on 1.2 to 1.4 m arms with 5 to 20 MN/m bushes, blowing off
    # at 3 to 12 kN
    ParameterSpec("d_6", "m", _NON_NEGATIVE,
                  "half lateral spacing of the yaw dampers, their lever arm (d_5 when not given)", (0.2, 2.0)),
    ParameterSpec("K_bx_series", "N/m", _POSITIVE,
                  "series (bush) stiffness of each yaw damper, a Maxwell element (rigid when not given)", (1e5, 1e9)),
    ParameterSpec("F_bx_blowoff", "N", _POSITIVE,
                  "yaw damper blow-off force, where its second stage begins (nonlinear car only)", (100.0, 1e5)),
    ParameterSpec("C_bx_blowoff", "N s/m", _POSITIVE,
                  "yaw damper damping above its blow-off force (nonlinear car only)", (100.0, 5e6)),
    ParameterSpec("K_by_series", "N/m", _POSITIVE,
                  "series (bush) stiffness of each secondary lateral damper, a Maxwell element (rigid when not "
                  "given)", (1e5, 1e9)),
    ParameterSpec("F_by_blowoff", "N", _POSITIVE,
                  "secondary lateral damper blow-off force (nonlinear car only)", (100.0, 1e5)),
    ParameterSpec("C_by_blowoff", "N s/m", _POSITIVE,
                  "secondary lateral damper damping above its blow-off force (nonlinear car only)", (100.0, 1e6)),
)

#: The optional suspension elements of :data:`PARAMETER_SPECS`: ``None`` when not given (the paper's
#: model: dampers rigidly attached, single-stage, the yaw dampers at the longitudinal springs' arm d_5).
OPTIONAL_ELEMENTS = ("d_6", "K_bx_series", "F_bx_blowoff", "C_bx_blowoff", "K_by_series", "F_by_blowoff",
                     "C_by_blowoff")
#: The source recorded for an optional element that is not given: what the model does instead.
ELEMENT_NOT_GIVEN_SOURCES = {
    "d_6": "not given: the yaw dampers act at the secondary longitudinal springs' arm d_5",
    "K_bx_series": "not given: the yaw dampers are rigidly attached (the paper's model)",
    "F_bx_blowoff": "not given: the yaw dampers are single-stage",
    "C_bx_blowoff": "not given: the yaw dampers are single-stage",
    "K_by_series": "not given: the secondary lateral dampers are rigidly attached (the paper's model)",
    "F_by_blowoff": "not given: the secondary lateral dampers are single-stage",
    "C_by_blowoff": "not given: the secondary lateral dampers are single-stage",
}
#: A two-stage damper needs both its blow-off force and its second-stage damping.
BLOWOFF_PAIRS = (("F_bx_blowoff", "C_bx_blowoff"), ("F_by_blowoff", "C_by_blowoff"))

SPEC_BY_NAME: dict[str, ParameterSpec] = {spec.name: spec for spec in PARAMETER_SPECS}
PARAMETER_NAMES: tuple[str, ...] = tuple(spec.name for spec in PARAMETER_SPECS)

_RULE_TEXT = {
    _POSITIVE: "must be positive",
    _NON_NEGATIVE: "must not be negative",
}


def _closest_name(key: str) -> str:
    matches = difflib.get_close_matches(key, PARAMETER_NAMES, n=1, cutoff=0.0)
    return matches[0] if matches else PARAMETER_NAMES[0]


def _check_known(values: Mapping[str, Any]) -> None:
    """Raise for the first key that is not a parameter name, suggesting the closest one."""
    for key in values:
        if key not in SPEC_BY_NAME:
            raise ParameterError(f"unknown parameter {key!r} (did you mean {_closest_name(key)!r}?)",
                                 key=key, value=values[key])


def _check_value(name: str, value: object) -> float:
    """Return ``value`` as a float after checking its type (Python or numpy number, or a 0-d array of
    one), finiteness and rule."""
    value = unwrap_scalar(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        shown = repr(value) if isinstance(value, (str, int, float, type(None))) else f"of type {type(value).__name__}"
        raise ParameterError(f"parameter {name!r} must be a number, got {type(value).__name__} {shown}",
                             key=name, value=value)
    number = float(value)
    if not math.isfinite(number):
        raise ParameterError(f"parameter {name!r} must be finite, got {number!r}", key=name, value=value)
    spec = SPEC_BY_NAME[name]
    if (spec.rule == _POSITIVE and number <= 0.0) or (spec.rule == _NON_NEGATIVE and number < 0.0):
        raise ParameterError(f"parameter {name!r} ({spec.description}) {_RULE_TEXT[spec.rule]}, "
                             f"got {number!r} {spec.unit}", key=name, value=value)
    return number


def _warn_if_implausible(name: str, value: float) -> None:
    spec = SPEC_BY_NAME[name]
    low, high = spec.plausible
    if not low <= value <= high:
        warnings.warn(PlausibilityWarning(
            f"parameter {name!r} ({spec.description}) = {value:g} {spec.unit} is outside the plausible range "
            f"{low:g} to {high:g} {spec.unit} of published passenger cars: check the value and its unit"),
            stacklevel=3)


@dataclass(frozen=True)
class VehicleParameters:
    """One complete vehicle: the symbols of the paper's Table 2 in SI units.

    Construct with keyword arguments (every parameter of Table 2 is required; ``F_u``, ``h_f`` and
    the optional suspension elements of :data:`OPTIONAL_ELEMENTS` may be left out) or with
    :meth:`default`, :meth:`bundled`, :meth:`from_toml` or :meth:`from_mapping`.
    Construction validates every value and the geometry; an invalid set raises
    :class:`~railcar.errors.ParameterError` naming the key and the value. Units, rules and
    plausible ranges are those of :data:`PARAMETER_SPECS`; stiffness and damping values are per
    element, as the module docstring says.

    Parameters
    ----------
    M_c : float
        Car body mass, kg.
    M_b : float
        Bogie frame mass (the paper's ``M``), kg.
    M_a : float
        Wheelset mass, kg.
    J_xc : float
        Car body roll inertia, kg m^2.
    J_zc : float
        Car body yaw inertia, kg m^2.
    J_xb : float
        Bogie frame roll inertia (the paper's ``J_x``), kg m^2.
    J_zb : float
        Bogie frame yaw inertia (the paper's ``J_z``), kg m^2.
    J_s : float
        Wheelset yaw inertia, kg m^2.
    K_x : float
        Primary longitudinal stiffness, per axle box, N/m.
    K_y : float
        Primary lateral stiffness, per axle box, N/m.
    K_z : float
        Primary vertical stiffness, per axle box, N/m.
    C_x : float
        Primary longitudinal damping, per axle box, N s/m.
    C_y : float
        Primary lateral damping, per axle box, N s/m.
    C_z : float
        Primary vertical damping, per axle box, N s/m.
    K_bx : float
        Secondary longitudinal stiffness, per spring (two per bogie), N/m.
    K_by : float
        Secondary lateral stiffness, per spring (four per bogie), N/m.
    K_bz : float
        Secondary vertical stiffness, per spring (four per bogie), N/m.
    C_bx : float
        Secondary longitudinal (yaw) damping, per damper (two per bogie), N s/m.
    C_by : float
        Secondary lateral damping, per damper (four per bogie), N s/m.
    C_bz : float
        Secondary vertical damping, per damper (four per bogie), N s/m.
    r : float
        Wheel rolling radius, m.
    gamma : float
        Equivalent conicity, dimensionless.
    f_11 : float
        Longitudinal Kalker creep coefficient, per wheel, N.
    f_22 : float
        Lateral Kalker creep coefficient, per wheel, N (the paper's model is
        ``f_11 = f_22 = F_0``).
    h_1 : float
        Height of the car body CG above the secondary springs, m.
    h_2 : float
        Height of the secondary springs above the bogie CG, m.
    h_3 : float
        Height of the car body CG above the secondary lateral dampers, m.
    h_4 : float
        Height of the secondary lateral dampers above the bogie CG, m.
    h_5 : float
        Height of the bogie CG above the primary suspension (axle level), m.
    d_1 : float
        Half lateral spacing of the primary springs (vertical and longitudinal), m.
    d_2 : float
        Half lateral spacing of the primary dampers (vertical and longitudinal), m.
    d_3 : float
        Half lateral spacing of the secondary vertical springs, m.
    d_4 : float
        Half lateral spacing of the secondary vertical dampers, m.
    d_5 : float
        Half lateral spacing of the secondary longitudinal springs and dampers, m.
    a : float
        Half longitudinal spacing of the secondary lateral springs on a bogie, m; must be smaller
        than ``L``.
    s : float
        Half distance between the wheel-rail contact points, m.
    l : float
        Half wheelbase of a bogie, m; must be smaller than ``L``.
    L : float
        Half distance between the bogie centres, m.
    g : float
        Gravitational acceleration, m/s^2.
    F_u : float or None, optional
        Gravitational lateral stiffness, per wheelset, N/m. Default ``None``: derived as
        ``W gamma / s`` with the axle load ``W`` of :meth:`axle_load` (:attr:`F_u_derived`).
    h_f : float or None, optional
        Height of the car floor above the car body CG, negative below it, m. Default ``None``:
        0, the floor points at the CG height (:attr:`floor_height_given` is then false).
    d_6 : float or None, optional
        Half lateral spacing of the yaw dampers, their lever arm, m. Default ``None``: ``d_5``
        (:attr:`yaw_damper_arm`).
    K_bx_series : float or None, optional
        Series (bush) stiffness of each yaw damper, a Maxwell element, N/m. Default ``None``:
        rigidly attached (the paper's model).
    F_bx_blowoff : float or None, optional
        Yaw damper blow-off force, where its second stage begins (nonlinear car only), N.
        Default ``None``: single-stage; given together with ``C_bx_blowoff`` or not at all.
    C_bx_blowoff : float or None, optional
        Yaw damper damping above its blow-off force (nonlinear car only), N s/m. Default ``None``.
    K_by_series : float or None, optional
        Series (bush) stiffness of each secondary lateral damper, a Maxwell element, N/m.
        Default ``None``: rigidly attached (the paper's model).
    F_by_blowoff : float or None, optional
        Secondary lateral damper blow-off force (nonlinear car only), N. Default ``None``:
        single-stage; given together with ``C_by_blowoff`` or not at all.
    C_by_blowoff : float or None, optional
        Secondary lateral damper damping above its blow-off force (nonlinear car only), N s/m.
        Default ``None``.
    name : str, optional
        The vehicle's name, shown in reports and file names. Default ``"custom"``.
    description : str, optional
        A free-text description. Default ``""``.
    sources : mapping of str to str, optional
        Parameter name to where its value comes from; the sources of the values not given
        (``h_f``, the optional elements, a derived ``F_u``) are added. Default empty.
    user_set : tuple of str, optional
        The parameters set by :meth:`replace` after the vehicle was read. Default ``()``.
    contact : ContactParameters, optional
        The wheel-rail contact of the nonlinear car (the linear model does not read it).
        Default :class:`~railcar.vehicle.contact.ContactParameters` with its defaults.

    Raises
    ------
    railcar.errors.ParameterError
        A value that is not a finite real number or breaks its rule (:data:`PARAMETER_SPECS`),
        a blow-off force without its second-stage damping or the reverse, or an impossible
        geometry (``l >= L`` or ``a >= L``).
    """

    M_c: float
    M_b: float
    M_a: float
    J_xc: float
    J_zc: float
    J_xb: float
    J_zb: float
    J_s: float
    K_x: float
    K_y: float
    K_z: float
    C_x: float
    C_y: float
    C_z: float
    K_bx: float
    K_by: float
    K_bz: float
    C_bx: float
    C_by: float
    C_bz: float
    r: float
    gamma: float
    f_11: float
    f_22: float
    h_1: float
    h_2: float
    h_3: float
    h_4: float
    h_5: float
    d_1: float
    d_2: float
    d_3: float
    d_4: float
    d_5: float
    a: float
    s: float
    l: float
    L: float
    g: float
    F_u: float | None = None
    h_f: float | None = None
    d_6: float | None = None
    K_bx_series: float | None = None
    F_bx_blowoff: float | None = None
    C_bx_blowoff: float | None = None
    K_by_series: float | None = None
    F_by_blowoff: float | None = None
    C_by_blowoff: float | None = None
    name: str = field(default="custom", compare=False)
    description: str = field(default="", compare=False)
    sources: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)
    user_set: tuple[str, ...] = field(default=(), compare=False, repr=False)
    #: the wheel-rail contact of the nonlinear car (the linear model does not read it)
    contact: ContactParameters = field(default_factory=ContactParameters, compare=False, repr=False)

    def __post_init__(self) -> None:
        derived = self.F_u is None
        if derived:
            object.__setattr__(self, "F_u", 0.0)  # placeholder, derived below from validated values
        floor_given = self.h_f is not None
        if not floor_given:
            object.__setattr__(self, "h_f", 0.0)
            object.__setattr__(self, "sources", dict(self.sources) | {"h_f": FLOOR_NOT_GIVEN_SOURCE})
        object.__setattr__(self, "_floor_height_given", floor_given)
        missing = {name: ELEMENT_NOT_GIVEN_SOURCES[name] for name in OPTIONAL_ELEMENTS if getattr(self, name) is None}
        if missing:
            object.__setattr__(self, "sources", dict(self.sources) | missing)
        for spec in PARAMETER_SPECS:
            if spec.name in missing:
                continue
            object.__setattr__(self, spec.name, _check_value(spec.name, getattr(self, spec.name)))
        for force, damping in BLOWOFF_PAIRS:
            if (getattr(self, force) is None) != (getattr(self, damping) is None):
                given, missing = (force, damping) if getattr(self, damping) is None else (damping, force)
                raise ParameterError(f"parameter {given!r} ({SPEC_BY_NAME[given].description}) needs {missing!r} "
                                     f"({SPEC_BY_NAME[missing].description}): a two-stage damper needs both",
                                     key=missing, value=None)
        self._check_geometry()
        if derived:
            object.__setattr__(self, "F_u", self.axle_load() * self.gamma / self.s)
            sources = dict(self.sources)
            sources["F_u"] = DERIVED_F_U_SOURCE
            object.__setattr__(self, "sources", sources)
        object.__setattr__(self, "_F_u_derived", derived)
        for spec in PARAMETER_SPECS:
            if derived and spec.name == "F_u":  # a derived F_u is as plausible as what it came from
                continue
            if getattr(self, spec.name) is not None:
                _warn_if_implausible(spec.name, getattr(self, spec.name))

    @property
    def yaw_damper_arm(self) -> float:
        """Half lateral spacing of the yaw dampers, m: ``d_6``, or ``d_5`` when not given."""
        return self.d_5 if self.d_6 is None else self.d_6

    @property
    def F_u_derived(self) -> bool:
        """True when ``F_u`` was not given and is ``W gamma / s`` of this vehicle."""
        return self._F_u_derived  # type: ignore[attr-defined]

    @property
    def floor_height_given(self) -> bool:
        """True when the file gives the floor height ``h_f``; otherwise the floor is taken at the CG."""
        return self._floor_height_given  # type: ignore[attr-defined]

    @property
    def modified(self) -> bool:
        """True when some values were set by :meth:`replace` after the vehicle was read."""
        return bool(self.user_set)

    def _check_geometry(self) -> None:
        if self.l >= self.L:
            raise ParameterError(
                f"impossible geometry: half wheelbase l = {self.l} m must be smaller than "
                f"half bogie spacing L = {self.L} m (the bogies would overlap)", key="l", value=self.l)
        if self.a >= self.L:
            raise ParameterError(
                f"impossible geometry: secondary half spacing a = {self.a} m must be smaller than "
                f"half bogie spacing L = {self.L} m", key="a", value=self.a)

    # ----------------------------------------------------------------- constructors
    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], *, name: str = "custom",
                     description: str = "", sources: Mapping[str, str] | None = None,
                     contact: ContactParameters | None = None) -> VehicleParameters:
        """Build from a mapping of parameter name to number, checking for unknown and missing keys.

        Parameters
        ----------
        values : mapping of str to float
            Parameter name to value, in the SI unit of :data:`PARAMETER_SPECS`; every parameter
            is required except those of :data:`OPTIONAL` (``F_u``, ``h_f``, the optional elements).
        name : str, optional
            The vehicle's name. Default ``"custom"``.
        description : str, optional
            A free-text description. Default ``""``.
        sources : mapping of str to str or None, optional
            Parameter name to where its value comes from. Default ``None``: none recorded.
        contact : ContactParameters or None, optional
            The wheel-rail contact of the nonlinear car. Default ``None``: its defaults.

        Returns
        -------
        VehicleParameters
            The validated vehicle.

        Raises
        ------
        railcar.errors.ParameterError
            A key that is not a parameter name (the closest one is suggested), a required
            parameter that is missing, or any invalid value or geometry (see the class).
        """
        _check_known(values)
        missing = [spec.name for spec in PARAMETER_SPECS if spec.name not in values and spec.name not in OPTIONAL]
        if missing:
            raise ParameterError(f"missing parameter {missing[0]!r} "
                                 f"({SPEC_BY_NAME[missing[0]].description}, "
                                 f"{SPEC_BY_NAME[missing[0]].unit})"
                                 + (f" and {len(missing) - 1} more" if len(missing) > 1 else ""),
                                 key=missing[0])
        return cls(**{k: values[k] for k in PARAMETER_NAMES if k in values}, name=name,
                   description=description, sources=dict(sources or {}), contact=contact or ContactParameters())

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> VehicleParameters:
        """Read a vehicle from a TOML file (see the module docstring for the format).

        Parameters
        ----------
        path : str or os.PathLike
            The TOML parameter file (UTF-8 text).

        Returns
        -------
        VehicleParameters
            The validated vehicle, named by the file's ``[vehicle]`` table or else by the file's
            stem.

        Raises
        ------
        railcar.errors.ParameterError
            ``path`` that is not a str or path (a bytes path, an empty name), a folder, a file that
            does not exist, cannot be read or is not UTF-8, or any problem of the text
            (:meth:`from_toml_string`).
        """
        path = Path(_source_path(path, "a parameter file is named by its path (a str or os.PathLike)"))
        if path.is_dir():
            raise ParameterError(f"cannot read parameter file {str(path)!r}: it is a folder, not a TOML file",
                                 value=str(path))
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ParameterError(f"parameter file not found: {str(path)!r}",
                                 key=None, value=str(path)) from None
        except UnicodeDecodeError as exc:
            raise ParameterError(f"parameter file {str(path)!r} is not UTF-8 text (byte 0x{exc.object[exc.start]:02x} "
                                 f"at position {exc.start}): save it as UTF-8", value=str(path)) from None
        except OSError as exc:
            raise ParameterError(f"cannot read parameter file {str(path)!r}: {exc.strerror}",
                                 value=str(path)) from None
        return cls.from_toml_string(text, origin=str(path))

    @classmethod
    def from_toml_string(cls, text: str, *, origin: str = "<string>") -> VehicleParameters:
        """Parse a vehicle from TOML text (see the module docstring for the format).

        Parameters
        ----------
        text : str
            The TOML document: a ``[vehicle]`` table, a ``[parameters]`` table and an optional
            ``[contact]`` table.
        origin : str, optional
            Names the source in error messages, and is the vehicle's name (its stem) when the
            ``[vehicle]`` table gives none. Default ``"<string>"``.

        Returns
        -------
        VehicleParameters
            The validated vehicle.

        Raises
        ------
        railcar.errors.ParameterError
            Text that is not valid TOML, an unknown table or ``[vehicle]`` key, a missing
            ``[parameters]`` table, an entry whose stated unit is not the SI unit, an invalid
            ``[contact]`` table, or any problem of :meth:`from_mapping`.
        """
        try:
            document = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"{origin} is not valid TOML: {exc}", value=origin) from None
        for section in document:
            if section not in ("vehicle", "parameters", "contact"):
                raise ParameterError(
                    f"{origin}: unknown table [{section}] (expected [vehicle], [parameters] and an optional "
                    "[contact])", key=section)
        if "parameters" not in document or not isinstance(document["parameters"], dict):
            raise ParameterError(f"{origin}: missing table [parameters]", key="parameters")
        header = document.get("vehicle", {})
        if not isinstance(header, dict):
            raise ParameterError(f"{origin}: [vehicle] must be a table", key="vehicle")
        for key in header:
            if key not in ("name", "description"):
                raise ParameterError(f"{origin}: unknown key {key!r} in [vehicle] "
                                     "(expected 'name' and 'description')", key=key)
        values: dict[str, Any] = {}
        sources: dict[str, str] = {}
        for key, entry in document["parameters"].items():
            spec = SPEC_BY_NAME.get(key)
            values[key], source = entry_value(origin, "parameter", key, entry, spec.unit if spec else None)
            if source is not None:
                sources[key] = source
        contact = contact_from_table(document["contact"], origin) if "contact" in document else ContactParameters()
        return cls.from_mapping(values, name=str(header.get("name", Path(origin).stem)),
                                description=str(header.get("description", "")), sources=sources, contact=contact)

    @classmethod
    def bundled(cls, name: str) -> VehicleParameters:
        """One of the vehicles shipped with railcar (see :func:`bundled_vehicle_names`).

        Parameters
        ----------
        name : str
            The bundled vehicle's name, such as ``"manchester_c0"``.

        Returns
        -------
        VehicleParameters
            The validated vehicle read from its bundled TOML file.

        Raises
        ------
        railcar.errors.ParameterError
            ``name`` is not a bundled vehicle (the message lists those available).
        """
        names = bundled_vehicle_names()
        if name not in names:
            raise ParameterError(f"unknown bundled vehicle {name!r} (available: {', '.join(names)})",
                                 key="vehicle", value=name)
        text = resources.files("railcar.vehicle.data").joinpath(f"{name}.toml").read_text(encoding="utf-8")
        return cls.from_toml_string(text, origin=f"bundled vehicle {name!r}")

    @classmethod
    def default(cls) -> VehicleParameters:
        """The default vehicle: a Manchester-benchmark-based passenger car (see its TOML file).

        Returns
        -------
        VehicleParameters
            The bundled vehicle named by :data:`DEFAULT_VEHICLE`.
        """
        return cls.bundled(DEFAULT_VEHICLE)

    # ----------------------------------------------------------------- derived vehicles
    def replace(self, **changes: float) -> VehicleParameters:
        """A copy with some values changed, validated like a new vehicle.

        The copy says it is modified: its name gains ``-modified``, :attr:`user_set` lists every
        value set this way, and their sources say so (with the value they replace). A derived
        ``F_u`` (``W gamma / s``) is derived again from the new values unless ``F_u`` is given.

        Parameters
        ----------
        **changes : float
            Parameter name to its new value, in the SI unit of :data:`PARAMETER_SPECS`.

        Returns
        -------
        VehicleParameters
            The modified copy; this vehicle is unchanged.

        Raises
        ------
        railcar.errors.ParameterError
            A key that is not a parameter name, or a new value or geometry that is invalid (see
            the class).
        """
        _check_known(changes)
        sources = dict(self.sources)
        for key in changes:
            old = getattr(self, key)
            was = "not given" if old is None else f"{old:g} {SPEC_BY_NAME[key].unit}"
            sources[key] = f"set by the user (was {was} in {self.name}" + (
                f": {self.sources[key]})" if key in self.sources else ")")
        if self.F_u_derived and "F_u" not in changes:
            changes = {**changes, "F_u": None}
            sources.pop("F_u", None)
        if not self.floor_height_given and "h_f" not in changes:
            changes = {**changes, "h_f": None}
            sources.pop("h_f", None)
        user_set = tuple(dict.fromkeys(self.user_set + tuple(k for k in changes if changes[k] is not None)))
        name = self.name if self.name.endswith(MODIFIED_SUFFIX) else self.name + MODIFIED_SUFFIX
        return dataclasses.replace(self, **changes, name=name, sources=sources, user_set=user_set)

    def as_dict(self) -> dict[str, float | None]:
        """Parameter name to SI value, in the order of :data:`PARAMETER_SPECS`.

        Returns
        -------
        dict of str to float or None
            Each parameter's value in its SI unit; ``None`` for an optional element that is not
            given (:data:`OPTIONAL_ELEMENTS`).
        """
        return {name: getattr(self, name) for name in PARAMETER_NAMES}

    def axle_load(self) -> float:
        """Static vertical load on one wheelset, ``W = (M_c / 4 + M_b / 2 + M_a) g``.

        Returns
        -------
        float
            The axle load ``W``, N.
        """
        return (self.M_c / 4.0 + self.M_b / 2.0 + self.M_a) * self.g

    # ----------------------------------------------------------------- output
    def to_toml_string(self) -> str:
        """The vehicle as TOML text, each value with its unit and (when known) its source.

        A derived ``F_u``, a floor height and optional elements that are not given are written as
        comments, so that :meth:`from_toml_string` derives or leaves them out again; the
        ``[contact]`` table is written only when it differs from the defaults.

        Returns
        -------
        str
            The TOML document, ending with a newline.
        """
        lines = ["[vehicle]", f"name = {_toml_string(self.name)}",
                 f"description = {_toml_string(self.description)}", "", "[parameters]"]
        for spec in PARAMETER_SPECS:
            lines.append(f"# {spec.description}")
            if spec.name == "F_u" and self.F_u_derived:
                lines.append(f"# F_u is not given: {DERIVED_F_U_SOURCE} = {self.F_u!r} N/m")
                continue
            if spec.name == "h_f" and not self.floor_height_given:
                lines.append(f"# h_f is not given: {FLOOR_NOT_GIVEN_SOURCE}")
                continue
            if getattr(self, spec.name) is None:
                lines.append(f"# {spec.name} is not given")
                continue
            entry = f"value = {getattr(self, spec.name)!r}, unit = {_toml_string(spec.unit)}"
            if spec.name in self.sources:
                entry += f", source = {_toml_string(self.sources[spec.name])}"
            lines.append(f"{spec.name} = {{ {entry} }}")
        if self.contact != ContactParameters():  # left out, the defaults are read back
            lines += ["", *self.contact.to_toml_lines()]
        return "\n".join(lines) + "\n"

    def to_toml(self, path: str | os.PathLike[str]) -> None:
        """Write the vehicle to a TOML file, completely or not at all (``-``: standard output).

        Parameters
        ----------
        path : str or os.PathLike
            The file to write (:meth:`to_toml_string`'s text), or ``"-"`` for standard output.

        Raises
        ------
        railcar.errors.ExportError
            ``path`` is a folder, its folder does not exist, or it cannot be written.
        """
        write_text(Path(path), self.to_toml_string())


#: Parameters a file or mapping may leave out: F_u is then W gamma / s, h_f zero, the optional elements absent.
OPTIONAL = frozenset({"F_u", "h_f", *OPTIONAL_ELEMENTS})
#: The source recorded for a floor height that is not given.
FLOOR_NOT_GIVEN_SOURCE = "not given: the floor points are taken at the car body CG height"
#: The source recorded for a derived F_u.
DERIVED_F_U_SOURCE = ("derived: W gamma / s with the axle load W = (M_c/4 + M_b/2 + M_a) g (Wickens, Fundamentals "
                      "of rail vehicle dynamics, 2003)")
#: Appended to the name of a vehicle changed by :meth:`VehicleParameters.replace`.
MODIFIED_SUFFIX = "-modified"


def _toml_string(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


DEFAULT_VEHICLE = "manchester_c0"


def bundled_vehicle_names() -> list[str]:
    """Names of the vehicles shipped with railcar, for :meth:`VehicleParameters.bundled`.

    Returns
    -------
    list of str
        The bundled vehicles' names, sorted.
    """
    folder = resources.files("railcar.vehicle.data")
    return sorted(item.name[:-5] for item in folder.iterdir() if item.name.endswith(".toml"))


def _source_path(source: object, what: str) -> str:
    """``source`` as a path string, or :class:`~railcar.errors.ParameterError` saying ``what`` it must be
    (bytes paths and empty names are refused: they name no file)."""
    if not isinstance(source, str | os.PathLike) or isinstance(os.fspath(source), bytes):
        raise ParameterError(f"{what}, got {shown(source)}", value=source)
    text = os.fspath(source)
    if not text.strip():
        raise ParameterError(f"{what}, got the empty name {text!r}", value=text)
    return text


def load_vehicle(source: str | os.PathLike[str] | None = None) -> VehicleParameters:
    """The default vehicle (``None``), a bundled one by name, or a TOML file by path.

    A name of :func:`bundled_vehicle_names` is read as the bundled vehicle unless a file of that
    name exists.

    Parameters
    ----------
    source : str or os.PathLike or None, optional
        A bundled vehicle's name or the path of a TOML parameter file. Default ``None``: the
        default vehicle (:meth:`VehicleParameters.default`).

    Returns
    -------
    VehicleParameters
        The validated vehicle.

    Raises
    ------
    railcar.errors.ParameterError
        ``source`` that is neither a str nor a path (a bytes path, an empty name), or any
        problem of :meth:`VehicleParameters.from_toml` reading the file.
    """
    if source is None:
        return VehicleParameters.default()
    text = _source_path(source, f"a vehicle is the name of a bundled one ({', '.join(bundled_vehicle_names())}) or "
                                "the path of a TOML parameter file")
    if text in bundled_vehicle_names() and not Path(text).exists():
        return VehicleParameters.bundled(text)
    return VehicleParameters.from_toml(source)
