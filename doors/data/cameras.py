"""Where a door's images are taken from: pinhole cameras and their random distribution.

Pure numpy (no renderer): the generator's configuration (:class:`ViewDistribution`, part of a
store's ``config``) and the readers that parse it import this module without loading OpenGL.
:mod:`doors.data.render` draws the images. Frames: docs/conventions.md; the distribution:
docs/dataset.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from doors.errors import RenderError
from doors.mechanism import Mechanism
from doors.params import DoorParams, get_preset
from doors.slider import SliderParams

Range = tuple[float, float]


# Cameras ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Camera:
    """A pinhole camera at ``eye`` looking at ``target`` with ``+z`` up (world frame, metres).

    ``yfov`` is the vertical field of view [rad]; pixels are square. ``principal_offset`` moves
    the principal point from the image's centre by (right, down), in units of the image height (a
    camera whose intrinsics are slightly off; the varied look draws it, docs/dataset.md).
    """

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    yfov: float
    principal_offset: tuple[float, float] = (0.0, 0.0)

    def pose(self) -> np.ndarray:
        """Camera-to-world transform (4, 4) in OpenGL's convention: the camera looks along its -z,
        its +y is up in the image."""
        eye = np.asarray(self.eye, dtype=float)
        forward = np.asarray(self.target, dtype=float) - eye
        forward /= np.linalg.norm(forward)
        fx, fy, fz = forward
        # right = forward x up and up' = right x forward, written out: np.cross is slow on
        # 3-vectors, and this runs for every image.
        norm = math.hypot(fx, fy)
        if norm < 1e-9:
            raise RenderError("the camera looks straight up or down; its roll is undefined")
        rx, ry = fy / norm, -fx / norm
        pose = np.eye(4)
        pose[:3, 0] = (rx, ry, 0.0)
        pose[:3, 1] = (ry * fz, -rx * fz, rx * fy - ry * fx)
        pose[:3, 2] = -forward
        pose[:3, 3] = eye
        return pose

    def project(self, points, width: int, height: int) -> np.ndarray:
        """Pixel coordinates ``(column, row)`` of world points (..., 3), shape (..., 2).

        Row 0 is the top of the image, as in the arrays :meth:`DoorRenderer.render` returns; the
        pixel ``[r, c]`` covers ``[r, r + 1) x [c, c + 1)``. Points behind the camera give NaN.
        """
        points = np.asarray(points, dtype=float)
        world_to_camera = np.linalg.inv(self.pose())
        local = points @ world_to_camera[:3, :3].T + world_to_camera[:3, 3]
        depth = -local[..., 2]
        depth = np.where(depth > 0, depth, np.nan)
        focal = 0.5 * height / math.tan(0.5 * self.yfov)
        centre_column, centre_row = self.principal_point(width, height)
        column = centre_column + focal * local[..., 0] / depth
        row = centre_row - focal * local[..., 1] / depth
        return np.stack([column, row], axis=-1)

    def principal_point(self, width: int, height: int) -> tuple[float, float]:
        """The principal point ``(column, row)`` [pixels] in a ``width`` x ``height`` image."""
        return (
            0.5 * width + self.principal_offset[0] * height,
            0.5 * height + self.principal_offset[1] * height,
        )


def _door_size(name: str) -> float:
    """The mean of a door preset's mid width and mid height [m]."""
    p = get_preset(name)
    return 0.25 * (sum(p.width) + sum(p.height))


def preset_scale(preset: str) -> float:
    """How much larger the preset's doors are than BusyBox's (mean of mid width and mid height).

    Camera distances are given for ``busybox`` and multiplied by this factor for other presets.
    """
    return _door_size(preset) / _door_size("busybox")


@dataclass(frozen=True)
class ViewDistribution:
    """The random viewpoints of a door's images (lengths for ``busybox``, scaled per preset).

    The camera looks at the middle of the leaf's centre when closed and its centre at the image's
    angle (so the open leaf stays in view), jittered by ``target_jitter`` times the door's width
    and height, from ``distance``, turned by ``azimuth`` about the vertical towards the hinge side
    (negative: towards the handle side) and raised by ``elevation``. Seen from the hinge side the
    front of the leaf and its handle stay visible far into the opening; the spread keeps any one
    pixel from giving the kinematics away.
    """

    distance: Range = (0.20, 0.40)
    """Camera-to-target distance for ``busybox`` [m]."""
    azimuth: Range = (math.radians(-15.0), math.radians(45.0))
    """Rotation of the viewpoint about the vertical, towards the hinge side [rad]."""
    elevation: Range = (math.radians(0.0), math.radians(30.0))
    """Angle of the viewpoint above the horizontal [rad]."""
    target_jitter: float = 0.15
    """Half-range of the target's offset, as a fraction of the door's width and height."""
    yfov: float = math.radians(45.0)
    """Vertical field of view [rad]."""

    def sample(
        self, rng: np.random.Generator, params: Mechanism, angle: float, scale: float = 1.0
    ) -> Camera:
        """A camera for ``params`` at joint coordinate ``angle`` (a door's hinge angle [rad], a
        slider's displacement [m]); ``scale`` multiplies the distance (see
        :func:`preset_scale`)."""
        if isinstance(params, SliderParams):
            return self._sample_slider(rng, params, angle, scale)
        distance = scale * rng.uniform(*self.distance)
        azimuth = rng.uniform(*self.azimuth)
        elevation = rng.uniform(*self.elevation)
        jitter = rng.uniform(-self.target_jitter, self.target_jitter, size=2)
        # The leaf's centre line turns about the hinge: (cos q, -sin q) for a left hinge.
        half = 0.5 * params.width
        closed = np.array([params.hinge_x + params.hinge_sign * half, -params.thickness])
        opened = np.array(
            [
                params.hinge_x + params.hinge_sign * half * math.cos(angle),
                -params.thickness - half * math.sin(angle),
            ]
        )
        middle = 0.5 * (closed + opened)
        target = np.array(
            [
                middle[0] + jitter[0] * params.width,
                middle[1],
                params.door_z + (0.5 + jitter[1]) * params.height,
            ]
        )
        # Towards the hinge side is -x for a left hinge (the leaf extends to +x) and +x for right.
        direction = np.array(
            [
                -params.hinge_sign * math.sin(azimuth) * math.cos(elevation),
                -math.cos(azimuth) * math.cos(elevation),
                math.sin(elevation),
            ]
        )
        eye = target + distance * direction
        return Camera(tuple(eye), tuple(target), self.yfov)

    def _sample_slider(
        self, rng: np.random.Generator, params: SliderParams, q: float, scale: float
    ) -> Camera:
        """A slider's camera: it looks at the middle between the track's centre and the handle
        at ``q``, jittered by ``target_jitter`` times the carriage's sweep, from a distance
        scaled by how much larger that sweep is than the preset's typical door, turned by
        ``azimuth`` towards either side (a slider has no hinge side) and raised by
        ``elevation``."""
        left, right, bottom, top = params.moving_box
        sweep = max(right - left, top - bottom)
        preset = scale * _door_size("busybox")  # the typical door of the store's preset [m]
        distance = scale * rng.uniform(*self.distance) * sweep / preset
        azimuth = rng.uniform(*self.azimuth)
        elevation = rng.uniform(*self.elevation)
        jitter = rng.uniform(-self.target_jitter, self.target_jitter, size=2)
        side = 1.0 if rng.random() < 0.5 else -1.0
        middle = 0.5 * (params.track_centre + params.position(q))
        target = np.array(
            [
                middle[0] + jitter[0] * (right - left),
                -0.5 * params.carriage_front,
                middle[2] + jitter[1] * (top - bottom),
            ]
        )
        direction = np.array(
            [
                side * math.sin(azimuth) * math.cos(elevation),
                -math.cos(azimuth) * math.cos(elevation),
                math.sin(elevation),
            ]
        )
        eye = target + distance * direction
        return Camera(tuple(eye), tuple(target), self.yfov)


def sample_views(
    rng: np.random.Generator,
    params: Mechanism,
    n: int,
    preset: str = "busybox",
    views: ViewDistribution | None = None,
) -> tuple[np.ndarray, list[Camera]]:
    """``n`` joint coordinates, uniform over the joint's range (a door's angles from closed to the
    opening limit [rad], a slider's displacements from its lower to its upper limit [m]), and
    their cameras."""
    views = views or ViewDistribution()
    scale = preset_scale(preset)
    if isinstance(params, DoorParams):
        angles = rng.uniform(0.0, params.opening_limit, size=n)
    else:
        angles = rng.uniform(params.lower, params.upper, size=n)
    cameras = [views.sample(rng, params, angle, scale) for angle in angles]
    return angles, cameras
