"""doors.env: the gymnasium environments, their backends, the native vector env, bad input and
what a closed environment leaves behind."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import doors.env
import planning
from doors.data.generation import generate, render_door
from doors.data.render import DoorRenderer
from doors.data.store import GenerateConfig
from doors.env import ENV_IDS, OpenDoorEnv, OpenDoorVectorEnv, nearest_valid
from doors.env.env import _RENDERERS
from doors.errors import DoorError
from planning.errors import UnknownExecutor

SMALL = {"images": 2, "resolution": 16}
"""Views small enough for quick episodes."""


@pytest.mark.parametrize("executor", ["analytic", "pybullet", "mujoco"])
@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_gymnasiums_checker_passes_for_every_id_and_backend(env_id, executor):
    env = gymnasium.make(env_id, executor=executor, **SMALL)
    with warnings.catch_warnings():
        warnings.simplefilter(
            "ignore"
        )  # its advice (a normalised box, a finite bound) is not a failure
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_make_finds_the_ids_through_the_module_prefix():
    env = gymnasium.make("doors.env:ssnp_doors/OpenSlider-v0", **SMALL)
    assert env.unwrapped.space.primitives == ("line",)
    env.close()


def test_an_episode_terminates_when_opened_and_reports_regret_outcome_and_optimum():
    env = OpenDoorEnv(**SMALL)
    observation, info = env.reset(seed=2)
    best = planning.optimal_action(env.episode.params).astype(np.float32)
    observation, reward, terminated, truncated, info = env.step(best)
    assert terminated and not truncated and info["opened"] and info["outcome"] == "completed"
    assert reward == pytest.approx(info["optimum"], rel=1e-5) and abs(info["regret"]) < 1e-5
    assert observation["count"] == 1 and np.array_equal(observation["actions"][0], best)
    assert observation["rewards"][0] == np.float32(reward)
    env.close()


def test_an_episode_is_truncated_at_the_cap():
    env = OpenDoorEnv(cap=2, **SMALL)
    env.reset(seed=1)
    wrong = env.space.low.astype(np.float32)  # no radius that small opens a door
    assert env.step(wrong)[2:4] == (False, False)
    _, _, terminated, truncated, _ = env.step(wrong)
    assert (terminated, truncated) == (False, True)
    with pytest.raises(DoorError, match="the episode is over"):
        env.step(wrong)
    env.close()


def test_a_sampled_episode_is_test_item_0_of_a_store_of_its_seed():
    env = OpenDoorEnv(channels=("rgb", "depth", "segmentation"), **SMALL)
    observation, info = env.reset(seed=5)
    seed = int(info["source"].split("seed ")[1].rstrip(")"))
    config = GenerateConfig(
        n=1, n_test=1, seed=seed, channels=("rgb", "depth", "segmentation"), **SMALL
    )
    with DoorRenderer(16, 16) as renderer:
        params, _, _, views = render_door(config, "test", 0, renderer)
    assert params == env.episode.params
    np.testing.assert_array_equal(observation["images"], views["rgb"])
    np.testing.assert_array_equal(observation["depth"], views["depth"])
    np.testing.assert_array_equal(observation["segmentation"], views["segmentation"])
    assert observation["depth"].dtype == np.float32 and observation["segmentation"].max() <= 3
    env.close()


def _reset_digest(seed: int) -> str:
    code = (
        "import hashlib, numpy as np; from doors.env import OpenDoorEnv\n"
        f"env = OpenDoorEnv(images=2, resolution=16); obs, info = env.reset(seed={seed})\n"
        "print(hashlib.sha256(obs['images'].tobytes()).hexdigest(), info['optimum'])\n"
        "env.close()\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    return result.stdout.strip()


def test_reset_with_a_seed_gives_the_same_door_and_views_in_any_process():
    first = _reset_digest(11)
    assert first == _reset_digest(11) and first != _reset_digest(12)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    path = tmp_path_factory.mktemp("env") / "mixed"
    config = GenerateConfig(
        n=2, n_test=4, images=3, actions=2, candidates=4, resolution=16, block_size=2,
        mechanisms=("door", "slider"), channels=("rgb", "segmentation"),
    )  # fmt: skip
    generate(path, config, workers=1, progress=False)
    return path


def test_a_stores_test_item_by_index_is_its_views_parameters_and_optimum(store):
    import zarr

    env = gymnasium.make("ssnp_doors/OpenMechanism-v0", store=str(store), images=2,
                         channels=("rgb", "segmentation"))  # fmt: skip
    observation, info = env.reset(options={"index": 3})
    test = zarr.open_group(str(store), mode="r")["test"]
    np.testing.assert_array_equal(observation["images"], test["images"][3][:2])
    np.testing.assert_array_equal(observation["segmentation"], test["segmentation"][3][:2])
    assert info["optimum"] == pytest.approx(float(test["optimal_reward"][3]))
    assert isinstance(env.unwrapped.episode.params, doors.SliderParams)  # item 3: a slider
    best = test["optimal_action"][3]
    assert env.step(best)[2]  # opened
    with pytest.raises(DoorError, match="holds no depth"):
        OpenDoorEnv(store=str(store), channels=("rgb", "depth"))
    env.close()


def test_the_box_runs_the_nearest_valid_action():
    space = planning.ActionSpace("busybox", primitives=("arc", "line"))
    line = nearest_valid(space, np.array([1.0, 0.05, 9.0, 0.7], np.float32))
    reach = doors.get_slider_preset("busybox").reach[1]  # the longest line
    assert line.tolist() == pytest.approx([1.0, 0.0, reach, 1.0], rel=1e-6)
    arc = nearest_valid(space, np.array([1.0, 0.0, 1.0, 0.2], np.float32))
    assert arc[3] == 0 and arc[1] == pytest.approx(space.primitive_bounds()[0][1][1])
    space.validate(np.stack([line, arc]))


@pytest.mark.parametrize(
    ("action", "words"),
    [(np.zeros(4), "expected shape \\(3,\\)"), (np.array([np.nan, 0.05, 1.0]), "not finite")],
)
def test_a_bad_action_is_a_clear_error(action, words):
    env = OpenDoorEnv(**SMALL)
    env.reset(seed=0)
    with pytest.raises(DoorError, match=words):
        env.step(action)
    env.close()


@pytest.mark.parametrize(
    ("make", "error", "words"),
    [
        (lambda: gymnasium.make("ssnp_doors/OpenLever-v0"), gymnasium.error.Error, "OpenLever"),
        (lambda: OpenDoorEnv(executor="gazebo"), UnknownExecutor, "gazebo"),
        (lambda: OpenDoorEnv(channels=("rgb", "normals")), DoorError, "normals"),
        (lambda: OpenDoorEnv(mechanisms=("lever",)), doors.UnknownMechanism, "lever"),
    ],
)
def test_unknown_ids_backends_channels_and_kinds_are_one_line_errors(make, error, words):
    with pytest.raises(error, match=words) as caught:
        make()
    assert "\n" not in str(caught.value)


def test_the_native_vector_env_steps_every_door_as_the_single_env_does():
    n = 6
    vector = gymnasium.make_vec(
        "ssnp_doors/OpenMechanism-v0", num_envs=n, vectorization_mode="vector_entry_point",
        **SMALL,
    )  # fmt: skip
    assert isinstance(vector.unwrapped, OpenDoorVectorEnv)
    singles = [OpenDoorEnv(mechanisms=("door", "slider"), **SMALL) for _ in range(n)]
    observations, _ = vector.reset(seed=7)
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(env.reset(seed=7 + i)[0]["images"], observations["images"][i])
    actions = vector.action_space.sample()
    observations, rewards, terminated, truncated, info = vector.step(actions)
    for i, env in enumerate(singles):
        _, reward, done, _, single_info = env.step(actions[i])
        assert rewards[i] == pytest.approx(reward, abs=1e-12) and terminated[i] == done
        assert info["outcome"][i] == single_info["outcome"]
    assert observations["count"].tolist() == [1] * n
    for env in singles:
        env.close()
    vector.close()


def test_the_native_vector_env_autoresets_on_the_next_step():
    vector = OpenDoorVectorEnv(2, **SMALL)
    vector.reset(seed=3)
    best = np.stack([planning.optimal_action(env.episode.params) for env in vector.envs])
    first = [env.episode.params for env in vector.envs]
    _, _, terminated, _, _ = vector.step(best.astype(np.float32))
    assert terminated.all()
    observations, rewards, terminated, truncated, _ = vector.step(best.astype(np.float32))
    assert rewards.tolist() == [0.0, 0.0] and not terminated.any() and not truncated.any()
    assert observations["count"].tolist() == [0, 0]
    assert all(env.episode.params != p for env, p in zip(vector.envs, first, strict=True))
    with pytest.raises(DoorError, match="native vector env runs the analytic model"):
        OpenDoorVectorEnv(2, executor="pybullet")
    vector.close()


@pytest.mark.parametrize(
    "vector", [gymnasium.vector.SyncVectorEnv, gymnasium.vector.AsyncVectorEnv]
)
def test_gymnasiums_vector_envs_run_it(vector):
    envs = vector([lambda: gymnasium.make("doors.env:ssnp_doors/OpenDoor-v0", **SMALL)] * 2)
    observations, _ = envs.reset(seed=1)
    assert observations["images"].shape == (2, 2, 16, 16, 3)
    _, rewards, _, _, _ = envs.step(envs.action_space.sample())
    assert rewards.shape == (2,) and np.all(rewards >= 0)
    envs.close()


def _open_files() -> int:
    return len(os.listdir("/proc/self/fd"))


@pytest.mark.parametrize("executor", ["analytic", "pybullet"])
def test_a_hundred_reset_close_cycles_leave_nothing_running(executor):
    import pybullet

    def cycle():
        env = gymnasium.make("ssnp_doors/OpenSlider-v0", executor=executor, images=1, resolution=8)
        env.reset(seed=0)
        env.step(env.action_space.sample())
        env.close()

    cycle()  # the first one loads the libraries
    files = _open_files()
    for _ in range(100):
        cycle()
    assert _open_files() <= files
    assert not _RENDERERS  # the last environment to close its GL context freed it
    assert pybullet.getConnectionInfo(0)["isConnected"] == 0
