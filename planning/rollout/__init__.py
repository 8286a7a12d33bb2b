"""Executing actions on a door or a slider: ``rewards`` (vectorised labels) and ``rollout`` (one
action in full). The ``python -m planning.rollout`` CLI that prints and plots them is in
``__main__.py``.

The reward of an action is the Euclidean displacement of the grasp point from where it starts
(the closed door, the slider at rest) to where the mechanism is left (BusyBox's ``net_motion``)
[m]. Either primitive runs on either mechanism: a line on a door, or an arc on a slider, gets
what the contact model gives it (mostly a jam or a slip).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

import doors
from planning.actions import ARC, LINE, ActionSpace
from planning.contact import (
    OUTCOMES,
    ContactModel,
    Handle,
    HandleCircle,
    HandleTrack,
    simulate,
    stack_handles,
    take_handles,
)
from planning.errors import ActionError, PlanningError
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


def primitive_paths(
    actions: np.ndarray, primitive: int, grasp_point: np.ndarray, handle_base: np.ndarray
) -> Arcs | Lines:
    """The gripper paths of actions (N, >= 3) of one ``primitive``, from a grasp point and its
    base (3,) each, or each path from its own (N, 3)."""
    if primitive == LINE:
        return lines(actions, grasp_point)
    return arcs(actions, grasp_point, handle_base)


def simulate_paths(
    path: Arcs | Lines,
    profiles: ArcProfiles,
    handle: Handle,
    limits: GripperLimits,
    contact: ContactModel,
    stacked: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """The joint coordinate (N,) each of N planned paths leaves the mechanism at, and its
    outcome code (N,) int8: the contact model on every path in ``handle``'s frame, or with
    ``stacked`` (``planning.contact.stack_handles``) path ``i`` in handle ``i``'s.

    Paths are grouped by duration before they are chunked, so that little time is spent on the
    padding of short trajectories.
    """
    local = path.in_frame(handle.origin, handle.frame)
    q_final = np.empty(len(profiles.total))
    outcomes = np.empty(len(q_final), dtype=np.int8)
    order = np.argsort(profiles.total, kind="stable")
    for start in range(0, len(order), CHUNK):
        index = order[start : start + CHUNK]
        chunk = profiles.select(index)
        phi = chunk.at(sample_times(chunk.total, limits))
        a, b, c = local.select(index).components(phi)
        mine = take_handles(handle, index) if stacked else handle
        result = mine.contact(a, b, c, contact)
        q_final[index] = result.q_final
        outcomes[index] = result.outcome
    return q_final, outcomes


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
        path = primitive_paths(actions, primitive, self.grasp_point, self.handle_base)
        return path, plan_profiles(actions[:, 2], path.arm, self.limits)

    def final_states(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The joint coordinate (N,) the mechanism is left at by validated actions (N, width),
        and each action's outcome (N,) as int8 codes into ``planning.contact.OUTCOMES``
        (:func:`simulate_paths` of each primitive's actions)."""
        q_final = np.empty(len(actions))
        outcomes = np.empty(len(actions), dtype=np.int8)
        codes = self.space.primitive_codes(actions)
        for primitive in np.unique(codes):
            group = np.flatnonzero(codes == primitive)
            path, profiles = self.plan(actions[group], int(primitive))
            q_final[group], outcomes[group] = simulate_paths(
                path, profiles, self.handle, self.limits, self.contact
            )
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
class SetupBatch:
    """Many mechanisms' setups, their handles stacked, to execute one action on each at once
    (:meth:`rewards`). Build it once for a set of mechanisms (``SetupBatch.of``) and reuse it:
    stacking costs about what one step of a thousand mechanisms does."""

    setups: tuple[Setup, ...]
    tracks: np.ndarray
    """(N,) whether each mechanism is a slider (its handle a track)."""
    row: np.ndarray
    """(N,) each mechanism's row in the stack of its kind's handles."""
    stacks: dict[bool, Handle]
    """Slider or not -> the handles of that kind, stacked (``planning.contact.stack_handles``)."""
    grasp_point: np.ndarray
    """(N, 3) [m]."""
    handle_base: np.ndarray
    """(N, 3) [m]."""

    @classmethod
    def of(cls, setups: Sequence[Setup]) -> SetupBatch:
        """The batch of ``setups``, which must share their action space, gripper limits and
        contact model (one preset's defaults: ``Setup.build(params, preset, space=...)``)."""
        if not setups:
            raise PlanningError("a batch needs at least one setup")
        first = setups[0]
        shared = (first.space, first.limits, first.contact)
        if any((s.space, s.limits, s.contact) != shared for s in setups[1:]):
            raise PlanningError("a batch needs setups of one action space, limits and model")
        tracks = np.array([isinstance(s.handle, HandleTrack) for s in setups])
        row = np.empty(len(setups), dtype=np.int64)
        stacks = {}
        for kind in np.unique(tracks):
            members = np.flatnonzero(tracks == kind)
            row[members] = np.arange(len(members))
            stacks[bool(kind)] = stack_handles([setups[i].handle for i in members.tolist()])
        return cls(
            tuple(setups), tracks, row, stacks,
            np.stack([s.grasp_point for s in setups]), np.stack([s.handle_base for s in setups]),
        )  # fmt: skip

    def rewards(
        self, actions: np.ndarray, rows: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Rewards (K,) [m] and outcome codes (K,) int8 of raw actions (K, width), action ``k``
        executed on mechanism ``rows[k]`` (default: one action per mechanism, in order).

        The mechanisms of one kind and the actions of one primitive are planned and simulated
        together, each path in its own handle's frame, so the cost is that of ``rewards`` on
        one door with K actions; each result is what :func:`rewards` gives that try alone, to
        rounding (tests hold them to 1e-12 m).
        """
        first = self.setups[0]
        rows = np.arange(len(self.setups)) if rows is None else np.asarray(rows)
        actions = first.space.validate(actions, ndim=2)
        if len(actions) != len(rows):
            raise ActionError(f"{len(rows)} mechanisms but {len(actions)} actions: one each")
        codes = first.space.primitive_codes(actions)
        tracks = self.tracks[rows]
        values = np.empty(len(actions))
        outcomes = np.empty(len(actions), dtype=np.int8)
        for kind in np.unique(tracks):
            stack = self.stacks[bool(kind)]
            for primitive in np.unique(codes[tracks == kind]):
                group = np.flatnonzero((tracks == kind) & (codes == primitive))
                mechanisms = rows[group]
                handle = take_handles(stack, self.row[mechanisms])
                part = actions[group]
                path = primitive_paths(
                    part, int(primitive), self.grasp_point[mechanisms],
                    self.handle_base[mechanisms],
                )  # fmt: skip
                profiles = plan_profiles(part[:, 2], path.arm, first.limits)
                q_final, outcomes[group] = simulate_paths(
                    path, profiles, handle, first.limits, first.contact, stacked=True
                )
                values[group] = handle.displacement(q_final)
        return values, outcomes


def batch_rewards(setups: Sequence[Setup], actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One action on each of many mechanisms at once: rewards (N,) [m] and outcome codes (N,)
    int8 of raw actions (N, width), row ``i`` executed on ``setups[i]``
    (``SetupBatch.of(setups).rewards(actions)``; keep the batch to step the same mechanisms
    again)."""
    return SetupBatch.of(setups).rewards(actions)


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
