"""learning.train and learning.load on a tiny synthetic store: CLI, run directory, resume,
reproducibility, the NS freeze, unlabeled rewards, overfitting, predict/sample."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import torch
import zarr
from _tiny_store import write_store
from learning_fakes import tiny_config

import learning
import learning.train
from doors.config_flags import field_docs
from doors.data.dataset import labeled_mask
from learning.config import ModelConfig, TrainConfig
from learning.data import epoch_doors
from learning.registry import info
from learning.train import build_parser, config_from_args, main, prepare, train
from learning.training import loop
from learning.training.budget import cap_labeled_epochs, steps_per_epoch


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return write_store(tmp_path_factory.mktemp("store") / "doors", n_train=24, block_size=8)


config = tiny_config


def states_equal(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def checkpoint(run, name="last.pt") -> dict:
    return torch.load(run / name, weights_only=False)


def test_bare_command_trains_the_ssnp_at_ten_percent_on_data_doors():
    cfg = config_from_args(build_parser().parse_args([]))
    assert (cfg.model, cfg.labeled, cfg.seed, cfg.data) == ("ssnp", 0.1, 0, "data/doors")
    assert cfg.run_dir == "runs/ssnp_k0.1_s0"


def test_every_config_field_has_a_flag_with_its_docstring_that_sets_it():
    parser = build_parser()
    for cls in (TrainConfig, ModelConfig):
        docs = field_docs(cls)
        for field in dataclasses.fields(cls):
            if field.name == "model_config":
                continue
            action = parser._option_string_actions["--" + field.name.replace("_", "-")]
            assert action.help.startswith(docs[field.name].replace("%", "%%")), field.name
    argv = ["--lr", "0.01", "--channels", "8", "16", "--context-prior", "false"]
    argv += ["--encoder", "keypoints", "--max-doors", "5", "--grad-clip", "0"]
    cfg = config_from_args(parser.parse_args(argv))
    assert (cfg.lr, cfg.max_doors, cfg.grad_clip) == (0.01, 5, 0.0)
    model = cfg.model_config
    assert (model.channels, model.context_prior, model.encoder) == ((8, 16), False, "keypoints")
    assert config_from_args(parser.parse_args([])) == TrainConfig()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--model", "gp"], "invalid choice"),
        (["--labeled", "0"], "labeled must lie in (0, 1]"),
        (["--labeled", "1.5"], "labeled must lie in (0, 1]"),
        (["--epochs", "0"], "epochs must be a positive integer, got 0"),
        (["--seed", "-1"], "seed must be a non-negative integer"),
    ],
)
def test_configuration_errors_exit_2_with_one_line(store, tmp_path, capsys, argv, message):
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exit_info:  # argparse's own errors exit from parse_args
        status = main(["--data", str(store), "--out", str(out), *argv])
        raise SystemExit(status)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_directory_that_is_not_a_dataset_exits_2(tmp_path, capsys):
    assert main(["--data", str(tmp_path), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert "not a door store" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "run").exists()


def test_cli_run_directory_and_existing_run(store, tmp_path, capsys):
    out = tmp_path / "run"
    argv = [
        "--data",
        str(store),
        "--out",
        str(out),
        "--model",
        "ssnp",
        "--labeled",
        "0.5",
        "--epochs",
        "2",
        "--image-size",
        "16",
        "--batch-size",
        "8",
        "--quiet",
    ]
    assert main(argv) == 0
    assert {p.name for p in out.iterdir()} == {
        "config.json",
        "metrics.jsonl",
        "last.pt",
        "best.pt",
        "summary.json",
    }
    lines = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [m["epoch"] for m in lines] == [1, 2]
    for key in (
        "seconds",
        "images_per_second",
        "loss",
        "image_nll",
        "kl_z",
        "kl_c",
        "reward_nll",
        "kl_ca",
        "kl_subset",
        "val_rmse",
        "val_rmse_k0",
    ):
        assert np.isfinite(lines[-1][key]), key
    assert lines[-1]["images_per_second"] > 0
    ckpt = checkpoint(out)
    assert {"model", "optimizer", "epoch", "config"} <= ckpt.keys() and ckpt["epoch"] == 2
    assert json.loads((out / "config.json").read_text()) == ckpt["config"]
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["model"], summary["labeled"], summary["seed"]) == ("ssnp", 0.5, 0)
    assert summary["train_seconds"] > 0
    # The threads it ran with and the arithmetic's environment, beside the configuration.
    assert summary["threads"] == torch.get_num_threads() >= 1
    environment = summary["environment"]
    assert environment["torch"] == torch.__version__ and environment["numpy"] == np.__version__
    assert environment["cpu"] and environment["torch_threads"] == summary["threads"]
    # An existing run is not touched without --resume/--overwrite.
    capsys.readouterr()
    assert main(argv) == 2
    assert "already holds a run" in capsys.readouterr().err
    assert checkpoint(out)["epoch"] == 2


@pytest.mark.parametrize("model", ["ssnp"])
def test_same_seed_same_model_other_seed_other_model(store, tmp_path, model):
    a = train(config(store, tmp_path / "a", model=model), progress=False)
    b = train(config(store, tmp_path / "b", model=model), progress=False)
    c = train(config(store, tmp_path / "c", model=model, seed=1), progress=False)
    assert states_equal(checkpoint(a)["model"], checkpoint(b)["model"])
    assert not states_equal(checkpoint(a)["model"], checkpoint(c)["model"])


class Killed(Exception):
    pass


@pytest.mark.parametrize(("model", "kill_after"), [("ssnp", 1), ("ns", 1), ("ns", 3)])
def test_resume_reaches_the_state_of_an_uninterrupted_run(
    store, tmp_path, monkeypatch, model, kill_after
):
    """A run killed right after its n-th checkpoint, then resumed, ends as if never stopped."""
    straight = train(config(store, tmp_path / "straight", model=model), progress=False)
    resumed = tmp_path / "resumed"
    saves = []
    save = loop.save_torch

    def killing_save(value, path):
        save(value, path)
        saves.append(path.name)
        if saves.count("last.pt") == kill_after:
            raise Killed

    monkeypatch.setattr(loop, "save_torch", killing_save)
    with pytest.raises(Killed):
        train(config(store, resumed, model=model), progress=False)
    monkeypatch.setattr(loop, "save_torch", save)
    assert checkpoint(resumed)["epoch"] == kill_after and not (resumed / "summary.json").exists()
    train(config(store, resumed, model=model), resume=True, progress=False)
    a, b = checkpoint(straight), checkpoint(resumed)
    assert a["epoch"] == b["epoch"] == 4 if model == "ns" else 2
    assert states_equal(a["model"], b["model"])
    assert a["optimizer"]["state"].keys() == b["optimizer"]["state"].keys()
    for key, state in a["optimizer"]["state"].items():
        assert all(torch.equal(state[k], b["optimizer"]["state"][key][k]) for k in state)
    epochs = [json.loads(x)["epoch"] for x in (resumed / "metrics.jsonl").read_text().splitlines()]
    assert epochs == list(range(1, a["epoch"] + 1))
    assert (resumed / "summary.json").exists()


def test_ns_finetuning_leaves_the_statistician_unchanged(store, tmp_path):
    short = checkpoint(
        train(config(store, tmp_path / "s", model="ns", finetune_epochs=1), progress=False)
    )
    long = checkpoint(
        train(config(store, tmp_path / "l", model="ns", finetune_epochs=4), progress=False)
    )
    stat = {k: v for k, v in short["model"].items() if k.startswith("statistician.")}
    assert stat and all(torch.equal(v, long["model"][k]) for k, v in stat.items())
    head = [k for k in short["model"] if k.startswith("head.")]
    assert not all(torch.equal(short["model"][k], long["model"][k]) for k in head)
    summary = json.loads((tmp_path / "l" / "summary.json").read_text())
    assert summary["pretrain_seconds"] > 0 and summary["finetune_seconds"] > 0


def test_training_never_uses_the_rewards_of_unlabeled_doors(store, tmp_path):
    garbage = write_store(tmp_path / "garbage", n_train=24, block_size=8)
    root = zarr.open_group(str(garbage), mode="r+")
    rewards = root["train/rewards"][:]
    rewards[~labeled_mask(24, 0.5, seed=0)] = np.nan
    root["train/rewards"][:] = rewards
    clean = train(config(store, tmp_path / "clean", epochs=1), progress=False)
    dirty = train(config(garbage, tmp_path / "dirty", epochs=1), progress=False)
    assert states_equal(checkpoint(clean)["model"], checkpoint(dirty)["model"])


def test_the_neural_process_overfits_a_handful_of_doors_and_uses_its_context(store, tmp_path):
    run = train(
        config(
            store,
            tmp_path / "np",
            model="np",
            labeled=1.0,
            max_doors=6,
            val_fraction=0.0,
            epochs=600,
            batch_size=6,
            lr=5e-3,
        ),
        progress=False,
    )
    model = learning.load(run)
    root = zarr.open_group(str(store), mode="r")
    actions, rewards = root["train/actions"][:6], root["train/rewards"][:6]
    with_context, _ = model.predict(None, actions, rewards, actions)
    blind, _ = model.predict(None, actions[:, :0], rewards[:, :0], actions)
    rmse = np.sqrt(np.mean((with_context - rewards) ** 2))
    rmse_blind = np.sqrt(np.mean((blind - rewards) ** 2))
    assert rmse < 0.3 * rewards.std()
    assert rmse < 0.6 * rmse_blind  # the decoder does not ignore c_a


def test_each_doors_images_are_encoded_once_however_often_it_is_asked_about(store, tmp_path):
    model = learning.load(train(config(store, tmp_path / "run"), progress=False))
    root = zarr.open_group(str(store), mode="r")
    images, actions = root["test/images"][:3], root["test/actions"][:3]
    rewards, queries = root["test/rewards"][:3], root["test/candidates"][:3]
    fresh, _ = model.predict(images, actions[:, :2], rewards[:, :2], queries)
    encoded = []
    encode = model.model.context
    model.model.context = lambda batch: encoded.append(len(batch)) or encode(batch)
    for k in (0, 2, 4):  # the same doors at every try: no encoding at all
        model.predict(images, actions[:, :k], rewards[:, :k], queries)
    again, _ = model.predict(images, actions[:, :2], rewards[:, :2], queries)
    assert encoded == [] and np.array_equal(again, fresh)
    more = [root[f"test/{name}"][1:5] for name in ("images", "actions", "rewards", "candidates")]
    model.predict(more[0], more[1][:, :1], more[2][:, :1], more[3])
    assert encoded == [2]  # doors 3 and 4 are new; 1 and 2 are remembered
    changed = images.copy()
    changed[0, 0, 0, 0, 0] ^= 1  # one pixel: another door
    model.predict(changed[:1], actions[:1, :1], rewards[:1, :1], queries[:1])
    assert encoded == [2, 1]


def test_load_predict_and_sample(store, tmp_path):
    run = train(config(store, tmp_path / "run"), progress=False)
    model = learning.load(run)
    assert (model.model_name, model.labeled, model.seed) == ("ssnp", 0.5, 0)
    assert model.config["model_config"]["image_size"] == 16
    root = zarr.open_group(str(store), mode="r")
    images, actions = root["test/images"][:3], root["test/actions"][:3]
    rewards, queries = root["test/rewards"][:3], root["test/candidates"][:3]
    for k in (0, 4):
        mean, std = model.predict(images, actions[:, :k], rewards[:, :k], queries)
        assert mean.shape == std.shape == (3, 8) and isinstance(mean, np.ndarray)
        assert (std > 0).all() and np.isfinite(mean).all()
        again, _ = model.predict(images, actions[:, :k], rewards[:, :k], queries)
        assert np.array_equal(mean, again)
    draws = model.sample(images, actions[:, :2], rewards[:, :2], queries, n_samples=5, seed=1)
    assert draws.shape == (5, 3, 8)
    assert np.array_equal(
        draws, model.sample(images, actions[:, :2], rewards[:, :2], queries, n_samples=5, seed=1)
    )
    assert not np.allclose(draws[0], draws[1])
    # Thompson draws are each door's own: two doors with identical inputs draw differently,
    # and a door with its seed draws the same alone as within a batch.
    twins = [np.repeat(a[:1], 2, axis=0) for a in (images, actions[:, :2], rewards[:, :2])]
    pair = model.sample(*twins, np.repeat(queries[:1], 2, axis=0), n_samples=2, seed=[5, 6])
    assert not np.allclose(pair[:, 0], pair[:, 1])
    alone = model.sample(images[1:2], actions[1:2, :2], rewards[1:2, :2], queries[1:2], 5, [7])
    batched = model.sample(images, actions[:, :2], rewards[:, :2], queries, 5, seed=[3, 7, 9])
    assert np.allclose(alone[:, 0], batched[:, 1], atol=1e-5)
    # One door alone gets the same prediction as within a batch.
    one, _ = model.predict(images[1:2], actions[1:2, :4], rewards[1:2, :4], queries[1:2])
    batched, _ = model.predict(images, actions[:, :4], rewards[:, :4], queries)
    assert np.allclose(one[0], batched[1], atol=1e-5)
    with pytest.raises(learning.InputError, match="images"):
        model.predict(images.astype(np.float32), actions, rewards, queries)


def test_ns_samples_repeat_its_mean(store, tmp_path):
    model = learning.load(train(config(store, tmp_path / "ns", model="ns"), progress=False))
    root = zarr.open_group(str(store), mode="r")
    images, actions, rewards = root["test/images"][:2], root["test/actions"][:2], None
    rewards = root["test/rewards"][:2]
    mean, _ = model.predict(images, actions[:, :3], rewards[:, :3], actions)
    draws = model.sample(images, actions[:, :3], rewards[:, :3], actions, n_samples=3)
    assert draws.shape == (3, 2, 6) and np.allclose(draws, mean[None])
    blind, _ = model.predict(images, actions[:, :0], rewards[:, :0], actions)
    assert np.allclose(blind, mean)  # no adaptation to context


def test_the_labeled_step_cap_cuts_the_epochs_of_the_labeled_doors_phase():
    cap = cap_labeled_epochs
    # 100 labeled doors in batches of 32: 4 steps an epoch, so 10 steps allow 2 epochs.
    oracle = TrainConfig(model="oracle", epochs=50, labeled_steps=10)
    assert cap(oracle, 100).epochs == 2
    probe = TrainConfig(model="probe", epochs=8, finetune_epochs=300, labeled_steps=10)
    assert (cap(probe, 100).epochs, cap(probe, 100).finetune_epochs) == (8, 2)
    assert cap(TrainConfig(model="oracle", epochs=50, labeled_steps=1000), 100).epochs == 50
    assert cap(TrainConfig(model="oracle", epochs=50, labeled_steps=1), 100).epochs == 1
    ssnp = TrainConfig(model="ssnp", epochs=12, labeled_steps=1)
    assert cap(ssnp, 100) == ssnp  # no phase of its own on the labeled doors
    # The defaults: the references are capped, the paper's models are not.
    assert TrainConfig(model="oracle").run_labeled_steps == 7000
    assert TrainConfig(model="probe").run_labeled_steps == 7000
    assert TrainConfig(model="np").run_labeled_steps is None
    assert cap(TrainConfig(model="np", epochs=200), 10_000).epochs == 200


def test_a_capped_run_records_its_cut_epochs_and_resumes(store, tmp_path):
    cfg = config(store, tmp_path / "o", model="oracle", epochs=40, labeled_steps=3)
    run = train(cfg, progress=False)
    saved = json.loads((run / "config.json").read_text())
    assert saved["labeled_steps"] == 3 and saved["epochs"] < 40
    assert json.loads((run / "summary.json").read_text())["epochs"] == saved["epochs"]
    train(cfg, resume=True, progress=False)  # the same configuration, filled in alike


def test_the_ssnps_default_is_the_steps_of_its_budget_epochs_at_10_percent(store, tmp_path):
    # batches of 1 so that the fixture's doors make epochs of different lengths
    plans = {
        k: prepare(tiny_config(store, tmp_path / f"{k}", labeled=k, epochs=None, batch_size=1))
        for k in (0.1, 0.5)
    }
    epochs = info("ssnp").budget_epochs
    assert plans[0.1].cfg.epochs == epochs
    budget = epochs * steps_per_epoch(plans[0.1].splits, plans[0.1].cfg)
    at_half = steps_per_epoch(plans[0.5].splits, plans[0.5].cfg)
    assert plans[0.5].cfg.epochs == math.ceil(budget / at_half) > epochs
    explicit = prepare(tiny_config(store, tmp_path / "e", labeled=0.5, epochs=3, batch_size=1))
    assert explicit.cfg.epochs == 3  # an explicit --epochs beats the default budget


def test_a_step_budget_resolves_the_epochs_and_writes_them_down(store, tmp_path):
    cfg = tiny_config(store, tmp_path / "b", model="ssnp", step_budget=5, epochs=50)
    plan = prepare(cfg)
    steps_per_epoch = math.ceil(
        len(epoch_doors(plan.splits, plan.cfg.run_labeled_repeat)) / cfg.batch_size
    )
    assert plan.cfg.epochs == math.ceil(5 / steps_per_epoch) < 50
    run = train(cfg, progress=False)
    assert json.loads((run / "config.json").read_text())["epochs"] == plan.cfg.epochs
    assert json.loads((run / "summary.json").read_text())["epochs"] == plan.cfg.epochs
    np_plan = prepare(tiny_config(store, tmp_path / "n", model="np", step_budget=5, epochs=3))
    assert np_plan.cfg.epochs == 3  # only the joint models read it
