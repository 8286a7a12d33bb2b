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


# A store of doors and sliders --------------------------------------------------------------------
@pytest.fixture(scope="module")
def mixed_frontend(tmp_path_factory):
    """``(store, front-end directory)``: a 64 px store of 8 doors and 8 sliders and a front-end
    trained briefly on it."""
    from doors.data.generation import generate
    from doors.data.store import GenerateConfig
    from learning.frontend.train import FrontEndConfig, train_frontend

    root = tmp_path_factory.mktemp("mixed64")
    config = GenerateConfig(
        n=16, n_test=4, images=2, actions=4, candidates=6, resolution=64, block_size=8, seed=5,
        mechanisms=("door", "slider"),
    )  # fmt: skip
    generate(root / "mixed", config, workers=1, progress=False)
    cfg = FrontEndConfig(
        data=str(root / "mixed"), out=str(root / "fe"), channels=8, keypoint_epochs=1,
        head_epochs=3, batch_views=8, threads=1,
    )  # fmt: skip
    train_frontend(cfg, progress=False)
    return root / "mixed", root / "fe"


def test_a_front_end_of_a_store_with_sliders_reads_each_kinds_geometry(mixed_frontend):
    from learning.frontend import MIXED_GEOMETRY, load_reader
    from learning.frontend.train import geometry_targets

    store, frontend_dir = mixed_frontend
    readings = np.load(frontend_dir / "train_geometry.npy")
    assert readings.shape == (16, len(MIXED_GEOMETRY)) and np.isfinite(readings).all()
    report = json.loads((frontend_dir / "report.json").read_text())
    assert list(report["train_error"]) == list(MIXED_GEOMETRY)
    assert all(np.isfinite(v) for v in report["test_error"].values())

    group = open_store(store)["train"]
    targets = geometry_targets(group, 0, 16, MIXED_GEOMETRY)
    kind = targets[:, MIXED_GEOMETRY.index("kind")]
    assert kind.tolist() == [0.0, 1.0] * 8  # item i is of kind mechanisms[i % 2]
    doors, sliders = kind == 0, kind == 1
    # each kind's fields are known for its items only, the board's for both
    for name in ("width", "hinge_side", "opening_limit"):
        column = targets[:, MIXED_GEOMETRY.index(name)]
        assert np.isfinite(column[doors]).all() and np.isnan(column[sliders]).all()
    for name in ("travel", "axis_cos2", "track_z"):
        column = targets[:, MIXED_GEOMETRY.index(name)]
        assert np.isfinite(column[sliders]).all() and np.isnan(column[doors]).all()
    assert np.isfinite(targets[:, MIXED_GEOMETRY.index("board_width")]).all()
    angle = group["params/axis_angle"][:][sliders]
    np.testing.assert_allclose(
        targets[sliders, MIXED_GEOMETRY.index("axis_sin2")], np.sin(2 * angle), atol=1e-6
    )
    # the standardiser fitted each entry on the items that have it
    scale = load_reader(frontend_dir).frontend.scale
    np.testing.assert_allclose(scale.mean.numpy(), np.nanmean(targets, 0), rtol=1e-5, atol=1e-6)
    reading = load_reader(frontend_dir).read(np.asarray(open_store(store)["test/images"][:]))
    assert set(reading.geometry) == set(MIXED_GEOMETRY)


@pytest.mark.parametrize("model", GEO_MODELS)
def test_a_geo_model_trains_on_a_store_with_sliders_and_is_judged_per_kind(
    model, mixed_frontend, tmp_path
):
    from learning.frontend import MIXED_GEOMETRY

    store, frontend_dir = mixed_frontend
    out = _run(store, tmp_path / model, model, frontend_dir)
    checkpoint = torch.load(out / "last.pt", weights_only=False)
    assert checkpoint["data"]["geometry"] == list(MIXED_GEOMETRY)
    predictor = learning.load(out)
    assert predictor.model.frontend.geometry == MIXED_GEOMETRY
    metrics = evaluate_run(out, store)
    assert set(metrics["by_kind"]) == {"door", "slider"}
    assert np.isfinite(metrics["regret"]).all()


def test_a_front_end_of_doors_alone_is_refused_on_a_store_with_sliders(
    mixed_frontend, trained_frontend, tmp_path
):
    store, _ = mixed_frontend
    _, doors_frontend = trained_frontend
    with pytest.raises(ConfigError, match="reads 10 geometry entries, a front-end of a store of"):
        _run(store, tmp_path / "run", "ssnp-geo", doors_frontend)
