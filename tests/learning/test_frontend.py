"""learning.frontend: the soft-argmax, the front-end's training, report and reader, and its
refusal of inputs it cannot read."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from doors.data.keypoints import KEYPOINTS
from learning.errors import ConfigError, InputError, RunDirError
from learning.frontend import GEOMETRY, load_reader
from learning.frontend.model import FrontEnd, soft_argmax
from learning.frontend.train import FrontEndConfig, keypoint_loss, train_frontend


def test_soft_argmax_of_a_peaked_map_is_its_cells_centre():
    logits = torch.full((1, 1, 32, 32), -50.0)
    logits[0, 0, 5, 20] = 50.0  # row 5, column 20
    mean, spread = soft_argmax(logits, 64)
    assert mean[0, 0].tolist() == pytest.approx([41.0, 11.0])  # (2j + 1, 2i + 1)
    assert spread.max() < 0.01


def test_soft_argmax_of_a_flat_map_is_the_image_centre_with_a_uniform_spread():
    mean, spread = soft_argmax(torch.zeros(2, 3, 32, 32), 64)
    assert torch.allclose(mean, torch.full_like(mean, 32.0))
    # Uniform over 32 cells of 2 px: std = 2 * sqrt((32**2 - 1) / 12).
    assert torch.allclose(spread, torch.full_like(spread, 2 * ((32**2 - 1) / 12) ** 0.5))


def test_soft_argmax_between_two_cells_lands_between_them():
    logits = torch.full((1, 1, 32, 32), -50.0)
    logits[0, 0, 10, 10] = logits[0, 0, 10, 11] = 50.0
    mean, _ = soft_argmax(logits, 64)
    assert mean[0, 0].tolist() == pytest.approx([22.0, 21.0])  # sub-cell: 21 and 23 averaged


def test_the_keypoint_stage_fits_a_few_views(rendered_store_64):
    from doors.data.store import open_store

    group = open_store(rendered_store_64)["train"]
    images = torch.from_numpy(group["images"][:4].reshape(-1, 64, 64, 3))
    pixels = torch.from_numpy(group["keypoints"][:4].reshape(-1, len(KEYPOINTS), 2))
    visible = torch.from_numpy(group["keypoint_visible"][:4].reshape(-1, len(KEYPOINTS)))
    torch.manual_seed(0)
    frontend = FrontEnd()
    optimizer = torch.optim.Adam(frontend.keypoints.parameters(), lr=3e-3)
    losses = []
    for _ in range(60):
        loss, terms = keypoint_loss(frontend, images, pixels, visible, 0.1)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        losses.append(float(terms["keypoint_l1"]))
    assert losses[-1] < 0.5 * losses[0], losses[::10]


@pytest.fixture
def trained(trained_frontend):
    return trained_frontend


def test_a_trained_front_end_writes_its_files_and_report(trained, rendered_store_64):
    cfg, out = trained
    for name in ("config.json", "metrics.jsonl", "frontend.pt", "train_geometry.npy"):
        assert (out / name).is_file()
    assert not (out / "partial.pt").exists()
    readings = np.load(out / "train_geometry.npy")
    assert readings.shape == (12, len(GEOMETRY)) and np.isfinite(readings).all()
    report = json.loads((out / "report.json").read_text())
    assert set(report["keypoints"]["per_keypoint"]) == set(KEYPOINTS)
    assert set(report["test_error"]) == set(GEOMETRY) == set(report["train_error"])
    assert report["n_test_doors"] == 3
    lines = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [(r["stage"], r["epoch"]) for r in lines] == [
        ("keypoints", 1),
        ("keypoints", 2),
        ("head", 1),
        ("head", 2),
        ("head", 3),
    ]
    assert "| handle |" in (out / "report.md").read_text()


def test_an_existing_front_end_needs_resume_or_overwrite(trained):
    cfg, _ = trained
    with pytest.raises(RunDirError, match="--resume or --overwrite"):
        train_frontend(cfg, progress=False)
    with pytest.raises(ConfigError, match="keypoint_epochs"):
        train_frontend(
            FrontEndConfig(**{**cfg.to_dict(), "keypoint_epochs": 3}), resume=True, progress=False
        )


def test_a_front_end_killed_after_its_keypoint_stage_resumes_to_the_same_weights(
    trained, tmp_path, monkeypatch
):
    import learning.frontend.train as frontend_train

    cfg, out = trained
    again = FrontEndConfig(**{**cfg.to_dict(), "out": str(tmp_path / "fe")})
    real_head = frontend_train._train_head

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(frontend_train, "_train_head", killed)
    with pytest.raises(KeyboardInterrupt):
        train_frontend(again, progress=False)
    assert (tmp_path / "fe" / "partial.pt").is_file()
    assert not (tmp_path / "fe" / "frontend.pt").exists()
    monkeypatch.setattr(frontend_train, "_train_head", real_head)
    train_frontend(again, resume=True, progress=False)
    resumed = torch.load(tmp_path / "fe" / "frontend.pt", weights_only=False)["model"]
    whole = torch.load(out / "frontend.pt", weights_only=False)["model"]
    assert resumed.keys() == whole.keys()
    assert all(torch.equal(resumed[k], whole[k]) for k in whole)
    assert (tmp_path / "fe" / "metrics.jsonl").read_text() == (out / "metrics.jsonl").read_text()


def test_the_reader_reads_every_keypoint_and_parameter(trained, rendered_store_64):
    from doors.data.store import open_store

    _, out = trained
    images = open_store(rendered_store_64)["test/images"][:2]
    reading = load_reader(out).read(images)
    assert reading.keypoints.shape == (2, 3, len(KEYPOINTS), 2)
    assert reading.visible.shape == (2, 3, len(KEYPOINTS))
    assert set(reading.geometry) == set(GEOMETRY)
    assert all(v.shape == (2,) for v in reading.geometry.values())
    one = load_reader(out).read(images[0])  # one door's views
    assert np.allclose(one.geometry["width"], reading.geometry["width"][:1], atol=1e-5)


@pytest.mark.parametrize(
    "images, problem",
    [
        (np.zeros((1, 3, 32, 32, 3), np.uint8), "64, 64, 3"),
        (np.zeros((1, 3, 64, 64, 4), np.uint8), "64, 64, 3"),
        (np.zeros((1, 3, 64, 64, 3), np.float32), "uint8"),
        (np.zeros((1, 0, 64, 64, 3), np.uint8), "at least one view"),
    ],
)
def test_the_reader_refuses_images_it_cannot_read(trained, images, problem):
    with pytest.raises(InputError, match=problem):
        load_reader(trained[1]).read(images)


def test_a_missing_front_end_says_how_to_train_one(tmp_path):
    with pytest.raises(RunDirError, match="python -m learning.frontend"):
        load_reader(tmp_path)


def test_a_32_px_store_is_refused_naming_the_resolution(rendered_store, tmp_path, cli_error):
    from learning.frontend.__main__ import main

    err = cli_error(main, ["--data", str(rendered_store), "--out", str(tmp_path / "fe")])
    assert "64 px" in err and "--resolution 64" in err
    assert not (tmp_path / "fe").exists()


def test_the_default_store_missing_says_how_to_make_it(tmp_path, monkeypatch, cli_error):
    from learning.frontend.__main__ import main

    monkeypatch.chdir(tmp_path)  # no data/doors_varied here
    err = cli_error(main, ["--out", str(tmp_path / "fe")])
    assert "python -m doors.generate --appearance varied --out data/doors_varied" in err
    assert not (tmp_path / "fe").exists()


def test_the_configuration_describes_the_network_and_the_weights_give_it_back():
    cfg = FrontEndConfig(channels=8, dilated_layers=2, hidden=16)
    network = cfg.network(GEOMETRY)
    assert len(network.keypoints.body) == 3 * (1 + 2)  # the stem and two dilated blocks
    dilations = [m.dilation for m in network.keypoints.body if isinstance(m, torch.nn.Conv2d)]
    assert dilations == [(1, 1), (1, 1), (2, 2)]
    assert network.head.per_view[0][0].out_features == 16
    again = FrontEnd.for_state(network.state_dict())
    shapes = {k: v.shape for k, v in network.state_dict().items()}
    assert {k: v.shape for k, v in again.state_dict().items()} == shapes


def test_a_trained_front_end_records_the_configuration_that_rebuilds_it(trained):
    cfg, out = trained
    saved = torch.load(out / "frontend.pt", weights_only=False)
    rebuilt = FrontEndConfig(**saved["config"]).network(tuple(saved["geometry"]))
    rebuilt.load_state_dict(saved["model"])  # strict: every weight has its place


def test_a_front_end_from_before_a_configuration_field_resumes_at_its_default(trained, tmp_path):
    """A front-end's config.json written before ``hidden``, ``dilated_layers`` and
    ``min_lr_fraction`` existed resumes (it was trained at their defaults), and nothing else
    in it may change."""
    import shutil

    cfg, out = trained
    copy = tmp_path / "fe"
    shutil.copytree(out, copy)
    old = json.loads((copy / "config.json").read_text())
    for added in ("hidden", "dilated_layers", "min_lr_fraction"):
        del old[added]
    old["out"] = str(copy)
    (copy / "config.json").write_text(json.dumps(old))
    resumed = FrontEndConfig(**{**cfg.to_dict(), "out": str(copy)})
    assert train_frontend(resumed, resume=True, progress=False) == copy
    with pytest.raises(ConfigError, match="cannot resume .* with a different hidden"):
        train_frontend(
            FrontEndConfig(**{**resumed.to_dict(), "hidden": 64}), resume=True, progress=False
        )
