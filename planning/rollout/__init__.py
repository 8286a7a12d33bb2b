"""Executing actions on a door: ``rewards`` (vectorised labels) and ``rollout`` (one action in
full). The ``python -m planning.rollout`` CLI that prints and plots them is in ``__main__.py``.

The reward of an action is the Euclidean displacement of the grasp point from the closed door to
where the door is left (BusyBox's ``net_motion``) [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import doors
from planning.actions import ActionSpace
from planning.contact import OUTCOMES, ContactModel, HandleCircle, simulate, simulate_local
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

    def final_states(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The angle (N,) [rad] the door is left at by validated actions (N, 3), and each
        action's outcome (N,) as int8 codes into ``planning.contact.OUTCOMES``.

        Actions are grouped by duration before they are chunked, so that little time is spent
        on the padding of short trajectories; the arcs are evaluated directly in the circle's
        frame.
        """
        arc, profiles = self.plan(actions)
        local = arc.in_frame(self.circle.centre, self.circle.frame)
        total = profiles.total
        q_final = np.empty(len(actions))
        outcomes = np.empty(len(actions), dtype=np.int8)
        order = np.argsort(total, kind="stable")
        for start in range(0, len(actions), CHUNK):
            index = order[start : start + CHUNK]
            chunk = profiles.select(index)
            phi = chunk.at(sample_times(chunk.total, self.limits))
            u, w, z = local.select(index).components(phi)
            contact = simulate_local(self.circle, u, w, z, self.contact)
            q_final[index] = contact.q_final
            outcomes[index] = contact.outcome
        return q_final, outcomes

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
    outcomes: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Rewards (N,) [m] of raw actions (N, 3) on one door; with ``outcomes``, also why each
    action ended: ``(rewards, codes)``, codes (N,) int8 into ``planning.OUTCOMES``
    (``completed``, ``slipped``, ``jammed``, ``limit``).

    ``preset`` sets the action bounds and the default limits and contact model; None infers it
    from the door (``planning.presets.infer_preset``). Pass ``kinematics`` to reuse a built model.
    Raises ``ActionError`` for a wrong shape, NaN or an action out of bounds.
    """
    setup = Setup.build(params, preset, limits, contact, kinematics)
    actions = setup.space.validate(actions, ndim=2)
    q_final, codes = setup.final_states(actions)
    reward = setup.displacement(q_final)
    return (reward, codes) if outcomes else reward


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
