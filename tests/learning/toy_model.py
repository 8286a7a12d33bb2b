"""A toy model, written only against the model contract (learning/interface.py) and registered
in a test (tests/learning/test_model_contract.py): an MLP from an action's features to a
Normal over its reward, the same for every door. It reads no images, no parameters and no
tries."""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor

from learning.config import ModelConfig
from learning.interface import DoorModel
from learning.modules import RewardHead, RewardScale
from learning.registry import ModelInfo

TOY = ModelInfo("toy", "toy (action MLP)", "C9", epochs=3, adapts=False, grid=False)
"""Its registry entry: one phase of 3 epochs on the labeled doors."""


class ActionRegressor(DoorModel):
    """``toy``: p(r | a), one function for every door."""

    name = "toy"
    uses_images = False
    uses_params = False

    def __init__(self, cfg: ModelConfig, feature_dim: int):
        super().__init__()
        self.head = RewardHead(feature_dim, cfg.hidden, cfg.reward_std_floor)
        self.reward_scale = RewardScale()

    def context(self, inputs: Tensor | None) -> None:
        return None

    def loss(self, batch: Any, beta: float, generator: torch.Generator | None):
        """Reward NLL per reward (normalised units) of the batch's labeled doors."""
        return self.head.nll(None, batch.features, self.reward_scale.normalise(batch.rewards))

    def reward_distribution(
        self,
        context: Tensor | None,
        ctx_features: Tensor,
        ctx_rewards: Tensor,
        query_features: Tensor,
        n_samples: int,
        generator: Any,
    ) -> tuple[Tensor, Tensor]:
        loc, scale = self.reward_scale.denormalise(*self.head(query_features))
        return loc.unsqueeze(0), scale.unsqueeze(0)


TOY_IMAGES = ModelInfo(
    "toy-images", "toy (images, pretrained)", "C6", epochs=2, pretrains=True, grid=False
)
"""A second toy's entry: it reads images and trains in two phases, a label-free part on every
training door, then its reward part on the labeled ones."""


class ColourRegressor(DoorModel):
    """``toy-images``: the door's context c is a linear code of its views' mean colour,
    pretrained to reproduce that colour (no label); then an MLP from (c, action) to a Normal
    over the reward, with c frozen."""

    name = "toy-images"
    uses_images = True
    uses_params = False

    def __init__(self, cfg: ModelConfig, feature_dim: int):
        super().__init__()
        self.encoder = torch.nn.Linear(3, 4)
        self.decoder = torch.nn.Linear(4, 3)
        self.head = RewardHead(4 + feature_dim, cfg.hidden, cfg.reward_std_floor)
        self.reward_scale = RewardScale()

    @staticmethod
    def _colour(images: Tensor) -> Tensor:
        return images.float().mean((1, 2, 3)) / 255.0  # (B, 3)

    def context(self, images: Tensor) -> Tensor:
        return self.encoder(self._colour(images))

    @property
    def phase_parts(self) -> tuple[torch.nn.Module, torch.nn.Module]:
        return torch.nn.ModuleList([self.encoder, self.decoder]), self.head

    def pretrain_loss(self, batch: Any, beta: float, generator: torch.Generator | None):
        colour = self._colour(batch.images)
        error = (self.decoder(self.encoder(colour)) - colour).square().mean()
        return error, {"colour_mse": error.detach()}

    def finetune_loss(self, batch: Any, beta: float, generator: torch.Generator | None):
        return self.head.nll(
            batch.context, batch.features, self.reward_scale.normalise(batch.rewards)
        )

    def reward_distribution(
        self,
        context: Tensor,
        ctx_features: Tensor,
        ctx_rewards: Tensor,
        query_features: Tensor,
        n_samples: int,
        generator: Any,
    ) -> tuple[Tensor, Tensor]:
        loc, scale = self.reward_scale.denormalise(*self.head.of_queries(context, query_features))
        return loc.unsqueeze(0), scale.unsqueeze(0)
