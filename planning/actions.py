"""The action space of the opening primitives, its sampling distribution and features.

Two primitives (docs/conventions.md, "Action encoding"):

- **arc** ``(psi [rad], radius [m], goal [rad])``: the rotation centre is at
  ``handle_base + radius * (cos psi, 0, sin psi)``, the axis is ``n x d`` with ``n = (0, -1, 0)``,
  and the gripper turns the grasp point by ``goal`` about it (the door's primitive);
- **line** ``(psi [rad], 0, goal [m])``: the gripper moves the grasp point in a straight line by
  ``goal`` along ``(cos psi, 0, sin psi)``, in the board's plane (the slider's primitive).

One array layout holds both: ``(psi, radius, goal, primitive)``, ``primitive`` 0 for an arc and
1 for a line. A space of arcs alone (the default, ``ActionSpace(preset)``) drops that constant
column, so its actions are ``(psi, radius, goal)``, as every door store holds them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from doors.params import DoorParams
from planning.errors import ActionError
from planning.presets import (
    handle_offset_range,
    opening_limit_range,
    slider_axis_angles,
    slider_reach_range,
)

if TYPE_CHECKING:
    from doors import Mechanism

TWO_PI = 2.0 * np.pi
PRIMITIVES = ("arc", "line")
"""The primitives, indexed by their code in the ``primitive`` column."""
ARC, LINE = range(2)
ACTION_COLUMNS = ("psi", "radius", "goal", "primitive")
"""The columns of an action of a space with both primitives (an arcs-only space has the first
three)."""
ARC_COLUMNS = 3
MECHANISM_PRIMITIVES = {"door": ("arc",), "slider": ("line",)}
"""The primitive that follows each mechanism kind's own path (``doors.MECHANISMS``)."""


def primitives_for(mechanisms: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """The primitives of a set of mechanism kinds: each kind's own, in :data:`PRIMITIVES`'
    order (doors alone: arcs alone, the layout every door store has)."""
    own = {name for kind in mechanisms for name in MECHANISM_PRIMITIVES[kind]}
    return tuple(name for name in PRIMITIVES if name in own)


@dataclass(frozen=True)
class ActionSpace:
    """Bounds, sampling distribution and learning features of the actions of one preset.

    Bounds of an arc: ``psi`` in ``[0, 2 pi)``; ``radius`` from half the preset's smallest handle
    offset to 1.5 times its largest; ``goal`` from 0 to the preset's largest opening limit. A
    line: ``psi`` in ``[0, 2 pi)``, ``radius`` 0, ``goal`` from 0 to the largest distance the
    preset's sliders can move (``SliderPreset.reach``).

    Sampling (see docs/planning.md for the measured fraction of good actions per preset): each
    action's primitive is uniform over ``primitives``. An arc's ``psi`` is, with probability
    ``uniform_weight``, uniform on the circle, otherwise von Mises with concentration ``kappa``
    around 0 or pi (equally likely: the side hinges of real doors); ``radius`` is uniform over
    the preset's handle offsets; ``goal`` is uniform from ``goal_min_fraction`` times its upper
    bound to the upper bound. A line's direction is uniform on the circle where the preset's
    sliders run in any direction, else drawn as an arc's ``psi`` about their axes; its distance
    is uniform over the sliders' reach.
    """

    preset: str = "busybox"
    uniform_weight: float = 0.1
    kappa: float = 200.0
    goal_min_fraction: float = 0.6
    primitives: tuple[str, ...] = ("arc",)
    """The primitives sampled (and accepted); any other set than arcs alone adds the
    ``primitive`` column."""
    low: np.ndarray = field(init=False, repr=False, compare=False)
    high: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not 0.0 <= self.uniform_weight <= 1.0:
            raise ActionError(f"uniform_weight must lie in [0, 1], got {self.uniform_weight}")
        if not self.kappa > 0.0:
            raise ActionError(f"kappa must be positive, got {self.kappa}")
        if not 0.0 <= self.goal_min_fraction < 1.0:
            raise ActionError(f"goal_min_fraction must lie in [0, 1), got {self.goal_min_fraction}")
        primitives = tuple(self.primitives)
        unknown = [name for name in primitives if name not in PRIMITIVES]
        if unknown or not primitives or len(set(primitives)) != len(primitives):
            raise ActionError(
                f"primitives must be distinct names among {', '.join(PRIMITIVES)}, got {primitives}"
            )
        object.__setattr__(self, "primitives", tuple(p for p in PRIMITIVES if p in primitives))
        bounds = self.primitive_bounds()
        low = np.min([low for _, low, _ in bounds], axis=0)
        high = np.max([high for _, _, high in bounds], axis=0)
        if self.width > ARC_COLUMNS:
            low, high = np.append(low, 0.0), np.append(high, len(PRIMITIVES) - 1)
        for bound in (low, high):
            bound.flags.writeable = False
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @classmethod
    def for_actions(cls, preset: str, actions: np.ndarray) -> ActionSpace:
        """The space whose layout ``actions`` have: arcs alone for 3 columns, both primitives
        for 4; any other width is an ActionError naming the layouts."""
        width = np.shape(actions)[-1] if np.ndim(actions) else 0
        if width == ARC_COLUMNS:
            return cls(preset)
        if width == len(ACTION_COLUMNS):
            return cls(preset, primitives=PRIMITIVES)
        raise ActionError(
            f"actions must have 3 columns (psi, radius, goal) or 4 ({', '.join(ACTION_COLUMNS)}), "
            f"got shape {np.shape(actions)}"
        )

    @property
    def width(self) -> int:
        """Columns of an action: 3 for arcs alone, 4 with the ``primitive`` column."""
        return ARC_COLUMNS if self.primitives == ("arc",) else len(ACTION_COLUMNS)

    @property
    def feature_dim(self) -> int:
        """Width of :meth:`features`: 4 for arcs alone, 5 with both primitives."""
        return self.width + 1

    def primitive_codes(self, actions: np.ndarray) -> np.ndarray:
        """The primitive code (``ARC`` or ``LINE``) of each of validated ``actions`` (...,)."""
        if self.width == ARC_COLUMNS:
            return np.zeros(np.shape(actions)[:-1], dtype=np.int64)
        return np.asarray(actions)[..., 3].astype(np.int64)

    def validate(self, actions: np.ndarray, ndim: int | None = None) -> np.ndarray:
        """Return ``actions`` as float64 of shape (..., width), or raise ActionError naming the
        problem.

        ``ndim`` (1: one action, 2: a batch (N, width)) also pins the number of dimensions.
        A tolerance of 1e-6 (relative to each bound's scale) admits values rounded through
        float32, as the dataset stores them.
        """
        a = np.asarray(actions, dtype=np.float64)
        columns = ", ".join(ACTION_COLUMNS[: self.width])
        shape = {1: f"({self.width},)", 2: f"(N, {self.width})"}.get(
            ndim or 0, f"(..., {self.width})"
        )
        if a.ndim == 0 or a.shape[-1] != self.width or (ndim is not None and a.ndim != ndim):
            raise ActionError(f"actions must have shape {shape} = ({columns}), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ActionError("actions contain NaN or infinite values")
        codes = np.zeros(a.shape[:-1], dtype=np.int64)
        if self.width > ARC_COLUMNS:
            allowed = [PRIMITIVES.index(name) for name in self.primitives]
            bad = ~np.isin(a[..., 3], allowed)
            if np.any(bad):
                raise ActionError(
                    f"primitive = {a[..., 3][bad].flat[0]:g} is not one of {allowed} "
                    f"({', '.join(self.primitives)})"
                )
            codes = a[..., 3].astype(np.int64)
        for code, low, high in self.primitive_bounds():
            rows = codes == code
            tol = 1e-6 * np.maximum(1.0, np.abs(high))
            for i, name in enumerate(("psi", "radius", "goal")):
                values = a[..., i][rows]
                bad = (values < low[i] - tol[i]) | (values > high[i] + tol[i])
                if np.any(bad):
                    raise ActionError(
                        f"{name} = {values[bad].flat[0]:g} is outside [{low[i]:g}, {high[i]:g}] "
                        f"of the {self.preset!r} action space's {PRIMITIVES[code]}s"
                    )
        return a

    def primitive_bounds(self) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """(code, low (3,), high (3,)) of each primitive's ``psi, radius, goal``."""
        bounds = []
        if "arc" in self.primitives:
            offset_lo, offset_hi = handle_offset_range(self.preset)
            limit_hi = opening_limit_range(self.preset)[1]
            arc = (
                np.array([0.0, 0.5 * offset_lo, 0.0]),
                np.array([TWO_PI, 1.5 * offset_hi, limit_hi]),
            )
            bounds.append((ARC, *arc))
        if "line" in self.primitives:
            reach_hi = slider_reach_range(self.preset)[1]
            bounds.append((LINE, np.zeros(3), np.array([TWO_PI, 0.0, reach_hi])))
        return bounds

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """Draw ``n`` actions, shape (n, width), float64, from the documented distribution."""
        if n < 0:
            raise ActionError(f"n must be non-negative, got {n}")
        if self.width == ARC_COLUMNS:
            return self._sample_arcs(rng, n)
        codes = np.array([PRIMITIVES.index(p) for p in self.primitives])[
            rng.integers(0, len(self.primitives), size=n)
        ]
        out = np.zeros((n, len(ACTION_COLUMNS)))
        out[:, 3] = codes
        arcs, lines = codes == ARC, codes == LINE
        out[arcs, :3] = self._sample_arcs(rng, int(arcs.sum()))
        out[lines, :3] = self._sample_lines(rng, int(lines.sum()))
        return out

    def _psi(self, rng: np.random.Generator, n: int, centres: np.ndarray) -> np.ndarray:
        """Angles (n,): uniform with probability ``uniform_weight``, else von Mises about one of
        ``centres`` chosen uniformly."""
        centre = centres[rng.integers(0, len(centres), size=n)]
        concentrated = centre + rng.vonmises(0.0, self.kappa, size=n)
        uniform = rng.uniform(0.0, TWO_PI, size=n)
        return np.where(rng.random(n) < self.uniform_weight, uniform, concentrated) % TWO_PI

    def _sample_arcs(self, rng: np.random.Generator, n: int) -> np.ndarray:
        psi = self._psi(rng, n, np.array([0.0, np.pi]))
        radius = rng.uniform(*handle_offset_range(self.preset), size=n)
        goal_hi = opening_limit_range(self.preset)[1]
        goal = rng.uniform(self.goal_min_fraction * goal_hi, goal_hi, size=n)
        return np.stack([psi, radius, goal], axis=-1)

    def _sample_lines(self, rng: np.random.Generator, n: int) -> np.ndarray:
        axes = slider_axis_angles(self.preset)
        if axes is None:
            psi = rng.uniform(0.0, TWO_PI, size=n)
        else:  # a track is run both ways: its direction and the opposite one
            both_ways = np.concatenate([axes, np.add(axes, np.pi)]) % TWO_PI
            psi = self._psi(rng, n, np.unique(both_ways))
        distance = rng.uniform(*slider_reach_range(self.preset), size=n)
        return np.stack([psi, np.zeros(n), distance], axis=-1)

    def features(self, actions: np.ndarray) -> np.ndarray:
        """Normalised features, float32 of shape (..., feature_dim): cos psi, sin psi, radius,
        goal, and with both primitives a last 0/1 feature that marks a line.

        Radius and goal are mapped affinely from each primitive's [low, high] to [-1, 1]; a
        line's radius feature is 0.
        """
        a = self.validate(actions)
        codes = self.primitive_codes(a)
        scaled = np.zeros(a.shape[:-1] + (2,))
        for code, low, high in self.primitive_bounds():
            rows = codes == code
            span = np.where(high[1:] > low[1:], high[1:] - low[1:], 1.0)
            values = 2.0 * (a[..., 1:3][rows] - low[1:]) / span - 1.0
            values[:, high[1:] <= low[1:]] = 0.0  # a constant column (a line's radius)
            scaled[rows] = values
        psi = a[..., 0]
        parts = [np.cos(psi)[..., None], np.sin(psi)[..., None], scaled]
        if self.width > ARC_COLUMNS:
            parts.append((codes == LINE)[..., None].astype(np.float64))
        return np.concatenate(parts, axis=-1).astype(np.float32)


def optimal_action(params: Mechanism) -> np.ndarray:
    """The action that moves the mechanism as far as it goes, along its own path; float64.

    A door ``doors.DoorParams``: ``(pi if hinge_side == "left" else 0, handle_offset,
    opening_limit)``, shape (3,), the arc that reproduces the grasp point's circle (the hinge
    axis lies on the front surface, so the handle base is exactly ``handle_offset`` from it).
    A slider ``doors.SliderParams``: the line along its track, the way it reaches furthest (its
    axis when tied), by that reach: ``(psi, 0, reach, 1)``, shape (4,).
    """
    if isinstance(params, DoorParams):
        psi = np.pi if params.hinge_side == "left" else 0.0
        return np.array([psi, params.handle_offset, params.opening_limit], dtype=np.float64)
    psi = params.axis_angle if params.upper >= -params.lower else params.axis_angle + np.pi
    return np.array([psi % TWO_PI, 0.0, params.reach, LINE], dtype=np.float64)
