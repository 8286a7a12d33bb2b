"""Tables, causes of disagreement and the scatter plot of ``bench.physics``."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from doors.atomic import save_figure

if TYPE_CHECKING:
    from bench.physics import Pair, Summary

PUSHED_BACK = 0.01
"""A door that lost more than this angle [rad] while held was pushed back closed by the grasp."""


def reason(pair: Pair) -> str:
    """The main cause of a pair's disagreement, in words, from what both simulations recorded.

    PyBullet's reward splits into the distance the door had moved when the gripper let go and the
    distance it coasted afterwards; whichever differs more from the analytic model is the cause.
    """
    ph, p = pair.physics, pair.params
    coast = (ph.displacement - ph.displacement_at_release) / pair.optimum
    held = (ph.displacement_at_release - pair.analytic) / pair.optimum
    if abs(coast) >= abs(held):
        if coast > 0:
            return (
                f"after the gripper let go the door coasted on by {coast:.0%} of the optimum "
                f"(hinge damping {p.damping:.2g} N·m·s/rad, friction {p.friction:.2g} N·m); "
                "the analytic door stops dead"
            )
        return (
            f"the gripper had pushed the door back before letting go, and it swung shut by "
            f"{-coast:.0%} of the optimum; the analytic grasp only pulls"
        )
    when = (
        f"analytic {pair.outcome}"
        + ("" if pair.event_time is None else f" at {pair.event_time:.2f} s")
        + ", PyBullet "
        + ("held to the end" if ph.release_time is None else f"let go at {ph.release_time:.2f} s")
    )
    if pair.outcome == "jammed":
        return (
            f"{when}: the analytic friction cone stops the door, while the point grasp keeps "
            "dragging it by the tangential part of the pull"
        )
    end = len(ph.q) - 1 if ph.release_step is None else ph.release_step
    if ph.q[: end + 1].max() - ph.q[end] > PUSHED_BACK:
        return f"{when}: the grasp pushed the door back closed while holding it"
    direction = "further" if held > 0 else "less far"
    return f"{when}: while held the door went {abs(held):.0%} of the optimum {direction}"


def worst(results: list[Pair], k: int) -> list[Pair]:
    """The ``k`` pairs with the largest |PyBullet - analytic| (relative to the optimum)."""
    return sorted(results, key=lambda r: -abs(r.difference))[:k]


def worst_table(results: list[Pair], k: int) -> str:
    """A Markdown table of the worst disagreements: door, action, both rewards, the cause."""
    lines = [
        "| hinge | offset [m] | standoff [m] | limit [rad] | action (ψ, ρ̂, θ̂) "
        "| analytic | PyBullet | cause |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in worst(results, k):
        p = r.params
        psi, radius, goal = r.action
        lines.append(
            f"| {p.hinge_side} | {p.handle_offset:.3f} | {p.handle_standoff:.3f} "
            f"| {p.opening_limit:.2f} | ({psi:.2f}, {radius:.3f}, {goal:.2f}) "
            f"| {r.analytic / r.optimum:.2f} ({r.outcome}) "
            f"| {r.physics.displacement / r.optimum:.2f} | {reason(r)} |"
        )
    return "\n".join(lines)


def summary_table(s: Summary, batch: int) -> str:
    """The headline figures and the time per action of both models, as Markdown tables."""
    rows = [
        ("pairs (door, action)", f"{s.pairs} ({s.preset}, seed {s.seed})"),
        ("Spearman rank correlation", f"{s.spearman:.3f}"),
        ("… PyBullet measured when the gripper lets go", f"{s.spearman_at_release:.3f}"),
        ("agreement on success (reward > ½ optimum)", f"{s.success_agreement:.1%}"),
        (
            "success rate analytic / PyBullet",
            f"{s.success_rate_analytic:.1%} / {s.success_rate_physics:.1%}",
        ),
        ("mean abs. difference / optimum", f"{s.mean_abs_diff:.3f}"),
        ("mean difference (PyBullet − analytic) / optimum", f"{s.mean_diff:+.3f}"),
        ("… of which coasting after the gripper lets go", f"{s.mean_coast:+.3f}"),
        ("optimal action, PyBullet / analytic (worst door)", f"{s.optimum_ratio_min:.3f}"),
        (
            "proposed: analytic with coasting after a slip, Spearman",
            f"{s.spearman_with_coasting:.3f}",
        ),
        ("proposed: … mean abs. difference / optimum", f"{s.mean_abs_diff_with_coasting:.3f}"),
        (
            f"ranking: {s.ranking_doors} doors × {s.ranking_actions} actions, median Spearman",
            f"{s.ranking_spearman:.3f}",
        ),
        ("ranking: same best action", f"{s.ranking_top_agreement:.0%}"),
        ("ranking: PyBullet regret of the analytic choice / optimum", f"{s.ranking_regret:.3f}"),
    ]
    timing = [
        ("analytic, one action (door model built)", s.seconds_per_action_analytic),
        (
            f"analytic, {batch} actions on one door, per action",
            s.seconds_per_action_analytic_batched,
        ),
    ]
    lines = ["| figure | value |", "|---|---|"]
    lines += [f"| {name} | {value} |" for name, value in rows]
    lines += ["", "| time per action | seconds | PyBullet / this |", "|---|---|---|"]
    lines += [f"| {n} | {t:.3g} | {s.seconds_per_action_physics / t:,.0f}× |" for n, t in timing]
    lines += [
        f"| PyBullet, one action (URDF loaded) | {s.seconds_per_action_physics:.3g} | 1× |",
        f"| … of which loading the URDF | {s.seconds_per_load_physics:.3g} | |",
    ]
    return "\n".join(lines)


def plot(results: list[Pair], summary: Summary, path: str | os.PathLike, success: float) -> None:
    """Scatter of analytic against PyBullet rewards (fractions of the optimum), written atomically.

    Left: PyBullet's reward at rest; right: at the moment the gripper let go, without coasting.
    ``success`` is the success threshold (fraction of the optimum), drawn as dashed lines.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    optimum = np.array([r.optimum for r in results])
    analytic = np.array([r.analytic for r in results]) / optimum
    outcomes = np.array([r.outcome for r in results])
    panels = (
        ("PyBullet at rest", [r.physics.displacement for r in results], summary.spearman),
        (
            "PyBullet when the gripper lets go",
            [r.physics.displacement_at_release for r in results],
            summary.spearman_at_release,
        ),
    )
    colors = {
        "completed": "tab:green",
        "slipped": "tab:orange",
        "jammed": "tab:red",
        "limit": "tab:blue",
    }
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), sharey=True, constrained_layout=True)
    top = 1.05
    for ax, (title, values, rho) in zip(axes, panels, strict=True):
        physics = np.array(values) / optimum
        top = max(top, float(physics.max()) * 1.02, float(analytic.max()) * 1.02)
        for outcome, color in colors.items():
            mask = outcomes == outcome
            if mask.any():
                ax.scatter(
                    analytic[mask], physics[mask], s=12, c=color, alpha=0.7,
                    label=f"analytic: {outcome} ({mask.sum()})",
                )  # fmt: skip
        ax.axvline(success, color="0.8", lw=0.8, ls="--")
        ax.axhline(success, color="0.8", lw=0.8, ls="--")
        ax.set_title(f"{title}: Spearman {rho:.3f}", fontsize=10)
        ax.set_xlabel("analytic reward / optimum")
    for ax in axes:
        ax.plot([0, top], [0, top], color="0.5", lw=0.8)
        ax.set(xlim=(0, top), ylim=(0, top))
    axes[0].set_ylabel("PyBullet reward / optimum")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.suptitle(f"{summary.pairs} random {summary.preset} doors and actions", fontsize=10)
    save_figure(fig, path, dpi=110, bbox_inches=None)
