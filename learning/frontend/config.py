"""The geometry front-end's configuration: its training and its network's sizes
(``python -m learning.frontend``'s flags, recorded in each front-end's ``config.json``)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from doors.config_flags import check_positive
from learning.errors import ConfigError
from learning.frontend.model import CHANNELS, DILATED_LAYERS, HIDDEN, FrontEnd
from learning.training.schedule import cosine


@dataclass(frozen=True)
class FrontEndConfig:
    """Training of the geometry front-end (learning/frontend/train.py) and its network's sizes."""

    data: str = "data/doors_varied"
    """The door store (64 px images, schema with keypoints): by default the default store's
    doors in the varied look (``python -m doors.generate --appearance varied --out
    data/doors_varied``), so that the front-end reads other renderers and cameras than the one
    it was trained on (docs/results/renderers_varied/); the -geo models learn from the same
    store and are evaluated on data/doors."""
    seed: int = 0
    """Initial weights and the order of the views; the front-end of seed s serves the -geo
    models of seed s."""
    out: str | None = None
    """The front-end directory; None: ``runs/frontend_s{seed}``."""
    channels: int = CHANNELS
    """The keypoint net's width (feature channels; learning.frontend.model.CHANNELS)."""
    dilated_layers: int = DILATED_LAYERS
    """The keypoint net's dilated convolutions, of dilations 1, 2, 4, ... (its receptive field
    doubles with each)."""
    hidden: int = HIDDEN
    """The geometry head's width (hidden units of its MLPs)."""
    keypoint_doors: int = 8000
    """Training doors whose views train the keypoint net (the first ones of the store): all of
    the default store's (2000 on the fixed look before issue 41; the varied look reads MuJoCo's
    renders better with each doubling, docs/results/renderers_varied/)."""
    keypoint_epochs: int = 8
    """Epochs of the keypoint stage over those views."""
    head_epochs: int = 60
    """Epochs of the geometry head over every training door."""
    batch_views: int = 64
    """Views per step of the keypoint stage."""
    batch_doors: int = 64
    """Doors per step of the head stage."""
    lr: float = 2e-3
    """Adam's learning rate, decayed by a cosine to ``min_lr_fraction`` of it over each stage."""
    min_lr_fraction: float = 0.05
    """The learning rate at the end of each stage, as a fraction of ``lr``."""
    visibility_weight: float = 0.1
    """Weight of the visibility cross-entropy against the keypoints' L1 [pixels]."""
    threads: int = 0
    """torch CPU threads (0: torch's default)."""

    def __post_init__(self) -> None:
        check_positive(
            self,
            *("channels", "dilated_layers", "hidden", "keypoint_doors", "keypoint_epochs"),
            *("head_epochs", "batch_views", "batch_doors"),
            error=ConfigError,
        )
        if not self.lr > 0:
            raise ConfigError(f"lr must be positive, got {self.lr}")
        if self.visibility_weight < 0 or self.threads < 0:
            raise ConfigError("visibility_weight and threads must be >= 0")
        if not 0 <= self.min_lr_fraction <= 1:
            raise ConfigError(f"min_lr_fraction must be in [0, 1], got {self.min_lr_fraction}")

    @property
    def run_dir(self) -> Path:
        return Path(self.out if self.out is not None else f"runs/frontend_s{self.seed}")

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def learning_rate(self, step: int, total: int) -> float:
        """The cosine schedule of a stage of ``total`` steps at ``step``."""
        return cosine(step, total, self.lr, self.lr * self.min_lr_fraction)

    def network(self, geometry: tuple[str, ...]) -> FrontEnd:
        """The untrained front-end this configuration describes, reading ``geometry``."""
        return FrontEnd(self.channels, geometry, self.hidden, self.dilated_layers)
