"""Adaptive deployment: choose actions on new doors one interaction at a time, with the model.

``python -m learning.adapt --run RUN --data DIR [--strategy greedy ucb thompson random]``.

For each test door the robot first sees only the door's images. At every step it draws fresh
candidate actions (``planning.ActionSpace(preset).sample``), picks one with a strategy, executes
it in the simulator (``planning.rewards``) and adds (action, reward) to the model's context:

* ``greedy``: the highest predicted mean;
* ``ucb``: the highest ``mean + beta * std`` (``std`` as ``predict`` returns it);
* ``thompson``: the highest reward of one sample of the model's predictive distribution
  (``sample``, which draws the action latent ``c_a`` of the latent NP);
* ``random``: a uniformly random candidate, the model-free reference.

Per step we report the regret of the executed action against the door's true optimum,
``(r_opt - r) / r_opt`` with ``r_opt`` from ``test/optimal_reward`` (the "simple regret" of the
step), the best regret so far, and the cumulative reward [m]. As in Moses et al., "Visual
Prediction of Priors for Articulated Object Interaction" (ICRA 2020), we also report the number
of interactions until an executed action first has regret below ``threshold`` (0.05): median and
quartiles over doors, a door that never gets there within ``cap`` (100) attempts counting as
``cap``. Doors keep interacting past ``--steps`` until they succeed or reach the cap, so the
median is not cut short by the length of the reported curves. Candidates are drawn from a
random stream that depends only on the seed and the step, so every strategy faces the same
candidate sets (common random numbers). Contexts grow past the 10 actions of training when a
door needs more than 10 interactions; the set encoders' mean-pooling accepts any size.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import planning
from doors import DoorParams
from doors.atomic import save_figure, write_json
from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.config_flags import add_flags, given_values
from doors.errors import DoorError
from learning.errors import ConfigError, LearningError
from learning.metrics import ci95, regret_against
from planning.presets import infer_preset

with needs_extra(__name__, "learning"):  # without it, python -m learning.adapt says so
    from tqdm import tqdm

    from doors.data.integrity import read_split
    from doors.data.store import open_test_split
    from learning.evaluate import (
        DEFAULT_BATCH_DOORS,
        EvaluationError,
        RewardPredictor,
        configured_images_per_door,
    )
    from learning.predictor import derive_seed
    from learning.residual_gp import Kernel, ResidualGP

STRATEGIES = ("greedy", "ucb", "thompson", "random")
DEFAULT_STRATEGY = "ucb"
"""The strategy a robot should use (:func:`next_action`): the best of the model-based ones
behind the residual GP on the development doors and on the test doors (docs/learning.md)."""
RESIDUALS = ("gp", "cpp", "none")


@dataclass(frozen=True)
class AdaptConfig:
    """How the robot deploys a model on new doors and how its tries are counted: the flags of
    ``python -m learning.adapt`` (``--field-name``, the kernel's ``--gp-field``), the
    settings ``adapt.json`` records, the defaults ``learning.experiments`` passes on."""

    steps: int = 10
    """Interactions per door reported step by step (the paper's x = 0..10)."""
    cap: int = 100
    """Attempts after which a door counts as unsolved, at this value (Moses et al. 2020)."""
    threshold: float = 0.05
    """Regret below which an interaction counts as a success (Moses et al. 2020)."""
    candidates: int = 100
    """Fresh random candidate actions each strategy chooses from at each interaction."""
    beta: float = 1.0
    """UCB's weight on the predicted standard deviation."""
    residual: str = "gp"
    """How the model is deployed: gp, behind a Gaussian process on its residuals at the door's
    tries (learning.residual_gp); cpp, on the residuals of its images-only prediction (the
    model not conditioned on the tries); none, the model as it is."""
    kernel: Kernel = dataclasses.field(default_factory=Kernel)
    """The residual GP's length scales and noise (learning.residual_gp.Kernel)."""
    seed: int = 0
    """Seed of the candidate and choice streams."""

    def __post_init__(self) -> None:
        for name in ("steps", "cap", "candidates"):
            if getattr(self, name) < 1:
                raise ConfigError(f"{name} must be at least 1, got {getattr(self, name)}")
        if not 0 < self.threshold < 1:
            raise ConfigError(f"threshold must lie in (0, 1), got {self.threshold}")
        if self.seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {self.seed}")


DEFAULTS = AdaptConfig()
MOSES_REFERENCE = (
    ("GP-UCB without a learned prior", "≈ 67"),
    ("random search", "100 (the cap)"),
    ("learned prior, 10 labeled mechanisms", "≈ 8"),
    ("learned prior, 40–50 labeled mechanisms", "≈ 2–3"),
)
"""Median interactions to regret < 0.05 on doors reported by Moses et al. (ICRA 2020)."""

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


def deploy(model: RewardPredictor, residual: str = DEFAULTS.residual, kernel: Kernel | None = None):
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
        np.asarray(tried_actions, np.float32).reshape(1, -1, 3),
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
    *,
    steps: int = DEFAULTS.steps,
    cap: int = DEFAULTS.cap,
    n_candidates: int = DEFAULTS.candidates,
    threshold: float = DEFAULTS.threshold,
    beta: float = DEFAULTS.beta,
    seed: int = 0,
    batch_doors: int = DEFAULT_BATCH_DOORS,
    progress: bool = False,
) -> Episodes:
    """Interact with every door, ``steps`` times and then on until success or ``cap``."""
    n = len(doors.params)
    optimum = np.asarray(doors.optimal_reward, dtype=np.float64)
    loop = _Loop.start(n, steps, cap)
    pick_rng = np.random.default_rng([seed, 1])
    horizon = max(steps, cap)
    for t in tqdm(range(horizon), desc=strategy, unit="step", disable=not progress, leave=False):
        active = loop.active(t)
        if len(active) == 0:
            break
        candidates = _step_candidates(sample_candidates, seed, t, n, n_candidates)
        step_seed = seed * 1_000_003 + t
        choice = _choose_active(
            strategy,
            model,
            doors,
            active,
            loop.context,
            candidates,
            pick_rng,
            beta,
            step_seed,
            batch_doors,
        )
        executed = candidates[active, choice]
        reward = _execute(simulate, doors, active, executed)
        loop.record(t, active, executed, reward, regret_against(optimum[active], reward), threshold)
    return Episodes(strategy, loop.rewards, loop.regret, loop.interactions, loop.solved)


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

    @classmethod
    def start(cls, n: int, steps: int, cap: int) -> _Loop:
        """``n`` doors before their first try: empty contexts, nothing solved."""
        return cls(
            steps,
            cap,
            ctx_actions=np.zeros((n, 0, 3), np.float32),
            ctx_rewards=np.zeros((n, 0), np.float32),
            rewards=np.full((n, steps), np.nan),
            regret=np.full((n, steps), np.nan),
            interactions=np.full(n, cap),
            solved=np.zeros(n, dtype=bool),
        )

    @property
    def context(self) -> tuple[np.ndarray, np.ndarray]:
        return self.ctx_actions, self.ctx_rewards

    def active(self, t: int) -> np.ndarray:
        """The doors that try at step ``t``: every door in the reported steps, then the
        unsolved ones."""
        return np.flatnonzero(~self.solved) if t >= self.steps else np.arange(len(self.solved))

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
    return np.asarray(candidates, np.float32).reshape(n, n_candidates, 3)


def _execute(
    simulate: Simulator, doors: Doors, active: np.ndarray, executed: np.ndarray
) -> np.ndarray:
    """The rewards [m] of the ``executed`` actions (one per active door) in the simulator."""
    return np.array(
        [float(simulate(doors.params[i], executed[j : j + 1])[0]) for j, i in enumerate(active)]
    )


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


def summarise(episodes: Episodes, cap: int = DEFAULTS.cap) -> dict[str, Any]:
    """Per-step means with 95 % half-widths over doors, and the interactions' quartiles."""
    best = np.minimum.accumulate(episodes.regret, axis=1)
    cumulative = np.cumsum(episodes.rewards, axis=1)
    q25, median, q75 = np.percentile(episodes.interactions, [25, 50, 75])
    out: dict[str, Any] = {"step": list(range(1, episodes.regret.shape[1] + 1))}
    for name, values in (
        ("regret", episodes.regret),
        ("best_regret", best),
        ("cumulative_reward", cumulative),
    ):
        out[name] = values.mean(axis=0).tolist()
        out[f"{name}_ci"] = np.atleast_1d(ci95(values, axis=0)).tolist()
    out.update(
        interactions_median=float(median),
        interactions_q25=float(q25),
        interactions_q75=float(q75),
        solved_fraction=float(episodes.solved.mean()),
        cap=cap,
    )
    return out


def plot_strategies(result: dict[str, Any], path: str | Path) -> None:
    """All strategies together: regret, best regret, cumulative reward, and success curves."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    axes = axes.ravel()
    panels = (
        ("regret", "regret of the executed action"),
        ("best_regret", "best regret so far"),
        ("cumulative_reward", "cumulative reward [m]"),
    )
    cap = result["cap"]
    attempts = np.arange(1, cap + 1)
    for i, (name, s) in enumerate(result["strategies"].items()):
        color = f"C{i}"
        step = np.asarray(s["step"])
        for ax, (field, ylabel) in zip(axes, panels, strict=False):
            mean, ci = np.asarray(s[field]), np.asarray(s[f"{field}_ci"])
            ax.plot(step, mean, marker="o", ms=3, color=color, label=name)
            ax.fill_between(step, mean - ci, mean + ci, color=color, alpha=0.2)
            ax.set(xlabel="interaction", ylabel=ylabel)
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        # Share of doors that have succeeded by each attempt; at the cap, the solved share
        # (a door that never succeeds is also recorded as ``cap``).
        counts = np.asarray(s["interactions"])
        share = (counts[None, :] <= attempts[:, None]).mean(axis=1)
        share[-1] = s["solved_fraction"]
        axes[3].step(
            attempts,
            share,
            where="post",
            color=color,
            label=f"{name} (median {s['interactions_median']:g})",
        )
    for ax in axes[:2]:
        ax.axhline(result["threshold"], color="k", lw=0.8, ls=":")
    axes[3].axhline(0.5, color="k", lw=0.8, ls=":")
    axes[3].set(
        xscale="log",
        xlim=(1, cap),
        ylim=(0, 1),
        xlabel="interactions (log scale)",
        ylabel=f"share of doors with regret < {result['threshold']:g}",
    )
    axes[0].legend()
    axes[3].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(
        f"Adaptive deployment: {result['model']} at {100 * result['labeled']:g} % labeled, "
        f"seed {result['seed']}, {result['n_doors']} test doors,\n"
        f"{result['n_candidates']} fresh candidates per step, regret against the true optimum"
    )
    fig.tight_layout()
    save_figure(fig, path)


def adapt_table(result: dict[str, Any]) -> str:
    """Markdown table of the strategies next to the Moses et al. (2020) reference numbers."""
    last = len(next(iter(result["strategies"].values()))["step"])
    lines = [
        f"| strategy | median interactions to regret < {result['threshold']:g} [q25, q75] "
        f"| solved within {result['cap']} | regret step 1 | regret step {last} "
        f"| best regret by step {last} | cumulative reward [m] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, s in result["strategies"].items():
        lines.append(
            f"| {name}{' (default)' if name == DEFAULT_STRATEGY else ''} "
            f"| {s['interactions_median']:g} [{s['interactions_q25']:g}, "
            f"{s['interactions_q75']:g}] | {100 * s['solved_fraction']:.0f} % "
            f"| {s['regret'][0]:.3f} | {s['regret'][-1]:.3f} | {s['best_regret'][-1]:.3f} "
            f"| {s['cumulative_reward'][-1]:.3f} |"
        )
    for name, median in MOSES_REFERENCE:
        lines.append(f"| Moses et al. 2020: {name} | {median} | | | | | |")
    return "\n".join(lines)


def adapt_markdown(result: dict[str, Any], image: str) -> str:
    return "\n".join(
        [
            f"### {result['model']} at {100 * result['labeled']:g} % labeled, "
            f"seed {result['seed']}",
            "",
            adapt_table(result),
            "",
            breakdown_markdown(result),
            "",
            f"![adaptive deployment]({image})",
        ]
    )


def load_adapt_section(adapt_dir: Path, report_dir: Path) -> tuple[str, list[dict[str, Any]]]:
    """The report's adaptive-deployment section from ``adapt_dir/*/adapt.json``, and numbers."""
    import os

    paths = sorted(Path(adapt_dir).glob("*/adapt.json"))
    results = [json.loads(p.read_text()) for p in paths]
    if not results:
        return "", []
    parts = [
        "## Adaptive deployment (beyond the paper)",
        "",
        f"Interactions until an executed action has regret < {results[0]['threshold']:g} "
        f"against the door's true optimum (capped at {results[0]['cap']}), as Moses et al. "
        "(ICRA 2020) count them; their numbers are for their BusyBox doors and models.",
    ]
    for p, result in zip(paths, results, strict=True):
        image = os.path.relpath(p.parent / "adapt.png", report_dir)
        parts += ["", adapt_markdown(result, image)]
    numbers = [
        {k: result[k] for k in ("run", "model", "labeled", "seed", "threshold", "cap")}
        | {
            "strategies": {
                name: {k: v for k, v in s.items() if k not in ("interactions", "solved")}
                for name, s in result["strategies"].items()
            }
        }
        for result in results
    ]
    return "\n".join(parts), numbers


def load_test_doors(split: Any, images_per_door: int, max_doors: int | None = None) -> Doors:
    """The first ``max_doors`` test doors with ``doors.DoorParams`` for the simulator."""
    n = split["images"].shape[0] if max_doors is None else min(max_doors, split["images"].shape[0])
    texts = read_split(split, "params/json", slice(n))
    return Doors(
        images=read_split(split, "images", slice(n))[:, :images_per_door],
        params=[DoorParams.from_dict(json.loads(str(t))) for t in texts],
        optimal_reward=read_split(split, "optimal_reward", slice(n)).astype(np.float64),
    )


def adapt_run(
    model: RewardPredictor,
    doors: Doors,
    strategies: Sequence[str],
    simulate: Simulator,
    sample_candidates: Sampler,
    config: AdaptConfig = DEFAULTS,
    *,
    batch_doors: int = DEFAULT_BATCH_DOORS,
    progress: bool = False,
) -> dict[str, Any]:
    """Run every strategy on the doors, deployed as ``config.residual`` says
    (:func:`deploy`); returns the ``adapt.json`` dictionary."""
    start = time.perf_counter()
    deployed = deploy(model, config.residual, config.kernel)
    strategies_out = {}
    for strategy in strategies:
        episodes = run_episodes(
            deployed,
            doors,
            strategy,
            simulate,
            sample_candidates,
            steps=config.steps,
            cap=config.cap,
            n_candidates=config.candidates,
            threshold=config.threshold,
            beta=config.beta,
            seed=config.seed,
            batch_doors=batch_doors,
            progress=progress,
        )
        strategies_out[strategy] = summarise(episodes, config.cap) | {
            "interactions": episodes.interactions.tolist(),
            "solved": episodes.solved.tolist(),
        }
    return {
        "model": model.model_name,
        "labeled": float(model.labeled),
        "seed": int(model.seed),
        "images_per_door": int(doors.images.shape[1]),
        "n_doors": len(doors.params),
        "steps": config.steps,
        "cap": config.cap,
        "threshold": config.threshold,
        "n_candidates": config.candidates,
        "beta": config.beta,
        "residual": config.residual,
        "kernel": None if config.residual == "none" else dataclasses.asdict(config.kernel),
        "strategies": strategies_out,
        "doors": door_table(doors.params),
        "reference_moses_2020": dict(MOSES_REFERENCE),
        "seconds": time.perf_counter() - start,
    }


DOOR_FIELDS = ("handle_offset", "hinge_side", "width", "opening_limit")
"""The parameters of each test door that ``adapt.json`` keeps (``doors``), to tell which doors a
strategy fails: the hinge-to-handle distance the radius must match, the side, the size, the
limit the goal must reach."""


def door_table(params: Sequence[Any]) -> dict[str, list] | None:
    """The doors' :data:`DOOR_FIELDS` as columns, or None for doors that are not
    ``doors.DoorParams`` (the tests' closed-form doors)."""
    if not all(isinstance(p, DoorParams) for p in params):
        return None
    return {name: [getattr(p, name) for p in params] for name in DOOR_FIELDS}


def breakdown(result: dict[str, Any]) -> dict[str, Any] | None:
    """Solved share per strategy by handle-offset quintile and by hinge side, and the doors no
    strategy solved, from an ``adapt.json`` dictionary (None without ``doors``)."""
    table = result.get("doors")
    if not table:
        return None
    offsets = np.asarray(table["handle_offset"])
    edges = np.quantile(offsets, [0.2, 0.4, 0.6, 0.8])
    quintile = np.searchsorted(edges, offsets, side="right")
    bounds = np.concatenate([[offsets.min()], edges, [offsets.max()]])
    sides = np.asarray(table["hinge_side"])
    solved = {name: np.asarray(s["solved"]) for name, s in result["strategies"].items()}
    counts = {name: np.asarray(s["interactions"]) for name, s in result["strategies"].items()}
    never = ~np.any(list(solved.values()), axis=0)

    def over(x: np.ndarray, mask: np.ndarray, reduce=np.mean) -> float:
        """``reduce`` of the doors in ``mask`` (NaN for an empty group)."""
        return float(reduce(x[mask])) if mask.any() else float("nan")

    return {
        "quintile_bounds": bounds.tolist(),
        "by_quintile": {
            name: [over(x, quintile == q) for q in range(5)] for name, x in solved.items()
        },
        "median_by_quintile": {
            name: [over(x, quintile == q, np.median) for q in range(5)]
            for name, x in counts.items()
        },
        "by_side": {
            name: {side: over(x, sides == side) for side in ("left", "right")}
            for name, x in solved.items()
        },
        "unsolved": [
            {"door": int(i)} | {name: table[name][i] for name in DOOR_FIELDS}
            for i in np.flatnonzero(never)
        ],
    }


def breakdown_markdown(result: dict[str, Any]) -> str:
    """Markdown tables of :func:`breakdown` (empty without door parameters)."""
    info = breakdown(result)
    if info is None:
        return ""
    mm = np.asarray(info["quintile_bounds"]) * 1000
    heads = [f"{mm[q]:.0f}–{mm[q + 1]:.0f} mm" for q in range(5)]
    lines = [
        "Doors solved within the cap, by handle offset (hinge axis → handle; quintiles of the "
        "test doors) and by hinge side:",
        "",
        f"| strategy | {' | '.join(heads)} | left | right |",
        "|---|" + "---|" * 7,
    ]
    for name, shares in info["by_quintile"].items():
        side = info["by_side"][name]
        cells = [
            "–" if np.isnan(x) else f"{100 * x:.0f} %"
            for x in (*shares, side["left"], side["right"])
        ]
        lines.append(f"| {name} | {' | '.join(cells)} |")
    lines += [
        "",
        f"Median interactions to regret < {result['threshold']:g} by handle-offset quintile:",
        "",
        f"| strategy | {' | '.join(heads)} |",
        "|---|" + "---|" * 5,
    ]
    for name, medians in info["median_by_quintile"].items():
        lines.append(
            f"| {name} | {' | '.join('–' if np.isnan(m) else f'{m:g}' for m in medians)} |"
        )
    lines += ["", f"Doors no strategy solved: {len(info['unsolved'])}."]
    if info["unsolved"]:
        lines += [
            "",
            "| door | handle offset [mm] | hinge side | width [mm] | opening limit [deg] |",
            "|---|---|---|---|---|",
        ]
        lines += [
            f"| {d['door']} | {1000 * d['handle_offset']:.1f} | {d['hinge_side']} "
            f"| {1000 * d['width']:.1f} | {np.degrees(d['opening_limit']):.1f} |"
            for d in info["unsolved"]
        ]
    return "\n".join(lines)


def doors_preset(params: Sequence[DoorParams]) -> str:
    """The preset of the doors (as ``planning.rewards`` infers it), which must be shared."""
    presets = sorted({infer_preset(p) for p in params})
    if len(presets) != 1:
        raise EvaluationError(f"the test doors mix presets {presets}; pass --preset")
    return presets[0]


def adapt_run_dir(
    run_dir: str | Path,
    data_dir: str | Path,
    out: str | Path,
    strategies: Sequence[str] = STRATEGIES,
    config: AdaptConfig = DEFAULTS,
    *,
    preset: str | None = None,
    max_doors: int | None = None,
    images_per_door: int | None = None,
    progress: bool = False,
) -> dict[str, Any]:
    """Load a run, adapt on the dataset's test doors in the simulator, write JSON, PNG, MD."""
    import learning

    run = Path(run_dir)
    if not (run / "summary.json").exists():
        raise EvaluationError(f"{run} is not a complete run (no summary.json); train it first")
    split = open_test_split(data_dir)
    model = learning.load(run)
    stored = split["images"].shape[1]
    m = images_per_door or configured_images_per_door(model, stored)
    if not 1 <= m <= stored:
        raise EvaluationError(f"images per door must lie in [1, {stored}], got {m}")
    doors = load_test_doors(split, m, max_doors)
    space = planning.ActionSpace(preset or doors_preset(doors.params))
    result = adapt_run(
        model, doors, strategies, planning.rewards, space.sample, config, progress=progress
    )
    # The store as given (a path relative to where the command ran), no machine's absolute path.
    result = {"run": str(run), "data": str(data_dir), **result}
    out = Path(out)
    write_json(out / "adapt.json", result)
    plot_strategies(result, out / "adapt.png")
    (out / "adapt.md").write_text(adapt_markdown(result, "adapt.png") + "\n")
    return result


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog="python -m learning.adapt",
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
        description="Adaptive deployment on the test doors: choose, execute in the simulator, "
        "add to the context; per-step regret, cumulative reward and the median interactions "
        f"to regret < {DEFAULTS.threshold} (capped at {DEFAULTS.cap}) of each strategy, "
        "plotted together.",
    )
    parser.add_argument("--run", required=True, help="run directory written by learning.train")
    parser.add_argument("--data", default="data/doors", help="dataset store (default: %(default)s)")
    parser.add_argument(
        "--strategy",
        nargs="+",
        choices=STRATEGIES,
        default=list(STRATEGIES),
        help="one or more strategies (default: all)",
    )
    add_flags(parser, DEFAULTS, choices={"residual": RESIDUALS})
    add_flags(parser, DEFAULTS.kernel, prefix="gp")
    parser.add_argument("--max-doors", type=int, help="use only the first N test doors")
    parser.add_argument("--images-per-door", type=int, help="default: the run's")
    parser.add_argument("--preset", help="action-space preset (default: the doors')")
    parser.add_argument("--out", help="output directory (default: RUN/adapt)")
    return parser


def config_from_args(parser: argparse.ArgumentParser, args: argparse.Namespace) -> AdaptConfig:
    """The :class:`AdaptConfig` of the flags given (the defaults for the others); a bad value
    is the parser's one-line error."""
    try:
        kernel = Kernel(**given_values(args, Kernel, prefix="gp"))
        return AdaptConfig(**given_values(args, AdaptConfig), kernel=kernel)
    except LearningError as exc:  # ConfigError, and the kernel's InputError
        parser.error(str(exc))


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    config = config_from_args(parser, args)
    for flag in ("max_doors", "images_per_door"):
        value = getattr(args, flag)
        if value is not None and value < 1:
            parser.error(f"--{flag.replace('_', '-')} must be positive, got {value}")
    out = Path(args.out) if args.out else Path(args.run) / "adapt"
    try:
        result = adapt_run_dir(
            args.run,
            args.data,
            out,
            args.strategy,
            config,
            preset=args.preset,
            max_doors=args.max_doors,
            images_per_door=args.images_per_door,
            progress=True,
        )
    # DoorError: a damaged store, an unknown --preset (doors.errors.UnknownPreset)
    except (LearningError, DoorError, planning.PlanningError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(adapt_table(result))
    print(f"-> {out / 'adapt.json'}, {out / 'adapt.png'}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
