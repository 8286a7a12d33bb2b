"""How the robot deploys a model on new doors, and how its tries are counted: :class:`AdaptConfig`.

The residual modes :mod:`learning.adapt.loop` knows and the configuration its CLI's flags come
from (the strategies and the reference numbers ``adapt.json`` records: :mod:`learning.strategies`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from doors.config_flags import check_positive
from learning.errors import ConfigError
from learning.residual_gp import Kernel
from planning.executors import EXECUTORS
from planning.regret import OPENED_REGRET, TRY_CAP

RESIDUALS = ("gp", "cpp", "none")
RENDERERS = ("pyrender", "mujoco")
"""Who renders the images the deployed model sees (:attr:`AdaptConfig.renderer`)."""


@dataclass(frozen=True)
class AdaptConfig:
    """How the robot deploys a model on new doors and how its tries are counted: the flags of
    ``python -m learning.adapt`` (``--field-name``, the kernel's ``--gp-field``), the
    settings ``adapt.json`` records, the defaults ``learning.experiments`` passes on."""

    steps: int = 10
    """Interactions per door reported step by step (the paper's x = 0..10)."""
    cap: int = TRY_CAP
    """Attempts after which a door counts as unsolved, at this value (Moses et al. 2020)."""
    threshold: float = OPENED_REGRET
    """Regret below which an interaction counts as a success (Moses et al. 2020)."""
    candidates: int = 100
    """Fresh random candidate actions each strategy chooses from at each interaction."""
    beta: float = 1.0
    """UCB's weight on the predicted standard deviation."""
    residual: str = "gp"
    """How the model is deployed: gp, behind a Gaussian process on its residuals at the door's
    tries (learning.residual_gp); cpp, on the residuals of its images-only prediction (the
    model not conditioned on the tries); none, the model as it is."""
    kernel: Kernel = dataclasses.field(default_factory=Kernel)
    """The residual GP's length scales and noise (learning.residual_gp.Kernel)."""
    seed: int = 0
    """Seed of the candidate and choice streams."""
    executor: str = "analytic"
    """Who executes each try: analytic (planning.rewards, the model the dataset is labelled
    with), pybullet or mujoco (planning.executors, the [physics] extra). Under an engine, each
    door's optimum, against which regret is measured, is found in that engine
    (learning.adapt.optima)."""
    renderer: str = "pyrender"
    """The images the model is shown: pyrender, the store's own; mujoco, the same views (camera
    poses, hinge angles, size, field of view) rendered afresh by MuJoCo's offscreen renderer
    (doors.data.mujoco_render, the [physics] extra): another renderer's images."""

    def __post_init__(self) -> None:
        check_positive(self, "steps", "cap", "candidates", error=ConfigError)
        if not 0 < self.threshold < 1:
            raise ConfigError(f"threshold must lie in (0, 1), got {self.threshold}")
        if self.seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {self.seed}")
        if self.renderer not in RENDERERS:
            raise ConfigError(
                f"renderer must be one of {', '.join(RENDERERS)}, got {self.renderer!r}"
            )
        if self.executor not in EXECUTORS:
            raise ConfigError(
                f"executor must be one of {', '.join(EXECUTORS)}, got {self.executor!r}"
            )


DEFAULTS = AdaptConfig()
