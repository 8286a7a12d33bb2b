"""Benchmark of reward labelling: action evaluations per second on one core.

    OMP_NUM_THREADS=1 .venv/bin/python -m bench.bench_rewards [--actions 20000] [--doors 5]

For each preset, times ``planning.rewards`` on ``--doors`` random doors (``--mechanisms door
slider``: and sliders) with ``--actions`` random actions of their own primitive each (the
default sampling distribution), best of ``--repeat`` runs, and prints a
markdown table: actions per second of CPU time (and of wall time, which other jobs on a shared
machine inflate), the mean number of control steps per trajectory, and the
rate normalised to 200-step trajectories (rate x mean steps / 200). It also times the dataset's
case, a few hundred actions per door, including building the door's Pinocchio model.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core, before numpy loads its BLAS

import platform  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402

import numpy as np  # noqa: E402

import doors  # noqa: E402
from doors.cli import options_parser, run_cli  # noqa: E402
from doors.config_flags import check_positive, from_flags  # noqa: E402
from doors.mechanism import MECHANISMS, sample_mechanism  # noqa: E402
from planning import ActionSpace, rewards  # noqa: E402
from planning.actions import primitives_for  # noqa: E402
from planning.rollout import Setup  # noqa: E402


def _best_time(function, repeat: int) -> tuple[float, float]:
    """Best (CPU seconds, wall seconds) of ``repeat`` calls. CPU time counts this process only,
    so it is the one-core cost even when other jobs share the machine."""
    cpu, wall = [], []
    for _ in range(repeat):
        start_cpu, start_wall = time.process_time(), time.perf_counter()
        function()
        cpu.append(time.process_time() - start_cpu)
        wall.append(time.perf_counter() - start_wall)
    return min(cpu), min(wall)


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def measure(preset: str, kind: str, args: Options) -> dict[str, float]:
    """The rates of ``planning.rewards`` on ``args.doors`` random mechanisms of ``kind`` with
    ``args.actions`` random actions of their own primitive each (see the module docstring)."""
    rng = np.random.default_rng(0)
    space = ActionSpace(preset, primitives=primitives_for((kind,)))
    cpu_rates, wall_rates, steps, dataset_rates = [], [], [], []
    for _ in range(args.doors):
        params = sample_mechanism(kind, rng, preset)
        kinematics = doors.kinematics_for(params)
        actions = space.sample(rng, args.actions)
        cpu, wall = _best_time(
            lambda: rewards(params, actions, preset=preset, kinematics=kinematics),  # noqa: B023
            args.repeat,
        )
        cpu_rates.append(args.actions / cpu)
        wall_rates.append(args.actions / wall)
        setup = Setup.build(params, preset, kinematics=kinematics, space=space)
        total = setup.plan(actions, int(space.primitive_codes(actions)[0]))[1].total
        steps.append(np.mean(np.ceil(total * setup.limits.control_rate - 1e-9) + 1))
        few = actions[: args.dataset_actions]
        cpu, _ = _best_time(lambda: rewards(params, few, preset=preset), args.repeat)  # noqa: B023
        dataset_rates.append(len(few) / cpu)
    return {
        "rate": float(np.mean(cpu_rates)),
        "wall": float(np.mean(wall_rates)),
        "steps": float(np.mean(steps)),
        "dataset": float(np.mean(dataset_rates)),
    }


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.bench_rewards``."""

    actions: int = 20000
    """actions per door"""
    doors: int = 5
    """doors per preset"""
    repeat: int = 3
    """runs per door; the best counts"""
    dataset_actions: int = 400
    """actions per door"""
    mechanisms: tuple[str, ...] = ("door",)
    """the kinds timed, each with its own primitive (door: arcs, slider: lines); with both, each
    slider rate also as a ratio to the door's of its preset"""

    def __post_init__(self) -> None:
        check_positive(self, "actions", "doors", "repeat", "dataset_actions")


def main(argv: list[str] | None = None) -> int:
    parser = options_parser(
        Options(),
        prog="python -m bench.bench_rewards",
        description=__doc__,
        choices={"mechanisms": MECHANISMS},
        described={"mechanisms": "['door']"},
    )
    args = from_flags(parser, parser.parse_args(argv), Options)
    print(f"machine: {_cpu()}, {os.cpu_count()} cores; OMP_NUM_THREADS=1; numpy {np.__version__}")
    several = len(args.mechanisms) > 1
    print(
        ("| kind " if several else "")
        + "| preset | actions/s (CPU) | actions/s (wall) | mean steps | actions/s at 200 steps "
        f"(CPU) | {args.dataset_actions} actions/door incl. model build, actions/s (CPU) |"
        + (" / door's (CPU) |" if several else "")
    )
    print(("|---" if several else "") + "|---|---|---|---|---|---|" + ("---|" if several else ""))
    doors_rates: dict[str, float] = {}
    for kind in args.mechanisms:
        for preset in sorted(doors.PRESETS):
            m = measure(preset, kind, args)
            doors_rates.setdefault(preset, m["rate"])  # the first kind's is the reference
            print(
                (f"| {kind} " if several else "")
                + f"| {preset} | {m['rate']:,.0f} | {m['wall']:,.0f} | {m['steps']:.0f} "
                f"| {m['rate'] * m['steps'] / 200:,.0f} | {m['dataset']:,.0f} |"
                + (f" {m['rate'] / doors_rates[preset]:.2f} |" if several else "")
            )
    return 0


if __name__ == "__main__":
    run_cli(main, "sim")
