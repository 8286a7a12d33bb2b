"""Every number docs/results/ssnp_8_epochs/README.md states is rendered here from the file or the
code it comes from: a changed digit anywhere in its prose fails (tests/_doc_numbers.py's rules).

The 8- and 10-epoch figures are the set's runs as ``learning.report.results`` groups them (means
and 95 % half-widths over seeds); the record's regret is docs/results/geo/c962afa_curves.json's
(the curves of c962afa:docs/results/summary.json); its RMSE and training seconds are that file's,
read with ``at_commit``. Steps per epoch are ``learning.training.budget``'s arithmetic on
each run's ``config.json``; the projection is docs/results/speed/projection_step_budget.json, and
claim 6's seconds are docs/results/speed/projection.json's: the NS's projected runs and the
8-epoch SSNP priced at each of its two calls' step times (``bench.grid_projection``'s cost of an
epoch: its steps and its validation doors).
"""

from __future__ import annotations

import json
import math

import pytest
from _doc_numbers import (
    RESULTS,
    assert_change_fails,
    assert_rendered,
    at_commit,
    load,
    paths,
    pct,
    span,
)

from doors.data.store import GenerateConfig
from learning.config import TrainConfig
from learning.metrics import CI_Z
from learning.registry import info
from learning.report.results import Grid, fmt, load_results
from learning.training.budget import budget_epochs, door_splits, steps_per_epoch

README = RESULTS / "ssnp_8_epochs" / "README.md"
SET = RESULTS / "ssnp_8_epochs"
FACTS = (
    "(2026-12-21, issue 29)",  # the issue the set answers
    "(claim 6)",  # the paper's claim, by its number
    "leave claim 6 a tie",
    "(issue 31)",  # the issue the next reproduction answers
)
"""Phrases whose numbers are the text's own (the issues and the claim it cites)."""
ROWS = (("runs", 0.1), ("runs", 0.25), ("runs", 0.5), ("runs_10_epochs", 0.25))
"""The table's rows: the folder of runs and the fraction."""


def config(folder: str, labeled: float) -> TrainConfig:
    (path,) = paths(f"ssnp_8_epochs/{folder}/ssnp_k{labeled:g}_s0_m10/config.json")
    return TrainConfig.from_dict(load(path))


def steps(cfg: TrainConfig) -> int:
    """Optimiser steps of one of the run's epochs on the default store."""
    return steps_per_epoch(door_splits(cfg, GenerateConfig().n), cfg)


def phrases() -> list[str]:
    grids = {folder: Grid(load_results(SET / folder)) for folder in ("runs", "runs_10_epochs")}
    configs = [load(p) for p in paths("ssnp_8_epochs/runs*/*/config.json")]
    (e8,) = {load(p)["epochs"] for p in paths("ssnp_8_epochs/runs/*/config.json")}
    (e10,) = {load(p)["epochs"] for p in paths("ssnp_8_epochs/runs_10_epochs/*/config.json")}
    (k10,) = grids["runs_10_epochs"].fractions
    (images,) = {c["images_per_door"] for c in configs}
    seeds = sorted({c["seed"] for c in configs})
    record_epochs = info("ssnp").epochs
    summaries = [load(p) for p in paths("ssnp_8_epochs/runs*/*/summary.json")]
    environments = [s["environment"] for s in summaries if "environment" in s]
    ((cores, cpu, capability),) = {
        (e["usable_cpus"], e["cpu"], e["torch_cpu_capability"]) for e in environments
    }
    metrics = [load(p) for p in paths("ssnp_8_epochs/runs*/*/metrics.json")]
    (n_test,) = {m["n_test_doors"] for m in metrics}
    (xs,) = {tuple(m["x"]) for m in metrics}
    x0, x10 = xs[0], xs[-1]
    record = {
        c["labeled"]: c for c in load("geo/c962afa_curves.json")["curves"] if c["model"] == "ssnp"
    }
    (n_seeds,) = {c["n_seeds"] for c in record.values()}
    rows, inside = [], {}
    for folder, k in ROWS:
        g = grids[folder]
        regret, rmse = g.curve("ssnp", k, "regret"), g.curve("ssnp", k, "rmse")
        assert regret is not None and rmse is not None
        ref = record[k]
        within = [abs(regret.mean[x] - ref["mean"][x]) <= ref["ci"][x] for x in (x0, x10)]
        inside[folder, k] = all(within)
        label = pct(k) if folder == "runs" else f"{pct(k)}, **{e10} epochs** (`{folder}/`)"
        cells = [
            label,
            fmt(regret, x0),
            f"{ref['mean'][x0]:.3f} ± {ref['ci'][x0]:.3f}",
            fmt(regret, x10),
            f"{ref['mean'][x10]:.3f} ± {ref['ci'][x10]:.3f}",
            f"{rmse.mean[x0]:.4f}",
        ]
        seconds = sum(r.train_seconds for r in g.runs("ssnp", k)) / len(g.runs("ssnp", k))
        rows.append(
            {
                "cells": "| " + " | ".join(cells),
                "seconds": f"{seconds:.0f}",
                "inside": " / ".join("yes" if w else "**no**" for w in within),
            }
        )
    fractions = grids["runs"].fractions
    good = [k for k in fractions if inside["runs", k]]
    (bad,) = [k for k in fractions if not inside["runs", k]]
    bad_regret, bad_ref = grids["runs"].curve("ssnp", bad, "regret"), record[bad]
    assert bad_regret is not None
    per_epoch = {k: steps(config("runs", k)) for k in fractions}
    low = fractions[0]
    cfg_low, cfg_bad = config("runs", low), config("runs", bad)
    assert cfg_bad.run_labeled_repeat == 1
    n_train_bad = load(f"ssnp_8_epochs/runs/ssnp_k{bad:g}_s0_m10/summary.json")["n_train_doors"]
    budget = e8 * per_epoch[low]
    budgeted = {}
    for k in fractions:
        cfg = config("runs", k)
        budgeted[k] = budget_epochs(cfg, door_splits(cfg, GenerateConfig().n), budget).epochs
    assert budgeted[low] == e8 and budgeted[k10] == e10 and budgeted[bad] == record_epochs
    projection = load("speed/projection_step_budget.json")
    before, after = projection["makespan_minutes_defaults"], projection["makespan_minutes"]
    fast = load("speed/projection.json")
    ns = [fast[schedule]["runs"]["ns_k0.1_s0_m10"] for schedule in fast]
    n_val = load(f"ssnp_8_epochs/runs/ssnp_k{low:g}_s0_m10/summary.json")["n_val_doors"]
    ssnp = [
        e8 * (step["step_seconds"] * per_epoch[low] + step["validate_seconds_per_door"] * n_val)
        for step in (fast[schedule]["phases"]["ssnp_m10"]["train"] for schedule in fast)
    ]
    # the record's RMSE at x = 0 and training seconds: c962afa:docs/results/summary.json
    old = json.loads(at_commit("c962afa", "docs/results/summary.json"))
    table = []
    for (_, k), row in zip(ROWS, rows, strict=True):
        (rmse,) = [
            c["mean"][x0]
            for c in old["curves"]
            if (c["model"], c["labeled"], c["metric"], c["images_per_door"])
            == ("ssnp", k, "rmse", old["main_images_per_door"])
        ]
        (sec,) = [t["train_seconds"] for t in old["train_time"] if (t["model"], t["labeled"])
                  == ("ssnp", k)]  # fmt: skip
        table.append(
            f"{row['cells']} / {rmse:.4f} | {row['seconds']} / {sec:.0f} | {row['inside']} |"
        )
    return [
        f"# The SSNP trained for {e8} (and, at {pct(k10)}, {e10}) epochs instead of"
        f" {record_epochs} (",
        f"`--epochs {e8}`, {images} images per door,"
        f" {' / '.join(f'{100 * k:g}' for k in fractions)} % labeled, seeds"
        f" {seeds[0]}–{seeds[-1]}, trained on this session's {cores}-core CPU ({cpu},"
        f" {capability};",
        f"evaluated on the {n_test} test doors of the default store",
        f"reproduction at {record_epochs} epochs (c962afa:docs/results/runs/, trained 2026-12-18"
        " on another machine; mean ±"
        f" {round(100 * math.erf(CI_Z / math.sqrt(2)))} % half-width over the {n_seeds} seeds)",
        f"| labeled | x = {x0}, {e8} epochs | x = {x0}, record ({record_epochs}) | x = {x10},"
        f" {e8} epochs | x = {x10}, record ({record_epochs}) | RMSE x = {x0} [m], {e8} /"
        f" {record_epochs} | training [s], {e8} / {record_epochs} | inside the record's band at"
        f" x = {x0} / {x10} |",
        f"At {' and '.join(pct(k) for k in good)} the shorter schedule gives the published regret"
        f" at x = {x0} and x = {x10}. At {pct(bad)} it does not: x = {x10} regret"
        f" {bad_regret.mean[x10]:.3f} against {bad_ref['mean'][x10]:.3f}, outside the band",
        f"(the adaptation suffers; x = {x0} is inside). At {pct(bad)} an epoch has no repeated"
        f" labeled doors ({per_epoch[bad]} steps of {cfg_bad.batch_size} doors over the"
        f" {n_train_bad} doors outside validation), so {e8} epochs give {e8 * per_epoch[bad]}"
        f" steps, where at {pct(low)} (each labeled door visited {cfg_low.run_labeled_repeat}"
        f" times an epoch, {per_epoch[low]} steps) they give {budget}, close to the"
        f" {record_epochs * per_epoch[bad]} that {record_epochs} epochs give at {pct(bad)}.",
        f"So {e8} epochs for every fraction is not a default that keeps the results, and the"
        f" defaults stay at {record_epochs}.",
        "A budget of SSNP steps ("
        + ", ".join(
            f"{budgeted[k]}{' epochs' if i == 0 else ''} at {pct(k)}"
            for i, k in enumerate(fractions)
        )
        + f": `TrainConfig.step_budget` {budget} gives exactly these, the fewest epochs whose"
        f" steps reach it: {', '.join(str(per_epoch[k]) for k in fractions[:-1])} and"
        f" {per_epoch[fractions[-1]]} steps an epoch)",
        f"support at every fraction: {budgeted[low]} epochs at {pct(low)}, {budgeted[k10]} at"
        f" {pct(k10)} (`runs_10_epochs/`, the same command with `--fractions {k10:g} --epochs"
        f" {e10} --jobs 2 --out reports/ssnp_e10_25`, trained at ec084d6) and the record's"
        f" {record_epochs} at {pct(bad)} all lie within the record's bands at x = {x0} and"
        f" x = {x10}.",
        f"It would cut the {projection['cores']}-worker grid's projected training by"
        f" {100 * (1 - after / before):.0f} %, from {before:.0f} to {after:.0f} minutes in one"
        " call",
        f"a tie ({span(ssnp, 0)} s against the NS's {span(ns, 0)} s at {pct(low)}, the {e8}-epoch"
        " SSNP priced at the step times of each of docs/results/speed/projection.json's two calls)",
        *table,
        *FACTS,
    ]


def test_every_number_of_the_ssnp_8_epochs_readme_is_rendered_from_its_file():
    assert_rendered(README.read_text(), phrases())


MUTATIONS = [
    ("| 0.284 ± 0.005 |", "| 0.284 ± 0.006 |"),  # a result
    ("| 463 / 644 |", "| 473 / 644 |"),
    ("yes / **no**", "yes / yes"),
    ("(238 steps of 32 doors", "(238 steps of 64 doors"),  # a setting
    ("by 12 %, from 108", "by 11 %, from 108"),
    ("(431–439 s against", "(431–438 s against"),  # a projection's step times
    ("**What it says.**", "**What it says (3).**"),  # a number no phrase holds
]


@pytest.mark.parametrize(("before", "after"), MUTATIONS)
def test_a_changed_number_of_the_ssnp_8_epochs_readme_fails(before, after):
    assert_change_fails(README.read_text(), before, after, phrases())
