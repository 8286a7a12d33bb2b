"""DoorParams and SliderParams -> URDF text, rendered from the Jinja2 templates in
``urdf_templates/``.

The templates live in the repository's ``urdf_templates/`` folder; the wheel carries them as the
package data ``doors/urdf_templates/`` (pyproject.toml maps the folder there), and
:func:`template_folder` is the one place that knows both.

The URDF uses primitives only (boxes and cylinders), so it loads anywhere with no mesh paths:
Pinocchio, yourdfpy, PyBullet, MuJoCo's URDF importer, ROS tools. Names are stable (a door's
``base``, ``hinge``, ``door``, ``handle_mount``, ``handle``; a slider's ``base``, ``slide``,
``handle``; see ``docs/conventions.md``).

The command line (``python -m doors.urdf``) is in ``doors/urdf/__main__.py``.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jinja2
import numpy as np

from doors.atomic import write_text
from doors.errors import DoorError, InvalidName, URDFGenerationError
from doors.mechanism import Mechanism, mechanism_class, mechanism_kind
from doors.params import DoorParams
from doors.slider import SliderParams

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable  # Python 3.11+; annotations only

TEMPLATE_FOLDER = "urdf_templates"
"""The templates' folder: beside ``doors/`` in a checkout, inside it in an installed wheel."""
DOOR_TEMPLATE = "door.urdf.j2"
SLIDER_TEMPLATE = "slider.urdf.j2"
HINGE_EFFORT = (
    100.0  # [N·m] generous: the limit is for simulators, the door is driven by the gripper
)
HINGE_VELOCITY = 10.0  # [rad/s]
SLIDE_EFFORT = 100.0  # [N] as generous: the slider too is driven by the gripper
SLIDE_VELOCITY = 10.0  # [m/s]


@dataclass(frozen=True)
class Inertial:
    """Mass [kg], centre of mass [m] and principal moments of inertia [kg·m²] about it."""

    mass: float
    com: tuple[float, float, float]
    ixx: float
    iyy: float
    izz: float


def box_inertial(
    mass: float, size: tuple[float, float, float], center: Sequence[float]
) -> Inertial:
    """Solid box of side lengths ``size`` (x, y, z) centred at ``center``."""
    sx, sy, sz = size
    return Inertial(
        mass,
        (center[0], center[1], center[2]),
        mass / 12 * (sy**2 + sz**2),
        mass / 12 * (sx**2 + sz**2),
        mass / 12 * (sx**2 + sy**2),
    )


def cylinder_inertial(
    mass: float, radius: float, length: float, center: Sequence[float], axis: int = 2
) -> Inertial:
    """Solid cylinder centred at ``center`` with its axis along ``x``, ``y`` or ``z``
    (``axis`` 0, 1 or 2)."""
    moments = [mass / 12 * (3 * radius**2 + length**2)] * 3
    moments[axis] = mass * radius**2 / 2
    return Inertial(mass, (center[0], center[1], center[2]), *moments)


def combine(parts: list[Inertial]) -> Inertial:
    """Rigid union of axis-aligned parts whose products of inertia cancel (parallel-axis theorem).

    The parts used here are symmetric about the union's ``x = 0`` and ``z = 0`` planes, so the
    combined tensor stays diagonal.
    """
    mass = sum(p.mass for p in parts)
    com = np.sum([p.mass * np.asarray(p.com) for p in parts], axis=0) / mass
    moments = np.zeros(3)
    for p in parts:
        dx, dy, dz = np.asarray(p.com) - com
        moments += [
            p.ixx + p.mass * (dy**2 + dz**2),
            p.iyy + p.mass * (dx**2 + dz**2),
            p.izz + p.mass * (dx**2 + dy**2),
        ]
    return Inertial(mass, tuple(com), *moments)


def handle_inertial(params: DoorParams) -> Inertial:
    """The bar plus its two posts, in the handle frame (origin at the grasp point)."""
    radius, length, standoff = params.handle_radius, params.handle_length, params.handle_standoff
    bar_mass = params.handle_density * math.pi * radius**2 * length
    post_mass = params.handle_density * radius**2 * standoff
    parts = [cylinder_inertial(bar_mass, radius, length, (0.0, 0.0, 0.0))]
    parts += [
        box_inertial(post_mass, (radius, standoff, radius), center)
        for center in handle_post_centers(params)
    ]
    return combine(parts)


def handle_post_centers(params: DoorParams) -> list[tuple[float, float, float]]:
    """Centres of the two posts joining the bar to the door surface, in the handle frame."""
    z = params.handle_length / 2 - params.handle_radius
    return [(0.0, params.handle_standoff / 2, z), (0.0, params.handle_standoff / 2, -z)]


def _vec(values: Sequence[float]) -> str:
    return " ".join(f"{float(v):.12g}" for v in values)


def _rgba(color: Sequence[float]) -> str:
    return _vec((*color, 1.0))


def _inertial_fields(inertial: Inertial) -> dict[str, str]:
    return {
        "mass": f"{inertial.mass:.12g}",
        "com": _vec(inertial.com),
        "ixx": f"{inertial.ixx:.12g}",
        "iyy": f"{inertial.iyy:.12g}",
        "izz": f"{inertial.izz:.12g}",
    }


def template_context(params: DoorParams, name: str = "door") -> dict:
    """Every number the template needs, computed from the parameters (SI units)."""
    p = params
    board_size = (p.board_width, p.board_thickness, p.board_height)
    board_center = (0.0, p.board_thickness / 2, p.board_height / 2)
    board = box_inertial(p.density * math.prod(board_size), board_size, board_center)
    leaf_size = (p.width, p.thickness, p.height)
    leaf_center = (p.hinge_sign * p.width / 2, p.thickness / 2, p.height / 2)
    leaf = box_inertial(p.door_mass, leaf_size, leaf_center)
    handle = handle_inertial(p)
    barrel_radius = max(0.4 * p.thickness, 0.5 * p.handle_radius)
    return {
        "name": name,
        "frame_rgba": _rgba(p.frame_color),
        "door_rgba": _rgba(p.door_color),
        "handle_rgba": _rgba(p.handle_color),
        "board": {
            "size": _vec(board_size),
            "center": _vec(board_center),
            **_inertial_fields(board),
        },
        "barrel": {
            "center": _vec((p.hinge_x, -p.thickness, p.door_z + p.height / 2)),
            "radius": f"{barrel_radius:.12g}",
            "length": f"{p.height:.12g}",
        },
        "hinge": {
            "origin": _vec((p.hinge_x, -p.thickness, p.door_z)),
            "axis": _vec((0.0, 0.0, -p.hinge_sign)),
            "upper": f"{p.opening_limit:.12g}",
            "effort": f"{HINGE_EFFORT:.12g}",
            "velocity": f"{HINGE_VELOCITY:.12g}",
            "damping": f"{p.damping:.12g}",
            "friction": f"{p.friction:.12g}",
        },
        "leaf": {"size": _vec(leaf_size), "center": _vec(leaf_center), **_inertial_fields(leaf)},
        "handle": {
            "origin": _vec((p.hinge_sign * p.handle_offset, -p.handle_standoff, p.handle_height)),
            "radius": f"{p.handle_radius:.12g}",
            "length": f"{p.handle_length:.12g}",
            "posts": [
                {
                    "center": _vec(c),
                    "size": _vec((p.handle_radius, p.handle_standoff, p.handle_radius)),
                }
                for c in handle_post_centers(p)
            ],
            **_inertial_fields(handle),
        },
    }


def slider_template_context(params: SliderParams, name: str = "slider") -> dict:
    """Every number the slider's template needs, computed from the parameters (SI units).

    The handle link's frame is the joint's: the grasp point at rest, its ``x`` along the slide
    and its ``y`` the world's (the frame is the world's turned by ``-axis_angle`` about ``y``).
    """
    p = params
    board_size = (p.board_width, p.board_thickness, p.board_height)
    board_center = (0.0, p.board_thickness / 2, p.board_height / 2)
    board = box_inertial(p.density * math.prod(board_size), board_size, board_center)
    turn = _vec((0.0, -p.axis_angle, 0.0))
    track_depth = p.rail_depth
    carriage_size = (p.carriage_length, p.carriage_thickness, p.carriage_width)
    carriage_center = (0.0, p.handle_standoff - p.rail_depth - p.carriage_thickness / 2, 0.0)
    knob_center = (0.0, (p.handle_standoff - p.handle_radius - p.carriage_front) / 2, 0.0)
    handle = combine(
        [
            box_inertial(p.carriage_mass, carriage_size, carriage_center),
            cylinder_inertial(p.knob_mass, p.handle_radius, p.knob_length, knob_center, axis=1),
        ]
    )
    return {
        "name": name,
        "frame_rgba": _rgba(p.frame_color),
        "slider_rgba": _rgba(p.slider_color),
        "handle_rgba": _rgba(p.handle_color),
        "board": {
            "size": _vec(board_size),
            "center": _vec(board_center),
            **_inertial_fields(board),
        },
        "track": {
            "center": _vec((p.track_x, -track_depth / 2, p.track_z)),
            "rpy": turn,
            "size": _vec((p.travel + p.carriage_length, track_depth, 0.4 * p.carriage_width)),
        },
        "slide": {
            "origin": _vec(p.rest_point.tolist()),
            "rpy": turn,
            "lower": f"{p.lower:.12g}",
            "upper": f"{p.upper:.12g}",
            "effort": f"{SLIDE_EFFORT:.12g}",
            "velocity": f"{SLIDE_VELOCITY:.12g}",
            "damping": f"{p.damping:.12g}",
            "friction": f"{p.friction:.12g}",
        },
        "carriage": {"size": _vec(carriage_size), "center": _vec(carriage_center)},
        "knob": {
            "center": _vec(knob_center),
            "rpy": _vec((math.pi / 2, 0.0, 0.0)),  # URDF cylinders lie along z: turn it onto y
            "radius": f"{p.handle_radius:.12g}",
            "length": f"{p.knob_length:.12g}",
        },
        "handle": _inertial_fields(handle),
    }


def template_folder() -> Traversable:
    """The folder of the URDF templates: the package data ``doors/urdf_templates/`` of an
    installed wheel, else the repository's ``urdf_templates/`` beside ``doors/`` (a checkout, or
    an editable install of one)."""
    package = resources.files("doors")
    installed = package.joinpath(TEMPLATE_FOLDER)
    if installed.is_dir():
        return installed
    return Path(str(package)).parent / TEMPLATE_FOLDER  # a checkout: the package's folder


@cache
def _template(name: str) -> jinja2.Template:
    folder = template_folder()
    try:
        source = folder.joinpath(name).read_text(encoding="utf-8")
    except OSError as error:
        raise URDFGenerationError(f"URDF template {name!r} not found in {folder}") from error
    env = jinja2.Environment(undefined=jinja2.StrictUndefined, keep_trailing_newline=True)
    return env.from_string(source)


_NAME_START = (
    ":A-Z_a-z\u00c0-\u00d6\u00d8-\u00f6\u00f8-\u02ff\u0370-\u037d\u037f-\u1fff\u200c-\u200d"
    "\u2070-\u218f\u2c00-\u2fef\u3001-\ud7ff\uf900-\ufdcf\ufdf0-\ufffd\U00010000-\U000effff"
)
_NAME_CHAR = _NAME_START + "\\-.0-9\u00b7\u0300-\u036f\u203f-\u2040"
XML_NAME = re.compile(f"[{_NAME_START}][{_NAME_CHAR}]*")
"""XML 1.0's ``Name`` production (5th edition): what a URDF's robot name must be."""


def is_xml_name(name: object) -> bool:
    """Whether ``name`` is an XML name (:data:`XML_NAME`), usable as the robot's name."""
    return isinstance(name, str) and XML_NAME.fullmatch(name) is not None


def _render(
    function: str,
    params: Any,
    cls: type,
    name: str,
    template: str,
    context: Callable[[Any, str], dict],
) -> str:
    """The URDF text of ``template`` filled by ``context(params, name)``, once ``params`` is a
    ``cls`` (else a TypeError naming ``function``) and ``name`` an XML name."""
    if not isinstance(params, cls):
        raise TypeError(f"{function} expects {cls.__name__}, got {type(params).__name__}")
    if not is_xml_name(name):
        raise InvalidName(name)
    try:
        return _template(template).render(**context(params, name))
    except jinja2.TemplateError as error:
        raise URDFGenerationError(f"could not render {template}: {error}") from error


def door_urdf(params: DoorParams, name: str = "door") -> str:
    """The URDF text of the door described by ``params``, its robot called ``name`` (an XML
    name, else :class:`doors.errors.InvalidName`)."""
    return _render("door_urdf", params, DoorParams, name, DOOR_TEMPLATE, template_context)


def slider_urdf(params: SliderParams, name: str = "slider") -> str:
    """The URDF text of the slider described by ``params``, its robot called ``name`` (an XML
    name, else :class:`doors.errors.InvalidName`)."""
    return _render(
        "slider_urdf", params, SliderParams, name, SLIDER_TEMPLATE, slider_template_context
    )


def mechanism_urdf(params: Mechanism, name: str | None = None) -> str:
    """The URDF text of a door or a slider; ``name`` defaults to its kind (``door``, ``slider``)."""
    kind = mechanism_kind(params)
    name = kind if name is None else name
    if isinstance(params, SliderParams):
        return slider_urdf(params, name)
    return door_urdf(params, name)


def write_urdf(params: Mechanism, path: str | os.PathLike, name: str | None = None) -> Path:
    """Write the URDF of a door (or a slider) to ``path`` atomically and return the path;
    ``name`` defaults to the kind."""
    write_text(path, mechanism_urdf(params, name))
    return Path(path)


def load_params_file(path: str | os.PathLike, kind: str = "door") -> Mechanism:
    """Read a JSON parameter file written by ``--print-params`` or ``to_dict``, as the
    parameters of a ``kind`` (``door`` or ``slider``)."""
    cls = mechanism_class(kind)
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as error:
        raise DoorError(f"cannot read parameter file {path}: {error.strerror}") from error
    except json.JSONDecodeError as error:
        raise DoorError(f"parameter file {path} is not valid JSON: {error}") from error
    return cls.from_dict(data)
