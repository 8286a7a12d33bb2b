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
    assert ours.shape == theirs.shape and ours.dtype == np.uint8
    # The door and its board cover the same pixels in both: the same cameras and hinge angles.
    background = np.round(np.asarray(BACKGROUND) * 255)
    theirs_fg = np.abs(theirs.astype(float) - background).sum(-1) > 6
    ours_fg = ours.sum(-1) > 0  # MuJoCo's sky is black
    iou = (theirs_fg & ours_fg).sum((1, 2)) / (theirs_fg | ours_fg).sum((1, 2))
    assert iou.min() > 0.98, iou  # the door 0.4 rad further open gives 0.83-1.0
    assert not np.array_equal(ours, theirs)  # another renderer: other light, other background


def test_a_bad_size_or_view_count_is_a_render_error():
    with pytest.raises(RenderError, match="positive integers"):
        MujocoRenderer(0, 64)
    params, angles, cameras = door_views(GenerateConfig(n=2, n_test=1), "train", 0)
    with pytest.raises(RenderError, match="angles but"):
        MujocoRenderer(8, 8).render_views(params, angles[:2], cameras[:1])
