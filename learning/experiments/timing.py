"""How long the grid has left: each pending run at the time of the finished runs most like it."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from learning.experiments.config import RunSpec


def run_seconds(run_dir: Path) -> float:
    """The time an evaluated run took [s]: ``summary.json``'s ``train_seconds`` less its
    ``reused_phases``' seconds (the phase cache's: another run trained them), plus
    ``metrics.json``'s ``eval_seconds``."""
    summary = json.loads((run_dir / "summary.json").read_text())
    metrics = json.loads((run_dir / "metrics.json").read_text())
    reused = sum(summary[f"{phase}_seconds"] for phase in summary.get("reused_phases", []))
    return summary["train_seconds"] - reused + metrics["eval_seconds"]


def time_left(
    pending: Sequence[RunSpec], finished: dict[RunSpec, float], workers: int
) -> float | None:
    """About how long the ``pending`` runs take on ``workers`` workers [s]: each at the mean
    time of the ``finished`` runs (spec -> seconds) most like it (the same model, fraction and
    images per door; else the same model and images; else the same model; else any), the sum
    shared evenly; None before any run has finished."""
    if not finished:
        return None
    alike: dict[tuple, list[float]] = {}
    for spec, seconds in finished.items():
        for key in _likeness(spec):
            alike.setdefault(key, []).append(seconds)

    def estimate(spec: RunSpec) -> float:
        times = next(alike[key] for key in _likeness(spec) if key in alike)
        return sum(times) / len(times)

    return sum(estimate(spec) for spec in pending) / max(1, workers)


def _likeness(spec: RunSpec) -> tuple[tuple, ...]:
    """The keys a run is compared by, the most alike first."""
    return (
        (spec.model, spec.labeled, spec.images_per_door),
        (spec.model, spec.images_per_door),
        (spec.model,),
        (),
    )


def minutes_left(seconds: float | None) -> str:
    return "" if seconds is None else f"about {max(1, round(seconds / 60))} min left"
