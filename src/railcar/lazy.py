"""Names of a package that load on first use (PEP 562).

A package lists where each of its public names lives; importing the package then costs nothing,
and ``package.name`` imports that one module the first time it is asked for (and keeps the name,
so later lookups are plain attribute reads). ``railcar``, ``railcar.output``, ``railcar.studies``
and ``railcar.cli`` use it, so a command pays only for the modules it runs.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_names"]


def lazy_names(package: str, locations: Mapping[str, str]
               ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package`` whose name ``n`` lives in its submodule
    ``locations[n]``."""

    def attribute(name: str) -> Any:
        if name in locations:
            value = getattr(importlib.import_module(f".{locations[name]}", package), name)
            setattr(sys.modules[package], name, value)
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def names() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(locations))

    return attribute, names
