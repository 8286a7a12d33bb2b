"""A run directory's files and the rules that keep them consistent across kills and resumes.

Shared by model runs (learning.training.loop) and front-ends (learning.frontend.train): a
directory starts with ``config.json`` and an empty ``metrics.jsonl`` (one JSON object per epoch),
and a resumed run first drops the metrics lines past its checkpoint, since a run killed between
its metrics line and its checkpoint redoes that epoch.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from doors.atomic import write_json, write_text
from learning.errors import ConfigError, RunDirError

RUN_FILES = ("config.json", "metrics.jsonl", "last.pt", "best.pt", "summary.json")
"""The files of a model's run directory (learning.train)."""


def refuse_existing(
    out: Path, files: Iterable[str], what: str, resume: bool, overwrite: bool
) -> list[str]:
    """The ``files`` that ``out`` already holds; RunDirError if there are any and neither
    ``resume`` nor ``overwrite`` allows it (``what`` names the directory's content)."""
    if resume and overwrite:
        raise ConfigError("--resume and --overwrite exclude each other")
    existing = [name for name in files if (out / name).exists()]
    if existing and not (resume or overwrite):
        raise RunDirError(
            f"{out} already holds {what} ({', '.join(existing)}); "
            "pass --resume or --overwrite, or choose another --out"
        )
    return existing


def refuse_changes(out: Path, changed: Iterable[str]) -> None:
    """ConfigError naming the configuration fields that a resume of ``out`` may not change."""
    changed = list(changed)
    if changed:
        raise ConfigError(f"cannot resume {out} with a different {', '.join(changed)}")


def start_run_dir(out: Path, files: Iterable[str], config: Mapping[str, Any]) -> None:
    """A fresh directory: ``files`` removed, ``config.json`` written, ``metrics.jsonl`` empty."""
    out.mkdir(parents=True, exist_ok=True)
    for name in files:
        (out / name).unlink(missing_ok=True)
    write_json(out / "config.json", dict(config))
    (out / "metrics.jsonl").touch()


def append_metrics(path: Path, record: Mapping[str, Any]) -> None:
    """One line of ``metrics.jsonl``."""
    with open(path, "a") as f:
        f.write(json.dumps(record) + "\n")


def truncate_metrics(path: Path, keep: Callable[[dict[str, Any]], bool]) -> None:
    """Keep the metrics lines whose record ``keep`` accepts (what a run resumed from its
    checkpoint has recorded; a killed run may have written more)."""
    lines = path.read_text().splitlines() if path.exists() else []
    kept = [line for line in lines if line.strip() and keep(json.loads(line))]
    write_text(path, "".join(line + "\n" for line in kept))


def up_to(epoch: int) -> Callable[[dict[str, Any]], bool]:
    """The records of the epochs up to ``epoch`` (a :func:`truncate_metrics` rule)."""
    return lambda record: record["epoch"] <= epoch
