"""A door (or a slider) opened in MuJoCo by a compliant grasp that follows a planned path.

The door is the project's own MJCF (:func:`doors.mechanism_mjcf`: the URDF as MuJoCo compiles it,
the hinge's or the slide's damping and friction as ``damping`` and ``frictionloss``). MuJoCo's
equality constraints (``weld``, ``connect``) have no force limit, so the grasp is the force law such
a constraint with a limit would apply, written out:

- **Hand.** Position-controlled: it is at the planned gripper point at every step.
- **Grasp.** A spring-damper from the hand to the grasp point (the origin of the ``handle``
  body), of the stiffness PyBullet's hand has (``GripperConstants``: a hand of
  ``hand_mass_ratio`` times the door's mass on a ``hand_frequency`` PD loop,
  ``planning.grasp``), critically damped
  on the door's mass at the handle, its force capped at the same grasp strength
  (``slide_fraction * stiffness * grasp_tolerance``): beyond it the bar slides in the fingers.
  The gripper lets go once hand and grasp point are more than the grasp tolerance apart.
- After the path the hand holds its last point (or has let go) and the door settles; the reward
  is the distance from the closed door's grasp point to where it comes to rest.

The time step (0.25 ms) keeps the stiff grasp inside the integrator's stability bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import doors
from doors.errors import require
from planning.grasp import GRAVITY, GripperConstants, check_start, path_at_steps

mujoco = require("mujoco", "physics")

TIME_STEP = 0.25e-3
"""MuJoCo's step [s]: the grasp spring on a BusyBox handle has ω·dt below 0.1, well inside the
semi-implicit integrator's bound."""
FRICTION_SOLREF = (4 * TIME_STEP, 1.0)
"""A slide's frictionloss constraint: time constant [s] (four steps, above MuJoCo's floor of two)
and damping ratio."""
FRICTION_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
"""A slide's frictionloss impedance: 0.99-0.999 of the force that stops it, against the
default 0.9-0.95."""


@dataclass(frozen=True)
class MujocoResult:
    """What the door did in MuJoCo under one planned gripper path."""

    displacement: float
    """Distance of the grasp point at rest from where it was with the door closed [m]."""
    q_final: float
    """Joint coordinate at rest (a hinge's angle [rad], a slide's displacement [m])."""
    release_time: float | None
    """When the gripper let go [s from the start of the path]; None when it held throughout."""
    steps: int
    """Physics steps simulated."""


class MujocoDoorSim:
    """Opens one door at a time, each in a model compiled afresh from its MJCF."""

    def __init__(self, constants: GripperConstants | None = None):
        self.constants = constants or GripperConstants()

    def run(
        self,
        params: doors.Mechanism,
        times: np.ndarray,
        path: np.ndarray,
        grasp_tolerance: float,
    ) -> MujocoResult:
        """Drive the grasp along ``path`` (T, 3) [m] sampled at ``times`` (T,) [s];
        ``grasp_tolerance`` [m] is the separation at which the gripper lets go. Raises
        PhysicsSetupError when the path does not start at MuJoCo's grasp point."""
        k = self.constants
        model = mujoco.MjModel.from_xml_string(doors.mechanism_mjcf(params))
        model.opt.timestep = TIME_STEP
        model.opt.gravity[:] = (0.0, 0.0, -GRAVITY)
        if model.jnt_type[0] == mujoco.mjtJoint.mjJNT_SLIDE:
            # A slide's friction holds its carriage's weight on a tilted track. MuJoCo's default
            # frictionloss is soft (solref 20 ms, impedance 0.9-0.95) and lets it creep at mm/s;
            # stiffen it. A hinge is vertical, carries no such load, and keeps the defaults.
            model.dof_solref[0] = FRICTION_SOLREF
            model.dof_solimp[0] = FRICTION_SOLIMP
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        handle = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "handle")
        hinge = model.jnt_qposadr[0]  # the one joint: the hinge, or the slide
        grasp0 = data.xpos[handle].copy()
        check_start("MuJoCo", grasp0, path, params)
        door_mass = params.moving_mass
        stiffness = k.hand_stiffness(params)
        damping = 2 * k.hand_damping_ratio * np.sqrt(stiffness * door_mass)
        strength = k.grasp_strength(stiffness, grasp_tolerance)
        target = path_at_steps(times, path, TIME_STEP)
        n_path, n_settle = len(target), int(np.ceil(k.settle_time / TIME_STEP))
        held, release_time, previous = True, None, grasp0.copy()
        for step in range(n_path + n_settle):  # noqa: B007 (step is read after the loop)
            hand = target[min(step, n_path - 1)]
            grasp = data.xpos[handle].copy()
            data.qfrc_applied[:] = 0.0
            if held:
                if np.linalg.norm(hand - grasp) > grasp_tolerance:
                    held, release_time = False, step * TIME_STEP
                else:
                    hand_velocity = (target[min(step + 1, n_path - 1)] - hand) / TIME_STEP
                    velocity = (grasp - previous) / TIME_STEP
                    force = stiffness * (hand - grasp) + damping * (hand_velocity - velocity)
                    norm = np.linalg.norm(force)
                    if norm > strength:  # the bar slides in the fingers
                        force *= strength / norm
                    mujoco.mj_applyFT(
                        model, data, force, np.zeros(3), grasp, handle, data.qfrc_applied
                    )
            previous = grasp
            mujoco.mj_step(model, data)
            if step >= n_path and abs(data.qvel[0]) < k.rest_speed:
                break
        mujoco.mj_forward(model, data)
        return MujocoResult(
            displacement=float(np.linalg.norm(data.xpos[handle] - grasp0)),
            q_final=float(data.qpos[hinge]),
            release_time=release_time,
            steps=step + 1,
        )
