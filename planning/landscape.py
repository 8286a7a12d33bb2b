"""The reward landscape of random actions: how many of them earn a useful fraction of the optimum.

Learning needs informative labels: if almost every random action earned nothing, a reward model
would learn nothing from them. ``reward_ratios`` measures, per preset, the reward of random
actions (``ActionSpace.sample``, of the mechanism's own primitive) relative to each door's (or
slider's) optimal action.
"""

from __future__ import annotations

import numpy as np

import doors
from doors.mechanism import sample_mechanism
from planning.actions import MECHANISM_PRIMITIVES, ActionSpace, optimal_action
from planning.contact import OUTCOMES
from planning.rollout import rewards


def reward_ratios(
    preset: str, n_doors: int, n_actions: int, seed: int = 0, mechanism: str = "door"
) -> np.ndarray:
    """Reward / optimal reward of ``n_actions`` random actions on each of ``n_doors`` random doors
    (or sliders: ``mechanism``), the actions of the mechanism's own primitive.

    Returns (n_doors, n_actions). Deterministic in ``seed``.
    """
    rng = np.random.default_rng(seed)
    space = ActionSpace(preset, primitives=MECHANISM_PRIMITIVES[mechanism])
    out = np.empty((n_doors, n_actions))
    for i in range(n_doors):
        params = sample_mechanism(mechanism, rng, preset)
        kinematics = doors.kinematics_for(params)
        actions = np.concatenate([optimal_action(params)[None], space.sample(rng, n_actions)])
        values = rewards(params, actions, preset=preset, kinematics=kinematics)
        out[i] = values[1:] / values[0]
    return out


def outcome_shares(
    preset: str,
    n_mechanisms: int,
    n_actions: int,
    seed: int = 0,
    mechanism: str = "door",
    primitive: str | None = None,
) -> dict[str, float]:
    """How random actions of ``primitive`` (None: the mechanism's own) end on ``n_mechanisms``
    random mechanisms of ``preset``, ``n_actions`` each: the share of each outcome
    (``planning.OUTCOMES``), and ``best``, the highest reward / optimum of any of them
    (the wrong primitive's reach). Deterministic in ``seed``."""
    rng = np.random.default_rng(seed)
    primitives = MECHANISM_PRIMITIVES[mechanism] if primitive is None else (primitive,)
    space = ActionSpace(preset, primitives=primitives)
    counts, best = np.zeros(len(OUTCOMES)), 0.0
    for _ in range(n_mechanisms):
        params = sample_mechanism(mechanism, rng, preset)
        kinematics = doors.kinematics_for(params)
        optimum = rewards(params, optimal_action(params)[None], preset=preset)[0]
        values, codes = rewards(
            params, space.sample(rng, n_actions), preset=preset, kinematics=kinematics,
            outcomes=True,
        )  # fmt: skip
        counts += np.bincount(codes, minlength=len(OUTCOMES))
        best = max(best, float(values.max() / optimum))
    return dict(zip(OUTCOMES, (counts / counts.sum()).tolist(), strict=True)) | {"best": best}
