"""Procedural revolute doors and prismatic sliders: parameters, URDF generation, Pinocchio
kinematics, rendering, data.

Quick start::

    import numpy as np
    from doors import DoorParams, DoorKinematics, door_urdf

    params = DoorParams.sample(np.random.default_rng(3), preset="busybox")
    open("door.urdf", "w").write(door_urdf(params))
    print(DoorKinematics(params).handle_position(np.deg2rad(60)))

Only numpy and Jinja2 are needed to import the package and generate URDFs. ``DoorKinematics`` is
loaded on first use (PEP 562), so Pinocchio is imported only then; without the ``sim`` extra that
use raises :class:`doors.errors.MissingExtra`, which says what to install.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from doors.errors import (
    DoorError,
    InvalidDoorParams,
    InvalidSliderParams,
    KinematicsError,
    MissingExtra,
    UnknownMechanism,
    UnknownPreset,
    URDFGenerationError,
)
from doors.lazy import lazy_getattr
from doors.mechanism import MECHANISMS, Mechanism, mechanism_kind
from doors.mjcf import door_mjcf, mechanism_mjcf
from doors.params import PRESETS, DoorParams, Preset, get_preset
from doors.slider import SLIDER_PRESETS, SliderParams, SliderPreset, get_slider_preset
from doors.urdf import door_urdf, mechanism_urdf, slider_urdf, write_urdf

if TYPE_CHECKING:  # for type checkers and editors; at run time see __getattr__ below
    from doors.kinematics import DoorKinematics, SliderKinematics, kinematics_for

__version__ = "0.1.0"

__all__ = [
    "MECHANISMS",
    "PRESETS",
    "SLIDER_PRESETS",
    "DoorError",
    "DoorKinematics",
    "DoorParams",
    "InvalidDoorParams",
    "InvalidSliderParams",
    "KinematicsError",
    "Mechanism",
    "MissingExtra",
    "Preset",
    "SliderKinematics",
    "SliderParams",
    "SliderPreset",
    "URDFGenerationError",
    "UnknownMechanism",
    "UnknownPreset",
    "__version__",
    "door_mjcf",
    "door_urdf",
    "get_preset",
    "get_slider_preset",
    "kinematics_for",
    "mechanism_kind",
    "mechanism_mjcf",
    "mechanism_urdf",
    "slider_urdf",
    "write_urdf",
]

_LAZY = {
    "DoorKinematics": "doors.kinematics",
    "SliderKinematics": "doors.kinematics",
    "kinematics_for": "doors.kinematics",
}
"""Public names whose module needs an extra, and that module: imported on first access."""

__getattr__ = lazy_getattr(__name__, _LAZY)
