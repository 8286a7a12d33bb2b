"""Ruckig arc profiles (held against Ruckig's own at_time), the arcs, and GripperLimits."""

import numpy as np
import pytest
import ruckig

import doors
from planning import PlannerError
from planning.planner import GripperLimits, arcs, plan_profiles, sample_times

LIMITS = GripperLimits.for_preset("busybox")


def _ruckig_positions(goal, arm, times):
    otg, inp, trajectory = ruckig.Ruckig(1), ruckig.InputParameter(1), ruckig.Trajectory(1)
    inp.target_position = [goal]
    inp.max_velocity = [LIMITS.max_speed / arm]
    inp.max_acceleration = [LIMITS.max_acceleration / arm]
    inp.max_jerk = [LIMITS.max_jerk / arm]
    assert otg.calculate(inp, trajectory) == ruckig.Result.Working
    return np.array([trajectory.at_time(t)[0][0] for t in times])


def test_vectorised_profiles_match_ruckig_at_time():
    rng = np.random.default_rng(0)
    goals, arm = rng.uniform(0.01, 2.5, 12), rng.uniform(0.02, 0.2, 12)
    goals[0] = 1e-4  # too short to reach any limit
    profiles = plan_profiles(goals, arm, LIMITS)
    times = rng.uniform(0, profiles.total[:, None], (12, 50))
    phi = profiles.at(times)
    for i in range(12):
        np.testing.assert_allclose(
            phi[i], _ruckig_positions(goals[i], arm[i], times[i]), atol=1e-12
        )
    np.testing.assert_allclose(profiles.at(profiles.total[:, None] + 1.0)[:, 0], goals, atol=1e-12)


def test_profiles_are_rest_to_rest_within_the_angular_limits():
    goals, arm = np.array([0.3, 1.5, 2.5]), np.array([0.05, 0.1, 0.2])
    profiles = plan_profiles(goals, arm, LIMITS)
    dt = 1e-4
    times = np.arange(0, profiles.total.max() + dt, dt)[None].repeat(3, 0)
    phi = profiles.at(times)
    velocity = np.diff(phi, axis=1) / dt
    acceleration = np.diff(velocity, axis=1) / dt
    assert np.all(np.abs(velocity).max(axis=1) <= LIMITS.max_speed / arm * (1 + 1e-6))
    assert np.all(np.abs(acceleration).max(axis=1) <= LIMITS.max_acceleration / arm * 1.01)
    np.testing.assert_allclose(phi[:, 0], 0, atol=1e-15)
    np.testing.assert_allclose(phi[:, -1], goals, atol=1e-12)
    assert np.all(np.abs(velocity[:, -10:]) < 1e-3)  # comes to rest at the goal


def test_sample_times_pad_with_the_final_point():
    total = np.array([0.5, 1.234, 0.0])
    times = sample_times(total, LIMITS)
    assert times.shape == (3, int(np.ceil(1.234 * LIMITS.control_rate)) + 1)
    np.testing.assert_allclose(times[:, -1], total)
    assert np.all(np.diff(times, axis=1) >= 0)
    np.testing.assert_allclose(times[1, :3], [0, 0.01, 0.02])


def test_ruckig_rejections_become_planner_errors():
    with pytest.raises(PlannerError, match="target position"):
        plan_profiles(np.array([np.nan]), np.array([0.1]), LIMITS)
    with pytest.raises(PlannerError, match="max_jerk"):
        GripperLimits(max_jerk=-1.0)


@pytest.mark.parametrize("side", ["left", "right"])
def test_optimal_arc_is_the_true_grasp_circle_with_the_standoff_carried(side):
    params = doors.DoorParams.sample(np.random.default_rng(4), "busybox").replace(hinge_side=side)
    kinematics = doors.DoorKinematics(params)
    grasp = kinematics.handle_position(0.0)
    base = grasp + np.array([0.0, params.handle_standoff, 0.0])
    psi = np.pi if side == "left" else 0.0
    arc = arcs(np.array([[psi, params.handle_offset, 1.0]]), grasp, base)
    phi = np.linspace(0, params.opening_limit, 25)
    np.testing.assert_allclose(
        arc.points(phi[None])[0], kinematics.handle_position(phi), atol=1e-12
    )
    np.testing.assert_allclose(arc.axis[0], kinematics.hinge_axis, atol=1e-12)


def test_axes_follow_the_convention_and_arcs_leave_towards_the_robot():
    psi = np.array([0.0, np.pi / 2, np.pi, 3 * np.pi / 2])
    actions = np.stack([psi, np.full(4, 0.08), np.ones(4)], axis=-1)
    grasp, base = np.array([0.0, -0.03, 0.1]), np.array([0.0, -0.01, 0.1])
    arc = arcs(actions, grasp, base)
    np.testing.assert_allclose(arc.axis, [[0, 0, 1], [-1, 0, 0], [0, 0, -1], [1, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(arc.centre[0], [0.08, -0.01, 0.1])
    assert np.all(arc.tangent[:, 1] < 0)
    np.testing.assert_allclose(arc.arm, np.hypot(0.08, 0.02))


@pytest.mark.parametrize("preset", sorted(doors.PRESETS))
def test_typical_trajectories_have_about_200_steps(preset):
    from planning import ActionSpace
    from planning.rollout import Setup

    rng = np.random.default_rng(5)
    setup = Setup.build(doors.DoorParams.sample(rng, preset), preset)
    _, profiles = setup.plan(ActionSpace(preset).sample(rng, 300))
    steps = profiles.total * setup.limits.control_rate + 1
    assert 150 < np.median(steps) < 300
