"""Procedural revolute doors: parameters, URDF generation, Pinocchio kinematics, rendering, data.

Quick start::

    import numpy as np
    from doors import DoorParams, DoorKinematics, door_urdf

    params = DoorParams.sample(np.random.default_rng(3), preset="busybox")
    open("door.urdf", "w").write(door_urdf(params))
    print(DoorKinematics(params).handle_position(np.deg2rad(60)))
"""

from doors.errors import (
    DoorError,
    InvalidDoorParams,
    KinematicsError,
    MissingExtra,
    UnknownPreset,
    URDFGenerationError,
)
from doors.kinematics import DoorKinematics
from doors.mjcf import door_mjcf
from doors.params import PRESETS, DoorParams, Preset, get_preset
from doors.urdf import door_urdf, write_urdf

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
