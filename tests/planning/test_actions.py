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
