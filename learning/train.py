"""Train one model: ``python -m learning.train [--model NAME] [--labeled 0.1] ...``, NAME any
model of learning.registry (``python -m learning.train --help`` lists them).

Run bare, it trains the SSNP at 10 % labeled on ``data/doors`` into ``runs/ssnp_k0.1_s0``.
A run directory holds ``config.json``, ``metrics.jsonl`` (one line per epoch), ``last.pt`` and
``best.pt`` (checkpoint dicts: model, optimizer, epoch, config, ...) and, written last,
``summary.json``. ``--resume`` continues from ``last.pt`` (and starts afresh if there is none);
an existing run without ``--resume`` or ``--overwrite`` is an error.

The training harness is learning.training: the phases and schedules
(:mod:`learning.training.schedule`), the step budget (:mod:`~learning.training.budget`), the
checks before a run (:mod:`~learning.training.plan`), the epoch loop
(:mod:`~learning.training.loop`) and the run directory's files
(:mod:`~learning.training.run_dir`). This module is the command line over them and
:func:`train`, the one call that does it all.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Collection
from pathlib import Path
from typing import Any

from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.config_flags import add_flags, given_values
from learning.errors import LearningError

with needs_extra(__name__, "learning"):  # without it, python -m learning.train says so
    from doors.errors import DatasetError
    from learning.config import ModelConfig, TrainConfig, choices, override, special_defaults
    from learning.training.loop import execute
    from learning.training.plan import Plan, prepare

__all__ = ["Plan", "build_parser", "config_from_args", "execute", "main", "prepare", "train"]


def train(
    cfg: TrainConfig, resume: bool = False, overwrite: bool = False, progress: bool = True
) -> Path:
    """Train as configured and return the run directory (see the module docstring)."""
    return execute(prepare(cfg, resume, overwrite), progress)


PROG = "python -m learning.train"


def build_parser() -> ArgumentParser:
    """The CLI: one flag per field of TrainConfig and of its ModelConfig (:func:`config_flags`),
    then ``--resume``, ``--overwrite`` and ``--quiet``."""
    p = ArgumentParser(
        prog=PROG,
        formatter_class=argparse.HelpFormatter,  # the help strings name the configs' defaults
        description="Train the SSNP, a baseline (np, ns) or a reference (oracle, probe) on a "
        "door store; see docs/learning.md. Every option is a field of learning.config's "
        "TrainConfig or ModelConfig.",
    )
    config_flags(p.add_argument_group("training (TrainConfig)"), TrainConfig())
    config_flags(p.add_argument_group("model (ModelConfig)"), ModelConfig())
    group = p.add_mutually_exclusive_group()
    group.add_argument("--resume", action="store_true", help="continue from RUN/last.pt")
    group.add_argument("--overwrite", action="store_true", help="replace an existing run")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def config_flags(
    parser: argparse._ActionsContainer, defaults: Any, only: Collection[str] | None = None
) -> None:
    """``--field-name`` for every field of the config dataclass ``defaults`` (or the fields
    in ``only``), by :func:`doors.config_flags.add_flags`, with the fields' fixed choices
    and the defaults stated in words (learning.config's ``choices``, ``special_defaults``)."""
    add_flags(parser, defaults, only=only, choices=choices(), described=special_defaults())


def explicit_values(args: argparse.Namespace) -> dict[str, Any]:
    """The configuration fields set by flags (of TrainConfig and ModelConfig alike)."""
    return given_values(args, TrainConfig, ModelConfig)


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    """The TrainConfig of parsed flags; with --resume, the saved run's config with the flags
    given explicitly applied on top."""
    values = explicit_values(args)
    cfg = override(TrainConfig(), values)
    saved_path = Path(cfg.run_dir) / "config.json"
    if args.resume and saved_path.is_file():
        cfg = override(TrainConfig.from_dict(json.loads(saved_path.read_text())), values)
    return cfg


# DatasetError: a damaged store (the run resumes from its last epoch once it is mended)
@reports_errors(PROG, LearningError, DatasetError)
def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit status (2: bad configuration or data, nothing more
    done; 1: training failed, ``TrainingError``)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    plan = prepare(config_from_args(args), resume=args.resume, overwrite=args.overwrite)
    out = execute(plan, progress=not args.quiet)
    print(f"trained {plan.cfg.model} into {out}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
