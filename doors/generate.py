"""``python -m doors.generate``: write (or complete, or repair) a door store.

The command line of :mod:`doors.data.generation`, where the generator is; ``--n 8000`` writes
the paper's dataset. The schema is in docs/conventions.md, the image distribution, resuming,
repairing and cluster use in docs/dataset.md.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from doors import engine as engines
from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.config_flags import add_flags, check_positive, from_flags, given_values
from doors.errors import DoorError, InvalidConfig, UnknownPreset
from doors.mechanism import MECHANISMS
from doors.params import PRESETS

with needs_extra(__name__, "data"):  # without it, python -m doors.generate says so in one line
    from doors.data.channels import CHANNELS
    from doors.data.generation import generate
    from doors.data.store import APPEARANCES, SHADINGS, GenerateConfig, open_store, read_config


@dataclass(frozen=True)
class GenerateOptions:
    """The flags of ``python -m doors.generate`` besides the store's configuration
    (:class:`GenerateConfig`): where it goes, and how the work is done."""

    out: str = "data/doors"
    """the store's directory"""
    workers: int | str = "auto"
    """worker processes, or 'auto' for one per available CPU"""
    max_blocks: int | None = None
    """stop after writing this many blocks (complete later with --resume)"""
    no_progress: bool = False
    """no progress bar"""
    resume: bool = False
    """complete an interrupted store (or create it if missing)"""
    overwrite: bool = False
    """replace an existing store"""
    repair: bool = False
    """with --resume: verify every block (doors.inspect --verify) and regenerate the damaged
    ones, bit for bit; the configuration is the store's own"""

    def __post_init__(self) -> None:
        if self.workers != "auto":
            try:
                object.__setattr__(self, "workers", int(self.workers))
            except ValueError:
                raise ValueError(
                    f"workers must be a positive integer or 'auto', got {self.workers!r}"
                ) from None
            check_positive(self, "workers")
        check_positive(self, "max_blocks")


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.generate",
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
        description="Generate the door dataset (images, actions, rewards) as a zarr v3 store. "
        "Schema: docs/conventions.md; distribution, resuming, clusters: docs/dataset.md.",
    )
    options = GenerateOptions()
    add_flags(parser, options, only=["out"])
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
    add_flags(parser, options, only=["workers", "max_blocks"], types={"workers": str})
    engines.add_arguments(parser, "--workers")
    add_flags(parser, options, only=["no_progress"], switches=["no_progress"])
    mode = parser.add_mutually_exclusive_group()
    add_flags(mode, options, only=["resume", "overwrite"], switches=["resume", "overwrite"])
    add_flags(parser, options, only=["repair"], switches=["repair"])
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    options = from_flags(parser, args, GenerateOptions)
    engines.check_arguments(parser, args)
    try:
        config = GenerateConfig(**given_values(args, GenerateConfig))
    except (InvalidConfig, UnknownPreset) as error:
        parser.fail(f"--{error.field.replace('_', '-')}: {error.reason}")
    path = Path(options.out)
    if options.repair and not options.resume:
        parser.fail("--repair needs --resume (it mends an existing store)")
    try:
        if options.repair:  # mend the store as it was generated, whatever the other flags say
            config = read_config(open_store(path))
        summary = generate(
            path,
            config,
            workers=options.workers,
            resume=options.resume,
            overwrite=options.overwrite,
            max_blocks=options.max_blocks,
            progress=not options.no_progress,
            repair=options.repair,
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
