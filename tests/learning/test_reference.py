"""The reference models (oracle, probe) on a tiny synthetic store, and the encoder blocks and
SSNP options that came with them: keypoints, coordinate channels, q(c_a | A, R, c)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import torch
import zarr
from _tiny_store import write_store
from learning_fakes import TINY, tiny_config

import learning
from doors.data.dataset import DoorDataset, param_columns
from doors.data.store import PARAM_FIELDS
from learning.config import TrainConfig
from learning.data import Featurizer, load_doors
from learning.errors import InputError
from learning.evaluate import evaluate_run
from learning.models import build_model
from learning.modules import KeypointEncoder, SpatialSoftmax, coordinate_channels
from learning.neural_process import ActionModel
from learning.train import train

STORED_PARAMS = tuple(sorted(name for name in PARAM_FIELDS if not name.endswith("_color")))
"""The scalar ``params/<field>`` columns every store holds (colours are (N, 3))."""


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return write_store(tmp_path_factory.mktemp("store") / "doors", n_train=32, block_size=8)


def run(store, out, model, **changes):
    """Train ``model`` for 3 epochs (and 3 finetuning epochs) unless ``changes`` say otherwise."""
    options = {"model": model, "epochs": 3, "finetune_epochs": 3, **changes}
    return train(tiny_config(store, out, **options), progress=False)


def test_dataset_reads_the_stores_scalar_params_only_when_asked(store):
    plain = DoorDataset(store, "train", 0.5, 0)
    assert "params" not in plain[0]
    ds = DoorDataset(store, "train", 0.5, 0, with_params=True)
    assert ds.param_names == STORED_PARAMS
    root = zarr.open_group(str(store), mode="r")
    column = STORED_PARAMS.index("handle_offset")
    expected = np.asarray(root["train/params/handle_offset"][[3, 5]], dtype=np.float32)
    np.testing.assert_array_equal(ds.params([3, 5])[:, column], expected)
    np.testing.assert_array_equal(ds[3]["params"].numpy(), ds.params([3])[0])


def test_param_columns_encode_door_params_as_the_store_does():
    import doors

    params = [doors.get_preset("busybox").sample(np.random.default_rng(i)) for i in range(3)]
    columns = param_columns(params, ("hinge_side", "handle_offset"))
    assert columns["hinge_side"].tolist() == [float(p.hinge_side == "right") for p in params]
    assert columns["handle_offset"].tolist() == [p.handle_offset for p in params]


def test_oracle_trains_loads_and_predicts_from_the_doors_params(store, tmp_path):
    out = run(store, tmp_path / "oracle", "oracle", epochs=200)
    model = learning.load(out)
    assert model.param_names == STORED_PARAMS
    test = zarr.open_group(str(store), mode="r")["test"]
    columns = {name: np.asarray(test[f"params/{name}"][:]) for name in model.param_names}
    queries = np.asarray(test["candidates"][:], np.float32)
    empty = np.zeros((len(queries), 0, 3), np.float32)
    mean, _ = model.predict(None, empty, np.zeros((len(queries), 0)), queries, params=columns)
    # The doors' own parameters predict their rewards far better than another door's do.
    truth = np.asarray(test["candidate_rewards"][:])
    swapped = {name: values[::-1].copy() for name, values in columns.items()}
    other, _ = model.predict(None, empty, np.zeros((len(queries), 0)), queries, params=swapped)
    assert np.sqrt(np.mean((mean - truth) ** 2)) < np.sqrt(np.mean((other - truth) ** 2))
    with pytest.raises(InputError, match="needs the doors' params"):
        model.predict(None, empty, np.zeros((len(queries), 0)), queries)
    with pytest.raises(InputError, match="lack"):
        model.predict(None, empty, np.zeros((len(queries), 0)), queries, params={"x": 1})


def test_probe_pretrains_its_reader_on_every_door_then_freezes_it(store, tmp_path):
    out = run(store, tmp_path / "probe", "probe")
    lines = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [line["phase"] for line in lines] == ["pretrain"] * 3 + ["finetune"] * 3
    assert "param_mse" in lines[0] and "val_rmse" in lines[-1]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["pretrain_seconds"] > 0 and summary["finetune_seconds"] > 0
    metrics = evaluate_run(out, store)
    # Only the parameters that vary among the doors are scored (the tiny store's others are
    # constant).
    assert set(metrics["param_error"]) == {"handle_offset", "hinge_side", "opening_limit"}
    assert all(np.isfinite(v) and v >= 0 for v in metrics["param_error"].values())
    model = learning.load(out)
    images = np.asarray(zarr.open_group(str(store), mode="r")["test/images"][:2])
    estimates = model.estimate_params(images)
    assert set(estimates) == set(model.param_names) and estimates["hinge_side"].shape == (2,)


def test_probe_finetuning_leaves_the_reader_unchanged(store, tmp_path):
    short = run(store, tmp_path / "short", "probe", finetune_epochs=1)
    long = run(store, tmp_path / "long", "probe", finetune_epochs=3)
    a = torch.load(short / "last.pt", weights_only=False)["model"]
    b = torch.load(long / "last.pt", weights_only=False)["model"]
    readers = [k for k in a if k.startswith("reader.")]
    assert readers and all(torch.equal(a[k], b[k]) for k in readers)
    assert not all(torch.equal(a[k], b[k]) for k in a if k.startswith("actions."))


def test_only_the_probe_estimates_params(store, tmp_path):
    model = learning.load(run(store, tmp_path / "np", "np", epochs=1))
    with pytest.raises(InputError, match="does not estimate door parameters"):
        model.estimate_params(np.zeros((1, 1, 16, 16, 3), np.uint8))


def test_spatial_softmax_finds_a_single_peak():
    maps = torch.full((1, 2, 5, 9), -30.0)
    maps[0, 0, 4, 0] = 30.0  # bottom-left corner
    maps[0, 1, 2, 4] = 30.0  # centre
    keypoints = SpatialSoftmax()(maps)
    np.testing.assert_allclose(keypoints[0].detach().numpy(), [-1, 0, 1, 0], atol=1e-4)


def test_coordinate_channels_hold_column_and_row():
    x = coordinate_channels(torch.zeros(2, 3, 4, 6))
    assert x.shape == (2, 5, 4, 6)
    assert torch.equal(x[0, 3, 0], torch.linspace(-1, 1, 6))
    assert torch.equal(x[1, 4, :, 0], torch.linspace(-1, 1, 4))


def test_keypoint_encoder_output_shape_and_it_sees_position():
    encoder = KeypointEncoder((8, 16), size=16, hidden=32, keypoints=4)
    left, right = torch.zeros(1, 3, 16, 16), torch.zeros(1, 3, 16, 16)
    left[..., :4] = 1.0
    right[..., -4:] = 1.0
    out = encoder(torch.cat([left, right]))
    assert out.shape == (2, 32) and not torch.allclose(out[0], out[1])


def test_the_posterior_sees_the_image_code_only_when_configured():
    features, rewards = torch.randn(2, 3, 4), torch.randn(2, 3)
    context = torch.randn(2, 8)
    for sees, differs in ((True, True), (False, False)):
        torch.manual_seed(0)
        options = dataclasses.replace(TINY, posterior_sees_context=sees, context_prior=False)
        model = ActionModel(options, 4, 8)
        a = model.posterior(features, rewards, context=context).loc
        b = model.posterior(features, rewards, context=context + 1.0).loc
        assert (not torch.allclose(a, b)) == differs
        empty = model.posterior(features[:, :0], rewards[:, :0], context=context)
        assert torch.equal(empty.loc, torch.zeros(2, 8))  # no pairs: the prior, whatever c


def test_ssnp_trains_with_the_new_options_and_each_changes_what_it_says(store, tmp_path):
    options = dataclasses.replace(
        TINY,
        encoder="keypoints",
        encoder_size=16,
        image_size=8,
        keypoints=4,
        context_prior=False,  # with the context prior the posterior sees c whatever the option
        posterior_sees_context=True,
        context_subsets=True,
        context_dropout=0.2,
        reward_weight=2.0,
    )
    out = run(store, tmp_path / "ssnp", "ssnp", epochs=1, model_config=options)
    metrics = evaluate_run(out, store)
    assert np.all(np.isfinite(metrics["regret"]))
    trained = learning.load(out)
    assert TrainConfig.from_dict(trained.config).model_config == options
    ssnp = trained.model
    # The keypoint encoder reads 16-pixel images; the decoder reconstructs 8-pixel ones.
    encoder = ssnp.statistician.encoder
    assert isinstance(encoder, KeypointEncoder) and encoder.keypoint_maps.out_channels == 4
    assert encoder(torch.zeros(1, 3, 16, 16)).shape == (1, TINY.hidden)
    decoded = ssnp.statistician.decoder(torch.zeros(1, TINY.c_dim + TINY.z_dim))
    assert decoded.shape == (1, 3, 8, 8)
    # q(c_a | A, R, c): the action posterior reads the image code.
    features, rewards, context = torch.randn(2, 3, 4), torch.randn(2, 3), torch.randn(2, 8)
    a = ssnp.actions.posterior(features, rewards, context=context).loc
    assert not torch.allclose(a, ssnp.actions.posterior(features, rewards, context=context + 1).loc)

    # The training options, each against the same weights, batch and random stream without it.
    dataset = DoorDataset(store, "train", 0.5, 0)
    featurize = Featurizer(dataset.preset, dataset.primitives)
    batch = load_doors(dataset, range(8), featurize, torch.device("cpu"))
    assert batch.labeled.any() and not batch.labeled.all()

    def loss(doors, **changes):
        model = build_model("ssnp", dataclasses.replace(options, **changes), featurize.dim)
        model.load_state_dict(ssnp.state_dict())
        return model.loss(doors, 1.0, torch.Generator().manual_seed(0))

    total, terms = loss(batch)
    image_terms = ("image_nll", "kl_z", "kl_c")
    # reward_weight scales the reward loss, so it changes nothing on unlabeled doors.
    total_1, terms_1 = loss(batch, reward_weight=1.0)
    assert all(torch.equal(terms[k], terms_1[k]) for k in terms) and total != total_1
    unlabeled = batch.select(torch.nonzero(~batch.labeled).squeeze(1))
    assert torch.equal(loss(unlabeled)[0], loss(unlabeled, reward_weight=1.0)[0])
    # Dropout on c and c from a subset of the images change what the reward decoder gets,
    # not the images' own loss.
    for changes in ({"context_dropout": 0.0}, {"context_subsets": False}):
        _, other = loss(batch, **changes)
        assert all(torch.equal(terms[k], other[k]) for k in image_terms), changes
        assert not torch.equal(terms["reward_nll"], other["reward_nll"]), changes
