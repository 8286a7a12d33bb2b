"""``python -m doors.show DIR [--split train] [--doors 8] --out sheet.png``: a contact sheet.

One row per door (or slider) of complete blocks: its images, its parameters and its actions'
rewards (:func:`doors.data.sheet.contact_sheet`).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.config_flags import add_flags, check_positive, from_flags
from doors.errors import DoorError

with needs_extra(__name__, "learning"):  # without it, python -m doors.show says so in one line
    from doors.data.sheet import contact_sheet
    from doors.data.store import SPLITS


@dataclass(frozen=True)
class ShowOptions:
    """The flags of ``python -m doors.show`` besides the store and ``--out``."""

    split: str = "train"
    doors: int = 8
    """how many doors (rows)"""
    start: int = 0
    """first door index"""

    def __post_init__(self) -> None:
        check_positive(self, "doors")


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.show",
        description="Draw a contact sheet of a door store: one row of images per door (or "
        "slider), annotated with its kind, its parameters and its actions' rewards.",
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
    )
    parser.add_argument("path", metavar="DIR", help="the store written by python -m doors.generate")
    add_flags(parser, ShowOptions(), choices={"split": SPLITS}, described={"split": ""})
    parser.add_argument(
        "--out", required=True, help="the image file to write (PNG, PDF, ...) (default: None)"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    options = from_flags(parser, args, ShowOptions)
    if options.start < 0:
        parser.fail(f"--start must be non-negative, got {options.start}")
    try:
        out = contact_sheet(args.path, options.split, options.doors, args.out, start=options.start)
    except (DoorError, OSError) as error:
        parser.fail(str(error))
    print(out)
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
