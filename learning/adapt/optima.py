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
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import planning
from doors import Mechanism, mechanism_kind
from doors.atomic import write_json
from doors.engine import Engine
from doors.mechanism import mechanism_from_dict
from planning.actions import primitives_for
from planning.errors import EngineRunError
from planning.executors import Executor, make_executor

SCREENED = 2000
"""Random actions per door scored by the analytic model."""
EXECUTED = 30
"""The analytic model's best of them that the engine executes (with the optimal action)."""


def door_digest(params: Mechanism) -> str:
    """A door's identity in the cache: the SHA-256 of its parameters."""
    return hashlib.sha256(json.dumps(params.to_dict(), sort_keys=True).encode()).hexdigest()


def sweep_actions(params: Mechanism, preset: str) -> np.ndarray:
    """The (EXECUTED + 1, width) actions the engine executes on one door (see the module), of
    its own primitive (a slider's lines)."""
    rng = np.random.default_rng(int(door_digest(params)[:15], 16))
    space = planning.ActionSpace(preset, primitives=primitives_for((mechanism_kind(params),)))
    drawn = space.sample(rng, SCREENED)
    best = np.argsort(planning.rewards(params, drawn, preset=preset))[::-1][:EXECUTED]
    return np.vstack([drawn[best], planning.optimal_action(params)[None]])


def sweep(executor: Executor, door: Mechanism, preset: str) -> dict[str, Any]:
    """One door's cache entry: the best of its sweep under ``executor``, or the engine's error."""
    actions = sweep_actions(door, preset)
    try:
        rewards = executor.rewards(door, actions)
    except EngineRunError as error:
        return {"optimum": None, "error": str(error)}
    best = int(np.argmax(rewards))
    return {
        "optimum": float(rewards[best]),
        "action": actions[best].tolist(),
        "sweep": {"screened": SCREENED, "executed": len(actions)},
    }


_WORKER_EXECUTORS: dict[tuple[str, str], Executor] = {}
"""Each worker process's executors, opened on its first door and kept for the others."""


def sweep_in_worker(task: tuple[str, str, dict[str, Any], str]) -> dict[str, Any]:
    """:func:`sweep` of one door ``(executor name, preset, its parameters as a dict, its kind)``,
    in whichever process an engine runs it (a fresh world per try, as every executor does)."""
    name, preset, door, kind = task
    if (name, preset) not in _WORKER_EXECUTORS:
        _WORKER_EXECUTORS[(name, preset)] = make_executor(name, preset)
    return sweep(_WORKER_EXECUTORS[(name, preset)], mechanism_from_dict(kind, door), preset)


def _sweep_item(item: tuple[int, tuple[str, str, dict[str, Any], str]]) -> dict[str, Any]:
    return sweep_in_worker(item[1])


def engine_optima(
    executor: Executor,
    params: Sequence[Mechanism],
    preset: str,
    cache: str | Path,
    progress: Any = None,
    engine: Engine | None = None,
) -> np.ndarray:
    """The optimum (N,) [m] of every door under ``executor``, NaN where its engine failed;
    ``progress`` wraps the doors' iterable (a tqdm, for instance). With ``engine`` (entered by
    the caller) running its items elsewhere (``doors.engine``: a local pool, Ray), the doors
    not cached are swept there, each worker opening its own executor of the same name;
    otherwise here, with ``executor``. The cache is written as each door finishes."""
    path = Path(cache) / f"{executor.name}.json"
    known: dict[str, Any] = json.loads(path.read_text()) if path.is_file() else {}
    missing = [i for i, door in enumerate(params) if door_digest(door) not in known]
    if engine is None or engine.in_process:
        finished: Iterable[tuple[int, dict[str, Any]]] = (
            (i, sweep(executor, params[i], preset)) for i in missing
        )
    else:
        tasks = {
            i: (executor.name, preset, params[i].to_dict(), mechanism_kind(params[i]))
            for i in missing
        }
        finished = (
            (i, entry)
            for (i, _), entry in engine.map_unordered(
                _sweep_item,
                list(tasks.items()),
                describe=lambda item: f"door {item[0]}",
            )
        )
    for i, entry in progress(finished, total=len(missing)) if progress else finished:
        known[door_digest(params[i])] = entry
        write_json(path, known)
    values = [known[door_digest(door)]["optimum"] for door in params]
    return np.array([np.nan if v is None else v for v in values], dtype=np.float64)
