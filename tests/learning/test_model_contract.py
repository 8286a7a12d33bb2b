"""The model contract: a model is one module and one registry entry. A toy model
(tests/learning/toy_model.py), registered for the test only, trains, evaluates, is deployed
and appears in a report, with no line of the package changed for it."""

from __future__ import annotations

import json

import pytest
from learning_fakes import TINY
from toy_model import TOY, ActionRegressor

from learning import train as train_module
from learning.adapt import AdaptConfig, adapt_run_dir
from learning.config import TrainConfig
from learning.evaluate import evaluate_run
from learning.models import register_model, registered_model, unregister_model
from learning.registry import REGISTRY, models, register
from learning.report import load_results, write_report


def test_a_registered_toy_model_goes_through_the_whole_pipeline(rendered_store, tmp_path):
    runs = tmp_path / "runs"
    with registered_model(TOY, ActionRegressor):
        assert "toy" in models()
        parser = train_module.build_parser()
        args = parser.parse_args(["--model", "toy", "--data", str(rendered_store)])
        assert args.model == "toy"
        cfg = TrainConfig(
            model="toy",
            data=str(rendered_store),
            out=str(runs / "toy_k0.5_s0_m2"),
            labeled=0.5,
            batch_size=2,
            model_config=TINY,
        )
        run = train_module.train(cfg, progress=False)
        lines = [json.loads(x) for x in (run / "metrics.jsonl").read_text().splitlines()]
        assert [line["phase"] for line in lines] == ["train"] * TOY.epochs
        metrics = evaluate_run(run, rendered_store)
        assert metrics["model"] == "toy" and len(metrics["regret"]) == len(metrics["x"])
        (run / "metrics.json").write_text(json.dumps(metrics))
        adapted = adapt_run_dir(
            run,
            rendered_store,
            run / "adapt",
            strategies=("greedy",),
            config=AdaptConfig(steps=2, cap=3, candidates=4),
        )
        assert adapted["model"] == "toy" and (run / "adapt" / "adapt.md").is_file()
        assert adapted["executor"] == "analytic" and adapted["failed_doors"] == []
        # The same deployment with PyBullet executing the tries and finding each optimum.
        engine = adapt_run_dir(
            run,
            rendered_store,
            run / "adapt_pybullet",
            strategies=("greedy",),
            config=AdaptConfig(steps=2, cap=3, candidates=4, executor="pybullet"),
            max_doors=1,
            optimum_cache=tmp_path / "optima",
        )
        assert (
            engine["executor"] == "pybullet" and "sweep in pybullet" in engine["optimum"]["source"]
        )
        assert (tmp_path / "optima" / "pybullet.json").is_file()
        # And shown MuJoCo's renders of the same views instead of the store's images.
        rendered = adapt_run_dir(
            run,
            rendered_store,
            run / "adapt_mujoco",
            strategies=("greedy",),
            config=AdaptConfig(steps=2, cap=3, candidates=4, renderer="mujoco"),
            max_doors=1,
        )
        assert rendered["renderer"] == "mujoco"
        assert "images rendered by mujoco" in (run / "adapt_mujoco" / "adapt.md").read_text()
        write_report(load_results(runs), tmp_path / "report")
        report = (tmp_path / "report" / "report.md").read_text()
        assert TOY.label in report
    assert "toy" not in models()
    with pytest.raises(ValueError, match="must be one of .*, got .toy."):
        TrainConfig(model="toy")


def test_a_name_is_registered_once_and_the_packages_own_models_stay():
    with pytest.raises(ValueError, match="registered already"):
        register(REGISTRY[0])
    with pytest.raises(ValueError, match="package's own"):
        unregister_model("ssnp")
    wrong = TOY.__class__(**{**TOY.__dict__, "name": "other"})
    with pytest.raises(ValueError, match="called 'toy'"):
        register_model(wrong, ActionRegressor)
    assert "other" not in models()


def test_a_toy_that_reads_images_and_pretrains_goes_through_the_grid(rendered_store, tmp_path):
    """The image and two-phase paths of the contract with a model the package never heard of:
    trained, evaluated and reported by learning.experiments, and by the functions."""
    from toy_model import TOY_IMAGES, ColourRegressor

    from learning import experiments
    from learning.predictor import load

    out = tmp_path / "grid"
    argv = ["--data", str(rendered_store), "--out", str(out), "--models", "toy-images"]
    argv += ["--fractions", "0.5", "--seeds", "0", "--images-per-door", "2", "--adapt-models"]
    with registered_model(TOY_IMAGES, ColourRegressor):
        assert experiments.main([*argv, "--train-args", "--hidden 8 --finetune-epochs 3"]) == 0
        run = out / "runs" / "toy-images_k0.5_s0_m2"
        lines = [json.loads(x) for x in (run / "metrics.jsonl").read_text().splitlines()]
        assert [line["phase"] for line in lines] == ["pretrain"] * 2 + ["finetune"] * 3
        assert "colour_mse" in lines[0] and "reward_nll" in lines[-1]
        # the label-free phase went to the grid's cache, for every fraction of this seed
        assert any((out / "runs" / "phases").iterdir())
        model = load(run)
        assert model.model.uses_images and model.model_name == "toy-images"
        metrics = json.loads((run / "metrics.json").read_text())
        assert metrics["images_per_door"] == 2 and len(metrics["regret"]) == len(metrics["x"])
        assert TOY_IMAGES.label in (out / "report.md").read_text()
    assert "toy-images" not in models()
