"""Matplotlib figures of rollouts (a door from above, a slider from the front) and of the reward
landscape."""

from __future__ import annotations

from doors.errors import require

matplotlib = require("matplotlib", "learning")
matplotlib.use("Agg")  # files only; never needs a display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import doors  # noqa: E402
from doors.atomic import save_figure  # noqa: E402
from planning.rollout import Rollout  # noqa: E402

_MARKERS = {"slipped": "x", "jammed": "s", "limit": "|"}


def _leaf(params: doors.DoorParams, kinematics: doors.DoorKinematics, q: float) -> np.ndarray:
    """(2, 2) top-view segment (x, y) of the door's front surface at angle ``q``."""
    axis = kinematics.hinge_axis
    along = np.array([params.hinge_sign, 0.0, 0.0])  # closed leaf, from the hinge
    turned = (
        along * np.cos(q)
        + np.cross(axis, along) * np.sin(q)
        + axis * (axis @ along) * (1 - np.cos(q))
    )
    hinge = kinematics.hinge_point
    return np.stack([hinge, hinge + params.width * turned])[:, :2]


def plot_rollouts(
    params: doors.Mechanism,
    rollouts: list[tuple[str, Rollout]],
    path: str,
) -> None:
    """Save a figure of labelled rollouts: the door from above (``x`` right, ``y`` away from the
    robot, which stands below the figure) with each planned path (dashed), the grasp point's true
    path (solid) and where it slipped (x), jammed (square) or hit the limit (bar); and q(t).
    A slider is drawn from the front, as the robot sees it (``x`` right, ``z`` up)."""
    if isinstance(params, doors.SliderParams):
        _plot_slider_rollouts(params, rollouts, path)
        return
    kinematics = doors.DoorKinematics(params)
    fig, (top, angle) = plt.subplots(1, 2, figsize=(11, 5))
    half = params.board_width / 2
    top.fill_between([-half, half], 0, params.board_thickness, color="0.8", label="board")
    closed = _leaf(params, kinematics, 0.0)
    top.plot(closed[:, 0], closed[:, 1], color="0.5", lw=3, ls=":", label="door, closed")
    for index, (label, run) in enumerate(rollouts):
        colour = f"C{index}"
        text = f"{label}: {run.outcome}, {1000 * run.displacement:.1f} mm"
        top.plot(run.gripper[:, 0], run.gripper[:, 1], ls="--", color=colour, lw=1)
        top.plot(run.handle[:, 0], run.handle[:, 1], color=colour, lw=2, label=text)
        leaf = _leaf(params, kinematics, float(run.q[-1]))
        top.plot(leaf[:, 0], leaf[:, 1], color=colour, lw=3, alpha=0.4)
        if run.event_point is not None:
            top.plot(*run.event_point[:2], _MARKERS[run.outcome], color=colour, ms=9, mew=2)
        angle.plot(run.times, np.degrees(run.q), color=colour, label=label)
    top.plot(*kinematics.hinge_point[:2], "ko", label="hinge")
    top.set(xlabel="x [m]", ylabel="y [m] (robot below)", title="door from above")
    top.set_aspect("equal")
    top.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    angle.axhline(np.degrees(params.opening_limit), color="0.5", ls=":", label="limit")
    angle.set(xlabel="time [s]", ylabel="door angle q [deg]", title="door angle")
    angle.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


def _plot_slider_rollouts(
    params: doors.SliderParams, rollouts: list[tuple[str, Rollout]], path: str
) -> None:
    fig, (front, travel) = plt.subplots(1, 2, figsize=(11, 5))
    half = params.board_width / 2
    front.fill_between([-half, half], 0, params.board_height, color="0.9", label="board")
    ends = np.stack([params.rest_point + q * params.axis for q in (params.lower, params.upper)])
    front.plot(ends[:, 0], ends[:, 2], color="0.5", lw=4, alpha=0.6, label="track")
    front.plot(params.rest_point[0], params.rest_point[2], "ko", label="handle at rest")
    for index, (label, run) in enumerate(rollouts):
        colour = f"C{index}"
        text = f"{label}: {run.outcome}, {1000 * run.displacement:.1f} mm"
        front.plot(run.gripper[:, 0], run.gripper[:, 2], ls="--", color=colour, lw=1)
        front.plot(run.handle[:, 0], run.handle[:, 2], color=colour, lw=2, label=text)
        if run.event_point is not None:
            front.plot(
                run.event_point[0], run.event_point[2], _MARKERS[run.outcome], color=colour,
                ms=9, mew=2,
            )  # fmt: skip
        travel.plot(run.times, 1000 * run.q, color=colour, label=label)
    front.set(xlabel="x [m]", ylabel="z [m]", title="slider from the front")
    front.set_aspect("equal")
    front.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    for limit in (params.lower, params.upper):
        travel.axhline(1000 * limit, color="0.5", ls=":")
    travel.set(xlabel="time [s]", ylabel="slider position q [mm]", title="slider position")
    travel.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


def plot_landscape(ratios: dict[str, np.ndarray], path: str) -> None:
    """Save histograms of reward / optimum of random actions, one panel per preset."""
    fig, axes = plt.subplots(1, len(ratios), figsize=(4 * len(ratios), 3.2), squeeze=False)
    for ax, (preset, values) in zip(axes[0], ratios.items(), strict=True):
        good = float(np.mean(values > 0.5))
        ax.hist(values.ravel(), bins=np.linspace(0, 1.05, 43), color="C0")
        ax.axvline(0.5, color="C3", ls="--")
        ax.set(
            title=f"{preset}: {100 * good:.1f} % above half",
            xlabel="reward / optimal reward",
            ylabel="actions",
        )
    fig.tight_layout()
    save_figure(fig, path)
