"""The looks of the images (doors.data.looks): the varied look's draws, textures, the sensor."""

import math

import numpy as np
import pytest

from doors import DoorParams
from doors.data.cameras import sample_views
from doors.data.looks import (
    CAMERA_JITTER,
    TEXTURES,
    Appearance,
    Sensor,
    Texture,
    apply_sensor,
    gaussian_blur,
    jitter_camera,
    scene_look,
    texture_coordinates,
    texture_image,
    varied_appearance,
)


def door_and_cameras(seed: int, m: int = 6):
    params = DoorParams.sample(np.random.default_rng(seed), "busybox")
    _, cameras = sample_views(np.random.default_rng(seed), params, m)
    return params, cameras


def test_varied_looks_share_the_door_scene_and_draw_each_image_background_and_sensor():
    params, cameras = door_and_cameras(0)
    looks = varied_appearance(np.random.default_rng(1), params, cameras)
    assert len(looks) == len(cameras)
    assert len({scene_look(look) for look in looks}) == 1  # one scene per door
    assert len({look.background for look in looks}) == len(looks)
    assert len({look.sensor for look in looks}) == len(looks)
    assert varied_appearance(np.random.default_rng(1), params, cameras) == looks


def test_varied_looks_cover_the_documented_ranges():
    looks = []
    for seed in range(60):
        params, cameras = door_and_cameras(seed, 2)
        looks += varied_appearance(np.random.default_rng(seed), params, cameras)
    brightness = [sum(look.background) / 3 for look in looks]
    assert min(brightness) < 0.1 and max(brightness) > 0.8  # black to white
    assert {look.board_texture.pattern for look in looks if look.board_texture} == set(TEXTURES)
    assert any(look.lit for look in looks) and not all(look.lit for look in looks)
    assert any(look.light_color != (1.0, 1.0, 1.0) for look in looks)
    assert {len(look.lights) for look in looks} == {0, 1, 2}
    assert any(look.distractors for look in looks)
    for look in looks:
        assert 0.1 <= look.ambient <= 0.7 and math.isclose(np.linalg.norm(look.light_direction), 1)
        sensor = look.sensor
        assert 0 <= sensor.blur <= 1.2 and 0.6 <= sensor.exposure <= 1.5
        assert 0.7 <= sensor.gamma <= 1.5 and 0 <= sensor.noise <= 0.06


def test_distractors_stay_clear_of_the_leaf():
    for seed in range(30):
        params, cameras = door_and_cameras(seed, 1)
        (look,) = varied_appearance(np.random.default_rng(seed), params, cameras)
        left = params.door_x - 0.5 * params.width
        for shape in look.distractors:
            x, y, z = shape.center
            inside_x = left - shape.size < x < left + params.width + shape.size
            inside_z = params.door_z - shape.size < z < params.door_z + params.height + shape.size
            assert not (inside_x and inside_z), f"door {seed}: {shape} over the leaf"
            assert y < 0  # in front of the board, on the robot's side


def test_jittered_cameras_stay_within_the_jitter():
    _, cameras = door_and_cameras(3, 50)
    rng = np.random.default_rng(0)
    fov, shift = CAMERA_JITTER
    for camera in cameras:
        jittered = jitter_camera(rng, camera)
        assert (jittered.eye, jittered.target) == (camera.eye, camera.target)
        assert abs(jittered.yfov / camera.yfov - 1) <= fov
        assert max(map(abs, jittered.principal_offset)) <= shift
    again = [jitter_camera(np.random.default_rng(0), camera) for camera in cameras[:1]]
    assert again[0] == jitter_camera(np.random.default_rng(0), cameras[0])  # repeatable


def test_principal_offset_shifts_the_projection():
    _, (camera,) = door_and_cameras(4, 1)
    shifted = type(camera)(camera.eye, camera.target, camera.yfov, principal_offset=(0.1, -0.05))
    points = np.random.default_rng(0).uniform(-0.1, 0.1, (5, 3)) + np.asarray(camera.target)
    np.testing.assert_allclose(
        shifted.project(points, 80, 60) - camera.project(points, 80, 60),
        np.tile([0.1 * 60, -0.05 * 60], (5, 1)),
        atol=1e-9,
    )


@pytest.mark.parametrize("pattern", TEXTURES)
def test_textures_tile_and_span_their_colours(pattern):
    texture = Texture(pattern, low=(0.0, 0.2, 0.4), high=(1.0, 0.8, 0.6), period=0.1, seed=3)
    image = texture_image(texture, 32)
    assert image.shape == (32, 32, 3) and image.dtype == np.uint8
    red = image[..., 0].astype(float)
    assert red.min() < 60 and red.max() > 195  # the pattern reaches near both colours
    assert red.std() > 40
    # one period: across the wrap the texels change no more than between inner neighbours
    inner = max(np.abs(np.diff(red, axis=1)).max(), np.abs(np.diff(red, axis=0)).max())
    assert np.abs(red[:, 0] - red[:, -1]).max() <= inner and np.abs(red[0] - red[-1]).max() <= inner


def test_unknown_texture_is_an_error():
    with pytest.raises(ValueError, match="pattern"):
        texture_image(Texture("marble", (0, 0, 0), (1, 1, 1), 0.1))


def test_texture_coordinates_follow_the_face_plane_in_periods():
    positions = np.array([[0.2, 0.0, 0.1], [0.0, 0.3, 0.0]])
    normals = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])  # a y-facing and an x-facing face
    uv = texture_coordinates(positions, normals, Texture("checker", (0,) * 3, (1,) * 3, 0.1))
    np.testing.assert_allclose(uv, [[2.0, 1.0], [3.0, 0.0]], atol=1e-6)


def test_the_neutral_sensor_leaves_the_image_and_each_effect_does_its_part():
    image = np.random.default_rng(0).integers(20, 200, (16, 16, 3)).astype(np.uint8)
    np.testing.assert_array_equal(apply_sensor(image, Sensor()), image)
    brighter = apply_sensor(image, Sensor(exposure=1.2))
    np.testing.assert_allclose(brighter, np.clip(np.round(image * 1.2), 0, 255), atol=1)
    darker = apply_sensor(image, Sensor(gamma=1.5))
    assert (darker <= image).all() and darker.mean() < 0.8 * image.mean()
    noisy = apply_sensor(image, Sensor(noise=0.04, seed=5)).astype(float) - image
    assert abs(noisy.std() - 0.04 * 255) < 1.0 and abs(noisy.mean()) < 0.5
    other = apply_sensor(image, Sensor(noise=0.04, seed=6)).astype(float) - image
    assert not np.array_equal(noisy, other)
    blurred = apply_sensor(image, Sensor(blur=1.0))
    assert blurred.std() < 0.7 * image.std() and abs(blurred.mean() - image.mean()) < 2


def test_gaussian_blur_is_a_normalised_symmetric_kernel():
    impulse = np.zeros((21, 21, 1), np.float32)
    impulse[10, 10] = 1.0
    spread = gaussian_blur(impulse, 1.5)[..., 0]
    assert spread.sum() == pytest.approx(1.0, abs=1e-5)
    np.testing.assert_allclose(spread, spread.T, atol=1e-7)
    np.testing.assert_allclose(spread, spread[::-1, ::-1], atol=1e-7)
    rows = np.arange(21) - 10
    variance = float((spread.sum(1) * rows**2).sum())
    assert variance == pytest.approx(1.5**2, rel=0.1)


def test_the_default_appearance_is_the_fixed_look():
    look = Appearance()
    assert look.sensor is None and not look.lit and not look.distractors
    assert look.board_texture is look.leaf_texture is look.backdrop_texture is None
    assert scene_look(look) == look
