"""What a run trains, step by step: its phases, the learning rate, the KL weight and each epoch's
random stream.

Models train in phases (:func:`phases`), as their registry entry says: a ``joint`` model (the
SSNP) in one over every training door; one that ``pretrains`` (the NS, the probe) in two, a
label-free part on every door, then, with it frozen, its reward part on the labeled doors; any
other (the NP, the oracle) in one over the labeled doors.

Every random choice of epoch e derives from (seed, e) (:func:`epoch_generator`): the door order,
the reparameterisation noise and the context subsets. So a run is reproducible, and a resumed
run reaches the same state as one that was never interrupted.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor, nn

from learning.config import TrainConfig
from learning.data import Batch
from learning.interface import DoorModel
from learning.registry import info

LossFn = Callable[[Batch, float, torch.Generator], tuple[Tensor, dict[str, Tensor]]]


@dataclass(frozen=True)
class Phase:
    """One stage of training: which doors, which loss, which parameters move."""

    name: str
    epochs: int
    doors: str
    """'all': every training door but the validation doors, streamed from the store; 'every':
    all of them, the validation doors too (a phase that reads no labels); 'labeled': the
    labeled doors, held in memory."""
    loss: LossFn
    parameters: list[nn.Parameter]
    predicts: bool
    """Whether the model predicts rewards after this phase's epochs (validation, best.pt)."""
    frozen: nn.Module | None = None
    labeled_repeat: int = 1
    """For 'all': times each labeled door is visited per epoch."""
    action_steps: int = 0
    """For 'all': steps of the action model alone (``model.action_loss``) after each step,
    on the labeled doors with their contexts encoded at the start of the epoch."""
    part: nn.Module | None = None
    """A phase that reads no labels: the part of the model it trains, which
    ``TrainConfig.phase_cache`` keeps and reuses across labeled fractions (learning.phase_cache)."""


def phases(model: DoorModel, cfg: TrainConfig) -> list[Phase]:
    """The training phases of ``model`` under ``cfg``."""
    epochs = cfg.run_epochs
    if info(model.name).joint:
        return [
            Phase(
                "train",
                epochs,
                "all",
                model.loss,
                list(model.parameters()),
                True,
                labeled_repeat=cfg.run_labeled_repeat,
                action_steps=cfg.action_steps,
            )
        ]
    if not info(model.name).pretrains:
        return [Phase("train", epochs, "labeled", model.loss, list(model.parameters()), True)]
    # An image part trained on every door, then a reward part on the labeled doors with the
    # image part frozen.
    image_part, reward_part = model.phase_parts
    return [
        Phase(
            "pretrain",
            epochs,
            "every",
            model.pretrain_loss,
            list(image_part.parameters()),
            False,
            part=image_part,
        ),
        Phase(
            "finetune",
            cfg.finetune_epochs,
            "labeled",
            model.finetune_loss,
            list(reward_part.parameters()),
            True,
            frozen=image_part,
        ),
    ]


def cosine(step: int, total: int, high: float, low: float) -> float:
    """Cosine decay from ``high`` at step 0 to ``low`` at step ``total`` (and after)."""
    progress = min(1.0, step / max(1, total))
    return low + 0.5 * (high - low) * (1.0 + math.cos(math.pi * progress))


def learning_rate(step: int, total: int, cfg: TrainConfig) -> float:
    """Cosine decay from ``cfg.lr`` to ``cfg.lr * cfg.min_lr_fraction`` over ``total`` steps."""
    return cosine(step, total, cfg.lr, cfg.lr * cfg.min_lr_fraction)


def kl_weight(step: int, total: int, anneal_fraction: float) -> float:
    """KL annealing: the weight of every KL term rises linearly from 0 to 1, then stays."""
    if anneal_fraction == 0:
        return 1.0
    return min(1.0, step / (anneal_fraction * total))


def epoch_generator(seed: int, epoch: int, device: torch.device) -> torch.Generator:
    """The random stream of one epoch, a function of (seed, epoch) only."""
    state = int(np.random.SeedSequence([seed, epoch]).generate_state(1, np.uint64)[0] >> 1)
    return torch.Generator(device).manual_seed(state)
