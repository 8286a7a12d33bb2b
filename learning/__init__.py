"""The Semi-Supervised Neural Process and its baselines (``np``, ``ns``) for door rewards.

Train with ``python -m learning.train`` (see docs/learning.md); use a run with::

    import learning
    model = learning.load("runs/ssnp_k0.1_s0")
    mean, std = model.predict(images, ctx_actions, ctx_rewards, query_actions)  # (B, q) [m]
    draws = model.sample(images, ctx_actions, ctx_rewards, query_actions, n_samples=8)
"""

from learning.config import ModelConfig, TrainConfig
from learning.errors import ConfigError, InputError, LearningError, RunDirError
from learning.predictor import Predictor, load

__all__ = [
    "ConfigError",
    "InputError",
    "LearningError",
    "ModelConfig",
    "Predictor",
    "RunDirError",
    "TrainConfig",
    "load",
]
