"""The one registry of design methods, and the vocabulary every command and study speaks.

Each :class:`ControllerEntry` says what a design method is: its name and aliases, its designer
(built with the hardware it is designed for where it models it), the sensor layouts it is offered
on (the first its default), whether it is designed on the plant with the actuators, and whether it
is quick enough to be designed again at every speed (scheduled). A *case* is a method on one
layout, written ``METHOD@LAYOUT`` (``lqg@bogie``); ``passive`` has no sensors and one case. A list
of methods crossed with a list of layouts gives the cases of a study (:func:`resolve_cases`):
``--controllers lqg,skyhook --sensors wheelset,bogie`` is four cases.

The paper's names for its two designs, ``colocated`` (wheelset sensors) and ``non-colocated``
(bogie sensors), are aliases of ``sliding-manifold@wheelset`` and ``sliding-manifold@bogie``.

A new controller is one module (its designer) and one entry in :data:`CONTROLLERS`; the
conformance suite (``tests/controllers/test_registry_conformance.py``) runs over every entry.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from ..dynamics.sensors import NAMED_LAYOUTS
from ..errors import ControllerSelectionError, DesignError
from ..units import shown
from .base import Designer
from .hinf import HinfDesigner
from .lqg import LQGDesigner
from .passive import PassiveDesigner
from .skyhook import SkyhookDesigner
from .sliding_manifold import ConstrainedSlidingDesigner, SlidingManifoldDesigner

__all__ = [
    "ALL",
    "CASE_ALIASES",
    "CONTROLLERS",
    "DEFAULT_CONTROLLER",
    "ControllerCase",
    "ControllerEntry",
    "case_labels",
    "controller_case",
    "controller_entry",
    "controller_names_text",
    "resolve_cases",
]

#: Designer fields that are the hardware, not a setting: filled from the hardware a design is for.
HARDWARE_FIELDS = ("actuator", "implementation")
#: The word that selects every registered method.
ALL = "all"
#: Written between a method and its sensor layout in a case label.
CASE_SEPARATOR = "@"


@dataclass(frozen=True)
class ControllerEntry:
    """One design method (module docstring).

    Parameters
    ----------
    name : str
        The method's name, as commands and files write it (``"lqg"``); must be the designer class's
        ``name``.
    designer_class : type
        The designer (a :class:`~railcar.controllers.Designer`), usually a dataclass whose fields are
        its settings and, where it models them, the hardware fields ``actuator`` and ``implementation``.
    summary : str
        One line on the method, for help texts and reports.
    layouts : tuple of str
        The named sensor layouts (:data:`railcar.dynamics.NAMED_LAYOUTS`) it is offered on, the
        default first; at least one.
    with_actuators : bool
        Whether it is designed on the plant with the hardware's actuators (it models them); otherwise
        on the ideal plant.
    schedulable : bool
        Whether it is quick enough to be designed again at every speed of a search.
    aliases : tuple of str, optional
        Other names accepted for it (``("h-infinity",)``); default none.
    custom_signals : bool, optional
        Whether it is also designed on a custom list of measured signals (``railcar design
        --signals``); default ``True``.
    measures : bool, optional
        Whether it measures anything (the passive car does not: one case, no layout in its label);
        default ``True``.

    Raises
    ------
    DesignError
        When the designer class's ``name`` is not ``name``, or ``layouts`` is empty or names a layout
        that is not a named one.
    """

    name: str
    designer_class: type
    summary: str
    #: named sensor layouts (:data:`railcar.dynamics.NAMED_LAYOUTS`) it is offered on, default first
    layouts: tuple[str, ...]
    #: designed on the plant with the hardware's actuators (it models them); else on the ideal plant
    with_actuators: bool
    #: quick enough to be designed again at every speed of a search
    schedulable: bool
    aliases: tuple[str, ...] = ()
    #: also designed on a custom list of measured signals (``railcar design --signals``)
    custom_signals: bool = True
    #: whether it measures anything (the passive car does not: one case, no layout in its label)
    measures: bool = True

    def __post_init__(self) -> None:
        if getattr(self.designer_class, "name", None) != self.name:
            raise DesignError(f"registry entry {self.name!r}: its designer {self.designer_class.__name__} is named "
                              f"{getattr(self.designer_class, 'name', None)!r}")
        unknown = [layout for layout in self.layouts if layout not in NAMED_LAYOUTS]
        if not self.layouts or unknown:
            raise DesignError(f"registry entry {self.name!r}: layouts {list(self.layouts)} must be named layouts "
                              f"({', '.join(NAMED_LAYOUTS)})")

    @property
    def default_layout(self) -> str:
        """The layout it is designed on when none is named: the first of ``layouts``."""
        return self.layouts[0]

    def supports(self, layout: str) -> bool:
        """Whether the method is offered on the sensor layout ``layout``.

        Parameters
        ----------
        layout : str
            A named sensor layout (``"wheelset"``).

        Returns
        -------
        bool
            ``True`` when ``layout`` is one of ``layouts``.
        """
        return layout in self.layouts

    def settings(self) -> tuple[str, ...]:
        """The designer's settings (its dataclass fields other than the hardware).

        Returns
        -------
        tuple of str
            The names of the designer class's dataclass fields, in order, without ``actuator`` and
            ``implementation``; empty when the designer is not a dataclass.
        """
        if not dataclasses.is_dataclass(self.designer_class):
            return ()
        return tuple(f.name for f in dataclasses.fields(self.designer_class) if f.name not in HARDWARE_FIELDS)

    def designer(self, hardware: Any = None, **settings: Any) -> Designer:
        """The designer with ``settings`` and, where it models the hardware, that of ``hardware``.

        Only settings the designer has are accepted: any other is a
        :class:`~railcar.errors.DesignError` naming it.

        Parameters
        ----------
        hardware : object, optional
            Anything with the attributes ``actuator`` and ``implementation``, such as
            :class:`railcar.evaluation.Hardware`: those the designer has as fields are passed to it.
            ``None`` (the default): the designer's own defaults.
        **settings
            The designer's settings by name (see :meth:`settings`), in the units of its fields (a name
            such as ``damping_n_s_m`` carries its unit).

        Returns
        -------
        Designer
            An instance of ``designer_class``.

        Raises
        ------
        DesignError
            When a setting is not one of the designer's. A bad value of a known setting is refused by
            the designer's constructor, with its own error.
        """
        known = self.settings()
        for key in settings:
            if key not in known:
                takes = f"its settings are {', '.join(known)}" if known else "it has no settings"
                raise DesignError(f"setting {key!r} does not apply to the {self.name} controller; {takes}")
        if hardware is not None and dataclasses.is_dataclass(self.designer_class):
            fields = {f.name for f in dataclasses.fields(self.designer_class)}
            settings = settings | {name: getattr(hardware, name) for name in HARDWARE_FIELDS if name in fields}
        return self.designer_class(**settings)


@dataclass(frozen=True)
class ControllerCase:
    """One design method on one sensor layout.

    Parameters
    ----------
    entry : ControllerEntry
        The design method.
    layout : str
        The named sensor layout it is designed on (for a method that measures nothing, only the
        signals of its zero realisation).
    """

    entry: ControllerEntry
    layout: str

    @property
    def method(self) -> str:
        """The design method's name (``entry.name``)."""
        return self.entry.name

    @property
    def label(self) -> str:
        """``METHOD@LAYOUT`` (``passive`` alone): the name of the case in every table and file."""
        return self.entry.name if not self.entry.measures else f"{self.entry.name}{CASE_SEPARATOR}{self.layout}"


def _entries(*entries: ControllerEntry) -> dict[str, ControllerEntry]:
    return {entry.name: entry for entry in entries}


#: Every design method railcar offers, in the order commands list them.
CONTROLLERS: dict[str, ControllerEntry] = _entries(
    ControllerEntry("passive", PassiveDesigner, "the passive car: no actuator force", tuple(NAMED_LAYOUTS),
                    with_actuators=False, schedulable=True, aliases=("none",), custom_signals=False, measures=False),
    ControllerEntry("sliding-manifold", SlidingManifoldDesigner,
                    "the paper's MIMO high-order sliding-manifold output feedback (Theorem 1), designed on the "
                    "ideal plant as the paper does", ("wheelset", "bogie", "wheelset-relative"),
                    with_actuators=False, schedulable=True),
    ControllerEntry("sliding-manifold-constrained", ConstrainedSlidingDesigner,
                    "the sliding-manifold design searched under the hardware's noise-force and sampled-loop "
                    "constraints", ("wheelset", "bogie", "wheelset-relative"), with_actuators=True,
                    schedulable=False),
    ControllerEntry("lqg", LQGDesigner, "LQG: Kalman filter and LQR on the plant with its actuators",
                    ("wheelset", "bogie"), with_actuators=True, schedulable=True),
    ControllerEntry("hinf", HinfDesigner, "H-infinity mixed-sensitivity output feedback with a roll-off",
                    ("wheelset", "bogie"), with_actuators=True, schedulable=False, aliases=("h-infinity",)),
    ControllerEntry("skyhook", SkyhookDesigner, "decentralised skyhook damping of the actuator points",
                    ("wheelset", "bogie"), with_actuators=False, schedulable=True),
)

#: The design method of ``railcar design`` when none is named: the paper's.
DEFAULT_CONTROLLER = "sliding-manifold"

#: The paper's names of its two designs (Section 4), accepted wherever a case is.
CASE_ALIASES: dict[str, tuple[str, str]] = {
    "colocated": ("sliding-manifold", "wheelset"),
    "non-colocated": ("sliding-manifold", "bogie"),
}


def controller_names_text(with_all: bool = True) -> str:
    """The names a user may give (``all`` too where a list is asked for), for help texts and errors.

    Parameters
    ----------
    with_all : bool, optional
        Start with ``all`` (where a list of controllers is asked for); default ``True``.

    Returns
    -------
    str
        The comma-separated names: ``all`` (with ``with_all``), every registered method, then the
        paper's case aliases (:data:`CASE_ALIASES`).
    """
    return ", ".join([ALL] * with_all + [*CONTROLLERS, *CASE_ALIASES])


def controller_entry(name: str) -> ControllerEntry:
    """The entry named ``name`` (or one of its aliases), or a
    :class:`~railcar.errors.ControllerSelectionError` naming the known ones.

    Parameters
    ----------
    name : str
        A method's name or alias, in any case, surrounding spaces ignored (``"LQG"``, ``"none"``).

    Returns
    -------
    ControllerEntry
        The entry of :data:`CONTROLLERS` of that name.

    Raises
    ------
    ControllerSelectionError
        When ``name`` is not a string or names no method (the message suggests the closest name and
        lists the known ones; a case alias such as ``colocated`` is not a method).
    """
    if not isinstance(name, str):
        raise ControllerSelectionError(f"a controller is named by a string, got {shown(name)}")
    key = name.strip().lower()
    for entry in CONTROLLERS.values():
        if key == entry.name or key in entry.aliases:
            return entry
    if key in CASE_ALIASES:
        method, layout = CASE_ALIASES[key]
        raise ControllerSelectionError(f"{name.strip()!r} is a case ({method}@{layout}), not a design method; "
                                       f"name a method here: {', '.join(CONTROLLERS)}")
    known = [*CONTROLLERS, *(alias for entry in CONTROLLERS.values() for alias in entry.aliases), *CASE_ALIASES]
    hint = difflib.get_close_matches(key, known, n=1)
    suggestion = f" (did you mean {hint[0]!r}?)" if hint else ""
    raise ControllerSelectionError(f"unknown controller {name.strip()!r}{suggestion}; use {controller_names_text()}")


def _check_layouts(layouts: Iterable[str]) -> tuple[str, ...]:
    checked = []
    for layout in layouts:
        key = layout.strip() if isinstance(layout, str) else layout
        if key not in NAMED_LAYOUTS:
            raise ControllerSelectionError(f"unknown sensor layout {layout!r}; use {', '.join(NAMED_LAYOUTS)}")
        if key not in checked:
            checked.append(key)
    if not checked:
        raise ControllerSelectionError("give at least one sensor layout")
    return tuple(checked)


def _items(names: str | Sequence[str]) -> list[str]:
    if isinstance(names, str):
        names = names.split(",")
    items = []
    for name in names:
        if not isinstance(name, str):
            raise ControllerSelectionError(f"a controller is named by a string, got {shown(name)}")
        if name.strip():
            items.append(name.strip().lower())
    return items


def _cases_of(item: str, layouts: tuple[str, ...] | None) -> list[ControllerCase]:
    if item in CASE_ALIASES:
        method, layout = CASE_ALIASES[item]
        return [ControllerCase(CONTROLLERS[method], layout)]
    if CASE_SEPARATOR in item:
        method, _, layout = item.partition(CASE_SEPARATOR)
        entry = controller_entry(method)
        (layout,) = _check_layouts([layout])
        if not entry.measures:
            raise ControllerSelectionError(f"the {entry.name} car measures nothing: write {entry.name}, not {item!r}")
        if not entry.supports(layout):
            raise ControllerSelectionError(f"the {entry.name} controller is not offered on the {layout} sensors; "
                                           f"it is on {', '.join(entry.layouts)}")
        return [ControllerCase(entry, layout)]
    entry = controller_entry(item)
    if not entry.measures:  # one case; its layout only names the signals of its (zero) realisation
        return [ControllerCase(entry, layouts[0] if layouts else entry.default_layout)]
    if layouts is None:
        return [ControllerCase(entry, entry.default_layout)]
    chosen = [layout for layout in layouts if entry.supports(layout)]
    if not chosen:
        raise ControllerSelectionError(f"the {entry.name} controller is not offered on the {', '.join(layouts)} "
                                       f"sensors; it is on {', '.join(entry.layouts)}")
    return [ControllerCase(entry, layout) for layout in chosen]


def resolve_cases(names: str | Sequence[str], layouts: str | Sequence[str] | None = None
                  ) -> tuple[ControllerCase, ...]:
    """The cases of ``names``, each bare method on every one of ``layouts`` it is offered on.

    In order, each once. Unknown names and layouts, and an explicit layout the method is not
    offered on, are a :class:`~railcar.errors.ControllerSelectionError`.

    Parameters
    ----------
    names : str or sequence of str
        A comma string or a list of methods, aliases, ``METHOD@LAYOUT`` labels, the paper's case
        aliases (``colocated``, ``non-colocated``) and ``all`` (every registered method); case and
        surrounding spaces are ignored.
    layouts : str or sequence of str or None, optional
        The named sensor layouts (a comma string or a list) each bare method is crossed with; a
        method not offered on some of them gets the others. ``None`` (the default): each method on
        its default layout. A method that measures nothing gets one case, on the first layout.

    Returns
    -------
    tuple of ControllerCase
        The cases, in the order of ``names`` and then of ``layouts``, without repeats (by label).

    Raises
    ------
    ControllerSelectionError
        When a name, alias or layout is unknown or not a string, ``layouts`` is empty, a label names
        a layout its method is not offered on (or a layout for the passive car), a bare method is
        offered on none of ``layouts``, or there is no name at all.
    """
    checked = None if layouts is None else _check_layouts(
        layouts.split(",") if isinstance(layouts, str) else layouts)
    cases: list[ControllerCase] = []
    for item in _items(names):
        expanded = list(CONTROLLERS) if item == ALL else [item]
        for name in expanded:
            for case in _cases_of(name, checked):
                if case.label not in [known.label for known in cases]:
                    cases.append(case)
    if not cases:
        raise ControllerSelectionError("give at least one controller")
    return tuple(cases)


def case_labels(names: str | Sequence[str], layouts: str | Sequence[str] | None = None) -> tuple[str, ...]:
    """The labels of :func:`resolve_cases` (what a study's configuration keeps).

    Parameters
    ----------
    names : str or sequence of str
        The controllers, as for :func:`resolve_cases`.
    layouts : str or sequence of str or None, optional
        The sensor layouts, as for :func:`resolve_cases`; default ``None`` (each method's default).

    Returns
    -------
    tuple of str
        Each case's ``METHOD@LAYOUT`` label (``passive`` alone), in the order of :func:`resolve_cases`.

    Raises
    ------
    ControllerSelectionError
        As :func:`resolve_cases`.
    """
    return tuple(case.label for case in resolve_cases(names, layouts))


def controller_case(name: str, layouts: str | Sequence[str] | None = None) -> ControllerCase:
    """The one case ``name`` stands for; a :class:`~railcar.errors.ControllerSelectionError` if it is several.

    Parameters
    ----------
    name : str
        A label (``lqg@bogie``), an alias (``colocated``), or a method, on its default layout or the
        one layout of ``layouts``.
    layouts : str or sequence of str or None, optional
        The sensor layouts, as for :func:`resolve_cases`; default ``None`` (the method's default).

    Returns
    -------
    ControllerCase
        The case.

    Raises
    ------
    ControllerSelectionError
        When ``name`` stands for several cases (``all``, or a method on several of ``layouts``), or
        for the reasons of :func:`resolve_cases`.
    """
    cases = resolve_cases([name], layouts)
    if len(cases) != 1:
        raise ControllerSelectionError(f"{name!r} is {len(cases)} controllers ({', '.join(c.label for c in cases)}); "
                                       f"name one, as METHOD{CASE_SEPARATOR}LAYOUT")
    return cases[0]

