"""ActionSpace bounds, sampling and features; optimal_action; bad input."""

import numpy as np
import pytest

import doors
from doors.errors import UnknownPreset
from planning import ActionError, ActionSpace, optimal_action

PRESETS = sorted(doors.PRESETS)


@pytest.mark.parametrize("preset", PRESETS)
def test_every_sampled_door_has_its_optimal_action_inside_the_bounds(preset):
    rng = np.random.default_rng(0)
    space = ActionSpace(preset)
    optimal = np.array([optimal_action(doors.DoorParams.sample(rng, preset)) for _ in range(200)])
    space.validate(optimal)  # raises if any is out of bounds
    assert np.all(space.low[1:] < optimal[:, 1:]) and np.all(optimal[:, 1:] <= space.high[1:])


def test_bounds_scale_with_the_preset_door_sizes():
    small, large = ActionSpace("busybox"), ActionSpace("room")
    assert large.high[1] > 5 * small.high[1]
    assert small.low[0] == 0 and small.high[0] == pytest.approx(2 * np.pi)


def test_optimal_action_encodes_the_hinge_side_offset_and_limit():
    params = doors.DoorParams.sample(np.random.default_rng(1), "cabinet")
    for side, psi in (("left", np.pi), ("right", 0.0)):
        door = params.replace(hinge_side=side)
        np.testing.assert_allclose(
            optimal_action(door), [psi, door.handle_offset, door.opening_limit]
        )


@pytest.mark.parametrize("preset", PRESETS)
def test_samples_lie_in_bounds_and_concentrate_psi_near_the_side_hinges(preset):
    space = ActionSpace(preset)
    actions = space.sample(np.random.default_rng(2), 4000)
    assert actions.shape == (4000, 3)
    space.validate(actions)
    psi = actions[:, 0]
    near_side = np.minimum(np.abs(np.angle(np.exp(1j * psi))), np.abs(np.angle(-np.exp(1j * psi))))
    assert np.mean(near_side < 0.3) > 0.85  # von Mises part; the uniform part spreads the rest
    assert 0.4 < np.mean(np.cos(psi) < 0) < 0.6  # both sides equally
    goal = actions[:, 2]
    assert goal.min() >= space.goal_min_fraction * space.high[2]
    assert np.array_equal(actions, space.sample(np.random.default_rng(2), 4000))


def test_features_are_normalised_float32():
    space = ActionSpace("busybox")
    actions = space.sample(np.random.default_rng(3), 500).reshape(5, 100, 3)
    features = space.features(actions)
    assert features.dtype == np.float32 and features.shape == (5, 100, space.feature_dim)
    np.testing.assert_allclose(features[..., 0], np.cos(actions[..., 0]), atol=1e-6)
    np.testing.assert_allclose(features[..., 1], np.sin(actions[..., 0]), atol=1e-6)
    assert np.all(np.abs(features) <= 1 + 1e-6)
    corners = space.features(np.stack([space.low, space.high]))
    np.testing.assert_allclose(corners[:, 2:], [[-1, -1], [1, 1]], atol=1e-6)


def test_float32_rounded_actions_are_accepted():
    space = ActionSpace("busybox")
    space.validate(np.array([space.high], dtype=np.float32))


@pytest.mark.parametrize(
    ("actions", "words"),
    [
        (np.zeros((4, 2)), "shape"),
        (np.array([[np.nan, 0.1, 1.0]]), "NaN"),
        (np.array([[1.0, 5.0, 1.0]]), "radius"),
        (np.array([[1.0, 0.1, -0.5]]), "goal"),
        (np.array([[7.0, 0.1, 1.0]]), "psi"),
    ],
)
def test_bad_actions_raise_an_action_error_naming_the_problem(actions, words):
    with pytest.raises(ActionError, match=words):
        ActionSpace("busybox").features(actions)
    assert issubclass(ActionError, ValueError)


def test_unknown_preset_and_bad_distribution_are_rejected():
    with pytest.raises(UnknownPreset, match="garage"):
        ActionSpace("garage")
    with pytest.raises(ActionError, match="kappa"):
        ActionSpace(kappa=0.0)


# Both primitives -------------------------------------------------------------------------------
BOTH = ("arc", "line")


def test_the_arcs_only_space_keeps_its_layout_and_both_add_the_primitive_column():
    arcs, both = ActionSpace("busybox"), ActionSpace("busybox", primitives=BOTH)
    assert (arcs.width, arcs.feature_dim, both.width, both.feature_dim) == (3, 4, 4, 5)
    assert both.high[3] == 1 and both.high[2] >= arcs.high[2]
    assert ActionSpace.for_actions("busybox", np.zeros((2, 3))) == arcs
    assert ActionSpace.for_actions("busybox", np.zeros((2, 4))) == both
    with pytest.raises(ActionError, match="3 columns .* or 4"):
        ActionSpace.for_actions("busybox", np.zeros((2, 5)))


@pytest.mark.parametrize("preset", PRESETS)
def test_mixed_samples_split_evenly_and_keep_each_primitives_bounds(preset):
    space = ActionSpace(preset, primitives=BOTH)
    actions = space.sample(np.random.default_rng(5), 4000)
    space.validate(actions)
    line = actions[:, 3] == 1
    assert set(np.unique(actions[:, 3])) == {0.0, 1.0} and 0.45 < line.mean() < 0.55
    assert np.all(actions[line, 1] == 0)
    reach = doors.get_slider_preset(preset).reach
    assert reach[0] <= actions[line, 2].min() and actions[line, 2].max() <= reach[1]
    assert np.array_equal(actions, space.sample(np.random.default_rng(5), 4000))


def test_line_directions_follow_the_presets_tracks():
    any_way = ActionSpace("busybox", primitives=("line",)).sample(np.random.default_rng(6), 4000)
    assert np.all(any_way[:, 3] == 1)
    assert np.histogram(any_way[:, 0], bins=4, range=(0, 2 * np.pi))[0].min() > 800
    horizontal = ActionSpace("cabinet", primitives=("line",)).sample(np.random.default_rng(6), 4000)
    assert np.mean(np.abs(np.sin(horizontal[:, 0])) < 0.3) > 0.85


@pytest.mark.parametrize(
    ("action", "words"),
    [
        ([1.0, 0.0, 0.05, 2.0], "primitive = 2"),
        ([1.0, 0.0, 0.05, 0.5], "primitive = 0.5"),
        ([1.0, 0.01, 0.05, 1.0], "radius = 0.01 .* lines"),
        ([1.0, 0.1, 0.05, 1.0], "radius"),
        ([1.0, 0.0, 9.0, 1.0], "goal = 9 .* lines"),
        ([1.0, 0.0, 1.0, 0.0], "radius = 0 .* arcs"),
    ],
)
def test_a_bad_mixed_action_names_the_column_and_the_primitive(action, words):
    with pytest.raises(ActionError, match=words):
        ActionSpace("busybox", primitives=BOTH).validate(np.array([action]))


def test_a_space_refuses_a_primitive_it_does_not_hold():
    with pytest.raises(ActionError, match="not one of \\[1\\]"):
        ActionSpace("busybox", primitives=("line",)).validate(np.array([[1.0, 0.1, 1.0, 0.0]]))
    with pytest.raises(ActionError, match="primitives must be"):
        ActionSpace("busybox", primitives=("spiral",))


def test_mixed_features_mark_lines_and_scale_each_goal_to_its_own_bounds():
    space = ActionSpace("busybox", primitives=BOTH)
    reach = doors.get_slider_preset("busybox").reach[1]
    actions = np.array([[0.5, 0.0, reach, 1.0], [0.5, 0.0, 0.0, 1.0], [np.pi, 0.1, 1.0, 0.0]])
    features = space.features(actions)
    assert features.shape == (3, 5) and features.dtype == np.float32
    np.testing.assert_allclose(features[:2, 2:], [[0, 1, 1], [0, -1, 1]], atol=1e-6)
    assert features[2, 4] == 0
    arcs_only = ActionSpace("busybox").features(actions[2:, :3])
    np.testing.assert_allclose(features[2, :2], arcs_only[0, :2])


@pytest.mark.parametrize("preset", PRESETS)
def test_a_sliders_optimal_action_is_the_line_along_its_track_by_its_reach(preset):
    rng = np.random.default_rng(7)
    space = ActionSpace(preset, primitives=BOTH)
    for _ in range(50):
        slider = doors.SliderParams.sample(rng, preset)
        best = optimal_action(slider)
        space.validate(best)
        assert best[3] == 1 and best[2] == pytest.approx(slider.reach)
        direction = np.array([np.cos(best[0]), 0.0, np.sin(best[0])])
        assert abs(direction @ slider.axis) == pytest.approx(1.0)
