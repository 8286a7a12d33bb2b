"""learning.evaluate on a fake store with stub models (the metrics themselves: test_metrics.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from learning_fakes import StubModel, write_store

import learning
from doors.data.store import open_test_split
from doors.errors import DatasetError
from learning import evaluate as ev
from learning.driver import open_run
from learning.errors import EvaluationError
from learning.held_out import iter_batches, read_doors


@pytest.fixture()
def store(tmp_path):
    path = tmp_path / "data.zarr"
    params = write_store(path, n_doors=7, m=3, n=5, n_candidates=12)
    return path, params


def test_perfect_predictor_scores_zero_regret_and_rmse(store):
    path, params = store
    metrics = ev.evaluate(
        StubModel(params, "perfect"), open_test_split(path), ev.EvaluateConfig(batch_size=3)
    )
    assert metrics["x"] == [0, 1, 2, 3, 4, 5]  # capped at the 5 stored actions
    assert np.allclose(metrics["regret"], 0.0)
    assert np.allclose(metrics["rmse"], 0.0, atol=1e-6)
    assert metrics["n_test_doors"] == 7 and metrics["n_candidates"] == 12
    assert (metrics["model"], metrics["labeled"], metrics["seed"]) == ("stub", 0.5, 3)
    # Regret against the true optimum is what the best candidate misses of the optimum.
    split = open_test_split(path)
    best = np.asarray(split["candidate_rewards"]).max(1)
    opt = np.asarray(split["optimal_reward"])
    assert metrics["regret_optimum"][0] == pytest.approx(np.mean((opt - best) / opt), rel=1e-5)


def test_constant_predictor_scores_the_mean_regret_of_a_random_candidate(store):
    path, params = store
    split = open_test_split(path)
    metrics = ev.evaluate(StubModel(params, "constant"), split)
    cand = np.asarray(split["candidate_rewards"], np.float64)
    best = cand.max(1, keepdims=True)
    expected = ((best - cand) / best).mean()
    assert np.allclose(metrics["regret"], expected)
    assert metrics["random_regret"] == pytest.approx(expected)
    per_door = ((best - cand) / best).mean(1)
    assert metrics["regret_ci"][0] == pytest.approx(1.96 * per_door.std(ddof=1) / np.sqrt(7))
    # Each door's own numbers, for comparisons paired by door: the curves are their means.
    doors = np.array(metrics["regret_doors"])
    assert doors.shape == (7, len(metrics["x"]))
    assert np.allclose(doors[:, 0], per_door, atol=1e-6)
    assert np.allclose(np.mean(metrics["rmse_doors"], 0), metrics["rmse"], atol=1e-6)
    # RMSE at x = 2: stored actions 2.. and all candidates, against the constant 0.1.
    truth = np.concatenate([np.asarray(split["rewards"])[:, 2:], cand], axis=1)
    door_rmse = np.sqrt(((truth - 0.1) ** 2).mean(1))
    assert metrics["rmse"][2] == pytest.approx(door_rmse.mean(), rel=1e-5)
    assert metrics["rmse"][0] != pytest.approx(metrics["rmse"][2])


def test_adapting_predictor_improves_after_one_action(store):
    path, params = store
    model = StubModel(params, "context")
    metrics = ev.evaluate(
        model, open_test_split(path), ev.EvaluateConfig(max_context=3, batch_size=4)
    )
    assert metrics["regret"][0] > 0.05 and np.allclose(metrics["regret"][1:], 0.0)
    assert model.calls == [0, 1, 2, 3] * 2  # one predict call per x, per batch of doors


def test_images_per_door_comes_from_the_run_config(store):
    path, params = store
    split = open_test_split(path)
    assert ev.evaluate(StubModel(params, images_per_door=2), split)["images_per_door"] == 2
    assert ev.evaluate(StubModel(params), split)["images_per_door"] == 3
    with pytest.raises(ev.EvaluationError, match="images per door"):
        ev.evaluate(StubModel(params), split, ev.EvaluateConfig(images_per_door=4))


def test_open_test_split_names_the_problem(tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        open_test_split(tmp_path / "nothing")
    path = tmp_path / "partial.zarr"
    write_store(path)
    import zarr

    del zarr.open_group(str(path), mode="a")["test/candidates"]
    with pytest.raises(DatasetError, match="candidates"):
        open_test_split(path)


def test_cli_writes_metrics_and_plot(store, tmp_path, monkeypatch, capsys):
    path, params = store
    run = tmp_path / "run"
    run.mkdir()
    assert ev.main(["--run", str(run), "--data", str(path)]) == 2
    assert "summary.json" in capsys.readouterr().err
    (run / "summary.json").write_text("{}")
    monkeypatch.setattr(learning, "load", lambda d: StubModel(params, "context"), raising=False)
    assert ev.main(["--run", str(run), "--data", str(path), "--max-doors", "4"]) == 0
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["n_test_doors"] == 4 and len(metrics["regret_ci"]) == 6
    assert metrics["data"] == str(path.resolve()) and metrics["eval_seconds"] >= 0
    assert (run / "curves.png").stat().st_size > 1000


def test_cli_rejects_bad_flags(capsys):
    with pytest.raises(SystemExit) as exc:
        ev.main(["--run", "x", "--batch-size", "0"])
    assert exc.value.code == 2
    assert "--batch-size" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("field", "value"),
    [("images_per_door", 0), ("max_context", -1), ("max_doors", 0), ("batch_size", 0)],
)
def test_evaluate_config_refuses_a_bad_value_naming_the_field(field, value):
    reason = "must be at least 0" if field == "max_context" else "must be a positive integer"
    with pytest.raises(learning.ConfigError, match=f"^{field} {reason}, got {value}$"):
        ev.EvaluateConfig(**{field: value})


def test_every_evaluate_config_field_is_a_flag_that_sets_it():
    parser = ev.build_parser()
    args = parser.parse_args(
        [
            "--run",
            "r",
            "--images-per-door",
            "2",
            "--max-context",
            "3",
            "--max-doors",
            "4",
            "--batch-size",
            "5",
            "--renderer",
            "mujoco",
        ]
    )
    config = ev.config_from_args(parser, args)
    assert config == ev.EvaluateConfig(
        images_per_door=2, max_context=3, max_doors=4, batch_size=5, renderer="mujoco"
    )
    assert ev.config_from_args(parser, parser.parse_args(["--run", "r"])) == ev.DEFAULTS


def test_the_mujoco_renderer_shows_the_model_mujocos_renders_of_the_views(store, monkeypatch):
    """The stub reads a door's identity off its first pixel: shown other images (here, the
    stored ones in reverse door order, standing in for MuJoCo's), the perfect stub errs."""
    import doors.data.mujoco_render as mujoco_render
    from doors.data.store import GenerateConfig

    path, params = store
    split = open_test_split(path)
    asked = []

    def renders(config, which, n_doors, m, progress=False):
        asked.append((config, which, n_doors, m))
        return np.asarray(split["images"])[:n_doors, :m][::-1]

    monkeypatch.setattr(mujoco_render, "render_stored_views", renders)
    config = ev.EvaluateConfig(renderer="mujoco", max_doors=6)
    seen = ev.evaluate(StubModel(params, "perfect"), split, config, rendered_by=GenerateConfig())
    assert asked == [(GenerateConfig(), "test", 6, 3)]
    assert seen["renderer"] == "mujoco" and seen["regret"][0] > 0.05
    own = ev.evaluate(StubModel(params, "perfect"), split, ev.EvaluateConfig(max_doors=6))
    assert own["renderer"] == "pyrender" and np.allclose(own["regret"], 0.0)
    with pytest.raises(EvaluationError, match="generator configuration"):
        ev.evaluate(StubModel(params, "perfect"), split, config)
    with pytest.raises(learning.ConfigError, match="renderer must be one of"):
        ev.EvaluateConfig(renderer="blender")


def test_open_run_checks_the_run_and_the_images_the_store_holds(store, tmp_path, monkeypatch):
    path, params = store
    run = tmp_path / "run"
    run.mkdir()
    with pytest.raises(EvaluationError, match="not a complete run"):
        open_run(run, path)
    (run / "summary.json").write_text("{}")
    monkeypatch.setattr(learning, "load", lambda d: StubModel(params), raising=False)
    opened = open_run(run, path)
    assert opened.images_per_door == 3 and opened.data == str(path)  # the store's, as given
    assert open_run(run, path, 2).images_per_door == 2
    with pytest.raises(EvaluationError, match=r"must lie in \[1, 3\], got 4"):
        open_run(run, path, 4)


def test_read_doors_reads_the_same_arrays_as_the_batches(store):
    path, _ = store
    split = open_test_split(path)
    whole = read_doors(split, slice(0, 6), 2)
    parts = list(iter_batches(split, 6, 2, 4))
    assert [len(p.actions) for p in parts] == [4, 2] and whole.door_params is None
    for name in ("images", "actions", "rewards", "candidates", "candidate_rewards"):
        assert np.array_equal(
            np.concatenate([getattr(p, name) for p in parts]), getattr(whole, name)
        )


# A store of doors and sliders --------------------------------------------------------------------
@pytest.fixture(scope="module")
def mixed_run(tmp_path_factory):
    from learning_fakes import tiny_config

    from doors.data.generation import generate
    from doors.data.store import GenerateConfig
    from learning.train import train

    root = tmp_path_factory.mktemp("mixed")
    config = GenerateConfig(
        n=24, n_test=6, images=2, actions=4, candidates=8, resolution=16, block_size=6,
        mechanisms=("door", "slider"),
    )  # fmt: skip
    generate(root / "mixed", config, workers=1, progress=False)
    run = train(tiny_config(root / "mixed", root / "ssnp", model="ssnp", epochs=1), progress=False)
    return root / "mixed", run


def test_a_run_on_a_mixed_store_reads_both_primitives_and_is_judged_per_kind(mixed_run):
    store, run = mixed_run
    model = learning.load(run)
    assert model.featurize.space.primitives == ("arc", "line") and model.featurize.dim == 5
    metrics = ev.evaluate_run(run, store)
    assert metrics["kinds"] == ["door", "slider"] * 3
    for kind, part in metrics["by_kind"].items():
        assert part["n_test_doors"] == 3 and len(part["regret"]) == len(metrics["x"])
        rows = [i for i, k in enumerate(metrics["kinds"]) if k == kind]
        per_door = np.asarray(metrics["regret_doors"])[rows]
        np.testing.assert_allclose(part["regret"], per_door.mean(axis=0), atol=1e-6)


def test_a_run_is_refused_on_a_store_of_another_action_layout(mixed_run, tmp_path):
    _, run = mixed_run
    doors_only = tmp_path / "doors"
    write_store(doors_only, real_doors=True)
    with pytest.raises(
        EvaluationError, match="4 columns \\(arc, line\\), but .* holds actions of 3"
    ):
        open_run(run, doors_only)


def test_a_store_of_doors_alone_keeps_its_metrics_as_they_were(store):
    # no kinds, no per-kind summaries: a doors-only record's files are unchanged
    path, params = store
    metrics = ev.evaluate(StubModel(params, "perfect"), open_test_split(path))
    assert "kinds" not in metrics and "by_kind" not in metrics


def test_the_oracle_reads_each_items_kind_and_its_own_parameters(mixed_run):
    from learning_fakes import tiny_config

    from learning.train import train

    store, run = mixed_run
    oracle = train(
        tiny_config(store, run.parent / "oracle", model="oracle", epochs=2), progress=False
    )
    model = learning.load(oracle)
    assert "kind" in model.param_names and "travel" in model.param_names
    metrics = ev.evaluate_run(oracle, store)
    assert np.all(np.isfinite(metrics["regret"])) and set(metrics["by_kind"]) == {"door", "slider"}
