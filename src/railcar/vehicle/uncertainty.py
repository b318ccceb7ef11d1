"""Uncertain vehicles: a parameter-by-parameter model of the real spread, and seeded samples of it.

An uncertainty model is a TOML file::

    [uncertainty]
    name = "default"
    description = "..."

    [parameters]
    M_c = { relative = [-0.2, 0.2], source = "passenger load" }   # nominal * (1 + u), u in the range
    gamma = { interval = [0.05, 0.4], source = "new to worn wheels" }   # the value itself
    K_y = { relative = [-0.15, 0.15], distribution = "normal" }   # normal, the range is +-3 sigma
    f_22 = { same_as = "f_11" }                                   # the same relative change as f_11

A parameter that is not listed keeps its nominal value. ``uniform`` (the default) draws uniformly
over the range; ``normal`` draws a normal of mean the range's centre and standard deviation a sixth
of its width, truncated to the range. A ``same_as`` parameter moves by the same factor as the one it
names (car body inertias with its mass, both creep coefficients with the adhesion). ``F_u`` is
derived again from each sample unless the model sets it.

Samples are seeded: Monte Carlo (numpy's ``default_rng``) or a Latin hypercube (scipy
``qmc.LatinHypercube``), drawn as points of the unit cube of the independent parameters and mapped
through each one's distribution, so the same seed gives the same vehicles everywhere.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UncertaintyError
from ..units import as_array, as_integer, shown
from .parameters import SPEC_BY_NAME, VehicleParameters

__all__ = [
    "DEFAULT_UNCERTAINTY",
    "SAMPLING_METHODS",
    "ParameterUncertainty",
    "SampleSet",
    "UncertaintyModel",
    "load_uncertainty",
]

SAMPLING_METHODS = ("latin-hypercube", "monte-carlo")
DISTRIBUTIONS = ("uniform", "normal")
#: The bundled model (``railcar/vehicle/data/uncertainty/default.toml``).
DEFAULT_UNCERTAINTY = "default"
#: Corners of a worst-case search: all of them up to this many, a seeded selection beyond.
MAX_CORNERS = 1024


@dataclass(frozen=True)
class ParameterUncertainty:
    """How one parameter varies: ``relative`` (a factor ``1 + u``) or ``interval`` (the value), over
    ``[low, high]``, ``uniform`` or ``normal``; or ``same_as`` another parameter's factor.

    Parameters
    ----------
    name : str
        The vehicle parameter (a field of :class:`~railcar.vehicle.VehicleParameters`).
    kind : str, optional
        ``"relative"`` (the value is ``nominal * (1 + u)``, ``u`` dimensionless) or ``"absolute"``
        (a file's ``interval``: ``u`` is the value itself, in the parameter's SI unit).
        Default ``"relative"``.
    low : float, optional
        Lower end of the range of ``u`` (dimensionless for ``relative``, else the parameter's SI
        unit). Default 0.
    high : float, optional
        Upper end of the range of ``u``, same unit as ``low``. Default 0.
    distribution : str, optional
        ``"uniform"`` over the range, or ``"normal"`` of mean its centre and standard deviation a
        sixth of its width, truncated to it. Default ``"uniform"``.
    same_as : str or None, optional
        Another parameter of the model whose relative factor this one follows; ``None`` (the
        default): a range of its own.
    source : str, optional
        Where the range comes from. Default ``""``.
    """

    name: str
    kind: str = "relative"
    low: float = 0.0
    high: float = 0.0
    distribution: str = "uniform"
    same_as: str | None = None
    source: str = ""

    def value(self, nominal: float, unit: float) -> float:
        """The parameter's value at the point ``unit`` of [0, 1] (its quantile).

        Parameters
        ----------
        nominal : float
            The nominal value, in the parameter's SI unit (ignored by an ``absolute`` range).
        unit : float
            The quantile in [0, 1], dimensionless.

        Returns
        -------
        float
            The value, in the parameter's SI unit.
        """
        if self.distribution == "normal":
            from scipy.stats import truncnorm

            quantile = float(truncnorm.ppf(unit, -3.0, 3.0))
            u = 0.5 * (self.low + self.high) + quantile * (self.high - self.low) / 6.0
        else:
            u = self.low + unit * (self.high - self.low)
        return nominal * (1.0 + u) if self.kind == "relative" else u


def _entry(name: str, entry: Any, origin: str) -> ParameterUncertainty:
    if name not in SPEC_BY_NAME:
        raise UncertaintyError(f"{origin}: {name!r} is not a vehicle parameter")
    if not isinstance(entry, dict):
        raise UncertaintyError(f"{origin}: {name} must be a table such as {{ relative = [-0.1, 0.1] }}")
    known = {"relative", "interval", "distribution", "same_as", "source"}
    unknown = sorted(set(entry) - known)
    if unknown:
        raise UncertaintyError(f"{origin}: {name} has unknown field {unknown[0]!r} "
                               f"(expected {', '.join(sorted(known))})")
    source = str(entry.get("source", ""))
    if "same_as" in entry:
        if set(entry) - {"same_as", "source"}:
            raise UncertaintyError(f"{origin}: {name} with same_as takes no range or distribution of its own")
        return ParameterUncertainty(name, same_as=str(entry["same_as"]), source=source)
    kinds = [k for k in ("relative", "interval") if k in entry]
    if len(kinds) != 1:
        raise UncertaintyError(f"{origin}: {name} needs exactly one of 'relative' or 'interval'")
    kind = kinds[0]
    bounds = entry[kind]
    if not (isinstance(bounds, list) and len(bounds) == 2 and all(isinstance(b, int | float) for b in bounds)):
        raise UncertaintyError(f"{origin}: {name}.{kind} must be two numbers [low, high], got {bounds!r}")
    low, high = (float(b) for b in bounds)
    if not (np.isfinite(low) and np.isfinite(high)) or low > high:
        raise UncertaintyError(f"{origin}: {name}.{kind} must be finite with low <= high, got [{low:g}, {high:g}]")
    if kind == "relative" and low <= -1.0:
        raise UncertaintyError(f"{origin}: {name}.relative low {low:g} would make the value zero or negative")
    distribution = str(entry.get("distribution", "uniform"))
    if distribution not in DISTRIBUTIONS:
        raise UncertaintyError(f"{origin}: {name}.distribution must be one of {', '.join(DISTRIBUTIONS)}, "
                               f"got {distribution!r}")
    return ParameterUncertainty(name, "relative" if kind == "relative" else "absolute", low, high, distribution,
                                None, source)


@dataclass(frozen=True)
class SampleSet:
    """Seeded vehicles: ``values[i]`` are sample i's values of ``names`` (SI), ``unit`` its point of
    the unit cube of the independent parameters.

    Made by :meth:`UncertaintyModel.sample`; ``len()`` is the number of samples.

    Parameters
    ----------
    names : tuple of str
        The parameters sampled, in the order of :attr:`UncertaintyModel.names`.
    values : numpy.ndarray of shape (samples, len(names))
        Each sample's value of each parameter, in its SI unit
        (:data:`~railcar.vehicle.parameters.PARAMETER_SPECS`).
    unit : numpy.ndarray of shape (samples, independent)
        Each sample's point of the unit cube of :attr:`UncertaintyModel.independent`, dimensionless.
    method : str
        The sampling method, one of :data:`SAMPLING_METHODS`.
    seed : int
        The seed the samples were drawn with.
    """

    names: tuple[str, ...]
    values: np.ndarray = field(repr=False)
    unit: np.ndarray = field(repr=False)
    method: str
    seed: int

    def __len__(self) -> int:
        return self.values.shape[0]

    def changes(self, index: int) -> dict[str, float]:
        """Sample ``index``'s values by parameter name, as :meth:`VehicleParameters.replace` takes them.

        Parameters
        ----------
        index : int
            The sample, from 0 to ``len(self) - 1``.

        Returns
        -------
        dict of str to float
            Parameter name to its sampled value, in its SI unit.
        """
        return {name: float(v) for name, v in zip(self.names, self.values[index], strict=True)}

    def vehicle(self, nominal: VehicleParameters, index: int) -> VehicleParameters:
        """Sample ``index`` as a vehicle (``nominal`` with the sampled values; named ``-modified``).

        Parameters
        ----------
        nominal : VehicleParameters
            The vehicle the samples were drawn around.
        index : int
            The sample, from 0 to ``len(self) - 1``.

        Returns
        -------
        VehicleParameters
            ``nominal.replace(**self.changes(index))`` (:meth:`VehicleParameters.replace`).

        Raises
        ------
        railcar.errors.ParameterError
            A sampled value that is not admissible for its parameter, or an impossible geometry.
        """
        return nominal.replace(**self.changes(index))


@dataclass(frozen=True)
class UncertaintyModel:
    """Per-parameter uncertainty (see the module docstring).

    Parameters
    ----------
    name : str
        The model's name.
    parameters : tuple of ParameterUncertainty
        How each varying parameter varies (:class:`ParameterUncertainty`), each parameter at most
        once; a parameter not listed keeps its nominal value.
    description : str, optional
        A free-text description. Default ``""``.

    Raises
    ------
    railcar.errors.UncertaintyError
        A parameter listed twice, or a ``same_as`` that names no parameter of the model with a
        relative range of its own.
    """

    name: str
    parameters: tuple[ParameterUncertainty, ...]
    description: str = ""

    def __post_init__(self) -> None:
        names = [p.name for p in self.parameters]
        if len(set(names)) != len(names):
            raise UncertaintyError(f"uncertainty model {self.name!r} lists a parameter twice")
        by_name = {p.name: p for p in self.parameters}
        for p in self.parameters:
            if p.same_as is not None:
                target = by_name.get(p.same_as)
                if target is None or target.same_as is not None:
                    raise UncertaintyError(f"{p.name} is same_as {p.same_as!r}, which must be a parameter of the "
                                           "model with a range of its own")
                if target.kind != "relative":
                    raise UncertaintyError(f"{p.name} is same_as {p.same_as!r}, whose range must be relative")

    @property
    def independent(self) -> tuple[ParameterUncertainty, ...]:
        """The parameters with a range of their own: the dimensions of the sample space."""
        return tuple(p for p in self.parameters if p.same_as is None)

    @property
    def names(self) -> tuple[str, ...]:
        """Every parameter of the model, in its order (the columns of :attr:`SampleSet.values`)."""
        return tuple(p.name for p in self.parameters)

    # ----------------------------------------------------------------- reading
    @classmethod
    def from_toml_string(cls, text: str, origin: str = "<string>") -> UncertaintyModel:
        """Parse a model from TOML text (see the module docstring for the format).

        Parameters
        ----------
        text : str
            The TOML document: an optional ``[uncertainty]`` table and a ``[parameters]`` table.
        origin : str, optional
            Names the source in error messages, and is the model's name (its stem) when the
            ``[uncertainty]`` table gives none. Default ``"<string>"``.

        Returns
        -------
        UncertaintyModel
            The validated model.

        Raises
        ------
        railcar.errors.UncertaintyError
            Text that is not valid TOML, an unknown table, no or an empty ``[parameters]`` table,
            an entry that names no vehicle parameter, has an unknown field, not exactly one of
            ``relative`` and ``interval``, a range that is not two finite numbers with
            ``low <= high``, a relative ``low`` of -1 or less, an unknown distribution, or a
            ``same_as`` with a range of its own; or any problem of the class's checks.
        """
        try:
            document = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise UncertaintyError(f"{origin} is not valid TOML: {error}") from None
        unknown = sorted(set(document) - {"uncertainty", "parameters"})
        if unknown:
            raise UncertaintyError(f"{origin}: unknown table [{unknown[0]}] (expected [uncertainty] and [parameters])")
        header = document.get("uncertainty", {})
        entries = document.get("parameters")
        if not isinstance(entries, dict) or not entries:
            raise UncertaintyError(f"{origin}: no [parameters] table, or an empty one")
        parameters = tuple(_entry(name, entry, origin) for name, entry in entries.items())
        return cls(str(header.get("name", Path(origin).stem)), parameters, str(header.get("description", "")))

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> UncertaintyModel:
        """Read a model from a TOML file (see the module docstring for the format).

        Parameters
        ----------
        path : str or os.PathLike
            The TOML uncertainty file (UTF-8 text).

        Returns
        -------
        UncertaintyModel
            The validated model.

        Raises
        ------
        railcar.errors.UncertaintyError
            A file that does not exist, cannot be read or is not UTF-8, or any problem of
            :meth:`from_toml_string`.
        """
        try:
            text = Path(path).read_text(encoding="utf-8")
        except FileNotFoundError:
            raise UncertaintyError(f"uncertainty file not found: {os.fspath(path)!r}") from None
        except (OSError, UnicodeDecodeError) as error:
            raise UncertaintyError(f"cannot read uncertainty file {os.fspath(path)!r}: {error}") from None
        return cls.from_toml_string(text, origin=os.fspath(path))

    @classmethod
    def bundled(cls, name: str = DEFAULT_UNCERTAINTY) -> UncertaintyModel:
        """One of the uncertainty models shipped with railcar.

        Parameters
        ----------
        name : str, optional
            The bundled model's name. Default :data:`DEFAULT_UNCERTAINTY`.

        Returns
        -------
        UncertaintyModel
            The model read from ``railcar/vehicle/data/uncertainty/<name>.toml``.

        Raises
        ------
        railcar.errors.UncertaintyError
            ``name`` is not a bundled model.
        """
        folder = resources.files("railcar.vehicle.data").joinpath("uncertainty")
        item = folder.joinpath(f"{name}.toml")
        if not item.is_file():
            raise UncertaintyError(f"unknown bundled uncertainty model {name!r}")
        return cls.from_toml_string(item.read_text(encoding="utf-8"), origin=f"bundled uncertainty {name!r}")

    def to_dict(self) -> dict[str, Any]:
        """The model as JSON-ready data, in the layout of its TOML file but for the kind's key.

        Returns
        -------
        dict
            ``name``, ``description`` and ``parameters`` (name to its ``same_as``, or to its range
            under its kind, ``relative`` or ``absolute`` (a file's ``interval``), and
            ``distribution``; with ``source`` when it has one).
        """
        return {"name": self.name, "description": self.description, "parameters": {
            p.name: ({"same_as": p.same_as} if p.same_as else
                     {p.kind: [p.low, p.high], "distribution": p.distribution}) | ({"source": p.source} if p.source
                                                                                     else {})
            for p in self.parameters}}

    # ----------------------------------------------------------------- points
    def check_against(self, nominal: VehicleParameters) -> None:
        """Raise :class:`~railcar.errors.UncertaintyError` for a relative range on a parameter that
        ``nominal`` does not have (zero, or an optional element not given): scaling it changes nothing,
        and a sweep would claim a spread it never drew.

        Parameters
        ----------
        nominal : VehicleParameters
            The vehicle the model is to be sampled around.

        Raises
        ------
        railcar.errors.UncertaintyError
            A parameter with a relative range whose nominal value is zero or not given.
        """
        for p in self.independent:
            if p.kind == "relative" and not getattr(nominal, p.name):
                value = getattr(nominal, p.name)
                shown = "not given" if value is None else f"{value:g} {SPEC_BY_NAME[p.name].unit}"
                raise UncertaintyError(
                    f"uncertainty model {self.name!r} gives {p.name} ({SPEC_BY_NAME[p.name].description}) a relative "
                    f"range, but its nominal value in {nominal.name} is {shown}: a relative change of it changes "
                    "nothing (give an interval, or leave it out of the model)")

    def values_at(self, nominal: VehicleParameters, unit: np.ndarray) -> np.ndarray:
        """Every parameter's value (in the order of :attr:`names`) at a point of the unit cube of
        :attr:`independent`.

        A ``same_as`` parameter is its nominal value times the factor of the parameter it names.

        Parameters
        ----------
        nominal : VehicleParameters
            The vehicle whose values the relative ranges scale.
        unit : numpy.ndarray of shape (independent,)
            The point of the unit cube, one quantile in [0, 1] per parameter of
            :attr:`independent`, dimensionless.

        Returns
        -------
        numpy.ndarray of shape (len(names),)
            Each parameter's value, in its SI unit.

        Raises
        ------
        railcar.errors.UncertaintyError
            ``unit`` that is not a 1-d array of :attr:`independent`'s length of numbers in [0, 1]
            (NaN excluded), or a ``same_as`` parameter whose reference has a nominal value of zero
            (no factor).
        """
        unit = as_array("the point of the unit cube", unit, UncertaintyError, ndim=1)
        if unit.size != len(self.independent) or (unit.size and not (unit.min() >= 0.0 and unit.max() <= 1.0)):
            raise UncertaintyError(f"the point of the unit cube must hold {len(self.independent)} numbers in "
                                   f"[0, 1], one a parameter of {[p.name for p in self.independent]}, got "
                                   f"{shown(unit)}")
        independent = {p.name: p.value(getattr(nominal, p.name), float(u))
                       for p, u in zip(self.independent, unit, strict=True)}
        values = []
        for p in self.parameters:
            if p.same_as is None:
                values.append(independent[p.name])
                continue
            base = getattr(nominal, p.same_as)
            if base == 0:
                raise UncertaintyError(f"{p.name} is same_as {p.same_as}, whose nominal value is zero: no factor")
            values.append(getattr(nominal, p.name) * independent[p.same_as] / base)
        return np.array(values)

    def sample(self, nominal: VehicleParameters, count: int, seed: int = 0,
               method: str = "latin-hypercube") -> SampleSet:
        """``count`` seeded vehicles (``method``: ``latin-hypercube`` or ``monte-carlo``).

        The points of the unit cube are drawn with the seed and mapped through
        :meth:`values_at`; the same seed gives the same vehicles everywhere.

        Parameters
        ----------
        nominal : VehicleParameters
            The vehicle to sample around (checked with :meth:`check_against`).
        count : int
            The number of samples, at least 1.
        seed : int, optional
            The seed, at least 0. Default 0.
        method : str, optional
            ``"latin-hypercube"`` (scipy ``qmc.LatinHypercube``) or ``"monte-carlo"`` (numpy's
            ``default_rng``). Default ``"latin-hypercube"``.

        Returns
        -------
        SampleSet
            The ``count`` samples: their values, points of the unit cube, method and seed.

        Raises
        ------
        railcar.errors.UncertaintyError
            ``count`` or ``seed`` that is not an integer of at least 1 or 0, an unknown
            ``method``, or any problem of :meth:`check_against` and :meth:`values_at`.
        """
        count = as_integer("samples", count, minimum=1, error=UncertaintyError)
        seed = as_integer("seed", seed, minimum=0, error=UncertaintyError)
        self.check_against(nominal)
        if method not in SAMPLING_METHODS:
            raise UncertaintyError(f"sampling method must be one of {', '.join(SAMPLING_METHODS)}, got {method!r}")
        dimension = len(self.independent)
        if method == "latin-hypercube":
            from scipy.stats import qmc

            try:
                sampler = qmc.LatinHypercube(d=dimension, rng=np.random.default_rng(seed))
            except TypeError:  # scipy before 1.15 names it seed
                sampler = qmc.LatinHypercube(d=dimension, seed=np.random.default_rng(seed))
            unit = sampler.random(count)
        else:
            unit = np.random.default_rng(seed).random((count, dimension))
        values = np.array([self.values_at(nominal, u) for u in unit])
        return SampleSet(self.names, values, unit, method, seed)

    def corners(self, seed: int = 0, limit: int = MAX_CORNERS) -> np.ndarray:
        """Corners of the unit cube: all ``2^d`` up to ``limit``, else ``limit`` seeded distinct ones.

        ``d`` is the number of :attr:`independent` parameters.

        Parameters
        ----------
        seed : int, optional
            The seed of the selection when there are more than ``limit`` corners, 0 or more.
            Default 0.
        limit : int, optional
            The most corners returned, at least 1 (the robustness study's worst-case search starts
            from them). Default :data:`MAX_CORNERS`.

        Returns
        -------
        numpy.ndarray of shape (corners, d)
            One corner per row, each coordinate 0.0 or 1.0 (dimensionless); all of them in
            lexicographic order, or the seeded selection sorted.

        Raises
        ------
        railcar.errors.UncertaintyError
            ``seed`` that is not an integer 0 or more, or ``limit`` that is not an integer 1 or more.
        """
        seed = as_integer("corner selection seed", seed, minimum=0, error=UncertaintyError)
        limit = as_integer("corner limit", limit, minimum=1, error=UncertaintyError)
        dimension = len(self.independent)
        if 2**dimension <= limit:
            return np.array(list(product((0.0, 1.0), repeat=dimension)))
        rng = np.random.default_rng(seed)
        chosen: set[tuple[float, ...]] = set()
        while len(chosen) < limit:
            chosen.add(tuple(float(b) for b in rng.integers(0, 2, dimension)))
        return np.array(sorted(chosen))


def load_uncertainty(source: str | os.PathLike[str] | None = None) -> UncertaintyModel:
    """The bundled default model (``None``), a bundled one by name, or a TOML file by path.

    Parameters
    ----------
    source : str or os.PathLike or None, optional
        The path of an existing TOML uncertainty file, or else a bundled model's name. Default
        ``None``: the bundled :data:`DEFAULT_UNCERTAINTY`.

    Returns
    -------
    UncertaintyModel
        The validated model.

    Raises
    ------
    railcar.errors.UncertaintyError
        ``source`` that is not a string, an ``os.PathLike`` or ``None``, is neither an existing file
        nor a bundled model's name, or any problem of :meth:`UncertaintyModel.from_toml` reading
        the file.
    """
    if source is None:
        return UncertaintyModel.bundled()
    if not isinstance(source, str | os.PathLike):
        raise UncertaintyError(f"the uncertainty model must be a bundled model's name or a TOML file's path, got "
                               f"{shown(source)}")
    if Path(source).is_file():
        return UncertaintyModel.from_toml(source)
    return UncertaintyModel.bundled(str(source))
