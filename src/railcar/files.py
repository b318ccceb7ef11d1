"""Writing output files completely or not at all, without replacing what is not a regular file.

* A regular file (or a path that does not exist yet) is written through a temporary file in the
  same folder and renamed into place: a reader sees the old content or the new, never half of it.
  An existing file keeps its permissions.
* A symbolic link is followed: its target is written (as above), the link stays a link.
* Anything else that exists (a FIFO, a character device such as ``/dev/stdout``, a socket) is
  written through, in place: it is never replaced by a regular file.
* ``-`` is standard output, for text (:func:`write_text`); binary data refuses it.
* A folder, or a path whose folder does not exist, is an :class:`~railcar.errors.ExportError`
  naming the path. Errors name the path asked for, never a temporary file.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import secrets
import shutil
import stat
import sys
from collections.abc import Iterator
from pathlib import Path

from .errors import ExportError

__all__ = ["STDOUT", "StagedFolder", "staged_folder", "write_bytes", "write_text"]

#: The path that means standard output.
STDOUT = "-"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _replace_regular_file(target: Path, data: bytes) -> None:
    """Write ``target`` (regular or absent) through a temporary file and a rename."""
    existing_mode = stat.S_IMODE(target.stat().st_mode) if target.exists() else None
    temporary = target.parent / f".{target.name}.{secrets.token_hex(6)}.part"
    try:  # named first, created inside the try: an interrupt at any moment leaves no .part file
        handle = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        # created private (0600): give it the old file's mode, or the usual one.
        os.chmod(temporary, existing_mode if existing_mode is not None else 0o666 & ~_umask())
        os.replace(temporary, target)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` as the module docstring says."""
    name = os.fspath(path)
    if name == STDOUT:
        raise ExportError("binary output cannot go to standard output ('-'): give a file name")
    target = Path(os.path.realpath(name))
    if target.is_dir():
        raise ExportError(f"cannot write {name!r}: it is a folder")
    if not target.parent.is_dir():
        raise ExportError(f"cannot write {name!r}: folder {str(Path(name).parent)!r} does not exist")
    try:
        if target.exists() and not target.is_file():
            with open(target, "wb") as stream:  # a FIFO, a device: write through, never replace
                stream.write(data)
        else:
            _replace_regular_file(target, data)
    except OSError as error:
        raise ExportError(f"cannot write {name!r}: {error.strerror or error}") from None


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` (``-``: standard output) as the module docstring says."""
    if os.fspath(path) == STDOUT:
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    write_bytes(path, text.encode("utf-8"))


class StagedFolder:
    """The files being written by :func:`staged_folder`: ``path / name`` to write to, ``written`` after."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.written: list[Path] = []

    def __truediv__(self, name: str) -> Path:
        return self.path / name


@contextlib.contextmanager
def staged_folder(destination: str | os.PathLike[str], prefix: str) -> Iterator[StagedFolder]:
    """Write files into a hidden staging folder inside ``destination`` and move them into place only
    when the block completes; on any error or interrupt nothing is moved and the staging folder is
    removed, so the destination keeps what it held, and a destination (or parent folder) this call
    created is removed again: one that did not exist still does not. The moved files are listed in
    ``written``. A destination that cannot be a folder (it, or a folder above it, is a regular
    file) or cannot be made or written into is an :class:`~railcar.errors.ExportError` naming it,
    before the block runs."""
    out = Path(destination)
    # The folders that do not exist yet, deepest first: made here, and removed again if the block fails.
    created = list(itertools.takewhile(lambda folder: not folder.exists(), (out, *out.parents)))
    # The folders are named first and made inside the try: an interrupt can then come at any
    # moment (even right after mkdir returns, where a test aims it) and they still go.
    staging = StagedFolder(out / f".{prefix}-{secrets.token_hex(6)}")
    completed = False
    try:
        try:
            out.mkdir(parents=True, exist_ok=True)
            while True:
                try:
                    staging.path.mkdir(mode=0o700)
                    break
                except FileExistsError:
                    staging.path = out / f".{prefix}-{secrets.token_hex(6)}"
        except (FileExistsError, NotADirectoryError) as error:  # out, or a folder above it, is a file
            raise ExportError(f"cannot write into {str(destination)!r}: {error.strerror or error} (it, or a "
                              f"folder above it, is a file, not a folder)") from None
        except OSError as error:
            raise ExportError(f"cannot write into {str(destination)!r}: {error.strerror or error}") from None
        yield staging
        for item in sorted(staging.path.iterdir()):
            target = out / item.name
            os.replace(item, target)
            staging.written.append(target)
        completed = True
    finally:
        shutil.rmtree(staging.path, ignore_errors=True)
        if not completed:
            _remove_created(created)


def _remove_created(folders: list[Path]) -> None:
    """Remove the ``folders`` (deepest first) a failed :func:`staged_folder` made, as far as they are
    empty: one that holds something (a file another program put there) stays, and so do its parents."""
    for folder in folders:
        try:
            folder.rmdir()
        except FileNotFoundError:  # (not made yet when the block failed)
            continue
        except OSError:
            return
