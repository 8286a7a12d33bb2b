"""Off-screen images of a door: yourdfpy's trimesh scene of the URDF, drawn by pyrender over EGL.

The scene is built from :func:`doors.urdf.door_urdf` text (through yourdfpy), so the images show
the very door that Pinocchio and the simulator use. Rendering runs headless through EGL: on a CPU
through Mesa's llvmpipe, on a GPU where there is one.

Speed matters (the dataset is ~82,000 images), so the pipeline avoids every avoidable cost:

- one :class:`DoorRenderer` (one GL context) per process, reused for every image
  (:func:`shared_renderer`);
- one :class:`DoorScene` per door, reused for all its images: a new angle or camera only moves
  a node, nothing is rebuilt or re-uploaded;
- two draw calls per image: the URDF's visuals are merged into one static mesh (board, hinge
  barrel) and one moving mesh (leaf and handle, posed by the hinge);
- flat shading (``RenderFlags.FLAT``, no lighting pass) with the light *baked* into the face
  colours once per door, so faces of different orientation still differ in brightness;
  ``lit=True`` selects pyrender's lit (PBR) shader instead, slower per frame (by how much:
  docs/benchmarks.md, rendering);
- colour read-back only: pyrender's offscreen path always reads and linearises the depth buffer,
  which images do not use;
- Mesa renders in the calling thread (``LP_NUM_THREADS=0``): at 64×64 llvmpipe's rasteriser
  threads cost more in synchronisation than they save, and parallelism comes from processes.

``PYOPENGL_PLATFORM=egl`` and ``LP_NUM_THREADS=0`` are set here, before pyrender (and PyOpenGL)
is imported, unless the user set them. ``import doors`` does not import this module.
The cameras (where the images are taken from) are in :mod:`doors.data.cameras`.
Frames: docs/conventions.md. The camera distribution: docs/dataset.md.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("LP_NUM_THREADS", "0")

import numpy as np  # noqa: E402

from doors.data.cameras import Camera  # noqa: E402
from doors.data.channels import CHANNELS, SEGMENTATION_CLASSES  # noqa: E402
from doors.data.looks import (  # noqa: E402, F401  (the look's names had their home here)
    BACKGROUND,
    BAKED_AMBIENT,
    BAKED_LIGHT_DIRECTION,
    RGB,
    Appearance,
    Distractor,
    Texture,
    Vector,
    apply_sensor,
    random_appearance,
    scene_look,
    texture_coordinates,
    texture_image,
)
from doors.errors import RenderError, require  # noqa: E402
from doors.mechanism import Mechanism, mechanism_kind  # noqa: E402
from doors.urdf import mechanism_urdf  # noqa: E402

# pyrender and yourdfpy have no types: as Any, their classes can annotate and be subclassed.
pyrender: Any = require("pyrender", "render")
trimesh = require("trimesh", "render")
yourdfpy: Any = require("yourdfpy", "render")
GL = require("OpenGL.GL", "render")  # PyOpenGL comes with pyrender


# Scene -----------------------------------------------------------------------------------------
LIT_INTENSITY = 3.0
"""The lit shader's main light: a directional light of this intensity."""
LIT_AMBIENT = 0.3
"""The lit shader's ambient light under the fixed look (scaled by the look's ambient level)."""
_SEGMENTATION_COLORS = np.array([[0, 0, 0], [255, 0, 0], [0, 255, 0], [0, 0, 255]], np.uint8)
"""The colour each label is drawn in; a pixel takes the label of the nearest colour (edges are
blended by the framebuffer's 4x multisampling)."""
_HANDLE_LINK = "handle"


@dataclass(frozen=True)
class _Soup:
    """The faces of one part as a triangle soup in its frame: every triangle its own three
    vertices, so that each face keeps its own colour."""

    positions: np.ndarray
    """(N, 3) float32 [m]."""
    normals: np.ndarray
    """(N, 3) float64, each vertex its face's normal."""
    rgba: np.ndarray
    """(N, 3 or 4) float32 in [0, 1]: the materials' colours."""


def _triangle_soup(urdf: yourdfpy.URDF, nodes: list[str], frame: str) -> _Soup:
    """The faces of ``nodes`` in ``frame``."""
    graph = urdf.scene.graph
    positions, colors, normals = [], [], []
    for node in nodes:
        transform, geometry_name = graph.get(frame_to=node, frame_from=frame)
        mesh = urdf.scene.geometry[geometry_name]
        # Transform the raw arrays: copying a trimesh primitive re-creates it, several times
        # slower than everything else here.
        rotation, translation = transform[:3, :3], transform[:3, 3]
        vertices = mesh.vertices @ rotation.T + translation
        face_normals = mesh.face_normals @ rotation.T
        # yourdfpy has painted each face with the visual's URDF material (from DoorParams).
        positions.append(vertices[mesh.faces].reshape(-1, 3))
        colors.append(np.asarray(mesh.visual.face_colors, dtype=np.float32) / 255.0)
        normals.append(face_normals)
    return _Soup(
        np.concatenate(positions).astype(np.float32),
        np.repeat(np.concatenate(normals), 3, axis=0),
        np.repeat(np.concatenate(colors), 3, axis=0),
    )


def _shaded_colors(soup: _Soup, lit: bool, appearance: Appearance) -> np.ndarray:
    """The soup's vertex colours under ``appearance``: the materials' colours times the tint,
    and, unless ``lit`` (the lit shader lights them), times the flat shading of every light
    (the soup's normals taken as world-frame ones: the closed door's)."""
    rgba = soup.rgba.copy()
    if appearance.tint != (1.0, 1.0, 1.0):  # the fixed look stays bit for bit as it was
        rgba[:, :3] = np.minimum(rgba[:, :3] * np.asarray(appearance.tint, dtype=np.float32), 1.0)
    if not lit:
        rgba[:, :3] *= _flat_shade(soup.normals, appearance).astype(np.float32)
    return rgba


def _flat_shade(normals: np.ndarray, appearance: Appearance) -> np.ndarray:
    """(N, 1 or 3) brightness of faces of ``normals``: the ambient level, plus the rest times the
    light that each light casts on them."""
    ambient = appearance.ambient
    if appearance.light_color == (1.0, 1.0, 1.0) and not appearance.lights:  # the fixed look
        return (ambient + (1.0 - ambient) * np.clip(normals @ appearance.light_direction, 0, None))[
            :, None
        ]
    light = np.clip(normals @ appearance.light_direction, 0.0, None)[:, None] * np.asarray(
        appearance.light_color
    )
    for extra in appearance.lights:
        cosine = np.clip(normals @ np.asarray(extra.direction), 0.0, None)[:, None]
        light = light + extra.intensity * cosine * np.asarray(extra.color)
    return ambient + (1.0 - ambient) * light


def _moving_links(urdf: yourdfpy.URDF) -> set[str]:
    """Links downstream of a movable joint (for a door: the leaf and the handle)."""
    moving: set[str] = set()
    changed = True
    while changed:  # joints need not be listed parent-first
        changed = False
        for joint in urdf.robot.joints:
            if joint.child not in moving and (joint.type != "fixed" or joint.parent in moving):
                moving.add(joint.child)
                changed = True
    return moving


_UNIT_SHAPES: dict[str, tuple[np.ndarray, np.ndarray]] = {}
"""Distractor shape -> (vertices, faces) of its trimesh primitive of size 1, made on first use."""


def _unit_shape(shape: str) -> tuple[np.ndarray, np.ndarray]:
    if shape not in _UNIT_SHAPES:
        mesh = {
            "box": lambda: trimesh.creation.box((1.0, 1.0, 1.0)),
            "cylinder": lambda: trimesh.creation.cylinder(0.5, 1.0, sections=12),
            "sphere": lambda: trimesh.creation.icosphere(1, 0.5),
        }[shape]()
        _UNIT_SHAPES[shape] = (np.asarray(mesh.vertices), np.asarray(mesh.faces))
    return _UNIT_SHAPES[shape]


def _extras_soup(params: Mechanism, appearance: Appearance) -> _Soup | None:
    """The world-frame faces of what is not the door: the backdrop (a wall behind the board,
    when it is textured) and the distractors."""
    positions, colors = [], []
    if appearance.backdrop_texture is not None:
        size = 8.0 * max(params.board_width, params.board_height)
        y = params.board_thickness + 0.3 * max(params.board_width, params.board_height)
        x0, x1, z0, z1 = -size, size, -size, size + params.board_height
        corners = np.array([[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]])
        positions.append(corners[[0, 1, 2, 0, 2, 3]])  # facing -y, towards the cameras
        colors.append(np.ones((6, 3)))
    for distractor in appearance.distractors:
        vertices, faces = _unit_shape(distractor.shape)
        points = vertices * distractor.size + np.asarray(distractor.center)
        positions.append(points[faces].reshape(-1, 3))
        colors.append(np.tile(distractor.color, (3 * len(faces), 1)))
    if not positions:
        return None
    soup_positions = np.concatenate(positions)
    triangles = soup_positions.reshape(-1, 3, 3)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    rgba = np.concatenate([np.concatenate(colors), np.ones((len(soup_positions), 1))], 1)
    return _Soup(
        soup_positions.astype(np.float32),
        np.repeat(normals, 3, axis=0),
        rgba.astype(np.float32),
    )


class DoorScene:
    """The pyrender scene of one door (or slider), built once and re-posed for every image.

    Two meshes: the static part (the ``base`` link) and the moving part (every link downstream
    of the ``hinge``, or the ``slide``), the latter expressed in the joint's child frame and
    posed at each joint coordinate by the joint's URDF origin and axis (as read by yourdfpy).
    :meth:`set_appearance` re-colours them (and adds the backdrop, the distractors and the
    lights a look asks for) for the next image.
    """

    def __init__(self, params: Mechanism, lit: bool = False, appearance: Appearance | None = None):
        mechanism_kind(params)  # a TypeError for anything but a door's or a slider's parameters
        self.params = params
        self.renderer_lit = bool(lit)
        self.urdf = yourdfpy.URDF.load(io.StringIO(mechanism_urdf(params)))
        (joint_name,) = self.urdf.actuated_joint_names
        self.joint = self.urdf.joint_map[joint_name]
        self.moving_frame = self.joint.child
        base = self.urdf.base_link
        if self.joint.parent != base or self.joint.type not in ("revolute", "prismatic"):
            raise RenderError(
                f"expected a revolute or prismatic joint on {base!r}, got {self.joint}"
            )
        moving_links = _moving_links(self.urdf)
        graph = self.urdf.scene.graph
        groups: dict[str, list[str]] = {base: [], self.moving_frame: []}
        for node in graph.nodes_geometry:
            link = graph.transforms.parents[node]
            groups[self.moving_frame if link in moving_links else base].append(node)
        self._base_soup = _triangle_soup(self.urdf, groups[base], base)
        self._moving_soup = _triangle_soup(self.urdf, groups[self.moving_frame], self.moving_frame)
        self._groups = groups
        self._segmentation_nodes: dict | None = None  # label -> node, made on first request
        self._extras: _Soup | None = None  # the look's backdrop and distractors
        # their invisible mesh of the segmentation pass (a pyrender node), and its look
        self._extras_mask: tuple[Any, Appearance] | None = None
        self.scene = pyrender.Scene(ambient_light=(0.3, 0.3, 0.3))
        self.camera_node = self.scene.add(pyrender.PerspectiveCamera(yfov=math.radians(45.0)))
        self._intrinsics_node = None
        self._look_nodes: list = []
        self.angle = 0.0
        self.appearance: Appearance | None = None
        self.set_appearance(appearance or Appearance())

    @property
    def lit(self) -> bool:
        """Whether the current look is drawn with pyrender's lit shader."""
        return self.renderer_lit or bool(self.appearance and self.appearance.lit)

    def set_appearance(self, appearance: Appearance) -> None:
        """Draw the next images under ``appearance``: nothing is rebuilt when only its background
        or its sensor differ from the current one's."""
        if self.appearance is not None and scene_look(appearance) == scene_look(self.appearance):
            self.appearance = appearance
            self.scene.bg_color = np.array([*appearance.background, 1.0])
            return
        for node in self._look_nodes:
            self.scene.remove_node(node)
        self.appearance = appearance
        lit = self.lit
        self.scene.bg_color = np.array([*appearance.background, 1.0])
        material = {"metallicFactor": appearance.metallic, "roughnessFactor": appearance.roughness}
        # Flat shading is baked into the leaf as the closed door's light, whatever its angle.
        static = [self._primitive(self._base_soup, lit, appearance.board_texture, material)]
        self._extras = _extras_soup(self.params, appearance)
        if self._extras is not None:
            # In the board's mesh, drawn after it: a mesh of its own, posed as the board, would
            # be drawn before or after it in the order of pyrender's set of nodes, and the
            # pixels where a distractor meets the board would differ from process to process.
            static.append(self._primitive(self._extras, lit, appearance.backdrop_texture, material))
        self.base_node = self.scene.add(pyrender.Mesh(static))
        moving = self._primitive(self._moving_soup, lit, appearance.leaf_texture, material)
        self.door_node = self.scene.add(pyrender.Mesh([moving]))
        self._look_nodes = [self.base_node, self.door_node]
        if lit:
            self._look_nodes += self._add_lights(appearance)
        self.set_angle(self.angle)

    def _primitive(self, soup: _Soup, lit: bool, texture, material) -> pyrender.Primitive:
        """A pyrender primitive of ``soup`` coloured under the scene's look, ``texture`` on it."""
        assert self.appearance is not None  # set by set_appearance, which __init__ calls
        colors = _shaded_colors(soup, lit, self.appearance)
        factors: dict = {"baseColorFactor": (1.0, 1.0, 1.0, 1.0)}
        factors.update(material if lit else {"metallicFactor": 0.0, "roughnessFactor": 1.0})
        texcoords = None
        if texture is not None:
            factors["baseColorTexture"] = pyrender.Texture(
                source=texture_image(texture), source_channels="RGB"
            )
            texcoords = texture_coordinates(soup.positions, soup.normals, texture)
        return pyrender.Primitive(
            positions=soup.positions,
            normals=soup.normals.astype(np.float32) if lit else None,
            color_0=colors,
            texcoord_0=texcoords,
            material=pyrender.MetallicRoughnessMaterial(**factors),
        )

    def _add_lights(self, appearance: Appearance) -> list:
        """The lit shader's lights: the main one (directional) and the others, each directional
        or, where it has a position, a point light whose light falls off with the square of the
        distance (as bright as a directional one at the door's centre)."""
        lights: list[tuple[Vector, RGB, float, Vector | None]] = [
            (appearance.light_direction, appearance.light_color, 1.0, None)
        ]
        lights += [(x.direction, x.color, x.intensity, x.position) for x in appearance.lights]
        centre = self.params.centre
        nodes = []
        for direction, color, intensity, position in lights:
            if position is None:
                light = pyrender.DirectionalLight(color=color, intensity=LIT_INTENSITY * intensity)
                pose = Camera(direction, (0.0, 0.0, 0.0), 1.0).pose()
            else:
                distance2 = float(np.sum(np.square(np.subtract(position, centre))))
                light = pyrender.PointLight(
                    color=color, intensity=LIT_INTENSITY * intensity * distance2
                )
                pose = np.eye(4)
                pose[:3, 3] = position
            nodes.append(self.scene.add(light, pose=pose))
        self.scene.ambient_light = np.full(3, LIT_AMBIENT * appearance.ambient / BAKED_AMBIENT)
        return nodes

    def set_angle(self, angle: float) -> None:
        """Pose the moving part at joint coordinate ``angle``: a door's hinge angle [rad] (0
        closed), a slider's displacement [m] (0 at rest)."""
        # The joint's own forward kinematics, as yourdfpy computes it in update_cfg, without
        # the scene-graph bookkeeping that makes update_cfg ten times slower.
        self.angle = float(angle)
        if self.joint.type == "prismatic":
            motion = trimesh.transformations.translation_matrix(self.angle * self.joint.axis)
        else:
            motion = trimesh.transformations.rotation_matrix(self.angle, self.joint.axis)
        pose = self.joint.origin @ motion
        self.scene.set_pose(self.door_node, pose)
        for label, node in (self._segmentation_nodes or {}).items():
            if label != "board":
                self.scene.set_pose(node, pose)

    def segmentation_map(self) -> dict:
        """The nodes of the segmentation pass -> their label's colour: a mesh per label, kept
        invisible to the image passes, and the look's backdrop and distractors as
        background (so that they hide what they hide)."""
        if self._segmentation_nodes is None:
            moving = self.moving_frame
            parents = self.urdf.scene.graph.transforms.parents
            handle = [n for n in self._groups[moving] if parents[n] == _HANDLE_LINK]
            leaf = [n for n in self._groups[moving] if n not in handle]
            parts = {"leaf": leaf, "handle": handle}  # a slider's one moving link is its handle
            soups = {"board": self._base_soup} | {
                label: _triangle_soup(self.urdf, nodes, moving)
                for label, nodes in parts.items()
                if nodes
            }
            self._segmentation_nodes = {
                label: self._mask_node(soup) for label, soup in soups.items()
            }
            self.set_angle(self.angle)
        colors = {
            node: _SEGMENTATION_COLORS[SEGMENTATION_CLASSES.index(label)]
            for label, node in self._segmentation_nodes.items()
        }
        assert self.appearance is not None  # set by set_appearance, which __init__ calls
        look = scene_look(self.appearance)
        if self._extras_mask is not None and self._extras_mask[1] != look:
            self.scene.remove_node(self._extras_mask[0])
            self._extras_mask = None
        if self._extras is not None:
            if self._extras_mask is None:
                self._extras_mask = (self._mask_node(self._extras), look)
            colors[self._extras_mask[0]] = _SEGMENTATION_COLORS[0]
        return colors

    def _mask_node(self, soup: _Soup):
        """A node of ``soup``'s faces for the segmentation pass, invisible to the others."""
        mesh = pyrender.Mesh([pyrender.Primitive(positions=soup.positions)])
        mesh.is_visible = False
        return self.scene.add(mesh)

    def set_camera(self, camera: Camera, width: int = 64, height: int = 64) -> None:
        """Look through ``camera`` (into images of ``width`` x ``height`` pixels, which place its
        principal point); near and far planes follow its distance to the target."""
        distance = float(np.linalg.norm(np.subtract(camera.eye, camera.target)))
        znear, zfar = 0.02 * distance, 20.0 * distance
        if camera.principal_offset == (0.0, 0.0):
            node = self.camera_node
            node.camera.yfov, node.camera.znear, node.camera.zfar = camera.yfov, znear, zfar
        else:  # pyrender's perspective camera has its principal point at the centre
            focal = 0.5 * height / math.tan(0.5 * camera.yfov)
            cx, cy = camera.principal_point(width, height)
            if self._intrinsics_node is None:
                self._intrinsics_node = self.scene.add(pyrender.IntrinsicsCamera(1, 1, 0, 0))
            node = self._intrinsics_node
            intrinsics = node.camera
            intrinsics.fx = intrinsics.fy = focal
            intrinsics.cx, intrinsics.cy = cx, cy
            intrinsics.znear, intrinsics.zfar = znear, zfar
        self.scene.main_camera_node = node
        self.scene.set_pose(node, camera.pose())


# Renderer --------------------------------------------------------------------------------------
def _shader_flags(lit: bool):
    """pyrender's flags for the lit shader, or for flat shading (the light baked in)."""
    return pyrender.RenderFlags.NONE if lit else pyrender.RenderFlags.FLAT


class _ColorOnlyRenderer(pyrender.Renderer):
    """pyrender's renderer, reading back only the colour buffer (no depth blit, read or unproject).

    Overrides the private ``_read_main_framebuffer`` of pyrender 0.1.45 (its last release).
    """

    def _read_main_framebuffer(self, scene, flags):
        if flags & pyrender.RenderFlags.DEPTH_ONLY:
            return super()._read_main_framebuffer(scene, flags)
        width, height = self._main_fb_dims
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb_ms)
        GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._main_fb)
        GL.glBlitFramebuffer(
            0, 0, width, height, 0, 0, width, height, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR
        )
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)  # rows of 3 * width bytes, any width
        buffer = GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
        color = np.frombuffer(buffer, dtype=np.uint8).reshape(height, width, 3)
        return color[::-1], None  # OpenGL's rows start at the bottom


class _OffscreenRenderer(pyrender.OffscreenRenderer):
    """pyrender's ``OffscreenRenderer`` (EGL context and all) with :class:`_ColorOnlyRenderer`."""

    def _create(self):
        super()._create()
        self._renderer = _ColorOnlyRenderer(self.viewport_width, self.viewport_height)

    def delete(self):
        """Free this renderer's GL objects and context, and only those.

        pyrender's EGL ``delete`` ends with ``eglTerminate``, which destroys every context on the
        display, those of the other renderers of this process included.
        """
        platform = self._platform
        if platform is None or not hasattr(platform, "_egl_display"):  # not EGL, or deleted
            return super().delete() if platform is not None else None
        from OpenGL import EGL

        platform.make_current()
        self._renderer.delete()
        EGL.eglMakeCurrent(
            platform._egl_display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, EGL.EGL_NO_CONTEXT
        )
        EGL.eglDestroyContext(platform._egl_display, platform._egl_context)
        self._renderer = self._platform = None


class DoorRenderer:
    """One off-screen GL context and framebuffer: renders :class:`DoorScene` images.

    ``width`` and ``height`` in pixels; ``lit`` chooses pyrender's lit shader over flat shading
    with baked light (it must match the scenes', see :meth:`scene`). Create one per process
    (:func:`shared_renderer`) and reuse it; :meth:`close` frees the context.
    """

    def __init__(self, width: int = 64, height: int = 64, lit: bool = False):
        if int(width) != width or int(height) != height or width < 1 or height < 1:
            raise RenderError(f"image size must be positive integers, got {width}x{height}")
        self.width, self.height, self.lit = int(width), int(height), bool(lit)
        self.flags = _shader_flags(self.lit)
        try:
            self._offscreen: _OffscreenRenderer | None = _OffscreenRenderer(self.width, self.height)
        except Exception as error:  # EGL/GL failures come as many unrelated exception types
            raise RenderError(
                f"cannot create an EGL context ({type(error).__name__}: {error}); headless "
                "rendering needs Mesa's EGL (libegl1, libgl1-mesa-dri) or a GPU driver"
            ) from error

    def scene(self, params: Mechanism, appearance: Appearance | None = None) -> DoorScene:
        """The scene of one door, shaded to match this renderer (``appearance``: the dataset's
        fixed look if None)."""
        return DoorScene(params, lit=self.lit, appearance=appearance)

    def render(self, scene: DoorScene, angle: float, camera: Camera) -> np.ndarray:
        """The image (height, width, 3) uint8 of ``scene`` at joint coordinate ``angle``, under
        the scene's current appearance (its shader and its sensor)."""
        if self._offscreen is None:
            raise RenderError("this renderer has been closed")
        scene.set_angle(angle)
        scene.set_camera(camera, self.width, self.height)
        color, _ = self._offscreen.render(scene.scene, _shader_flags(scene.lit))
        sensor = scene.appearance.sensor if scene.appearance is not None else None
        return np.array(color) if sensor is None else apply_sensor(color, sensor)

    def render_channels(
        self, scene: DoorScene, angle: float, camera: Camera, channels: Sequence[str] = ("rgb",)
    ) -> dict[str, np.ndarray]:
        """The ``channels`` (names of :data:`CHANNELS`) of one view of ``scene``: channel ->
        array. The image is :meth:`render`'s, bit for bit; depth and segmentation take a pass
        each."""
        unknown = [c for c in channels if c not in CHANNELS]
        if unknown:
            raise RenderError(f"unknown channels {unknown}; choose from {', '.join(CHANNELS)}")
        if self._offscreen is None:
            raise RenderError("this renderer has been closed")
        out: dict[str, np.ndarray] = {}
        if "rgb" in channels:
            out["rgb"] = self.render(scene, angle, camera)
        else:
            scene.set_angle(angle)
            scene.set_camera(camera, self.width, self.height)
        if "depth" in channels:  # pyrender linearises the depth buffer: metres, 0 for nothing
            depth = self._offscreen.render(scene.scene, pyrender.RenderFlags.DEPTH_ONLY)
            out["depth"] = np.asarray(depth, dtype=np.float32)
        if "segmentation" in channels:
            colors = scene.segmentation_map()
            hidden = [node for node in colors if not node.mesh.is_visible]
            for node in hidden:
                node.mesh.is_visible = True
            try:
                color, _ = self._offscreen.render(
                    scene.scene, pyrender.RenderFlags.SEG, seg_node_map=colors
                )
            finally:
                for node in hidden:
                    node.mesh.is_visible = False
            distance = np.abs(
                np.asarray(color, np.int16)[..., None, :] - _SEGMENTATION_COLORS.astype(np.int16)
            ).sum(-1)
            out["segmentation"] = distance.argmin(-1).astype(np.uint8)
        return out

    def render_views(
        self,
        params: Mechanism,
        angles,
        cameras: list[Camera],
        appearance: Appearance | Sequence[Appearance] | None = None,
    ) -> np.ndarray:
        """Images (m, height, width, 3) uint8 of one door at ``angles`` seen by ``cameras``,
        under ``appearance``: one for every image, or one per image."""
        return self.render_view_channels(params, angles, cameras, appearance)["rgb"]

    def render_view_channels(
        self,
        params: Mechanism,
        angles,
        cameras: list[Camera],
        appearance: Appearance | Sequence[Appearance] | None = None,
        channels: Sequence[str] = ("rgb",),
    ) -> dict[str, np.ndarray]:
        """:meth:`render_channels` of every view of one door (as :meth:`render_views`):
        channel -> the views' arrays stacked, (m, ...)."""
        if len(angles) != len(cameras):
            raise RenderError(f"{len(angles)} angles but {len(cameras)} cameras")
        looks = list(appearance) if isinstance(appearance, Sequence) else None
        if looks is not None and len(looks) != len(angles):
            raise RenderError(f"{len(angles)} angles but {len(looks)} appearances")
        scene = self.scene(params, looks[0] if looks else appearance)  # type: ignore[arg-type]
        views = []
        for i, (angle, camera) in enumerate(zip(angles, cameras, strict=True)):
            if looks:
                scene.set_appearance(looks[i])
            views.append(self.render_channels(scene, angle, camera, channels))
        return {name: np.stack([view[name] for view in views]) for name in views[0]}

    def close(self) -> None:
        """Free the GL context (idempotent)."""
        if self._offscreen is not None:
            self._offscreen.delete()
            self._offscreen = None

    def __enter__(self) -> DoorRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


_shared: tuple[int, tuple[int, int, bool], DoorRenderer] | None = None
"""(pid, settings, renderer) of this process's shared renderer."""


def shared_renderer(width: int = 64, height: int = 64, lit: bool = False) -> DoorRenderer:
    """This process's renderer for the given settings, created on first use and then reused.

    A renderer inherited through ``fork`` is not reused (a GL context does not survive a fork);
    it is left alone rather than freed, since its context belongs to the parent.
    """
    global _shared
    settings = (int(width), int(height), bool(lit))
    if _shared is not None and _shared[0] == os.getpid():
        if _shared[1] == settings:
            return _shared[2]
        _shared[2].close()
    _shared = (os.getpid(), settings, DoorRenderer(*settings))
    return _shared[2]
