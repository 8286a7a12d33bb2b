"""Two reference models that see what the paper's models never do: the doors' true parameters.

They are not baselines of the paper. They tell how far an image model is from what is possible
at a label budget, and where the loss is:

- ``oracle``: the action model (the latent NP of learning/neural_process.py) with the door's
  true scalar parameters (the store's ``params/<field>``, standardised by the training doors'
  mean and spread) as its context c, trained like the ``np`` on the labeled doors only. The
  ceiling of any image model at that label budget: its images could at best tell it exactly
  this much about the door.
- ``probe``: an image encoder (the same block the SSNP is configured with) trained with
  supervision on *every* training door's images to regress those standardised parameters
  (phase ``pretrain``, mean squared error), then, with the encoder frozen, the oracle's action
  model on its estimates, trained on the labeled doors (phase ``finetune``). How much of the
  door the images carry for that encoder; ``learning.evaluate`` reports its error per parameter
  in units of each parameter's spread.

Where the SSNP lands between ``probe`` and ``oracle`` says whether it loses the door in
perception (an SSNP near the probe, a probe far from the oracle) or in learning from few labels
(an SSNP far from the probe).
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor, nn

from learning.config import ModelConfig
from learning.modules import Standardiser, image_encoder, mlp, prepare_images
from learning.neural_process import ActionModel, RewardModel


class Oracle(RewardModel):
    """``oracle``: the action model with the door's true, standardised parameters as c."""

    name = "oracle"
    uses_images = False
    uses_params = True

    def __init__(self, cfg: ModelConfig, feature_dim: int, param_dim: int):
        super().__init__()
        self.param_scale = Standardiser(param_dim)
        self.actions = ActionModel(cfg, feature_dim, context_dim=param_dim)

    def context(self, params: Tensor) -> Tensor:
        """True parameters (B, P) in the store's units -> standardised (B, P)."""
        return self.param_scale.normalise(params)

    def loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """``L_a`` averaged over the batch's (all labeled) doors, and its terms."""
        return self.mean_action_loss(batch, self.context(batch.params), beta, generator)


class ParamReader(nn.Module):
    """Images of a door -> its standardised parameters: the encoder, a mean over the door's
    images, and an MLP."""

    def __init__(self, cfg: ModelConfig, param_dim: int):
        super().__init__()
        self.image_size = cfg.run_encoder_size
        self.encoder = image_encoder(
            cfg.encoder, cfg.channels, self.image_size, cfg.hidden, cfg.keypoints
        )
        self.regressor = mlp([cfg.hidden, cfg.hidden, param_dim])

    def forward(self, images: Tensor) -> Tensor:
        """uint8 images (B, m, H, W, 3) -> estimated standardised parameters (B, P)."""
        x = prepare_images(images, self.image_size)
        batch, m = x.shape[:2]
        h = self.encoder(x.flatten(0, 1)).view(batch, m, -1)
        return self.regressor(h.mean(1))


class Probe(RewardModel):
    """``probe``: a supervised parameter reader, then the oracle's action model on its output."""

    name = "probe"
    uses_images = True
    uses_params = False

    def __init__(self, cfg: ModelConfig, feature_dim: int, param_dim: int):
        super().__init__()
        self.param_scale = Standardiser(param_dim)
        self.reader = ParamReader(cfg, param_dim)
        self.actions = ActionModel(cfg, feature_dim, context_dim=param_dim)

    def context(self, images: Tensor) -> Tensor:
        """The estimated standardised parameters (B, P) of doors given by their images."""
        return self.reader(images)

    @property
    def phase_parts(self) -> tuple[nn.Module, nn.Module]:
        """What pretraining trains (the reader), then finetuning (the action model)."""
        return self.reader, self.actions

    def pretrain_loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """Phase 1: squared error of the standardised parameters, averaged over them."""
        error = (self.reader(batch.images) - self.param_scale.normalise(batch.params)).square()
        loss = error.mean()
        return loss, {"param_mse": loss}

    def finetune_loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """Phase 2: ``L_a`` with c = the frozen reader's estimate (``batch.context``)."""
        return self.mean_action_loss(batch, batch.context, beta, generator)
