"""``python -m learning.frontend``: train the geometry front-end and write its report."""

from __future__ import annotations

import argparse

from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.config_flags import add_flags, given_values
from learning.errors import LearningError

with needs_extra(__name__, "learning"):
    from doors.errors import DatasetError
    from learning.frontend.train import FrontEndConfig, train_frontend


def build_parser() -> ArgumentParser:
    p = ArgumentParser(
        prog="python -m learning.frontend",
        formatter_class=argparse.HelpFormatter,  # the help strings name the config's defaults
        description="Train the geometry front-end (keypoint heatmaps, then a set head that reads "
        "the door's geometry) on the renderer's labels of a door store's training doors, and "
        "report its keypoint and geometry errors on the test doors; see docs/learning.md.",
    )
    add_flags(
        p.add_argument_group("front-end (FrontEndConfig)"),
        FrontEndConfig(),
        described={"out": "runs/frontend_s{seed}"},
    )
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--resume", action="store_true", help="finish an interrupted front-end (from partial.pt)"
    )
    group.add_argument("--overwrite", action="store_true", help="replace an existing front-end")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        cfg = FrontEndConfig(**given_values(args, FrontEndConfig))
        out = train_frontend(
            cfg, resume=args.resume, overwrite=args.overwrite, progress=not args.quiet
        )
    except (LearningError, DatasetError) as err:
        parser.fail(str(err))
    print(f"trained the geometry front-end into {out} (report: {out}/report.md)")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
