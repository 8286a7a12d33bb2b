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
import time
from pathlib import Path
from typing import Any

import numpy as np

from doors.atomic import save_figure, write_json
from doors.cli import ArgumentParser, needs_extra, reports_errors, run_cli
from doors.config_flags import add_flags, check_positive, flag_message, from_flags, given_values
from doors.errors import DatasetError
from doors.mechanism import MECHANISMS
from learning.errors import ConfigError, EvaluationError, LearningError
from learning.metrics import ci95, regret, rmse
from learning.registry import info, models

with needs_extra(__name__, "learning"):  # without it, python -m learning.evaluate says so
    import zarr
    from tqdm import tqdm

    from doors.data.integrity import read_split
    from doors.data.store import GenerateConfig, array_shape, open_store, param_array, read_config
    from learning.adapt.config import RENDERERS
    from learning.driver import checked_images_per_door, open_run
    from learning.held_out import DoorBatch, iter_batches, n_test_doors
    from learning.interface import RewardPredictor

PROG = "python -m learning.evaluate"
DEFAULT_MAX_CONTEXT = 10
"""The paper caps the number of context actions at 10."""
DEFAULT_BATCH_DOORS = 50
"""Test doors per ``predict`` call: bounds memory (images are the bulk) without many calls."""


@dataclasses.dataclass(frozen=True)
class EvaluateConfig:
    """How a run is scored: the flags of ``python -m learning.evaluate`` (``--field-name``)
    and what ``learning.experiments`` passes on."""

    images_per_door: int | None = None
    """Images shown per door; None: the run's."""
    max_context: int = DEFAULT_MAX_CONTEXT
    """Largest number of context actions x (capped at the actions the store holds per door)."""
    max_doors: int | None = None
    """Evaluate only the first N test doors; None: all."""
    batch_size: int = DEFAULT_BATCH_DOORS
    """Test doors per predict call."""
    renderer: str = "pyrender"
    """The images the model is shown: ``pyrender``, the store's own; ``mujoco``, the same views
    rendered afresh by MuJoCo's offscreen renderer (doors.data.mujoco_render, the [physics]
    extra): another renderer's images, as ``learning.adapt --renderer``."""

    def __post_init__(self) -> None:
        if self.renderer not in RENDERERS:
            raise ConfigError(
                f"renderer must be one of {', '.join(RENDERERS)}, got {self.renderer!r}"
            )
        check_positive(self, "images_per_door", "max_doors", "batch_size", error=ConfigError)
        if self.max_context < 0:
            raise ConfigError(f"max_context must be at least 0, got {self.max_context}")


DEFAULTS = EvaluateConfig()


@dataclasses.dataclass(frozen=True)
class EvaluateOptions:
    """The flags of ``python -m learning.evaluate`` besides ``--run`` and the scoring's own
    (:class:`EvaluateConfig`): the store and where the results go."""

    data: str = "data/doors"
    """dataset store"""
    out: str | None = None
    """metrics file"""
    plot: str | None = None
    """curves figure"""
    no_plot: bool = False
    """do not draw the figure"""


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
    """Means over doors and their 95 % half-widths, as JSON-ready lists indexed by ``x``; and
    each door's regret and RMSE (``regret_doors``, ``rmse_doors``: one list per door, indexed
    by ``x``, to 6 decimals), which comparisons paired by test door read."""
    out: dict[str, Any] = {}
    for name in ("regret", "regret_optimum", "rmse"):
        values = getattr(scores, name)
        out[name] = values.mean(axis=0).tolist()
        out[f"{name}_ci"] = np.atleast_1d(ci95(values, axis=0)).tolist()
    for name in ("regret", "rmse"):
        out[f"{name}_doors"] = np.round(getattr(scores, name), 6).tolist()
    return out


def score_doors(
    model: RewardPredictor,
    split: zarr.Group,
    n_doors: int,
    images_per_door: int,
    max_context: int,
    batch_doors: int,
    progress: bool = False,
    images: np.ndarray | None = None,
) -> DoorScores:
    """:func:`score_batch` over the first ``n_doors`` test doors, ``batch_doors`` at a time
    (shown ``images`` instead of the stored ones, if given)."""
    param_names = tuple(getattr(model, "param_names", ()))
    batches = iter_batches(split, n_doors, images_per_door, batch_doors, param_names, images)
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
    config: EvaluateConfig = DEFAULTS,
    *,
    progress: bool = False,
    rendered_by: GenerateConfig | None = None,
) -> dict[str, Any]:
    """Score ``model`` on the test split; returns the ``metrics.json`` dictionary.

    ``config.images_per_door`` defaults to the run's training value; ``config.max_context``
    is capped at the number of stored actions per door. Under ``config.renderer = "mujoco"``
    the images are MuJoCo's renders of the views of the store generated by ``rendered_by``.
    """
    n_doors = n_test_doors(split, config.max_doors)
    if n_doors < 1:
        raise EvaluationError("the test split has no doors")
    m = checked_images_per_door(model, split, config.images_per_door)
    max_context = min(config.max_context, array_shape(split, "actions")[1])
    batch_doors = config.batch_size
    images = None
    if config.renderer == "mujoco":
        if rendered_by is None:
            raise EvaluationError("MuJoCo's renders need the store's generator configuration")
        from doors.data.mujoco_render import render_stored_views  # [physics], named if missing

        images = render_stored_views(rendered_by, "test", n_doors, m, progress)
    start = time.perf_counter()
    scores = score_doors(model, split, n_doors, m, max_context, batch_doors, progress, images)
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
        "n_candidates": int(array_shape(split, "candidates")[1]),
        "renderer": config.renderer,
        "x": list(range(max_context + 1)),
        **summarise(scores),
        "reward_std": float(pooled.std()),
        "random_regret": float(regret(np.zeros_like(candidates), candidates).mean()),
        **(
            param_errors(model, split, n_doors, m, batch_doors, images)
            if estimates_params(model.model_name)
            else {}
        ),
        **by_kind(split, scores, n_doors),
        "eval_seconds": seconds,
        "tie_rule": "mean reward of the candidates tied at the highest predicted mean",
    }


def by_kind(split: zarr.Group, scores: DoorScores, n_doors: int) -> dict[str, Any]:
    """On a store of several kinds (its ``kind`` array): each test item's kind (``kinds``) and
    the summary of each kind's items alone (``by_kind``); nothing on a store of doors alone."""
    if "kind" not in split:
        return {}
    codes = read_split(split, "kind", slice(n_doors)).astype(np.int64)
    kinds = [MECHANISMS[code] for code in codes]
    parts = {}
    for code in np.unique(codes):
        rows = codes == code
        fields = [f.name for f in dataclasses.fields(DoorScores)]
        mine = DoorScores(*(getattr(scores, name)[rows] for name in fields))
        summary = summarise(mine)
        parts[MECHANISMS[code]] = {"n_test_doors": int(rows.sum())} | {
            k: v for k, v in summary.items() if not k.endswith("_doors")
        }
    return {"kinds": kinds, "by_kind": parts}


def estimates_params(name: str) -> bool:
    """Whether the model called ``name`` estimates door parameters (``ModelInfo``); a predictor
    of no registered model (a user's own, a test double) estimates none."""
    return name in models() and info(name).estimates_params


def param_errors(
    model: Any,
    split: zarr.Group,
    n_doors: int,
    images_per_door: int,
    batch_doors: int,
    images: np.ndarray | None = None,
) -> dict[str, Any]:
    """The probe's parameter estimates on the test doors: RMSE of each parameter in units of
    its spread over the training doors (0: exact, 1: no better than guessing the mean), as
    ``param_error``; parameters that do not vary are left out."""
    names = tuple(model.param_names)
    estimates: dict[str, list[np.ndarray]] = {name: [] for name in names}
    for batch in iter_batches(split, n_doors, images_per_door, batch_doors, names, images):
        for name, values in model.estimate_params(batch.images).items():
            estimates[name].append(values - batch.params[name])
    spread = model.param_spread()
    errors = {
        name: float(np.sqrt(np.mean(np.concatenate(estimates[name]) ** 2)) / spread[name])
        for name in names
        if spread[name] > 0 and np.ptp(read_split(split, param_array(name), slice(n_doors))) > 0
    }
    return {"param_error": errors}


def evaluate_run(
    run_dir: str | os.PathLike,
    data_dir: str | os.PathLike,
    config: EvaluateConfig = DEFAULTS,
    *,
    progress: bool = False,
) -> dict[str, Any]:
    r"""The run in ``run_dir`` (``learning.driver.open_run``) :func:`evaluate`\ d on the test
    split of ``data_dir``; the result also names the run and the dataset."""
    opened = open_run(run_dir, data_dir, config.images_per_door)
    metrics = evaluate(
        opened.model,
        opened.split,
        dataclasses.replace(config, images_per_door=opened.images_per_door),
        progress=progress,
        rendered_by=read_config(open_store(data_dir)) if config.renderer == "mujoco" else None,
    )
    return {"run": str(opened.run), "data": opened.data, **metrics}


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


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog=PROG,
        formatter_class=argparse.HelpFormatter,  # the help strings name their defaults
        description="Regret and reward RMSE of a trained run on the test doors, against the "
        "number of context actions x = 0..10 (means, 95 % confidence half-widths).",
    )
    parser.add_argument("--run", required=True, help="run directory written by learning.train")
    add_flags(
        parser,
        EvaluateOptions(),
        described={"out": "RUN/metrics.json", "plot": "RUN/curves.png"},
        switches=["no_plot"],
    )
    add_flags(
        parser,
        DEFAULTS,
        described={"images_per_door": "the run's", "max_doors": "all"},
        choices={"renderer": RENDERERS},
    )
    return parser


def config_from_args(parser: ArgumentParser, args: argparse.Namespace) -> EvaluateConfig:
    """The :class:`EvaluateConfig` of the flags given; a bad value is the parser's one-line
    error."""
    try:
        return EvaluateConfig(**given_values(args, EvaluateConfig))
    except ConfigError as exc:
        parser.error(flag_message(exc))


@reports_errors(PROG, LearningError, DatasetError)  # also learning.load's, a damaged store
def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    config = config_from_args(parser, args)
    options = from_flags(parser, args, EvaluateOptions)
    run = Path(args.run)
    metrics = evaluate_run(run, options.data, config, progress=True)
    out = Path(options.out) if options.out else run / "metrics.json"
    write_json(out, metrics)
    if not options.no_plot:
        plot_curves(metrics, options.plot or run / "curves.png")
    print(
        f"{metrics['model']} {metrics['labeled']:g} seed {metrics['seed']}: regret x=0 "
        f"{metrics['regret'][0]:.3f}, x={metrics['x'][-1]} {metrics['regret'][-1]:.3f}; "
        f"rmse x=0 {metrics['rmse'][0]:.4f} m -> {out}"
    )
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
