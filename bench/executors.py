"""How each physics engine's executor agrees with the analytic model on the same planned tries.

``python -m bench.executors --doors 25 --actions 11 --out runs/executors.json``: on ``--doors``
BusyBox doors (``--mechanism slider``: sliders) sampled from ``--seed``, ``--actions`` random
actions of the mechanism's own primitive and its optimal one are executed by the analytic model and
by every engine of ``--engines`` (``planning.executors``). Per engine: the Spearman correlation of
its rewards with the analytic ones over every try, the share of doors on which both pick the same
best try (or the engine's reward of the analytic best is within 10 % of its own best), the share on
which the engine's reward of the door's optimal action is within 10 % of its own best, the mean and
largest absolute reward difference [m], and the seconds per try. Written as JSON, printed as a
Markdown table.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import doors
import planning
from doors.atomic import write_json
from doors.cli import (
    ArgumentParser,
    needs_extra,
    options_parser,
    random_seed,
    reports_errors,
    run_cli,
)
from doors.config_flags import check_positive, from_flags
from doors.errors import DoorError
from doors.mechanism import MECHANISMS, sample_mechanism
from planning.actions import primitives_for
from planning.errors import PlanningError
from planning.executors import EXECUTORS, make_executor

with needs_extra(__name__, "data,physics"):  # tqdm; the engines name [physics] themselves
    from tqdm import tqdm

PROG = "python -m bench.executors"
NEAR_BEST = 0.9
"""An engine agrees on a door's best try when its reward of the analytic best is at least this
share of its own best."""


def door_tries(
    n_doors: int, n_actions: int, seed: int, mechanism: str = "door"
) -> list[tuple[doors.Mechanism, np.ndarray]]:
    """``n_doors`` BusyBox doors (or sliders), each with ``n_actions`` random actions of its own
    primitive and its optimal one."""
    rng = np.random.default_rng(seed)
    space = planning.ActionSpace("busybox", primitives=primitives_for((mechanism,)))
    out = []
    for _ in range(n_doors):
        params = sample_mechanism(mechanism, rng, preset="busybox")
        actions = np.vstack([space.sample(rng, n_actions), planning.optimal_action(params)[None]])
        out.append((params, actions))
    return out


def _ranks(values: np.ndarray) -> np.ndarray:
    return np.argsort(np.argsort(values)).astype(float)


def compare(engine: str, tries: list[tuple[doors.Mechanism, np.ndarray]]) -> dict[str, Any]:
    """One engine's agreement with the analytic model on ``tries`` (see the module docstring)."""
    analytic = make_executor("analytic")
    ours, theirs, agree, optimum_near, seconds = [], [], [], [], 0.0
    with make_executor(engine) as execute:
        for params, actions in tqdm(tries, desc=engine, unit="door", leave=False):
            a = analytic.rewards(params, actions)
            start = time.perf_counter()
            b = execute.rewards(params, actions)
            seconds += time.perf_counter() - start
            ours.append(a)
            theirs.append(b)
            agree.append(b[np.argmax(a)] >= NEAR_BEST * b.max())
            optimum_near.append(b[-1] >= NEAR_BEST * b.max())  # door_tries puts it last
    a, b = np.concatenate(ours), np.concatenate(theirs)
    return {
        "engine": engine,
        "tries": int(len(a)),
        "doors": len(tries),
        "spearman": float(np.corrcoef(_ranks(a), _ranks(b))[0, 1]),
        "same_best_share": float(np.mean(agree)),
        "optimum_near_best_share": float(np.mean(optimum_near)),
        "mean_abs_difference": float(np.mean(np.abs(a - b))),
        "max_abs_difference": float(np.max(np.abs(a - b))),
        "seconds_per_try": seconds / len(a),
    }


def table(results: list[dict[str, Any]]) -> str:
    lines = [
        "| engine | tries | Spearman with analytic | same best try | optimum within 10 % of best "
        "| mean / max abs. difference [mm] | s per try |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['engine']} | {r['tries']} | {r['spearman']:.3f} "
            f"| {100 * r['same_best_share']:.0f} % of {r['doors']} doors "
            f"| {100 * r['optimum_near_best_share']:.0f} % "
            f"| {1000 * r['mean_abs_difference']:.2f} / {1000 * r['max_abs_difference']:.1f} "
            f"| {r['seconds_per_try']:.3f} |"
        )
    return "\n".join(lines)


ENGINES = tuple(name for name in EXECUTORS if name != "analytic")
"""The physics engines' executors, each compared with the analytic model."""


@dataclass(frozen=True)
class Options:
    """The flags of ``python -m bench.executors``."""

    doors: int = 25
    """BusyBox doors (or sliders)"""
    mechanism: str = "door"
    """door or slider"""
    actions: int = 11
    """random actions per door"""
    seed: int = 0
    """doors' and actions' seed"""
    engines: tuple[str, ...] = ENGINES
    out: str | None = None
    """JSON record (default: none)"""

    def __post_init__(self) -> None:
        check_positive(self, "doors", "actions")


def build_parser() -> ArgumentParser:
    parser = options_parser(
        Options(),
        prog=PROG,
        description=__doc__.split("\n\n")[0],
        choices={"mechanism": MECHANISMS, "engines": ENGINES},
        types={"seed": random_seed},
        described={"engines": "", "out": "None"},
    )
    return parser


@reports_errors(PROG, DoorError, PlanningError)
def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = from_flags(parser, parser.parse_args(argv), Options)
    tries = door_tries(args.doors, args.actions, args.seed, args.mechanism)
    results = [compare(engine, tries) for engine in args.engines]
    if args.out:
        command = f"{PROG} --doors {args.doors} --actions {args.actions} --seed {args.seed}"
        if args.mechanism != "door":  # the door's command reads as it always has
            command += f" --mechanism {args.mechanism}"
        write_json(Path(args.out), {"command": command, "results": results})
    print(table(results))
    return 0


if __name__ == "__main__":
    run_cli(main, "data,physics")
