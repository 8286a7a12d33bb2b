"""Benchmark of reward labelling: action evaluations per second on one core.

    OMP_NUM_THREADS=1 .venv/bin/python -m bench.bench_rewards [--actions 20000] [--doors 5]

For each preset, times ``planning.rewards`` on ``--doors`` random doors with ``--actions``
random actions each (the default sampling distribution), best of ``--repeat`` runs, and prints a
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

import numpy as np  # noqa: E402

import doors  # noqa: E402
from doors.cli import ArgumentParser, run_cli  # noqa: E402
from planning import ActionSpace, rewards  # noqa: E402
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


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(prog="python -m bench.bench_rewards", description=__doc__)
    parser.add_argument("--actions", type=int, default=20000, help="actions per door")
    parser.add_argument("--doors", type=int, default=5, help="doors per preset")
    parser.add_argument("--repeat", type=int, default=3, help="runs per door; the best counts")
    parser.add_argument("--dataset-actions", type=int, default=400, help="actions per door")
    args = parser.parse_args(argv)
    if min(args.actions, args.doors, args.repeat, args.dataset_actions) < 1:
        parser.error("--actions, --doors, --repeat and --dataset-actions must be positive")
    print(f"machine: {_cpu()}, {os.cpu_count()} cores; OMP_NUM_THREADS=1; numpy {np.__version__}")
    print(
        "| preset | actions/s (CPU) | actions/s (wall) | mean steps | actions/s at 200 steps (CPU) "
        f"| {args.dataset_actions} actions/door incl. model build, actions/s (CPU) |"
    )
    print("|---|---|---|---|---|---|")
    for preset in sorted(doors.PRESETS):
        rng = np.random.default_rng(0)
        space = ActionSpace(preset)
        cpu_rates, wall_rates, steps, dataset_rates = [], [], [], []
        for _ in range(args.doors):
            params = doors.DoorParams.sample(rng, preset)
            kinematics = doors.DoorKinematics(params)
            actions = space.sample(rng, args.actions)
            cpu, wall = _best_time(
                lambda: rewards(params, actions, preset=preset, kinematics=kinematics),  # noqa: B023
                args.repeat,
            )
            cpu_rates.append(args.actions / cpu)
            wall_rates.append(args.actions / wall)
            setup = Setup.build(params, preset, kinematics=kinematics)
            total = setup.plan(actions)[1].total
            steps.append(np.mean(np.ceil(total * setup.limits.control_rate - 1e-9) + 1))
            few = actions[: args.dataset_actions]
            cpu, _ = _best_time(lambda: rewards(params, few, preset=preset), args.repeat)  # noqa: B023
            dataset_rates.append(len(few) / cpu)
        rate, mean_steps = float(np.mean(cpu_rates)), float(np.mean(steps))
        print(
            f"| {preset} | {rate:,.0f} | {np.mean(wall_rates):,.0f} | {mean_steps:.0f} "
            f"| {rate * mean_steps / 200:,.0f} | {np.mean(dataset_rates):,.0f} |"
        )
    return 0


if __name__ == "__main__":
    run_cli(main, "sim")
