"""The project's deployment strategies as agents of the gymnasium environments (``doors.env``).

An agent has ``act(observation) -> action``: it reads what the environment shows (the door's
views, its tries so far) and nothing else. Two kinds:

- :class:`ModelAgent`: a trained model behind the residual GP choosing among fresh candidates
  with ``ucb``, ``thompson``, ``greedy`` or ``random``: exactly the robot of ``learning.adapt``.
  Its candidates at try ``t`` are drawn from ``learning.adapt``'s stream ``[seed, 0, t]``, as the
  door at position ``slot`` of a deployment on ``slots`` doors draws them, and its Thompson seeds
  are the deployment's: so the agent of door ``i`` makes the tries ``learning.adapt`` makes on it
  (``tests/learning/test_agents.py`` holds them equal to the bit). ``random`` draws from its own
  stream ``[seed, 1]``, which ``learning.adapt`` shares among the doors of a deployment: it
  matches only on a deployment of one door.
- :class:`RandomAgent`: random search, a uniformly random one of ``candidates`` fresh candidates.

Run them with :func:`play`, or with any loop of your own (docs/env.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np

import planning
from doors.config_flags import POSITIVE
from learning.adapt.config import DEFAULTS
from learning.adapt.loop import STEP_SEED, choose, deploy
from learning.errors import EvaluationError
from learning.interface import RewardPredictor
from learning.predictor import derive_seed
from learning.residual_gp import Kernel


def step_candidates(
    space: planning.ActionSpace, seed: int, t: int, n: int, slot: int = 0, slots: int = 1
) -> np.ndarray:
    """Try ``t``'s ``n`` candidates (n, width) float32 of the door at ``slot`` of ``slots``: the
    rows ``learning.adapt`` gives that door from the stream ``[seed, 0, t]``."""
    drawn = space.sample(np.random.default_rng([seed, 0, t]), slots * n)
    return np.asarray(drawn, np.float32).reshape(slots, n, space.width)[slot]


class ModelAgent:
    """``learning.adapt``'s robot as an agent: ``model`` (a ``learning.load`` predictor) behind
    ``residual``, choosing with ``strategy`` among ``candidates`` fresh candidates of ``space``
    (the environment's ``planning.ActionSpace``) at every try."""

    def __init__(
        self,
        model: RewardPredictor,
        space: planning.ActionSpace,
        strategy: str = "ucb",
        residual: str = DEFAULTS.residual,
        kernel: Kernel | None = None,
        beta: float = DEFAULTS.beta,
        candidates: int = DEFAULTS.candidates,
        seed: int = DEFAULTS.seed,
        slot: int = 0,
        slots: int = 1,
    ):
        if not 0 <= slot < slots:
            raise EvaluationError(f"slot must lie in 0 .. slots - 1 = {slots - 1}, got {slot}")
        if candidates < 1:
            raise EvaluationError(f"candidates {POSITIVE}, got {candidates}")
        self.model = deploy(model, residual, kernel)
        self.space, self.strategy, self.beta = space, strategy, beta
        self.candidates, self.seed, self.slot, self.slots = candidates, seed, slot, slots
        self._pick = np.random.default_rng([seed, 1])

    def act(self, observation: dict[str, Any]) -> np.ndarray:
        """The next action (width,) float32 for the door the observation shows."""
        t = int(observation["count"])
        candidates = step_candidates(
            self.space, self.seed, t, self.candidates, self.slot, self.slots
        )
        tried = np.asarray(observation["actions"], np.float32)[:t]
        rewards = np.asarray(observation["rewards"], np.float32)[:t]
        index = choose(
            self.strategy,
            self.model,
            np.asarray(observation["images"])[None],
            tried[None],
            rewards[None],
            candidates[None],
            self._pick,
            self.beta,
            seed=[derive_seed(self.seed * STEP_SEED + t, self.slot)],
        )
        return candidates[int(index[0])]


class RandomAgent:
    """Random search: a uniformly random one of ``candidates`` fresh candidates of ``space``."""

    def __init__(self, space: planning.ActionSpace, candidates: int = 1, seed: int = 0):
        self.space, self.candidates = space, candidates
        self._rng = np.random.default_rng(seed)

    def act(self, observation: dict[str, Any]) -> np.ndarray:
        drawn = self.space.sample(self._rng, self.candidates).astype(np.float32)
        return drawn[int(self._rng.integers(len(drawn)))]


def play(env: Any, agent: Any, seed: int | None = None, options: dict | None = None) -> dict:
    """One episode of ``agent`` in ``env``: its tries (k, width), rewards (k,) [m], regrets
    (k,), whether the door was opened and the number of tries."""
    observation, _ = env.reset(seed=seed, options=options)
    actions, rewards, regrets = [], [], []
    while True:
        action = agent.act(observation)
        observation, reward, terminated, truncated, info = env.step(action)
        actions.append(info["action"])
        rewards.append(reward)
        regrets.append(info["regret"])
        if terminated or truncated:
            return {
                "actions": np.array(actions),
                "rewards": np.array(rewards),
                "regret": np.array(regrets),
                "opened": bool(terminated),
                "tries": len(actions),
            }
