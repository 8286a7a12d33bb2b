"""What every model is, in one place: the :class:`DoorModel` base the models derive from.

A model is one module (its class) and one entry of :mod:`learning.registry` (how it trains,
what it reads). Training, evaluation, prediction and deployment reach a model only through the
members below and the registry, never through its name:

- ``name``, ``uses_images``, ``uses_params``: what it is and which context it reads;
- ``reward_scale``: the affine map between rewards [m] and its units;
- ``frontend``: for a model the registry says reads the geometry front-end
  (``ModelInfo.frontend``), the frozen block in which training loads the trained front-end of
  ``TrainConfig.frontend`` before the first step; it is saved and loaded with the model's
  weights. Other models have none;
- ``context(images or params) -> c or None``: a door's context, as prediction computes it;
- ``batch_context(batch)``: the same for a training :class:`~learning.data.Batch`, which may
  carry precomputed inputs (a frozen front-end's reading);
- ``reward_distribution(context, ctx_features, ctx_rewards, query_features, n_samples,
  generator) -> (loc, scale)`` [m], each (S, B, q): everything prediction needs;
- the losses of its phases (learning.training.schedule's ``phases``, from the registry's
  ``joint`` and ``pretrains``), each ``(batch, kl_weight, generator) -> (loss, terms)``:
  ``loss`` (``joint`` and ``labeled``), ``pretrain_loss`` and ``finetune_loss`` with
  ``phase_parts`` (``pretrain``), ``action_loss`` (``joint`` with action steps).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from torch import Tensor, nn

if TYPE_CHECKING:
    from learning.modules import Standardiser

Losses = tuple[Tensor, dict[str, Tensor]]
"""A phase's loss and its named terms (each detached into the epoch's metrics)."""


class DoorModel(nn.Module):
    """The base of every model (see the module docstring)."""

    name: str
    uses_images: bool
    uses_params: bool
    # Declared only, like every submodule below: a class value would hide the submodule that
    # nn.Module registers.
    frontend: Any
    """The frozen geometry front-end of a model that reads one (see the module docstring)."""
    reward_scale: Any
    """The ``learning.modules.RewardScale`` between rewards [m] and the model's units (a
    submodule, or a property naming one: ``Any``, so that either may implement it)."""
    param_scale: Standardiser
    """The models that read a door's parameters: their spread over the training doors."""
    phase_parts: Any
    """A model that ``pretrains``: its image part and its reward part, ``(nn.Module,
    nn.Module)`` (a property of the model)."""

    def context(self, inputs: Any) -> Tensor | None:
        raise NotImplementedError

    def batch_context(self, batch: Any) -> Tensor | None:
        """The context of a batch's doors: :meth:`context` of their images, their parameters,
        or nothing."""
        if self.uses_images:
            return self.context(batch.images)
        if self.uses_params:
            return self.context(batch.params)
        return None

    def reward_distribution(self, *inputs: Any) -> tuple[Tensor, Tensor]:
        raise NotImplementedError

    def loss(self, *inputs: Any) -> Losses:
        raise NotImplementedError

    def pretrain_loss(self, *inputs: Any) -> Losses:
        raise NotImplementedError

    def finetune_loss(self, *inputs: Any) -> Losses:
        raise NotImplementedError

    def action_loss(self, *inputs: Any) -> Losses:
        raise NotImplementedError


class RewardPredictor(Protocol):
    """What evaluation needs of a trained model (``learning.load(run_dir)`` returns one)."""

    model_name: str
    labeled: float
    seed: int
    config: Any

    def predict(
        self,
        images: np.ndarray,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        params: Any = None,
    ) -> tuple[np.ndarray, np.ndarray]: ...

    def sample(
        self,
        images: np.ndarray,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        n_samples: int,
        seed: int | Sequence[int] = 0,
        params: Any = None,
    ) -> np.ndarray: ...
