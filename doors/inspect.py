"""``python -m doors.inspect DIR [--json] [--verify]``: what a door store holds, and whether it
is whole.

Prints the report of :func:`doors.data.inspection.inspect_store` (counts, shapes, reward
statistics, parameter ranges, an integrity check naming every missing array and incomplete
block); ``--verify`` also decodes every chunk and recomputes every block's digest, naming each
damaged block. Exit status 0 when the store is complete (and, with ``--verify``, whole), 1 when
it is not, 2 when ``DIR`` is not a door store.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass

from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.config_flags import add_flags, check_positive, from_flags
from doors.errors import DoorError

with needs_extra(__name__, "data"):  # without it, python -m doors.inspect says so in one line
    from doors.data.inspection import format_report, inspect_store


@dataclass(frozen=True)
class InspectOptions:
    """The flags of ``python -m doors.inspect``."""

    json: bool = False
    """print the report as JSON"""
    verify: bool = False
    """decode every chunk and recompute every block's digest (exit 1 if any is damaged)"""
    workers: int = 1
    """processes that verify blocks (default 1)"""

    def __post_init__(self) -> None:
        check_positive(self, "workers")


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.inspect",
        description="Summarise a door store and check that it is complete (exit 1 if not).",
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
    )
    parser.add_argument("path", metavar="DIR", help="the store written by python -m doors.generate")
    add_flags(
        parser,
        InspectOptions(),
        switches=["json", "verify"],
        described={"json": "False", "verify": "False"},
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    options = from_flags(parser, args, InspectOptions)
    try:
        report = inspect_store(
            args.path, options.verify, options.workers, progress=not options.json
        )
    except DoorError as error:  # DatasetError: not a store, another schema
        parser.fail(str(error))
    print(json.dumps(report, indent=2) if options.json else format_report(report))
    return 0 if report["whole"] else 1


if __name__ == "__main__":
    run_cli(main, "data")
