"""What railcar writes: figures, JSON and CSV tables, the markdown report, the reproduction's
files (all or none) and .mat/JSON exports of plants and controllers.

The names below load on first use (PEP 562): a command that writes JSON does not import
matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_names

if TYPE_CHECKING:
    from .comparison import COMPARISON_FILES, comparison_markdown, write_comparison
    from .export import EXPORT_FORMATS, controller_to_dict, export_controller, export_plant, plant_to_dict
    from .figures import experiment_figure, save_figure, stability_figure
    from .report import report_markdown
    from .reproduction import EXPERIMENT_FIGURES, REPRODUCTION_FILES, write_reproduction
    from .ride import RIDE_FILES, ride_markdown, write_ride
    from .tables import json_text, jsonable, timeseries_csv

_LOCATIONS = {
    "COMPARISON_FILES": "comparison", "comparison_markdown": "comparison", "write_comparison": "comparison",
    "EXPORT_FORMATS": "export", "controller_to_dict": "export", "export_controller": "export",
    "export_plant": "export", "plant_to_dict": "export",
    "experiment_figure": "figures", "save_figure": "figures",
    "stability_figure": "figures",
    "report_markdown": "report",
    "EXPERIMENT_FIGURES": "reproduction", "REPRODUCTION_FILES": "reproduction", "write_reproduction": "reproduction",
    "RIDE_FILES": "ride", "ride_markdown": "ride", "write_ride": "ride",
    "json_text": "tables", "jsonable": "tables", "timeseries_csv": "tables",
}

__all__ = [
    "COMPARISON_FILES",
    "EXPERIMENT_FIGURES",
    "EXPORT_FORMATS",
    "REPRODUCTION_FILES",
    "RIDE_FILES",
    "comparison_markdown",
    "controller_to_dict",
    "experiment_figure",
    "export_controller",
    "export_plant",
    "json_text",
    "jsonable",
    "plant_to_dict",
    "report_markdown",
    "ride_markdown",
    "save_figure",
    "stability_figure",
    "timeseries_csv",
    "write_comparison",
    "write_reproduction",
    "write_ride",
]

__getattr__, __dir__ = lazy_names(__name__, _LOCATIONS)
