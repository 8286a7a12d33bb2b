"""Slider parameters (SI units), their validation, and the presets that sample them.

A :class:`SliderParams` is to a prismatic slider what :class:`doors.DoorParams` is to a door:
everything needed to build it (URDF, MJCF, kinematics, rewards). A carriage carrying a knob
slides along a straight track on the board's front face; the track takes any direction in the
board's plane. It is frozen and validated on construction. Frames and names are documented in
``docs/conventions.md`` and ``docs/urdf.md``.

The presets follow CPP's BusyBox sliders (robustrobotics/honda_cmm, ``gen/generator_busybox.py``):
a travel uniform over a range, an axis at any angle in the board's plane, the handle resting at
the middle of its travel. ``cabinet`` and ``room`` are drawer-scale sliders that rest closed at
one end of a horizontal track and open one way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from doors.errors import InvalidSliderParams, UnknownPreset
from doors.params import Color, ParamsRecord, Range, check_fields, sample_colors

TWO_PI = 2.0 * math.pi
GRAVITY = 9.81
"""Standard gravity [m/s²], along -z: the engines' (``planning.grasp``) and the presets'."""
RAIL_FRACTION = 0.25
"""The track's depth, as a fraction of the carriage's thickness: the carriage rides on it, clear of
the board, so that no engine's contact between carriage and board brakes the slide."""


@dataclass(frozen=True)
class SliderParams(ParamsRecord):
    """Kinematic, geometric, inertial and visual parameters of one prismatic slider.

    All lengths in metres, angles in radians, densities in kg/m³, damping in N·s/m, friction in N,
    colours RGB in [0, 1]. The world frame is the door's (origin at the bottom-centre of the
    board's front face, ``x`` right as seen by the robot, ``z`` up, ``y`` away from the robot).
    The joint coordinate ``q`` [m] is the handle's displacement along the slide from where it
    rests; it ranges over ``[-rest_fraction * travel, (1 - rest_fraction) * travel]``.
    """

    travel: float
    """Length of the track the handle can move along [m]."""
    rest_fraction: float
    """Where on its travel the handle rests (q = 0), in [0, 1]: 0 at the track's start (it moves
    only along +axis), 0.5 in the middle (CPP's sliders), 1 at its end."""
    axis_angle: float
    """Direction of +q in the board's plane, in [0, 2π) [rad]: ``(cos a, 0, sin a)``, from ``+x``
    towards ``+z``."""
    track_x: float
    """``x`` of the middle of the track, from the board's centre [m]."""
    track_z: float
    """Height of the middle of the track above the board's bottom edge [m]."""
    carriage_length: float
    """Length of the carriage along the slide [m]."""
    carriage_width: float
    """Width of the carriage across the slide, in the board's plane [m]."""
    carriage_thickness: float
    """Thickness of the carriage along ``y``; it rides on the track, in front of the board:
    ``y ∈ [-rail_depth - carriage_thickness, -rail_depth]``."""
    handle_radius: float
    """Radius of the knob, a cylinder along ``y`` on the carriage's front [m]."""
    handle_standoff: float
    """Distance from the board's front face to the grasp point, on the knob's axis one radius
    short of its tip [m]; more than ``rail_depth + carriage_thickness``."""
    board_width: float
    """Width of the fixed board the track is on [m]."""
    board_height: float
    """Height of the board [m]."""
    board_thickness: float
    """Thickness of the board along ``y`` [m]."""
    density: float = 600.0
    """Density of the board and the carriage [kg/m³]."""
    handle_density: float = 1200.0
    """Density of the knob [kg/m³]."""
    damping: float = 0.0
    """Viscous damping of the slide [N·s/m]."""
    friction: float = 0.0
    """Coulomb friction of the slide [N]."""
    slider_color: Color = (0.8, 0.6, 0.4)
    """RGB colour of the carriage."""
    handle_color: Color = (0.1, 0.1, 0.1)
    """RGB colour of the knob and the track."""
    frame_color: Color = (0.9, 0.9, 0.9)
    """RGB colour of the board."""

    error = InvalidSliderParams

    def __post_init__(self) -> None:
        _validate(self)

    # Derived quantities -------------------------------------------------------------------------
    @property
    def axis(self) -> np.ndarray:
        """(3,) unit direction of +q in the world frame."""
        return np.array([math.cos(self.axis_angle), 0.0, math.sin(self.axis_angle)])

    @property
    def lower(self) -> float:
        """Lower joint limit [m] (at most 0)."""
        return 0.0 - self.rest_fraction * self.travel  # 0.0, not -0.0, at the track's start

    @property
    def upper(self) -> float:
        """Upper joint limit [m] (at least 0)."""
        return (1.0 - self.rest_fraction) * self.travel

    @property
    def reach(self) -> float:
        """How far the handle can move from where it rests, the larger of its two ways [m]."""
        return max(-self.lower, self.upper)

    @property
    def track_centre(self) -> np.ndarray:
        """(3,) the middle of the track on the board's front face (``y = 0``) [m]."""
        return np.array([self.track_x, 0.0, self.track_z])

    @property
    def rest_point(self) -> np.ndarray:
        """(3,) the grasp point where the handle rests (q = 0), in the world frame [m]."""
        along = (self.rest_fraction - 0.5) * self.travel
        return self.track_centre + along * self.axis + np.array([0.0, -self.handle_standoff, 0.0])

    @property
    def rail_depth(self) -> float:
        """How far the track stands off the board's front face, the carriage riding on it [m]."""
        return RAIL_FRACTION * self.carriage_thickness

    @property
    def carriage_front(self) -> float:
        """Distance from the board's front face to the carriage's front face [m]."""
        return self.rail_depth + self.carriage_thickness

    @property
    def knob_length(self) -> float:
        """Length of the knob from the carriage's front face to its tip [m]."""
        return self.handle_standoff + self.handle_radius - self.carriage_front

    @property
    def carriage_mass(self) -> float:
        """Mass of the carriage [kg]."""
        return self.density * self.carriage_length * self.carriage_width * self.carriage_thickness

    @property
    def knob_mass(self) -> float:
        """Mass of the knob [kg]."""
        return self.handle_density * math.pi * self.handle_radius**2 * self.knob_length

    @property
    def handle_mass(self) -> float:
        """Mass of the ``handle`` link, everything the slide carries: carriage and knob [kg]."""
        return self.carriage_mass + self.knob_mass

    @property
    def moving_mass(self) -> float:
        """Mass of everything the slide carries: the ``handle`` link [kg]."""
        return self.handle_mass

    @property
    def size(self) -> float:
        """The slider's length scale: its travel [m]."""
        return self.travel

    @property
    def moving_width(self) -> float:
        """Width of the part that moves: the carriage's length along the slide [m]."""
        return self.carriage_length

    @property
    def centre(self) -> np.ndarray:
        """(3,) the middle of the track on the board's front face [m]."""
        return self.track_centre

    @property
    def moving_box(self) -> tuple[float, float, float, float]:
        """``(left, right, bottom, top)`` of the area the carriage sweeps on the board [m]."""
        half_x, half_z = self.swept_half_extents()
        return (
            self.track_x - half_x, self.track_x + half_x, self.track_z - half_z,
            self.track_z + half_z,
        )  # fmt: skip

    def position(self, q: float) -> np.ndarray:
        """(3,) the grasp point at joint coordinate ``q`` [m], in the world frame [m]."""
        return self.rest_point + q * self.axis

    def swept_half_extents(self) -> tuple[float, float]:
        """Half extents along ``x`` and ``z`` of the area the carriage sweeps over the board [m],
        about the track's middle."""
        return _swept_half_extents(
            self.travel, self.axis_angle, self.carriage_length, self.carriage_width
        )

    @classmethod
    def sample(cls, rng: np.random.Generator, preset: str = "busybox") -> SliderParams:
        """Draw a slider from a preset's distribution (see :data:`SLIDER_PRESETS`)."""
        return get_slider_preset(preset).sample(rng)


def _swept_half_extents(
    travel: float, angle: float, length: float, width: float
) -> tuple[float, float]:
    cos, sin = abs(math.cos(angle)), abs(math.sin(angle))
    half_x = (travel + length) / 2 * cos + width / 2 * sin
    half_z = (travel + length) / 2 * sin + width / 2 * cos
    return half_x, half_z


# Validation ------------------------------------------------------------------------------------
_POSITIVE = (
    "travel",
    "carriage_length",
    "carriage_width",
    "carriage_thickness",
    "handle_radius",
    "handle_standoff",
    "board_width",
    "board_height",
    "board_thickness",
    "density",
    "handle_density",
)
_NON_NEGATIVE = ("rest_fraction", "axis_angle", "damping", "friction", "track_z")
_ANY_SIGN = ("track_x",)
_COLORS = ("slider_color", "handle_color", "frame_color")
_SLACK = 1e-12


def _validate(p: SliderParams) -> None:
    check_fields(p, _POSITIVE, _NON_NEGATIVE, _ANY_SIGN, _COLORS)
    error = InvalidSliderParams
    if p.rest_fraction > 1:
        raise error("rest_fraction", f"must lie in [0, 1], got {p.rest_fraction}")
    if p.axis_angle >= TWO_PI:
        raise error("axis_angle", f"must lie in [0, 2π), got {p.axis_angle}")
    if p.handle_standoff <= p.carriage_front:
        raise error(
            "handle_standoff",
            f"the knob must stand off the carriage: standoff {p.handle_standoff} is not more "
            f"than the carriage's front {p.carriage_front} (track and carriage)",
        )
    if 2 * p.handle_radius > min(p.carriage_length, p.carriage_width):
        raise error(
            "handle_radius",
            f"a knob of radius {p.handle_radius} does not fit on a carriage of "
            f"{p.carriage_length} x {p.carriage_width}",
        )
    half_x, half_z = p.swept_half_extents()
    if abs(p.track_x) + half_x > p.board_width / 2 + _SLACK:
        raise error("track_x", "the carriage leaves the board's side edges along its travel")
    if p.track_z - half_z < -_SLACK or p.track_z + half_z > p.board_height + _SLACK:
        raise error(
            "track_z", "the carriage leaves the board's top or bottom edge along its travel"
        )


# Presets ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SliderPreset:
    """A sampling distribution over sliders. Every range is ``(low, high)``, sampled uniformly.

    Damping and friction are drawn relative to the mass the slide carries (a BusyBox slider's
    carriage weighs a few grams, a room slider's a kilogram), so that a slider comes to rest soon
    after the gripper lets go at every scale, and the gripper (whose strength scales with that
    mass, ``planning.grasp``) can always drag it.

    ``axis_angles`` lists the track directions to choose from (uniformly); ``None`` draws the
    angle uniformly over [0, π), CPP's "any direction in the board's plane" (with the handle
    resting in the middle, a and a + π are the same slider). ``track_height`` is an absolute
    range for the middle of the track [m]; ``None`` places the track anywhere its sweep fits.
    """

    name: str
    description: str
    travel: Range
    rest_fraction: float
    carriage_length: Range
    carriage_width: Range
    carriage_thickness: Range
    handle_radius: Range
    handle_standoff: Range
    board_margin: Range
    """Board visible around the carriage's sweep on each side [m], sampled per side."""
    board_thickness: Range
    density: Range
    handle_density: Range
    damping_rate: Range
    """Viscous damping of the slide per kilogram it carries [N·s/m/kg]."""
    friction_ratio: Range
    """Coulomb friction of the slide as a multiple of the weight it carries [-]: above 1, a
    slider stays where it is left on a track at any angle, as real ones do."""
    axis_angles: tuple[float, ...] | None = None
    track_height: Range | None = None

    @property
    def reach(self) -> Range:
        """(smallest, largest) distance the handle of a sampled slider can move from rest [m]."""
        fraction = max(self.rest_fraction, 1.0 - self.rest_fraction)
        return fraction * self.travel[0], fraction * self.travel[1]

    def sample(self, rng: np.random.Generator) -> SliderParams:
        """Draw one slider. Deterministic given the generator's state."""

        def uniform(bounds: Range) -> float:
            return float(rng.uniform(*bounds))

        travel = uniform(self.travel)
        if self.axis_angles is None:
            angle = float(rng.uniform(0.0, math.pi))
        else:
            angle = float(self.axis_angles[int(rng.integers(len(self.axis_angles)))])
        length, width = uniform(self.carriage_length), uniform(self.carriage_width)
        thickness = uniform(self.carriage_thickness)
        radius = min(uniform(self.handle_radius), 0.5 * min(length, width))
        standoff = max(uniform(self.handle_standoff), 1.5 * thickness)
        half_x, half_z = _swept_half_extents(travel, angle, length, width)
        left, right, bottom, top = (uniform(self.board_margin) for _ in range(4))
        if self.track_height is not None:
            # The track's middle at a handle height: the bottom margin makes up the difference.
            bottom = max(bottom, uniform(self.track_height) - half_z)
        board_width = 2 * half_x + left + right
        slider_color, handle_color, frame_color = sample_colors(rng)
        slider = SliderParams(
            travel=travel,
            rest_fraction=self.rest_fraction,
            axis_angle=angle,
            track_x=-board_width / 2 + left + half_x,
            track_z=bottom + half_z,
            carriage_length=length,
            carriage_width=width,
            carriage_thickness=thickness,
            handle_radius=radius,
            handle_standoff=standoff,
            board_width=board_width,
            board_height=2 * half_z + bottom + top,
            board_thickness=uniform(self.board_thickness),
            density=uniform(self.density),
            handle_density=uniform(self.handle_density),
            slider_color=slider_color,
            handle_color=handle_color,
            frame_color=frame_color,
        )
        mass = slider.moving_mass
        return slider.replace(
            damping=uniform(self.damping_rate) * mass,
            friction=uniform(self.friction_ratio) * mass * GRAVITY,
        )


SLIDER_PRESETS: dict[str, SliderPreset] = {
    preset.name: preset
    for preset in (
        SliderPreset(
            name="busybox",
            description="CPP's BusyBox sliders (travel 0.1-0.5 m, any direction, resting in the "
            "middle), at half that travel to fit this project's BusyBox boards.",
            travel=(0.05, 0.25),
            rest_fraction=0.5,
            carriage_length=(0.02, 0.04),
            carriage_width=(0.015, 0.03),
            carriage_thickness=(0.004, 0.008),
            handle_radius=(0.003, 0.005),
            handle_standoff=(0.015, 0.025),
            board_margin=(0.02, 0.06),
            board_thickness=(0.01, 0.02),
            density=(900.0, 1300.0),
            handle_density=(1000.0, 1400.0),
            damping_rate=(0.0, 5.0),
            friction_ratio=(1.1, 1.5),
        ),
        SliderPreset(
            name="cabinet",
            description="Drawer-scale sliders on a cabinet: 0.25-0.45 m of horizontal travel, "
            "resting closed at one end.",
            travel=(0.25, 0.45),
            rest_fraction=0.0,
            carriage_length=(0.06, 0.12),
            carriage_width=(0.04, 0.08),
            carriage_thickness=(0.010, 0.020),
            handle_radius=(0.005, 0.008),
            handle_standoff=(0.025, 0.040),
            board_margin=(0.02, 0.10),
            board_thickness=(0.016, 0.022),
            density=(500.0, 800.0),
            handle_density=(2700.0, 7800.0),
            damping_rate=(0.0, 5.0),
            friction_ratio=(0.5, 1.0),
            axis_angles=(0.0, math.pi),
        ),
        SliderPreset(
            name="room",
            description="Sliding room doors' travel (0.7-1.1 m, horizontal, resting closed at one "
            "end), the handle at DoorGym's 0.86-1.22 m.",
            travel=(0.70, 1.10),
            rest_fraction=0.0,
            carriage_length=(0.15, 0.30),
            carriage_width=(0.10, 0.20),
            carriage_thickness=(0.020, 0.040),
            handle_radius=(0.008, 0.012),
            handle_standoff=(0.050, 0.070),
            board_margin=(0.05, 0.15),
            board_thickness=(0.08, 0.12),
            density=(400.0, 700.0),
            handle_density=(7000.0, 8000.0),
            damping_rate=(0.0, 5.0),
            friction_ratio=(0.5, 1.0),
            axis_angles=(0.0, math.pi),
            track_height=(0.86, 1.22),
        ),
    )
}


def get_slider_preset(name: str) -> SliderPreset:
    """The slider preset called ``name``; raises :class:`UnknownPreset` naming the known ones."""
    try:
        return SLIDER_PRESETS[name]
    except (KeyError, TypeError):
        raise UnknownPreset(str(name), tuple(SLIDER_PRESETS)) from None
