"""The door's images rendered by MuJoCo's offscreen renderer: another renderer's view of the same
door, at the same camera poses, size and field of view as :class:`doors.data.render.DoorRenderer`.

``MujocoRenderer(width, height).render_views(params, angles, cameras)`` returns (m, H, W, 3)
uint8, as ``DoorRenderer.render_views`` does, from the project's MJCF
(:func:`doors.mechanism_mjcf`):
the geometry, the colours and the hinge angle are the door's; the lighting and the background are
MuJoCo's (its head light, a black sky), which is the point: a model trained on pyrender's images
meets the images of another renderer. :meth:`~MujocoRenderer.render_doors` renders many doors at
once, :func:`render_stored_views` a store's own views. Needs the
``physics`` extra and EGL.

MuJoCo's EGL context and pyrender's do not live together in one process (pyrender's renders
fail with a ``GLError`` once MuJoCo has rendered), so every render runs in a fresh child process,
where ``MUJOCO_GL=egl`` is set; pyrender pins PyOpenGL 3.1.0, which predates the
``EGLDeviceEXT`` type MuJoCo's EGL backend names, so the child adds that opaque pointer type.
"""

from __future__ import annotations

import concurrent.futures
import ctypes
import math
import multiprocessing
import os
from collections.abc import Sequence

import numpy as np

from doors.data.cameras import Camera
from doors.data.store import GenerateConfig
from doors.errors import RenderError, require
from doors.mechanism import Mechanism
from doors.mjcf import mechanism_mjcf

View = tuple[Mechanism, "np.ndarray | Sequence[float]", Sequence[Camera]]
"""One door's parameters, hinge angles [rad] and cameras, as ``door_views`` gives them."""


def render_stored_views(
    config: GenerateConfig, split: str, n_doors: int, images_per_door: int, progress: bool = False
) -> np.ndarray:
    """The first ``n_doors`` doors of a store's ``split``, their first ``images_per_door``
    views as MuJoCo renders them, (n_doors, m, H, W, 3) uint8: the store's own views
    (``door_views``: the same doors, hinge angles and cameras) at its resolution."""
    from tqdm import tqdm

    from doors.data.generation import door_views

    m = images_per_door
    views = []
    for i in tqdm(range(n_doors), desc="views", unit="door", leave=False, disable=not progress):
        params, angles, cameras = door_views(config, split, i)
        views.append((params, angles[:m], cameras[:m]))
    return np.stack(MujocoRenderer(config.resolution, config.resolution).render_doors(views))


class MujocoRenderer:
    """Renders doors with MuJoCo's offscreen renderer (see the module docstring)."""

    def __init__(self, width: int = 64, height: int = 64):
        if int(width) != width or int(height) != height or width < 1 or height < 1:
            raise RenderError(f"image size must be positive integers, got {width}x{height}")
        self.width, self.height = int(width), int(height)

    def render_views(
        self, params: Mechanism, angles: np.ndarray | Sequence[float], cameras: Sequence[Camera]
    ) -> np.ndarray:
        """Images (m, height, width, 3) uint8 of one door (or slider) at joint coordinates
        ``angles`` seen by ``cameras``, as ``DoorRenderer.render_views`` gives them."""
        return self.render_doors([(params, angles, cameras)])[0]

    def render_doors(self, views: Sequence[View]) -> list[np.ndarray]:
        """:meth:`render_views` of every door of ``views``, all in one child process."""
        for _, angles, cameras in views:
            if len(angles) != len(cameras):
                raise RenderError(f"{len(angles)} angles but {len(cameras)} cameras")
            # MuJoCo's free camera has its principal point at the centre (a varied store's
            # cameras need not): refuse rather than draw views its labels do not describe.
            shifted = [c.principal_offset for c in cameras if c.principal_offset != (0.0, 0.0)]
            if shifted:
                raise RenderError(
                    "MuJoCo renders centred principal points only; a camera has principal_offset "
                    f"{shifted[0]}"
                )
        require("mujoco", "physics")  # named here, in this process, if missing
        context = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as child:
            return child.submit(_render_in_child, list(views), self.width, self.height).result()


def _render_in_child(views: list[View], width: int, height: int) -> list[np.ndarray]:
    """The child's work: MuJoCo's EGL renderer on every door of ``views``."""
    os.environ["MUJOCO_GL"] = "egl"
    os.environ["PYOPENGL_PLATFORM"] = "egl"
    import OpenGL.EGL

    if not hasattr(OpenGL.EGL, "EGLDeviceEXT"):  # PyOpenGL 3.1.0 (pyrender's pin)
        OpenGL.EGL.EGLDeviceEXT = ctypes.c_void_p
    mujoco = require("mujoco", "physics")
    out = []
    for params, angles, cameras in views:
        model = mujoco.MjModel.from_xml_string(mechanism_mjcf(params))
        data = mujoco.MjData(model)
        hinge = model.jnt_qposadr[0]  # the one joint: a door's hinge, a slider's slide
        images = np.empty((len(angles), height, width, 3), dtype=np.uint8)
        with mujoco.Renderer(model, height, width) as renderer:
            for i, (angle, camera) in enumerate(zip(angles, cameras, strict=True)):
                data.qpos[hinge] = angle
                mujoco.mj_forward(model, data)
                view, fovy = _free_camera(mujoco, camera)
                model.vis.global_.fovy = fovy
                renderer.update_scene(data, camera=view)
                images[i] = renderer.render()
        out.append(images)
    return out


def _free_camera(mujoco: object, camera: Camera) -> tuple[object, float]:
    """MuJoCo's free camera at ``camera``'s eye looking at its target with +z up, and the
    vertical field of view [deg] to set: the same pinhole as ``Camera.pose``."""
    eye, target = np.asarray(camera.eye, float), np.asarray(camera.target, float)
    forward = target - eye
    distance = float(np.linalg.norm(forward))
    forward /= distance
    view = mujoco.MjvCamera()  # type: ignore[attr-defined]
    view.type = mujoco.mjtCamera.mjCAMERA_FREE  # type: ignore[attr-defined]
    view.lookat[:] = target
    view.distance = distance
    view.azimuth = math.degrees(math.atan2(forward[1], forward[0]))
    view.elevation = math.degrees(math.asin(float(np.clip(forward[2], -1.0, 1.0))))
    return view, math.degrees(camera.yfov)
