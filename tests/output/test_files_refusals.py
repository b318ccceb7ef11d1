"""railcar.files.staged_folder and the writers through it: an output folder that is a regular file."""

from __future__ import annotations

import pytest

from railcar.errors import ExportError
from railcar.files import staged_folder
from railcar.output.comparison import write_comparison
from railcar.output.reproduction import write_reproduction
from railcar.output.ride import write_ride


def _listing(folder):
    return sorted(str(path.relative_to(folder)) for path in folder.rglob("*"))


@pytest.mark.parametrize("below", [False, True], ids=["the-file", "below-the-file"])
def test_a_destination_that_is_a_regular_file_is_an_export_error_naming_it(tmp_path, below):
    existing = tmp_path / "results"
    existing.write_text("kept")
    destination = existing / "sub" if below else existing
    with pytest.raises(ExportError, match=r"not a folder|is a file") as caught, \
            staged_folder(destination, "railcar-test"):
        pytest.fail("the block must not run")
    assert str(destination) in str(caught.value)
    assert existing.read_text() == "kept" and _listing(tmp_path) == ["results"]


@pytest.mark.parametrize("writer", [write_comparison, write_ride, write_reproduction])
def test_every_writer_refuses_a_regular_file_as_its_folder(tmp_path, writer):
    existing = tmp_path / "out"
    existing.write_text("kept")
    # the folder is refused before the result is looked at (here no result at all)
    with pytest.raises(ExportError, match=str(existing)):
        writer(None, existing)
    assert existing.read_text() == "kept" and _listing(tmp_path) == ["out"]


def test_a_new_folder_is_still_made_and_filled(tmp_path):
    destination = tmp_path / "a" / "b"
    with staged_folder(destination, "railcar-test") as staging:
        (staging / "x.txt").write_text("x")
    assert (destination / "x.txt").read_text() == "x" and staging.written == [destination / "x.txt"]
