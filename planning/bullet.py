"""A door (or a slider) opened in PyBullet by a compliant gripper that follows a planned path.

The rigid-body reference against which ``bench.physics`` checks the analytic slip/jam model of
``planning.contact``, and the engine of ``planning.executors.BulletExecutor`` (the ``[physics]``
extra). The door is the very URDF of :func:`doors.door_urdf` (a slider's,
:func:`doors.slider_urdf`); the gripper is simulated, not modelled:

- **Hand.** A free point mass with no collision shape, pulled along the planned gripper path by a
  critically damped PD force (plus its own weight), like a stiff position-controlled arm.
- **Grasp.** A ``JOINT_POINT2POINT`` constraint from the hand to the grasp point (the origin of the
  ``handle`` link). Its ``maxForce`` is the grasp's strength: beyond it the constraint gives way
  and the bar slides in the fingers, so a pull over the force limit is what separates hand and
  handle. The gripper lets go (the constraint is removed) once the separation exceeds the grasp
  tolerance, the same tolerance the analytic model uses.
- **Door.** Fixed base, the joint's (hinge's or slide's) default velocity motor replaced by a
  zero-velocity motor whose force bound is the URDF's Coulomb friction; PyBullet applies the
  URDF's viscous damping itself; the links' default air damping is switched off so that the
  URDF is the only source of loss.

After the path ends the gripper still holds (or has let go) and the door is left to settle; the
reward is the distance from the closed door's grasp point to where it comes to rest, the same
``net_motion`` that the analytic model returns.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import doors
from doors.errors import require
from planning.grasp import GRAVITY, GripperConstants, check_start, path_at_steps

p = require("pybullet", "physics")


@dataclass(frozen=True)
class BulletResult:
    """What the door did in PyBullet under one planned gripper path."""

    displacement: float
    """Distance of the grasp point at rest from where it was with the door closed [m]."""
    displacement_at_release: float
    """The same distance at the moment the gripper let go, or at the path's end if it held [m]:
    the difference to ``displacement`` is the door coasting on its own momentum."""
    q_final: float
    """Joint coordinate at rest (a hinge's angle [rad], a slide's displacement [m])."""
    q: np.ndarray
    """(steps,) joint coordinate after each physics step (step k ends at ``(k + 1) * dt``)."""
    release_time: float | None
    """When the gripper let go [s from the start of the path]; None when it held throughout."""
    release_step: int | None
    """Index into ``q`` of the step at whose end it let go; None when it held throughout."""
    steps: int
    """Physics steps simulated."""
    load_seconds: float
    """Wall time spent writing and loading the URDF [s]."""
    seconds: float
    """Total wall time of the simulation, loading included [s]."""


@dataclass(frozen=True)
class _Hand:
    """The simulated hand of one run: its body, its grasp constraint and its PD loop's gains."""

    body: int
    grasp: int
    stiffness: float
    """[N/m]"""
    damping: float
    """[N·s/m]"""
    weight: np.ndarray
    """The force that carries the hand's own weight [N], (3,)."""

    def pull(
        self,
        position: np.ndarray,
        velocity: np.ndarray,
        goal: np.ndarray,
        goal_velocity: np.ndarray | float,
    ) -> np.ndarray:
        """The PD force [N] that pulls the hand from ``position`` towards ``goal``, plus its
        weight."""
        return (
            self.stiffness * (goal - position) + self.damping * (goal_velocity - velocity)
            + self.weight
        )  # fmt: skip


class BulletDoorSim:
    """A PyBullet ``DIRECT`` world that opens one door at a time. Use as a context manager."""

    def __init__(self, constants: GripperConstants | None = None):
        self.constants = constants or GripperConstants()
        self.client = p.connect(p.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix="bench-physics-")
        self._loads = 0

    def close(self) -> None:
        """Disconnect from PyBullet and remove the temporary URDF files."""
        if p.isConnected(self.client):
            p.disconnect(self.client)
        self._tmp.cleanup()

    def __enter__(self) -> BulletDoorSim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # Setup -------------------------------------------------------------------------------------
    def _load_door(self, params: doors.Mechanism) -> tuple[int, int, int]:
        """Reset the world and load the door (or slider); returns (body, its one moving joint,
        handle link) indices."""
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setTimeStep(self.constants.time_step, physicsClientId=c)
        p.setGravity(0.0, 0.0, -GRAVITY, physicsClientId=c)
        # PyBullet caches a URDF by file name for the life of a connection: a new name each time.
        self._loads += 1
        path = doors.write_urdf(params, Path(self._tmp.name) / f"door_{self._loads}.urdf")
        body = p.loadURDF(str(path), useFixedBase=True, physicsClientId=c)
        joints = [
            p.getJointInfo(body, j, physicsClientId=c)
            for j in range(p.getNumJoints(body, physicsClientId=c))
        ]
        hinge = next(j[0] for j in joints if j[2] != p.JOINT_FIXED)  # the hinge, or the slide
        handle = next(j[0] for j in joints if j[12].decode() == "handle")
        for link in range(-1, len(joints)):
            p.changeDynamics(body, link, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        # PyBullet reads the URDF's <dynamics friction> but never applies it; a velocity motor
        # that aims at zero speed with a force bound of `friction` is a Coulomb friction torque.
        # It also replaces the default motor, which would hold the door shut.
        p.setJointMotorControl2(
            body, hinge, p.VELOCITY_CONTROL, targetVelocity=0.0, force=params.friction,
            physicsClientId=c,
        )  # fmt: skip
        return body, hinge, handle

    def _handle_state(self, body: int, handle: int) -> tuple[np.ndarray, list[float]]:
        """World position of the handle frame's origin (the grasp point), and that point in the
        link's centre-of-mass frame, where PyBullet's constraints take their pivots."""
        state = p.getLinkState(
            body, handle, computeForwardKinematics=1, physicsClientId=self.client
        )
        com, orientation, frame = state[0], state[1], state[4]
        inv_pos, inv_orn = p.invertTransform(com, orientation)
        pivot = p.multiplyTransforms(inv_pos, inv_orn, frame, (0, 0, 0, 1))[0]
        return np.array(frame), list(pivot)

    def _hand(self, hand: int) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] and velocity [m/s] of the hand."""
        c = self.client
        position = p.getBasePositionAndOrientation(hand, physicsClientId=c)[0]
        return np.array(position), np.array(p.getBaseVelocity(hand, physicsClientId=c)[0])

    def _attach_hand(
        self,
        params: doors.Mechanism,
        body: int,
        handle: int,
        start: np.ndarray,
        pivot: list[float],
        grasp_tolerance: float,
    ) -> _Hand:
        """Create the hand at ``start`` [m] and grasp the handle at ``pivot`` (the grasp point in
        the handle link's centre-of-mass frame) with a constraint of the grasp's strength."""
        k, c = self.constants, self.client
        mass, stiffness = k.hand_mass(params), k.hand_stiffness(params)
        damping = 2 * k.hand_damping_ratio * mass * (2 * np.pi * k.hand_frequency)
        weight = np.array([0.0, 0.0, mass * GRAVITY])
        hand = p.createMultiBody(baseMass=mass, basePosition=start.tolist(), physicsClientId=c)
        p.changeDynamics(hand, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        grasp = p.createConstraint(
            hand, -1, body, handle, p.JOINT_POINT2POINT, (0, 0, 0), (0, 0, 0), pivot,
            physicsClientId=c,
        )  # fmt: skip
        # PyBullet clamps each of the constraint's three rows at maxForce.
        p.changeConstraint(
            grasp, maxForce=k.grasp_strength(stiffness, grasp_tolerance), physicsClientId=c
        )
        return _Hand(hand, grasp, stiffness, damping, weight)

    def _step_targets(self, times: np.ndarray, path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The path at the end of every physics step until it ends, (steps, 3) positions [m]
        interpolated and (steps, 3) velocities [m/s] differenced."""
        step = self.constants.time_step
        target = path_at_steps(times, path, step)
        velocity = np.gradient(target, step, axis=0) if len(target) > 1 else 0 * target
        return target, velocity

    # Simulation --------------------------------------------------------------------------------
    def run(
        self,
        params: doors.Mechanism,
        times: np.ndarray,
        path: np.ndarray,
        grasp_tolerance: float,
    ) -> BulletResult:
        """Drive the gripper along ``path`` (T, 3) [m] sampled at ``times`` (T,) [s].

        ``grasp_tolerance`` [m] is the hand-handle separation at which the gripper lets go.
        Raises PhysicsSetupError when the path does not start at PyBullet's grasp point.
        """
        k, c = self.constants, self.client
        start = time.perf_counter()
        body, hinge, handle = self._load_door(params)
        load_seconds = time.perf_counter() - start

        grasp0, pivot = self._handle_state(body, handle)
        check_start("PyBullet", grasp0, path, params)
        hand = self._attach_hand(params, body, handle, path[0], pivot, grasp_tolerance)
        # After the path's end the hand holds its last point at rest while the door settles.
        target, target_velocity = self._step_targets(times, path)
        n_path, n_settle = len(target), int(np.ceil(k.settle_time / k.time_step))

        release_step, at_release, angles = None, None, []
        for step in range(n_path + n_settle):
            moving = step < n_path
            position, velocity = self._hand(hand.body)
            goal = target[min(step, n_path - 1)]
            goal_velocity = target_velocity[step] if moving else 0.0
            force = hand.pull(position, velocity, goal, goal_velocity)
            p.applyExternalForce(
                hand.body, -1, force.tolist(), position.tolist(), p.WORLD_FRAME, physicsClientId=c
            )
            p.stepSimulation(physicsClientId=c)
            q, speed = p.getJointState(body, hinge, physicsClientId=c)[:2]
            angles.append(q)
            grasp_point = self._handle_state(body, handle)[0]
            if release_step is None:
                if np.linalg.norm(self._hand(hand.body)[0] - grasp_point) > grasp_tolerance:
                    p.removeConstraint(hand.grasp, physicsClientId=c)
                    release_step, at_release = step, grasp_point
                elif step == n_path - 1:
                    at_release = grasp_point  # held to the end of the path
            if not moving and abs(speed) < k.rest_speed:
                break
        return BulletResult(
            displacement=float(np.linalg.norm(grasp_point - grasp0)),
            displacement_at_release=float(np.linalg.norm(at_release - grasp0)),
            q_final=float(angles[-1]),
            q=np.array(angles),
            release_time=None if release_step is None else (release_step + 1) * k.time_step,
            release_step=release_step,
            steps=len(angles),
            load_seconds=load_seconds,
            seconds=time.perf_counter() - start,
        )
