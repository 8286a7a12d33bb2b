"""Test doubles for the learning tests: a tiny fake dataset store and stub reward models.

The fake doors have a closed-form reward, ``reward(params, actions)``, so a stub model that knows
it is a perfect predictor. Each door's images are filled with its index, which is how the stub
tells the doors of a batch apart without seeing their parameters.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
from _tiny_store import write_splits

from doors.data.store import GenerateConfig
from learning.config import ModelConfig, TrainConfig
from learning.registry import info

TINY = ModelConfig(
    image_size=16, channels=(8, 16), hidden=32, c_dim=8, z_dim=4, ca_dim=8, predict_samples=4
)
"""A model small enough to train in seconds on the tiny stores of the tests."""


def tiny_config(store, out, **changes) -> TrainConfig:
    """A quick run's configuration on ``store`` into ``out``: TINY, half the doors labeled,
    2 epochs (and 2 finetuning epochs), batches of 8; ``changes`` override any field."""
    base = TrainConfig(
        data=str(store),
        out=str(out),
        labeled=0.5,
        epochs=2,
        batch_size=8,
        finetune_epochs=2,
        model_config=TINY,
    )
    return dataclasses.replace(base, **changes)


def reward(params: dict, actions: np.ndarray) -> np.ndarray:
    """Closed-form reward [m] of ``actions`` (N, 3) on a fake door: peaked at its best action."""
    actions = np.asarray(actions, dtype=np.float64)
    psi_term = 0.5 * (1.0 + np.cos(actions[:, 0] - params["psi"]))
    radius_term = np.exp(-(((actions[:, 1] - params["radius"]) / 0.05) ** 2))
    return params["scale"] * psi_term * radius_term


def sample_actions(rng: np.random.Generator, n: int) -> np.ndarray:
    """Uniform fake actions (psi, radius, goal), shape (n, 3)."""
    return np.stack(
        [rng.uniform(0, 2 * np.pi, n), rng.uniform(0.02, 0.3, n), rng.uniform(0.5, 1.5, n)], -1
    )


def door_params(n_doors: int, seed: int = 0) -> list[dict]:
    rng = np.random.default_rng(seed)
    return [
        {
            "psi": float(rng.choice([0.0, np.pi])),
            "radius": float(rng.uniform(0.05, 0.25)),
            "scale": float(rng.uniform(0.1, 0.3)),
        }
        for _ in range(n_doors)
    ]


def write_store(
    path: Path,
    n_doors: int = 7,
    m: int = 3,
    n: int = 5,
    n_candidates: int = 12,
    seed: int = 0,
    real_doors: bool = False,
) -> list:
    """Write a store whose ``test`` split holds the fake doors (8x8 images), through the
    generator's writer; returns the params.

    ``real_doors``: BusyBox ``doors.DoorParams`` labeled by ``planning.rewards`` (actions from
    ``planning.ActionSpace``), instead of the closed-form fake doors.
    """
    rng = np.random.default_rng(seed)
    if real_doors:
        import doors
        import planning

        params = [doors.DoorParams.sample(rng, preset="busybox") for _ in range(n_doors)]
        space = planning.ActionSpace("busybox")
        draw, label, texts = space.sample, planning.rewards, [p.to_dict() for p in params]
        optimum = [planning.rewards(p, planning.optimal_action(p)[None])[0] for p in params]
    else:
        params = door_params(n_doors, seed)
        draw, label, texts = sample_actions, reward, params
        optimum = [p["scale"] for p in params]
    actions = np.stack([draw(rng, n) for _ in range(n_doors)]).astype(np.float32)
    candidates = np.stack([draw(rng, n_candidates) for _ in range(n_doors)]).astype(np.float32)
    images = np.broadcast_to(
        np.arange(n_doors, dtype=np.uint8)[:, None, None, None, None], (n_doors, m, 8, 8, 3)
    )
    test = {
        "images": np.ascontiguousarray(images),
        "actions": actions,
        "rewards": np.stack([label(p, a) for p, a in zip(params, actions, strict=True)]),
        "candidates": candidates,
        "candidate_rewards": np.stack(
            [label(p, c) for p, c in zip(params, candidates, strict=True)]
        ),
        "optimal_reward": np.array(optimum, np.float32),
        "params/json": np.array([json.dumps(t) for t in texts], dtype=object),
    }
    config = GenerateConfig(
        n=1, n_test=n_doors, images=m, actions=n, candidates=n_candidates, resolution=8
    )
    write_splits(path, config, {"test": test})  # the training split stays empty
    return params


class StubModel:
    """A reward model with the ``learning.load`` interface whose prediction is a fixed rule.

    ``kind="perfect"`` returns the true reward (std 0.01), ``"constant"`` returns 0.1 everywhere
    (std 1), ``"context"`` is perfect once it has seen at least one context action and constant
    before. Records the context sizes it was called with in ``calls``.
    """

    def __init__(self, params: list[dict], kind: str = "perfect", images_per_door=None):
        self.params = params
        self.kind = kind
        self.model_name = "stub"
        self.labeled = 0.5
        self.seed = 3
        self.config = {"images_per_door": images_per_door}
        self.calls: list[int] = []

    def predict(self, images, ctx_actions, ctx_rewards, query_actions, params=None):
        assert images.dtype == np.uint8 and images.ndim == 5
        assert ctx_actions.shape[:2] == ctx_rewards.shape and ctx_actions.shape[-1] == 3
        k = ctx_actions.shape[1]
        self.calls.append(k)
        if self.kind == "perfect" or (self.kind == "context" and k > 0):
            ids = images[:, 0, 0, 0, 0].astype(int)
            pairs = zip(ids, query_actions, strict=True)
            truth = np.stack([reward(self.params[i], q) for i, q in pairs])
            return truth, np.full_like(truth, 0.01)
        shape = query_actions.shape[:2]
        return np.full(shape, 0.1), np.ones(shape)

    def sample(
        self, images, ctx_actions, ctx_rewards, query_actions, n_samples, seed=0, params=None
    ):
        mean, std = self.predict(images, ctx_actions, ctx_rewards, query_actions)
        rng = np.random.default_rng(seed)
        return mean + std * rng.standard_normal((n_samples, *mean.shape))


def fake_metrics(model: str, labeled: float, seed: int, images_per_door: int, n_x: int = 11):
    """A ``metrics.json`` with the paper's shapes: SSNP adapts fast, NP slowly, NS not at all.

    Fewer images per door raise the SSNP's RMSE; more labels lower every curve a little.
    """
    x = np.arange(n_x)
    offset = 0.01 * seed - 0.05 * labeled
    curves = {
        "ssnp": 0.30 * np.exp(-x / 1.5) + 0.10,
        "np": 0.50 * np.exp(-x / 6.0) + 0.05,
        "ns": np.full(n_x, 0.39),
        "oracle": np.full(n_x, 0.06),
        "probe": np.full(n_x, 0.2),
        "ssnp-geo": 0.05 * np.exp(-x / 1.5) + 0.05,
        "ns-geo": np.full(n_x, 0.07),
        "probe-geo": np.full(n_x, 0.07),
    }
    regret = curves[model] + offset
    rmse = 0.5 * regret + 0.02 * (10 - images_per_door)
    ci = np.full(n_x, 0.02)
    extra = {"param_error": {"hinge_side": 0.1, "handle_offset": 0.6}} if model == "probe" else {}
    return extra | {
        "model": model,
        "labeled": labeled,
        "seed": seed,
        "images_per_door": images_per_door,
        "n_test_doors": 20,
        "n_candidates": 100,
        "x": x.tolist(),
        "regret": regret.tolist(),
        "regret_ci": ci.tolist(),
        "regret_optimum": (regret + 0.02).tolist(),
        "regret_optimum_ci": ci.tolist(),
        "rmse": rmse.tolist(),
        "rmse_ci": ci.tolist(),
        "reward_std": 0.4,
        "random_regret": 0.71,
        "eval_seconds": 1.0,
        "data": "fake",
    }


def fake_summary(model: str, labeled: float, seed: int) -> dict:
    """A ``summary.json``: the SSNP trains in 10 s, the NS and the probe in 6 + 8 s, the NP
    and the oracle in 3 s."""
    summary = {"model": model, "labeled": labeled, "seed": seed}
    if info(model).pretrains:
        return summary | {"train_seconds": 14.0, "pretrain_seconds": 6.0, "finetune_seconds": 8.0}
    seconds = {"ssnp": 10.0, "np": 3.0, "oracle": 3.0, "ssnp-geo": 10.0, "probe-geo": 3.0}
    return summary | {"train_seconds": seconds[model]}
