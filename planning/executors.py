"""Who executes a try: the analytic slip/jam model, or a physics engine that opens the door.

An executor takes a door (or a slider) and raw actions (N, 3) or (N, 4) (``planning.actions``),
plans each path with the planner (``planning.rollout``), executes it, and returns the rewards (N,)
[m]: the handle's net motion, as ``planning.rewards`` defines it. It is a small class; another
engine implements :class:`Executor` and joins :data:`EXECUTORS`::

    with planning.executors.make_executor("pybullet") as execute:
        execute.rewards(params, actions)    # (N,) [m], each try in a fresh PyBullet world

- ``analytic``: ``planning.rewards``, the model every dataset is labelled with (the default);
- ``pybullet``: the compliant gripper of ``planning.bullet`` (the ``[physics]`` extra), which
  follows the planned path in a fresh world for every try and lets go past the preset's grasp
  tolerance, as the analytic model does;
- ``mujoco``: the same gripper's force law on the project's MJCF (``planning.mujoco_grasp``, the
  ``[physics]`` extra), a model compiled afresh for every try.

docs/physics.md measures how each engine agrees with the analytic model.

A try an engine cannot run (an unstable simulation, a NaN) raises
:class:`~planning.errors.EngineRunError` naming the door and the action: it is never counted as
a reward.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

import doors
from planning.actions import ActionSpace
from planning.contact import ContactModel
from planning.errors import EngineRunError, UnknownExecutor
from planning.presets import infer_preset
from planning.rollout import rewards, rollout


class Executor(Protocol):
    """What executes tries on doors (see the module docstring)."""

    name: str

    def rewards(self, params: doors.Mechanism, actions: np.ndarray) -> np.ndarray:
        """Rewards (N,) [m] of raw actions (N, 3) or (N, 4) executed on the door (or slider)
        ``params``."""
        ...

    def close(self) -> None:
        """Release the engine (a no-op for the analytic model)."""
        ...

    def __enter__(self) -> Executor: ...

    def __exit__(self, *exc: object) -> None: ...


class _Closing:
    """Context-manager methods for an executor with ``close``."""

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> Any:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class AnalyticExecutor(_Closing):
    """``planning.rewards``: the analytic slip/jam model on the planned path."""

    name = "analytic"

    def __init__(self, preset: str | None = None):
        self.preset = preset
        """The action space and contact model; None: the door's (``infer_preset``)."""

    def rewards(self, params: doors.Mechanism, actions: np.ndarray) -> np.ndarray:
        return np.asarray(rewards(params, actions, preset=self.preset))


class _EngineExecutor(_Closing):
    """An engine's executor: each try planned by ``planning.rollout`` and run by ``self.sim``
    (``run(params, times, path, grasp_tolerance)``, whose result has ``displacement``)."""

    name: str
    preset: str | None
    """As :attr:`AnalyticExecutor.preset`."""
    sim: Any

    def rewards(self, params: doors.Mechanism, actions: np.ndarray) -> np.ndarray:
        preset = self.preset or infer_preset(params)
        actions = ActionSpace.for_actions(preset, actions).validate(actions, ndim=2)
        tolerance = ContactModel.for_preset(preset).grasp_tolerance
        out = np.empty(len(actions))
        for i, action in enumerate(actions):
            planned = rollout(params, action, preset=preset)
            reward = self.sim.run(params, planned.times, planned.gripper, tolerance).displacement
            if not np.isfinite(reward):
                raise EngineRunError(
                    f"{self.name} returned {reward} for action {action.tolist()} on the "
                    f"{doors.mechanism_kind(params)} {params.to_dict()}"
                )
            out[i] = reward
        return out


class BulletExecutor(_EngineExecutor):
    """PyBullet (``planning.bullet``): the planned path followed by a compliant gripper."""

    name = "pybullet"

    def __init__(self, preset: str | None = None, constants: Any = None):
        from planning.bullet import BulletDoorSim  # the [physics] extra, named if missing

        self.preset = preset
        self.sim = BulletDoorSim(constants)

    def close(self) -> None:
        """Disconnect from PyBullet."""
        self.sim.close()


class MujocoExecutor(_EngineExecutor):
    """MuJoCo (``planning.mujoco_grasp``): the planned path followed by a compliant grasp."""

    name = "mujoco"

    def __init__(self, preset: str | None = None, constants: Any = None):
        from planning.mujoco_grasp import MujocoDoorSim  # the [physics] extra, named if missing

        self.preset = preset
        self.sim = MujocoDoorSim(constants)


EXECUTORS: dict[str, Callable[..., Executor]] = {
    "analytic": AnalyticExecutor,
    "pybullet": BulletExecutor,
    "mujoco": MujocoExecutor,
}
"""Each executor by name (``learning.adapt --executor``'s choices)."""


def make_executor(name: str, preset: str | None = None) -> Executor:
    """The executor called ``name`` (:data:`EXECUTORS`) for doors of ``preset`` (None: each
    door's own); an unknown name is an :class:`~planning.errors.UnknownExecutor` naming the
    known ones."""
    if name not in EXECUTORS:
        raise UnknownExecutor(f"unknown executor {name!r}; expected one of {', '.join(EXECUTORS)}")
    return EXECUTORS[name](preset=preset)
