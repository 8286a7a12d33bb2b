"""The mechanism set's comparison: a grid on a store of doors and sliders beside the same models
on the doors-only record, judged per kind, with the deployments.

``python -m bench.mechanisms --runs RUNS --record RECORD [RECORD ...] [--baseline BASE]
[--adapt FILE ...] --out DIR``

RUNS and RECORD are runs directories of ``learning.experiments`` (each run's ``metrics.json``
and ``summary.json``): RUNS on a store with sliders (its ``metrics.json`` keeps each test item's
kind), RECORD on a store of doors (several: a model's runs are taken from the first that holds
it). At the labeled fraction ``--fraction`` and the images per
door ``--images``, it writes into DIR:

- ``mechanisms.md`` and ``mechanisms.json``:
  - each model's regret at x = 0 and x = ``--x`` per kind (mean over seeds), beside the
    record's on its doors;
  - per seed, the door regret on the mixed store minus the record's, at both x;
  - the paired intervals (by seed, 95 % t; ``learning.report.statistics``) of the questions
    the set asks per kind: ``ssnp`` against ``np`` at x = 0 (the paper's claim 1), and each
    ``-geo`` model against the ``oracle`` plus ``--oracle-margin``;
  - each model's training time summed over its seeds (``RunResult.spent_seconds``), on RUNS
    and on BASE (the doors-only grid's same runs trained on the same machine; the first RECORD
    if not given), and their ratio;
  - each deployment ``--adapt`` names (an ``adapt.json``): its model, executor and, per kind,
    the UCB solved share, median tries and the share of first tries of the kind's own
    primitive;
- ``mechanisms.png``: regret at x = 0 and x = ``--x`` of each model, per kind, with the record's.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from doors.atomic import save_figure, write_json, write_text
from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.errors import DoorError
from learning.registry import info, models
from learning.report.paper_claims import at, paired
from learning.report.results import RunResult, load_results
from learning.report.statistics import below

with needs_extra(__name__, "learning"):
    import matplotlib

PROG = "python -m bench.mechanisms"
STRATEGY = "ucb"
"""The deployments' strategy the tables report (learning.adapt's default)."""


def _runs(runs_dir: Path, fraction: float, images: int) -> dict[str, list[RunResult]]:
    """Each model's runs at ``fraction`` and ``images``, sorted by seed."""
    found: dict[str, list[RunResult]] = {}
    for run in load_results(runs_dir):
        if run.key[1:] == (fraction, images):
            found.setdefault(run.key[0], []).append(run)
    for group in found.values():
        group.sort(key=lambda r: int(r.metrics["seed"]))
    return found


def _mean_regret(runs: list[RunResult], x: int) -> float:
    return float(np.mean([r.metrics["regret"][x] for r in runs]))


def _seed_values(runs: list[RunResult], x: int) -> dict[int, float]:
    return {int(r.metrics["seed"]): float(r.metrics["regret"][x]) for r in runs}


def compare(
    runs_dir: Path,
    record_dirs: Sequence[Path],
    baseline_dir: Path | None,
    adapt_files: list[Path],
    fraction: float = 0.1,
    images: int = 10,
    x: int = 10,
    oracle_margin: float = 0.03,
) -> dict[str, Any]:
    """The numbers of ``mechanisms.json`` (the module docstring says which)."""
    mixed = _runs(runs_dir, fraction, images)
    if not mixed:
        raise DoorError(f"{runs_dir} holds no evaluated run at {fraction:g} labeled, m = {images}")
    kinds = mixed[next(iter(mixed))][0].kinds()
    if not kinds:
        raise DoorError(f"the runs in {runs_dir} were evaluated on a store of doors alone")
    record: dict[str, list[RunResult]] = {}
    for directory in record_dirs:
        for model, runs in _runs(directory, fraction, images).items():
            record.setdefault(model, runs)
    baseline = _runs(baseline_dir or record_dirs[0], fraction, images)
    ordered = [m for m in models() if m in mixed]
    by_kind = {k: {m: [r.for_kind(k) for r in mixed[m]] for m in ordered} for k in kinds}
    table: dict[str, Any] = {}
    for m in ordered:
        row: dict[str, Any] = {"seeds": [int(r.metrics["seed"]) for r in mixed[m]]}
        for k in kinds:
            row[k] = [_mean_regret(by_kind[k][m], i) for i in (0, x)]
        if m in record:
            row["record"] = [_mean_regret(record[m], i) for i in (0, x)]
            doors = [_seed_values(by_kind[kinds[0]][m], i) for i in (0, x)]
            theirs = [_seed_values(record[m], i) for i in (0, x)]
            row["door_minus_record"] = {
                str(seed): [doors[i][seed] - theirs[i][seed] for i in (0, 1)]
                for seed in sorted(doors[0].keys() & theirs[0].keys())
            }
        spent = sum(r.spent_seconds for r in mixed[m])
        row["train_seconds"] = spent
        if m in baseline:
            row["baseline_train_seconds"] = sum(r.spent_seconds for r in baseline[m])
        table[m] = row
    questions = []
    for k in kinds:
        for a, b, margin, what in _questions(ordered, oracle_margin):
            iv = paired(by_kind[k][a], by_kind[k][b], at("regret", 0))
            if iv is not None:
                questions.append(
                    {
                        "kind": k,
                        "question": what,
                        "interval": [iv.mean - margin, iv.low - margin, iv.high - margin],
                        "n": iv.n,
                        "units": iv.units,
                        "verdict": below(iv, margin),
                    }
                )
    shared = [m for m in ordered if "baseline_train_seconds" in table[m]]
    totals: dict[str, Any] = {
        "models": shared,
        "mixed_seconds": sum(table[m]["train_seconds"] for m in shared),
        "baseline_seconds": sum(table[m]["baseline_train_seconds"] for m in shared),
    }
    if totals["baseline_seconds"]:
        totals["ratio"] = totals["mixed_seconds"] / totals["baseline_seconds"]
    return {
        "runs": str(runs_dir),
        "record": [str(d) for d in record_dirs],
        "baseline": str(baseline_dir or record_dirs[0]),
        "fraction": fraction,
        "images_per_door": images,
        "x": x,
        "kinds": kinds,
        "models": table,
        "questions": questions,
        "train_time": totals,
        "deployments": [_deployment(path) for path in adapt_files],
    }


def _questions(ordered: list[str], oracle_margin: float) -> list[tuple[str, str, float, str]]:
    """(a, b, margin, statement): 'a's regret at x = 0 minus b's is below margin'."""
    asked = []
    if "ssnp" in ordered and "np" in ordered:
        asked.append(("ssnp", "np", 0.0, "ssnp below np at x = 0 (claim 1)"))
    for m in ordered:
        if info(m).frontend and "oracle" in ordered:
            asked.append((m, "oracle", oracle_margin, f"{m} at most oracle + {oracle_margin:g}"))
    return asked


def _deployment(path: Path) -> dict[str, Any]:
    result = json.loads(path.read_text())
    rows = {}
    for kind, strategies in result.get("by_kind", {}).items():
        s = strategies[STRATEGY]
        rows[kind] = {
            "solved": s["solved_fraction"],
            "median_tries": s["interactions_median"],
            "first_primitive_match": s["first_primitive_match"],
            "n_doors": s["n_doors"],
        }
    return {
        "file": str(path),
        "model": result["model"],
        "executor": result["executor"],
        "by_kind": rows,
    }


def markdown(result: dict[str, Any]) -> str:
    """``mechanisms.md``: the tables of :func:`compare`'s result."""
    kinds, x = result["kinds"], result["x"]
    lines = [
        f"# Doors and sliders beside the doors-only record: {100 * result['fraction']:g} % "
        f"labeled, {result['images_per_door']} images per door",
        "",
        f"Runs `{result['runs']}`; record {', '.join(f'`{d}`' for d in result['record'])}; "
        f"training-time baseline `{result['baseline']}`. Written by `{PROG}`.",
        "",
        "## Regret per kind (mean over seeds)",
        "",
        "| model | seeds | "
        + " | ".join(f"{k} x=0 | {k} x={x}" for k in kinds)
        + f" | record (doors only) x=0 | record x={x} |",
        "|---|---|" + "---|---|" * len(kinds) + "---|---|",
    ]
    for m, row in result["models"].items():
        record = row.get("record", [None, None])
        cells = [_f(v) for k in kinds for v in row[k]] + [_f(v) for v in record]
        seeds = ", ".join(str(s) for s in row["seeds"])
        lines.append(f"| {info(m).label} | {seeds} | " + " | ".join(cells) + " |")
    lines += [
        "",
        f"## The doors' cost: {kinds[0]} regret on the mixed store minus the record's, per seed",
        "",
        f"| model | seed | x=0 | x={x} |",
        "|---|---|---|---|",
    ]
    for m, row in result["models"].items():
        for seed, (d0, dx) in row.get("door_minus_record", {}).items():
            lines.append(f"| {info(m).label} | {seed} | {d0:+.3f} | {dx:+.3f} |")
    lines += [
        "",
        "## Questions per kind (regret at x = 0, paired by seed, 95 % t interval)",
        "",
        "| kind | question | difference minus margin [95 % CI] | verdict |",
        "|---|---|---|---|",
    ]
    for q in result["questions"]:
        mean, low, high = q["interval"]
        lines.append(
            f"| {q['kind']} | {q['question']} | {mean:+.3f} [{low:+.3f}, {high:+.3f}] over "
            f"{q['n']} {q['units']} | {q['verdict']} |"
        )
    t = result["train_time"]
    lines += [
        "",
        "## Training time (each model's seeds summed) [s]",
        "",
        "| model | mixed store | doors-only baseline | ratio |",
        "|---|---|---|---|",
    ]
    for m, row in result["models"].items():
        base = row.get("baseline_train_seconds")
        ratio = f"{row['train_seconds'] / base:.2f}" if base else "–"
        lines.append(
            f"| {info(m).label} | {row['train_seconds']:.0f} | {_f(base, '.0f')} | {ratio} |"
        )
    if "ratio" in t:
        lines.append(
            f"| **all of {', '.join(t['models'])}** | {t['mixed_seconds']:.0f} | "
            f"{t['baseline_seconds']:.0f} | **{t['ratio']:.2f}** |"
        )
    if result["deployments"]:
        lines += [
            "",
            f"## Deployments ({STRATEGY.upper()}), per kind",
            "",
            "| model | executor | kind | items | solved | median tries "
            "| first try of the kind's primitive |",
            "|---|---|---|---|---|---|---|",
        ]
        for d in result["deployments"]:
            for kind, r in d["by_kind"].items():
                lines.append(
                    f"| {d['model']} | {d['executor']} | {kind} | {r['n_doors']} | "
                    f"{100 * r['solved']:.1f} % | {r['median_tries']:g} | "
                    f"{100 * r['first_primitive_match']:.1f} % |"
                )
    return "\n".join(lines) + "\n"


def _f(value: float | None, spec: str = ".3f") -> str:
    return "–" if value is None else format(value, spec)


def plot(result: dict[str, Any], path: Path) -> None:
    """Regret at x = 0 and x = ``x`` of each model, one panel per kind, the record's beside."""
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds, x, table = result["kinds"], result["x"], result["models"]
    names = list(table)
    fig, axes = plt.subplots(1, len(kinds), figsize=(5 * len(kinds), 3.6), sharey=True)
    for ax, kind in zip(np.atleast_1d(axes), kinds, strict=True):
        positions = np.arange(len(names))
        for j, (i, hatch) in enumerate(((0, ""), (1, "//"))):
            ax.bar(
                positions + (j - 0.5) * 0.38,
                [table[m][kind][i] for m in names],
                0.38,
                color=[info(m).color for m in names],
                hatch=hatch,
                edgecolor="k",
                label=f"x = {(0, x)[i]}",
            )
        if kind == kinds[0]:
            for j, i in enumerate((0, 1)):
                marks = [table[m].get("record", [np.nan, np.nan])[i] for m in names]
                ax.plot(positions + (j - 0.5) * 0.38, marks, "k_", ms=14, mew=2,
                        label="doors-only record" if j == 0 else None)  # fmt: skip
        ax.set_xticks(positions, [info(m).label for m in names], rotation=30, ha="right")
        ax.set(title=f"{kind}s", ylabel="regret" if kind == kinds[0] else None, ylim=(0, 1.05))
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog=PROG,
        description="Compare a grid on a store of doors and sliders with the doors-only record, "
        "per kind, with its deployments (the mechanism set's tables and figure).",
    )
    parser.add_argument("--runs", type=Path, required=True, help="the mixed grid's runs")
    parser.add_argument(
        "--record", type=Path, nargs="+", required=True, help="the doors-only record's runs"
    )
    parser.add_argument(
        "--baseline",
        type=Path,
        help="doors-only runs trained on the same machine, for the time ratio "
        "(default: the first RECORD)",
    )
    parser.add_argument("--adapt", type=Path, nargs="*", default=[], help="adapt.json files")
    parser.add_argument("--fraction", type=float, default=0.1, help="labeled fraction")
    parser.add_argument("--images", type=int, default=10, help="images per door of the runs")
    parser.add_argument("--x", type=int, default=10, help="the second context size shown")
    parser.add_argument("--oracle-margin", type=float, default=0.03, help="-geo vs oracle margin")
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    return parser


@reports_errors(PROG, DoorError, KeyError)
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    for path in [args.runs, *args.record, *([args.baseline] if args.baseline else []), *args.adapt]:
        if not path.exists():
            raise DoorError(f"{path} does not exist")
    result = compare(
        args.runs, args.record, args.baseline, list(args.adapt), args.fraction, args.images,
        args.x, args.oracle_margin,
    )  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "mechanisms.json", result)
    write_text(args.out / "mechanisms.md", markdown(result))
    plot(result, args.out / "mechanisms.png")
    print(markdown(result))
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
