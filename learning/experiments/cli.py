"""``python -m learning.experiments``: the flags, checked, into an :class:`Experiment`, run."""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from doors import engine as engines
from doors.cli import ArgumentParser, reports_errors
from doors.config_flags import add_flags, flag_message, given_values
from doors.data.store import array_shape, open_test_split
from doors.errors import DatasetError, EngineError
from learning import adapt, evaluate, report
from learning.config import DEFAULT_FINETUNE_EPOCHS, TrainConfig, override
from learning.errors import ConfigError, LearningError
from learning.experiments.config import (
    ADAPT_FIELDS,
    DEMO,
    DEMO_GENERATE,
    GRID_FIELDS,
    GRID_FLAGS,
    PAPER,
    SHARED_FIELDS,
    GridConfig,
    RunSpec,
)
from learning.experiments.deploy import Deployment
from learning.experiments.grid import Experiment, grid_engine, run_experiment
from learning.experiments.plan import plan_grid
from learning.experiments.run import RunSteps
from learning.registry import grid_models, info, models

PROG = "python -m learning.experiments"


def _words(value: Any) -> str:
    return " ".join(map(str, value)) if isinstance(value, tuple) else str(value)


def build_parser() -> ArgumentParser:
    from learning import train

    parser = ArgumentParser(
        prog=PROG,
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
        description="Train and evaluate the paper's grid (skipping complete runs), run the "
        "adaptive deployment loop, and write report.md, summary.json and the figures.",
    )
    parser.add_argument(
        "--demo",
        action="store_true",
        help="the demo's configuration (flags override): "
        + ", ".join(f"--{k.replace('_', '-')} {_words(v)}" for k, v in DEMO.changes().items())
        + f", on the store of `{DEMO_GENERATE}`",
    )
    grid = GridConfig()
    described = {
        "models": str(list(grid.main_models())),
        "adapt_models": str(list(grid.deployed_models())),
        "runs_dir": "OUT/runs",
        "ablation_seeds": "the first of --seeds",
    }
    add_flags(
        parser,
        grid,
        only=GRID_FLAGS,
        choices={"models": models(), "adapt_models": models()},
        described=described,
    )
    engines.add_arguments(parser, "--jobs")
    group = parser.add_argument_group("passed to learning.train (quick runs)")
    length = group.add_mutually_exclusive_group()
    train.config_flags(length, TrainConfig(), only=["epochs"])
    add_flags(length, grid, only=["epoch_scale"])
    train.config_flags(group, TrainConfig(), only=[f for f in SHARED_FIELDS if f != "epochs"])
    group.add_argument(
        "--train-args",
        type=shlex.split,
        default="",
        help="further learning.train options (any TrainConfig or ModelConfig field but the "
        "grid's own), one quoted string",
    )
    ev = parser.add_argument_group("evaluation and adaptation")
    add_flags(
        ev,
        grid,
        only=["max_test_doors", "adapt_models", "adapt_doors"],
        choices={"adapt_models": models()},
        described=described,
        nargs={"adapt_models": "*"},
    )
    add_flags(ev, adapt.DEFAULTS, only=ADAPT_FIELDS, prefix="adapt")
    return parser


def grid_config(parser: ArgumentParser, args: argparse.Namespace) -> GridConfig:
    """The :class:`GridConfig` of the flags given, on :data:`DEMO` under ``--demo`` (else
    :data:`PAPER`); a bad value is the parser's one-line error."""
    base = DEMO if args.demo else PAPER
    given: dict[str, Any] = {  # argparse's lists as the fields' tuples
        name: tuple(value) if isinstance(value, list) else value
        for name, value in given_values(args, GridConfig).items()
    }
    if args.demo and args.epochs is not None:  # an explicit --epochs beats the demo's scale
        given["epoch_scale"] = None
    try:
        return replace(base, **given)
    except ConfigError as exc:
        parser.error(flag_message(exc))


def _validate(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """The shared learning.train flags, checked by TrainConfig now (it makes the runs later)."""
    try:
        override(TrainConfig(), given_values(args, TrainConfig, only=SHARED_FIELDS))
    except ConfigError as exc:
        parser.error(flag_message(exc))


def adapt_config(parser: ArgumentParser, args: argparse.Namespace) -> adapt.AdaptConfig:
    """The :class:`~learning.adapt.AdaptConfig` of the ``--adapt-*`` flags given; a bad value
    is the parser's one-line error."""
    try:
        return adapt.AdaptConfig(**given_values(args, adapt.AdaptConfig, prefix="adapt"))
    except LearningError as exc:
        parser.error(flag_message(exc, prefix="adapt"))


def train_options(args: argparse.Namespace, grid: GridConfig) -> dict[str, dict[str, Any]]:
    """Each model's configuration fields beyond the grid's (field -> value): the scaled
    epochs, then the shared flags and ``--train-args``."""
    from learning import train

    shared = given_values(args, TrainConfig, only=SHARED_FIELDS)
    extra = train.build_parser()
    extra.prog = "python -m learning.experiments --train-args"  # its errors name this flag
    values = train.explicit_values(extra.parse_args(args.train_args))
    grid_set = [name for name in GRID_FIELDS if name in values]
    if grid_set:
        flags = ", ".join(f"--{name.replace('_', '-')}" for name in grid_set)
        extra.fail(f"cannot set {flags}: the grid sets them for each run")
    shared.update(values)
    options = {}
    for model in dict.fromkeys([*grid_models(), *grid.main_models()]):
        scaled = {}
        if grid.epoch_scale is not None:
            scaled["epochs"] = max(1, round(grid.epoch_scale * info(model).epochs))
            if info(model).pretrains:  # a finetuning phase too
                scaled["finetune_epochs"] = max(
                    1, round(grid.epoch_scale * DEFAULT_FINETUNE_EPOCHS)
                )
        options[model] = {**scaled, **shared}
    return options


def parse_arguments(
    parser: ArgumentParser, argv: list[str]
) -> tuple[argparse.Namespace, GridConfig]:
    """The flags and the grid's configuration (:func:`grid_config`); a one-line error (exit
    status 2) for a bad one."""
    args = parser.parse_args(argv)
    grid = grid_config(parser, args)
    _validate(parser, args)
    engines.check_arguments(parser, args)
    return args, grid


def stored_images(parser: ArgumentParser, grid: GridConfig, data: Path) -> int:
    """The images per door the dataset stores; a one-line error if it cannot be read or if
    ``--images-per-door`` asks for more."""
    try:
        stored = array_shape(open_test_split(data), "images")[1]
    except DatasetError as exc:
        demo = grid.data == DEMO.data
        parser.error(f"{exc}; for the demo run `{DEMO_GENERATE}`" if demo else str(exc))
    too_many = [m for m in grid.images_per_door if m > stored]
    if too_many:
        parser.error(f"--images-per-door {too_many} exceed the {stored} images the dataset stores")
    return stored


def plan_experiment(
    parser: ArgumentParser, args: argparse.Namespace, grid: GridConfig, command: str
) -> Experiment:
    """The :class:`Experiment` the grid's configuration and the other flags ask for (one-line
    errors as :func:`stored_images` and :func:`train_options` give them)."""
    # Ray workers may start in another directory; local ones share this one, and the runs'
    # records keep the path as given (no machine's absolute path in committed files).
    data = Path(grid.data).resolve() if args.engine == "ray" else Path(grid.data)
    stored = stored_images(parser, grid, data)
    out = Path(grid.out)
    return Experiment(
        data=data,
        out=out,
        runs_dir=Path(grid.runs_dir) if grid.runs_dir else out / "runs",
        specs=plan_grid(
            grid.main_models(),
            grid.fractions,
            grid.seeds,
            grid.images_per_door,
            stored,
            grid.ablation_seeds or grid.seeds[:1],
        ),
        options=train_options(args, grid),
        eval_config=evaluate.EvaluateConfig(max_doors=grid.max_test_doors),
        adapt_specs=[
            RunSpec(model, min(grid.fractions), grid.seeds[0], stored)
            for model in grid.deployed_models()
        ],
        deployment=Deployment(adapt_config(parser, args), max_doors=grid.adapt_doors),
        command=command,
    )


# DatasetError: a damaged store; RunFailed and TaskFailed exit with 1, the others with 2
@reports_errors(PROG, LearningError, DatasetError, EngineError)
def main(
    argv: list[str] | None = None,
    steps: RunSteps | None = None,
    write_report: Callable[..., Any] = report.write_report,
) -> int:
    """The command line; returns the exit status: 0, 1 (a run failed), 2 (bad flags or data, a
    runs directory of other options) or 130 (interrupted). ``steps`` and ``write_report``:
    :func:`run_experiment`'s."""
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else argv
    args, grid = parse_arguments(parser, argv)
    plan = plan_experiment(parser, args, grid, f"{PROG} {shlex.join(argv)}")
    engine = grid_engine(grid.jobs, args.engine, args.ray_address, args.device)
    try:
        results = run_experiment(plan, engine, steps, write_report)
    except KeyboardInterrupt:  # finished runs are kept; an interrupted one resumes
        print(f"interrupted; run the same command again to resume {plan.runs_dir}", file=sys.stderr)
        return 130
    print(f"{len(results)} runs; report -> {plan.out / 'report.md'}")
    return 0
