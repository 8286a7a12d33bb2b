"""The door's images rendered by MuJoCo's offscreen renderer: another renderer's view of the same
door, at the same camera poses, size and field of view as :class:`doors.data.render.DoorRenderer`.

``MujocoRenderer(width, height).render_views(params, angles, cameras)`` returns (m, H, W, 3)
uint8, as ``DoorRenderer.render_views`` does, from the project's MJCF (:func:`doors.door_mjcf`):
the geometry, the colours and the hinge angle are the door's; the lighting and the background are
MuJoCo's (its head light, a black sky), which is the point: a model trained on pyrender's images
meets the images of another renderer. Needs the ``physics`` extra and EGL (``MUJOCO_GL=egl``, set
here unless given).

pyrender pins PyOpenGL 3.1.0, which predates the ``EGLDeviceEXT`` type MuJoCo's EGL backend
names; it is an opaque pointer, added here when missing. In one process, pyrender must be imported
before MuJoCo's renderer (this module imports it first).
"""

from __future__ import annotations

import ctypes
import math
import os

import numpy as np

from doors.data import render as _pyrender_first  # noqa: F401  (GL import order, see above)
from doors.data.cameras import Camera
from doors.errors import RenderError, require
from doors.mjcf import door_mjcf
from doors.params import DoorParams

os.environ.setdefault("MUJOCO_GL", "egl")
import OpenGL.EGL  # noqa: E402  (after MUJOCO_GL: the platform is chosen on first import)

if not hasattr(OpenGL.EGL, "EGLDeviceEXT"):  # PyOpenGL 3.1.0 (pyrender's pin)
    OpenGL.EGL.EGLDeviceEXT = ctypes.c_void_p
mujoco = require("mujoco", "physics")


def free_camera(camera: Camera) -> tuple[object, float]:
    """MuJoCo's free camera at ``camera``'s eye looking at its target with +z up, and the
    vertical field of view [deg] to set: the same pinhole as ``Camera.pose``."""
    eye, target = np.asarray(camera.eye, float), np.asarray(camera.target, float)
    forward = target - eye
    distance = float(np.linalg.norm(forward))
    forward /= distance
    view = mujoco.MjvCamera()
    view.type = mujoco.mjtCamera.mjCAMERA_FREE
    view.lookat[:] = target
    view.distance = distance
    view.azimuth = math.degrees(math.atan2(forward[1], forward[0]))
    view.elevation = math.degrees(math.asin(float(np.clip(forward[2], -1.0, 1.0))))
    return view, math.degrees(camera.yfov)


class MujocoRenderer:
    """Renders doors with MuJoCo's offscreen renderer (see the module docstring)."""

    def __init__(self, width: int = 64, height: int = 64):
        if int(width) != width or int(height) != height or width < 1 or height < 1:
            raise RenderError(f"image size must be positive integers, got {width}x{height}")
        self.width, self.height = int(width), int(height)

    def render_views(
        self, params: DoorParams, angles: np.ndarray, cameras: list[Camera]
    ) -> np.ndarray:
        """Images (m, height, width, 3) uint8 of one door at hinge ``angles`` [rad] seen by
        ``cameras``, as ``DoorRenderer.render_views`` gives them."""
        if len(angles) != len(cameras):
            raise RenderError(f"{len(angles)} angles but {len(cameras)} cameras")
        model = mujoco.MjModel.from_xml_string(door_mjcf(params))
        data = mujoco.MjData(model)
        hinge = model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "hinge")]
        out = np.empty((len(angles), self.height, self.width, 3), dtype=np.uint8)
        with mujoco.Renderer(model, self.height, self.width) as renderer:
            for i, (angle, camera) in enumerate(zip(angles, cameras, strict=True)):
                data.qpos[hinge] = angle
                mujoco.mj_forward(model, data)
                view, fovy = free_camera(camera)
                model.vis.global_.fovy = fovy
                renderer.update_scene(data, camera=view)
                out[i] = renderer.render()
        return out
