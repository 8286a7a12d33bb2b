"""The paper's six claims, each judged by a stated test on a grid of runs.

Every claim compares quantities measured on the same units: the same seeds (runs of two models
at one fraction and seed share their labeled doors and test doors), or, where a comparison has a
single seed, the same test doors (``metrics.json``'s per-door ``regret_doors``/``rmse_doors``).
Each unit gives one difference, and the claim is judged on the 95 % t interval of their mean
(:mod:`learning.report.statistics`): "holds", "fails", or "not resolved with N seeds".
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np

from learning.report.results import Grid, RunResult, percent
from learning.report.statistics import (
    Interval,
    below,
    combine,
    interval,
    within,
)

PLATEAU_X = 4
"""Claim 2: the paper's SSNP stops improving after about 4 context actions."""
NS_FLAT_TOLERANCE = 0.01
"""Claim 3: NS counts as not adapting if its regret moves less than this between x=0 and 10."""
COMPARABLE_TOLERANCE = 0.02
"""Claim 4: SSNP's regret at most this above NS's counts as comparable."""
PAIRING = "paired by seed (by test door with one seed)"


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims, what was measured, the test applied and the verdict."""

    number: int
    statement: str
    criterion: str
    measured: str
    verdict: str
    """'holds', 'fails', 'not resolved with N seeds' (or doors) or 'not measured'."""


Value = Callable[[RunResult, bool], "float | np.ndarray | None"]
"""A run's number (per_door False) or its per-door numbers (per_door True; None when the run's
metrics do not hold them)."""


def paired(a: list[RunResult], b: list[RunResult] | None, value: Value) -> Interval | None:
    """The interval of value(a) - value(b) (``b`` None: of value(a)) over their common seeds;
    with one common seed, over its test doors where both runs hold per-door numbers."""
    a_by = {int(r.metrics["seed"]): r for r in a}
    b_by = a_by if b is None else {int(r.metrics["seed"]): r for r in b}
    seeds = sorted(a_by.keys() & b_by.keys())
    if not seeds:
        return None

    def difference(seed: int, per_door: bool) -> np.ndarray | None:
        va = value(a_by[seed], per_door)
        vb = 0.0 if b is None else value(b_by[seed], per_door)
        return None if va is None or vb is None else np.asarray(va) - np.asarray(vb)

    if len(seeds) == 1:
        doors = difference(seeds[0], True)
        if doors is not None:
            return interval(doors, "doors")
    # a run's own number (per_door False) is always there: only per-door numbers may be None
    return interval([float(cast(np.ndarray, difference(seed, False))) for seed in seeds], "seeds")


def at(metric: str, x: int) -> Value:
    """A run's ``metric`` at x context actions (its test doors' mean, or each door's)."""

    def value(run: RunResult, per_door: bool) -> float | np.ndarray | None:
        if not per_door:
            return float(run.metrics[metric][x])
        doors = run.metrics.get(f"{metric}_doors")
        return None if doors is None else np.asarray(doors, dtype=np.float64)[:, x]

    return value


def drop(metric: str, start: int, end: int) -> Value:
    """How much a run's ``metric`` falls from x = ``start`` to x = ``end``."""
    first, last = at(metric, start), at(metric, end)

    def value(run: RunResult, per_door: bool) -> float | np.ndarray | None:
        a, b = first(run, per_door), last(run, per_door)
        return None if a is None or b is None else a - b

    return value


def _judge(parts: Sequence[tuple[str, Interval | None, Callable[..., str]]]) -> tuple[str, str]:
    """(measured, verdict) of a claim made at several fractions: each part's label, interval
    and test."""
    measured, judged = [], []
    for label, iv, test in parts:
        if iv is None:
            continue
        verdict = test(iv)
        judged.append((verdict, iv))
        measured.append(f"{label}: {iv} ({verdict})")
    return "; ".join(measured), combine(judged)


def claim_zero_shot_beats_np(g: Grid) -> Claim:
    parts = [
        (percent(f), paired(g.runs("ssnp", f), g.runs("np", f), at("regret", 0)), below)
        for f in g.fractions
    ]
    measured, verdict = _judge(parts)
    return Claim(
        1,
        "At x = 0, SSNP's regret is below NP's at every labeled fraction.",
        f"SSNP − NP regret at x = 0, {PAIRING}: the 95 % t interval below 0 at every fraction",
        measured or "no SSNP/NP pair",
        verdict,
    )


def claim_ssnp_plateaus(g: Grid) -> Claim:
    late = drop("regret", PLATEAU_X, 10)
    parts = []
    for f in [f for f in g.fractions if f <= 0.25 + 1e-9]:
        ssnp, np_runs = g.runs("ssnp", f), g.runs("np", f)
        if all(len(r.metrics["regret"]) > 10 for r in ssnp + np_runs):
            parts.append((percent(f), paired(ssnp, np_runs, late), below))
    measured, verdict = _judge(parts)
    return Claim(
        2,
        f"SSNP's regret stops improving after about {PLATEAU_X} actions at 10 % and 25 % "
        "labeled, while NP keeps improving.",
        f"SSNP's regret drop from x = {PLATEAU_X} to 10 minus NP's, {PAIRING}: the 95 % t "
        "interval below 0 at fractions <= 25 %",
        measured or "no SSNP/NP pair at <= 25 % with x up to 10",
        verdict,
    )


def claim_ns_does_not_adapt(g: Grid) -> Claim:
    moved = drop("regret", 0, 10)
    parts = [
        (percent(f), paired(g.runs("ns", f), None, moved),
         lambda iv: within(iv, NS_FLAT_TOLERANCE))
        for f in g.fractions
        if all(len(r.metrics["regret"]) > 10 for r in g.runs("ns", f))
    ]  # fmt: skip
    measured, verdict = _judge(parts)
    return Claim(
        3,
        "NS does not adapt: its regret barely changes with the number of context actions.",
        f"NS's regret drop from x = 0 to 10 over seeds (test doors with one seed): the 95 % t "
        "interval within "
        f"±{NS_FLAT_TOLERANCE} at every fraction",
        measured or "no NS run",
        verdict,
    )


def claim_zero_shot_matches_ns(g: Grid) -> Claim:
    parts = [
        (percent(f), paired(g.runs("ssnp", f), g.runs("ns", f), at("regret", 0)),
         lambda iv: below(iv, COMPARABLE_TOLERANCE))
        for f in g.fractions
    ]  # fmt: skip
    measured, verdict = _judge(parts)
    return Claim(
        4,
        "At x = 0, SSNP is comparable to NS.",
        f"SSNP − NS regret at x = 0, {PAIRING}: the 95 % t interval below "
        f"+{COMPARABLE_TOLERANCE} at every fraction",
        measured or "no SSNP/NS pair",
        verdict,
    )


def claim_more_images_help(g: Grid) -> Claim:
    parts = []
    if len(g.ablation_images) >= 2:
        lo, hi = min(g.ablation_images), max(g.ablation_images)
        for f in g.fractions:
            few, many = g.runs("ssnp", f, lo), g.runs("ssnp", f, hi)
            # like with like: the most images at the seeds the fewest were run at
            seeds = {r.metrics["seed"] for r in few}
            many = [r for r in many if r.metrics["seed"] in seeds]
            parts.append((f"{percent(f)}, m = {hi} − m = {lo}", paired(many, few, at("rmse", 0)),
                          below))  # fmt: skip
    measured, verdict = _judge(parts)
    return Claim(
        5,
        "More images per door lower the RMSE, even with few labels.",
        "SSNP's RMSE at x = 0 [m] with the most images per door minus with the fewest, at the "
        "ablation's seeds (paired by seed, or by test door with one seed): the 95 % t interval "
        "below 0 at every fraction",
        measured or "no images-per-door ablation",
        verdict,
    )


def _train_seconds(run: RunResult, per_door: bool) -> float | None:
    return None if per_door else run.train_seconds


def claim_ssnp_trains_faster(g: Grid) -> Claim:
    parts = [
        (percent(f), paired(g.runs("ssnp", f), g.runs("ns", f), _train_seconds), below)
        for f in g.fractions
    ]
    measured, verdict = _judge(parts)
    return Claim(
        6,
        "SSNP trains faster than NS pretraining plus finetuning.",
        "SSNP − NS (pretraining + finetuning) training wall time [s], paired by seed: the 95 % "
        "t interval below 0 at every fraction",
        measured or "no SSNP/NS pair",
        verdict,
    )


CLAIMS: tuple[Callable[[Grid], Claim], ...] = (
    claim_zero_shot_beats_np,
    claim_ssnp_plateaus,
    claim_ns_does_not_adapt,
    claim_zero_shot_matches_ns,
    claim_more_images_help,
    claim_ssnp_trains_faster,
)


def claims(g: Grid) -> list[Claim]:
    """The six claims of the paper, evaluated on the grid."""
    return [make(g) for make in CLAIMS]
