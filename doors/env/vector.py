"""The native vector environment: N doors stepped at once by the vectorised analytic model.

``gymnasium.make_vec("ssnp_doors/OpenDoor-v0", num_envs=N,
vectorization_mode="vector_entry_point")`` gives :class:`OpenDoorVectorEnv`: N
:class:`~doors.env.env.OpenDoorEnv` episodes whose tries are executed together
(``planning.rollout.SetupBatch``: one action on each of N mechanisms in one vectorised call)
instead of one after another. Each sub-environment keeps its own
generator (``reset(seed=s)`` seeds sub-environment ``i`` with ``s + i``, as gymnasium's vector
environments do) and renders only when it resets. It autoresets on the step after an episode
ends (gymnasium's ``next_step`` mode): that step's action for it is ignored, and it returns the
new episode's first observation with reward 0.

The views (``images``, and ``depth`` and ``segmentation``) change only at a reset, so they are
held in one buffer per channel, written when a sub-environment resets and returned as they are
(as gymnasium's ``SyncVectorEnv(copy=False)`` returns its observations): copy them to keep them
past the next reset. The tries (``actions``, ``rewards``, ``count``) are new arrays every step.

The engines (``executor="pybullet"`` or ``"mujoco"``) run one try at a time whatever the
vectorisation; use gymnasium's ``SyncVectorEnv`` or ``AsyncVectorEnv`` for them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from doors.cli import needs_extra
from doors.errors import DoorError
from planning.contact import OUTCOMES
from planning.regret import regret_against
from planning.rollout import SetupBatch

with needs_extra(__name__, "gym"):
    import gymnasium
    from gymnasium.vector import AutoresetMode
    from gymnasium.vector.utils import batch_space

    from doors.env.env import TRIES, OpenDoorEnv, nearest_valid
    from doors.env.episode import Episode


class OpenDoorVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` :class:`OpenDoorEnv` episodes stepped together (analytic backend only)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int, **kwargs: Any):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise DoorError(f"num_envs must be a positive integer, got {num_envs!r}")
        if kwargs.get("executor", "analytic") != "analytic":
            raise DoorError(
                "the native vector env runs the analytic model; for an engine use "
                "gymnasium.vector.SyncVectorEnv or AsyncVectorEnv"
            )
        self.envs = [OpenDoorEnv(**kwargs) for _ in range(num_envs)]
        self.num_envs = num_envs
        first = self.envs[0]
        self.single_action_space = first.action_space
        self.single_observation_space = first.observation_space
        self.action_space = batch_space(first.action_space, num_envs)
        self.observation_space = batch_space(first.observation_space, num_envs)
        self._ended = np.zeros(num_envs, dtype=bool)
        self._views: dict[str, np.ndarray] = {}
        """Channel's observation key -> (num_envs, m, ...) buffer of every sub-env's views."""

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        seeds: list[int | None]
        if isinstance(seed, list):
            seeds = list(seed)
        else:
            seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        if len(seeds) != self.num_envs:
            raise DoorError(f"{len(seeds)} seeds for {self.num_envs} environments")
        results = [
            env.reset(seed=s, options=options) for env, s in zip(self.envs, seeds, strict=True)
        ]
        self._ended[:] = False
        first = results[0][0]
        self._views = {
            key: np.empty((self.num_envs, *first[key].shape), first[key].dtype)
            for key in first
            if key not in TRIES
        }
        for i, (obs, _) in enumerate(results):
            self._store_views(i, obs)
        env = self.envs[0]
        self._actions = np.zeros((self.num_envs, env.cap, env.space.width), np.float32)
        self._rewards = np.zeros((self.num_envs, env.cap), np.float32)
        self._count = np.zeros(self.num_envs, np.int64)
        self._threshold, self._cap = env.threshold, env.cap
        self._optimum = np.array([info["optimum"] for _, info in results])
        self._batch = SetupBatch.of([self._episode(i).setup for i in range(self.num_envs)])
        return self._observations(), {"optimum": self._optimum.copy()}

    def step(self, actions: np.ndarray):
        n = self.num_envs
        rewards, regret = np.zeros(n), np.zeros(n)
        terminated, truncated = np.zeros(n, bool), np.zeros(n, bool)
        outcomes = np.full(n, "", dtype=object)
        executed = nearest_valid(self.envs[0].space, actions, batch=n)
        restarted = np.flatnonzero(self._ended)
        for i in restarted.tolist():
            self._store_views(i, self.envs[i].reset()[0])
            self._count[i] = 0
            self._actions[i], self._rewards[i] = 0.0, 0.0
            self._optimum[i] = self._episode(i).optimum
        if len(restarted):  # new mechanisms: stack their handles again
            self._batch = SetupBatch.of([self._episode(i).setup for i in range(n)])
        trying = np.flatnonzero(~self._ended)
        if len(trying):
            values, codes = self._batch.rewards(executed[trying].astype(np.float64), trying)
            regret[trying] = regret_against(self._optimum[trying], values)
            rewards[trying] = values
            count = self._count[trying]
            self._actions[trying, count] = executed[trying]
            self._rewards[trying, count] = values
            self._count[trying] += 1
            outcomes[trying] = np.asarray(OUTCOMES, dtype=object)[codes]
            terminated[trying] = regret[trying] < self._threshold
            truncated[trying] = ~terminated[trying] & (self._count[trying] >= self._cap)
        self._ended = terminated | truncated
        info = {"regret": regret, "outcome": outcomes, "opened": terminated.copy()}
        return self._observations(), rewards, terminated, truncated, info

    def _episode(self, i: int) -> Episode:
        episode = self.envs[i].episode
        if episode is None:
            raise DoorError("call reset() before step()")
        return episode

    def _store_views(self, i: int, observation: dict[str, Any]) -> None:
        for key, buffer in self._views.items():
            buffer[i] = observation[key]

    def _observations(self) -> dict[str, np.ndarray]:
        """The views' buffers, and the tries' histories as new arrays."""
        return self._views | {
            "actions": self._actions.copy(),
            "rewards": self._rewards.copy(),
            "count": self._count.copy(),
        }

    def close_extras(self, **kwargs: Any) -> None:
        """Close every sub-environment (its renderer and engine)."""
        for env in self.envs:
            env.close()
