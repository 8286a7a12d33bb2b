"""One door, five readers: the URDF in Pinocchio, yourdfpy, PyBullet and MuJoCo, the MJCF in MuJoCo.

Every reader is asked the same questions, and its answers are held against the URDF text itself
(parsed here with ElementTree): each link's mass, centre of mass and inertia tensor (a full 3x3
tensor about the centre of mass, in the link frame's axes, whatever the engine stores), the
hinge's limits, axis, damping and friction; and, between Pinocchio (``doors.DoorKinematics``),
PyBullet and MuJoCo, the handle frame's origin (the grasp point) at five hinge angles.
What each engine does differently is in docs/urdf.md; the tests below pin each difference.
"""

from __future__ import annotations

import io
import itertools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import pybullet as p
import pytest
import yourdfpy
from hypothesis import given, reject, settings
from hypothesis import strategies as st

import doors
from doors import PRESETS, DoorParams, InvalidDoorParams, door_mjcf, door_urdf

DOORS_PER_PRESET = 100
ANGLE_FRACTIONS = np.linspace(0.0, 1.0, 5)
"""The five hinge angles, as fractions of the opening limit (closed, ..., fully open)."""
MERGED = "door+handle"
"""The leaf and the handle as one rigid body: what an engine that fuses fixed links reports."""

RELATIVE = 1e-9
"""Bound on masses, centres of mass, inertias, limits, axis, damping and friction, relative to
the quantity's scale. Every reader stores them as float64 (PyBullet's pip build is compiled in
double precision) and parses the URDF's 12-digit numbers with strtod; the MJCF is written with 17
digits. Measured over the 300 sampled doors: exact for yourdfpy and PyBullet, <= 3e-16 for
Pinocchio, <= 6e-15 for the MJCF and <= 2e-14 for MuJoCo's fused URDF import (its principal-axis
decomposition and the merge of the handle into the leaf cost a few ulps). 1e-9 is the issue's."""
HANDLE_METRES = 1e-6
"""Bound on the handle positions against Pinocchio [m] (1 µm, the issue's). Measured: MuJoCo
agrees to 4e-16 m; PyBullet to 1.2e-7 m at room scale (6e-8 relative), because getLinkState
returns positions rounded to float32 although it computes in double precision."""


@dataclass(frozen=True)
class Body:
    """Mass [kg], centre of mass [m] and inertia tensor about it [kg·m²], in a link's frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Hinge:
    lower: float
    upper: float
    axis: np.ndarray
    damping: float
    friction: float


@dataclass(frozen=True)
class View:
    """What one engine reports about one door; ``handle`` is (5, 3) [m], or None if not asked."""

    bodies: dict[str, Body]
    hinge: Hinge
    handle: np.ndarray | None = None


def angles(params: DoorParams) -> np.ndarray:
    return ANGLE_FRACTIONS * params.opening_limit


def tensor(diagonal, rotation: np.ndarray) -> np.ndarray:
    """The full tensor of principal moments ``diagonal`` along the columns of ``rotation``."""
    return rotation @ np.diag(diagonal) @ rotation.T


def merge(door: Body, handle: Body, offset: np.ndarray) -> Body:
    """The rigid union of the door and the handle whose frame is at ``offset`` in the door's."""
    mass = door.mass + handle.mass
    com = (door.mass * door.com + handle.mass * (handle.com + offset)) / mass

    def about_com(body: Body, at: np.ndarray) -> np.ndarray:
        d = at - com
        return body.inertia + body.mass * (d @ d * np.eye(3) - np.outer(d, d))

    return Body(mass, com, about_com(door, door.com) + about_com(handle, handle.com + offset))


# The readers -----------------------------------------------------------------------------------
def _numbers(element: ET.Element, attribute: str) -> np.ndarray:
    return np.array([float(v) for v in element.get(attribute).split()])


def urdf_bodies(root: ET.Element) -> dict[str, Body]:
    """Each link's inertial as the URDF states it (rpy = 0, so the axes are the link's)."""
    bodies = {}
    for link in root.findall("link"):
        inertial = link.find("inertial")
        moments = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        full = np.array(
            [
                [moments["ixx"], moments["ixy"], moments["ixz"]],
                [moments["ixy"], moments["iyy"], moments["iyz"]],
                [moments["ixz"], moments["iyz"], moments["izz"]],
            ]
        )
        mass = float(inertial.find("mass").get("value"))
        bodies[link.get("name")] = Body(mass, _numbers(inertial.find("origin"), "xyz"), full)
    return bodies


def reference_view(text: str) -> View:
    """The URDF's own numbers."""
    root = ET.fromstring(text)
    bodies = urdf_bodies(root)
    mount = _numbers(root.find("joint[@name='handle_mount']/origin"), "xyz")
    bodies[MERGED] = merge(bodies["door"], bodies["handle"], mount)
    hinge = root.find("joint[@name='hinge']")
    limit, dynamics = hinge.find("limit"), hinge.find("dynamics")
    return View(
        bodies,
        Hinge(
            float(limit.get("lower")),
            float(limit.get("upper")),
            _numbers(hinge.find("axis"), "xyz"),
            float(dynamics.get("damping")),
            float(dynamics.get("friction")),
        ),
    )


def _pin_body(inertia) -> Body:
    return Body(inertia.mass, np.array(inertia.lever), np.array(inertia.inertia))


def pinocchio_view(params: DoorParams) -> View:
    """Pinocchio merges links joined by fixed joints into their joint's body: ``base`` into the
    universe, the handle into the hinge's body; the handle's own inertia stays on the frame of
    its fixed joint ``handle_mount`` (whose placement is the handle link's frame)."""
    kinematics = doors.DoorKinematics(params)
    model, hinge = kinematics.model, kinematics.hinge_joint_id
    bodies = {
        "base": _pin_body(model.inertias[0]),
        MERGED: _pin_body(model.inertias[hinge]),
        "handle": _pin_body(model.frames[model.getFrameId("handle_mount")].inertia),
    }
    lower, upper = kinematics.q_limits
    axis = kinematics.hinge_axis  # in the world frame, whose axes the door link's frame has
    limits = Hinge(lower, upper, axis, model.damping[0], model.friction[0])
    return View(bodies, limits, kinematics.handle_position(angles(params)))


def yourdfpy_view(text: str) -> View:
    """yourdfpy (0.0.60) keeps ``<dynamics>`` damping and friction as the URDF's strings."""
    robot = yourdfpy.URDF.load(io.StringIO(text), build_scene_graph=False, load_meshes=False)
    bodies = {}
    for name, link in robot.link_map.items():
        origin = link.inertial.origin
        rotation = origin[:3, :3]
        inertia = rotation @ link.inertial.inertia @ rotation.T
        bodies[name] = Body(link.inertial.mass, origin[:3, 3], inertia)
    joint = robot.joint_map["hinge"]
    limit, dynamics = joint.limit, joint.dynamics
    damping, friction = float(dynamics.damping), float(dynamics.friction)
    hinge = Hinge(limit.lower, limit.upper, joint.axis, damping, friction)
    return View(bodies, hinge)


def _quaternion_matrix(xyzw) -> np.ndarray:
    return np.array(p.getMatrixFromQuaternion(xyzw)).reshape(3, 3)


def bullet_view(client: int, path: Path, params: DoorParams) -> View:
    """PyBullet recomputes inertias from the collision shapes unless told to read the file's
    (URDF_USE_INERTIA_FROM_FILE); it reports a fixed base's mass as zero (checked as the body
    ``base (fixed)``; see test_pybullet_reports_a_fixed_base_as_massless); its link frame for
    dynamics is the inertial frame, given relative to the URDF link frame."""
    body = p.loadURDF(
        str(path), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
    )
    try:
        count = p.getNumJoints(body, physicsClientId=client)
        joints = [p.getJointInfo(body, j, physicsClientId=client) for j in range(count)]
        bodies = {}
        for info in joints:
            mass, _, diagonal, com, orientation = p.getDynamicsInfo(
                body, info[0], physicsClientId=client
            )[:5]
            rotation = _quaternion_matrix(orientation)
            bodies[info[12].decode()] = Body(mass, np.array(com), tensor(diagonal, rotation))
        hinge_info = next(info for info in joints if info[1] == b"hinge")
        handle = next(info[0] for info in joints if info[12] == b"handle")
        hinge = Hinge(*hinge_info[8:10], np.array(hinge_info[13]), *hinge_info[6:8])
        positions = []
        for angle in angles(params):
            p.resetJointState(body, hinge_info[0], angle, physicsClientId=client)
            state = p.getLinkState(body, handle, computeForwardKinematics=1, physicsClientId=client)
            positions.append(state[4])  # the URDF link frame's origin, not the centre of mass
        base_mass = p.getDynamicsInfo(body, -1, physicsClientId=client)[0]
    finally:
        p.removeBody(body, physicsClientId=client)
    bodies["base (fixed)"] = Body(base_mass, np.zeros(3), np.zeros((3, 3)))
    return View(bodies, hinge, np.array(positions))


def _mujoco_body(model, name: str) -> Body:
    body = model.body(name)
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, body.iquat)
    rotation = rotation.reshape(3, 3)
    return Body(float(body.mass[0]), np.array(body.ipos), tensor(body.inertia, rotation))


def mujoco_view(model, params: DoorParams, bodies: dict[str, str], handle: tuple[str, str]) -> View:
    """MuJoCo stores principal moments and their axes (``body_inertia``, ``body_iquat``) about
    the centre of mass ``body_ipos``, all in the body frame. ``bodies`` maps our names to its
    body names; ``handle`` names the (kind, name) whose world position is the grasp point."""
    joint = model.joint("hinge")
    dof = joint.dofadr[0]
    lower, upper = joint.range
    hinge = Hinge(
        lower, upper, np.array(joint.axis), model.dof_damping[dof], model.dof_frictionloss[dof]
    )
    data = mujoco.MjData(model)
    kind, name = handle
    positions = []
    for angle in angles(params):
        data.qpos[joint.qposadr[0]] = angle
        mujoco.mj_kinematics(model, data)
        positions.append(np.array(getattr(data, kind)(name).xpos))
    views = {ours: _mujoco_body(model, theirs) for ours, theirs in bodies.items()}
    return View(views, hinge, np.array(positions))


def mujoco_urdf_view(text: str, params: DoorParams) -> View:
    """MuJoCo's URDF import with its defaults (``fusestatic``): ``base`` is merged into the
    world (its mass and inertia are dropped: the world is static), and ``handle`` into ``door``,
    so the handle frame survives only as the origin of its ``bar`` geom."""
    model = mujoco.MjModel.from_xml_string(text)
    return mujoco_view(model, params, {MERGED: "door"}, ("geom", "bar"))


def mujoco_mjcf_view(text: str, params: DoorParams) -> View:
    model = mujoco.MjModel.from_xml_string(text)
    names = {name: name for name in ("base", "door", "handle")}
    return mujoco_view(model, params, names, ("body", "handle"))


# Comparisons -----------------------------------------------------------------------------------
EXPECTED_BODIES = {
    "reference": {"base", "door", "handle", MERGED},
    "pinocchio": {"base", "handle", MERGED},
    "yourdfpy": {"base", "door", "handle"},
    "pybullet": {"door", "handle", "base (fixed)"},
    "mujoco urdf": {MERGED},
    "mujoco mjcf": {"base", "door", "handle"},
}
"""The bodies each engine reports, in our names (the docstrings above say why they differ)."""


def all_views(params: DoorParams, client: int, path: Path) -> dict[str, View]:
    """Each engine loads the door once."""
    text = door_urdf(params)
    path.write_text(text)  # PyBullet reads files; a new name per door (it caches by name)
    return {
        "reference": reference_view(text),
        "pinocchio": pinocchio_view(params),
        "yourdfpy": yourdfpy_view(text),
        "pybullet": bullet_view(client, path, params),
        "mujoco urdf": mujoco_urdf_view(text, params),
        "mujoco mjcf": mujoco_mjcf_view(door_mjcf(params), params),
    }


def disagreements(views: dict[str, View]) -> list[str]:
    """Every way in which an engine differs from the URDF (or from Pinocchio, for the handle)
    by more than the bounds; empty when all agree."""
    reference, problems = views["reference"], []

    def check(what: str, value, expected, scale: float, bound: float) -> None:
        error = np.max(np.abs(np.asarray(value, dtype=float) - expected), initial=0.0)
        if error > bound * scale:
            problems.append(f"{what}: {value} != {expected} (error {error:.3g})")

    for engine, view in views.items():
        if set(view.bodies) != EXPECTED_BODIES[engine]:
            problems.append(f"{engine} reports bodies {sorted(view.bodies)}")
        for name, body in view.bodies.items():
            if name == "base (fixed)":
                check(f"{engine} fixed base mass", body.mass, 0.0, 1.0, 0.0)
                continue
            expected = reference.bodies[name]
            size = np.max(np.abs(expected.com), initial=0.0) + 1e-3
            check(f"{engine} {name} mass", body.mass, expected.mass, expected.mass, RELATIVE)
            check(f"{engine} {name} com", body.com, expected.com, size, RELATIVE)
            scale = np.max(np.abs(expected.inertia))
            check(f"{engine} {name} inertia", body.inertia, expected.inertia, scale, RELATIVE)
        hinge, want = view.hinge, reference.hinge
        check(f"{engine} lower limit", hinge.lower, want.lower, 1.0, RELATIVE)
        check(f"{engine} upper limit", hinge.upper, want.upper, want.upper, RELATIVE)
        check(f"{engine} axis", hinge.axis, want.axis, 1.0, RELATIVE)
        for field in ("damping", "friction"):
            value, expected = getattr(hinge, field), getattr(want, field)
            # Relative, with a floor of 1e-6 (N m s, N m) for a zero: MuJoCo's MJCF of a door
            # with no friction was found to hold 2.2e-17 (a rounding of its own conversion).
            check(f"{engine} {field}", value, expected, max(expected, 1e-6), RELATIVE)
        if view.handle is not None and engine != "pinocchio":
            handle = views["pinocchio"].handle
            check(f"{engine} handle", view.handle, handle, 1.0, HANDLE_METRES)
    return problems


@pytest.fixture(scope="module")
def bullet():
    client = p.connect(p.DIRECT)
    yield client
    p.disconnect(client)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_sampled_doors_mean_the_same_in_every_engine(preset, bullet, tmp_path):
    rng = np.random.default_rng(13)
    problems = []
    for index in range(DOORS_PER_PRESET):
        params = DoorParams.sample(rng, preset)
        views = all_views(params, bullet, tmp_path / f"door_{index}.urdf")
        problems += [f"door {index}: {problem}" for problem in disagreements(views)]
    assert not problems, "\n".join(problems[:20])


TOP = 1.0 - 2.0**-53
"""The largest draw of numpy's ``random()``: ``uniform(low, high)`` lies in ``[low, high)``."""


class EdgeDraws:
    """Stands in for the numpy Generator of ``Preset.sample``: each draw is the low end, the top
    end or a point between of its range, as hypothesis chose (``fractions`` in [0, TOP]), with
    numpy's own formula ``low + (high - low) * fraction``."""

    def __init__(self, fractions: list[float]):
        self._fractions = itertools.cycle(fractions)

    def uniform(self, low: float, high: float) -> float:
        return low + (high - low) * next(self._fractions)

    def random(self) -> float:
        return next(self._fractions)


edge_fractions = st.lists(st.sampled_from([0.0, TOP]) | st.floats(0.0, TOP), min_size=32)


@pytest.mark.parametrize("preset", sorted(PRESETS))
@settings(max_examples=100, deadline=None)
@given(fractions=edge_fractions)
def test_doors_at_the_edges_of_each_preset_mean_the_same_in_every_engine(
    preset, fractions, bullet, tmp_path_factory
):
    try:
        params = PRESETS[preset].sample(EdgeDraws(fractions))
    except InvalidDoorParams:
        # Preset.sample itself: a handle height at the very top of its range can round past the
        # door's top edge (height - half + half > height). Not the engines' business.
        reject()
    path = tmp_path_factory.mktemp("edge") / "door.urdf"
    assert not disagreements(all_views(params, bullet, path))


def test_pybullet_reports_a_fixed_base_as_massless(bullet, tmp_path):
    """Its mass is in the URDF, and PyBullet reads it: loaded with a free base, it is there."""
    params = DoorParams.sample(np.random.default_rng(0), "cabinet")
    path = tmp_path / "door.urdf"
    path.write_text(door_urdf(params))
    free = p.loadURDF(str(path), flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=bullet)
    mass = p.getDynamicsInfo(free, -1, physicsClientId=bullet)[0]
    p.removeBody(free, physicsClientId=bullet)
    assert mass == pytest.approx(reference_view(door_urdf(params)).bodies["base"].mass)


def test_pybullet_recomputes_inertias_from_collision_shapes_by_default(bullet, tmp_path):
    """Without URDF_USE_INERTIA_FROM_FILE the handle's tensor is that of its shapes' bounding
    box, not the URDF's (the leaf, a single box, happens to agree)."""
    params = DoorParams.sample(np.random.default_rng(0), "cabinet")
    path = tmp_path / "door.urdf"
    path.write_text(door_urdf(params))
    body = p.loadURDF(str(path), useFixedBase=True, physicsClientId=bullet)
    handle = np.array(p.getDynamicsInfo(body, 1, physicsClientId=bullet)[2])
    p.removeBody(body, physicsClientId=bullet)
    expected = np.diag(reference_view(door_urdf(params)).bodies["handle"].inertia)
    assert not np.allclose(handle, expected, rtol=0.01)


def test_the_mjcf_keeps_the_names_and_loads_with_no_other_file():
    text = door_mjcf(DoorParams.sample(np.random.default_rng(1), "room"))
    model = mujoco.MjModel.from_xml_string(text)
    bodies = {model.body(i).name for i in range(model.nbody)}
    assert bodies == {"world", "base", "door", "handle"}
    geoms = {model.geom(i).name for i in range(model.ngeom)}
    assert geoms == {"board", "leaf", "bar", "post_0", "post_1"}  # the visual-only barrel is gone
    assert model.njnt == 1 and model.joint(0).name == "hinge" and model.jnt_limited[0]
    assert ET.fromstring(text).find(".//joint[@name='hinge']").get("frictionloss") is not None


# Sliders ---------------------------------------------------------------------------------------
SLIDERS_PER_PRESET = 30
TRAVEL_FRACTIONS = np.linspace(0.0, 1.0, 9)
"""Where along the travel the slider's handle is compared: both limits and seven points between."""


def slider_travel(params: doors.SliderParams) -> np.ndarray:
    return params.lower + TRAVEL_FRACTIONS * params.travel


def slider_handle_positions(params: doors.SliderParams, client: int, path: Path) -> dict:
    """The grasp point over the travel (9, 3) [m], as each engine computes it from the file."""
    text = doors.slider_urdf(params)
    q = slider_travel(params)
    positions = {"pinocchio": doors.SliderKinematics(params).handle_position(q)}
    robot = yourdfpy.URDF.load(
        io.StringIO(text), load_meshes=False, build_collision_scene_graph=False
    )
    scene = []
    for value in q:
        robot.update_cfg({"slide": value})
        scene.append(robot.get_transform("handle")[:3, 3])
    positions["yourdfpy"] = np.array(scene)
    path.write_text(text)
    body = p.loadURDF(str(path), useFixedBase=True, physicsClientId=client)
    try:
        infos = [
            p.getJointInfo(body, j, physicsClientId=client)
            for j in range(p.getNumJoints(body, physicsClientId=client))
        ]
        slide = next(info[0] for info in infos if info[1] == b"slide")
        handle = next(info[0] for info in infos if info[12] == b"handle")
        bullet_positions = []
        for value in q:
            p.resetJointState(body, slide, value, physicsClientId=client)
            state = p.getLinkState(body, handle, computeForwardKinematics=1, physicsClientId=client)
            bullet_positions.append(state[4])
    finally:
        p.removeBody(body, physicsClientId=client)
    positions["pybullet"] = np.array(bullet_positions)
    # The handle is a moving link, so even MuJoCo's fusing URDF import keeps it as a body.
    for engine, source in (("mujoco urdf", text), ("mujoco mjcf", doors.mechanism_mjcf(params))):
        model = mujoco.MjModel.from_xml_string(source)
        data = mujoco.MjData(model)
        address = model.joint("slide").qposadr[0]
        rows = []
        for value in q:
            data.qpos[address] = value
            mujoco.mj_kinematics(model, data)
            rows.append(np.array(data.body("handle").xpos))
        positions[engine] = np.array(rows)
    return positions


@pytest.mark.parametrize("preset", sorted(doors.SLIDER_PRESETS))
def test_sliders_handle_agrees_in_every_engine_over_the_whole_travel(preset, bullet, tmp_path):
    rng = np.random.default_rng(17)
    worst = {}
    for index in range(SLIDERS_PER_PRESET):
        params = doors.SliderParams.sample(rng, preset)
        positions = slider_handle_positions(params, bullet, tmp_path / f"slider_{index}.urdf")
        reference = positions["pinocchio"]
        closed_form = params.rest_point + slider_travel(params)[:, None] * params.axis
        positions["closed form"] = closed_form
        for engine, rows in positions.items():
            worst[engine] = max(worst.get(engine, 0.0), float(np.max(np.abs(rows - reference))))
    assert set(worst) == {
        "pinocchio",
        "yourdfpy",
        "pybullet",
        "mujoco urdf",
        "mujoco mjcf",
        "closed form",
    }
    assert all(error <= HANDLE_METRES for error in worst.values()), worst


def slider_views(params: doors.SliderParams, client: int, path: Path) -> dict:
    """(the handle link's Body, (lower, upper, damping, friction)) as each engine reads them."""
    text = doors.slider_urdf(params)
    root = ET.fromstring(text)
    joint = root.find("joint[@name='slide']")
    limit, dynamics = joint.find("limit"), joint.find("dynamics")
    stated = (*(float(limit.get(k)) for k in ("lower", "upper")),) + tuple(
        float(dynamics.get(k)) for k in ("damping", "friction")
    )
    views = {"reference": (urdf_bodies(root)["handle"], stated)}
    kinematics = doors.SliderKinematics(params)
    model = kinematics.model
    views["pinocchio"] = (
        _pin_body(model.inertias[kinematics.joint_id]),
        (*kinematics.q_limits, model.damping[0], model.friction[0]),
    )
    robot = yourdfpy.URDF.load(io.StringIO(text), build_scene_graph=False, load_meshes=False)
    link, slide = robot.link_map["handle"], robot.joint_map["slide"]
    rotation = link.inertial.origin[:3, :3]
    views["yourdfpy"] = (
        Body(
            link.inertial.mass,
            link.inertial.origin[:3, 3],
            rotation @ link.inertial.inertia @ rotation.T,
        ),
        (
            slide.limit.lower,
            slide.limit.upper,
            float(slide.dynamics.damping),
            float(slide.dynamics.friction),
        ),
    )
    path.write_text(text)
    body = p.loadURDF(
        str(path), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
    )
    try:
        info = p.getJointInfo(body, 0, physicsClientId=client)
        assert info[1] == b"slide" and info[2] == p.JOINT_PRISMATIC and info[12] == b"handle"
        mass, _, diagonal, com, orientation = p.getDynamicsInfo(body, 0, physicsClientId=client)[:5]
        views["pybullet"] = (
            Body(mass, np.array(com), tensor(diagonal, _quaternion_matrix(orientation))),
            (info[8], info[9], info[6], info[7]),
        )
    finally:
        p.removeBody(body, physicsClientId=client)
    for engine, source in (("mujoco urdf", text), ("mujoco mjcf", doors.mechanism_mjcf(params))):
        compiled = mujoco.MjModel.from_xml_string(source)
        joint = compiled.joint("slide")
        assert joint.type[0] == mujoco.mjtJoint.mjJNT_SLIDE
        dof = joint.dofadr[0]
        views[engine] = (
            _mujoco_body(compiled, "handle"),
            (*joint.range, compiled.dof_damping[dof], compiled.dof_frictionloss[dof]),
        )
    return views


@pytest.mark.parametrize("preset", sorted(doors.SLIDER_PRESETS))
def test_the_sliders_joint_and_handle_mean_the_same_in_every_engine(preset, bullet, tmp_path):
    """The slide's limits, damping and friction, and the handle link's mass, centre of mass and
    full inertia tensor, as the URDF states them, in every engine."""
    rng = np.random.default_rng(19)
    problems = []
    for index in range(5):
        params = doors.SliderParams.sample(rng, preset)
        views = slider_views(params, bullet, tmp_path / f"slider_{index}.urdf")
        (want, stated) = views["reference"]
        assert want.mass == pytest.approx(params.handle_mass, rel=1e-9)
        scale = np.max(np.abs(want.inertia))
        for engine, (body, joint) in views.items():
            checks = (
                ("mass", body.mass, want.mass, want.mass),
                ("com", body.com, want.com, np.max(np.abs(want.com)) + 1e-3),
                ("inertia", body.inertia, want.inertia, scale),
                ("limits", joint[:2], stated[:2], params.travel),
                ("damping, friction", joint[2:], stated[2:], max(max(stated[2:]), 1e-6)),
            )
            for what, value, expected, size in checks:
                error = np.max(np.abs(np.asarray(value, dtype=float) - expected))
                if error > RELATIVE * size:
                    problems.append(f"slider {index} {engine} {what}: {value} != {expected}")
    assert not problems, "\n".join(problems[:20])
