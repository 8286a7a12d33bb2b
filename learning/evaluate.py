"""Score a trained run on the test doors: regret and RMSE against the number of context actions.

``python -m learning.evaluate --run RUN --data DIR`` writes ``RUN/metrics.json`` and a plot.

For each test door and each ``x = 0 .. max_context`` the model sees the door's images and the
first ``x`` of its stored labeled actions (in stored order) with their rewards, and predicts the
rewards of the door's remaining stored actions and of its ``C`` stored candidate actions
(``test/candidates``, the same for every model). Three numbers per door and ``x``:

* ``regret`` (the paper's): ``(r* - r(a_hat)) / r*`` with ``a_hat`` the candidate of highest
  predicted mean and ``r*`` the best candidate's reward. Ties in the predicted mean are broken
  uniformly at random *in expectation*: ``r(a_hat)`` is the mean reward of the tied candidates,
  so a constant predictor scores exactly the mean regret of a uniformly random candidate.
  A door whose candidates all have reward ``r* <= 0`` scores 0 (every choice is optimal).
* ``regret_optimum``: the same with ``r*`` replaced by the reward of the door's true optimal action
  (``test/optimal_reward``). It can be negative where a candidate beats the nominal optimum.
* ``rmse`` [m]: the root mean squared error of the predicted mean over the door's actions that are
  not in its context: its stored actions ``x ..`` and all its candidates.

``metrics.json`` holds the means over test doors as lists indexed by ``x`` and their 95 %
confidence half-widths ``1.96 * std / sqrt(n_doors)`` (sample std, ``ddof=1``). The formulas are
:mod:`learning.metrics`'.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from doors.atomic import save_figure, write_json
from doors.cli import ArgumentParser, needs_extra, run_cli
from doors.errors import DatasetError
from learning.errors import EvaluationError, LearningError
from learning.metrics import ci95, regret, rmse
from learning.registry import info, models

with needs_extra(__name__, "learning"):  # without it, python -m learning.evaluate says so
    import zarr
    from tqdm import tqdm

    from doors.data.integrity import read_split
    from doors.data.store import open_test_split

DEFAULT_MAX_CONTEXT = 10
"""The paper caps the number of context actions at 10."""
DEFAULT_BATCH_DOORS = 50
"""Test doors per ``predict`` call: bounds memory (images are the bulk) without many calls."""


class RewardPredictor(Protocol):
    """What evaluation needs of a trained model (``learning.load(run_dir)`` returns one)."""

    model_name: str
    labeled: float
    seed: int
    config: Any

    def predict(
        self,
        images: np.ndarray,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        params: Any = None,
    ) -> tuple[np.ndarray, np.ndarray]: ...

    def sample(
        self,
        images: np.ndarray,
        ctx_actions: np.ndarray,
        ctx_rewards: np.ndarray,
        query_actions: np.ndarray,
        n_samples: int,
        seed: int = 0,
        params: Any = None,
    ) -> np.ndarray: ...


# --------------------------------------------------------------------------- data access


def configured_images_per_door(model: RewardPredictor, stored: int) -> int:
    """The number of images per door the run was trained with (its config), else ``stored``."""
    config = model.config
    if dataclasses.is_dataclass(config):
        config = dataclasses.asdict(config)
    value = config.get("images_per_door") if isinstance(config, dict) else None
    return stored if value is None else int(value)


@dataclasses.dataclass(frozen=True)
class DoorBatch:
    """Consecutive test doors as the store holds them (shapes in the conventions' schema)."""

    images: np.ndarray  # (B, m, H, W, 3) uint8, the first m stored images
    actions: np.ndarray  # (B, n, 3) raw actions
    rewards: np.ndarray  # (B, n) [m]
    candidates: np.ndarray  # (B, C, 3)
    candidate_rewards: np.ndarray  # (B, C) [m]
    optimal_reward: np.ndarray  # (B,) [m]
    params: dict[str, np.ndarray]  # params/<name> columns (B,) the model reads, or none


def iter_batches(
    split: zarr.Group,
    n_doors: int,
    images_per_door: int,
    batch_doors: int,
    param_names: tuple[str, ...] = (),
) -> Iterator[DoorBatch]:
    """Yield the first ``n_doors`` test doors in batches of at most ``batch_doors``, with the
    ``params/<name>`` columns of ``param_names`` (what a reference model reads)."""
    for start in range(0, n_doors, batch_doors):
        sl = slice(start, min(start + batch_doors, n_doors))
        yield DoorBatch(
            params={name: read_split(split, f"params/{name}", sl) for name in param_names},
            images=read_split(split, "images", sl)[:, :images_per_door],
            actions=read_split(split, "actions", sl).astype(np.float32),
            rewards=read_split(split, "rewards", sl).astype(np.float32),
            candidates=read_split(split, "candidates", sl).astype(np.float32),
            candidate_rewards=read_split(split, "candidate_rewards", sl).astype(np.float32),
            optimal_reward=read_split(split, "optimal_reward", sl).astype(np.float32),
        )


# --------------------------------------------------------------------------- scoring


@dataclasses.dataclass(frozen=True)
class DoorScores:
    """Per-door metrics, each (N, max_context + 1), indexed by the number of context actions."""

    regret: np.ndarray
    regret_optimum: np.ndarray
    rmse: np.ndarray


def score_batch(model: RewardPredictor, batch: DoorBatch, max_context: int) -> DoorScores:
    """Metrics of one batch of doors for ``x = 0 .. max_context`` context actions.

    One ``predict`` call per ``x`` scores the stored actions and the candidates together; the
    first ``x`` stored actions are the context and are left out of the RMSE.
    """
    n = batch.actions.shape[1]
    queries = np.concatenate([batch.actions, batch.candidates], axis=1)
    truth = np.concatenate([batch.rewards, batch.candidate_rewards], axis=1)
    held_out = np.ones(truth.shape, dtype=bool)
    columns: dict[str, list[np.ndarray]] = {"regret": [], "regret_optimum": [], "rmse": []}
    for x in range(max_context + 1):
        mean, _ = model.predict(
            batch.images, batch.actions[:, :x], batch.rewards[:, :x], queries, params=batch.params
        )
        mean = np.asarray(mean)
        if mean.shape != truth.shape:
            raise EvaluationError(f"predict returned shape {mean.shape}, expected {truth.shape}")
        on_candidates = mean[:, n:]
        held_out[:, :x] = False
        columns["regret"].append(regret(on_candidates, batch.candidate_rewards))
        columns["regret_optimum"].append(
            regret(on_candidates, batch.candidate_rewards, batch.optimal_reward)
        )
        columns["rmse"].append(rmse(mean, truth, held_out))
    return DoorScores(**{k: np.stack(v, axis=1) for k, v in columns.items()})


def summarise(scores: DoorScores) -> dict[str, Any]:
    """Means over doors and their 95 % half-widths, as JSON-ready lists indexed by ``x``."""
    out: dict[str, Any] = {}
    for name in ("regret", "regret_optimum", "rmse"):
        values = getattr(scores, name)
        out[name] = values.mean(axis=0).tolist()
        out[f"{name}_ci"] = np.atleast_1d(ci95(values, axis=0)).tolist()
    return out


def score_doors(
    model: RewardPredictor,
    split: zarr.Group,
    n_doors: int,
    images_per_door: int,
    max_context: int,
    batch_doors: int,
    progress: bool = False,
) -> DoorScores:
    """:func:`score_batch` over the first ``n_doors`` test doors, ``batch_doors`` at a time."""
    param_names = tuple(getattr(model, "param_names", ()))
    batches = iter_batches(split, n_doors, images_per_door, batch_doors, param_names)
    parts = [
        score_batch(model, batch, max_context)
        for batch in tqdm(
            batches,
            total=-(-n_doors // batch_doors),
            desc="evaluate",
            unit="batch",
            disable=not progress,
            leave=False,
        )
    ]
    fields = [f.name for f in dataclasses.fields(DoorScores)]
    return DoorScores(*(np.concatenate([getattr(p, name) for p in parts]) for name in fields))


def evaluate(
    model: RewardPredictor,
    split: zarr.Group,
    *,
    images_per_door: int | None = None,
    max_context: int = DEFAULT_MAX_CONTEXT,
    max_doors: int | None = None,
    batch_doors: int = DEFAULT_BATCH_DOORS,
    progress: bool = False,
) -> dict[str, Any]:
    """Score ``model`` on the test split; returns the ``metrics.json`` dictionary.

    ``images_per_door`` defaults to the run's training value; ``max_context`` is capped at the
    number of stored actions per door.
    """
    n_total, stored_images = split["images"].shape[:2]
    n_doors = n_total if max_doors is None else min(max_doors, n_total)
    if n_doors < 1:
        raise EvaluationError("the test split has no doors")
    m = images_per_door
    if m is None:
        m = configured_images_per_door(model, stored_images)
    if not 1 <= m <= stored_images:
        raise EvaluationError(f"images per door must lie in [1, {stored_images}], got {m}")
    max_context = min(max_context, split["actions"].shape[1])
    start = time.perf_counter()
    scores = score_doors(model, split, n_doors, m, max_context, batch_doors, progress)
    seconds = time.perf_counter() - start
    candidates = read_split(split, "candidate_rewards", slice(n_doors))
    rewards = read_split(split, "rewards", slice(n_doors))
    pooled = np.concatenate([rewards.ravel(), candidates.ravel()])
    return {
        "model": model.model_name,
        "labeled": float(model.labeled),
        "seed": int(model.seed),
        "images_per_door": int(m),
        "n_test_doors": int(n_doors),
        "n_candidates": int(split["candidates"].shape[1]),
        "x": list(range(max_context + 1)),
        **summarise(scores),
        "reward_std": float(pooled.std()),
        "random_regret": float(regret(np.zeros_like(candidates), candidates).mean()),
        **(
            param_errors(model, split, n_doors, m, batch_doors)
            if estimates_params(model.model_name)
            else {}
        ),
        "eval_seconds": seconds,
        "tie_rule": "mean reward of the candidates tied at the highest predicted mean",
    }


def estimates_params(name: str) -> bool:
    """Whether the model called ``name`` estimates door parameters (``ModelInfo``); a predictor
    of no registered model (a user's own, a test double) estimates none."""
    return name in models() and info(name).estimates_params


def param_errors(
    model: Any, split: zarr.Group, n_doors: int, images_per_door: int, batch_doors: int
) -> dict[str, Any]:
    """The probe's parameter estimates on the test doors: RMSE of each parameter in units of
    its spread over the training doors (0: exact, 1: no better than guessing the mean), as
    ``param_error``; parameters that do not vary are left out."""
    names = tuple(model.param_names)
    estimates: dict[str, list[np.ndarray]] = {name: [] for name in names}
    for batch in iter_batches(split, n_doors, images_per_door, batch_doors, names):
        for name, values in model.estimate_params(batch.images).items():
            estimates[name].append(values - batch.params[name])
    spread = model.param_spread()
    errors = {
        name: float(np.sqrt(np.mean(np.concatenate(estimates[name]) ** 2)) / spread[name])
        for name in names
        if spread[name] > 0 and np.ptp(read_split(split, f"params/{name}", slice(n_doors))) > 0
    }
    return {"param_error": errors}


def evaluate_run(
    run_dir: str | os.PathLike, data_dir: str | os.PathLike, **options: Any
) -> dict[str, Any]:
    """Load the run in ``run_dir`` (``learning.load``) and :func:`evaluate` it on ``data_dir``.

    ``options`` are :func:`evaluate`'s keywords. The result also names the run and the dataset.
    """
    import learning

    run = Path(run_dir)
    if not (run / "summary.json").exists():
        raise EvaluationError(f"{run} is not a complete run (no summary.json); train it first")
    split = open_test_split(data_dir)
    metrics = evaluate(learning.load(run), split, **options)
    return {"run": str(run), "data": str(data_dir), **metrics}


def plot_curves(metrics: dict[str, Any], path: str | os.PathLike) -> None:
    """Regret (both references) and RMSE against ``x`` with 95 % bands over test doors."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.asarray(metrics["x"])
    fig, (ax_r, ax_e) = plt.subplots(1, 2, figsize=(9, 3.5))
    for name, label in (("regret", "vs best candidate"), ("regret_optimum", "vs true optimum")):
        mean, ci = np.asarray(metrics[name]), np.asarray(metrics[f"{name}_ci"])
        ax_r.plot(x, mean, marker="o", ms=3, label=label)
        ax_r.fill_between(x, mean - ci, mean + ci, alpha=0.25)
    ax_r.set(xlabel="context actions x", ylabel="regret", title="Regret")
    ax_r.legend()
    mean, ci = np.asarray(metrics["rmse"]), np.asarray(metrics["rmse_ci"])
    ax_e.plot(x, mean, marker="o", ms=3, color="C2")
    ax_e.fill_between(x, mean - ci, mean + ci, alpha=0.25, color="C2")
    ax_e.axhline(metrics["reward_std"], color="k", lw=1, ls="--", label="std of test rewards")
    ax_e.set(xlabel="context actions x", ylabel="RMSE [m]", title="Reward RMSE")
    ax_e.legend()
    fig.suptitle(
        f"{metrics['model']}, {100 * metrics['labeled']:g} % labeled, seed {metrics['seed']}, "
        f"{metrics['images_per_door']} images/door, {metrics['n_test_doors']} test doors"
    )
    fig.tight_layout()
    save_figure(fig, path)


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog="python -m learning.evaluate",
        description="Regret and reward RMSE of a trained run on the test doors, against the "
        "number of context actions x = 0..10 (means, 95 %% confidence half-widths).",
    )
    parser.add_argument("--run", required=True, help="run directory written by learning.train")
    parser.add_argument("--data", default="data/doors", help="dataset store (default: %(default)s)")
    parser.add_argument("--out", help="metrics file (default: RUN/metrics.json)")
    parser.add_argument("--plot", help="curves figure (default: RUN/curves.png)")
    parser.add_argument("--no-plot", action="store_true", help="do not draw the figure")
    parser.add_argument(
        "--images-per-door", type=int, help="images shown per door (default: the run's)"
    )
    parser.add_argument(
        "--max-context",
        type=int,
        default=DEFAULT_MAX_CONTEXT,
        help="largest number of context actions x (default: %(default)s)",
    )
    parser.add_argument("--max-doors", type=int, help="evaluate only the first N test doors")
    parser.add_argument(
        "--batch-size",
        type=int,
        default=DEFAULT_BATCH_DOORS,
        help="test doors per predict call (default: %(default)s)",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    for flag in ("max_context", "max_doors", "batch_size", "images_per_door"):
        value = getattr(args, flag)
        if value is not None and value < (0 if flag == "max_context" else 1):
            parser.error(f"--{flag.replace('_', '-')} must be positive, got {value}")
    run = Path(args.run)
    try:
        metrics = evaluate_run(
            run,
            args.data,
            images_per_door=args.images_per_door,
            max_context=args.max_context,
            max_doors=args.max_doors,
            batch_doors=args.batch_size,
            progress=True,
        )
    except (LearningError, DatasetError) as exc:  # also learning.load's, a damaged store
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else run / "metrics.json"
    write_json(out, metrics)
    if not args.no_plot:
        plot_curves(metrics, args.plot or run / "curves.png")
    print(
        f"{metrics['model']} {metrics['labeled']:g} seed {metrics['seed']}: regret x=0 "
        f"{metrics['regret'][0]:.3f}, x={metrics['x'][-1]} {metrics['regret'][-1]:.3f}; "
        f"rmse x=0 {metrics['rmse'][0]:.4f} m -> {out}"
    )
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
