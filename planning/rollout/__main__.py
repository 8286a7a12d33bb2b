"""``python -m planning.rollout``: execute actions on a sampled door (or slider), print and plot
them."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import doors
from doors.cli import options_parser, random_seed, run_cli
from doors.config_flags import check_positive, from_flags
from doors.errors import require
from doors.mechanism import MECHANISMS, sample_mechanism
from planning.actions import PRIMITIVES, ActionSpace, optimal_action, primitives_for
from planning.errors import PlanningError
from planning.rollout import Rollout, rollout

ACTION_FIELDS = ("psi", "radius", "goal")
"""The names of the raw action's entries, in order (``primitive=arc|line`` may follow)."""


def parse_action(text: str) -> np.ndarray:
    """``"psi=3.14,radius=0.07,goal=2.2"`` -> array (3,); with ``primitive=arc`` or
    ``primitive=line`` among the items, (4,) in the layout of both primitives. PlanningError
    names what is wrong."""
    values: dict[str, float] = {}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if sep and key == "primitive":
            if value not in PRIMITIVES:
                raise PlanningError(f"--action primitive must be arc or line, got {value!r}")
            values[key] = float(PRIMITIVES.index(value))
            continue
        if not sep or key not in ACTION_FIELDS:
            expected = ", ".join(f"{name}=..." for name in ACTION_FIELDS)
            raise PlanningError(f"--action items must be {expected}[, primitive=...]; got {item!r}")
        try:
            values[key] = float(value)
        except ValueError:
            raise PlanningError(f"--action {key} must be a number, got {value!r}") from None
    missing = [key for key in ACTION_FIELDS if key not in values]
    if missing:
        raise PlanningError(f"--action lacks {', '.join(missing)}")
    fields = ACTION_FIELDS + (("primitive",) if "primitive" in values else ())
    return np.array([values[key] for key in fields])


def _describe(label: str, run: Rollout, optimum: float) -> str:
    psi, radius, goal = run.action[:3]
    # The primitive is named only in the layout that has both (a door's arcs print as before).
    primitive = f"{PRIMITIVES[int(run.action[3])]:<4} " if len(run.action) > 3 else ""
    return (
        f"{label:<9} {primitive}psi={psi:.4f} radius={radius:.4f} goal={goal:.4f}  "
        f"{run.outcome:<9} reward {run.displacement:.4f} m "
        f"({100 * run.displacement / optimum:.0f} % of optimum)"
    )


def _summary(params: doors.Mechanism, preset: str, seed: int) -> str:
    if isinstance(params, doors.SliderParams):
        return (
            f"slider ({preset}, seed {seed}): axis {params.axis_angle:.4f} rad, travel "
            f"{params.travel:.4f} m, q in [{params.lower:.4f}, {params.upper:.4f}] m, standoff "
            f"{params.handle_standoff:.4f} m"
        )
    return (
        f"door ({preset}, seed {seed}): hinge {params.hinge_side}, "
        f"offset {params.handle_offset:.4f} m, standoff {params.handle_standoff:.4f} m, "
        f"limit {params.opening_limit:.4f} rad"
    )


def _run(args: RolloutOptions) -> None:
    # matplotlib (planning.plots) and tqdm only for the figures, imported before any output
    if args.outcomes:
        from planning.landscape import outcome_shares

        for preset in sorted(doors.PRESETS):
            shares = outcome_shares(
                preset, args.doors, args.actions, args.seed, args.mechanism, args.primitive
            )
            best = shares.pop("best")
            text = ", ".join(f"{name} {100 * share:.1f} %" for name, share in shares.items())
            print(f"{preset}: {text}; best reward {100 * best:.3g} % of the optimum")
        return
    if args.histogram:
        from planning.landscape import reward_ratios
        from planning.plots import plot_landscape

        tqdm = require("tqdm", "data").tqdm
        ratios = {}
        for preset in tqdm(sorted(doors.PRESETS), desc="presets"):
            ratios[preset] = reward_ratios(
                preset, args.doors, args.actions, args.seed, args.mechanism
            )
            good = np.mean(ratios[preset] > 0.5)
            tqdm.write(f"{preset}: {100 * good:.1f} % of random actions earn over half the optimum")
        plot_landscape(ratios, args.histogram)
        print(f"wrote {args.histogram}")
        return
    if args.plot:
        from planning.plots import plot_rollouts
    rng = np.random.default_rng(args.seed)
    params = sample_mechanism(args.mechanism, rng, args.preset)
    space = ActionSpace(args.preset, primitives=primitives_for((args.mechanism,)))
    if args.action is not None:
        action = parse_action(args.action)
        runs = [("action", ActionSpace.for_actions(args.preset, action).validate(action, ndim=1))]
    else:
        runs = [("optimal", optimal_action(params))]
        runs += [(f"random {i}", a) for i, a in enumerate(space.sample(rng, args.random))]
    options: dict[str, Any] = {"preset": args.preset, "kinematics": doors.kinematics_for(params)}
    print(_summary(params, args.preset, args.seed))
    optimum = rollout(params, optimal_action(params), **options).displacement
    rollouts = [(label, rollout(params, action, **options)) for label, action in runs]
    for label, run in rollouts:
        print(_describe(label, run, optimum))
    if args.plot:
        plot_rollouts(params, rollouts, args.plot)
        print(f"wrote {args.plot}")


@dataclass(frozen=True)
class RolloutOptions:
    """The flags of ``python -m planning.rollout``."""

    mechanism: str = "door"
    preset: str = "busybox"
    seed: int = 0
    """seed of the door (and actions)"""
    action: str | None = None
    """one action [rad, m, rad]; add primitive=line for a line (radius=0, goal [m])"""
    random: int = 4
    """random actions to run without --action"""
    plot: str | None = None
    """save a top view of the rollouts"""
    histogram: str | None = None
    """instead: measure the reward landscape of every preset (--doors doors or sliders, --actions
    random actions of its own primitive each, from --seed), print the fraction of actions above
    half the optimum and save a histogram"""
    outcomes: bool = False
    """instead: print how random actions of --primitive end on --doors mechanisms per preset
    (--actions each, from --seed), and the best reward's share of the optimum"""
    primitive: str | None = None
    """with --outcomes: arc or line (default: the mechanism's own)"""
    doors: int = 50
    """doors per preset (--histogram, --outcomes)"""
    actions: int = 400
    """actions per door (--histogram, --outcomes)"""

    def __post_init__(self) -> None:
        if self.random < 0:
            raise ValueError(f"random must be non-negative, got {self.random}")
        check_positive(self, "doors", "actions")


def main(argv: list[str] | None = None) -> int:
    """``python -m planning.rollout``: execute actions on a sampled door or slider, print, plot."""
    parser = options_parser(
        RolloutOptions(),
        prog="python -m planning.rollout",
        description="Execute opening actions on a sampled door (or slider) with the slip/jam "
        "model: print the outcome and reward of each, optionally plot them. Without --action, "
        "runs the mechanism's optimal action and a few random ones of its own primitive.",
        choices={
            "mechanism": MECHANISMS,
            "preset": sorted(doors.PRESETS),
            "primitive": PRIMITIVES,
        },
        types={"seed": random_seed},
        metavars={"action": "psi=..,radius=..,goal=..", "plot": "PNG", "histogram": "PNG"},
        switches=["outcomes"],
        described={
            "mechanism": "",
            "preset": "",
            "action": "None",
            "plot": "None",
            "histogram": "None",
            "outcomes": "False",
            "primitive": "None",
        },
    )
    args = from_flags(parser, parser.parse_args(argv), RolloutOptions)
    for path in (args.plot, args.histogram):
        if path and not Path(path).resolve().parent.is_dir():
            parser.error(f"the folder of {path} does not exist")
    try:
        _run(args)
    except BrokenPipeError:  # a closed stdout, not an error of ours: run_cli ends quietly
        raise
    except (PlanningError, doors.DoorError, OSError) as error:
        parser.error(str(error))
    return 0


if __name__ == "__main__":
    run_cli(main, "sim")
