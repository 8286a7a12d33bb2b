"""Atomic file writing, the one home of it: every file the project writes appears whole or not
at all.

Each writer writes a temporary file next to the target (same directory, so the final rename
stays on one filesystem and is atomic), then renames it onto the target. If the write fails
or is interrupted, the temporary file is removed and the target, if it existed, is unchanged.
Used by every package: URDFs and reports (``doors``, ``bench``), figures (``planning``,
``learning``, ``doors.show``), JSON and checkpoints (``learning``).
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to: renamed onto ``path`` when the block ends
    normally, deleted when it raises. The temporary name keeps ``path``'s suffix (so tools that
    infer a format from it, such as matplotlib, see the right one)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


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
