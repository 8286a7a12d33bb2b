"""The deployment loop: choose, execute, add to the context, one interaction at a time.

:func:`run_episodes` runs one strategy on every door (learning.adapt.record turns the
strategies' episodes into ``adapt.json``); :func:`next_action` is one robot's next choice.
The rules (strategies, regret, the cap, common random numbers) are in :mod:`learning.adapt`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from doors.cli import needs_extra
from learning.adapt.config import DEFAULTS, RESIDUALS, AdaptConfig
from learning.errors import EvaluationError
from learning.metrics import regret_against
from learning.strategies import DEFAULT_STRATEGY, STRATEGIES
from planning.errors import EngineRunError

with needs_extra(__name__, "learning"):  # torch, tqdm: a library import names the extra
    from tqdm import tqdm

    from learning.evaluate import DEFAULT_BATCH_DOORS, RewardPredictor
    from learning.predictor import derive_seed
    from learning.residual_gp import Kernel, ResidualGP

STEP_SEED = 1_000_003
"""Step ``t`` of a deployment of seed ``s`` seeds its Thompson draws with ``s * STEP_SEED + t``
(each door's own derived from it, ``learning.predictor.derive_seed``)."""

Simulator = Callable[[Any, np.ndarray], np.ndarray]
"""``simulate(params, actions (k, 3)) -> rewards (k,)`` [m] of one door."""
Sampler = Callable[[np.random.Generator, int], np.ndarray]
"""``sample(rng, n) -> actions (n, 3)``: fresh candidate actions."""


@dataclass(frozen=True)
class Doors:
    """The test doors the robot meets: images (N, m, H, W, 3), simulator params, optimum [m]."""

    images: np.ndarray
    params: Sequence[Any]
    optimal_reward: np.ndarray


@dataclass(frozen=True)
class Episodes:
    """What one strategy did on every door.

    ``rewards`` and ``regret`` are (N, steps) for the reported steps; ``interactions`` (N,) is
    the 1-based step of the first executed action with regret below the threshold, or ``cap``.
    """

    strategy: str
    rewards: np.ndarray
    regret: np.ndarray
    interactions: np.ndarray
    solved: np.ndarray
    failed: np.ndarray | None = None
    """(N,) the doors whose engine run failed (``planning.errors.EngineRunError``, or no
    optimum could be found): neither solved nor unsolved, left out of every statistic."""
    first_actions: np.ndarray | None = None
    """(N, width) each door's first executed action (NaN for a door that never tried)."""


def choose(
    strategy: str,
    model: RewardPredictor,
    images: np.ndarray,
    ctx_actions: np.ndarray,
    ctx_rewards: np.ndarray,
    candidates: np.ndarray,
    rng: np.random.Generator,
    beta: float = DEFAULTS.beta,
    seed: int | Sequence[int] = 0,
    params: Sequence[Any] | None = None,
) -> np.ndarray:
    """Index (B,) of the candidate (B, C, 3) each door executes next under ``strategy``;
    ``seed`` is Thompson sampling's, one per door or one for the batch
    (``learning.predictor.door_seeds``); ``params`` (the doors' ``DoorParams``) is read only
    by the ``oracle``."""
    if strategy not in STRATEGIES:
        raise EvaluationError(f"unknown strategy {strategy!r}; expected one of {STRATEGIES}")
    if strategy == "random":
        return rng.integers(0, candidates.shape[1], size=len(candidates))
    if strategy == "thompson":
        score = model.sample(
            images, ctx_actions, ctx_rewards, candidates, 1, seed=seed, params=params
        )[0]
    else:
        mean, std = model.predict(images, ctx_actions, ctx_rewards, candidates, params=params)
        score = mean + beta * std if strategy == "ucb" else mean
    return np.argmax(np.asarray(score), axis=1)


def deploy(
    model: RewardPredictor, residual: str = DEFAULTS.residual, kernel: Kernel | None = None
) -> RewardPredictor:
    """``model`` as the robot uses it (:attr:`AdaptConfig.residual`): behind the residual GP
    (``"gp"``, ``"cpp"``) or as it is (``"none"``)."""
    if residual not in RESIDUALS:
        raise EvaluationError(f"unknown residual {residual!r}; expected one of {RESIDUALS}")
    if residual == "none":
        return model
    return ResidualGP(model, kernel or Kernel(), conditioned=residual == "gp")


def next_action(
    model: RewardPredictor,
    images: np.ndarray,
    tried_actions: np.ndarray,
    tried_rewards: np.ndarray,
    candidates: np.ndarray,
    strategy: str = DEFAULT_STRATEGY,
    residual: str = DEFAULTS.residual,
    kernel: Kernel | None = None,
    beta: float = DEFAULTS.beta,
    seed: int = 0,
) -> np.ndarray:
    """The action (3,) a robot executes next on one door, as :func:`run_episodes` chooses it.

    ``images`` uint8 (m, H, W, 3) of the door, ``tried_actions`` (k, 3) and ``tried_rewards``
    (k,) [m] its tries so far (k >= 0), ``candidates`` (C, 3) raw actions to choose from (e.g.
    ``planning.ActionSpace(preset).sample(rng, 100)``); ``seed`` feeds Thompson sampling and
    random choice.
    """
    deployed = deploy(model, residual, kernel)
    candidates = np.asarray(candidates, np.float32)
    index = choose(
        strategy,
        deployed,
        np.asarray(images)[None],
        np.asarray(tried_actions, np.float32).reshape(1, -1, candidates.shape[-1]),
        np.asarray(tried_rewards, np.float32).reshape(1, -1),
        candidates[None],
        np.random.default_rng(seed),
        beta,
        seed=[seed],
    )
    return candidates[int(index[0])]


def run_episodes(
    model: RewardPredictor,
    doors: Doors,
    strategy: str,
    simulate: Simulator,
    sample_candidates: Sampler,
    config: AdaptConfig = DEFAULTS,
    *,
    batch_doors: int = DEFAULT_BATCH_DOORS,
    progress: bool = False,
) -> Episodes:
    """Interact with every door, ``config.steps`` times and then on until success or
    ``config.cap``, choosing among ``config.candidates`` fresh candidates each time (``model``
    as it is: :func:`adapt_run` puts it behind ``config.residual`` first)."""
    steps, cap, seed = config.steps, config.cap, config.seed
    n = len(doors.params)
    optimum = np.asarray(doors.optimal_reward, dtype=np.float64)
    # The actions' width (3 for arcs alone, 4 with lines), from a draw of a stream of its own.
    width = len(sample_candidates(np.random.default_rng(0), 1)[0])
    loop = _Loop.start(n, steps, cap, failed=~np.isfinite(optimum), width=width)
    pick_rng = np.random.default_rng([seed, 1])
    horizon = max(steps, cap)
    for t in tqdm(range(horizon), desc=strategy, unit="step", disable=not progress, leave=False):
        active = loop.active(t)
        if len(active) == 0:
            break
        candidates = _step_candidates(sample_candidates, seed, t, n, config.candidates)
        step_seed = seed * STEP_SEED + t
        choice = _choose_active(
            strategy,
            model,
            doors,
            active,
            loop.context,
            candidates,
            pick_rng,
            config.beta,
            step_seed,
            batch_doors,
        )
        executed = candidates[active, choice]
        reward = _execute(simulate, doors, active, executed)
        loop.failed[active[~np.isfinite(reward)]] = True
        loop.record(
            t, active, executed, reward, regret_against(optimum[active], reward), config.threshold
        )
    first = loop.ctx_actions[:, 0] if loop.ctx_actions.shape[1] else None
    return Episodes(
        strategy, loop.rewards, loop.regret, loop.interactions, loop.solved, loop.failed, first
    )


@dataclass
class _Loop:
    """What :func:`run_episodes` knows of every door after each step: the contexts (one
    (action, reward) per step, NaN where the door was not active), the reported steps'
    rewards and regrets, the success counts."""

    steps: int
    cap: int
    ctx_actions: np.ndarray
    ctx_rewards: np.ndarray
    rewards: np.ndarray
    regret: np.ndarray
    interactions: np.ndarray
    solved: np.ndarray
    failed: np.ndarray

    @classmethod
    def start(
        cls, n: int, steps: int, cap: int, failed: np.ndarray | None = None, width: int = 3
    ) -> _Loop:
        """``n`` doors before their first try: empty contexts (of actions of ``width``
        columns), nothing solved; ``failed``: the doors left out from the start (no optimum)."""
        return cls(
            steps,
            cap,
            ctx_actions=np.zeros((n, 0, width), np.float32),
            ctx_rewards=np.zeros((n, 0), np.float32),
            rewards=np.full((n, steps), np.nan),
            regret=np.full((n, steps), np.nan),
            interactions=np.full(n, cap),
            solved=np.zeros(n, dtype=bool),
            failed=np.zeros(n, dtype=bool) if failed is None else failed.copy(),
        )

    @property
    def context(self) -> tuple[np.ndarray, np.ndarray]:
        return self.ctx_actions, self.ctx_rewards

    def active(self, t: int) -> np.ndarray:
        """The doors that try at step ``t``: every door in the reported steps, then the
        unsolved ones; never a failed one."""
        trying = ~self.solved if t >= self.steps else np.ones(len(self.solved), dtype=bool)
        return np.flatnonzero(trying & ~self.failed)

    def record(
        self,
        t: int,
        active: np.ndarray,
        executed: np.ndarray,
        reward: np.ndarray,
        regret: np.ndarray,
        threshold: float,
    ) -> None:
        """Step ``t``'s tries of the ``active`` doors: into their contexts, the reported
        curves, and (before the cap) the first success of each."""
        self.ctx_actions = _append(self.ctx_actions, active, executed)
        self.ctx_rewards = _append(self.ctx_rewards, active, reward)
        if t < self.steps:
            self.rewards[active, t], self.regret[active, t] = reward, regret
        success = active[(regret < threshold) & ~self.solved[active]]
        if t < self.cap:
            self.interactions[success] = t + 1
            self.solved[success] = True


def _step_candidates(
    sample_candidates: Sampler, seed: int, t: int, n: int, n_candidates: int
) -> np.ndarray:
    """Step ``t``'s candidates (n, n_candidates, 3), from the stream ``[seed, 0, t]``: drawn for
    every door whatever is active, so all strategies see the same candidates."""
    candidates = sample_candidates(np.random.default_rng([seed, 0, t]), n * n_candidates)
    return np.asarray(candidates, np.float32).reshape(n, n_candidates, -1)


def _execute(
    simulate: Simulator, doors: Doors, active: np.ndarray, executed: np.ndarray
) -> np.ndarray:
    """The rewards [m] of the ``executed`` actions (one per active door) in the simulator; NaN
    for a door whose engine run failed (``planning.errors.EngineRunError``)."""
    out = np.empty(len(active))
    for j, i in enumerate(active):
        try:
            out[j] = float(simulate(doors.params[i], executed[j : j + 1])[0])
        except EngineRunError:
            out[j] = np.nan
    return out


def _choose_active(
    strategy: str,
    model: RewardPredictor,
    doors: Doors,
    active: np.ndarray,
    context: tuple[np.ndarray, np.ndarray],
    candidates: np.ndarray,
    pick_rng: np.random.Generator,
    beta: float,
    seed: int,
    batch_doors: int,
) -> np.ndarray:
    """:func:`choose` for the ``active`` doors, ``batch_doors`` at a time: the index of each
    one's chosen candidate."""
    actions, rewards = context
    return np.concatenate(
        [
            choose(
                strategy,
                model,
                doors.images[idx],
                actions[idx],
                rewards[idx],
                candidates[idx],
                pick_rng,
                beta,
                # Each door's own Thompson draw, from the step's seed and the door's index.
                seed=[derive_seed(seed, i) for i in idx],
                params=[doors.params[i] for i in idx],
            )
            for idx in np.array_split(active, -(-len(active) // batch_doors))
        ]
    )


def _append(context: np.ndarray, active: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``context`` (n, k, ...) with a (k+1)-th entry: ``values`` for the ``active`` doors,
    NaN for the others (doors no longer active never read their context again)."""
    column = np.full((context.shape[0], 1, *context.shape[2:]), np.nan, context.dtype)
    column[active, 0] = values
    return np.concatenate([context, column], axis=1)
