"""The classes of the models by name (the names and what each model is: learning/registry.py).

Each model has ``name``, ``uses_images``, ``uses_params`` (whether its context is the door's true
parameters), a ``reward_scale`` (:class:`~learning.modules.RewardScale`),
``context(images or params) -> c or None`` and
``reward_distribution(context, ctx_features, ctx_rewards, query_features, n_samples, generator)
-> (loc, scale)`` [m], each (S, B, q), which is all that prediction needs; their losses differ
(see train.py's phases).
"""

from __future__ import annotations

from torch import nn

from learning.config import ModelConfig
from learning.neural_process import NeuralProcess
from learning.reference import Oracle, Probe
from learning.registry import info
from learning.ssnp import SSNP
from learning.statistician import NSBaseline

MODEL_CLASSES: dict[str, type[nn.Module]] = {
    cls.name: cls for cls in (SSNP, NeuralProcess, NSBaseline, Oracle, Probe)
}


def build_model(name: str, cfg: ModelConfig, feature_dim: int, param_dim: int = 0) -> nn.Module:
    """A freshly initialised model of the given name; ``param_dim`` is the number of door
    parameters the reference models read."""
    if info(name).reference:
        return MODEL_CLASSES[name](cfg, feature_dim, param_dim)
    return MODEL_CLASSES[name](cfg, feature_dim)
