"""Procedural revolute doors: parameters, URDF generation, Pinocchio kinematics, rendering, data.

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
    KinematicsError,
    MissingExtra,
    UnknownPreset,
    URDFGenerationError,
)
from doors.lazy import lazy_getattr
from doors.mjcf import door_mjcf
from doors.params import PRESETS, DoorParams, Preset, get_preset
from doors.urdf import door_urdf, write_urdf

if TYPE_CHECKING:  # for type checkers and editors; at run time see __getattr__ below
    from doors.kinematics import DoorKinematics

__version__ = "0.1.0"

__all__ = [
    "PRESETS",
    "DoorError",
    "DoorKinematics",
    "DoorParams",
    "InvalidDoorParams",
    "KinematicsError",
    "MissingExtra",
    "Preset",
    "URDFGenerationError",
    "UnknownPreset",
    "__version__",
    "door_mjcf",
    "door_urdf",
    "get_preset",
    "write_urdf",
]

_LAZY = {"DoorKinematics": "doors.kinematics"}
"""Public names whose module needs an extra, and that module: imported on first access."""

__getattr__ = lazy_getattr(__name__, _LAZY)
