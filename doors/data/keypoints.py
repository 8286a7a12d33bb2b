"""Where a door's (or a slider's) geometry lands in each image: the renderer's keypoint labels.

Five points of the leaf (:data:`KEYPOINTS`), placed in the world by the door's closed-form
articulation (the same hinge, leaf and handle frames as ``doors.urdf``'s template), projected
through each view's :class:`~doors.data.cameras.Camera` with
:meth:`~doors.data.cameras.Camera.project`. A slider has five of its own (:data:`SLIDER_KEYPOINTS`),
in the same slots, the grasp point last as a door's. Pure numpy: the labels of any stored door
follow from its parameters and its view stream (``door_streams(seed, split, index)["views"]``),
without rendering. The rule for ``visible`` is in docs/dataset.md.

These labels are simulator knowledge: only models named for it (``learning.geometry`` and the
``-geo`` models) ever read them, never the paper's models.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from doors.data.cameras import Camera
from doors.mechanism import Mechanism
from doors.params import DoorParams
from doors.slider import SliderParams

KEYPOINTS = ("hinge_top", "hinge_bottom", "free_top", "free_bottom", "handle")
"""The keypoints' names, in the order of the store's ``keypoints`` arrays: the hinge axis at the
top and the bottom of the leaf's front face, the free (handle-side) edge of the front face at its
top and bottom, and the grasp point (the middle of the handle bar)."""


SLIDER_KEYPOINTS = ("track_start", "track_end", "carriage_start", "carriage_end", "handle")
"""A slider's keypoints, in the slots of :data:`KEYPOINTS`: the grasp point at either end of its
travel (q at the lower and at the upper limit), the middle of the carriage's front face at its
two ends along the slide, and the grasp point."""


def keypoint_names(params: Mechanism) -> tuple[str, ...]:
    """The names of ``params``' keypoints: :data:`KEYPOINTS` for a door, :data:`SLIDER_KEYPOINTS`
    for a slider."""
    return SLIDER_KEYPOINTS if isinstance(params, SliderParams) else KEYPOINTS


def slider_points(params: SliderParams, q: float) -> np.ndarray:
    """A slider's keypoints in the world frame at joint coordinate ``q`` [m], shape (5, 3) [m]."""
    front = np.array([0.0, params.handle_standoff - params.carriage_front, 0.0])
    half = 0.5 * params.carriage_length * params.axis
    handle = params.position(q)
    return np.stack(
        [
            params.position(params.lower),
            params.position(params.upper),
            handle + front - half,
            handle + front + half,
            handle,
        ]
    )


def leaf_points(params: DoorParams) -> np.ndarray:
    """The keypoints in the hinge's frame (origin on the hinge axis at the leaf's bottom front
    corner, axes as the world's when closed), shape (5, 3) [m]."""
    s, w, h = params.hinge_sign, params.width, params.height
    return np.array(
        [
            (0.0, 0.0, h),
            (0.0, 0.0, 0.0),
            (s * w, 0.0, h),
            (s * w, 0.0, 0.0),
            (s * params.handle_offset, -params.handle_standoff, params.handle_height),
        ]
    )


def _hinge_rotation(params: DoorParams, angle: float) -> np.ndarray:
    """The leaf's rotation at hinge angle ``angle`` [rad]: about the hinge axis ``-sign * z``,
    which swings the leaf towards the robot (``-y``)."""
    a = -params.hinge_sign * angle
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def world_keypoints(params: DoorParams, angle: float) -> np.ndarray:
    """The keypoints in the world frame at hinge angle ``angle`` [rad], shape (5, 3) [m]."""
    origin = np.array([params.hinge_x, -params.thickness, params.door_z])
    return origin + leaf_points(params) @ _hinge_rotation(params, angle).T


def faces_camera(params: DoorParams, angle: float, camera: Camera) -> bool:
    """Whether the leaf's front face (the handle's side) is turned towards the camera."""
    normal = _hinge_rotation(params, angle) @ np.array([0.0, -1.0, 0.0])
    centre = world_keypoints(params, angle)[[0, 3]].mean(0)
    return bool(np.dot(normal, np.asarray(camera.eye) - centre) > 0.0)


def view_keypoints(
    params: Mechanism,
    angles: Sequence[float] | np.ndarray,
    cameras: Sequence[Camera],
    resolution: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates ``(column, row)`` of the keypoints in each view, (m, 5, 2) float32, and
    whether each is visible, (m, 5) bool: in front of the camera, inside the
    ``resolution``-square image, and on a leaf whose front face is turned towards the camera (a
    slider's, on the board's front face turned towards it).

    Coordinates follow :meth:`Camera.project` (row 0 at the top; pixel ``[r, c]`` covers
    ``[r, r + 1) x [c, c + 1)``); a point behind the camera has NaN coordinates.
    """
    m = len(angles)
    pixels = np.empty((m, len(KEYPOINTS), 2), dtype=np.float32)
    visible = np.zeros((m, len(KEYPOINTS)), dtype=bool)
    for i, (angle, camera) in enumerate(zip(angles, cameras, strict=True)):
        if isinstance(params, SliderParams):
            points = slider_points(params, float(angle))
            facing = bool(camera.eye[1] < 0.0)  # in front of the board
        else:
            points = world_keypoints(params, float(angle))
            facing = faces_camera(params, float(angle), camera)
        uv = camera.project(points, resolution, resolution)
        pixels[i] = uv
        with np.errstate(invalid="ignore"):
            inside = np.all((uv >= 0.0) & (uv < resolution), axis=-1)
        visible[i] = inside & facing
    return pixels, visible
