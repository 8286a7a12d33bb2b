"""``report.md``: what ran, the claims, the figures, training times, the probe's parameter
errors, the adaptive deployment and every run, as markdown."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from learning.registry import info
from learning.report.paper_claims import Claim
from learning.report.results import Grid, percent, seconds


def _display_path(path: str) -> str:
    """``path`` relative to the working directory when it lies below it (portable reports)."""
    relative = os.path.relpath(path)
    return path if relative.startswith("..") else relative


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in rows]
    return "\n".join(lines)


def _seconds(row: dict[str, Any], field: str) -> str:
    if field not in row:
        return "–"
    return f"{seconds(row[field])} ± {seconds(row[f'{field}_std'])}"


def probe_section(g: Grid) -> list[str]:
    """The probe's error per parameter (RMSE on the test doors in units of the parameter's
    spread over the training doors), mean over seeds, one column per labeled fraction."""
    by_fraction = {f: [r.metrics["param_error"] for r in g.runs("probe", f)] for f in g.fractions}
    by_fraction = {f: errors for f, errors in by_fraction.items() if errors}
    if not by_fraction:
        return []
    names = sorted(next(iter(by_fraction.values()))[0])
    rows = [
        [name] + [f"{np.mean([e[name] for e in errors]):.2f}" for errors in by_fraction.values()]
        for name in names
    ]
    return [
        "## The probe: how much of the door the images carry",
        "",
        "RMSE of the probe's estimate of each parameter on the test doors, in units of the "
        "parameter's standard deviation over the training doors (0: exact; 1: no better than "
        "its mean). The probe and the oracle see the doors' true parameters in training, "
        "which the paper's models never do: they are references, not competitors.",
        "",
        _md_table(["parameter", *(percent(f) for f in by_fraction)], rows),
        "",
    ]


def render_markdown(
    g: Grid,
    claim_list: list[Claim],
    time_rows: list[dict[str, Any]],
    adapt_section: str = "",
    command: str | None = None,
) -> str:
    """``report.md``: what ran, the claims, the figures, training times, the probe's
    parameter errors, the adaptive deployment and every run."""
    lines = [
        *_header_lines(g, command),
        *_claims_lines(claim_list),
        *FIGURE_LINES,
        *_time_lines(g, time_rows),
        *probe_section(g),
        *([adapt_section, ""] if adapt_section else []),
        *_runs_lines(g),
    ]
    return "\n".join(line for line in lines if line is not None)


def _header_lines(g: Grid, command: str | None) -> list[str]:
    first = g.results[0].metrics
    seeds = sorted({r.metrics["seed"] for r in g.results if r.key[2] == g.main_images})
    ablation_seeds = sorted({r.metrics["seed"] for r in g.results if r.key[2] != g.main_images})
    return [
        "# Semi-supervised neural processes on doors: the paper's experiments",
        "",
        f"Produced by `{command}`." if command else "",
        f"Dataset `{_display_path(first.get('data', '?'))}`: {first['n_test_doors']} test doors, "
        f"{first['n_candidates']} candidate actions each; standard deviation of the test "
        f"rewards {g.reward_std:.4f} m"
        + (
            f"; regret of a uniformly random candidate {g.random_regret:.3f}."
            if g.random_regret is not None
            else "."
        ),
        f"Grid: models {', '.join(g.models)}; labeled fractions "
        f"{', '.join(percent(f) for f in g.fractions)}; seeds {', '.join(map(str, seeds))}; "
        f"{g.main_images} images per door (ablation: {', '.join(map(str, g.ablation_images))}"
        + (f", seeds {', '.join(map(str, ablation_seeds))}" if ablation_seeds else "")
        + ").",
        "Curves are means over seeds; bands are 95 % confidence half-widths over seeds "
        "(over test doors where a group has one seed). x is the number of the test door's "
        "labeled actions in the model's context. Regret is `(r* - r(a_hat)) / r*` with `r*` "
        "the best of the door's candidates (the paper's), or its true optimum.",
        "",
    ]


def _claims_lines(claim_list: list[Claim]) -> list[str]:
    return [
        "## Claims",
        "",
        _md_table(
            ["#", "claim", "measured", "criterion", "verdict"],
            [
                [str(c.number), c.statement, c.measured, c.criterion, f"**{c.verdict}**"]
                for c in claim_list
            ],
        ),
        "",
    ]


FIGURE_LINES = [
    "## Figure 4: regret against labeled actions",
    "",
    "![regret](fig4_regret.png)",
    "",
    "Regret against each door's true optimum instead of its best candidate:",
    "",
    "![regret against the optimum](fig4_regret_optimum.png)",
    "",
    "## Appendix: reward RMSE against labeled actions",
    "",
    "![rmse](fig_rmse.png)",
    "",
    "## Appendix: images per door (SSNP)",
    "",
    "![images per door](fig_images_per_door.png)",
    "",
]
"""The figures' section of ``report.md`` (the figures are written next to it)."""


def _time_lines(g: Grid, time_rows: list[dict[str, Any]]) -> list[str]:
    return [
        "## Training wall time [s] (mean ± std over seeds)",
        "",
        _md_table(
            ["labeled", "model", "seeds", "training", "NS pretraining", "NS finetuning", "total"],
            [
                [
                    percent(r["labeled"]),
                    info(r["model"]).label,
                    str(r["n_seeds"]),
                    _seconds(r, "train_seconds"),
                    _seconds(r, "pretrain_seconds"),
                    _seconds(r, "finetune_seconds"),
                    seconds(r["total_seconds"]),
                ]
                for r in time_rows
            ],
        ),
        "",
        f"All {len(g.results)} runs together: "
        f"{sum(r.spent_seconds for r in g.results) / 3600:.2f} h of training"
        + (" (a pretraining shared by several runs counted once)." if _shares(g) else "."),
        "",
        "![training time](fig_train_time.png)",
        "",
    ]


def _runs_lines(g: Grid) -> list[str]:
    last = len(g.results[0].metrics["x"]) - 1
    return [
        "## Runs",
        "",
        _md_table(
            [
                "run",
                "regret x=0",
                f"regret x={last}",
                "RMSE x=0 [m]",
                f"RMSE x={last} [m]",
                "train [s]",
                "eval [s]",
            ],
            [
                [
                    r.name,
                    f"{r.metrics['regret'][0]:.3f}",
                    f"{r.metrics['regret'][-1]:.3f}",
                    f"{r.metrics['rmse'][0]:.4f}",
                    f"{r.metrics['rmse'][-1]:.4f}",
                    seconds(r.train_seconds),
                    f"{r.metrics['eval_seconds']:.1f}",
                ]
                for r in g.results
            ],
        ),
        "",
    ]


def _shares(g: Grid) -> bool:
    """Whether some run reused a phase another run trained (learning.phase_cache)."""
    return any(r.summary.get("reused_phases") for r in g.results)
