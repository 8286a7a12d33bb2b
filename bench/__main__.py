"""``python -m bench``: run every stage's benchmark and rewrite the tables of docs/benchmarks.md.

python -m bench --quick                      # a few minutes
python -m bench                              # full sizes
python -m bench --only rewards,render        # some stages; the others' figures are kept

Writes the figures as JSON (``--out``) and regenerates the part of the Markdown file between
``<!-- bench:begin -->`` and ``<!-- bench:end -->`` (``--markdown``), keeping the rest. By default
these are the tracked docs/benchmarks.json and docs/benchmarks.md; ``--out FILE`` alone puts
both beside FILE (FILE and FILE with ``.md``) and leaves the tracked docs alone. With
``--only``, the stages not run keep the figures of the previous JSON record. Stages and what they
measure: bench/_stages.py; how: bench/_measure.py.
"""

from __future__ import annotations

import dataclasses
import shlex
import sys
import tempfile
from pathlib import Path
from typing import Any

from doors.cli import ArgumentParser, needs_extra, run_cli

with needs_extra(__name__, "data"):  # the stages that need more skip themselves
    from tqdm import tqdm

from bench._measure import machine, now
from bench._report import load_record, write_markdown, write_record
from bench._stages import FULL, QUICK, STAGES, Sizes, run_stage


def run(
    names: list[str],
    sizes: Sizes,
    mode: str,
    out: str | Path,
    markdown: str | Path,
    command: str,
    progress: bool = False,
) -> dict[str, Any]:
    """Run the stages ``names`` at ``sizes``, write the JSON record and the Markdown tables.

    Stages not in ``names`` keep their entry of the previous record at ``out``, if any.
    Returns the record.
    """
    previous = load_record(out) or {}
    stages = dict(previous.get("stages", {}))
    info = machine()
    with tempfile.TemporaryDirectory(prefix="bench-") as workdir:
        for name in tqdm(names, desc="stages", unit="stage", disable=not progress):
            started = now()
            result = run_stage(name, sizes, Path(workdir))
            stages[name] = {
                "title": result.title,
                "skipped": result.skipped,
                "seconds": result.seconds,
                "load": list(result.load),
                "mode": mode,
                "command": command,
                "date": started,
                "figures": [dataclasses.asdict(f) for f in result.figures],
            }
    record = {
        "command": command,
        "mode": mode,
        "machine": info,
        "sizes": dataclasses.asdict(sizes),
        "stages": {name: stages[name] for name in STAGES if name in stages},
    }
    write_record(out, record)
    write_markdown(markdown, record)
    return record


DEFAULT_OUT = "docs/benchmarks.json"
DEFAULT_MARKDOWN = "docs/benchmarks.md"


def output_paths(out: str | None, markdown: str | None) -> tuple[Path, Path]:
    """Where the JSON record and the Markdown tables go: the tracked docs by default; with
    ``--out`` alone, both beside it, so a run elsewhere never rewrites the tracked report."""
    record = Path(out or DEFAULT_OUT)
    if markdown:
        report = Path(markdown)
    else:
        report = record.with_suffix(".md") if out else Path(DEFAULT_MARKDOWN)
    return record, report


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m bench",
        description="Benchmark every stage (URDF, kinematics, rewards vs PyBullet, rendering, "
        "generation with 1 and 2 workers, training) and rewrite the generated tables of the "
        "Markdown report.",
    )
    parser.add_argument("--quick", action="store_true", help="small sizes: a few minutes")
    parser.add_argument(
        "--out",
        help=f"JSON record of the figures (default: {DEFAULT_OUT}); given alone, the Markdown "
        "tables go beside it (same name, .md) and the tracked docs are left alone",
    )
    parser.add_argument(
        "--markdown", help=f"report to update (default: {DEFAULT_MARKDOWN}, or beside --out)"
    )
    parser.add_argument(
        "--only", metavar="STAGES", help=f"comma-separated subset of: {', '.join(STAGES)}"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    names = list(STAGES)
    if args.only is not None:
        names = [n.strip() for n in args.only.split(",") if n.strip()]
        unknown = [n for n in names if n not in STAGES]
        if unknown or not names:
            parser.error(f"--only: unknown stage {', '.join(unknown) or '(none given)'}; "
                         f"expected some of {', '.join(STAGES)}")  # fmt: skip
    out, markdown = output_paths(args.out, args.markdown)
    if out.resolve() == markdown.resolve():
        parser.error(f"--out and --markdown name the same file {out}")
    for option, value in (("--out", out), ("--markdown", markdown)):
        if not value.resolve().parent.is_dir():
            parser.error(f"{option}: the directory of {value} does not exist")
    command = "python -m bench " + shlex.join(sys.argv[1:] if argv is None else argv)
    record = run(
        names, QUICK if args.quick else FULL, "quick" if args.quick else "full",
        out, markdown, command.strip(), progress=True,
    )  # fmt: skip
    for name in names:
        stage = record["stages"][name]
        if stage["skipped"]:
            print(f"{stage['title']}: skipped ({stage['skipped']})")
            continue
        for f in stage["figures"]:
            print(f"{stage['title']}: {f['name']} = {f['value']:.4g} {f['unit']}")
    print(f"wrote {out} and the generated tables of {markdown}")
    return 0


if __name__ == "__main__":
    run_cli(main, "data")
