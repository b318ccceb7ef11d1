"""Check the numpydoc sections of railcar's public names, as the documentation build does.

``python tools/check_docstrings.py [railcar.lti ...]`` prints every public function and class (the
``__all__`` of the subpackages of ``docs/api_pages.py``, or those named) whose docstring misses a
parameter (PR01), documents one it does not have (PR02) or returns something without a Returns
section (RT01), public methods of the classes included, and exits 1 if there is any: the same
checks, with the same exclusions, as ``numpydoc_validation_checks`` in ``docs/conf.py``, without building the site.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path

from numpydoc.validate import validate

DOCS = Path(__file__).resolve().parent.parent / "docs"
sys.path.insert(0, str(DOCS))

from api_pages import API_MODULES, defining_name  # noqa: E402


def _conf() -> dict:
    namespace: dict = {"__file__": str(DOCS / "conf.py")}
    source = (DOCS / "conf.py").read_text()
    source = source.split("sys.path.insert(0, str(Path(__file__)")[0]  # the settings, not the page writer
    exec(compile(source, str(DOCS / "conf.py"), "exec"), namespace)
    return namespace


def problems(packages: tuple[str, ...]) -> list[str]:
    """Every failed check of the public functions and classes of ``packages``."""
    conf = _conf()
    checks = set(conf["numpydoc_validation_checks"])
    excluded = [re.compile(pattern) for pattern in conf["numpydoc_validation_exclude"]]
    found = []
    for package_name in packages:
        package = importlib.import_module(package_name)
        for name in package.__all__:
            obj = getattr(package, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            qualified = defining_name(package_name, name)
            for documented in [qualified, *_public_methods(obj, qualified)]:
                if any(pattern.search(documented) for pattern in excluded):
                    continue
                for code, message in validate(documented)["errors"]:
                    if code in checks:
                        found.append(f"{documented}: {code} {message}")
    return found


def _public_methods(obj: object, qualified: str) -> list[str]:
    """The public methods a class defines itself (the class page documents them: ``:members:``)."""
    if not inspect.isclass(obj):
        return []
    return [f"{qualified}.{key}" for key, value in vars(obj).items() if not key.startswith("_") and (
        inspect.isfunction(value) or isinstance(value, (classmethod, staticmethod)))]


if __name__ == "__main__":
    found = problems(tuple(sys.argv[1:]) or API_MODULES)
    print("\n".join(found) or "every public docstring has its sections")
    sys.exit(1 if found else 0)
