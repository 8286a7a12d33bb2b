"""What one episode of the environments is: a mechanism, its passive views and its optimum.

A door (or slider) comes from one of two sources:

- **sampled**: from a preset and an episode seed. Its views are those of test item 0 of a store
  generated with that seed (``doors.data.generation.render_door``), so a reset is reproducible in
  any process, and what a store would hold.
- **a store's test split**, by index: the store's own images (and depth and segmentation, where
  it holds them) and its parameters; nothing is rendered.

The optimum a try's regret is measured against is the reward of the mechanism's optimal action
(``planning.optimal_action``) under the analytic model (a store's ``test/optimal_reward``), or,
under a physics engine, the best of a sweep in that engine, as ``learning.adapt``'s (500
actions screened by the analytic model, the 10 best and the optimal one executed there).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import planning
from doors.cli import needs_extra
from doors.errors import DoorError
from doors.mechanism import Mechanism, mechanism_from_dict
from planning.actions import ARC
from planning.executors import Executor
from planning.rollout import Setup

with needs_extra(__name__, "gym"):
    from doors.data.generation import render_door
    from doors.data.integrity import read_split
    from doors.data.render import DoorRenderer
    from doors.data.store import GenerateConfig, open_store, open_test_split, read_config

SCREENED = 500
"""Random actions of the engine sweep scored by the analytic model."""
EXECUTED = 10
"""The analytic model's best of them that the engine executes, with the optimal action."""


@dataclass(frozen=True)
class Episode:
    """One mechanism as an episode meets it."""

    params: Mechanism
    views: dict[str, np.ndarray]
    """Channel (``rgb``, ``depth``, ``segmentation``) -> its (m, ...) array."""
    optimum: float
    """The reward [m] regret is measured against (see the module docstring)."""
    setup: Setup
    """The analytic model's setup of the mechanism, built once for the episode's tries."""
    source: str
    """``sampled (seed S)`` or ``store PATH, test item I``."""


def sampled_episode(
    config: GenerateConfig, renderer: DoorRenderer, space: planning.ActionSpace, executor: Executor
) -> Episode:
    """The mechanism of test item 0 of a store of ``config`` (its seed is the episode's)."""
    params, _, _, views = render_door(config, "test", 0, renderer)
    setup = Setup.build(params, config.preset, space=space)
    return Episode(
        params, views, _optimum(params, setup, executor, config.preset), setup,
        f"sampled (seed {config.seed})",
    )  # fmt: skip


class StoreEpisodes:
    """The test items of a store, read one at a time: ``episode(index)``."""

    def __init__(self, path: str | Path, channels: tuple[str, ...], images: int | None):
        self.path = Path(path)
        root = open_store(self.path)
        self.config = read_config(root)
        missing = [c for c in channels if c not in self.config.channels]
        if missing:
            raise DoorError(
                f"{self.path} holds no {', '.join(missing)} (it holds "
                f"{', '.join(self.config.channels)}); regenerate it with --channels"
            )
        if images is not None and images > self.config.images:
            raise DoorError(f"{self.path} holds {self.config.images} views per item, not {images}")
        self.group = open_test_split(self.path)
        self.channels = channels
        self.images = self.config.images if images is None else images
        self.n = self.config.n_test

    def episode(self, index: int, space: planning.ActionSpace, executor: Executor) -> Episode:
        """Test item ``index`` (0 .. n - 1)."""
        if not 0 <= index < self.n:
            raise DoorError(f"{self.path} has test items 0 .. {self.n - 1}, not {index}")
        rows = np.array([index])
        kind = self.config.kind(index)
        text = str(read_split(self.group, "params/json", rows)[0])
        params = mechanism_from_dict(kind, json.loads(text))
        arrays = {"rgb": "images", "depth": "depth", "segmentation": "segmentation"}
        views = {
            channel: np.asarray(read_split(self.group, arrays[channel], rows)[0][: self.images])
            for channel in self.channels
        }
        setup = Setup.build(params, self.config.preset, space=space)
        if executor.name == "analytic":
            optimum = float(read_split(self.group, "optimal_reward", rows)[0])
        else:
            optimum = _optimum(params, setup, executor, self.config.preset)
        return Episode(params, views, optimum, setup, f"store {self.path}, test item {index}")


def _optimum(params: Mechanism, setup: Setup, executor: Executor, preset: str) -> float:
    """The analytic reward of the optimal action, or the best of the engine sweep."""
    optimal = planning.optimal_action(params)
    if len(optimal) < setup.space.width:
        optimal = np.append(optimal, ARC)
    if executor.name == "analytic":
        q_final, _ = setup.final_states(optimal[None])
        return float(setup.displacement(q_final)[0])
    # The sweep is seeded by the mechanism itself: the same optimum in every episode of it.
    digest = hashlib.sha256(json.dumps(params.to_dict(), sort_keys=True).encode()).digest()
    rng = np.random.default_rng(int.from_bytes(digest[:8], "little"))
    drawn = setup.space.sample(rng, SCREENED)
    scores = planning.rewards(params, drawn, preset=preset)
    tried = np.vstack([drawn[np.argsort(scores)[::-1][:EXECUTED]], optimal[None]])
    return float(np.max(executor.rewards(params, tried)))
