"""learning.geometric: the models built on the geometry front-end (ssnp-geo, ns-geo,
probe-geo) train, keep their front-end frozen, load, predict and evaluate; and they refuse a
missing front-end, another store's front-end and views of the wrong size."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from learning_fakes import tiny_config

import learning
from doors.data.store import open_store
from learning.errors import ConfigError, InputError
from learning.evaluate import evaluate_run
from learning.frontend import GEOMETRY
from learning.train import train

GEO_MODELS = ("ssnp-geo", "ns-geo", "probe-geo")


def _run(store, out, model, frontend, **changes):
    cfg = tiny_config(
        store,
        out,
        model=model,
        frontend=str(frontend),
        epochs=1,
        finetune_epochs=2,
        batch_size=4,
        **changes,
    )
    return train(cfg, progress=False)


@pytest.mark.parametrize("model", GEO_MODELS)
def test_a_geo_model_trains_with_its_front_end_frozen_and_predicts(
    model, rendered_store_64, trained_frontend, tmp_path
):
    _, frontend_dir = trained_frontend
    out = _run(rendered_store_64, tmp_path / model, model, frontend_dir)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == model
    checkpoint = torch.load(out / "last.pt", weights_only=False)
    assert checkpoint["data"]["frontend"] == str(frontend_dir)
    trained = torch.load(frontend_dir / "frontend.pt", weights_only=False)["model"]
    weights = {
        k.removeprefix("frontend."): v
        for k, v in checkpoint["model"].items()
        if k.startswith("frontend.")
    }
    assert weights.keys() == trained.keys()
    assert all(torch.equal(weights[k], trained[k]) for k in trained)

    predictor = learning.load(out)
    test = open_store(rendered_store_64)["test"]
    images = np.asarray(test["images"][:])
    queries = np.asarray(test["candidates"][:], np.float32)
    empty = np.zeros((len(queries), 0, 3), np.float32)
    mean, std = predictor.predict(images, empty, np.zeros((len(queries), 0)), queries)
    assert mean.shape == queries.shape[:2] and np.isfinite(mean).all() and (std > 0).all()
    with pytest.raises(InputError, match="64 x 64"):
        predictor.predict(images[:, :, ::2, ::2], empty, np.zeros((len(queries), 0)), queries)
    metrics = evaluate_run(out, rendered_store_64)
    assert metrics["model"] == model and np.isfinite(metrics["regret"]).all()


def test_the_geo_context_holds_the_front_ends_reading(
    rendered_store_64, trained_frontend, tmp_path
):
    from learning.frontend import load_reader

    _, frontend_dir = trained_frontend
    predictor = learning.load(_run(rendered_store_64, tmp_path / "p", "probe-geo", frontend_dir))
    images = np.asarray(open_store(rendered_store_64)["test/images"][:])
    context = predictor.model.context(torch.from_numpy(images))
    reading = load_reader(frontend_dir).read(images)
    scale = predictor.model.frontend.scale
    expected = np.stack([reading.geometry[name] for name in GEOMETRY], -1)
    np.testing.assert_allclose(
        (context * scale.std + scale.mean).numpy(), expected, rtol=1e-4, atol=1e-5
    )


def test_a_geo_model_without_a_front_end_says_how_to_train_one(rendered_store_64, tmp_path):
    with pytest.raises(ConfigError, match="python -m learning.frontend"):
        _run(rendered_store_64, tmp_path / "run", "ssnp-geo", tmp_path / "nowhere")
    assert not (tmp_path / "run").exists()


def test_a_front_end_of_another_store_is_refused(rendered_store_64, trained_frontend, tmp_path):
    import shutil

    _, frontend_dir = trained_frontend
    other = tmp_path / "fe"
    shutil.copytree(frontend_dir, other)
    readings = np.load(other / "train_geometry.npy")
    np.save(other / "train_geometry.npy", readings[:-1])
    with pytest.raises(ConfigError, match="on this store"):
        _run(rendered_store_64, tmp_path / "run", "ns-geo", other)


def test_a_front_end_of_other_doors_is_refused_and_one_of_the_same_doors_in_another_look_is_not(
    rendered_store_64, trained_frontend, tmp_path
):
    import shutil

    import zarr

    _, frontend_dir = trained_frontend
    other = tmp_path / "fe"
    shutil.copytree(frontend_dir, other)
    config = json.loads((other / "config.json").read_text())
    for name, changes in (("varied", {"appearance": "varied"}), ("reseeded", {"seed": 12})):
        store = tmp_path / name  # a copy of the store whose generator config says otherwise
        shutil.copytree(rendered_store_64, store)
        root = zarr.open_group(str(store), mode="r+")
        root.attrs["config"] = {**root.attrs["config"], **changes}
        (other / "config.json").write_text(json.dumps({**config, "data": str(store)}))
        run = tmp_path / f"run_{name}"
        if name == "varied":  # the same doors in another look: what the -geo models train on
            _run(rendered_store_64, run, "probe-geo", other)
            assert (run / "summary.json").is_file()
        else:
            with pytest.raises(ConfigError, match="whose doors are not those"):
                _run(rendered_store_64, run, "probe-geo", other)
