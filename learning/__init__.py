"""The Semi-Supervised Neural Process, its baselines (``np``, ``ns``), the references that see
the simulator's parameters (``oracle``, ``probe``) and the models on the geometry front-end
(``ssnp-geo``, ``ns-geo``, ``probe-geo``), for the rewards of opening doors and sliders; every
model by name in learning/registry.py.

Train with ``python -m learning.train`` (see docs/learning.md); use a run with::

    import learning
    model = learning.load("runs/ssnp_k0.1_s0")
    mean, std = model.predict(images, ctx_actions, ctx_rewards, query_actions)  # (B, q) [m]
    draws = model.sample(images, ctx_actions, ctx_rewards, query_actions, n_samples=8)

``import learning`` needs nothing beyond the core install; the names that need torch (the
``learning`` extra) are imported on first use (PEP 562), so that ``python -m learning.train``
and the other CLIs can say in one line that the extra is missing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from doors.lazy import lazy_getattr
from learning.errors import ConfigError, InputError, LearningError, RunDirError

if TYPE_CHECKING:  # for type checkers and editors; at run time see __getattr__ below
    from learning.config import ModelConfig, TrainConfig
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

_LAZY = {
    "ModelConfig": "learning.config",
    "TrainConfig": "learning.config",
    "Predictor": "learning.predictor",
    "load": "learning.predictor",
}
"""Public names whose module needs torch, and that module: imported on first access."""

__getattr__ = lazy_getattr(__name__, _LAZY)
