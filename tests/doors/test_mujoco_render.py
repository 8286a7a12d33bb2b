"""doors.data.mujoco_render: MuJoCo's renders of the store's views, geometry for geometry."""

from __future__ import annotations

import numpy as np
import pytest

from doors.data.generation import door_views
from doors.data.mujoco_render import MujocoRenderer
from doors.data.render import BACKGROUND, DoorRenderer
from doors.data.store import GenerateConfig
from doors.errors import RenderError


def test_mujoco_draws_the_door_where_pyrender_does():
    config = GenerateConfig(n=4, n_test=1, resolution=64, seed=3)
    params, angles, cameras = door_views(config, "train", 0)
    ours = MujocoRenderer(64, 64).render_views(params, angles, cameras)
    with DoorRenderer(64, 64) as renderer:
        theirs = renderer.render_views(params, angles, cameras)
        further_open = renderer.render_views(params, angles + 0.4, cameras)
    assert ours.shape == theirs.shape and ours.dtype == np.uint8
    # The door and its board cover the same pixels in both: the same cameras and hinge angles.
    background = np.round(np.asarray(BACKGROUND) * 255)

    def overlap(pyrender_images: np.ndarray) -> np.ndarray:
        """Per view, the IoU of pyrender's foreground with MuJoCo's (whose sky is black)."""
        theirs_fg = np.abs(pyrender_images.astype(float) - background).sum(-1) > 6
        ours_fg = ours.sum(-1) > 0
        return (theirs_fg & ours_fg).sum((1, 2)) / (theirs_fg | ours_fg).sum((1, 2))

    assert overlap(theirs).min() > 0.98, overlap(theirs)
    assert overlap(further_open).min() < 0.98  # the check tells a 0.4 rad error apart
    assert not np.array_equal(ours, theirs)  # another renderer: other light, other background


def test_a_bad_size_or_view_count_is_a_render_error():
    with pytest.raises(RenderError, match="positive integers"):
        MujocoRenderer(0, 64)
    params, angles, cameras = door_views(GenerateConfig(n=2, n_test=1), "train", 0)
    with pytest.raises(RenderError, match="angles but"):
        MujocoRenderer(8, 8).render_views(params, angles[:2], cameras[:1])
    varied = GenerateConfig(n=2, n_test=1, appearance="varied")
    params, angles, cameras = door_views(varied, "train", 0)  # cameras with jittered intrinsics
    with pytest.raises(RenderError, match="centred principal points only"):
        MujocoRenderer(8, 8).render_views(params, angles, cameras)
