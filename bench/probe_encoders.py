"""How well an image encoder reads a door's parameters: the probe's reader, quickly, per encoder.

``python -m bench.probe_encoders --data data/doors --encoder conv --encoder-size 32``

An exploratory proxy of ``python -m learning.train --model probe`` for choosing an encoder
before paying for full runs: the probe's reader (``learning.reference.ParamReader``: the encoder
block a ``ModelConfig`` names, the mean over a door's images, an MLP) regresses the standardised
parameters of the first ``--doors`` training doors (mean squared error, Adam 3e-3 with a cosine
to 3e-4, batches of 32 doors, images held in memory), and after every epoch prints its error on
the test doors per parameter, in units of the parameter's spread over the training doors (0
exact, 1 no better than the mean), as ``learning.evaluate``'s ``param_error``. No reward model
is trained. Numbers it gave are in docs/learning.md ("Perception").
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np

from doors.cli import needs_extra, options_parser, reports_errors, run_cli
from doors.config_flags import from_flags

with needs_extra(__name__, "learning"):
    import torch

    from doors.data.dataset import param_names
    from doors.data.integrity import read_split
    from doors.data.store import open_store, store_group
    from doors.errors import DoorError
    from doors.params import PRESETS
    from learning.config import ModelConfig
    from learning.errors import LearningError
    from learning.reference import ParamReader

SHOWN = ("handle_offset", "width", "opening_limit", "hinge_side", "handle_height")
"""The parameters printed: those the reward depends on, and one more of the door's geometry."""


def load_split(data: str, split: str, n: int | None) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Images (N, m, H, W, 3) and scalar parameters (N, P) of the first ``n`` doors."""
    root = open_store(data)
    names = list(param_names(root, split))
    group = store_group(root, split)
    rows = slice(None if n is None else n)
    images = read_split(group, "images", rows)
    params = np.stack([read_split(group, f"params/{name}", rows) for name in names], 1)
    return images, params.astype(np.float64), names


def train_probe(
    cfg: ModelConfig,
    train: tuple[np.ndarray, np.ndarray],
    test: tuple[np.ndarray, np.ndarray],
    names: list[str],
    epochs: int,
    seed: int = 0,
    batch: int = 32,
):
    """Yield (epoch, training loss, seconds, {name: test error in spreads}) after each epoch."""
    torch.manual_seed(seed)
    images, params = train
    mean, spread = params.mean(0), params.std(0)
    spread[spread == 0] = 1.0
    targets = torch.tensor((params - mean) / spread, dtype=torch.float32)
    test_targets = (test[1] - mean) / spread
    reader = ParamReader(cfg, len(names))
    optimiser = torch.optim.Adam(reader.parameters(), 3e-3)
    steps_per_epoch = len(images) // batch
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, epochs * steps_per_epoch, 3e-4)
    start = time.perf_counter()
    for epoch in range(epochs):
        order = np.random.default_rng([seed, epoch]).permutation(len(images))
        total = 0.0
        reader.train()
        for step in range(steps_per_epoch):
            rows = np.sort(order[step * batch : (step + 1) * batch])
            loss = (reader(torch.from_numpy(images[rows])) - targets[rows]).square().mean()
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            total += loss.item()
        reader.eval()
        with torch.no_grad():
            estimate = np.concatenate(
                [
                    reader(torch.from_numpy(test[0][i : i + 50])).numpy()
                    for i in range(0, len(test[0]), 50)
                ]
            )
        error = np.sqrt(((estimate - test_targets) ** 2).mean(0))
        yield (
            epoch + 1,
            total / steps_per_epoch,
            time.perf_counter() - start,
            dict(zip(names, error, strict=True)),
        )


def opening_limit_bound(
    limits: tuple[float, float], views: int, trials: int = 200_000, seed: int = 0
) -> float:
    """The least error (in units of the limit's spread) with which ``views`` images can tell a
    door's opening limit, when the angle of each is read exactly.

    A door's images are taken at angles uniform in [0, limit] (``doors.data.cameras``) and the
    limit is uniform over ``limits``: given the widest of ``views`` angles M, the posterior of
    the limit is proportional to limit^-views on [max(M, low), high]. Returns the RMSE of the
    posterior mean over ``trials`` Monte Carlo doors, divided by the prior's std.
    """
    low, high = limits
    rng = np.random.default_rng(seed)
    limit = rng.uniform(low, high, trials)
    widest = (rng.uniform(0.0, 1.0, (trials, views)) * limit[:, None]).max(1)
    start = np.maximum(low, widest)[:, None]
    support = start + (high - start) * np.linspace(0.0, 1.0, 401)[None, :]
    weight = support ** (-float(views))
    estimate = (weight * support).sum(1) / weight.sum(1)
    return float(np.sqrt(np.mean((estimate - limit) ** 2)) / limit.std())


PROG = "python -m bench.probe_encoders"


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.probe_encoders``."""

    data: str = "data/doors"
    """door store"""
    encoder: str = "conv"
    """ModelConfig.encoder (conv, keypoints)"""
    encoder_size: int = 32
    """pixels the encoder sees"""
    channels: tuple[int, ...] = (16, 32, 64)
    """encoder channels"""
    doors: int = 8000
    """training doors (default: all)"""
    epochs: int = 6
    """epochs"""
    threads: int = 1
    """torch CPU threads"""
    limit_bound: bool = False
    """print only the information bound on the opening limit (opening_limit_bound)"""


def build_parser() -> argparse.ArgumentParser:
    parser = options_parser(
        Options(),
        prog=PROG,
        description="Train the probe's parameter reader with one encoder and print its "
        "per-parameter test error (in spreads) after each epoch.",
        switches=["limit_bound"],
        described={"channels": "[16, 32, 64]", "limit_bound": "False"},
    )
    return parser


@reports_errors(PROG, LearningError, DoorError)
def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = from_flags(parser, parser.parse_args(argv), Options)
    torch.set_num_threads(args.threads)
    if args.limit_bound:
        limits = PRESETS["busybox"].opening_limit
        for views in (1, 2, 5, 10, 20):
            bound = opening_limit_bound(limits, views)
            print(f"{views} views: opening limit readable to at best {bound:.3f} of its spread")
        return 0
    cfg = ModelConfig(
        encoder=args.encoder, encoder_size=args.encoder_size, channels=tuple(args.channels)
    )
    train_images, train_params, names = load_split(args.data, "train", args.doors)
    test_images, test_params, _ = load_split(args.data, "test", None)
    label = f"{args.encoder} {args.encoder_size} px, channels {' '.join(map(str, args.channels))}"
    for epoch, loss, seconds, error in train_probe(
        cfg, (train_images, train_params), (test_images, test_params), names, args.epochs
    ):
        shown = "  ".join(f"{name} {error[name]:.3f}" for name in SHOWN)
        print(f"{label}: epoch {epoch} loss {loss:.3f} {seconds:.0f} s  {shown}", flush=True)
    return 0


if __name__ == "__main__":
    run_cli(main)
