"""Speed of the learning code: the SSNP's training step, ``predict``, and a whole default run.

    .venv/bin/python -m bench.bench_training                      # step and predict
    .venv/bin/python -m bench.bench_training --run --data data/doors   # also one default run

- ``step``: one SSNP training step (forward, backward, Adam) at the default configuration on a
  batch as the loader gives it (32 doors x 10 images, uint8 64x64, downsampled to 32x32 inside
  the model, 10 % of the doors labeled); images per second, median over the timed steps, with
  one thread and with torch's default (one per core).
- ``predict``: ``Predictor.predict`` for one door (10 images, 10 context pairs, 100 candidate
  actions), milliseconds, median over the calls; also with an empty context.
- ``jobs`` (only with ``--jobs N ...``): N processes taking one-thread steps at once, as
  ``learning.experiments --jobs N`` trains N runs; each one's step time against one process
  alone (the slowdown that two runs at once cost each other), and the images per second of all
  N together, beside one process with N threads.
- ``run`` (only with ``--run``): ``python -m learning.train`` with default settings on ``--data``
  (into a temporary directory), its ``train_seconds`` and the wall time of the whole call.

Each timing is reported as wall time and as this process's CPU time, with the load average:
other jobs on the machine slow the wall time down but hardly the single-thread CPU time (with
several threads, threads waiting for a descheduled peer also burn CPU time).
"""

from __future__ import annotations

import json
import multiprocessing
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from doors.cli import needs_extra, options_parser, run_cli
from doors.config_flags import check_positive, from_flags

with needs_extra(__name__, "learning"):
    import torch

    from learning.config import ModelConfig, TrainConfig
    from learning.data import Batch
    from learning.models import build_model
    from learning.predictor import Predictor
    from learning.train import main as train_main


def timed(fn: Callable[[], object], repeats: int, warmup: int) -> tuple[float, float]:
    """Median wall and CPU seconds of ``fn()`` over ``repeats`` calls after ``warmup``."""
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    return statistics.median(wall), statistics.median(cpu)


def bench_step(repeats: int, threads: int) -> dict[str, float]:
    torch.set_num_threads(threads)
    cfg = ModelConfig()
    torch.manual_seed(0)
    model = build_model("ssnp", cfg, feature_dim=4)
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    doors, m, n = 32, 10, 10
    generator = torch.Generator().manual_seed(0)
    labeled = torch.arange(doors) % 10 == 0
    batch = Batch(
        features=torch.rand(doors, n, 4) * 2 - 1,
        rewards=torch.where(labeled[:, None], torch.rand(doors, n) * 0.1, torch.nan),
        labeled=labeled,
        images=torch.randint(0, 256, (doors, m, 64, 64, 3), dtype=torch.uint8),
    )

    def step() -> None:
        loss, _ = model.loss(batch, 1.0, generator)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()

    wall, cpu = timed(step, repeats, warmup=3)
    return {
        f"step_ms_{threads}t": 1e3 * wall,
        f"images_per_second_{threads}t": doors * m / wall,
        f"images_per_cpu_second_{threads}t": doors * m / cpu,
    }


def _step_in_process(repeats: int, barrier: Any, queue: Any) -> None:
    barrier.wait()  # every process starts its steps together
    queue.put(bench_step(repeats, threads=1)["step_ms_1t"])


def bench_jobs(jobs: int, repeats: int) -> dict[str, float]:
    """``jobs`` processes of one-thread steps at once: the median of their step times, its
    ratio to one process alone, and all of them together in images per second."""
    context = multiprocessing.get_context("spawn")
    alone = statistics.median(_steps_at_once(context, 1, repeats))
    together = statistics.median(_steps_at_once(context, jobs, repeats))
    return {
        f"step_ms_{jobs}jobs": together,
        f"slowdown_{jobs}jobs": together / alone,
        f"images_per_second_{jobs}jobs": jobs * 320 * 1e3 / together,
    }


def _steps_at_once(context: Any, jobs: int, repeats: int) -> list[float]:
    barrier, queue = context.Barrier(jobs), context.Queue()
    processes = [
        context.Process(target=_step_in_process, args=(repeats, barrier, queue))
        for _ in range(jobs)
    ]
    for process in processes:
        process.start()
    times = [queue.get() for _ in processes]
    for process in processes:
        process.join()
    return times


def bench_predict(repeats: int) -> dict[str, float]:
    torch.manual_seed(0)
    model = build_model("ssnp", ModelConfig(), feature_dim=4)
    predictor = Predictor(model, TrainConfig().to_dict(), preset="busybox")
    rng = np.random.default_rng(0)
    space = predictor.featurize.space
    images = rng.integers(0, 256, (1, 10, 64, 64, 3), dtype=np.uint8)
    context = space.sample(rng, 10)[None].astype(np.float32)
    rewards = rng.uniform(0, 0.1, (1, 10)).astype(np.float32)
    queries = space.sample(rng, 100)[None].astype(np.float32)
    out = {}
    for k in (10, 0):

        def predict(k: int = k) -> None:
            predictor.predict(images, context[:, :k], rewards[:, :k], queries)

        wall, cpu = timed(predict, repeats, warmup=10)
        out[f"predict_ms_k{k}"] = 1e3 * wall
        out[f"predict_cpu_ms_k{k}"] = 1e3 * cpu
    return out


def bench_run(data: str) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        wall, cpu = time.perf_counter(), time.process_time()
        status = train_main(["--data", data, "--out", out])
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        if status != 0:
            raise SystemExit(f"training failed with status {status}")
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        with open(os.path.join(out, "metrics.jsonl")) as f:
            last = json.loads(f.read().splitlines()[-1])
    return {
        "run_wall_seconds": wall,
        "run_cpu_seconds": cpu,
        "train_seconds": summary["train_seconds"],
        "epochs": summary["epochs"],
        "best_val_rmse": summary["best_val_rmse"],
        "final_val_rmse": last.get("val_rmse"),
        "final_val_rmse_k0": last.get("val_rmse_k0"),
    }


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.bench_training``."""

    repeats: int = 20
    """timed training steps"""
    run: bool = False
    """also time one default run"""
    data: str = "data/doors"
    """store for --run"""
    jobs: tuple[int, ...] = ()
    """also time N one-thread processes at once"""

    def __post_init__(self) -> None:
        check_positive(self, "jobs")


def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(),
        description=__doc__.splitlines()[0],
        switches=["run"],
        nargs={"jobs": "*"},
        described={"run": "False", "jobs": "[]"},
    )
    args = from_flags(parser, parser.parse_args(argv), Options)
    figures = {"load_average_before": os.getloadavg()[0]}
    threads = torch.get_num_threads()
    figures.update(bench_step(args.repeats, threads=1))
    figures.update(bench_step(args.repeats, threads=threads))
    figures.update(bench_predict(10 * args.repeats))
    for jobs in args.jobs:
        figures.update(bench_jobs(jobs, args.repeats))
        figures.update(bench_step(args.repeats, threads=jobs))  # one process, N threads
    if args.run:
        figures.update(bench_run(args.data))
    figures["load_average_after"] = os.getloadavg()[0]
    for key, value in figures.items():
        print(f"{key:>24}: {value:.4g}" if isinstance(value, float) else f"{key:>24}: {value}")
    return 0


if __name__ == "__main__":
    run_cli(main, "learning")
