"""doors.data.dataset: the labeled subset, the lazy torch Dataset, the block sampler."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import zarr
from _tiny_store import write_store
from torch.utils.data import DataLoader

from doors.data.dataset import BlockShuffleSampler, DoorDataset, labeled_mask
from doors.data.store import SCHEMA_VERSION, open_store
from doors.errors import DatasetError


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return write_store(tmp_path_factory.mktemp("store") / "doors", n_train=20, block_size=6)


def test_labeled_mask_counts_seed_and_nesting():
    mask = labeled_mask(1000, 0.1, seed=3)
    assert mask.dtype == bool and mask.shape == (1000,) and mask.sum() == 100
    assert np.array_equal(mask, labeled_mask(1000, 0.1, seed=3))
    assert not np.array_equal(mask, labeled_mask(1000, 0.1, seed=4))
    larger = labeled_mask(1000, 0.25, seed=3)
    assert larger.sum() == 250 and np.all(larger[mask])  # nested subsets
    assert labeled_mask(1000, 1.0, 0).all()
    assert labeled_mask(5, 0.01, 0).sum() == 1  # never zero labeled doors
    assert labeled_mask(0, 0.5, 0).shape == (0,)


@pytest.mark.parametrize("fraction", [0.0, -0.1, 1.5, float("nan")])
def test_labeled_mask_rejects_fraction_outside_unit_interval(fraction):
    with pytest.raises(DatasetError, match="fraction"):
        labeled_mask(10, fraction, 0)


def test_items_follow_the_store(store):
    ds = DoorDataset(store, "train", labeled_fraction=0.5, seed=1)
    root = zarr.open_group(str(store), mode="r")
    assert len(ds) == 20 and ds.labeled.sum() == 10 and ds.preset == "busybox"
    for i in (0, 7, 19):  # across blocks
        item = ds[i]
        assert item["index"] == i
        assert item["images"].dtype == torch.uint8 and item["images"].shape == (4, 16, 16, 3)
        assert np.array_equal(item["images"].numpy(), root["train/images"][i])
        assert np.array_equal(item["actions"].numpy(), root["train/actions"][i])
        assert item["labeled"] == ds.labeled[i]
        if item["labeled"]:
            assert np.array_equal(item["rewards"].numpy(), root["train/rewards"][i])
        else:
            assert torch.isnan(item["rewards"]).all()
    with pytest.raises(IndexError):
        ds[20]


def test_images_per_door_keeps_the_first_images(store):
    ds = DoorDataset(store, "train", 0.5, 0, images_per_door=2)
    full = DoorDataset(store, "train", 0.5, 0)
    assert torch.equal(ds[3]["images"], full[3]["images"][:2])
    assert DoorDataset(store, "train", 0.5, 0, images_per_door=0)[3]["images"].shape[0] == 0
    with pytest.raises(DatasetError, match="images_per_door"):
        DoorDataset(store, "train", 0.5, 0, images_per_door=5)


def test_rewards_of_unlabeled_doors_are_never_read(store, tmp_path, monkeypatch):
    """Garbage in the unlabeled doors' rewards changes nothing, and no read requests them."""
    garbage = write_store(tmp_path / "garbage", n_train=20, block_size=6)
    mask = labeled_mask(20, 0.3, seed=5)
    root = zarr.open_group(str(garbage), mode="r+")
    rewards = root["train/rewards"][:]
    rewards[~mask] = 777.0
    root["train/rewards"][:] = rewards

    requested: list[np.ndarray] = []
    original = zarr.Array.get_orthogonal_selection

    def recording(self, selection, *args, **kwargs):
        if self.path.endswith("rewards"):
            requested.append(np.arange(self.shape[0])[selection[0]])
        return original(self, selection, *args, **kwargs)

    for name in (
        "__getitem__",
        "get_basic_selection",
        "get_mask_selection",
        "get_coordinate_selection",
        "get_block_selection",
    ):
        monkeypatch.setattr(zarr.Array, name, _refuse_rewards(getattr(zarr.Array, name)))
    monkeypatch.setattr(zarr.Array, "get_orthogonal_selection", recording)

    clean_ds = DoorDataset(store, "train", 0.3, seed=5)
    dirty_ds = DoorDataset(garbage, "train", 0.3, seed=5)
    for i in range(20):
        clean, dirty = clean_ds[i], dirty_ds[i]
        assert torch.equal(clean["rewards"].nan_to_num(-1), dirty["rewards"].nan_to_num(-1))
        assert not (dirty["rewards"] == 777.0).any()
    rows = np.concatenate(requested)
    assert len(rows) and mask[rows].all()
    with pytest.raises(DatasetError, match="unlabeled"):
        dirty_ds.rewards(np.flatnonzero(~mask)[:1])
    assert np.array_equal(dirty_ds.rewards(np.flatnonzero(mask)), rewards[mask])


def _refuse_rewards(method):
    def guarded(self, *args, **kwargs):
        assert not self.path.endswith("rewards"), f"rewards read through {method.__name__}"
        return method(self, *args, **kwargs)

    return guarded


def test_works_in_dataloader_workers(store):
    ds = DoorDataset(store, "train", 0.5, 0)
    sampler = BlockShuffleSampler(range(len(ds)), ds.block_size, seed=0)
    serial = list(DataLoader(ds, batch_size=4, sampler=sampler))
    parallel = list(DataLoader(ds, batch_size=4, sampler=sampler, num_workers=2))
    assert len(serial) == len(parallel) == 5
    for a, b in zip(serial, parallel, strict=True):
        assert torch.equal(a["index"], b["index"]) and torch.equal(a["images"], b["images"])
        assert torch.equal(a["rewards"].nan_to_num(), b["rewards"].nan_to_num())


def test_block_sampler_visits_each_door_once_block_by_block():
    indices = [0, 2, 3, 5, 6, 7, 11, 12, 13, 19]
    sampler = BlockShuffleSampler(indices, block_size=5, seed=1)
    sampler.set_epoch(0)
    first = list(sampler)
    assert sorted(first) == indices and len(sampler) == len(indices)
    blocks = [i // 5 for i in first]
    assert len([b for j, b in enumerate(blocks) if j == 0 or b != blocks[j - 1]]) == 4
    assert list(sampler) == first  # a function of (seed, epoch)
    sampler.set_epoch(1)
    assert list(sampler) != first
    assert list(BlockShuffleSampler(indices, 5, shuffle=False)) == indices


def test_store_errors(store, tmp_path):
    with pytest.raises(DatasetError, match="not a directory"):
        DoorDataset(tmp_path / "missing", "train", 0.1, 0)
    (tmp_path / "empty").mkdir()
    with pytest.raises(DatasetError, match="not a door store"):
        open_store(tmp_path / "empty")
    with pytest.raises(DatasetError, match="split"):
        DoorDataset(store, "validation", 0.1, 0)
    with pytest.raises(DatasetError, match="fraction"):
        DoorDataset(store, "train", 0.0, 0)
    other = write_store(tmp_path / "v2", n_train=6, n_test=2, block_size=3)
    root = zarr.open_group(str(other), mode="r+")
    root.attrs["schema_version"] = 99
    with pytest.raises(DatasetError, match="schema_version"):
        DoorDataset(other, "train", 0.5, 0)
    root.attrs["schema_version"] = SCHEMA_VERSION
    root["train/block_complete"][1] = False
    with pytest.raises(DatasetError, match=r"blocks \[1\] are incomplete"):
        DoorDataset(other, "train", 0.5, 0)
