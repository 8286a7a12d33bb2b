"""The adaptive deployment loop: strategies, common random numbers, the capped success count."""

from __future__ import annotations

import json

import numpy as np
import pytest
from learning_fakes import StubModel, door_params, reward, sample_actions, write_store

import learning
import planning
from doors import DoorParams
from learning import adapt
from learning.adapt import __main__ as adapt_cli
from learning.adapt import optima
from learning.errors import EvaluationError
from learning.metrics import breakdown, summarise_episodes
from learning.report.adapt import breakdown_markdown
from learning.residual_gp import Kernel
from planning.errors import EngineRunError


def fake_doors(n=6, m=2):
    params = door_params(n)
    images = np.broadcast_to(
        np.arange(n, dtype=np.uint8)[:, None, None, None, None], (n, m, 8, 8, 3)
    )
    return adapt.Doors(images, params, np.array([p["scale"] for p in params]))


def candidates_at(step, n_doors, n_candidates, seed=0):
    """The candidates of one step, replayed from the documented stream [seed, 0, step]."""
    drawn = sample_actions(np.random.default_rng([seed, 0, step]), n_doors * n_candidates)
    return drawn.astype(np.float32).reshape(n_doors, n_candidates, 3)


def test_greedy_with_a_perfect_model_executes_each_steps_best_candidate():
    doors = fake_doors()
    model = StubModel(doors.params, "perfect")
    ep = adapt.run_episodes(
        model,
        doors,
        "greedy",
        reward,
        sample_actions,
        adapt.AdaptConfig(steps=3, cap=3, candidates=20),
    )
    for t in range(3):
        cands = candidates_at(t, 6, 20)
        best = np.array([reward(p, c).max() for p, c in zip(doors.params, cands, strict=True)])
        assert ep.rewards[:, t] == pytest.approx(best, rel=1e-5)
        assert ep.regret[:, t] == pytest.approx(
            (doors.optimal_reward - best) / doors.optimal_reward, rel=1e-4
        )
    assert model.calls == [0, 1, 2]  # context grows by the executed action


def test_greedy_beats_random_and_thompson_uses_samples():
    doors = fake_doors(n=8)
    out = {
        s: adapt.run_episodes(
            StubModel(doors.params, "perfect"),
            doors,
            s,
            reward,
            sample_actions,
            adapt.AdaptConfig(steps=4, cap=4, candidates=30),
        )
        for s in adapt.STRATEGIES
    }
    assert out["greedy"].regret.mean() < out["random"].regret.mean()
    # The stub's samples are the truth plus noise of std 0.01: nearly greedy, not identical.
    assert out["thompson"].regret.mean() < out["random"].regret.mean()
    assert not np.array_equal(out["thompson"].rewards, out["random"].rewards)


class SpreadModel(StubModel):
    """Same mean everywhere, std growing with the candidate's psi: UCB picks the largest psi."""

    def predict(self, images, ctx_actions, ctx_rewards, query_actions, params=None):
        return np.zeros(query_actions.shape[:2]), query_actions[..., 0].astype(np.float64)


def test_ucb_follows_the_upper_bound_and_greedy_the_mean():
    doors = fake_doors(n=3)
    cands = candidates_at(0, 3, 10)
    rng = np.random.default_rng(0)
    pick = adapt.choose(
        "ucb",
        SpreadModel(doors.params),
        doors.images,
        np.zeros((3, 0, 3)),
        np.zeros((3, 0)),
        cands,
        rng,
        beta=2.0,
    )
    assert np.array_equal(pick, cands[..., 0].argmax(axis=1))
    greedy = adapt.choose(
        "greedy",
        SpreadModel(doors.params),
        doors.images,
        np.zeros((3, 0, 3)),
        np.zeros((3, 0)),
        cands,
        rng,
    )
    assert np.array_equal(greedy, np.zeros(3))  # all means tie: the first candidate
    with pytest.raises(EvaluationError, match="unknown strategy"):
        adapt.choose(
            "bogus",
            SpreadModel(doors.params),
            doors.images,
            np.zeros((3, 0, 3)),
            np.zeros((3, 0)),
            cands,
            rng,
        )


def test_interactions_count_past_the_reported_steps_up_to_the_cap():
    doors = fake_doors(n=10)

    # One candidate per step; an attempt succeeds when its psi lies below 0.6 rad.
    def simulate(params, actions):
        return np.where(actions[:, 0] < 0.6, params["scale"], 0.0)

    model = StubModel(doors.params, "constant")
    ep = adapt.run_episodes(
        model,
        doors,
        "greedy",
        simulate,
        sample_actions,
        adapt.AdaptConfig(steps=2, cap=15, candidates=1),
    )
    psi = np.stack([candidates_at(t, 10, 1)[:, 0, 0] for t in range(15)], axis=1)
    hit = psi < 0.6
    expected = np.where(hit.any(axis=1), hit.argmax(axis=1) + 1, 15)
    assert np.array_equal(ep.interactions, expected)
    assert np.array_equal(ep.solved, hit.any(axis=1))
    assert ep.rewards.shape == (10, 2) and (expected > 2).any() and (expected == 15).any()
    # After the reported steps only the doors still trying are asked about.
    assert len(model.calls) == 15 and model.calls[:3] == [0, 1, 2]
    summary = summarise_episodes(ep, cap=15)
    assert summary["interactions_median"] == pytest.approx(np.median(expected))
    assert summary["interactions_q25"] == pytest.approx(np.percentile(expected, 25))
    assert summary["solved_fraction"] == pytest.approx(hit.any(axis=1).mean())
    assert summary["best_regret"] == pytest.approx(
        np.minimum.accumulate(ep.regret, axis=1).mean(axis=0)
    )


def test_summary_of_the_cumulative_reward():
    ep = adapt.Episodes(
        "greedy",
        np.array([[0.1, 0.2], [0.3, 0.0]]),
        np.array([[0.5, 0.0], [0.2, 1.0]]),
        np.array([2, 100]),
        np.array([True, False]),
    )
    s = summarise_episodes(ep, cap=100)
    assert s["cumulative_reward"] == pytest.approx([0.2, 0.3])
    assert s["best_regret"] == pytest.approx([0.35, 0.1])
    assert s["regret"] == pytest.approx([0.35, 0.5])
    assert (s["interactions_median"], s["solved_fraction"]) == (51.0, 0.5)


def test_cli_runs_every_strategy_in_the_simulator(tmp_path, monkeypatch, capsys):
    data = tmp_path / "data.zarr"
    write_store(data, n_doors=3, m=2, n_candidates=6, real_doors=True)
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text("{}")
    monkeypatch.setattr(learning, "load", lambda d: StubModel(None, "constant"), raising=False)
    out = tmp_path / "adapt"
    argv = [
        "--run",
        str(run),
        "--data",
        str(data),
        "--steps",
        "3",
        "--cap",
        "5",
        "--candidates",
        "8",
        "--out",
        str(out),
    ]
    assert adapt_cli.main(argv) == 0
    result = json.loads((out / "adapt.json").read_text())
    assert list(result["strategies"]) == list(adapt.STRATEGIES)
    assert result["n_doors"] == 3 and result["images_per_door"] == 2
    for s in result["strategies"].values():
        assert len(s["regret"]) == 3 and all(1 <= k <= 5 for k in s["interactions"])
        assert np.all(np.diff(s["cumulative_reward"]) >= 0)
    assert (out / "adapt.png").stat().st_size > 5000
    assert result["residual"] == "gp" and result["kernel"]["radius"] > 0
    assert len(result["doors"]["handle_offset"]) == 3
    markdown = (out / "adapt.md").read_text()
    assert "Moses et al. 2020" in markdown and "by handle offset" in markdown
    assert "random search" in capsys.readouterr().out


def test_cli_errors(tmp_path, capsys):
    assert adapt_cli.main(["--run", str(tmp_path), "--data", str(tmp_path)]) == 2
    assert "summary.json" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        adapt_cli.main(["--run", str(tmp_path), "--threshold", "2"])
    assert exc.value.code == 2


def test_breakdown_by_handle_offset_quintile_and_side_and_the_doors_never_solved():
    offsets = np.arange(1, 11) / 100.0  # 10 doors: two per quintile
    result = {
        "threshold": 0.05,
        "doors": {
            "handle_offset": offsets.tolist(),
            "hinge_side": ["left", "right"] * 5,
            "width": (offsets + 0.05).tolist(),
            "opening_limit": [2.3] * 10,
        },
        "strategies": {
            "greedy": {"solved": [True] * 8 + [False, False], "interactions": [1] * 8 + [9, 9]},
            "random": {"solved": [False, True] * 5, "interactions": [9, 3] * 5},
        },
    }
    info = breakdown(result)
    assert info["by_quintile"]["greedy"] == [1.0, 1.0, 1.0, 1.0, 0.0]
    assert info["by_quintile"]["random"] == [0.5] * 5
    assert info["by_side"]["random"] == {"left": 0.0, "right": 1.0}
    assert info["median_by_quintile"]["greedy"] == [1, 1, 1, 1, 9]
    assert info["median_by_quintile"]["random"] == [6] * 5
    assert [d["door"] for d in info["unsolved"]] == [8]  # door 9 was solved at random
    assert info["unsolved"][0]["handle_offset"] == pytest.approx(0.09)
    markdown = breakdown_markdown(result)
    assert "| greedy | 100 % | 100 % | 100 % | 100 % | 0 % | 80 % | 80 % |" in markdown
    assert "| 8 | 90.0 | left |" in markdown and "| random | 6 | 6 | 6 | 6 | 6 |" in markdown
    assert breakdown({"strategies": {}}) is None


def test_adapt_run_deploys_behind_the_residual_gp_or_as_it_is():
    doors = fake_doors(n=4)
    model = StubModel(doors.params, "constant")
    for residual in adapt.RESIDUALS:
        config = adapt.AdaptConfig(residual=residual, steps=2, cap=3)
        result = adapt.adapt_run(model, doors, ["greedy"], reward, sample_actions, config)
        assert result["residual"] == residual and result["doors"] is None
        assert (result["kernel"] is None) == (residual == "none")
    deployed = adapt.deploy(model, "cpp")
    assert not deployed.conditioned and adapt.deploy(model, "gp").conditioned
    with pytest.raises(EvaluationError, match="unknown residual"):
        bogus = adapt.AdaptConfig(residual="bogus")
        adapt.adapt_run(model, doors, ["greedy"], reward, sample_actions, bogus)


def test_next_action_is_the_loops_choice_for_one_door():
    doors = fake_doors(n=3)
    model = StubModel(doors.params, "perfect")
    cands = candidates_at(0, 3, 20)
    chosen = adapt.next_action(model, doors.images[1], np.zeros((0, 3)), [], cands[1])
    assert chosen == pytest.approx(cands[1][reward(doors.params[1], cands[1]).argmax()])
    # With a try at the best candidate observed to fail, the GP moves the choice elsewhere.
    failed = adapt.next_action(model, doors.images[1], chosen[None], [0.0], cands[1])
    assert not np.allclose(failed, chosen)
    with pytest.raises(EvaluationError, match="unknown residual"):
        adapt.next_action(model, doors.images[1], np.zeros((0, 3)), [], cands[1], residual="x")


def test_every_setting_is_a_flag_with_its_default_that_sets_the_config(cli_error):
    parser = adapt_cli.build_parser()
    assert (
        adapt_cli.config_from_args(parser, parser.parse_args(["--run", "r"])) == adapt.AdaptConfig()
    )
    defaults = {
        "--steps": 10,
        "--cap": 100,
        "--threshold": 0.05,
        "--candidates": 100,
        "--beta": 1.0,
        "--residual": "gp",
        "--gp-psi": 0.1,
        "--gp-radius": 0.006,
        "--gp-goal": 0.4,
        "--gp-noise": 0.1,
        "--seed": 0,
    }
    for flag, value in defaults.items():
        assert parser._option_string_actions[flag].help.endswith(f"(default: {value})"), flag
    argv = "--steps 3 --cap 7 --threshold 0.1 --candidates 9 --beta 2 --residual cpp --seed 4"
    argv += " --gp-psi 0.2 --gp-radius 0.01 --gp-goal 0.5 --gp-noise 0.3"
    config = adapt_cli.config_from_args(parser, parser.parse_args(["--run", "r", *argv.split()]))
    kernel = Kernel(psi=0.2, radius=0.01, goal=0.5, noise=0.3)
    assert config == adapt.AdaptConfig(3, 7, 0.1, 9, 2.0, "cpp", kernel, 4)
    for bad, message in (
        (["--steps", "0"], "steps must be a positive integer, got 0"),
        (["--threshold", "1"], "threshold must lie in (0, 1), got 1.0"),
        (["--seed", "-1"], "seed must be a non-negative integer, got -1"),
        (["--gp-radius", "0"], "Kernel.radius must be positive, got 0.0"),
        (["--max-doors", "0"], "--max-doors must be a positive integer, got 0"),
        (["--workers", "0"], "--workers must be a positive integer, got 0"),
    ):
        assert message in cli_error(adapt_cli.main, ["--run", "r", *bad])


def test_a_door_whose_engine_run_fails_is_reported_and_left_out_of_every_statistic():
    doors = fake_doors(n=6)

    def simulate(params, actions):
        if params is doors.params[2]:
            raise EngineRunError("unstable simulation")
        return reward(params, actions)

    model = StubModel(doors.params, "perfect")
    config = adapt.AdaptConfig(steps=3, cap=5, candidates=20)
    ep = adapt.run_episodes(model, doors, "greedy", simulate, sample_actions, config)
    assert ep.failed.tolist() == [False, False, True, False, False, False]
    assert np.isnan(ep.rewards[2]).all() and not ep.solved[2]
    summary = summarise_episodes(ep, cap=5)
    kept = [0, 1, 3, 4, 5]
    assert summary["regret"] == pytest.approx(ep.regret[kept].mean(axis=0))
    assert summary["solved_fraction"] == pytest.approx(ep.solved[kept].mean())
    # A door without an optimum (its engine sweep failed) never tries at all.
    no_optimum = adapt.Doors(doors.images, doors.params, np.r_[np.nan, doors.optimal_reward[1:]])
    model = StubModel(doors.params, "perfect")
    ep = adapt.run_episodes(model, no_optimum, "greedy", reward, sample_actions, config)
    assert ep.failed.tolist() == [True] + [False] * 5 and np.isnan(ep.regret[0]).all()


class CountingExecutor:
    name = "counting"

    def __init__(self, fail_on=None):
        self.calls, self.fail_on = 0, fail_on

    def rewards(self, params, actions):
        self.calls += 1
        if params is self.fail_on:
            raise EngineRunError("NaN")
        return planning.rewards(params, actions) * 0.9


def test_engine_optima_are_a_sweep_cached_per_door_and_a_failed_door_has_none(tmp_path):
    params = [DoorParams.sample(np.random.default_rng(s), preset="busybox") for s in range(3)]
    execute = CountingExecutor(fail_on=params[1])
    found = optima.engine_optima(execute, params, "busybox", tmp_path)
    assert execute.calls == 3 and np.isnan(found[1]) and np.isfinite(found[[0, 2]]).all()
    sweep = optima.sweep_actions(params[0], "busybox")
    assert found[0] == pytest.approx(execute.rewards(params[0], sweep).max())
    assert len(sweep) == optima.EXECUTED + 1
    execute.calls = 0
    again = optima.engine_optima(execute, params, "busybox", tmp_path)  # all from the cache
    assert execute.calls == 0 and np.array_equal(again, found, equal_nan=True)
    cached = json.loads((tmp_path / "counting.json").read_text())
    assert cached[optima.door_digest(params[1])]["error"] == "NaN"


def test_engine_optima_swept_by_worker_processes_are_the_same(tmp_path):
    from doors.engine import LocalEngine
    from planning.executors import make_executor

    params = [DoorParams.sample(np.random.default_rng(s), preset="busybox") for s in range(3)]
    with make_executor("analytic", "busybox") as executor:
        here = optima.engine_optima(executor, params, "busybox", tmp_path / "here")
        with LocalEngine(workers=2) as pool:
            pooled = tmp_path / "pool"
            swept = optima.engine_optima(executor, params[:2], "busybox", pooled, None, pool)
            # the third door only: the first two come from the cache the workers filled
            more = optima.engine_optima(executor, params, "busybox", pooled, None, pool)
    assert np.array_equal(swept, here[:2]) and np.array_equal(more, here)
    cached = json.loads((tmp_path / "pool" / "analytic.json").read_text())
    assert set(cached) == {optima.door_digest(p) for p in params}


def test_a_deployment_on_a_mixed_store_reports_each_kind_and_its_first_primitives(tmp_path):
    from learning_fakes import tiny_config

    from doors.data.generation import generate
    from doors.data.store import GenerateConfig
    from learning.train import train

    config = GenerateConfig(
        n=24, n_test=6, images=2, actions=4, candidates=8, resolution=16, block_size=6,
        mechanisms=("door", "slider"),
    )  # fmt: skip
    generate(tmp_path / "mixed", config, workers=1, progress=False)
    run = train(tiny_config(tmp_path / "mixed", tmp_path / "ssnp", epochs=1), progress=False)
    result = adapt.adapt_run_dir(
        run, tmp_path / "mixed", tmp_path / "adapt", ["ucb"],
        adapt.AdaptConfig(steps=2, cap=3, candidates=10),
    )  # fmt: skip
    assert result["kinds"] == ["door", "slider"] * 3
    for kind, strategies in result["by_kind"].items():
        part = strategies["ucb"]
        assert part["n_doors"] == 3 and 0.0 <= part["first_primitive_match"] <= 1.0
        rows = [i for i, k in enumerate(result["kinds"]) if k == kind]
        solved = np.asarray(result["strategies"]["ucb"]["solved"])[rows]
        assert part["solved_fraction"] == pytest.approx(solved.mean())
    assert "by_kind" in json.loads((tmp_path / "adapt" / "adapt.json").read_text())


def test_the_kind_table_shows_each_kinds_share_and_first_primitives():
    from learning.report.adapt import kind_table

    part = {"n_doors": 3, "solved_fraction": 2 / 3, "interactions_median": 4.0,
            "interactions_q25": 2.0, "interactions_q75": 100.0, "regret": [0.5, 0.1],
            "first_primitive_match": 1 / 3}  # fmt: skip
    table = kind_table({"by_kind": {"door": {"ucb": part}, "slider": {"ucb": part}}})
    assert "| door | ucb | 3 | 67 % | 4 [2, 100] | 0.100 | 33 % |" in table
    assert kind_table({"strategies": {}}) == ""
