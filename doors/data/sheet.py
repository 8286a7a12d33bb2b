"""A contact sheet of a door store (what ``python -m doors.show`` draws).

One row per item: its images side by side (each labelled with its joint coordinate: a door's
angle, a slider's displacement), and above them its kind, its parameters and the rewards of its
stored actions next to the optimum's. Only items of complete blocks are shown.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from doors.atomic import save_figure
from doors.cli import needs_extra
from doors.errors import DatasetError
from planning.contact import OUTCOMES

with needs_extra(__name__, "learning"):  # without it, MissingExtra names the learning extra
    import matplotlib

    matplotlib.use("Agg")  # files only, never a window

    import matplotlib.pyplot as plt
    import zarr

    from doors.data.integrity import read_split
    from doors.data.store import (
        COMPLETE_ARRAY,
        SPLITS,
        GenerateConfig,
        open_store,
        read_config,
        store_array,
        store_group,
    )

IMAGE_INCHES = 1.1
"""Size of one image on the sheet [inches]."""


def door_caption(
    params: dict, rewards: np.ndarray, optimal_reward: float, outcomes: np.ndarray
) -> str:
    """Two lines: the door's kinematics and size, then its actions' rewards [cm], each marked
    with its outcome's initial (c completed, s slipped, j jammed, l limit)."""
    kinematics = (
        f"{params['hinge_side']} hinge, handle {100 * params['handle_offset']:.1f} cm from it, "
        f"limit {math.degrees(params['opening_limit']):.0f}°, door "
        f"{100 * params['width']:.1f}×{100 * params['height']:.1f} cm"
    )
    return _with_rewards(kinematics, rewards, optimal_reward, outcomes)


def slider_caption(
    params: dict, rewards: np.ndarray, optimal_reward: float, outcomes: np.ndarray
) -> str:
    """:func:`door_caption` of a slider: its track's direction, travel and rest, then rewards."""
    rest = params["rest_fraction"]
    kinematics = (
        f"slider at {math.degrees(params['axis_angle']):.0f}°, travel "
        f"{100 * params['travel']:.1f} cm, resting "
        + ("in the middle" if rest == 0.5 else f"at {100 * rest:.0f} % of it")
    )
    return _with_rewards(kinematics, rewards, optimal_reward, outcomes)


CAPTIONS = {"door": door_caption, "slider": slider_caption}
"""Each kind's caption, and the unit its images' joint coordinates are labelled in."""
COORDINATE_LABELS = {
    "door": lambda q: f"q = {math.degrees(q):.0f}°",
    "slider": lambda q: f"q = {100 * q:.1f} cm",
}


def _with_rewards(
    kinematics: str, rewards: np.ndarray, optimal_reward: float, outcomes: np.ndarray
) -> str:
    shown = " ".join(
        f"{100 * r:.1f}{OUTCOMES[o][0]}" for r, o in zip(rewards, outcomes, strict=True)
    )
    legend = "/".join(f"{name[0]} {name}" for name in OUTCOMES)
    return f"{kinematics}\nrewards [cm]: {shown}  (optimum {100 * optimal_reward:.1f}; {legend})"


def select_doors(
    root: zarr.Group, config: GenerateConfig, split: str, n_doors: int, start: int = 0
) -> list[int]:
    """The first ``n_doors`` door indices ``>= start`` of ``split`` that lie in complete blocks."""
    complete = np.asarray(store_array(root, f"{split}/{COMPLETE_ARRAY}")[:], dtype=bool)
    doors = [
        index
        for block in np.flatnonzero(complete)
        for index in range(*config.block_range(split, int(block)))
        if index >= start
    ][:n_doors]
    if not doors:
        raise DatasetError(f"no door at or after {start} in a complete {split} block")
    return doors


def contact_sheet(
    path: str | os.PathLike, split: str, n_doors: int, out: str | os.PathLike, start: int = 0
) -> Path:
    """Write the sheet of doors ``start ..`` of ``split`` (complete blocks only) to ``out``."""
    if split not in SPLITS:
        raise DatasetError(f"split must be one of {SPLITS}, got {split!r}")
    root = open_store(path)
    config = read_config(root)
    doors = select_doors(root, config, split, n_doors, start)
    group, rows = store_group(root, split), np.asarray(doors)
    images = read_split(group, "images", rows)
    angles = read_split(group, "image_angles", rows)
    rewards = read_split(group, "rewards", rows)
    outcomes = read_split(group, "outcomes", rows)
    optimal = read_split(group, "optimal_reward", rows)
    texts = read_split(group, "params/json", rows)

    m = images.shape[1]
    # Laid out by hand, in inches: per row a caption band, then the images with their labels.
    caption, label, gap = 0.32, 0.14, 0.06
    row_height = caption + IMAGE_INCHES + label + gap
    width = max(m * (IMAGE_INCHES + gap), 6.0) + gap
    height = len(doors) * row_height + gap
    fig = plt.figure(figsize=(width, height))
    for row, index in enumerate(doors):
        top = height - gap - row * row_height
        params = json.loads(str(texts[row]))
        kind = config.kind(index)
        fig.text(
            gap / width,
            (top - 0.02) / height,
            f"{split} {kind} {index}: "
            + CAPTIONS[kind](params, rewards[row], float(optimal[row]), outcomes[row]),
            fontsize=7,
            va="top",
            ha="left",
        )
        for k in range(m):
            left = gap + k * (IMAGE_INCHES + gap)
            bottom = top - caption - IMAGE_INCHES
            ax = fig.add_axes(
                (left / width, bottom / height, IMAGE_INCHES / width, IMAGE_INCHES / height)
            )
            ax.imshow(images[row, k], interpolation="nearest")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_xlabel(COORDINATE_LABELS[kind](float(angles[row, k])), fontsize=6, labelpad=1)
    out = Path(out)
    save_figure(fig, out, dpi=150, bbox_inches=None)
    return out
