"""Cells and tables the reports share."""

from __future__ import annotations


def test_markdown_cells_say_none_flags_and_numbers_alike_in_every_report():
    from railcar.output.tables import markdown_cell

    assert markdown_cell(None) == "-" and markdown_cell(float("nan")) == "-" and markdown_cell(float("inf")) == "-"
    assert markdown_cell(True) == "yes" and markdown_cell(False) == "**no**"
    assert markdown_cell(0.0012345, 1e3) == "1.23" and markdown_cell(315.19, 1, 4) == "315.2"
