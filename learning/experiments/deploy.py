"""The grid's adaptive deployments: ``learning.adapt`` on each adapting run once evaluated."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from learning import adapt
from learning.experiments.config import RunSpec


@dataclass(frozen=True)
class Deployment:
    """How the grid deploys its adapting runs (``--adapt-models``) once each is evaluated."""

    config: adapt.AdaptConfig = adapt.DEFAULTS
    """``learning.adapt``'s configuration (``--adapt-steps``, ``--adapt-cap``)."""
    max_doors: int | None = None
    """Deploy on the first N test doors; None: all (``--adapt-doors``)."""


def adapt_file(out: Path, spec: RunSpec) -> Path:
    """Where the deployment of ``spec`` writes its record (``OUT/adapt/{run}/adapt.json``)."""
    return out / "adapt" / spec.name / "adapt.json"


def deploy_planned(
    spec: RunSpec,
    planned: frozenset[RunSpec],
    data: Path,
    runs_dir: Path,
    out: Path,
    deployment: Deployment,
    progress: bool,
) -> None:
    """Deploy a completed run of the grid if it is ``planned`` and not deployed yet: what the
    grid's worker does right after the run (:func:`learning.experiments.grid.run_grid`), so the
    deployments fill the time a worker would otherwise wait for the others at the end."""
    if spec in planned and not adapt_file(out, spec).exists():
        adapt_one(spec, data, runs_dir, out, deployment, progress)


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
