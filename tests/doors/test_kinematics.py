"""DoorKinematics against yourdfpy (an independent parser), the closed-form circle, and finite
differences."""

import io

import numpy as np
import pytest
import yourdfpy
from hypothesis import given, settings
from hypothesis import strategies as st

from doors import PRESETS, DoorKinematics, DoorParams, KinematicsError


def sample(seed=0, preset="busybox"):
    return DoorParams.sample(np.random.default_rng(seed), preset)


def closed_form_handle(params, q):
    """The grasp point's circle about the hinge, written from the conventions by hand."""
    s = params.hinge_sign
    radial = s * params.handle_offset  # along x when closed
    out = -params.handle_standoff  # along -y when closed
    # Rotation about (0, 0, -s) by q: x' = x cos q + s*y... written out for both sides.
    x = radial * np.cos(q) + s * out * np.sin(q)
    y = -s * radial * np.sin(q) + out * np.cos(q)
    hinge = np.array([params.hinge_x, -params.thickness, params.door_z + params.handle_height])
    return np.stack([hinge[0] + x, hinge[1] + y, np.full_like(q, hinge[2])], axis=-1)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31), preset=st.sampled_from(sorted(PRESETS)))
def test_pinocchio_agrees_with_yourdfpy_and_the_circle(seed, preset):
    params = sample(seed, preset)
    kinematics = DoorKinematics(params)
    robot = yourdfpy.URDF.load(io.StringIO(kinematics.urdf))
    angles = np.linspace(0.0, params.opening_limit, 7)
    positions = kinematics.handle_position(angles)
    for angle, position in zip(angles, positions, strict=True):
        robot.update_cfg({"hinge": angle})
        assert np.allclose(position, robot.get_transform("handle", "base")[:3, 3], atol=1e-9)
    assert np.allclose(positions, closed_form_handle(params, angles), atol=1e-9)
    radius = np.linalg.norm((positions - kinematics.hinge_point)[:, :2], axis=1)
    assert np.allclose(radius, params.handle_grasp_radius, atol=1e-9)


@pytest.mark.parametrize("side", ["left", "right"])
def test_positive_angles_open_towards_the_robot(side):
    params = sample(1).replace(hinge_side=side)
    kinematics = DoorKinematics(params)
    closed, opened = kinematics.handle_position(np.array([0.0, 0.5]))
    assert opened[1] < closed[1]  # -y is towards the robot
    assert np.allclose(kinematics.hinge_axis, [0, 0, -params.hinge_sign])
    assert np.allclose(kinematics.hinge_point, [params.hinge_x, -params.thickness, params.door_z])
    assert kinematics.q_limits == pytest.approx((0.0, params.opening_limit))


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_jacobian_matches_finite_differences(preset):
    kinematics = DoorKinematics(sample(2, preset))
    angles = np.linspace(0.05, kinematics.q_limits[1] - 0.05, 9)
    step = 1e-6
    numeric = (
        kinematics.handle_position(angles + step) - kinematics.handle_position(angles - step)
    ) / (2 * step)
    assert np.allclose(kinematics.handle_jacobian(angles), numeric, atol=1e-8)


def test_vectorised_shapes():
    kinematics = DoorKinematics(sample(3))
    q = np.zeros((2, 4))
    assert kinematics.handle_position(q).shape == (2, 4, 3)
    assert kinematics.handle_jacobian(q).shape == (2, 4, 3)
    assert kinematics.handle_position(0.3).shape == (3,)
    assert kinematics.handle_rotation(q).shape == (2, 4, 3, 3)
    with pytest.raises(KinematicsError):
        kinematics.handle_position(np.array([np.nan]))
