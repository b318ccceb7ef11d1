"""The ``railcar`` command line. Speeds are km/h here, m/s in the Python API.

One small module per command: it parses the options, calls the library, and prints the
result's ``to_dict()`` (``--json``: exactly one JSON object on stdout) or a few lines read from it.
Every default lives in the library. Every command takes ``--params FILE`` (a TOML vehicle, or the
name of a bundled one; the default vehicle otherwise). Any invalid input prints one line
``railcar: error: ...`` on stderr and exits with status 2, without a traceback.

The command group and :func:`main` live in :mod:`.app` and load on first use; the ``railcar``
program starts in :mod:`.launch`, which records Ctrl-C and SIGTERM from its first moment, while
numpy, scipy and the rest are still importing.
"""

from __future__ import annotations

from ..lazy import lazy_names

__all__ = ["EXIT_USAGE", "cli", "main"]

__getattr__, __dir__ = lazy_names(__name__, dict.fromkeys(__all__, "app"))
