"""Length and angle scales of the presets, read from ``doors.PRESETS`` (and the sliders' from
``doors.SLIDER_PRESETS``).

Every default in ``planning`` (action bounds, gripper limits, grasp tolerance) is a multiple of
these scales, so that a BusyBox door (~0.1 m) and a room door (~1 m) see the same primitive.
"""

from __future__ import annotations

import math

import doors
from doors.params import get_preset as _preset  # raises the one UnknownPreset
from doors.slider import get_slider_preset


def handle_offset_range(preset: str) -> tuple[float, float]:
    """(smallest, largest) hinge-to-handle distance that ``preset`` can sample [m]."""
    p = _preset(preset)
    low = p.width[0] * p.handle_offset_fraction[0]
    high = min(p.width[1] * p.handle_offset_fraction[1], p.width[1] - p.handle_radius[0])
    return low, high


def opening_limit_range(preset: str) -> tuple[float, float]:
    """(smallest, largest) opening limit that ``preset`` can sample [rad]."""
    return tuple(_preset(preset).opening_limit)  # type: ignore[return-value]


def slider_reach_range(preset: str) -> tuple[float, float]:
    """(smallest, largest) distance a slider of ``preset`` can move from rest [m]."""
    return get_slider_preset(preset).reach


def slider_axis_angles(preset: str) -> tuple[float, ...] | None:
    """The track directions of ``preset``'s sliders [rad]; None: any direction."""
    return get_slider_preset(preset).axis_angles


def length_scale(preset: str) -> float:
    """The preset's typical handle offset, the middle of :func:`handle_offset_range` [m]."""
    low, high = handle_offset_range(preset)
    return 0.5 * (low + high)


def infer_preset(params: doors.Mechanism) -> str:
    """The preset a door (or slider) belongs to: the one whose width (travel) range holds it,
    else the nearest.

    The presets' ranges are disjoint (a slider's travel of exactly 0.25 m, where busybox's range
    meets cabinet's, is busybox's), so a sampled mechanism is always assigned its own preset;
    a hand-made one gets the preset nearest in log-size.
    """
    if isinstance(params, doors.SliderParams):
        size, ranges = params.travel, {n: p.travel for n, p in doors.SLIDER_PRESETS.items()}
    else:
        size, ranges = params.width, {n: p.width for n, p in doors.PRESETS.items()}

    def distance(name: str) -> float:
        low, high = ranges[name]
        if low <= size <= high:
            return 0.0
        return min(abs(math.log(size / low)), abs(math.log(size / high)))

    return min(ranges, key=distance)
