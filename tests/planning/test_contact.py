"""The slip/jam model: the closed-form circle against Pinocchio, the vectorised model against a
step-by-step reference built on Pinocchio only, and the model's events on hand-made paths."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

import doors
from planning import ActionSpace, ContactError, optimal_action
from planning.contact import (
    COMPLETED,
    JAMMED,
    LIMIT,
    OUTCOMES,
    SLIPPED,
    ContactModel,
    HandleCircle,
    HandleTrack,
    simulate,
)
from planning.planner import sample_times
from planning.rollout import Setup, rewards


def _door(seed=0, preset="busybox", side=None):
    params = doors.DoorParams.sample(np.random.default_rng(seed), preset)
    return params if side is None else params.replace(hinge_side=side)


@pytest.mark.parametrize(("preset", "side"), [("busybox", "left"), ("room", "right")])
def test_closed_form_circle_matches_pinocchio(preset, side):
    kinematics = doors.DoorKinematics(_door(1, preset, side))
    circle = HandleCircle.from_kinematics(kinematics)
    q = np.linspace(-0.5, 3.0, 40)
    np.testing.assert_allclose(circle.position(q), kinematics.handle_position(q), atol=1e-12)
    np.testing.assert_allclose(circle.jacobian(q), kinematics.handle_jacobian(q), atol=1e-12)
    assert circle.radius == pytest.approx(kinematics.params.handle_grasp_radius, abs=1e-12)
    assert (circle.lower, circle.upper) == kinematics.q_limits


def test_door_follows_to_the_closest_configuration_of_a_dense_pinocchio_search():
    kinematics = doors.DoorKinematics(_door(2))
    setup = Setup.build(kinematics.params, "busybox", kinematics=kinematics)
    grid = np.linspace(0, kinematics.q_limits[1], 40001)
    positions = kinematics.handle_position(grid)
    rng = np.random.default_rng(0)
    points = setup.handle.position(rng.uniform(0.2, 2.0, 6)) + rng.normal(0, 0.004, (6, 3))
    best = grid[np.argmin(np.linalg.norm(positions - points[:, None], axis=-1), axis=1)]
    paths = np.stack([np.broadcast_to(setup.grasp_point, (6, 3)), points], axis=1)
    q = simulate(setup.handle, paths, ContactModel(grasp_tolerance=1.0, friction=1e-6)).q
    np.testing.assert_allclose(q[:, 1], best, atol=1e-4)


def reference(kinematics, gripper, model):
    """The model written step by step from its definition, on Pinocchio's FK and Jacobian."""
    lower, upper = kinematics.q_limits
    position = kinematics.handle_position
    jacobian = kinematics.handle_jacobian

    def closest(x, around):  # stationary point of the distance, bracketed near the door
        slope = lambda s: jacobian(s) @ (position(s) - x)  # noqa: E731
        return brentq(slope, around - 1.0, around + 1.0, xtol=1e-14)

    q, demanded_before, separation_before, cosine_before = lower, lower, 0.0, 1.0
    for k in range(1, len(gripper)):
        x, step = gripper[k], gripper[k] - gripper[k - 1]
        tangent = jacobian(q) / np.linalg.norm(jacobian(q))
        length = np.linalg.norm(step)
        cosine = step @ tangent / length if length > 1e-9 else 1.0
        demanded = max(closest(x, q), demanded_before)
        q_new = min(demanded, upper)
        separation = np.linalg.norm(x - position(q_new))
        events = []
        if separation > model.grasp_tolerance:
            fraction = (model.grasp_tolerance - separation_before) / (
                separation - separation_before
            )
            events.append((fraction, SLIPPED, q + fraction * (q_new - q)))
        if cosine < model.jam_cosine:
            fraction = (cosine_before - model.jam_cosine) / (cosine_before - cosine)
            events.append((fraction, JAMMED, q + fraction * (q_new - q)))
        if demanded > upper + 1e-9:
            fraction = (upper - demanded_before) / (demanded - demanded_before)
            events.append((fraction, LIMIT, upper))
        if events:
            _, outcome, stop = min(events)
            return outcome, stop
        q, demanded_before, separation_before, cosine_before = q_new, demanded, separation, cosine
    return COMPLETED, q


@pytest.mark.parametrize("side", ["left", "right"])
def test_vectorised_model_matches_the_step_by_step_reference(side):
    params = _door(3, side=side)
    setup = Setup.build(params, "busybox")
    kinematics = doors.DoorKinematics(params)
    best = optimal_action(params)
    wrong_side = [(best[0] + np.pi) % (2 * np.pi), setup.space.low[1], 1.5]
    actions = np.concatenate(
        [
            [best, best + [0, 0.004, 0], best - [0, 0, 0.8], wrong_side],
            ActionSpace("busybox").sample(np.random.default_rng(4), 8),
        ]
    )
    arc, profiles = setup.plan(actions)
    gripper = arc.points(profiles.at(sample_times(profiles.total, setup.limits)))
    result = simulate(setup.handle, gripper, setup.contact)
    outcomes = set()
    for i in range(len(actions)):
        outcome, stop = reference(kinematics, gripper[i], setup.contact)
        assert OUTCOMES[result.outcome[i]] == OUTCOMES[outcome]
        assert result.q_final[i] == pytest.approx(stop, abs=1e-9)
        outcomes.add(outcome)
    assert outcomes == {COMPLETED, SLIPPED, JAMMED, LIMIT}  # every branch was compared


def _straight_path(start, direction, steps=100, length=0.05):
    return start + np.linspace(0, length, steps)[:, None] * direction


def test_pushing_into_the_door_jams_at_once():
    setup = Setup.build(_door(5), "busybox")
    path = _straight_path(setup.grasp_point, np.array([0.0, 1.0, 0.0]))
    result = simulate(setup.handle, path[None], setup.contact)
    assert OUTCOMES[result.outcome[0]] == "jammed" and result.q_final[0] == 0.0


def test_lifting_sideways_jams_and_a_rising_helix_slips_exactly_at_the_tolerance():
    setup = Setup.build(_door(5), "busybox")
    up = _straight_path(setup.grasp_point, setup.handle.axis)  # 90 deg off the feasible direction
    assert OUTCOMES[simulate(setup.handle, up[None], setup.contact).outcome[0]] == "jammed"
    # Along the circle while rising 0.5 mm per step, at half the tangential speed: inside the
    # friction cone, and the separation is exactly the rise.
    k = np.arange(101)
    angle = k * 0.001 / setup.handle.radius
    helix = setup.handle.position(angle) + (0.0005 * k)[:, None] * setup.handle.axis
    result = simulate(setup.handle, helix[None], setup.contact)
    assert OUTCOMES[result.outcome[0]] == "slipped"
    event = setup.contact.grasp_tolerance / 0.0005
    assert result.event[0] == pytest.approx(event, abs=1e-9)
    assert result.q_final[0] == pytest.approx(event * 0.001 / setup.handle.radius, abs=1e-9)


def test_following_the_circle_past_the_limit_stops_at_the_limit():
    setup = Setup.build(_door(6), "busybox")
    path = setup.handle.position(np.linspace(0, setup.handle.upper + 0.3, 300))
    result = simulate(setup.handle, path[None], setup.contact)
    assert OUTCOMES[result.outcome[0]] == "limit"
    assert result.q_final[0] == setup.handle.upper
    assert np.all(np.diff(result.q[0]) >= 0) and result.q[0, -1] == setup.handle.upper


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    tolerance=st.floats(0.002, 0.03),
    extra=st.floats(0.0, 0.03),
    preset=st.sampled_from(sorted(doors.PRESETS)),
)
def test_a_larger_grasp_tolerance_never_lowers_the_reward(seed, tolerance, extra, preset):
    rng = np.random.default_rng(seed)
    params = doors.DoorParams.sample(rng, preset)
    kinematics = doors.DoorKinematics(params)
    actions = ActionSpace(preset).sample(rng, 40)
    scale = ContactModel.for_preset(preset).grasp_tolerance / 0.012
    tight, loose = (
        rewards(params, actions, kinematics=kinematics, contact=ContactModel(scale * t))
        for t in (tolerance, tolerance + extra)
    )
    assert np.all(loose >= tight - 1e-12)


def test_contact_model_rejects_bad_parameters():
    with pytest.raises(ContactError, match="grasp_tolerance"):
        ContactModel(grasp_tolerance=0.0)
    with pytest.raises(ContactError, match="friction"):
        ContactModel(friction=float("nan"))
    assert ContactModel(friction=1.0).jam_cosine == pytest.approx(np.cos(np.pi / 4))


# The slider's track ----------------------------------------------------------------------------
def _slider(seed=0, preset="busybox"):
    return doors.SliderParams.sample(np.random.default_rng(seed), preset)


@pytest.mark.parametrize("preset", sorted(doors.SLIDER_PRESETS))
def test_closed_form_track_matches_pinocchio(preset):
    kinematics = doors.SliderKinematics(_slider(1, preset))
    track = HandleTrack.from_kinematics(kinematics)
    q = np.linspace(kinematics.q_limits[0] - 0.1, kinematics.q_limits[1] + 0.1, 30)
    np.testing.assert_allclose(track.position(q), kinematics.handle_position(q), atol=1e-12)
    np.testing.assert_allclose(track.jacobian(q), kinematics.handle_jacobian(q), atol=1e-12)
    np.testing.assert_allclose(track.frame @ track.frame.T, np.eye(3), atol=1e-12)
    assert (track.lower, track.upper) == kinematics.q_limits


def _track(seed=2):
    return HandleTrack.from_kinematics(doors.SliderKinematics(_slider(seed)))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_slider_follows_a_push_or_a_pull_along_its_track_and_stops_at_its_end(sign):
    track, model = _track(), ContactModel()
    inside = track.position(sign * np.linspace(0, 0.8 * track.upper, 50))
    result = simulate(track, inside[None], model)
    assert OUTCOMES[result.outcome[0]] == "completed"
    assert result.q_final[0] == pytest.approx(sign * 0.8 * track.upper, abs=1e-12)
    past = track.position(sign * np.linspace(0, track.upper + 0.01, 51))
    result = simulate(track, past[None], model)
    assert OUTCOMES[result.outcome[0]] == "limit"
    assert result.q_final[0] == (track.upper if sign > 0 else track.lower)
    step = (track.upper + 0.01) / 50
    assert result.event[0] == pytest.approx(track.upper / step, abs=1e-9)  # inside its step


def test_a_slider_jams_outside_the_friction_cone_and_slips_past_the_tolerance():
    track, model = _track(), ContactModel(grasp_tolerance=0.012, friction=0.5)
    k = np.arange(60)[:, None]
    steep = track.rest + 0.001 * k * (0.3 * track.axis + track.across)  # 73 deg off the track
    assert OUTCOMES[simulate(track, steep[None], model).outcome[0]] == "jammed"
    # 1 mm along the track and 0.4 mm across per step: inside the cone (22 deg), drifting off.
    drift = track.rest + 0.001 * k * track.axis + 0.0004 * k * track.across
    result = simulate(track, drift[None], model)
    assert OUTCOMES[result.outcome[0]] == "slipped"
    assert result.event[0] == pytest.approx(0.012 / 0.0004, abs=1e-9)
    assert result.q_final[0] == pytest.approx(0.001 * 0.012 / 0.0004, abs=1e-12)


def test_pulling_a_slider_straight_off_its_board_jams_at_once():
    track = _track()
    off = track.rest + np.linspace(0, 0.05, 40)[:, None] * track.normal
    result = simulate(track, off[None], ContactModel())
    assert OUTCOMES[result.outcome[0]] == "jammed" and result.q_final[0] == 0.0
