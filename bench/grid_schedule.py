"""How long a grid would take on more cores, from the runs' own measured times.

``python -m bench.grid_schedule [--runs-dir docs/results/runs] [--cores 2 4 8 16 32 64]``
replays the grid's schedule (``learning.experiments``: runs started in the grid's order as a
core frees up, one one-thread run per core, as ``--jobs`` and ``--engine ray`` do) over each
committed run's training and evaluation seconds (``summary.json``'s ``train_seconds``,
``metrics.json``'s ``eval_seconds``) plus, for an adapting run, its adaptive deployment's
(``adapt.json``'s ``seconds``, beside ``--runs-dir`` in ``adapt/``), which the grid runs in the
run's task right after it.

An estimate, not a measurement: it assumes cores as fast as those the runs were timed on, and
that a run's time does not depend on what runs beside it.
"""

from __future__ import annotations

import argparse
import heapq
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from doors.cli import needs_extra, options_parser, run_cli
from doors.config_flags import check_positive, from_flags

with needs_extra(__name__, "learning"):  # the grid's order is learning.experiments'
    from learning.experiments import RunSpec, plan_grid, run_seconds
    from learning.registry import models


def grid_seconds(runs_dir: Path) -> dict[str, float]:
    """Each evaluated run's training plus evaluation time [s], by run name, with its adaptive
    deployment's (``RUNS/../adapt/{run}/adapt.json``) where it has one."""
    runs = sorted(path.parent for path in runs_dir.glob("*/metrics.json"))
    deployed = deployment_seconds(runs_dir)
    return {run.name: run_seconds(run) + deployed.get(run.name, 0.0) for run in runs}


def deployment_seconds(runs_dir: Path) -> dict[str, float]:
    """Each adaptive deployment's time [s] beside ``runs_dir`` (``adapt/{run}/adapt.json``'s
    ``seconds``), by run name."""
    return {
        path.parent.name: json.loads(path.read_text()).get("seconds", 0.0)
        for path in sorted((runs_dir.parent / "adapt").glob("*/adapt.json"))
    }


def grid_order(names: Sequence[str]) -> list[str]:
    """The runs in the order ``learning.experiments.plan_grid`` starts them, planned from the
    runs' own models, fractions, seeds and images."""
    specs = [RunSpec.from_name(name) for name in names]
    main_images = max(spec.images_per_door for spec in specs)
    planned = plan_grid(
        [model for model in models() if any(spec.model == model for spec in specs)],
        sorted({spec.labeled for spec in specs}),
        sorted({spec.seed for spec in specs if spec.images_per_door == main_images}),
        sorted({spec.images_per_door for spec in specs}),
        main_images,
        sorted({spec.seed for spec in specs if spec.images_per_door != main_images}),
    )
    present = set(names)
    return [spec.name for spec in planned if spec.name in present]


def makespan(durations: Sequence[float], cores: int) -> float:
    """Wall time of running ``durations`` in order, each on the first core to free up."""
    free = [0.0] * cores
    for duration in durations:
        heapq.heappush(free, heapq.heappop(free) + duration)
    return max(free)


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.grid_schedule``."""

    runs_dir: str = "docs/results/runs"
    """evaluated runs"""
    cores: tuple[int, ...] = (2, 4, 8, 16, 32, 64)
    """core counts to estimate"""

    def __post_init__(self) -> None:
        check_positive(self, "cores")


def build_parser() -> argparse.ArgumentParser:
    parser = options_parser(
        Options(),
        prog="python -m bench.grid_schedule",
        description="Estimate a grid's wall time on more cores from its runs' measured times.",
        described={"cores": "[2, 4, 8, 16, 32, 64]"},
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = from_flags(parser, parser.parse_args(argv), Options)
    runs_dir = Path(args.runs_dir)
    seconds = grid_seconds(runs_dir)
    if not seconds:
        parser.error(f"no evaluated runs (metrics.json beside summary.json) under {runs_dir}")
    durations = [seconds[name] for name in grid_order(list(seconds))]
    deployed = deployment_seconds(runs_dir)
    print(f"{len(durations)} runs, {sum(durations) / 3600:.2f} h of one-thread run time, with")
    print(f"{len(deployed)} adaptive deployments of {sum(deployed.values()):.0f} s in their runs\n")
    print("| cores | grid |")
    print("|---|---|")
    for cores in args.cores:
        print(f"| {cores} | {makespan(durations, cores) / 60:.0f} min |")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
