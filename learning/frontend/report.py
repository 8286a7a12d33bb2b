"""The geometry front-end's report: ``report.json`` and ``report.md`` of a trained front-end.

The keypoint error [pixels] per keypoint and per band of door angle on the test views, the
visibility flags' accuracy, and each geometry parameter's error on the training and the test
doors in units of its spread over the training doors.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch
import zarr
from torch import Tensor

from doors.data.keypoints import KEYPOINTS
from doors.data.store import KIND, store_rows
from doors.mechanism import MECHANISMS
from learning.frontend.model import FrontEnd

ANGLE_BANDS = (0, 30, 60, 90, 120, 180)
"""Edges of the door-angle bands of the keypoint report [degrees]."""


def geometry_errors(frontend: FrontEnd, descriptors: Tensor, geometry: Tensor) -> dict[str, float]:
    """Each parameter's RMSE in units of its spread over the training doors, over the items
    whose kind has it."""
    with torch.no_grad():
        loc, _ = frontend.head(descriptors)
    error = (loc - frontend.scale.normalise(geometry)).square().nanmean(0).sqrt()
    return {name: float(error[i]) for i, name in enumerate(frontend.geometry)}


def keypoint_errors(
    pixels: Tensor,
    visible: Tensor,
    truth: np.ndarray,
    truth_visible: np.ndarray,
    angles: np.ndarray,
) -> dict[str, Any]:
    """Pixel error (Euclidean distance) of the keypoints the labels call visible: the median
    and mean per keypoint over all test views and per band of door angle
    (:data:`ANGLE_BANDS`), the number of views in each band, and the accuracy of the
    visibility flags (probability > 0.5)."""
    distance = (pixels.numpy() - truth).astype(np.float64)
    distance = np.sqrt(np.square(distance).sum(-1))  # (n, m, K); NaN where behind the camera
    degrees = np.degrees(angles)
    report: dict[str, Any] = {"bands_deg": list(ANGLE_BANDS), "per_keypoint": {}, "views": []}
    bands = list(zip(ANGLE_BANDS[:-1], ANGLE_BANDS[1:], strict=True))
    for low, high in bands:
        report["views"].append(int(((degrees >= low) & (degrees < high)).sum()))
    for k, name in enumerate(KEYPOINTS):
        seen = truth_visible[..., k]
        row: dict[str, Any] = {
            "median_px": _stat(np.median, distance[..., k][seen]),
            "mean_px": _stat(np.mean, distance[..., k][seen]),
            "median_px_by_band": [],
        }
        for low, high in bands:
            mask = seen & (degrees >= low) & (degrees < high)
            row["median_px_by_band"].append(_stat(np.median, distance[..., k][mask]))
        report["per_keypoint"][name] = row
    report["visibility_accuracy"] = float(((visible.numpy() > 0.5) == truth_visible).mean())
    return report


def door_angles(group: zarr.Group) -> np.ndarray:
    """The views' door angles [rad], NaN for a slider's (whose ``image_angles`` are its joint
    coordinate [m]): the angle bands are of doors."""
    angles = store_rows(group, "image_angles").astype(np.float64)
    if KIND in group:
        angles[store_rows(group, KIND) != MECHANISMS.index("door")] = np.nan
    return angles


def _stat(fn: Callable[[np.ndarray], Any], values: np.ndarray) -> float | None:
    return float(fn(values)) if values.size else None


def report_markdown(report: dict[str, Any]) -> str:
    """``report.md``: the two tables of ``report.json``."""
    kp = report["keypoints"]
    bands = kp["bands_deg"]
    heads = [f"{a}–{b}°" for a, b in zip(bands[:-1], bands[1:], strict=True)]
    lines = [
        f"# Geometry front-end {report['run']}",
        "",
        f"Store `{report['data']}`; {report['n_train_doors']} training doors (keypoint net on the "
        f"first {report['config']['keypoint_doors']}), {report['n_test_doors']} test doors.",
        "",
        "## Keypoint error on the test views [pixels at 64 px], visible keypoints",
        "",
        "| keypoint | median | mean | " + " | ".join(f"median {h}" for h in heads) + " |",
        "|---|---|---|" + "---|" * len(heads),
    ]
    fmt = lambda v: "–" if v is None else f"{v:.2f}"  # noqa: E731
    for name, row in kp["per_keypoint"].items():
        cells = [fmt(v) for v in row["median_px_by_band"]]
        lines.append(
            f"| {name} | {fmt(row['median_px'])} | {fmt(row['mean_px'])} | "
            + " | ".join(cells)
            + " |"
        )
    lines += [
        "| views in band | | | " + " | ".join(str(v) for v in kp["views"]) + " |",
        "",
        f"Visibility flags right: {kp['visibility_accuracy']:.3f} of test keypoints.",
        "",
        "## Geometry error [RMSE / the parameter's spread over the training doors]",
        "",
        "| parameter | training doors | test doors |",
        "|---|---|---|",
    ]
    for name in report["train_error"]:
        lines.append(
            f"| {name} | {report['train_error'][name]:.3f} | {report['test_error'][name]:.3f} |"
        )
    return "\n".join(lines) + "\n"
