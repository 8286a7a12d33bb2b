"""Executing actions on a door: ``rewards`` (vectorised labels), ``rollout`` (one action in full),
and the ``python -m planning.rollout`` CLI that prints and plots them.

The reward of an action is the Euclidean displacement of the grasp point from the closed door to
where the door is left (BusyBox's ``net_motion``) [m].
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

import doors
from planning.actions import ActionSpace, optimal_action
from planning.contact import OUTCOMES, ContactModel, HandleCircle, simulate, simulate_local
from planning.errors import PlanningError
from planning.planner import (
    DOOR_NORMAL,
    ArcProfiles,
    Arcs,
    GripperLimits,
    arcs,
    plan_profiles,
    sample_times,
)
from planning.presets import infer_preset

CHUNK = 256
"""Actions evaluated together: big enough to amortise numpy's overhead, small enough for cache."""


@dataclass(frozen=True)
class Setup:
    """Everything needed to execute actions on one door; build once, evaluate many actions."""

    params: doors.DoorParams
    space: ActionSpace
    limits: GripperLimits
    contact: ContactModel
    circle: HandleCircle
    grasp_point: np.ndarray
    """(3,) the grasp point of the closed door [m]."""
    handle_base: np.ndarray
    """(3,) the point of the door's front surface behind it [m]."""

    @classmethod
    def build(
        cls,
        params: doors.DoorParams,
        preset: str | None = None,
        limits: GripperLimits | None = None,
        contact: ContactModel | None = None,
        kinematics: doors.DoorKinematics | None = None,
    ) -> Setup:
        """Defaults come from ``preset`` (inferred from the door's width when None)."""
        preset = infer_preset(params) if preset is None else preset
        kinematics = doors.DoorKinematics(params) if kinematics is None else kinematics
        grasp_point = kinematics.handle_position(0.0)
        return cls(
            params=params,
            space=ActionSpace(preset),
            limits=GripperLimits.for_preset(preset) if limits is None else limits,
            contact=ContactModel.for_preset(preset) if contact is None else contact,
            circle=HandleCircle.from_kinematics(kinematics),
            grasp_point=grasp_point,
            handle_base=grasp_point - params.handle_standoff * DOOR_NORMAL,
        )

    def plan(self, actions: np.ndarray) -> tuple[Arcs, ArcProfiles]:
        """The arcs and their Ruckig profiles for validated actions (N, 3)."""
        arc = arcs(actions, self.grasp_point, self.handle_base)
        return arc, plan_profiles(actions[:, 2], arc.arm, self.limits)

    def final_angles(self, actions: np.ndarray) -> np.ndarray:
        """The angle (N,) [rad] the door is left at by validated actions (N, 3).

        Actions are grouped by duration before they are chunked, so that little time is spent
        on the padding of short trajectories; the arcs are evaluated directly in the circle's
        frame.
        """
        arc, profiles = self.plan(actions)
        local = arc.in_frame(self.circle.centre, self.circle.frame)
        total = profiles.total
        out = np.empty(len(actions))
        order = np.argsort(total, kind="stable")
        for start in range(0, len(actions), CHUNK):
            index = order[start : start + CHUNK]
            chunk = profiles.select(index)
            phi = chunk.at(sample_times(chunk.total, self.limits))
            u, w, z = local.select(index).components(phi)
            out[index] = simulate_local(self.circle, u, w, z, self.contact).q_final
        return out

    def displacement(self, q: np.ndarray) -> np.ndarray:
        """Distance of the grasp point at ``q`` from where it is when the door is closed [m]."""
        moved = self.circle.position(q) - self.circle.position(self.circle.lower)
        return np.linalg.norm(moved, axis=-1)


def rewards(
    params: doors.DoorParams,
    actions: np.ndarray,
    *,
    preset: str | None = None,
    limits: GripperLimits | None = None,
    contact: ContactModel | None = None,
    kinematics: doors.DoorKinematics | None = None,
) -> np.ndarray:
    """Rewards (N,) [m] of raw actions (N, 3) on one door.

    ``preset`` sets the action bounds and the default limits and contact model; None infers it
    from the door (``planning.presets.infer_preset``). Pass ``kinematics`` to reuse a built model.
    Raises ``ActionError`` for a wrong shape, NaN or an action out of bounds.
    """
    setup = Setup.build(params, preset, limits, contact, kinematics)
    actions = setup.space.validate(actions, ndim=2)
    return setup.displacement(setup.final_angles(actions))


@dataclass(frozen=True)
class Rollout:
    """One action executed on one door, sample by sample."""

    action: np.ndarray
    """(3,) the raw action (psi [rad], radius [m], goal [rad])."""
    times: np.ndarray
    """(T,) sample times [s], at the control rate, ending at the trajectory's duration."""
    gripper: np.ndarray
    """(T, 3) the planned gripper path [m]."""
    handle: np.ndarray
    """(T, 3) the grasp point's true path [m]."""
    q: np.ndarray
    """(T,) the door angle [rad]."""
    outcome: str
    """One of ``completed``, ``slipped``, ``jammed``, ``limit``."""
    displacement: float
    """The reward: distance the grasp point moved [m]."""
    event_time: float | None
    """When the door stopped following (slip, jam or limit) [s]; None when completed."""
    event_point: np.ndarray | None
    """(3,) where the gripper was at that moment [m]; None when completed."""


def rollout(
    params: doors.DoorParams,
    action: np.ndarray,
    *,
    preset: str | None = None,
    limits: GripperLimits | None = None,
    contact: ContactModel | None = None,
    kinematics: doors.DoorKinematics | None = None,
) -> Rollout:
    """Execute one raw action (3,) on a door; the arguments are those of :func:`rewards`."""
    setup = Setup.build(params, preset, limits, contact, kinematics)
    action = setup.space.validate(action, ndim=1)
    arc, profiles = setup.plan(action[None])
    times = sample_times(profiles.total, setup.limits)
    gripper = arc.points(profiles.at(times))
    result = simulate(setup.circle, gripper, setup.contact)
    event = float(result.event[0])
    event_time = event_point = None
    if np.isfinite(event):
        k = min(int(event), len(times[0]) - 2)
        fraction = event - k
        event_time = float((1 - fraction) * times[0, k] + fraction * times[0, k + 1])
        event_point = (1 - fraction) * gripper[0, k] + fraction * gripper[0, k + 1]
    return Rollout(
        action=action,
        times=times[0],
        gripper=gripper[0],
        handle=setup.circle.position(result.q[0]),
        q=result.q[0],
        outcome=OUTCOMES[int(result.outcome[0])],
        displacement=float(setup.displacement(result.q_final[0])),
        event_time=event_time,
        event_point=event_point,
    )


ACTION_FIELDS = ("psi", "radius", "goal")
"""The names of the raw action's entries, in order."""


def parse_action(text: str) -> np.ndarray:
    """``"psi=3.14,radius=0.07,goal=2.2"`` -> array (3,); PlanningError names what is wrong."""
    values: dict[str, float] = {}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or key not in ACTION_FIELDS:
            expected = ", ".join(f"{name}=..." for name in ACTION_FIELDS)
            raise PlanningError(f"--action items must be {expected}; got {item!r}")
        try:
            values[key] = float(value)
        except ValueError:
            raise PlanningError(f"--action {key} must be a number, got {value!r}") from None
    missing = [key for key in ACTION_FIELDS if key not in values]
    if missing:
        raise PlanningError(f"--action lacks {', '.join(missing)}")
    return np.array([values[key] for key in ACTION_FIELDS])


def _describe(label: str, run: Rollout, optimum: float) -> str:
    psi, radius, goal = run.action
    return (
        f"{label:<9} psi={psi:.4f} radius={radius:.4f} goal={goal:.4f}  {run.outcome:<9} "
        f"reward {run.displacement:.4f} m ({100 * run.displacement / optimum:.0f} % of optimum)"
    )


def _run(args: argparse.Namespace) -> None:
    from planning.plots import plot_landscape, plot_rollouts  # matplotlib only for the CLI

    if args.histogram:
        from planning.landscape import reward_ratios

        ratios = {}
        for preset in tqdm(sorted(doors.PRESETS), desc="presets"):
            ratios[preset] = reward_ratios(preset, args.doors, args.actions, args.seed)
            good = np.mean(ratios[preset] > 0.5)
            tqdm.write(f"{preset}: {100 * good:.1f} % of random actions earn over half the optimum")
        plot_landscape(ratios, args.histogram)
        print(f"wrote {args.histogram}")
        return
    rng = np.random.default_rng(args.seed)
    params = doors.DoorParams.sample(rng, args.preset)
    space = ActionSpace(args.preset)
    if args.action is not None:
        runs = [("action", space.validate(parse_action(args.action), ndim=1))]
    else:
        runs = [("optimal", optimal_action(params))]
        runs += [(f"random {i}", a) for i, a in enumerate(space.sample(rng, args.random))]
    print(
        f"door ({args.preset}, seed {args.seed}): hinge {params.hinge_side}, "
        f"offset {params.handle_offset:.4f} m, standoff {params.handle_standoff:.4f} m, "
        f"limit {params.opening_limit:.4f} rad"
    )
    options = {"preset": args.preset, "kinematics": doors.DoorKinematics(params)}
    optimum = rollout(params, optimal_action(params), **options).displacement
    rollouts = [(label, rollout(params, action, **options)) for label, action in runs]
    for label, run in rollouts:
        print(_describe(label, run, optimum))
    if args.plot:
        plot_rollouts(params, rollouts, args.plot)
        print(f"wrote {args.plot}")


class _Parser(argparse.ArgumentParser):
    """Errors are one line on stderr (no usage block), exit status 2."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def main(argv: list[str] | None = None) -> int:
    """``python -m planning.rollout``: execute actions on a sampled door, print, plot."""
    parser = _Parser(
        prog="python -m planning.rollout",
        description="Execute opening actions on a sampled door with the slip/jam model: print "
        "the outcome and reward of each, optionally plot them. Without --action, runs the "
        "door's optimal action and a few random ones.",
    )
    parser.add_argument("--preset", default="busybox", choices=sorted(doors.PRESETS))
    parser.add_argument("--seed", type=int, default=0, help="seed of the door (and actions)")
    parser.add_argument(
        "--action", metavar="psi=..,radius=..,goal=..", help="one action [rad, m, rad]"
    )
    parser.add_argument(
        "--random", type=int, default=4, help="random actions to run without --action"
    )
    parser.add_argument("--plot", metavar="PNG", help="save a top view of the rollouts")
    parser.add_argument(
        "--histogram",
        metavar="PNG",
        help="instead: measure the reward landscape of every preset (--doors doors, --actions "
        "random actions each, from --seed), print the fraction of actions above half the "
        "optimum and save a histogram",
    )
    parser.add_argument("--doors", type=int, default=50, help="doors per preset (--histogram)")
    parser.add_argument("--actions", type=int, default=400, help="actions per door (--histogram)")
    args = parser.parse_args(argv)
    if args.random < 0 or args.doors < 1 or args.actions < 1:
        parser.error("--random must be >= 0, --doors and --actions >= 1")
    for path in (args.plot, args.histogram):
        if path and not Path(path).resolve().parent.is_dir():
            parser.error(f"the folder of {path} does not exist")
    try:
        _run(args)
    except (PlanningError, doors.DoorError, OSError) as error:
        parser.error(str(error))
    return 0


if __name__ == "__main__":
    sys.exit(main())
