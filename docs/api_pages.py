"""The API reference's pages, written at build time from each subpackage's ``__all__``.

Each public name is documented where it is defined (``railcar.lti.delay.pade_delay``, not the
re-export ``railcar.lti.pade_delay``), so that autodoc finds a constant's ``#:`` comment, and
listed on its subpackage's page; a name added to an ``__all__`` appears without editing the docs.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
from pathlib import Path

#: The subpackages and modules of the reference, in the pipeline's order (``docs/architecture.md``).
API_MODULES = ("railcar.vehicle", "railcar.dynamics", "railcar.lti", "railcar.controllers", "railcar.excitation",
               "railcar.evaluation", "railcar.studies", "railcar.output", "railcar.parallel", "railcar.units",
               "railcar.errors")


def _assigned_names(module_name: str) -> set[str]:
    source = inspect.getsource(importlib.import_module(module_name))
    names: set[str] = set()
    for node in ast.parse(source).body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(
            node, ast.AnnAssign) else []
        names.update(t.id for t in targets if isinstance(t, ast.Name))
    return names


def _submodules(package_name: str) -> list[str]:
    package = importlib.import_module(package_name)
    if not hasattr(package, "__path__"):
        return [package_name]
    found = [package_name]
    for info in pkgutil.walk_packages(package.__path__, package_name + "."):
        if not info.name.endswith(".__main__"):  # importing it would run the program
            found.append(info.name)
    return found


def defining_name(package_name: str, name: str) -> str:
    """The fully qualified name under which ``package_name.name`` is defined."""
    obj = getattr(importlib.import_module(package_name), name)
    module = getattr(obj, "__module__", None)
    if (inspect.isclass(obj) or inspect.isfunction(obj)) and module and module.startswith("railcar"):
        return f"{module}.{getattr(obj, '__qualname__', name)}"
    for candidate in _submodules(package_name):
        if name in _assigned_names(candidate):
            return f"{candidate}.{name}"
    return f"{package_name}.{name}"


def write_api_pages(folder: Path) -> None:
    """Write ``folder/index.rst`` and one page per entry of :data:`API_MODULES`."""
    folder.mkdir(exist_ok=True)
    pages = []
    for package_name in API_MODULES:
        package = importlib.import_module(package_name)
        summary = (inspect.getdoc(package) or "").split("\n\n")[0]
        entries = sorted((defining_name(package_name, name) for name in package.__all__),
                         key=lambda qualified: qualified.lower())
        title = f"``{package_name}``"
        lines = [title, "=" * len(title), "", f".. currentmodule:: {package_name}", "", summary, "",
                 ".. autosummary::", "   :toctree: generated", "   :nosignatures:", ""]
        lines += [f"   ~{qualified.removeprefix(package_name + '.')}" for qualified in entries]
        page = package_name.split(".")[-1]
        text = "\n".join(lines) + "\n"
        path = folder / f"{page}.rst"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
        pages.append(page)
    index = ["API reference", "=============", "",
             "Every public name of railcar, by subpackage, in the order of the pipeline: a vehicle's parameters,",
             "its linear and nonlinear model, the linear-systems core, the controllers, the track, the evaluation,",
             "the studies and their outputs. Each name is documented where it is defined.", "",
             ".. toctree::", "   :maxdepth: 1", ""] + [f"   {page}" for page in pages]
    text = "\n".join(index) + "\n"
    if not (folder / "index.rst").exists() or (folder / "index.rst").read_text() != text:
        (folder / "index.rst").write_text(text)
