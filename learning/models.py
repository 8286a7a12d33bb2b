"""The three models by name: ``ssnp``, ``np`` and ``ns``.

Each model has ``name``, ``uses_images``, a ``reward_scale``
(:class:`~learning.modules.RewardScale`), ``context(images) -> c or None`` and
``reward_distribution(context, ctx_features, ctx_rewards, query_features, n_samples, generator)
-> (loc, scale)`` [m], each (S, B, q), which is all that prediction needs; their losses differ
(see train.py's phases).
"""

from __future__ import annotations

from torch import nn

from learning.config import ModelConfig
from learning.neural_process import NeuralProcess
from learning.ssnp import SSNP
from learning.statistician import NSBaseline

MODEL_CLASSES: dict[str, type[nn.Module]] = {"ssnp": SSNP, "np": NeuralProcess, "ns": NSBaseline}


def build_model(name: str, cfg: ModelConfig, feature_dim: int) -> nn.Module:
    """A freshly initialised model of the given name."""
    return MODEL_CLASSES[name](cfg, feature_dim)
