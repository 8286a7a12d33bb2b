"""Benchmark of the engines: ``doors.generate`` on local processes against Ray tasks.

    .venv/bin/python -m bench.bench_engine --n 1000 --n-test 50 --workers 2 --repeats 3

Two measurements, each engine ``--workers`` wide, alternating, ``--repeats`` times each:

1. **The command as a user runs it**: ``doors.data.generation.generate`` into a fresh store under
   ``--out``, everything included (the local pool's spawned workers, the Ray instance's start);
   the two stores' arrays are compared.
2. **Per block, warm**: on an engine already started whose workers have each done one block
   (imports, GL context), the map of every block (each task computes its block and ships the
   arrays back to this process, which drops them). The difference between the engines' times,
   spread over the blocks each worker did, is the engine's overhead per block, against a
   block's own time (measured inside the task).
"""

from __future__ import annotations

import shutil
import statistics
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from doors.cli import needs_extra, options_parser, run_cli
from doors.config_flags import check_positive, from_flags
from doors.engine import ENGINES, Engine, make_engine

with needs_extra(__name__, "data"):
    import zarr

    from doors.data.generation import generate, run_block
    from doors.data.store import GenerateConfig, store_array


def timed_generate(path: Path, config: GenerateConfig, workers: int, engine: str) -> float:
    """Seconds of one generation into a fresh store at ``path``, start-up included."""
    shutil.rmtree(path, ignore_errors=True)
    began = time.perf_counter()
    generate(path, config, workers=workers, progress=False, engine=engine)
    return time.perf_counter() - began


def timed_block(config: GenerateConfig, item: tuple[str, int]) -> tuple[float, tuple]:
    """A block's seconds of computation, and the block itself (shipped back like generate's)."""
    began = time.perf_counter()
    result = run_block(config, *item)
    return time.perf_counter() - began, result


def warm_map(engine: Engine, config: GenerateConfig, workers: int) -> tuple[float, list[float]]:
    """Seconds of the map of every block on ``engine`` once each worker has done one, and
    each block's own seconds."""
    work = partial(timed_block, config)
    blocks = [("train", b) for b in range(config.n_blocks("train"))]
    blocks += [("test", b) for b in range(config.n_blocks("test"))]
    with engine:
        list(engine.map_unordered(work, blocks[:workers]))
        began = time.perf_counter()
        own = [seconds for _, (seconds, _) in engine.map_unordered(work, blocks)]
        return time.perf_counter() - began, own


def same_arrays(a: Path, b: Path) -> bool:
    left, right = (zarr.open_group(str(p), mode="r") for p in (a, b))
    arrays = [name for name, node in left.members(max_depth=None) if isinstance(node, zarr.Array)]
    return all(
        np.array_equal(store_array(left, name)[:], store_array(right, name)[:]) for name in arrays
    )


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.bench_engine``."""

    n: int = 1000
    """training doors"""
    n_test: int = 50
    """test doors"""
    workers: int = 2
    """processes / Ray CPUs"""
    repeats: int = 3
    """runs of each engine"""
    out: str = "runs/bench_engine"
    """where the stores go"""

    def __post_init__(self) -> None:
        check_positive(self, "workers", "repeats")


def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(), prog="python -m bench.bench_engine", description=__doc__.split("\n")[0]
    )
    args = from_flags(parser, parser.parse_args(argv), Options)
    config = GenerateConfig(n=args.n, n_test=args.n_test)
    out = Path(args.out)
    times: dict[str, list[float]] = {}
    own: list[float] = []
    for _ in range(args.repeats):
        for engine in ENGINES:
            path = out / engine
            times.setdefault(engine, []).append(timed_generate(path, config, args.workers, engine))
            seconds, blocks = warm_map(make_engine(engine, args.workers), config, args.workers)
            times.setdefault(f"{engine} warm", []).append(seconds)
            own += blocks
    median = {k: statistics.median(v) for k, v in times.items()}
    for name, values in times.items():
        print(f"{name:10} median {median[name]:7.2f} s of {[round(t, 2) for t in values]}")
    per_worker = (config.n_blocks("train") + config.n_blocks("test")) / args.workers
    overhead = (median["ray warm"] - median["local warm"]) / per_worker
    block = statistics.median(own)
    print(
        f"ray/local: {median['ray'] / median['local']:.3f} whole, warm "
        f"{median['ray warm'] / median['local warm']:.3f}"
    )
    print(
        f"per block: {block:.3f} s inside the task; Ray's overhead {overhead * 1000:+.0f} ms "
        f"({overhead / block:+.1%} of it)"
    )
    print(f"arrays identical: {same_arrays(out / 'local', out / 'ray')}")
    return 0


if __name__ == "__main__":
    run_cli(main, "data")
