"""The geometry front-end behind a numpy interface: :class:`GeometryReader` and how to load one
(the usage is in :mod:`learning.frontend`'s docstring)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from doors.data.keypoints import KEYPOINTS
from learning.errors import InputError, RunDirError
from learning.frontend.model import IMAGE_SIZE, FrontEnd


@dataclass(frozen=True)
class GeometryReading:
    """What the front-end reads off B doors' views (numpy arrays)."""

    keypoints: np.ndarray
    """(B, m, K, 2) float32: each keypoint's (column, row) [pixels], row 0 at the top."""
    visible: np.ndarray
    """(B, m, K) float32: the probability that each keypoint is visible."""
    geometry: dict[str, np.ndarray]
    """Name of the front-end's geometry (``GEOMETRY``, or ``MIXED_GEOMETRY`` for a front-end of
    a store with sliders) -> (B,) float32 estimate in the store's units (metres; ``hinge_side``
    as the probability-like value between 0, left, and 1, right; the opening limit in radians;
    ``kind`` between 0, a door, and 1, a slider)."""
    geometry_std: dict[str, np.ndarray]
    """The same names -> (B,) the head's standard deviation, in the same units."""


def load_frontend(path: str | os.PathLike) -> FrontEnd:
    """The trained :class:`FrontEnd` of a front-end directory (its ``frontend.pt``), in eval
    mode with its parameters frozen."""
    file = Path(path) / "frontend.pt"
    if not file.is_file():
        raise RunDirError(
            f"{path} holds no trained front-end (frontend.pt); train one with "
            f"python -m learning.frontend --out {path}"
        )
    state = torch.load(file, map_location="cpu", weights_only=False)["model"]
    frontend = FrontEnd.for_state(state)
    frontend.load_state_dict(state)
    return frontend.eval().requires_grad_(False)


class GeometryReader:
    """A trained front-end behind a numpy interface that checks its input."""

    def __init__(self, frontend: FrontEnd):
        self.frontend = frontend.eval()

    @torch.inference_mode()
    def read(self, images: np.ndarray) -> GeometryReading:
        """The keypoints of every view and the geometry of every door of ``images``: uint8
        (B, m, 64, 64, 3), or one door's (m, 64, 64, 3) (then B = 1)."""
        images = np.asarray(images)
        if images.ndim == 4:
            images = images[None]
        expected = (IMAGE_SIZE, IMAGE_SIZE, 3)
        if images.dtype != np.uint8 or images.ndim != 5 or images.shape[2:] != expected:
            raise InputError(
                f"images must be uint8 (B, m, {IMAGE_SIZE}, {IMAGE_SIZE}, 3) or "
                f"(m, {IMAGE_SIZE}, {IMAGE_SIZE}, 3), got {images.dtype} {images.shape}"
            )
        if images.shape[1] == 0:
            raise InputError("images must hold at least one view per door")
        batch, m = images.shape[:2]
        readings, descriptors = self.frontend.view_descriptors(torch.from_numpy(images))
        loc, scale = self.frontend.head(descriptors)
        mean = (loc * self.frontend.scale.std + self.frontend.scale.mean).numpy()
        std = (scale * self.frontend.scale.std).numpy()
        return GeometryReading(
            keypoints=readings.pixels.view(batch, m, len(KEYPOINTS), 2).numpy(),
            visible=torch.sigmoid(readings.visible_logit).view(batch, m, -1).numpy(),
            geometry={name: mean[:, i] for i, name in enumerate(self.frontend.geometry)},
            geometry_std={name: std[:, i] for i, name in enumerate(self.frontend.geometry)},
        )


def load_reader(path: str | os.PathLike) -> GeometryReader:
    """The :class:`GeometryReader` of a trained front-end directory."""
    return GeometryReader(load_frontend(path))
