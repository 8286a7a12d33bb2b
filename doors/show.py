"""``python -m doors.show DIR [--split train] [--doors 8] --out sheet.png``: a contact sheet.

One row per door (or slider) of complete blocks: its images, its parameters and its actions'
rewards (:func:`doors.data.sheet.contact_sheet`).
"""

from __future__ import annotations

from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.errors import DoorError

with needs_extra(__name__, "learning"):  # without it, python -m doors.show says so in one line
    from doors.data.sheet import contact_sheet
    from doors.data.store import SPLITS


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m doors.show",
        description="Draw a contact sheet of a door store: one row of images per door (or "
        "slider), annotated with its kind, its parameters and its actions' rewards.",
    )
    parser.add_argument("path", metavar="DIR", help="the store written by python -m doors.generate")
    parser.add_argument("--split", choices=SPLITS, default="train")
    parser.add_argument("--doors", type=int, default=8, help="how many doors (rows)")
    parser.add_argument("--start", type=int, default=0, help="first door index")
    parser.add_argument("--out", required=True, help="the image file to write (PNG, PDF, ...)")
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.doors < 1:
        parser.fail(f"--doors must be at least 1, got {args.doors}")
    if args.start < 0:
        parser.fail(f"--start must be non-negative, got {args.start}")
    try:
        out = contact_sheet(args.path, args.split, args.doors, args.out, start=args.start)
    except (DoorError, OSError) as error:
        parser.fail(str(error))
    print(out)
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
