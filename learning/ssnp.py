"""The Semi-Supervised Neural Process: a Neural Statistician and a Neural Process, trained as one.

The context learner (:class:`~learning.statistician.NeuralStatistician`) turns a door's images
into c; the action model (:class:`~learning.neural_process.ActionModel`) predicts rewards from
c_a ~ q(c_a | context pairs), c and the action. One loss, one phase, over every door:

``L = (1 / B) * sum_doors [ L_X(door) + 1[door labeled] * L_a(door) ]``

so unlabeled doors shape the image features by reconstruction alone, labeled doors also
through the reward loss (whose gradient reaches the image encoder through c = E[q(c | X)]).
Summing over doors and dividing by the batch size is the dataset's objective per door: the
reward term weighs in proportion to the labeled fraction, as in the paper's algorithm.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor

from learning.config import ModelConfig
from learning.neural_process import ActionModel, RewardModel
from learning.statistician import NeuralStatistician


class SSNP(RewardModel):
    """Context learner + action model; see the module docstring for the loss."""

    name = "ssnp"
    uses_images = True
    uses_params = False

    def __init__(self, cfg: ModelConfig, feature_dim: int, extra_context: int = 0):
        super().__init__()
        self.statistician = NeuralStatistician(cfg)
        self.actions = ActionModel(cfg, feature_dim, context_dim=cfg.c_dim + extra_context)
        self.reward_weight = cfg.reward_weight
        self.context_subsets = cfg.context_subsets
        self.context_dropout = cfg.context_dropout

    def context(self, images: Tensor) -> Tensor:
        return self.statistician.context(images)

    def loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """The batch's loss and its terms, each averaged over the doors it applies to."""
        loss_x, terms, context = self.statistician.loss(
            batch.images, beta, generator, subset_context=self.context_subsets
        )
        if self.context_dropout:
            keep = torch.rand(context.shape, generator=generator, device=context.device)
            context = context * (keep >= self.context_dropout) / (1.0 - self.context_dropout)
        context = self.reward_context(batch, context)
        total = loss_x.sum()
        terms = {k: v.mean() for k, v in terms.items()}
        labeled = batch.labeled
        if labeled.any():
            loss_a, terms_a = self.actions.loss(
                batch.features[labeled], batch.rewards[labeled], context[labeled], beta, generator
            )
            total = total + self.reward_weight * loss_a.sum()
            terms.update({k: v.mean() for k, v in terms_a.items()})
        return total / len(labeled), terms

    def reward_context(self, batch: Any, c: Tensor) -> Tensor:
        """What the action model reads of a door whose image code is ``c``: ``c`` itself (a
        model built on the SSNP may add to it)."""
        return c

    def action_loss(
        self, batch: Any, beta: float, generator: torch.Generator | None
    ) -> tuple[Tensor, dict[str, Tensor]]:
        """``L_a`` of labeled doors whose image codes are given (``batch.context``, detached):
        the action model's own steps (TrainConfig.action_steps)."""
        return self.mean_action_loss(batch, batch.context, beta, generator)
