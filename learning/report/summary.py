"""``summary.json``: the report's numbers, for programs (``report.md`` has them for people)."""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

from learning.report.paper_claims import Claim
from learning.report.results import Grid

RUN_FIELDS = (
    "model",
    "labeled",
    "seed",
    "images_per_door",
    "regret",
    "regret_optimum",
    "rmse",
    "eval_seconds",
)
"""The fields of each run's ``metrics.json`` that ``summary.json`` repeats."""


def report_summary(
    g: Grid,
    claim_list: list[Claim],
    time_rows: list[dict[str, Any]],
    adapt_summary: list[dict[str, Any]],
) -> dict[str, Any]:
    """``summary.json``: the claims, every curve (mean and band per model, fraction and
    images per door), training times, each run's numbers and the adaptive deployment's."""
    curves = []
    for model, fraction, images in sorted(g.groups):
        for metric in ("regret", "regret_optimum", "rmse"):
            c = g.curve(model, fraction, metric, images)
            assert c is not None  # a group of the grid has every metric
            curves.append(
                {
                    "model": model,
                    "labeled": fraction,
                    "images_per_door": images,
                    "metric": metric,
                    "n_seeds": c.n_seeds,
                    "mean": c.mean.tolist(),
                    "ci": c.ci.tolist(),
                }
            )
    runs = [
        {"name": r.name, **{k: r.metrics[k] for k in RUN_FIELDS}, "train_seconds": r.train_seconds}
        for r in g.results
    ]
    return {
        "main_images_per_door": g.main_images,
        "reward_std": g.reward_std,
        "random_regret": g.random_regret,
        "claims": [asdict(c) for c in claim_list],
        "curves": curves,
        "train_time": time_rows,
        "runs": runs,
        "adapt": adapt_summary,
    }
