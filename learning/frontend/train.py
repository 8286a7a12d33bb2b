"""Train and measure the geometry front-end: ``python -m learning.frontend``.

Two stages, both on the renderer's labels of training doors, none on interactions:

1. ``keypoints``: :class:`~learning.frontend.model.KeypointNet` on the views of the first
   ``keypoint_doors`` training doors: an L1 loss [pixels] on the soft-argmax of every keypoint in
   frame, plus ``visibility_weight`` times the cross-entropy of the visibility flags.
2. ``head``: with the keypoint net frozen, :class:`~learning.frontend.model.GeometryHead` on
   every training door's views: the Gaussian negative log-likelihood of the door's standardised
   geometry. Each parameter's learned variance weighs its own error, so a parameter the views
   barely tell (the opening limit) cannot drown the ones they tell well.

A front-end directory holds ``config.json``, ``metrics.jsonl`` (one line per epoch),
``partial.pt`` (the checkpoint of an unfinished keypoint stage, removed at the end),
``frontend.pt`` (the trained front-end), ``train_geometry.npy`` (every training door's reading,
standardised, float32 (n, G) for the G names of the front-end's geometry (``GEOMETRY``, or
``MIXED_GEOMETRY`` on a store with sliders); what the ``-geo`` models train on) and, written last,
``report.json`` and ``report.md`` (learning.frontend.report). A killed run continues with
``--resume`` from its last keypoint epoch.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
import zarr
from torch import Tensor
from torch.nn.functional import binary_cross_entropy_with_logits
from tqdm import tqdm

from doors.atomic import save_torch, write_json, write_text
from doors.data.keypoints import KEYPOINTS
from doors.data.store import (
    KIND,
    array_shape,
    open_store,
    read_config,
    store_group,
    store_rows,
)
from doors.errors import DatasetError
from learning.data import shuffled_indices
from learning.frontend.config import FrontEndConfig
from learning.frontend.model import (
    IMAGE_SIZE,
    FrontEnd,
    geometry_names,
)
from learning.frontend.report import (
    door_angles,
    geometry_errors,
    keypoint_errors,
    report_markdown,
)
from learning.training.optim import optimiser_step, set_learning_rate
from learning.training.run_dir import (
    append_metrics,
    refuse_changes,
    refuse_existing,
    start_run_dir,
    truncate_metrics,
)

FILES = ("config.json", "metrics.jsonl", "partial.pt", "frontend.pt", "train_geometry.npy")
REPORT_FILES = ("report.json", "report.md")
_CHUNK_DOORS = 100  # doors read from the store (and encoded) at a time


# Reading the store --------------------------------------------------------------------------------
def _open(path: str) -> zarr.Group:
    if path == FrontEndConfig.data and not Path(path).exists():  # the default, not made yet
        raise DatasetError(
            f"{path} does not exist: the front-end's default store is the default store's doors "
            f"in the varied look; generate it with python -m doors.generate --appearance varied "
            f"--out {path} (or pass --data)"
        )
    root = open_store(path)
    resolution = array_shape(root, "train/images")[2]
    if resolution != IMAGE_SIZE:
        raise DatasetError(
            f"{path} holds {resolution} px images; the geometry front-end reads {IMAGE_SIZE} px "
            f"(generate the store with --resolution {IMAGE_SIZE})"
        )
    return root


def geometry_targets(
    group: zarr.Group, start: int, stop: int, names: tuple[str, ...]
) -> np.ndarray:
    """Items ``start .. stop-1``'s geometry (stop - start, len(names)) in the store's units,
    float32, NaN where an item's kind lacks the field (``MIXED_GEOMETRY``'s rules)."""
    columns = []
    for name in names:
        if name == KIND:
            column = store_rows(group, KIND, start, stop).astype(np.float64)
        elif name in ("axis_cos2", "axis_sin2"):
            angle = 2.0 * store_rows(group, "params/axis_angle", start, stop).astype(np.float64)
            column = np.cos(angle) if name == "axis_cos2" else np.sin(angle)
        else:
            column = store_rows(group, f"params/{name}", start, stop)
        columns.append(column)
    return np.stack(columns, -1).astype(np.float32)


def _in_frame(pixels: Tensor) -> Tensor:
    return torch.isfinite(pixels).all(-1) & ((pixels >= 0) & (pixels < IMAGE_SIZE)).all(-1)


# Stage 1: keypoints -------------------------------------------------------------------------------
def keypoint_loss(
    frontend: FrontEnd, images: Tensor, pixels: Tensor, visible: Tensor, visibility_weight: float
) -> tuple[Tensor, dict[str, Tensor]]:
    """The keypoint stage's loss of views uint8 (N, 64, 64, 3) and its terms: the mean L1
    [pixels] over the (column, row) of keypoints in frame, and the visibility cross-entropy."""
    readings = frontend.keypoints(images)
    in_frame = _in_frame(pixels)
    target = torch.where(in_frame.unsqueeze(-1), pixels, torch.zeros_like(pixels))
    l1 = ((readings.pixels - target).abs().sum(-1) * in_frame).sum() / in_frame.sum().clamp_min(1)
    bce = binary_cross_entropy_with_logits(readings.visible_logit, visible.float())
    return l1 + visibility_weight * bce, {
        "keypoint_l1": l1.detach(),
        "visibility_bce": bce.detach(),
    }


def _train_keypoints(frontend: FrontEnd, cfg: FrontEndConfig, out: Path, progress: bool) -> None:
    group = store_group(_open(cfg.data), "train")
    n = min(cfg.keypoint_doors, array_shape(group, "images")[0])
    images = torch.from_numpy(
        store_rows(group, "images", 0, n).reshape(-1, IMAGE_SIZE, IMAGE_SIZE, 3)
    )
    pixels = torch.from_numpy(store_rows(group, "keypoints", 0, n).reshape(-1, len(KEYPOINTS), 2))
    visible = torch.from_numpy(
        store_rows(group, "keypoint_visible", 0, n).reshape(-1, len(KEYPOINTS))
    )
    steps = math.ceil(len(images) / cfg.batch_views)
    optimizer = torch.optim.Adam(frontend.keypoints.parameters(), lr=cfg.lr)
    first = 0
    if (out / "partial.pt").is_file():
        state = torch.load(out / "partial.pt", weights_only=False)
        frontend.keypoints.load_state_dict(state["keypoints"])
        optimizer.load_state_dict(state["optimizer"])
        first = state["epoch"]
        truncate_metrics(out / "metrics.jsonl", _stage_up_to("keypoints", first))
    bar = tqdm(
        total=(cfg.keypoint_epochs - first) * steps,
        desc="frontend keypoints",
        disable=not progress,
        dynamic_ncols=True,
    )
    for epoch in range(first, cfg.keypoint_epochs):
        frontend.train()
        generator = torch.Generator().manual_seed(cfg.seed * 1000 + epoch)
        sums = {"keypoint_l1": 0.0, "visibility_bce": 0.0}
        for i, index in enumerate(shuffled_indices(len(images), cfg.batch_views, generator)):
            set_learning_rate(
                optimizer, cfg.learning_rate(epoch * steps + i, cfg.keypoint_epochs * steps)
            )
            loss, terms = keypoint_loss(
                frontend, images[index], pixels[index], visible[index], cfg.visibility_weight
            )
            optimiser_step(loss, optimizer)
            for k, v in terms.items():
                sums[k] += float(v) / steps
            bar.update()
            bar.set_postfix(epoch=epoch + 1, l1_px=f"{float(terms['keypoint_l1']):.2f}")
        append_metrics(out / "metrics.jsonl", {"stage": "keypoints", "epoch": epoch + 1, **sums})
        save_torch(
            {
                "keypoints": frontend.keypoints.state_dict(),
                "optimizer": optimizer.state_dict(),
                "epoch": epoch + 1,
            },
            out / "partial.pt",
        )
    bar.close()


# Stage 2: the geometry head ----------------------------------------------------------------------
@torch.no_grad()
def split_descriptors(
    frontend: FrontEnd, path: str, split: str, progress: bool
) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """Every door of ``split``: its views' descriptors (n, m, D), keypoint readings (pixels
    (n, m, K, 2) and visibility probabilities (n, m, K)) and geometry in the store's units."""
    frontend.eval()
    group = store_group(_open(path), split)
    n = array_shape(group, "images")[0]
    descriptors, pixels, visible, geometry = [], [], [], []
    for start in tqdm(
        range(0, n, _CHUNK_DOORS),
        desc=f"frontend reads {split}",
        disable=not progress,
        dynamic_ncols=True,
    ):
        stop = min(n, start + _CHUNK_DOORS)
        readings, d = frontend.view_descriptors(
            torch.from_numpy(store_rows(group, "images", start, stop))
        )
        m = d.shape[1]
        descriptors.append(d)
        pixels.append(readings.pixels.view(stop - start, m, len(KEYPOINTS), 2))
        visible.append(torch.sigmoid(readings.visible_logit).view(stop - start, m, -1))
        geometry.append(torch.from_numpy(geometry_targets(group, start, stop, frontend.geometry)))
    return torch.cat(descriptors), torch.cat(pixels), torch.cat(visible), torch.cat(geometry)


def _train_head(
    frontend: FrontEnd,
    cfg: FrontEndConfig,
    descriptors: Tensor,
    geometry: Tensor,
    out: Path,
    progress: bool,
) -> None:
    frontend.scale.fit(geometry)
    target = frontend.scale.normalise(geometry)
    finite = torch.isfinite(target)
    known = None if bool(finite.all()) else finite
    target = target.nan_to_num(0.0)  # the unknown entries: out of the loss (and its gradient)
    optimizer = torch.optim.Adam(frontend.head.parameters(), lr=cfg.lr)
    steps = math.ceil(len(target) / cfg.batch_doors)
    frontend.head.train()
    for epoch in tqdm(
        range(cfg.head_epochs), desc="frontend head", disable=not progress, dynamic_ncols=True
    ):
        generator = torch.Generator().manual_seed(cfg.seed * 1000 + 500 + epoch)
        total = 0.0
        for i, index in enumerate(shuffled_indices(len(target), cfg.batch_doors, generator)):
            set_learning_rate(
                optimizer, cfg.learning_rate(epoch * steps + i, cfg.head_epochs * steps)
            )
            loc, scale = frontend.head(descriptors[index])
            terms = ((target[index] - loc) / scale).square() / 2 + scale.log()
            nll = terms.mean() if known is None else terms[known[index]].mean()
            optimiser_step(nll, optimizer)
            total += float(nll.detach()) / steps
        append_metrics(out / "metrics.jsonl", {"stage": "head", "epoch": epoch + 1, "nll": total})
    frontend.eval()


# The driver --------------------------------------------------------------------------------------
def train_frontend(
    cfg: FrontEndConfig, resume: bool = False, overwrite: bool = False, progress: bool = True
) -> Path:
    """Train (or, with ``resume``, finish) the front-end of ``cfg``; return its directory."""
    out = cfg.run_dir
    root = _open(cfg.data)  # a wrong store fails before anything is written
    existing = refuse_existing(out, FILES + REPORT_FILES, "a front-end", resume, overwrite)
    if resume and (out / "config.json").is_file():
        saved = json.loads((out / "config.json").read_text())
        # a field a front-end's config.json lacks was added since, at the default it had then
        defaults = FrontEndConfig().to_dict()
        refuse_changes(
            out,
            (
                k
                for k, v in cfg.to_dict().items()
                if k not in ("threads", "out") and saved.get(k, defaults[k]) != v
            ),
        )
    elif not resume or not existing:
        start_run_dir(out, FILES + REPORT_FILES, cfg.to_dict())
    if (out / "report.json").is_file():
        return out
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    frontend = cfg.network(geometry_names(read_config(root).doors_only))
    trained = (out / "frontend.pt").is_file()
    if trained:
        frontend.load_state_dict(torch.load(out / "frontend.pt", weights_only=False)["model"])
    else:
        _train_keypoints(frontend, cfg, out, progress)
        truncate_metrics(out / "metrics.jsonl", _stage_up_to("keypoints", cfg.keypoint_epochs))
    train = split_descriptors(frontend, cfg.data, "train", progress)
    if not trained:
        _train_head(frontend, cfg, train[0], train[3], out, progress)
        save_torch(
            {
                "model": frontend.state_dict(),
                "config": cfg.to_dict(),
                "geometry": list(frontend.geometry),
                "keypoints": list(KEYPOINTS),
            },
            out / "frontend.pt",
        )
        (out / "partial.pt").unlink(missing_ok=True)
    write_report(frontend, cfg, out, train, progress)
    return out


def write_report(
    frontend: FrontEnd, cfg: FrontEndConfig, out: Path, train: tuple, progress: bool
) -> None:
    """``train_geometry.npy``, ``report.json`` and ``report.md`` of a trained front-end, given
    the training doors' :func:`split_descriptors`."""
    test = split_descriptors(frontend, cfg.data, "test", progress)
    with torch.no_grad():
        readings = frontend.head(train[0])[0].numpy().astype(np.float32)
    np.save(out / "train_geometry.npy", readings)
    group = store_group(_open(cfg.data), "test")
    report = {
        "run": str(out),
        "data": cfg.data,
        "config": cfg.to_dict(),
        "n_train_doors": int(len(train[0])),
        "n_test_doors": int(len(test[0])),
        "keypoints": keypoint_errors(
            test[1],
            test[2],
            store_rows(group, "keypoints"),
            store_rows(group, "keypoint_visible"),
            door_angles(group),
        ),
        "train_error": geometry_errors(frontend, train[0], train[3]),
        "test_error": geometry_errors(frontend, test[0], test[3]),
    }
    write_json(out / "report.json", report)
    write_text(out / "report.md", report_markdown(report))


def _stage_up_to(stage: str, epoch: int) -> Callable[[dict[str, Any]], bool]:
    """The metrics lines of ``stage`` up to ``epoch``, and no other (a
    :func:`~learning.training.run_dir.truncate_metrics` rule): what a front-end resumed there
    has recorded."""
    return lambda record: record["stage"] == stage and record["epoch"] <= epoch
