"""The grid's plan: its runs in order, each run's status and configuration, and where the grid
keeps what its runs share (the phase cache, the front-ends, the front-ends' store)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from doors.atomic import write_json
from learning.config import TrainConfig, override
from learning.errors import ExperimentError
from learning.experiments.config import RunSpec
from learning.registry import info, main_model


def plan_grid(
    models: Sequence[str],
    fractions: Sequence[float],
    seeds: Sequence[int],
    images_per_door: Sequence[int],
    stored_images: int,
    ablation_seeds: Sequence[int] | None = None,
) -> list[RunSpec]:
    """The main grid at ``stored_images`` and the SSNP ablation at the smaller values, with
    ``ablation_seeds`` (default: all of ``seeds``), in the order the grid starts them.

    The main grid's first fraction comes first (its runs train the label-free phases each seed
    shares, learning.phase_cache), then the ablation's runs, all of them the SSNP's, then the
    main grid's other fractions: the grid ends on the main grid's short runs (the other models'
    at the last fraction), not on an ablation SSNP run beside an idle worker
    (``bench.grid_schedule`` replays this order; docs/benchmarks.md).
    An ablation value equal to ``stored_images`` is the main SSNP run itself.
    """
    main = [
        RunSpec(model, f, seed, stored_images)
        for f in fractions
        for seed in seeds
        for model in models
    ]
    ablation = [
        RunSpec(main_model(), f, seed, m)
        for m in sorted(set(images_per_door) - {stored_images})
        for f in fractions
        for seed in (seeds if ablation_seeds is None else ablation_seeds)
    ]
    first = sum(spec.labeled == fractions[0] for spec in main) if fractions else 0
    return main[:first] + ablation + main[first:]


def run_status(run_dir: Path) -> str:
    """``complete``, ``trained`` (needs evaluating), ``interrupted`` (resume) or ``new``.

    Any started run without ``summary.json`` is resumed: ``learning.train --resume`` continues
    from ``last.pt``, or starts afresh in the directory when it was killed before one.
    """
    if (run_dir / "summary.json").exists():
        return "complete" if (run_dir / "metrics.json").exists() else "trained"
    return "interrupted" if run_dir.exists() else "new"


def train_config(spec: RunSpec, data: Path, run_dir: Path, values: dict[str, Any]) -> TrainConfig:
    """The configuration of one run: the grid's fields, then the model's options ``values``
    (config field -> value, as :func:`train_options` gives them)."""
    reads_frontend = info(spec.model).frontend
    grid = TrainConfig(
        model=spec.model,
        # the -geo models learn from the varied look, their front-end's; all are evaluated on data
        data=str(frontend_store(data) if reads_frontend else data),
        labeled=spec.labeled,
        seed=spec.seed,
        out=str(run_dir),
        images_per_door=spec.images_per_door,
        frontend=str(frontend_dir(run_dir.parent, spec.seed)) if reads_frontend else None,
        # one pretraining per seed, whatever the fraction (learning.phase_cache)
        phase_cache=str(phase_cache_dir(run_dir.parent)) if info(spec.model).pretrains else None,
    )
    return override(grid, values)


def phase_cache_dir(runs_dir: Path) -> Path:
    """Where the grid keeps the label-free phases its runs share (``TrainConfig.phase_cache``)."""
    return runs_dir / "phases"


def frontend_dir(runs_dir: Path, seed: int) -> Path:
    """Where the grid keeps the geometry front-end of ``seed``: one per seed, shared by every
    model that reads it (``ModelInfo.frontend``) at every fraction."""
    return runs_dir / f"frontend_s{seed}"


def frontend_store(data: Path) -> Path:
    """The store the grid's geometry front-ends and -geo models train on: ``data``'s doors in
    the varied look (``--appearance varied``, docs/dataset.md), beside it as ``{data}_varied``.
    They are evaluated and deployed on ``data``'s test doors, as every model; the paper's models
    never see this store."""
    return data.with_name(f"{data.name}_varied")


def check_runs_dir(runs_dir: Path, record: dict[str, Any]) -> None:
    """Refuse a runs directory made for another dataset or other training options."""
    path = runs_dir / "grid.json"
    record = json.loads(json.dumps(record))  # as it is stored: tuples become lists
    if path.exists():
        previous = json.loads(path.read_text())
        if previous != record:
            raise ExperimentError(
                f"{runs_dir} holds runs made with {previous}, not {record}; "
                "choose another --out or --runs-dir"
            )
    else:
        write_json(path, record)
