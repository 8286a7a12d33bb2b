"""Validation: a model's reward predictions on held-out labeled doors, at every context size,
and the door contexts it encodes on the way (without gradients, a chunk of doors at a time)."""

from __future__ import annotations

import math
from typing import cast

import torch
from torch import Tensor

from learning.data import Batch
from learning.interface import DoorModel
from learning.predictor import predictive_moments

_CONTEXT_CHUNK = 256  # doors per forward pass when encoding many doors without gradients


@torch.no_grad()
def contexts(model: DoorModel, doors: Batch) -> Tensor:
    """``model.batch_context`` of many doors, a chunk at a time, without gradients."""
    model.eval()
    chunks = [
        doors.select(
            torch.arange(i, min(i + _CONTEXT_CHUNK, len(doors)), device=doors.labeled.device)
        )
        for i in range(0, len(doors), _CONTEXT_CHUNK)
    ]
    encoded = [model.batch_context(chunk) for chunk in chunks]
    if any(context is None for context in encoded):
        raise TypeError(f"{model.name} reads no door context to encode")
    return torch.cat(cast(list[Tensor], encoded))


@torch.no_grad()
def validate(model: DoorModel, val: Batch, n_samples: int, seed: int) -> dict[str, float]:
    """RMSE [m] of the predictive mean on held-out labeled doors.

    For every context size k = 0 .. n-1 the first k pairs of each door are the context and the
    other n - k its targets; ``val_rmse`` pools all (k, target) errors, ``val_rmse_k0`` is the
    images-only prediction (k = 0).
    """
    model.eval()
    if val.context is not None:
        context = val.context
    elif model.uses_images or model.uses_params:
        context = contexts(model, val)
    else:
        context = None
    generator = torch.Generator(val.features.device).manual_seed(seed)
    n = val.features.shape[1]
    squared = count = 0.0
    rmse_k0 = float("nan")
    for k in range(n):
        mean, _ = predictive_moments(
            model,
            context,
            val.features[:, :k],
            val.rewards[:, :k],
            val.features[:, k:],
            n_samples,
            generator,
        )
        error = (mean - val.rewards[:, k:]).square()
        squared += float(error.sum())
        count += error.numel()
        if k == 0:
            rmse_k0 = float(error.mean().sqrt())
    return {"val_rmse": math.sqrt(squared / count), "val_rmse_k0": rmse_k0}
