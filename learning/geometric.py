"""The models built on the geometry front-end (learning/frontend/): ``ssnp-geo``, ``ns-geo`` and
``probe-geo``.

The front-end reads a door's geometry off its views (keypoint heatmaps, then a set head), and it
was trained on the renderer's labels: simulator knowledge that the paper's setting does not
have. Each model here holds a trained front-end, frozen (its weights are loaded from the
front-end directory when training starts and saved with the model), and reads its standardised
geometry estimate g (B, G), G the width of the front-end's geometry (``GEOMETRY``, or
``MIXED_GEOMETRY`` for a front-end of a store with sliders):

- ``ssnp-geo``: the SSNP whose action model reads (c, g) where the paper's reads c; trained
  exactly as the ``ssnp`` (same loss, phase, labeled fractions);
- ``ns-geo``: the NS baseline whose reward MLP reads (c, g), so that the comparison between
  semi-supervised training and pretraining then finetuning stays fair;
- ``probe-geo``: the oracle's action model on g alone (a reference: how good the front-end's
  reading is for choosing actions).

In training, a door's g comes precomputed in ``batch.geometry`` (the front-end directory's
``train_geometry.npy``); in prediction it is computed from the images, which must be 64 px.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor

from learning.config import ModelConfig
from learning.errors import InputError
from learning.frontend.model import GEOMETRY, IMAGE_SIZE, FrontEnd
from learning.neural_process import ActionModel, RewardModel
from learning.ssnp import SSNP
from learning.statistician import NSBaseline


def _geometry(frontend: FrontEnd, batch: Any) -> Tensor:
    """The batch's precomputed geometry, else the front-end's reading of its images."""
    if batch.geometry is not None:
        return batch.geometry
    return read_geometry(frontend, batch.images)


@torch.no_grad()
def read_geometry(frontend: FrontEnd, images: Tensor) -> Tensor:
    """The frozen front-end's standardised geometry of doors given by 64 px views."""
    if images.shape[-3:] != (IMAGE_SIZE, IMAGE_SIZE, 3):
        raise InputError(
            f"the geometry front-end reads {IMAGE_SIZE} x {IMAGE_SIZE} RGB views, got images "
            f"of shape {tuple(images.shape)}"
        )
    frontend.eval()
    return frontend.standard_geometry(images)


class _HoldsFrontEnd:
    """A model holding a front-end of the width its weights say (``FrontEnd.for_state``), so
    that a checkpoint of any front-end loads."""

    frontend: FrontEnd

    def load_state_dict(self, state_dict: Any, *args: Any, **kwargs: Any) -> Any:
        self.frontend = FrontEnd.for_state(state_dict, "frontend.").requires_grad_(False)
        return super().load_state_dict(state_dict, *args, **kwargs)  # type: ignore[misc]


class _ImagesAndGeometry:
    """What ``ssnp-geo`` and ``ns-geo`` add to their base model: the door's context is the
    base model's image code c with the front-end's g beside it."""

    frontend: FrontEnd

    # A mixin: super() is the base model after it in the MRO, which mypy cannot see.
    def context(self, images: Tensor) -> Tensor:
        base = super().context(images)  # type: ignore[misc]
        return torch.cat([base, read_geometry(self.frontend, images)], -1)

    def batch_context(self, batch: Any) -> Tensor:
        base = super().context(batch.images)  # type: ignore[misc]
        return torch.cat([base, _geometry(self.frontend, batch)], -1)


class SSNPGeo(_HoldsFrontEnd, _ImagesAndGeometry, SSNP):
    """``ssnp-geo``: the SSNP whose action model reads (c, g)."""

    name = "ssnp-geo"

    def __init__(self, cfg: ModelConfig, feature_dim: int, geometry_dim: int = len(GEOMETRY)):
        super().__init__(cfg, feature_dim, extra_context=geometry_dim)
        self.frontend = FrontEnd().requires_grad_(False)

    def reward_context(self, batch: Any, c: Tensor) -> Tensor:
        return torch.cat([c, _geometry(self.frontend, batch)], -1)


class NSGeo(_HoldsFrontEnd, _ImagesAndGeometry, NSBaseline):
    """``ns-geo``: the NS baseline whose reward MLP reads (c, g)."""

    name = "ns-geo"

    def __init__(self, cfg: ModelConfig, feature_dim: int, geometry_dim: int = len(GEOMETRY)):
        super().__init__(cfg, feature_dim, extra_context=geometry_dim)
        self.frontend = FrontEnd().requires_grad_(False)


class ProbeGeo(_HoldsFrontEnd, RewardModel):
    """``probe-geo``: the oracle's action model on the front-end's geometry g."""

    name = "probe-geo"
    uses_images = True
    uses_params = False

    def __init__(self, cfg: ModelConfig, feature_dim: int, geometry_dim: int = len(GEOMETRY)):
        super().__init__()
        self.frontend = FrontEnd().requires_grad_(False)
        self.actions = ActionModel(cfg, feature_dim, context_dim=geometry_dim)

    def context(self, images: Tensor) -> Tensor:
        return read_geometry(self.frontend, images)

    def batch_context(self, batch: Any) -> Tensor:
        return _geometry(self.frontend, batch)

    def loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """``L_a`` averaged over the batch's (all labeled) doors, and its terms."""
        return self.mean_action_loss(batch, self.batch_context(batch), beta, generator)
