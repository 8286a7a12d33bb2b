"""The door's articulation, computed by Pinocchio from the generated URDF.

The model is built from :func:`doors.urdf.door_urdf` text, not from a hand-written copy of the
geometry, so what the simulator, the renderer and any external tool see is one and the same door.
All queries are vectorised over arrays of joint angles ``q`` [rad].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from doors.errors import KinematicsError, require
from doors.params import DoorParams
from doors.urdf import door_urdf

pin = require("pinocchio", "sim")

HANDLE_FRAME = "handle"
HINGE_JOINT = "hinge"


class DoorKinematics:
    """Forward kinematics and Jacobian of the ``handle`` frame, in the world (board) frame."""

    def __init__(self, params: DoorParams):
        if not isinstance(params, DoorParams):
            raise TypeError(f"DoorKinematics expects DoorParams, got {type(params).__name__}")
        self.params = params
        self.urdf = door_urdf(params)
        try:
            self.model = pin.buildModelFromXML(self.urdf)
        except (RuntimeError, ValueError) as error:
            raise KinematicsError(f"Pinocchio could not build the door model: {error}") from error
        if self.model.nq != 1 or not self.model.existFrame(HANDLE_FRAME):
            raise KinematicsError("the door model must have one joint and a 'handle' frame")
        self.data = self.model.createData()
        self.handle_frame_id = self.model.getFrameId(HANDLE_FRAME)
        self.hinge_joint_id = self.model.getJointId(HINGE_JOINT)
        pin.forwardKinematics(self.model, self.data, np.zeros(1))
        hinge_placement = self.data.oMi[self.hinge_joint_id]
        jacobian = self._jacobian6(0.0)
        self.hinge_point: np.ndarray = np.array(hinge_placement.translation)
        """A point on the hinge axis, in the world frame [m] (the door's bottom hinge corner)."""
        self.hinge_axis: np.ndarray = np.array(jacobian[3:6])
        """Unit direction of the hinge axis in the world frame; positive rotation opens the door."""

    @property
    def q_limits(self) -> tuple[float, float]:
        """(lower, upper) joint limits of the hinge [rad]."""
        return float(self.model.lowerPositionLimit[0]), float(self.model.upperPositionLimit[0])

    def _jacobian6(self, angle: float) -> np.ndarray:
        q = np.array([angle], dtype=float)
        return pin.computeFrameJacobian(
            self.model, self.data, q, self.handle_frame_id, pin.LOCAL_WORLD_ALIGNED
        ).reshape(6, -1)[:, 0]

    def _as_angles(self, q: ArrayLike) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if not np.all(np.isfinite(q)):
            raise KinematicsError("joint angles must be finite")
        return q

    def handle_position(self, q: ArrayLike) -> np.ndarray:
        """World position of the grasp point at joint angles ``q``; shape ``q.shape + (3,)`` [m]."""
        q = self._as_angles(q)
        out = np.empty(q.shape + (3,))
        for index, angle in np.ndenumerate(q):
            pin.framesForwardKinematics(self.model, self.data, np.array([angle]))
            out[index] = self.data.oMf[self.handle_frame_id].translation
        return out

    def handle_jacobian(self, q: ArrayLike) -> np.ndarray:
        """d handle_position / dq at ``q``; shape ``q.shape + (3,)`` [m/rad]."""
        q = self._as_angles(q)
        out = np.empty(q.shape + (3,))
        for index, angle in np.ndenumerate(q):
            out[index] = self._jacobian6(float(angle))[:3]
        return out

    def handle_rotation(self, q: ArrayLike) -> np.ndarray:
        """World orientation of the handle frame at ``q``; shape ``q.shape + (3, 3)``."""
        q = self._as_angles(q)
        out = np.empty(q.shape + (3, 3))
        for index, angle in np.ndenumerate(q):
            pin.framesForwardKinematics(self.model, self.data, np.array([angle]))
            out[index] = self.data.oMf[self.handle_frame_id].rotation
        return out
