"""The paper's figures, the claims table and ``report.md`` from a directory of evaluated runs.

``python -m learning.report --runs-dir RUNS --out DIR`` (``learning.experiments`` calls
:func:`write_report` itself after the grid). The *main* runs are those with the most images per
door; the others form the images-per-door ablation (SSNP only).

Outputs in ``DIR``: ``fig4_regret.png`` (the paper's Figure 4), ``fig4_regret_optimum.png``
(regret against each door's true optimum), ``fig_rmse.png`` (the appendix's RMSE version),
``fig_images_per_door.png`` (the appendix's ablation), ``fig_train_time.png``, ``report.md``
(figures, claims table, wall-time table, per-run numbers) and ``summary.json`` (the same numbers).

One job per module: ``results`` (the runs, grouped into curves, and training times),
``paper_claims`` (the claims and their verdicts), ``figures``, ``markdown`` (``report.md``),
``summary`` (``summary.json``) and ``__main__`` (the command line); :func:`write_report` puts
them together.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from doors.atomic import write_json, write_text
from learning.report.figures import FIGURES, plot_train_time, write_figures
from learning.report.markdown import render_markdown
from learning.report.paper_claims import Claim, claims
from learning.report.results import Curve, Grid, RunResult, load_results, train_time_rows
from learning.report.summary import report_summary

__all__ = [
    "FIGURES",
    "Claim",
    "Curve",
    "Grid",
    "RunResult",
    "claims",
    "load_results",
    "write_report",
]


def write_report(
    results: Sequence[RunResult],
    out: str | Path,
    *,
    adapt_section: str = "",
    adapt_summary: list[dict[str, Any]] | None = None,
    command: str | None = None,
) -> dict[str, Any]:
    """Write the figures, ``report.md`` and ``summary.json`` into ``out``; returns the summary.

    ``adapt_section`` is markdown appended as the adaptive-deployment section, and
    ``adapt_summary`` its numbers for ``summary.json``. On a store with sliders the same report
    is also written for each kind's test items alone, into ``out/<kind>/`` (its figures, claims
    and ``summary.json``), and ``report.md`` links them.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    kinds = list(dict.fromkeys(kind for r in results for kind in r.kinds()))
    for kind in kinds:
        write_report([r.for_kind(kind) for r in results], out / kind, command=command)
    if kinds:
        links = ", ".join(f"[{kind}]({kind}/report.md)" for kind in kinds)
        adapt_section = (
            f"\n## Per kind\n\nThe test items are of several kinds; the same report of each "
            f"kind's items alone: {links}.\n" + adapt_section
        )
    g = Grid(results)
    write_figures(g, out)
    time_rows = train_time_rows(g)
    plot_train_time(time_rows, g.fractions, out / "fig_train_time.png")
    claim_list = claims(g)
    write_text(out / "report.md", render_markdown(g, claim_list, time_rows, adapt_section, command))
    summary = report_summary(g, claim_list, time_rows, adapt_summary or [])
    write_json(out / "summary.json", summary)
    return summary
