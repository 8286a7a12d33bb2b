"""DoorParams (or SliderParams) -> MJCF text, compiled by MuJoCo from the URDF (the ``physics``
extra).

MuJoCo's own URDF importer does the conversion (``mujoco.MjSpec.from_string``), with two of its
URDF defaults changed so that the MJCF keeps the door's structure:

- ``fusestatic`` off: the fixed links ``base`` (the board) and ``handle`` stay bodies of their own,
  with their names and inertias, instead of being merged into the world and the leaf;
- MuJoCo writes 6 significant digits by default; the MJCF is written with 17, so every number
  (inertias, limits, frames) round-trips exactly.

The hinge keeps its name, limits, axis, ``damping`` and (as ``frictionloss``) friction. The
engine-by-engine differences are tabulated in ``docs/urdf.md``.
"""

from __future__ import annotations

import ctypes
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from types import ModuleType

from doors.errors import URDFGenerationError, require
from doors.mechanism import Mechanism
from doors.params import DoorParams
from doors.urdf import door_urdf, mechanism_urdf

FULL_PRECISION = 17
"""Significant digits that round-trip every float64."""


@contextmanager
def _xml_precision(mujoco: ModuleType, digits: int) -> Iterator[None]:
    """Have MuJoCo's XML writer print ``digits`` significant digits inside the block.

    MuJoCo has no public setting for it; its library exports the pair of functions its own tests
    use. Where they are missing, the file is written at MuJoCo's default (6 digits), with a warning.
    """
    library = ctypes.CDLL(mujoco._functions.__file__)
    try:
        get, set_ = library._mjPRIVATE__get_xml_precision, library._mjPRIVATE__set_xml_precision
    except AttributeError:
        warnings.warn(
            f"MuJoCo {mujoco.__version__} cannot write full precision: the MJCF has 6 digits",
            stacklevel=3,
        )
        yield
        return
    previous = get()
    set_(digits)
    try:
        yield
    finally:
        set_(previous)


def _mjcf(urdf: str) -> str:
    mujoco = require("mujoco", "physics")
    spec = mujoco.MjSpec.from_string(urdf)
    spec.compiler.fusestatic = False
    try:
        spec.compile()
    except ValueError as error:
        raise URDFGenerationError(f"MuJoCo could not compile the URDF: {error}") from error
    with _xml_precision(mujoco, FULL_PRECISION):
        return spec.to_xml()


def door_mjcf(params: DoorParams, name: str = "door") -> str:
    """The MJCF text of the door described by ``params``, as MuJoCo compiles its URDF."""
    return _mjcf(door_urdf(params, name))


def mechanism_mjcf(params: Mechanism, name: str | None = None) -> str:
    """The MJCF text of a door or a slider (``name`` defaults to its kind), as MuJoCo compiles
    its URDF. A slider's ``slide`` keeps its name, limits, ``damping`` and ``frictionloss``."""
    return _mjcf(mechanism_urdf(params, name))
