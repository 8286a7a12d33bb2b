"""Rendering: the images show the door that Pinocchio and the simulator use, seen as documented."""

import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pyrender
import pytest

from doors import DoorKinematics, DoorParams
from doors.data.cameras import Camera, ViewDistribution, preset_scale, sample_views
from doors.data.looks import Distractor, Sensor, Texture, apply_sensor
from doors.data.render import (
    BAKED_AMBIENT,
    CHANNELS,
    SEGMENTATION_CLASSES,
    Appearance,
    DoorRenderer,
    DoorScene,
    random_appearance,
    shared_renderer,
)
from doors.errors import RenderError


@pytest.fixture(scope="module")
def renderer():
    # Module-wide: one GL context for every test here, as in a generator worker.
    with DoorRenderer(256, 256) as r:
        yield r


def door(seed: int, preset: str = "busybox") -> DoorParams:
    return DoorParams.sample(np.random.default_rng(seed), preset)


def shade_of(pixel: np.ndarray, color) -> tuple[float, float]:
    """Fit ``pixel ≈ k · color``: the brightness ``k`` and the largest residual [0–255]."""
    color = np.round(255 * np.asarray(color))  # yourdfpy paints faces in 8-bit colour
    k = float(pixel @ color / (color @ color))
    return k, float(np.abs(pixel - k * color).max())


@pytest.mark.parametrize("size", [(256, 256), (320, 240)])
def test_pixel_of_pinocchio_handle_position_shows_the_handle(size):
    """Project the grasp point (the middle of the handle bar) computed by Pinocchio; the pixel
    there must be handle-coloured (some face brightness times the handle's RGB)."""
    width, height = size
    with DoorRenderer(width, height) as r:
        for seed in range(6):
            params = door(seed)
            kinematics = DoorKinematics(params)
            rng = np.random.default_rng(100 + seed)
            # Angles at which the leaf's front faces every camera of the distribution.
            angles = rng.uniform(0.0, math.radians(40.0), size=4)
            cameras = [ViewDistribution().sample(rng, params, q) for q in angles]
            images = r.render_views(params, angles, cameras)
            for q, camera, image in zip(angles, cameras, images, strict=True):
                column, row = camera.project(kinematics.handle_position(q), width, height)
                assert 0 <= column < width and 0 <= row < height, "handle outside the image"
                pixel = image[int(row), int(column)].astype(float)
                k, residual = shade_of(pixel, params.handle_color)
                assert BAKED_AMBIENT - 0.02 <= k <= 1.02 and residual <= 3.0, (
                    f"door {seed} at q={q:.2f}: pixel {pixel} is not the handle colour "
                    f"{params.handle_color}"
                )
                # And it is not the door leaf's colour at any brightness.
                assert shade_of(pixel, params.door_color)[1] > 6.0


def test_the_handle_is_in_view_in_most_images(renderer):
    """Over the full distribution (angles up to the limit): the grasp point is in the frame in
    almost every image, unhidden in most, and every door shows its handle at least once."""
    in_frame = visible = total = 0
    for seed in range(20):
        params = door(seed)
        kinematics = DoorKinematics(params)
        angles, cameras = sample_views(np.random.default_rng(seed), params, 10)
        shown = False
        for q, camera, image in zip(
            angles, cameras, renderer.render_views(params, angles, cameras), strict=True
        ):
            total += 1
            column, row = camera.project(kinematics.handle_position(q), 256, 256)
            if not (0 <= column < 256 and 0 <= row < 256):
                continue
            in_frame += 1
            k, residual = shade_of(image[int(row), int(column)].astype(float), params.handle_color)
            if BAKED_AMBIENT - 0.02 <= k <= 1.02 and residual <= 3.0:
                visible += 1
                shown = True
        assert shown, f"door {seed} never shows its handle"
    assert in_frame / total > 0.9 and visible / total > 0.75


def test_projection_agrees_with_pyrenders_projection_matrix():
    camera = Camera(eye=(0.1, -0.3, 0.2), target=(0.0, 0.0, 0.05), yfov=0.9)
    points = np.random.default_rng(0).uniform(-0.1, 0.1, size=(20, 3))
    width, height = 80, 60
    P = pyrender.PerspectiveCamera(yfov=0.9).get_projection_matrix(width, height)
    homogeneous = np.c_[points, np.ones(len(points))] @ np.linalg.inv(camera.pose()).T @ P.T
    ndc = homogeneous[:, :2] / homogeneous[:, 3:]
    expected = np.c_[(ndc[:, 0] + 1) / 2 * width, (1 - ndc[:, 1]) / 2 * height]
    np.testing.assert_allclose(camera.project(points, width, height), expected, atol=1e-9)


def test_a_principal_offset_shifts_the_rendered_image_as_it_shifts_the_projection():
    """A camera whose principal point is 10 px right and 5 px up of the centre draws the image
    of the centred camera moved by those pixels: the renderer and ``Camera.project`` agree."""
    params = door(6)
    (angle,), (camera,) = sample_views(np.random.default_rng(4), params, 1)
    shifted = Camera(camera.eye, camera.target, camera.yfov, principal_offset=(0.1, -0.05))
    with DoorRenderer(100, 100) as r:
        scene = r.scene(params)
        centred, moved = r.render(scene, angle, camera), r.render(scene, angle, shifted)
    target = np.asarray(camera.target)
    offset = shifted.project(target, 100, 100) - camera.project(target, 100, 100)
    np.testing.assert_allclose(offset, (10.0, -5.0), atol=1e-9)
    overlap_moved, overlap_centred = moved[:-5, 10:], centred[5:, :-10]
    assert (overlap_moved != overlap_centred).any(-1).mean() < 0.01
    assert (moved != centred).any(-1).mean() > 0.05  # and it did move


def test_camera_pose_is_a_right_handed_look_at():
    camera = Camera(eye=(0.1, -0.3, 0.2), target=(0.0, 0.0, 0.05), yfov=0.9)
    pose = camera.pose()
    rotation = pose[:3, :3]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    forward = np.subtract(camera.target, camera.eye)
    np.testing.assert_allclose(-rotation[:, 2], forward / np.linalg.norm(forward))
    assert rotation[2, 1] > 0  # image up has a positive world z
    assert rotation[2, 0] == pytest.approx(0.0)  # no roll: image right is horizontal


def test_rendering_is_repeatable_and_the_scene_is_reused(renderer):
    params = door(1)
    angles, cameras = sample_views(np.random.default_rng(0), params, 3)
    scene = renderer.scene(params)
    first = [renderer.render(scene, q, c) for q, c in zip(angles, cameras, strict=True)]
    renderer.render_views(door(2), angles, cameras)  # another door in between
    again = [renderer.render(scene, q, c) for q, c in zip(angles, cameras, strict=True)]
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(renderer.render_views(params, angles, cameras), first)


def test_images_depend_on_angle_and_camera(renderer):
    params = door(3)
    camera = ViewDistribution().sample(np.random.default_rng(0), params, 0.0)
    scene = renderer.scene(params)
    closed = renderer.render(scene, 0.0, camera)
    opened = renderer.render(scene, params.opening_limit / 2, camera)
    assert (closed != opened).any(axis=-1).mean() > 0.02
    moved = Camera(tuple(np.add(camera.eye, (0.05, 0.0, 0.0))), camera.target, camera.yfov)
    assert (renderer.render(scene, 0.0, moved) != closed).any(axis=-1).mean() > 0.02


def test_an_appearance_sets_the_background_light_and_tint(renderer):
    params = door(5)
    angles, cameras = sample_views(np.random.default_rng(2), params, 2)
    fixed = renderer.render_views(params, angles, cameras)
    assert np.array_equal(renderer.render_views(params, angles, cameras, Appearance()), fixed)
    red = Appearance(background=(1.0, 0.0, 0.0))
    assert tuple(renderer.render_views(params, angles, cameras, red)[0, 0, 0]) == (255, 0, 0)
    dark = Appearance(light_direction=(0.0, 1.0, 0.0), ambient=0.1, tint=(0.5, 0.5, 0.5))
    door_pixels = (fixed != fixed[:, :1, :1]).any(-1)  # not the background
    darker = renderer.render_views(params, angles, cameras, dark)
    assert darker[door_pixels].mean() < 0.7 * fixed[door_pixels].mean()
    rng = np.random.default_rng(3)
    draws = [random_appearance(rng) for _ in range(20)]
    assert len({d.background for d in draws}) == 20
    assert all(math.isclose(np.linalg.norm(d.light_direction), 1.0) for d in draws)
    assert all(d.light_direction[1] < 0 and 0.7 <= min(d.tint) <= max(d.tint) <= 1.3 for d in draws)
    assert random_appearance(np.random.default_rng(3)) == draws[0]


def test_the_varied_look_draws_textures_distractors_shaders_and_the_sensor(renderer):
    params = door(7)
    angles, cameras = sample_views(np.random.default_rng(5), params, 1)
    fixed = renderer.render_views(params, angles, cameras)[0]
    plain = Appearance(background=(0.0, 0.0, 0.0))
    black = renderer.render_views(params, angles, cameras, plain)[0]
    wall = Texture("checker", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), period=0.05)
    walled = renderer.render_views(params, angles, cameras, replace(plain, backdrop_texture=wall))[
        0
    ]
    background = (black == 0).all(-1)
    assert background.mean() > 0.05 and walled[background].std() > 60  # the wall's checker
    leaf = Texture("stripes", (0.2, 0.2, 0.2), (1.0, 1.0, 1.0), period=0.02)
    striped = renderer.render_views(params, angles, cameras, replace(plain, leaf_texture=leaf))[0]
    assert (striped != black).any(-1).mean() > 0.02 and background[(striped == black).all(-1)].any()
    box = Distractor("box", center=(0.0, -0.05, params.door_z - 0.1), size=0.08, color=(1, 0, 0))
    with_box = renderer.render_views(params, angles, cameras, replace(plain, distractors=(box,)))[0]
    assert (with_box != black).any(-1).mean() > 0.002
    lit = renderer.render_views(params, angles, cameras, Appearance(lit=True))[0]
    assert (lit != fixed).any(-1).mean() > 0.05  # the lit shader, under a flat renderer
    sensor = Sensor(exposure=1.3, gamma=0.8, noise=0.02, seed=1)
    recorded = renderer.render_views(params, angles, cameras, Appearance(sensor=sensor))[0]
    np.testing.assert_array_equal(recorded, apply_sensor(fixed, sensor))


def test_depth_and_segmentation_on_request_show_the_door_pinocchio_places(renderer):
    """At the grasp point's pixel the segmentation says handle and the depth is the grasp
    point's distance along the camera's axis less the bar's radius; the image is unchanged."""
    params = door(3)
    kinematics = DoorKinematics(params)
    angles, cameras = sample_views(np.random.default_rng(1), params, 4)
    scene = renderer.scene(params)
    handle = SEGMENTATION_CLASSES.index("handle")
    for angle, camera in zip(angles, cameras, strict=True):
        image = renderer.render(scene, angle, camera)
        views = renderer.render_channels(scene, angle, camera, CHANNELS)
        np.testing.assert_array_equal(views["rgb"], image)
        np.testing.assert_array_equal(renderer.render(scene, angle, camera), image)  # still
        depth, labels = views["depth"], views["segmentation"]
        assert depth.dtype == np.float32 and labels.dtype == np.uint8
        assert depth.shape == labels.shape == image.shape[:2]
        grasp = kinematics.handle_position(angle)
        column, row = (int(v) for v in camera.project(grasp, 256, 256))
        along = -(np.linalg.inv(camera.pose()) @ np.r_[grasp, 1.0])[2]
        assert labels[row, column] == handle
        assert depth[row, column] == pytest.approx(along - params.handle_radius, abs=1.5e-3)
        assert set(np.unique(labels)) == {0, 1, 2, 3}
        # nothing drawn: background label and zero depth, and only there (but for edges)
        assert ((labels == 0) != (depth == 0)).mean() < 0.01
    only_depth = renderer.render_channels(scene, angles[0], cameras[0], ("depth",))
    assert set(only_depth) == {"depth"}
    with pytest.raises(RenderError, match="unknown channels"):
        renderer.render_channels(scene, angles[0], cameras[0], ("normals",))


def test_the_varied_looks_extras_are_background_in_the_segmentation(renderer):
    params = door(8)
    angles, cameras = sample_views(np.random.default_rng(2), params, 1)
    plain = renderer.scene(params)
    bare = renderer.render_channels(plain, angles[0], cameras[0], ("segmentation",))
    wall = Texture("checker", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), period=0.05)
    board_front = (0.0, -0.1, 0.5 * params.board_height)  # in front of the board's middle
    box = Distractor("box", center=board_front, size=0.1, color=(1.0, 0.0, 0.0))
    scene = renderer.scene(params, Appearance(backdrop_texture=wall, distractors=(box,)))
    views = renderer.render_channels(scene, angles[0], cameras[0], CHANNELS)
    hidden = (bare["segmentation"] != 0) & (views["segmentation"] == 0)
    assert hidden.mean() > 0.01  # the box hides part of the door, and is background
    assert (views["depth"] > 0).mean() > 0.99  # the backdrop fills the view


def test_a_looks_extras_are_drawn_in_the_boards_mesh_after_it():
    """Two meshes posed alike are drawn in the order of pyrender's set of nodes, which changes
    from process to process; where a distractor meets the board the pixels would follow it."""
    params = door(8)
    box = Distractor(
        "box", center=(0.0, -0.05, 0.5 * params.board_height), size=0.1, color=(1, 0, 0)
    )
    wall = Texture("stripes", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), period=0.05)
    scene = DoorScene(params, appearance=Appearance(backdrop_texture=wall, distractors=(box,)))
    visible = [node for node in scene.scene.mesh_nodes if node.mesh.is_visible]
    assert set(visible) == {scene.base_node, scene.door_node}
    board, extras = scene.base_node.mesh.primitives
    assert len(extras.positions) == 6 + 36  # the backdrop's two triangles, the box's twelve


def test_image_shape_dtype_and_lit_shading():
    params = door(4)
    angles, cameras = sample_views(np.random.default_rng(1), params, 2)
    with DoorRenderer(40, 24) as flat, DoorRenderer(40, 24, lit=True) as lit:
        images = flat.render_views(params, angles, cameras)
        assert images.shape == (2, 24, 40, 3) and images.dtype == np.uint8
        lit_images = lit.render_views(params, angles, cameras)
        assert lit_images.shape == images.shape
        assert (lit_images != images).any()


def test_views_follow_the_documented_distribution():
    params = door(5)
    views = ViewDistribution()
    for preset, scale in (("busybox", 1.0), ("room", preset_scale("room"))):
        angles, cameras = sample_views(np.random.default_rng(2), params, 300, preset)
        assert ((angles >= 0) & (angles <= params.opening_limit)).all()
        distances = np.array([math.dist(c.eye, c.target) for c in cameras])
        low, high = np.multiply(views.distance, scale)
        assert (distances >= low - 1e-12).all() and (distances <= high + 1e-12).all()
        assert distances.min() < low + 0.1 * (high - low) and distances.max() > high - 0.1 * (
            high - low
        )
        # The camera stands in front of the door (-y), mostly towards the hinge side.
        offsets = np.array([np.subtract(c.eye, c.target) for c in cameras])
        assert (offsets[:, 1] < 0).all() and (offsets[:, 2] >= 0).all()
        hinge_side = -params.hinge_sign * offsets[:, 0] > 0
        assert 0.6 < hinge_side.mean() < 0.9


def test_preset_scale():
    assert preset_scale("busybox") == 1.0
    assert 1.0 < preset_scale("cabinet") < preset_scale("room")


def test_shared_renderer_is_reused_per_settings():
    a = shared_renderer(16, 16)
    assert shared_renderer(16, 16) is a
    b = shared_renderer(24, 24)
    assert b is not a and b.width == 24
    assert shared_renderer(24, 24) is b


def test_import_doors_does_not_import_the_renderer():
    code = "import sys, doors; assert not {'pyrender', 'doors.data.render'} & set(sys.modules)"
    subprocess.run([sys.executable, "-c", code], check=True)
