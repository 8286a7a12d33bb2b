"""The physics of the reward (closed forms, optimality, continuity, fall-off), rewards == rollout,
bad input, the reward landscape, and the ``python -m planning.rollout`` CLI."""

import importlib

import numpy as np
import pytest

import doors
from doors.errors import UnknownPreset
from planning import (
    OUTCOMES,
    ActionError,
    ActionSpace,
    ContactModel,
    optimal_action,
)
from planning.landscape import reward_ratios
from planning.presets import infer_preset
from planning.rollout import rewards, rollout
from planning.rollout.__main__ import main

PRESETS = sorted(doors.PRESETS)
rollout_module = importlib.import_module("planning.rollout")  # planning.rollout is the function


def _doors(preset, n, seed=0):
    rng = np.random.default_rng(seed)
    return [doors.DoorParams.sample(rng, preset) for _ in range(n)]


@pytest.mark.parametrize("preset", PRESETS)
def test_optimal_action_gives_the_chord_of_the_grasp_circle(preset):
    for params in _doors(preset, 3):
        radius = np.hypot(params.handle_offset, params.handle_standoff)  # standoff included
        for fraction in (0.2, 0.6, 1.0):
            action = optimal_action(params) * [1, 1, fraction]
            run = rollout(params, action)
            assert run.outcome == "completed"
            chord = 2 * radius * np.sin(action[2] / 2)
            assert run.displacement == pytest.approx(chord, rel=1e-10, abs=1e-12)


@pytest.mark.parametrize("preset", PRESETS)
def test_no_sampled_action_beats_the_optimum_at_the_limit(preset):
    rng = np.random.default_rng(1)
    for params in _doors(preset, 5, seed=1):
        kinematics = doors.DoorKinematics(params)
        best = rewards(params, optimal_action(params)[None], kinematics=kinematics)[0]
        sampled = rewards(params, ActionSpace(preset).sample(rng, 500), kinematics=kinematics)
        assert sampled.max() <= best * (1 + 1e-9)
        assert sampled.max() > 0.9 * best  # some do come close


def test_reward_is_continuous_in_the_action():
    params = _doors("busybox", 1, seed=2)[0]
    space = ActionSpace("busybox")
    rng = np.random.default_rng(2)
    actions = space.sample(rng, 300)
    best = rewards(params, optimal_action(params)[None])[0]
    base = rewards(params, actions)
    direction = rng.choice([-1.0, 1.0], size=actions.shape) * [1, space.high[1], 1]
    jumps = []
    for eps in (1e-6, 1e-7):
        moved = np.clip(actions + eps * direction, space.low, space.high)
        jumps.append(np.max(np.abs(rewards(params, moved) - base)) / best)
    assert jumps[0] < 1e-4
    assert jumps[1] < 0.2 * jumps[0]  # shrinks with the perturbation: no jumps hide in there


@pytest.mark.parametrize("preset", PRESETS)
def test_reward_falls_as_the_radius_shrinks_and_as_psi_turns_away(preset):
    tolerance = ContactModel.for_preset(preset).grasp_tolerance
    space = ActionSpace(preset)
    for params in _doors(preset, 3, seed=3):
        kinematics = doors.DoorKinematics(params)
        best = optimal_action(params)
        optimum = rewards(params, best[None], kinematics=kinematics)[0]
        smaller = np.tile(best, (200, 1))
        smaller[:, 1] = np.linspace(params.handle_offset, space.low[1], 200)
        shrinking = rewards(params, smaller, kinematics=kinematics) / optimum
        assert np.all(np.diff(shrinking) <= 1e-12)
        assert np.all(shrinking[params.handle_offset - smaller[:, 1] > 3 * tolerance] < 0.5)
        for sign in (1, -1):
            turned = np.tile(best, (200, 1))
            turned[:, 0] = (best[0] + sign * np.linspace(0, np.pi, 200)) % (2 * np.pi)
            turning = rewards(params, turned, kinematics=kinematics) / optimum
            assert np.all(np.diff(turning) <= 1e-12)
            mismatch = params.handle_offset * np.linspace(0, np.pi, 200)  # centre displacement
            assert np.all(turning[mismatch > 4 * tolerance] < 0.5)


@pytest.mark.parametrize("preset", PRESETS)
def test_a_slightly_larger_radius_drives_the_door_a_little_further(preset):
    tolerance = ContactModel.for_preset(preset).grasp_tolerance
    for params in _doors(preset, 3, seed=4):
        short = optimal_action(params) * [1, 1, 0.7]
        longer = short + [0, 0.2 * tolerance, 0]
        base, more = rewards(params, np.stack([short, longer]))
        assert base < more < 1.05 * base


@pytest.mark.parametrize("preset", PRESETS)
def test_an_axis_on_the_wrong_side_earns_only_what_the_compliance_allows(preset):
    for params in _doors(preset, 3, seed=5):
        best = optimal_action(params)
        wrong = best + [np.pi, 0, 0]
        wrong[0] %= 2 * np.pi
        run = rollout(params, wrong)
        assert run.outcome in ("slipped", "jammed")
        assert 0 < run.displacement < 0.2 * rollout(params, best).displacement


def test_vectorised_rewards_equal_rollout_displacements(monkeypatch):
    monkeypatch.setattr(rollout_module, "CHUNK", 7)  # several chunks, sorted and padded
    params = _doors("cabinet", 1, seed=6)[0]
    actions = ActionSpace("cabinet").sample(np.random.default_rng(6), 40)
    actions[0] = optimal_action(params)
    batch = rewards(params, actions)
    single = np.array([rollout(params, action).displacement for action in actions])
    np.testing.assert_allclose(batch, single, rtol=0, atol=1e-12)
    # With outcomes: the same rewards, bit for bit, and each action's rollout outcome.
    same, codes = rewards(params, actions, outcomes=True)
    assert codes.dtype == np.int8 and np.array_equal(same, batch)
    assert [OUTCOMES[c] for c in codes] == [rollout(params, a).outcome for a in actions]
    assert len(set(codes.tolist())) > 1  # the sample exercises more than one outcome


def test_rollout_records_a_consistent_history():
    params = _doors("busybox", 1, seed=7)[0]
    for action in ActionSpace("busybox").sample(np.random.default_rng(7), 10):
        run = rollout(params, action)
        steps = len(run.times)
        assert run.gripper.shape == run.handle.shape == (steps, 3) and run.q.shape == (steps,)
        np.testing.assert_allclose(run.gripper[0], run.handle[0], atol=1e-15)
        assert np.all(np.diff(run.q) >= 0) and np.all(np.diff(run.times) > 0)
        moved = np.linalg.norm(run.handle[-1] - run.handle[0])
        assert moved == pytest.approx(run.displacement, abs=1e-12)
        if run.outcome == "completed":
            assert run.event_time is None and run.event_point is None
        else:
            assert run.times[0] <= run.event_time <= run.times[-1]


@pytest.mark.parametrize(
    ("actions", "words"),
    [
        (np.array([[np.nan, 0.05, 1.0]]), "NaN"),
        (np.zeros((3, 5)), "shape"),
        (np.array([0.0, 0.05, 1.0]), r"\(N, 3\)"),
        (np.array([[0.0, 0.05, 9.0]]), "goal"),
    ],
)
def test_bad_actions_raise_value_errors_naming_the_problem(actions, words):
    params = _doors("busybox", 1)[0]
    with pytest.raises(ValueError, match=words):
        rewards(params, actions)


def test_rollout_takes_one_action_and_presets_are_checked():
    params = _doors("busybox", 1)[0]
    with pytest.raises(ActionError, match=r"shape \(3,\)"):
        rollout(params, np.zeros((2, 3)))
    with pytest.raises(UnknownPreset, match="garage"):
        rewards(params, np.zeros((1, 3)), preset="garage")


def test_sampled_doors_are_assigned_their_own_preset():
    for preset in PRESETS:
        assert {infer_preset(p) for p in _doors(preset, 20)} == {preset}


@pytest.mark.parametrize("preset", PRESETS)
def test_a_useful_fraction_of_random_actions_earns_over_half_the_optimum(preset):
    good = np.mean(reward_ratios(preset, n_doors=8, n_actions=150, seed=0) > 0.5)
    assert 0.10 <= good <= 0.40


def test_cli_prints_outcomes_and_plots(tmp_path, capsys):
    plot = tmp_path / "rollouts.png"
    assert main(["--preset", "busybox", "--seed", "3", "--random", "2", "--plot", str(plot)]) == 0
    out = capsys.readouterr().out
    assert "optimal" in out and "completed" in out and out.count("random") == 2
    assert plot.stat().st_size > 10_000
    assert main(["--seed", "3", "--action", "psi=3.14159,radius=0.06,goal=1.0"]) == 0
    assert "action" in capsys.readouterr().out


@pytest.mark.parametrize(
    "action", ["psi=1,radius=0.05", "psi=x,radius=0.05,goal=1", "psi=1,radius=3,goal=1", "a=1"]
)
def test_cli_rejects_bad_actions_with_one_line_and_status_2(action, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--action", action])
    assert exit_info.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("python -m planning.rollout: error: ")
    assert "--action" in lines[0] or "radius" in lines[0]


def test_a_zero_goal_leaves_the_door_closed():
    params = _doors("busybox", 1, seed=8)[0]
    run = rollout(params, optimal_action(params) * [1, 1, 0])
    assert run.outcome == "completed" and run.displacement == 0.0 and len(run.times) == 2
    assert rewards(params, np.zeros((0, 3))).shape == (0,)


def test_a_hand_made_door_gets_the_nearest_preset():
    params = _doors("busybox", 1)[0]
    assert infer_preset(params.replace(width=0.2, board_width=0.4)) == "busybox"
    room = _doors("room", 1)[0]
    assert infer_preset(room.replace(width=1.5, board_width=2.0, door_x=0.0)) == "room"


# Sliders and the wrong primitive ---------------------------------------------------------------
BOTH = ("arc", "line")


def _sliders(preset, n, seed=0):
    rng = np.random.default_rng(seed)
    return [doors.SliderParams.sample(rng, preset) for _ in range(n)]


@pytest.mark.parametrize("preset", PRESETS)
def test_a_sliders_optimum_moves_it_its_reach_and_nothing_sampled_beats_it(preset):
    rng = np.random.default_rng(3)
    space = ActionSpace(preset, primitives=BOTH)
    for params in _sliders(preset, 5, seed=3):
        best = rollout(params, optimal_action(params))
        assert best.outcome == "completed"
        assert best.displacement == pytest.approx(params.reach, rel=1e-9)
        sampled = rewards(params, space.sample(rng, 400))
        assert sampled.max() <= best.displacement * (1 + 1e-9)
        assert sampled.max() > 0.8 * best.displacement


@pytest.mark.parametrize("preset", PRESETS)
def test_the_wrong_primitive_mostly_jams_or_slips_and_earns_little(preset):
    rng = np.random.default_rng(4)
    space = ActionSpace(preset, primitives=BOTH)
    door, slider = doors.DoorParams.sample(rng, preset), doors.SliderParams.sample(rng, preset)
    actions = space.sample(rng, 600)
    line = actions[:, 3] == 1
    on_door, door_codes = rewards(door, actions, outcomes=True)
    on_slider, slider_codes = rewards(slider, actions, outcomes=True)
    failed = {OUTCOMES.index(name) for name in ("slipped", "jammed", "limit")}
    assert np.isin(door_codes[line], list(failed)).mean() > 0.95
    assert np.isin(slider_codes[~line], list(failed)).mean() > 0.95
    assert on_door[line].max() < 0.05 * rewards(door, optimal_action(door)[None])[0]
    # An arc leaves the board's plane, but may drag a slider a little before it slips.
    assert on_slider[~line].mean() < 0.05 * slider.reach
    assert on_slider[~line].max() < 0.5 * slider.reach


def test_mixed_rewards_equal_each_primitive_alone_and_the_rollouts():
    slider = _sliders("busybox", 1, seed=5)[0]
    actions = ActionSpace("busybox", primitives=BOTH).sample(np.random.default_rng(5), 40)
    mixed = rewards(slider, actions)
    for code in (0, 1):
        rows = actions[:, 3] == code
        np.testing.assert_array_equal(mixed[rows], rewards(slider, actions[rows]))
    arcs = actions[actions[:, 3] == 0]
    np.testing.assert_array_equal(mixed[actions[:, 3] == 0], rewards(slider, arcs[:, :3]))
    for action, reward in zip(actions[:8], mixed[:8], strict=True):
        assert rollout(slider, action).displacement == pytest.approx(reward, abs=1e-12)


def test_the_door_layout_gives_the_same_arcs_with_or_without_the_primitive_column():
    door = _doors("cabinet", 1, seed=6)[0]
    arcs = ActionSpace("cabinet").sample(np.random.default_rng(6), 50)
    widened = np.concatenate([arcs, np.zeros((50, 1))], axis=1)
    np.testing.assert_array_equal(rewards(door, arcs), rewards(door, widened))


def test_sampled_sliders_are_assigned_their_own_preset():
    for preset in PRESETS:
        assert {infer_preset(s) for s in _sliders(preset, 20, seed=7)} == {preset}


def test_an_action_of_the_wrong_width_is_one_action_error():
    with pytest.raises(ActionError, match="3 columns"):
        rewards(_sliders("busybox", 1)[0], np.zeros((2, 5)))


def test_outcome_shares_count_how_the_wrong_primitive_ends(capsys):
    from planning.landscape import outcome_shares

    lines_on_doors = outcome_shares("busybox", 3, 100, mechanism="door", primitive="line")
    assert lines_on_doors["jammed"] == 1.0 and lines_on_doors["best"] < 1e-4
    own = outcome_shares("busybox", 3, 100, mechanism="slider")
    assert sum(v for k, v in own.items() if k != "best") == pytest.approx(1.0)
    assert 0.5 < own["best"] <= 1.0 + 1e-9
    assert main(["--outcomes", "--mechanism", "slider", "--doors", "2", "--actions", "20"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in out] == ["busybox", "cabinet", "room"]
