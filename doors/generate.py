"""``python -m doors.generate``: write (or complete, or repair) a door store.

The command line of :mod:`doors.data.generation`, where the generator is; ``--n 8000`` writes
the paper's dataset. The schema is in docs/conventions.md, the image distribution, resuming,
repairing and cluster use in docs/dataset.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from doors import engine as engines
from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.config_flags import add_flags, given_values
from doors.errors import DoorError, InvalidConfig, UnknownPreset
from doors.mechanism import MECHANISMS
from doors.params import PRESETS

with needs_extra(__name__, "data"):  # without it, python -m doors.generate says so in one line
    from doors.data.channels import CHANNELS
    from doors.data.generation import generate
    from doors.data.store import APPEARANCES, SHADINGS, GenerateConfig, open_store, read_config


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.generate",
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
        description="Generate the door dataset (images, actions, rewards) as a zarr v3 store. "
        "Schema: docs/conventions.md; distribution, resuming, clusters: docs/dataset.md.",
    )
    parser.add_argument(
        "--out", default="data/doors", help="the store's directory (default: %(default)s)"
    )
    add_flags(
        parser,
        GenerateConfig(),
        choices={
            "shading": SHADINGS,
            "appearance": APPEARANCES,
            "preset": tuple(PRESETS),
            "channels": CHANNELS,
            "mechanisms": MECHANISMS,
        },
    )
    parser.add_argument(
        "--workers",
        default="auto",
        help="worker processes, or 'auto' for one per available CPU (default: %(default)s)",
    )
    parser.add_argument(
        "--max-blocks",
        type=int,
        default=None,
        help="stop after writing this many blocks (complete later with --resume)",
    )
    engines.add_arguments(parser, "--workers")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument(
        "--resume",
        action="store_true",
        help="complete an interrupted store (or create it if missing)",
    )
    mode.add_argument("--overwrite", action="store_true", help="replace an existing store")
    parser.add_argument(
        "--repair",
        action="store_true",
        help="with --resume: verify every block (doors.inspect --verify) and regenerate the "
        "damaged ones, bit for bit; the configuration is the store's own",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.workers != "auto":
        try:
            args.workers = int(args.workers)
        except ValueError:
            parser.fail(f"--workers must be a positive integer or 'auto', got {args.workers!r}")
        if args.workers < 1:
            parser.fail(f"--workers must be at least 1, got {args.workers}")
    if args.max_blocks is not None and args.max_blocks < 1:
        parser.fail(f"--max-blocks must be at least 1, got {args.max_blocks}")
    engines.check_arguments(parser, args)
    try:
        config = GenerateConfig(**given_values(args, GenerateConfig))
    except (InvalidConfig, UnknownPreset) as error:
        parser.fail(f"--{error.field.replace('_', '-')}: {error.reason}")
    path = Path(args.out)
    if args.repair and not args.resume:
        parser.fail("--repair needs --resume (it mends an existing store)")
    try:
        if args.repair:  # mend the store as it was generated, whatever the other flags say
            config = read_config(open_store(path))
        summary = generate(
            path,
            config,
            workers=args.workers,
            resume=args.resume,
            overwrite=args.overwrite,
            max_blocks=args.max_blocks,
            progress=not args.no_progress,
            repair=args.repair,
            engine=args.engine,
            address=args.ray_address,
        )
    except (DoorError, OSError) as error:
        parser.fail(str(error))
    except KeyboardInterrupt:
        sys.stderr.write(f"interrupted; complete {path} with --resume\n")
        return 130
    print(summary.line(path))
    return 0


if __name__ == "__main__":
    run_cli(main, "data")
