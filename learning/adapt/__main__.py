"""``python -m learning.adapt``: the deployment's command line, a thin parser over
:func:`learning.adapt.store.adapt_run_dir` (flags from :class:`~learning.adapt.AdaptConfig`)."""

from __future__ import annotations

import argparse
from pathlib import Path

import planning
from doors import engine as engines
from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.config_flags import add_flags, given_values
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
    parser.add_argument("--data", default="data/doors", help="dataset store (default: %(default)s)")
    parser.add_argument(
        "--strategy",
        nargs="+",
        choices=STRATEGIES,
        default=list(STRATEGIES),
        help="one or more strategies (default: all)",
    )
    add_flags(
        parser,
        DEFAULTS,
        choices={"residual": RESIDUALS, "executor": tuple(EXECUTORS), "renderer": RENDERERS},
    )
    add_flags(parser, DEFAULTS.kernel, prefix="gp")
    parser.add_argument("--max-doors", type=int, help="use only the first N test doors")
    parser.add_argument("--images-per-door", type=int, help="default: the run's")
    parser.add_argument("--preset", help="action-space preset (default: the doors')")
    parser.add_argument("--out", help="output directory (default: RUN/adapt)")
    parser.add_argument(
        "--optimum-cache",
        default=DEFAULT_OPTIMUM_CACHE,
        help="where each door's optimum under an --executor engine is cached "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=1,
        help="processes (or Ray CPUs) that sweep the doors' optima under an --executor "
        "engine; the deployment itself runs here (default: %(default)s)",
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
    for flag in ("max_doors", "images_per_door", "workers"):
        value = getattr(args, flag)
        if value is not None and value < 1:
            parser.error(f"--{flag.replace('_', '-')} must be positive, got {value}")
    engines.check_arguments(parser, args)
    out = Path(args.out) if args.out else Path(args.run) / "adapt"
    with engines.make_engine(args.engine, args.workers, args.ray_address) as engine:
        result = adapt_run_dir(
            args.run,
            args.data,
            out,
            args.strategy,
            config,
            preset=args.preset,
            max_doors=args.max_doors,
            images_per_door=args.images_per_door,
            optimum_cache=args.optimum_cache,
            progress=True,
            engine=engine,
        )
    print(adapt_table(result))
    print(f"-> {out / 'adapt.json'}, {out / 'adapt.png'}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
