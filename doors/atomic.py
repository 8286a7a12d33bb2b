"""Atomic file writing, the one home of it: every file the project writes appears whole or not
at all.

Each writer writes a temporary file next to the target (same directory, so the final rename
stays on one filesystem and is atomic), then renames it onto the target. If the write fails
or is interrupted, the temporary file is removed and the target, if it existed, is unchanged.
A new file gets the permissions the umask gives (``0o666 & ~umask``, as ``open()`` would), an
overwritten one keeps its mode; an error about the temporary file names the target instead.
Used by every package: URDFs and reports (``doors``, ``bench``), figures (``planning``,
``learning``, ``doors.show``), JSON and checkpoints (``learning``).
"""

from __future__ import annotations

import json
import os
import secrets
import stat
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

NEW_FILE_MODE = 0o666
"""Permissions asked for a new file, before the umask (what ``open()`` asks for)."""


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to: renamed onto ``path`` when the block ends
    normally, deleted when it raises. The temporary name keeps ``path``'s suffix (so tools that
    infer a format from it, such as matplotlib, see the right one). Missing parent folders are
    created. The file ends with ``path``'s mode if ``path`` exists, else with the umask's."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary, mode = _create_beside(path)
    try:
        yield temporary
        with suppress(FileNotFoundError):  # an overwritten file keeps its mode
            mode = stat.S_IMODE(os.stat(path).st_mode)
        os.chmod(temporary, mode)
        os.replace(temporary, path)
    except OSError as error:
        if _names(error, temporary):
            raise _about(error, path) from None
        raise
    finally:
        temporary.unlink(missing_ok=True)


def _create_beside(path: Path) -> tuple[Path, int]:
    """Create an empty, uniquely named file beside ``path``; return it and the mode the umask
    gives a new file. Unlike ``tempfile.mkstemp`` (always 0o600), the file is created with
    :data:`NEW_FILE_MODE` so that the umask applies; it stays writable by its owner until the
    writer is done."""
    while True:
        temporary = path.parent / f".{path.name}.{secrets.token_hex(4)}{path.suffix}"
        try:
            handle = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, NEW_FILE_MODE)
        except FileExistsError:
            continue
        except OSError as error:
            raise _about(error, path) from None
        try:
            mode = stat.S_IMODE(os.fstat(handle).st_mode)
            if mode & stat.S_IWUSR == 0:  # a umask that forbids the owner to write
                os.fchmod(handle, mode | stat.S_IRUSR | stat.S_IWUSR)
        finally:
            os.close(handle)
        return temporary, mode


def _names(error: OSError, temporary: Path) -> bool:
    return str(temporary) in {os.fspath(f) for f in (error.filename, error.filename2) if f}


def _about(error: OSError, path: Path) -> OSError:
    """The same error about ``path``, the file the caller asked for (not a temporary one)."""
    if error.errno is None:
        return error
    return OSError(error.errno, error.strerror, str(path))


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as temporary:
        temporary.write_text(text, encoding="utf-8")


def write_json(path: str | os.PathLike, value: Any) -> None:
    """Write ``value`` as indented JSON (and a final newline) to ``path`` atomically."""
    text = json.dumps(value, indent=2) + "\n"  # serialised first: a bad value writes nothing
    write_text(path, text)


FIGURE_OPTIONS = {"dpi": 120, "bbox_inches": "tight"}
"""The project's figures: 120 dpi, cropped to their content."""


def save_figure(fig: Any, path: str | os.PathLike, **savefig: Any) -> None:
    """Save a matplotlib figure to ``path`` atomically (format from its suffix; ``savefig``
    keywords override FIGURE_OPTIONS) and close it."""
    import matplotlib.pyplot as plt

    options = {**FIGURE_OPTIONS, **savefig}
    try:
        with atomic_path(path) as temporary:
            fig.savefig(temporary, format=Path(path).suffix.lstrip(".") or "png", **options)
    finally:
        plt.close(fig)


def save_torch(value: Any, path: str | os.PathLike) -> None:
    """``torch.save(value)`` to ``path`` atomically (a checkpoint is never half-written)."""
    import torch

    with atomic_path(path) as temporary:
        torch.save(value, temporary)
