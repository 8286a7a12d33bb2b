"""The grid's adaptive deployments: ``learning.adapt`` on each adapting run, after training."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from doors import engine as engines
from learning import adapt
from learning.experiments.config import RunSpec


@dataclass(frozen=True)
class Deployment:
    """How the grid deploys its adapting runs (``--adapt-models``) after training them."""

    config: adapt.AdaptConfig = adapt.DEFAULTS
    """``learning.adapt``'s configuration (``--adapt-steps``, ``--adapt-cap``)."""
    max_doors: int | None = None
    """Deploy on the first N test doors; None: all (``--adapt-doors``)."""


def adapt_runs(
    specs: Sequence[RunSpec],
    data: Path,
    runs_dir: Path,
    out: Path,
    deployment: Deployment,
    engine: engines.Engine | None = None,
) -> None:
    """Run the adaptive deployment loop on each run of ``specs`` unless its outputs exist: one
    after the other in this process, or on ``engine``."""
    engine = engine or engines.LocalEngine()
    todo = [spec for spec in specs if not (out / "adapt" / spec.name / "adapt.json").exists()]
    work = partial(
        adapt_one,
        data=data,
        runs_dir=runs_dir,
        out=out,
        deployment=deployment,
        progress=engine.in_process,
    )
    with engine:
        for _ in engine.map_unordered(work, todo, lambda spec: f"adapting {spec.name}"):
            pass


def adapt_one(
    spec: RunSpec, data: Path, runs_dir: Path, out: Path, deployment: Deployment, progress: bool
) -> None:
    """The adaptive deployment loop on one run, into ``OUT/adapt/{run}``."""
    adapt.adapt_run_dir(
        runs_dir / spec.name,
        data,
        out / "adapt" / spec.name,
        config=deployment.config,
        max_doors=deployment.max_doors,
        progress=progress,
    )
