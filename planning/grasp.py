"""The simulated gripper's constants, shared by the engines that open doors and sliders with it
(``planning.bullet`` in PyBullet, ``planning.mujoco_grasp`` in MuJoCo). Pure Python."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import doors
from doors.slider import GRAVITY
from planning.errors import PhysicsSetupError

__all__ = ["GRAVITY", "GripperConstants", "check_start", "path_at_steps"]
"""``GRAVITY`` [m/s²] acts along -z. A door's hinge is vertical, so gravity does no work on it; it
is kept so that the joint carries the leaf's weight as it would on a real board. Along a tilted
slider's track it does work, which the slide's friction (more than the weight it carries,
``SliderPreset.friction_ratio``) holds."""


@dataclass(frozen=True)
class GripperConstants:
    """Every constant of the simulated gripper, with its unit and the reason for its value."""

    time_step: float = 1.0 / 240.0
    """Physics step [s]: PyBullet's default (BusyBox's simulator used it too), 2.4 steps per 100 Hz
    control sample. The hand's PD loop (10 Hz) is resolved with ``omega * dt = 0.26``, inside the
    explicit integrator's stability bound; 1 ms and 0.25 ms steps change the cross-check's figures
    by less than 0.005 (docs/physics.md)."""
    hand_mass_ratio: float = 10.0
    """Hand mass / the mass the joint carries (a door's leaf and handle, a slider's carriage and
    knob: ``moving_mass``) [-]. A heavy hand is barely deflected by the door's
    inertia, like a position-controlled arm; the ratio makes it scale-free across presets."""
    hand_frequency: float = 10.0
    """Natural frequency of the hand's PD loop [Hz]. Its stiffness is ``K = m (2 pi f)^2``; at
    BusyBox scale (m ~ 1 kg) ~4 kN/m, so the door's loads (~0.1 N) deflect it by ~25 µm and a
    0.5 m/s² path acceleration lags by ~0.1 mm, both far below the grasp tolerance."""
    hand_damping_ratio: float = 1.0
    """Damping ratio of the PD loop [-]: critically damped, no overshoot along the path."""
    slide_fraction: float = 0.1
    """Grasp strength as a fraction of the hand's pull at the grasp tolerance [-]:
    ``maxForce = slide_fraction * K * grasp_tolerance``. The hand may be dragged off its path by a
    tenth of the tolerance before the bar starts to slide in the fingers (~4 N at BusyBox
    scale, ~40 times the door's loads, so a matching action never slides)."""
    settle_time: float = 1.0
    """Longest time the door is left to come to rest after the path ends [s]."""
    rest_speed: float = 1e-3
    """Joint speed below which the mechanism counts as at rest [rad/s for a door's hinge, m/s for
    a slider's slide]."""

    def hand_mass(self, params: doors.Mechanism) -> float:
        """The hand's mass [kg]: ``hand_mass_ratio`` times what the joint carries."""
        return self.hand_mass_ratio * params.moving_mass

    def hand_stiffness(self, params: doors.Mechanism) -> float:
        """The stiffness [N/m] of the hand's PD loop, ``K = m (2 pi f)^2``."""
        return self.hand_mass(params) * (2 * np.pi * self.hand_frequency) ** 2

    def grasp_strength(self, stiffness: float, grasp_tolerance: float) -> float:
        """The force [N] beyond which the bar slides in the fingers (:attr:`slide_fraction`)."""
        return self.slide_fraction * stiffness * grasp_tolerance


def path_at_steps(times: np.ndarray, path: np.ndarray, time_step: float) -> np.ndarray:
    """The path (T, 3) [m] sampled at ``times`` (T,) [s], interpolated at the end of every
    physics step of ``time_step`` [s] until it ends: (steps, 3)."""
    n = max(1, int(np.ceil(times[-1] / time_step)))
    step_times = np.minimum(np.arange(1, n + 1) * time_step, times[-1])
    return np.stack([np.interp(step_times, times, path[:, i]) for i in range(3)], axis=-1)


def check_start(engine: str, grasp0: np.ndarray, path: np.ndarray, params: doors.Mechanism) -> None:
    """A :class:`~planning.errors.PhysicsSetupError` unless the path starts at the engine's
    grasp point ``grasp0`` (the frames agree across engines to well below 1 µm)."""
    if np.linalg.norm(grasp0 - path[0]) > 1e-6 * max(1.0, params.size):
        raise PhysicsSetupError(
            f"the path starts at {path[0]}, but {engine}'s grasp point is at {grasp0}"
        )
