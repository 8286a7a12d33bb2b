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
from learning.modules import RewardHead, RewardScale, normal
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
        loc, scale = self.head(batch.features)
        nll = -normal(loc, scale).log_prob(self.reward_scale.normalise(batch.rewards))
        return nll.mean(), {"reward_nll": nll.mean()}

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
