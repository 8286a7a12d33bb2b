"""``python -m doors.inspect DIR [--json] [--verify]``: what a door store holds, and whether it
is whole.

Prints the report of :func:`doors.data.inspection.inspect_store` (counts, shapes, reward
statistics, parameter ranges, an integrity check naming every missing array and incomplete
block); ``--verify`` also decodes every chunk and recomputes every block's digest, naming each
damaged block. Exit status 0 when the store is complete (and, with ``--verify``, whole), 1 when
it is not, 2 when ``DIR`` is not a door store.
"""

from __future__ import annotations

import json

from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.errors import DoorError

with needs_extra(__name__, "data"):  # without it, python -m doors.inspect says so in one line
    from doors.data.inspection import format_report, inspect_store


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.inspect",
        description="Summarise a door store and check that it is complete (exit 1 if not).",
    )
    parser.add_argument("path", metavar="DIR", help="the store written by python -m doors.generate")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument(
        "--verify",
        action="store_true",
        help="decode every chunk and recompute every block's digest (exit 1 if any is damaged)",
    )
    parser.add_argument(
        "--workers", type=int, default=1, help="processes that verify blocks (default 1)"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.fail(f"--workers must be at least 1, got {args.workers}")
    try:
        report = inspect_store(args.path, args.verify, args.workers, progress=not args.json)
    except DoorError as error:  # DatasetError: not a store, another schema
        parser.fail(str(error))
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0 if report["whole"] else 1


if __name__ == "__main__":
    run_cli(main, "data")
