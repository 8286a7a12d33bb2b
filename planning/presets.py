"""Length and angle scales of the door presets, read from ``doors.PRESETS``.

Every default in ``planning`` (action bounds, gripper limits, grasp tolerance) is a multiple of
these scales, so that a BusyBox door (~0.1 m) and a room door (~1 m) see the same primitive.
"""

from __future__ import annotations

import math

import doors
from doors.params import get_preset as _preset  # raises the one UnknownPreset


def handle_offset_range(preset: str) -> tuple[float, float]:
    """(smallest, largest) hinge-to-handle distance that ``preset`` can sample [m]."""
    p = _preset(preset)
    low = p.width[0] * p.handle_offset_fraction[0]
    high = min(p.width[1] * p.handle_offset_fraction[1], p.width[1] - p.handle_radius[0])
    return low, high


def opening_limit_range(preset: str) -> tuple[float, float]:
    """(smallest, largest) opening limit that ``preset`` can sample [rad]."""
    return tuple(_preset(preset).opening_limit)  # type: ignore[return-value]


def length_scale(preset: str) -> float:
    """The preset's typical handle offset, the middle of :func:`handle_offset_range` [m]."""
    low, high = handle_offset_range(preset)
    return 0.5 * (low + high)


def infer_preset(params: doors.DoorParams) -> str:
    """The preset a door belongs to: the one whose width range holds it, else the nearest.

    The presets' width ranges are disjoint, so a sampled door is always assigned its own preset;
    a hand-made door gets the preset nearest in log-width.
    """

    def distance(name: str) -> float:
        low, high = doors.PRESETS[name].width
        if low <= params.width <= high:
            return 0.0
        return min(abs(math.log(params.width / low)), abs(math.log(params.width / high)))

    return min(doors.PRESETS, key=distance)
