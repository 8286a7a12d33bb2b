"""Benchmark of the gymnasium environments (``doors.env``): tries per second of the native vector
env, and what a reset costs against the store's own rendering of a door.

    .venv/bin/python -m bench.bench_env [--envs 1000] [--steps 10] [--resets 20]

1. **Tries per second, one core**: ``OpenDoorVectorEnv`` of ``--envs`` BusyBox doors (analytic
   backend), stepped ``--steps`` times with actions drawn uniformly from its action box, resets
   not counted (the doors are reset before the clock starts; an episode that ends is not reset
   within the timed steps, since the cap is above ``--steps`` and random actions rarely open a
   door). CPU time of this process, with ``OMP_NUM_THREADS=1``.
2. **A reset against the store's rendering**: ``OpenDoorEnv.reset`` (a door sampled, its 10 views
   rendered, its optimum and its setup for the tries) for ``--resets`` episodes, against
   ``doors.data.generation.render_door`` of the same doors (what ``doors.generate`` does to render
   one), both with this process's one GL context, in the same call: seconds per door and their
   ratio.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, before numpy loads its BLAS

import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402

from doors.cli import needs_extra, options_parser, run_cli  # noqa: E402
from doors.config_flags import check_positive, from_flags  # noqa: E402

with needs_extra(__name__, "gym"):
    from doors.data.generation import render_door
    from doors.env import OpenDoorEnv, OpenDoorVectorEnv
    from doors.env.env import acquire_renderer, release_renderer


def tries_per_second(n_envs: int, steps: int, seed: int = 0) -> float:
    """Tries per CPU-second of the native vector env (see the module docstring)."""
    envs = OpenDoorVectorEnv(n_envs)
    try:
        envs.reset(seed=seed)
        envs.action_space.seed(seed)
        actions = [envs.action_space.sample() for _ in range(steps)]
        start = time.process_time()
        for batch in actions:
            envs.step(batch)
        return n_envs * steps / (time.process_time() - start)
    finally:
        envs.close()


def reset_seconds(n: int, seed: int = 0) -> tuple[float, float]:
    """(seconds per ``OpenDoorEnv.reset``, seconds per ``render_door`` of the same door)."""
    env = OpenDoorEnv()
    try:
        env.reset(seed=seed)  # the GL context and the libraries, before the clock starts
        configs = []
        start = time.perf_counter()
        for i in range(n):
            env.reset(seed=seed + 1 + i)
            assert env.last_config is not None
            configs.append(env.last_config)
        reset = (time.perf_counter() - start) / n
        renderer = acquire_renderer(env.look)
        try:
            start = time.perf_counter()
            for config in configs:
                render_door(config, "test", 0, renderer)
            render = (time.perf_counter() - start) / n
        finally:
            release_renderer(renderer)
        return reset, render
    finally:
        env.close()


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.bench_env``."""

    envs: int = 1000
    """doors of the vector env"""
    steps: int = 10
    """timed steps"""
    resets: int = 20
    """timed resets"""

    def __post_init__(self) -> None:
        check_positive(self, "envs", "steps", "resets")


def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(), prog="python -m bench.bench_env", description=__doc__.split("\n\n")[0]
    )
    args = from_flags(parser, parser.parse_args(argv), Options)
    rate = tries_per_second(args.envs, args.steps)
    reset, render = reset_seconds(args.resets)
    print("| measure | value |")
    print("|---|---|")
    print(f"| native vector env, {args.envs} doors: tries per CPU-second | {rate:,.0f} |")
    print(f"| one reset (10 views) [ms] | {1000 * reset:.1f} |")
    print(f"| the store's rendering of the same door [ms] | {1000 * render:.1f} |")
    print(f"| reset / store rendering | {reset / render:.2f} |")
    return 0


if __name__ == "__main__":
    run_cli(main, "gym")
