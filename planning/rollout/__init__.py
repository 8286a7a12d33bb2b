"""Executing actions on a door or a slider: ``rewards`` (vectorised labels) and ``rollout`` (one
action in full). The ``python -m planning.rollout`` CLI that prints and plots them is in
``__main__.py``.

The reward of an action is the Euclidean displacement of the grasp point from where it starts
(the closed door, the slider at rest) to where the mechanism is left (BusyBox's ``net_motion``)
[m]. Either primitive runs on either mechanism: a line on a door, or an arc on a slider, gets
what the contact model gives it (mostly a jam or a slip).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import doors
from planning.actions import ARC, LINE, ActionSpace
from planning.contact import OUTCOMES, ContactModel, Handle, HandleCircle, HandleTrack, simulate
from planning.planner import (
    DOOR_NORMAL,
    ArcProfiles,
    Arcs,
    GripperLimits,
    Lines,
    arcs,
    lines,
    plan_profiles,
    sample_times,
)
from planning.presets import infer_preset

CHUNK = 256
"""Actions evaluated together: big enough to amortise numpy's overhead, small enough for cache."""


@dataclass(frozen=True)
class Setup:
    """Everything needed to execute actions on one mechanism; build once, evaluate many actions."""

    params: doors.Mechanism
    space: ActionSpace
    limits: GripperLimits
    contact: ContactModel
    handle: Handle
    """The grasp point's path: a door's :class:`HandleCircle`, a slider's :class:`HandleTrack`."""
    grasp_point: np.ndarray
    """(3,) the grasp point of the closed door (the slider at rest) [m]."""
    handle_base: np.ndarray
    """(3,) the point of the front surface behind it [m]."""

    @classmethod
    def build(
        cls,
        params: doors.Mechanism,
        preset: str | None = None,
        limits: GripperLimits | None = None,
        contact: ContactModel | None = None,
        kinematics: doors.DoorKinematics | doors.SliderKinematics | None = None,
        space: ActionSpace | None = None,
    ) -> Setup:
        """Defaults come from ``preset`` (inferred from the mechanism's size when None); the
        action space is arcs alone unless ``space`` is given."""
        preset = infer_preset(params) if preset is None else preset
        kinematics = doors.kinematics_for(params) if kinematics is None else kinematics
        grasp_point = kinematics.handle_position(0.0)
        handle: Handle
        if isinstance(kinematics, doors.SliderKinematics):
            handle = HandleTrack.from_kinematics(kinematics)
        else:
            handle = HandleCircle.from_kinematics(kinematics)
        return cls(
            params=params,
            space=ActionSpace(preset) if space is None else space,
            limits=GripperLimits.for_preset(preset) if limits is None else limits,
            contact=ContactModel.for_preset(preset) if contact is None else contact,
            handle=handle,
            grasp_point=grasp_point,
            handle_base=grasp_point - params.handle_standoff * DOOR_NORMAL,
        )

    def plan(self, actions: np.ndarray, primitive: int = ARC) -> tuple[Arcs | Lines, ArcProfiles]:
        """The paths and their Ruckig profiles for validated actions (N, >= 3), all of one
        ``primitive`` (``planning.actions.ARC`` or ``LINE``)."""
        path = (
            lines(actions, self.grasp_point)
            if primitive == LINE
            else arcs(actions, self.grasp_point, self.handle_base)
        )
        return path, plan_profiles(actions[:, 2], path.arm, self.limits)

    def final_states(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The joint coordinate (N,) the mechanism is left at by validated actions (N, width),
        and each action's outcome (N,) as int8 codes into ``planning.contact.OUTCOMES``.

        Each primitive's actions are grouped by duration before they are chunked, so that little
        time is spent on the padding of short trajectories; the paths are evaluated directly in
        the handle's frame.
        """
        q_final = np.empty(len(actions))
        outcomes = np.empty(len(actions), dtype=np.int8)
        codes = self.space.primitive_codes(actions)
        for primitive in np.unique(codes):
            group = np.flatnonzero(codes == primitive)
            path, profiles = self.plan(actions[group], int(primitive))
            local = path.in_frame(self.handle.origin, self.handle.frame)
            order = np.argsort(profiles.total, kind="stable")
            for start in range(0, len(group), CHUNK):
                index = order[start : start + CHUNK]
                chunk = profiles.select(index)
                phi = chunk.at(sample_times(chunk.total, self.limits))
                a, b, c = local.select(index).components(phi)
                contact = self.handle.contact(a, b, c, self.contact)
                q_final[group[index]] = contact.q_final
                outcomes[group[index]] = contact.outcome
        return q_final, outcomes

    def displacement(self, q: np.ndarray) -> np.ndarray:
        """Distance of the grasp point at ``q`` from where it starts [m]."""
        return self.handle.displacement(q)


def _setup(
    params: doors.Mechanism,
    actions: np.ndarray,
    preset: str | None,
    limits: GripperLimits | None,
    contact: ContactModel | None,
    kinematics: doors.DoorKinematics | doors.SliderKinematics | None,
) -> Setup:
    """The setup whose action space has the layout of ``actions`` (3 or 4 columns)."""
    preset = infer_preset(params) if preset is None else preset
    space = ActionSpace.for_actions(preset, actions)
    return Setup.build(params, preset, limits, contact, kinematics, space)


def rewards(
    params: doors.Mechanism,
    actions: np.ndarray,
    *,
    preset: str | None = None,
    limits: GripperLimits | None = None,
    contact: ContactModel | None = None,
    kinematics: doors.DoorKinematics | doors.SliderKinematics | None = None,
    outcomes: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Rewards (N,) [m] of raw actions on one door or slider; with ``outcomes``, also why each
    action ended: ``(rewards, codes)``, codes (N,) int8 into ``planning.OUTCOMES``
    (``completed``, ``slipped``, ``jammed``, ``limit``).

    ``actions`` are arcs (N, 3), or either primitive (N, 4) (``planning.actions``). ``preset``
    sets the action bounds and the default limits and contact model; None infers it from the
    mechanism (``planning.presets.infer_preset``). Pass ``kinematics`` to reuse a built model.
    Raises ``ActionError`` for a wrong shape, NaN or an action out of bounds.
    """
    setup = _setup(params, actions, preset, limits, contact, kinematics)
    actions = setup.space.validate(actions, ndim=2)
    q_final, codes = setup.final_states(actions)
    reward = setup.displacement(q_final)
    return (reward, codes) if outcomes else reward


@dataclass(frozen=True)
class Rollout:
    """One action executed on one door (or slider), sample by sample."""

    action: np.ndarray
    """(3,) or (4,) the raw action (``planning.actions``: psi, radius, goal[, primitive])."""
    times: np.ndarray
    """(T,) sample times [s], at the control rate, ending at the trajectory's duration."""
    gripper: np.ndarray
    """(T, 3) the planned gripper path [m]."""
    handle: np.ndarray
    """(T, 3) the grasp point's true path [m]."""
    q: np.ndarray
    """(T,) the joint coordinate: a door's angle [rad], a slider's displacement [m]."""
    outcome: str
    """One of ``completed``, ``slipped``, ``jammed``, ``limit``."""
    displacement: float
    """The reward: distance the grasp point moved [m]."""
    event_time: float | None
    """When the mechanism stopped following (slip, jam or limit) [s]; None when completed."""
    event_point: np.ndarray | None
    """(3,) where the gripper was at that moment [m]; None when completed."""


def rollout(
    params: doors.Mechanism,
    action: np.ndarray,
    *,
    preset: str | None = None,
    limits: GripperLimits | None = None,
    contact: ContactModel | None = None,
    kinematics: doors.DoorKinematics | doors.SliderKinematics | None = None,
) -> Rollout:
    """Execute one raw action (3,) or (4,) on a door or a slider; the arguments are those of
    :func:`rewards`."""
    setup = _setup(params, action, preset, limits, contact, kinematics)
    action = setup.space.validate(action, ndim=1)
    path, profiles = setup.plan(action[None], int(setup.space.primitive_codes(action)))
    times = sample_times(profiles.total, setup.limits)
    gripper = path.points(profiles.at(times))
    result = simulate(setup.handle, gripper, setup.contact)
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
        handle=setup.handle.position(result.q[0]),
        q=result.q[0],
        outcome=OUTCOMES[int(result.outcome[0])],
        displacement=float(setup.displacement(result.q_final[0])),
        event_time=event_time,
        event_point=event_point,
    )
