"""The pinned trajectories (test_trajectories.py) and the measurement of their tolerance.

Every registered model trains 3 epochs (batch 2, one thread) on the session's rendered store, the
``-geo`` models on its 64 px store with the session's front-end, and the front-end's own epochs
are pinned too (its keypoint L1 and visibility cross-entropy, then its head's NLL). A trajectory
is the list of those per-epoch values; ``trajectories.json`` holds each one and the stores'
image digests.

The tolerance (``RTOL``) must lie between what may move the numbers on another machine and what
a real change of training moves them by. ``tolerance`` measures both, for every trajectory:

- ``benign``: the same run on SSE4 kernels (``ATEN_CPU_CAPABILITY=default
  ONEDNN_MAX_CPU_ISA=SSE41 MKL_ENABLE_INSTRUCTIONS=SSE4_2``, a stand-in for another x86 machine)
  with two threads, in a child process;
- ``meaningful``: the moves made by a 0.1 % change of the learning rate, and for the models a
  1 % change of ``free_nats`` or of ``kl_anneal_fraction`` (0 where the model lacks the term)
  and the epochs' random streams shifted; for the front-end, a 1 % change of its
  ``min_lr_fraction`` or of its ``visibility_weight``, and the next seed.

Each deviation is the largest over a trajectory's values of ``|a - b| / max(|b|, 1e-3)``.

    python -m tests.learning.trajectories pin                # prints trajectories.json
    python -m tests.learning.trajectories tolerance --out tests/learning/trajectory_tolerance.json
    python -m tests.learning.trajectories losses STORE STORE_64 FRONTEND   # one child's values

``pin`` and ``tolerance`` make the stores and the front-end as the test session's fixtures do
(tests/_rendered.py) in a temporary directory.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
PINNED = Path(__file__).with_name("trajectories.json")
TOLERANCE = Path(__file__).with_name("trajectory_tolerance.json")
FRONTEND = "frontend"
"""The front-end's trajectory's name, beside the models'."""
SSE4 = {
    "ATEN_CPU_CAPABILITY": "default",
    "ONEDNN_MAX_CPU_ISA": "SSE41",
    "MKL_ENABLE_INSTRUCTIONS": "SSE4_2",
}


def models() -> tuple[str, ...]:
    """Every registered model, in the registry's order."""
    from learning.registry import models as registered

    return tuple(registered())


def reads_frontend(model: str) -> bool:
    from learning.registry import info

    return info(model).frontend


def images_digest(store: Path) -> str:
    """SHA-256 of the store's training images."""
    from doors.data.store import open_store

    images = np.asarray(open_store(store)["train/images"][:])
    return hashlib.sha256(images.tobytes()).hexdigest()


def model_losses(
    store: Path, model: str, frontend: Path | None = None, threads: int = 1, **changes: Any
) -> list[float]:
    """The mean loss of each epoch of every phase of a short run of ``model`` (``frontend``: the
    front-end of a model that reads one; ``changes``: TrainConfig or ModelConfig fields)."""
    from learning.config import ModelConfig, TrainConfig
    from learning.train import train

    model_changes = {k: changes.pop(k) for k in list(changes) if k in _fields(ModelConfig)}
    with tempfile.TemporaryDirectory() as out:
        cfg = TrainConfig(model=model, data=str(store), labeled=0.6, out=out, epochs=3,
                          finetune_epochs=2, batch_size=2, threads=threads, device="cpu",
                          frontend=None if frontend is None else str(frontend),
                          model_config=dataclasses.replace(ModelConfig(), **model_changes),
                          **changes)  # fmt: skip
        run = train(cfg, progress=False)
        lines = (run / "metrics.jsonl").read_text().splitlines()
        return [json.loads(line)["loss"] for line in lines]


def frontend_losses(frontend: Path) -> list[float]:
    """A trained front-end's per-epoch values: each keypoint epoch's L1 and visibility
    cross-entropy, then each head epoch's NLL."""
    values = []
    for line in (frontend / "metrics.jsonl").read_text().splitlines():
        record = json.loads(line)
        keys = ("keypoint_l1", "visibility_bce") if record["stage"] == "keypoints" else ("nll",)
        values += [record[key] for key in keys]
    return values


def train_frontend(store_64: Path, out: Path, threads: int = 1, **changes: Any) -> Path:
    """The session's front-end (tests/_rendered.py) on ``store_64`` into ``out``."""
    from learning.frontend.train import train_frontend as train
    from tests import _rendered

    cfg = _rendered.frontend_config(store_64, out)
    train(dataclasses.replace(cfg, threads=threads, **changes), overwrite=True, progress=False)
    return out


def trajectories(store: Path, store_64: Path, frontend: Path, threads: int = 1) -> dict[str, Any]:
    """Every trajectory, the front-end's read off ``frontend`` (trained as the session's)."""
    out: dict[str, Any] = {FRONTEND: frontend_losses(frontend)}
    for model in models():
        if reads_frontend(model):
            out[model] = model_losses(store_64, model, frontend, threads)
        else:
            out[model] = model_losses(store, model, threads=threads)
    return out


def deviation(a: list[float], b: list[float]) -> float:
    """The largest relative difference of two trajectories (:data:`TOLERANCE`'s measure)."""
    x, y = np.asarray(a), np.asarray(b)
    assert x.shape == y.shape, (a, b)
    return float(np.max(np.abs(x - y) / np.maximum(np.abs(y), 1e-3)))


@contextlib.contextmanager
def shifted_streams() -> Iterator[None]:
    """Every epoch's random stream drawn from another epoch's seed."""
    from learning.training import loop

    original = loop.epoch_generator
    loop.epoch_generator = lambda seed, epoch, device: original(seed, epoch + 1000, device)
    try:
        yield
    finally:
        loop.epoch_generator = original


def meaningful_moves(
    base: dict[str, Any], store: Path, store_64: Path, frontend: Path, work: Path
) -> dict[str, dict[str, float]]:
    """Each trajectory's move from ``base`` (:func:`trajectories`) under each change that a real
    change of training makes (the module docstring): trajectory -> change -> deviation; 0 where
    the model lacks the term."""
    from learning.config import ModelConfig, TrainConfig
    from learning.frontend.config import FrontEndConfig

    fe = FrontEndConfig()
    fe_changes: dict[str, dict[str, Any]] = {
        "lr 0.1 %": {"lr": fe.lr * 1.001},
        "min_lr_fraction 1 %": {"min_lr_fraction": fe.min_lr_fraction * 1.01},
        "visibility_weight 1 %": {"visibility_weight": fe.visibility_weight * 1.01},
        "seed": {"seed": fe.seed + 1},
    }
    moves = {
        FRONTEND: {
            name: deviation(
                frontend_losses(train_frontend(store_64, work / name, **change)), base[FRONTEND]
            )
            for name, change in fe_changes.items()
        }  # fmt: skip
    }
    train, model = TrainConfig(), ModelConfig()
    changes: dict[str, dict[str, Any]] = {
        "lr 0.1 %": {"lr": train.lr * 1.001},
        "kl_anneal_fraction 1 %": {"kl_anneal_fraction": train.kl_anneal_fraction * 1.01},
        "free_nats 1 %": {"free_nats": model.free_nats * 1.01},
    }
    for name in models():
        geo = reads_frontend(name)
        args: tuple[Any, ...] = (store_64, name, frontend) if geo else (store, name)
        found = {key: deviation(model_losses(*args, **change), base[name])
                 for key, change in changes.items()}  # fmt: skip
        with shifted_streams():
            found["random streams shifted"] = deviation(model_losses(*args), base[name])
        moves[name] = found
    return moves


def benign_moves(base: dict[str, Any], store: Path, store_64: Path, work: Path) -> dict[str, float]:
    """Each trajectory's move from ``base`` on SSE4 kernels and two threads, in a child
    process."""
    child_frontend = work / "frontend_sse4"
    command = [sys.executable, "-m", "tests.learning.trajectories", "losses"]
    command += [str(store), str(store_64), str(child_frontend)]
    result = subprocess.run(
        command, env={**os.environ, **SSE4}, cwd=ROOT, capture_output=True, text=True, check=True
    )
    other = json.loads(result.stdout)
    return {name: deviation(other[name], base[name]) for name in base}


def _fields(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}


def _stores(work: Path) -> tuple[Path, Path, Path]:
    """The session's two stores and its front-end, made in ``work``."""
    from doors.data.generation import generate
    from tests import _rendered

    store, store_64 = work / "doors", work / "doors64"
    generate(store, _rendered.rendered_config(), workers=1, progress=False)
    generate(store_64, _rendered.rendered_config_64(), workers=1, progress=False)
    return store, store_64, train_frontend(store_64, work / FRONTEND)


def _in_work(job: Callable[[Path], Any]) -> Any:
    with tempfile.TemporaryDirectory() as work:
        return job(Path(work))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.learning.trajectories")
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("pin", help="print trajectories.json")
    tolerance = commands.add_parser("tolerance", help="measure what moves the trajectories")
    tolerance.add_argument("--out", type=Path, default=TOLERANCE)
    losses = commands.add_parser("losses", help="one process's trajectories, two threads")
    for name in ("store", "store_64", "frontend"):
        losses.add_argument(name, type=Path)
    args = parser.parse_args(argv)
    if args.command == "losses":
        train_frontend(args.store_64, args.frontend, threads=2)
        print(json.dumps(trajectories(args.store, args.store_64, args.frontend, threads=2)))
    elif args.command == "pin":

        def pin(work: Path) -> dict[str, Any]:
            store, store_64, frontend = _stores(work)
            return {
                "images_sha256": images_digest(store),
                "images_sha256_64": images_digest(store_64),
                "losses": trajectories(store, store_64, frontend),
            }

        print(json.dumps(_in_work(pin), indent=1))
    else:

        def measure(work: Path) -> dict[str, Any]:
            store, store_64, frontend = _stores(work)
            base = trajectories(store, store_64, frontend)
            return {
                "command": "python -m tests.learning.trajectories tolerance",
                "measure": "max over a trajectory of |a - b| / max(|b|, 1e-3)",
                "benign": benign_moves(base, store, store_64, work),
                "meaningful": meaningful_moves(base, store, store_64, frontend, work),
            }

        record = _in_work(measure)
        args.out.write_text(json.dumps(record, indent=1) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
