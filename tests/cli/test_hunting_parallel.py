"""``railcar hunting --workers / --scheduler``: refused as ``railcar robustness`` refuses them."""

from __future__ import annotations

import pytest

from railcar.cli import main


@pytest.mark.parametrize("args,message", [
    (["--workers", "0"], "--workers"),
    (["--workers", "10000"], "--workers 10000 is more than"),
    (["--scheduler", "nowhere"], "--scheduler 'nowhere' is not the address of a Dask scheduler"),
])
def test_bad_workers_or_scheduler_are_one_line_and_exit_2(capsys, args, message):
    assert main(["hunting", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.count("\n") == 1
