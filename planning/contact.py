"""The analytic quasi-static slip/jam contact model: how far a door (or a slider) follows the
gripper.

The grasp is a compliant hook: it transmits pulls, and the door is dragged, never pushed
backwards. Along the sampled gripper path ``x_0 .. x_{T-1}`` (``x_0`` = the grasp point):

- **Follow.** The door takes the configuration whose grasp point is closest to the gripper,
  clamped to ``[previous q, upper limit]``: ``q_k = clip(cummax_k q_free(x_k), lower, upper)``,
  with ``q_free = atan2(w, u)`` from the gripper's coordinates ``(u, w)`` in the circle's plane.
- **Slip.** Once the gripper-handle separation exceeds ``grasp_tolerance`` the gripper has lost
  the handle; the door stays where it was left.
- **Jam.** When a step's direction makes an angle with the handle's feasible direction (the unit
  Jacobian of the grasp point at the door's current q) larger than ``atan(1 / friction)``, the
  force lies outside the friction cone and cannot drag the handle: the door stops. Steps shorter
  than a nanometre (the padding after a trajectory's end) are not tested.
- **Limit.** The door stops at its upper joint limit.

The first event ends the motion; the outcome is ``completed`` when there is none. Each event is
located inside its step by linear interpolation (of the separation for a slip, of the direction
cosine for a jam, of the unclamped angle for the limit), so the final angle, and the reward, is a
continuous function of the action rather than one that jumps by whole control steps.

The door's grasp point moves on a circle about the hinge; :class:`HandleCircle` gives it in closed
form from :class:`doors.DoorKinematics` (tests hold it against Pinocchio). A slider's moves on a
straight track, :class:`HandleTrack` (from :class:`doors.SliderKinematics`), with the same four
events: the handle follows the gripper's coordinate along the track (both ways: the knob is
held), slips past the grasp tolerance, jams when a step leaves the friction cone about the track
(either way), and stops at either end.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

import doors
from planning.errors import ContactError
from planning.presets import length_scale

OUTCOMES = ("completed", "slipped", "jammed", "limit")
"""Outcome names, indexed by the integer codes of :class:`Contact`."""
COMPLETED, SLIPPED, JAMMED, LIMIT = range(4)

_MIN_STEP = 1e-9
"""Steps shorter than this [m] carry no direction and are not tested for a jam."""
_LIMIT_SLACK = 1e-9
"""The limit event needs the gripper to demand more than this [rad] past the limit, so that an
action whose goal is exactly the limit completes."""


GRASP_TOLERANCE = {"busybox": 0.012, "cabinet": 0.03, "room": 0.05}
"""Default grasp tolerance per preset [m]: 12 mm on ~0.1 m BusyBox doors, 3 cm on cabinets,
5 cm on room doors (a gripper's compliance grows more slowly than the door). They put the fraction
of random actions earning over half the optimum at 15-25 % on every preset (docs/planning.md);
a preset without an entry gets a tenth of its length scale."""


@dataclass(frozen=True)
class ContactModel:
    """Parameters of the slip/jam model; ``for_preset`` gives the defaults of a preset."""

    grasp_tolerance: float = 0.012
    """Largest gripper-handle separation the compliant grasp holds [m]."""
    friction: float = 0.5
    """Friction coefficient of the friction cone; half-angle ``atan(1 / friction)``, 63.4 deg."""

    def __post_init__(self) -> None:
        for name in ("grasp_tolerance", "friction"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ContactError(f"ContactModel.{name} must be positive and finite, got {value}")

    @classmethod
    def for_preset(cls, preset: str) -> ContactModel:
        """The default model of ``preset`` (:data:`GRASP_TOLERANCE`, friction 0.5)."""
        tolerance = GRASP_TOLERANCE.get(preset)
        return cls(grasp_tolerance=0.1 * length_scale(preset) if tolerance is None else tolerance)

    @property
    def jam_cosine(self) -> float:
        """Cosine of the friction cone's half-angle: steps below it jam."""
        return self.friction / np.hypot(1.0, self.friction)


@dataclass(frozen=True)
class HandleCircle:
    """The grasp point's circle about the hinge, in closed form.

    ``position(q) = centre + radius (cos q e1 + sin q e2)``, with ``e1`` towards the closed grasp
    point and ``e2 = axis x e1`` (the direction it opens in).
    """

    centre: np.ndarray
    """(3,) the circle's centre, on the hinge axis at the grasp point's height [m]."""
    e1: np.ndarray
    """(3,) unit vector from the centre to the grasp point at q = 0."""
    e2: np.ndarray
    """(3,) unit vector ``axis x e1``."""
    axis: np.ndarray
    """(3,) unit hinge axis (positive rotation opens)."""
    radius: float
    """Distance of the grasp point from the hinge axis [m]."""
    lower: float
    """Lower joint limit [rad]."""
    upper: float
    """Upper joint limit [rad]."""

    @classmethod
    def from_kinematics(cls, kinematics: doors.DoorKinematics) -> HandleCircle:
        """Read the hinge and the closed grasp point off a door's Pinocchio model."""
        axis = kinematics.hinge_axis / np.linalg.norm(kinematics.hinge_axis)
        offset = kinematics.handle_position(0.0) - kinematics.hinge_point
        centre = kinematics.hinge_point + np.dot(offset, axis) * axis
        radial = offset - np.dot(offset, axis) * axis
        radius = float(np.linalg.norm(radial))
        e1 = radial / radius
        lower, upper = kinematics.q_limits
        return cls(centre, e1, np.cross(axis, e1), axis, radius, lower, upper)

    @property
    def frame(self) -> np.ndarray:
        """(3, 3) rows ``e1, e2, axis``: world vectors to circle coordinates ((N, 3, 3) for
        stacked circles)."""
        return np.stack([self.e1, self.e2, self.axis], axis=-2)

    def position(self, q: np.ndarray | float) -> np.ndarray:
        """Grasp point at ``q``, shape ``q.shape + (3,)`` [m] (stacked circles: ``q`` (N,))."""
        q = np.asarray(q, dtype=np.float64)[..., None]
        radius = np.asarray(self.radius)[..., None]
        return self.centre + radius * (np.cos(q) * self.e1 + np.sin(q) * self.e2)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """d position / dq, shape ``q.shape + (3,)`` [m/rad]."""
        q = np.asarray(q, dtype=np.float64)[..., None]
        return self.radius * (np.cos(q) * self.e2 - np.sin(q) * self.e1)

    @property
    def origin(self) -> np.ndarray:
        """(3,) the origin of :attr:`frame`: the circle's centre [m]."""
        return self.centre

    def displacement(self, q: np.ndarray) -> np.ndarray:
        """Distance of the grasp point at ``q`` from where it is when the door is closed [m]."""
        return np.linalg.norm(self.position(q) - self.position(self.lower), axis=-1)

    def contact(self, u: np.ndarray, w: np.ndarray, z: np.ndarray, model: ContactModel) -> Contact:
        """The model on gripper paths given in the circle's frame: coordinates along ``e1``,
        ``e2`` and ``axis`` from its centre, each (N, T) [m]."""
        n, steps = u.shape
        # Per-path columns: one value for every path, or each its own (stacked circles).
        lower, upper, radius = (
            np.reshape(v, (-1, 1)) for v in (self.lower, self.upper, self.radius)
        )
        demanded = np.arctan2(w, u)
        demanded[:, 0] = lower[:, 0]  # the door starts closed
        demanded = np.maximum.accumulate(demanded, axis=1)
        q = np.clip(demanded, lower, upper)
        cos_q, sin_q = np.cos(q), np.sin(q)
        separation = np.sqrt((u - radius * cos_q) ** 2 + (w - radius * sin_q) ** 2 + z**2)
        # Direction cosine of step k (sample k-1 -> k) with the feasible direction at q_{k-1}.
        du, dw = np.diff(u, axis=1), np.diff(w, axis=1)
        length = np.sqrt(du**2 + dw**2 + np.diff(z, axis=1) ** 2)
        moving = length > _MIN_STEP
        along = -sin_q[:, :-1] * du + cos_q[:, :-1] * dw
        cosine = np.ones((n, steps))
        np.divide(along, length, out=cosine[:, 1:], where=moving)
        tests = (
            (separation > model.grasp_tolerance, separation, model.grasp_tolerance),
            (cosine < model.jam_cosine, cosine, model.jam_cosine),
            (demanded > upper + _LIMIT_SLACK, demanded, upper[:, 0]),
        )
        return _first_event(tests, q, upper[:, 0])


@dataclass(frozen=True)
class Contact:
    """What the door did under N gripper paths of T samples."""

    q: np.ndarray
    """(N, T) door angle at each sample [rad]; held at ``q_final`` from the event on."""
    q_final: np.ndarray
    """(N,) angle the door is left at [rad]."""
    outcome: np.ndarray
    """(N,) integer codes into :data:`OUTCOMES`."""
    event: np.ndarray
    """(N,) fractional sample index of the event (e.g. 41.3: 30 % into step 41 -> 42);
    ``inf`` when completed."""


@dataclass(frozen=True)
class HandleTrack:
    """The grasp point's straight track along a slider, in closed form.

    ``position(q) = rest + q axis`` for ``q`` in ``[lower, upper]`` [m]; ``across`` and
    ``normal`` complete the frame (``normal`` towards the robot).
    """

    rest: np.ndarray
    """(3,) the grasp point at rest (q = 0) [m]."""
    axis: np.ndarray
    """(3,) unit direction of +q."""
    across: np.ndarray
    """(3,) unit ``normal x axis``, in the board's plane."""
    normal: np.ndarray
    """(3,) unit normal of the board towards the robot."""
    lower: float
    """Lower joint limit [m]."""
    upper: float
    """Upper joint limit [m]."""

    @classmethod
    def from_kinematics(cls, kinematics: doors.SliderKinematics) -> HandleTrack:
        """Read the slide and the grasp point at rest off a slider's Pinocchio model."""
        axis = kinematics.slide_axis / np.linalg.norm(kinematics.slide_axis)
        normal = np.array([0.0, -1.0, 0.0])
        lower, upper = kinematics.q_limits
        return cls(kinematics.rest_point, axis, np.cross(normal, axis), normal, lower, upper)

    @property
    def origin(self) -> np.ndarray:
        """(3,) the origin of :attr:`frame`: the grasp point at rest [m]."""
        return self.rest

    @property
    def frame(self) -> np.ndarray:
        """(3, 3) rows ``axis, across, normal``: world vectors to track coordinates ((N, 3, 3)
        for stacked tracks)."""
        return np.stack([self.axis, self.across, self.normal], axis=-2)

    def position(self, q: np.ndarray | float) -> np.ndarray:
        """Grasp point at ``q``, shape ``q.shape + (3,)`` [m]."""
        return self.rest + np.asarray(q, dtype=np.float64)[..., None] * self.axis

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """d position / dq, shape ``q.shape + (3,)``: the axis everywhere."""
        return np.broadcast_to(self.axis, np.shape(q) + (3,)).copy()

    def displacement(self, q: np.ndarray) -> np.ndarray:
        """Distance of the grasp point at ``q`` from where it rests [m]."""
        return np.linalg.norm(self.position(q) - self.rest, axis=-1)

    def contact(self, s: np.ndarray, t: np.ndarray, y: np.ndarray, model: ContactModel) -> Contact:
        """The model on gripper paths given in the track's frame: coordinates along ``axis``,
        ``across`` and ``normal`` from the rest point, each (N, T) [m].

        The knob is held both ways, so the handle follows the gripper's coordinate along the
        axis, ``q_k = clip(s_k, lower, upper)``; a step jams when its direction makes an angle
        with the axis (either way) wider than the friction cone's; the limit is either end.
        """
        n, steps = s.shape
        lower, upper = (np.reshape(v, (-1, 1)) for v in (self.lower, self.upper))
        demanded = s.copy()
        demanded[:, 0] = 0.0  # the handle starts at rest
        q = np.clip(demanded, lower, upper)
        separation = np.sqrt((s - q) ** 2 + t**2 + y**2)
        ds = np.diff(s, axis=1)
        length = np.sqrt(ds**2 + np.diff(t, axis=1) ** 2 + np.diff(y, axis=1) ** 2)
        cosine = np.ones((n, steps))
        np.divide(np.abs(ds), length, out=cosine[:, 1:], where=length > _MIN_STEP)
        excess = np.maximum(demanded - upper, lower - demanded)
        beyond = excess > _LIMIT_SLACK
        k = np.argmax(beyond, axis=1)
        limit_stop = np.where(demanded[np.arange(n), k] > upper[:, 0], upper[:, 0], lower[:, 0])
        tests = (
            (separation > model.grasp_tolerance, separation, model.grasp_tolerance),
            (cosine < model.jam_cosine, cosine, model.jam_cosine),
            (beyond, excess, 0.0),
        )
        return _first_event(tests, q, limit_stop)


Handle = HandleCircle | HandleTrack
"""The grasp point's path of either mechanism: a door's circle or a slider's track."""


def stack_handles(handles: list[Handle]) -> Handle:
    """Handles of one kind as one whose every field has a leading axis, one row per handle: it
    runs :meth:`~HandleCircle.contact` on one path per handle at once (``planning.rollout``'s
    :func:`~planning.rollout.batch_rewards`)."""
    kind = type(handles[0])
    if any(type(h) is not kind for h in handles):
        raise ContactError("stacked handles must all be circles or all be tracks")
    fields = [f.name for f in dataclasses.fields(kind)]
    stacked = (np.stack([np.asarray(getattr(h, name)) for h in handles]) for name in fields)
    return cast(Any, kind)(*stacked)


def take_handles(handle: Handle, index: np.ndarray) -> Handle:
    """The rows ``index`` of stacked handles."""
    return type(handle)(*(getattr(handle, f.name)[index] for f in dataclasses.fields(handle)))


def simulate(handle: Handle, gripper: np.ndarray, model: ContactModel) -> Contact:
    """Run the model on gripper paths (N, T, 3) [m] (world frame) that start at the grasp point."""
    local = (gripper - handle.origin) @ handle.frame.T
    return handle.contact(local[..., 0], local[..., 1], local[..., 2], model)


def _first_event(
    tests: tuple[tuple[np.ndarray, np.ndarray, float | np.ndarray], ...],
    q: np.ndarray,
    limit_stop: np.ndarray | float,
) -> Contact:
    """The first of the slip, jam and limit events along each path, located inside its step.

    ``tests`` holds, per event, (flags (N, T), the value tested (N, T), its threshold); the
    event is where the value crosses the threshold, by linear interpolation in the step where
    the flag is first raised. ``q`` (N, T) is the joint coordinate the handle would follow,
    ``limit_stop`` where a limit event leaves it.
    """
    n, steps = q.shape
    kinds = (SLIPPED, JAMMED, LIMIT)
    rows = np.arange(n)
    events, stops = np.full((n, 3), np.inf), np.empty((n, 3))
    for column, (flags, value, threshold) in enumerate(tests):
        # Sample 0 never raises a flag, so argmax = 0 means "none"; keep k - 1 a valid index.
        k = np.argmax(flags, axis=1)
        hit = flags[rows, k]
        k = np.maximum(k, 1)
        before, after = value[rows, k - 1], value[rows, k]
        change = np.where(hit, after - before, 1.0)
        fraction = np.clip((threshold - before) / change, 0.0, 1.0)
        events[hit, column] = (k - 1 + fraction)[hit]
        stops[:, column] = q[rows, k - 1] + fraction * (q[rows, k] - q[rows, k - 1])
    stops[:, 2] = limit_stop  # q itself is clipped there, so interpolating it would undershoot
    first = np.argmin(events, axis=1)
    event = events[rows, first]
    happened = np.isfinite(event)
    outcome = np.where(happened, np.asarray(kinds)[first], COMPLETED)
    q_final = np.where(happened, stops[rows, first], q[:, -1])
    after_event = np.arange(steps)[None, :] > event[:, None]
    q = np.where(after_event, q_final[:, None], q)
    return Contact(q=q, q_final=q_final, outcome=outcome, event=event)
