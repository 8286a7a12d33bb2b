"""learning.agents: learning.adapt's robot as an agent of the gymnasium environment makes the
tries learning.adapt makes, to the bit; random search; play."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from learning_fakes import tiny_config

import planning
from doors.data.generation import generate
from doors.data.store import GenerateConfig, open_test_split
from doors.env import OpenDoorEnv
from learning import adapt
from learning.agents import ModelAgent, RandomAgent, play, step_candidates
from learning.predictor import load
from learning.train import train
from planning.executors import make_executor


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("agents")
    store = root / "doors"  # real doors: the environment and learning.adapt run planning.rewards
    config = GenerateConfig(n=24, n_test=4, images=4, actions=6, candidates=8, resolution=16)
    generate(store, replace(config, block_size=8), workers=1, progress=False)
    return store, train(tiny_config(store, root / "ssnp", model="ssnp", epochs=1), progress=False)


@pytest.mark.parametrize("strategy", ["ucb", "thompson"])
def test_the_ssnp_agent_makes_learning_adapts_tries_to_the_bit(run, strategy):
    store, run_dir = run
    model = load(run_dir)
    doors = adapt.load_test_doors(open_test_split(store), images_per_door=4)
    space = planning.ActionSpace("busybox")
    # every step reported (steps = cap), so the whole of each episode is compared
    config = adapt.AdaptConfig(steps=6, cap=6, candidates=20, seed=3)
    episodes = adapt.run_episodes(
        adapt.deploy(model, config.residual, config.kernel), doors, strategy,
        make_executor("analytic", "busybox").rewards, space.sample, config, batch_doors=1,
    )  # fmt: skip
    env = OpenDoorEnv(store=str(store), images=4, cap=config.cap)
    for i in range(len(doors.params)):
        agent = ModelAgent(
            model, space, strategy, candidates=config.candidates, seed=config.seed, slot=i,
            slots=len(doors.params),
        )  # fmt: skip
        episode = play(env, agent, options={"index": i})
        tries = int(episodes.interactions[i]) if episodes.solved[i] else config.cap
        assert episode["tries"] == tries and episode["opened"] == bool(episodes.solved[i])
        np.testing.assert_array_equal(episode["rewards"], episodes.rewards[i, :tries])
        np.testing.assert_array_equal(episode["regret"], episodes.regret[i, :tries])
    env.close()


def test_step_candidates_are_learning_adapts_rows_of_the_door():
    space = planning.ActionSpace("busybox")
    every = space.sample(np.random.default_rng([5, 0, 2]), 3 * 7).astype(np.float32)
    np.testing.assert_array_equal(step_candidates(space, 5, 2, 7, slot=1, slots=3), every[7:14])


def test_random_search_plays_an_episode_to_its_cap():
    env = OpenDoorEnv(cap=3, images=2, resolution=16)
    episode = play(env, RandomAgent(env.space, seed=1), seed=4)
    assert episode["tries"] == 3 or episode["opened"]
    assert episode["actions"].shape == (episode["tries"], 3)
    again = play(env, RandomAgent(env.space, seed=1), seed=4)
    np.testing.assert_array_equal(episode["rewards"], again["rewards"])
    env.close()


def test_the_example_of_docs_env_md_runs_as_written(run, tmp_path):
    import re
    import subprocess
    import sys
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "env.md").read_text()
    example = text.split("## An example")[1]
    (code,) = re.findall(r"```python\n(.*?)```", example, flags=re.S)
    script = tmp_path / "example.py"
    script.write_text(code)
    _, run_dir = run
    result = subprocess.run(
        [sys.executable, str(script), str(run_dir), "--doors", "2", "--cap", "4",
         "--resolution", "16"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    lines = result.stdout.strip().splitlines()
    assert [line.split(":")[0] for line in lines] == ["random", "GP-UCB", "SSNP"]
    for line in lines:
        tries = eval(line.split(":", 1)[1])  # a printed list of ints
        assert len(tries) == 2 and all(1 <= t <= 4 for t in tries)
