"""The report's figures: Figure 4 (regret against labeled actions, against the best candidate
and against the true optimum), the appendix's RMSE and images-per-door figures, and the
training wall times."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from doors.atomic import save_figure
from learning.registry import info, main_model, models
from learning.report.results import Curve, Grid, percent

if TYPE_CHECKING:
    import numpy as np
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

FIGURES = (
    "fig4_regret.png",
    "fig4_regret_optimum.png",
    "fig_rmse.png",
    "fig_images_per_door.png",
    "fig_train_time.png",
)


def _panels(n: int, title: str) -> tuple[Figure, np.ndarray]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.6), sharey=True, squeeze=False)
    fig.suptitle(title)
    return fig, axes[0]


def _band(ax: Axes, curve: Curve, label: str, color: str | None = None, **kw: Any) -> None:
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
    title = f"{info(main_model()).label}: reward RMSE by images per door"
    fig, axes = _panels(len(g.fractions), title)
    cmap = __import__("matplotlib").colormaps["viridis"]
    for ax, f in zip(axes, g.fractions, strict=True):
        for i, m in enumerate(g.ablation_images):
            curve = g.curve(main_model(), f, "rmse", m)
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


def plot_train_time(rows: list[dict[str, Any]], fractions: list[float], path: Path) -> None:
    """Bars of training wall time per fraction; NS stacked as pretraining + finetuning."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    present = {r["model"] for r in rows}
    shown = [m for m in models() if m in present]
    width = 0.8 / max(1, len(shown))
    for j, model in enumerate(shown):
        for i, f in enumerate(fractions):
            row = next((r for r in rows if r["model"] == model and r["labeled"] == f), None)
            if row is None:
                continue
            pos = i + (j - (len(shown) - 1) / 2) * width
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
