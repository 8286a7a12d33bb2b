"""The checks made before a run starts: the configuration, the data, the run directory and, for
a resumed run, its checkpoint; they change nothing on disk (:func:`prepare`)."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import Tensor

from doors.data.dataset import DoorDataset
from doors.data.store import open_store, read_config
from learning.config import TrainConfig
from learning.data import DoorSplits, split_doors
from learning.errors import ConfigError
from learning.frontend import geometry_names
from learning.models import model_class
from learning.registry import info
from learning.training.budget import filled_in, resolved
from learning.training.run_dir import RUN_FILES, refuse_changes, refuse_existing

RESUMABLE = ("out", "epochs", "finetune_epochs", "device", "workers", "threads", "phase_cache")
"""The TrainConfig fields that may change when a run is resumed; any other difference is a
ConfigError."""


def resolve_device(name: str) -> torch.device:
    """The torch device of ``TrainConfig.device`` (``auto``: CUDA when torch sees it)."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise ConfigError("device cuda requested but torch sees no CUDA device")
    return torch.device(name)


@dataclass
class Plan:
    """Everything checked before training starts (see :func:`prepare`)."""

    cfg: TrainConfig
    out: Path
    device: torch.device
    dataset: DoorDataset
    splits: DoorSplits
    checkpoint: dict[str, Any] | None
    readings: Tensor | None = None
    """The geometry front-end's reading of every training door (the models built on it)."""


def prepare(cfg: TrainConfig, resume: bool = False, overwrite: bool = False) -> Plan:
    """Check the configuration, the data and the run directory; change nothing on disk.

    Raises ConfigError, DatasetError or RunDirError.
    """
    requested, cfg = cfg, filled_in(cfg)
    out = Path(cfg.run_dir)
    device = resolve_device(cfg.device)
    checkpoint = None
    refuse_existing(out, RUN_FILES, "a run", resume, overwrite)
    if resume and (out / "last.pt").is_file():
        checkpoint = torch.load(out / "last.pt", map_location="cpu", weights_only=False)
        saved = TrainConfig.from_dict(checkpoint["config"])
        refuse_changes(
            out,
            (
                f.name
                for f in dataclasses.fields(TrainConfig)
                if f.name not in RESUMABLE and getattr(saved, f.name) != getattr(cfg, f.name)
            ),
        )
    dataset = DoorDataset(
        cfg.data,
        "train",
        cfg.labeled,
        cfg.seed,
        images_per_door=cfg.images_per_door if model_class(cfg.model).uses_images else 0,
        with_params=info(cfg.model).params,
    )
    splits = split_doors(dataset.labeled, cfg.val_fraction, cfg.seed, cfg.max_doors)
    if len(splits.labeled) == 0:
        raise ConfigError(
            f"no labeled training doors at --labeled {cfg.labeled} among "
            f"{len(splits.all) + len(splits.val)} doors; label more doors"
        )
    cfg = resolved(requested, splits, len(dataset))
    readings = frontend_readings(cfg, len(dataset)) if info(cfg.model).frontend else None
    return Plan(cfg, out, device, dataset, splits, checkpoint, readings)


def same_doors(store: str | Path, other: str | Path) -> bool:
    """Whether two stores hold the same doors, views, actions and rewards, in any look
    (``GenerateConfig.same_doors``)."""
    return read_config(open_store(store)).same_doors(read_config(open_store(other)))


def frontend_readings(cfg: TrainConfig, n_doors: int) -> Tensor:
    """The standardised geometry (n_doors, G) that the front-end of ``cfg`` read off every
    training door of the store, checked to be of this store; raises ConfigError."""
    directory = Path(cfg.run_frontend)
    if not ((directory / "frontend.pt").is_file() and (directory / "train_geometry.npy").is_file()):
        raise ConfigError(
            f"{cfg.model} reads the geometry front-end, but {directory} holds no trained one; "
            f"train it: python -m learning.frontend --data {cfg.data} --seed {cfg.seed} "
            f"--out {directory}"
        )
    readings = np.load(directory / "train_geometry.npy")
    doors_only = read_config(open_store(cfg.data)).doors_only
    expected = len(geometry_names(doors_only))
    if readings.shape[1] != expected:
        kinds = "doors alone" if doors_only else "doors and sliders"
        raise ConfigError(
            f"the front-end in {directory} reads {readings.shape[1]} geometry entries, a front-end "
            f"of a store of {kinds} reads {expected}: train a front-end on this store"
        )
    if readings.shape[0] != n_doors:
        raise ConfigError(
            f"the front-end in {directory} read {readings.shape[0]} training doors, the store "
            f"{cfg.data} has {n_doors}: train a front-end on this store"
        )
    # Its readings are of its own store's images: of this store's doors in another look (the
    # varied one, by default), or of other doors altogether.
    trained_on = json.loads((directory / "config.json").read_text())["data"]
    if Path(trained_on).exists() and not same_doors(trained_on, cfg.data):
        raise ConfigError(
            f"the front-end in {directory} was trained on {trained_on}, whose doors are not those "
            f"of {cfg.data}: train it on this store or on its varied look"
        )
    return torch.from_numpy(readings)
