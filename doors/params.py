"""Door parameters (SI units), their validation, and the presets that sample them.

A :class:`DoorParams` is everything needed to build one door: its URDF, its kinematics, its images
and the rewards of actions on it. It is frozen and validated on construction, so a ``DoorParams``
that exists is a door that can be built. Frames and names are documented in
``docs/conventions.md``.
"""

from __future__ import annotations

import colorsys
import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar, Self

import numpy as np

from doors.errors import InvalidDoorParams, UnknownPreset

Color = tuple[float, float, float]
Range = tuple[float, float]


class ParamsRecord:
    """JSON conversions shared by the frozen parameter dataclasses (:class:`DoorParams`,
    :class:`doors.slider.SliderParams`). ``error`` is the class raised for a bad field."""

    error: ClassVar[type[InvalidDoorParams]] = InvalidDoorParams

    def to_dict(self) -> dict[str, Any]:
        """A JSON-safe dict (colours as lists) that :meth:`from_dict` turns back into it."""
        return {
            f.name: list(value) if isinstance(value, tuple) else value
            for f in dataclasses.fields(self)  # type: ignore[arg-type]
            for value in [getattr(self, f.name)]
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Self:
        """Build from :meth:`to_dict` output, or a hand-written dict of the same keys.

        An unknown key, or a missing one of a field without a default, raises :attr:`error`
        (an InvalidDoorParams) naming it. The fields with a default may be left out and then
        take it: ``density`` (600), ``handle_density`` (1200), ``damping`` (0), ``friction``
        (0), ``door_color`` (0.8, 0.6, 0.4) (a slider's ``slider_color`` (0.8, 0.6, 0.4)),
        ``handle_color`` (0.1, 0.1, 0.1), ``frame_color`` (0.9, 0.9, 0.9).
        """
        if not isinstance(data, dict):
            raise cls.error("params", f"expected a JSON object, got {type(data).__name__}")
        fields = dataclasses.fields(cls)  # type: ignore[arg-type]
        names = {f.name for f in fields}
        for key in data:
            if key not in names:
                raise cls.error(str(key), "unknown parameter")
        required = [
            f.name
            for f in fields
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        ]
        for name in required:
            if name not in data:
                raise cls.error(name, "missing")
        values: dict[str, Any] = {
            key: tuple(value) if isinstance(value, list) else value for key, value in data.items()
        }
        return cls(**values)

    def replace(self, **changes: Any) -> Self:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]


@dataclass(frozen=True)
class DoorParams(ParamsRecord):
    """Kinematic, geometric, inertial and visual parameters of one revolute door.

    All lengths in metres, angles in radians, densities in kg/m³, colours RGB in [0, 1].
    The world frame (origin at the bottom-centre of the board's front face, ``x`` right as seen by
    the robot, ``z`` up, ``y`` away from the robot) is described in ``docs/conventions.md``.
    """

    width: float
    """Door leaf width along ``x`` [m]."""
    height: float
    """Door leaf height along ``z`` [m]."""
    thickness: float
    """Door leaf thickness along ``y`` [m]; the closed leaf occupies ``y ∈ [-thickness, 0]``."""
    hinge_side: str
    """``"left"`` or ``"right"``: the leaf edge, as seen by the robot, that carries the hinge."""
    handle_offset: float
    """Distance from the hinge axis to the handle, measured along the door [m]."""
    handle_height: float
    """Height of the handle's centre above the door's bottom edge [m]."""
    handle_length: float
    """Length of the vertical handle bar [m]."""
    handle_radius: float
    """Radius of the handle bar [m]."""
    handle_standoff: float
    """Distance from the door's front surface to the bar's axis, where the gripper grasps [m]."""
    opening_limit: float
    """Upper joint limit of the hinge, in (0, π] [rad]; the lower limit is 0 (closed)."""
    board_width: float
    """Width of the fixed board (frame) behind the door [m]."""
    board_height: float
    """Height of the fixed board [m]."""
    board_thickness: float
    """Thickness of the fixed board along ``y`` [m]."""
    door_x: float
    """Horizontal position of the door's centre on the board, from the board's centre [m]."""
    door_z: float
    """Height of the door's bottom edge above the board's bottom edge [m]."""
    density: float = 600.0
    """Density of the door leaf [kg/m³]; the leaf's mass follows from its box volume."""
    handle_density: float = 1200.0
    """Density of the handle (bar and posts) [kg/m³]."""
    damping: float = 0.0
    """Viscous damping of the hinge [N·m·s/rad]."""
    friction: float = 0.0
    """Coulomb friction of the hinge [N·m]."""
    door_color: Color = (0.8, 0.6, 0.4)
    """RGB colour of the door leaf."""
    handle_color: Color = (0.1, 0.1, 0.1)
    """RGB colour of the handle."""
    frame_color: Color = (0.9, 0.9, 0.9)
    """RGB colour of the board and the hinge barrel."""

    def __post_init__(self) -> None:
        _validate(self)

    # Derived quantities -------------------------------------------------------------------------
    @property
    def hinge_sign(self) -> float:
        """+1 when the leaf extends to ``+x`` from the hinge (hinge on the left), else -1."""
        return 1.0 if self.hinge_side == "left" else -1.0

    @property
    def hinge_x(self) -> float:
        """``x`` of the hinge axis in the world frame [m]."""
        return self.door_x - self.hinge_sign * self.width / 2

    @property
    def handle_grasp_radius(self) -> float:
        """Distance from the hinge axis to the grasp point (the handle frame's origin) [m]."""
        return math.hypot(self.handle_offset, self.handle_standoff)

    @property
    def door_mass(self) -> float:
        """Mass of the leaf [kg]."""
        return self.density * self.width * self.height * self.thickness

    @property
    def size(self) -> float:
        """The door's length scale: its width [m]."""
        return self.width

    @property
    def moving_width(self) -> float:
        """Width of the part that moves: the leaf's [m]."""
        return self.width

    @property
    def centre(self) -> np.ndarray:
        """(3,) the middle of the closed leaf on the board's front face [m]."""
        return np.array([self.door_x, 0.0, self.door_z + 0.5 * self.height])

    @property
    def moving_box(self) -> tuple[float, float, float, float]:
        """``(left, right, bottom, top)`` of the closed leaf on the board [m]: ``x`` and ``z``."""
        left = self.door_x - 0.5 * self.width
        return left, left + self.width, self.door_z, self.door_z + self.height

    @property
    def moving_mass(self) -> float:
        """Mass of everything the hinge carries: the leaf and the handle [kg]."""
        return self.door_mass + self.handle_mass

    @property
    def handle_post_length(self) -> float:
        """Length of each of the two posts that hold the bar off the door [m]."""
        return self.handle_standoff

    @property
    def handle_mass(self) -> float:
        """Mass of the handle: the bar plus two square posts of side ``handle_radius`` [kg]."""
        bar = math.pi * self.handle_radius**2 * self.handle_length
        posts = 2 * self.handle_radius**2 * self.handle_post_length
        return self.handle_density * (bar + posts)

    @classmethod
    def sample(cls, rng: np.random.Generator, preset: str = "busybox") -> DoorParams:
        """Draw a door from a preset's distribution (see :data:`PRESETS`)."""
        return get_preset(preset).sample(rng)


# Validation ------------------------------------------------------------------------------------
_POSITIVE = (
    "width",
    "height",
    "thickness",
    "handle_offset",
    "handle_height",
    "handle_length",
    "handle_radius",
    "handle_standoff",
    "opening_limit",
    "board_width",
    "board_height",
    "board_thickness",
    "density",
    "handle_density",
)
_NON_NEGATIVE = ("damping", "friction", "door_z")
_ANY_SIGN = ("door_x",)
_COLORS = ("door_color", "handle_color", "frame_color")


def _as_float(error: type[InvalidDoorParams], name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise error(name, f"must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise error(name, f"must be finite, got {value}")
    return value


def check_fields(
    record: ParamsRecord,
    positive: tuple[str, ...],
    non_negative: tuple[str, ...],
    any_sign: tuple[str, ...],
    colors: tuple[str, ...],
) -> None:
    """Normalise a record's numbers to float and its colours to RGB tuples, raising its
    :attr:`~ParamsRecord.error` for a non-number, a non-finite value, a sign out of range or a
    colour outside [0, 1]. Called from ``__post_init__`` of a frozen dataclass."""
    error = record.error
    for name in positive + non_negative + any_sign:
        value = _as_float(error, name, getattr(record, name))
        object.__setattr__(record, name, value)  # normalise ints and numpy scalars to float
        if name in positive and value <= 0:
            raise error(name, f"must be positive, got {value}")
        if name in non_negative and value < 0:
            raise error(name, f"must be non-negative, got {value}")
    for name in colors:
        color = getattr(record, name)
        if not isinstance(color, (tuple, list)) or len(color) != 3:
            raise error(name, f"must be three RGB values, got {color!r}")
        channels = tuple(_as_float(error, name, c) for c in color)
        if any(c < 0 or c > 1 for c in channels):
            raise error(name, f"RGB values must lie in [0, 1], got {channels}")
        object.__setattr__(record, name, channels)


def _validate(p: DoorParams) -> None:
    check_fields(p, _POSITIVE, _NON_NEGATIVE, _ANY_SIGN, _COLORS)
    if p.hinge_side not in ("left", "right"):
        raise InvalidDoorParams("hinge_side", f"must be 'left' or 'right', got {p.hinge_side!r}")
    if p.opening_limit > math.pi:
        raise InvalidDoorParams("opening_limit", f"must lie in (0, π], got {p.opening_limit}")
    if p.handle_offset + p.handle_radius > p.width:
        raise InvalidDoorParams(
            "handle_offset",
            f"handle outside the door: offset {p.handle_offset} + bar radius {p.handle_radius} "
            f"exceeds the width {p.width}",
        )
    half_bar = p.handle_length / 2
    if p.handle_height - half_bar < 0 or p.handle_height + half_bar > p.height:
        raise InvalidDoorParams(
            "handle_height",
            f"handle outside the door: a bar of length {p.handle_length} centred at "
            f"{p.handle_height} does not fit in the height {p.height}",
        )
    if abs(p.door_x) + p.width / 2 > p.board_width / 2 + 1e-12:
        raise InvalidDoorParams("door_x", "the door extends past the board's side edges")
    if p.door_z + p.height > p.board_height + 1e-12:
        raise InvalidDoorParams("door_z", "the door extends past the board's top edge")


# Presets ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Preset:
    """A sampling distribution over doors. Every range is ``(low, high)``, sampled uniformly.

    ``handle_height`` is an absolute range [m]; ``None`` means anywhere on the door that the bar
    fits. ``handle_offset_fraction`` is the hinge-to-handle distance as a fraction of the width,
    sampled independently of the width so that it is a real unknown.
    """

    name: str
    description: str
    width: Range
    height: Range
    thickness: Range
    handle_offset_fraction: Range
    handle_length: Range
    handle_radius: Range
    handle_standoff: Range
    opening_limit: Range
    board_margin: Range
    """Board visible around the door on each side [m], sampled per side."""
    board_thickness: Range
    density: Range
    handle_density: Range
    damping: Range
    friction: Range
    handle_height: Range | None = None

    def sample(self, rng: np.random.Generator) -> DoorParams:
        """Draw one door. Deterministic given the generator's state."""

        def uniform(bounds: Range) -> float:
            return float(rng.uniform(*bounds))

        width = uniform(self.width)
        height = uniform(self.height)
        handle_radius = uniform(self.handle_radius)
        handle_offset = min(uniform(self.handle_offset_fraction) * width, width - handle_radius)
        handle_length = min(uniform(self.handle_length), 0.6 * height)
        half_bar = handle_length / 2
        if self.handle_height is None:
            handle_height = float(rng.uniform(half_bar, height - half_bar))
        else:
            low = max(self.handle_height[0], half_bar)
            high = min(self.handle_height[1], height - half_bar)
            handle_height = float(rng.uniform(low, max(low, high)))
        left, right, bottom, top = (uniform(self.board_margin) for _ in range(4))
        board_width = width + left + right
        door_color, handle_color, frame_color = sample_colors(rng)
        return DoorParams(
            width=width,
            height=height,
            thickness=uniform(self.thickness),
            hinge_side="left" if rng.random() < 0.5 else "right",
            handle_offset=handle_offset,
            handle_height=handle_height,
            handle_length=handle_length,
            handle_radius=handle_radius,
            handle_standoff=uniform(self.handle_standoff),
            opening_limit=uniform(self.opening_limit),
            board_width=board_width,
            board_height=height + bottom + top,
            board_thickness=uniform(self.board_thickness),
            door_x=-board_width / 2 + left + width / 2,
            door_z=bottom,
            density=uniform(self.density),
            handle_density=uniform(self.handle_density),
            damping=uniform(self.damping),
            friction=uniform(self.friction),
            door_color=door_color,
            handle_color=handle_color,
            frame_color=frame_color,
        )


def sample_colors(rng: np.random.Generator) -> tuple[Color, Color, Color]:
    """Door, handle and frame colours, far enough apart in RGB that images tell them apart."""
    hue = rng.random()
    door = colorsys.hsv_to_rgb(hue, rng.uniform(0.3, 0.8), rng.uniform(0.55, 0.9))
    # The handle is dark or bright against the door, on a hue a third of the circle away.
    handle = colorsys.hsv_to_rgb(
        (hue + rng.uniform(0.3, 0.7)) % 1.0, rng.uniform(0.6, 1.0), rng.uniform(0.15, 0.35)
    )
    frame = colorsys.hsv_to_rgb(rng.random(), rng.uniform(0.0, 0.25), rng.uniform(0.85, 1.0))
    return tuple(door), tuple(handle), tuple(frame)  # type: ignore[return-value]


PRESETS: dict[str, Preset] = {
    preset.name: preset
    for preset in (
        Preset(
            name="busybox",
            description="The paper's scale: BusyBox doors (robustrobotics/honda_cmm) on a board.",
            width=(0.08, 0.15),
            height=(0.05, 0.15),
            thickness=(0.008, 0.012),
            handle_offset_fraction=(0.5, 0.95),
            handle_length=(0.015, 0.035),
            handle_radius=(0.003, 0.005),
            handle_standoff=(0.012, 0.025),
            opening_limit=(0.70 * math.pi, 0.80 * math.pi),
            board_margin=(0.02, 0.06),
            board_thickness=(0.01, 0.02),
            density=(900.0, 1300.0),
            handle_density=(1000.0, 1400.0),
            damping=(0.0, 0.01),
            friction=(0.0, 0.005),
        ),
        Preset(
            name="cabinet",
            description="Kitchen cabinet doors with a bar handle near the free edge.",
            width=(0.30, 0.60),
            height=(0.40, 0.90),
            thickness=(0.016, 0.022),
            handle_offset_fraction=(0.60, 0.95),
            handle_length=(0.08, 0.20),
            handle_radius=(0.005, 0.008),
            handle_standoff=(0.025, 0.040),
            opening_limit=(0.55 * math.pi, 0.70 * math.pi),
            board_margin=(0.02, 0.10),
            board_thickness=(0.016, 0.022),
            density=(500.0, 800.0),
            handle_density=(2700.0, 7800.0),
            damping=(0.0, 0.2),
            friction=(0.0, 0.1),
        ),
        Preset(
            name="room",
            description="Room doors, DoorGym's ranges: 0.75–1.2 m wide, 2.0–2.5 m tall, "
            "handle at 0.86–1.22 m.",
            width=(0.75, 1.20),
            height=(2.00, 2.50),
            thickness=(0.035, 0.045),
            handle_offset_fraction=(0.80, 0.95),
            handle_length=(0.10, 0.20),
            handle_radius=(0.008, 0.012),
            handle_standoff=(0.050, 0.070),
            opening_limit=(0.45 * math.pi, 0.60 * math.pi),
            board_margin=(0.05, 0.15),
            board_thickness=(0.08, 0.12),
            density=(400.0, 700.0),
            handle_density=(7000.0, 8000.0),
            damping=(0.0, 2.0),
            friction=(0.0, 1.0),
            handle_height=(0.86, 1.22),
        ),
    )
}


def get_preset(name: str) -> Preset:
    """The preset called ``name``; raises :class:`UnknownPreset` (an ``InvalidDoorParams``)."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise UnknownPreset(str(name), tuple(PRESETS)) from None
