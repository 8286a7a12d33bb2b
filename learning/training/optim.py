"""The optimiser's two moves that every training loop makes: set the step's learning rate, then
take the step."""

from __future__ import annotations

from collections.abc import Iterable

import torch
from torch import Tensor, nn


def set_learning_rate(optimizer: torch.optim.Optimizer, lr: float) -> None:
    """The learning rate of the optimiser's next step (a schedule's value), in every group."""
    for group in optimizer.param_groups:
        group["lr"] = lr


def optimiser_step(
    loss: Tensor,
    optimizer: torch.optim.Optimizer,
    parameters: Iterable[nn.Parameter] = (),
    grad_clip: float = 0.0,
) -> None:
    """One optimiser step on ``loss``, the gradient's norm over ``parameters`` clipped to
    ``grad_clip`` (0: not clipped); parameters it does not reach keep their values (their
    gradients stay None, which Adam skips)."""
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    if grad_clip:
        nn.utils.clip_grad_norm_(parameters, grad_clip)
    optimizer.step()
