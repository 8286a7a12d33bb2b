"""The environment: one new door (or slider) per episode, opened try by try.

``gymnasium.make("ssnp_doors/OpenDoor-v0")`` (after ``import doors.env``) or
``gymnasium.make("doors.env:ssnp_doors/OpenDoor-v0")`` (which imports it). docs/env.md has the
whole contract; in short:

- **reset** draws the episode's mechanism (:mod:`doors.env.episode`): sampled from the preset and
  a seed drawn from the environment's generator (``reset(seed=s)`` seeds it), or, with
  ``store=PATH``, the store's test item ``options["index"]`` (a random one if not given). The
  views are rendered here, at reset only.
- **the observation**: ``images`` (m, H, W, 3) uint8; ``depth`` (m, H, W) float32 [m] and
  ``segmentation`` (m, H, W) uint8 (0 background, 1 board, 2 leaf, 3 handle) when ``channels``
  asks for them; the tries so far, ``actions`` (cap, width) float32 and ``rewards`` (cap,)
  float32 [m], zero-padded, and their ``count``.
- **the action** is the primitive, a ``Box`` with the action space's bounds
  (``planning.ActionSpace``): ``(psi, radius, goal)`` arcs for doors, ``(psi, radius, goal,
  primitive)`` where lines can be tried. A point of the box is executed as the nearest valid
  action: the primitive column rounded, then each entry clipped to that primitive's bounds (a
  line's radius is 0); ``info["action"]`` is what ran.
- **the reward** is the handle's displacement [m]; ``info`` has the ``regret`` against the
  episode's ``optimum``, the ``outcome`` (``planning.OUTCOMES``), and ``opened`` (regret below
  ``threshold``, 0.05 as in ``learning.adapt``). The episode **terminates** when the door is
  opened and is **truncated** after ``cap`` (100) tries.
- **backends** (``executor``): ``analytic`` (``planning.rewards``, the default), ``pybullet``
  and ``mujoco`` (``planning.executors``: a fresh world per try).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from doors.cli import needs_extra
from doors.data.channels import CHANNELS
from doors.errors import DoorError
from planning.actions import ARC, LINE, PRIMITIVES, ActionSpace, primitives_for
from planning.contact import OUTCOMES
from planning.executors import make_executor
from planning.regret import OPENED_REGRET, TRY_CAP, regret_against

with needs_extra(__name__, "gym"):
    import gymnasium
    from gymnasium import spaces

    from doors.data.render import DoorRenderer
    from doors.data.store import GenerateConfig
    from doors.env.episode import Episode, StoreEpisodes, sampled_episode

TRIES = ("actions", "rewards", "count")
"""The observation's keys that change at every try (the others are the episode's views)."""
SEGMENTATION_LABELS = 4
"""The segmentation's labels: background, board, leaf, handle (``doors.data.channels``)."""


class OpenDoorEnv(gymnasium.Env):
    """Open one new mechanism per episode (see the module docstring for the contract)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        preset: str = "busybox",
        mechanisms: tuple[str, ...] = ("door",),
        primitives: tuple[str, ...] | None = None,
        executor: str = "analytic",
        channels: tuple[str, ...] = ("rgb",),
        images: int = 10,
        resolution: int = 64,
        appearance: str = "fixed",
        shading: str = "flat",
        store: str | None = None,
        threshold: float = OPENED_REGRET,
        cap: int = TRY_CAP,
        render_mode: str | None = None,
    ):
        if render_mode not in (None, "rgb_array"):
            raise DoorError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if not 0 < threshold < 1:
            raise DoorError(f"threshold must lie in (0, 1), got {threshold}")
        if isinstance(cap, bool) or not isinstance(cap, int) or cap < 1:
            raise DoorError(f"cap must be a positive integer, got {cap!r}")
        unknown = [c for c in channels if c not in CHANNELS]
        if unknown:
            raise DoorError(f"unknown channels {unknown}; choose from {', '.join(CHANNELS)}")
        self.store = None if store is None else StoreEpisodes(store, tuple(channels), images)
        if self.store is not None:  # the store's own doors, views and actions
            stored = self.store.config
            preset, mechanisms, resolution = stored.preset, stored.mechanisms, stored.resolution
            images = self.store.images
        # GenerateConfig checks every field and spells the channels and kinds one way.
        self.look = GenerateConfig(
            n=1, n_test=1, images=images, actions=1, candidates=1, resolution=resolution,
            preset=preset, shading=shading, appearance=appearance, channels=tuple(channels),
            mechanisms=tuple(mechanisms),
        )  # fmt: skip
        self.render_mode, self.threshold, self.cap = render_mode, float(threshold), cap
        self.space = ActionSpace(
            preset, primitives=primitives or primitives_for(self.look.mechanisms)
        )
        self.executor = make_executor(executor, preset)
        self.action_space = _action_box(self.space)
        self.observation_space = _observation_space(self.look, self.space, cap)
        self._renderer: DoorRenderer | None = None
        self.episode: Episode | None = None
        self.last_config: GenerateConfig | None = None

    # Episodes ----------------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        options = options or {}
        if self.store is not None:
            index = options.get("index")
            if index is None:
                index = int(self.np_random.integers(self.store.n))
            self.episode = self.store.episode(int(index), self.space, self.executor)
        else:
            if "index" in options:
                raise DoorError(
                    "options['index'] picks a store's test item; make the env with store"
                )
            episode_seed = int(self.np_random.integers(2**62))
            kinds = self.look.mechanisms
            kind = kinds[int(self.np_random.integers(len(kinds)))]
            config = _replace(self.look, seed=episode_seed, mechanisms=(kind,))
            self.last_config = config  # the one-item store whose test item 0 this episode is
            if self._renderer is None:
                self._renderer = acquire_renderer(self.look)
            self.episode = sampled_episode(config, self._renderer, self.space, self.executor)
        width = self.space.width
        self._actions = np.zeros((self.cap, width), np.float32)
        self._rewards = np.zeros(self.cap, np.float32)
        self._count = 0
        return self._observation(), {"optimum": self.episode.optimum, "source": self.episode.source}

    def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict[str, Any]]:
        if self.episode is None:
            raise DoorError("call reset() before step()")
        if self._count >= self.cap:
            raise DoorError(f"the episode is over ({self.cap} tries): call reset()")
        executed = nearest_valid(self.space, action)
        reward, code = self._execute(executed)
        self.record_try(executed, reward)
        regret = float(regret_against(np.asarray(self.episode.optimum), np.asarray(reward)))
        opened = regret < self.threshold
        info = {
            "regret": regret,
            "outcome": OUTCOMES[code] if code is not None else None,
            "opened": bool(opened),
            "optimum": self.episode.optimum,
            "action": executed,
            "tries": self._count,
        }
        truncated = not opened and self._count >= self.cap
        return self._observation(), float(reward), bool(opened), bool(truncated), info

    def record_try(self, action: np.ndarray, reward: float) -> None:
        """Add a try (an executed action and its reward [m]) to the observation's history."""
        self._actions[self._count] = action
        self._rewards[self._count] = reward
        self._count += 1

    @property
    def tries(self) -> int:
        """Tries so far in this episode."""
        return self._count

    def _execute(self, action: np.ndarray) -> tuple[float, int | None]:
        """The try's reward [m] and outcome code (None from an engine, which reports none)."""
        assert self.episode is not None
        batch = action.astype(np.float64)[None]
        if self.executor.name == "analytic":
            q_final, codes = self.episode.setup.final_states(batch)
            return float(self.episode.setup.displacement(q_final)[0]), int(codes[0])
        return float(self.executor.rewards(self.episode.params, batch)[0]), None

    def _observation(self) -> dict[str, Any]:
        assert self.episode is not None
        views = self.episode.views  # copied: a caller may keep or change what it is given
        observation = {"images": views["rgb"].copy()}
        observation |= {c: views[c].copy() for c in self.look.channels if c != "rgb"}
        return observation | self.tries_observation()

    def tries_observation(self) -> dict[str, Any]:
        """The observation's :data:`TRIES`: the history of this episode's tries, as new arrays."""
        return {
            "actions": self._actions.copy(),
            "rewards": self._rewards.copy(),
            "count": np.int64(self._count),
        }

    def render(self) -> np.ndarray | None:
        """The episode's first view (H, W, 3) uint8 under ``render_mode="rgb_array"``."""
        if self.render_mode is None or self.episode is None:
            return None
        return self.episode.views["rgb"][0]

    def close(self) -> None:
        """Release the engine's clients and the renderer's GL context."""
        self.executor.close()
        if self._renderer is not None:
            release_renderer(self._renderer)
            self._renderer = None
        super().close()


def nearest_valid(space: ActionSpace, action: Any, batch: int | None = None) -> np.ndarray:
    """The valid action (float32, the space's width) nearest to a point of the action box (see
    the module docstring), or of each of ``batch`` such points (batch, width); a wrong shape or
    a non-finite entry is a DoorError naming it."""
    a = np.asarray(action, dtype=np.float32)
    columns = ", ".join(("psi", "radius", "goal", "primitive")[: space.width])
    shape = (space.width,) if batch is None else (batch, space.width)
    if a.shape != shape:
        raise DoorError(f"an action is ({columns}): expected shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise DoorError(f"an action is not finite: {a.tolist()}")
    out = a.reshape(-1, space.width).copy()
    codes = [PRIMITIVES.index(name) for name in space.primitives]
    if space.width == 3:
        primitive = np.full(len(out), ARC)
    else:
        primitive = np.clip(np.rint(out[:, 3]), min(codes), max(codes)).astype(np.int64)
        out[:, 3] = primitive
    for code, low, high in space.primitive_bounds():
        rows = primitive == code
        out[rows, :3] = np.clip(out[rows, :3], low.astype(np.float32), high.astype(np.float32))
    out[primitive == LINE, 1] = 0.0
    return out.reshape(shape)


_RENDERERS: dict[tuple[int, bool], tuple[DoorRenderer, int]] = {}
"""This process's renderers by (resolution, lit), each with the number of open environments
that use it: one GL context is shared by every environment of a process (creating one costs
far more than a reset), and the last environment to close it frees it."""


def acquire_renderer(look: GenerateConfig) -> DoorRenderer:
    """The process's renderer for ``look``'s resolution and shading, created on first use."""
    key = (look.resolution, look.shading == "lit")
    renderer, users = _RENDERERS.get(key, (None, 0))
    if renderer is None:
        renderer = DoorRenderer(key[0], key[0], key[1])
    _RENDERERS[key] = (renderer, users + 1)
    return renderer


def release_renderer(renderer: DoorRenderer) -> None:
    """One environment is done with ``renderer``: the last one frees its GL context."""
    for key, (held, users) in list(_RENDERERS.items()):
        if held is renderer:
            if users > 1:
                _RENDERERS[key] = (held, users - 1)
            else:
                del _RENDERERS[key]
                held.close()


def _action_box(space: ActionSpace) -> spaces.Box:
    low, high = space.low.astype(np.float32), space.high.astype(np.float32)
    if space.width > 3:  # the primitive column spans the primitives this space holds
        codes = [PRIMITIVES.index(name) for name in space.primitives]
        low[3], high[3] = min(codes), max(codes)
    return spaces.Box(low, high, dtype=np.float32)


def _observation_space(look: GenerateConfig, space: ActionSpace, cap: int) -> spaces.Dict:
    m, res = look.images, look.resolution
    box = _action_box(space)
    members: dict[str, spaces.Space] = {
        "images": spaces.Box(0, 255, (m, res, res, 3), np.uint8),
    }
    if "depth" in look.channels:
        members["depth"] = spaces.Box(0.0, np.inf, (m, res, res), np.float32)
    if "segmentation" in look.channels:
        members["segmentation"] = spaces.Box(0, SEGMENTATION_LABELS - 1, (m, res, res), np.uint8)
    members["actions"] = spaces.Box(
        np.tile(np.minimum(box.low, 0.0), (cap, 1)), np.tile(box.high, (cap, 1)), dtype=np.float32
    )
    members["rewards"] = spaces.Box(0.0, np.inf, (cap,), np.float32)
    members["count"] = spaces.Discrete(cap + 1)
    return spaces.Dict(members)


def _replace(config: GenerateConfig, **changes: Any) -> GenerateConfig:
    return GenerateConfig(**{**config.to_dict(), **changes})
