"""The mechanisms' articulation, computed by Pinocchio from the generated URDF.

The model is built from :func:`doors.urdf.door_urdf` (or :func:`~doors.urdf.slider_urdf`) text,
not from a hand-written copy of the geometry, so what the simulator, the renderer and any
external tool see is one and the same mechanism. All queries are vectorised over arrays of joint
coordinates ``q`` (a door's angles [rad], a slider's displacements [m]).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from doors.errors import KinematicsError, require
from doors.mechanism import Mechanism
from doors.params import DoorParams
from doors.slider import SliderParams
from doors.urdf import door_urdf, slider_urdf

pin = require("pinocchio", "sim")

HANDLE_FRAME = "handle"
HINGE_JOINT = "hinge"
SLIDE_JOINT = "slide"


class _HandleKinematics:
    """Forward kinematics and Jacobian of the ``handle`` frame of a one-joint URDF, in the world
    (board) frame."""

    def __init__(self, urdf: str, joint: str):
        self.urdf = urdf
        try:
            self.model = pin.buildModelFromXML(self.urdf)
        except (RuntimeError, ValueError) as error:
            raise KinematicsError(f"Pinocchio could not build the model: {error}") from error
        if self.model.nq != 1 or not self.model.existFrame(HANDLE_FRAME):
            raise KinematicsError("the model must have one joint and a 'handle' frame")
        self.data = self.model.createData()
        self.handle_frame_id = self.model.getFrameId(HANDLE_FRAME)
        self.joint_id = self.model.getJointId(joint)

    @property
    def q_limits(self) -> tuple[float, float]:
        """(lower, upper) joint limits (a door's [rad], a slider's [m])."""
        return float(self.model.lowerPositionLimit[0]), float(self.model.upperPositionLimit[0])

    def _jacobian6(self, q: float) -> np.ndarray:
        return pin.computeFrameJacobian(
            self.model, self.data, np.array([q], dtype=float), self.handle_frame_id,
            pin.LOCAL_WORLD_ALIGNED,
        ).reshape(6, -1)[:, 0]  # fmt: skip

    def _as_coordinates(self, q: ArrayLike) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if not np.all(np.isfinite(q)):
            raise KinematicsError("joint coordinates must be finite")
        return q

    def handle_position(self, q: ArrayLike) -> np.ndarray:
        """World position of the grasp point at joint coordinates ``q``; shape ``q.shape + (3,)``
        [m]."""
        q = self._as_coordinates(q)
        out = np.empty(q.shape + (3,))
        for index, value in np.ndenumerate(q):
            pin.framesForwardKinematics(self.model, self.data, np.array([value]))
            out[index] = self.data.oMf[self.handle_frame_id].translation
        return out

    def handle_jacobian(self, q: ArrayLike) -> np.ndarray:
        """d handle_position / dq at ``q``; shape ``q.shape + (3,)`` (a door's [m/rad], a
        slider's unitless)."""
        q = self._as_coordinates(q)
        out = np.empty(q.shape + (3,))
        for index, value in np.ndenumerate(q):
            out[index] = self._jacobian6(float(value))[:3]
        return out

    def handle_rotation(self, q: ArrayLike) -> np.ndarray:
        """World orientation of the handle frame at ``q``; shape ``q.shape + (3, 3)``."""
        q = self._as_coordinates(q)
        out = np.empty(q.shape + (3, 3))
        for index, value in np.ndenumerate(q):
            pin.framesForwardKinematics(self.model, self.data, np.array([value]))
            out[index] = self.data.oMf[self.handle_frame_id].rotation
        return out


class DoorKinematics(_HandleKinematics):
    """Forward kinematics and Jacobian of a door's ``handle`` frame, in the world (board) frame."""

    def __init__(self, params: DoorParams):
        if not isinstance(params, DoorParams):
            raise TypeError(f"DoorKinematics expects DoorParams, got {type(params).__name__}")
        self.params = params
        super().__init__(door_urdf(params), HINGE_JOINT)
        self.hinge_joint_id = self.joint_id
        pin.forwardKinematics(self.model, self.data, np.zeros(1))
        hinge_placement = self.data.oMi[self.hinge_joint_id]
        self.hinge_point: np.ndarray = np.array(hinge_placement.translation)
        """A point on the hinge axis, in the world frame [m] (the door's bottom hinge corner)."""
        self.hinge_axis: np.ndarray = np.array(self._jacobian6(0.0)[3:6])
        """Unit direction of the hinge axis in the world frame; positive rotation opens the door."""


class SliderKinematics(_HandleKinematics):
    """Forward kinematics and Jacobian of a slider's ``handle`` frame, in the world (board)
    frame; ``q`` is the handle's displacement from rest along the slide [m]."""

    def __init__(self, params: SliderParams):
        if not isinstance(params, SliderParams):
            raise TypeError(f"SliderKinematics expects SliderParams, got {type(params).__name__}")
        self.params = params
        super().__init__(slider_urdf(params), SLIDE_JOINT)
        self.rest_point: np.ndarray = self.handle_position(0.0)
        """The grasp point at rest (q = 0), in the world frame [m]."""
        self.slide_axis: np.ndarray = np.array(self._jacobian6(0.0)[:3])
        """Unit direction in the world frame in which positive q moves the handle."""


def kinematics_for(params: Mechanism) -> DoorKinematics | SliderKinematics:
    """The kinematics of a door or a slider."""
    if isinstance(params, SliderParams):
        return SliderKinematics(params)
    return DoorKinematics(params)
