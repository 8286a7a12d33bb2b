"""Each test door's optimum under a physics engine: what regret is measured against there.

The store's ``test/optimal_reward`` is the analytic model's optimum. Under an engine
(``AdaptConfig.executor`` ``pybullet`` or ``mujoco``) the optimum is the best of a sweep run in
that engine: :data:`SCREENED` random actions of the door's preset are scored by the analytic
model (cheap), and the engine executes the :data:`EXECUTED` best of them and the door's
analytic optimal action (``planning.optimal_action``). The engines rank tries as the analytic
model does (docs/physics.md), so the engine's best lies among the analytic model's best; the
sweep is seeded by the door's parameters, so it is the same for every model and strategy.

The optima are cached per door in ``CACHE/{executor}.json`` (the door's parameters' digest ->
its optimum, the action that reached it, and the sweep it came from), written after every
door, so an interrupted sweep resumes and every later deployment on the same doors reuses it.
A door whose engine run fails gets no optimum (NaN): the deployment reports it as failed.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import planning
from doors import DoorParams
from doors.atomic import write_json
from planning.errors import EngineRunError
from planning.executors import Executor

SCREENED = 2000
"""Random actions per door scored by the analytic model."""
EXECUTED = 30
"""The analytic model's best of them that the engine executes (with the optimal action)."""


def door_digest(params: DoorParams) -> str:
    """A door's identity in the cache: the SHA-256 of its parameters."""
    return hashlib.sha256(json.dumps(params.to_dict(), sort_keys=True).encode()).hexdigest()


def sweep_actions(params: DoorParams, preset: str) -> np.ndarray:
    """The (EXECUTED + 1, 3) actions the engine executes on one door (see the module)."""
    rng = np.random.default_rng(int(door_digest(params)[:15], 16))
    drawn = planning.ActionSpace(preset).sample(rng, SCREENED)
    best = np.argsort(planning.rewards(params, drawn, preset=preset))[::-1][:EXECUTED]
    return np.vstack([drawn[best], planning.optimal_action(params)[None]])


def engine_optima(
    executor: Executor,
    params: Sequence[DoorParams],
    preset: str,
    cache: str | Path,
    progress: Any = None,
) -> np.ndarray:
    """The optimum (N,) [m] of every door under ``executor``, NaN where its engine failed;
    ``progress`` wraps the doors' iterable (a tqdm, for instance)."""
    path = Path(cache) / f"{executor.name}.json"
    known: dict[str, Any] = json.loads(path.read_text()) if path.is_file() else {}
    out = np.full(len(params), np.nan)
    doors = list(enumerate(params))
    for i, door in progress(doors) if progress else doors:
        key = door_digest(door)
        if key not in known:
            actions = sweep_actions(door, preset)
            try:
                rewards = executor.rewards(door, actions)
                best = int(np.argmax(rewards))
                known[key] = {
                    "optimum": float(rewards[best]),
                    "action": actions[best].tolist(),
                    "sweep": {"screened": SCREENED, "executed": len(actions)},
                }
            except EngineRunError as error:
                known[key] = {"optimum": None, "error": str(error)}
            write_json(path, known)
        value = known[key]["optimum"]
        out[i] = np.nan if value is None else value
    return out
