"""The gripper's path: an arc about the action's axis, or a straight line, time-parameterised by
Ruckig.

The arc primitive (docs/conventions.md, "Action encoding") turns the grasp point about the axis
``omega = n x d`` through ``centre = handle_base + radius * d``, with ``d = (cos psi, 0, sin psi)``
and ``n = (0, -1, 0)``, by an angle ``phi(t)`` from 0 to ``goal``. ``phi(t)`` is Ruckig's
time-optimal, jerk-limited rest-to-rest profile; the gripper's tangential limits become angular
ones through its distance to the axis, ``hypot(radius, standoff)``. The line primitive moves the
grasp point along ``d`` by a distance ``s(t)`` from 0 to ``goal``, the same kind of profile under
the tangential limits themselves.

Ruckig solves one profile in about half a microsecond, but ``Trajectory.at_time`` costs as much
per call from Python, so the profiles are evaluated here in numpy from Ruckig's own segment data
(the durations and jerks of the 7-segment profile); a test holds this against ``at_time``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from doors.errors import require
from planning.errors import PlannerError
from planning.presets import length_scale

DOOR_NORMAL = np.array([0.0, -1.0, 0.0])
"""Normal of the door plane towards the robot; the arc always leaves the door along it."""


@dataclass(frozen=True)
class GripperLimits:
    """Tangential limits of the gripper along its arc, and the rate its path is sampled at.

    ``for_preset`` scales the limits with the preset's length scale ``L`` (its typical handle
    offset, ``planning.presets.length_scale``): speed ``1 L/s``, acceleration ``5 L/s^2``, jerk
    ``50 L/s^3``, at 100 Hz. A typical BusyBox action then lasts about 2 s, 200 steps.
    """

    max_speed: float = 0.1
    """Largest tangential speed of the gripper [m/s]."""
    max_acceleration: float = 0.5
    """Largest tangential acceleration [m/s^2]."""
    max_jerk: float = 5.0
    """Largest tangential jerk [m/s^3]."""
    control_rate: float = 100.0
    """Rate at which the path is sampled [Hz]."""

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_acceleration", "max_jerk", "control_rate"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise PlannerError(f"GripperLimits.{name} must be positive and finite, got {value}")

    @classmethod
    def for_preset(cls, preset: str) -> GripperLimits:
        """The default limits at the scale of ``preset``."""
        scale = length_scale(preset)
        return cls(max_speed=scale, max_acceleration=5 * scale, max_jerk=50 * scale)


class _Batch:
    """A dataclass whose fields are arrays over the same N actions."""

    def select(self, index: np.ndarray) -> Any:
        """The same batch restricted to the actions ``index``."""
        batch: Any = self  # each subclass is a dataclass
        return type(self)(*(getattr(self, f.name)[index] for f in fields(batch)))


@dataclass(frozen=True)
class ArcProfiles(_Batch):
    """Ruckig rest-to-rest profiles of the arc angle (a line's distance) for N actions, as arrays.

    Segment ``i`` of action ``n`` lasts ``durations[n, i]`` with constant jerk ``jerk[n, i]``
    and starts in state ``position[n, i], velocity[n, i], acceleration[n, i]``.
    """

    durations: np.ndarray
    """(N, 7) segment durations [s]."""
    jerk: np.ndarray
    """(N, 7) [rad/s^3]."""
    position: np.ndarray
    """(N, 8) angle at the segment boundaries [rad]."""
    velocity: np.ndarray
    """(N, 8) [rad/s]."""
    acceleration: np.ndarray
    """(N, 8) [rad/s^2]."""

    @classmethod
    def from_segments(cls, durations: np.ndarray, jerk: np.ndarray) -> ArcProfiles:
        """Profiles from rest at angle 0 with the given (N, 7) segment durations and jerks."""
        n = len(durations)
        position, velocity, acceleration = np.zeros((3, n, 8))
        for i in range(7):
            t, j = durations[:, i], jerk[:, i]
            a, v = acceleration[:, i], velocity[:, i]
            position[:, i + 1] = position[:, i] + t * (v + t * (a / 2 + t * j / 6))
            velocity[:, i + 1] = v + t * (a + t * j / 2)
            acceleration[:, i + 1] = a + t * j
        return cls(durations, jerk, position, velocity, acceleration)

    @property
    def total(self) -> np.ndarray:
        """(N,) duration of each profile [s]."""
        return self.durations.sum(axis=1)

    def at(self, times: np.ndarray) -> np.ndarray:
        """Arc angle at ``times`` (N, T) [s]; times past a profile's end give its goal [rad]."""
        n = len(self.durations)
        starts = np.concatenate([np.zeros((n, 1)), np.cumsum(self.durations, axis=1)], axis=1)
        times = np.minimum(times, starts[:, -1:])
        segment = np.zeros(times.shape, dtype=np.intp)
        for i in range(1, 7):
            segment += times >= starts[:, i : i + 1]
        # Flat indices into the (N, 8) tables: one gather per table instead of 2-D fancy indexing.
        flat = segment + 8 * np.arange(n)[:, None]
        jerk = np.concatenate([self.jerk, np.zeros((n, 1))], axis=1)
        dt = times - np.take(starts, flat)
        return np.take(self.position, flat) + dt * (
            np.take(self.velocity, flat)
            + dt * (np.take(self.acceleration, flat) / 2 + dt * np.take(jerk, flat) / 6)
        )


def plan_profiles(goals: np.ndarray, arm: np.ndarray, limits: GripperLimits) -> ArcProfiles:
    """Ruckig profiles ``0 -> goals[n]`` (N,) [rad] for a gripper ``arm[n]`` (N,) [m] from the axis.

    Only the segment durations and jerks are read from Ruckig (reading its boundary states from
    Python costs more than the solve); the states are integrated from rest in numpy.
    Raises PlannerError when Ruckig rejects an input or does not return ``Result.Working``, and
    doors.errors.MissingExtra when Ruckig (the ``sim`` extra) is not installed.
    """
    ruckig = require("ruckig", "sim")  # here, not at the top: `import planning` needs numpy only
    goals = np.asarray(goals, dtype=np.float64)
    arm = np.asarray(arm, dtype=np.float64)
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    trajectory = ruckig.Trajectory(1)
    durations, jerks = [], []
    rows = zip(
        goals.tolist(),
        (limits.max_speed / arm).tolist(),
        (limits.max_acceleration / arm).tolist(),
        (limits.max_jerk / arm).tolist(),
        strict=True,
    )
    for goal, speed, acceleration, jerk in rows:
        inp.target_position = [goal]
        inp.max_velocity = [speed]
        inp.max_acceleration = [acceleration]
        inp.max_jerk = [jerk]
        try:
            result = otg.calculate(inp, trajectory)
        except ruckig.RuckigError as error:
            message = " ".join(str(error).split())
            raise PlannerError(f"Ruckig rejected the arc of goal {goal:g} rad: {message}") from None
        if result != ruckig.Result.Working:
            raise PlannerError(f"Ruckig returned {result} for the arc of goal {goal:g} rad")
        profile = trajectory.profiles[0][0]
        durations.append(profile.t)
        jerks.append(profile.j)
    return ArcProfiles.from_segments(
        np.array(durations).reshape(-1, 7), np.array(jerks).reshape(-1, 7)
    )


@dataclass(frozen=True)
class Arcs(_Batch):
    """The gripper's arcs of N actions: ``centre + radial cos(phi) + tangent sin(phi)``."""

    centre: np.ndarray
    """(N, 3) rotation centre on the door plane [m]."""
    radial: np.ndarray
    """(N, 3) grasp point minus centre [m]."""
    tangent: np.ndarray
    """(N, 3) ``omega x radial`` [m]: the direction the gripper leaves in, scaled by the arm."""
    axis: np.ndarray
    """(N, 3) unit rotation axis ``omega``."""

    @property
    def arm(self) -> np.ndarray:
        """(N,) gripper distance to the axis [m]."""
        return np.linalg.norm(self.radial, axis=-1)

    def components(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The three coordinates (each N, T) of the gripper at arc angles ``phi`` (N, T) [m]."""
        cos, sin = np.cos(phi), np.sin(phi)
        return tuple(
            self.centre[:, i : i + 1]
            + self.radial[:, i : i + 1] * cos
            + self.tangent[:, i : i + 1] * sin
            for i in range(3)
        )

    def points(self, phi: np.ndarray) -> np.ndarray:
        """Gripper positions (N, T, 3) at arc angles ``phi`` (N, T) [m]."""
        return np.stack(self.components(phi), axis=-1)

    def in_frame(self, origin: np.ndarray, rotation: np.ndarray) -> Arcs:
        """The same arcs in the frame at ``origin`` (3,) with the rows of ``rotation`` (3, 3) as
        axes; or each arc in its own frame: ``origin`` (N, 3), ``rotation`` (N, 3, 3)."""
        return Arcs(
            rotate(self.centre - origin, rotation),
            rotate(self.radial, rotation),
            rotate(self.tangent, rotation),
            rotate(self.axis, rotation),
        )


def rotate(vectors: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``vectors`` (N, 3) in the frame whose axes are the rows of ``rotation``: one frame (3, 3),
    or one per vector (N, 3, 3)."""
    if rotation.ndim == 2:
        return vectors @ rotation.T
    return np.einsum("nij,nj->ni", rotation, vectors)


def arcs(actions: np.ndarray, grasp_point: np.ndarray, handle_base: np.ndarray) -> Arcs:
    """The arcs of ``actions`` (N, 3) from a grasp point (3,) standing off its base (3,) [m]
    (or each from its own, (N, 3) each).

    The base is on the door plane, so ``radial = -radius d + (grasp_point - handle_base)`` is
    perpendicular to ``omega``, and ``radial`` turns rigidly: the standoff is carried along.
    """
    psi, radius = actions[:, 0], actions[:, 1]
    d = np.stack([np.cos(psi), np.zeros_like(psi), np.sin(psi)], axis=-1)
    axis = np.cross(DOOR_NORMAL, d)
    centre = handle_base + radius[:, None] * d
    radial = grasp_point - centre
    return Arcs(centre, radial, np.cross(axis, radial), axis)


@dataclass(frozen=True)
class Lines(_Batch):
    """The gripper's straight lines of N actions: ``start + direction * s``."""

    start: np.ndarray
    """(N, 3) the grasp point [m]."""
    direction: np.ndarray
    """(N, 3) unit direction of the motion, in the board's plane."""

    @property
    def arm(self) -> np.ndarray:
        """(N,) ones: a line's profile is planned in metres, under the tangential limits."""
        return np.ones(len(self.start))

    def components(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The three coordinates (each N, T) of the gripper at distances ``s`` (N, T) [m]."""
        return tuple(self.start[:, i : i + 1] + self.direction[:, i : i + 1] * s for i in range(3))

    def points(self, s: np.ndarray) -> np.ndarray:
        """Gripper positions (N, T, 3) at distances ``s`` (N, T) [m]."""
        return np.stack(self.components(s), axis=-1)

    def in_frame(self, origin: np.ndarray, rotation: np.ndarray) -> Lines:
        """The same lines in the frame at ``origin`` with the rows of ``rotation`` as axes (one
        frame, or one per line, as :meth:`Arcs.in_frame`)."""
        return Lines(rotate(self.start - origin, rotation), rotate(self.direction, rotation))


def lines(actions: np.ndarray, grasp_point: np.ndarray) -> Lines:
    """The lines of ``actions`` (N, >= 1) from a grasp point (3,) (or each from its own, (N, 3)):
    along ``(cos psi, 0, sin psi)`` [m], where ``psi`` is the actions' first column."""
    psi = actions[:, 0]
    direction = np.stack([np.cos(psi), np.zeros_like(psi), np.sin(psi)], axis=-1)
    return Lines(np.broadcast_to(grasp_point, direction.shape).copy(), direction)


def sample_times(total: np.ndarray, limits: GripperLimits) -> np.ndarray:
    """Sample times (N, T) [s] at the control rate, ``T`` = the longest profile's count.

    Each row is ``k / rate`` clipped to that profile's duration, so shorter trajectories are
    padded with their final point and every row ends exactly at its goal. ``T >= 2``, so that even
    a zero goal has a (zero-length) step.
    """
    steps = max(2, int(np.ceil(np.max(total, initial=0.0) * limits.control_rate - 1e-9)) + 1)
    grid = np.arange(steps) / limits.control_rate
    return np.minimum(grid[None, :], np.asarray(total)[:, None])
