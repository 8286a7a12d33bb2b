"""doors.data.keypoints: the renderer's keypoint labels, held against Pinocchio's articulation,
against the door's own geometry, and against the rendered pixels."""

from __future__ import annotations

import math

import numpy as np
import pytest

from doors.data.cameras import Camera
from doors.data.keypoints import KEYPOINTS, faces_camera, view_keypoints, world_keypoints
from doors.params import DoorParams

HANDLE = KEYPOINTS.index("handle")


def _doors(n: int, seed: int = 0) -> list[DoorParams]:
    rng = np.random.default_rng(seed)
    return [DoorParams.sample(rng) for _ in range(n)]


def test_the_handle_keypoint_is_pinocchios_grasp_point():
    from doors.kinematics import DoorKinematics

    for params in _doors(6):
        kinematics = DoorKinematics(params)
        for angle in np.linspace(0.0, params.opening_limit, 5):
            expected = kinematics.handle_position(angle)
            assert np.allclose(world_keypoints(params, angle)[HANDLE], expected, atol=1e-9)


def test_the_hinge_stays_put_and_the_free_edge_swings_at_the_leafs_width():
    for params in _doors(6, seed=1):
        closed = world_keypoints(params, 0.0)
        opened = world_keypoints(params, 0.8 * params.opening_limit)
        assert np.allclose(closed[:2], opened[:2])  # hinge_top, hinge_bottom
        for free, hinge in ((2, 0), (3, 1)):
            reach = np.linalg.norm(opened[free] - opened[hinge])
            assert reach == pytest.approx(params.width)
        assert closed[0, 2] - closed[1, 2] == pytest.approx(params.height)
        # Opening swings the free edge towards the robot (-y).
        assert opened[2, 1] < closed[2, 1]


def test_the_leaf_faces_a_camera_in_front_and_not_one_behind():
    params = _doors(1, seed=2)[0]
    middle = world_keypoints(params, 0.0)[[0, 3]].mean(0)
    front = Camera(tuple(middle + [0.0, -0.5, 0.1]), tuple(middle), math.radians(45))
    behind = Camera(tuple(middle + [0.0, 0.5, 0.1]), tuple(middle), math.radians(45))
    assert faces_camera(params, 0.0, front)
    assert not faces_camera(params, 0.0, behind)


def test_a_point_out_of_frame_is_not_visible():
    params = _doors(1, seed=3)[0]
    middle = world_keypoints(params, 0.0)[[0, 3]].mean(0)
    # Close up and aimed at the leaf's middle: its corners fall outside a narrow view.
    camera = Camera(tuple(middle + [0.0, -0.05, 0.0]), tuple(middle), math.radians(20))
    pixels, visible = view_keypoints(params, [0.0], [camera], 32)
    outside = ~np.all((pixels[0] >= 0) & (pixels[0] < 32), axis=-1)
    assert outside.any()
    assert not visible[0][outside].any()


def test_the_store_holds_the_labels_of_its_views(rendered_store, rendered_config):
    from doors.data.generation import door_views
    from doors.data.store import open_store

    root = open_store(rendered_store)
    for split in ("train", "test"):
        for index in range(rendered_config.n_doors(split)):
            params, angles, cameras = door_views(rendered_config, split, index)
            pixels, visible = view_keypoints(params, angles, cameras, rendered_config.resolution)
            assert np.array_equal(root[f"{split}/keypoints"][index], pixels, equal_nan=True)
            assert np.array_equal(root[f"{split}/keypoint_visible"][index], visible)


def _closest_colour(pixel: np.ndarray, colours: dict[str, np.ndarray]) -> str:
    """The name of the colour whose shades (flat shading scales a colour by 0.45..1) come
    closest to ``pixel``."""

    def distance(colour):
        shades = np.linspace(0.45, 1.0, 12)[:, None] * colour
        return np.min(np.linalg.norm(shades - pixel, axis=1))

    return min(colours, key=lambda name: distance(colours[name]))


def test_the_handle_label_falls_on_handle_coloured_pixels():
    from doors.data.cameras import sample_views
    from doors.data.render import BACKGROUND, DoorRenderer

    resolution, hits, total = 64, 0, 0
    rng = np.random.default_rng(4)
    with DoorRenderer(resolution, resolution) as renderer:
        for params in _doors(8, seed=4):
            angles, cameras = sample_views(rng, params, 6)
            images = renderer.render_views(params, angles, cameras)
            pixels, visible = view_keypoints(params, angles, cameras, resolution)
            colours = {
                "handle": np.asarray(params.handle_color),
                "door": np.asarray(params.door_color),
                "frame": np.asarray(params.frame_color),
                "background": np.asarray(BACKGROUND),
            }
            for image, uv, seen in zip(images, pixels, visible, strict=True):
                if not seen[HANDLE]:
                    continue
                column, row = np.floor(uv[HANDLE]).astype(int)
                total += 1
                hits += _closest_colour(image[row, column] / 255.0, colours) == "handle"
    assert total >= 20
    # The bar is a few pixels wide at 64 px; antialiasing may blur an edge pixel or two.
    assert hits / total >= 0.9, (hits, total)
