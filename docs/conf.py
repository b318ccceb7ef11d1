"""Sphinx configuration of railcar's documentation site (``sphinx-build -W docs <out>``: a warning is an error)."""

from __future__ import annotations

import os
import sys
from importlib.metadata import version as _installed_version
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("OMP_NUM_THREADS", "1")

project = "railcar"
author = "the railcar developers"
copyright = "2026, the railcar developers"
release = _installed_version("railcar")
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip",
                    "auto_examples/*.md5", "auto_examples/*.json", "**/sg_execution_times.rst"]

html_theme = "furo"
html_title = f"railcar {release}"
html_static_path: list[str] = []
templates_path = ["_templates"]

# The API reference: one page per public name of each subpackage (its ``__all__``), from the docstrings.
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": False, "inherited-members": False, "show-inheritance": True}
autodoc_typehints = "none"  # the numpydoc sections say the types, with units
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
# Every public function and class documents each of its parameters and what it returns; numpydoc
# reports a missing or stray one as a warning, which the strict build makes an error.
numpydoc_validation_checks = {"PR01", "PR02", "RT01"}
# Protocols (an interface, constructed by no one) have no parameters to document.
numpydoc_validation_exclude = {
    r"\.__init__$", r"\.__post_init__$", r"\.__call__$", r"\.to_dict$",
    r"^railcar\.lti\.plant\.Plant$", r"^railcar\.controllers\.base\.(Controller|Designer)$",
    r"^railcar\.excitation\.forces\.Disturbance$", r"^railcar\.excitation\.track\.TrackSpectrum$",
}
numpydoc_xref_param_type = False

myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
suppress_warnings = ["myst.header", "config.cache"]

# The examples gallery: every examples/*.py (jupytext percent format) runs during the build; its
# figures appear in the site.
_examples = Path(__file__).resolve().parent.parent / "examples"
sphinx_gallery_conf = {
    "examples_dirs": str(_examples),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/\d\d_",
    "ignore_pattern": r"__init__\.py|conftest\.py|_data",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "plot_gallery": "True",
    "show_memory": False,
    "min_reported_time": 1,
}

sys.path.insert(0, str(Path(__file__).resolve().parent))
from api_pages import API_MODULES, defining_name, write_api_pages  # noqa: E402

write_api_pages(Path(__file__).resolve().parent / "api")


def _resolve_reexport(app, env, node, contnode):
    """A reference to a re-exported name (``railcar.controllers.Controller``) links to the page of the
    name where it is defined (``railcar.controllers.base.Controller``), as the reference documents it."""
    target = node.get("reftarget", "")
    package, _, name = target.rpartition(".")
    if node.get("refdomain") != "py" or package not in API_MODULES:
        return None
    try:
        qualified = defining_name(package, name)
    except (ImportError, AttributeError, TypeError, OSError):
        return None
    if qualified == target:
        return None
    return env.get_domain("py").resolve_xref(env, node["refdoc"], app.builder, node["reftype"], qualified, node,
                                             contnode)


def setup(app):
    app.connect("missing-reference", _resolve_reexport)
