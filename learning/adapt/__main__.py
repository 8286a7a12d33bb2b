"""``python -m learning.adapt``: the deployment's command line, a thin parser over
:func:`learning.adapt.store.adapt_run_dir` (flags from :class:`~learning.adapt.AdaptConfig`)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import planning
from doors import engine as engines
from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.config_flags import add_flags, check_positive, from_flags, given_values
from doors.errors import DoorError
from learning.errors import LearningError

with needs_extra(__name__, "learning"):  # without it, python -m learning.adapt says so
    from learning.adapt.config import DEFAULTS, RENDERERS, RESIDUALS, AdaptConfig
    from learning.adapt.store import DEFAULT_OPTIMUM_CACHE, adapt_run_dir
    from learning.report.adapt import adapt_table
    from learning.residual_gp import Kernel
    from learning.strategies import STRATEGIES
    from planning.executors import EXECUTORS

PROG = "python -m learning.adapt"


@dataclass(frozen=True)
class AdaptOptions:
    """The flags of ``python -m learning.adapt`` besides ``--run`` and the deployment's own
    (:class:`AdaptConfig`, the kernel's ``--gp-field``): what to deploy on and where it goes."""

    data: str = "data/doors"
    """dataset store"""
    strategy: tuple[str, ...] = tuple(STRATEGIES)
    """one or more strategies"""
    max_doors: int | None = None
    """use only the first N test doors"""
    images_per_door: int | None = None
    """default: the run's"""
    preset: str | None = None
    """action-space preset"""
    out: str | None = None
    """output directory"""
    optimum_cache: str = DEFAULT_OPTIMUM_CACHE
    """where each door's optimum under an --executor engine is cached"""
    workers: int = 1
    """processes (or Ray CPUs) that sweep the doors' optima under an --executor engine; the
    deployment itself runs here"""

    def __post_init__(self) -> None:
        check_positive(self, "max_doors", "images_per_door", "workers")


OPTIONS = AdaptOptions()


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog=PROG,
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
        description="Adaptive deployment on the test doors: choose, execute in the simulator, "
        "add to the context; per-step regret, cumulative reward and the median interactions "
        f"to regret < {DEFAULTS.threshold} (capped at {DEFAULTS.cap}) of each strategy, "
        "plotted together.",
    )
    parser.add_argument("--run", required=True, help="run directory written by learning.train")
    add_flags(
        parser,
        OPTIONS,
        only=["data", "strategy"],
        choices={"strategy": STRATEGIES},
        described={"strategy": "all"},
    )
    add_flags(
        parser,
        DEFAULTS,
        choices={"residual": RESIDUALS, "executor": tuple(EXECUTORS), "renderer": RENDERERS},
    )
    add_flags(parser, DEFAULTS.kernel, prefix="gp")
    add_flags(
        parser,
        OPTIONS,
        only=["max_doors", "images_per_door", "preset", "out", "optimum_cache", "workers"],
        described={"preset": "the doors'", "out": "RUN/adapt"},
    )
    engines.add_arguments(parser, "--workers")
    return parser


def config_from_args(parser: argparse.ArgumentParser, args: argparse.Namespace) -> AdaptConfig:
    """The :class:`AdaptConfig` of the flags given (the defaults for the others); a bad value
    is the parser's one-line error."""
    try:
        kernel = Kernel(**given_values(args, Kernel, prefix="gp"))
        return AdaptConfig(**given_values(args, AdaptConfig), kernel=kernel)
    except LearningError as exc:  # ConfigError, and the kernel's InputError
        parser.error(str(exc))


# DoorError: a damaged store, an unknown --preset (doors.errors.UnknownPreset)
@reports_errors(PROG, LearningError, DoorError, planning.PlanningError)
def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    config = config_from_args(parser, args)
    options = from_flags(parser, args, AdaptOptions)
    engines.check_arguments(parser, args)
    out = Path(options.out) if options.out else Path(args.run) / "adapt"
    with engines.make_engine(args.engine, options.workers, args.ray_address) as engine:
        result = adapt_run_dir(
            args.run,
            options.data,
            out,
            list(options.strategy),
            config,
            preset=options.preset,
            max_doors=options.max_doors,
            images_per_door=options.images_per_door,
            optimum_cache=options.optimum_cache,
            progress=True,
            engine=engine,
        )
    print(adapt_table(result))
    print(f"-> {out / 'adapt.json'}, {out / 'adapt.png'}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
