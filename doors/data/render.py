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
  ``lit=True`` selects pyrender's lit (PBR) shader instead, 2.3 times slower per frame;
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
from dataclasses import dataclass

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("LP_NUM_THREADS", "0")

import numpy as np  # noqa: E402

from doors.data.cameras import Camera  # noqa: E402
from doors.errors import RenderError, require  # noqa: E402
from doors.params import DoorParams  # noqa: E402
from doors.urdf import door_urdf  # noqa: E402

pyrender = require("pyrender", "render")
trimesh = require("trimesh", "render")
yourdfpy = require("yourdfpy", "render")
GL = require("OpenGL.GL", "render")  # PyOpenGL comes with pyrender

BAKED_LIGHT_DIRECTION = np.array([-0.4, -1.0, 0.7]) / np.linalg.norm([-0.4, -1.0, 0.7])
"""Unit vector towards the light that flat shading bakes into the face colours (world frame of the
closed door: from the robot's side, above and to the left)."""
BAKED_AMBIENT = 0.45
"""Brightness of a face turned away from the baked light; a face facing it has brightness 1."""
BACKGROUND = (0.3, 0.3, 0.3)
"""RGB of the background behind the board."""


@dataclass(frozen=True)
class Appearance:
    """How a door looks apart from its geometry and its materials' colours: the light (its
    direction, baked into the face colours or lighting the lit shader, and the brightness of
    faces turned away from it), the background, and a tint multiplying every face colour.
    The default is the dataset's fixed look; :func:`random_appearance` draws another per door
    (``GenerateConfig.appearance = "randomised"``), so that what a model learns from the images
    is the door, not one renderer's lighting and palette."""

    light_direction: tuple[float, float, float] = tuple(BAKED_LIGHT_DIRECTION)  # type: ignore[assignment]
    """Unit vector towards the light, in the closed door's world frame."""
    ambient: float = BAKED_AMBIENT
    """Brightness of a face turned away from the light (flat shading)."""
    background: tuple[float, float, float] = BACKGROUND
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)
    """RGB gains on every face colour (clipped to 1)."""


def random_appearance(rng: np.random.Generator) -> Appearance:
    """A look drawn from ``rng``: a light from the robot's side (any azimuth across the door,
    from level to overhead), ambient 0.25-0.65, a background of any dim colour, and each
    colour channel of the door scaled by 0.7-1.3."""
    direction = np.array([rng.uniform(-1.0, 1.0), rng.uniform(-1.0, -0.2), rng.uniform(0.0, 1.0)])
    direction /= np.linalg.norm(direction)
    return Appearance(
        light_direction=tuple(float(v) for v in direction),  # type: ignore[arg-type]
        ambient=float(rng.uniform(0.25, 0.65)),
        background=tuple(float(v) for v in rng.uniform(0.05, 0.6, 3)),  # type: ignore[arg-type]
        tint=tuple(float(v) for v in rng.uniform(0.7, 1.3, 3)),  # type: ignore[arg-type]
    )


# Scene -----------------------------------------------------------------------------------------
def _triangle_soup(
    urdf: yourdfpy.URDF, nodes: list[str], frame: str, lit: bool, appearance: Appearance
):
    """Positions, colours and (if lit) normals of the faces of ``nodes``, in ``frame``.

    Every triangle gets its own three vertices so that each face keeps its own colour.
    """
    light = np.asarray(appearance.light_direction)
    tint = np.asarray(appearance.tint, dtype=np.float32)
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
        rgba = np.asarray(mesh.visual.face_colors, dtype=np.float32) / 255.0
        if appearance.tint != (1.0, 1.0, 1.0):  # the fixed look stays bit for bit as it was
            rgba[:, :3] = np.minimum(rgba[:, :3] * tint, 1.0)
        if not lit:
            shade = appearance.ambient + (1.0 - appearance.ambient) * np.clip(
                face_normals @ light, 0.0, None
            )
            rgba[:, :3] *= shade[:, None].astype(np.float32)
        positions.append(vertices[mesh.faces].reshape(-1, 3))
        colors.append(np.repeat(rgba, 3, axis=0))
        normals.append(np.repeat(face_normals, 3, axis=0))
    return (
        np.concatenate(positions).astype(np.float32),
        np.concatenate(colors),
        np.concatenate(normals).astype(np.float32) if lit else None,
    )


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


class DoorScene:
    """The pyrender scene of one door, built once and re-posed for every image.

    Two meshes: the static part (the ``base`` link) and the moving part (every link downstream of
    the ``hinge``), the latter expressed in the hinge's child frame and posed at each angle by the
    hinge's URDF origin and axis (as read by yourdfpy).
    """

    def __init__(self, params: DoorParams, lit: bool = False, appearance: Appearance | None = None):
        appearance = appearance or Appearance()
        if not isinstance(params, DoorParams):
            raise TypeError(f"DoorScene expects DoorParams, got {type(params).__name__}")
        self.params = params
        self.urdf = yourdfpy.URDF.load(io.StringIO(door_urdf(params)))
        (joint_name,) = self.urdf.actuated_joint_names
        self.joint = self.urdf.joint_map[joint_name]
        self.moving_frame = self.joint.child
        base = self.urdf.base_link
        if self.joint.parent != base or self.joint.type != "revolute":
            raise RenderError(f"expected a revolute joint on {base!r}, got {self.joint}")
        moving_links = _moving_links(self.urdf)
        graph = self.urdf.scene.graph
        groups: dict[str, list[str]] = {base: [], self.moving_frame: []}
        for node in graph.nodes_geometry:
            link = graph.transforms.parents[node]
            groups[self.moving_frame if link in moving_links else base].append(node)

        material = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=(1.0, 1.0, 1.0, 1.0), metallicFactor=0.0, roughnessFactor=1.0
        )
        self.scene = pyrender.Scene(
            bg_color=(*appearance.background, 1.0), ambient_light=(0.3, 0.3, 0.3)
        )
        meshes = {}
        for frame, nodes in groups.items():
            positions, colors, normals = _triangle_soup(self.urdf, nodes, frame, lit, appearance)
            primitive = pyrender.Primitive(
                positions=positions, normals=normals, color_0=colors, material=material
            )
            meshes[frame] = pyrender.Mesh([primitive])
        self.scene.add(meshes[base])
        self.door_node = self.scene.add(meshes[self.moving_frame])
        self.camera_node = self.scene.add(pyrender.PerspectiveCamera(yfov=math.radians(45.0)))
        if lit:
            light_pose = Camera(appearance.light_direction, (0.0, 0.0, 0.0), 1.0).pose()
            self.scene.add(pyrender.DirectionalLight(intensity=3.0), pose=light_pose)
        self.set_angle(0.0)

    def set_angle(self, angle: float) -> None:
        """Pose the leaf and handle at hinge angle ``angle`` [rad] (0 closed)."""
        # The joint's own forward kinematics, as yourdfpy computes it in update_cfg, without
        # the scene-graph bookkeeping that makes update_cfg ten times slower.
        rotation = trimesh.transformations.rotation_matrix(float(angle), self.joint.axis)
        self.scene.set_pose(self.door_node, self.joint.origin @ rotation)

    def set_camera(self, camera: Camera) -> None:
        """Look through ``camera``; near and far planes follow its distance to the target."""
        distance = float(np.linalg.norm(np.subtract(camera.eye, camera.target)))
        node_camera = self.camera_node.camera
        node_camera.yfov = camera.yfov
        node_camera.znear = 0.02 * distance
        node_camera.zfar = 20.0 * distance
        self.scene.set_pose(self.camera_node, camera.pose())


# Renderer --------------------------------------------------------------------------------------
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
        self.flags = pyrender.RenderFlags.NONE if lit else pyrender.RenderFlags.FLAT
        try:
            self._offscreen = _OffscreenRenderer(self.width, self.height)
        except Exception as error:  # EGL/GL failures come as many unrelated exception types
            raise RenderError(
                f"cannot create an EGL context ({type(error).__name__}: {error}); headless "
                "rendering needs Mesa's EGL (libegl1, libgl1-mesa-dri) or a GPU driver"
            ) from error

    def scene(self, params: DoorParams, appearance: Appearance | None = None) -> DoorScene:
        """The scene of one door, shaded to match this renderer (``appearance``: the dataset's
        fixed look if None)."""
        return DoorScene(params, lit=self.lit, appearance=appearance)

    def render(self, scene: DoorScene, angle: float, camera: Camera) -> np.ndarray:
        """The image (height, width, 3) uint8 of ``scene`` at hinge angle ``angle`` [rad]."""
        if self._offscreen is None:
            raise RenderError("this renderer has been closed")
        scene.set_angle(angle)
        scene.set_camera(camera)
        color, _ = self._offscreen.render(scene.scene, self.flags)
        return np.array(color)

    def render_views(
        self,
        params: DoorParams,
        angles,
        cameras: list[Camera],
        appearance: Appearance | None = None,
    ) -> np.ndarray:
        """Images (m, height, width, 3) uint8 of one door at ``angles`` seen by ``cameras``."""
        if len(angles) != len(cameras):
            raise RenderError(f"{len(angles)} angles but {len(cameras)} cameras")
        scene = self.scene(params, appearance)
        out = np.empty((len(angles), self.height, self.width, 3), dtype=np.uint8)
        for i, (angle, camera) in enumerate(zip(angles, cameras, strict=True)):
            out[i] = self.render(scene, angle, camera)
        return out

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
