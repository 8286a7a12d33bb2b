"""Physics cross-check: the analytic slip/jam reward against PyBullet, door by door.

python -m bench.physics                                   # 300 pairs, docs/physics.png
python -m bench.physics --pairs 50 --json physics.json    # a quicker look, with the numbers

For random doors (``DoorParams.sample``) and random actions (``ActionSpace(preset).sample``, the
dataset's own distribution) the planned gripper path of ``planning.rollout`` is executed twice: by
the analytic model (the rollout's own reward) and by a compliant gripper in PyBullet
(``planning.bullet``). The report compares the two rewards: rank correlation, agreement on which
actions succeed, mean absolute difference, time per action, and the worst disagreements with
their cause. A second experiment ranks several actions on each of a few doors, which is what
learning uses the labels for: it measures in PyBullet what choosing by the analytic reward costs.
Method, constants and results: docs/physics.md.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import doors
from doors.atomic import write_text
from doors.cli import ArgumentParser, needs_extra, random_seed, run_cli
from planning import ActionSpace, optimal_action
from planning.contact import ContactModel
from planning.rollout import Rollout, Setup, rewards, rollout

EXTRAS = "data,physics,dev"
"""What the cross-check needs: Pinocchio and tqdm (data), PyBullet (physics), scipy (dev)."""

with needs_extra(__name__, EXTRAS):
    import pinocchio as pin
    from scipy.stats import spearmanr
    from tqdm import tqdm

    from bench._physics_report import plot, summary_table, worst_table
    from planning.bullet import BulletDoorSim, BulletResult
    from planning.grasp import GripperConstants

SUCCESS_FRACTION = 0.5
"""An action succeeds when its reward exceeds this fraction of the door's optimum reward."""
BATCH = 1000
"""Actions per door when timing the analytic model the way the dataset labels: vectorised."""


@dataclass(frozen=True)
class Pair:
    """One door, one action, and what each model made of it."""

    params: doors.DoorParams
    action: np.ndarray
    """(3,) raw action (psi [rad], radius [m], goal [rad])."""
    analytic: float
    """Analytic reward [m]."""
    outcome: str
    """Analytic outcome: completed, slipped, jammed or limit."""
    event_time: float | None
    """When the analytic door stopped following [s]; None when completed."""
    optimum: float
    """Analytic reward of the door's optimal action [m] (the chord 2 r sin(limit / 2))."""
    physics: BulletResult
    physics_optimum: BulletResult
    """PyBullet's result for the optimal action."""
    analytic_seconds: float
    """Wall time of ``planning.rewards`` on this one action, door model built included [s]."""
    analytic_coasting: float
    """The analytic reward with the proposed coasting after a slip (:func:`coasting_reward`)."""

    @property
    def difference(self) -> float:
        """(physics - analytic) reward as a fraction of the optimum [-]."""
        return (self.physics.displacement - self.analytic) / self.optimum


@dataclass(frozen=True)
class Ranking:
    """Several actions on one door, ranked by both models: what learning uses the labels for."""

    params: doors.DoorParams
    analytic: np.ndarray
    """(K,) analytic rewards [m]."""
    physics: np.ndarray
    """(K,) PyBullet rewards [m]."""
    optimum: float
    """Analytic reward of the door's optimal action [m]."""

    @property
    def regret(self) -> float:
        """PyBullet's best reward minus PyBullet's reward of the analytic model's choice, as a
        fraction of the optimum [-]: what choosing by the analytic labels costs in physics."""
        return float(self.physics.max() - self.physics[np.argmax(self.analytic)]) / self.optimum


@dataclass(frozen=True)
class Summary:
    """The figures of a cross-check; ``to_json`` gives the ``--json`` keys."""

    pairs: int
    preset: str
    seed: int
    spearman: float
    """Spearman rank correlation of analytic and PyBullet rewards over the pairs."""
    spearman_at_release: float
    """The same with PyBullet's reward taken when the gripper let go (no coasting)."""
    success_agreement: float
    """Fraction of pairs on which both models agree whether the action succeeds."""
    success_rate_analytic: float
    success_rate_physics: float
    mean_abs_diff: float
    """Mean |PyBullet - analytic| reward as a fraction of the door's optimum [-]."""
    mean_diff: float
    """Mean (PyBullet - analytic) as a fraction of the optimum [-]: the bias."""
    mean_coast: float
    """Mean distance the door coasted after the gripper let go, as a fraction of the optimum."""
    optimum_ratio_min: float
    """Smallest PyBullet / analytic reward of the optimal action over the doors [-]."""
    spearman_with_coasting: float
    """Spearman correlation of PyBullet with the analytic reward plus the proposed coasting."""
    mean_abs_diff_with_coasting: float
    """Mean |PyBullet - analytic with coasting| as a fraction of the optimum [-]."""
    ranking_doors: int
    ranking_actions: int
    ranking_spearman: float
    """Median over the ranking doors of the within-door Spearman correlation."""
    ranking_regret: float
    """Mean PyBullet regret of the analytic model's best action, fraction of the optimum [-]."""
    ranking_top_agreement: float
    """Fraction of ranking doors on which both models pick the same best action."""
    seconds_per_action_analytic: float
    """Median ``planning.rewards`` on one action, building the door's model included [s]."""
    seconds_per_action_analytic_batched: float
    """``planning.rewards`` on a batch of actions on one door, per action [s]."""
    seconds_per_action_physics: float
    """Median PyBullet run of one action, loading the URDF included [s]."""
    seconds_per_load_physics: float
    """Median URDF-loading part of the above [s]."""
    constants: dict
    """The :class:`GripperConstants` used."""

    def to_json(self) -> dict:
        return asdict(self)


# Running both models ----------------------------------------------------------------------------
def _reward_seconds(params: doors.DoorParams, actions: np.ndarray, preset: str) -> float:
    start = time.perf_counter()
    rewards(params, actions, preset=preset)
    return time.perf_counter() - start


def _physics(
    sim: BulletDoorSim, params: doors.DoorParams, planned: Rollout, preset: str
) -> BulletResult:
    """PyBullet on a rollout's planned path, with the analytic model's grasp tolerance."""
    tolerance = ContactModel.for_preset(preset).grasp_tolerance
    return sim.run(params, planned.times, planned.gripper, tolerance)


def coast_angle(inertia: float, damping: float, friction: float, speed: float) -> float:
    """How far [rad] a free door turning at ``speed`` [rad/s] coasts before it stops.

    The solution of ``I dω/dt = -c ω - f`` (viscous damping ``c`` [N·m·s/rad], Coulomb friction
    ``f`` [N·m]) integrated to rest: ``(I / c) (ω - (f / c) ln(1 + c ω / f))``, with the limits
    ``I ω / c`` (no friction) and ``I ω² / (2 f)`` (no damping); infinite with neither.
    """
    speed = max(speed, 0.0)
    if damping <= 0 and friction <= 0:
        return math.inf if speed > 0 else 0.0
    if damping <= 0:
        return inertia * speed**2 / (2 * friction)
    if friction <= 0:
        return inertia * speed / damping
    return inertia / damping * (speed - friction / damping * math.log1p(damping * speed / friction))


def coasting_reward(params: doors.DoorParams, planned: Rollout, preset: str) -> float:
    """The reward the analytic model would give if a slipped door coasted on, as in PyBullet.

    This is the change proposed for ``planning.contact`` (docs/physics.md): after a slip the door
    keeps its angular speed of the last step before the slip, ``ω``, and coasts by
    :func:`coast_angle` (its inertia about the hinge from Pinocchio's joint-space mass matrix,
    the URDF's damping and friction), up to its joint limit. Other outcomes are unchanged.
    """
    if planned.outcome != "slipped" or planned.event_time is None:
        return planned.displacement
    kinematics = doors.DoorKinematics(params)
    inertia = float(pin.crba(kinematics.model, kinematics.data, np.zeros(1))[0, 0])
    k = int(np.searchsorted(planned.times, planned.event_time, side="right"))  # first sample after
    if k < 2:
        return planned.displacement
    speed = (planned.q[k - 1] - planned.q[k - 2]) / (planned.times[k - 1] - planned.times[k - 2])
    coast = coast_angle(inertia, params.damping, params.friction, speed)
    q = min(planned.q[-1] + coast, params.opening_limit)
    setup = Setup.build(params, preset, kinematics=kinematics)
    return float(setup.displacement(np.array([q]))[0])


def run_pair(sim: BulletDoorSim, params: doors.DoorParams, action: np.ndarray, preset: str) -> Pair:
    """Execute ``action`` and the door's optimal action with both models."""
    planned = rollout(params, action, preset=preset)
    best = rollout(params, optimal_action(params), preset=preset)
    return Pair(
        params=params,
        action=np.asarray(action, dtype=float),
        analytic=planned.displacement,
        outcome=planned.outcome,
        event_time=planned.event_time,
        optimum=best.displacement,
        physics=_physics(sim, params, planned, preset),
        physics_optimum=_physics(sim, params, best, preset),
        analytic_seconds=_reward_seconds(params, action[None], preset),
        analytic_coasting=coasting_reward(params, planned, preset),
    )


def rank_door(
    sim: BulletDoorSim, params: doors.DoorParams, actions: np.ndarray, preset: str
) -> Ranking:
    """Execute ``actions`` (K, 3) on one door with both models."""
    planned = [rollout(params, action, preset=preset) for action in actions]
    return Ranking(
        params=params,
        analytic=np.array([r.displacement for r in planned]),
        physics=np.array([_physics(sim, params, r, preset).displacement for r in planned]),
        optimum=rollout(params, optimal_action(params), preset=preset).displacement,
    )


def cross_check(
    pairs: int,
    seed: int = 0,
    preset: str = "busybox",
    rank_doors: int = 10,
    rank_actions: int = 20,
    constants: GripperConstants | None = None,
    progress: bool = False,
) -> tuple[list[Pair], list[Ranking], Summary]:
    """``pairs`` random (door, action) pairs and ``rank_doors`` doors with ``rank_actions``
    actions each, through both models; doors and actions are drawn from ``seed``."""
    constants = constants or GripperConstants()
    rng = np.random.default_rng(seed)
    space = ActionSpace(preset)
    drawn = [(doors.DoorParams.sample(rng, preset), space.sample(rng, 1)[0]) for _ in range(pairs)]
    ranked = [
        (doors.DoorParams.sample(rng, preset), space.sample(rng, rank_actions))
        for _ in range(rank_doors)
    ]
    with BulletDoorSim(constants) as sim, tqdm(
        total=pairs + rank_doors * rank_actions, desc="PyBullet", unit="action",
        disable=not progress,
    ) as bar:  # fmt: skip
        results = []
        for params, action in drawn:
            results.append(run_pair(sim, params, action, preset))
            bar.update(1)
        rankings = []
        for params, actions in ranked:
            rankings.append(rank_door(sim, params, actions, preset))
            bar.update(rank_actions)
    return results, rankings, summarise(results, rankings, seed, preset, constants)


# Figures ----------------------------------------------------------------------------------------
def summarise(
    results: list[Pair],
    rankings: list[Ranking],
    seed: int,
    preset: str,
    constants: GripperConstants,
) -> Summary:
    """The report's figures (see :class:`Summary`)."""
    analytic = np.array([r.analytic for r in results])
    physics = np.array([r.physics.displacement for r in results])
    at_release = np.array([r.physics.displacement_at_release for r in results])
    coasting = np.array([r.analytic_coasting for r in results])
    optimum = np.array([r.optimum for r in results])
    physics_optimum = np.array([r.physics_optimum.displacement for r in results])
    success_a = analytic > SUCCESS_FRACTION * optimum
    success_p = physics > SUCCESS_FRACTION * physics_optimum
    batch = np.resize(np.stack([r.action for r in results]), (BATCH, 3))
    door = results[0].params
    _reward_seconds(door, batch[:10], preset)  # warm-up: first calls fill caches
    batched = np.median([_reward_seconds(door, batch, preset) for _ in range(3)]) / BATCH
    return Summary(
        pairs=len(results),
        preset=preset,
        seed=seed,
        spearman=_spearman(analytic, physics),
        spearman_at_release=_spearman(analytic, at_release),
        success_agreement=float(np.mean(success_a == success_p)),
        success_rate_analytic=float(np.mean(success_a)),
        success_rate_physics=float(np.mean(success_p)),
        mean_abs_diff=float(np.mean(np.abs(physics - analytic) / optimum)),
        mean_diff=float(np.mean((physics - analytic) / optimum)),
        mean_coast=float(np.mean((physics - at_release) / optimum)),
        optimum_ratio_min=float(np.min(physics_optimum / optimum)),
        spearman_with_coasting=_spearman(coasting, physics),
        mean_abs_diff_with_coasting=float(np.mean(np.abs(physics - coasting) / optimum)),
        ranking_doors=len(rankings),
        ranking_actions=len(rankings[0].analytic) if rankings else 0,
        ranking_spearman=_median([_spearman(r.analytic, r.physics) for r in rankings]),
        ranking_regret=_mean([r.regret for r in rankings]),
        ranking_top_agreement=_mean(
            [np.argmax(r.analytic) == np.argmax(r.physics) for r in rankings]
        ),
        seconds_per_action_analytic=float(np.median([r.analytic_seconds for r in results])),
        seconds_per_action_analytic_batched=float(batched),
        seconds_per_action_physics=float(np.median([r.physics.seconds for r in results])),
        seconds_per_load_physics=float(np.median([r.physics.load_seconds for r in results])),
        constants=dataclasses.asdict(constants),
    )


def _spearman(a: np.ndarray, b: np.ndarray) -> float:
    """Spearman's rho; NaN when either side is constant (the correlation is undefined)."""
    if len(a) < 2 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return float("nan")
    return float(spearmanr(a, b).statistic)


def _median(values: list[float]) -> float:
    finite = [v for v in values if np.isfinite(v)]
    return float(np.median(finite)) if finite else float("nan")


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else float("nan")


# Command line -----------------------------------------------------------------------------------
def build_parser() -> ArgumentParser:
    defaults = GripperConstants()
    parser = ArgumentParser(
        prog="python -m bench.physics",
        description="Cross-check the analytic slip/jam reward against PyBullet on random doors "
        "and actions: rank correlation, success agreement, mean difference, the time per "
        "action of both, and the worst disagreements with their cause (docs/physics.md).",
    )
    parser.add_argument("--pairs", type=int, default=300, help="random (door, action) pairs")
    parser.add_argument("--preset", default="busybox", help=f"one of {', '.join(doors.PRESETS)}")
    parser.add_argument(
        "--seed", type=random_seed, default=0, help="random seed of doors and actions"
    )
    parser.add_argument("--out", default="docs/physics.png", help="scatter plot (PNG)")
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    parser.add_argument("--worst", type=int, default=5, help="disagreements to list")
    parser.add_argument("--rank-doors", type=int, default=10, help="doors of the ranking check")
    parser.add_argument("--rank-actions", type=int, default=20, help="actions per ranking door")
    parser.add_argument(
        "--slide-fraction", type=float, default=defaults.slide_fraction,
        help="grasp strength as a fraction of the hand's pull at the grasp tolerance",
    )  # fmt: skip
    parser.add_argument(
        "--time-step", type=float, default=defaults.time_step, help="PyBullet's step [s]"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.pairs < 2:
        parser.error(f"--pairs must be at least 2, got {args.pairs}")
    if args.preset not in doors.PRESETS:
        parser.error(f"unknown preset {args.preset!r}; expected one of {', '.join(doors.PRESETS)}")
    for option in ("worst", "rank_doors"):
        if getattr(args, option) < 0:
            parser.error(f"--{option.replace('_', '-')} must be non-negative")
    if args.rank_actions < 2:
        parser.error(f"--rank-actions must be at least 2, got {args.rank_actions}")
    for option in ("slide_fraction", "time_step"):
        value = getattr(args, option)
        if not (np.isfinite(value) and value > 0):
            parser.error(f"--{option.replace('_', '-')} must be positive, got {value}")
    for option, value in (("--out", args.out), ("--json", args.json)):
        if value is not None and not Path(value).resolve().parent.is_dir():
            parser.error(f"{option}: the directory of {value} does not exist")
    constants = GripperConstants(slide_fraction=args.slide_fraction, time_step=args.time_step)
    results, rankings, summary = cross_check(
        args.pairs, args.seed, args.preset, args.rank_doors, args.rank_actions, constants, True
    )
    plot(results, summary, args.out, SUCCESS_FRACTION)
    if args.json:
        write_text(args.json, json.dumps(summary.to_json(), indent=2) + "\n")
    print(summary_table(summary, BATCH))
    if args.worst:
        print(f"\nWorst {args.worst} disagreements (rewards as fractions of the optimum):\n")
        print(worst_table(results, args.worst))
    print(f"\nplot: {args.out}" + (f", figures: {args.json}" if args.json else ""))
    return 0


if __name__ == "__main__":
    run_cli(main, EXTRAS)
