"""The paper's figures, the claims table and ``report.md`` from a directory of evaluated runs.

``python -m learning.report --runs-dir RUNS --out DIR`` (``learning.experiments`` calls
:func:`write_report` itself after the grid). A run counts when it holds ``summary.json`` (from
training) and ``metrics.json`` (from ``learning.evaluate``). Runs are grouped by model, labeled
fraction and images per door; a group's curve is the mean over its seeds, and its band is the
95 % confidence half-width over seeds (``1.96 * std / sqrt(n_seeds)``), or over test doors
where a group has a single seed. The *main* runs are those with the most images per door; the
others form the images-per-door ablation (SSNP only).

Outputs in ``DIR``: ``fig4_regret.png`` (the paper's Figure 4), ``fig4_regret_optimum.png``
(regret against each door's true optimum), ``fig_rmse.png`` (the appendix's RMSE version),
``fig_images_per_door.png`` (the appendix's ablation), ``fig_train_time.png``, ``report.md``
(figures, claims table, wall-time table, per-run numbers) and ``summary.json`` (the same numbers).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from doors.atomic import save_figure, write_json, write_text
from doors.cli import ArgumentParser
from learning.errors import ReportError
from learning.metrics import ci95
from learning.registry import MODELS, info

PLATEAU_X = 4
"""Claim 2: the paper's SSNP stops improving after about 4 context actions."""
NS_FLAT_TOLERANCE = 0.01
"""Claim 3: NS counts as not adapting if its regret moves less than this between x=0 and 10."""
COMPARABLE_TOLERANCE = 0.02
"""Claim 4: regrets within this (or within their summed 95 % half-widths) are comparable."""
RUN_FILES = ("metrics.json", "summary.json")
"""What makes a run count: its evaluation's metrics and its training's summary."""
FIGURES = (
    "fig4_regret.png",
    "fig4_regret_optimum.png",
    "fig_rmse.png",
    "fig_images_per_door.png",
    "fig_train_time.png",
)


@dataclass(frozen=True)
class RunResult:
    """One evaluated run: its directory name, ``metrics.json`` and ``summary.json``."""

    name: str
    metrics: dict[str, Any]
    summary: dict[str, Any]

    @classmethod
    def load(cls, run_dir: Path) -> RunResult:
        """The evaluated run in ``run_dir``, from its ``metrics.json`` and ``summary.json``."""
        metrics, summary = (json.loads((run_dir / n).read_text()) for n in RUN_FILES)
        return cls(run_dir.name, metrics, summary)

    @property
    def key(self) -> tuple[str, float, int]:
        """(model, labeled fraction, images per door): the group the run belongs to."""
        m = self.metrics
        return m["model"], float(m["labeled"]), int(m["images_per_door"])

    @property
    def train_seconds(self) -> float:
        """Total training wall time [s]; for NS its pretraining plus finetuning."""
        s = self.summary
        if "pretrain_seconds" in s and "finetune_seconds" in s:
            return float(s["pretrain_seconds"]) + float(s["finetune_seconds"])
        return float(s["train_seconds"])


def load_results(runs_dir: str | Path) -> list[RunResult]:
    """Every complete, evaluated run directly under ``runs_dir``, sorted by name."""
    runs = sorted(path.parent for path in Path(runs_dir).glob("*/metrics.json"))
    return [RunResult.load(run) for run in runs if (run / "summary.json").exists()]


@dataclass(frozen=True)
class Curve:
    """A metric against ``x`` for one group of runs: mean over seeds and 95 % half-width."""

    x: np.ndarray
    mean: np.ndarray
    ci: np.ndarray
    n_seeds: int


class Grid:
    """The evaluated runs of one grid, grouped by (model, fraction, images per door)."""

    def __init__(self, results: Sequence[RunResult]):
        if not results:
            raise ReportError("no evaluated runs (metrics.json with summary.json) were found")
        self.results = list(results)
        self.groups: dict[tuple[str, float, int], list[RunResult]] = {}
        for r in self.results:
            self.groups.setdefault(r.key, []).append(r)
        self.main_images = max(k[2] for k in self.groups)
        self.fractions = sorted({k[1] for k in self.groups})
        self.models = [m for m in MODELS if any(k[0] == m for k in self.groups)]
        self.ablation_images = sorted({k[2] for k in self.groups if k[0] == "ssnp"})
        self.reward_std = float(self.results[0].metrics["reward_std"])
        # Regret of a uniformly random candidate; runs evaluated before it was recorded lack it.
        self.random_regret: float | None = self.results[0].metrics.get("random_regret")

    def runs(self, model: str, fraction: float, images: int | None = None) -> list[RunResult]:
        """The runs of a group, sorted by seed (``images`` defaults to the main value)."""
        key = (model, fraction, self.main_images if images is None else images)
        return sorted(self.groups.get(key, []), key=lambda r: r.metrics["seed"])

    def curve(
        self, model: str, fraction: float, metric: str, images: int | None = None
    ) -> Curve | None:
        """The group's curve of ``metric`` (regret, regret_optimum or rmse), None if absent."""
        runs = self.runs(model, fraction, images)
        if not runs:
            return None
        length = min(len(r.metrics[metric]) for r in runs)
        values = np.array([r.metrics[metric][:length] for r in runs])
        if len(runs) >= 2:
            ci = ci95(values, axis=0)
        else:
            ci = np.asarray(runs[0].metrics[f"{metric}_ci"][:length])
        return Curve(np.arange(length), values.mean(axis=0), ci, len(runs))


def percent(fraction: float) -> str:
    return f"{100 * fraction:g} %"


def seconds(value: float) -> str:
    """A wall time [s] with three significant digits (whole seconds from 100 s)."""
    return f"{value:.0f}" if value >= 100 else f"{value:.3g}"


def fmt(curve: Curve, i: int) -> str:
    """``mean ± half-width`` of a curve at index ``i``."""
    return f"{curve.mean[i]:.3f} ± {curve.ci[i]:.3f}"


# --------------------------------------------------------------------------- claims


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims, what was measured, the rule applied and the verdict."""

    number: int
    statement: str
    criterion: str
    measured: str
    verdict: str  # "holds", "fails" or "not measured"


def _verdict(checks: list[bool]) -> str:
    if not checks:
        return "not measured"
    return "holds" if all(checks) else "fails"


def claim_zero_shot_beats_np(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        s, n = g.curve("ssnp", f, "regret"), g.curve("np", f, "regret")
        if s and n:
            checks.append(bool(s.mean[0] < n.mean[0]))
            parts.append(f"{percent(f)}: SSNP {fmt(s, 0)} vs NP {fmt(n, 0)}")
    return Claim(
        1,
        "At x = 0, SSNP's regret is below NP's at every labeled fraction.",
        "mean regret at x = 0 over seeds, SSNP < NP at every fraction",
        "; ".join(parts) or "no SSNP/NP pair",
        _verdict(checks),
    )


def claim_ssnp_plateaus(g: Grid) -> Claim:
    checks, parts = [], []
    for f in [f for f in g.fractions if f <= 0.25 + 1e-9]:
        s, n = g.curve("ssnp", f, "regret"), g.curve("np", f, "regret")
        if not (s and n) or len(s.x) <= PLATEAU_X or len(n.x) <= PLATEAU_X:
            continue
        s_late, n_late = s.mean[PLATEAU_X] - s.mean[-1], n.mean[PLATEAU_X] - n.mean[-1]
        s_total = s.mean[0] - s.mean[-1]
        share = f"{100 * (s.mean[0] - s.mean[PLATEAU_X]) / s_total:.0f} %" if s_total > 0 else "n/a"
        checks.append(bool(n_late > 0 and n_late > s_late))
        parts.append(
            f"{percent(f)}: from x = {PLATEAU_X} to {s.x[-1]} SSNP improves by {s_late:.3f}, "
            f"NP by {n_late:.3f} (SSNP's share of its improvement reached by x = {PLATEAU_X}: "
            f"{share})"
        )
    return Claim(
        2,
        f"SSNP's regret stops improving after about {PLATEAU_X} actions at 10 % and 25 % "
        "labeled, while NP keeps improving.",
        f"at fractions <= 25 %: NP's regret drop from x = {PLATEAU_X} to 10 is positive and "
        "larger than SSNP's",
        "; ".join(parts) or "no SSNP/NP pair at <= 25 % with x > 4",
        _verdict(checks),
    )


def claim_ns_does_not_adapt(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        ns, s = g.curve("ns", f, "regret"), g.curve("ssnp", f, "regret")
        if ns:
            change = ns.mean[-1] - ns.mean[0]
            checks.append(bool(abs(change) <= NS_FLAT_TOLERANCE))
            contrast = f", SSNP {s.mean[-1] - s.mean[0]:+.3f}" if s else ""
            parts.append(f"{percent(f)}: NS regret x = 0 -> {ns.x[-1]}: {change:+.3f}{contrast}")
    return Claim(
        3,
        "NS does not adapt: its regret barely changes with the number of context actions.",
        f"NS's regret moves by at most {NS_FLAT_TOLERANCE} from x = 0 to 10, at every fraction",
        "; ".join(parts) or "no NS run",
        _verdict(checks),
    )


def claim_zero_shot_matches_ns(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        s, ns = g.curve("ssnp", f, "regret"), g.curve("ns", f, "regret")
        if s and ns:
            tolerance = max(COMPARABLE_TOLERANCE, s.ci[0] + ns.ci[0])
            checks.append(bool(s.mean[0] <= ns.mean[0] + tolerance))
            parts.append(f"{percent(f)}: SSNP {fmt(s, 0)} vs NS {fmt(ns, 0)}")
    return Claim(
        4,
        "At x = 0, SSNP is comparable to NS.",
        f"SSNP's x = 0 regret at most NS's + max({COMPARABLE_TOLERANCE}, summed 95 % "
        "half-widths) at every fraction",
        "; ".join(parts) or "no SSNP/NS pair",
        _verdict(checks),
    )


def claim_more_images_help(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        curves = {m: g.curve("ssnp", f, "rmse", m) for m in g.ablation_images}
        curves = {m: c for m, c in curves.items() if c}
        if len(curves) >= 2:
            lo, hi = min(curves), max(curves)
            checks.append(bool(curves[hi].mean[0] < curves[lo].mean[0]))
            seq = ", ".join(f"m={m}: {c.mean[0]:.4f}" for m, c in curves.items())
            parts.append(f"{percent(f)}: RMSE at x = 0 [m] {seq}")
    return Claim(
        5,
        "More images per door lower the RMSE, even with few labels.",
        "SSNP's RMSE at x = 0 with the most images per door below that with the fewest, at "
        "every fraction",
        "; ".join(parts) or "no images-per-door ablation",
        _verdict(checks),
    )


def claim_ssnp_trains_faster(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        s, ns = g.runs("ssnp", f), g.runs("ns", f)
        if s and ns:
            s_t = np.mean([r.train_seconds for r in s])
            ns_t = np.mean([r.train_seconds for r in ns])
            checks.append(bool(s_t < ns_t))
            parts.append(
                f"{percent(f)}: SSNP {seconds(s_t)} s vs NS pretrain + finetune {seconds(ns_t)} s"
            )
    return Claim(
        6,
        "SSNP trains faster than NS pretraining plus finetuning.",
        "mean training wall time over seeds, SSNP < NS (both phases) at every fraction",
        "; ".join(parts) or "no SSNP/NS pair",
        _verdict(checks),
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


# --------------------------------------------------------------------------- figures


def _panels(n: int, title: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.6), sharey=True, squeeze=False)
    fig.suptitle(title)
    return fig, axes[0]


def _band(ax, curve: Curve, label: str, color: str | None = None, **kw) -> None:
    ax.plot(curve.x, curve.mean, marker="o", ms=3, label=label, color=color, **kw)
    ax.fill_between(curve.x, curve.mean - curve.ci, curve.mean + curve.ci, alpha=0.2, color=color)


def plot_models(
    g: Grid,
    metric: str,
    ylabel: str,
    title: str,
    path: Path,
    reference: tuple[float, str] | None = None,
) -> None:
    """One panel per labeled fraction, one curve with its band per model.

    ``reference`` (value, label) is drawn as a dotted horizontal line on every panel.
    """
    fig, axes = _panels(len(g.fractions), title)
    for ax, f in zip(axes, g.fractions, strict=True):
        for model in g.models:
            curve, about = g.curve(model, f, metric), info(model)
            if curve and about.reference:  # dashed, without a band
                ax.plot(curve.x, curve.mean, ls="--", lw=1.2, label=about.label, color=about.color)
            elif curve:
                _band(ax, curve, about.label, about.color)
        if reference is not None:
            ax.axhline(reference[0], color="k", lw=1, ls=":", label=reference[1])
        ax.set(title=f"{percent(f)} labeled", xlabel="labeled actions of the test door x")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(ylabel)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


def plot_images_per_door(g: Grid, path: Path) -> None:
    """SSNP RMSE against x for each number of images per door, one panel per fraction."""
    fig, axes = _panels(len(g.fractions), "SSNP: reward RMSE by images per door")
    cmap = __import__("matplotlib").colormaps["viridis"]
    for ax, f in zip(axes, g.fractions, strict=True):
        for i, m in enumerate(g.ablation_images):
            curve = g.curve("ssnp", f, "rmse", m)
            if curve:
                color = cmap(i / max(1, len(g.ablation_images) - 1) * 0.85)
                _band(ax, curve, f"{m} image{'s' if m > 1 else ''}", color)
        ax.axhline(g.reward_std, color="k", lw=1.2, label="std of test rewards")
        ax.set(title=f"{percent(f)} labeled", xlabel="labeled actions of the test door x")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("reward RMSE [m]")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def train_time_rows(g: Grid) -> list[dict[str, Any]]:
    """Mean and spread of training wall time per model and fraction (main runs)."""
    rows = []
    for f in g.fractions:
        for model in g.models:
            runs = g.runs(model, f)
            if not runs:
                continue
            row = {"model": model, "labeled": f, "n_seeds": len(runs)}
            fields = ["train_seconds"]
            if info(model).pretrains:
                fields += ["pretrain_seconds", "finetune_seconds"]
            for field in fields:
                values = [float(r.summary[field]) for r in runs if field in r.summary]
                if values:
                    row[field] = float(np.mean(values))
                    row[f"{field}_std"] = float(np.std(values))
            row["total_seconds"] = float(np.mean([r.train_seconds for r in runs]))
            rows.append(row)
    return rows


def plot_train_time(rows: list[dict[str, Any]], fractions: list[float], path: Path) -> None:
    """Bars of training wall time per fraction; NS stacked as pretraining + finetuning."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    width = 0.8 / len(MODELS)
    for j, model in enumerate(MODELS):
        for i, f in enumerate(fractions):
            row = next((r for r in rows if r["model"] == model and r["labeled"] == f), None)
            if row is None:
                continue
            pos = i + (j - (len(MODELS) - 1) / 2) * width
            color, name = info(model).color, info(model).label
            label = name if i == 0 else None
            if "pretrain_seconds" in row and "finetune_seconds" in row:
                ax.bar(
                    pos,
                    row["pretrain_seconds"],
                    width,
                    color=color,
                    label=f"{name}: pretraining" if i == 0 else None,
                )
                ax.bar(
                    pos,
                    row["finetune_seconds"],
                    width,
                    bottom=row["pretrain_seconds"],
                    color=color,
                    alpha=0.5,
                    hatch="//",
                    label=f"{name}: finetuning" if i == 0 else None,
                )
            else:
                ax.bar(pos, row["total_seconds"], width, color=color, label=label)
    ax.set_xticks(range(len(fractions)), [f"{percent(f)} labeled" for f in fractions])
    ax.set(ylabel="training wall time [s]", title="Training wall time (mean over seeds)")
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


# --------------------------------------------------------------------------- report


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
    seeds = sorted({r.metrics["seed"] for r in g.results})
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
        f"{g.main_images} images per door (ablation: {', '.join(map(str, g.ablation_images))}).",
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
        f"{sum(r.train_seconds for r in g.results) / 3600:.2f} h of training.",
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
    ``adapt_summary`` its numbers for ``summary.json``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    g = Grid(results)
    write_figures(g, out)
    time_rows = train_time_rows(g)
    plot_train_time(time_rows, g.fractions, out / "fig_train_time.png")
    claim_list = claims(g)
    write_text(out / "report.md", render_markdown(g, claim_list, time_rows, adapt_section, command))
    summary = report_summary(g, claim_list, time_rows, adapt_summary or [])
    write_json(out / "summary.json", summary)
    return summary


def write_figures(g: Grid, out: Path) -> None:
    """Figure 4 (against the best candidate and the true optimum), the RMSE and the
    images-per-door figures."""
    random = None if g.random_regret is None else (g.random_regret, "random candidate")
    plot_models(
        g,
        "regret",
        "regret",
        "Regret against labeled actions (Figure 4)",
        out / "fig4_regret.png",
        reference=random,
    )
    plot_models(
        g,
        "regret_optimum",
        "regret vs true optimum",
        "Regret against the door's true optimum",
        out / "fig4_regret_optimum.png",
    )
    plot_models(
        g, "rmse", "reward RMSE [m]", "Reward RMSE against labeled actions", out / "fig_rmse.png"
    )
    plot_images_per_door(g, out / "fig_images_per_door.png")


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


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog="python -m learning.report",
        description="Figures, claims table, report.md and summary.json from evaluated runs "
        "(learning.experiments writes them itself; this regenerates them).",
    )
    parser.add_argument("--runs-dir", required=True, help="directory holding the run directories")
    parser.add_argument("--out", required=True, help="report directory")
    parser.add_argument(
        "--adapt-dir", help="directory of learning.adapt outputs to include (default: OUT/adapt)"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    from learning.adapt import load_adapt_section

    args = build_parser().parse_args(argv)
    adapt_dir = Path(args.adapt_dir) if args.adapt_dir else Path(args.out) / "adapt"
    section, numbers = load_adapt_section(adapt_dir, Path(args.out))
    try:
        write_report(
            load_results(args.runs_dir), args.out, adapt_section=section, adapt_summary=numbers
        )
    except ReportError as exc:
        print(f"error: {exc} under {args.runs_dir}", file=sys.stderr)
        return 2
    print(f"report -> {Path(args.out) / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
