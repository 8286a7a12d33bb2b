"""``python -m learning.report --runs-dir RUNS --out DIR [--adapt-dir DIR]``: the report again
from evaluated runs (``learning.experiments`` writes it itself after the grid)."""

from __future__ import annotations

import argparse
from pathlib import Path

from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from learning.errors import ReportError
from learning.report import load_results, write_report

with needs_extra(__name__, "learning"):  # without it, python -m learning.report says so
    import matplotlib  # noqa: F401  (the figures' library, imported where they are drawn)

    from learning.report.adapt import load_adapt_section

PROG = "python -m learning.report"


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog=PROG,
        description="Figures, claims table, report.md and summary.json from evaluated runs "
        "(learning.experiments writes them itself; this regenerates them).",
    )
    parser.add_argument("--runs-dir", required=True, help="directory holding the run directories")
    parser.add_argument("--out", required=True, help="report directory")
    parser.add_argument(
        "--adapt-dir", help="directory of learning.adapt outputs to include (default: OUT/adapt)"
    )
    return parser


@reports_errors(PROG, ReportError)
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    adapt_dir = Path(args.adapt_dir) if args.adapt_dir else Path(args.out) / "adapt"
    section, numbers = load_adapt_section(adapt_dir, Path(args.out))
    try:
        write_report(
            load_results(args.runs_dir), args.out, adapt_section=section, adapt_summary=numbers
        )
    except ReportError as exc:
        raise ReportError(f"{exc} under {args.runs_dir}") from exc
    print(f"report -> {Path(args.out) / 'report.md'}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
