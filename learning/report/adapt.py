"""The adaptive deployment's figure, tables and report section, from ``adapt.json`` dictionaries.

``learning.adapt`` writes ``adapt.png`` and ``adapt.md`` with them; ``learning.report`` and
``learning.experiments`` add :func:`load_adapt_section` to ``report.md``. The numbers are
:mod:`learning.metrics`' (:func:`~learning.metrics.breakdown`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from doors.atomic import save_figure
from learning.metrics import breakdown
from learning.strategies import DEFAULT_STRATEGY, MOSES_REFERENCE


def plot_strategies(result: dict[str, Any], path: str | Path) -> None:
    """All strategies together: regret, best regret, cumulative reward, and success curves."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    axes = axes.ravel()
    panels = (
        ("regret", "regret of the executed action"),
        ("best_regret", "best regret so far"),
        ("cumulative_reward", "cumulative reward [m]"),
    )
    cap = result["cap"]
    attempts = np.arange(1, cap + 1)
    for i, (name, s) in enumerate(result["strategies"].items()):
        color = f"C{i}"
        step = np.asarray(s["step"])
        for ax, (field, ylabel) in zip(axes, panels, strict=False):
            mean, ci = np.asarray(s[field]), np.asarray(s[f"{field}_ci"])
            ax.plot(step, mean, marker="o", ms=3, color=color, label=name)
            ax.fill_between(step, mean - ci, mean + ci, color=color, alpha=0.2)
            ax.set(xlabel="interaction", ylabel=ylabel)
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        # Share of doors that have succeeded by each attempt; at the cap, the solved share
        # (a door that never succeeds is also recorded as ``cap``).
        counts = np.asarray(s["interactions"])
        share = (counts[None, :] <= attempts[:, None]).mean(axis=1)
        share[-1] = s["solved_fraction"]
        axes[3].step(
            attempts,
            share,
            where="post",
            color=color,
            label=f"{name} (median {s['interactions_median']:g})",
        )
    for ax in axes[:2]:
        ax.axhline(result["threshold"], color="k", lw=0.8, ls=":")
    axes[3].axhline(0.5, color="k", lw=0.8, ls=":")
    axes[3].set(
        xscale="log",
        xlim=(1, cap),
        ylim=(0, 1),
        xlabel="interactions (log scale)",
        ylabel=f"share of doors with regret < {result['threshold']:g}",
    )
    axes[0].legend()
    axes[3].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"Adaptive deployment: {result['model']} at {100 * result['labeled']:g} % labeled, "
        f"seed {result['seed']}, {result['n_doors']} test doors,\n"
        f"{result['n_candidates']} fresh candidates per step, regret against the true optimum"
    )
    fig.tight_layout()
    save_figure(fig, path)


def adapt_table(result: dict[str, Any]) -> str:
    """Markdown table of the strategies next to the Moses et al. (2020) reference numbers."""
    last = len(next(iter(result["strategies"].values()))["step"])
    lines = [
        f"| strategy | median interactions to regret < {result['threshold']:g} [q25, q75] "
        f"| solved within {result['cap']} | regret step 1 | regret step {last} "
        f"| best regret by step {last} | cumulative reward [m] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, s in result["strategies"].items():
        lines.append(
            f"| {name}{' (default)' if name == DEFAULT_STRATEGY else ''} "
            f"| {s['interactions_median']:g} [{s['interactions_q25']:g}, "
            f"{s['interactions_q75']:g}] | {100 * s['solved_fraction']:.0f} % "
            f"| {s['regret'][0]:.3f} | {s['regret'][-1]:.3f} | {s['best_regret'][-1]:.3f} "
            f"| {s['cumulative_reward'][-1]:.3f} |"
        )
    for name, median in MOSES_REFERENCE:
        lines.append(f"| Moses et al. 2020: {name} | {median} | | | | | |")
    return "\n".join(lines)


def adapt_markdown(result: dict[str, Any], image: str) -> str:
    """One deployment's section: the strategies' table, the per-kind table (a store with
    sliders), the per-door breakdown, the figure (``image``, a path relative to the Markdown
    file)."""
    return "\n".join(
        [
            f"### {result['model']} at {100 * result['labeled']:g} % labeled, "
            f"seed {result['seed']}{_executed_by(result)}",
            "",
            adapt_table(result),
            "",
            kind_table(result),
            "",
            breakdown_markdown(result),
            "",
            f"![adaptive deployment]({image})",
        ]
    )


def kind_table(result: dict[str, Any]) -> str:
    """Markdown table of each kind's solved share, median tries, last regret and the share of
    first tries of the kind's own primitive (``adapt.json``'s ``by_kind``; empty without)."""
    by_kind = result.get("by_kind")
    if not by_kind:
        return ""
    lines = [
        "| kind | strategy | items | solved | median interactions [q25, q75] | regret, last step "
        "| first try of its own primitive |",
        "|---|---|---|---|---|---|---|",
    ]
    for kind, strategies in by_kind.items():
        for name, s in strategies.items():
            match = s.get("first_primitive_match")
            lines.append(
                f"| {kind} | {name} | {s['n_doors']} | {100 * s['solved_fraction']:.0f} % "
                f"| {s['interactions_median']:g} [{s['interactions_q25']:g}, "
                f"{s['interactions_q75']:g}] | {s['regret'][-1]:.3f} "
                f"| {'–' if match is None else f'{100 * match:.0f} %'} |"
            )
    return "\n".join(lines)


def load_adapt_section(adapt_dir: Path, report_dir: Path) -> tuple[str, list[dict[str, Any]]]:
    """The report's adaptive-deployment section from ``adapt_dir/*/adapt.json``, and numbers."""
    paths = sorted(Path(adapt_dir).glob("*/adapt.json"))
    results = [json.loads(p.read_text()) for p in paths]
    if not results:
        return "", []
    parts = [
        "## Adaptive deployment (beyond the paper)",
        "",
        f"Interactions until an executed action has regret < {results[0]['threshold']:g} "
        f"against the door's true optimum (capped at {results[0]['cap']}), as Moses et al. "
        "(ICRA 2020) count them; their numbers are for their BusyBox doors and models.",
    ]
    for p, result in zip(paths, results, strict=True):
        image = os.path.relpath(p.parent / "adapt.png", report_dir)
        parts += ["", adapt_markdown(result, image)]
    numbers = [
        {k: result[k] for k in ("run", "model", "labeled", "seed", "threshold", "cap")}
        | {
            "strategies": {
                name: {k: v for k, v in s.items() if k not in ("interactions", "solved", "failed")}
                for name, s in result["strategies"].items()
            }
        }
        for result in results
    ]
    return "\n".join(parts), numbers


def breakdown_markdown(result: dict[str, Any]) -> str:
    """Markdown tables of :func:`breakdown` (empty without door parameters)."""
    info = breakdown(result)
    if info is None:
        return ""
    mm = np.asarray(info["quintile_bounds"]) * 1000
    heads = [f"{mm[q]:.0f}–{mm[q + 1]:.0f} mm" for q in range(5)]
    lines = [
        "Doors solved within the cap, by handle offset (hinge axis → handle; quintiles of the "
        "test doors) and by hinge side:",
        "",
        f"| strategy | {' | '.join(heads)} | left | right |",
        "|---|" + "---|" * 7,
    ]
    for name, shares in info["by_quintile"].items():
        side = info["by_side"][name]
        cells = [
            "–" if np.isnan(x) else f"{100 * x:.0f} %"
            for x in (*shares, side["left"], side["right"])
        ]
        lines.append(f"| {name} | {' | '.join(cells)} |")
    lines += [
        "",
        f"Median interactions to regret < {result['threshold']:g} by handle-offset quintile:",
        "",
        f"| strategy | {' | '.join(heads)} |",
        "|---|" + "---|" * 5,
    ]
    for name, medians in info["median_by_quintile"].items():
        lines.append(
            f"| {name} | {' | '.join('–' if np.isnan(m) else f'{m:g}' for m in medians)} |"
        )
    lines += ["", f"Doors no strategy solved: {len(info['unsolved'])}."]
    if info["unsolved"]:
        lines += [
            "",
            "| door | handle offset [mm] | hinge side | width [mm] | opening limit [deg] |",
            "|---|---|---|---|---|",
        ]
        lines += [
            f"| {d['door']} | {1000 * d['handle_offset']:.1f} | {d['hinge_side']} "
            f"| {1000 * d['width']:.1f} | {np.degrees(d['opening_limit']):.1f} |"
            for d in info["unsolved"]
        ]
    return "\n".join(lines)


def _executed_by(result: dict[str, Any]) -> str:
    """ ", tries executed by ENGINE (N doors failed)" under an engine; nothing for the analytic
    model (and the files written before executors existed)."""
    executor = result.get("executor", "analytic")
    renderer = result.get("renderer", "pyrender")
    words = "" if renderer == "pyrender" else f", images rendered by {renderer}"
    if executor != "analytic":
        failed = len(result.get("failed_doors", []))
        words += f", tries executed by {executor}" + (f" ({failed} doors failed)" if failed else "")
    return words
