"""The action space of the revolute opening primitive, its sampling distribution and features.

An action is ``(psi [rad], radius [m], goal [rad])`` (docs/conventions.md, "Action encoding"):
the rotation centre is at ``handle_base + radius * (cos psi, 0, sin psi)``, the axis is
``n x d`` with ``n = (0, -1, 0)``, and the gripper turns the grasp point by ``goal`` about it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from planning.errors import ActionError
from planning.presets import handle_offset_range, opening_limit_range

if TYPE_CHECKING:
    from doors import DoorParams

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class ActionSpace:
    """Bounds, sampling distribution and learning features of the actions of one preset.

    Bounds: ``psi`` in ``[0, 2 pi)``; ``radius`` from half the preset's smallest handle offset
    to 1.5 times its largest; ``goal`` from 0 to the preset's largest opening limit.

    Sampling (see docs/planning.md for the measured fraction of good actions per preset):
    ``psi`` is, with probability ``uniform_weight``, uniform on the circle, otherwise von Mises
    with concentration ``kappa`` around 0 or pi (equally likely: the side hinges of real doors);
    ``radius`` is uniform over the preset's handle offsets; ``goal`` is uniform from
    ``goal_min_fraction`` times its upper bound to the upper bound.
    """

    feature_dim: ClassVar[int] = 4

    preset: str = "busybox"
    uniform_weight: float = 0.1
    kappa: float = 200.0
    goal_min_fraction: float = 0.6
    low: np.ndarray = field(init=False, repr=False)
    high: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not 0.0 <= self.uniform_weight <= 1.0:
            raise ActionError(f"uniform_weight must lie in [0, 1], got {self.uniform_weight}")
        if not self.kappa > 0.0:
            raise ActionError(f"kappa must be positive, got {self.kappa}")
        if not 0.0 <= self.goal_min_fraction < 1.0:
            raise ActionError(f"goal_min_fraction must lie in [0, 1), got {self.goal_min_fraction}")
        offset_lo, offset_hi = handle_offset_range(self.preset)
        limit_hi = opening_limit_range(self.preset)[1]
        low = np.array([0.0, 0.5 * offset_lo, 0.0])
        high = np.array([TWO_PI, 1.5 * offset_hi, limit_hi])
        low.flags.writeable = False
        high.flags.writeable = False
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def validate(self, actions: np.ndarray, ndim: int | None = None) -> np.ndarray:
        """Return ``actions`` as float64 of shape (..., 3), or raise ActionError naming the problem.

        ``ndim`` (1: one action (3,), 2: a batch (N, 3)) also pins the number of dimensions.
        A tolerance of 1e-6 (relative to each bound's scale) admits values rounded through
        float32, as the dataset stores them.
        """
        a = np.asarray(actions, dtype=np.float64)
        expected = {1: "(3,)", 2: "(N, 3)"}.get(ndim or 0, "(..., 3)")
        if a.ndim == 0 or a.shape[-1] != 3 or (ndim is not None and a.ndim != ndim):
            raise ActionError(
                f"actions must have shape {expected} = (psi, radius, goal), got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ActionError("actions contain NaN or infinite values")
        tol = 1e-6 * np.maximum(1.0, np.abs(self.high))
        for i, name in enumerate(("psi", "radius", "goal")):
            bad = (a[..., i] < self.low[i] - tol[i]) | (a[..., i] > self.high[i] + tol[i])
            if np.any(bad):
                value = a[..., i][bad].flat[0]
                raise ActionError(
                    f"{name} = {value:g} is outside [{self.low[i]:g}, {self.high[i]:g}] "
                    f"of the {self.preset!r} action space"
                )
        return a

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """Draw ``n`` actions, shape (n, 3), float64, from the documented distribution."""
        if n < 0:
            raise ActionError(f"n must be non-negative, got {n}")
        centre = np.pi * rng.integers(0, 2, size=n)
        concentrated = centre + rng.vonmises(0.0, self.kappa, size=n)
        uniform = rng.uniform(0.0, TWO_PI, size=n)
        psi = np.where(rng.random(n) < self.uniform_weight, uniform, concentrated) % TWO_PI
        radius = rng.uniform(*handle_offset_range(self.preset), size=n)
        goal = rng.uniform(self.goal_min_fraction * self.high[2], self.high[2], size=n)
        return np.stack([psi, radius, goal], axis=-1)

    def features(self, actions: np.ndarray) -> np.ndarray:
        """Normalised features, float32 of shape (..., 4): cos psi, sin psi, radius, goal.

        Radius and goal are mapped affinely from [low, high] to [-1, 1].
        """
        a = self.validate(actions)
        span = self.high[1:] - self.low[1:]
        scaled = 2.0 * (a[..., 1:] - self.low[1:]) / span - 1.0
        psi = a[..., 0]
        return np.concatenate(
            [np.cos(psi)[..., None], np.sin(psi)[..., None], scaled], axis=-1
        ).astype(np.float32)


def optimal_action(params: DoorParams) -> np.ndarray:
    """The action that reproduces the door's true grasp-point circle, shape (3,), float64.

    ``(pi if hinge_side == "left" else 0, handle_offset, opening_limit)``: the hinge axis lies
    on the front surface, so the handle base is exactly ``handle_offset`` from it.
    ``params`` is a ``doors.DoorParams``.
    """
    psi = np.pi if params.hinge_side == "left" else 0.0
    return np.array([psi, params.handle_offset, params.opening_limit], dtype=np.float64)
