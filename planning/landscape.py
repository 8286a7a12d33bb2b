"""The reward landscape of random actions: how many of them earn a useful fraction of the optimum.

Learning needs informative labels: if almost every random action earned nothing, a reward model
would learn nothing from them. ``reward_ratios`` measures, per preset, the reward of random
actions (``ActionSpace.sample``) relative to each door's optimal action.
"""

from __future__ import annotations

import numpy as np

import doors
from planning.actions import ActionSpace, optimal_action
from planning.rollout import rewards


def reward_ratios(preset: str, n_doors: int, n_actions: int, seed: int = 0) -> np.ndarray:
    """Reward / optimal reward of ``n_actions`` random actions on each of ``n_doors`` random doors.

    Returns (n_doors, n_actions). Deterministic in ``seed``.
    """
    rng = np.random.default_rng(seed)
    space = ActionSpace(preset)
    out = np.empty((n_doors, n_actions))
    for i in range(n_doors):
        params = doors.DoorParams.sample(rng, preset)
        kinematics = doors.DoorKinematics(params)
        actions = np.concatenate([optimal_action(params)[None], space.sample(rng, n_actions)])
        values = rewards(params, actions, preset=preset, kinematics=kinematics)
        out[i] = values[1:] / values[0]
    return out
